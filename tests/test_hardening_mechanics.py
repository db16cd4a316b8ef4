"""Hardening of the physics core: wires that would push, zero modes on their own scale,
stiff models and bounded equilibrium searches, and a small seeded fuzz."""

import re

import numpy as np
import pytest

import sus_cli
from helpers import STEEL, model, pendulum_yaml
from sus_cli.analysis.modes import normal_modes
from sus_cli.errors import EquilibriumError, SusError

G = 9.81


# --- 1. a wire cannot push ------------------------------------------------------------------

def pushed(l0, kz=1e5):
    """A 1 kg body held by a spring from the support, and a wire from a point 1 m below it.

    The spring sags by about m g / (kz + k_w); a wire of unstretched length 1 m would have to
    push the body up (its stretch energy ½ k (l − l0)² is symmetric).
    """
    return model(f"""
    name: pushed
    materials: {{steel: {STEEL}}}
    bodies:
      - {{id: 1, mass: 1.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -1]}}
    springs:
      - name: post
        from: {{body: "00", at: [0, 0, -1]}}
        to: {{body: 1}}
        stiffness: [1e3, 1e3, {kz}, 1e3, 1e3, 1e3]
    wires:
      - name: tie
        from: {{body: "00", at: [0, 0, -2]}}
        to: {{body: 1}}
        material: steel
        radius: 1e-4
        length: {{unstretched: {l0}}}
    """)


def test_wire_in_compression_is_an_error_naming_it():
    kw = 2.0e11 * np.pi * 1e-8 / 1.0
    expected = -kw * G / (1e5 + kw)      # the wire's "tension" if it could push: −0.580 N
    with pytest.raises(EquilibriumError) as err:
        pushed(1.0).equilibrium()
    message = str(err.value)
    assert "wire tie is slack/in compression" in message and "a wire cannot push" in message
    assert f"{expected:.3g} N" in message


def test_barely_tensioned_wire_is_fine():
    l0 = 1.0 - 1e-4
    kw = 2.0e11 * np.pi * 1e-8 / l0
    # body sag d (down): kz d = m g + k_w (1e-4 − d)
    d = (G + kw * 1e-4) / (1e5 + kw)
    tension = kw * (1e-4 - d)
    assert 0 < tension < 0.02
    eq = pushed(l0).equilibrium()
    assert eq.tensions["tie"] == pytest.approx(tension, rel=1e-6)


def test_two_wires_one_too_long_is_reported():
    """One body on two vertical wires through its centre of mass line: the longer one is slack."""
    m = model(f"""
    name: two
    materials: {{steel: {STEEL}}}
    bodies:
      - {{id: 1, mass: 1.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -1]}}
    wires:
      - {{name: short, from: {{body: "00"}}, to: {{body: 1}}, material: steel, radius: 1e-4,
          length: {{unstretched: 1.0}}, torsion: false}}
      - {{name: long, from: {{body: "00", at: [0, 0, -2]}}, to: {{body: 1}}, material: steel, radius: 1e-4,
          length: {{unstretched: 1.01}}, torsion: false}}
    """)
    with pytest.raises(EquilibriumError, match="wire long is slack/in compression"):
        m.equilibrium()


# --- 2. zero modes on the mode's own scale --------------------------------------------------

M1, M2, L1, L2 = 1e4, 1e-6, 0.5, 0.3


def chain():
    return model(f"""
    name: chain
    materials: {{steel: {STEEL}}}
    bodies:
      - {{id: 1, mass: {M1}, inertia: [100, 100, 100], position: [0, 0, -{L1}]}}
      - {{id: 2, mass: {M2}, inertia: [1e-12, 1e-12, 1e-12], position: [0, 0, -{L1 + L2}]}}
    wires:
      - {{name: upper, from: {{body: "00"}}, to: {{body: 1}}, material: steel, radius: 2e-3,
          length: {{loaded: {L1}}}, torsion: false}}
      - {{name: lower, from: {{body: 1}}, to: {{body: 2}}, material: steel, radius: 1e-3,
          length: {{loaded: {L2}}}, torsion: false}}
    """)


def two_stage_frequencies(m1, m2, l1, l2):
    """Closed form: the pendulum modes of two point masses on strings (T1 = (m1 + m2) g, T2 = m2 g)."""
    t1, t2 = (m1 + m2) * G, m2 * G
    k = np.array([[t1 / l1 + t2 / l2, -t2 / l2], [-t2 / l2, t2 / l2]])
    lam = np.linalg.eigvals(np.linalg.solve(np.diag([m1, m2]), k)).real
    return np.sqrt(np.sort(lam)) / (2 * np.pi)


def test_light_and_heavy_chain_keeps_its_pendulum_modes():
    """1e4 kg above 1e-6 kg: the light body's 2e5 Hz bounce made the 0.70 and 0.91 Hz pendulum
    modes "zero" (1e-10 × the largest eigenvalue); they are modes, at the closed form."""
    modes = chain().modes()
    expected = two_stage_frequencies(M1, M2, L1, L2)     # 0.704968 Hz, 0.910110 Hz
    pendulum = [m for m in modes if m.dominant(0.3)[0][0] in ("x1", "x2", "y1", "y2")]
    assert len(pendulum) == 4 and not any(m.zero for m in pendulum)
    for direction in "xy":
        f = sorted(m.frequency for m in pendulum if m.dominant(0.3)[0][0][0] == direction)
        assert f == pytest.approx(expected, rel=1e-5)
    # the wires hang every body at its centre of mass without torsion: yaw, pitch and roll
    # of both are free (their stiffness rows are exactly zero)
    zero = {m.dominant(0.3)[0][0] for m in modes if m.zero}
    assert zero == {"yaw1", "pitch1", "roll1", "yaw2", "pitch2", "roll2"}
    assert all(m.frequency > 0 for m in modes if not m.zero)


def test_mode_scale_not_the_largest_eigenvalue():
    """Two uncoupled oscillators 1e-12 apart in ω²: both are modes; only an exact zero is zero."""
    k = np.diag([1e12, 1e-3, 0.0])
    m = np.eye(3)
    modes = normal_modes(k, m, ["a", "b", "c"], magnitude=np.abs(k))
    assert [mode.zero for mode in modes] == [True, False, False]
    assert modes[1].frequency == pytest.approx(np.sqrt(1e-3) / (2 * np.pi))


def test_non_finite_or_indefinite_matrices_are_sus_errors():
    with pytest.raises(EquilibriumError, match="not finite"):
        normal_modes(np.array([[np.nan]]), np.eye(1), ["a"])
    with pytest.raises(EquilibriumError, match="positive definite"):
        normal_modes(np.eye(2), np.diag([1.0, -1.0]), ["a", "b"])


# --- 3. stiff models converge; failing searches are bounded and say where they stood -------

def on_spring(k, mass=1.0):
    return model(f"""
    name: stiff
    bodies:
      - {{id: 1, mass: {mass}, inertia: [0.01, 0.01, 0.01], position: [0, 0, -1]}}
    springs:
      - name: s
        from: {{body: "00", at: [0, 0, -1]}}
        to: {{body: 1}}
        stiffness: [{k}, {k}, {k}, {k}, {k}, {k}]
    """)


@pytest.mark.parametrize("k", [1e3, 1e9, 1e12])
def test_stiff_spring_sags_by_m_g_over_k(k):
    """A 1 kg body on a 1e12 N/m spring "did not converge" (its residual force is at the
    rounding floor 1e12 × ε × 1 m, above an absolute 1e-7 × weight); the sag is m g / k."""
    m = on_spring(k)
    eq = m.equilibrium()
    sag = -1.0 - eq.x[m.compiled.names.index("z1")]
    assert sag == pytest.approx(G / k, rel=1e-4)
    assert eq.iterations <= 3
    bounce = [mode for mode in m.modes() if mode.dominant(0.9)[0][0] == "z1"][0]
    assert bounce.frequency == pytest.approx(np.sqrt(k / 1.0) / (2 * np.pi), rel=1e-6)


def test_light_body_converges_on_its_own_force_scale():
    """The 1e-6 kg body of the chain: an absolute tolerance of 1e-11 × the 1e5 N weight is
    1e-6 N, ten times its own weight; each coordinate now converges on its own forces (down
    to the rounding of the 2e6 N/m wire's stretch at 0.8 m: 2e6 × ε × 0.8 m ≈ 4e-10 N)."""
    m = chain()
    eq = m.equilibrium()
    names = m.compiled.names
    assert abs(eq.residual[names.index("z2")]) <= 1e-3 * M2 * G
    assert eq.tensions["lower"] == pytest.approx(M2 * G, rel=1e-4)
    assert eq.tensions["upper"] == pytest.approx((M1 + M2) * G, rel=1e-9)


def counting_budget(monkeypatch):
    from sus_cli.mechanics import equilibrium

    made = []

    class Counting(equilibrium.Budget):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            made.append(self)

    monkeypatch.setattr(equilibrium, "Budget", Counting)
    return made


def test_hopeless_quad_gives_up_early_naming_coordinates(monkeypatch):
    """r3 = 1 m fibres (4e11 N/m each, 200 µm in quad.yaml) took 21–200 s before failing."""
    made = counting_budget(monkeypatch)
    m = sus_cli.load_model("quad", overrides={"r3": 1.0})
    try:
        m.equilibrium()
    except EquilibriumError as err:
        message = str(err)
        assert re.search(r"residual forces on z\d \(", message)
        assert "energy evaluations" in message
    from sus_cli.mechanics.newton import MAX_WORK

    budget = made[-1]
    assert budget.work <= MAX_WORK == 4000
    assert budget.evaluations <= MAX_WORK / len(m.compiled.terms) <= 200
    assert budget.iterations <= 200


def test_bundled_quad_needs_few_evaluations(monkeypatch):
    made = counting_budget(monkeypatch)
    sus_cli.load_model("quad").equilibrium()
    assert made[-1].evaluations <= 30


def test_evaluation_budget_is_enforced():
    from sus_cli.mechanics.equilibrium import solve_equilibrium

    compiled = sus_cli.load_model("quad").compiled
    work = 2 * len(compiled.terms)
    with pytest.raises(EquilibriumError, match=rf"within {work} term evaluations: residual forces on z"):
        solve_equilibrium(compiled, max_work=work)


def test_a_search_that_runs_out_names_the_design_conditions_it_did_not_meet():
    # quad-full with its blades a little stiffer and thinner: the forces reach rounding but three
    # blades' flat strains stay off (the step has no component along them) until the work runs out;
    # the error says which (it said only "stalled with every force within tolerance")
    with pytest.raises(EquilibriumError) as failed:
        sus_cli.load_model("quad-full", overrides={"fb1": 2.48 * 1.01, "si": 0.003 * 0.99}).equilibrium()
    text = str(failed.value)
    assert "stalled with every force within tolerance" in text
    found = re.search(r"design conditions not met: blade U\.-y's flat strain 0 = (\S+) \(m or rad\) at (\S+)× its "
                      r"tolerance", text)
    assert found, text
    strain, ratio = float(found.group(1)), float(found.group(2))
    assert 1e-12 < abs(strain) < 1e-10 and ratio == pytest.approx(abs(strain) / 1e-14, rel=1e-2)
    assert text.count("flat strain") <= 3 and "\n" not in text


# --- 4. seeded fuzz: every failure is a SusError ----------------------------------------------

def coupled(c):
    return model(f"""
    name: coupled
    materials: {{steel: {STEEL}}}
    bodies:
      - {{id: 1, mass: 1.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.5]}}
      - {{id: 2, mass: 1.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -1.0]}}
    wires:
      - {{name: a, from: {{body: "00"}}, to: {{body: 1}}, material: steel, radius: 2e-4, length: {{loaded: 0.5}}}}
      - {{name: b, from: {{body: 1}}, to: {{body: 2}}, material: steel, radius: 2e-4, length: {{loaded: 0.5}}}}
    inertial_couplings:
      - {{name: percussion, between: [1, 2], mass: {c}, direction: [0, 1, 0]}}
    """)


def test_inertial_coupling_too_large_is_named():
    assert len(coupled(0.5).modes()) == 12
    with pytest.raises(EquilibriumError, match="not positive definite.*inertial coupling.*percussion"):
        coupled(-3.0).equilibrium()


@pytest.mark.parametrize("seed", range(3))
def test_fuzz_pendulums_fail_only_with_sus_errors(seed):
    """Random masses, stiffnesses, lengths and attachment offsets over the pendulum helper:
    each model gives its modes or a SusError, never another exception, and never a NaN."""
    rng = np.random.default_rng(seed)
    for _ in range(12):
        length = float(10 ** rng.uniform(-3, 1))
        mass = float(10 ** rng.uniform(-6, 4))
        radius = float(10 ** rng.uniform(-6, -1.5))
        inertia = [float(v) for v in 10 ** rng.uniform(-12, 2, 3)]
        attach = [float(v) for v in rng.normal(0, 1, 3) * 10 ** rng.uniform(-4, -1) * (rng.random() < 0.6)]
        text = pendulum_yaml(length=length, mass=mass, radius=radius, torsion=rng.choice(["true", "false"]),
                             attach=attach, inertia=inertia)
        try:
            modes = model(text).modes()
        except SusError:
            continue
        assert all(np.isfinite(m.frequency) and m.frequency >= 0 for m in modes)
