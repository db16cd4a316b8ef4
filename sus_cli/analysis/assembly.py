"""Sparse bookkeeping of A(f): the lossy parts as entries, sums over them, and banded solves.

A model's lossy parts (a few per wire, spring or blade) each touch a handful of coordinates.
Rather than one dense matrix per loss group (φ(f) shared), each part's block is kept as its
entries (row, column, value, part) over the solved coordinates and the params, built once per
linearisation. A block of A(f) then needs only the entries inside it, summed over the groups
with their φ(f) by one matrix product, (F, groups) @ (groups, positions): dense for a small
block, sparse (scipy.sparse) for a large one, so that memory grows with the number of entries,
not with (groups × coordinates²).

A large block (a long chain, or any model with no symmetry) is solved frequency by frequency
as a banded system (LAPACK's gbsv, partial pivoting) after a reverse Cuthill–McKee ordering of
its pattern; a small one (the quad's blocks of 4–18) as one batched dense solve.

Units: those of the matrices (N/m, N/rad, N·m/rad ...); frequencies in Hz.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

DENSE_BLOCK = 64          # blocks up to this size are solved densely, all frequencies at once
DENSE_PRODUCT = 200_000    # (groups × positions) up to this many numbers (1.6 MB): a dense operator, else sparse
SMALL_DENSE = 20_000       # a stacked operator of up to this many numbers stays dense whatever its zeros
CHUNK_BYTES = 16 << 20     # a large block's A(f) is built and solved in chunks of frequencies of this size


@dataclass
class PartEntries:
    """The nonzero entries of every lossy part's block, over (solved | params) positions.

    ``kind`` of each entry: 0 solved×solved, 1 solved×params, 2 params×params; ``row`` and
    ``col`` are positions within the solved coordinates or the params accordingly; ``part`` the
    position of the part in the list it was built from.
    """

    kind: np.ndarray
    row: np.ndarray
    col: np.ndarray
    value: np.ndarray
    part: np.ndarray

    def select(self, kind: int, group_of_part: np.ndarray):
        """(row, col, value, group) of the entries of ``kind`` whose part has a group (≥ 0)."""
        at = self.kind == kind
        group = group_of_part[self.part[at]]
        keep = group >= 0
        return self.row[at][keep], self.col[at][keep], self.value[at][keep], group[keep]


_ENTRIES: dict = {}   # id(matrices) -> (weak reference to them, {(positions, parts): PartEntries})


def part_entries(mats, parts: list, solved_row: np.ndarray, param_row: np.ndarray) -> PartEntries:
    """:class:`PartEntries` of ``parts`` (static: computed once per linearisation, as its matrices)."""
    key = (solved_row.tobytes(), param_row.tobytes(), tuple(id(p) for p in parts))
    hit = _ENTRIES.get(id(mats))
    if hit is None or hit[0]() is not mats:
        for old in [k for k, v in _ENTRIES.items() if v[0]() is None]:   # linearisations gone
            del _ENTRIES[old]
        hit = _ENTRIES[id(mats)] = (weakref.ref(mats), {})
    if key not in hit[1]:
        hit[1][key] = _part_entries(parts, solved_row, param_row)
    return hit[1][key]


def _part_entries(parts: list, solved_row: np.ndarray, param_row: np.ndarray) -> PartEntries:
    """Every part's nonzero local entries placed in the qq, qp and pp blocks, in the order part by
    part and, within a part, kind by kind (the order the sums over entries take, so it is kept:
    the rounding of the summed matrices depends on it). One array operation over all parts."""
    if not parts:
        return PartEntries(np.zeros(0, np.int8), np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros(0, int))
    pairs: dict = {}   # size -> (row, column) of each entry of a size × size local matrix, row-major
    ia, ib, values, owners = [], [], [], []
    for n, part in enumerate(parts):
        size = part.idx.size
        if size not in pairs:
            pairs[size] = (np.repeat(np.arange(size), size), np.tile(np.arange(size), size))
        a, b = pairs[size]
        ia.append(part.idx[a])
        ib.append(part.idx[b])
        values.append(part.local.ravel())
        owners.append(np.full(size * size, n))
    ia, ib, value, owner = (np.concatenate(x) for x in (ia, ib, values, owners))
    nonzero = value != 0
    ia, ib, value, owner = ia[nonzero], ib[nonzero], value[nonzero], owner[nonzero]
    qa, qb, pa, pb = solved_row[ia], solved_row[ib], param_row[ia], param_row[ib]
    kinds, rows, cols, at = [], [], [], []
    for kind, r, c in ((0, qa, qb), (1, qa, pb), (2, pa, pb)):
        hit = np.flatnonzero((r >= 0) & (c >= 0))
        kinds.append(np.full(hit.size, kind, dtype=np.int8))
        rows.append(r[hit])
        cols.append(c[hit])
        at.append(hit)
    kind, row, col, at = (np.concatenate(x) for x in (kinds, rows, cols, at))
    order = np.lexsort((at, kind, owner[at]))   # part, then kind, then the entry's place in the part
    at = at[order]
    return PartEntries(kind[order], row[order].astype(int), col[order].astype(int), value[at].astype(float),
                       owner[at].astype(int))


_LOSS_KEYS: dict = {}   # id(matrices) -> (weak reference to them, {id(part): key})


def loss_keys(mats) -> dict:
    """{id(part): key} over the lossy parts of a linearisation, equal keys for equal φ(f): the loss
    model by value (its dataclass repr: the terms and their numbers) and the numbers of its context
    that φ may use (the part, material, section, temperature and static tension; not the names for
    error messages). Mirrored copies and the stages that share a material share one φ evaluation;
    static, computed once per linearisation."""
    hit = _LOSS_KEYS.get(id(mats))
    if hit is None or hit[0]() is not mats:
        for old in [k for k, v in _LOSS_KEYS.items() if v[0]() is None]:   # linearisations gone
            del _LOSS_KEYS[old]
        keys = {}
        for part in mats.parts:
            if part.loss is not None:
                c = part.context
                keys[id(part)] = (type(part.loss).__name__, repr(part.loss), c.part, c.material_name,
                                  repr(c.material), repr(c.section), repr(c.temperature), repr(c.tension))
        hit = _LOSS_KEYS[id(mats)] = (weakref.ref(mats), keys)
    return hit[1]


_STATIC: dict = {}   # id(matrices) -> (weak reference to them, {key: value})


def static_store(mats) -> dict:
    """A dict for what depends on a linearisation only (not on the frequencies), shared by every
    Dynamics of it and dropped with it."""
    hit = _STATIC.get(id(mats))
    if hit is None or hit[0]() is not mats:
        for old in [k for k, v in _STATIC.items() if v[0]() is None]:   # linearisations gone
            del _STATIC[old]
        hit = _STATIC[id(mats)] = (weakref.ref(mats), {})
    return hit[1]


_ADJACENCY: dict = {}   # id(matrices) -> (weak reference to them, solved coordinates, (noise, adjacency))


def static_adjacency(mats, solved: np.ndarray):
    """(rounding scale 1e4 ulps of each entry's terms, K, M or G couples the two coordinates) over
    the solved coordinates: static, so computed once per linearisation (see Dynamics.blocks)."""
    hit = _ADJACENCY.get(id(mats))
    if hit is not None and hit[0]() is mats and np.array_equal(hit[1], solved):
        return hit[2]
    noise = 1e4 * np.finfo(float).eps * mats.magnitude[np.ix_(solved, solved)]
    adjacency = np.zeros(noise.shape, dtype=bool)
    for mat in (mats.K, mats.M, mats.G):
        adjacency |= np.abs(mat[np.ix_(solved, solved)]) > noise
    for old in [k for k, v in _ADJACENCY.items() if v[0]() is None]:   # linearisations gone
        del _ADJACENCY[old]
    _ADJACENCY[id(mats)] = (weakref.ref(mats), solved.copy(), (noise, adjacency))
    return noise, adjacency


def compact(flat: np.ndarray, size: int):
    """(positions, index of each entry among them) of flat positions < size: the unique positions
    for a large matrix, all of them (no sort) for a small one."""
    if size <= 100_000:
        return np.arange(size), flat
    return np.unique(flat, return_inverse=True)


def components(adjacency: np.ndarray) -> np.ndarray:
    """Connected-component label of each node of a symmetric boolean adjacency matrix, numbered in
    the order of each component's first node (as scipy's connected_components numbers them)."""
    n = adjacency.shape[0]
    if n > 200:
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import connected_components

        return connected_components(csr_matrix(adjacency), directed=False)[1]
    reach = (adjacency | adjacency.T | np.eye(n, dtype=bool)).astype(float)
    while True:   # paths of length 2^k: at most log2(n) squarings
        wider = (reach @ reach > 0).astype(float)
        if np.array_equal(wider, reach):
            break
        reach = wider
    first = np.argmax(reach > 0, axis=1)   # the component's smallest node
    return np.unique(first, return_inverse=True)[1].astype(np.int32)


def group_operator(group: np.ndarray, position: np.ndarray, value: np.ndarray, groups: int, positions: int,
                   dense_limit: int = DENSE_PRODUCT):
    """The (groups, positions) matrix Σ value at (group, position), duplicates summed: a dense
    array of up to ``dense_limit`` numbers, else a scipy.sparse CSR matrix."""
    if groups * positions <= dense_limit:
        flat = np.bincount(group * positions + position, weights=value, minlength=groups * positions)
        return flat.reshape(groups, positions)
    from scipy.sparse import csr_matrix

    out = csr_matrix((value, (group, position)), shape=(groups, positions))
    out.sum_duplicates()
    return out


def stacked_operator(K: np.ndarray, M: np.ndarray, G: np.ndarray, loss, groups: int, limit: int = DENSE_PRODUCT):
    """A(f) = K − ω² M + i ω G + i Σ_g φ_g(f) B_g at P flat positions as one real product: the
    operator O (3 + groups, 2P) with [1, −ω², ω, φ_1 … φ_g] (F, 3 + groups) @ O = A's real and
    imaginary parts interleaved, i.e. A (F, P) complex viewed as floats, with no strided writes
    (one BLAS call instead of five passes over A). ``loss`` is (B (groups, R) dense, the R
    positions it reaches) or None. None if O would hold more than ``limit`` numbers or B is sparse."""
    if loss is not None and not isinstance(loss[0], np.ndarray) or (3 + groups) * 2 * K.size > limit:
        return None
    out = np.zeros((3 + groups, K.size, 2))
    out[0, :, 0], out[1, :, 0], out[2, :, 1] = K, M, G
    if loss is not None:
        operator, reached = loss
        out[3:, reached, 1] = operator
    return out.reshape(3 + groups, 2 * K.size)


def weighted(weights: np.ndarray, operator) -> np.ndarray:
    """weights (F, G) @ operator (G, P), for a dense or a scipy.sparse operator: (F, P) dense."""
    if isinstance(operator, np.ndarray):
        return weights @ operator
    return np.asarray((operator.T @ weights.T).T)


def columns_of(operator, positions: np.ndarray):
    """operator[:, positions] for a dense or a scipy.sparse operator."""
    if isinstance(operator, np.ndarray):
        return operator[:, positions]
    return operator.tocsc()[:, positions].tocsr()


def stack_rows(operators: list):
    """The operators one above the other: dense if all are and the stack is small or not sparse
    (a product with it is then one BLAS call), else scipy.sparse CSR (a product costs its entries)."""
    if all(isinstance(op, np.ndarray) for op in operators):
        stacked = np.vstack(operators)
        if stacked.size <= SMALL_DENSE or np.count_nonzero(stacked) > 0.2 * stacked.size:
            return stacked
    from scipy.sparse import csr_matrix, vstack

    return vstack([csr_matrix(op) for op in operators], format="csr")


def nonzero_columns(operator) -> np.ndarray:
    """Positions of the columns with a nonzero entry."""
    if isinstance(operator, np.ndarray):
        return np.nonzero(np.any(operator != 0, axis=0))[0]
    coo = operator.tocoo()
    return np.unique(coo.col[coo.data != 0])


@dataclass
class BandedLayout:
    """How a block's entries (flat positions a·n + b) sit in LAPACK's band storage after a
    reverse Cuthill–McKee permutation ``order`` (new position i holds old coordinate order[i])."""

    order: np.ndarray
    lower: int
    upper: int
    band: np.ndarray   # flat index into the (lower + upper + 1, n) band array of each entry


def banded_layout(positions: np.ndarray, size: int) -> BandedLayout | None:
    """The band storage of a pattern (unique flat positions over size × size), or None when
    the band would be more than a third of the matrix (the dense solve is then as good)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    rows, cols = positions // size, positions % size
    pattern = csr_matrix((np.ones(rows.size), (rows, cols)), shape=(size, size))
    order = np.asarray(reverse_cuthill_mckee(pattern + pattern.T, symmetric_mode=True))
    new = np.empty(size, dtype=int)
    new[order] = np.arange(size)
    r, c = new[rows], new[cols]
    lower, upper = int(max(np.max(r - c), 0)), int(max(np.max(c - r), 0))
    if 3 * (lower + upper + 1) > size:
        return None
    return BandedLayout(order, lower, upper, (upper + r - c) * size + c)


def banded_solve(layout: BandedLayout, values: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x = A⁻¹ rhs at every frequency, A given by its entries ``values`` (F, P) in ``layout``;
    rhs (F, n, k). Raises numpy.linalg.LinAlgError when A is singular at a frequency."""
    from scipy.linalg import solve_banded

    f, n = rhs.shape[0], rhs.shape[1]
    out = np.empty(rhs.shape, dtype=complex)
    band = np.zeros((layout.lower + layout.upper + 1) * n, dtype=complex)
    for i in range(f):
        band[layout.band] = values[i]
        x = solve_banded((layout.lower, layout.upper), band.reshape(-1, n), rhs[i][layout.order],
                         check_finite=False)
        out[i][layout.order] = x
    return out


def dense_solve(values: np.ndarray, positions: np.ndarray, size: int, rhs: np.ndarray) -> np.ndarray:
    """x = A⁻¹ rhs at every frequency, A (size × size) given by its entries at flat ``positions``,
    as batched dense solves over chunks of frequencies (bounded memory)."""
    f = rhs.shape[0]
    chunk = max(1, CHUNK_BYTES // (16 * size * size))
    out = np.empty(rhs.shape, dtype=complex)
    for start in range(0, f, chunk):
        stop = min(f, start + chunk)
        A = np.zeros((stop - start, size * size), dtype=complex)
        A[:, positions] = values[start:stop]
        out[start:stop] = np.linalg.solve(A.reshape(-1, size, size), rhs[start:stop])
    return out
