"""The variant path's shortcuts keep its results: the first Newton step by difference from the
nominal model's last evaluation (``potential.Difference``), the stability check by a Cholesky
factorisation first, K_eff condensed once. Each against an independent computation: a full
evaluation of the same terms, ``load_model(..., overrides=…)`` compiled and solved from scratch,
the eigenvalues of K e = ω² M e."""

import types

import numpy as np
import pytest

import sus_cli.mechanics.equilibrium as equilibrium
from sus_cli.api import load_model
from sus_cli.errors import EquilibriumError
from sus_cli.mechanics.jet import Jet
from sus_cli.mechanics.kinematics import (ORDER_LIGO, ORDER_VIRGO, euler_angle_gradients, euler_angles,
                                         rotation_derivatives_batch)
from sus_cli.mechanics.linearise import Matrices
from sus_cli.mechanics.potential import Difference, Potential
from sus_cli.studies.variants import Variants, mode_set


@pytest.fixture(scope="module")
def quad():
    return Variants("quad")


def mixed_terms(quad, overrides):
    """The nominal model's solved terms with those a variant replaces swapped for the variant's solved
    ones, the positions swapped, and a point away from both equilibria."""
    nominal = quad.nominal_equilibrium
    variant = quad.model(overrides).equilibrium()
    changed = [k for k, (a, b) in enumerate(zip(variant.originals, nominal.originals)) if a is not b]
    terms = list(nominal.terms)
    for k in changed:
        terms[k] = variant.terms[k]
    x = nominal.x + 1e-4 * np.sin(np.arange(nominal.x.size))   # not an equilibrium: forces everywhere
    return nominal, terms, changed, x


@pytest.mark.parametrize("overrides, replaced", [({"m3": 41.0}, 1), ({"r3": 0.0003}, 4), ({"m3": 41.0, "r2": 3e-4}, 5)])
def test_an_evaluation_by_difference_is_a_full_evaluation(quad, overrides, replaced):
    nominal, terms, changed, x = mixed_terms(quad, overrides)
    assert len(changed) == replaced   # the test mass's weight; the fibres (r3 sets their stiffness); both
    n, order = x.size, quad.nominal.compiled.order
    reference = Potential(nominal.terms, n, order).evaluate(x)
    by_difference = Difference(reference, terms, changed)
    full = Potential(terms, n, order).evaluate(x)
    scale = np.abs(full.hess).max()
    assert by_difference.energy == pytest.approx(full.energy, rel=1e-13)
    np.testing.assert_allclose(by_difference.grad, full.grad, rtol=0, atol=1e-14 * np.abs(full.gabs).max())
    np.testing.assert_allclose(by_difference.hess, full.hess, rtol=0, atol=1e-14 * scale)
    np.testing.assert_allclose(by_difference.gabs, full.gabs, rtol=1e-13, atol=1e-14 * np.abs(full.gabs).max())
    np.testing.assert_allclose(by_difference.habs, full.habs, rtol=1e-13, atol=1e-14 * scale)
    # and it differs from the reference where it should: the test can fail
    assert np.abs(reference.grad - full.grad).max() > 1e-6 * np.abs(full.gabs).max()
    for w in quad.nominal.compiled.wires:
        term = terms[[id(t) for t in nominal.originals].index(id(w.term))]
        length, grad = by_difference.length_gradient(term)
        length_full, grad_full = full.length_gradient(term)
        assert length == length_full
        np.testing.assert_array_equal(grad, grad_full)
    flat = [t for t in terms if getattr(t, "flat_slots", ())]
    assert flat
    for spring in flat:
        for slot in spring.flat_slots:
            delta, grad = by_difference.spring_strain(spring, slot)
            delta_full, grad_full = full.spring_strain(spring, slot)
            assert delta == delta_full
            np.testing.assert_array_equal(grad, grad_full)


@pytest.mark.parametrize("overrides, by_difference", [
    ({"m3": 39.65}, True),      # a mass: the test mass's weight is replaced
    ({"r3": 0.000205}, True),   # the fibres' radius: their stiffness
    ({"d0": 0.0021}, False),    # a wire break-off: the layout, compiled in full
    ({"kb2": 2600.0}, False),   # a blade stiffness: compiled in full
    ({"m3": 120.0}, True),      # three times the test mass: several steps after the chord step
])
def test_the_variant_path_gives_the_modes_of_a_fresh_model(quad, overrides, by_difference, monkeypatch):
    made = []
    real = equilibrium.Difference
    monkeypatch.setattr(equilibrium, "Difference", lambda *a: made.append(1) or real(*a))
    variant = mode_set(quad.model(overrides))
    assert bool(made) is by_difference
    fresh = load_model("quad", overrides=overrides).modes().frequencies
    assert np.abs(fresh / mode_set(quad.nominal).frequencies - 1).max() > 1e-6   # the parameter moves the modes
    np.testing.assert_allclose(variant.frequencies, fresh, rtol=1e-10, atol=0)


def test_a_variant_equal_to_the_nominal_model_converges_where_it_starts(quad):
    same = quad.model({"m3": quad.parameters["m3"]}).equilibrium()   # no term replaced
    assert same.iterations == 0
    np.testing.assert_array_equal(same.x, quad.nominal_equilibrium.x)
    np.testing.assert_array_equal(same.matrices.K, quad.nominal_equilibrium.matrices.K)


def matrices(k, m):
    n = k.shape[0]
    return Matrices(K=np.array(k, float), loss_parts=[], M=np.array(m, float), G=np.zeros((n, n)),
                    var=np.arange(n), float=np.zeros(0, int), param=np.zeros(0, int))


@pytest.mark.parametrize("eigenvalues, stable", [
    ((4.0, 1.0, 9.0), True),          # positive definite: the Cholesky factorisation decides
    ((4.0, 0.0, 9.0), True),          # a free body: no stiffness, not unstable
    ((4.0, -1e-12, 9.0), True),       # rounding below the threshold of −1e-9 of the largest
    ((4.0, -1e-6, 9.0), False),       # a saddle
])
def test_the_stability_check_decides_as_the_eigenvalues(eigenvalues, stable):
    rotation = np.linalg.qr(np.arange(1.0, 10.0).reshape(3, 3) + np.eye(3))[0]
    mass = np.diag([2.0, 3.0, 5.0])
    root = np.sqrt(mass)
    k = root @ rotation @ np.diag(eigenvalues) @ rotation.T @ root   # K e = ω² M e has these ω²
    model = types.SimpleNamespace(file="m.yaml", names=["x", "y", "z"])
    mats = matrices(k, mass)
    if stable:
        equilibrium._check_stability(model, mats, [])
    else:
        with pytest.raises(EquilibriumError, match="unstable"):
            equilibrium._check_stability(model, mats, [])


def test_k_eff_is_condensed_once_and_each_caller_gets_its_own(quad):
    mats = quad.nominal_equilibrium.matrices
    first, coupling = mats.effective()
    first += 1.0   # a caller's own copy
    again, _ = mats.effective()
    kept = np.r_[mats.var, mats.param]
    direct = mats.K[np.ix_(kept, kept)] + mats.K[np.ix_(kept, mats.float)] @ mats.relaxation()
    np.testing.assert_array_equal(again, direct[:mats.var.size, :mats.var.size])
    np.testing.assert_array_equal(coupling, direct[:mats.var.size, mats.var.size:])


@pytest.mark.parametrize("name", ["quad", "triple", "toy", "quad-lite", "quad-full"])
def test_an_evaluation_without_hessians_has_the_full_evaluations_gradients(name):
    solved = load_model(name).equilibrium()
    potential = solved.evaluation.potential
    x = solved.x + 1e-4 * np.cos(np.arange(solved.x.size))
    full, light = potential.evaluate(x), potential.evaluate(x, hessian=False)
    assert light.hess is None and light.habs is None
    assert light.energy == full.energy
    np.testing.assert_array_equal(light.grad, full.grad)
    np.testing.assert_array_equal(light.gabs, full.gabs)
    for term in potential.terms:   # what the solvers read: wire lengths, spring strains
        if potential.wires is not None and id(term) in potential.wires.slot:
            assert light.length_gradient(term)[0] == full.length_gradient(term)[0]
            np.testing.assert_array_equal(light.length_gradient(term)[1], full.length_gradient(term)[1])
    if potential.springs is not None:
        np.testing.assert_array_equal(light.spring_state["delta"], full.spring_state["delta"])
        np.testing.assert_array_equal(light.spring_state["delta_grad"], full.spring_state["delta_grad"])


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_euler_angle_gradients_are_the_jets_first_derivatives(order):
    rng = np.random.default_rng(3)
    angles = rng.uniform(-0.4, 0.4, (5, 3))
    r, d1, _ = rotation_derivatives_batch(angles, order)
    grad = rng.standard_normal((5, 3, 4))            # a chain rule onto 4 other coordinates
    rot_grad = np.einsum("bijk,bkn->bijn", d1, grad)
    jets = euler_angles(Jet(r, rot_grad, np.zeros(rot_grad.shape + (4,))), order)
    for (value, gradient), jet in zip(euler_angle_gradients(r, rot_grad, order), jets):
        np.testing.assert_array_equal(value, jet.val)
        np.testing.assert_array_equal(gradient, jet.grad)
    # and they are the angles and their derivatives: the inverse of the rotation
    recovered = np.stack([v for v, _ in euler_angle_gradients(r, rot_grad, order)], axis=1)
    np.testing.assert_allclose(recovered, angles, rtol=0, atol=1e-14)
    for slot in range(3):
        np.testing.assert_allclose(euler_angle_gradients(r, rot_grad, order)[slot][1], grad[:, slot], atol=1e-13)


def test_a_chord_step_that_does_not_decrease_is_taken_again_on_the_iterates_own_hessian(monkeypatch):
    # the chord step (the second Newton step of a variant, on its start's Hessian, without the
    # second-order prediction) reversed, so that it cannot decrease the residual: the solver
    # evaluates its iterate in full and steps again
    import sus_cli.mechanics.newton as newton
    quad = Variants("quad", second_order=False)
    solver, seen, steps = newton.minimum_norm_solver, [], []   # the variant path's solve

    def reversing(matrix, structure):
        solve = solver(matrix, structure)
        return lambda rhs: steps.append(1) or (-1.0 if len(steps) == 2 else 1.0) * solve(rhs)

    monkeypatch.setattr(newton, "minimum_norm_solver", reversing)
    evaluation = newton.evaluation
    monkeypatch.setattr(newton, "evaluation", lambda p, x, budget=None, hessian=True:
                        seen.append((x.copy(), hessian)) or evaluation(p, x, budget, hessian))
    overrides = {"m3": 39.75}
    variant = mode_set(quad.model(overrides))
    light = [x for x, hessian in seen if not hessian]
    assert [hessian for _, hessian in seen][:3] == [False, True, True]   # the first trial, the chord trial, ...
    assert np.array_equal(seen[2][0], light[-1])                        # ... the iterate again, in full
    assert len(steps) >= 3
    fresh = load_model("quad", overrides=overrides).modes().frequencies
    np.testing.assert_allclose(variant.frequencies, fresh, rtol=1e-10, atol=0)


def test_terms_with_the_same_numbers_count_as_unchanged(quad):
    import copy

    solved = quad.nominal_equilibrium.terms
    wire = next(t for t in solved if type(t).__name__ == "Wire")
    spring = next(t for t in solved if getattr(t, "flat_slots", ()))
    same_wire = copy.copy(wire)
    same_wire.unstretched_length = float(np.float64(wire.unstretched_length))   # an equal number, another object
    assert equilibrium._same_numbers(same_wire, wire)
    longer = copy.copy(wire)
    longer.unstretched_length = wire.unstretched_length * (1 + 1e-15)
    assert not equilibrium._same_numbers(longer, wire)
    as_built = copy.copy(spring)
    as_built.preload, as_built.flat_slots = np.array(spring.preload), ()   # a design's preload, held
    assert equilibrium._same_numbers(as_built, spring)
    as_built.preload[0] += 1e-12
    assert not equilibrium._same_numbers(as_built, spring)
    moved = copy.copy(wire)
    moved.frame1 = wire.frame2   # another frame: not compared by value
    assert not equilibrium._same_numbers(moved, wire)
    assert not equilibrium._same_numbers(wire, spring)


@pytest.mark.parametrize("overrides, copies, replaced", [
    ({"m3": 39.65}, None, ["gravity 3"]),
    ({}, {"UIM.+x-y": {"d0": 0.0011}}, ["wire UIM.+x-y"]),   # a Monte Carlo sample's per-copy value
])
def test_a_variant_as_built_replaces_only_what_changed_and_gives_a_full_compilations_modes(
        quad, overrides, copies, replaced, monkeypatch):
    made = []
    real = equilibrium.Difference
    monkeypatch.setattr(equilibrium, "Difference",
                        lambda ref, terms, changed: made.append([terms[k].name for k in changed]) or
                        real(ref, terms, changed))
    built = mode_set(quad.model(overrides, copies, as_built=True))
    assert made == [replaced]
    quad.incremental = False   # compiled in full: new frames, no first step by difference
    try:
        full = mode_set(quad.model(overrides, copies, as_built=True))
    finally:
        quad.incremental = True
    assert made == [replaced]
    np.testing.assert_allclose(built.frequencies, full.frequencies, rtol=1e-10, atol=0)


def test_a_chord_step_of_the_plain_newton_that_does_not_decrease_is_taken_again(monkeypatch):
    # a variant as built has no loaded lengths or flat blades left to design: the plain Newton
    # solves it; its chord step (without the second-order prediction) reversed, as above
    import sus_cli.mechanics.newton as newton
    quad = Variants("quad", second_order=False)
    solve, seen, steps = newton._scaled_solve, [], []
    monkeypatch.setattr(newton, "_scaled_solve",
                        lambda h, g: steps.append(1) or (-1.0 if len(steps) == 2 else 1.0) * solve(h, g))
    evaluation = newton.evaluation
    monkeypatch.setattr(newton, "evaluation", lambda p, x, budget=None, hessian=True:
                        seen.append((x.copy(), hessian)) or evaluation(p, x, budget, hessian))
    overrides = {"m3": 39.75}
    variant = mode_set(quad.model(overrides, as_built=True))
    light = [x for x, hessian in seen if not hessian]
    assert [hessian for _, hessian in seen][:3] == [False, True, True]
    assert np.array_equal(seen[2][0], light[-1]) and len(steps) >= 3
    monkeypatch.undo()
    plain = mode_set(quad.model(overrides, as_built=True))
    np.testing.assert_allclose(variant.frequencies, plain.frequencies, rtol=1e-10, atol=0)
