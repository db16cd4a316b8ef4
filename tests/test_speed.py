"""The closed forms behind the fast energy evaluation against the composed jets they replace,
and mode shapes of degenerate (mirrored) pairs fixed by the model, not by rounding."""

import numpy as np
import pytest

from sus_cli.analysis.modes import normal_modes
from sus_cli.mechanics import jet
from sus_cli.mechanics.kinematics import ORDER_LIGO, BodyFrame, Context, OffsetFrame, rotation

rng = np.random.default_rng(20261215)


def random_jet(shape, n):
    hess = rng.normal(size=shape + (n, n))
    return jet.Jet(rng.normal(size=shape), rng.normal(size=shape + (n,)), hess + np.swapaxes(hess, -1, -2))


def close(a, b):
    for u, v in ((a.val, b.val), (a.grad, b.grad), (a.hess, b.hess)):
        assert np.allclose(u, v, rtol=1e-12, atol=1e-12 * np.max(np.abs(v)))


def test_norm_dot_quotient_quadratic_match_the_composed_jets():
    d, e = random_jet((3,), 7), random_jet((3,), 7)
    close(jet.norm(d), jet.sqrt(d @ d))
    close(jet.dot(d, e), d @ e)
    a, b = d[0], e[1] + 5.0
    close(jet.quotient(a, b), a / b)
    delta = random_jet((6,), 7)
    k = rng.normal(size=(6, 6))
    f = rng.normal(size=6)
    close(jet.quadratic(delta, k, f), (delta @ (k @ delta)) * 0.5 - delta @ f)


def test_twist_vector_matches_the_composed_jets():
    b1, b2 = BodyFrame("1", range(6)), BodyFrame("2", range(6, 12))
    a = OffsetFrame("a", b1, [0.1, 0, -0.2], rotation([0.2, -0.1, 0.3]))
    x = rng.normal(size=12) * 0.3
    ctx = Context(x, range(12), ORDER_LIGO)
    _, r1 = a.pose(ctx)
    _, r2 = b2.pose(ctx)
    q = r2 @ r1.T
    composed = jet.stack([q[2, 1] - q[1, 2], q[0, 2] - q[2, 0], q[1, 0] - q[0, 1]], 12) * 0.5
    close(jet.twist_vector(r2, r1), composed)


@pytest.mark.parametrize("angle", [0.0, 0.3, 1.1])
def test_degenerate_pair_gets_one_basis_whatever_the_rounding(angle):
    # exactly degenerate: K and M of two identical uncoupled bodies, in rotated coordinates
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    k = rot @ np.diag([4.0, 4.0]) @ rot.T
    modes = normal_modes(k + np.array([[1e-15, 0], [0, 0]]), np.eye(2), ["a", "b"])
    shapes = np.array([m.shape for m in modes.modes])
    # the basis of the coordinates themselves (in either order: the order carries no meaning)
    shapes = shapes[np.argsort(np.argmax(np.abs(shapes), axis=1))]
    assert np.allclose(shapes, np.eye(2), atol=1e-9)


def ring(seed):
    """Three equal masses in a ring of equal springs (one connected block): ω² = 1 once and 4
    twice; K carries rounding-level noise (1e-15 relative) that differs with the seed."""
    k = np.array([[3.0, -1.0, -1.0], [-1.0, 3.0, -1.0], [-1.0, -1.0, 3.0]])
    noise = np.random.default_rng(seed).normal(size=(3, 3)) * 1e-15
    return k + noise + noise.T, np.eye(3)


def test_degenerate_shapes_do_not_depend_on_rounding():
    ref = normal_modes(*ring(0), ["a", "b", "c"])
    for seed in range(1, 6):
        k, m = ring(seed)
        other = normal_modes(k, m, ["a", "b", "c"])
        for a, b in zip(ref.modes, other.modes):
            assert abs(a.frequency - b.frequency) <= 1e-12 * a.frequency
            assert np.allclose(a.shape, b.shape, atol=1e-6)
            lam = (2 * np.pi * b.frequency) ** 2      # and each is still an eigenvector
            assert np.allclose(k @ b.shape, lam * m @ b.shape, atol=1e-12)
    # the first shape of the pair is the one largest on the first coordinate
    assert np.argmax(np.abs(ref.modes[1].shape)) == 0
