"""The variant path's predicted Newton step (``newton.predicted_step``): a variant whose first step
points the way an earlier variant's did gets its whole step to the solution predicted, and is then
evaluated once. It is only a predictor: convergence is judged as without it, so the frequencies are
those of ``load_model(..., overrides=…)`` compiled and solved from scratch, whatever the prediction."""

import numpy as np
import pytest

from sus_cli.api import load_model
from sus_cli.mechanics import newton
from sus_cli.mechanics.potential import Potential
from sus_cli.studies.variants import Variants, mode_set


@pytest.fixture
def fresh(monkeypatch):
    """The evaluations of the potential counted by kind (of the replaced terms: fewer than all 24)."""
    counts = []
    evaluate = Potential.evaluate

    def counted(self, x, hessian=True):
        counts.append(("full" if hessian else "gradients") if len(self.terms) == 24 else "replaced")
        return evaluate(self, x, hessian)

    monkeypatch.setattr(Potential, "evaluate", counted)
    return counts


def test_the_prediction_is_alpha_squared_times_the_nearest_kept_correction():
    predictor = newton.StepPredictor()
    reference = np.array([1.0, -2.0, 0.5])
    predictor.keep(reference, 1.1 * reference + [0.0, 1e-3, 0.0], "s")        # α = 1
    predictor.keep(3 * reference, 3.3 * reference + [0.0, 9.5e-3, 0.0], "s")  # α = 3
    step = 2.5 * reference
    # nearest kept α is 3: correction (2.5/3)² × (0.3 s_ref + 9.5e-3 e₂)
    expected = step + (2.5 / 3) ** 2 * (0.3 * reference + np.array([0.0, 9.5e-3, 0.0]))
    np.testing.assert_allclose(predictor.predict(step, "s"), expected, rtol=1e-14)
    assert predictor.predict(step + [1e-5, 0.0, 0.0], "s") is None   # not parallel: no prediction
    assert predictor.predict(step, "another structure") is None


def test_a_one_parameter_study_is_evaluated_once_per_variant(fresh):
    quad = Variants("quad", predict_steps=True)
    evaluations = []
    for k in range(1, 11):   # the test mass 1 to 10 g heavier, as bench_studies.py's variants
        m3 = 39.6 + 0.001 * k
        fresh.clear()
        found = mode_set(quad.model({"m3": m3})).frequencies
        evaluations.append(list(fresh))
        expected = load_model("quad", overrides={"m3": m3}).modes().frequencies
        assert np.max(np.abs(found - expected) / expected) < 1e-10
    # the first variants learn (one evaluation without Hessians, one full); the later ones are predicted
    assert evaluations[0].count("gradients") == 1 and evaluations[0].count("full") == 1
    assert sum(e == ["replaced", "full"] for e in evaluations[3:]) >= 6, evaluations
    assert all("gradients" not in e for e in evaluations[3:]), evaluations


def test_a_wrong_prediction_costs_evaluations_not_accuracy(fresh):
    quad = Variants("quad", predict_steps=True)
    mode_set(quad.model({"m3": 39.603}))   # learns the correction of m3's direction
    for kept in quad.nominal_equilibrium.predictor.kept.values():
        kept[1][:] = [(a, 50 * c) for a, c in kept[1]]   # spoilt: fifty times the correction
    fresh.clear()
    found = mode_set(quad.model({"m3": 39.61})).frequencies
    assert fresh.count("full") >= 2   # the predicted point was evaluated and did not converge
    expected = load_model("quad", overrides={"m3": 39.61}).modes().frequencies
    assert np.max(np.abs(found - expected) / expected) < 1e-10


def test_another_parameter_gets_no_prediction(fresh):
    quad = Variants("quad", predict_steps=True)
    mode_set(quad.model({"m3": 39.603}))
    fresh.clear()
    found = mode_set(quad.model({"r3": 2.01e-4})).frequencies   # the fibres' radius: another first step
    assert fresh == ["replaced", "replaced", "gradients", "full"]   # the fibres, nominal and new
    expected = load_model("quad", overrides={"r3": 2.01e-4}).modes().frequencies
    assert np.max(np.abs(found - expected) / expected) < 1e-10


def test_without_it_the_variants_are_solved_as_before(fresh):
    quad = Variants("quad")   # the default: each result independent of the variants solved before
    for m3 in (39.603, 39.606, 39.61):
        fresh.clear()
        mode_set(quad.model({"m3": m3}))
        assert fresh.count("gradients") == 1 and fresh.count("full") == 1
    assert quad.nominal_equilibrium.predictor is None
