"""Inverted pendulums (``inverted_pendulums``, SUMCON's save$IP) against closed forms.

A stage of mass m on n legs of effective stiffness k_m (gravity's anti-spring inside it) has
horizontal frequency √(Σk/m)/2π and yaw frequency √((k_yaw + Σ k_m r_m²)/I)/2π, whatever
load the legs carry; a leg of length L whose pivot tilts with its base by θ is pushed by
its flexure (k + W/L) L θ and not by gravity, so the support couples to the top by
Σk L + W (W the load's weight). A leg's load sits at the leg's tip, at height
L/√(1 + h²/L²) above the pivot for a head offset h.
"""

import numpy as np
import pytest

import sus_cli
from sus_cli.errors import ModelError
from sus_cli.mechanics.elements import LegWeight
from sus_cli.mechanics.kinematics import Context

R = 0.6
LEGS = [[float(R * np.cos(a)), 0.0, float(R * np.sin(a))] for a in (0.0, 2 * np.pi / 3, 4 * np.pi / 3)]


def stage(k=100.0, load=0.0, yaw=50.0, percussion=0.0, extra=""):
    legs = ", ".join(f"[{x!r}, 0, {z!r}]" for x, _, z in LEGS)
    return sus_cli.loads_model(f"""
name: ip
frame: virgo
support: {{id: g}}
bodies:
  - {{id: top, mass: 300, inertia: [30, 50, 30], position: [0, 0.5, 0]}}
inverted_pendulums:
  - {{name: IP, base: g, top: top, legs: [{legs}], stiffness: [{k}, {k}, {k}], yaw_stiffness: {yaw},
     load: {load}, percussion: {percussion}{extra}}}
""")


def test_coordinates_and_frequencies():
    model = stage()
    assert model.coordinates == ["xtop", "ztop", "yawtop"]   # height, pitch and roll are the base's
    f = np.sort(model.modes().frequencies)
    assert f[:2] == pytest.approx([np.sqrt(300 / 300) / (2 * np.pi)] * 2, rel=1e-12)
    assert f[2] == pytest.approx(np.sqrt((50 + 300 * R ** 2) / 50) / (2 * np.pi), rel=1e-12)


def test_the_load_changes_no_frequency_on_a_level_base_but_couples_the_tilt():
    g, length, load = 9.81, 0.5, 1000.0
    free, loaded = stage(), stage(load=load)
    assert np.allclose(loaded.modes().frequencies, free.modes().frequencies, rtol=1e-12)
    for model, weight in ((free, 0.0), (loaded, load * g)):
        mats = model.equilibrium().matrices
        _, kvp = mats.effective()
        params = [model.compiled.names[k] for k in mats.param]
        # x of the top against the support's roll (about z): Σk L + W; z against pitch: −(Σk L + W)
        assert kvp[0, params.index("rollg")] == pytest.approx(300 * length + weight, rel=1e-12)
        assert kvp[1, params.index("pitchg")] == pytest.approx(-(300 * length + weight), rel=1e-12)


def test_leg_weight_is_the_load_at_the_legs_tip():
    model = stage(load=1000.0)
    c = model.compiled
    x = c.nominal.copy()
    h = 0.07
    x[c.index["xtop"]] = h
    legs = [t for t in c.terms if isinstance(t, LegWeight)]
    assert len(legs) == 3
    energy = sum(float(t.energy(Context(x, list(t.deps), c.order)).val) for t in legs)
    length, weight = 0.5, 1000.0 * 9.81
    # pivots at the support's height 0: each tip at L/√(1 + h²/L²)
    assert energy == pytest.approx(weight * length / np.sqrt(1 + h ** 2 / length ** 2), rel=1e-13)


def test_centre_of_percussion():
    model = stage(percussion=-0.105)
    mats = model.equilibrium().matrices
    mvp = mats.block(mats.M, "var", "param")
    params = [model.compiled.names[k] for k in mats.param]
    assert mvp[0, params.index("xg")] == pytest.approx(-0.105, rel=1e-12)
    assert mvp[1, params.index("zg")] == pytest.approx(-0.105, rel=1e-12)
    assert mvp[2, params.index("yawg")] == pytest.approx(-0.105 * R ** 2, rel=1e-12)
    assert mvp[0, params.index("rollg")] == 0.0   # the pivots sit at the support's height: tilting moves them not


@pytest.mark.parametrize("kwargs, key, what", [
    ({"stiffness": "[1, 2]"}, "inverted_pendulums[0].stiffness", "one stiffness per leg"),
    ({"load": "-5"}, "inverted_pendulums[0].load", "must not be negative"),
])
def test_bad_pendulums_are_located(kwargs, key, what):
    with pytest.raises(ModelError) as err:
        sus_cli.loads_model(_yaml(**kwargs))
    assert err.value.key == key and what in str(err.value) and err.value.line is not None


def _yaml(stiffness="[100, 100, 100]", load="0", base="g", top_y="0.5"):
    legs = ", ".join(f"[{x!r}, 0, {z!r}]" for x, _, z in LEGS)
    return f"""name: ip
frame: virgo
support: {{id: g}}
bodies:
  - {{id: top, mass: 300, inertia: [30, 50, 30], position: [0, {top_y}, 0]}}
  - {{id: other, mass: 1, inertia: [1, 1, 1], position: [0, -1, 0]}}
wires:
  - {{name: w, from: {{body: g, at: [0, 0, 0]}}, to: {{body: other, at: [0, 0.1, 0]}}, radius: 0.001,
     youngs_modulus: 2.0e11, length: {{unstretched: 1.0}}}}
inverted_pendulums:
  - {{name: IP, base: {base}, top: top, legs: [{legs}], stiffness: {stiffness}, load: {load}}}
"""


def test_the_base_must_exist_before_and_the_top_above():
    with pytest.raises(ModelError) as err:
        sus_cli.loads_model(_yaml(base="other"))   # declared after the top
    assert err.value.key == "inverted_pendulums[0].base" and "declared before the top" in str(err.value)
    with pytest.raises(ModelError) as err:
        sus_cli.loads_model(_yaml(top_y="-0.2"))
    assert err.value.key == "inverted_pendulums[0].top" and "above its base" in str(err.value)
