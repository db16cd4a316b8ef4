"""Static equilibrium: the minimum of the total potential over vars and floats.

Params (the support) are held at nominal. Newton's method with the exact
gradient and Hessian of every term, a Levenberg shift where the Hessian is not
positive definite, and a step limit. Around it, two design conditions are met
by iteration:

* loaded lengths: a wire given by its loaded length gets the unstretched length
  l0 = l / (1 + T/(E A)) from its equilibrium tension T, repeated until the
  loaded lengths are met (four wires on one body are statically indeterminate);
* flat springs (blades by default): the spring's preload is the load it carries with
  its strain Δ = 0, so a blade tip sits at its nominal position.

Both are solved together with the equilibrium, by Newton on the augmented system.
"""

from __future__ import annotations

import copy
import numbers
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..errors import EquilibriumError
from .elements import Spring
from .kinematics import Context, root_frame
from .linearise import Matrices, linearise
from .newton import (MAX_WORK, TIME_LIMIT, Budget, BudgetExhausted, ResidualCurvature, constrained_newton,
                     evaluation, force_tolerance, newton, newton_matrix, null_spaces)
from .potential import Difference, Potential
from .wire import Wire

MAX_CLAMP_ITERATIONS = 50
CURVATURE_PAYS = 4   # variants per unknown of the Newton system for which the nominal's curvature pays: it
                     # costs one full evaluation per unknown (once per process), and saves about half of one
                     # per variant; 4 leaves the margin of a few worker processes each building its own
MAX_CURVATURE_UNKNOWNS = 200   # above this the curvature (unknowns³ numbers: 64 MB here) is not built
MIN_EVALUATIONS = 20   # of all terms, whatever MAX_WORK allows: what a large model's search may take
ACCEPT = 1e4   # a residual within this many force tolerances is accepted (rounding-floor stops)


@dataclass
class Equilibrium:
    """The equilibrium state and the linearised model about it."""

    x: np.ndarray                 # all coordinates (m, rad), params at nominal
    residual: np.ndarray          # ∂V/∂q at x (N or N·m), zero on params and held coordinates
    tensions: dict[str, float]    # wire name -> tension (N)
    unstretched: dict[str, float]  # wire name -> l0 (m)
    lengths: dict[str, float]     # wire name -> length at equilibrium (m)
    preloads: dict[str, np.ndarray]  # spring name -> preload (internal slot order)
    terms: list                   # the energy terms as solved (l0, preloads, flexure shifts), in model order
    iterations: int
    matrices: Matrices
    held: list[str]               # coordinates held at nominal (unsupported bodies)

    originals: list = field(default_factory=list)  # the compiled model's terms, in the order of ``terms``
    evaluation: object = None     # the potential of ``terms`` evaluated at x (what K is): a variant's first step
    expected_variants: float = 0  # how many variants will be warm-started from this one (inf: many): whether
                                  # their first step is completed to second order (see _curvature)
    curvature: dict = field(default_factory=dict)    # structure -> newton.ResidualCurvature, built on first use
    null_spaces: dict = field(default_factory=dict)  # structure -> its Newton matrix's null spaces (or None)
    weight: float = 1.0           # the search's force scale (N): the total weight, at least 1

    def solved(self, term):
        """The solved copy of one of the compiled model's terms (same position in the list)."""
        for original, solved in zip(self.originals, self.terms):
            if original is term:
                return solved
        raise KeyError(term.name)

    @property
    def max_residual(self) -> float:
        return float(np.max(np.abs(self.residual))) if self.residual.size else 0.0


def work_budget(terms: int) -> int:
    """The default bound of an equilibrium search, in term evaluations: MAX_WORK, but at least
    MIN_EVALUATIONS evaluations of all terms (a 400-stage chain, 1200 terms, would get 3 of MAX_WORK)."""
    return max(MAX_WORK, MIN_EVALUATIONS * terms)


def solve_equilibrium(model, *, time_limit: float = TIME_LIMIT, max_work: int | None = None,
                      start: Equilibrium | None = None) -> Equilibrium:
    """Find the static equilibrium of a compiled model and linearise about it.

    ``start`` warm-starts the search from the equilibrium of a model of the same structure (a
    variant of it: same coordinates and terms, other parameter values): its free coordinates,
    the solved unstretched lengths of loaded wires, flat preloads and flexure shifts are the
    first iterate. The result is the same equilibrium, to the solver's tolerance, in fewer steps.

    The search is bounded: at most ``max_work`` term evaluations (energy evaluations × terms;
    default :func:`work_budget`) and ``time_limit`` seconds (wall clock, :func:`time.monotonic`), the clamp iterations
    included; a search that runs out raises :class:`EquilibriumError` saying which
    coordinates still carry force and which wires moved most.
    """
    budget = Budget(work_budget(len(model.terms)) if max_work is None else max_work, time_limit)
    try:
        return _solve(model, budget, start)
    except BudgetExhausted as exc:
        raise EquilibriumError(f"{model.file}: equilibrium not found within {exc}: "
                               f"{_diagnosis(model, budget)}") from None
    except FloatingPointError as exc:
        raise EquilibriumError(f"{model.file}: equilibrium search failed: {exc} "
                               f"({_diagnosis(model, budget)})") from None


def _diagnosis(model, budget) -> str:
    """Where a failed search stood: the coordinates with most force (in tolerances), the wires
    whose length moved most from the nominal geometry."""
    if budget.x is None:
        return "no iterate was reached"
    names = model.names
    free = [i for i, c in enumerate(model.coordinates) if c.kind in ("var", "float")]
    ratio = np.abs(budget.grad) / np.maximum(budget.tolerance, 1e-300)
    worst = [i for i in sorted(free, key=lambda i: -ratio[i])[:3] if ratio[i] > 1]
    parts = []
    if worst:
        parts.append("residual forces on " + ", ".join(f"{names[i]} ({budget.grad[i]:.3g})" for i in worst))
    else:
        parts.append("the step stalled with every force within tolerance")
    unmet = _unmet_design(budget)
    if unmet:
        parts.append("design conditions not met: " + ", ".join(unmet))
    moved = []
    for w in model.wires:
        t = w.term
        now = t.length(Context(budget.x, t.deps, model.order))
        moved.append((abs(now - w.nominal_length) / w.nominal_length, w.name, now, w.nominal_length))
    moved.sort(reverse=True)
    if moved and moved[0][0] > 1e-9:
        parts.append("wires changed length most: " +
                     ", ".join(f"{n} ({a:.9g} m, nominal {b:.9g} m)" for _, n, a, b in moved[:3]))
    parts.append(f"{budget.iterations} Newton iterations, {budget.evaluations} energy evaluations")
    return "; ".join(parts)


def _unmet_design(budget) -> list[str]:
    """The loaded lengths and flat strains a constrained search left above their tolerances (the
    three furthest, in tolerances), as text."""
    if budget.geometry is None:
        return []
    residuals, tolerances, loaded, flat = budget.geometry
    names = ([f"{term.name}'s loaded length off by {{:.3g}} (relative)" for term, _ in loaded]
             + [f"{spring.name}'s flat strain {slot} = {{:.3g}} (m or rad)" for spring, slot in flat])
    ratio = np.abs(residuals) / np.maximum(tolerances, 1e-300)
    worst = [k for k in np.argsort(-ratio, kind="stable")[:3] if ratio[k] > 1]
    return [names[k].format(residuals[k]) + f" at {ratio[k]:.3g}× its tolerance" for k in worst]


def _solve(model, budget, start=None) -> Equilibrium:
    order = model.order
    names = model.names
    terms = [shallow_copy(t) for t in model.terms]  # solved values go on copies; the compiled model stays nominal
    solved = {id(original): term for original, term in zip(model.terms, terms)}
    wire_terms = {w.name: solved[id(w.term)] for w in model.wires}
    flat_springs = [t for t in terms if isinstance(t, Spring) and t.flat_slots]
    for spring in flat_springs:
        spring.preload = np.array(spring.preload, dtype=float)
    flat = [(sp, slot) for sp in flat_springs for slot in sp.flat_slots]
    loaded = [(wire_terms[w.name], w.loaded_length, w.name) for w in model.wires if w.loaded_length is not None]

    held_owners = set(model.unsupported)
    held = [i for i, c in enumerate(model.coordinates) if c.owner in held_owners or
            (c.kind == "float" and _float_root(model, c.owner) in held_owners)]
    free = np.array([i for i, c in enumerate(model.coordinates)
                     if c.kind in ("var", "float") and i not in held], dtype=int)

    weight = max(sum(b.mass for b in model.bodies) * model.gravity, 1.0)
    x = model.nominal.copy()
    # wires with clamp ends: flexure points a = sqrt(E I / T) beyond the clamps, with the
    # equilibrium tension; a loaded length is then measured between the clamps
    clamped = [t for t in terms if isinstance(t, Wire) and (t.clamp1 is not None or t.clamp2 is not None)]
    for term in clamped:
        term.shift1 = term.shift2 = 0.0
    if start is not None:
        _warm_start(model, terms, x, free, loaded, flat_springs, clamped, start)
    iterations = 0
    potential = Potential(terms, x.shape[0], order)   # the index arrays of all evaluations of this search
    first = _first_evaluation(model, terms, x, start, budget) if start is not None else None
    for _ in range(MAX_CLAMP_ITERATIONS):
        targets = [(term, length - term.clamp_shift) for term, length, _ in loaded]
        if targets or flat:
            x, grad, its = constrained_newton(terms, x, free, targets, flat, order, weight, 1e-11 * weight, budget,
                                              potential, first,
                                              null=_null_spaces(start, terms, free, loaded, flat) if start is not None else False,
                                              curvature=_curvature(start, terms, free, loaded, flat, order) if first else None)
        else:
            x, grad, its = newton(terms, x, free, order, budget, potential, first,
                                  curvature=_curvature(start, terms, free, [], [], order) if first else None)
        first = None   # only the first search starts where the warm start's evaluation was
        iterations += its
        updates = []
        last = budget.evaluation_at(x)
        for term in clamped:
            tension = last.tension(term) if last is not None else term.tension(Context(x, term.deps, order))
            if tension <= 0:
                raise EquilibriumError(_slack_message(model, term.name, tension) +
                                       " (and its flexure points a = sqrt(E I / T) are undefined)")
            a = term.flexure_shift(tension)
            updates.append((term, a if term.clamp1 is not None else 0.0, a if term.clamp2 is not None else 0.0))
        change = max((max(abs(a1 - t.shift1), abs(a2 - t.shift2)) for t, a1, a2 in updates), default=0.0)
        if change < 1e-13:
            break  # x is the equilibrium of these shifts; the next update would move nothing
        for term, a1, a2 in updates:
            term.shift1, term.shift2 = a1, a2
    else:
        raise EquilibriumError(f"{model.file}: flexure points of clamped wires did not settle")
    # the solver's last evaluation was at x with these flexure shifts (the clamp loop stops
    # before changing them): its chords and poses serve the checks and the linearisation
    kept = budget.evaluation_at(x) if budget.x is x else None
    final = kept or evaluation(potential, x)
    if kept is None:   # evaluated afresh (the solver stopped where it started, or where it had been)
        grad = final.grad
    # every wire's length at once where all are batched (the same numbers as term by term)
    at_once = final.wire_lengths(list(wire_terms.values())) if wire_terms else None
    chords = ({name: float(a) for name, a in zip(wire_terms, at_once[0])} if at_once is not None
              else {name: final.length(t) for name, t in wire_terms.items()})
    for term, length, name in loaded:
        target = length - term.clamp_shift
        length = chords[name]
        if abs(length - target) > 1e-9 * target:
            raise EquilibriumError(f"{model.file}: equilibrium did not converge: wire {name} is "
                                   f"{length:.9g} m long, its loaded length is {target:.9g} m")

    # grad: the gradient at x with the final unstretched lengths and preloads (from the solver)
    residual = np.zeros_like(grad)
    residual[free] = grad[free]
    if kept is not None:   # the solver's last record is of this very iterate: its tolerance is at hand
        tolerance = budget.tolerance
    else:
        tolerance = force_tolerance(final.gabs, final.habs, x)
    # accepted within ACCEPT force tolerances of each coordinate (stiff models stop at their
    # rounding floor), or within the absolute 1e-7 × weight that sus has always accepted
    if np.any(np.abs(residual) > np.maximum(ACCEPT * tolerance, 1e-7 * weight)):
        budget.record(x, grad, ACCEPT * tolerance)
        raise EquilibriumError(f"{model.file}: equilibrium did not converge: {_diagnosis(model, budget)}")

    tensions, lengths, l0s = {}, {}, {}
    for name, t in wire_terms.items():
        tensions[name] = final.tension(t)
        lengths[name] = chords[name]
        l0s[name] = t.unstretched_length
    # a massless wire carries tension only: the stretch energy ½ k (l − l0)² would let it push
    slack = [(t.name, tensions[name]) for name, t in wire_terms.items() if not tensions[name] > 0]
    if slack:
        name, tension = min(slack, key=lambda s: s[1])
        others = f" (also slack: {', '.join(n for n, _ in slack if n != name)})" if len(slack) > 1 else ""
        raise EquilibriumError(_slack_message(model, name, tension) + others)

    # a variant's rounding scale is its start's when alike (linearise's ``like``: it decides only
    # which eigenvalues are rounding); the one-at-a-time path computes its own
    matrices = linearise(model, x, terms, final, like=start.matrices if start is not None else None)
    if not (np.all(np.isfinite(matrices.K)) and np.all(np.isfinite(matrices.M))):
        raise EquilibriumError(f"{model.file}: the linearised stiffness or mass matrix is not finite "
                               "(NaN or inf) at the equilibrium: check the model's parameters")
    _check_mass(model, matrices)
    _check_stability(model, matrices, held)
    preloads = {s.name: np.array(s.preload) for s in terms if isinstance(s, Spring)}
    return Equilibrium(x=x, residual=residual, tensions=tensions, unstretched=l0s, lengths=lengths,
                       preloads=preloads, terms=terms, iterations=iterations, matrices=matrices,
                       held=[names[i] for i in held], originals=list(model.terms), evaluation=final, weight=weight)


def _first_evaluation(model, terms, x, start: Equilibrium, budget) -> Difference | None:
    """The evaluation at the warm start ``x`` by difference from ``start``'s last one, when ``x`` is
    ``start.x`` and only a few terms hold other numbers than ``start``'s (a variant compiled on the
    nominal model shares every term a changed parameter does not reach; one as built holds copies
    of them with the nominal's solved lengths and preloads): the evaluation of those terms alone,
    old and new, instead of all of them. None where a full evaluation is as cheap."""
    reference = start.evaluation
    if reference is None or reference.x.shape != x.shape or not np.array_equal(reference.x, x):
        return None
    if (len(start.originals) != len(model.terms) or len(reference.potential.terms) != len(start.terms)
            or any(a is not b for a, b in zip(reference.potential.terms, start.terms))):
        return None
    changed = [k for k, (a, b) in enumerate(zip(model.terms, start.originals))
               if a is not b and not _same_numbers(terms[k], start.terms[k])]
    if 2 * len(changed) > len(terms):
        return None
    budget.spend(2 * len(changed))
    return Difference(reference, terms, changed)


def shallow_copy(term):
    """``copy.copy(term)`` (the same attributes, shared): for a plain class, its dictionary copied
    directly (a fifth of copy.copy's protocol, which a study pays per term and variant)."""
    cls = term.__class__
    if (cls.__reduce_ex__ is object.__reduce_ex__ and cls.__reduce__ is object.__reduce__
            and getattr(cls, "__getstate__", object.__getstate__) is object.__getstate__
            and not hasattr(cls, "__copy__") and not hasattr(cls, "__setstate__") and not hasattr(cls, "__slots__")
            and hasattr(term, "__dict__")):
        new = cls.__new__(cls)
        new.__dict__.update(term.__dict__)
        return new
    return copy.copy(term)


def _structure(terms, free, loaded, flat) -> tuple:
    """A search's unknowns and equations, by position in its terms (what a variant's search shares
    with its start's): the free coordinates, the loaded wires, the flat slots."""
    position = {id(t): k for k, t in enumerate(terms)}
    return (free.tobytes(), tuple(position[id(t)] for t, _, _ in loaded),
            tuple((position[id(s)], slot) for s, slot in flat)), position


def _start_system(start: Equilibrium, position, loaded, flat) -> tuple[list, list]:
    """A variant's loaded wires and flat slots as ``start``'s own terms (``position``: the variant's
    terms' places, those of ``start.terms``), the targets ``start``'s solved lengths."""
    return ([(start.terms[position[id(t)]], start.lengths[name]) for t, _, name in loaded],
            [(start.terms[position[id(s)]], slot) for s, slot in flat])


def _null_spaces(start: Equilibrium, terms, free, loaded, flat):
    """The null spaces of ``start``'s own Newton matrix at its solution (the nominal's, for a
    variant's search: ``terms`` position by position as ``start.terms``), from one SVD on first use,
    kept on it; None where that matrix is regular or ``start`` kept no evaluation. They seed every
    variant's minimum-norm solves (newton.minimum_norm_solver), so each variant's numbers depend on
    the nominal and the variant only, not on the variants a process solved before it."""
    key, position = _structure(terms, free, loaded, flat)
    if key not in start.null_spaces:
        kept = None
        if start.evaluation is not None and getattr(start.evaluation, "hess", None) is not None:
            kept = null_spaces(newton_matrix(start.evaluation, free, *_start_system(start, position, loaded, flat),
                                             start.weight))
        start.null_spaces[key] = kept
    return start.null_spaces[key]


def _curvature(start: Equilibrium, terms, free, loaded, flat, order) -> ResidualCurvature | None:
    """``start``'s :class:`~.newton.ResidualCurvature` for a variant's search (``terms``: the variant's,
    position by position as ``start.terms``), built from ``start`` alone on first use and kept on it
    (per structure: designed and as-built variants have their own). Its unknowns are this search's:
    the same free coordinates, loaded wires and flat slots, at ``start``'s solution (the targets its
    solved lengths). None where it would not pay: fewer than CURVATURE_PAYS expected variants per
    unknown, or more than MAX_CURVATURE_UNKNOWNS unknowns (a 100-stage chain's 800: 4 GB). Whether
    it is built depends on the model and the expected number only, so every process of a study
    decides alike."""
    unknowns = free.size + len(loaded) + len(flat)
    if unknowns > MAX_CURVATURE_UNKNOWNS or not start.expected_variants >= CURVATURE_PAYS * unknowns:
        return None
    key, position = _structure(terms, free, loaded, flat)
    if key not in start.curvature:
        start.curvature[key] = ResidualCurvature(start.terms, start.x, free, *_start_system(start, position, loaded, flat),
                                                 order)
    return start.curvature[key]


def _same_numbers(a, b) -> bool:
    """Whether two terms (the solvers' copies) hold the same numbers, so the same energy: of one
    class, every attribute the same object (a shallow copy shares its original's) or an equal
    number, string, tuple or array; which preload slots are flat is not in the energy. Anything
    else (another frame, another loss table) counts as different."""
    if type(a) is not type(b) or vars(a).keys() != vars(b).keys():
        return False
    for key, value in vars(a).items():
        other = vars(b)[key]
        if value is other or key == "flat_slots":
            continue
        if isinstance(value, np.ndarray) and isinstance(other, np.ndarray):
            if value.shape != other.shape or not np.array_equal(value, other):
                return False
        elif isinstance(value, numbers.Real) and isinstance(other, numbers.Real):   # floats, numpy scalars
            if isinstance(value, bool) != isinstance(other, bool) or value != other:
                return False
        elif isinstance(value, (str, tuple)) and type(value) is type(other):
            if value != other:
                return False
        else:
            return False
    return True


def _warm_start(model, terms, x, free, loaded, flat_springs, clamped, start: Equilibrium):
    """Take the first iterate from ``start``, the equilibrium of a variant of the same structure:
    its free coordinates and the quantities the solver itself determines (loaded wires'
    unstretched lengths, flat preloads, flexure shifts); every other value stays the model's."""
    if start.x.shape != x.shape or len(start.terms) != len(terms):
        raise ValueError("warm start from an equilibrium of another structure")
    x[free] = start.x[free]
    previous = {id(new): old for new, old in zip(terms, start.terms)}
    for term, _, _ in loaded:
        term.unstretched_length = previous[id(term)].unstretched_length
    for spring in flat_springs:
        spring.preload[list(spring.flat_slots)] = np.asarray(previous[id(spring)].preload)[list(spring.flat_slots)]
    for term in clamped:
        term.shift1, term.shift2 = previous[id(term)].shift1, previous[id(term)].shift2


def _slack_message(model, term_name: str, tension: float) -> str:
    return (f"{model.file}: {term_name} is slack/in compression (tension {tension:.3g} N) at the "
            "equilibrium: a wire cannot push")


def _float_root(model, float_id) -> str:
    return root_frame(model.frames[float_id]).name


def _check_mass(model, matrices: Matrices):
    """M over the vars must be positive definite: a too large (or negative) inertial coupling
    makes it indefinite, and the modes would be meaningless."""
    mvv = matrices.block(matrices.M, "var", "var")
    if mvv.size == 0:
        return
    diag = np.diag(mvv)
    if np.all(diag > 0):
        d = np.sqrt(diag)  # on the diagonally scaled M: bodies of 1e-6 and 1e4 kg side by side are fine
        scaled = mvv / np.outer(d, d)
        try:   # every eigenvalue above 1e-12 if this factorises: a fraction of the eigen-solve
            np.linalg.cholesky(scaled - 1e-12 * np.eye(diag.size))
            return
        except np.linalg.LinAlgError:
            pass
        w, v = np.linalg.eigh(scaled)
        if w.min() > 1e-12:
            return
    else:
        w, v = np.linalg.eigh(mvv)
    k = int(np.argmin(w))
    names = [model.names[i] for i in matrices.var]
    coords = [names[i] for i in np.argsort(-np.abs(v[:, k]))[:3] if abs(v[i, k]) > 0.1]
    touching = {model.names[g] for g in np.array(matrices.var)[np.abs(v[:, k]) > 0.1]}
    couplings = [c.name for c in model.inertias if c.__class__.__name__ == "InertialCoupling"
                 and touching & {model.names[g] for g in c.deps}]
    why = (f": inertial coupling(s) {', '.join(couplings)} exceed the masses they couple (|c| must stay "
           "below √(m_A m_B) along their direction)" if couplings else "")
    raise EquilibriumError(f"{model.file}: the mass matrix is not positive definite (eigenvalue {w[k]:.3g} "
                           f"of M scaled to a unit diagonal) in {', '.join(coords)}{why}")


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
    try:   # K_eff positive definite (M is): every eigenvalue of K e = ω² M e is positive (Sylvester's
        np.linalg.cholesky(keff)   # law of inertia), so none is below −1e-9 of the largest: stable
        return
    except np.linalg.LinAlgError:
        pass   # a zero or negative eigenvalue (free bodies, a saddle): the eigenvalues decide
    mvv = matrices.block(matrices.M, "var", "var")
    try:
        # the eigenvalues decide; the shapes only name an unstable one (a third of the cost)
        w = scipy.linalg.eigh(keff, mvv, eigvals_only=True)
    except np.linalg.LinAlgError:
        masses = np.diag(mvv)
        raise EquilibriumError(f"{model.file}: the eigenvalue problem K e = ω² M e could not be solved: the "
                               f"masses and inertias span {masses.min():.3g} to {masses.max():.3g} (kg, kg·m²), "
                               "too many orders of magnitude (check their units)") from None
    scale = max(np.max(np.abs(w)), 1e-300)
    bad = np.where(w < -1e-9 * scale)[0]
    if bad.size:
        w, v = scipy.linalg.eigh(keff, mvv)
        k = int(np.argmin(w))
        shape = v[:, k] / np.linalg.norm(v[:, k])
        names = [model.names[i] for i in matrices.var]
        top = [f"{names[i]} ({shape[i]:+.2f})" for i in np.argsort(-np.abs(shape))[:3] if abs(shape[i]) > 0.1]
        f = np.sqrt(-w[k]) / (2 * np.pi)
        raise EquilibriumError(f"{model.file}: the equilibrium is unstable (imaginary frequency {f:.4g}i Hz) "
                               f"in {', '.join(top)}")
