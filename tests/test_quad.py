"""The bundled aLIGO quad (QUAD v14): statics against hand calculations, mode structure."""

import numpy as np
import pytest

G = 9.81
MASSES = {"0": 22.11, "1": 22.011, "2": 39.6, "3": 39.6}


def test_quad_has_24_positive_modes(quad):
    modes = quad.modes()
    assert len(modes) == 24
    assert all(not m.zero and m.frequency > 0.1 for m in modes)
    assert modes.frequencies.max() < 20


def test_quad_statics(quad):
    eq = quad.equilibrium()
    assert eq.max_residual < 1e-8
    # fibres hang vertically (n4 = n5): each carries a quarter of the test mass
    for c in ("+x+y", "+x-y", "-x+y", "-x-y"):
        assert eq.tensions[f"fibre.{c}"] == pytest.approx(MASSES["3"] * G / 4, rel=1e-9)
    # PUM wires are inclined in y: T cos(theta) = (m2 + m3) g / 4
    n2, n3, l2 = 0.14, 0.17 + 0.0062, 0.341
    cos = np.sqrt(l2**2 - (n3 - n2) ** 2) / l2
    assert eq.tensions["PUM.+x+y"] * cos == pytest.approx((MASSES["2"] + MASSES["3"]) * G / 4, rel=1e-6)
    # the two top wires carry the whole chain
    nn0, nn1, ln = 0.25, 0.09, 0.445
    cos = np.sqrt(ln**2 - (nn0 - nn1) ** 2) / ln
    total = sum(MASSES.values()) * G
    assert (eq.tensions["top.+y"] + eq.tensions["top.-y"]) * cos == pytest.approx(total, rel=1e-6)
    # loaded lengths are met, and blades are flat under load
    for name, length in eq.lengths.items():
        loaded = {"top": 0.445, "UIM": 0.3085, "PUM": 0.341, "fibre": 0.6}[name.split(".")[0]]
        assert length == pytest.approx(loaded, rel=1e-12)
    for name in quad.compiled.floats:
        assert eq.x[quad.compiled.index[f"z{name}"]] == pytest.approx(0, abs=1e-12)
    # each top blade's preload is the vertical load of its wire
    assert eq.preloads["blade top.+y"][2] == pytest.approx(total / 2, rel=1e-6)


def test_quad_mode_families(quad):
    """Symmetric chain: every mode is longitudinal/pitch, transverse/roll, yaw or vertical."""
    names = quad.coordinates
    families = {"lp": ("x", "pitch"), "tr": ("y", "roll"), "yaw": ("yaw",), "z": ("z",)}
    counts = dict.fromkeys(families, 0)
    for mode in quad.modes():
        for fam, dofs in families.items():
            weight = sum(mode.shape[i] ** 2 for i, n in enumerate(names) if n.rstrip("0123").rstrip() in dofs)
            if weight > 0.999999:
                counts[fam] += 1
    assert counts == {"lp": 8, "tr": 8, "yaw": 4, "z": 4}


def test_set_override_re_evaluates_dependants():
    import sus_cli

    base = sus_cli.load_model("quad")
    longer = sus_cli.load_model("quad", overrides={"l3": 0.7})
    # tl3 depends on l3, so the test mass moves down by 0.1 m and the fibres are 0.7 m long
    z = base.compiled.index["z3"]
    assert longer.compiled.nominal[z] - base.compiled.nominal[z] == pytest.approx(-0.1, rel=1e-9)
    assert longer.equilibrium().lengths["fibre.+x+y"] == pytest.approx(0.7, rel=1e-12)
