"""Exact parameter derivatives of the linearised model, by the complex step through the equilibrium.

For a real function f, f'(p) = Im f(p + i h) / h to rounding for h → 0 (h = 1e-30 here): no
difference is taken, so nothing cancels (J. R. R. A. Martins, P. Sturdza and J. J. Alonso,
"The Complex-Step Derivative Approximation", ACM Trans. Math. Software 29, 2003). The model is
compiled with one parameter at p + i h (the parameter expressions, frames, wires and blades carry
the complex value), and its energy terms are evaluated one by one on their jets at complex
coordinates: the Hessian H + i h dH/dp comes out of one evaluation.

The equilibrium moves with p. Its unknowns z are the free coordinates (vars and floats not held),
the unstretched lengths of wires given by their loaded length and the flat springs' preload
components; its equations R(z, p) = 0 are ∂V/∂q = 0 on the free coordinates, l_j = L_j − (the
flexure shifts at clamps) and Δ_k = 0 (the equilibrium's design conditions,
:mod:`sus_cli.mechanics.equilibrium`). The implicit-function theorem gives

    dz/dp = −(∂R/∂z)⁻¹ ∂R/∂p,

with ∂R/∂p = Im R(z*, p + i h)/h, ∂R/∂z exact: the Hessian, the wires' length gradients, the
flat springs' strain gradients, and ∂(∂V/∂q)/∂l0, ∂(∂V/∂q)/∂f by a complex step in that one term.
Where the statics are indeterminate (four wires on one body: a self-stress), ∂R/∂z is singular and
dz/dp is its minimum-norm solution in (dx, d(l0 − L), df), the rule by which the solver picks the
equilibrium itself (:func:`~sus_cli.mechanics.newton.constrained_newton`; exact when the design is
symmetric under the self-stress pattern, as a parameter shared by mirrored copies keeps it). The
flexure shifts a = √(E I / T) at clamps follow the tension: their derivative is iterated with z's,
as the solver iterates the shifts themselves. Then the Hessian at the stepped state
(z* + i h dz/dp, p + i h) is H + i h (∂H/∂p + ∂H/∂z dz/dp): the total derivative, and the
static condensation of the floats of it (complex arithmetic, rational in the entries) is that of
the condensed stiffness.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import EquilibriumError
from .elements import Spring, relative_pose
from .kinematics import Context
from .wire import Wire

STEP = 1e-30          # the imaginary step h (relative to nothing: the derivative's rounding does not depend on it)
MAX_SHIFT_ITERATIONS = 50
SINGULAR = 1e-14      # singular values of the row-scaled equilibrium Jacobian below this (relative): a self-stress
SHIFT_SETTLED = 1e-11  # change of the flexure shifts' derivatives, relative to the largest, that ends their iteration


@dataclass
class Derivatives:
    """dK/dp and dM/dp of the linearised model (over all coordinates; K the potential's Hessian)."""

    K: np.ndarray         # N/m per unit of p
    M: np.ndarray         # kg per unit of p
    K_condensed: np.ndarray   # of the static condensation over (vars | params): d(K_vv − K_vf K_ff⁻¹ K_fv)/dp
    state: np.ndarray     # dq*/dp of all coordinates (params and held coordinates: their nominal's)
    K_value: np.ndarray   # the real parts: the Hessian at the equilibrium, the same as the solver's to rounding
    M_value: np.ndarray


def hessian(terms, x: np.ndarray, order) -> tuple[np.ndarray, np.ndarray]:
    """Gradient and Hessian of Σ terms at ``x`` (complex), each term on its own jets."""
    n = x.shape[0]
    grad = np.zeros(n, dtype=complex)
    hess = np.zeros((n, n), dtype=complex)
    shared: dict = {}
    for term in terms:
        idx = np.array(term.deps, dtype=int)
        e = term.energy(Context(x, term.deps, order, shared))
        grad[idx] += e.grad
        hess[np.ix_(idx, idx)] += e.hess
    return grad, hess


def mass_matrix(inertias, x: np.ndarray, order) -> np.ndarray:
    """Σ of the kinetic-energy terms' local mass matrices at ``x`` (kg, kg·m²), complex."""
    n = x.shape[0]
    mass = np.zeros((n, n), dtype=complex)
    shared: dict = {}
    for inertia in inertias:
        idx = np.array(inertia.deps, dtype=int)
        mass[np.ix_(idx, idx)] += inertia.local_matrix(Context(x, list(idx), order, shared))
    return mass


def condensed(mat: np.ndarray, kept: np.ndarray, floats: np.ndarray) -> np.ndarray:
    """K_kk − K_kf K_ff⁻¹ K_fk (complex symmetric: the same Schur complement as
    :meth:`~sus_cli.mechanics.linearise.Matrices.condensed`, in complex arithmetic)."""
    out = mat[np.ix_(kept, kept)]
    if floats.size == 0:
        return out
    return out - mat[np.ix_(kept, floats)] @ scipy.linalg.solve(mat[np.ix_(floats, floats)],
                                                                mat[np.ix_(floats, kept)])


def derivatives(model, equilibrium, stepped, step: float = STEP) -> Derivatives:
    """dK/dp, dM/dp of ``model`` at ``equilibrium``, where ``stepped`` is the same model compiled
    with one parameter at p + i ``step`` (same coordinates and terms, in the same order)."""
    _check_structure(model, stepped)
    names = model.names
    held = {names.index(name) for name in equilibrium.held}
    free = np.array([i for i, c in enumerate(model.coordinates) if c.kind in ("var", "float") and i not in held],
                    dtype=int)
    state = _State(model, equilibrium, stepped, free, step)
    dz = np.zeros(state.size)
    previous = np.inf
    # the shifts' derivatives follow the tensions, as the solver's shifts do: iterated until they
    # settle, or stop changing by less than before (their rounding floor: rates that are 0 in exact
    # arithmetic, a wire's length for its tension, say, go about at ~1e-13)
    for iteration in range(MAX_SHIFT_ITERATIONS):
        dz = state.solve()
        state.set(dz)
        new = state.shift_derivatives()
        change = float(np.max(np.abs(new - state.shift_rates), initial=0.0))
        state.shift_rates = new
        if change <= SHIFT_SETTLED * np.max(np.abs(new), initial=0.0) or (iteration >= 2 and change >= previous):
            break
        previous = change
    else:
        raise EquilibriumError(f"{model.file}: the derivatives of the flexure shifts did not settle")
    if state.clamped:   # dz of the shifts' last derivatives
        dz = state.solve()
    state.set(dz)
    _, k = hessian(state.terms, state.x, model.order)
    m = mass_matrix(stepped.inertias, state.x, model.order)
    k, m = 0.5 * (k + k.T), 0.5 * (m + m.T)
    kept = np.r_[model.indices("var"), model.indices("param")].astype(int)
    kc = condensed(k, kept, model.indices("float"))
    return Derivatives(K=k.imag / step, M=m.imag / step, K_condensed=kc.imag / step, state=state.x.imag / step,
                       K_value=k.real, M_value=m.real)


def _check_structure(model, stepped):
    same = (stepped.names == model.names and len(stepped.terms) == len(model.terms)
            and all(type(a) is type(b) and a.deps == b.deps for a, b in zip(model.terms, stepped.terms)))
    if not same:
        raise ValueError("the stepped model has other coordinates or terms than the model")


class _State:
    """The stepped model's terms at the equilibrium's design values, and the equilibrium's
    unknowns z = (free coordinates, loaded wires' l0, flat preload components), set to
    z* + i h dz (:meth:`set`)."""

    def __init__(self, model, equilibrium, stepped, free, step):
        self.model, self.free, self.step = model, free, step
        solved = equilibrium.terms   # in the model's order, as the stepped model's terms
        self.terms = [copy.copy(t) for t in stepped.terms]
        for term in self.terms:
            if isinstance(term, Spring):
                term.preload = np.array(term.preload, dtype=complex)
        position = {id(t): k for k, t in enumerate(stepped.terms)}
        self.loaded = []   # (term, its solved l0, loaded length L: complex)
        for w in stepped.wires:
            if w.loaded_length is not None:
                k = position[id(w.term)]
                self.loaded.append((self.terms[k], solved[k].unstretched_length, w.loaded_length))
        self.flat = []     # (spring, slot, solved preload component)
        self.clamped = []  # (wire, solved shift1, solved shift2)
        for k, term in enumerate(self.terms):
            if isinstance(term, Spring) and term.flat_slots:
                self.flat += [(term, slot, float(np.real(solved[k].preload[slot]))) for slot in term.flat_slots]
            if isinstance(term, Wire) and (term.clamp1 is not None or term.clamp2 is not None):
                self.clamped.append((term, solved[k].shift1, solved[k].shift2))
        self.shift_rates = np.zeros(len(self.clamped))   # d a/dp of each clamped wire's flexure shift
        self.x0 = np.asarray(stepped.nominal, dtype=complex).copy()   # params and held coordinates: p's
        self.x0[free] = equilibrium.x[free]
        self.size = free.size + len(self.loaded) + len(self.flat)
        self.set(np.zeros(self.size))

    def set(self, dz):
        """The stepped state: z* + i h dz, the flexure shifts + i h (their derivatives)."""
        nf, nl, h = self.free.size, len(self.loaded), self.step
        self.x = self.x0.copy()
        self.x[self.free] += 1j * h * dz[:nf]
        for j, (term, l0, _) in enumerate(self.loaded):
            term.unstretched_length = l0 + 1j * h * dz[nf + j]
        for m, (spring, slot, f) in enumerate(self.flat):
            spring.preload[slot] = f + 1j * h * dz[nf + nl + m]
        for j, (term, a1, a2) in enumerate(self.clamped):
            rate = 1j * h * self.shift_rates[j]
            term.shift1 = a1 + rate if term.clamp1 is not None else a1
            term.shift2 = a2 + rate if term.clamp2 is not None else a2

    def _targets(self):
        """The loaded lengths between the flexure points: L − (the shifts at clamps), complex."""
        return np.array([length - t.clamp_shift for t, _, length in self.loaded], dtype=complex)

    def solve(self) -> np.ndarray:
        """dz/dp = −(∂R/∂z)⁻¹ ∂R/∂p, with the shifts' current derivatives in ∂R/∂p."""
        h, order = self.step, self.model.order
        self.set(np.zeros(self.size))
        grad, hess = hessian(self.terms, self.x, order)
        targets = self._targets()
        nf, nl, nfl = self.free.size, len(self.loaded), len(self.flat)
        col = {g: k for k, g in enumerate(self.free)}
        jac = np.zeros((self.size, self.size))
        jac[:nf, :nf] = hess.real[np.ix_(self.free, self.free)]
        res = np.zeros(self.size, dtype=complex)
        res[:nf] = grad[self.free]
        for j, (term, _, _) in enumerate(self.loaded):
            length, gl = term.length_gradient(Context(self.x, term.deps, order))
            res[nf + j] = length - targets[j]
            self._row(jac, nf + j, term.deps, gl, col)
            jac[:nf, nf + j] = self._column(term, "unstretched_length", None)
        for m, (spring, slot, _) in enumerate(self.flat):
            delta = relative_pose(spring.frame_a, spring.frame_b, Context(self.x, spring.deps, order))
            res[nf + nl + m] = delta.val[slot]
            self._row(jac, nf + nl + m, spring.deps, delta.grad[slot], col)
            jac[:nf, nf + nl + m] = self._column(spring, "preload", slot)
        rhs = -res.imag / h
        # the solver's unknowns: the loaded wires' u = l0 − (L − shifts), whose minimum-norm value
        # picks the self-stress; du = dl0 − d(L − shifts). The force rows scaled by 1/√|H_ii| (a
        # wire's axial 1e6 N/m beside a yaw's 1e-3 N·m/rad), the length rows relative: the same
        # solutions, and a self-stress's singular value at 1e-21…1e-18 of the largest, below the
        # softest physical direction's (quad-full's blade tips: 2e-13; quad 1e-11, toy 2e-9). The
        # unknowns are not scaled: the minimum norm is the solver's, in (dx, du, df) (scaling them
        # too made the toy model's derivatives worse, 1e-6 against 6e-8 of Richardson differences).
        d_target = targets.imag / h
        d = np.sqrt(np.abs(hess.real.diagonal()[self.free]))
        d[~(d > 0)] = 1.0
        rows = np.r_[1.0 / d, 1.0 / np.real(targets), np.ones(nfl)]
        dz = scipy.linalg.lstsq(jac * rows[:, None], (rhs - jac[:, nf:nf + nl] @ d_target) * rows,
                                cond=SINGULAR, lapack_driver="gelsd")[0]
        dz[nf:nf + nl] += d_target
        return dz

    @staticmethod
    def _row(jac, row, deps, gradient, col):
        for k, g in enumerate(deps):
            if g in col:
                jac[row, col[g]] = np.real(gradient[k])

    def _column(self, term, attribute, slot):
        """∂(∂V/∂q_free)/∂(one attribute of one term), by a complex step of that term alone (no other
        term depends on it), less the term's own imaginary part at this state (its p-derivative)."""
        own = copy.copy(term)
        value = np.array(getattr(term, attribute), dtype=complex)
        if slot is None:
            value = value + 1j * self.step
        else:
            value[slot] += 1j * self.step
        setattr(own, attribute, value if slot is not None else value[()])
        g = np.zeros(self.x.shape[0])
        before = term.energy(Context(self.x, term.deps, self.model.order)).grad.imag
        after = own.energy(Context(self.x, own.deps, self.model.order)).grad.imag
        g[list(term.deps)] = (after - before) / self.step
        return g[self.free]

    def shift_derivatives(self) -> np.ndarray:
        """d a/dp of each clamped wire's flexure shift a = √(E I/T), from its tension at the state set."""
        out = np.zeros(len(self.clamped))
        for j, (term, _, _) in enumerate(self.clamped):
            tension = term.tension(Context(self.x, term.deps, self.model.order))
            out[j] = np.imag(term.flexure_shift(tension)) / self.step
        return out
