"""Large models: a 100-stage pendulum chain (benchmarks/chain.py) solves, with the tensions statics
gives, and the Newton step's linear solve (LU when well conditioned) is the minimum-norm one."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import sus_cli
from sus_cli.mechanics.equilibrium import work_budget
from sus_cli.mechanics.newton import MAX_WORK, minimum_norm_solve

G = 9.81
CHAIN = Path(__file__).resolve().parents[1] / "benchmarks" / "chain.py"


def chain_model(stages: int) -> str:
    spec = importlib.util.spec_from_file_location("chain", CHAIN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.chain_model(stages)


def test_hundred_stage_chain_carries_the_weights_below_each_wire():
    """Each of a stage's two wires carries half of the stages below it: (N − k + 1) m g / 2, and
    every loaded length (0.2 m) is met. (Before the chord's rounding floor entered the geometry
    tolerance, this chain never converged: 20 m down, a 0.2 m chord is only known to 1.4e-14.)"""
    n = 100
    m = sus_cli.loads_model(chain_model(n))
    eq = m.equilibrium()
    for k in range(1, n + 1):
        for side in ("+y", "-y"):
            name = f"w{k}.{side}"
            assert eq.tensions[name] == pytest.approx((n - k + 1) * 1.0 * G / 2, rel=1e-9), name
            assert eq.lengths[name] == pytest.approx(0.2, rel=1e-12), name


def test_regular_system_by_lu_equals_the_least_squares_solution(monkeypatch):
    rng = np.random.default_rng(7)
    a = rng.normal(size=(40, 40)) + 40 * np.eye(40)
    b = rng.normal(size=40)
    want = np.linalg.lstsq(a, b, rcond=None)[0]
    calls = []
    monkeypatch.setattr(scipy.linalg, "lstsq", lambda *args, **kw: calls.append(1))   # must not be needed
    got = minimum_norm_solve(a, b)
    assert not calls
    assert np.allclose(got, want, rtol=1e-12, atol=1e-14)


def test_singular_system_gets_the_minimum_norm_solution():
    """Four wires on one body leave a self-stress undetermined: of all solutions, the shortest."""
    rng = np.random.default_rng(8)
    u, _, vt = np.linalg.svd(rng.normal(size=(30, 30)))
    s = np.r_[np.logspace(0, -3, 27), 0.0, 0.0, 1e-19]
    a = u @ np.diag(s) @ vt
    b = a @ rng.normal(size=30) + 0.0
    got = minimum_norm_solve(a, b)
    want = vt[:27].T @ ((u[:, :27].T @ b) / s[:27])   # the pseudo-inverse without the null space
    assert np.allclose(got, want, rtol=1e-9, atol=1e-12)
    assert np.allclose(a @ got, b, atol=1e-12 * np.abs(b).max())


def test_a_large_model_gets_enough_evaluations():
    """The work bound is in term evaluations: a quad (24 terms) keeps its 4000, a 400-stage
    chain (1200 terms) gets 20 evaluations rather than 3."""
    assert work_budget(24) == MAX_WORK == 4000
    assert work_budget(1200) == 20 * 1200
