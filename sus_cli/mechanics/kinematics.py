"""Rotations, frames and points, as jets of the coordinates they depend on.

Body coordinates are the COM position and three angles. Internally the axes are
LIGO's (x longitudinal, y transverse, z up) and the angle slots are yaw (about
z), pitch (about y), roll (about x). The rotation order is a property of the
model's frame: LIGO uses R = Rz(yaw)·Ry(pitch)·Rx(roll); the Virgo/KAGRA frame
of T. Sekiguchi's SUMCON ("Suspension Model Usage Notes") uses R = Rz_V(roll)·Ry_V(yaw)·Rx_V(pitch), which in LIGO axes is
Rx(roll)·Rz(yaw)·Ry(pitch). A body point b (body frame, from the COM) is at
p = X + R·b.
"""

from __future__ import annotations

import numpy as np

from .jet import Jet, numbers

YAW, PITCH, ROLL = 0, 1, 2
# rotation orders as (axis, angle slot) from left to right
ORDER_LIGO = ((2, YAW), (1, PITCH), (0, ROLL))
ORDER_VIRGO = ((0, ROLL), (2, YAW), (1, PITCH))

_GENERATORS = np.zeros((3, 3, 3))
for _a in range(3):
    _e = np.zeros(3)
    _e[_a] = 1.0
    _GENERATORS[_a] = np.array([[0, -_e[2], _e[1]], [_e[2], 0, -_e[0]], [-_e[1], _e[0], 0]])


def axis_rotation(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r = np.eye(3, dtype=np.result_type(c, float))   # complex under a complex step
    r[i, i] = c
    r[j, j] = c
    r[i, j] = -s
    r[j, i] = s
    return r


def rotation(angles, order=ORDER_LIGO) -> np.ndarray:
    """Rotation matrix for (yaw, pitch, roll) in the given order."""
    r = np.eye(3)
    for axis, slot in order:
        r = r @ axis_rotation(axis, angles[slot])
    return r


def rotation_derivatives(angles, order=ORDER_LIGO):
    """R, dR/dθ (3,3,3: last index = angle slot) and d²R/dθdθ (3,3,3,3), exactly.

    R = A0 A1 A2; each derivative replaces factors by their derivatives (A_k G_k, A_k G_k²):
    all 13 products (R, 3 first, 9 second derivatives) in one stacked matrix product.
    """
    factors = []
    slots = []
    for axis, slot in order:
        r = axis_rotation(axis, angles[slot])
        g = _GENERATORS[axis]
        rg = r @ g
        factors.append((r, rg, rg @ g))
        slots.append(slot)
    stack = np.array([[factors[k][c[k]] for k in range(3)] for c in _DERIVATIVE_CHOICES])
    products = stack[:, 0] @ stack[:, 1] @ stack[:, 2]
    d1 = np.zeros((3, 3, 3), dtype=products.dtype)
    d2 = np.zeros((3, 3, 3, 3), dtype=products.dtype)
    for (k, m), p in zip(_DERIVATIVE_SLOTS, products[1:]):
        if m is None:
            d1[:, :, slots[k]] = p
        else:
            d2[:, :, slots[k], slots[m]] = p
    return products[0], d1, d2


# which factors are differentiated (0: A_k, 1: A_k G_k, 2: A_k G_k²) in each product above,
# and the (first, second) factor each derivative is taken by: R, dR/dθ_k, d²R/dθ_k dθ_m
_DERIVATIVE_SLOTS = ([(k, None) for k in range(3)]
                     + [(k, m) for k in range(3) for m in range(3)])
_DERIVATIVE_CHOICES = [(0, 0, 0)] + [tuple(1 if i == k else 0 for i in range(3)) for k in range(3)] + [
    tuple(2 if i == k else 0 for i in range(3)) if k == m else tuple(1 if i in (k, m) else 0 for i in range(3))
    for k in range(3) for m in range(3)]
_CHOICE_ARRAY = np.array(_DERIVATIVE_CHOICES)


def rotation_derivatives_batch(angles: np.ndarray, order=ORDER_LIGO):
    """:func:`rotation_derivatives` of many angle triples at once: ``angles`` (B, 3) →
    R (B, 3, 3), dR/dθ (B, 3, 3, 3) and d²R/dθdθ (B, 3, 3, 3, 3), the same 13 products per triple
    (the same numbers to the bit). The derivatives are views of the stacked products."""
    angles = np.asarray(angles, dtype=float).reshape(-1, 3)
    key = order if isinstance(order, tuple) else tuple(map(tuple, order))
    layout = _BATCH_LAYOUTS.get(key)
    if layout is None:
        layout = _BATCH_LAYOUTS[key] = _batch_layout(key)
    slots, (factor, row, col), generators, first, second = layout
    b = angles.shape[0]
    c, s = np.cos(angles[:, slots]), np.sin(angles[:, slots])   # (B, factor) in the product's order
    r = np.zeros((b, 3, 3, 3))                                   # the three axis rotations A_k
    r[:, factor, row, col] = np.concatenate([np.ones((b, 3)), c, c, -s, s], axis=1)
    rg = r @ generators
    factors = np.stack([r, rg, rg @ generators], axis=2)        # (B, factor, choice, 3, 3)
    choices = _CHOICE_ARRAY
    products = factors[:, 0, choices[:, 0]] @ factors[:, 1, choices[:, 1]] @ factors[:, 2, choices[:, 2]]
    d1 = products[:, first].transpose(0, 2, 3, 1)
    d2 = products[:, second].transpose(0, 3, 4, 1, 2)
    return products[:, 0], d1, d2


_BATCH_LAYOUTS: dict = {}   # rotation order -> its index arrays (rotation_derivatives_batch)


def _batch_layout(order):
    """For a rotation order: the angle slot of each factor, where each factor's 1, cos, cos, −sin,
    sin go (factor, row, column), the factors' generators, and which of the 13 products is
    dR/dθ_slot and d²R/dθ_slot dθ_slot' (indexed by slot)."""
    slots = np.array([slot for _, slot in order])
    factor, row, col = [], [], []
    for part in range(5):
        for k, (axis, _) in enumerate(order):
            i, j = [(1, 2), (2, 0), (0, 1)][axis]
            factor.append(k)
            row.append((axis, i, j, i, j)[part])
            col.append((axis, i, j, j, i)[part])
    generators = np.array([_GENERATORS[axis] for axis, _ in order])
    position = np.empty(3, dtype=int)   # the factor of each angle slot
    position[slots] = np.arange(3)
    first = 1 + position
    second = 4 + 3 * position[:, None] + position[None, :]
    return slots, (np.array(factor), np.array(row), np.array(col)), generators, first, second


def euler_angles(rot: Jet, order=ORDER_LIGO):
    """(yaw, pitch, roll) jets of a rotation-matrix jet, inverting ``rotation``.

    For R = R_i(α)·R_j(β)·R_k(γ) (Tait–Bryan, i, j, k distinct):
    β = asin(s·R_ik), α = atan2(−s·R_jk, R_kk), γ = atan2(−s·R_ij, R_ii),
    with s = +1 for an even permutation (i, j, k) of (x, y, z), −1 for odd.
    A batch of rotations works the same way: leading axes of ``rot.val`` (..., 3, 3) are kept.
    """
    from .jet import arcsin, arctan2

    def entry(a, b):
        return Jet(rot.val[..., a, b], rot.grad[..., a, b, :], rot.hess[..., a, b, :, :])

    (i, si), (j, sj), (k, sk) = order
    s = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    beta = arcsin(entry(i, k) * s)
    alpha = arctan2(entry(j, k) * (-s), entry(k, k))
    gamma = arctan2(entry(i, j) * (-s), entry(i, i))
    out = [None, None, None]
    out[si], out[sj], out[sk] = alpha, beta, gamma
    return out


def euler_angle_gradients(rot: np.ndarray, rot_grad: np.ndarray, order=ORDER_LIGO) -> list:
    """(value, gradient) of each of :func:`euler_angles`' (yaw, pitch, roll) from a rotation's value
    (..., 3, 3) and gradient (..., 3, 3, n) alone: the same arithmetic as the jets' first
    derivatives (the same numbers), without their second."""
    (i, si), (j, sj), (k, sk) = order
    s = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    c = np.asarray(s, dtype=float)

    def arcsin(v, g):
        return np.arcsin(v), (1.0 / np.sqrt(1.0 - v * v))[..., None] * g

    def arctan2(yv, gy, xv, gx):
        r2 = xv * xv + yv * yv
        return np.arctan2(yv, xv), (xv / r2)[..., None] * gy + (-yv / r2)[..., None] * gx

    beta = arcsin(rot[..., i, k] * c, rot_grad[..., i, k, :] * c[..., None])
    alpha = arctan2(rot[..., j, k] * -c, rot_grad[..., j, k, :] * (-c)[..., None], rot[..., k, k], rot_grad[..., k, k, :])
    gamma = arctan2(rot[..., i, j] * -c, rot_grad[..., i, j, :] * (-c)[..., None], rot[..., i, i], rot_grad[..., i, i, :])
    out = [None, None, None]
    out[si], out[sj], out[sk] = alpha, beta, gamma
    return out


class Context:
    """Local variables of one energy term: the global coordinates it depends on."""

    def __init__(self, x: np.ndarray, indices, order, shared: dict | None = None):
        self.x = x
        # per-point cache shared by all terms evaluated at the same x (rotation derivatives)
        self.shared = {} if shared is None else shared
        self.indices = list(indices)
        self.loc = {g: i for i, g in enumerate(self.indices)}
        self.n = len(self.indices)
        self.order = order
        self.cache: dict = {}


class Frame:
    """A coordinate frame whose pose is a function of some coordinates."""

    name: str
    deps: tuple  # global coordinate indices the pose depends on

    def pose(self, ctx: Context) -> tuple[Jet, Jet]:
        key = id(self)
        if key not in ctx.cache:
            ctx.cache[key] = self._pose(ctx)
        return ctx.cache[key]

    def point(self, ctx: Context, b) -> Jet:
        origin, rot = self.pose(ctx)
        return origin + rot @ numbers(b)

    def rotation(self, ctx: Context) -> Jet:
        """The orientation alone (a wire's twist needs no origin); the pose's when it is at hand."""
        if id(self) in ctx.cache:
            return ctx.cache[id(self)][1]
        key = ("rotation", id(self))
        if key not in ctx.cache:
            ctx.cache[key] = self._rotation(ctx)
        return ctx.cache[key]

    def _rotation(self, ctx: Context) -> Jet:
        return self.pose(ctx)[1]


def _derivatives(ctx: Context, angles, key=None):
    """rotation_derivatives, shared by all terms evaluated at the same x when ``key`` is given."""
    if key is None:
        return rotation_derivatives(angles, ctx.order)
    if key not in ctx.shared:
        ctx.shared[key] = rotation_derivatives(angles, ctx.order)
    return ctx.shared[key]


def _rotation_jet(ctx: Context, angles, slots_to_globals: dict, key=None) -> Jet:
    """Jet of R(angles) whose derivatives are taken only for the given angle slots."""
    rot, d1, d2 = _derivatives(ctx, angles, key)
    n = ctx.n
    grad = np.zeros((3, 3, n), dtype=rot.dtype)
    hess = np.zeros((3, 3, n, n), dtype=rot.dtype)
    slots = list(slots_to_globals)
    local = [ctx.loc[g] for g in slots_to_globals.values()]
    grad[:, :, local] = d1[:, :, slots]
    hess[:, :, np.array(local)[:, None], np.array(local)[None, :]] = d2[:, :, np.array(slots)[:, None], np.array(slots)[None, :]]
    return Jet(rot, grad, hess)


class BodyFrame(Frame):
    """The COM frame of a rigid body (or the support): 6 coordinates.

    The six may be shared with another body, plus a constant ``offset`` (internal axes) of
    the origin: an inverted pendulum's top has its own horizontal position and yaw, and its
    base's height (+ the leg length), pitch and roll (SUMCON's ``save$bodypos``).
    """

    def __init__(self, name: str, index6, offset=None):
        self.name = name
        self.index6 = tuple(int(i) for i in index6)  # slots x, y, z, yaw, pitch, roll
        self.deps = tuple(dict.fromkeys(self.index6))
        self.offset = np.zeros(3) if offset is None else numbers(offset)

    def _pose(self, ctx):
        n = ctx.n
        grad = np.zeros((3, n))
        for k in range(3):
            grad[k, ctx.loc[self.index6[k]]] = 1.0
        origin = Jet(numbers(ctx.x[list(self.index6[:3])]) + self.offset, grad, np.zeros((3, n, n)))
        return origin, self.rotation(ctx)

    def _rotation(self, ctx):
        angles = ctx.x[list(self.index6[3:])]
        return _rotation_jet(ctx, angles, {s: self.index6[3 + s] for s in range(3)}, key=self.index6)

    def point(self, ctx: Context, b) -> Jet:
        """p = X + R b, built straight from the rotation's derivatives (no 3×3 jet products)."""
        rot, d1, d2 = _derivatives(ctx, ctx.x[list(self.index6[3:])], self.index6)
        b = numbers(b)
        n = ctx.n
        pos = [ctx.loc[g] for g in self.index6[:3]]
        ang = [ctx.loc[g] for g in self.index6[3:]]
        dtype = np.result_type(d1, b)
        grad = np.zeros((3, n), dtype=dtype)
        grad[[0, 1, 2], pos] = 1.0
        grad[:, ang] = np.einsum("ijs,j->is", d1, b)
        hess = np.zeros((3, n, n), dtype=dtype)
        hess[:, np.array(ang)[:, None], np.array(ang)[None, :]] = np.einsum("ijst,j->ist", d2, b)
        return Jet(ctx.x[list(self.index6[:3])] + self.offset + rot @ b, grad, hess)


class FloatFrame(Frame):
    """A massless junction: a frame at ``anchor`` on a parent frame, with some DOFs free.

    The free DOFs are in the parent's axes (a blade tip slides along its host's
    z axis). ``free`` maps DOF slot (0..5 = x, y, z, yaw, pitch, roll) to the
    global index of the float coordinate.
    """

    def __init__(self, name: str, parent: Frame, anchor, free: dict):
        self.name = name
        self.parent = parent
        self.anchor = numbers(anchor)
        self.free = dict(free)
        self.deps = tuple(parent.deps) + tuple(self.free.values())

    def _pose(self, ctx):
        o_p, r_p = self.parent.pose(ctx)
        n = ctx.n
        offset = Jet.constant(self.anchor, n)
        for slot in (0, 1, 2):
            if slot in self.free:
                g = np.zeros((3, n))
                g[slot, ctx.loc[self.free[slot]]] = 1.0
                val = np.zeros(3, dtype=ctx.x.dtype)
                val[slot] = ctx.x[self.free[slot]]
                offset = offset + Jet(val, g, np.zeros((3, n, n)))
        origin = o_p + r_p @ offset
        angle_slots = {s - 3: g for s, g in self.free.items() if s >= 3}
        if not angle_slots:
            return origin, r_p
        angles = np.zeros(3, dtype=ctx.x.dtype)
        for s, g in angle_slots.items():
            angles[s] = ctx.x[g]
        return origin, r_p @ _rotation_jet(ctx, angles, angle_slots, key=tuple(angle_slots.values()))


class OffsetFrame(Frame):
    """A frame fixed on another frame: at point ``at`` with fixed orientation ``rot``."""

    def __init__(self, name: str, base: Frame, at, rot=None):
        self.name = name
        self.base = base
        self.at = numbers(at)
        self.rot = None if rot is None else numbers(rot)
        self.deps = base.deps

    def _pose(self, ctx):
        o, r = self.base.pose(ctx)
        origin = o + r @ self.at
        return origin, self.rotation(ctx)

    def _rotation(self, ctx):
        r = self.base.rotation(ctx)
        return r if self.rot is None else r @ self.rot

    def point(self, ctx: Context, b) -> Jet:
        local = self.at + (numbers(b) if self.rot is None else self.rot @ numbers(b))
        return self.base.point(ctx, local)


def point_value(frame: Frame, x: np.ndarray, order, b) -> np.ndarray:
    """The position of body point ``b`` of ``frame`` at coordinates ``x``, without derivatives
    (the same arithmetic as :meth:`Frame.point`'s value): what the compiler's nominal lengths need."""
    b = numbers(b)
    if isinstance(frame, OffsetFrame):
        return point_value(frame.base, x, order, frame.at + (b if frame.rot is None else frame.rot @ b))
    origin, rot = pose_value(frame, x, order)
    return origin + rot @ b


def pose_value(frame: Frame, x: np.ndarray, order) -> tuple[np.ndarray, np.ndarray]:
    """(origin, rotation) of a frame at ``x``, without derivatives."""
    if isinstance(frame, BodyFrame):
        return numbers(x[list(frame.index6[:3])]) + frame.offset, rotation(x[list(frame.index6[3:])], order)
    if isinstance(frame, OffsetFrame):
        o, r = pose_value(frame.base, x, order)
        return o + r @ frame.at, (r if frame.rot is None else r @ frame.rot)
    if isinstance(frame, FloatFrame):
        o, r = pose_value(frame.parent, x, order)
        offset = frame.anchor.astype(np.result_type(frame.anchor, x))
        angles, turned = np.zeros(3, dtype=x.dtype), False
        for slot, g in frame.free.items():
            if slot < 3:
                offset[slot] += x[g]
            else:
                angles[slot - 3], turned = x[g], True
        return o + r @ offset, (r @ rotation(angles, order) if turned else r)
    ctx = Context(x, frame.deps, order)
    o, r = frame.pose(ctx)
    return o.val, r.val


def angular_velocity_jacobian(rot: Jet) -> np.ndarray:
    """Body-frame angular velocity per unit coordinate rate, 3×n: vee(Rᵀ ∂R/∂q)."""
    w = np.einsum("ji,jkn->ikn", rot.val, rot.grad)  # Rᵀ dR, skew per column
    return np.stack([w[2, 1], w[0, 2], w[1, 0]])


def sumcon_angular_velocity_jacobian(frame: BodyFrame, ctx: Context) -> np.ndarray:
    """SUMCON's body-frame angular velocity per unit coordinate rate, 3×n (internal axes).

    T. Sekiguchi's "Suspension Model Usage Notes" take the body-frame rotation rates about
    (x, y, z) of the Virgo/KAGRA frame as Ω(pitch, yaw)·(ṗitch, ẏaw, ṙoll) with
    Ω = [[cos yaw cos pitch, 0, 0], [cos yaw sin pitch, cos pitch, 0], [−sin yaw, −sin pitch, 1]]
    (the identity at zero angles, where it is exact; it differs from the exact Rᵀ Ṙ of the
    rotation order at first order in the angles). Written here in internal axes (x: the roll
    axis, y: the pitch axis, z: the yaw axis) and angle slots (yaw, pitch, roll).
    """
    yaw, pitch, _ = ctx.x[list(frame.index6[3:])]
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    omega = np.array([[-sp, -sy, 1.0],         # about the roll axis:  −sin p ẏ − sin y ṗ + ṙ
                      [0.0, cy * cp, 0.0],     # about the pitch axis: cos y cos p ṗ
                      [cp, cy * sp, 0.0]])     # about the yaw axis:   cos p ẏ + cos y sin p ṗ
    rates = np.zeros((3, ctx.n))
    for slot in range(3):
        rates[slot, ctx.loc[frame.index6[3 + slot]]] += 1.0
    return omega @ rates


def root_frame(frame: Frame) -> Frame:
    """The body (or support) frame a float or offset frame ultimately hangs on."""
    while isinstance(frame, (FloatFrame, OffsetFrame)):
        frame = frame.parent if isinstance(frame, FloatFrame) else frame.base
    return frame
