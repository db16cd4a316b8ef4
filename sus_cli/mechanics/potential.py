"""The total potential of a model's energy terms, evaluated with its wires, springs and weights batched.

One evaluation gives the energy, its exact gradient and Hessian over all coordinates, and the
sums of each term's |gradient| and |Hessian| (the scales of the solver's force tolerance). It is
the one assembly loop of the package: the Newton solvers and the linearisation use it.

Wires (:class:`~.wire.Wire`), springs (:class:`~.elements.Spring`) and weights
(:class:`~.elements.Gravity`) are evaluated all at once, as stacked arrays: the poses of the
frames they hang on (bodies by one stacked product of rotation derivatives, sliding floats from
their parent's row), then every wire's chord, length, twist and energy and every spring's
relative pose and energy, with their exact gradients and Hessians, by the same closed forms as
:meth:`Wire.energy` and :meth:`Spring.energy` (``jet.norm``, ``jet.twist_vector``, ``jet.dot``,
``jet.quotient``, ``jet.quadratic``, Euler angles by the same jet functions, written over a
batch). Each term is first differentiated over the coordinates of its two frames side by side
(12 for two bodies), then folded onto its own coordinates (``Term.deps``, a one-hot matrix per
term: a coordinate both frames depend on gets the sum of both), so each term's gradient and
Hessian are exactly those of its own ``energy``, to rounding. Every other term (legs of inverted
pendulums, heat links, user terms) is evaluated on its own, through the
:class:`~.elements.Term` protocol. All contributions are scattered into the global arrays by
one ``np.bincount`` over precomputed flat indices, in the model's term order (so each entry is
summed as a loop over the terms would sum it). docs/energy.md describes it for developers.

Units: SI (J, N, N·m, m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .elements import Gravity, Spring, relative_pose
from .kinematics import (BodyFrame, Context, FloatFrame, OffsetFrame, euler_angle_gradients, euler_angles,
                         rotation_derivatives_batch)
from .jet import Jet
from .wire import Wire


_ANCHORS: dict = {}   # id(frame) -> (frame, anchor(frame)): frames are not changed once built
MAX_ANCHORS = 4096


def anchor(frame) -> tuple:
    """(root frame, a, C) with frame.point(b) = root.point(a + C b) and the frame's orientation
    R_root C: a chain of fixed offsets collapsed onto the frame it is fixed on (C None: identity).
    Kept per frame (a study's variants build their potentials on the same frames); the arrays
    are read only."""
    entry = _ANCHORS.get(id(frame))
    if entry is not None and entry[0] is frame:
        return entry[1]
    if len(_ANCHORS) >= MAX_ANCHORS:
        _ANCHORS.clear()
    out = _ANCHORS[id(frame)] = (frame, _collapse(frame))
    return out[1]


def _collapse(frame) -> tuple:
    at, rot = np.zeros(3), None
    while isinstance(frame, OffsetFrame):
        if frame.rot is not None:
            at = frame.rot @ at
            rot = frame.rot if rot is None else frame.rot @ rot
        at = frame.at + at
        frame = frame.base
    return frame, at, rot


class FrameTable:
    """The poses of a set of root frames (bodies, floats) with their derivatives, stacked.

    Row f holds the frame's origin and rotation with their gradients and Hessians over the
    frame's own coordinates (``Frame.deps``), padded to the widest frame with a dummy
    coordinate (global index n, which the scatter drops). Bodies with six distinct
    coordinates are computed together; any other frame by its own jets.
    """

    def __init__(self, roots: list, n: int):
        roots = list(roots)
        sliders = [f for f in roots if _is_slider(f)]
        for f in sliders:   # a sliding float's pose is built on its parent's row
            parent = anchor(f.parent)[0]
            if all(parent is not r for r in roots):
                roots.append(parent)
        self.roots = roots
        self.row = {id(f): k for k, f in enumerate(roots)}
        most_free = max((len(f.free) for f in sliders), default=0)
        self.width = max([len(f.deps) for f in roots] + [len(anchor(f.parent)[0].deps) + most_free for f in sliders]
                         + [1])
        self.index = np.full((len(roots), self.width), n, dtype=int)
        for k, f in enumerate(roots):
            self.index[k, :len(f.deps)] = f.deps
        self.bodies = np.array([k for k, f in enumerate(roots)
                                if isinstance(f, BodyFrame) and len(set(f.index6)) == 6], dtype=int)
        self.index6 = np.array([roots[k].index6 for k in self.bodies], dtype=int).reshape(-1, 6)
        self.offsets = np.array([roots[k].offset for k in self.bodies], dtype=float).reshape(-1, 3)
        body_rows = set(self.bodies.tolist())
        self.sliders = np.array([k for k, f in enumerate(roots) if _is_slider(f)
                                 and self.row[id(anchor(f.parent)[0])] in body_rows], dtype=int)
        self.others = [k for k in range(len(roots)) if k not in body_rows and k not in set(self.sliders.tolist())]
        self.rows_in: dict = {}   # id(another table) -> (that table, the rows of this one's frames in it)
        if self.sliders.size:
            self._slider_layout(n)

    def _slider_layout(self, n):
        """A sliding float: origin O_p + R_p (a_p + C_p (anchor + t)), orientation R_p C_p, with t
        its free translations (parent's axes) and (a_p, C_p) its parent's offset on the row p."""
        floats = [self.roots[k] for k in self.sliders]
        parents = [anchor(f.parent) for f in floats]
        self.slider_parent = np.array([self.row[id(p[0])] for p in parents], dtype=int)
        self.slider_at = np.array([p[1] for p in parents])
        self.slider_rot = np.array([np.eye(3) if p[2] is None else p[2] for p in parents])
        self.slider_anchor = np.array([f.anchor for f in floats])
        self.slider_width = np.array([len(p[0].deps) for p in parents], dtype=int)
        # a parent's offset without a rotation (C_p = I) is skipped in the products (exact: C_p b = b)
        self.slider_turned = any(p[2] is not None for p in parents)
        # the floats by their parent's width: where their columns go (Frame.deps order)
        self.slider_groups = [(int(w), np.nonzero(self.slider_width == w)[0]) for w in np.unique(self.slider_width)]
        self.slider_groups = [(w, j, self.sliders[j]) for w, j in self.slider_groups]
        k_max = max(len(f.free) for f in floats)
        self.slider_axes = np.zeros((len(floats), 3, k_max))      # t = axes @ x[free]
        self.slider_free = np.full((len(floats), k_max), n, dtype=int)
        for j, f in enumerate(floats):
            for c, (slot, g) in enumerate(f.free.items()):
                self.slider_axes[j, slot, c] = 1.0
                self.slider_free[j, c] = g
        # t itself: each free coordinate at its (float, slot)
        self.slider_t_at = np.nonzero(self.slider_axes.any(axis=2))
        self.slider_t_coords = np.array([g for f in floats for slot, g in sorted(f.free.items())], dtype=int)

    def poses(self, x: np.ndarray, order, shared: dict, hessian: bool = True):
        """(O, ∇O, ∇²O, R, ∇R, ∇²R) stacked over the rows: (F, 3), (F, 3, m), (F, 3, m, m),
        (F, 3, 3), (F, 3, 3, m), (F, 3, 3, m, m); without ``hessian`` ∇²O and ∇²R are None (the
        rest the same numbers). The bodies' rotation derivatives are also left in ``shared`` for
        the terms evaluated one by one."""
        f, m = len(self.roots), self.width
        origin, origin_grad = np.zeros((f, 3)), np.zeros((f, 3, m))
        rot, rot_grad = np.zeros((f, 3, 3)), np.zeros((f, 3, 3, m))
        origin_hess = np.zeros((f, 3, m, m)) if hessian else None
        rot_hess = np.zeros((f, 3, 3, m, m)) if hessian else None
        if self.bodies.size:
            b = self.bodies
            r, d1, d2 = rotation_derivatives_batch(x[self.index6[:, 3:]], order)
            origin[b] = x[self.index6[:, :3]] + self.offsets
            origin_grad[b, 0, 0] = origin_grad[b, 1, 1] = origin_grad[b, 2, 2] = 1.0
            rot[b] = r
            rot_grad[b, :, :, 3:6] = d1
            if hessian:
                rot_hess[b, :, :, 3:6, 3:6] = d2
            for k, row in enumerate(b):
                shared[self.roots[row].index6] = (r[k], d1[k], d2[k])
        if self.sliders.size:
            self._slider_poses(x, origin, origin_grad, origin_hess, rot, rot_grad, rot_hess)
        for row in self.others:
            frame = self.roots[row]
            ctx = Context(x, frame.deps, order, shared)
            o, r = frame.pose(ctx)
            k = len(frame.deps)
            origin[row], origin_grad[row, :, :k] = o.val, o.grad
            rot[row], rot_grad[row, ..., :k] = r.val, r.grad
            if hessian:
                origin_hess[row, :, :k, :k], rot_hess[row, ..., :k, :k] = o.hess, r.hess
        return origin, origin_grad, origin_hess, rot, rot_grad, rot_hess

    def poses_from(self, other: "FrameTable", poses):
        """This table's poses out of ``other``'s (the same frames, rows in another order, padded
        to another width), or None when ``other`` lacks a frame or is narrower."""
        if poses is None or other.width < self.width:
            return None
        entry = self.rows_in.get(id(other))
        if entry is None or entry[0] is not other:
            rows = [other.row.get(id(f)) for f in self.roots]
            rows = None if None in rows or any(other.roots[r] is not f for r, f in zip(rows, self.roots)) else rows
            entry = self.rows_in[id(other)] = (other, None if rows is None else np.array(rows, dtype=int))
        rows, m = entry[1], self.width
        if rows is None:
            return None
        origin, origin_grad, origin_hess, rot, rot_grad, rot_hess = poses
        return (origin[rows], origin_grad[rows, :, :m], None if origin_hess is None else origin_hess[rows, :, :m, :m],
                rot[rows], rot_grad[rows, :, :, :m], None if rot_hess is None else rot_hess[rows, :, :, :m, :m])

    def _slider_poses(self, x, origin, origin_grad, origin_hess, rot, rot_grad, rot_hess):
        p, s = self.slider_parent, self.sliders
        c = self.slider_rot
        t = np.zeros((s.shape[0], 3))
        t[self.slider_t_at] = x[self.slider_t_coords]
        turned = self.slider_turned
        local = self.slider_at + (np.einsum("fij,fj->fi", c, self.slider_anchor + t) if turned
                                  else self.slider_anchor + t)
        columns = c @ self.slider_axes if turned else self.slider_axes   # ∂local/∂x_free, (F, 3, k)
        hessian = rot_hess is not None
        rp, rgp = rot[p], rot_grad[p]
        origin[s] = origin[p] + np.einsum("fij,fj->fi", rp, local)
        og = origin_grad[p] + np.einsum("fijn,fj->fin", rgp, local)
        free_grad = rp @ columns                 # (F, 3, k)
        rot[s] = rp @ c if turned else rp
        rg = np.einsum("fijn,fjk->fikn", rgp, c) if turned else rgp
        if hessian:
            rhp = rot_hess[p]
            oh = origin_hess[p] + np.einsum("fijnm,fj->finm", rhp, local)
            cross = np.einsum("fijn,fjk->fink", rgp, columns)   # ∂²/∂(parent) ∂(free)
            rh = np.einsum("fijnm,fjk->fiknm", rhp, c) if turned else rhp
        k = columns.shape[-1]
        for w, j, row in self.slider_groups:   # the free columns follow the parent's (Frame.deps order)
            origin_grad[row, :, :w] = og[j, :, :w]
            origin_grad[row, :, w:w + k] = free_grad[j]
            rot_grad[row, :, :, :w] = rg[j, :, :, :w]
            if hessian:
                origin_hess[row, :, :w, :w] = oh[j, :, :w, :w]
                origin_hess[row, :, :w, w:w + k] = cross[j, :, :w]
                origin_hess[row, :, w:w + k, :w] = np.swapaxes(cross[j, :, :w], 2, 3)
                rot_hess[row, :, :, :w, :w] = rh[j, :, :, :w, :w]


def _is_slider(frame) -> bool:
    """A float that only slides (free translations) on a frame fixed to a body."""
    return (isinstance(frame, FloatFrame) and frame.free and all(slot < 3 for slot in frame.free)
            and isinstance(anchor(frame.parent)[0], BodyFrame)
            and not set(frame.free.values()) & set(frame.parent.deps))


def points(poses, rows: np.ndarray, local: np.ndarray):
    """p = O + R b of points ``local`` (K, 3) on frames ``rows`` (K,): value, gradient, Hessian
    (None for poses without Hessians)."""
    origin, origin_grad, origin_hess, rot, rot_grad, rot_hess = poses
    val = origin[rows] + np.einsum("kij,kj->ki", rot[rows], local)
    grad = origin_grad[rows] + np.einsum("kijn,kj->kin", rot_grad[rows], local)
    if rot_hess is None:
        return val, grad, None
    hess = origin_hess[rows] + np.einsum("kijnm,kj->kinm", rot_hess[rows], local)
    return val, grad, hess


def _shallow_copy(batch):
    """A new batch object holding the same attributes (``copy.copy`` without its protocol)."""
    out = object.__new__(type(batch))
    out.__dict__.update(batch.__dict__)
    return out


def _fold(grad, hess, onehot):
    """A batch of scalar jets over end slots (W, s), (W, s, s) → over the wires' own coordinates
    (a Hessian None stays None)."""
    folded = (grad[:, None, :] @ onehot)[:, 0]
    return folded, None if hess is None else np.swapaxes(onehot, 1, 2) @ hess @ onehot


class WireBatch:
    """All wires of a term list, evaluated at once (see the module's docstring)."""

    def __init__(self, wires: list, table: FrameTable, n: int, layout=None):
        self.wires = wires
        anchors1 = [anchor(w.frame1) for w in wires]
        anchors2 = [anchor(w.frame2) for w in wires]
        self.rows1 = np.array([table.row[id(a[0])] for a in anchors1], dtype=int)
        self.rows2 = np.array([table.row[id(a[0])] for a in anchors2], dtype=int)
        self.at1 = np.array([a[1] for a in anchors1]).reshape(-1, 3)
        self.at2 = np.array([a[1] for a in anchors2]).reshape(-1, 3)
        eye = np.eye(3)
        self.const1 = [a[2] for a in anchors1]
        self.const2 = [a[2] for a in anchors2]
        c1 = np.array([eye if c is None else c for c in self.const1]).reshape(-1, 3, 3)
        c2 = np.array([eye if c is None else c for c in self.const2]).reshape(-1, 3, 3)
        self.c1, self.c2 = c1, c2
        self.relative = c2 @ np.swapaxes(c1, 1, 2)   # C2 C1ᵀ: Q = R2 C2 C1ᵀ R1ᵀ
        self.relative_t = np.swapaxes(self.relative, 1, 2)
        # ends on offsets without a rotation skip the product with the identity (exact)
        self.turned1 = any(c is not None for c in self.const1)
        self.turned2 = any(c is not None for c in self.const2)
        self.point_rows = np.concatenate([self.rows1, self.rows2])
        self.index, self.onehot = layout or _fold_layout(wires, table, self.rows1, self.rows2, n)
        self.slot = {id(w): k for k, w in enumerate(wires)}
        self.torsion = np.array([bool(w.torsion) for w in wires])

    def with_terms(self, wires: list) -> "WireBatch":
        """The batch of these wires, hanging on the same frames as this batch's (its arrays shared)."""
        batch = _shallow_copy(self)
        batch.wires = wires
        batch.slot = {id(w): k for k, w in enumerate(wires)}
        batch.torsion = np.array([bool(w.torsion) for w in wires])
        return batch

    def numbers(self) -> np.ndarray:
        """The wires' current numbers, (W, 10): their two ends (flexure points) in their frames,
        k, l0, κ0 (0 without torsion) and dκ/dl (:meth:`Wire.batch_numbers`)."""
        rows = [w.batch_numbers() for w in self.wires]
        ends = np.concatenate([end for row in rows for end in row[:2]]).reshape(-1, 6)
        return np.concatenate([ends, np.array([row[2:] for row in rows], dtype=float).reshape(-1, 4)], axis=1)

    def point_locals(self, numbers: np.ndarray) -> np.ndarray:
        """The two ends' points in their root frames (2W, 3): end 1's, then end 2's."""
        e1, e2 = numbers[:, 0:3], numbers[:, 3:6]
        b1 = self.at1 + (np.einsum("wij,wj->wi", self.c1, e1) if self.turned1 else e1)
        b2 = self.at2 + (np.einsum("wij,wj->wi", self.c2, e2) if self.turned2 else e2)
        return np.concatenate([b1, b2])

    def evaluate(self, poses, numbers, ends) -> dict:
        """Energies, gradients and Hessians (W,), (W, U), (W, U, U) over each wire's own
        coordinates, with the lengths, twists and chords they are built from (Hessians None for
        poses without them); ``numbers`` from :meth:`numbers`, ``ends`` the points of
        :meth:`point_locals` (value, gradient, Hessian)."""
        wires = self.wires
        hessian = poses[5] is not None
        w_count = len(wires)
        (p1, p2), (g1, g2) = (ends[0][:w_count], ends[0][w_count:]), (ends[1][:w_count], ends[1][w_count:])
        h1, h2 = (ends[2][:w_count], ends[2][w_count:]) if hessian else (None, None)
        m = g1.shape[-1]
        s = 2 * m
        # the chord d = p2 − p1 over the slots (end 1's coordinates, then end 2's)
        d = p2 - p1
        dg = np.concatenate([-g1, g2], axis=2)
        dh = lh = None
        if hessian:
            dh = np.zeros((w_count, 3, s, s))
            dh[:, :, :m, :m] = -h1
            dh[:, :, m:, m:] = h2
        # its length (jet.norm)
        length = np.sqrt(np.einsum("wi,wi->w", d, d))
        u = d / length[:, None]
        lg = np.einsum("wi,win->wn", u, dg)
        if hessian:
            lh = (np.einsum("wi,winm->wnm", u, dh)
                  + (np.einsum("win,wim->wnm", dg, dg) - lg[:, :, None] * lg[:, None, :]) / length[:, None, None])
        length_grad, length_hess = _fold(lg, lh, self.onehot)
        out = {"length": length, "d": d, "d_grad": dg, "length_grad": length_grad}
        stiffness, l0 = numbers[:, 6], numbers[:, 7]
        stretch = length - l0
        val = 0.5 * stiffness * stretch * stretch
        grad = (stiffness * stretch)[:, None] * length_grad
        hess = None
        if hessian:
            hess = stiffness[:, None, None] * (length_grad[:, :, None] * length_grad[:, None, :]
                                               + stretch[:, None, None] * length_hess)
        if self.torsion.any():
            theta, theta_grad, theta_hess = self._twist(poses, d, dg, dh, length, lg, lh, m)
            out["theta"], out["theta_grad"] = theta, theta_grad
            kappa0, dkappa = numbers[:, 8], numbers[:, 9]
            kappa = kappa0 + dkappa * stretch
            half = 0.5 * dkappa * theta * theta
            val = val + 0.5 * kappa * theta * theta
            grad = grad + half[:, None] * length_grad + (kappa * theta)[:, None] * theta_grad
            if hessian:
                cross = length_grad[:, :, None] * theta_grad[:, None, :]
                hess = hess + (half[:, None, None] * length_hess
                               + (dkappa * theta)[:, None, None] * (cross + np.swapaxes(cross, 1, 2))
                               + kappa[:, None, None] * (theta_grad[:, :, None] * theta_grad[:, None, :]
                                                         + theta[:, None, None] * theta_hess))
        out["tension"] = stiffness * stretch
        out["val"], out["grad"], out["hess"] = val, grad, hess
        return out

    def _twist(self, poses, d, dg, dh, length, lg, lh, m):
        """θ = d · vee(½(Q − Qᵀ)) / l, Q = R2 C2 C1ᵀ R1ᵀ (jet.twist_vector, jet.dot, jet.quotient),
        folded onto the wires' own coordinates (the Hessian None for poses without Hessians)."""
        _, _, _, rot, rot_grad, rot_hess = poses
        r1, r1g = rot[self.rows1], rot_grad[self.rows1]
        c = self.relative
        turned = self.turned1 or self.turned2   # C = I otherwise: its products skipped (exact)
        a = rot[self.rows2] @ c if turned else rot[self.rows2]
        ag = np.einsum("wijn,wjk->wikn", rot_grad[self.rows2], c) if turned else rot_grad[self.rows2]
        w_count, s = d.shape[0], 2 * m
        q = a @ np.swapaxes(r1, 1, 2)
        qg = np.concatenate([np.einsum("wik,wjkn->wijn", a, r1g), np.einsum("wikn,wjk->wijn", ag, r1)], axis=3)
        rows, cols = _VEE_ROWS, _VEE_COLS
        tv = 0.5 * (q[:, rows, cols] - q[:, cols, rows])
        tg = 0.5 * (qg[:, rows, cols] - qg[:, cols, rows])
        # a = d · tv
        av = np.einsum("wi,wi->w", d, tv)
        agr = np.einsum("wi,win->wn", d, tg) + np.einsum("wi,win->wn", tv, dg)
        # θ = a / l
        theta = av / length
        tgrad = (agr - theta[:, None] * lg) / length[:, None]
        if rot_hess is None:
            return theta, _fold(tgrad, None, self.onehot)[0], None
        # d · ∇²tv with d fixed: d · tv = Σ_ab W_ab Q_ab, W = ½ [d]×, so each block of Q's Hessian
        # (Q = A R1ᵀ, A = R2 C) is contracted with W at once, never formed: (end 1, end 1)
        # Σ (Wᵀ A)_bk ∇²R1_bk, (end 2, end 2) Σ (W R1 Cᵀ)_aj ∇²R2_aj, (end 2, end 1) Σ W_ab ∇A_ak ∇R1_bk
        half = 0.5 * d
        weight = np.zeros((w_count, 3, 3))
        weight[:, rows, cols] = half
        weight[:, cols, rows] = -half
        dth = np.empty((w_count, s, s))
        dth[:, :m, :m] = np.einsum("wbk,wbknm->wnm", np.swapaxes(weight, 1, 2) @ a, rot_hess[self.rows1])
        dth[:, m:, m:] = np.einsum("waj,wajnm->wnm", weight @ r1 @ self.relative_t if turned else weight @ r1,
                                   rot_hess[self.rows2])
        cross = np.einsum("wakn,wakm->wnm", ag, np.einsum("wab,wbkm->wakm", weight, r1g))   # ∂/∂(end 2) ∂/∂(end 1)
        dth[:, m:, :m] = cross
        dth[:, :m, m:] = np.swapaxes(cross, 1, 2)
        cr = np.einsum("win,wim->wnm", dg, tg)
        ahs = dth + np.einsum("wi,winm->wnm", tv, dh) + cr + np.swapaxes(cr, 1, 2)
        outer = tgrad[:, :, None] * lg[:, None, :]
        thess = (ahs - theta[:, None, None] * lh - outer - np.swapaxes(outer, 1, 2)) / length[:, None, None]
        theta_grad, theta_hess = _fold(tgrad, thess, self.onehot)
        return theta, theta_grad, theta_hess

    def bending(self, wires, state: dict, poses, tensions) -> list:
        """The bending parts of the wires ``wires`` (indices) at ``tensions`` (N): the formula of
        :func:`~.wire.bending_blocks` (what :meth:`Wire.bending_parts` uses) over all their bending
        ends at once. A list per wire of (part name, matrix over its own coordinates, padded)."""
        pairs = [(j, k, end) for j, k in enumerate(wires) if tensions[j] > 0 for end in self.wires[k].bending_ends]
        out = [[] for _ in wires]
        if not pairs:
            return out
        slot, wire_of, ends = (np.array(a) for a in zip(*pairs))
        onehot = self.onehot[wire_of]
        length = state["length"][wire_of]
        u = state["d"][wire_of] / length[:, None]
        u_grad = (state["d_grad"][wire_of] @ onehot
                  - u[:, :, None] * state["length_grad"][wire_of][:, None, :]) / length[:, None, None]
        _, _, _, rot, rot_grad, _ = poses
        m = rot_grad.shape[-1]
        first = ends == 1
        rows = np.where(first, self.rows1[wire_of], self.rows2[wire_of])
        r = rot[rows]
        rg = np.zeros(r.shape + (2 * m,))
        rg[first, :, :, :m] = rot_grad[rows[first]]
        rg[~first, :, :, m:] = rot_grad[rows[~first]]
        rg = rg @ onehot[:, None]
        wire_list = [self.wires[k] for k in wire_of.tolist()]
        clamp = (np.swapaxes(r, 1, 2) @ u[:, :, None])[:, :, 0]   # the static chord, fixed in the end's frame, unless given
        axes, moments, youngs = [], [], []
        for p, (w, end, k) in enumerate(zip(wire_list, ends.tolist(), wire_of.tolist())):
            given = w.clamp1 if end == 1 else w.clamp2
            if given is not None:
                const = self.const1[k] if end == 1 else self.const2[k]
                clamp[p] = given if const is None else const @ given
            axes.append(w.width_axis if w.width_axis is not None else (1.0, 0.0, 0.0))
            moments.append(w.bending_moments)
            youngs.append(w.youngs_modulus)
        c0 = np.einsum("pij,pj->pi", r, clamp)
        c_grad = np.einsum("pijn,pj->pin", rg, clamp)
        axes = np.array(axes, dtype=float)
        width = np.einsum("pij,pj->pi", rot[self.rows1[wire_of]], np.einsum("pij,pj->pi", self.c1[wire_of], axes))
        e1 = width - np.einsum("pi,pi->p", width, c0)[:, None] * c0
        along = np.linalg.norm(e1, axis=1) < 1e-9   # width axis along the wire: any perpendicular will do
        if along.any():
            other = np.where(np.abs(c0[along, 1:2]) < 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
            e1[along] = _cross(c0[along], other)
        e1 = e1 / np.linalg.norm(e1, axis=1)[:, None]
        e2 = _cross(c0, e1)
        moments, youngs = np.array(moments, dtype=float), np.array(youngs, dtype=float)
        tension = np.asarray(tensions, dtype=float)[slot]
        # both bending axes at once: axis · ∇(c × u) by the triple product, (u × axis)·∇c + (axis × c)·∇u
        both = np.concatenate([e1, e2])
        twice_u, twice_c = np.concatenate([u, u]), np.concatenate([c0, c0])
        jac = (np.einsum("pi,pin->pn", _cross(twice_u, both), np.concatenate([c_grad, c_grad]))
               + np.einsum("pi,pin->pn", _cross(both, twice_c), np.concatenate([u_grad, u_grad])))
        scale = 0.5 * np.sqrt(np.concatenate([tension * youngs * moments[:, 0], tension * youngs * moments[:, 1]]))
        parts = scale[:, None, None] * (jac[:, :, None] * jac[:, None, :])
        count = len(pairs)
        mats = parts[:count] + parts[count:]
        for p, (j, end) in enumerate(zip(slot.tolist(), ends.tolist())):
            out[j].append((_BENDING_NAMES[end], mats[p]))
        return out


_VEE_ROWS, _VEE_COLS = np.array([2, 0, 1]), np.array([1, 2, 0])
_BENDING_NAMES = {1: "bending upper", 2: "bending lower"}


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a × b of (K, 3) arrays (b may be one row): ``np.cross``'s arithmetic, to the bit,
    without its axis handling (which costs more than the products at these sizes)."""
    a, b = np.broadcast_arrays(a, b)
    out = np.empty(a.shape)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class SpringBatch:
    """All 6-DOF springs of a term list at once: ½ ΔᵀKΔ − fᵀΔ with Δ the pose of frame B in frame A
    (:func:`~.elements.relative_pose`, :func:`~.jet.quadratic`), over the two frames' coordinates
    side by side, folded onto each spring's own."""

    def __init__(self, springs: list, table: FrameTable, n: int, layout=None):
        self.springs = springs
        anchors_a = [anchor(t.frame_a) for t in springs]
        anchors_b = [anchor(t.frame_b) for t in springs]
        self.rows_a = np.array([table.row[id(a[0])] for a in anchors_a], dtype=int)
        self.rows_b = np.array([table.row[id(a[0])] for a in anchors_b], dtype=int)
        self.at_a = np.array([a[1] for a in anchors_a]).reshape(-1, 3)
        self.at_b = np.array([a[1] for a in anchors_b]).reshape(-1, 3)
        eye = np.eye(3)
        self.c_a = np.array([eye if a[2] is None else a[2] for a in anchors_a]).reshape(-1, 3, 3)
        self.c_b = np.array([eye if a[2] is None else a[2] for a in anchors_b]).reshape(-1, 3, 3)
        self.index, self.onehot = layout or _fold_layout(springs, table, self.rows_a, self.rows_b, n)
        self.slot = {id(t): k for k, t in enumerate(springs)}
        self.point_rows = np.concatenate([self.rows_a, self.rows_b])
        self.turned = (any(a[2] is not None for a in anchors_a), any(a[2] is not None for a in anchors_b))
        self.point_local = np.concatenate([self.at_a, self.at_b])

    def with_terms(self, springs: list) -> "SpringBatch":
        """The batch of these springs, on the same frames as this batch's (its arrays shared)."""
        batch = _shallow_copy(self)
        batch.springs = springs
        batch.slot = {id(t): k for k, t in enumerate(springs)}
        return batch

    def evaluate(self, poses, order, origins) -> dict:
        """``origins``: the points of ``point_local`` (frame A's origins, then B's: value,
        gradient, Hessian)."""
        _, _, _, rot, rot_grad, rot_hess = poses
        hessian = rot_hess is not None
        k_count = len(self.springs)
        oa, ob = origins[0][:k_count], origins[0][k_count:]
        oag, obg = origins[1][:k_count], origins[1][k_count:]
        oah, obh = (origins[2][:k_count], origins[2][k_count:]) if hessian else (None, None)
        m = oag.shape[-1]
        s = 2 * m
        turned_a, turned_b = self.turned   # C = I otherwise: its products skipped (exact)
        ra = rot[self.rows_a] @ self.c_a if turned_a else rot[self.rows_a]
        rag = np.zeros((k_count, 3, 3, s))
        rag[..., :m] = np.einsum("kijn,kjl->kiln", rot_grad[self.rows_a], self.c_a) if turned_a else rot_grad[self.rows_a]
        rb = rot[self.rows_b] @ self.c_b if turned_b else rot[self.rows_b]
        rbg = np.einsum("kijn,kjl->kiln", rot_grad[self.rows_b], self.c_b) if turned_b else rot_grad[self.rows_b]
        # the origin of B in A's axes: dp = R_Aᵀ (o_B − o_A)
        v = ob - oa
        vg = np.concatenate([-oag, obg], axis=2)
        dp = np.einsum("kji,kj->ki", ra, v)
        dpg = np.einsum("kjin,kj->kin", rag, v) + np.einsum("kji,kjn->kin", ra, vg)
        stiffness = np.array([t.stiffness_matrix for t in self.springs]).reshape(-1, 6, 6)
        load = np.array([t.preload for t in self.springs], dtype=float).reshape(-1, 6)
        # with no angular stiffness or preload in the batch (flat blades) the angles carry no
        # energy: their terms in ½ ΔᵀKΔ − fᵀΔ and its derivatives are exact zeros, left out, and
        # Δ's angles with their gradients are worked out only when read (SpringState)
        flat = not (stiffness[:, 3:].any() or stiffness[:, :, 3:].any() or load[:, 3:].any())
        if hessian:
            rah = (np.einsum("kijnm,kjl->kilnm", rot_hess[self.rows_a], self.c_a) if turned_a
                   else rot_hess[self.rows_a])
            vh = np.zeros((k_count, 3, s, s))
            vh[:, :, :m, :m] = -oah
            vh[:, :, m:, m:] = obh
            cross = np.einsum("kjin,kjm->kinm", rag, vg)
            dph = cross + np.swapaxes(cross, 2, 3) + np.einsum("kji,kjnm->kinm", ra, vh)
            dph[..., :m, :m] += np.einsum("kjinm,kj->kinm", rah, v)
        onehot = self.onehot
        ks = 0.5 * (stiffness + np.swapaxes(stiffness, 1, 2))
        if flat:
            delta, dg = dp, dpg @ onehot
            ks, stiffness, load = ks[:, :3, :3], stiffness[:, :3, :3], load[:, :3]
            state = SpringState((ra, rag[..., :m], rb, rbg), order, dp, dpg, onehot, dg)
        else:
            q, qg = relative_rotation(ra, rag[..., :m], rb, rbg)
            if hessian:
                rbh = (np.einsum("kijnm,kjl->kilnm", rot_hess[self.rows_b], self.c_b) if turned_b
                       else rot_hess[self.rows_b])
                qh = np.zeros((k_count, 3, 3, s, s))
                qh[..., :m, :m] = np.einsum("kjinm,kjl->kilnm", rah, rb)
                qh[..., m:, m:] = np.einsum("kji,kjlnm->kilnm", ra, rbh)
                cross = np.einsum("kjin,kjlm->kilnm", rag[..., :m], rbg)
                qh[..., :m, m:] = cross
                qh[..., m:, :m] = np.swapaxes(cross, 3, 4)
                angles = [(a.val, a.grad, a.hess) for a in euler_angles(Jet(q, qg, qh), order)]
            else:   # the same values and gradients as the jets
                angles = [(val, grad, None) for val, grad in euler_angle_gradients(q, qg, order)]
            delta = np.concatenate([dp, np.stack([a[0] for a in angles], axis=1)], axis=1)
            dg = np.concatenate([dpg, np.stack([a[1] for a in angles], axis=1)], axis=1) @ onehot
            state = {"delta": delta, "delta_grad": dg}
        force = np.einsum("kij,kj->ki", ks, delta) - load
        val = 0.5 * np.einsum("ki,kij,kj->k", delta, stiffness, delta) - np.einsum("ki,ki->k", load, delta)
        grad = np.einsum("ki,kiu->ku", force, dg)
        hess = None
        if hessian:
            dh = dph if flat else np.concatenate([dph, np.stack([a[2] for a in angles], axis=1)], axis=1)
            dh = np.swapaxes(onehot, 1, 2)[:, None] @ dh @ onehot[:, None]
            hess = np.swapaxes(dg, 1, 2) @ ks @ dg + np.einsum("ki,kiuv->kuv", force, dh)
        state.update(val=val, grad=grad, hess=hess)
        return state


def relative_rotation(ra, ra_grad, rb, rb_grad):
    """The orientation of B in A, Q = R_Aᵀ R_B (K, 3, 3), and its gradient over A's coordinates,
    then B's (K, 3, 3, 2m), from the two rotations and their gradients (K, 3, 3, m)."""
    q = np.einsum("kji,kjl->kil", ra, rb)
    q_grad = np.concatenate([np.einsum("kjin,kjl->kiln", ra_grad, rb), np.einsum("kji,kjln->kiln", ra, rb_grad)],
                            axis=3)
    return q, q_grad


class SpringState(dict):
    """A flat spring batch's state: "delta" (Δ, (K, 6)) and "delta_grad" (its gradient over each
    spring's own coordinates) made when first read, their angles those of Q = R_Aᵀ R_B by
    :func:`~.kinematics.euler_angle_gradients` (the numbers of the jets)."""

    def __init__(self, rotations, order, position, position_grad, onehot, folded_position_grad):
        super().__init__()
        self.parts = (rotations, order, position, position_grad, onehot)
        # Δ's positions (K, 3) and their gradient over each spring's own coordinates (K, 3, U):
        # those of "delta" and "delta_grad" (the fold sums at most two entries, in any order exactly)
        self.position, self.position_grad = position, folded_position_grad

    def __missing__(self, key):
        if key not in ("delta", "delta_grad"):
            raise KeyError(key)
        rotations, order, position, position_grad, onehot = self.parts
        angles = euler_angle_gradients(*relative_rotation(*rotations), order)
        self["delta"] = np.concatenate([position, np.stack([a[0] for a in angles], axis=1)], axis=1)
        self["delta_grad"] = np.concatenate([position_grad, np.stack([a[1] for a in angles], axis=1)], axis=1) @ onehot
        return self[key]


def _fold_layout(terms, table, rows_a, rows_b, n):
    """Each term's own coordinates (``deps``, padded with n) and the one-hot matrices (T, 2m, U)
    that fold derivatives over its two frames' coordinates side by side onto them."""
    m = table.width
    width = max((len(t.deps) for t in terms), default=1)
    index = np.full((len(terms), width), n, dtype=int)
    onehot = np.zeros((len(terms), 2 * m, width))
    for k, t in enumerate(terms):
        index[k, :len(t.deps)] = t.deps
        col = {g: j for j, g in enumerate(t.deps)}
        for slot, g in enumerate(list(table.index[rows_a[k]]) + list(table.index[rows_b[k]])):
            if g in col:
                onehot[k, slot, col[g]] = 1.0
    return index, onehot


class GravityBatch:
    """All weights m g z of a term list at once: −m g · p of each weight's frame origin."""

    def __init__(self, terms: list, table: FrameTable, n: int = 0, layout=None):
        self.terms = terms
        anchors = [anchor(t.frame) for t in terms]
        self.rows = np.array([table.row[id(a[0])] for a in anchors], dtype=int)
        self.local = np.array([a[1] for a in anchors]).reshape(-1, 3)
        self.index = table.index[self.rows]
        self.slot = {id(t): k for k, t in enumerate(terms)}
        self.point_rows, self.point_local = self.rows, self.local

    def with_terms(self, terms: list) -> "GravityBatch":
        """The batch of these weights, on the same frames as this batch's (its arrays shared)."""
        batch = _shallow_copy(self)
        batch.terms = terms
        batch.slot = {id(t): k for k, t in enumerate(terms)}
        return batch

    def evaluate(self, origins) -> dict:
        """``origins``: the points of ``point_local`` (value, gradient, Hessian)."""
        load = np.array([-t.mass * t.g_vector for t in self.terms]).reshape(-1, 3)
        p, g, h = origins
        return {"val": np.einsum("ki,ki->k", p, load), "grad": np.einsum("ki,kin->kn", load, g),
                "hess": None if h is None else np.einsum("ki,kinm->knm", load, h)}


@dataclass
class Layout:
    """The index arrays of one structure of terms (their kinds, coordinates and root frames), which
    every potential of that structure shares: built once for a study's variants."""

    roots: list                       # the root frames, in table order (kept: their ids are the key)
    table: FrameTable
    wires: tuple | None = None        # (index, onehot) of the wire batch
    springs: tuple | None = None      # (index, onehot) of the spring batch
    wire_positions: np.ndarray | None = None     # each batched term's place in the term list
    weight_positions: np.ndarray | None = None
    spring_positions: np.ndarray | None = None
    other_positions: list = field(default_factory=list)
    order_grad: np.ndarray | None = None
    order_hess: np.ndarray | None = None
    flat_grad: np.ndarray | None = None
    flat_hess: np.ndarray | None = None
    wires_rows: tuple | None = None   # the table rows of the wires' two ends
    springs_rows: tuple | None = None
    batches: list = field(default_factory=lambda: [None, None, None])   # (frames, last batch on them):
                                                                          # wires, weights, springs
    point_rows: np.ndarray | None = None          # the table rows of every batch's points, in one
    point_slices: list = field(default_factory=list)   # each batch's part of them


MAX_SUBSETS = 64   # subset evaluations kept per evaluation (a study's kinds of variant)
_LAYOUTS: dict = {}   # structure key -> Layout, for the models in use (oldest dropped first)
MAX_LAYOUTS = 16
_LAYOUTS_BY_FRAMES: dict = {}   # the ids of the batched terms' frames, kinds, coordinates -> (frames, key, Layout)


def _keep(cache: dict, key, value, size: int):
    """cache[key] = value, the oldest entry dropped first beyond ``size``."""
    if len(cache) >= size:
        cache.pop(next(iter(cache)))
    cache[key] = value


def _same_objects(a: tuple, b: tuple) -> bool:
    """Whether two tuples hold the same objects (an id may be reused once its object is gone)."""
    return len(a) == len(b) and all(p is q for p, q in zip(a, b))


class Potential:
    """The total potential of ``terms`` over ``n`` coordinates (see the module's docstring).

    Built once per solve; its index arrays depend only on the structure (the terms' kinds and
    coordinates and the frames they hang on) and are shared by every potential of that structure
    (:class:`Layout`: a study's variants, whose terms hang on the nominal model's frames); the
    frames' attachment offsets are kept in it per set of frame objects (frames are not changed
    once built), so terms on other frames of the same bodies get their own. Each
    :meth:`evaluate` reads the terms' current numbers (unstretched lengths, preloads, flexure
    shifts, stiffnesses, masses), so the solvers may change them between evaluations.
    """

    def __init__(self, terms: list, n: int, order):
        self.terms = list(terms)
        self.n = n
        self.order = order
        self.poses_from: "Evaluation | None" = None   # an evaluation whose poses to reuse at its point
        wires = [t for t in self.terms if type(t) is Wire]
        weights = [t for t in self.terms if type(t) is Gravity]
        springs = [t for t in self.terms if type(t) is Spring]
        batched = {id(t) for t in wires + weights + springs}
        self.others = [t for t in self.terms if id(t) not in batched]
        kinds = (wires, weights, springs)
        frames = (tuple(f for t in wires for f in (t.frame1, t.frame2)), tuple(t.frame for t in weights),
                  tuple(f for t in springs for f in (t.frame_a, t.frame_b)))
        types = tuple((type(t), t.deps) for t in self.terms)
        # the structure: the terms' kinds and coordinates, and the root frames they hang on (a
        # study's variants share the nominal model's frames, so they share one layout); found
        # first by the frames themselves (frames are not changed once built)
        every_frame = frames[0] + frames[1] + frames[2]
        by_frames = (n, tuple(order), tuple(map(id, every_frame)), types)
        entry = _LAYOUTS_BY_FRAMES.get(by_frames)
        layout = None
        if entry is not None and _same_objects(entry[0], every_frame) and _LAYOUTS.get(entry[1]) is entry[2]:
            layout = entry[2]   # (the structure's layout while it is kept)
        if layout is None:
            roots = {}
            for frame in every_frame:
                root = anchor(frame)[0]
                roots.setdefault(id(root), root)
            key = (n, tuple(order), tuple(roots), types)
            layout = _LAYOUTS.get(key)
            if layout is not None and not all(a is b for a, b in zip(layout.roots, roots.values())):
                layout = None   # an id reused by another frame: not this structure
            if layout is None:
                layout = self._layout(list(roots.values()), wires, weights, springs)
                _keep(_LAYOUTS, key, layout, MAX_LAYOUTS)
            _keep(_LAYOUTS_BY_FRAMES, by_frames, (every_frame, key, layout), 4 * MAX_LAYOUTS)
        self.table = layout.table
        # each batch's arrays of its frames (rows, attachment offsets) are those of the last batch
        # of this layout on the same frames
        batches = []
        for k, (cls, members) in enumerate(zip((WireBatch, GravityBatch, SpringBatch), kinds)):
            batch = None
            if members:
                last = layout.batches[k]
                if last is not None and _same_objects(last[0], frames[k]):
                    batch = last[1].with_terms(members)
                else:
                    batch = cls(members, self.table, n, (layout.wires, None, layout.springs)[k])
                    batch.positions = (layout.wire_positions, layout.weight_positions, layout.spring_positions)[k]
                    layout.batches[k] = (frames[k], batch)
            batches.append(batch)
        self.wires, self.weights, self.springs = batches
        self.other_positions = layout.other_positions
        self.point_rows, self.point_slices = layout.point_rows, layout.point_slices
        self.order_grad, self.order_hess = layout.order_grad, layout.order_hess
        self.flat_grad, self.flat_hess = layout.flat_grad, layout.flat_hess

    def _layout(self, roots, wires, weights, springs) -> "Layout":
        """The index arrays of these terms: the frame table, the batches' folds, the flat scatter."""
        n = self.n
        table = FrameTable(roots, n)
        layout = Layout(roots=roots, table=table)
        size = n + 1   # the dummy coordinate n takes the padding
        position = {id(t): k for k, t in enumerate(self.terms)}
        flat_grad, flat_hess, owner_grad, owner_hess = [], [], [], []
        index = {}
        if wires:
            a1, a2 = ([table.row[id(anchor(getattr(w, f))[0])] for w in wires] for f in ("frame1", "frame2"))
            layout.wires_rows = (np.array(a1, dtype=int), np.array(a2, dtype=int))
            layout.wires = _fold_layout(wires, table, *layout.wires_rows, n)
            index["wires"] = layout.wires[0]
        if weights:
            weight_rows = np.array([table.row[id(anchor(t.frame)[0])] for t in weights], dtype=int)
            index["weights"] = table.index[weight_rows]
        if springs:
            a, b = ([table.row[id(anchor(getattr(t, f))[0])] for t in springs] for f in ("frame_a", "frame_b"))
            layout.springs_rows = (np.array(a, dtype=int), np.array(b, dtype=int))
            layout.springs = _fold_layout(springs, table, *layout.springs_rows, n)
            index["springs"] = layout.springs[0]
        for name, members in (("wires", wires), ("weights", weights), ("springs", springs)):
            if members:
                owners = np.array([position[id(t)] for t in members], dtype=int)
                setattr(layout, name[:-1] + "_positions", owners)
                width = index[name].shape[1]
                flat_grad.append(index[name].ravel())
                flat_hess.append((index[name][:, :, None] * size + index[name][:, None, :]).ravel())
                owner_grad.append(np.repeat(owners, width))
                owner_hess.append(np.repeat(owners, width * width))
        for t in self.others:
            idx = np.array(t.deps, dtype=int)
            flat_grad.append(idx)
            flat_hess.append((idx[:, None] * size + idx[None, :]).ravel())
            owner_grad.append(np.full(idx.size, position[id(t)]))
            owner_hess.append(np.full(idx.size ** 2, position[id(t)]))
        layout.other_positions = [position[id(t)] for t in self.others]
        # the contributions are summed in the model's term order, entry by entry, as a loop over
        # the terms would (bincount adds in array order): the same rounding whatever the batches
        # every batch's points come from one product (wires' ends, springs' and weights' origins)
        rows = []
        if wires:
            rows += [layout.wires_rows[0], layout.wires_rows[1]]
        if springs:
            rows += [layout.springs_rows[0], layout.springs_rows[1]]
        if weights:
            rows.append(weight_rows)
        layout.point_rows = np.concatenate(rows) if rows else None
        bounds = np.cumsum([0] + [2 * len(wires)] * bool(wires) + [2 * len(springs)] * bool(springs)
                           + [len(weights)] * bool(weights)).tolist()
        layout.point_slices = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:])]
        layout.order_grad = np.argsort(np.concatenate(owner_grad), kind="stable") if owner_grad else np.zeros(0, int)
        layout.order_hess = np.argsort(np.concatenate(owner_hess), kind="stable") if owner_hess else np.zeros(0, int)
        layout.flat_grad = np.concatenate(flat_grad)[layout.order_grad] if flat_grad else np.zeros(0, dtype=int)
        layout.flat_hess = np.concatenate(flat_hess)[layout.order_hess] if flat_hess else np.zeros(0, dtype=int)
        return layout

    def evaluate(self, x: np.ndarray, hessian: bool = True) -> "Evaluation":
        """The energy, gradient and Hessian at ``x`` (without ``hessian``: ``hess`` and ``habs``
        None, every other number the same; what a Newton step that keeps an earlier Hessian needs).
        At the point of :attr:`poses_from` (an evaluation with Hessians whose frame table holds
        all of this one's frames) the poses are taken from it (the same numbers)."""
        shared: dict = {}
        poses = None
        at = self.poses_from
        if at is not None and hessian and (at.x is x or np.array_equal(at.x, x)):
            poses = self.table.poses_from(at.potential.table, at.poses)
            shared = at.shared
        if poses is None and self.table.roots:
            poses = self.table.poses(x, self.order, shared, hessian)
        wires = weights = springs = None
        if self.point_rows is not None:
            numbers = self.wires.numbers() if self.wires is not None else None
            local = [self.wires.point_locals(numbers)] if self.wires is not None else []
            local += [b.point_local for b in (self.springs, self.weights) if b is not None]
            every = points(poses, self.point_rows, np.concatenate(local) if len(local) > 1 else local[0])
            parts = iter([tuple(None if a is None else a[part] for a in every) for part in self.point_slices])
            wires = self.wires.evaluate(poses, numbers, next(parts)) if self.wires is not None else None
            springs = self.springs.evaluate(poses, self.order, next(parts)) if self.springs is not None else None
            weights = self.weights.evaluate(next(parts)) if self.weights is not None else None
        grads, hesses = [], []
        values = np.zeros(len(self.terms))   # each term's energy, summed in the model's order below
        for state, batch in ((wires, self.wires), (weights, self.weights), (springs, self.springs)):
            if state is not None:
                grads.append(state["grad"].ravel())
                if hessian:
                    hesses.append(state["hess"].ravel())
                values[batch.positions] = state["val"]
        contexts, jets = {}, {}
        for k, t in zip(self.other_positions, self.others):
            ctx = contexts[id(t)] = Context(x, t.deps, self.order, shared)
            e = jets[id(t)] = t.energy(ctx)
            values[k] = float(e.val)
            grads.append(np.ravel(e.grad))
            hesses.append(np.ravel(e.hess))
        g = np.concatenate(grads)[self.order_grad] if grads else np.zeros(0)
        size = self.n + 1
        grad = np.bincount(self.flat_grad, g, size)[:self.n]
        gabs = np.bincount(self.flat_grad, np.abs(g), size)[:self.n]
        energy = sum(values.tolist())
        hess = habs = None
        if hessian:
            h = np.concatenate(hesses)[self.order_hess] if hesses else np.zeros(0)
            hess = np.bincount(self.flat_hess, h, size * size).reshape(size, size)[:self.n, :self.n]
            habs = np.bincount(self.flat_hess, np.abs(h), size * size).reshape(size, size)[:self.n, :self.n]
        if not (math.isfinite(energy) and np.isfinite(grad).all() and (hess is None or np.isfinite(hess).all())):
            raise FloatingPointError("the potential is not finite (NaN or inf)")
        return Evaluation(self, x, energy, grad, hess, gabs, habs, poses, wires, weights, springs, contexts, jets,
                          shared)


class Evaluation:
    """One evaluation of a :class:`Potential` at ``x``: energy (J), gradient, Hessian, and the
    per-term quantities the solvers and the linearisation read (lengths, tensions, contexts)."""

    def __init__(self, potential, x, energy, grad, hess, gabs, habs, poses, wires, weights, springs, contexts, jets,
                 shared):
        self.potential = potential
        self.x = x
        self.energy, self.grad, self.hess, self.gabs, self.habs = energy, grad, hess, gabs, habs
        self.poses, self.wire_state, self.weight_state, self.spring_state = poses, wires, weights, springs
        self.contexts, self.jets, self.shared = contexts, jets, shared
        self.subsets: dict = {}   # positions -> the evaluation of those terms alone (see :meth:`subset`)

    def subset(self, positions: tuple) -> "Evaluation":
        """The evaluation at x of the terms at these positions of the term list alone; kept, since
        every variant that changes the same terms asks for it (:class:`Difference`)."""
        if positions not in self.subsets:
            if len(self.subsets) >= MAX_SUBSETS:
                self.subsets.pop(next(iter(self.subsets)))
            potential = self.potential
            terms = [potential.terms[k] for k in positions]
            self.subsets[positions] = _potential_at(self, terms).evaluate(self.x)
        return self.subsets[positions]

    def _wire(self, term):
        batch = self.potential.wires
        return None if batch is None else batch.slot.get(id(term))

    def length_gradient(self, term) -> tuple[float, np.ndarray]:
        """A wire's chord length (m) and its gradient over ``term.deps``."""
        k = self._wire(term)
        if k is None:
            return term.length_gradient(self.context(term))
        return float(self.wire_state["length"][k]), self.wire_state["length_grad"][k, :len(term.deps)]

    def length(self, term) -> float:
        return self.length_gradient(term)[0]

    def wire_lengths(self, terms):
        """(chord lengths (m), their gradients as rows over each term's deps, zero-padded) of wires
        that are all batched, by one index each (what :meth:`length_gradient` gives term by term);
        None if one is not."""
        batch = self.potential.wires
        if batch is None:
            return None
        slots = [batch.slot.get(id(t)) for t in terms]
        if None in slots:
            return None
        slots = np.array(slots, dtype=int)
        return self.wire_state["length"][slots], self.wire_state["length_grad"][slots]

    def dynamic_stiffness(self, term):
        """A term's real stiffness of the dynamics only (SUMCON's heat links), or None; batched
        terms have none."""
        if self._wire(term) is not None or self._spring(term) is not None:
            return None
        batch = self.potential.weights
        if batch is not None and id(term) in batch.slot:
            return None
        return term.dynamic_stiffness(self.context(term))

    def tension(self, term) -> float:
        """Static tension (N): a wire's k (l − l0); 0 for terms that carry none."""
        k = self._wire(term)
        if k is None:
            return term.tension(self.context(term))
        return term.stiffness * (float(self.wire_state["length"][k]) - term.unstretched_length)

    def context(self, term) -> Context:
        """The term's context at x (made on demand for batched terms)."""
        if id(term) not in self.contexts:
            self.contexts[id(term)] = Context(self.x, term.deps, self.potential.order, self.shared)
        return self.contexts[id(term)]

    def term_hessian(self, term) -> np.ndarray:
        """One term's Hessian over ``term.deps``."""
        k = self._wire(term)
        n = len(term.deps)
        if k is not None:
            return self.wire_state["hess"][k, :n, :n]
        batch = self.potential.weights
        if batch is not None and id(term) in batch.slot:
            return self.weight_state["hess"][batch.slot[id(term)], :n, :n]
        j = self._spring(term)
        if j is not None:
            return self.spring_state["hess"][j, :n, :n]
        if id(term) not in self.jets:
            self.jets[id(term)] = term.energy(self.context(term))
        return self.jets[id(term)].hess

    def _spring(self, term):
        batch = self.potential.springs
        return None if batch is None else batch.slot.get(id(term))

    def elastic_parts(self, term) -> list:
        k = self._wire(term)
        if k is None:
            j = self._spring(term)
            if j is not None:
                jac = self.spring_state["delta_grad"][j, :, :len(term.deps)]
                return [("elastic", jac.T @ term.stiffness_matrix @ jac)]
            return term.elastic_parts(self.context(term))
        n = len(term.deps)
        gl = self.wire_state["length_grad"][k, :n]
        parts = [("stretch", term.stiffness * np.outer(gl, gl))]
        if term.torsion:
            gt = self.wire_state["theta_grad"][k, :n]
            parts.append(("torsion", term.torsion_stiffness * np.outer(gt, gt)))
        return parts

    def bending_parts(self, term, tension: float) -> list:
        k = self._wire(term)
        if k is None:
            return term.bending_parts(self.context(term), tension)
        n = len(term.deps)
        state = self.wire_state
        if "bending" not in state:   # every wire's at once, at the static tensions
            batch = self.potential.wires
            state["bending"] = batch.bending(range(len(batch.wires)), state, self.poses, state["tension"])
        parts = (state["bending"][k] if tension == state["tension"][k] else
                 self.potential.wires.bending([k], state, self.poses, [tension])[0])
        return [(name, mat[:n, :n]) for name, mat in parts]

    def spring_strain(self, spring, slot: int) -> tuple[float, np.ndarray]:
        """Component ``slot`` of a spring's relative pose Δ and its gradient over ``spring.deps``."""
        j = self._spring(spring)
        if j is not None:
            state = self.spring_state
            if slot < 3 and isinstance(state, SpringState):   # a position: the angles not needed
                return float(state.position[j, slot]), state.position_grad[j, slot, :len(spring.deps)]
            return float(state["delta"][j, slot]), state["delta_grad"][j, slot, :len(spring.deps)]
        delta = relative_pose(spring.frame_a, spring.frame_b, self.context(spring))
        return float(delta.val[slot]), delta.grad[slot]


def _potential_at(evaluation: Evaluation, terms: list) -> Potential:
    """The potential of ``terms`` (on the frames of ``evaluation``'s), taking its poses from
    ``evaluation`` at its point."""
    potential = Potential(terms, evaluation.potential.n, evaluation.potential.order)
    potential.poses_from = evaluation
    return potential


class Difference:
    """The evaluation of a term list at ``x`` from a reference evaluation at the same ``x`` of a list
    that differs from it in a few terms: the reference's sums minus the replaced terms' plus their
    replacements' (exact sums, so the same numbers to rounding). A variant of a model whose warm
    start is its nominal solution gets its first Newton step from the nominal model's last
    evaluation and an evaluation of only the terms a parameter changed.

    It offers what the solvers read of a first evaluation (energy, gradient, Hessian, the scales
    ``gabs`` and ``habs``, loaded wires' lengths and flat springs' strains), not the per-term
    state the linearisation reads: it is never a final evaluation.
    """

    def __init__(self, reference: Evaluation, terms: list, changed: list):
        """``terms``: the list, position by position as the reference's (``reference.potential.terms``);
        ``changed``: the positions where they differ (the other terms have the same numbers)."""
        x = reference.x
        reference_terms = reference.potential.terms
        old = reference.subset(tuple(changed))
        new = _potential_at(reference, [terms[k] for k in changed]).evaluate(x)
        self.x = x
        self.energy = reference.energy - old.energy + new.energy
        self.grad = reference.grad - old.grad + new.grad
        self.hess = reference.hess - old.hess + new.hess
        # Σ_terms |∂V_term/∂q| less the replaced terms' own, plus their replacements'
        self.gabs = reference.gabs - old.gabs + new.gabs
        self.habs = reference.habs - old.habs + new.habs
        self.reference, self.new = reference, new
        self.reference_term = {id(t): r for t, r in zip(terms, reference_terms)}
        for k in changed:   # (a list's terms are distinct objects)
            self.reference_term.pop(id(terms[k]), None)

    def _source(self, term):
        reference = self.reference_term.get(id(term))
        return (self.new, term) if reference is None else (self.reference, reference)

    def wire_lengths(self, terms):
        """:meth:`Evaluation.wire_lengths` of wires none of which was replaced (the reference's), else None."""
        reference = [self.reference_term.get(id(t)) for t in terms]
        return None if None in reference else self.reference.wire_lengths(reference)

    def length_gradient(self, term) -> tuple[float, np.ndarray]:
        evaluation, term = self._source(term)
        return evaluation.length_gradient(term)

    def spring_strain(self, spring, slot: int) -> tuple[float, np.ndarray]:
        evaluation, spring = self._source(spring)
        return evaluation.spring_strain(spring, slot)
