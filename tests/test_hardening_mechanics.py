"""Hardening of the physics core: wires that would push, zero modes on their own scale,
stiff models and bounded equilibrium searches, and a small seeded fuzz."""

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
