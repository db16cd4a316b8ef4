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


import numpy as np

from ..errors import SusError, UsageError
from .signals import Signal, input_signal, output_signal
from .violin import ENTRY_PART, WireIncrement, congruence, pair_operator, phi_key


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
        self._grid = None         # the frequency grid the cache below belongs to
        self._cache: dict = {}     # per grid: φ of each part, merged loss groups, blocks
        self._wires = None         # the wires with mass (analysis.violin.MassiveWire), when first asked
        self._pairs: dict = {}     # (block, wires) -> their pair operator (static: any frequency grid)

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
        """φ(f) of a part, computed once per frequency grid."""
        cache = self._for_grid(f)
        key = ("phi", id(part))
        if key not in cache:
            cache[key] = part.phi(f)
        return cache[key]

    def phi_key(self, part, f: np.ndarray) -> bytes:
        """:func:`sus_cli.analysis.violin.phi_key` of a part's φ(f), once per frequency grid."""
        cache = self._for_grid(f)
        key = ("phi key", id(part))
        if key not in cache:
            cache[key] = phi_key(self.phi(part, f))
        return cache[key]

    def _for_grid(self, f: np.ndarray) -> dict:
        """The cache of quantities that depend on the frequency grid, reset when it changes."""
        grid = (f.size, float(f[0]), float(f[-1]))
        if grid != self._grid:
            self._grid, self._cache = grid, {}
        return self._cache

    def loss_groups(self, f: np.ndarray):
        """[(φ(f), blocks over solved×solved, solved×params, params×params)], equal φ merged."""
        cache = self._for_grid(f)
        if "groups" in cache:
            return cache["groups"]
        ns, npar = self.solved.size, self.param.size
        groups: dict = {}
        for part in self.mats.parts:
            if part.loss is None:
                continue
            phi = self.phi(part, f)
            if not np.any(phi):
                continue
            k = phi.tobytes()
            if k not in groups:
                groups[k] = (phi, np.zeros((ns, ns)), np.zeros((ns, npar)), np.zeros((npar, npar)))
            q, p = self.positions(part.idx)
            rq, cq, cp = q >= 0, q >= 0, p >= 0
            groups[k][1][np.ix_(q[rq], q[cq])] += part.local[np.ix_(rq, cq)]
            groups[k][2][np.ix_(q[rq], p[cp])] += part.local[np.ix_(rq, cp)]
            groups[k][3][np.ix_(p[cp], p[cp])] += part.local[np.ix_(cp, cp)]
        cache["groups"] = list(groups.values())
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
        w = 2 * np.pi * f
        q = self.solved if sub is None else self.solved[sub]
        pos = np.arange(self.solved.size) if sub is None else sub
        K, M, G = (m[np.ix_(q, q)] for m in (self.mats.K, self.mats.M, self.mats.G))
        A = np.empty((f.size, q.size, q.size), dtype=complex)
        real, imag = A.real, A.imag  # views: fill in place, no complex temporaries
        np.multiply((w**2)[:, None, None], -M[None], out=real)
        real += K[None]
        groups = self.loss_groups(f)
        if groups:
            phis = np.array([g[0] for g in groups])                      # (groups, F)
            blocks = np.array([g[1][np.ix_(pos, pos)] for g in groups]).reshape(len(groups), -1)
            imag[...] = (phis.T @ blocks).reshape(f.size, q.size, q.size)
        else:
            imag[...] = 0.0
        if G.any():
            imag += w[:, None, None] * G[None]
        for real_part, imag_part, q_op, touched in self.wire_operators(f, pos):   # every wire in one product
            real.reshape(f.size, -1)[:, touched] += real_part @ q_op
            imag.reshape(f.size, -1)[:, touched] += imag_part @ q_op
        return A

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
            if static not in self._pairs:
                self._pairs[static] = pair_operator(entries, pos.size)
            out[group] = (inc, self._pairs[static], losses)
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
                q_op = np.vstack(ops)
                touched = np.nonzero(np.any(q_op != 0, axis=0))[0]   # the entries of A some wire reaches
                cache[key] = [(np.hstack(reals), np.hstack(imags), q_op[:, touched], touched)]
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
            from scipy.sparse.csgraph import connected_components

            q = self.solved
            noise = 1e4 * np.finfo(float).eps * self.mats.magnitude[np.ix_(q, q)]
            adjacency = np.zeros((q.size, q.size), dtype=bool)
            for mat in (self.mats.K, self.mats.M, self.mats.G):
                adjacency |= np.abs(mat[np.ix_(q, q)]) > noise
            groups = self.loss_groups(f)
            if groups:
                # the imaginary part as it enters A: parts whose couplings cancel in the sum
                # (four fibres, each with its own tension-dependent φ) cancel here too
                picks = np.unique(np.linspace(0, f.size - 1, 7).astype(int))
                phis = np.array([g[0][picks] for g in groups])
                imag = np.einsum("gs,gab->sab", phis, np.array([g[1] for g in groups]))
                scale = np.max(phis, axis=0)[:, None, None] * noise[None]
                adjacency |= np.any(np.abs(imag) > scale, axis=0)
            if self.wires:   # the wires' mass, summed over the wires as K is: their symmetric parts cancel
                picks = np.unique(np.linspace(0, f.size - 1, 7).astype(int))
                summed = np.zeros((picks.size, q.size, q.size), dtype=complex)
                rounding = np.zeros((picks.size, q.size, q.size))
                for inc in self.wire_increments(f):
                    qpos, jac = inc.q, inc.jacobian
                    keep = np.nonzero(qpos >= 0)[0]
                    mat = congruence(jac[:, keep], inc.matrix(picks))
                    at = np.ix_(np.arange(picks.size), qpos[keep], qpos[keep])
                    summed[at] += mat
                    rounding[at] += np.max(np.abs(mat), axis=(1, 2))[:, None, None]
                adjacency |= np.any(np.abs(summed) > 1e4 * np.finfo(float).eps * rounding, axis=0)
            cache["blocks"] = connected_components(adjacency, directed=False)[1]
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
            x[:, sub] = self.solve(self.dynamic_matrix(f, sub), rhs[:, sub])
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

        def coupling(block):
            v = block @ s
            return np.where(np.abs(v) > noise, v, 0.0)

        K, M, G = (coupling(m[np.ix_(q, p)]) for m in (self.mats.K, self.mats.M, self.mats.G))
        out = -(K[None] - (w**2)[:, None] * M[None] + 1j * w[:, None] * G[None])
        for phi, _, block, _ in self.loss_groups(f):
            out = out - 1j * phi[:, None] * coupling(block)[None]
        for inc in self.wire_increments(f):   # a wire hanging from the support
            qpos, ppos, jac = inc.q, inc.p, inc.jacobian
            rows, cols = np.nonzero(qpos >= 0)[0], np.nonzero(ppos >= 0)[0]
            if rows.size and cols.size:
                out[:, qpos[rows]] -= (inc.matrix() @ (jac[:, cols] @ s[ppos[cols]])) @ jac[:, rows]
        return out

    def support_stiffness(self, f: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
        """rᵀ A_ss(f) s over the support coordinates, shape (F,)."""
        w = 2 * np.pi * np.asarray(f, dtype=float)
        p = self.param
        K, M, G = (r @ m[np.ix_(p, p)] @ s for m in (self.mats.K, self.mats.M, self.mats.G))
        out = (K - w**2 * M + 1j * w * G).astype(complex)
        for phi, _, _, block in self.loss_groups(f):
            out = out + 1j * phi * (r @ block @ s)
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
            raise SusError("the dynamic matrix K(f) − ω² M + iω G is singular at one of the frequencies: the "
                           "model has an undamped, lossless resonance exactly on the grid or a coordinate "
                           "without stiffness or mass (change the frequencies or check the model)") from None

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
