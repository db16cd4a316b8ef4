"""Static equilibrium: the minimum of the total potential over vars and floats.

Params (the support) are held at nominal. Newton's method with the exact
gradient and Hessian of every term, a Levenberg shift where the Hessian is not
positive definite, and a step limit. Around it, two design conditions are met
by iteration (DESIGN.md "Declaring geometry"):

* loaded lengths: a wire given by its loaded length gets the unstretched length
  l0 = l / (1 + T/(E A)) from its equilibrium tension T, repeated until the
  loaded lengths are met (four wires on one body are statically indeterminate);
* flat springs (blades by default): the tip float is held at its nominal
  position and the spring's preload is set to the load it carries there.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .assemble import Matrices, linearise, potential
from .errors import EquilibriumError
from .kinematics import Context

MAX_NEWTON = 200
MAX_OUTER = 60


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
        if np.max(np.abs(trial[free] - x[free])) < 1e-15 * max(1.0, np.max(np.abs(x))):
            x, energy, grad, hess = trial, e2, g2, h2
            return x, grad, it
        x, energy, grad, hess = trial, e2, g2, h2
    return x, grad, MAX_NEWTON


def solve_equilibrium(model) -> Equilibrium:
    """Find the static equilibrium of a compiled model and linearise about it."""
    order = model.order
    names = model.names
    terms = [dataclasses.replace(t) if hasattr(t, "__dataclass_fields__") else t for t in model.terms]
    wires = {w.name: w for w in model.wires}
    wire_terms = {w.name: t for w, t in ((w, _find(terms, w.term)) for w in model.wires)}
    flat = [t for t in terms if getattr(t, "flat_slots", ())]
    for s in flat:
        s.preload = np.array(s.preload, dtype=float)

    held_owners = set(model.unsupported)
    held = [i for i, c in enumerate(model.coordinates) if c.owner in held_owners or
            (c.kind == "float" and _float_root(model, c.owner) in held_owners)]
    pinned = sorted({s.frame_b.free[slot] for s in flat for slot in s.flat_slots})
    free = np.array([i for i, c in enumerate(model.coordinates)
                     if c.kind in ("var", "float") and i not in held and i not in pinned], dtype=int)

    weight = sum(b.mass for b in model.bodies) * model.gravity
    tol = 1e-11 * max(weight, 1.0)
    x = model.nominal.copy()
    total_iterations = 0
    for outer in range(1, MAX_OUTER + 1):
        x, grad, its = _newton(terms, x, free, order, tol)
        total_iterations += its
        changed = 0.0
        # flat springs: preload = load carried with the tip at nominal
        for s in flat:
            for slot in s.flat_slots:
                g = s.frame_b.free[slot]
                s.preload[slot] += grad[g]
                changed = max(changed, abs(grad[g]) / max(weight, 1.0))
        # loaded lengths
        for name, w in wires.items():
            if w.loaded_length is None:
                continue
            t = wire_terms[name]
            ctx = Context(x, t.deps, order)
            tension = t.tension(ctx)
            new_l0 = w.loaded_length / (1.0 + tension / (t.youngs_modulus * t.area))
            changed = max(changed, abs(new_l0 - t.unstretched_length) / w.loaded_length)
            t.unstretched_length = new_l0
        if changed < 1e-13:
            break
    else:
        raise EquilibriumError(f"{model.file}: equilibrium did not converge: loaded lengths and blade "
                               f"preloads still changing after {MAX_OUTER} iterations")

    _, grad, _ = potential(terms, x, order, hessian=False)
    residual = np.zeros_like(grad)
    solved = np.array(sorted(set(free.tolist()) | set(pinned)), dtype=int)
    residual[solved] = grad[solved]
    if np.max(np.abs(residual), initial=0.0) > 1e-6 * max(weight, 1.0):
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
                       preloads=preloads, terms=terms, iterations=total_iterations, matrices=matrices,
                       held=[names[i] for i in held])


def _find(terms, original):
    for t in terms:
        if t.name == original.name:
            return t
    raise KeyError(original.name)


def _float_root(model, float_id):
    from .compiler import _root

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
