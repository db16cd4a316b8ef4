"""Frequency response: K(f) with losses, batched solves, transfer functions.

For every frequency the full vars+floats system is solved at once (floats have
zero mass, which is equivalent to the Schur complement and keeps the float
coordinates available):

    A(f) = K_real + i Σ_j φ_j(f) K_j + i Σ_b φ_b(f) B_b − ω² M + i ω G
           + Σ_wires Jᵀ [ΔK(ω) + i Σ_j φ_j(f) ΔD_j(ω)] J

the last line being the wires' mass (:mod:`sus_cli.analysis.violin`): zero at ω = 0.

An input on a support coordinate s (params) is a displacement: the system feels
−A_qs(f) s through stiffness, dampers and any inertial coupling. An input on a
body or float coordinate is a generalised force; an actuator is a force along
its direction between two frames. Outputs are linear combinations of coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import SusError, UsageError
from ..mechanics.losses import phi_of_terms
from .assembly import (CHUNK_BYTES, DENSE_BLOCK, SMALL_DENSE, PartEntries, banded_layout, banded_solve, columns_of,
                       compact, components, dense_solve, group_operator, loss_keys, nonzero_columns, part_entries,
                       stack_rows, stacked_operator, static_adjacency, static_store, weighted)
from .mirror import commutes, even_odd_bases, mirror_axes, reduced_map, signed_permutation
from .signals import Signal, input_signal, output_signal
from .violin import ENTRIES, ENTRY_PART, WireIncrement, congruence, pair_operator, pair_operators, phi_key


MIRROR_MAP = 2_000_000   # numbers of the dense maps Z of a block's even and odd halves, at most (16 MB)

SINGULAR = ("the dynamic matrix K(f) − ω² M + iω G is singular at one of the frequencies: the model has an "
            "undamped, lossless resonance exactly on the grid or a coordinate without stiffness or mass (change the "
            "frequencies or check the model)")


@dataclass
class LossGroups:
    """The lossy parts merged by equal φ(f): φ of each group and every part's entries."""

    phis: np.ndarray            # (groups, F)
    entries: PartEntries        # each lossy part's block as entries (sus_cli.analysis.assembly)
    group_of_part: np.ndarray   # the group of each lossy part (−1: φ = 0 on the grid)
    _selected: dict = field(default_factory=dict)

    def select(self, kind: int):
        """(row, col, value, group) of the entries of ``kind`` (0 solved×solved, 1 solved×params,
        2 params×params) of the parts with a group."""
        if kind not in self._selected:
            self._selected[kind] = self.entries.select(kind, self.group_of_part)
        return self._selected[kind]


@dataclass
class BlockOperators:
    """A(f) over one block, as the values at the flat positions (a·n + b) something reaches:
    K, M, G there, the loss groups' operator (groups, P) and the wires' (real L, imag L, Q, where)."""

    positions: np.ndarray
    K: np.ndarray
    M: np.ndarray
    G: np.ndarray
    loss: object              # (operator (groups, R) dense or scipy.sparse, the R positions it reaches) or None
    wires: list
    layout: object = None     # the banded layout of a large block, once asked (False: none)
    stacked: object = False   # K, M, G and the losses as one real operator (assembly.stacked_operator), or False
    static_key: tuple = ()    # its frequency-independent part's key in the linearisation's store (static_store)


def _stacked(K: np.ndarray, M: np.ndarray, G: np.ndarray, loss, groups: int):
    """:func:`sus_cli.analysis.assembly.stacked_operator`, or False where there is none."""
    stacked = stacked_operator(K, M, G, loss, groups)
    return False if stacked is None else stacked


def frequencies(fmin: float, fmax: float, points: int) -> np.ndarray:
    """Log-spaced frequencies in Hz, checked."""
    if not (fmin > 0 and np.isfinite(fmin)):
        raise UsageError(f"fmin must be positive (got {fmin:g} Hz)")
    if not fmax > fmin:
        raise UsageError(f"fmin must be below fmax (got {fmin:g} Hz >= {fmax:g} Hz)")
    if points < 1:
        raise UsageError(f"points must be positive (got {points})")
    return np.logspace(np.log10(fmin), np.log10(fmax), points)


class Dynamics:
    """The linear dynamics of a model about its equilibrium, in the frequency domain."""

    def __init__(self, model):
        self.model = model
        self.compiled = c = model.compiled
        self.eq = eq = model.equilibrium()
        mats = eq.matrices.dynamic()   # with the real stiffness of the dynamics only (SUMCON's heat links)
        self.mats = mats
        self.names = c.names
        self.solved = np.r_[mats.var, mats.float].astype(int)
        self.param = mats.param
        self._solved_row = np.full(len(self.names), -1)
        self._solved_row[self.solved] = np.arange(self.solved.size)
        self._param_row = np.full(len(self.names), -1)
        self._param_row[self.param] = np.arange(self.param.size)
        self._grid = None         # (size, first, last) of the array last seen, which is _grid_array
        self._grid_array = None
        self._grid_values = None  # a copy of the frequency grid the cache below belongs to
        self._cache: dict = {}     # per grid: φ of each part, merged loss groups, blocks
        self._wires = None         # the wires with mass (analysis.violin.MassiveWire), when first asked
        self._loss_keys = loss_keys(mats)   # parts with equal keys share one φ(f)

    # -- signals -------------------------------------------------------------------
    def input(self, text: str) -> Signal:
        """An input by name (see :mod:`sus_cli.analysis.signals`)."""
        return input_signal(self.compiled, self.eq.x, text)

    def output(self, text: str) -> Signal:
        """An output by name (see :mod:`sus_cli.analysis.signals`)."""
        return output_signal(self.compiled, text)

    # -- matrices ------------------------------------------------------------------
    def positions(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions of global coordinates ``idx`` within the solved coordinates and within the
        params (−1 where a coordinate is not one of them)."""
        return self._solved_row[idx], self._param_row[idx]

    def phi(self, part, f: np.ndarray) -> np.ndarray:
        """φ(f) of a part, computed once per frequency grid and per distinct loss and context
        (:func:`sus_cli.analysis.assembly.loss_keys`)."""
        cache = self._for_grid(f)
        key = ("phi", self._loss_keys.get(id(part), id(part)))
        if key not in cache and "phis" not in cache:
            self._phis(f)
        if key not in cache:
            cache[key] = part.phi(f)
        return cache[key]

    def _phis(self, f: np.ndarray) -> None:
        """φ(f) of every distinct loss of the model's parts into the grid's cache: the constants and
        Debye peaks of all of them (:meth:`sus_cli.mechanics.losses.Loss.phi_terms`) in one array
        operation, which gives each part's ``phi`` bit for bit (a Python call per loss costs ~50 µs,
        its arithmetic ~5); a loss of another form (an expression) by its own ``phi``. A value that
        is not finite or above 1 is passed to the part's ``phi``, which refuses it with its message."""
        cache = self._for_grid(f)
        cache["phis"] = True
        store = static_store(self.mats)   # the terms depend on the loss and its numbers only: the key
        first: dict = {}   # key -> (part, terms): in the parts' order, so errors come in that order
        for part in self.mats.parts:
            key = ("phi", self._loss_keys.get(id(part), id(part)))
            if part.loss is None or key in first or key in cache:
                continue
            if key not in store:
                store[key] = part.loss.phi_terms(part.context)
            terms = store[key]
            if terms is None:
                cache[key] = part.phi(f)
            else:
                first[key] = (part, terms)
        values = phi_of_terms([terms for _, terms in first.values()], f)
        fine = np.all(np.isfinite(values) & (values <= 1), axis=1)
        for n, (key, (part, _)) in enumerate(first.items()):
            cache[key] = values[n] if fine[n] else part.phi(f)

    def phi_index(self, part, f: np.ndarray) -> int:
        """A number for the part's φ(f) on this grid, equal for two parts exactly when their φ arrays
        are equal (bit for bit); once per grid and distinct loss, so that merging parts by φ hashes
        each distinct array once, not a copy of it per part."""
        cache = self._for_grid(f)
        key = ("phi index", self._loss_keys.get(id(part), id(part)))
        if key not in cache:
            index = cache.setdefault("phi indices", {})
            cache[key] = index.setdefault(self.phi(part, f).tobytes(), len(index))
        return cache[key]

    def lossy_phis(self, f: np.ndarray) -> tuple:
        """(the model's lossy parts, φ(f) of each, :meth:`phi_index` of each), once per frequency grid."""
        cache = self._for_grid(f)
        if "lossy" not in cache:
            parts = [part for part in self.mats.parts if part.loss is not None]
            if "phis" not in cache:
                self._phis(f)
            keys = [self._loss_keys[id(part)] for part in parts]   # every lossy part of the model has one
            phis = [cache[("phi", key)] for key in keys]            # all evaluated by _phis
            index = cache.setdefault("phi indices", {})
            for key, phi in zip(keys, phis):   # as phi_index, without a call per part
                if ("phi index", key) not in cache:
                    cache[("phi index", key)] = index.setdefault(phi.tobytes(), len(index))
            cache["lossy"] = (parts, phis, [cache[("phi index", key)] for key in keys])
        return cache["lossy"]

    def phi_key(self, part, f: np.ndarray) -> bytes:
        """:func:`sus_cli.analysis.violin.phi_key` of a part's φ(f), once per frequency grid."""
        cache = self._for_grid(f)
        key = ("phi key", self._loss_keys.get(id(part), id(part)))
        if key not in cache:
            cache[key] = phi_key(self.phi(part, f))
        return cache[key]

    def _for_grid(self, f: np.ndarray) -> dict:
        """The cache of quantities that depend on the frequency grid, reset when it changes: the same
        array with the same ends as the last call (the hot path, ~100 calls per analysis), else
        compared by value (two grids may share their size and ends: linear and log-spaced)."""
        if f is self._grid_array and (f.size, float(f[0]), float(f[-1])) == self._grid:
            return self._cache
        if self._grid_values is None or f.shape != self._grid_values.shape or not np.array_equal(f, self._grid_values):
            self._grid_values, self._cache = np.array(f, dtype=float), {}
        self._grid_array, self._grid = f, (f.size, float(f[0]), float(f[-1]))
        return self._cache

    def loss_groups(self, f: np.ndarray) -> "LossGroups":
        """The lossy parts merged by equal φ(f) (:class:`LossGroups`), once per frequency grid."""
        cache = self._for_grid(f)
        if "groups" not in cache:
            parts, part_phis, indices = self.lossy_phis(f)
            index: dict = {}   # phi_index -> group, or −1 for a φ that is 0 on the grid
            phis = []
            group_of_part = np.full(len(parts), -1)
            for n, (phi, distinct) in enumerate(zip(part_phis, indices)):
                if distinct not in index:
                    index[distinct] = len(phis) if np.any(phi) else -1
                    if index[distinct] >= 0:
                        phis.append(phi)
                group_of_part[n] = index[distinct]
            entries = part_entries(self.mats, parts, self._solved_row, self._param_row)
            cache["groups"] = LossGroups(np.array(phis).reshape(len(phis), f.size), entries, group_of_part)
        return cache["groups"]

    @property
    def wires(self) -> list:
        """The wires with mass (:class:`sus_cli.analysis.violin.MassiveWire`)."""
        if self._wires is None:
            from .violin import massive_wires

            self._wires = massive_wires(self.compiled, self.eq)
        return self._wires

    def wire_increments(self, f: np.ndarray) -> list:
        """[:class:`~sus_cli.analysis.violin.WireIncrement`] per wire with mass: L = ΔK + i Σ_j φ_j ΔD_j
        over its 40 local entries, with its positions and J; computed once per frequency grid."""
        if not self.wires:
            return []
        cache = self._for_grid(f)
        if "wires" not in cache:
            from .violin import WireDynamics

            out = []
            shared: dict = {}   # mirrored copies: the same arrays and the same φ give the same L
            for wire, dk, dd in WireDynamics(self.wires).entry_increments(f):
                q, p = self.positions(wire.idx)
                losses = [(part, self.phi(part, f)) for part in wire.parts.values()]
                key = (id(dk),) + tuple(self.phi_key(part, f) for part, _ in losses)
                if key not in shared:
                    phis = np.zeros(dd.shape)
                    for part, phi in losses:
                        phis[:, ENTRY_PART == part.family] = phi[:, None]
                    shared[key] = phis * dd
                out.append(WireIncrement(q, p, wire.jacobian, dk, shared[key], dd, losses, key))
            cache["wires"] = out
        return cache["wires"]

    def dynamic_matrix(self, f: np.ndarray, sub: np.ndarray | None = None) -> np.ndarray:
        """A(f) over the solved coordinates (vars and floats), shape (F, ns, ns), complex.

        ``sub`` (positions within the solved coordinates) restricts it to a block.
        """
        f = np.asarray(f, dtype=float)
        pos = np.arange(self.solved.size) if sub is None else np.asarray(sub)
        block = self._block(f, pos)
        values = self._values(f, block)
        if block.positions.size == pos.size**2:
            return values.reshape(f.size, pos.size, pos.size)
        A = np.zeros((f.size, pos.size**2), dtype=complex)
        A[:, block.positions] = values
        return A.reshape(f.size, pos.size, pos.size)

    def _block(self, f: np.ndarray, pos: np.ndarray) -> "BlockOperators":
        """What A(f) over the block ``pos`` is made of (:class:`BlockOperators`), once per grid and block."""
        cache = self._for_grid(f)
        key = ("block", pos.tobytes())
        if key in cache:
            return cache[key]
        groups = self.loss_groups(f)
        operators = self.wire_operators(f, pos)
        # what does not depend on the frequencies but through which parts share a φ: once per linearisation
        static_key = ("block", pos.tobytes(), groups.group_of_part.tobytes(), len(groups.phis),
                      tuple(touched.tobytes() for *_, touched in operators))
        store = static_store(self.mats)
        if static_key not in store:
            store[static_key] = self._static_block(pos, groups, [touched for *_, touched in operators])
        positions, K, M, G, loss, stacked = store[static_key]
        wires = [(real, imag, q_op, np.searchsorted(positions, touched)) for real, imag, q_op, touched in operators]
        cache[key] = BlockOperators(positions, K, M, G, loss, wires, stacked=stacked, static_key=static_key)
        return cache[key]

    def _static_block(self, pos: np.ndarray, groups: "LossGroups", touched: list) -> tuple:
        """(positions, K, M, G, loss, stacked) of :class:`BlockOperators` over the block ``pos``, from the
        linearisation, the loss groups' parts and the flat positions some wire's mass reaches."""
        size = pos.size
        q = self.solved[pos]
        K, M, G = (m[np.ix_(q, q)].ravel() for m in (self.mats.K, self.mats.M, self.mats.G))
        where = np.full(self.solved.size, -1)
        where[pos] = np.arange(size)
        rows, cols, values, group = groups.select(0)
        inside = (where[rows] >= 0) & (where[cols] >= 0)
        loss_flat = where[rows[inside]] * size + where[cols[inside]]
        # only the entries something reaches (and the diagonal): even a small block is mostly zeros
        reached = [np.nonzero((K != 0) | (M != 0) | (G != 0))[0], loss_flat, np.arange(size) * (size + 1)]
        positions = np.unique(np.concatenate(reached + touched))
        loss = None
        if len(groups.phis) and loss_flat.size:   # over the entries some loss reaches
            reached, at = np.unique(np.searchsorted(positions, loss_flat), return_inverse=True)
            operator = group_operator(group[inside], at, values[inside], len(groups.phis), reached.size,
                                      dense_limit=SMALL_DENSE)
            if not isinstance(operator, np.ndarray) and operator.nnz > 0.2 * len(groups.phis) * reached.size:
                operator = operator.toarray()   # not sparse enough to gain from a sparse product
            loss = (operator, reached)
        K, M, G = K[positions], M[positions], G[positions]
        return positions, K, M, G, loss, _stacked(K, M, G, loss, len(groups.phis))

    def _values(self, f: np.ndarray, block: "BlockOperators", rows=slice(None)) -> np.ndarray:
        """A(f)'s entries at ``block.positions``, (F, P) complex (at the frequency positions ``rows``)."""
        w = 2 * np.pi * f[rows]
        phis = self.loss_groups(f).phis
        if block.stacked is not False:   # a small block: one real product gives A's interleaved parts
            coefficients = np.empty((w.size, block.stacked.shape[0]))
            coefficients[:, 0], coefficients[:, 1], coefficients[:, 2] = 1.0, -(w**2), w
            coefficients[:, 3:] = phis[:, rows].T
            out = (coefficients @ block.stacked).view(complex)
            real, imag = out.real, out.imag
        else:
            out = np.empty((w.size, block.positions.size), dtype=complex)
            interleaved = out.view(float).reshape(w.size, block.positions.size, 2)   # written in place: no stacking
            real, imag = interleaved[..., 0], interleaved[..., 1]
            np.multiply(-(w**2)[:, None], block.M[None], out=real)
            real += block.K[None]
            imag[...] = 0.0
            if block.loss is not None:
                operator, reached = block.loss
                imag[:, reached] = weighted(phis[:, rows].T, operator)
            if block.G.any():
                imag += w[:, None] * block.G[None]
        for real_part, imag_part, q_op, at in block.wires:   # every wire in one product
            real[:, at] += weighted(real_part[rows], q_op)
            imag[:, at] += weighted(imag_part[rows], q_op)
        return out

    def solve_block(self, f: np.ndarray, pos: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """x = A(f)⁻¹ rhs over the block ``pos`` (positions in the solved coordinates), rhs (F, block, k).

        A small block is one batched dense solve (of its even and odd halves when the model's
        mirror symmetry splits it, :meth:`mirror_split`, each only if the right-hand side has a part
        in it beyond 1e4 ulps of the terms of its sums and differences); a large one a banded solve per frequency in a
        reverse Cuthill–McKee order (memory ∝ its entries), or chunks of dense solves if its band
        is wide (:mod:`sus_cli.analysis.assembly`).
        """
        f = np.asarray(f, dtype=float)
        block = self._block(f, pos)
        halves = self.mirror_split(f, pos) if pos.size <= DENSE_BLOCK else []
        if halves:
            k = rhs.shape[2]
            columns = np.ascontiguousarray(rhs.transpose(0, 2, 1)).reshape(-1, pos.size)   # (F k, n): one product
            bases = np.vstack([basis for basis, _ in halves])    # both halves' rows: T of the whole block
            projected = columns @ bases.T
            rounding = 1e4 * np.finfo(float).eps * (np.abs(columns) @ np.abs(bases.T))
            out = None
            start = 0
            for basis, half in halves:   # x = Σ Tᵀ (T A Tᵀ)⁻¹ T rhs over both halves
                m = basis.shape[0]
                part, start = slice(start, start + m), start + m
                if np.all(np.abs(projected[:, part]) <= rounding[:, part]):
                    continue   # a symmetric input or output (the quad's x00, x3) has no odd part but rounding
                x = self.solve(self._values(f, half).reshape(f.size, m, m),   # the half is dense
                               projected[:, part].reshape(f.size, k, m).transpose(0, 2, 1))
                back = (np.ascontiguousarray(x.transpose(0, 2, 1)).reshape(-1, m) @ basis).reshape(
                    f.size, k, pos.size).transpose(0, 2, 1)
                out = back if out is None else out + back
            return np.zeros(rhs.shape, dtype=complex) if out is None else out
        if pos.size <= DENSE_BLOCK:
            A = np.zeros((f.size, pos.size * pos.size), dtype=complex)
            A[:, block.positions] = self._values(f, block)
            return self.solve(A.reshape(f.size, pos.size, pos.size), rhs)
        if block.layout is None:
            block.layout = banded_layout(block.positions, pos.size) or False
        out = np.empty(rhs.shape, dtype=complex)
        chunk = max(1, CHUNK_BYTES // (48 * block.positions.size))   # A's entries (and their parts) per chunk
        try:
            for start in range(0, f.size, chunk):
                rows = slice(start, min(f.size, start + chunk))
                values = self._values(f, block, rows)
                if block.layout:
                    out[rows] = banded_solve(block.layout, values, rhs[rows])
                else:
                    out[rows] = dense_solve(values, block.positions, pos.size, rhs[rows])
        except np.linalg.LinAlgError:
            raise SusError(SINGULAR) from None
        return out

    def mirror_split(self, f: np.ndarray, pos: np.ndarray) -> list:
        """[(T, BlockOperators of T A(f) Tᵀ)] for the even and the odd half of the block ``pos`` under
        the model's mirror symmetry (:mod:`sus_cli.analysis.mirror`; T has orthonormal rows), or []
        if the block has no mirrored pair or the symmetry does not hold to rounding; once per grid
        and block."""
        cache = self._for_grid(f)
        key = ("mirror", pos.tobytes())
        if key not in cache:
            cache[key] = []
            block = self._block(f, pos)
            for axis, split in enumerate(self._static_splits(pos, block)):
                if self._mirror_holds(f, pos, block, *split["permutation"]):
                    cache[key] = [(basis, self._reduced(block, positions, Z, static, len(self.loss_groups(f).phis),
                                                        block.static_key + (axis, n)))
                                  for n, (basis, (positions, Z), static)
                                  in enumerate(zip(split["bases"], split["maps"], split["static"]))]
                    break
        return cache[key]

    def _static_splits(self, pos: np.ndarray, block: "BlockOperators") -> list:
        """What of the mirror split of the block ``pos`` does not depend on the frequencies, once per
        linearisation: for each axis (in turn) whose signed permutation (partner, sign) is an involution
        of the block's coordinates and commutes with K, M and G (:meth:`_static_holds`), its even and
        odd bases T, their maps Z and K, M, G mapped by them."""
        store = static_store(self.mats)
        key = ("mirror", pos.tobytes(), block.positions.tobytes())
        if key in store:
            return store[key]
        splits = []
        coordinates = [self.compiled.coordinates[i] for i in self.solved[pos]]
        for axis in mirror_axes(coordinates):
            permutation = signed_permutation(coordinates, self.compiled.frame, axis)
            bases = None if permutation is None else even_odd_bases(*permutation)
            if bases is None or not self._static_holds(pos, block, *permutation):
                continue
            maps = [reduced_map(basis, block.positions, pos.size) for basis in bases]
            if sum(Z.size for _, Z in maps) > MIRROR_MAP:
                continue   # a large block: the dense change of basis would cost more than it saves
            static = [(block.K @ Z, block.M @ Z, block.G @ Z) for _, Z in maps]
            splits.append({"permutation": permutation, "bases": bases, "maps": maps, "static": static})
        store[key] = splits
        return splits

    def _static_holds(self, pos: np.ndarray, block: "BlockOperators", partner, sign) -> bool:
        """Whether the signed permutation (partner, sign) commutes with K, M and G over the block, entry
        by entry within 1e4 ulps of its terms' scale (K: its terms' largest entries; M, G: their own
        largest entry)."""
        ulps = 1e4 * np.finfo(float).eps
        noise = static_adjacency(self.mats, self.solved)[0][np.ix_(pos, pos)].ravel()[block.positions]
        checks = [(block.K, noise), (block.M, np.full(noise.shape, ulps * np.max(np.abs(block.M)))),
                  (block.G, np.full(noise.shape, ulps * np.max(np.abs(block.G))))]
        return all(commutes(values, scale, block.positions, pos.size, partner, sign) for values, scale in checks)

    def _mirror_holds(self, f: np.ndarray, pos: np.ndarray, block: "BlockOperators", partner, sign) -> bool:
        """Whether the signed permutation (partner, sign), which commutes with K, M and G
        (:meth:`_static_holds`), commutes with the losses' imaginary part and the wires' mass (real and
        imaginary) over the block, each at the seven frequencies of :meth:`blocks`, entry by entry within
        1e4 ulps of its terms' scale (the losses: the largest φ times K's; the wires: their largest
        entry at each frequency, as an entry that vanishes by symmetry can be one Jacobian's rounding)."""
        size = partner.size
        picks = np.unique(np.linspace(0, f.size - 1, 7).astype(int))
        ulps = 1e4 * np.finfo(float).eps
        checks = []
        if block.loss is not None:
            operator, reached = block.loss
            phis = self.loss_groups(f).phis[:, picks]
            noise = static_adjacency(self.mats, self.solved)[0][np.ix_(pos, pos)].ravel()[block.positions]
            checks.append((weighted(phis.T, operator), np.max(phis, axis=0)[:, None] * noise[reached][None],
                           block.positions[reached]))
        for real, imag, q_op, at in block.wires:   # a wire's rounding: of its largest entries (Jacobians' zeros)
            magnitude = abs(q_op)
            for part in (real[picks], imag[picks]):
                largest = np.max(weighted(np.abs(part), magnitude), axis=1, keepdims=True)
                checks.append((weighted(part, q_op), np.broadcast_to(ulps * largest, (picks.size, at.size)),
                               block.positions[at]))
        return all(commutes(values, scale, positions, size, partner, sign)
                   for values, scale, positions in checks)

    def _reduced(self, block: "BlockOperators", positions: np.ndarray, Z: np.ndarray, static, groups: int,
                 key: tuple) -> "BlockOperators":
        """The operators of T A Tᵀ at its flat ``positions`` from A's (T A Tᵀ = A[block.positions] @ Z):
        each of A's terms mapped by Z, as A(f) is linear in them; ``static`` is (K Z, M Z, G Z), ``groups``
        the number of loss groups. The losses' map is kept in the linearisation's store under ``key``
        (the block's static key, the axis and the half), the wires' is made per grid."""
        def mapped(operator, rows):
            product = np.asarray(operator @ Z[rows])
            keep = np.nonzero(np.any(product != 0, axis=0))[0]
            return product[:, keep], keep

        store = static_store(self.mats)
        if ("half",) + key not in store:
            loss = None
            if block.loss is not None:
                operator, reached = mapped(*block.loss)
                loss = (operator, reached) if reached.size else None
            store[("half",) + key] = (loss, _stacked(*static, loss, groups))
        loss, stacked = store[("half",) + key]
        wires = [(real, imag, *mapped(q_op, at)) for real, imag, q_op, at in block.wires]
        return BlockOperators(positions, *static, loss, wires, stacked=stacked)

    def wire_entries(self, f: np.ndarray, pos: np.ndarray, key=None) -> dict:
        """The wires with mass grouped by the L they share (and by ``key(wire's losses)``): {group:
        (its first WireIncrement, their pair operator (columns, Q) over the block ``pos``
        (:func:`sus_cli.analysis.violin.pair_operator`), [losses of each wire])}."""
        where = np.full(self.solved.size, -1)
        where[pos] = np.arange(pos.size)
        groups: dict = {}
        for n, inc in enumerate(self.wire_increments(f)):
            at = np.where(inc.q >= 0, where[np.maximum(inc.q, 0)], -1)
            keep = np.nonzero(at >= 0)[0]
            if not keep.size:
                continue
            group = inc.key + (() if key is None else key(inc.losses))
            entry = groups.setdefault(group, (inc, [], [], []))
            entry[1].append(n)
            entry[2].append((at[keep], inc.jacobian[:, keep]))
            entry[3].append(inc.losses)
        out = {}
        for group, (inc, members, entries, losses) in groups.items():
            static = (pos.tobytes(), tuple(members))   # the same wires over the same block: the same Q
            pairs = pair_operators(self.compiled, self.eq)
            if static not in pairs:
                pairs[static] = pair_operator(entries, pos.size)
            out[group] = (inc, pairs[static], losses)
        return out

    def wire_operators(self, f: np.ndarray, pos: np.ndarray) -> list:
        """[(Re L[:, columns], Im L[:, columns], Q, touched)] for the block ``pos``: every wire type's
        pair operator (:func:`sus_cli.analysis.violin.pair_operator`) stacked and restricted to the
        entries of the block's A(f) that some wire reaches (flat positions ``touched``), so that the
        wires' increment of A(f) is two real matrix products; cached per block."""
        if not self.wires:
            return []
        cache = self._for_grid(f)
        key = ("operators", pos.tobytes())
        if key not in cache:
            reals, imags, ops = [], [], []
            for inc, (columns, q_op), _ in self.wire_entries(f, pos).values():
                reals.append(inc.stiffness[:, columns])
                imags.append(inc.loss[:, columns])
                ops.append(q_op)
            if ops:
                q_op = stack_rows(ops)
                touched = nonzero_columns(q_op)   # the entries of A some wire reaches
                cache[key] = [(np.hstack(reals), np.hstack(imags), columns_of(q_op, touched), touched)]
            else:
                cache[key] = []
        return cache[key]

    def blocks(self, f: np.ndarray) -> np.ndarray:
        """Label of the independent block of each solved coordinate.

        A symmetric suspension splits exactly into blocks (the quad's x/pitch, y/roll, yaw,
        vertical): entries that vanish by symmetry come out as rounding noise of the terms
        that cancel in them. An entry of K, M, G or of the losses' imaginary part (checked at
        seven frequencies) counts as a coupling unless it is within 1e4 ulps of the sum, over
        the terms that touch it, of each term's largest entry (a term's rounding scale);
        dropping such an entry changes answers by about that much, and a model with a real
        asymmetry stays one block (tested).
        """
        cache = self._for_grid(f)
        if "blocks" not in cache:
            q, ns = self.solved, self.solved.size
            noise, adjacency = static_adjacency(self.mats, q)
            adjacency = adjacency.copy()
            picks = np.unique(np.linspace(0, f.size - 1, 7).astype(int))
            groups = self.loss_groups(f)
            if len(groups.phis):
                # the imaginary part as it enters A: parts whose couplings cancel in the sum
                # (four fibres, each with its own tension-dependent φ) cancel here too
                store = static_store(self.mats)   # the operator depends on which parts share a φ only
                static_key = ("loss adjacency", groups.group_of_part.tobytes(), len(groups.phis))
                if static_key not in store:
                    rows, cols, values, group = groups.select(0)
                    flat, at = compact(rows * ns + cols, ns * ns)
                    store[static_key] = flat, group_operator(group, at, values, len(groups.phis), flat.size)
                flat, operator = store[static_key]
                phis = groups.phis[:, picks]                                   # (groups, picks)
                imag = weighted(phis.T, operator)                              # (picks, P)
                scale = np.max(phis, axis=0)[:, None] * noise.ravel()[flat][None]
                adjacency.ravel()[flat[np.any(np.abs(imag) > scale, axis=0)]] = True
            if self.wires:   # the wires' mass, summed over the wires as K is: their symmetric parts cancel
                flats, mats, scales = [], [], []
                for inc in self.wire_increments(f):
                    qpos, jac = inc.q, inc.jacobian
                    keep = np.nonzero(qpos >= 0)[0]
                    mat = congruence(jac[:, keep], inc.matrix(picks)).reshape(picks.size, -1)
                    flats.append((qpos[keep][:, None] * ns + qpos[keep][None, :]).ravel())
                    mats.append(mat)
                    scales.append(np.broadcast_to(np.max(np.abs(mat), axis=1)[:, None], mat.shape))
                flat, at = np.unique(np.concatenate(flats), return_inverse=True)
                mat, scale = np.concatenate(mats, axis=1), np.concatenate(scales, axis=1)
                summed = np.array([np.bincount(at, weights=mat[n].real, minlength=flat.size)
                                   + 1j * np.bincount(at, weights=mat[n].imag, minlength=flat.size)
                                   for n in range(picks.size)])
                rounding = np.array([np.bincount(at, weights=scale[n], minlength=flat.size)
                                     for n in range(picks.size)])
                adjacency.ravel()[flat[np.any(np.abs(summed) > 1e4 * np.finfo(float).eps * rounding, axis=0)]] = True
            cache["blocks"] = components(adjacency)
        return cache["blocks"]

    def block_of(self, f, rows: np.ndarray) -> np.ndarray:
        """Positions of the block that ``rows`` (positions in the solved coordinates) are in;
        all of them if they span several blocks."""
        labels = self.blocks(f)
        hit = np.unique(labels[rows])
        if hit.size > 1:
            return np.arange(labels.size)
        return np.nonzero(labels == hit[0])[0]

    def solve_touched(self, f: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """x = A(f)⁻¹ rhs for rhs (F, ns, k), solving only the blocks the right-hand side reaches."""
        rows = np.nonzero(np.any(rhs != 0, axis=(0, 2)))[0]
        x = np.zeros(rhs.shape, dtype=complex)
        labels = self.blocks(f)
        for label in np.unique(labels[rows]):  # block by block: no cross-block rounding noise
            sub = np.nonzero(labels == label)[0]
            x[:, sub] = self.solve_block(f, sub, rhs[:, sub])
        return x

    def support_force(self, f: np.ndarray, s: np.ndarray, drop_rounding: bool = False) -> np.ndarray:
        """−A_qp(f) s: the generalised force on the solved coordinates of a support displacement s.

        With ``drop_rounding``, entries of K_qp s, M_qp s, G_qp s and of each loss block that
        vanish by symmetry but come out as rounding noise of the terms that cancel in them
        (within 1e4 ulps of the terms' rounding scale, as in :meth:`blocks`) are set to zero,
        each before it is weighted by its power of ω, so that a real coupling is never dropped
        at high frequency.
        """
        w = 2 * np.pi * np.asarray(f, dtype=float)
        q, p = self.solved, self.param
        if drop_rounding:
            noise = 1e4 * np.finfo(float).eps * (self.mats.magnitude[np.ix_(q, p)] @ np.abs(s))
        else:
            noise = np.full(q.size, -1.0)

        def coupling(v):
            return np.where(np.abs(v) > noise, v, 0.0)

        K, M, G = (coupling(m[np.ix_(q, p)] @ s) for m in (self.mats.K, self.mats.M, self.mats.G))
        groups = self.loss_groups(f)
        forces = np.zeros((0, q.size))
        if len(groups.phis):   # each group's B_qp s, rounding dropped group by group
            rows, cols, values, group = groups.select(1)
            forces = coupling(np.bincount(group * q.size + rows, weights=values * s[cols],
                                          minlength=len(groups.phis) * q.size).reshape(len(groups.phis), q.size))
        wires = [(inc, np.nonzero(inc.q >= 0)[0], np.nonzero(inc.p >= 0)[0]) for inc in self.wire_increments(f)]
        wires = [(inc, rows, cols) for inc, rows, cols in wires if rows.size and cols.size]   # hanging from it
        reached = (K != 0) | (M != 0) | (G != 0) | np.any(forces != 0, axis=0)
        for inc, rows, _ in wires:
            reached[inc.q[rows]] = True
        at = np.nonzero(reached)[0]   # the coordinates a support displacement pushes (few): work on those
        out = np.zeros((f.size, q.size), dtype=complex)
        part = np.empty((f.size, at.size), dtype=complex)
        part.real = (w**2)[:, None] * M[at][None] - K[at][None]
        part.imag = -w[:, None] * G[at][None]
        if forces.size:
            loss = groups.phis.T @ forces[:, at]
            if drop_rounding:   # mirrored parts whose φ differ by rounding: their sum cancels to rounding
                loss[np.abs(loss) <= 1e4 * np.finfo(float).eps * (groups.phis.T @ np.abs(forces[:, at]))] = 0.0
            part.imag -= loss
        if wires:
            where = np.full(q.size, -1)
            where[at] = np.arange(at.size)
            pushed = np.zeros(part.shape, dtype=complex)
            rounding = np.zeros(part.shape)
            for inc, rows, cols in wires:   # L moved over L's 40 entries: (F, 40) @ (40, 12), then Jᵀ
                moved, jac = inc.jacobian[:, cols] @ s[inc.p[cols]], inc.jacobian[:, rows]
                spread = np.zeros((ENTRIES.size, 12))
                spread[np.arange(ENTRIES.size), ENTRIES // 12] = moved[ENTRIES % 12]
                for values, out_ in ((inc.stiffness, pushed.real), (inc.loss, pushed.imag)):
                    out_[:, where[inc.q[rows]]] += (values @ spread) @ jac
                    rounding[:, where[inc.q[rows]]] += (np.abs(values) @ np.abs(spread)) @ np.abs(jac)
            if drop_rounding:   # mirrored wires' forces that cancel by symmetry, as the static terms' above
                pushed[np.abs(pushed) <= 1e4 * np.finfo(float).eps * rounding] = 0.0
            part -= pushed
        out[:, at] = part
        return out

    def support_stiffness(self, f: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
        """rᵀ A_ss(f) s over the support coordinates, shape (F,)."""
        w = 2 * np.pi * np.asarray(f, dtype=float)
        p = self.param
        K, M, G = (r @ m[np.ix_(p, p)] @ s for m in (self.mats.K, self.mats.M, self.mats.G))
        out = (K - w**2 * M + 1j * w * G).astype(complex)
        groups = self.loss_groups(f)
        if len(groups.phis):
            rows, cols, values, group = groups.select(2)
            out = out + 1j * (np.bincount(group, weights=values * r[rows] * s[cols], minlength=len(groups.phis))
                              @ groups.phis)
        for inc in self.wire_increments(f):
            ppos = inc.p
            cols = np.nonzero(ppos >= 0)[0]
            if cols.size:
                j = inc.jacobian[:, cols]
                out = out + np.einsum("a,fab,b->f", j @ r[ppos[cols]], inc.matrix(), j @ s[ppos[cols]])
        return out

    def solve(self, A: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """Solve A(f) x = rhs at every frequency on the full vars+floats system.

        (Eliminating the floats per frequency by Schur complement gives the same answer
        on a smaller system, but the strided copies make it slower for models this size.)
        """
        try:
            return np.linalg.solve(A, rhs)
        except np.linalg.LinAlgError:
            raise SusError(SINGULAR) from None

    # -- analyses ------------------------------------------------------------------
    def transfer(self, inputs: list[Signal], outputs: list[Signal], f: np.ndarray) -> np.ndarray:
        """Responses, shape (F, outputs, inputs), complex; units output.unit / input.unit."""
        f = np.asarray(f, dtype=float)
        rhs = np.zeros((f.size, self.solved.size, len(inputs)), dtype=complex)
        for k, sig in enumerate(inputs):
            if sig.kind == "displacement":
                rhs[:, :, k] = self.support_force(f, sig.vector[self.param], drop_rounding=True)
            else:
                rhs[:, :, k] = sig.vector[self.solved][None, :]
        x = self.solve_touched(f, rhs)
        out = np.zeros((f.size, len(outputs), len(inputs)), dtype=complex)
        for a, o in enumerate(outputs):
            if o.kind != "reaction":
                out[:, a, :] = np.einsum("a,fak->fk", o.vector[self.solved], x)
                continue
            # the force of the suspension on the support: F_s = −(A_sq x + A_ss s)
            r = o.vector[self.param]
            coupling = self.support_force(f, r)                  # −A_qs r = −(r A_sq)ᵀ
            for k, sig in enumerate(inputs):
                out[:, a, k] = np.einsum("fa,fa->f", coupling, x[:, :, k])
                if sig.kind == "displacement":
                    out[:, a, k] -= self.support_stiffness(f, r, sig.vector[self.param])
        return out


class FrequencyResponse:
    """Transfer functions with named signals (like python-control's frequency responses).

    ``response["x3", "x00"]`` is the complex response from input x00 to output x3 over
    ``frequency`` (Hz), in ``response.unit("x3", "x00")`` (e.g. m/m); ``data`` has shape
    (frequencies, outputs, inputs).
    """

    def __init__(self, frequency: np.ndarray, data: np.ndarray, inputs: list[Signal], outputs: list[Signal]):
        self.frequency = np.asarray(frequency, dtype=float)
        self.data = data
        self.inputs = [s.label for s in inputs]
        self.outputs = [s.label for s in outputs]
        self._units = {(o.label, i.label): f"{o.unit}/{i.unit}" for o in outputs for i in inputs}

    def __getitem__(self, key) -> np.ndarray:
        output, input_ = key
        return self.data[:, self._position(self.outputs, output, "output"), self._position(self.inputs, input_, "input")]

    def unit(self, output: str, input_: str) -> str:
        return self._units[(output, input_)]

    def magnitude(self, output: str, input_: str) -> np.ndarray:
        return np.abs(self[output, input_])

    def phase(self, output: str, input_: str, unwrap: bool = True) -> np.ndarray:
        """Phase in degrees, unwrapped over frequency unless ``unwrap`` is False."""
        angle = np.angle(self[output, input_])
        return np.degrees(np.unwrap(angle) if unwrap else angle)

    @staticmethod
    def _position(labels, key, what) -> int:
        if isinstance(key, int):
            return key
        if key not in labels:
            raise UsageError(f"no {what} {key!r} in this response ({what}s: {', '.join(labels)})")
        return labels.index(key)

    def __repr__(self) -> str:
        return (f"FrequencyResponse({len(self.outputs)} outputs × {len(self.inputs)} inputs, "
                f"{self.frequency.size} frequencies {self.frequency[0]:g}–{self.frequency[-1]:g} Hz)")
