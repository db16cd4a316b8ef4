"""Energy terms of a suspension: gravity, wires, springs, dampers.

Each term is written once, as a function of the frames it connects, with jets
(:mod:`sus_cli.jet`), so its gradient and Hessian are exact. Each term also
reports its *elastic parts*: the Hessian of the material stiffness alone
(``k ∇l ∇lᵀ`` for a wire's stretch, ``(GJ/l0) ∇θ ∇θᵀ`` for its torsion,
``JΔᵀ K JΔ`` for a spring). These carry the loss of their element; the rest of
the Hessian (gravity, tension or preload times the curvature of the geometry)
is lossless. This is the seeds' "recompute with the tension zeroed" split, done
analytically.

Units: SI. Energies in J, lengths in m, forces in N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .jet import Jet, sqrt, stack
from .kinematics import Context, Frame, euler_angles


def _deps(*frames: Frame) -> tuple[int, ...]:
    out: list[int] = []
    for f in frames:
        for g in f.deps:
            if g not in out:
                out.append(g)
    return tuple(out)


class Term:
    """A potential-energy term depending on a few coordinates."""

    name: str
    kind: str
    deps: tuple[int, ...]

    def energy(self, ctx: Context) -> Jet:
        raise NotImplementedError

    def elastic_parts(self, ctx: Context) -> list[tuple[str, np.ndarray]]:
        """(part name, local Hessian) of each lossy material stiffness in this term."""
        return []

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
        self.deps = _deps(self.frame)

    def energy(self, ctx):
        origin, _ = self.frame.pose(ctx)
        return (origin @ (-self.mass * self.g_vector))


@dataclass(eq=False)
class WireStretch(Term):
    """A massless wire between two frame points: stretch, and torsion about its chord.

    stretch: ½ k (l − l0)², k = E A / l0, l = |p2 − p1|, tension T = k (l − l0).
    torsion: ½ (G J + T J_p / A) / l0 · Δθ², Δθ = u · vee(skew(R2 R1ᵀ)), the relative
    twist of the end frames about the wire direction u (zero in the nominal pose).
    """

    name: str
    frame1: Frame
    point1: np.ndarray
    frame2: Frame
    point2: np.ndarray
    youngs_modulus: float       # Pa
    area: float                 # m²
    unstretched_length: float   # m
    shear_modulus: float = 0.0  # Pa
    torsion_constant: float = 0.0   # J, m⁴
    polar_moment: float = 0.0       # J_p, m⁴
    torsion: bool = True

    kind = "wire"

    def __post_init__(self):
        self.deps = _deps(self.frame1, self.frame2)

    @property
    def stiffness(self) -> float:
        """Axial stiffness E A / l0, N/m."""
        return self.youngs_modulus * self.area / self.unstretched_length

    def owners(self):
        return (self.frame1, self.frame2)

    def _chord(self, ctx):
        d = self.frame2.point(ctx, self.point2) - self.frame1.point(ctx, self.point1)
        return d, sqrt(d @ d)

    def _twist(self, ctx, d, length):
        _, r1 = self.frame1.pose(ctx)
        _, r2 = self.frame2.pose(ctx)
        q = r2 @ r1.T
        v = stack([q[2, 1] - q[1, 2], q[0, 2] - q[2, 0], q[1, 0] - q[0, 1]], ctx.n) * 0.5
        return (d @ v) / length

    def energy(self, ctx):
        d, length = self._chord(ctx)
        k, l0 = self.stiffness, self.unstretched_length
        stretch = length - l0
        e = stretch * stretch * (0.5 * k)
        if self.torsion:
            theta = self._twist(ctx, d, length)
            tension = stretch * k
            kappa = (tension * (self.polar_moment / self.area) + self.shear_modulus * self.torsion_constant) / l0
            e = e + kappa * theta * theta * 0.5
        return e

    def elastic_parts(self, ctx):
        d, length = self._chord(ctx)
        gl = length.grad
        parts = [("stretch", self.stiffness * np.outer(gl, gl))]
        if self.torsion:
            gt = self._twist(ctx, d, length).grad
            kt = self.shear_modulus * self.torsion_constant / self.unstretched_length
            parts.append(("torsion", kt * np.outer(gt, gt)))
        return parts

    def length(self, ctx) -> float:
        return float(self._chord(ctx)[1].val)

    def length_gradient(self, ctx) -> tuple[float, np.ndarray]:
        """Chord length (m) and its gradient over ``deps``."""
        _, length = self._chord(ctx)
        return float(length.val), length.grad

    def tension(self, ctx) -> float:
        return self.stiffness * (self.length(ctx) - self.unstretched_length)


def relative_pose(frame_a: Frame, frame_b: Frame, ctx: Context) -> Jet:
    """6-vector Δ = (R_Aᵀ(p_B − p_A), yaw, pitch, roll of R_Aᵀ R_B): the pose of B in A."""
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

    kind = "spring"

    def __post_init__(self):
        self.deps = _deps(self.frame_a, self.frame_b)

    def owners(self):
        return (self.frame_a, self.frame_b)

    def energy(self, ctx):
        delta = relative_pose(self.frame_a, self.frame_b, ctx)
        return (delta @ (self.stiffness_matrix @ delta)) * 0.5 - delta @ self.preload

    def elastic_parts(self, ctx):
        jac = relative_pose(self.frame_a, self.frame_b, ctx).grad
        return [("elastic", jac.T @ self.stiffness_matrix @ jac)]


@dataclass(eq=False)
class Damper:
    """A viscous damper between two frames: dissipation function ½ Δ̇ᵀ G Δ̇ (N·s/m, N·m·s/rad)."""

    name: str
    frame_a: Frame
    frame_b: Frame
    damping_matrix: np.ndarray  # 6×6, internal slot order

    kind = "damper"

    def __post_init__(self):
        self.deps = _deps(self.frame_a, self.frame_b)

    def local_matrix(self, ctx) -> np.ndarray:
        jac = relative_pose(self.frame_a, self.frame_b, ctx).grad
        return jac.T @ self.damping_matrix @ jac


@dataclass(eq=False)
class Inertia:
    """A massive frame: kinetic energy ½ m |ṗ|² + ½ Ωᵀ I Ω (I about the COM, body axes)."""

    name: str
    frame: Frame
    mass: float            # kg
    inertia: np.ndarray    # 3×3, kg·m², internal axes

    def __post_init__(self):
        self.deps = _deps(self.frame)

    def local_matrix(self, ctx) -> np.ndarray:
        from .kinematics import angular_velocity_jacobian

        origin, rot = self.frame.pose(ctx)
        jp = origin.grad
        jw = angular_velocity_jacobian(rot)
        return self.mass * jp.T @ jp + jw.T @ self.inertia @ jw
