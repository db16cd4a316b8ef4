"""What the batched potential reuses or leaves out to be fast, against what it replaces.

Each shortcut of mechanics/potential.py is checked against an independent evaluation: the
terms one by one (each term's own closed-form ``energy`` over its Context), a potential built
afresh, or the full path the shortcut skips; and each test first makes sure the shortcut is taken:

* springs without angular stiffness or preload (flat blades) leave out their angles' energy
  terms, and work out the angles themselves only when read;
* a potential on the same frames as an earlier one reuses its layout and its batches' frame
  arrays, one on other frames (other attachment offsets, the same bodies) builds its own;
* a Difference's (and Evaluation.subset's) poses are taken from the reference evaluation;
* a wire's numbers are read in one call (Wire.batch_numbers), equal to its properties;
* the batched wires' lengths and gradients are read at once (wire_lengths), as term by term.
"""

import copy

import numpy as np
import pytest

import sus_cli
from sus_cli.mechanics import potential as potential_module
from sus_cli.mechanics.elements import Spring
from sus_cli.mechanics.kinematics import (ORDER_LIGO, ORDER_VIRGO, BodyFrame, Context, OffsetFrame, rotation,
                                          rotation_derivatives, rotation_derivatives_batch)
from sus_cli.mechanics.potential import Difference, Potential
from sus_cli.mechanics.wire import Wire

rng = np.random.default_rng(151220261)


def term_by_term(terms, x, order):
    """Energy, gradient and Hessian summed over the terms' own closed forms."""
    n = x.shape[0]
    energy, grad, hess = 0.0, np.zeros(n), np.zeros((n, n))
    for t in terms:
        idx = list(t.deps)
        e = t.energy(Context(x, idx, order))
        energy += float(e.val)
        grad[idx] += e.grad
        hess[np.ix_(idx, idx)] += e.hess
    return energy, grad, hess


def assert_close(a, b, what, rtol=1e-12):
    scale = max(float(np.max(np.abs(b))), 1e-300)
    err = float(np.max(np.abs(np.asarray(a) - np.asarray(b))))
    assert err <= rtol * scale, f"{what}: {err:.3g} of {scale:.3g}"


@pytest.fixture(scope="module")
def quad():
    model = sus_cli.load_model("quad")
    eq = model.equilibrium()
    return model, eq


def tilted(model, eq, scale=0.02):
    x = eq.x.copy()
    free = np.r_[model.compiled.indices("var"), model.compiled.indices("float")]
    x[free] += rng.normal(size=free.size) * scale
    return x


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_flat_springs_leave_out_their_angles_hessians(order, monkeypatch):
    """Springs between two tilted bodies (one on a rotated seat), stiff and preloaded in x, y, z
    only: their angles' forces are zeros, so are their Hessians' share of the energy's."""
    a, b = BodyFrame("a", range(6)), BodyFrame("b", range(6, 12))
    seat = OffsetFrame("seat", a, [0.1, 0.0, -0.05], rotation([0.2, -0.1, 0.3], order))
    x = rng.normal(size=12) * 0.1

    def springs(angular_stiffness=0.0, angular_preload=0.0):
        k = np.zeros((6, 6))
        k[:3, :3] = np.diag([1e3, 2e3, 3e3])
        k[4, 4] = angular_stiffness
        return [Spring("s1", seat, b, k, np.array([1.0, -2.0, 30.0, angular_preload, 0.0, 0.0])),
                Spring("s2", a, OffsetFrame("tip", b, [0.0, 0.02, 0.0]), 2 * k, np.array([0.0, 0.0, 10.0, 0, 0, 0]))]

    def no_angle_hessians(*args, **kwargs):
        raise AssertionError("the angles' Hessians were computed")

    flat = springs()
    angles_computed, gradients = [], potential_module.euler_angle_gradients
    with monkeypatch.context() as patch:
        patch.setattr(potential_module, "euler_angles", no_angle_hessians)
        patch.setattr(potential_module, "euler_angle_gradients",
                      lambda *a: angles_computed.append(1) or gradients(*a))
        got = Potential(flat, 12, order).evaluate(x)
        assert not angles_computed   # the energy needs none of the angles
        got.spring_strain(flat[0], 2)
        assert not angles_computed   # nor does a position (a flat blade's constraint reads z)
        got.spring_strain(flat[0], 4)
        assert angles_computed       # made when read
    want = term_by_term(flat, x, order)
    assert got.energy == pytest.approx(want[0], rel=1e-12)
    assert_close(got.grad, want[1], "gradient")
    assert_close(got.hess, want[2], "Hessian")
    # the angles' strains and their gradients are still there (the flat springs' constraints read them)
    for t in flat:
        delta = potential_module.relative_pose(t.frame_a, t.frame_b, Context(x, t.deps, order))
        strains = [got.spring_strain(t, slot) for slot in range(6)]
        assert np.allclose([v for v, _ in strains], delta.val, rtol=1e-12, atol=1e-15)
        assert_close(np.array([g for _, g in strains]), delta.grad, f"{t.name} strain gradient")
        assert np.any(delta.grad[3:])   # (the angles do move)

    # one angular stiffness or preload anywhere in the batch: every angle's Hessian is computed
    original = potential_module.euler_angles
    for angular in (springs(angular_stiffness=30.0), springs(angular_preload=0.5)):
        calls = []
        with monkeypatch.context() as patch:
            patch.setattr(potential_module, "euler_angles", lambda *a, **k: calls.append(1) or original(*a, **k))
            got = Potential(angular, 12, order).evaluate(x)
        assert calls
        want = term_by_term(angular, x, order)
        assert_close(got.hess, want[2], "Hessian with an angular stiffness or preload")
        assert not np.allclose(want[2], term_by_term(flat, x, order)[2])


def test_a_potential_on_the_same_frames_reuses_the_batches_and_on_other_frames_builds_its_own(quad):
    model, eq = quad
    order, n = model.compiled.order, eq.x.shape[0]
    first = Potential(eq.terms, n, order)
    again = Potential(list(eq.terms), n, order)
    assert again.table is first.table and again.wires.at1 is first.wires.at1
    x = tilted(model, eq)
    a, b = first.evaluate(x), again.evaluate(x)
    assert a.energy == b.energy
    np.testing.assert_array_equal(a.hess, b.hess)
    # copies of the wires on new clamp frames, 2 mm further out, on the same bodies: the same
    # structure (one layout), but the new offsets, not the kept ones
    moved = list(eq.terms)
    for k, t in enumerate(moved):
        if type(t) is Wire:
            w = moved[k] = copy.copy(t)
            w.frame1 = OffsetFrame("moved clamp", t.frame1, [0.002, 0.0, 0.0])
    other = Potential(moved, n, order)
    assert other.table is first.table and other.wires.at1 is not first.wires.at1
    got, want = other.evaluate(x), term_by_term(moved, x, order)
    assert got.energy == pytest.approx(want[0], rel=1e-12)
    assert_close(got.grad, want[1], "gradient")
    assert_close(got.hess, want[2], "Hessian")
    assert not np.allclose(got.grad, a.grad)
    # and the first frames again: their own arrays, not the moved ones
    np.testing.assert_array_equal(Potential(eq.terms, n, order).evaluate(x).hess, a.hess)


def no_poses(*args, **kwargs):
    raise AssertionError("poses computed")


def test_the_replaced_terms_poses_come_from_the_reference(quad, monkeypatch):
    model, eq = quad
    order, n = model.compiled.order, eq.x.shape[0]
    x = tilted(model, eq)
    reference = Potential(eq.terms, n, order).evaluate(x)
    # the upper blades and wires: a slider and two bodies, in another order than the reference's
    changed = [k for k, t in enumerate(eq.terms) if t.name in ("blade N.+y", "wire UIM.+x-y", "wire top.-y")]
    assert len(changed) == 3
    subset = [eq.terms[k] for k in changed]
    fresh = Potential(subset, n, order).evaluate(x)
    with monkeypatch.context() as patch:
        patch.setattr(potential_module.FrameTable, "poses", no_poses)
        potential = Potential(subset, n, order)
        potential.poses_from = reference
        taken = potential.evaluate(x)
        variant = [copy.copy(t) for t in eq.terms]
        variant[changed[1]].unstretched_length *= 1.001
        difference = Difference(reference, variant, changed)
    assert taken.energy == fresh.energy
    np.testing.assert_array_equal(taken.grad, fresh.grad)
    np.testing.assert_array_equal(taken.hess, fresh.hess)
    full = Potential(variant, n, order).evaluate(x)
    assert_close(difference.grad, full.grad, "Difference gradient", rtol=1e-11)
    assert_close(difference.hess, full.hess, "Difference Hessian", rtol=1e-11)
    # at another point the reference's poses are not used
    y = x + 1e-3
    np.testing.assert_array_equal(potential.evaluate(y).hess, Potential(subset, n, order).evaluate(y).hess)


def test_a_wires_batch_numbers_are_its_properties():
    a, b = BodyFrame("a", range(6)), BodyFrame("b", range(6, 12))
    wires = [Wire("plain", a, np.zeros(3), b, np.array([0.0, 0.0, 0.1]), 2e11, 1e-7, 0.3, 8e10, 1e-14, 2e-14),
             Wire("necks", a, np.zeros(3), b, np.zeros(3), 7e10, 1e-7, 0.6, 3e10, 1e-14, 2e-14,
                  neck_area=4e-7, neck_length=0.01, neck_torsion_constant=5e-14,
                  clamp1=np.array([0.0, 0.0, -1.0]), shift1=1e-3, clamp2=np.array([0.0, 0.0, 1.0]), shift2=2e-3),
             Wire("given", a, np.zeros(3), b, np.zeros(3), 2e11, 1e-7, 0.3, fixed_stiffness=3e4,
                  fixed_torsion_stiffness=0.02),
             Wire("no torsion", a, np.zeros(3), b, np.zeros(3), 2e11, 1e-7, 0.3, 8e10, 1e-14, 2e-14, torsion=False)]
    for w in wires:
        p1, p2, k, l0, kappa0, dkappa = w.batch_numbers()
        e1, e2 = w.ends()
        np.testing.assert_array_equal(p1, e1)
        np.testing.assert_array_equal(p2, e2)
        assert (k, l0) == (w.stiffness, w.unstretched_length)
        assert kappa0 == (w.torsion_stiffness if w.torsion else 0.0)
        assert dkappa == (w.stiffness * (w.polar_moment / w.area) / w.unstretched_length
                          if w.torsion and w.fixed_torsion_stiffness is None else 0.0)
    assert wires[1].batch_numbers()[0][2] == -1e-3 and wires[2].batch_numbers()[5] == 0.0


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_stacked_rotation_derivatives_for_an_order_given_as_lists(order):
    angles = rng.normal(size=(4, 3))
    r, d1, d2 = rotation_derivatives_batch(angles, [list(p) for p in order])
    for k in range(4):
        for got, want in zip((r[k], d1[k], d2[k]), rotation_derivatives(angles[k], order)):
            np.testing.assert_array_equal(got, want)
    assert np.allclose(r[0], rotation(angles[0], order))



@pytest.mark.parametrize("name", ["quad", "quad-full", "triple"])
def test_the_wires_lengths_at_once_are_those_term_by_term(name):
    model = sus_cli.load_model(name)
    eq = model.equilibrium()
    wires = [eq.solved(w.term) for w in model.compiled.wires]
    e = eq.evaluation
    lengths, gradients = e.wire_lengths(wires)
    for k, w in enumerate(wires):
        length, gradient = e.length_gradient(w)
        assert lengths[k] == length
        n = len(w.deps)
        assert np.array_equal(gradients[k, :n], gradient)
        # and both are the wire's own closed form at its context
        own_length, own_gradient = w.length_gradient(Context(eq.x, list(w.deps), model.compiled.order))
        np.testing.assert_allclose(length, own_length, rtol=1e-15)
        np.testing.assert_allclose(gradient, own_gradient, rtol=1e-12, atol=1e-15)
    # a term that is not a batched wire: no answer at once (the caller goes term by term)
    assert e.wire_lengths(wires + [eq.terms[0] if eq.terms[0] not in wires else eq.terms[-1]]) is None


def test_a_differences_wire_lengths_are_the_references_unless_a_wire_was_replaced():
    model = sus_cli.load_model("quad")
    eq = model.equilibrium()
    terms = list(eq.terms)
    weight = next(k for k, t in enumerate(terms) if type(t).__name__ == "Gravity")
    wire = next(k for k, t in enumerate(terms) if isinstance(t, Wire))
    wires = [t for t in terms if isinstance(t, Wire)]
    replaced = copy.copy(terms[weight])
    by_weight = Difference(eq.evaluation, terms[:weight] + [replaced] + terms[weight + 1:], [weight])
    lengths, gradients = by_weight.wire_lengths(wires)
    assert np.array_equal(lengths, eq.evaluation.wire_lengths(wires)[0])
    other = copy.copy(terms[wire])
    changed = terms[:wire] + [other] + terms[wire + 1:]
    by_wire = Difference(eq.evaluation, changed, [wire])
    assert by_wire.wire_lengths([t for t in changed if isinstance(t, Wire)]) is None
