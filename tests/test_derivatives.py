"""Exact derivatives against finite differences, and the structure of the matrices."""

import numpy as np
import pytest
import scipy.linalg

from helpers import model
from sus_cli.mechanics import jet
from sus_cli.mechanics.elements import Gravity, Spring
from sus_cli.mechanics.wire import Wire
from sus_cli.mechanics.kinematics import (ORDER_LIGO, ORDER_VIRGO, BodyFrame, Context, FloatFrame, OffsetFrame,
                                angular_velocity_jacobian, euler_angles, rotation, rotation_derivatives)

rng = np.random.default_rng(20261213)


def fd_check(term, x, order=ORDER_LIGO, h=1e-6):
    """Central differences of the exact gradient against the exact Hessian, and of the energy
    against the exact gradient."""
    idx = list(term.deps)
    e = term.energy(Context(x, idx, order))
    n = len(idx)
    hess_fd = np.zeros((n, n))
    grad_fd = np.zeros(n)
    for k, g in enumerate(idx):
        xp, xm = x.copy(), x.copy()
        xp[g] += h
        xm[g] -= h
        ep, em = term.energy(Context(xp, idx, order)), term.energy(Context(xm, idx, order))
        hess_fd[:, k] = (ep.grad - em.grad) / (2 * h)
        grad_fd[k] = (ep.val - em.val) / (2 * h)
    scale_h = np.max(np.abs(e.hess)) + 1e-30
    scale_g = np.max(np.abs(e.grad)) + 1e-30
    assert np.max(np.abs(hess_fd - e.hess)) / scale_h < 1e-6
    assert np.max(np.abs(grad_fd - e.grad)) / scale_g < 1e-6
    assert np.allclose(e.hess, e.hess.T, rtol=0, atol=1e-12 * scale_h)


def frames(order):
    body1 = BodyFrame("1", range(0, 6))
    body2 = BodyFrame("2", range(6, 12))
    tip = FloatFrame("tip", body1, [0.01, 0.2, -0.02], {2: 12, 3: 13})   # z and yaw free
    x = np.r_[0.01, -0.02, -0.3, 0.1, -0.05, 0.07,  0.02, 0.01, -0.8, -0.03, 0.04, 0.2,  0.003, 0.02]
    return body1, body2, tip, x


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_wire_hessian_matches_finite_differences(order):
    b1, b2, tip, x = frames(order)
    wire = Wire("w", tip, np.array([0.003, 0, 0]), b2, np.array([0.01, 0.05, 0.02]),
                       2e11, 1e-7, 0.45, 8e10, 1e-14, 1e-14, True)
    fd_check(wire, x, order)


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_spring_hessian_matches_finite_differences(order):
    b1, b2, tip, x = frames(order)
    a = OffsetFrame("a", b1, [0.1, 0, -0.2], rotation([0.2, -0.1, 0.3], order))
    K = rng.normal(size=(6, 6))
    K = K @ K.T * 100
    spring = Spring("s", a, b2, K, np.array([1.0, -2.0, 30.0, 0.5, -0.2, 0.1]))
    fd_check(spring, x, order)


def test_gravity_gradient_is_the_weight():
    b1, b2, tip, x = frames(ORDER_LIGO)
    grav = Gravity("g", b1, 3.0, np.array([0, 0, -9.81]))
    e = grav.energy(Context(x, grav.deps, ORDER_LIGO))
    assert np.allclose(e.grad, [0, 0, 3 * 9.81, 0, 0, 0])
    assert not e.hess.any()


def test_jet_elementary_functions():
    v = jet.Jet.variables([0.3, 0.7])
    a, b = v[0], v[1]
    expr = jet.sin(a) * jet.cos(b) + jet.sqrt(a * b + 1) / (b + 2) + jet.arctan2(a, b) + jet.arcsin(a) ** 3
    def f(p):
        x, y = p
        return np.sin(x) * np.cos(y) + np.sqrt(x * y + 1) / (y + 2) + np.arctan2(x, y) + np.arcsin(x) ** 3
    h = 1e-5
    p0 = np.array([0.3, 0.7])
    for i in range(2):
        for j in range(2):
            ei, ej = np.eye(2)[i] * h, np.eye(2)[j] * h
            fd = (f(p0 + ei + ej) - f(p0 + ei - ej) - f(p0 - ei + ej) + f(p0 - ei - ej)) / (4 * h * h)
            assert expr.hess[i, j] == pytest.approx(fd, rel=1e-5)
    assert expr.val == pytest.approx(f(p0))


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_rotation_derivatives_and_euler_round_trip(order):
    angles = np.array([0.4, -0.3, 0.25])
    rot, d1, d2 = rotation_derivatives(angles, order)
    assert np.allclose(rot @ rot.T, np.eye(3)) and np.linalg.det(rot) == pytest.approx(1)
    h = 1e-6
    for s in range(3):
        e = np.eye(3)[s] * h
        assert np.allclose((rotation(angles + e, order) - rotation(angles - e, order)) / (2 * h), d1[:, :, s], atol=1e-9)
    ctx = Context(np.r_[0, 0, 0, angles], range(6), order)
    _, r = BodyFrame("b", range(6)).pose(ctx)
    back = euler_angles(r, order)
    assert np.allclose([b.val for b in back], angles)
    assert np.allclose(np.array([b.grad for b in back]), np.eye(6)[3:], atol=1e-12)


def test_angular_velocity_matches_bartons_matrix():
    """Barton, "Suspension Dynamics Modeling for (TAMA and) LIGO and KAGRA", 'Kinetic energy': ω_body = [[-sP, 0, 1], [cP sR, cR, 0], [cP cR, -sR, 0]] (Ẏ, Ṗ, Ṙ)."""
    yaw, p, r = 0.3, -0.2, 0.5
    ctx = Context(np.r_[0, 0, 0, yaw, p, r], range(6), ORDER_LIGO)
    _, rot = BodyFrame("b", range(6)).pose(ctx)
    barton = np.array([[-np.sin(p), 0, 1], [np.cos(p) * np.sin(r), np.cos(r), 0], [np.cos(p) * np.cos(r), -np.sin(r), 0]])
    assert np.allclose(angular_velocity_jacobian(rot)[:, 3:], barton, atol=1e-14)


def test_matrices_symmetric_and_schur_matches_full_solve(quad):
    mats = quad.equilibrium().matrices
    for mat in (mats.K, mats.M):
        assert np.allclose(mat, mat.T, rtol=0, atol=1e-12 * np.abs(mat).max())
    keff, kvp_eff = mats.effective()
    # a static force on the vars: the floats relax. Solve the full vars+floats system instead.
    idx = np.r_[mats.var, mats.float]
    full = mats.K[np.ix_(idx, idx)]
    nv = mats.var.size
    force = rng.normal(size=nv)
    x_full = scipy.linalg.solve(full, np.r_[force, np.zeros(mats.float.size)])[:nv]
    assert np.allclose(scipy.linalg.solve(keff, force), x_full, rtol=1e-9, atol=0)
    # and a support displacement: K_vp(eff) s against the full solve
    s = rng.normal(size=mats.param.size) * 1e-3
    rhs = -mats.K[np.ix_(idx, mats.param)] @ s
    x_full = scipy.linalg.solve(full, rhs)[:nv]
    assert np.allclose(scipy.linalg.solve(keff, -kvp_eff @ s), x_full, rtol=1e-8, atol=1e-15)


def tilted_body(y=0.0):
    """One body hung by one wire from a point off its COM: it tilts at equilibrium."""
    return model(f"""
    name: tilted
    bodies:
      - {{id: 1, mass: 2.0, inertia: [0.1, 0.2, 0.3], position: [0, 0, -0.5]}}
    wires:
      - {{name: w, from: {{body: "00", at: [0, 0, 0]}}, to: {{body: 1, at: [0.03, {y}, 0.05]}},
         youngs_modulus: 2e11, radius: 1e-4, length: {{loaded: 0.45}}, torsion: false}}
    """)


def test_mass_matrix_of_a_tilted_body_uses_the_equilibrium_angles():
    m = tilted_body()
    eq = m.equilibrium()
    i = m.compiled.index
    pitch, roll = eq.x[i["pitch1"]], eq.x[i["roll1"]]
    assert abs(pitch) > 0.1  # the off-centre attachment tilts the body
    E = np.array([[-np.sin(pitch), 0, 1], [np.cos(pitch) * np.sin(roll), np.cos(roll), 0],
                  [np.cos(pitch) * np.cos(roll), -np.sin(roll), 0]])
    expected = E.T @ np.diag([0.1, 0.2, 0.3]) @ E
    M = eq.matrices.block(eq.matrices.M, "var", "var")
    assert np.allclose(M[3:, 3:], expected, rtol=1e-12)
    assert np.allclose(M[:3, :3], 2.0 * np.eye(3))


def test_body_fixed_mode_shapes_use_the_equilibrium_tilt():
    """At a tilted equilibrium a mode's Euler increments map to rotations about the body's
    own axes by Barton's matrix E(pitch, roll) ("Suspension Dynamics Modeling for (TAMA and) LIGO and KAGRA"; e2ni in Barton's Mathematica toolkit)."""
    from sus_cli.report.json import shape_dict

    m = tilted_body(y=0.01)
    eq = m.equilibrium()
    i = m.compiled.index
    p, r = eq.x[i["pitch1"]], eq.x[i["roll1"]]
    assert abs(p) > 0.1 and abs(r) > 0.05
    E = np.array([[-np.sin(p), 0, 1], [np.cos(p) * np.sin(r), np.cos(r), 0], [np.cos(p) * np.cos(r), -np.sin(r), 0]])
    for mode in m.modes():
        if mode.zero:
            continue
        euler = shape_dict(m, mode)["shape"]["1"]
        fixed = shape_dict(m, mode, body_fixed=True)["shape"]["1"]
        expected = E @ np.array([euler["yaw"], euler["pitch"], euler["roll"]])
        assert np.allclose([fixed["rx"], fixed["ry"], fixed["rz"]], expected, atol=1e-12)
        assert fixed["x"] == euler["x"]
