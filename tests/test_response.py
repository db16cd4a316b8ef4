"""Transfer functions against closed forms and against a second method (K_eff and C_xs(eff))."""

import numpy as np
import pytest

import sus_cli
from helpers import G, model, pendulum_yaml
from sus_cli.errors import UsageError
from sus_cli.analysis.response import Dynamics, frequencies


def test_simple_pendulum_support_to_mass():
    L = 0.8
    sus = model(pendulum_yaml(length=L, torsion="false"))
    dyn = Dynamics(sus)
    f = np.logspace(-2, 1, 300)
    H = dyn.transfer([dyn.input("x00")], [dyn.output("x1")], f)[:, 0, 0]
    length = dyn.eq.lengths["w"]
    w0sq, w = G / length, 2 * np.pi * f
    assert np.allclose(H, w0sq / (w0sq - w**2), rtol=1e-9)
    # force input: x/F = 1/(k − m ω²) with k = m g / l
    Hf = dyn.transfer([dyn.input("x1")], [dyn.output("x1")], f)[:, 0, 0]
    assert np.allclose(Hf, 1 / (2.0 * w0sq - 2.0 * w**2), rtol=1e-9)


def test_quad_support_to_optic_falls_as_f_to_the_minus_8():
    """The massless chain (with mass, the wires transmit more toward their violin modes: test_violin)."""
    dyn = Dynamics(sus_cli.load_model("quad", without=("violin",)))
    f = np.logspace(np.log10(20), 2, 50)
    H = np.abs(dyn.transfer([dyn.input("x00")], [dyn.output("x3")], f)[:, 0, 0])
    slope = np.polyfit(np.log(f), np.log(H), 1)[0]
    assert slope == pytest.approx(-8, abs=0.05)
    # at low frequency the whole chain follows the support
    H0 = dyn.transfer([dyn.input("x00")], [dyn.output("x3")], np.array([1e-3]))[0, 0, 0]
    assert abs(H0) == pytest.approx(1, rel=1e-3)


def test_full_solve_equals_schur_complement(quad):
    """The batched vars+floats solve against SUMCON's H_force and H_ground built from K_eff
    (massless wires: K_eff is the static model's)."""
    lossless = sus_cli.load_model("quad", without=("violin",))
    dyn = Dynamics(lossless)
    for part in dyn.mats.parts:
        part.loss = None  # real matrices only, for the closed-form comparison
    f = np.array([0.3, 1.1, 4.0, 30.0])
    mats = dyn.mats
    keff, kvp = mats.effective()
    mvv = mats.block(mats.M, "var", "var")
    names = lossless.coordinates
    ins = [dyn.input("x00"), dyn.input("yaw00"), dyn.input("x3")]
    outs = [dyn.output(n) for n in ("x3", "pitch2", "yaw3")]
    H = dyn.transfer(ins, outs, f)
    for k, fk in enumerate(f):
        w2 = (2 * np.pi * fk) ** 2
        D = keff - w2 * mvv
        ground = -np.linalg.solve(D, kvp)
        force = np.linalg.inv(D)
        p = {n: i for i, n in enumerate(lossless.compiled.names[j] for j in mats.param)}
        reference = {"x00": ground[:, p["x00"]], "yaw00": ground[:, p["yaw00"]], "x3": force[:, names.index("x3")]}
        for a, o in enumerate(("x3", "pitch2", "yaw3")):
            for b, inp in enumerate(("x00", "yaw00", "x3")):
                ours, ref = H[k, a, b], reference[inp][names.index(o)]
                if (o == "yaw3") != (inp == "yaw00"):
                    # x/pitch and yaw do not couple in the symmetric quad: both are (near) zero;
                    # the dense reference carries rounding noise of ~1e-13
                    assert abs(ours) < 1e-12 and abs(ref) < 1e-12
                else:
                    assert ours == pytest.approx(ref, rel=1e-7), (fk, o, inp)


def test_linear_combinations_are_linear(quad):
    dyn = Dynamics(quad)
    f = np.logspace(-1, 1, 20)
    a, b = dyn.input("x00"), dyn.input("pitch00")
    combo = dyn.input("2*x00 - 0.5*pitch00")
    outs = [dyn.output("x3"), dyn.output("pitch3"), dyn.output("x3 - 0.2*pitch3")]
    H = dyn.transfer([a, b, combo], outs, f)
    assert np.allclose(H[:, :, 2], 2 * H[:, :, 0] - 0.5 * H[:, :, 1], rtol=1e-9)
    assert np.allclose(H[:, 2, :], H[:, 0, :] - 0.2 * H[:, 1, :], rtol=1e-9)
    assert combo.unit == "m|rad" and outs[0].unit == "m" and outs[1].unit == "rad"


def test_actuator_between_support_and_body_is_a_force_on_the_body():
    sus = model(pendulum_yaml(torsion="false") + """
    actuators:
      - {name: coil, from: {body: "00"}, to: {body: 1}, direction: [1, 0, 0]}
    """)
    dyn = Dynamics(sus)
    f = np.logspace(-1, 1, 30)
    H = dyn.transfer([dyn.input("coil"), dyn.input("x1")], [dyn.output("x1")], f)
    assert np.allclose(H[:, 0, 0], H[:, 0, 1], rtol=1e-12)


def test_bad_expressions_and_frequencies(quad):
    dyn = Dynamics(quad)
    with pytest.raises(UsageError, match=r"unknown coordinate 'x9'.*valid: .*x3"):
        dyn.output("x9")
    with pytest.raises(UsageError, match="not a linear expression"):
        dyn.output("x3*x2")
    with pytest.raises(UsageError, match="mixes support coordinates"):
        dyn.input("x00 + x3")
    with pytest.raises(UsageError, match="fmin must be below fmax"):
        frequencies(10, 1, 100)
    with pytest.raises(UsageError, match="points must be positive"):
        frequencies(1, 10, 0)
    with pytest.raises(UsageError, match="fmin must be positive"):
        frequencies(0, 10, 10)
    # the library speaks of its own arguments, never of command-line flags
    for call in (lambda: frequencies(0, 10, 10), lambda: dyn.input("x9"), lambda: dyn.output("x9")):
        with pytest.raises(UsageError) as info:
            call()
        assert "--" not in str(info.value)


def test_force_inputs_have_one_name_everywhere(quad):
    """``F_x3`` and ``x3`` are the same force input; a combination of them adds up."""
    dyn = Dynamics(quad)
    f = np.array([0.5, 3.0])
    plain = dyn.transfer([dyn.input("x3")], [dyn.output("x3")], f)
    named = dyn.transfer([dyn.input("F_x3")], [dyn.output("x3")], f)
    assert np.array_equal(plain, named)
    both = dyn.transfer([dyn.input("F_x3 + 2*F_pitch3")], [dyn.output("x3")], f)
    parts = dyn.transfer([dyn.input("x3"), dyn.input("pitch3")], [dyn.output("x3")], f)
    assert np.allclose(both[:, 0, 0], parts[:, 0, 0] + 2 * parts[:, 0, 1], rtol=1e-12)
    with pytest.raises(UsageError, match="unknown coordinate"):
        dyn.input("F_x00")   # a support coordinate is a displacement input, not a force


def test_blocks_follow_the_symmetry():
    """The symmetric quad splits into x/pitch, y/z/roll (with the blade tips) and yaw blocks;
    1 mm of asymmetry in one fibre couples everything, and the block solve equals the full one."""
    import copy

    from sus_cli.api import Model

    from sus_cli.model.files import resolve_model_path
    from sus_cli.model.compiler import compile_model
    from sus_cli.model.files import read_yaml

    f = np.logspace(0, 2, 30)
    quad = Dynamics(sus_cli.load_model("quad"))
    names = [quad.names[i] for i in quad.solved]
    labels = quad.blocks(f)
    assert len(set(labels)) == 3
    assert {names[i] for i in np.nonzero(labels == labels[names.index("x3")])[0]} == \
        {f"{d}{b}" for d in ("x", "pitch") for b in "0123"}

    source = read_yaml(resolve_model_path("quad"))
    data = copy.deepcopy(source.data)
    fibre = next(w for w in data["wires"] if w["name"] == "fibre")
    fibre["copies"] = {"+x+y": {"to": {"at": ["sl + 0.001", "n5", "d4"]}}}
    source.data = data
    tilted = Dynamics(Model(compile_model(source)))
    assert len(set(tilted.blocks(f))) == 1
    H = tilted.transfer([tilted.input("x00")], [tilted.output("yaw3")], f)[:, 0, 0]
    A = tilted.dynamic_matrix(f)
    rhs = tilted.support_force(f, tilted.input("x00").vector[tilted.param])
    full = np.linalg.solve(A, rhs[..., None])[..., 0] @ tilted.output("yaw3").vector[tilted.solved]
    assert np.allclose(H, full, rtol=1e-9)
    assert np.max(np.abs(H)) > 1e-6  # the asymmetry makes x00 drive yaw3


def test_reaction_force_on_the_support():
    """F_x00: the force of the suspension on the support. Static limit: a force on the optic
    reaches the support whole, and moving the support moves everything with it (no force);
    at every frequency it equals the state-space model's reaction output (a second method; both
    with massless wires, as the state space is)."""
    quad = sus_cli.load_model("quad", without=("violin",))
    dyn = Dynamics(quad)
    for part in dyn.mats.parts:
        part.loss = None
    low = np.array([1e-4])
    H = dyn.transfer([dyn.input("x3"), dyn.input("x00")], [dyn.output("F_x00")], low)
    assert H[0, 0, 0] == pytest.approx(1.0, rel=1e-6)
    assert abs(H[0, 0, 1]) < 1e-3 * abs(dyn.mats.K[dyn.param[0], dyn.param[0]])
    assert dyn.output("F_x00 - 2*F_pitch00").unit == "N|N·m"
    ss = quad.state_space(damping="none", reaction_forces=True)
    f = np.array([0.2, 0.7, 3.0, 20.0])
    G = ss.frequency_response(f)
    o = ss.outputs.index("F_x00")
    H = dyn.transfer([dyn.input("x00"), dyn.input("x3")], [dyn.output("F_x00")], f)
    ss_support = G[:, o, ss.inputs.index("x00")] + 2j * np.pi * f * G[:, o, ss.inputs.index("x00_dot")]
    assert np.allclose(H[:, 0, 0], ss_support, rtol=1e-7)
    assert np.allclose(H[:, 0, 1], G[:, o, ss.inputs.index("F_x3")], rtol=1e-7)
    with pytest.raises(UsageError, match="mixes coordinates and reaction forces"):
        dyn.output("x3 + F_x00")


def _dense_transfer(model, f, inp, out):
    """The support-to-output response by one dense solve of the full complex system (every
    part's loss assembled on its own, every wire's mass too; no blocks, no merged loss groups,
    no rounding filter)."""
    from sus_cli.analysis.violin import WireDynamics, massive_wires

    mats = model.equilibrium().matrices
    dyn = Dynamics(model)
    q, p = dyn.solved, mats.param
    w = 2 * np.pi * f
    A = mats.K[None] - w[:, None, None] ** 2 * mats.M[None] + 1j * w[:, None, None] * mats.G[None]
    A = A.astype(complex)
    for part in mats.parts:
        if part.loss is not None:
            A[:, part.idx[:, None], part.idx[None, :]] += 1j * part.phi(f)[:, None, None] * part.local[None]
    for wire, dk, dd in WireDynamics(massive_wires(model.compiled, model.equilibrium())).increments(f):
        local = dk + 1j * sum(wire.parts[j].phi(f)[:, None, None] * full for j, (full, _) in dd.items())
        A[:, wire.idx[:, None], wire.idx[None, :]] += wire.jacobian.T @ local @ wire.jacobian
    s = dyn.input(inp).vector[p]
    c = dyn.output(out).vector[q]
    rhs = -(A[:, q][:, :, p] @ s)
    return np.linalg.solve(A[:, q][:, :, q], rhs[..., None])[..., 0] @ c


@pytest.mark.parametrize("name, pairs", [
    ("quad", [("pitch00", "pitch0"), ("pitch00", "x3"), ("x00", "x3"), ("yaw00", "yaw3"), ("z00", "z3")]),
    ("tests/data/kagra_typebp_pr3.json", [("pitchg", "pitchIR"), ("xg", "xTM"), ("yawg", "yawTM"), ("rollg", "rollIR")]),
])
def test_support_responses_equal_a_dense_solve_up_to_high_frequency(name, pairs):
    """The block solve and its rounding filter keep every real support coupling at every
    frequency (a filter scaled by ω² once dropped pitch00 → pitch0 of the quad above 6.8 Hz)."""
    model = sus_cli.load_model(name)
    f = np.logspace(-1, 2, 40)
    dyn = Dynamics(model)
    for inp, out in pairs:
        exact = _dense_transfer(model, f, inp, out)
        fast = dyn.transfer([dyn.input(inp)], [dyn.output(out)], f)[:, 0, 0]
        assert np.all(np.abs(exact) > 0)
        assert np.max(np.abs(fast / exact - 1)) < 1e-8, (inp, out)
