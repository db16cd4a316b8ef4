"""Newton solvers for the static equilibrium, on the exact gradient and Hessian.

:func:`newton` minimises the total potential over the free coordinates; :func:`constrained_newton`
solves the augmented system in which the unstretched lengths of wires given by their loaded
length and the flat preloads of springs are unknowns too. Both mutate only the term copies
they are given (their ``unstretched_length`` and ``preload``).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .elements import relative_pose
from .kinematics import Context
from .linearise import potential

MAX_NEWTON = 200


def newton(terms, x, free, order, tol):
    """Minimise the potential over the coordinates ``free``; returns (x, gradient, iterations)."""
    x = x.copy()
    energy, grad, hess = potential(terms, x, order)
    for it in range(1, MAX_NEWTON + 1):
        g = grad[free]
        if np.max(np.abs(g), initial=0.0) <= tol:
            return x, grad, it - 1
        h = hess[np.ix_(free, free)]
        try:
            step = -scipy.linalg.cho_solve(scipy.linalg.cho_factor(h), g)
        except np.linalg.LinAlgError:
            w, v = np.linalg.eigh(h)
            floor = 1e-8 * np.max(np.abs(w))
            step = -v @ ((v.T @ g) / np.maximum(np.abs(w), floor))
        scale = np.max(np.abs(step)) / 0.05
        if scale > 1:
            step /= scale
        # backtrack until the energy or the gradient goes down (the latter near convergence,
        # where energy differences drown in rounding)
        t = 1.0
        for _ in range(30):
            trial = x.copy()
            trial[free] += t * step
            e2, g2, h2 = potential(terms, trial, order)
            if e2 < energy or np.linalg.norm(g2[free]) < np.linalg.norm(g):
                break
            t *= 0.5
        else:
            return x, grad, it
        tiny = np.max(np.abs(trial[free] - x[free])) < 1e-15 * max(1.0, np.max(np.abs(x)))
        x, energy, grad, hess = trial, e2, g2, h2
        if tiny:  # the step no longer moves anything: rounding floor
            return x, grad, it
    return x, grad, MAX_NEWTON


def constrained_newton(terms, x, free, loaded, flat, order, weight, tol):
    """Newton on the augmented system: equilibrium, loaded lengths met, flat springs at Δ = 0.

    Unknowns: the free coordinates, the unstretched length l0 of each loaded wire and the
    flat preload components. Equations: ∂V/∂q = 0, l(x) = L for each loaded wire and
    Δ_k(x) = 0 for each flat component. ∂(∂V/∂q)/∂l0 = (dT/dl0) ∇l (the torsion's weak
    l0 dependence is left out of the Jacobian only) and ∂(∂V/∂q)/∂f_k = −∇Δ_k, since a
    spring's energy has the term −fᵀΔ.
    """
    col = {g: k for k, g in enumerate(free)}
    nf, nl, nfl = free.size, len(loaded), len(flat)

    loaded_index = {id(term): j for j, (term, _) in enumerate(loaded)}
    flat_index: dict = {}
    for m, (spring, slot) in enumerate(flat):
        flat_index.setdefault(id(spring), []).append((m, slot))
    targets = np.array([t for _, t in loaded])

    def evaluate(x):
        # one pass: each term's context also gives its chord length or strain, already computed
        n = x.shape[0]
        grad, hess = np.zeros(n), np.zeros((n, n))
        lengths, jac = np.zeros(nl), [None] * nl
        deltas, djac = np.zeros(nfl), [None] * nfl
        shared: dict = {}
        for term in terms:
            idx = list(term.deps)
            ctx = Context(x, idx, order, shared)
            e = term.energy(ctx)
            grad[idx] += e.grad
            hess[np.ix_(idx, idx)] += e.hess
            j = loaded_index.get(id(term))
            if j is not None:
                lengths[j], jac[j] = term.length_gradient(ctx)
            for m, slot in flat_index.get(id(term), ()):
                delta = relative_pose(term.frame_a, term.frame_b, ctx)
                deltas[m], djac[m] = delta.val[slot], delta.grad[slot]
        res = np.r_[grad[free] / weight, (lengths - targets) / targets, deltas]
        return res, grad, hess, lengths, jac, djac

    res, grad, hess, lengths, jac, djac = evaluate(x)
    for it in range(1, MAX_NEWTON + 1):
        done_force = np.max(np.abs(grad[free]), initial=0.0) <= tol
        done_geometry = np.max(np.abs(res[nf:]), initial=0.0) <= 1e-14
        if done_force and done_geometry:
            return x, grad, it - 1
        J = np.zeros((nf + nl + nfl, nf + nl + nfl))
        J[:nf, :nf] = hess[np.ix_(free, free)] / weight
        for j, (term, target) in enumerate(loaded):
            # dT/dl0 = -k - T/(A c) with k = E/c, c the compliance (= l0/A without necks)
            k_ax = term.stiffness
            tension = k_ax * (lengths[j] - term.unstretched_length)
            dT = -k_ax if term.fixed_stiffness is not None else -k_ax - tension / (term.area * term.compliance)
            for k, g in enumerate(term.deps):
                if g in col:
                    J[col[g], nf + j] = dT * jac[j][k] / weight
                    J[nf + j, col[g]] = jac[j][k] / target
        for m, (spring, _) in enumerate(flat):
            for k, g in enumerate(spring.deps):
                if g in col:
                    J[col[g], nf + nl + m] = -djac[m][k] / weight
                    J[nf + nl + m, col[g]] = djac[m][k]
        # Four wires on one body leave one tension pattern (a self-stress) undetermined by
        # statics and loaded lengths alike. Solve for the new u = l0 − L rather than for its
        # step, in the minimum-norm sense: of all unstretched lengths that meet the loaded
        # lengths, sus takes the one closest to them (symmetric designs get symmetric tensions).
        # The minimum-norm solve also copes with the zero-tension start, where the pendulum
        # directions have no stiffness yet.
        u = np.array([t.unstretched_length - target for t, target in loaded])
        rhs = -res + J[:, nf:nf + nl] @ u
        step = scipy.linalg.lstsq(J, rhs, cond=1e-13)[0]
        step[nf:nf + nl] -= u
        scale = np.max(np.abs(step[:nf]), initial=0.0) / 0.05
        if scale > 1:
            step /= scale
        base = (x.copy(), [t.unstretched_length for t, _ in loaded], [s.preload[k] for s, k in flat])
        t_step = 1.0
        for _ in range(40):
            x_try = base[0].copy()
            x_try[free] += t_step * step[:nf]
            for j, (term, _) in enumerate(loaded):
                term.unstretched_length = base[1][j] + t_step * step[nf + j]
            for m, (spring, slot) in enumerate(flat):
                spring.preload[slot] = base[2][m] + t_step * step[nf + nl + m]
            trial = evaluate(x_try)
            if np.linalg.norm(trial[0]) < np.linalg.norm(res) or t_step < 1e-9:
                break
            t_step *= 0.5
        if np.linalg.norm(trial[0]) >= np.linalg.norm(res):
            # no further decrease: rounding floor; restore and stop
            x = base[0]
            for j, (term, _) in enumerate(loaded):
                term.unstretched_length = base[1][j]
            for m, (spring, slot) in enumerate(flat):
                spring.preload[slot] = base[2][m]
            return x, grad, it
        x = x_try
        res, grad, hess, lengths, jac, djac = trial
    return x, grad, MAX_NEWTON
