"""The variant path's second-order first step (``newton.ResidualCurvature``): a variant's first Newton
step from the nominal solution is completed by the nominal's second derivatives of the solver's
residual, and the point is evaluated once. The curvature is checked against the potential itself
(Taylor's theorem: the residual a step leaves, O(|s|³) apart); the solutions against
``load_model(..., overrides=…)`` solved from scratch; and a variant's result depends on the nominal
and the variant only, not on the variants solved before it."""

import numpy as np
import pytest

from sus_cli.api import load_model
from sus_cli.mechanics import newton
from sus_cli.mechanics.potential import Potential
from sus_cli.studies.variants import Variants, mode_set


@pytest.fixture
def counted(monkeypatch):
    """The evaluations of the quad's potential counted by kind (of the replaced terms: fewer than all 24)."""
    counts = []
    evaluate = Potential.evaluate

    def counting(self, x, hessian=True):
        counts.append(("full" if hessian else "gradients") if len(self.terms) == 24 else "replaced")
        return evaluate(self, x, hessian)

    monkeypatch.setattr(Potential, "evaluate", counting)
    return counts


@pytest.fixture(scope="module")
def quad():
    return Variants("quad")


def _free(model):
    return np.array([i for i, c in enumerate(model.coordinates) if c.kind in ("var", "float")])


def test_the_gradients_curvature_is_the_potentials_second_order_taylor_term(quad):
    # the plain Newton's residual (the gradient over the free coordinates) at the quad's solution:
    # g(x + t s) − g(x) − t H s against ½ t² ∂³V[s, s]; the difference is O(t³), so halving t cuts
    # the relative difference by ~2 (and a wrong factor or index order would leave it O(1))
    eq, model = quad.nominal_equilibrium, quad.nominal.compiled
    free = _free(model)
    curvature = newton.ResidualCurvature(eq.terms, eq.x, free, [], [], model.order)
    potential = Potential(eq.terms, eq.x.shape[0], model.order)
    base = potential.evaluate(eq.x)
    s = np.random.default_rng(3).normal(size=free.size) * 1e-3
    errors = []
    for t in (1.0, 0.5, 0.25):
        x = eq.x.copy()
        x[free] += t * s
        left = potential.evaluate(x).grad[free] - base.grad[free] - base.hess[np.ix_(free, free)] @ (t * s)
        right = curvature.half_second_order(t * s)
        errors.append(np.linalg.norm(left - right) / np.linalg.norm(right))
    assert errors[0] < 3e-2, errors
    assert errors[1] < 0.7 * errors[0] and errors[2] < 0.7 * errors[1], errors


def test_the_augmented_residuals_curvature_is_its_second_order_taylor_term(quad):
    # the loaded-length and flat-blade system of constrained_newton (unscaled rows: forces, lengths,
    # strains) over the free coordinates, the wires' unstretched lengths and the blades' flat preloads
    import copy

    eq, model = quad.nominal_equilibrium, quad.nominal.compiled
    free = _free(model)
    terms = [copy.copy(t) for t in eq.terms]
    for t in terms:
        if getattr(t, "flat_slots", ()):
            t.preload = np.array(t.preload, dtype=float)
    position = {id(t): k for k, t in enumerate(model.terms)}   # eq.terms are in the model's order
    loaded = [(terms[position[id(w.term)]], eq.lengths[w.name]) for w in model.wires if w.loaded_length is not None]
    flat = [(t, slot) for t in terms if getattr(t, "flat_slots", ()) for slot in t.flat_slots]
    assert len(loaded) == 14 and len(flat) == 6
    curvature = newton.ResidualCurvature(terms, eq.x, free, loaded, flat, model.order)
    potential = Potential(terms, eq.x.shape[0], model.order)
    base = (eq.x.copy(), [t.unstretched_length for t, _ in loaded], [s.preload[k] for s, k in flat])
    entries = (newton._free_entries([t for t, _ in loaded], free), newton._free_entries([s for s, _ in flat], free))

    def residual_and_jacobian(step):
        x = newton._set_unknowns(eq.x, free, loaded, flat, base, step)
        e = potential.evaluate(x)
        lengths, jac, deltas, djac = newton._lengths_and_strains(e, loaded, flat)
        residual = np.r_[e.grad[free], lengths - np.array([t for _, t in loaded]), deltas]
        return residual, newton._augmented_jacobian(e.hess, lengths, jac, djac, loaded, free, 1.0,
                                                    np.ones(len(loaded)), entries)

    n = free.size + len(loaded) + len(flat)
    r0, j0 = residual_and_jacobian(np.zeros(n))
    s = np.random.default_rng(4).normal(size=n) * np.r_[np.full(free.size, 1e-4), np.full(len(loaded), 1e-7),
                                                         np.full(len(flat), 1e-3)]
    errors = []
    for t in (1.0, 0.5, 0.25):
        left = residual_and_jacobian(t * s)[0] - r0 - j0 @ (t * s)
        right = curvature.half_second_order(t * s)
        errors.append(np.linalg.norm(left - right) / np.linalg.norm(right))
    newton._set_unknowns(eq.x, free, loaded, flat, base, np.zeros(n))
    assert errors[0] < 3e-2, errors
    assert errors[1] < 0.7 * errors[0] and errors[2] < 0.7 * errors[1], errors


def test_the_potentials_third_derivatives_are_symmetric(quad):
    # ∂³V/∂q_i∂q_j∂q_k is symmetric in all three indices; the forward differences of the Hessian
    # along each coordinate must give that to their truncation (~1e-7 relative)
    eq, model = quad.nominal_equilibrium, quad.nominal.compiled
    free = _free(model)
    n = free.size
    third = newton.ResidualCurvature(eq.terms, eq.x, free, [], [], model.order).second.reshape(n, n, n)
    scale = np.max(np.abs(third))
    for axes in ((1, 0, 2), (2, 1, 0), (0, 2, 1)):
        assert np.max(np.abs(third - third.transpose(axes))) < 1e-5 * scale


def test_a_one_parameter_variant_is_evaluated_once(quad, counted):
    for k in (1, 7, 30, 60):   # the test mass 1 to 60 g heavier, as bench_studies.py's variants
        m3 = 39.6 + 0.001 * k
        mode_set(quad.model({"m3": 39.6 + 0.0001}))   # the curvature built (by the first variant)
        counted.clear()
        found = mode_set(quad.model({"m3": m3})).frequencies
        assert counted == ["replaced", "full"], (k, counted)
        expected = load_model("quad", overrides={"m3": m3}).modes().frequencies
        assert np.max(np.abs(found - expected) / expected) < 1e-10


def test_without_it_the_first_step_is_a_gradient_only_trial_and_a_chord_step(counted):
    plain = Variants("quad", second_order=False)
    counted.clear()
    found = mode_set(plain.model({"m3": 39.61})).frequencies
    assert [c for c in counted if c != "replaced"] == ["gradients", "full"]
    assert not plain.nominal_equilibrium.curvature
    expected = load_model("quad", overrides={"m3": 39.61}).modes().frequencies
    assert np.max(np.abs(found - expected) / expected) < 1e-10


def test_a_wrong_curvature_costs_evaluations_not_accuracy(counted):
    spoilt = Variants("quad")
    mode_set(spoilt.model({"m3": 39.6001}))   # builds the curvature
    for kept in spoilt.nominal_equilibrium.curvature.values():
        kept.second *= 50   # fifty times the second derivatives
    counted.clear()
    found = mode_set(spoilt.model({"m3": 39.63})).frequencies
    assert counted.count("full") >= 2   # the predicted point did not converge (or did not decrease)
    expected = load_model("quad", overrides={"m3": 39.63}).modes().frequencies
    assert np.max(np.abs(found - expected) / expected) < 1e-10


ORDER_SCRIPT = """
import hashlib, json, sys
from sus_cli.studies.variants import Variants, mode_set
overrides = json.loads(sys.argv[1])
variants = Variants("quad", expected_variants=None if sys.argv[2] == "many" else 1)
found = {json.dumps(o): mode_set(variants.model(o)) for o in overrides}
print(json.dumps({k: hashlib.md5(m.frequencies.tobytes() + m.shapes.tobytes()).hexdigest()
                  for k, m in found.items()}))
"""


@pytest.mark.parametrize("second_order", ["many", "few"])
def test_a_variants_numbers_do_not_depend_on_what_its_process_solved_before(second_order):
    # each in a fresh process, as a study's workers are: the same variants in two orders give the
    # same bits, with and without the curvature (the minimum-norm solves of the quad's self-stress
    # are seeded by the nominal's null spaces, not by the first variant a process happens to solve)
    import json
    import subprocess
    import sys

    overrides = [{"m3": 39.62}, {"m3": 39.65}, {"l3": 0.6021}, {"m1": 22.1, "m3": 39.61}]
    runs = []
    for order in (overrides, overrides[::-1]):
        out = subprocess.run([sys.executable, "-c", ORDER_SCRIPT, json.dumps(order), second_order],
                             capture_output=True, text=True, check=True).stdout
        runs.append(json.loads(out.splitlines()[-1]))
    assert runs[0] == runs[1]


def test_a_variants_result_does_not_depend_on_the_variants_solved_before_it():
    # the studies' promise (bit-identical whatever the executor and the order of the samples): the
    # curvature comes from the nominal alone, so a variant solved first or after others is the same
    overrides = [{"m3": 39.62}, {"r3": 2.01e-4}, {"m3": 39.605, "l3": 0.6021}]
    forward, backward = Variants("quad"), Variants("quad")
    ahead = [mode_set(forward.model(o)) for o in overrides]
    behind = [mode_set(backward.model(o)) for o in reversed(overrides)][::-1]
    for a, b in zip(ahead, behind):
        assert np.array_equal(a.frequencies, b.frequencies)
        assert np.array_equal(a.shapes, b.shapes)


@pytest.mark.parametrize("copies", [
    {"UIM.+x+y": {"d0": 1.1e-3}},
    {"UIM.+x+y": {"d0": 1.05e-3}, "UIM.-x-y": {"d0": 0.93e-3}},
])
def test_a_variant_as_built_with_the_prediction_solves_as_without(quad, copies):
    # as built (the nominal's unstretched lengths and preloads held), the plain Newton solves the
    # variant; per-copy break-off heights tilt the body: a large, nonlinear first step
    predicted = mode_set(quad.model(copy_overrides=copies, as_built=True))
    plain = Variants("quad", second_order=False)
    expected = mode_set(plain.model(copy_overrides=copies, as_built=True))
    np.testing.assert_allclose(predicted.frequencies, expected.frequencies, rtol=1e-10, atol=0)


def test_the_curvature_is_built_only_where_it_pays(monkeypatch):
    # one full evaluation per unknown (50 on the quad) against about half of one saved per variant:
    # a study of fewer than CURVATURE_PAYS × 50 = 200 variants goes without, and so does a model
    # with more than MAX_CURVATURE_UNKNOWNS unknowns; the results stay those of load_model
    from sus_cli.mechanics import equilibrium

    for expected, built in ((199, False), (200, True), (None, True)):
        quad = Variants("quad", expected_variants=expected)
        found = mode_set(quad.model({"m3": 39.62})).frequencies
        assert bool(quad.nominal_equilibrium.curvature) is built, expected
        reference = load_model("quad", overrides={"m3": 39.62}).modes().frequencies
        assert np.max(np.abs(found - reference) / reference) < 1e-10
    monkeypatch.setattr(equilibrium, "MAX_CURVATURE_UNKNOWNS", 49)
    quad = Variants("quad")
    mode_set(quad.model({"m3": 39.62}))
    assert not quad.nominal_equilibrium.curvature


def test_a_studys_processes_decide_alike():
    # the study's size travels with its job to every worker: a sweep of 5 points builds no curvature
    # in this process nor in a worker's, and both give the same numbers
    from sus_cli.studies import executors
    from sus_cli.studies.study import Study, parse_vary, study_variants
    from sus_cli.studies.sweep import run_sweep

    study = Study("sweep", "quad", vary=(parse_vary("m3=39.6:39.7:5"),), what=("modes",))
    variants = study_variants(study)
    assert variants.expected_variants == 5
    jobs = []

    class Recording(executors.InProcess):
        def run(self, job, samples):
            jobs.append(job)
            executors._CACHE.clear()   # the job's own Variants, as a worker process builds it
            yield from super().run(job, samples)

    in_worker = run_sweep(study, variants, executor=Recording())
    assert jobs[0].expected_variants == 5
    assert not executors.variants_for(jobs[0]).nominal_equilibrium.curvature
    here = run_sweep(study, variants)
    assert not variants.nominal_equilibrium.curvature
    assert np.array_equal(in_worker.frequencies, here.frequencies)


def test_a_shallow_copy_is_copy_copys():
    import copy

    from sus_cli.mechanics.equilibrium import shallow_copy

    for term in load_model("quad-full").compiled.terms:
        mine, theirs = shallow_copy(term), copy.copy(term)
        assert type(mine) is type(theirs) and mine is not term
        assert vars(mine).keys() == vars(theirs).keys()
        assert all(vars(mine)[k] is vars(theirs)[k] for k in vars(theirs))

    class Own:
        def __copy__(self):
            return "its own"
    assert shallow_copy(Own()) == "its own"   # a class with its own protocol gets copy.copy
