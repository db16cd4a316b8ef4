"""The bundled models: every one runs modes, tf and noise; variants agree; mode families."""

import numpy as np
import pytest

import sus_cli
from sus_cli.analysis.noise import thermal_noise
from sus_cli.analysis.response import Dynamics

BUNDLED = sorted(sus_cli.bundled_models())


def test_bundled_models_are_all_there():
    assert {"quad", "quad-lite", "quad-full", "triple", "toy"} <= set(BUNDLED)


@pytest.mark.parametrize("name", BUNDLED)
def test_every_bundled_model_runs_modes_tf_and_noise(name):
    m = sus_cli.load_model(name)
    assert m.equilibrium().max_residual < 1e-7
    modes = m.modes()
    assert all(mode.frequency > 0 for mode in modes)
    dyn = Dynamics(m)
    support = m.compiled.support.id
    longitudinal = "z" if m.compiled.frame == "virgo" else "x"
    out = dyn.output(longitudinal + m.compiled.bodies[-1].id)
    f = np.logspace(-1, 2, 50)
    H = dyn.transfer([dyn.input(longitudinal + support)], [out], f)
    assert np.all(np.isfinite(H)) and abs(H[0, 0, 0]) == pytest.approx(1, rel=0.1)
    noise = thermal_noise(dyn, out, f)
    assert np.all(noise.psd > 0)


def test_model_files_have_headers():
    for name, path in sus_cli.bundled_models().items():
        head = path.read_text().splitlines()[:3]
        assert head[0].startswith("# ") and len(" ".join(head)) > 80, name


def test_quad_blade_variants_agree_on_the_low_modes():
    xl = sus_cli.load_model("quad").modes().frequencies
    lite = sus_cli.load_model("quad-lite").modes().frequencies
    full = sus_cli.load_model("quad-full").modes().frequencies
    assert xl.size == 24 and lite.size == 24 + 6 and full.size == 24 + 36
    # documented in docs/models.md: within 1.3 % (lite) and 1.6 % (full); the blade tips' mass
    # lowers the vertical and roll modes
    assert np.max(np.abs(lite[:24] / xl - 1)) < 0.013
    assert np.max(np.abs(full[:24] / xl - 1)) < 0.016
    # the extra modes are the blades', far above the suspension's
    assert lite[24:].min() > 100 and full[24:].min() > 100


def families(m, groups):
    names = m.coordinates
    counts = dict.fromkeys(groups, 0)
    for mode in m.modes():
        for fam, dofs in groups.items():
            weight = sum(mode.shape[i] ** 2 for i, n in enumerate(names) if n.rstrip("0123456789") in dofs)
            if weight > 0.999999:
                counts[fam] += 1
    return counts


def test_triple_mode_families():
    m = sus_cli.load_model("triple")
    assert len(m.modes()) == 18
    groups = {"longitudinal/pitch": ("x", "pitch"), "transverse/roll": ("y", "roll"), "yaw": ("yaw",), "vertical": ("z",)}
    assert families(m, groups) == {"longitudinal/pitch": 6, "transverse/roll": 6, "yaw": 3, "vertical": 3}


def test_toy_mode_table_in_the_style_of_sumcon():
    from typer.testing import CliRunner

    from sus_cli.cli import app

    result = CliRunner().invoke(app, ["modes", "toy"])
    assert result.exit_code == 0
    assert "yawIM(+0.5" in result.stdout or "yawIM(-0.5" in result.stdout
    toy = sus_cli.load_model("toy")
    assert len(toy.modes()) == 24
