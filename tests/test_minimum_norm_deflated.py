"""newton.minimum_norm_solver: the variant path's minimum-norm solve of singular Newton systems by
one LU on the null spaces of a nearby matrix (the nominal's), checked against numpy's pseudo-inverse."""

import numpy as np
import pytest

from sus_cli.mechanics import newton


def singular(rng, n, rank):
    """A random n × n matrix of this rank, and a nearby one of the same rank (a variant's)."""
    a, b = rng.normal(size=(n, rank)), rng.normal(size=(rank, n))
    da, db = 1e-4 * rng.normal(size=a.shape), 1e-4 * rng.normal(size=b.shape)
    return a @ b, (a + da) @ (b + db)


@pytest.mark.parametrize("rank", [49, 47])
def test_the_pseudo_inverse_solution_from_a_nearby_matrix_null_spaces(rank):
    rng = np.random.default_rng(rank)
    nominal, variant = singular(rng, 50, rank)
    rhs = rng.normal(size=50)   # not in the range: the least-squares part matters too
    null = newton.null_spaces(nominal)
    assert null[0].shape == null[1].shape == (50, 50 - rank)
    np.testing.assert_allclose(nominal @ null[0], 0, atol=1e-12 * np.abs(nominal).max())
    np.testing.assert_allclose(null[1].T @ nominal, 0, atol=1e-12 * np.abs(nominal).max())
    # the variant's matrix: by the nominal's null spaces (no SVD), the pseudo-inverse's solution
    calls = []
    svd = np.linalg.svd
    try:
        np.linalg.svd = lambda *a, **k: calls.append(1) or svd(*a, **k)
        solve = newton.minimum_norm_solver(variant, null)
        step, again = solve(rhs), solve(2 * rhs)   # one factorisation, any right-hand side
    finally:
        np.linalg.svd = svd
    assert calls == []
    expected = np.linalg.pinv(variant, rcond=1e-13) @ rhs
    assert np.max(np.abs(step - expected)) <= 1e-9 * np.max(np.abs(expected))
    np.testing.assert_allclose(again, 2 * step, rtol=1e-12, atol=1e-14 * np.abs(step).max())
    # minimum norm: nothing along the variant's own null space
    _, s, vt = np.linalg.svd(variant)
    assert np.max(np.abs(vt[rank:] @ step)) <= 1e-10 * np.linalg.norm(step)


def test_another_rank_or_a_regular_matrix_falls_back_to_the_svd():
    rng = np.random.default_rng(3)
    nominal, _ = singular(rng, 20, 19)
    null = newton.null_spaces(nominal)
    rhs = rng.normal(size=20)
    other, _ = singular(rng, 20, 18)   # one more self-stress: A is singular, the SVD decides
    np.testing.assert_allclose(newton.minimum_norm_solver(other, null)(rhs),
                               np.linalg.pinv(other, rcond=1e-13) @ rhs, rtol=0, atol=1e-9)
    regular = rng.normal(size=(20, 20))   # not singular: the nominal's null space is not its own
    np.testing.assert_allclose(newton.minimum_norm_solver(regular, null)(rhs), np.linalg.solve(regular, rhs),
                               rtol=1e-10)
    assert newton.null_spaces(regular) is None
    np.testing.assert_allclose(newton.minimum_norm_solver(regular, None)(rhs), np.linalg.solve(regular, rhs),
                               rtol=1e-10)


def test_the_solution_depends_on_the_matrix_and_the_null_spaces_only():
    # what the studies' bit-identical results need: no state kept between solves
    rng = np.random.default_rng(5)
    nominal, variant = singular(rng, 30, 29)
    _, other = singular(rng, 30, 29)
    null = newton.null_spaces(nominal)
    rhs = rng.normal(size=30)
    first = newton.minimum_norm_solver(variant, null)(rhs)
    newton.minimum_norm_solver(other, newton.null_spaces(other))(rhs)   # something else solved between
    assert np.array_equal(newton.minimum_norm_solver(variant, null)(rhs), first)
