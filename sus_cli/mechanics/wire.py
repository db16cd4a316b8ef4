"""A massless wire between two frame points: stretch, torsion about its chord, bending loss.

The wire acts between its two flexure points. At a clamp end the flexure point lies
a = √(E I / T) beyond the clamp point along the clamp direction (the shift is set by the
equilibrium from the tension); at a given flexure point the clamp is the static chord.
Bending adds only loss (see :meth:`Wire.bending_parts`): the flexure geometry already holds
the real bending stiffness √(T E I) θ.

Units: SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .elements import Term, frame_deps
from .jet import Jet, dot, norm, quotient, scalar, twist_vector
from .kinematics import Frame


@dataclass(eq=False)
class Wire(Term):
    """A massless wire between two frame points: stretch, torsion about its chord, bending loss.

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
    bending_ends: tuple = ()        # which ends bend (loss only): subset of (1, 2)
    bending_moments: tuple = (0.0, 0.0)  # second moments of area (I about the width axis, the other), m⁴
    width_axis: np.ndarray | None = None  # ribbons: width direction in frame1's axes
    fixed_stiffness: float | None = None          # N/m, as given (replaces E A / l0)
    fixed_torsion_stiffness: float | None = None  # N m/rad, as given (replaces the whole torsion term)
    neck_area: float = 0.0          # cross-section of the thick ends (necks), m²; 0: no necks
    neck_length: float = 0.0        # length of each neck, m
    neck_torsion_constant: float = 0.0  # m⁴
    clamp1: np.ndarray | None = None  # unit clamp direction in frame1 (None: 'point1' is a flexure point)
    clamp2: np.ndarray | None = None
    shift1: float = 0.0             # flexure point shift a = sqrt(E I / T) along the clamp, m
    shift2: float = 0.0
    density: float = 0.0            # kg/m³ of the wire's material; 0: massless (no violin modes)

    kind = "wire"

    def __post_init__(self):
        self.deps = frame_deps(self.frame1, self.frame2)

    def ends(self):
        """The two points the wire acts between (flexure points), in their frames."""
        p1 = self.point1 if self.clamp1 is None else self.point1 + self.shift1 * self.clamp1
        p2 = self.point2 if self.clamp2 is None else self.point2 + self.shift2 * self.clamp2
        return p1, p2

    def batch_numbers(self) -> tuple:
        """What the batched potential reads of the wire at each evaluation, in one call: the two
        ends (:meth:`ends`, m), k (N/m), l0 (m), κ0 (N·m/rad; 0 without torsion) and the tension
        term's dκ/dl (N/rad; 0 without torsion or for a given torsion stiffness): (p1, p2, k, l0, κ0, dκ/dl)."""
        p1, p2 = self.ends()
        k = self.stiffness
        kappa0 = self.torsion_stiffness if self.torsion else 0.0
        dkappa = (k * (self.polar_moment / self.area) / self.unstretched_length
                  if self.torsion and self.fixed_torsion_stiffness is None else 0.0)
        return p1, p2, k, self.unstretched_length, kappa0, dkappa

    @property
    def compliance(self) -> float:
        """l0/A, or (l0 − 2 l_n)/A + 2 l_n/A_n with necks (1/m): axial stiffness = E / compliance."""
        c = self.unstretched_length / self.area
        if self.neck_length:
            c += 2 * self.neck_length * (1 / self.neck_area - 1 / self.area)
        return c

    @property
    def stiffness(self) -> float:
        """Axial stiffness E A / l0 (necks in series if any), or as given; N/m."""
        if self.fixed_stiffness is not None:
            return self.fixed_stiffness
        return self.youngs_modulus / self.compliance

    @property
    def torsion_stiffness(self) -> float:
        """G J / l0 (necks in series if any), N·m/rad, without the tension term; or as given."""
        if self.fixed_torsion_stiffness is not None:
            return self.fixed_torsion_stiffness
        c = self.unstretched_length / self.torsion_constant
        if self.neck_length:
            c += 2 * self.neck_length * (1 / self.neck_torsion_constant - 1 / self.torsion_constant)
        return self.shear_modulus / c

    def owners(self):
        return (self.frame1, self.frame2)

    def _chord(self, ctx):
        key = ("chord", id(self))
        if key not in ctx.cache:  # energy, length and bending share one chord per evaluation
            p1, p2 = self.ends()
            d = self.frame2.point(ctx, p2) - self.frame1.point(ctx, p1)
            ctx.cache[key] = (d, norm(d))
        return ctx.cache[key]

    def _twist(self, ctx, d, length):
        key = ("twist", id(self))
        if key not in ctx.cache:  # energy and elastic parts share it
            r1, r2 = self.frame1.rotation(ctx), self.frame2.rotation(ctx)
            ctx.cache[key] = quotient(dot(d, twist_vector(r2, r1)), length)
        return ctx.cache[key]

    def energy(self, ctx):
        """½ k s² + ½ κ θ², s = l − l0, κ = κ0 + T J_p/(A l0) with T = k s; derivatives in closed form
        (the chain rule written out: the same exact values as the composed jets, in few array operations)."""
        d, length = self._chord(ctx)
        k, l0 = self.stiffness, self.unstretched_length
        s = scalar(length.val) - l0
        gl, hl = length.grad, length.hess
        val = 0.5 * k * s * s
        grad = (k * s) * gl
        hess = k * (np.outer(gl, gl) + s * hl)
        if self.torsion:
            theta = self._twist(ctx, d, length)
            th, gt, ht = scalar(theta.val), theta.grad, theta.hess
            kappa = self.torsion_stiffness
            dkappa = 0.0   # dκ/dl
            if self.fixed_torsion_stiffness is None:
                dkappa = k * (self.polar_moment / self.area) / l0
                kappa = kappa + dkappa * s
            val += 0.5 * kappa * th * th
            grad = grad + (0.5 * dkappa * th * th) * gl + (kappa * th) * gt
            cross = np.outer(gl, gt)
            hess = hess + ((0.5 * dkappa * th * th) * hl + (dkappa * th) * (cross + cross.T)
                           + kappa * (np.outer(gt, gt) + th * ht))
        return Jet(np.asarray(val), grad, hess)

    def elastic_parts(self, ctx):
        d, length = self._chord(ctx)
        gl = length.grad
        parts = [("stretch", self.stiffness * np.outer(gl, gl))]
        if self.torsion:
            gt = self._twist(ctx, d, length).grad
            parts.append(("torsion", self.torsion_stiffness * np.outer(gt, gt)))
        return parts

    def bending_parts(self, ctx, tension: float) -> list[tuple[str, np.ndarray]]:
        """Loss-only bending matrices B_b: the Hessian of ¼ √(T E I) θ² at each bending end.

        θ is the change of the angle between the chord and the clamp direction; the clamp
        is the given direction, or the static chord (fixed in the end's frame) at a given
        flexure point. The static bend's prestress is lossless and left out. For a ribbon
        each principal axis has its own √(T E I_k).
        """
        if not self.bending_ends or tension <= 0:
            return []
        d, length = self._chord(ctx)
        u_val = d.val / length.val
        u_grad = (d.grad - np.outer(u_val, length.grad)) / length.val   # ∇(d/l), first order only
        r1, r2 = self.frame1.rotation(ctx), self.frame2.rotation(ctx)
        return bending_blocks(self, tension, u_val, u_grad, {1: (r1.val, r1.grad, None), 2: (r2.val, r2.grad, None)})

    def length(self, ctx) -> float:
        return scalar(self._chord(ctx)[1].val)

    def length_gradient(self, ctx) -> tuple[float, np.ndarray]:
        """Chord length (m) and its gradient over ``deps``."""
        _, length = self._chord(ctx)
        return scalar(length.val), length.grad

    def tension(self, ctx) -> float:
        """T = k (l − l0), N."""
        return self.stiffness * (self.length(ctx) - self.unstretched_length)

    def flexure_shift(self, tension: float) -> float:
        """a = √(E I_min / T): how far beyond a clamp the wire's flexure point lies, m."""
        return scalar(np.sqrt(self.youngs_modulus * min(self.bending_moments, key=np.real) / tension))

    @property
    def clamp_shift(self) -> float:
        """Sum of the flexure shifts at the clamped ends (m): loaded length between clamps = chord + this."""
        return (self.shift1 if self.clamp1 is not None else 0.0) + (self.shift2 if self.clamp2 is not None else 0.0)


def bending_blocks(wire: Wire, tension: float, u_val: np.ndarray, u_grad: np.ndarray, rotations: dict
                   ) -> list[tuple[str, np.ndarray]]:
    """The loss-only bending matrices of :meth:`Wire.bending_parts` from the chord direction u
    (and its gradient ∇u, 3 × n) and the end frames' rotations: ``rotations[end]`` is
    (R, ∇R (3, 3, n), C) with the end frame's orientation R·C, C a constant rotation (None: the
    identity). Shared by the term-by-term and the batched evaluation."""
    r1, _, const1 = rotations[1]
    width_axis = wire.width_axis if wire.width_axis is not None else np.array([1.0, 0, 0])
    width = r1 @ (width_axis if const1 is None else const1 @ width_axis)
    out = []
    for end in wire.bending_ends:
        rot, rot_grad, const = rotations[end]
        clamp = wire.clamp1 if end == 1 else wire.clamp2
        if clamp is None:
            clamp = rot.T @ u_val  # the static chord, fixed in the end's frame
        elif const is not None:
            clamp = const @ clamp
        c0 = rot @ clamp
        c_grad = np.einsum("ijn,j->in", rot_grad, clamp)
        e1 = width - (width @ c0) * c0
        if np.linalg.norm(e1) < 1e-9:  # width axis along the wire: any perpendicular will do
            e1 = _cross(c0, np.array([0.0, 1.0, 0.0] if abs(c0[1]) < 0.9 else [1.0, 0, 0]))
        e1 = e1 / np.linalg.norm(e1)
        e2 = _cross(c0, e1)
        mat = np.zeros((u_grad.shape[-1],) * 2)
        for axis, moment in zip((e1, e2), wire.bending_moments):
            # axis · ∇(c × u), c × u the rotation vector of the chord relative to the clamp,
            # by the triple product: (u × axis)·∇c + (axis × c)·∇u
            j = _cross(u_val, axis) @ c_grad + _cross(axis, c0) @ u_grad
            mat += 0.5 * np.sqrt(tension * wire.youngs_modulus * moment) * np.outer(j, j)
        out.append((f"bending {'upper' if end == 1 else 'lower'}", mat))
    return out


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors (numpy's cross costs more than this for one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
