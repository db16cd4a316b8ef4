"""Normal modes against closed forms: each test compares with a formula derived by hand."""

import numpy as np
import pytest

from helpers import G, model, pendulum_yaml


def freqs_of(m):
    return np.array([mode.frequency for mode in m.modes()])


def mode_of(m, coordinate):
    """The mode whose shape is largest in ``coordinate``."""
    names = m.coordinates
    i = names.index(coordinate)
    return max(m.modes(), key=lambda mode: abs(mode.shape[i]))


def test_simple_pendulum_swing_bounce_and_torsion():
    L, mass, r, E, Gs = 1.0, 2.0, 2e-4, 2.0e11, 8.0e10
    m = model(pendulum_yaml(L, mass, r))
    eq = m.equilibrium()
    A = np.pi * r**2
    k = E * A / L
    T = mass * G
    assert eq.tensions["w"] == pytest.approx(T, rel=1e-12)
    length = L + T / k  # the wire stretches under the load
    assert eq.lengths["w"] == pytest.approx(length, rel=1e-12)
    f_swing = np.sqrt(G / length) / (2 * np.pi)
    f_bounce = np.sqrt(k / mass) / (2 * np.pi)
    J = np.pi * r**4 / 2
    f_yaw = np.sqrt((Gs * J + T * J / A) / L / 0.01) / (2 * np.pi)
    assert mode_of(m, "x1").frequency == pytest.approx(f_swing, rel=1e-9)
    assert mode_of(m, "y1").frequency == pytest.approx(f_swing, rel=1e-9)
    assert mode_of(m, "z1").frequency == pytest.approx(f_bounce, rel=1e-9)
    assert mode_of(m, "yaw1").frequency == pytest.approx(f_yaw, rel=1e-9)
    # wire at the COM: pitch and roll are free, reported as zero modes (not NaN)
    zero = [mode for mode in m.modes() if mode.zero]
    assert len(zero) == 2
    assert all(mode.frequency == 0.0 for mode in zero)


def test_double_pendulum():
    m1, m2, l1, l2 = 3.0, 1.5, 0.7, 0.4
    m = model(f"""
    name: double
    materials: {{steel: {{youngs_modulus: 2.0e14, shear_modulus: 8.0e10}}}}
    bodies:
      - {{id: 1, mass: {m1}, inertia: [0.01, 0.01, 0.01], position: [0, 0, -{l1}]}}
      - {{id: 2, mass: {m2}, inertia: [0.01, 0.01, 0.01], position: [0, 0, -{l1 + l2}]}}
    wires:
      - {{name: a, from: {{body: "00"}}, to: {{body: 1}}, material: steel, radius: 1e-3, length: {{loaded: {l1}}}, torsion: false}}
      - {{name: b, from: {{body: 1}}, to: {{body: 2}}, material: steel, radius: 1e-3, length: {{loaded: {l2}}}, torsion: false}}
    """)
    # x-plane: K = [[T1/l1 + T2/l2, -T2/l2], [-T2/l2, T2/l2]], M = diag(m1, m2)
    T1, T2 = (m1 + m2) * G, m2 * G
    a, b, c = T1 / l1 + T2 / l2, -T2 / l2, T2 / l2
    # det(K - w2 M) = 0:  m1 m2 w^4 - (a m2 + c m1) w^2 + (a c - b^2) = 0
    p, q, s = m1 * m2, -(a * m2 + c * m1), a * c - b * b
    w2 = np.array([(-q - np.sqrt(q * q - 4 * p * s)) / (2 * p), (-q + np.sqrt(q * q - 4 * p * s)) / (2 * p)])
    expected = np.sqrt(w2) / (2 * np.pi)
    names = m.coordinates
    xs = sorted(mode.frequency for mode in m.modes()
                if abs(mode.shape[names.index("x1")]) + abs(mode.shape[names.index("x2")]) > 0.5)
    assert np.allclose(xs, expected, rtol=1e-9)


@pytest.mark.parametrize("a, b", [(0.0, 0.05), (0.03, 0.05)])
def test_bifilar_and_quadrifilar_yaw(a, b):
    mass, Iz, L = 4.0, 0.02, 0.5
    mirror = "[x, y]" if a else "y"
    m = model(f"""
    name: filar
    materials: {{steel: {{youngs_modulus: 2.0e11}}}}
    bodies:
      - {{id: 1, mass: {mass}, inertia: [0.03, 0.03, {Iz}], position: [0, 0, -{L}]}}
    wires:
      - {{name: w, from: {{body: "00", at: [{a}, {b}, 0]}}, to: {{body: 1, at: [{a}, {b}, 0]}},
          material: steel, radius: 1e-4, length: {{loaded: {L}}}, torsion: false, mirror: {mirror}}}
    """)
    f_yaw = np.sqrt(mass * G * (a * a + b * b) / (Iz * L)) / (2 * np.pi)
    assert mode_of(m, "yaw1").frequency == pytest.approx(f_yaw, rel=1e-9)


def test_pitch_mode_with_break_off_distance():
    mass, Iy, L, d, b = 5.0, 0.04, 0.6, 0.004, 0.05
    m = model(f"""
    name: pitch
    materials: {{steel: {{youngs_modulus: 2.0e11}}}}
    bodies:
      - {{id: 1, mass: {mass}, inertia: [0.03, {Iy}, 0.03], position: [0, 0, -{L} - {d}]}}
    wires:
      - {{name: w, from: {{body: "00", at: [0, {b}, 0]}}, to: {{body: 1, at: [0, {b}, {d}]}},
          material: steel, radius: 2e-4, length: {{loaded: {L}}}, torsion: false, mirror: y}}
    """)
    # V = 1/2 (m g / L)(x + d θ)^2 + 1/2 m g d θ^2  →  K = m g [[1/L, d/L], [d/L, d²/L + d]]
    K = mass * G * np.array([[1 / L, d / L], [d / L, d * d / L + d]])
    M = np.diag([mass, Iy])
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    expected = np.sort(np.sqrt(w2) / (2 * np.pi))
    names = m.coordinates
    got = sorted(mode.frequency for mode in m.modes()
                 if abs(mode.shape[names.index("x1")]) + abs(mode.shape[names.index("pitch1")]) > 0.5)
    assert np.allclose(got, expected, rtol=1e-9)


def test_two_springs_in_series_through_a_float():
    mass, k1, k2 = 1.5, 400.0, 900.0
    m = model(f"""
    name: series
    parameters: {{m: {mass}, k1: {k1}, k2: {k2}, g: {G}}}
    gravity: g
    bodies:
      - {{id: B, mass: m, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.1]}}
    floats:
      - {{id: tip, on: "00", free: [z]}}
    springs:
      - name: upper
        from: {{body: "00"}}
        to: {{float: tip}}
        stiffness: [0, 0, k1, 0, 0, 0]
        preload: flat
      - name: lower
        from: {{float: tip}}
        to: {{body: B, at: [0, 0, 0.1]}}
        stiffness: [k2, k2, k2, 1, 1, 1]
        preload: [0, 0, m*g, 0, 0, 0]
    """)
    eq = m.equilibrium()
    # the flat upper spring carries the whole weight with its tip at nominal
    assert eq.preloads["spring upper"][2] == pytest.approx(mass * G, rel=1e-12)
    assert eq.x[m.compiled.index["ztip"]] == pytest.approx(0.0, abs=1e-12)
    f = np.sqrt(k1 * k2 / (k1 + k2) / mass) / (2 * np.pi)
    assert mode_of(m, "zB").frequency == pytest.approx(f, rel=1e-9)


def test_blade_in_series_with_a_wire():
    """Blade (float + vertical spring) in series with a stretchy wire: bounce k = kb kw/(kb + kw)."""
    mass, kb, L, r, E = 2.0, 800.0, 0.5, 5e-5, 2.0e11
    m = model(f"""
    name: blade
    bodies:
      - {{id: 1, mass: {mass}, inertia: [0.01, 0.01, 0.01], position: [0, 0, -{L}]}}
    blades:
      - {{name: b, on: "00", tip: [0, 0, 0], stiffness: {kb}}}
    wires:
      - {{name: w, from: {{blade: b}}, to: {{body: 1}}, youngs_modulus: {E}, radius: {r},
          length: {{loaded: {L}}}, torsion: false}}
    """)
    eq = m.equilibrium()
    assert eq.lengths["w"] == pytest.approx(L, rel=1e-12)        # loaded length met
    assert eq.x[m.compiled.index["zb"]] == pytest.approx(0, abs=1e-12)  # flat under load
    kw = E * np.pi * r**2 / eq.unstretched["w"]
    f = np.sqrt(kb * kw / (kb + kw) / mass) / (2 * np.pi)
    assert mode_of(m, "z1").frequency == pytest.approx(f, rel=1e-9)
