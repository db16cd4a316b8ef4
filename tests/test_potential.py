"""The batched potential (mechanics/potential.py) against the terms evaluated one by one.

The term-by-term sum (each term's own ``energy`` over its Context, the closed forms that
tests/test_speed.py checks against composed jets, and tests/test_derivatives.py against finite
differences) is the independent reference: the batch must give the same energy, gradient,
Hessian, |gradient| and |Hessian| sums, wire lengths and tensions, and loss parts, to 1e-12 of
each array's scale, at the equilibrium and away from it (tilted bodies, both rotation orders,
wires whose two ends share coordinates).
"""

import numpy as np
import pytest

import sus_cli
from sus_cli.mechanics.elements import Gravity, Spring, relative_pose
from sus_cli.mechanics.kinematics import (ORDER_LIGO, ORDER_VIRGO, BodyFrame, Context, FloatFrame, OffsetFrame,
                                          point_value, rotation, rotation_derivatives,
                                          rotation_derivatives_batch)
from sus_cli.mechanics.linearise import linearise
from sus_cli.mechanics.potential import Potential
from sus_cli.mechanics.wire import Wire

rng = np.random.default_rng(20261215)
MODELS = ["quad", "quad-full", "quad-lite", "triple", "toy"]


def term_by_term(terms, x, order):
    """The reference: every term's own exact derivatives, summed block by block."""
    n = x.shape[0]
    energy, grad, hess = 0.0, np.zeros(n), np.zeros((n, n))
    gabs, habs = np.zeros(n), np.zeros((n, n))
    shared = {}
    for t in terms:
        idx = list(t.deps)
        e = t.energy(Context(x, idx, order, shared))
        energy += float(e.val)
        grad[idx] += e.grad
        gabs[idx] += np.abs(e.grad)
        hess[np.ix_(idx, idx)] += e.hess
        habs[np.ix_(idx, idx)] += np.abs(e.hess)
    return energy, grad, hess, gabs, habs


def assert_close(a, b, what):
    scale = max(float(np.max(np.abs(b), initial=0.0)), 1e-300)
    err = float(np.max(np.abs(np.asarray(a) - np.asarray(b)), initial=0.0))
    assert err <= 1e-12 * scale, f"{what}: {err:.3g} of {scale:.3g}"


def compare(terms, x, order):
    batch = Potential(terms, x.shape[0], order).evaluate(x)
    ref = term_by_term(terms, x, order)
    assert batch.energy == pytest.approx(ref[0], rel=1e-12, abs=1e-12 * np.sum(np.abs(ref[3])))
    for got, want, what in zip((batch.grad, batch.hess, batch.gabs, batch.habs), ref[1:],
                               ("gradient", "Hessian", "|gradient|", "|Hessian|")):
        assert_close(got, want, what)
    for t in terms:
        ctx = Context(x, t.deps, order)
        assert_close(batch.term_hessian(t), t.energy(ctx).hess, f"{t.name} Hessian")
        if isinstance(t, Spring):
            delta = relative_pose(t.frame_a, t.frame_b, ctx)
            strains = [batch.spring_strain(t, slot) for slot in range(6)]
            # (m and rad: at a flat blade's equilibrium Δ is rounding, ~1e-17)
            assert np.allclose([v for v, _ in strains], delta.val, rtol=1e-12, atol=1e-15)
            assert_close(np.array([g for _, g in strains]), delta.grad, f"{t.name} strain gradient")
            assert_close(batch.elastic_parts(t)[0][1], t.elastic_parts(ctx)[0][1], f"{t.name} elastic")
        if isinstance(t, Wire):
            length, grad = batch.length_gradient(t)
            want_length, want_grad = t.length_gradient(ctx)
            assert length == pytest.approx(want_length, rel=1e-14)
            assert_close(grad, want_grad, f"{t.name} length gradient")
            assert batch.tension(t) == pytest.approx(t.tension(ctx), rel=1e-9, abs=1e-9 * t.stiffness * length)
            for (name, got), (name2, want) in zip(batch.elastic_parts(t), t.elastic_parts(ctx), strict=True):
                assert name == name2
                assert_close(got, want, f"{t.name} {name}")
            tension = abs(t.tension(ctx)) + 1.0   # bending parts exist for a positive tension
            for (name, got), (name2, want) in zip(batch.bending_parts(t, tension), t.bending_parts(ctx, tension),
                                                  strict=True):
                assert name == name2
                assert_close(got, want, f"{t.name} {name}")
    return batch


@pytest.mark.parametrize("name", MODELS)
def test_batched_potential_equals_the_terms_one_by_one(name):
    model = sus_cli.load_model(name)
    eq = model.equilibrium()
    order = model.compiled.order
    compare(eq.terms, eq.x, order)
    # away from the equilibrium: every body tilted and displaced (the rotations' second
    # derivatives and the twist's cross terms all matter here)
    x = eq.x.copy()
    free = np.r_[model.compiled.indices("var"), model.compiled.indices("float")]
    x[free] += rng.normal(size=free.size) * 0.02
    compare(eq.terms, x, order)


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_wires_whose_ends_share_coordinates(order):
    """An inverted-pendulum-like top shares its base's height, pitch and roll; a float with a
    free yaw hangs on the base; a body frame lists one coordinate twice (the generic path); a
    float slides on a tilted seat; springs (one not symmetric) join frames of one body."""
    base = BodyFrame("base", range(0, 6))
    top = BodyFrame("top", [6, 7, 2, 8, 4, 5])
    tip = FloatFrame("tip", OffsetFrame("root", base, [0.1, 0.0, 0.05], rotation([0.1, 0.2, -0.3], order)),
                     [0.02, 0.0, 0.0], {2: 9, 3: 10})
    odd = BodyFrame("odd", [11, 12, 13, 14, 15, 14])
    slider = FloatFrame("slider", OffsetFrame("seat", top, [0.0, 0.1, 0.0], rotation([0.3, -0.2, 0.1], order)),
                        [0.05, 0.0, 0.01], {1: 16, 2: 17})   # slides in y and z of a tilted seat
    tilted = OffsetFrame("tilted", top, [0.0, 0.03, -0.01], rotation([-0.2, 0.05, 0.1], order))
    x = rng.normal(size=18) * 0.1
    wires = [
        Wire("a", base, np.array([0.0, 0.02, 0.0]), top, np.array([0.01, 0.0, -0.2]), 2e11, 1e-7, 0.3,
             8e10, 1e-14, 2e-14, True, bending_ends=(1, 2), bending_moments=(1e-14, 2e-14)),
        Wire("b", tip, np.array([0.0, 0.0, -0.01]), tilted, np.array([0.0, 0.01, 0.0]), 2e11, 1e-7, 0.25,
             8e10, 1e-14, 2e-14, True, bending_ends=(2,), bending_moments=(1e-14, 1e-14),
             clamp2=np.array([0.0, 0.0, 1.0]), shift2=1e-3),
        Wire("c", odd, np.array([0.0, 0.0, 0.1]), tip, np.array([0.01, 0.0, 0.0]), 2e11, 1e-7, 0.4,
             8e10, 1e-14, 2e-14, False, fixed_stiffness=3e4),
        Wire("d", tilted, np.array([0.0, 0.0, 0.0]), base, np.array([0.0, -0.02, 0.0]), 2e11, 1e-7, 0.35,
             8e10, 1e-14, 2e-14, True, fixed_torsion_stiffness=0.02, bending_ends=(1,),
             bending_moments=(1e-14, 3e-14), width_axis=np.array([0.0, 1.0, 0.0])),
        Wire("e", slider, np.array([0.0, 0.0, -0.01]), base, np.array([0.0, 0.01, 0.0]), 2e11, 1e-7, 0.3,
             8e10, 1e-14, 2e-14, True, bending_ends=(1, 2), bending_moments=(1e-14, 2e-14)),
    ]
    stiffness = rng.normal(size=(6, 6))
    springs = [Spring("s1", OffsetFrame("root2", base, [0.1, 0.0, 0.05], rotation([0.1, 0.2, -0.3], order)), tip,
                      stiffness @ stiffness.T * 1e3, rng.normal(size=6)),
               Spring("s2", tilted, slider, rng.normal(size=(6, 6)) * 1e2, rng.normal(size=6), blade=True),
               Spring("s3", odd, base, np.diag([1e4, 2e4, 3e4, 5.0, 6.0, 7.0]), np.zeros(6))]
    weights = [Gravity("g3", slider, 0.2, np.array([0.0, 0.0, -9.81])),
               Gravity("g1", tilted, 2.0, np.array([0.0, 0.0, -9.81])),
               Gravity("g2", tip, 0.1, np.array([0.0, 0.0, -9.81]))]
    compare(wires + springs + weights, x, order)
    # the value-only positions (the compiler's nominal lengths) are those of the jets
    for frame in (base, top, tip, odd, slider, tilted):
        b = rng.normal(size=3) * 0.1
        want = frame.point(Context(x, frame.deps, order), b).val
        assert np.allclose(point_value(frame, x, order, b), want, rtol=0, atol=1e-15)


def test_linearisation_from_the_batch_equals_the_terms_one_by_one(quad):
    """K, the loss parts and the rounding magnitudes of the linearisation, against the same
    assembled from each term's own Hessian and parts."""
    eq = quad.equilibrium()
    compiled = quad.compiled
    mats = linearise(compiled, eq.x, eq.terms)
    _, _, hess, _, _ = term_by_term(eq.terms, eq.x, compiled.order)
    assert_close(mats.K, 0.5 * (hess + hess.T), "K")
    for part in mats.parts:
        term = next(t for t in eq.terms if t.name == part.element)
        ctx = Context(eq.x, term.deps, compiled.order)
        tension = term.tension(ctx)
        local = dict(term.elastic_parts(ctx) + term.bending_parts(ctx, tension))[part.part]
        assert_close(part.local, local, part.tag)
        assert list(part.idx) == list(term.deps)


@pytest.mark.parametrize("order", [ORDER_LIGO, ORDER_VIRGO])
def test_stacked_rotation_derivatives_are_the_single_ones(order):
    """The bodies' poses of a batch come from one stacked product: the same 13 products per body."""
    angles = rng.normal(size=(7, 3))
    r, d1, d2 = rotation_derivatives_batch(angles, order)
    for k in range(7):
        want = rotation_derivatives(angles[k], order)
        for got, ref in zip((r[k], d1[k], d2[k]), want):
            np.testing.assert_array_equal(got, ref)
