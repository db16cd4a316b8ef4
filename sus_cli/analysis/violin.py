"""Wires with mass in a model: their dynamic stiffness in A(f), and their own modes.

For every wire whose material gives a density (and that is not switched off with
``violin: false`` or ``--without violin``), the exact dynamic stiffness of the tensioned
beam between its clamps (:mod:`sus_cli.mechanics.violin`) replaces the massless wire at
every frequency. Only its increment over the static limit is added,

    ΔK(ω) = K_beam(ω) − K_beam(0),      ΔD_j(ω) = D_j(ω) − D_j(0),

mapped through the clamps' displacements and rotations (J, 12 × the wire's coordinates):
A(f) gains Jᵀ ΔK J + i Σ_j φ_j(f) Jᵀ ΔD_j J. At ω → 0 both vanish, so the low-frequency
model is today's massless wire exactly (same K, same flexure points, same losses); the
static part, including the tension × geometry terms of a tilted wire, stays the exact
Hessian of the potential. The loss of part j (bending, stretch, torsion) is the wire's own
loss of that part, at its static tension, so each violin mode gets its own Q with its
dilution, and the noise budget keeps its per-element split.

Units: SI; frequencies in Hz.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from ..mechanics.kinematics import Context, angular_velocity_jacobian
from ..mechanics.violin import (ENTRIES, ENTRY_PART, PARTS, Beam, beam_key, entry_stiffness_and_derivatives,
                                flexure_shifts, wire_beam, wire_modes)
from .assembly import SMALL_DENSE, group_operator


@dataclass
class MassiveWire:
    """One wire with mass about the equilibrium: its beam, the clamps' Jacobian and its losses."""

    name: str            # the copy's name: "fibre.+x+y"
    element: str         # "wire fibre.+x+y"
    group: str           # "wire fibre"
    beam: Beam
    idx: np.ndarray      # global coordinate indices (the wire's deps)
    jacobian: np.ndarray  # 12 × len(idx): local clamp coordinates per unit coordinate
    parts: dict          # part -> the static loss Part of that family (its φ(f), temperature), if lossy
    axes: np.ndarray     # 3 × 3: rows e₁, e₂, u in internal axes


_STATIC: dict = {}   # id(equilibrium) -> (weak reference to it, compiled model, its wires with mass, pairs)


def massive_wires(compiled, eq) -> list[MassiveWire]:
    """The wires of a model that have mass (density known, violin not switched off).

    Static (the beams at their tensions, the clamps' Jacobians), so computed once per
    equilibrium, as its matrices are: every Dynamics of a model shares them.
    """
    return _static(compiled, eq)[2]


def pair_operators(compiled, eq) -> dict:
    """The store of the wires' pair operators (:func:`pair_operator`) of an equilibrium, keyed by block
    and wires: static, so shared by every Dynamics of the model, as the wires are."""
    return _static(compiled, eq)[3]


def _static(compiled, eq):
    hit = _STATIC.get(id(eq))
    if hit is not None and hit[0]() is eq and hit[1] is compiled:
        return hit
    for key in [k for k, v in _STATIC.items() if v[0]() is None]:   # equilibria gone
        del _STATIC[key]
    _STATIC[id(eq)] = (weakref.ref(eq), compiled, _massive_wires(compiled, eq), {})
    return _STATIC[id(eq)]


_STRUCTURE: dict = {}   # a model's structure (its wires' names and coordinates, its lossy parts) -> WireStructure


@dataclass(frozen=True)
class WireStructure:
    """What finding the wires with mass needs that no parameter value changes: which wires may have
    mass, their coordinates, and where each one's lossy parts are in the equilibrium's parts. The
    variants of a study share it (their numbers, the beams and the clamps' Jacobians, are their own)."""

    wires: tuple    # (position in compiled.wires, coordinate indices (the deps), {family: position in parts})


def wire_structure(compiled, eq) -> WireStructure:
    """The :class:`WireStructure` of a model, found once per structure: the wires' names and
    coordinates and the lossy parts' elements and families are its key, so a variant that differs
    only in numbers (a length, a tension, a mass) finds the nominal model's."""
    parts = eq.matrices.parts
    key = (tuple((info.name, info.term.name, tuple(info.term.deps)) for info in compiled.wires),
           tuple((part.element, part.family, part.loss is not None) for part in parts))
    hit = _STRUCTURE.get(key)
    if hit is None:
        wires = []
        for k, info in enumerate(compiled.wires):
            families: dict = {}
            for n, part in enumerate(parts):
                if part.element == info.term.name and part.family in PARTS and part.loss is not None:
                    families.setdefault(part.family, n)
            wires.append((k, np.array(info.term.deps, dtype=int), families))
        if len(_STRUCTURE) > 16:   # a process that sees many models keeps only the latest
            _STRUCTURE.clear()
        hit = _STRUCTURE[key] = WireStructure(tuple(wires))
    return hit


def _massive_wires(compiled, eq) -> list[MassiveWire]:
    out = []
    shared: dict = {}   # the bodies' rotation derivatives at eq.x, shared by every wire's context
    parts = eq.matrices.parts
    for k, idx, families in wire_structure(compiled, eq).wires:
        info = compiled.wires[k]
        if not info.term.density > 0:   # numbers: a density or a tension may change with a parameter
            continue
        term = eq.solved(info.term)
        tension = eq.tensions[info.name]
        if not tension > 0:
            continue
        if tuple(term.deps) != tuple(idx):   # the solved copy moves as the compiled term does; if not, its own
            idx = np.array(term.deps, dtype=int)
        ctx = Context(eq.x, list(idx), compiled.order, shared=shared)
        d, length = _chord(term, ctx)
        beam = wire_beam(term, tension, length)
        jac, axes = clamp_jacobian(term, ctx, tension, d / length)
        jac[np.abs(jac) < 1e-13 * np.max(np.abs(jac))] = 0.0   # rounding of symmetric geometry: exact zeros
        out.append(MassiveWire(info.name, term.name, term.group or term.name, beam, idx.copy(), jac,
                               {family: parts[n] for family, n in families.items()}, axes))
    return out


def _chord(term, ctx):
    """(chord vector between the flexure points, its length) at the context's point, m."""
    p1, p2 = term.ends()
    d = term.frame2.point(ctx, p2).val - term.frame1.point(ctx, p1).val
    return d, float(np.linalg.norm(d))


def clamp_jacobian(term, ctx, tension: float, u: np.ndarray):
    """(12 × n Jacobian of the local clamp coordinates, rows e₁, e₂, u of the wire's axes).

    Per end: (w_b, θ_b, w_a, θ_a, u, ψ) = (e₁·δp, e₂·δφ, e₂·δp, −e₁·δφ, u·δp, u·δφ), with δp the
    clamp point's displacement and δφ the end frame's small rotation (internal axes). A clamp
    end's clamp is its given point; a given flexure point's clamp lies a behind it on the chord.
    """
    rot1 = term.frame1.rotation(ctx)   # the pose's orientation, without the origin's jet (not needed)
    width = rot1.val @ (term.width_axis if term.width_axis is not None else np.array([1.0, 0, 0]))
    e1 = width - (width @ u) * u
    if np.linalg.norm(e1) < 1e-9:
        e1 = np.cross(u, [0.0, 1.0, 0.0] if abs(u[1]) < 0.9 else [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = _cross(u, e1)
    a1, a2 = flexure_shifts(term, tension)
    rows = []
    for end, frame, point, clamp, a, sign in ((1, term.frame1, term.point1, term.clamp1, a1, -1.0),
                                              (2, term.frame2, term.point2, term.clamp2, a2, 1.0)):
        rot = frame.rotation(ctx)
        b = np.asarray(point, dtype=float)
        if clamp is None:   # the clamp a given flexure point stands for: a behind it, on the chord
            b = b + rot.val.T @ (sign * a * u)
        jp = frame.point(ctx, b).grad                              # 3 × n
        jw = rot.val @ angular_velocity_jacobian(rot)              # space-frame rotation, 3 × n
        rows += [e1 @ jp, e2 @ jw, e2 @ jp, -(e1 @ jw), u @ jp, u @ jw]
    return np.array(rows), np.array([e1, e2, u])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors: numpy.cross's arithmetic (a₁b₂ − a₂b₁ …) without its generality's cost."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@dataclass
class WireIncrement:
    """One wire with mass over a frequency grid: L = ΔK + i Σ_j φ_j(f) ΔD_j over its 40 local entries."""

    q: np.ndarray          # positions of the wire's coordinates in the solved coordinates (−1: not one)
    p: np.ndarray          # … in the params
    jacobian: np.ndarray   # 12 × n
    stiffness: np.ndarray  # ΔK, (F, 40) real
    loss: np.ndarray       # Σ_j φ_j ΔD_j, (F, 40) real (shared by copies with the same arrays and φ)
    derivative: np.ndarray  # ΔD = Σ_j ΔD_j, (F, 40): entries of part j are ΔD_j's (ENTRY_PART)
    losses: list           # [(the part's static loss Part, φ_j(f))]
    key: tuple             # copies with equal keys share stiffness and loss

    def matrix(self, rows=slice(None)) -> np.ndarray:
        """L as (F, 12, 12) complex (at the frequency positions ``rows``)."""
        return to_matrix(self.stiffness[rows] + 1j * self.loss[rows])


class WireDynamics:
    """The wires' dynamic-stiffness increments over a frequency grid, over the global coordinates."""

    def __init__(self, wires: list[MassiveWire]):
        self.wires = wires

    def entry_increments(self, f: np.ndarray) -> list:
        """[(wire, ΔK (F, 40), ΔD (F, 40))] over the local entries ``ENTRIES`` (ΔD = Σ_j ΔD_j, each
        entry in one part's ``ENTRY_PART``); copies share their arrays, and the distinct beams
        are computed together."""
        w = 2 * np.pi * np.asarray(f, dtype=float)
        keys = [beam_key(wire.beam) for wire in self.wires]
        distinct = list(dict.fromkeys(keys))
        first = [keys.index(key) for key in distinct]
        stiffness, derivs = entry_stiffness_and_derivatives([self.wires[i].beam for i in first], np.r_[0.0, w])
        stiffness[:, 1:] -= stiffness[:, :1]   # the increments over ω = 0, in place
        derivs[:, 1:] -= derivs[:, :1]
        local = {key: (stiffness[b, 1:], derivs[b, 1:]) for b, key in enumerate(distinct)}
        return [(wire, *local[key]) for wire, key in zip(self.wires, keys)]

    def increments(self, f: np.ndarray) -> list:
        """[(wire, ΔK (F, 12, 12), {part: (ΔD_j (F, 12, 12), None)})] over
        each wire's local clamp coordinates (map with ``wire.jacobian``); copies share their arrays."""
        dense: dict = {}
        out = []
        for wire, dk, dd in self.entry_increments(f):
            if id(dk) not in dense:
                dense[id(dk)] = (to_matrix(dk), {part: (to_matrix(np.where(ENTRY_PART == part, dd, 0.0)), None)
                                                for part in PARTS})
            full_k, full_d = dense[id(dk)]
            out.append((wire, full_k, {p: full_d[p] for p in wire.parts}))
        return out


def to_matrix(entries: np.ndarray) -> np.ndarray:
    """(F, 12, 12) from values (F, 40) over ``ENTRIES``."""
    out = np.zeros((entries.shape[0], 144), dtype=entries.dtype)
    out[:, ENTRIES] = entries
    return out.reshape(-1, 12, 12)


def congruence(j: np.ndarray, mat: np.ndarray) -> np.ndarray:
    """Jᵀ M J for every frequency, (F, k, k), for a symmetric M (F, m, m).

    Only the local coordinates that J moves take part (in one of a symmetric suspension's
    blocks, often 4 of the 12), and each product is one matrix multiplication over all
    frequencies at once (no per-frequency loop).
    """
    rows = np.nonzero(np.any(j != 0, axis=1))[0]
    f, k = mat.shape[0], j.shape[1]
    if rows.size == 0:
        return np.zeros((f, k, k), dtype=mat.dtype)
    jr, r = j[rows], rows.size
    sub = mat[:, rows][:, :, rows] if r < mat.shape[1] else mat
    right = (sub.reshape(f * r, r) @ jr).reshape(f, r, k)                        # M J
    return (right.transpose(0, 2, 1).reshape(f * k, r) @ jr).reshape(f, k, k)    # (M J)ᵀ J = Jᵀ M J


def phi_key(phi: np.ndarray) -> bytes:
    """φ(f) to 1e-10 relative: mirrored copies whose tensions (hence thermoelastic φ) differ only by
    rounding share their dynamic-stiffness products (the difference is ~1e-12 of a loss)."""
    return np.round(np.log(np.maximum(phi, 1e-300)) * 1e10).astype(np.int64).tobytes()


def pair_operator(entries: list, size: int):
    """The frequency-independent part of Σ_w J_wᵀ L J_w for wires that share one L (F, 40) over ``ENTRIES``.

    ``entries``: [(positions within a block of ``size`` coordinates, J over them: 12 × k)].
    Returns (columns, Q): the positions in ``ENTRIES`` of the local index pairs a·12 + b that
    some J moves, and Q[p] = Σ_w J_w[a]ᵀ J_w[b] over the block (len(columns), size²; a dense
    array for a small block, scipy.sparse for a large one: each wire touches only its k² entries),
    so that the sum is L[:, columns] @ Q: one matrix product for every frequency and copy.
    """
    if len(entries) == 1:   # one wire (a copy with its own numbers): no duplicates to sum
        return _pair_operator_of_one(*entries[0], size)
    rows, cols = ENTRIES // 12, ENTRIES % 12
    which, where, values = [], [], []
    for at, j in entries:
        k = at.size
        which.append(np.repeat(np.arange(ENTRIES.size), k * k))
        where.append(np.broadcast_to((at[:, None] * size + at[None, :]).ravel(), (ENTRIES.size, k * k)).ravel())
        values.append((j[rows][:, :, None] * j[cols][:, None, :]).ravel())
    operator = group_operator(np.concatenate(which), np.concatenate(where), np.concatenate(values),
                              ENTRIES.size, size * size, dense_limit=SMALL_DENSE)   # a model has many
    if isinstance(operator, np.ndarray):
        columns = np.nonzero(np.any(operator != 0, axis=1))[0]
        return columns, operator[columns]
    operator.eliminate_zeros()
    columns = np.nonzero(np.diff(operator.indptr))[0]
    return columns, operator[columns]


def _pair_operator_of_one(at: np.ndarray, j: np.ndarray, size: int):
    """:func:`pair_operator` of one wire, built directly: its k² flat positions are distinct, so Q's
    entries are the products J[a]ᵀ J[b] themselves, and the sparse form is written row by row
    (sorted positions, zeros left out: the canonical form the general route reaches by summing)."""
    rows, cols = ENTRIES // 12, ENTRIES % 12
    flat = (at[:, None] * size + at[None, :]).ravel()
    values = (j[rows][:, :, None] * j[cols][:, None, :]).reshape(ENTRIES.size, -1)   # (40, k²)
    if ENTRIES.size * size * size <= SMALL_DENSE:
        operator = np.zeros((ENTRIES.size, size * size))
        operator[:, flat] = values
        columns = np.nonzero(np.any(operator != 0, axis=1))[0]
        return columns, operator[columns]
    from scipy.sparse import csr_matrix

    order = np.argsort(flat, kind="stable")
    flat, values = flat[order], values[:, order]
    nonzero = values != 0
    columns = np.nonzero(np.any(nonzero, axis=1))[0]
    nonzero, values = nonzero[columns], values[columns]
    indices = np.broadcast_to(flat, values.shape)[nonzero]
    indptr = np.r_[0, np.cumsum(np.count_nonzero(nonzero, axis=1))]
    return columns, csr_matrix((values[nonzero], indices, indptr), shape=(columns.size, size * size))


# -- the wires' own modes --------------------------------------------------------------------

def mode_table(model, fmax: float) -> list[dict]:
    """Per wire copy: its violin, longitudinal and torsion modes with both clamps held, to ``fmax`` Hz.

    Each mode: kind, number n, direction (transverse: the displacement's unit vector in the
    model's axes), frequency (Hz) and Q = 1 / Σ_j φ_j(f) E_j/E (null without losses), with the
    energy fraction of bending (the inverse of the mode's dissipation dilution).
    """
    from ..model.conventions import FRAMES

    compiled = model.compiled
    eq = model.equilibrium()
    convention = FRAMES[compiled.frame]
    out = []
    cache: dict = {}
    for wire in massive_wires(compiled, eq):
        key = beam_key(wire.beam)
        if key not in cache:
            cache[key] = wire_modes(wire.beam, fmax)
        rows = []
        for mode in cache[key]:
            direction = None
            if mode.kind == "violin":   # plane 0 bends about e₁ (moves along e₂), plane 1 along e₁
                direction = convention.axes.T @ wire.axes[1 if mode.plane == 0 else 0]
            elif mode.kind == "longitudinal":
                direction = convention.axes.T @ wire.axes[2]
            inverse_q = 0.0
            for part, fraction in mode.fractions.items():
                if part in wire.parts and fraction > 0:
                    inverse_q += float(wire.parts[part].phi(np.array([mode.frequency]))[0]) * fraction
            rows.append({"kind": mode.kind, "number": mode.number,
                         "direction": None if direction is None else _direction(direction, convention),
                         "frequency": mode.frequency, "q": 1 / inverse_q if inverse_q > 0 else None,
                         "bending_fraction": mode.fractions["bending"] if mode.kind == "violin" else None})
        rows.sort(key=lambda r: r["frequency"])
        out.append({"wire": wire.name, "group": wire.group, "tension": wire.beam.tension,
                    "length": wire.beam.length, "mass": wire.beam.mass, "modes": rows})
    return out


def _direction(vector: np.ndarray, convention) -> str:
    """A model-frame axis name (with its sign) when the vector is along one, else the vector."""
    k = int(np.argmax(np.abs(vector)))
    if abs(vector[k]) > 1 - 1e-6:
        return convention.dofs[k]
    return "(" + ",".join(f"{v + 0.0:.2f}" for v in np.round(vector, 2) + 0.0) + ")"
