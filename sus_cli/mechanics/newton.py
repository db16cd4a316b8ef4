"""Newton solvers for the static equilibrium, on the exact gradient and Hessian.

:func:`newton` minimises the total potential over the free coordinates; :func:`constrained_newton`
solves the augmented system in which the unstretched lengths of wires given by their loaded
length and the flat preloads of springs are unknowns too. Both mutate only the term copies
they are given (their ``unstretched_length`` and ``preload``).
"""

from __future__ import annotations

import copy
import time

import numpy as np
import scipy.linalg

from .potential import Evaluation, Potential

MAX_NEWTON = 200
MAX_BACKTRACK = 30
MAX_WORK = 4000          # term evaluations (energy evaluations × terms) for one equilibrium, clamp
                         # iterations included: ~170 evaluations of the quad (24 terms), 2000 of a pendulum;
                         # the bundled models and SUMCON files need at most ~300
TIME_LIMIT = 30.0        # s, wall clock, a backstop only: the work budget above is what bounds a search,
                         # so a result never depends on how busy the machine is
GEOMETRY_TOLERANCE = 1e-14  # loaded lengths (relative) and flat-spring strains met to this
GEOMETRY_ULPS = 8        # or, where coarser, to the rounding floor of a chord: this many ε × ℓ / L, ℓ the
                         # coordinate scale max(1 m, |x|_∞) (a 0.2 m wire 20 m down a chain: 2e-13)
FORCE_TOLERANCE = 1e-11  # converged: |∂V/∂q_i| ≤ this × Σ_terms |∂V_term/∂q_i| (+ the rounding floor)
ROUNDING_ULPS = 64       # the rounding floor: this many ε × Σ_j |∂²V/∂q_i∂q_j| × the length scale
EPS = np.finfo(float).eps
LARGE_SYSTEM = 200       # unknowns: above this a singular Newton system is solved by pivoted QR, not the SVD
WELL_CONDITIONED = 1e-12  # a Newton matrix with a reciprocal condition number above this (10x the SVD's cut-off
                          # below) is solved by LU: the exact singularities of these systems (four wires on one
                          # body, the zero-tension start) sit at 1e-17 and below, regular ones above (chains of
                          # 100 and 200 stages: 3e-11, 8e-12)


class BudgetExhausted(Exception):
    """The equilibrium search used up its evaluations or its time (internal; see :class:`Budget`)."""


class Budget:
    """Bounds the work of one equilibrium search: energy evaluations and wall-clock time.

    Every evaluation of all terms calls :meth:`spend` with its number of terms (the work
    bound is in term evaluations, so a big model gets fewer Newton steps than a pendulum,
    in about the same time); the solvers record their last
    accepted iterate (``x``, ``grad``, ``tolerance``) so that a search that runs out can
    say where it stood.
    """

    def __init__(self, max_work: int = MAX_WORK, time_limit: float = TIME_LIMIT):
        self.max_work = max_work
        self.time_limit = time_limit
        self.work = 0
        self.evaluations = 0
        self.iterations = 0
        self.start = time.monotonic()
        self.x = self.grad = self.tolerance = None
        self.geometry = None   # constrained_newton's last (residuals, tolerances, loaded, flat) of its design conditions
        self.kept: dict = {}   # id(x) -> Evaluation at x: the evaluations kept for reuse

    def spend(self, terms: int = 1):
        if self.work + terms > self.max_work:
            raise BudgetExhausted(f"{self.max_work} term evaluations")
        if time.monotonic() - self.start > self.time_limit:
            raise BudgetExhausted(f"the time limit of {self.time_limit:g} s")
        self.evaluations += 1
        self.work += terms

    def record(self, x, grad, tolerance):
        self.x, self.grad, self.tolerance = x, grad, tolerance
        self.kept = {k: v for k, v in self.kept.items() if v.x is x}

    def remember(self, evaluation: Evaluation) -> None:
        """Keep an evaluation (its chords, twists, relative poses), so that the checks and the
        linearisation at the solution reuse it; only the recorded iterate's and the newest are kept."""
        self.kept = {k: v for k, v in self.kept.items() if v.x is self.x}
        self.kept[id(evaluation.x)] = evaluation

    def evaluation_at(self, x) -> Evaluation | None:
        """The evaluation at this very array ``x``, if kept."""
        entry = self.kept.get(id(x))
        return entry if entry is not None and entry.x is x else None


def force_tolerance(gabs: np.ndarray, habs: np.ndarray, x: np.ndarray, ulps: float = ROUNDING_ULPS) -> np.ndarray:
    """Per-coordinate force tolerance (N, N·m): relative to the forces acting on the coordinate.

    FORCE_TOLERANCE × Σ_terms |∂V_term/∂q_i| (each coordinate against its own forces, so a
    1e-6 kg body is as converged as a 1e4 kg one), plus the rounding floor of the gradient:
    ``ulps`` ε × Σ_j Σ_terms |∂²V_term/∂q_i∂q_j| × ℓ, ℓ = max(1 m, |x|_∞) (a 1e12 N/m
    spring at 1 m from the origin cannot resolve forces below ~1e12 × ε × 1 m). The solvers
    aim at one ulp (and stop at the rounding floor when they can do no better); a result
    within ROUNDING_ULPS is accepted.
    """
    ell = max(1.0, float(np.max(np.abs(x), initial=0.0)))
    return FORCE_TOLERANCE * gabs + ulps * EPS * ell * habs.sum(axis=1)


def evaluate(terms, x, order, budget: Budget | None = None):
    """Energy, gradient, Hessian, and the sums of |term gradient| and |term Hessian| (scales)."""
    e = evaluation(Potential(terms, x.shape[0], order), x, budget)
    return e.energy, e.grad, e.hess, e.gabs, e.habs


def evaluation(potential: Potential, x, budget: Budget | None = None, hessian: bool = True) -> Evaluation:
    """One evaluation of the potential at ``x``, charged to and kept by the budget: what every
    Newton step of both solvers evaluates. One without ``hessian`` (gradients only) is charged
    but not kept: the linearisation needs the Hessian."""
    if budget is not None:
        budget.spend(len(potential.terms))
    e = potential.evaluate(x, hessian)
    if budget is not None and hessian:
        budget.remember(e)
    return e


def _scaled_solve(h, g):
    """Newton step −H⁻¹ g with Jacobi scaling D⁻¹ H D⁻¹ (D² = |diag H|), by eigenvalues: a
    negative curvature is taken by its magnitude (a descent step), and directions with no
    curvature on the scaled problem's rounding (a free rotation about a wire through the
    attachment point) get no step, rather than a huge one along a flat valley."""
    d = np.sqrt(np.abs(np.diag(h)))
    d[~(d > 0)] = 1.0
    hs = h / np.outer(d, d)
    gs = g / d
    w, v = np.linalg.eigh(0.5 * (hs + hs.T))
    a = np.abs(w)
    flat = a <= 1e-12 * max(np.max(a, initial=0.0), 1e-300)
    coef = np.where(flat, 0.0, -(v.T @ gs) / np.where(flat, 1.0, a))
    return (v @ coef) / d


def minimum_norm_solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """The minimum-norm least-squares solution of ``matrix @ step = rhs`` (singular values below
    1e-13 of the largest dropped), by LU when the matrix is well conditioned (LAPACK's estimate of
    the reciprocal condition number above WELL_CONDITIONED: then no singular value is dropped and
    the two solutions agree to rounding), else by the SVD (scipy.linalg.lstsq; above LARGE_SYSTEM
    unknowns by its pivoted QR). LU costs a fraction of the SVD: 800 unknowns of a 100-stage chain,
    ~20 ms against ~900 ms."""
    lu, piv, info = scipy.linalg.lapack.dgetrf(matrix)
    if info == 0:
        rcond, info = scipy.linalg.lapack.dgecon(lu, np.linalg.norm(matrix, 1), norm="1")
        if info == 0 and rcond > WELL_CONDITIONED:
            step, info = scipy.linalg.lapack.dgetrs(lu, piv, rhs)
            if info == 0 and np.all(np.isfinite(step)):
                return step
    # a singular system (the zero-tension start, a self-stress): the SVD's minimum-norm solution; on
    # large ones the pivoted QR's (also minimum-norm, rank by the same cut-off): 5x faster at 800 unknowns
    driver = "gelsd" if matrix.shape[0] <= LARGE_SYSTEM else "gelsy"
    return scipy.linalg.lstsq(matrix, rhs, cond=1e-13, lapack_driver=driver)[0]


def null_spaces(matrix: np.ndarray):
    """(right, left) null spaces of a square matrix, orthonormal columns, by its SVD with
    :func:`minimum_norm_solve`'s rank rule (singular values below 1e-13 of the largest); None when
    it is regular."""
    u, s, vt = np.linalg.svd(matrix)
    dropped = ~(s > 1e-13 * s[0]) if s.size else np.zeros(0, bool)   # lstsq's rank rule (cond=1e-13)
    return (vt[dropped].T.copy(), u[:, dropped].copy()) if dropped.any() else None


def minimum_norm_solver(matrix: np.ndarray, null=None):
    """:func:`minimum_norm_solve` for ``matrix`` (to rounding, not to the bit) as a function of the
    right-hand side, by one LU factorisation for all of them, for the variants of one structure:
    the singular Newton matrices of a study share their rank and nearly their null spaces (four wires
    on one body: one self-stress).

    ``null``: (N₀, L₀), the right and left null spaces of a nearby matrix of the structure (the
    nominal model's at its solution: :func:`null_spaces`), or None. Then A = J + L₀N₀ᵀ is regular,
    and A⁻¹L₀ and A⁻ᵀN₀ span J's own null spaces N and L exactly (A N(N₀ᵀN)⁻¹ = L₀, whatever N₀'s
    error); with b' = b − L Lᵀb (the part of b in J's range), A x = b' gives J x = b', and x − N Nᵀx
    is the minimum-norm least-squares solution. Falls back to :func:`minimum_norm_solve` without
    ``null``, when A is ill conditioned (another singular value: the rank changed) or when the null
    space found is not one of J (|J N| above the SVD's cut-off, 1e-13 ‖J‖). The solution depends on
    the matrix and ``null`` only: a study's variants seeded with the nominal's null spaces get the
    same numbers whatever was solved before them, in whichever process.
    """
    solver = _deflated_solver(matrix, *null) if null is not None else None
    return solver if solver is not None else (lambda rhs: minimum_norm_solve(matrix, rhs))


def _orthonormal(columns: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the columns' span (one column: itself normalised, a fraction of a QR)."""
    if columns.shape[1] == 1:
        return columns / np.linalg.norm(columns)
    return np.linalg.qr(columns)[0]


def _deflated_solver(matrix, right, left):
    """The minimum-norm solution by A = J + L₀N₀ᵀ (see :func:`minimum_norm_solver`) as a function of
    the right-hand side, or None where A or the null spaces found do not serve (its solutions fall
    back to :func:`minimum_norm_solve` where they are not finite)."""
    bordered = matrix + left @ right.T
    lu, piv, info = scipy.linalg.lapack.dgetrf(bordered)
    if info != 0:
        return None
    rcond, info = scipy.linalg.lapack.dgecon(lu, np.linalg.norm(bordered, 1), norm="1")
    if info != 0 or not rcond > WELL_CONDITIONED:
        return None
    z, info_z = scipy.linalg.lapack.dgetrs(lu, piv, right, trans=1)   # Aᵀ z = N₀: J's left null space
    y, info_y = scipy.linalg.lapack.dgetrs(lu, piv, left)             # A y = L₀: its right null space
    if info_z or info_y:
        return None
    left_null, right_null = _orthonormal(z), _orthonormal(y)
    if not np.linalg.norm(matrix @ right_null) <= 1e-13 * np.linalg.norm(matrix):
        return None

    def solve(rhs):
        projected = rhs - left_null @ (left_null.T @ rhs)
        x, info = scipy.linalg.lapack.dgetrs(lu, piv, projected)
        x = x - right_null @ (right_null.T @ x)
        return x if info == 0 and np.all(np.isfinite(x)) else minimum_norm_solve(matrix, rhs)
    return solve


def newton(terms, x, free, order, budget: Budget | None = None, potential: Potential | None = None, first=None,
           curvature: ResidualCurvature | None = None):
    """Minimise the potential over the coordinates ``free``; returns (x, gradient, iterations).

    Converged when every free |∂V/∂q_i| is within :func:`force_tolerance`; stops early at
    the rounding floor (no decrease, or a step that moves nothing). ``first``: the evaluation at
    ``x`` if already known (a :class:`~.potential.Difference`: a variant warm-started from its
    nominal solution), instead of evaluating there; from it, as in :func:`constrained_newton`, the
    first step's trials are evaluated without Hessians and the next step is a chord step, or with
    the nominal's ``curvature`` (the :class:`ResidualCurvature` of the gradient over ``free``) the
    first step is completed to second order and evaluated in full.
    """
    x = x.copy()
    potential = potential or Potential(terms, x.shape[0], order)

    def evaluate(x, hessian=True, earlier=None):
        # one without its Hessian takes ``earlier``'s (H, |H|)
        e = evaluation(potential, x, budget, hessian)
        hess, habs = (e.hess, e.habs) if e.hess is not None else earlier
        return e.energy, e.grad, hess, e.gabs, habs

    if first is not None:
        energy, grad, hess, gabs, habs = first.energy, first.grad, first.hess, first.gabs, first.habs
    else:
        energy, grad, hess, gabs, habs = evaluate(x)
    stale = False   # hess is an earlier iterate's (a chord step), not this one's
    for it in range(1, MAX_NEWTON + 1):
        g = grad[free]
        tol = force_tolerance(gabs, habs, x, 1.0)[free]
        if budget is not None:
            budget.record(x, grad, force_tolerance(gabs, habs, x))
        if np.all(np.abs(g) <= tol):
            return x, grad, it - 1
        if budget is not None:
            budget.iterations += 1
        step = _scaled_solve(hess[np.ix_(free, free)], g)
        scale = np.max(np.abs(step)) / 0.05
        if scale > 1:
            step /= scale
        # backtrack until the energy or the scaled gradient goes down (the latter near
        # convergence, where energy differences drown in rounding)
        weights = 1.0 / np.maximum(tol, 1e-300)
        merit = np.linalg.norm(g * weights)
        gradients_only = first is not None and it == 1   # the step from a variant's start
        if gradients_only and curvature is not None and scale <= 1 and curvature.shape == (free.size, 0, 0):
            # the step completed to second order (see ResidualCurvature), evaluated in full
            predicted = step + _scaled_solve(hess[np.ix_(free, free)], curvature.half_second_order(step))
            if np.max(np.abs(predicted)) <= 0.05:
                trial = x.copy()
                trial[free] += predicted
                e2, g2, h2, ga2, ha2 = evaluate(trial)
                if e2 < energy or np.linalg.norm(g2[free] * weights) < merit:
                    x, energy, grad, hess, gabs, habs = trial, e2, g2, h2, ga2, ha2
                    continue
        t, again = 1.0, False
        for _ in range(MAX_BACKTRACK):
            trial = x.copy()
            trial[free] += t * step
            e2, g2, h2, ga2, ha2 = evaluate(trial, not gradients_only, (hess, habs))
            if e2 < energy or np.linalg.norm(g2[free] * weights) < merit:
                break
            if stale:   # a chord step that does not decrease: step again on this iterate's own Hessian
                again = True
                break
            t *= 0.5
        else:
            return x, grad, it
        if again:
            energy, grad, hess, gabs, habs = evaluate(x)
            stale = False
            continue
        tiny = np.max(np.abs(trial[free] - x[free])) < 1e-15 * max(1.0, np.max(np.abs(x)))
        x, energy, grad, hess, gabs, habs = trial, e2, g2, h2, ga2, ha2
        stale = gradients_only
        if tiny:  # the step no longer moves anything: rounding floor
            return x, grad, it
    return x, grad, MAX_NEWTON


_ENTRIES: dict = {}   # (the terms' deps, the free coordinates) -> _free_entries: a study's variants share them
MAX_ENTRIES = 64


def _free_entries(terms, free: np.ndarray) -> tuple:
    """(term j, slot k, column of g among ``free``) of every coordinate g = terms[j].deps[k] that is
    free; kept per structure (the index arrays are read only)."""
    key = (tuple(tuple(t.deps) for t in terms), free.tobytes())
    out = _ENTRIES.get(key)
    if out is None:
        col = {int(g): k for k, g in enumerate(free)}
        entries = [(j, k, col[g]) for j, t in enumerate(terms) for k, g in enumerate(t.deps) if g in col]
        out = tuple(np.array(a, dtype=int) for a in zip(*entries)) if entries else (np.zeros(0, int),) * 3
        if len(_ENTRIES) >= MAX_ENTRIES:
            _ENTRIES.pop(next(iter(_ENTRIES)))
        _ENTRIES[key] = out
    return out


def _padded(rows: list) -> np.ndarray:
    """Gradients of different lengths as the rows of one zero-padded array."""
    out = np.zeros((len(rows), max(len(r) for r in rows)))
    for j, r in enumerate(rows):
        out[j, :len(r)] = r
    return out


def _augmented_jacobian(hess, lengths, jac, djac, loaded, free, weight, targets, entries) -> np.ndarray:
    """The Jacobian of :func:`constrained_newton`'s residual [∂V/∂q_free / weight, (l − L)/L, Δ] over its
    unknowns [q_free, l0, flat preloads] (see there); ``entries``: the :func:`_free_entries` of the
    loaded wires and of the flat springs (where their rows and columns go)."""
    (wire_of, wire_slot, wire_col), (flat_of, flat_slot, flat_col) = entries
    nf, nl, nfl = free.size, len(loaded), len(djac)
    J = np.zeros((nf + nl + nfl, nf + nl + nfl))
    J[:nf, :nf] = hess[np.ix_(free, free)] / weight
    dT = np.zeros(nl)
    for j, (term, _) in enumerate(loaded):
        # dT/dl0 = -k - T/(A c) with k = E/c, c the compliance (= l0/A without necks)
        k_ax = term.stiffness
        tension = k_ax * (lengths[j] - term.unstretched_length)
        dT[j] = -k_ax if term.fixed_stiffness is not None else -k_ax - tension / (term.area * term.compliance)
    if nl:   # the loaded wires' columns and rows, over their free coordinates
        gl = (jac if isinstance(jac, np.ndarray) else _padded(jac))[wire_of, wire_slot]
        J[wire_col, nf + wire_of] = dT[wire_of] * gl / weight
        J[nf + wire_of, wire_col] = gl / targets[wire_of]
    if nfl:
        gs = _padded(djac)[flat_of, flat_slot]
        J[flat_col, nf + nl + flat_of] = -gs / weight
        J[nf + nl + flat_of, flat_col] = gs
    return J


def newton_matrix(e, free, loaded, flat, weight: float | None) -> np.ndarray:
    """:func:`constrained_newton`'s Jacobian from an evaluation ``e`` (with the Hessian), for the
    loaded wires ``loaded`` ((term, target length) pairs) and flat slots ``flat`` ((spring, slot));
    ``weight`` None: of the unscaled residual (rows in N, m and strain, the targets not used)."""
    lengths, jac, _, djac = _lengths_and_strains(e, loaded, flat)
    entries = (_free_entries([t for t, _ in loaded], free), _free_entries([s for s, _ in flat], free))
    targets = np.array([t for _, t in loaded], dtype=float) if weight is not None else np.ones(len(loaded))
    return _augmented_jacobian(e.hess, lengths, jac, djac, loaded, free, 1.0 if weight is None else weight,
                               targets, entries)


def _lengths_and_strains(e, loaded, flat):
    """The loaded wires' lengths (m) and gradients (a list of rows over each one's deps, or one
    zero-padded array of them), the flat springs' strains and gradients, read off an evaluation
    (which has already computed them)."""
    at_once = e.wire_lengths([term for term, _ in loaded]) if loaded else None
    if at_once is not None:
        lengths, jac = at_once
    else:
        lengths, jac = np.zeros(len(loaded)), [None] * len(loaded)
        for j, (term, _) in enumerate(loaded):
            lengths[j], jac[j] = e.length_gradient(term)
    deltas, djac = np.zeros(len(flat)), [None] * len(flat)
    for m, (spring, slot) in enumerate(flat):
        deltas[m], djac[m] = e.spring_strain(spring, slot)
    return lengths, jac, deltas, djac


def _set_unknowns(x, free, loaded, flat, base, step, t_step=1.0):
    """x with the free coordinates at base + t × step, and the loaded wires' l0 and the flat preloads
    likewise (set on the terms); ``base``: (x, l0s, preloads)."""
    nf, nl = free.size, len(loaded)
    x_try = base[0].copy()
    x_try[free] += t_step * step[:nf]
    for j, (term, _) in enumerate(loaded):
        term.unstretched_length = base[1][j] + t_step * step[nf + j]
    for m, (spring, slot) in enumerate(flat):
        spring.preload[slot] = base[2][m] + t_step * step[nf + nl + m]
    return x_try


CURVATURE_STEP = 1e-7   # relative step of the forward differences of ResidualCurvature (of max(|z|, 1) in
                        # the unknown's unit: m, rad, N): truncation ~1e-7 of the curvature, rounding ~1e-9


class ResidualCurvature:
    """The second derivatives of :func:`constrained_newton`'s residual at a solution of a model, for
    predicting the Newton steps of its variants (same structure, other parameter values).

    From a warm start z₀ (the nominal solution), a variant's first Newton step s leaves the residual
    F(z₀ + s) = ½ F''[s, s] + O(|s|³); one more solve with the same matrix, c = −J⁻¹ ½ F''[s, s],
    takes that out too, so z₀ + s + c is as close to the solution as a chord step gets, and it is
    evaluated once (in full: its Hessian serves the linearisation) where the chord step took two
    evaluations. F'' is the nominal's (the variant's differs by O(Δp), a third-order term), by
    forward differences of the residual's Jacobian along each unknown (1 + unknowns full evaluations,
    once). Built from the nominal solution alone, so a variant's prediction depends on the nominal
    and the variant only, never on the variants solved before it (the studies' results are the same
    whatever the executor). Only a predictor: the solver evaluates the point and judges convergence
    as always.
    """

    def __init__(self, terms, x, free, loaded, flat, order):
        """``terms``: the nominal's solved terms (copied here: they are not changed); ``loaded``:
        (wire term among ``terms``, target length) pairs, ``flat``: (spring among ``terms``, slot)."""
        own = {id(t): copy.copy(t) for t in terms}
        for t in own.values():
            if getattr(t, "flat_slots", None):
                t.preload = np.array(t.preload, dtype=float)
        loaded = [(own[id(t)], target) for t, target in loaded]
        flat = [(own[id(s)], slot) for s, slot in flat]
        potential = Potential([own[id(t)] for t in terms], x.shape[0], order)

        def jacobian(z_x):   # of the unscaled residual: rows in N, m and strain
            return newton_matrix(potential.evaluate(z_x), free, loaded, flat, None)

        base = (x.copy(), [t.unstretched_length for t, _ in loaded], [s.preload[k] for s, k in flat])
        z = np.r_[x[free], base[1], base[2]]
        j0 = jacobian(x)
        n = z.size
        second = np.zeros((n, n, n))   # second[i, j, k] = ∂²F_i / ∂z_j ∂z_k
        for k in range(n):
            h = CURVATURE_STEP * max(abs(z[k]), 1.0)
            step = np.zeros(n)
            step[k] = h
            z_x = _set_unknowns(x, free, loaded, flat, base, step)
            second[:, :, k] = (jacobian(z_x) - j0) / h
        _set_unknowns(x, free, loaded, flat, base, np.zeros(n))
        self.second = second.reshape(n, n * n)
        self.shape = (free.size, len(loaded), len(flat))

    def half_second_order(self, step: np.ndarray) -> np.ndarray:
        """½ F''[s, s], unscaled (forces N, lengths m, strains)."""
        return 0.5 * (self.second @ np.outer(step, step).ravel())


def constrained_newton(terms, x, free, loaded, flat, order, weight, tol, budget: Budget | None = None,
                       potential: Potential | None = None, first=None, null=False,
                       curvature: ResidualCurvature | None = None):
    """Newton on the augmented system: equilibrium, loaded lengths met, flat springs at Δ = 0.

    Unknowns: the free coordinates, the unstretched length l0 of each loaded wire and the
    flat preload components. Equations: ∂V/∂q = 0, l(x) = L for each loaded wire and
    Δ_k(x) = 0 for each flat component. ∂(∂V/∂q)/∂l0 = (dT/dl0) ∇l (the torsion's weak
    l0 dependence is left out of the Jacobian only) and ∂(∂V/∂q)/∂f_k = −∇Δ_k, since a
    spring's energy has the term −fᵀΔ. ``first``: the evaluation at ``x`` if already known (a
    :class:`~.potential.Difference`: a variant warm-started from its nominal solution), instead of
    evaluating there. From such a start the first step's trials are evaluated without their
    Hessian (half the cost), and the next step is taken on the start's Hessian (a chord step: the
    start is close, so it converges about as fast); a chord step that does not decrease the
    residual is taken again on the iterate's own Hessian. Convergence is judged as always.
    ``null``: for a variant of a model (the variant path), the nominal's Newton matrix's null
    spaces (:func:`null_spaces`; None where it is regular): its singular Newton matrices are solved
    by :func:`minimum_norm_solver` (one LU on those null spaces) rather than by an SVD each, the same
    solution to rounding; False (not a variant): by :func:`minimum_norm_solve`.
    ``curvature``: the nominal's :class:`ResidualCurvature` (with ``first``): the first step is
    completed to second order and evaluated in full, when that decreases the residual (else the
    plain first step and chord step, as without it).
    """
    nf, nl, nfl = free.size, len(loaded), len(flat)

    targets = np.array([t for _, t in loaded])
    potential = potential or Potential(terms, x.shape[0], order)
    # (row j, slot k in its deps, column of the free coordinate) of every free coordinate of the
    # loaded wires and the flat springs: where their Jacobian entries go
    entries = (_free_entries([term for term, _ in loaded], free), _free_entries([spring for spring, _ in flat], free))
    scaling = np.r_[np.full(nf, 1.0 / weight), 1.0 / targets, np.ones(nfl)]   # the residual's rows

    def evaluate(x, e=None, hessian=True, earlier=None):
        # the one evaluation of the potential, and the loaded wires' lengths and flat springs'
        # strains it has already computed; one without its Hessian takes ``earlier``'s (H, |H|)
        e = e or evaluation(potential, x, budget, hessian)
        lengths, jac, deltas, djac = _lengths_and_strains(e, loaded, flat)
        res = np.r_[e.grad[free] / weight, (lengths - targets) / targets, deltas]
        hess, habs = (e.hess, e.habs) if e.hess is not None else earlier
        return res, e.grad, hess, lengths, jac, djac, force_tolerance(e.gabs, habs, x), habs


    res, grad, hess, lengths, jac, djac, loose, habs = evaluate(x, first)
    stale = False   # hess is an earlier iterate's (a chord step), not this one's
    for it in range(1, MAX_NEWTON + 1):
        if budget is not None:
            budget.record(x, grad, loose)
        # an absolute tolerance (1e-11 × the weight) here: the loaded-length designs' tensions
        # and the mode tables built on them are reproduced to the digit
        done_force = np.max(np.abs(grad[free]), initial=0.0) <= tol
        ell = max(1.0, float(np.max(np.abs(x), initial=0.0)))
        geometry = np.r_[np.maximum(GEOMETRY_TOLERANCE, GEOMETRY_ULPS * EPS * ell / targets),
                         np.full(nfl, GEOMETRY_TOLERANCE)]
        done_geometry = np.all(np.abs(res[nf:]) <= geometry)
        if budget is not None:   # what a search that runs out says it could not meet (read only then)
            budget.geometry = (res[nf:], geometry, loaded, flat)
        if done_force and done_geometry:
            return x, grad, it - 1
        if budget is not None:
            budget.iterations += 1
        J = _augmented_jacobian(hess, lengths, jac, djac, loaded, free, weight, targets, entries)
        # Four wires on one body leave one tension pattern (a self-stress) undetermined by
        # statics and loaded lengths alike. Solve for the new u = l0 − L rather than for its
        # step, in the minimum-norm sense: of all unstretched lengths that meet the loaded
        # lengths, sus takes the one closest to them (symmetric designs get symmetric tensions).
        # The minimum-norm solve also copes with the zero-tension start, where the pendulum
        # directions have no stiffness yet.
        u = np.array([t.unstretched_length - target for t, target in loaded])
        solve = minimum_norm_solver(J, null) if null is not False else (lambda rhs: minimum_norm_solve(J, rhs))
        step = solve(-res + J[:, nf:nf + nl] @ u)
        step[nf:nf + nl] -= u
        scale = np.max(np.abs(step[:nf]), initial=0.0) / 0.05
        if scale > 1:
            step /= scale
        base = (x.copy(), [t.unstretched_length for t, _ in loaded], [s.preload[k] for s, k in flat])

        def move(step, t_step=1.0):
            return _set_unknowns(base[0], free, loaded, flat, base, step, t_step)

        gradients_only = first is not None and it == 1   # the step from a variant's start: see above
        if gradients_only and curvature is not None and scale <= 1 and curvature.shape == (nf, nl, nfl):
            # the step completed to second order (the correction is in the solve's range, so the new
            # l0 stay the minimum-norm ones): one full evaluation, and when that converges, as the
            # test above judges, no second one
            predicted = step + solve(-scaling * curvature.half_second_order(step))
            if np.max(np.abs(predicted[:nf]), initial=0.0) <= 0.05:
                x_try = move(predicted)
                trial = evaluate(x_try)
                if np.linalg.norm(trial[0]) < np.linalg.norm(res):
                    x = x_try
                    res, grad, hess, lengths, jac, djac, loose, habs = trial
                    continue
                # a prediction that does not decrease the residual: the plain first step, as without it
        t_step = 1.0
        for _ in range(40):
            x_try = move(step, t_step)
            trial = evaluate(x_try, hessian=not gradients_only, earlier=(hess, habs))
            if np.linalg.norm(trial[0]) < np.linalg.norm(res) or t_step < 1e-9 or stale:
                break
            t_step *= 0.5
        if np.linalg.norm(trial[0]) >= np.linalg.norm(res):
            x = base[0]
            for j, (term, _) in enumerate(loaded):
                term.unstretched_length = base[1][j]
            for m, (spring, slot) in enumerate(flat):
                spring.preload[slot] = base[2][m]
            if stale:   # the chord step did not decrease: this iterate's own Hessian, and again
                res, grad, hess, lengths, jac, djac, loose, habs = evaluate(x)
                stale = False
                continue
            return x, grad, it   # no further decrease: rounding floor; restored, stop
        x = x_try
        res, grad, hess, lengths, jac, djac, loose, habs = trial
        stale = gradients_only
    return x, grad, MAX_NEWTON
