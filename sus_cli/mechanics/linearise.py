"""Master matrices over (vars | floats | params), split by loss tag, and the Schur complement.

K_master is the exact Hessian of the total potential at a point, assembled
term by term. Each lossy elastic part is kept under its tag
(``wire UIM.+x-y/stretch``); ``K_lossless = K − Σ parts`` holds gravity and the
tension/preload × geometry terms (the "Dissipation Dilution" split of Barton's
"Suspension Dynamics Modeling for (TAMA and) LIGO and KAGRA").

:meth:`Matrices.condensed` is the one place where the massless floats are eliminated.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

from .kinematics import Context
from .potential import Evaluation, Potential


@dataclass
class Part:
    """One lossy stiffness contribution: a local block, its loss model and temperature.

    ``kind`` is "elastic" (part of the real stiffness, becomes K_j (1 + i φ)) or
    "bending" (loss only, adds i φ B_b: the flexure geometry already holds the real part).
    """

    tag: str            # e.g. "wire fibre.+x+y/bending lower"
    element: str        # "wire fibre.+x+y"
    group: str          # "wire fibre" (the declared element; mirrored copies share it)
    part: str           # "stretch", "torsion", "bending upper", "elastic", ...
    kind: str           # "elastic" or "bending"
    family: str         # the part's loss entry: "stretch", "torsion", "bending" or "elastic"
    idx: np.ndarray     # global coordinate indices of the block
    local: np.ndarray   # the block, N/m ...
    loss: object = None      # sus_cli.losses.Loss, or None (lossless: not in the budget)
    context: object = None   # sus_cli.losses.LossContext
    temperature: float = 290.0

    def phi(self, f) -> np.ndarray:
        """φ(f) of this part; a loss angle above 1 is refused (the small-loss model, K (1 + iφ),
        does not hold there: such a value comes from numbers that are wrong)."""
        if self.loss is None:
            return np.zeros(np.shape(f))
        f = np.asarray(f, dtype=float)
        value = self.loss.phi(f, self.context)
        if np.any(value > 1):
            k = int(np.argmax(value))
            raise self.context.error(f"loss angle {np.max(value):.3g} at {np.ravel(f)[k] if f.ndim else f:g} Hz "
                                     "is above 1, where the small-loss model does not hold: check the numbers "
                                     "of its material and loss")
        return value


@dataclass
class DamperPart:
    """One damper's block of the damping matrix G (N·s/m, N·m·s/rad) and its temperature."""

    element: str          # "damper IRM-IM"
    group: str            # the declared element (mirrored copies share it)
    idx: np.ndarray       # global coordinate indices of the block
    local: np.ndarray
    temperature: float    # K


@dataclass
class Matrices:
    """Linearised model about an equilibrium, all over the full coordinate list.

    K      real stiffness (exact Hessian of the potential), N/m, N/rad, N·m/rad
    parts  lossy parts (built on first use): elastic ones are inside K (K_lossless = K − Σ elastic parts),
           bending ones add only an imaginary part
    M      mass matrix (kg, kg·m²); zero on floats; on params only through inertial couplings
    G      damping matrix of the dampers (N·s/m ...); ``dampers`` lists them one by one
    """

    K: np.ndarray
    loss_parts: object   # the list of Part, or a function that builds it (on first use of ``parts``)
    M: np.ndarray
    G: np.ndarray
    var: np.ndarray
    float: np.ndarray
    param: np.ndarray
    dampers: list = field(default_factory=list)   # DamperPart per damper
    magnitude: np.ndarray = None  # Σ over terms of each term's largest entry, on its block: rounding scale
    magnitude_basis: np.ndarray = None  # linearise.rounding_basis where ``magnitude`` was computed (for ``like``)
    K_dynamic: np.ndarray = None  # real stiffness of the dynamics only (SUMCON's heat links), or None
    _condensed: np.ndarray = field(default=None, init=False, repr=False, compare=False)  # condensed(K), once
    _kept: np.ndarray = field(default=None, init=False, repr=False, compare=False)  # (vars | params), once

    @property
    def parts(self) -> list:
        """The lossy parts (:class:`Part`), built when first asked: the frequencies of a study
        need only K, M and the rounding scale; Q, transfer functions and noise need the parts."""
        if callable(self.loss_parts):
            self.loss_parts = self.loss_parts()
        return self.loss_parts

    def dynamic(self) -> "Matrices":
        """The matrices the dynamics (tf, noise, state space) sees: K plus ``K_dynamic``, the real
        stiffness that SUMCON's heat links add to its complex Kc but not to its potential."""
        if self.K_dynamic is None:
            return self
        # the parts are shared, not built again for the copy (the dynamics needs them anyway)
        return dataclasses.replace(self, K=self.K + self.K_dynamic, K_dynamic=None, loss_parts=self.parts)

    @property
    def n(self) -> int:
        return self.K.shape[0]

    @property
    def K_lossless(self) -> np.ndarray:
        out = self.K.copy()
        for p in self.parts:
            if p.kind == "elastic":
                out[np.ix_(p.idx, p.idx)] -= p.local
        return out

    @property
    def kept(self) -> np.ndarray:
        """The coordinates the condensation keeps, vars then params (indices)."""
        if self._kept is None:
            self._kept = np.concatenate((self.var, self.param)).astype(int)
        return self._kept

    def block(self, mat, rows: str, cols: str) -> np.ndarray:
        """``mat`` over the ``rows`` × ``cols`` coordinates ("var", "float", "param")."""
        return _block(mat, getattr(self, rows), getattr(self, cols))

    def condensed(self, mat=None) -> np.ndarray:
        """The floats eliminated: S = A_rr − A_rf A_ff⁻¹ A_fr over r = (vars | params).

        This is the one Schur complement of the package (the static condensation of the
        massless floats, "Suspension Modeling in Mathematica"): every analysis that works
        without floats takes its blocks from here. ``mat`` defaults to the real stiffness;
        a complex K(f) works the same way (A_ff is symmetric, not Hermitian).
        """
        mat = self.K if mat is None else mat
        kept = self.kept
        out = _block(mat, kept, kept)
        if self.float.size == 0:
            return out
        return out + _block(mat, kept, self.float) @ self.relaxation(mat)

    def relaxation(self, mat=None) -> np.ndarray:
        """R = −A_ff⁻¹ A_fr: how the floats follow the vars and params statically (nf × (nv + np)).

        A displacement v over (vars | params) extends to the floats as R v; a generalised
        force f over all coordinates condenses onto (vars | params) as f_r + Rᵀ f_f.
        """
        mat = self.K if mat is None else mat
        kept = self.kept
        if self.float.size == 0:
            return np.zeros((0, kept.size), dtype=mat.dtype)
        return -solve_symmetric(_block(mat, self.float, self.float), _block(mat, self.float, kept))

    def effective(self, mat=None):
        """(K_eff over vars, K_vp(eff) vars × params): the var rows of :meth:`condensed` (of K's,
        computed once: the stability check and the modes both ask; each caller gets its own copy)."""
        if mat is None:
            if self._condensed is None:
                self._condensed = self.condensed()
            s = self._condensed
        else:
            s = self.condensed(mat)
        nv = self.var.size
        return s[:nv, :nv].copy(), s[:nv, nv:].copy()

    def extend(self, shapes: np.ndarray, mat=None) -> np.ndarray:
        """Shapes over the vars (nv or nv × k) → over all coordinates, floats relaxed, params 0."""
        shapes = np.asarray(shapes)
        out = np.zeros((self.n,) + shapes.shape[1:], dtype=np.result_type(shapes, float))
        out[self.var] = shapes
        if self.float.size:
            out[self.float] = self.relaxation(mat)[:, :self.var.size] @ shapes
        return out

    def condense_force(self, force: np.ndarray, mat=None) -> np.ndarray:
        """A generalised force over all coordinates → the equivalent force on the vars."""
        force = np.asarray(force)
        out = force[self.var]
        if self.float.size:
            out = out + self.relaxation(mat)[:, :self.var.size].T @ force[self.float]
        return out


def _block(mat: np.ndarray, rows, cols) -> np.ndarray:
    """``mat[np.ix_(rows, cols)]`` for index arrays (the same copy, without np.ix_'s checks)."""
    if (isinstance(rows, np.ndarray) and isinstance(cols, np.ndarray) and rows.ndim == cols.ndim == 1
            and rows.dtype.kind == cols.dtype.kind == "i"):
        return mat[rows[:, None], cols]
    return mat[np.ix_(rows, cols)]


def solve_symmetric(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``scipy.linalg.solve(a, b, assume_a="sym")``: for finite real matrices the LAPACK calls it
    makes (scipy 1.17: ?sytrf on the upper triangle with the optimal work size, then ?sytrs; a 1 × 1
    it divides), so the same numbers, in its C order, without its checks and condition estimate
    (nine tenths of the time for a quad's six floats). Whether the installed scipy makes these calls
    is checked once per process on a test system (an older scipy calls ?sysv, whose ?sytrs2 rounds
    otherwise): if not, scipy's own solve, as for anything else and a singular ``a`` (its errors and
    warnings). tests/test_variant_linearise.py checks the two agree to the bit."""
    if (a.dtype == np.float64 and b.dtype == np.float64 and b.ndim == 2 and a.shape[0] == b.shape[0] > 0
            and np.isfinite(a).all() and np.isfinite(b).all() and _same_as_scipy()):
        x = _sytrf_solve(a, b)
        if x is not None:
            return x
    return scipy.linalg.solve(a, b, assume_a="sym")


def _sytrf_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """x of a x = b by ?sytrf (upper, the optimal work size) and ?sytrs, C order; None if singular."""
    n = a.shape[0]
    if n == 1:   # scipy divides
        return b / a
    factors, pivots, info = scipy.linalg.lapack.dsytrf(a, lower=0, lwork=_sytrf_work(n))
    if info != 0:
        return None
    x, info = scipy.linalg.lapack.dsytrs(factors, pivots, b, lower=0)
    return np.ascontiguousarray(x) if info == 0 else None


_SAME_AS_SCIPY: list = []   # [bool] once checked


def _same_as_scipy() -> bool:
    """Whether _sytrf_solve is the installed scipy's solve(assume_a="sym"), to the bit, on a test
    system (an indefinite 9 × 9, where ?sysv's and ?sytrf + ?sytrs's roundings differ)."""
    if not _SAME_AS_SCIPY:
        rng = np.random.default_rng(20261215)
        a = rng.standard_normal((9, 9))
        a = a + a.T
        b = rng.standard_normal((9, 4))
        x = _sytrf_solve(a, b)
        _SAME_AS_SCIPY.append(x is not None and x.tobytes() == scipy.linalg.solve(a, b, assume_a="sym").tobytes())
    return _SAME_AS_SCIPY[0]


_SYTRF_WORK: dict = {}   # n -> ?sytrf's optimal work size (the blocked algorithm's, as scipy asks)


def _sytrf_work(n: int) -> int:
    if n not in _SYTRF_WORK:
        _SYTRF_WORK[n] = max(1, int(scipy.linalg.lapack.dsytrf_lwork(n, lower=0)[0]))
    return _SYTRF_WORK[n]


def linearise(model, x: np.ndarray, terms=None, evaluation: Evaluation | None = None,
              like: "Matrices | None" = None) -> Matrices:
    """Exact master stiffness, mass and damping matrices at coordinates ``x``, with loss parts.

    ``evaluation``: the potential of these terms already evaluated at this ``x`` (the solver's
    last evaluation, with these terms' flexure shifts), whose Hessian, chords and poses are reused.

    ``like``: the linearisation of a model of the same structure (a study's variant is warm-started
    from its nominal model's equilibrium), whose rounding scale ``magnitude`` this one takes over
    when :func:`same_rounding_scale` finds the two alike (otherwise it is computed, as without
    ``like``). The scale decides only whether an eigenvalue is rounding (analysis/modes.py: zero
    when |ω²| ≤ 64 ε × the mode's own scale; a zero mode's ω² is a few ε of it, a mode's at least
    3e-9 of it in the bundled models and 7e-13, fifty times the threshold, in KAGRA's ETMX), so a
    scale of the right size makes the same decisions. A variant with the same terms on the same
    coordinates whose Hessian sums, mass and damping matrices have row maxima within ALIKE of the
    other's is taken to have one (a heuristic of the scale's size, not a bound). Computing it costs
    about half of the linearisation (every wire's bending blocks, which otherwise only the Q
    bookkeeping needs). The scale taken over is the same array: read it, never write it.
    """
    terms = model.terms if terms is None else terms
    if evaluation is None:
        evaluation = Potential(terms, x.shape[0], model.order).evaluate(x)
    n = x.shape[0]
    K = evaluation.hess.copy()   # the exact Hessian of the total potential: the sum of the terms' below
    shared = evaluation.shared
    # the mass and damping matrices first: whether ``like``'s rounding scale holds looks at them too
    mass_blocks, mass_values, mass_scales = [], [], []
    for inertia in model.inertias:
        idx, flat = _block_indices(inertia.deps, n)
        local = inertia.local_matrix(Context(x, list(idx), model.order, shared))
        mass_blocks.append(flat)
        mass_values.append(local.ravel())
        mass_scales.append(np.full(idx.size ** 2, np.abs(local).max(initial=0.0)))
    M = _scatter(mass_blocks, mass_values, n)
    G = np.zeros((n, n))
    dampers, damper_blocks, damper_scales = [], [], []
    for damper in model.dampers:
        idx, flat = _block_indices(damper.deps, n)
        local = damper.local_matrix(Context(x, list(idx), model.order, shared))
        G[np.ix_(idx, idx)] += local
        damper_blocks.append(flat)
        damper_scales.append(np.full(idx.size ** 2, np.abs(local).max(initial=0.0)))
        dampers.append(DamperPart(damper.name, damper.group or damper.name, idx, local, damper.temperature))
    M, G = 0.5 * (M + M.T), 0.5 * (G + G.T)
    basis = rounding_basis(evaluation.habs, M, G)   # what the rounding scale is checked against when taken over
    if like is not None and same_rounding_scale(like.magnitude_basis, basis, like.magnitude):
        magnitude, basis = like.magnitude, like.magnitude_basis
    else:
        magnitude = None
    scaled = magnitude is None
    lossy = []   # (term, idx, static tension, its blocks): the parts, built when asked
    K_dynamic = None
    # each term adds its largest entry (and each of its parts' largest) to its whole block of the
    # rounding magnitudes: collected per term, scattered once
    scale_blocks, scale_values = [], []
    batched = _wire_scales(evaluation) if scaled else _wire_tensions(evaluation)
    # batched weights and springs are exactly Gravity and Spring: no tension, no bending part, no
    # dynamic stiffness, a spring's one elastic part (the generic loop below would find the same)
    weights = evaluation.potential.weights.slot if evaluation.potential.weights is not None else {}
    springs = evaluation.potential.springs.slot if evaluation.potential.springs is not None else {}
    for term in terms:
        idx, flat = _block_indices(term.deps, n)
        if id(term) in batched:   # a batched wire: its scale from the batch, its blocks when asked
            scale, tension = batched[id(term)]
            lossy.append((term, idx, tension, None))
            if scaled:
                scale_blocks.append(flat)
                scale_values.append(np.full(idx.size ** 2, scale))
            continue
        if id(term) in weights or id(term) in springs:
            # a spring's one elastic part: counted in the scale now, or built when the parts are asked
            blocks = ([(part, "elastic", part, local) for part, local in evaluation.elastic_parts(term)]
                      if scaled and id(term) in springs else ELASTIC)
            if id(term) in springs:
                lossy.append((term, idx, 0.0, blocks))
            if scaled:
                scale = np.abs(evaluation.term_hessian(term)).max(initial=0.0)
                for block in (blocks if id(term) in springs else ()):
                    scale += np.abs(block[3]).max(initial=0.0)
                scale_blocks.append(flat)
                scale_values.append(np.full(idx.size ** 2, scale))
            continue
        scale = np.abs(evaluation.term_hessian(term)).max(initial=0.0) if scaled else 0.0
        dynamic = evaluation.dynamic_stiffness(term)
        if dynamic is not None:   # in the dynamics only (SUMCON's heat links)
            K_dynamic = np.zeros((n, n)) if K_dynamic is None else K_dynamic
            K_dynamic[np.ix_(idx, idx)] += dynamic
            scale += np.abs(dynamic).max(initial=0.0)
        tension = evaluation.tension(term)
        blocks = [(part, "elastic", part, local) for part, local in evaluation.elastic_parts(term)]
        blocks += [(part, "bending", term.loss_only_family, local)
                   for part, local in evaluation.bending_parts(term, tension)]
        if blocks:
            lossy.append((term, idx, tension, blocks))
        if scaled:
            for block in blocks:
                scale += np.abs(block[3]).max(initial=0.0)
            scale_blocks.append(flat)
            scale_values.append(np.full(idx.size ** 2, scale))
    if scaled:   # the terms', then the inertias', then the dampers' scales (in this order, as always)
        magnitude = _scatter(scale_blocks + mass_blocks + damper_blocks, scale_values + mass_scales + damper_scales, n)
    K = 0.5 * (K + K.T)  # exact up to rounding; symmetrise the rounding away
    return Matrices(K=K, loss_parts=lambda: _parts(model, lossy, evaluation), M=M, G=G,
                    var=model.indices("var"), float=model.indices("float"), param=model.indices("param"),
                    dampers=dampers, magnitude=magnitude, magnitude_basis=basis,
                    K_dynamic=None if K_dynamic is None else 0.5 * (K_dynamic + K_dynamic.T))


ALIKE = 2.0   # a rounding scale is taken over when every basis entry is within this factor of the other's


def rounding_basis(habs: np.ndarray, M: np.ndarray, G: np.ndarray) -> np.ndarray:
    """What a rounding scale is compared by (:func:`same_rounding_scale`): each coordinate's largest
    entry of Σ_terms |Hessian| (N/m ...), of |M| (kg ...) and of |G| (N·s/m ...), as three rows.
    Row maxima, as the scale is the terms' largest entries: small couplings (1e-10 of their row,
    from the equilibrium's small angles) change by large factors between variants and count for
    nothing in it."""
    return np.array([np.abs(a).max(axis=1, initial=0.0) for a in (habs, M, G)])


def same_rounding_scale(old_basis, new_basis, magnitude) -> bool:
    """Whether a rounding scale ``magnitude`` computed where ``old_basis`` held serves where
    ``new_basis`` holds (each of :func:`rounding_basis`): every entry of the new within a factor
    ALIKE of the old's, zero where the old's is zero."""
    if magnitude is None or old_basis is None or old_basis.shape != new_basis.shape:
        return False
    a, b = np.abs(old_basis), np.abs(new_basis)
    return bool(np.all((b <= ALIKE * a) & (a <= ALIKE * b)))


def _wire_scales(evaluation: Evaluation) -> dict:
    """id(wire) -> (rounding scale, static tension) of every batched wire, from the batch's arrays:
    its Hessian's largest entry plus the largest of each of its parts (stretch, torsion, bending),
    summed in the order the loop over the parts sums them, so the scales are the same numbers."""
    tensions = _wire_tensions(evaluation)
    if not tensions:
        return {}
    batch = evaluation.potential.wires
    state, wires = evaluation.wire_state, batch.wires
    stiffness, tension = np.array([w.stiffness for w in wires]), state["tension"]
    if "bending" not in state:   # every wire's at once, at the static tensions
        state["bending"] = batch.bending(range(len(wires)), state, evaluation.poses, state["tension"])
    outer = lambda g: g[:, :, None] * g[:, None, :]   # noqa: E731  (np.outer of each row)
    scale = np.abs(state["hess"]).max(axis=(1, 2), initial=0.0)
    scale = scale + np.abs(stiffness[:, None, None] * outer(state["length_grad"])).max(axis=(1, 2), initial=0.0)
    if batch.torsion.any():
        kappa = np.array([w.torsion_stiffness if w.torsion else 0.0 for w in wires])
        torsion = np.abs(kappa[:, None, None] * outer(state["theta_grad"])).max(axis=(1, 2), initial=0.0)
        scale = np.where(batch.torsion, scale + torsion, scale)
    most = max((len(parts) for parts in state["bending"]), default=0)
    for slot in range(most):   # the first bending part of every wire, then the second
        has = np.array([len(parts) > slot for parts in state["bending"]])
        mats = np.array([parts[slot][1] for parts in state["bending"] if len(parts) > slot])
        bending = np.zeros(len(wires))
        bending[has] = np.abs(mats).max(axis=(1, 2), initial=0.0)
        scale = np.where(has, scale + bending, scale)
    return {id(w): (scale[k], tension[k]) for k, w in enumerate(wires)}


def _wire_tensions(evaluation: Evaluation) -> dict:
    """id(wire) -> (None, static tension) of every batched wire, or {} when a wire's numbers changed
    since the evaluation (its tension k (l − l0) is not the batch's: then the loop over terms)."""
    batch = evaluation.potential.wires
    if batch is None:
        return {}
    state, wires = evaluation.wire_state, batch.wires
    tension = np.array([w.stiffness for w in wires]) * (state["length"] - np.array([w.unstretched_length for w in wires]))
    if not np.array_equal(tension, state["tension"]):
        return {}
    return {id(w): (None, tension[k]) for k, w in enumerate(wires)}


ELASTIC = "elastic parts, when asked"   # a lossy entry's blocks: a batched spring's, built by _parts


def _parts(model, lossy: list, evaluation: Evaluation) -> list[Part]:
    """The lossy parts of the terms' blocks, with each loss's context at the static tension."""
    parts = []
    for term, idx, tension, blocks in lossy:
        if blocks is ELASTIC:   # a batched spring's, from the evaluation
            blocks = [(part, "elastic", part, local) for part, local in evaluation.elastic_parts(term)]
        elif blocks is None:   # a batched wire's: from the evaluation, as the loop over terms makes them
            blocks = [(part, "elastic", part, local) for part, local in evaluation.elastic_parts(term)]
            blocks += [(part, "bending", term.loss_only_family, local)
                       for part, local in evaluation.bending_parts(term, tension)]
        for part, kind, family, local in blocks:
            loss, context = term.losses.get(family, (None, None))
            if context is not None:   # its own copy with the static tension (a shallow copy: cheaper than replace)
                context = copy.copy(context)
                context.tension = tension
            parts.append(Part(tag=f"{term.name}/{part}", element=term.name, group=term.group or term.name,
                              part=part, kind=kind, family=family, idx=idx, local=local, loss=loss,
                              context=context,
                              temperature=context.temperature if context is not None else model.temperature))
    return parts


_BLOCKS: dict = {}   # (deps, n) -> (idx, flat block indices): the same for every variant of a structure
MAX_BLOCKS = 4096


def _block_indices(deps, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(the coordinates ``deps`` as an index array, :func:`_flat_block` of them), kept (read only)."""
    key = (tuple(deps), n)
    out = _BLOCKS.get(key)
    if out is None:
        idx = np.array(deps, dtype=int)
        out = (idx, _flat_block(idx, n))
        for a in out:
            a.flags.writeable = False
        if len(_BLOCKS) >= MAX_BLOCKS:
            _BLOCKS.pop(next(iter(_BLOCKS)))
        _BLOCKS[key] = out
    return out


def _flat_block(idx: np.ndarray, n: int) -> np.ndarray:
    """Flat indices (row-major, n × n) of the block idx × idx."""
    return (idx[:, None] * n + idx[None, :]).ravel()


def _scatter(blocks: list, values: list, n: int) -> np.ndarray:
    """Σ of values over flat n × n indices, in list order (as block-by-block additions would)."""
    if not blocks:
        return np.zeros((n, n))
    return np.bincount(np.concatenate(blocks), np.concatenate(values), n * n).reshape(n, n)
