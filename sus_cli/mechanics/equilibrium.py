"""Static equilibrium: the minimum of the total potential over vars and floats.

Params (the support) are held at nominal. Newton's method with the exact
gradient and Hessian of every term, a Levenberg shift where the Hessian is not
positive definite, and a step limit. Around it, two design conditions are met
by iteration (DESIGN.md "Declaring geometry"):

* loaded lengths: a wire given by its loaded length gets the unstretched length
  l0 = l / (1 + T/(E A)) from its equilibrium tension T, repeated until the
  loaded lengths are met (four wires on one body are statically indeterminate);
* flat springs (blades by default): the spring's preload is the load it carries with
  its strain Δ = 0, so a blade tip sits at its nominal position.

Both are solved together with the equilibrium, by Newton on the augmented system.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .linearise import Matrices, linearise, potential
from ..errors import EquilibriumError
from .elements import WireStretch, relative_pose
from .kinematics import Context

MAX_NEWTON = 200
MAX_CLAMP_ITERATIONS = 50


@dataclass
class Equilibrium:
    """The equilibrium state and the linearised model about it."""

    x: np.ndarray                 # all coordinates (m, rad), params at nominal
    residual: np.ndarray          # ∂V/∂q at x (N or N·m), zero on params and held coordinates
    tensions: dict[str, float]    # wire name -> tension (N)
    unstretched: dict[str, float]  # wire name -> l0 (m)
    lengths: dict[str, float]     # wire name -> length at equilibrium (m)
    preloads: dict[str, np.ndarray]  # spring name -> preload (internal slot order)
    terms: list                   # the energy terms with l0 and preloads as found
    iterations: int
    matrices: Matrices
    held: list[str]               # coordinates held at nominal (unsupported bodies)

    @property
    def max_residual(self) -> float:
        return float(np.max(np.abs(self.residual))) if self.residual.size else 0.0


def _newton(terms, x, free, order, tol):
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


def _constrained_newton(terms, x, free, loaded, flat, order, weight, tol):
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


def solve_equilibrium(model) -> Equilibrium:
    """Find the static equilibrium of a compiled model and linearise about it."""
    order = model.order
    names = model.names
    terms = [copy.copy(t) for t in model.terms]  # keeps compiler-set attributes (losses, group)
    wires = {w.name: w for w in model.wires}
    wire_terms = {w.name: _find(terms, w.term) for w in model.wires}
    flat_springs = [t for t in terms if getattr(t, "flat_slots", ())]
    for spring in flat_springs:
        spring.preload = np.array(spring.preload, dtype=float)
    flat = [(sp, slot) for sp in flat_springs for slot in sp.flat_slots]
    loaded = [(wire_terms[n], w.loaded_length) for n, w in wires.items() if w.loaded_length is not None]

    held_owners = set(model.unsupported)
    held = [i for i, c in enumerate(model.coordinates) if c.owner in held_owners or
            (c.kind == "float" and _float_root(model, c.owner) in held_owners)]
    free = np.array([i for i, c in enumerate(model.coordinates)
                     if c.kind in ("var", "float") and i not in held], dtype=int)

    weight = max(sum(b.mass for b in model.bodies) * model.gravity, 1.0)
    tol = 1e-11 * weight
    x = model.nominal.copy()
    # wires with clamp ends: flexure points a = sqrt(E I / T) beyond the clamps, with the
    # equilibrium tension; a loaded length is then measured between the clamps
    clamped = [t for t in terms if isinstance(t, WireStretch) and (t.clamp1 is not None or t.clamp2 is not None)]
    for term in clamped:
        term.shift1 = term.shift2 = 0.0
    iterations = 0
    for _ in range(MAX_CLAMP_ITERATIONS):
        targets = [(term, length - _shifts(term)) for term, length in loaded]
        if targets or flat:
            x, grad, its = _constrained_newton(terms, x, free, targets, flat, order, weight, tol)
        else:
            x, grad, its = _newton(terms, x, free, order, tol)
        iterations += its
        updates = []
        for term in clamped:
            tension = term.tension(Context(x, term.deps, order))
            if tension <= 0:
                raise EquilibriumError(f"{model.file}: {term.name} is slack, so its flexure points "
                                       f"(a = sqrt(E I / T)) are undefined")
            a = np.sqrt(term.youngs_modulus * min(term.bending_moments) / tension)
            updates.append((term, a if term.clamp1 is not None else 0.0, a if term.clamp2 is not None else 0.0))
        change = max((max(abs(a1 - t.shift1), abs(a2 - t.shift2)) for t, a1, a2 in updates), default=0.0)
        if change < 1e-13:
            break  # x is the equilibrium of these shifts; the next update would move nothing
        for term, a1, a2 in updates:
            term.shift1, term.shift2 = a1, a2
    else:
        raise EquilibriumError(f"{model.file}: flexure points of clamped wires did not settle")
    loaded = [(term, length - _shifts(term)) for term, length in loaded]
    for term, target in loaded:
        length = term.length(Context(x, term.deps, order))
        if abs(length - target) > 1e-9 * target:
            raise EquilibriumError(f"{model.file}: equilibrium did not converge: wire {term.name[5:]} is "
                                   f"{length:.9g} m long, its loaded length is {target:.9g} m")

    # grad: the gradient at x with the final unstretched lengths and preloads (from the solver)
    residual = np.zeros_like(grad)
    residual[free] = grad[free]
    if np.max(np.abs(residual), initial=0.0) > 1e-7 * weight:
        worst = np.argsort(-np.abs(residual))[:3]
        detail = ", ".join(f"{names[i]} ({residual[i]:.3g})" for i in worst)
        raise EquilibriumError(f"{model.file}: equilibrium did not converge: largest residual forces {detail}")

    matrices = linearise(model, x, terms)
    _check_stability(model, matrices, held)

    tensions, lengths, l0s = {}, {}, {}
    for name in wires:
        t = wire_terms[name]
        ctx = Context(x, t.deps, order)
        tensions[name] = t.tension(ctx)
        lengths[name] = t.length(ctx)
        l0s[name] = t.unstretched_length
    preloads = {s.name: np.array(s.preload) for s in terms if hasattr(s, "preload")}
    return Equilibrium(x=x, residual=residual, tensions=tensions, unstretched=l0s, lengths=lengths,
                       preloads=preloads, terms=terms, iterations=iterations, matrices=matrices,
                       held=[names[i] for i in held])


def _shifts(term) -> float:
    return (term.shift1 if term.clamp1 is not None else 0.0) + (term.shift2 if term.clamp2 is not None else 0.0)


def _find(terms, original):
    for t in terms:
        if t.name == original.name:
            return t
    raise KeyError(original.name)


def _float_root(model, float_id):
    from ..model.compiler import _root

    return _root(model.frames[float_id])


def _check_stability(model, matrices: Matrices, held):
    """A negative eigenvalue of K_eff means the equilibrium is a saddle: name its coordinates."""
    kff = matrices.block(matrices.K, "float", "float")
    if kff.size:
        w, v = np.linalg.eigh(kff)
        scale = max(np.max(np.abs(w)), 1.0)
        if w.min() <= 1e-12 * scale:
            names = [model.names[i] for i in matrices.float]
            k = int(np.argmin(w))
            coords = [names[i] for i in np.argsort(-np.abs(v[:, k]))[:3] if abs(v[i, k]) > 0.1]
            raise EquilibriumError(f"{model.file}: float coordinate(s) {', '.join(coords)} have no stiffness: "
                                   "a float needs a spring (or wire) along each free DOF")
    keff, _ = matrices.effective()
    mvv = matrices.block(matrices.M, "var", "var")
    w, v = scipy.linalg.eigh(keff, mvv)
    scale = max(np.max(np.abs(w)), 1e-300)
    bad = np.where(w < -1e-9 * scale)[0]
    if bad.size:
        k = bad[0]
        shape = v[:, k] / np.linalg.norm(v[:, k])
        names = [model.names[i] for i in matrices.var]
        top = [f"{names[i]} ({shape[i]:+.2f})" for i in np.argsort(-np.abs(shape))[:3] if abs(shape[i]) > 0.1]
        f = np.sqrt(-w[k]) / (2 * np.pi)
        raise EquilibriumError(f"{model.file}: the equilibrium is unstable (imaginary frequency {f:.4g}i Hz) "
                               f"in {', '.join(top)}")
