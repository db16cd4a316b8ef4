"""Heat links (SUMCON's save$HL): loss-only springs between two points, against closed forms
and against the complex stiffness Kc that the Type-A save file stores."""

from pathlib import Path

import numpy as np
import pytest

import sus_cli
from helpers import model
from sus_cli.analysis.noise import K_BOLTZMANN, thermal_noise
from sus_cli.analysis.response import Dynamics
from sus_cli.errors import ModelError
from sus_cli.model import sumcon_save

DATA = Path(__file__).parent / "data" / "sumcon"

SPRING = """
name: mass on a spring{extra_name}
bodies:
  - {{id: 1, mass: 2.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.1]}}
springs:
  - {{name: s, from: {{body: "00", at: [0, 0, -0.1]}}, to: {{body: 1}}, stiffness: [100, 100, 100, 1, 1, 1],
     preload: [0, 0, 2 * 9.81, 0, 0, 0]}}
{extra}
"""
LINK = """
heat_links:
  - {name: h, from: {body: "00", at: [0, 0.05, -0.1]}, to: {body: 1, at: [0, 0.05, 0]},
     stiffness: [3, 3, 3, 0, 0, 0], loss: {structural: 0.01}}
"""


def _pair():
    return model(SPRING.format(extra_name="", extra="")), model(SPRING.format(extra_name=" and a heat link",
                                                                               extra=LINK))


def _kc(mats):
    kc = mats.K.astype(complex)
    for part in mats.parts:
        kc[np.ix_(part.idx, part.idx)] += 1j * part.phi(1.0) * part.local
    return kc


def test_a_heat_link_adds_loss_only():
    """Nothing in the potential (equilibrium, K, modes) as in SUMCON; i φ k Jᵀ J in Kc, with J the
    displacement of the body's point (0, a, 0): Im K_xx = φk, Im K_x,yaw = −φ k a, Im K_yaw,yaw = φ k a²."""
    plain, linked = _pair()
    assert np.array_equal(plain.equilibrium().x, linked.equilibrium().x)
    assert np.array_equal(plain.equilibrium().matrices.K, linked.equilibrium().matrices.K)
    assert np.allclose(plain.modes().frequencies, linked.modes().frequencies, rtol=0, atol=0)
    mats = linked.equilibrium().matrices
    at = linked.coordinates.index
    im = _kc(mats).imag
    k, phi, a = 3.0, 0.01, 0.05
    assert im[at("x1"), at("x1")] == pytest.approx(phi * k, rel=1e-12)
    assert im[at("z1"), at("z1")] == pytest.approx(phi * k, rel=1e-12)
    assert im[at("x1"), at("yaw1")] == pytest.approx(-phi * k * a, rel=1e-12)
    assert im[at("yaw1"), at("yaw1")] == pytest.approx(phi * k * a**2, rel=1e-12)
    assert im[at("roll1"), at("roll1")] == pytest.approx(phi * k * a**2, rel=1e-12)
    assert im[at("pitch1"), at("pitch1")] == pytest.approx(0.0, abs=1e-15)
    assert [p.tag for p in mats.parts if p.loss is not None] == ["heat link h/loss"]


def test_heat_link_thermal_noise_is_its_loss():
    """S_z = 4 kT φk_h / (ω |k − mω² + iφk_h|²): the link's loss, on the spring's real stiffness."""
    _, linked = _pair()
    dyn = Dynamics(linked)
    f = np.array([0.3, 1.1, 10.0])
    result = thermal_noise(dyn, dyn.output("z1"), f)
    w = 2 * np.pi * f
    closed = 4 * K_BOLTZMANN * 290 * 0.03 / (w * np.abs(100 - 2 * w**2 + 0.03j) ** 2)
    assert np.allclose(result.psd, closed, rtol=1e-9)
    assert list(result.contributions) == ["heat link h loss"]


def test_the_type_a_heat_links_give_sumcons_kc():
    """ETMX_wHL200707: its four heat links (7 strands × 0.5 N/m, Q = 100) join the marionette's
    recoil mass MNR to the heat-link chains' last bodies HL3, HL23: between them the heat link is
    the only element, and sus's Im Kc there is SUMCON's stored Im matKvvc; K and the modes stay
    SUMCON's (test_sumcon_save)."""
    path = DATA / "ETMX_wHL200707.m.gz"
    stored = sumcon_save.stored_results(sumcon_save.load(path))
    model_ = sus_cli.load_model(path)
    assert model_.coordinates == stored["allvars"]
    keff, _ = model_.equilibrium().matrices.effective(_kc(model_.equilibrium().matrices))
    names = model_.coordinates
    chains = [i for i, n in enumerate(names) if n.endswith(("HL3", "HL23"))]
    mnr = [i for i, n in enumerate(names) if n.endswith("MNR")]
    ours, theirs = keff[np.ix_(chains, mnr)], stored["matKvvc"][np.ix_(chains, mnr)]
    assert np.abs(theirs.imag).max() == pytest.approx(0.07)          # 2 links × 7 × 0.5 N/m / Q
    assert np.abs(ours.imag - theirs.imag).max() < 1e-9 * np.abs(theirs.imag).max()
    # vertically the heat link adds to the wires' stretch loss, which is SUMCON's too
    for name in ("yHL3", "yHL23", "yMNR"):
        i = names.index(name)
        assert keff[i, i].imag == pytest.approx(stored["matKvvc"][i, i].imag, rel=1e-9), name


def _edited(tmp_path, old, new):
    import gzip

    text = gzip.open(DATA / "ETMX_wHL200707.m.gz", "rt", encoding="utf-8").read()
    assert old in text
    target = tmp_path / "edited.m"
    target.write_text(text.replace(old, new, 1), encoding="utf-8")
    return target


def test_measured_stiffness_tables_are_refused_at_their_key(tmp_path):
    target = _edited(tmp_path, '{{"", "", "", "", "", ""}, ', '{{"kHLx", "", "", "", "", ""}, ')
    with pytest.raises(ModelError) as err:
        sumcon_save.model_dict(sumcon_save.load(target))
    text = str(err.value)
    assert "save$HL[[1]][[9]]" in text and "edited.m:" in text and "not supported" in text
    assert "\n" not in text


def test_rotational_heat_link_stiffness_is_refused(tmp_path):
    target = _edited(tmp_path, "{0, 0, 0, 0, 0, 0}, \n       {0, 0, 0, 0, 0, 0}",
                     "{0, 0, 0, 1., 0, 0}, \n       {0, 0, 0, 0, 0, 0}")
    with pytest.raises(ModelError) as err:
        sumcon_save.model_dict(sumcon_save.load(target))
    assert "save$HL[[1]][[8]]" in str(err.value) and "translational" in str(err.value)


def test_imported_yaml_keeps_the_heat_links(tmp_path):
    from typer.testing import CliRunner

    from sus_cli.cli import app

    target = tmp_path / "etmx.yaml"
    result = CliRunner().invoke(app, ["import", "sumcon", str(DATA / "ETMX_wHL200707.m.gz"), "-o", str(target)])
    assert result.exit_code == 0, result.output
    text = target.read_text()
    assert "heat_links:" in text and "# save$HL heat link HL1p: 7.0 strands" in text
    assert 'stiffness: [3.5, 3.5, 3.5, 0.0, 0.0, 0.0]' in text
    direct = sus_cli.load_model(DATA / "ETMX_wHL200707.m.gz").equilibrium()
    imported = sus_cli.load_model(target).equilibrium()
    ours = {p.tag: p.local for p in imported.matrices.parts if p.tag.startswith("heat link")}
    theirs = {p.tag: p.local for p in direct.matrices.parts if p.tag.startswith("heat link")}
    assert sorted(ours) == sorted(theirs) and len(ours) == 4
    for tag in ours:
        assert np.allclose(ours[tag], theirs[tag], rtol=1e-9, atol=1e-12)


def test_save_viscous_is_the_state_space_conversion():
    """save$viscous: SUMCON's MATLAB export damps with G + Im Kc · diag(1/(2π f_n)) (mod$SaveMATLAB),
    all f_n = 1 Hz here: sus's state space at --damping-frequency 1 has the same damping between
    the heat-link chains and MNR (only heat links act there), from SUMCON's stored matrices."""
    from sus_cli.analysis.statespace import build_state_space

    path = DATA / "ETMX_wHL200707.m.gz"
    save = sumcon_save.load(path)
    stored = sumcon_save.stored_results(save)
    viscous = np.array(save.value("save$viscous"), dtype=float)
    assert viscous.size == len(stored["allvars"]) and np.all(viscous == 1.0)
    note = sumcon_save.viscous_note(save)
    assert "--damping-frequency 1" in note and "\n" not in note
    theirs = stored["matGvv"] + stored["matKvvc"].imag @ np.diag(1 / (2 * np.pi * viscous))
    model_ = sus_cli.load_model(path)
    ss = build_state_space(model_, inputs=["x" + model_.compiled.support.id], outputs=["xTM"],
                           damping="viscous", damping_frequency=1.0)
    names = stored["allvars"]
    chains = [i for i, n in enumerate(names) if n.endswith(("HL3", "HL23"))]
    mnr = [i for i, n in enumerate(names) if n.endswith("MNR")]
    block = np.ix_(chains, mnr)
    assert np.abs(theirs[block]).max() == pytest.approx(0.07 / (2 * np.pi))
    assert np.abs(ss.G[block] - theirs[block]).max() < 1e-9 * np.abs(theirs[block]).max()
    # the eddy-current damper MDeddy (only it joins MD and F1): its G, as SUMCON exports it
    md = [i for i, n in enumerate(names) if n.endswith("MD")]
    f1 = [i for i, n in enumerate(names) if n.endswith("F1")]
    block = np.ix_(md, f1)
    assert np.abs(theirs[block]).max() > 0
    assert np.abs(ss.G[block] - theirs[block]).max() < 1e-9 * np.abs(theirs[block]).max()


def test_a_bad_save_viscous_is_a_located_error(tmp_path):
    target = _edited(tmp_path, "save$viscous = {1., ", "save$viscous = {0., ")
    with pytest.raises(ModelError) as err:
        sumcon_save.unsupported(sumcon_save.load(target))
    text = str(err.value)
    assert "edited.m:" in text and "save$viscous" in text and "positive frequencies" in text and "\n" not in text
    from typer.testing import CliRunner

    from sus_cli.cli import app

    result = CliRunner().invoke(app, ["import", "sumcon", str(target), "-o", str(tmp_path / "x.yaml")])
    assert result.exit_code == 1 and "save$viscous" in result.stderr and "Traceback" not in result.output
    assert not (tmp_path / "x.yaml").exists()


@pytest.mark.parametrize("link, where, what", [
    ('stiffness: [3, 3, 3, 0, 0, 0]}', "8:5", "missing required key 'loss'"),
    ('stiffness: [3, -3, 3, 0, 0, 0], loss: {structural: 0.01}}', "8:68", "positive semi-definite"),
])
def test_a_bad_heat_link_is_a_located_error(tmp_path, link, where, what):
    from typer.testing import CliRunner

    from sus_cli.cli import app

    target = tmp_path / "bad.yaml"
    target.write_text(SPRING.format(extra_name="", extra="heat_links:\n  - {name: h, from: {body: \"00\", at: "
                                    "[0, 0, -0.1]}, to: {body: 1}, " + link).lstrip("\n"))
    result = CliRunner().invoke(app, ["modes", str(target)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and f"bad.yaml:{where}: heat_links[0]" in lines[0] and what in lines[0]
