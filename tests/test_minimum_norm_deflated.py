"""newton.minimum_norm_solve_deflated: the variant path's minimum-norm solve of singular Newton
systems by one LU on kept null spaces, checked against numpy's pseudo-inverse."""

import numpy as np
import pytest

from sus_cli.mechanics import newton


def singular(rng, n, rank):
    """A random n × n matrix of this rank, and a nearby one of the same rank (a variant's)."""
    a, b = rng.normal(size=(n, rank)), rng.normal(size=(rank, n))
    da, db = 1e-4 * rng.normal(size=a.shape), 1e-4 * rng.normal(size=b.shape)
    return a @ b, (a + da) @ (b + db)


@pytest.fixture(autouse=True)
def fresh_cache(monkeypatch):
    monkeypatch.setattr(newton, "_NULL_SPACES", {})


@pytest.mark.parametrize("rank", [49, 47])
def test_the_pseudo_inverse_solution_from_a_nearby_matrix_null_spaces(rank):
    rng = np.random.default_rng(rank)
    first, variant = singular(rng, 50, rank)
    rhs = rng.normal(size=50)   # not in the range: the least-squares part matters too
    structure = ("test", rank)
    np.testing.assert_allclose(newton.minimum_norm_solve_deflated(first, rhs, structure),
                               np.linalg.pinv(first, rcond=1e-13) @ rhs, rtol=0, atol=1e-9)
    # the next matrix of the structure: by the kept null spaces (no SVD), the same solution
    calls = []
    svd = np.linalg.svd
    try:
        np.linalg.svd = lambda *a, **k: calls.append(1) or svd(*a, **k)
        step = newton.minimum_norm_solve_deflated(variant, rhs, structure)
    finally:
        np.linalg.svd = svd
    assert calls == []
    expected = np.linalg.pinv(variant, rcond=1e-13) @ rhs
    assert np.max(np.abs(step - expected)) <= 1e-9 * np.max(np.abs(expected))
    # minimum norm: nothing along the variant's own null space
    _, s, vt = np.linalg.svd(variant)
    assert np.max(np.abs(vt[rank:] @ step)) <= 1e-10 * np.linalg.norm(step)


def test_another_rank_or_a_regular_matrix_falls_back_to_the_svd():
    rng = np.random.default_rng(3)
    first, _ = singular(rng, 20, 19)
    rhs = rng.normal(size=20)
    newton.minimum_norm_solve_deflated(first, rhs, "s")
    other, _ = singular(rng, 20, 18)   # one more self-stress: A is singular, the SVD decides
    np.testing.assert_allclose(newton.minimum_norm_solve_deflated(other, rhs, "s"),
                               np.linalg.pinv(other, rcond=1e-13) @ rhs, rtol=0, atol=1e-9)
    regular = rng.normal(size=(20, 20))   # not singular: the kept null space is not its own
    np.testing.assert_allclose(newton.minimum_norm_solve_deflated(regular, rhs, "s"),
                               np.linalg.solve(regular, rhs), rtol=1e-10)
    assert newton._NULL_SPACES[((20, 20), "s")] is None   # now kept as regular
