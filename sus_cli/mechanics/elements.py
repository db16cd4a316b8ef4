"""Energy terms of a suspension: gravity, wires, springs, dampers.

Each term is written once, as a function of the frames it connects, with jets
(:mod:`sus_cli.jet`), so its gradient and Hessian are exact. Each term also
reports its *elastic parts*: the Hessian of the material stiffness alone
(``k ∇l ∇lᵀ`` for a wire's stretch, ``(GJ/l0) ∇θ ∇θᵀ`` for its torsion,
``JΔᵀ K JΔ`` for a spring). These carry the loss of their element; the rest of
the Hessian (gravity, tension or preload times the curvature of the geometry)
is lossless. This is the dissipation-dilution split of Barton's "Suspension Dynamics
Modeling for (TAMA and) LIGO and KAGRA" ("recompute with the tension zeroed"), done
analytically.

Every element declares what it is through the :class:`Term` protocol (energy, elastic
parts, bending parts, tension, the frames it connects) and real fields (``group``,
``losses``); nothing is inferred from names.

Units: SI. Energies in J, lengths in m, forces in N.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .jet import Jet, quadratic, stack
from .kinematics import Context, Frame, euler_angles


def frame_deps(*frames: Frame) -> tuple[int, ...]:
    """The global coordinate indices the poses of ``frames`` depend on, in first-seen order."""
    out: list[int] = []
    for f in frames:
        for g in f.deps:
            if g not in out:
                out.append(g)
    return tuple(out)


@dataclass(eq=False, kw_only=True)
class Term:
    """A potential-energy term depending on a few coordinates (the protocol every term follows).

    ``group`` names the declared element (mirrored copies share it: ``wire fibre``);
    ``losses`` maps a part name ("stretch", "torsion", "bending", "elastic") to its
    (:class:`~sus_cli.mechanics.losses.Loss`, :class:`~sus_cli.mechanics.losses.LossContext`);
    a part without an entry is lossless.
    """

    group: str = ""
    losses: dict = field(default_factory=dict)


    kind = "term"        # what the term is: "gravity", "wire", "spring"
    loss_only_family = "bending"   # the ``losses`` entry of the parts from bending_parts
    deps: tuple = field(init=False, default=())  # global coordinate indices, set from the frames

    def energy(self, ctx: Context) -> Jet:
        raise NotImplementedError

    def elastic_parts(self, ctx: Context) -> list[tuple[str, np.ndarray]]:
        """(part name, local Hessian) of each lossy material stiffness in this term."""
        return []

    def bending_parts(self, ctx: Context, tension: float) -> list[tuple[str, np.ndarray]]:
        """(part name, local matrix) of loss-only terms (a wire's bending through its flexure
        points, a heat link); their loss is the ``losses`` entry ``loss_only_family``."""
        return []

    def tension(self, ctx: Context) -> float:
        """Static tension, N (wires; 0 for other terms)."""
        return 0.0

    def dynamic_stiffness(self, ctx: Context) -> np.ndarray | None:
        """A real local stiffness that enters the dynamics (tf, noise) but not the potential
        (SUMCON's heat links), or None."""
        return None

    def owners(self) -> tuple[Frame, ...]:
        """Frames this term connects (for the elastic-path check)."""
        return ()


@dataclass(eq=False)
class Gravity(Term):
    """m g z: the weight of a body (or of any massive frame)."""

    name: str
    frame: Frame
    mass: float
    g_vector: np.ndarray  # (0, 0, -g) in internal axes, m/s²

    kind = "gravity"

    def __post_init__(self):
        self.deps = frame_deps(self.frame)

    def energy(self, ctx):
        origin = self.frame.point(ctx, np.zeros(3))  # the origin alone (its rotation is not needed)
        return (origin @ (-self.mass * self.g_vector))


@dataclass(eq=False)
class LegWeight(Term):
    """The weight an inverted-pendulum leg carries, at the leg's tip: W z_tip, with
    p_tip = p_pivot + L (p_head − p_pivot)/|p_head − p_pivot|.

    The tip lies at the leg length L from the pivot (on the base) towards the head (on the
    top), so its height falls as L − h²/(2L) with the head's horizontal offset h: the
    gravitational anti-spring −W/L, measured from the true vertical. A leg spring of
    stiffness k + W/L about the base's own vertical then gives the effective stiffness k
    on a level base, and the tilt coupling k L + W on a tilted one (the physics of SUMCON's
    inverted pendulums).
    """

    name: str
    pivot: Frame
    head: Frame
    length: float          # L, m
    weight: float          # W, N (the load this leg carries)
    up: np.ndarray         # unit vertical, internal axes

    kind = "gravity"

    def __post_init__(self):
        self.deps = frame_deps(self.pivot, self.head)

    def owners(self):
        return (self.pivot, self.head)

    def energy(self, ctx):
        from .jet import sqrt

        pivot, _ = self.pivot.pose(ctx)
        head, _ = self.head.pose(ctx)
        leg = head - pivot
        tip = pivot + leg * (self.length / sqrt(leg @ leg))
        return (tip @ self.up) * self.weight


def relative_pose(frame_a: Frame, frame_b: Frame, ctx: Context) -> Jet:
    """6-vector Δ = (R_Aᵀ(p_B − p_A), yaw, pitch, roll of R_Aᵀ R_B): the pose of B in A."""
    key = ("relative pose", id(frame_a), id(frame_b))
    if key not in ctx.cache:
        ctx.cache[key] = _relative_pose(frame_a, frame_b, ctx)
    return ctx.cache[key]


def _relative_pose(frame_a: Frame, frame_b: Frame, ctx: Context) -> Jet:
    oa, ra = frame_a.pose(ctx)
    ob, rb = frame_b.pose(ctx)
    dp = ra.T @ (ob - oa)
    yaw, pitch, roll = euler_angles(ra.T @ rb, ctx.order)
    return stack([dp[0], dp[1], dp[2], yaw, pitch, roll], ctx.n)


@dataclass(eq=False)
class Spring(Term):
    """A 6-DOF spring between two frames: ½ Δᵀ K Δ − fᵀ Δ.

    ``preload`` f is the generalised force (N, N·m, in frame A's axes) that the
    spring exerts on frame B when Δ = 0; Δ is in the internal slot order
    (x, y, z, yaw, pitch, roll). ``flat_slots`` lists the preload components
    that equilibrium sets so that frame B sits at Δ = 0 (flat under load).
    """

    name: str
    frame_a: Frame
    frame_b: Frame
    stiffness_matrix: np.ndarray   # 6×6, internal slot order
    preload: np.ndarray            # 6
    flat_slots: tuple = ()
    blade: bool = False            # a blade spring (frame_a at the blade's root, frame_b its tip)

    kind = "spring"

    def __post_init__(self):
        self.deps = frame_deps(self.frame_a, self.frame_b)

    def owners(self):
        return (self.frame_a, self.frame_b)

    def energy(self, ctx):
        delta = relative_pose(self.frame_a, self.frame_b, ctx)
        return quadratic(delta, self.stiffness_matrix, self.preload)

    def elastic_parts(self, ctx):
        jac = relative_pose(self.frame_a, self.frame_b, ctx).grad
        return [("elastic", jac.T @ self.stiffness_matrix @ jac)]


@dataclass(eq=False)
class HeatLink(Term):
    """A spring k (1 + iφ) between two points (SUMCON's heat links, ``save$HL``).

    J are the rates (ṗ_B − ṗ_A, ω_B − ω_A) of the two points in the support's axes and
    ``stiffness_matrix`` k is 6×6 in the internal slot order, N/m and N·m/rad (SUMCON's number
    of strands times each strand's matrix). ``stiffness_in``:

    * "dynamics": SUMCON puts a heat link only into its complex stiffness Kc, which its
      transfer functions and thermal noise use, and not into its potential (equilibrium, K,
      eigenfrequencies). So does sus: zero energy; a real stiffness for the dynamics only, the
      Hessian of ½ Δᵀ k Δ with Δ = p_B − p_A − ``rest_separation`` (Jᵀ k J plus the geometric
      term Σ (k Δ)_i ∂²Δ_i of a force that the equilibrium never sees; none when the rest
      separation is the equilibrium's, the default); and a loss-only part Jᵀ k J (its loss
      angle, 1/Q, multiplies it; the geometric term is lossless, as every tension × geometry
      term in sus).
    * "potential": a real spring that exerts no force at the equilibrium, whatever it is: its
      energy is ½ δᵀ k δ with δ the change of the separation from the equilibrium's, whose
      Hessian there is Jᵀ k J (zero value and gradient at every point, so the equilibrium is
      the same as without it); an elastic part Jᵀ k J in K, the modes and the dynamics.
    """

    name: str
    frame_a: Frame
    frame_b: Frame
    stiffness_matrix: np.ndarray
    stiffness_in: str = "dynamics"
    rest_separation: np.ndarray | None = None   # m, internal axes; None: the equilibrium's separation

    kind = "heat link"
    loss_only_family = "loss"

    def __post_init__(self):
        self.deps = frame_deps(self.frame_a, self.frame_b)

    def owners(self):
        return ()   # it holds nothing up: not an elastic path for the support check

    def _stiffness(self, ctx) -> np.ndarray:
        jac = point_velocity_jacobian(self.frame_a, self.frame_b, ctx)
        return jac.T @ self.stiffness_matrix @ jac

    def energy(self, ctx):
        if self.stiffness_in == "potential":
            return Jet(0.0, np.zeros(ctx.n), self._stiffness(ctx))
        oa, _ = self.frame_a.pose(ctx)
        ob, _ = self.frame_b.pose(ctx)
        return (ob - oa) @ np.zeros(3)   # not in the potential: a zero jet over the same coordinates

    def elastic_parts(self, ctx):
        return [("loss", self._stiffness(ctx))] if self.stiffness_in == "potential" else []

    def bending_parts(self, ctx, tension):
        return [("loss", self._stiffness(ctx))] if self.stiffness_in == "dynamics" else []

    def dynamic_stiffness(self, ctx):
        if self.stiffness_in != "dynamics":
            return None
        out = self._stiffness(ctx)
        if self.rest_separation is not None:
            oa, _ = self.frame_a.pose(ctx)
            ob, _ = self.frame_b.pose(ctx)
            separation = ob - oa
            force = self.stiffness_matrix[:3, :3] @ (separation.val - self.rest_separation)
            out = out + np.einsum("i,ijk->jk", force, separation.hess)
        return out


@dataclass(eq=False)
class Damper:
    """A viscous damper between two frames: dissipation function ½ Δ̇ᵀ G Δ̇ (N·s/m, N·m·s/rad)."""

    name: str
    frame_a: Frame
    frame_b: Frame
    damping_matrix: np.ndarray  # 6×6, internal slot order
    group: str = ""             # the declared element (mirrored copies share it)
    temperature: float = 290.0  # K, for its thermal noise
    # "pose": the rate of B's pose in A (A's rotation carries the line between the points);
    # "points": the velocity of B's point minus that of A's point and ω_B − ω_A, in the
    # support's axes (SUMCON's damperlist)
    velocity: str = "pose"

    kind = "damper"

    def __post_init__(self):
        self.deps = frame_deps(self.frame_a, self.frame_b)

    def local_matrix(self, ctx) -> np.ndarray:
        if self.velocity == "points":
            jac = point_velocity_jacobian(self.frame_a, self.frame_b, ctx)
        else:
            jac = relative_pose(self.frame_a, self.frame_b, ctx).grad
        return jac.T @ self.damping_matrix @ jac


def point_velocity_jacobian(frame_a: Frame, frame_b: Frame, ctx: Context) -> np.ndarray:
    """6×n: (ṗ_B − ṗ_A, ω_B − ω_A) per unit coordinate rate, in the support's axes and slot order
    (x, y, z, then the rotations about z, y, x: yaw, pitch, roll)."""
    from .kinematics import angular_velocity_jacobian

    oa, ra = frame_a.pose(ctx)
    ob, rb = frame_b.pose(ctx)
    w = rb.val @ angular_velocity_jacobian(rb) - ra.val @ angular_velocity_jacobian(ra)
    return np.vstack([ob.grad - oa.grad, w[2], w[1], w[0]])


@dataclass(eq=False)
class Actuator:
    """A force of unit magnitude along ``direction`` (frame_a's axes) on frame_b, reacting on frame_a."""

    name: str
    frame_a: Frame
    frame_b: Frame
    direction: np.ndarray

    def __post_init__(self):
        self.deps = frame_deps(self.frame_a, self.frame_b)

    def generalised_force(self, ctx) -> np.ndarray:
        """Generalised force (over ``deps``) of a unit actuator force: ∂/∂q of d·(p_b − p_a)."""
        oa, ra = self.frame_a.pose(ctx)
        ob, _ = self.frame_b.pose(ctx)
        # virtual work of equal and opposite forces ±F d at the two frame origins
        d = ra.val @ self.direction
        return (ob.grad - oa.grad).T @ d


@dataclass(eq=False)
class InertialCoupling:
    """Kinetic energy c (d·ṗ_A)(d·ṗ_B) between two frame origins (a centre-of-percussion term)."""

    name: str
    frame_a: Frame
    frame_b: Frame
    mass: float           # c, kg
    direction: np.ndarray  # unit, internal axes

    def __post_init__(self):
        self.deps = frame_deps(self.frame_a, self.frame_b)

    def local_matrix(self, ctx) -> np.ndarray:
        a = self.direction @ self.frame_a.pose(ctx)[0].grad
        b = self.direction @ self.frame_b.pose(ctx)[0].grad
        return self.mass * (np.outer(a, b) + np.outer(b, a))


def _body_gradients(frame, ctx, derivatives) -> tuple[np.ndarray, Jet]:
    """A body frame's origin gradient (3 × n) and its rotation as a jet without a Hessian, from
    its rotation derivatives (R, ∂R over the angle slots, ...) at ``ctx.x``: the arrays
    ``BodyFrame._pose`` and ``kinematics._rotation_jet`` fill, filled the same way."""
    rot, d1 = derivatives[0], derivatives[1]
    n = ctx.n
    jp = np.zeros((3, n))
    for k in range(3):
        jp[k, ctx.loc[frame.index6[k]]] = 1.0
    grad = np.zeros((3, 3, n), dtype=rot.dtype)
    grad[:, :, [ctx.loc[g] for g in frame.index6[3:]]] = d1[:, :, [0, 1, 2]]
    return jp, Jet(rot, grad, None)


@dataclass(eq=False)
class Inertia:
    """A massive frame: kinetic energy ½ m |ṗ|² + ½ Ωᵀ I Ω (I about the COM, body axes).

    ``angular_velocity`` is "exact" (Ω = vee(Rᵀ Ṙ)) or "sumcon" (SUMCON's approximation,
    :func:`~sus_cli.mechanics.kinematics.sumcon_angular_velocity_jacobian`; a body's frame only).
    """

    name: str
    frame: Frame
    mass: float            # kg
    inertia: np.ndarray    # 3×3, kg·m², internal axes
    angular_velocity: str = "exact"

    def __post_init__(self):
        self.deps = frame_deps(self.frame)

    def local_matrix(self, ctx) -> np.ndarray:
        from .kinematics import BodyFrame, angular_velocity_jacobian, sumcon_angular_velocity_jacobian

        derivatives = ctx.shared.get(self.frame.index6) if type(self.frame) is BodyFrame else None
        if derivatives is not None and self.angular_velocity == "exact":
            # a body whose rotation derivatives at this x are at hand (the batched potential's): the
            # gradients its pose would give, built as BodyFrame's pose builds them (so the same
            # numbers), without the Hessians the mass matrix does not need
            jp, rot = _body_gradients(self.frame, ctx, derivatives)
            jw = angular_velocity_jacobian(rot)
            return self.mass * jp.T @ jp + jw.T @ self.inertia @ jw
        origin, rot = self.frame.pose(ctx)
        jp = origin.grad
        if self.angular_velocity == "sumcon":
            jw = sumcon_angular_velocity_jacobian(self.frame, ctx)
        else:
            jw = angular_velocity_jacobian(rot)
        return self.mass * jp.T @ jp + jw.T @ self.inertia @ jw
