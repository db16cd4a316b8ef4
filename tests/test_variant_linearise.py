"""The variant path after the equilibrium is found: the rounding scale a variant takes over from
its start (linearise's ``like``), the condensation's solve, the mass matrices and the modes' own
arithmetic, each checked against the route it replaces (written out here) or an independent one."""

import textwrap
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import sus_cli
from sus_cli.analysis.modes import DEGENERATE, ZERO_MODE_TOLERANCE, connected_groups, mode_arrays, quadratic_forms
from sus_cli.errors import EquilibriumError
from sus_cli.mechanics.kinematics import Context
from sus_cli.mechanics.linearise import ALIKE, linearise, rounding_basis, same_rounding_scale, solve_symmetric
from sus_cli.studies.variants import Variants, mode_set

ETMX = Path(__file__).parent / "data" / "sumcon" / "ETMX_wHL200707.m.gz"

# two bodies hung at their centres of mass without torsion: yaw, pitch and roll of both are free
CHAIN = """
name: chain
parameters: {m1: 1.0e4}
materials: {steel: {youngs_modulus: 2.0e11, shear_modulus: 8.0e10}}
bodies:
  - {id: 1, mass: m1, inertia: [100, 100, 100], position: [0, 0, -0.5]}
  - {id: 2, mass: 1.0e-6, inertia: [1e-12, 1e-12, 1e-12], position: [0, 0, -0.8]}
wires:
  - {name: upper, from: {body: "00"}, to: {body: 1}, material: steel, radius: 2e-3,
     length: {loaded: 0.5}, torsion: false}
  - {name: lower, from: {body: 1}, to: {body: 2}, material: steel, radius: 1e-3,
     length: {loaded: 0.3}, torsion: false}
"""
FREE = {"yaw1", "pitch1", "roll1", "yaw2", "pitch2", "roll2"}


def own_scale_modes(model):
    """The modes of a model's equilibrium with the rounding scale computed for it (no ``like``)."""
    eq = model.equilibrium()
    own = linearise(model.compiled, eq.x, eq.terms, eq.evaluation)
    keff, _ = eq.matrices.effective()
    names = [model.compiled.names[i] for i in eq.matrices.var]
    found = mode_arrays(keff, eq.matrices.block(eq.matrices.M, "var", "var"), names,
                        magnitude=own.block(own.magnitude, "var", "var"), held=eq.held)
    return own, found


def check_variant(variants, overrides, taken_over, rtol=1e-10):
    variant = variants.model(overrides)
    eq = variant.equilibrium()
    nominal = variants.nominal_equilibrium.matrices
    assert (eq.matrices.magnitude is nominal.magnitude) is taken_over
    ours = mode_set(variant)
    own, found = own_scale_modes(variant)
    # the scale taken over makes the decisions the variant's own scale makes, the same frequencies
    np.testing.assert_array_equal(ours.zero, found.zero)
    np.testing.assert_array_equal(ours.frequencies, found.frequencies)
    if taken_over:   # a real difference between the two scales, within the factor that allows it
        ratio = own.magnitude[own.magnitude > 0] / nominal.magnitude[own.magnitude > 0]
        assert not np.array_equal(own.magnitude, nominal.magnitude)
        assert 1 / ALIKE < ratio.min() and ratio.max() < ALIKE
    # the one-at-a-time path: the same zero modes, the frequencies to the equilibria's agreement
    alone = sus_cli.load_model(variants.path, overrides={**variants.overrides, **overrides}).modes()
    assert ours.zero.tolist() == [m.zero for m in alone.modes]
    assert np.allclose(ours.frequencies, alone.frequencies, rtol=rtol, atol=0)
    return ours, variant


def test_a_quad_variant_takes_over_the_nominal_rounding_scale():
    ours, _ = check_variant(Variants("quad"), {"m3": 39.63}, taken_over=True)
    assert not ours.zero.any() and ours.frequencies.min() > 0.3


def test_free_bodies_keep_their_zero_modes_with_the_scale_taken_over(tmp_path):
    path = tmp_path / "chain.yaml"
    path.write_text(textwrap.dedent(CHAIN))
    variants = Variants(str(path))
    # (a mass ratio of 1e10: the two paths' equilibria agree to the solver's tolerance, which shows
    # as ~1e-5 in the heavy body's bounce, on the variant path before this work too)
    ours, variant = check_variant(variants, {"m1": 1.0001e4}, taken_over=True, rtol=1e-4)
    names = variant.var_names
    free = {names[int(np.argmax(np.abs(ours.shapes[:, k])))] for k in np.flatnonzero(ours.zero)}
    assert free == FREE and ours.zero.sum() == 6
    # five times the mass: the upper wire's Hessian and the mass matrix change by more than ALIKE,
    # so the variant computes its own scale (and decides the same)
    ours, _ = check_variant(variants, {"m1": 5e4}, taken_over=False, rtol=1e-4)
    assert ours.zero.sum() == 6


def test_a_sumcon_variant_with_heat_links_and_dampers():
    variants = Variants(str(ETMX))
    mass = variants.parameters["m_TM"]
    # (its 0.2 mHz modes, ~1e-13 of the largest eigenvalue, show the equilibria's agreement as ~1e-8)
    check_variant(variants, {"m_TM": mass * 1.001}, taken_over=True, rtol=1e-7)


def test_same_rounding_scale_compares_row_maxima_within_the_factor():
    habs = np.array([[4.0, 1e-10], [1e-10, 2.0]])
    m, g = np.diag([1.0, 3.0]), np.zeros((2, 2))
    basis = rounding_basis(habs, m, g)
    np.testing.assert_array_equal(basis, [[4.0, 2.0], [1.0, 3.0], [0.0, 0.0]])
    magnitude = np.ones((2, 2))
    assert same_rounding_scale(basis, basis, magnitude)
    # small couplings count for nothing; twice a row's largest entry still serves, more does not
    assert same_rounding_scale(basis, rounding_basis(habs * [[1, 1e6], [1e6, 1]], m, g), magnitude)
    assert same_rounding_scale(basis, rounding_basis(habs * ALIKE, m, g), magnitude)
    assert not same_rounding_scale(basis, rounding_basis(habs * ALIKE * 1.01, m, g), magnitude)
    assert not same_rounding_scale(basis, rounding_basis(habs, m / 2.1, g), magnitude)
    assert not same_rounding_scale(basis, rounding_basis(habs, m, np.eye(2)), magnitude)   # a damper more
    assert not same_rounding_scale(basis, basis, None)
    assert not same_rounding_scale(None, basis, magnitude)
    assert not same_rounding_scale(basis[:, :1], basis, magnitude)


def test_solve_symmetric_is_scipys_solve_to_the_bit():
    rng = np.random.default_rng(7)
    for n in (1, 2, 6, 30, 70, 150):   # 150: above LAPACK's block size, the blocked ?sytrf
        for kind in ("indefinite", "definite", "diagonal"):
            a = rng.standard_normal((n, n))
            a = {"indefinite": a + a.T, "definite": a @ a.T + np.eye(n), "diagonal": np.diag(np.diag(a))}[kind]
            b = rng.standard_normal((n, 9))
            x = solve_symmetric(a, b)
            expected = scipy.linalg.solve(a, b, assume_a="sym")
            assert x.tobytes() == expected.tobytes() and x.flags.c_contiguous, (n, kind)
            assert np.allclose(a @ x, b, rtol=0, atol=1e-8 * np.abs(b).max() * np.linalg.cond(a))
    a = np.array([[2.0, 1j], [1j, 3.0]])   # complex symmetric (a K(f)): scipy's own
    b = np.ones((2, 1), complex)
    np.testing.assert_array_equal(solve_symmetric(a, b), scipy.linalg.solve(a, b, assume_a="sym"))
    with pytest.raises(np.linalg.LinAlgError):
        solve_symmetric(np.zeros((2, 2)), np.ones((2, 1)))
    with pytest.raises(ValueError):
        solve_symmetric(np.array([[1.0, np.nan], [np.nan, 1.0]]), np.ones((2, 1)))


def test_the_condensation_is_the_schur_complement():
    eq = sus_cli.load_model("quad").equilibrium()
    mats = eq.matrices
    k = mats.K
    v, f, p = mats.var, mats.float, mats.param
    kept = np.r_[v, p]
    # written out: K_rr − K_rf K_ff⁻¹ K_fr, by a Cholesky solve (K_ff is positive definite)
    expected = k[np.ix_(kept, kept)] - k[np.ix_(kept, f)] @ scipy.linalg.cho_solve(
        scipy.linalg.cho_factor(k[np.ix_(f, f)]), k[np.ix_(f, kept)])
    assert np.allclose(mats.condensed(), expected, rtol=0, atol=1e-12 * np.abs(k).max())
    np.testing.assert_array_equal(mats.block(k, "float", "var"), k[np.ix_(f, v)])
    np.testing.assert_array_equal(mats.kept, kept)


def test_a_bodys_mass_matrix_from_the_batch_is_the_jets_one():
    model = sus_cli.load_model("quad")
    eq = model.equilibrium()
    compiled, shared = model.compiled, eq.evaluation.shared
    for inertia in compiled.inertias:
        assert inertia.frame.index6 in shared   # the batched potential's derivatives: the fast route
        idx = list(inertia.deps)
        fast = inertia.local_matrix(Context(eq.x, idx, compiled.order, shared))
        jets = inertia.local_matrix(Context(eq.x, idx, compiled.order, {}))   # the pose's jets
        assert fast.tobytes() == jets.tobytes(), inertia.name
    # and the rigid body's closed form: m on the translations, the inertia tensor on the angles
    body = compiled.bodies[-1]
    inertia = next(i for i in compiled.inertias if i.frame is body.frame)
    local = inertia.local_matrix(Context(eq.x, list(inertia.deps), compiled.order, shared))
    np.testing.assert_allclose(np.diag(local)[:3], body.mass, rtol=1e-15)
    assert np.allclose(np.sort(np.linalg.eigvalsh(local[3:, 3:])), np.sort(np.linalg.eigvalsh(body.inertia)),
                       rtol=1e-6)


def old_mode_arrays(k_eff, mass, magnitude):
    """mode_arrays as it was before this work (no held bodies): scipy's eigh per coupled group,
    the degenerate runs found eigenvalue by eigenvalue, each column's np.linalg.norm."""
    n = k_eff.shape[0]
    labels = connected_groups((k_eff != 0) | (mass != 0))
    w, v, rounding = np.zeros(n), np.zeros((n, n)), np.zeros(n)
    col = 0
    for label in np.unique(labels):
        idx = np.where(labels == label)[0]
        wb, vb = scipy.linalg.eigh(k_eff[np.ix_(idx, idx)], mass[np.ix_(idx, idx)])
        w[col:col + idx.size] = wb
        v[np.ix_(idx, np.arange(col, col + idx.size))] = vb
        rounding[col:col + idx.size] = 16 * np.finfo(float).eps * np.max(np.abs(wb), initial=0.0)
        col += idx.size
    order = np.argsort(w, kind="stable")
    i = 0
    while i < order.size:
        j = i + 1
        while j < order.size and (w[order[j]] - w[order[j - 1]]
                                  <= DEGENERATE * max(rounding[order[j]], rounding[order[j - 1]])):
            j += 1
        if j - i > 1:
            cols = order[i:j]
            basis, out = v[:, cols], []
            while basis.shape[1]:
                rows = np.linalg.norm(basis, axis=1)
                pivot = int(np.argmax(rows >= 0.5 * rows.max()))
                c = basis[pivot] / rows[pivot]
                out.append(basis @ c)
                basis = basis @ np.linalg.svd(c[None, :])[2][1:].T
            fixed = np.array(out).T
            unit = v[:, cols] / np.linalg.norm(v[:, cols], axis=0)
            overlap = np.abs(unit.T @ (fixed / np.linalg.norm(fixed, axis=0)))
            same = np.all(overlap.max(axis=1) > 0.999) and np.unique(overlap.argmax(axis=1)).size == cols.size
            v[:, cols] = fixed[:, overlap.argmax(axis=1)] if same else fixed
        i = j
    s_mat = np.maximum(magnitude, np.abs(k_eff))
    lam, v, rounding = w[order], v[:, order], rounding[order]
    inertias, scales = quadratic_forms(mass, v), quadratic_forms(s_mat, np.abs(v))
    own = np.where(inertias > 0, scales / np.where(inertias > 0, inertias, 1.0), 0.0)
    zero = (np.abs(lam) <= ZERO_MODE_TOLERANCE * own) | (np.abs(lam) <= rounding)
    shapes = v / np.array([np.linalg.norm(v[:, k]) for k in range(v.shape[1])])
    magnitudes = np.abs(shapes)
    big = np.argmax(magnitudes >= (1 - 1e-9) * np.max(magnitudes, axis=0, initial=0.0), axis=0)
    shapes *= np.where(shapes[big, np.arange(shapes.shape[1])] < 0, -1.0, 1.0)
    return np.where(zero, 0.0, np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)), shapes, zero


def degenerate_pair():
    """Three equal eigenvalues (chained within rounding), a pair, and two free modes, in one coupled
    group and in three uncoupled ones, rotated so that the eigensolver's bases are arbitrary."""
    w = np.array([4.0, 1.0, 4.0 * (1 + 1e-15), 4.0 * (1 + 2e-15), 9.0, 9.0, 0.0, 0.0])
    q = np.linalg.qr(np.random.default_rng(3).standard_normal((8, 8)))[0]
    coupled = (q * w) @ q.T
    blocks = np.zeros((8, 8))
    for idx in ([0, 2, 3], [4, 5], [1, 6, 7]):
        r = np.linalg.qr(np.random.default_rng(len(idx)).standard_normal((len(idx),) * 2))[0]
        blocks[np.ix_(idx, idx)] = (r * w[idx]) @ r.T
    return [(0.5 * (coupled + coupled.T), np.eye(8)), (0.5 * (blocks + blocks.T), np.diag(np.arange(1.0, 9.0)))]


@pytest.mark.parametrize("case", ["quad", "chain", "coupled", "blocks"])
def test_mode_arrays_is_the_code_it_replaced_to_the_bit(case, tmp_path):
    if case in ("quad", "chain"):
        if case == "chain":
            (tmp_path / "chain.yaml").write_text(textwrap.dedent(CHAIN))
        eq = sus_cli.load_model("quad" if case == "quad" else str(tmp_path / "chain.yaml")).equilibrium()
        mats = eq.matrices
        k, m = mats.effective()[0], mats.block(mats.M, "var", "var")
        magnitude = mats.block(mats.magnitude, "var", "var")
    else:
        k, m = degenerate_pair()[case == "blocks"]
        magnitude = np.abs(k)
    found = mode_arrays(k, m, [str(i) for i in range(k.shape[0])], magnitude=magnitude)
    frequencies, shapes, zero = old_mode_arrays(k, m, magnitude)
    assert found.frequencies.tobytes() == frequencies.tobytes()
    assert found.shapes.tobytes() == shapes.tobytes()
    np.testing.assert_array_equal(found.zero, zero)
    assert zero.sum() == {"quad": 0, "chain": 6, "coupled": 2, "blocks": 2}[case]
    # and independently: eigenvectors of their frequencies, each to rounding on its own scale (the
    # chain's solver error is ε × its light body's 2e12 (rad/s)², ~1e-7 of its 3.6 Hz mode's)
    lam = (2 * np.pi * found.frequencies) ** 2
    residual = np.linalg.norm(k @ found.shapes - m @ found.shapes * lam, axis=0)
    scale = np.linalg.norm(np.abs(k) @ np.abs(found.shapes), axis=0)
    assert np.all(residual <= (1e-6 if case == "chain" else 1e-9) * scale)


def test_a_mass_that_is_not_positive_definite_is_named():
    for k, m in [(np.diag([1.0, 2.0]), np.diag([1.0, -1.0])),   # two uncoupled groups
                 (np.ones((2, 2)), np.array([[1.0, 2.0], [2.0, 1.0]]))]:   # one
        with pytest.raises(EquilibriumError, match="mass matrix is not positive definite"):
            mode_arrays(k, m, ["a", "b"])


def test_a_body_mass_variant_shares_the_nominal_materials_and_a_wire_variant_reads_them_again():
    variants = Variants("quad")
    nominal = variants.nominal.compiled
    assert variants.model({"m3": 39.7}).compiled.materials is nominal.materials
    fibres = variants.model({"r3": 2.1e-4}).compiled
    assert fibres.materials is not nominal.materials and fibres.materials == nominal.materials


def test_a_variants_lossy_parts_are_those_of_its_own_linearisation():
    variant = Variants("quad").model({"m3": 39.63})
    eq = variant.equilibrium()
    own = linearise(variant.compiled, eq.x, eq.terms, eq.evaluation)   # every block computed for the scale
    taken, computed = eq.matrices.parts, own.parts
    assert [p.tag for p in taken] == [p.tag for p in computed] and len(taken) > 20
    assert any(p.part == "elastic" and p.element.startswith("blade") for p in taken)   # the batched springs
    for a, b in zip(taken, computed):
        assert a.local.tobytes() == b.local.tobytes() and np.array_equal(a.idx, b.idx), a.tag
        assert (a.context is None) == (b.context is None) and a.temperature == b.temperature
        if a.context is not None:
            assert a.context.tension == b.context.tension
    np.testing.assert_array_equal(eq.matrices.K, own.K)
    np.testing.assert_array_equal(eq.matrices.M, own.M)


def test_a_bare_name_evaluates_as_the_expression_evaluator_gives_it():
    from sus_cli.mechanics.expressions import ExpressionError
    from sus_cli.model.parameters import evaluate

    rng = np.random.default_rng(11)
    for value in [39.6, -0.0, 0.0, 1e-300, -2.5e12, *rng.standard_normal(5)]:
        namespace = {"m3": float(value), "pi": 3.0}   # a parameter shadows a constant, in both routes
        bare, parsed = evaluate("m3", namespace), evaluate("(m3)", namespace)   # "(m3)": the evaluator's
        assert np.float64(bare).tobytes() == np.float64(parsed).tobytes() == np.float64(value).tobytes()
        assert type(bare) is type(parsed) is float
        assert evaluate("pi", namespace) == evaluate("(pi)", namespace) == 3.0
    assert evaluate("pi", {}) == evaluate("(pi)", {}) == np.pi
    for namespace, message in [({}, "undefined name 'm3'"), ({"m3": float("nan")}, "must be a finite number"),
                               ({"m3": True}, "does not give a number")]:
        for text in ("m3", "(m3)"):
            with pytest.raises(ExpressionError, match=message):
                evaluate(text, namespace)
    assert evaluate("m3", {"m3": 2 + 1e-20j}) == evaluate("(m3)", {"m3": 2 + 1e-20j})   # a complex step's
    with pytest.raises(ExpressionError, match="finite"):
        evaluate("inf", {"inf": 1.0})
