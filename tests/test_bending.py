"""Wire bending: clamp ends with computed flexure points, and ribbons' two bending stiffnesses."""

import numpy as np
import pytest

from helpers import G, model


def clamped(clamp_top="[0, 0, -1]", length=0.5, radius=3e-4, mass=1.0):
    return model(f"""
    name: clamped pendulum
    materials:
      steel: {{youngs_modulus: 2.0e11, loss_angle: 1e-3}}
    bodies:
      - {{id: 1, mass: {mass}, inertia: [1e-3, 1e-3, 1e-3], position: [0, 0, -{length}]}}
    wires:
      - name: w
        from: {{body: "00", clamp: {clamp_top}}}
        to: {{body: 1}}
        material: steel
        radius: {radius}
        length: {{loaded: {length}}}
        torsion: false
        bending: from
        loss: {{bending: {{structural: true}}}}
    """)


def test_clamp_moves_the_flexure_point_by_the_bending_length():
    L, r, m = 0.5, 3e-4, 1.0
    sus = clamped(length=L, radius=r, mass=m)
    eq = sus.equilibrium()
    a = np.sqrt(2.0e11 * np.pi * r**4 / 4 / (m * G))
    assert a == pytest.approx(sus.equilibrium().terms[-1].shift1, rel=1e-9)
    # the wire is L long between clamp and mass point, its straight part L - a
    assert eq.lengths["w"] == pytest.approx(L - a, rel=1e-9)
    # the pendulum swings about the flexure point: f = sqrt(g/(L - a))/2π
    x = max(sus.modes(), key=lambda o: abs(o.shape[sus.coordinates.index("x1")]))
    assert x.frequency == pytest.approx(np.sqrt(G / (L - a)) / (2 * np.pi), rel=1e-9)
    # and the bending loss is the pendulum's diluted loss φ a / (2 (L - a))
    assert x.q == pytest.approx(2 * (L - a) / (1e-3 * a), rel=1e-3)


def test_a_tilted_clamp_leaves_a_static_bend():
    """A clamp pointing 0.1 rad off the vertical: the equilibrium is the same hanging pendulum,
    the flexure point sits a along the clamp, the static bend's prestress is lossless."""
    sus = clamped(clamp_top="[0.1, 0, -1]")
    eq = sus.equilibrium()
    a = sus.equilibrium().terms[-1].shift1
    c = np.array([0.1, 0, -1]) / np.linalg.norm([0.1, 0, -1])
    # the mass hangs below the flexure point a·c
    assert eq.x[sus.compiled.index["x1"]] == pytest.approx(a * c[0], rel=1e-6)
    assert all(m.q is None or m.q > 0 for m in sus.modes())


def test_ribbon_has_two_bending_stiffnesses():
    """A ribbon with its width along x: swinging in x bends it about its stiff axis (t w³/12),
    swinging in y about its soft axis (w t³/12). Q ∝ 1/√(T E I): Q_y / Q_x = w / t."""
    w, t = 2e-3, 2e-4
    sus = model(f"""
    name: ribbon pendulum
    materials:
      silica: {{youngs_modulus: 7e10, shear_modulus: 3e10, loss_angle: 1e-6}}
    bodies:
      - {{id: 1, mass: 1.0, inertia: [1e-3, 1e-3, 1e-3], position: [0, 0, -0.5]}}
    wires:
      - name: r
        from: {{body: "00"}}
        to: {{body: 1}}
        material: silica
        ribbon: {{width: {w}, thickness: {t}, width_axis: [1, 0, 0]}}
        length: {{loaded: 0.5}}
        bending: from
        loss: {{bending: {{structural: true}}}}
    """)
    names = sus.coordinates
    qx = max(sus.modes(), key=lambda o: abs(o.shape[names.index("x1")])).q
    qy = max(sus.modes(), key=lambda o: abs(o.shape[names.index("y1")])).q
    assert qy / qx == pytest.approx(w / t, rel=1e-3)
