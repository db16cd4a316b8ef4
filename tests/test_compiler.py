"""Compilation: mirroring, copies, references, sections, dampers."""

import numpy as np
import pytest

import sus_cli
from helpers import model, pendulum_yaml


def test_mirrored_wires_find_mirrored_blades_and_copies_override():
    m = model("""
    name: mirror
    bodies:
      - {id: 1, mass: 2, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.3]}
    blades:
      - {name: B, on: "00", tip: [0, 0.1, 0], stiffness: 1000, mirror: y}
    wires:
      - name: w
        from: {blade: B, at: [0.01, 0, 0]}
        to: {body: 1, at: [0.01, 0.1, 0]}
        youngs_modulus: 2e11
        radius: 1e-4
        length: {loaded: 0.3}
        torsion: false
        mirror: [x, y]
        copies:
          "-x-y": {to: {at: [-0.01, -0.1, 0.002]}}
    """)
    c = m.compiled
    assert [w.name for w in c.wires] == ["w.+x+y", "w.+x-y", "w.-x+y", "w.-x-y"]
    assert c.blades == ["B.+y", "B.-y"]
    frames = {w.name: w.term.frame1 for w in c.wires}
    # the -y wires hang from blade B.-y, at x = -0.01 for the -x copies
    assert frames["w.+x-y"].base is c.frames["B.-y"]
    assert frames["w.-x+y"].base is c.frames["B.+y"]
    assert np.allclose(frames["w.-x-y"].at, [-0.01, 0, 0])
    assert np.allclose(c.frames["B.-y"].anchor, [0, -0.1, 0])
    # the override moved one lower attachment point up by 2 mm
    assert np.allclose(c.wires[3].term.frame2.at, [-0.01, -0.1, 0.002])
    assert np.allclose(c.wires[2].term.frame2.at, [-0.01, 0.1, 0.0])


def test_unknown_copy_suffix_is_an_error():
    with pytest.raises(sus_cli.ModelError, match=r"unknown copy '\+z'"):
        model("""
        name: bad
        bodies:
          - {id: 1, mass: 2, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.3]}
        wires:
          - {name: w, from: {body: "00", at: [0, 0.1, 0]}, to: {body: 1, at: [0, 0.1, 0]},
             youngs_modulus: 2e11, radius: 1e-4, length: {loaded: 0.3}, torsion: false,
             mirror: y, copies: {"+z": {radius: 2e-4}}}
        """)


def test_ambiguous_reference_to_a_mirrored_blade():
    with pytest.raises(sus_cli.ModelError, match="name one copy"):
        model("""
        name: bad
        bodies:
          - {id: 1, mass: 2, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.3]}
        blades:
          - {name: B, on: "00", tip: [0, 0.1, 0], stiffness: 1000, mirror: y}
        wires:
          - {name: w, from: {blade: B}, to: {body: 1}, youngs_modulus: 2e11, radius: 1e-4,
             length: {loaded: 0.3}, torsion: false}
        """)


def test_damper_matrix_between_support_and_body():
    c = np.array([3.0, 4.0, 5.0, 0.1, 0.2, 0.3])
    m = model(f"""
    name: damped
    bodies:
      - {{id: 1, mass: 2, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.3]}}
    springs:
      - {{name: s, from: {{body: "00", at: [0, 0, -0.3]}}, to: {{body: 1}}, stiffness: [10, 10, 10, 1, 1, 1],
          preload: [0, 0, 2 * 9.81, 0, 0, 0]}}
    dampers:
      - {{name: d, from: {{body: "00", at: [0, 0, -0.3]}}, to: {{body: 1}}, damping: {c.tolist()}}}
    """)
    mats = m.equilibrium().matrices
    gvv = mats.block(mats.G, "var", "var")
    gvp = mats.block(mats.G, "var", "param")
    assert np.allclose(gvv, np.diag(c), atol=1e-12)
    # the support side: equal and opposite in translation; a support rotation moves the
    # damper's anchor 0.3 m below it, which couples angles to translations
    assert np.allclose(np.diag(gvp)[:3], -c[:3])
    assert gvp[0, 4] == pytest.approx(c[0] * 0.3)   # support pitch -> anchor x = -0.3*(-pitch)


def test_ribbon_section_and_float_on_float():
    m = model("""
    name: ribbon
    bodies:
      - {id: 1, mass: 1.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.5]}
    floats:
      - {id: a, on: "00", free: [z]}
      - {id: b, on: a, at: [0, 0, 0], free: [x]}
    springs:
      - {name: sa, from: {body: "00"}, to: {float: a}, stiffness: [0, 0, 500, 0, 0, 0], preload: flat}
      - {name: sb, from: {float: a}, to: {float: b}, stiffness: [200, 0, 0, 0, 0, 0]}
    wires:
      - {name: r, from: {float: b}, to: {body: 1}, youngs_modulus: 7e10, shear_modulus: 3e10,
         ribbon: {width: 1e-3, thickness: 1e-4}, length: {loaded: 0.5}}
    """)
    w = m.compiled.wires[0].term
    assert w.area == pytest.approx(1e-7)
    assert w.torsion_constant == pytest.approx(1e-3 * 1e-12 * (1 / 3 - 0.21 * 0.1 * (1 - 1e-4 / 12)))
    # x: the ribbon pendulum in series with the float's x spring: (g/l)^-1 ... as springs in series
    eq = m.equilibrium()
    T = eq.tensions["r"]
    k_pend = T / eq.lengths["r"]
    k = k_pend * 200 / (k_pend + 200)
    xmode = max(m.modes(), key=lambda o: abs(o.shape[m.coordinates.index("x1")]))
    assert xmode.frequency == pytest.approx(np.sqrt(k / 1.0) / (2 * np.pi), rel=1e-9)


def test_switching_terms_off_for_a_run():
    import copy

    from sus_cli.api import Model

    from sus_cli.model.files import resolve_model_path
    from sus_cli.model.compiler import compile_model
    from sus_cli.model.files import read_yaml

    # --without torsion equals writing torsion: false on every wire
    source = read_yaml(resolve_model_path("quad"))
    data = copy.deepcopy(source.data)
    for wire in data["wires"]:
        wire["torsion"] = False
    source.data = data
    by_hand = Model(compile_model(source)).modes().frequencies
    switched = sus_cli.load_model("quad", without=("torsion",)).modes().frequencies
    assert np.allclose(switched, by_hand, rtol=1e-12)
    # the quad's yaw stiffness is mostly bifilar: torsion moves its yaw modes by ~2e-4
    base = sus_cli.load_model("quad").modes().frequencies
    assert 1e-5 < np.max(np.abs(switched / base - 1)) < 1e-2
    # bending off raises the pendulum Q, losses off leaves none, dampers off leaves G = 0
    names = sus_cli.load_model("quad").coordinates
    def q_x(m):
        return max(m.modes(), key=lambda o: abs(o.shape[names.index("x3")])).q
    # (bending carries most of the longitudinal mode's loss; stretch and torsion loss remain: x6)
    assert q_x(sus_cli.load_model("quad", without=("bending",))) > 3 * q_x(sus_cli.load_model("quad"))
    assert all(m.q is None for m in sus_cli.load_model("quad", without=("losses",)).modes())
    toy = sus_cli.load_model("toy", without=("dampers",))
    assert not toy.equilibrium().matrices.G.any()
    with pytest.raises(sus_cli.ModelError, match="unknown term 'torsio'"):
        sus_cli.load_model("quad", without=("torsio",))


@pytest.mark.parametrize("nu", [-1, -1.5, 0.6])
def test_poisson_ratio_out_of_range_is_a_located_error(nu):
    text = pendulum_yaml().replace("shear_modulus: 8.0e10}", f"poisson_ratio: {nu}}}")
    with pytest.raises(sus_cli.ModelError, match=r"poisson_ratio must be above -1 and at most 0.5") as info:
        model(text)
    assert info.value.key == "materials.steel.poisson_ratio" and info.value.line is not None
