"""Normal modes: the generalised symmetric eigenproblem K_eff e = ω² M e over the vars."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

from ..errors import EquilibriumError

# an eigenvalue below this fraction of its mode's own rounding scale (|e|ᵀ A |e| / eᵀ M e, A the
# magnitude of the stiffness entries) is a zero (rigid-body) mode: 64 ulps
ZERO_MODE_TOLERANCE = 64 * np.finfo(float).eps
# modes living on bodies without an elastic path: zero below this fraction of the largest eigenvalue
HELD_TOLERANCE = 1e-10
# eigenvalues of one block within this many roundings of each other are one degenerate
# eigenvalue: its shapes are any basis of the eigenspace, chosen by rounding unless fixed
DEGENERATE = 1e3


@dataclass
class Mode:
    index: int                 # 1-based, sorted by frequency
    frequency: float           # Hz; 0 for a zero mode
    eigenvalue: float          # ω², (rad/s)²
    shape: np.ndarray          # over the vars, unit 2-norm (m and rad), largest entry positive
    zero: bool                 # a free (rigid-body) mode
    q: float | None = None          # quality factor from all losses at the mode frequency
    dilution: float | None = None   # stored energy / energy in lossy parts (dissipation dilution)
    names: list[str] = field(default_factory=list, repr=False)  # the coordinates ``shape`` is over

    def dominant(self, threshold: float = 0.3, names=None) -> list[tuple[str, float]]:
        """(coordinate, amplitude) whose |amplitude| is at least ``threshold``, largest first.

        (Older code passed the coordinate names first: ``dominant(names, 0.3)`` still works.)
        """
        if isinstance(threshold, (list, tuple)):   # the old signature dominant(names, threshold)
            threshold, names = (0.3 if names is None else names), threshold
        names = self.names if names is None else names
        order = np.argsort(-np.abs(self.shape), kind="stable")
        return [(names[i], float(self.shape[i])) for i in order if abs(self.shape[i]) >= threshold]

    def amplitude(self, coordinate: str) -> float:
        """The shape's amplitude on one coordinate (m or rad, unit-norm shape)."""
        return float(self.shape[self.names.index(coordinate)])


@dataclass
class Modes:
    names: list[str]       # the coordinates (vars) the shapes are over, in matrix order
    modes: list[Mode]

    @property
    def coordinates(self) -> list[str]:
        """The same as :attr:`names` (the older spelling)."""
        return self.names

    @property
    def frequencies(self) -> np.ndarray:
        return np.array([m.frequency for m in self.modes])

    def __len__(self):
        return len(self.modes)

    def __getitem__(self, i) -> Mode:
        return self.modes[i]


@dataclass
class ModeArrays:
    """Modes as arrays, sorted by frequency (what :func:`normal_modes` builds its Mode objects from)."""

    eigenvalues: np.ndarray    # (modes,) ω², (rad/s)²; 0 for a zero mode
    frequencies: np.ndarray    # (modes,) Hz; 0 for a zero mode
    shapes: np.ndarray         # (vars, modes) unit 2-norm columns (m and rad), largest entry positive
    zero: np.ndarray           # (modes,) bool: free (rigid-body) modes


def normal_modes(k_eff: np.ndarray, mass: np.ndarray, names: list[str], *, magnitude: np.ndarray | None = None,
                 held=()) -> Modes:
    """Modes of K_eff e = ω² M e; ``mass`` must be positive definite.

    A mode is a zero (free) mode when its eigenvalue is rounding on the mode's own scale:
    |ω²| ≤ ZERO_MODE_TOLERANCE × |e|ᵀ A |e| / eᵀ M e, where A (``magnitude``, over the vars)
    is the rounding scale of K_eff's entries: :attr:`Matrices.magnitude`, the sum over the
    terms touching each entry of each term's largest entry (a structural zero, such as the
    pitch of a body hung at its centre of mass, is exact up to rounding of those terms).
    The comparison is with the mode's own terms, never with the model's largest eigenvalue,
    so a 0.03 Hz mode of a light body next to a kHz mode of a heavy one stays a mode.
    Without ``magnitude`` every entry gets the largest |K_eff| entry as its scale.

    ``held`` names the vars held at nominal (bodies with no elastic path to the support,
    ``Equilibrium.held``): a mode living on them (≥ 99 % of its kinetic energy) is zero when
    its eigenvalue is below HELD_TOLERANCE × the largest eigenvalue: nothing elastic holds
    those bodies, so a rigid mode of theirs has only the eigensolver's rounding.
    """
    found = mode_arrays(k_eff, mass, names, magnitude=magnitude, held=held)
    modes = [Mode(index=k + 1, frequency=float(found.frequencies[k]), eigenvalue=float(found.eigenvalues[k]),
                  shape=found.shapes[:, k].copy(), zero=bool(found.zero[k]), names=list(names))
             for k in range(found.frequencies.size)]
    return Modes(names=list(names), modes=modes)


def mode_arrays(k_eff: np.ndarray, mass: np.ndarray, names: list[str], *, magnitude: np.ndarray | None = None,
                held=()) -> ModeArrays:
    """The modes of :func:`normal_modes` (same arguments, same numbers) as arrays, without the
    Mode objects: what a study of many variants needs (the objects cost more than the eigen-solve)."""
    k_eff = np.asarray(k_eff, dtype=float)
    mass = np.asarray(mass, dtype=float)
    if not (np.all(np.isfinite(k_eff)) and np.all(np.isfinite(mass))):
        raise EquilibriumError("the linearised stiffness or mass matrix is not finite (NaN or inf): "
                               "check the model's parameters")
    w, v, rounding = _eigh_by_blocks(k_eff, mass)
    _canonical_degenerate(w, v, rounding)
    if magnitude is None:
        s_mat = np.full(k_eff.shape, np.max(np.abs(k_eff), initial=0.0))
    else:
        s_mat = np.maximum(np.asarray(magnitude, dtype=float), np.abs(k_eff))
    largest = float(np.max(np.abs(w))) if w.size else 0.0
    held_mask = np.isin(np.asarray(names, dtype=object), list(held)) if len(held) else np.zeros(len(names), bool)
    order = np.argsort(w, kind="stable")
    lam, v, rounding = w[order], v[:, order], rounding[order]
    # each mode's inertia eᵀMe and own rounding scale |e|ᵀA|e|, all modes by one matrix product
    # each (a loop of e @ M @ e over 600 modes of a 100-stage chain took 0.3 s)
    inertias = quadratic_forms(mass, v)
    scales = quadratic_forms(s_mat, np.abs(v))
    own = np.where(inertias > 0, scales / np.where(inertias > 0, inertias, 1.0), 0.0)
    zero = (np.abs(lam) <= ZERO_MODE_TOLERANCE * own) | (np.abs(lam) <= rounding)
    if held_mask.any():
        on_held = quadratic_forms(mass[np.ix_(held_mask, held_mask)], v[held_mask]) / inertias
        zero |= (on_held >= 0.99) & (np.abs(lam) <= HELD_TOLERANCE * largest)
    zero |= largest == 0.0
    # each column by its own 2-norm, √(e·e) of the column as a contiguous vector: what
    # np.linalg.norm of one mode computes, so the same rounding as one mode at a time
    columns = np.ascontiguousarray(v.T)
    shapes = v / np.sqrt(np.array([c.dot(c) for c in columns]))
    # positive where largest; of a mirrored pair's equal amplitudes (to rounding), the first
    magnitudes = np.abs(shapes)
    big = np.argmax(magnitudes >= (1 - 1e-9) * np.max(magnitudes, axis=0, initial=0.0), axis=0)
    shapes *= np.where(shapes[big, np.arange(shapes.shape[1])] < 0, -1.0, 1.0)
    frequencies = np.where(zero, 0.0, np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi))
    return ModeArrays(eigenvalues=np.where(zero, 0.0, lam), frequencies=frequencies, shapes=shapes, zero=zero)


def quadratic_forms(matrix: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """vᵀ A v for each column v of ``vectors``: one BLAS product (einsum's three-operand form
    does not use BLAS: 0.6 s for the 600 modes of a 100-stage chain)."""
    return np.sum(vectors * (matrix @ vectors), axis=0)


def _canonical_degenerate(w, v, rounding) -> None:
    """Give each degenerate eigenspace (a symmetric model's mirrored pair) a basis fixed by the
    model rather than by the eigensolver's rounding, in place: the same model gives the same
    shapes whatever the order of the floating-point operations that built K.

    Within the eigenspace (columns B, M-orthonormal), the first shape is the one largest on the
    first coordinate (in coordinate order) whose amplitude is at least half the largest, the
    next ones likewise in what remains; an orthogonal change of basis keeps them M-orthonormal.
    (A basis the solver already gave keeps its order.)
    """
    order = np.argsort(w, kind="stable")
    # the eigenvalue next to its predecessor within DEGENERATE roundings (either's): runs of these
    ws, rs = w[order], rounding[order]
    joined = (ws[1:] - ws[:-1]) <= DEGENERATE * np.maximum(rs[1:], rs[:-1])
    starts = np.flatnonzero(joined & ~np.concatenate(([False], joined[:-1])))    # first link of each run
    for i in starts:
        j = i + 1
        while j < order.size - 1 and joined[j]:
            j += 1
        j += 1   # the run is order[i:j]
        cols = order[i:j]
        basis = v[:, cols]
        out = []
        while basis.shape[1]:
            rows = np.linalg.norm(basis, axis=1)
            pivot = int(np.argmax(rows >= 0.5 * rows.max()))
            c = basis[pivot] / rows[pivot]
            out.append(basis @ c)
            # the rest of the eigenspace: the coefficient vectors orthogonal to c
            _, _, vt = np.linalg.svd(c[None, :])
            basis = basis @ vt[1:].T
        fixed = np.array(out).T
        # a basis the solver already gave (each of its shapes one of these) keeps the
        # solver's order; otherwise the order is the pivots' (coordinate order)
        unit = v[:, cols] / np.linalg.norm(v[:, cols], axis=0)
        overlap = np.abs(unit.T @ (fixed / np.linalg.norm(fixed, axis=0)))
        same = np.all(overlap.max(axis=1) > 0.999) and np.unique(overlap.argmax(axis=1)).size == cols.size
        placed = fixed[:, overlap.argmax(axis=1)] if same else fixed
        v[:, cols] = placed


def connected_groups(link: np.ndarray) -> np.ndarray:
    """A group label per row of a symmetric boolean adjacency matrix (connected components).

    A plain breadth-first search: the matrices are small, and scipy.sparse.csgraph would cost
    more to import than this takes to run.
    """
    n = link.shape[0]
    labels = np.full(n, -1)
    for start in range(n):
        if labels[start] >= 0:
            continue
        labels[start] = start
        frontier = [start]
        while frontier:
            reached = np.nonzero(link[frontier].any(axis=0) & (labels < 0))[0]
            labels[reached] = start
            frontier = list(reached)
    return np.unique(labels, return_inverse=True)[1]


_GROUPS: dict = {}   # the bytes of a coupling pattern -> its groups: a study's variants share one pattern
MAX_GROUPS = 64


def _groups(link: np.ndarray) -> list[np.ndarray]:
    """The coordinates of each connected group of ``link``, kept per pattern (read only)."""
    key = (link.shape[0], np.packbits(link).tobytes())
    out = _GROUPS.get(key)
    if out is None:
        labels = connected_groups(link)
        out = [np.where(labels == label)[0] for label in np.unique(labels)]
        for idx in out:
            idx.flags.writeable = False
        if len(_GROUPS) >= MAX_GROUPS:
            _GROUPS.pop(next(iter(_GROUPS)))
        _GROUPS[key] = out
    return out


def _eigh_by_blocks(k_eff, mass):
    """Eigenpairs of K e = λ M e, solved block by block over the uncoupled groups of coordinates.

    The eigensolver's error is absolute, about ε × the largest eigenvalue of the problem it
    is given: solving each uncoupled group (no K or M entry between groups: a body hung at
    its centre of mass has an exactly free pitch) on its own keeps a heavy body's slow modes
    apart from a light body's kHz ones. Returns (λ, eigenvectors as columns, the rounding
    of each λ: 16 ε × the largest |λ| of its group).
    """
    n = k_eff.shape[0]
    groups = _groups(((k_eff != 0) | (mass != 0)))
    if len(groups) == 1:   # one coupled group (the quad's): the whole pair as it is
        wb, vb = _generalised_eigh(k_eff, mass)
        return wb, vb, np.full(n, 16 * np.finfo(float).eps * np.max(np.abs(wb), initial=0.0))
    w, v, rounding = np.zeros(n), np.zeros((n, n)), np.zeros(n)
    col = 0
    for idx in groups:
        wb, vb = _generalised_eigh(k_eff[np.ix_(idx, idx)], mass[np.ix_(idx, idx)])
        cols = slice(col, col + idx.size)
        w[cols] = wb
        v[np.ix_(idx, np.arange(col, col + idx.size))] = vb
        rounding[cols] = 16 * np.finfo(float).eps * np.max(np.abs(wb), initial=0.0)
        col += idx.size
    return w, v, rounding


def _generalised_eigh(k: np.ndarray, m: np.ndarray):
    """scipy.linalg.eigh(k, m) (finite matrices): its LAPACK driver ?sygvd called as it calls it
    (itype 1, lower triangle, the wrapper's own work sizes), so the same numbers, without its
    argument checks (a tenth of a small solve); on failure scipy's own call, for its message."""
    if k.size and k.dtype == np.float64 and m.dtype == np.float64:
        w, v, info = scipy.linalg.lapack.dsygvd(k, m, itype=1, jobz="V", uplo="L")
        if info == 0:
            return w, np.ascontiguousarray(v)   # C order, as the block-by-block fill gives: the same products after
    try:
        return scipy.linalg.eigh(k, m)
    except np.linalg.LinAlgError as exc:
        raise EquilibriumError(f"the mass matrix is not positive definite ({exc})") from None


@dataclass
class EnergyFractions:
    """Energies of mode shapes (one entry per shape), each shape with its floats relaxed.

    stored      vᵀ K v, twice the stored energy (J per unit amplitude²)
    lossy       Σ_j vᵀ K_j v over the lossy parts (bending parts: vᵀ B_b v)
    dissipated  Σ_j φ_j(f) vᵀ K_j v: the structural energy lost per radian (× 2)
    viscous     vᵀ G v (dampers), to be multiplied by ω
    """

    stored: np.ndarray
    lossy: np.ndarray
    dissipated: np.ndarray
    viscous: np.ndarray


def energy_fractions(mats, shapes: np.ndarray, f: np.ndarray) -> EnergyFractions:
    """Energy bookkeeping of shapes over the vars (nv × k) at their frequencies f (k, Hz)."""
    V = mats.extend(shapes)                         # over all coordinates, one column per shape
    stored = quadratic_forms(mats.K, V)
    lossy = np.zeros(V.shape[1])
    dissipated = np.zeros(V.shape[1])
    for part in mats.parts:
        if part.loss is None:
            continue
        Vp = V[part.idx]
        e = quadratic_forms(part.local, Vp)
        lossy += e
        dissipated += part.phi(f) * e
    viscous = quadratic_forms(mats.G, V)
    return EnergyFractions(stored, lossy, dissipated, viscous)


def with_losses(modes: Modes, mats) -> Modes:
    """Q and dissipation dilution of each mode from the energy fractions of its shape.

    The shape over the vars is extended to the floats by their static relaxation
    q_f = −K_ff⁻¹ K_fv e. With stored energy E = ½ vᵀ K v, each lossy part j stores
    E_j = ½ vᵀ K_j v (bending parts: ½ vᵀ B_b v) and
    1/Q = Σ_j φ_j(f_mode) E_j / E + ω vᵀ G v / (vᵀ K v),  dilution = E / Σ_j E_j.
    """
    live = [m for m in modes.modes if not m.zero]
    if not live:
        return modes
    f = np.array([m.frequency for m in live])
    e = energy_fractions(mats, np.array([m.shape for m in live]).T, f)
    inverse_q = e.dissipated + 2 * np.pi * f * e.viscous
    for k, mode in enumerate(live):
        if e.stored[k] <= 0:
            continue
        mode.q = float(e.stored[k] / inverse_q[k]) if inverse_q[k] > 0 else None
        mode.dilution = float(e.stored[k] / e.lossy[k]) if e.lossy[k] > 0 else None
    return modes
