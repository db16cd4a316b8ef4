"""The exact dynamic stiffness of a wire with mass: violin, longitudinal and torsion waves.

A wire between two clamps is a chain of uniform segments (a tapered fibre: neck, thin
part, neck), each a tensioned Euler–Bernoulli beam for transverse motion,

    EI w'''' − T w'' − μ ω² w = 0          (μ: mass per loaded length, kg/m)

a rod for longitudinal motion (E A u'' + ρ A ω² u = 0 along the unstretched length) and a
torsion rod ((G J + T J_p/A) ψ'' + ρ J_p ω² ψ = 0). For each, the dynamic stiffness is the
matrix K(ω) that maps the displacements (and slopes) held at the two ends to the forces
(and moments) that hold them there; its quadratic form is the stationary value of
∫ (potential − ω² kinetic) over the wire, so it is real and symmetric for real moduli and
reduces at ω = 0 to the static (massless) stiffness.

Transverse solutions are cosh sξ, sinh sξ, cos kξ and sin(kξ)/k about the segment's middle with
s² = (T + √(T² + 4 EI μ ω²))/(2 EI) and k² = (−T + √(T² + 4 EI μ ω²))/(2 EI): scaled by
cosh(sℓ/2) they keep every entry finite for any ℓ s (a steel wire has ℓ/a ≈ 100–300), and
sin(kξ)/k makes ω = 0 the exact static beam (1, ξ and the two boundary layers).

Losses: each part's modulus X_j (E I for bending, E A for stretch, G J for torsion) carries
its loss angle as X_j (1 + i φ_j). To first order in φ (the small-loss model used for every
other element), Im K = Σ_j φ_j D_j with D_j = X_j ∂K/∂X_j, computed exactly by a complex
step. D_j is the Hessian of twice the energy stored in part j (for the bending part:
∫ E I w''² over the wire), so it is positive semidefinite at every frequency.

Units: SI (m, kg, N, rad, s); frequencies ω in rad/s here, Hz at every interface above.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STEP = 1e-30   # complex step (relative): X (1 + i·STEP) gives X ∂K/∂X to rounding
MAX_GRID = 4000  # samples of the determinant per wave type and plane when bracketing a wire's modes


@dataclass(frozen=True)
class Segment:
    """One uniform piece of a wire.

    length: loaded length (transverse waves), m; material_length: unstretched length (rod and
    torsion waves, which the static wire also measures along its unstretched length), m.
    """

    length: float
    material_length: float
    mass_per_length: float       # μ, kg per loaded length (ρ A l0 / L: mass is conserved)
    mass_per_material_length: float  # ρ A, kg/m (rod)
    bending: tuple               # (E I₁, E I₂), N·m²: about the width axis, about the other
    axial: float                 # E A, N
    shear: float                 # G J, N·m²
    polar_inertia: float         # ρ J_p, kg·m (torsion inertia per unstretched length)
    tension_torsion: float       # T J_p / A, N·m² (the tension's torsion stiffness)


@dataclass(frozen=True)
class Beam:
    """A wire as a chain of segments under tension T (N), clamped at both ends."""

    segments: tuple
    tension: float

    @property
    def length(self) -> float:
        """Loaded length between the clamps, m."""
        return sum(s.length for s in self.segments)

    @property
    def mass(self) -> float:
        """kg."""
        return sum(s.mass_per_length * s.length for s in self.segments)


def uniform_beam(length: float, tension: float, density: float, area: float, youngs: float,
                 moments=(0.0, 0.0), shear_modulus: float = 0.0, torsion_constant: float = 0.0,
                 polar_moment: float = 0.0, strain: float = 0.0) -> Beam:
    """A uniform wire of loaded length ``length`` (m); ``strain`` T/(E A) sets its unstretched length."""
    l0 = length / (1 + strain)
    return Beam((Segment(length, l0, density * area * l0 / length, density * area,
                         (youngs * moments[0], youngs * moments[1]), youngs * area,
                         shear_modulus * torsion_constant, density * polar_moment,
                         tension * polar_moment / area if area else 0.0),), tension)


# -- one segment ---------------------------------------------------------------------------

def _sinc(x):
    """sin(x)/x, also for complex x (the complex step), 1 at 0."""
    x = np.asarray(x)
    small = np.abs(x) < 1e-4
    safe = np.where(small, 1.0, x)
    return np.where(small, 1 - x * x / 6 + x**4 / 120, np.sin(safe) / safe)


def transverse_segment(w: np.ndarray, ell, mu, ei, tension) -> np.ndarray:
    """(F, 4, 4) dynamic stiffness of one tensioned beam segment over (w₁, w₁', w₂, w₂').

    The generalised forces conjugate to them are (EI w''' − T w', −EI w'', −EI w''' + T w',
    EI w'') at x = 0 and ℓ. ``ei`` may be complex (the complex step); ``w`` in rad/s. The
    numbers may be arrays (beams, 1) against ``w`` (F,): then (beams, F, 4, 4).

    In closed form, by the segment's mirror symmetry about its middle: an even motion
    (w₁ = w₂, w₁' = −w₂') is A cosh(sξ)/cosh(sh) + B cos kξ and an odd one A sinh(sξ)/cosh(sh)
    + B sin(kξ)/k (ξ from the middle, h = ℓ/2), each a 2 × 2 map from end 2's (w, w') to its
    (force, moment); tanh(sh) keeps every entry finite for any ℓ s, sin(kh)/k makes ω = 0 the
    static beam. (EI s² − T = EI k² and EI k² + T = EI s² simplify the forces.)
    """
    w = np.asarray(w)
    root = np.sqrt(tension**2 + 4 * ei * mu * w**2 + 0j)
    s = np.sqrt((tension + root) / (2 * ei))
    k = np.sqrt(2 * mu * w**2 / (root + tension))   # = √((root − T)/(2EI)) without its cancellation
    h = np.asarray(ell) / 2
    sn = h * _sinc(k * h)               # sin(kh)/k
    out = _even_odd(np.tanh(s * h), np.cos(k * h), sn, k * k, s * s, s, ei)
    return np.stack([np.stack(row, -1) for row in out], -2)


def transverse_segment_and_derivative(w: np.ndarray, ell, mu, ei, tension):
    """(K, D): :func:`transverse_segment` for real EI, in real arithmetic, and D = EI ∂K/∂EI exactly
    (the bending part's loss derivative), by forward differentiation of the same closed form.

    With δ = EI ∂/∂EI: δ√(T² + 4EIμω²) = 2EIμω²/√(…), δ(s²) = δroot/(2EI) − s², δk/k =
    −δroot/(2(root + T)) (finite at ω = 0, where everything's δ but the factor EI vanishes).
    """
    w = np.asarray(w, dtype=float)
    quad = 4 * ei * mu * w**2
    root = np.sqrt(tension**2 + quad)
    d_root = quad / (2 * root)
    s2 = (tension + root) / (2 * ei)
    s = np.sqrt(s2)
    k2 = 2 * mu * w**2 / (root + tension)
    k = np.sqrt(k2)
    relative_k = -d_root / (2 * (root + tension))   # δk / k
    h = np.asarray(ell, dtype=float) / 2
    d_s2 = d_root / (2 * ei) - s2
    d_s = d_s2 / (2 * s)
    t = np.tanh(s * h)
    c = np.cos(k * h)
    sn = h * _sinc(k * h).real
    ksin = k2 * sn
    dual_t = Dual(t, (1 - t * t) * h * d_s)
    dual_c = Dual(c, -h * ksin * relative_k)
    dual_sn = Dual(sn, (h * c - sn) * relative_k)
    dual_k2 = Dual(k2, 2 * k2 * relative_k)
    out = _even_odd(dual_t, dual_c, dual_sn, dual_k2, Dual(s2, d_s2), Dual(s, d_s),
                    Dual(ei * np.ones_like(s), ei * np.ones_like(s)))
    value = np.stack([np.stack([x.value for x in row], -1) for row in out], -2)
    derivative = np.stack([np.stack([x.derivative for x in row], -1) for row in out], -2)
    return value, derivative


def _even_odd(t, c, sn, k2, s2, s, ei):
    """The 4 × 4 rows of the segment's dynamic stiffness from tanh(sh), cos(kh), sin(kh)/k, k², s², s and
    EI (arrays, or :class:`Dual` numbers: only + − × ÷ are used). See :func:`transverse_segment`."""
    st = s * t
    ksin = k2 * sn                      # k sin kh
    # even, at ξ = h: (w, w') = D (A, B) with D = [[1, c], [s t, −k sin]],
    # (F₂, M₂) = EI [[−s t k², −k sin s²], [s², −k² c]] (A, B); the map is their product with D⁻¹
    det = ei / (-ksin - st * c)
    e11 = (st * k2 * ksin + ksin * s2 * st) * det
    e12 = (st * k2 * c - ksin * s2) * det
    e21 = (-s2 * ksin + k2 * c * st) * det
    e22 = (-s2 * c - k2 * c) * det
    # odd: D = [[t, sin/k], [s, c]], (F₂, M₂) = EI [[−s k², c s²], [s² t, −k sin]] (A, B)
    det = ei / (t * c - s * sn)
    o11 = (-s * k2 * c - c * s2 * s) * det
    o12 = (s * k2 * sn + c * s2 * t) * det
    o21 = (s2 * t * c + ksin * s) * det
    o22 = (-s2 * t * sn - ksin * t) * det
    # rows (F₁, M₁, F₂, M₂): even a = (w₁ + w₂)/2, b = (w₂' − w₁')/2; odd a = (w₂ − w₁)/2, b = (w₁' + w₂')/2
    rows = [[e11 + o11, -(e12 + o12), e11 - o11, e12 - o12],
            [-(e21 + o21), e22 + o22, o21 - e21, o22 - e22],
            [e11 - o11, o12 - e12, e11 + o11, e12 + o12],
            [e21 - o21, o22 - e22, e21 + o21, e22 + o22]]
    return [[0.5 * x for x in row] for row in rows]


class Dual:
    """A number with its derivative (forward mode, first order): value + ε derivative, arrays."""

    __slots__ = ("value", "derivative")

    def __init__(self, value, derivative):
        self.value, self.derivative = value, derivative

    def __add__(self, other):
        if isinstance(other, Dual):
            return Dual(self.value + other.value, self.derivative + other.derivative)
        return Dual(self.value + other, self.derivative)

    __radd__ = __add__

    def __sub__(self, other):
        if isinstance(other, Dual):
            return Dual(self.value - other.value, self.derivative - other.derivative)
        return Dual(self.value - other, self.derivative)

    def __neg__(self):
        return Dual(-self.value, -self.derivative)

    def __mul__(self, other):
        if isinstance(other, Dual):
            return Dual(self.value * other.value, self.derivative * other.value + self.value * other.derivative)
        return Dual(self.value * other, self.derivative * other)

    __rmul__ = __mul__

    def __truediv__(self, other):
        if isinstance(other, Dual):
            value = self.value / other.value
            return Dual(value, (self.derivative - value * other.derivative) / other.value)
        return Dual(self.value / other, self.derivative / other)


def rod_segment(w: np.ndarray, ell: float, inertia: float, stiffness) -> np.ndarray:
    """(F, 2, 2) dynamic stiffness of a uniform rod (or torsion rod) over its two end displacements.

    ``stiffness``: E A (or G J + T J_p/A), ``inertia``: ρ A (or ρ J_p) per length ``ell``.
    """
    if not stiffness:   # no such wave (torsion switched off): no stiffness and, with it, no mass
        return np.zeros(np.shape(w) + (2, 2), dtype=np.result_type(stiffness, float))
    kl = np.asarray(w) * np.sqrt(inertia / stiffness + 0j) * ell
    sinc = _sinc(kl)
    k11 = stiffness / ell * np.cos(kl) / sinc
    k12 = -stiffness / ell / sinc
    return np.stack([np.stack([k11, k12], -1), np.stack([k12, k11], -1)], -2)


# -- chains of segments ----------------------------------------------------------------------

def _chain(blocks: list, dofs: int) -> np.ndarray:
    """Assemble segment matrices (F, 2d, 2d) in a chain and condense the inner nodes exactly."""
    if len(blocks) == 1:
        return blocks[0]
    nodes = len(blocks) + 1
    lead = blocks[0].shape[:-2]   # (F,) or (beams, F)
    big = np.zeros(lead + (nodes * dofs, nodes * dofs), dtype=np.result_type(*blocks))
    for k, b in enumerate(blocks):
        big[..., k * dofs:(k + 2) * dofs, k * dofs:(k + 2) * dofs] += b
    ends = np.r_[np.arange(dofs), np.arange((nodes - 1) * dofs, nodes * dofs)]
    inner = np.arange(dofs, (nodes - 1) * dofs)
    a_ee = big[..., ends, :][..., ends]
    a_ei = big[..., ends, :][..., inner]
    a_ii = big[..., inner, :][..., inner]
    return a_ee - a_ei @ np.linalg.solve(a_ii, np.swapaxes(a_ei, -1, -2))


def transverse(beam: Beam, w, plane: int, bending_scale=1.0) -> np.ndarray:
    """(F, 4, 4) transverse dynamic stiffness of the whole wire in one bending plane (0: E I₁, 1: E I₂)."""
    w = np.atleast_1d(np.asarray(w, dtype=float))
    return _chain([transverse_segment(w, s.length, s.mass_per_length, s.bending[plane] * bending_scale,
                                      beam.tension) for s in beam.segments], 2)


def longitudinal(beam: Beam, w, axial_scale=1.0) -> np.ndarray:
    """(F, 2, 2) longitudinal (rod) dynamic stiffness of the whole wire."""
    w = np.atleast_1d(np.asarray(w, dtype=float))
    return _chain([rod_segment(w, s.material_length, s.mass_per_material_length, s.axial * axial_scale)
                   for s in beam.segments], 1)


def torsional(beam: Beam, w, shear_scale=1.0) -> np.ndarray:
    """(F, 2, 2) torsional dynamic stiffness of the whole wire (G J + T J_p/A per segment)."""
    w = np.atleast_1d(np.asarray(w, dtype=float))
    return _chain([rod_segment(w, s.material_length, s.polar_inertia, s.shear * shear_scale + s.tension_torsion)
                   for s in beam.segments], 1)


# -- the 12 × 12 matrix over the two clamps --------------------------------------------------
# Local end coordinates, per end: (w_b, θ_b, w_a, θ_a, u, ψ) with (e₁, e₂, u) right-handed,
# u along the wire from end 1 to end 2: w_b = e₁·δp, θ_b = e₂·δφ (bending about e₂, E I₂);
# w_a = e₂·δp, θ_a = −e₁·δφ (bending about e₁, the width axis, E I₁); u = u·δp; ψ = u·δφ.
TRANSVERSE_B = [0, 1, 6, 7]
TRANSVERSE_A = [2, 3, 8, 9]
AXIAL = [4, 10]
TWIST = [5, 11]

PARTS = ("bending", "stretch", "torsion")


def local_stiffness(beam: Beam, w, scales=None) -> np.ndarray:
    """(F, 12, 12) dynamic stiffness over the two clamps' local coordinates (see above).

    ``scales`` maps a part ("bending", "stretch", "torsion") to a factor on its modulus.
    """
    scales = scales or {}
    bend = scales.get("bending", 1.0)
    parts = [(TRANSVERSE_A, transverse(beam, w, 0, bend)), (TRANSVERSE_B, transverse(beam, w, 1, bend)),
             (AXIAL, longitudinal(beam, w, scales.get("stretch", 1.0))),
             (TWIST, torsional(beam, w, scales.get("torsion", 1.0)))]
    out = np.zeros((parts[0][1].shape[0], 12, 12), dtype=np.result_type(*[p[1] for p in parts]))
    for idx, mat in parts:
        out[:, np.array(idx)[:, None], np.array(idx)[None, :]] = mat
    return out


def _flat(idx) -> np.ndarray:
    return (np.array(idx)[:, None] * 12 + np.array(idx)[None, :]).ravel()


# The 40 entries of the 12 × 12 matrix a wire can have (flat indices a·12 + b), and the part whose
# modulus each belongs to: the four wave types do not couple, so K and every D_j live on them.
ENTRIES = np.r_[_flat(TRANSVERSE_A), _flat(TRANSVERSE_B), _flat(AXIAL), _flat(TWIST)]
ENTRY_PART = np.array(["bending"] * 32 + ["stretch"] * 4 + ["torsion"] * 4)


def loss_derivatives(beam: Beam, w) -> dict:
    """{part: (F, 12, 12) D_j = X_j ∂K/∂X_j}, by a complex step on the part's modulus."""
    return stiffness_and_derivatives(beam, w)[1]


def stiffness_and_derivatives(beam: Beam, w):
    """(K (F, 12, 12) real, {part: D_j}) in one complex-step evaluation per wave type: the real
    part of K(X_j (1 + i h)) is K to O(h²), its imaginary part h D_j."""
    k_entries, d_entries = entry_stiffness_and_derivatives([beam], w)
    f = k_entries.shape[1]
    K = np.zeros((f, 144))
    K[:, ENTRIES] = k_entries[0]
    derivs = {}
    for part in PARTS:
        D = np.zeros((f, 144))
        mine = ENTRY_PART == part
        D[:, ENTRIES[mine]] = d_entries[0][:, mine]
        derivs[part] = D.reshape(f, 12, 12)
    return K.reshape(f, 12, 12), derivs


def entry_stiffness_and_derivatives(beams: list, w):
    """(K, D), each (beams, F, 40) real over :data:`ENTRIES`: the beams' dynamic stiffness and
    D = Σ_j D_j (each entry belongs to one part, :data:`ENTRY_PART`), in real arithmetic with the
    exact derivatives D_j = X_j ∂K/∂X_j of the closed forms (:func:`transverse_segment_and_derivative`,
    :func:`rod_segments_and_derivative`, :func:`chain_and_derivative`; the complex step of
    :func:`stiffness_and_derivatives` gives the same to rounding, and is how the tests check them).
    Beams with the same number of segments are computed together, so that a model's few distinct
    wires cost one evaluation.
    """
    w = np.atleast_1d(np.asarray(w, dtype=float))
    stiffness = np.empty((len(beams), w.size, ENTRIES.size))
    derivative = np.empty((len(beams), w.size, ENTRIES.size))
    by_count: dict = {}
    for b, beam in enumerate(beams):
        by_count.setdefault(len(beam.segments), []).append(b)
    for count, members in by_count.items():
        chain = [beams[b] for b in members]

        def column(values):   # one number per beam: (beams, 1), broadcast against ω
            return np.array(values, dtype=float)[:, None]

        tension = column([beam.tension for beam in chain])
        round_sections = all(s.bending[0] == s.bending[1] for beam in chain for s in beam.segments)
        planes = []
        for plane in (0,) if round_sections else (0, 1):   # a round wire: one plane twice
            planes.append(chain_and_derivative([transverse_segment_and_derivative(
                w, column([beam.segments[k].length for beam in chain]),
                column([beam.segments[k].mass_per_length for beam in chain]),
                column([beam.segments[k].bending[plane] for beam in chain]), tension) for k in range(count)], 2))
        axial = chain_and_derivative([rod_segments_and_derivative(
            w, [beam.segments[k].material_length for beam in chain],
            [beam.segments[k].mass_per_material_length for beam in chain],
            [beam.segments[k].axial for beam in chain], [beam.segments[k].axial for beam in chain])
            for k in range(count)], 1)
        twist = chain_and_derivative([rod_segments_and_derivative(
            w, [beam.segments[k].material_length for beam in chain], [beam.segments[k].polar_inertia for beam in chain],
            [beam.segments[k].shear + beam.segments[k].tension_torsion for beam in chain],
            [beam.segments[k].shear for beam in chain]) for k in range(count)], 1)
        at = slice(members[0], members[-1] + 1) if members == list(range(members[0], members[-1] + 1)) else members
        for (block, d_block), columns in ((planes[0], slice(0, 16)), (planes[-1], slice(16, 32)),
                                          (axial, slice(32, 36)), (twist, slice(36, 40))):
            stiffness[at, :, columns] = block.reshape(len(chain), w.size, -1)
            derivative[at, :, columns] = d_block.reshape(len(chain), w.size, -1)
    return stiffness, derivative


def rod_segments_and_derivative(w, ells, inertias, stiffnesses, lossy):
    """(K, D), each (beams, F, 2, 2): one rod segment of each beam (:func:`rod_segment`), real, and
    D = X_lossy ∂K/∂X_lossy for the lossy part X_lossy of its stiffness X (E A; G J of G J + T J_p/A).

    With x = ω ℓ √(ρ/X): X ∂x/∂X = −x/2, so X ∂(X cos x / sinc x)/∂X and X ∂(X / sinc x)/∂X follow in
    closed form (x sinc'(x) = cos x − sinc x, finite at x = 0).
    """
    ell = np.array(ells, dtype=float)[:, None]
    inertia = np.array(inertias, dtype=float)[:, None]
    stiffness = np.array(stiffnesses, dtype=float)[:, None]
    share = np.array(lossy, dtype=float)[:, None]
    waves = stiffness != 0          # no such wave (torsion switched off): no stiffness and no mass
    stiffness = np.where(waves, stiffness, 1.0)
    share = np.where(waves, share / stiffness, 0.0)
    x = np.asarray(w) * np.sqrt(inertia / stiffness) * ell
    sinc, cos = _sinc(x), np.cos(x)
    scale = np.where(waves, stiffness / ell, 0.0)
    d_cos = 0.5 * x * np.sin(x)                # X ∂cos x/∂X
    d_sinc = -0.5 * (cos - sinc)               # X ∂sinc x/∂X
    k11, k12 = scale * cos / sinc, -scale / sinc
    d11 = share * (k11 + scale * (d_cos * sinc - cos * d_sinc) / sinc**2)
    d12 = share * (k12 + scale * d_sinc / sinc**2)
    out = np.empty((2,) + k11.shape + (2, 2))
    for n, (diagonal, off) in enumerate(((k11, k12), (d11, d12))):
        out[n, ..., 0, 0] = out[n, ..., 1, 1] = diagonal
        out[n, ..., 0, 1] = out[n, ..., 1, 0] = off
    return out[0], out[1]


def chain_and_derivative(blocks: list, dofs: int):
    """:func:`_chain` of segment matrices given with their derivatives [(K, D)]: (S, δS) with
    δS = δA_ee − δA_ei Y − Yᵀ δA_ie + Yᵀ δA_ii Y, Y = A_ii⁻¹ A_ie (A symmetric)."""
    if len(blocks) == 1:
        return blocks[0]
    nodes = len(blocks) + 1
    lead = blocks[0][0].shape[:-2]
    big = np.zeros((2,) + lead + (nodes * dofs, nodes * dofs))
    for k, (b, d) in enumerate(blocks):
        big[0, ..., k * dofs:(k + 2) * dofs, k * dofs:(k + 2) * dofs] += b
        big[1, ..., k * dofs:(k + 2) * dofs, k * dofs:(k + 2) * dofs] += d
    ends = np.r_[np.arange(dofs), np.arange((nodes - 1) * dofs, nodes * dofs)]
    inner = np.arange(dofs, (nodes - 1) * dofs)
    a_ee, d_ee = big[..., ends, :][..., ends]
    a_ei, d_ei = big[..., ends, :][..., inner]
    a_ii, d_ii = big[..., inner, :][..., inner]
    y = np.linalg.solve(a_ii, np.swapaxes(a_ei, -1, -2))     # A_ii⁻¹ A_ie
    yt = np.swapaxes(y, -1, -2)
    return a_ee - a_ei @ y, d_ee - d_ei @ y - yt @ np.swapaxes(d_ei, -1, -2) + yt @ d_ii @ y


def beam_key(beam: Beam) -> tuple:
    """The beam's numbers to 9 significant digits: mirrored copies whose tensions differ only by
    rounding share one computation."""
    values = [beam.tension] + [v for s in beam.segments for v in
                               (s.length, s.material_length, s.mass_per_length, s.mass_per_material_length,
                                *s.bending, s.axial, s.shear, s.polar_inertia, s.tension_torsion)]
    return tuple(float(f"{v:.9g}") for v in values)


# -- modes of the wire with its ends held ------------------------------------------------------

def _transverse_system(beam: Beam, w, plane: int, scale=1.0) -> np.ndarray:
    """Boundary and continuity equations (4n × 4n) of the clamped–clamped chain; singular at a mode."""
    n = len(beam.segments)
    w = complex(w)
    parts = []
    for seg in beam.segments:
        ei = seg.bending[plane] * scale
        root = np.sqrt(beam.tension**2 + 4 * ei * seg.mass_per_length * w**2 + 0j)
        s = np.sqrt((beam.tension + root) / (2 * ei))
        k = np.sqrt(2 * seg.mass_per_length * w**2 / (root + beam.tension))   # (root − T)/(2EI), no cancellation
        e = np.exp(-s * seg.length)
        c, sn = np.cos(k * seg.length), seg.length * _sinc(k * seg.length)
        ksin = k * k * sn
        at0 = np.array([[1, e, 1, 0], [-s, s * e, 0, 1], [s**2, s**2 * e, -k**2, 0],
                        [-s**3, s**3 * e, 0, -k**2]])
        at1 = np.array([[e, 1, c, sn], [-s * e, s, -ksin, c], [s**2 * e, s**2, -k**2 * c, -ksin],
                        [-s**3 * e, s**3, k**2 * ksin, -k**2 * c]])
        weights = np.array([1, 1, ei, ei])[:, None]   # continuity of w, w', EI w'', EI w''' (T w' is continuous)
        parts.append((at0 * weights, at1 * weights))
    mat = np.zeros((4 * n, 4 * n), dtype=complex)
    mat[0:2, 0:4] = parts[0][0][:2]
    for j in range(n - 1):
        r = 2 + 4 * j
        mat[r:r + 4, 4 * j:4 * j + 4] = parts[j][1]
        mat[r:r + 4, 4 * j + 4:4 * j + 8] = -parts[j + 1][0]
    mat[4 * n - 2:, 4 * n - 4:] = parts[-1][1][:2]
    return mat


def _rod_system(beam: Beam, w, inertia, stiffness) -> np.ndarray:
    """Fixed–fixed equations (2n × 2n) of a chain of rods; singular at a mode."""
    n = len(beam.segments)
    mat = np.zeros((2 * n, 2 * n), dtype=complex)
    blocks = []
    for j, seg in enumerate(beam.segments):
        ell = seg.material_length
        k = complex(w) * np.sqrt(inertia[j] / stiffness[j] + 0j)
        blocks.append((np.array([[1, 0], [0, stiffness[j]]]),
                       np.array([[np.cos(k * ell), ell * _sinc(k * ell)],
                                 [-stiffness[j] * k * np.sin(k * ell), stiffness[j] * np.cos(k * ell)]])))
    mat[0, 0:2] = blocks[0][0][0]
    for j in range(n - 1):
        mat[1 + 2 * j:3 + 2 * j, 2 * j:2 * j + 2] = blocks[j][1]
        mat[1 + 2 * j:3 + 2 * j, 2 * j + 2:2 * j + 4] = -blocks[j + 1][0]
    mat[2 * n - 1, 2 * n - 2:] = blocks[-1][1][0]
    return mat


def _scaled_det(mat: np.ndarray):
    """det of the matrix with each row scaled to unit maximum (same roots, no overflow)."""
    scale = np.max(np.abs(mat), axis=1)
    return np.linalg.det(mat / np.where(scale > 0, scale, 1.0)[:, None])


@dataclass
class WireMode:
    """One mode of a wire with both clamps held: frequency (Hz), number, kind, fraction of each part's energy."""

    kind: str          # "violin" (transverse), "longitudinal", "torsion"
    number: int        # n = 1, 2, ...
    plane: int | None  # transverse: 0 (bending about the width axis e₁), 1 (about e₂)
    frequency: float   # Hz
    fractions: dict    # part -> ∂ ln ω² / ∂ ln X_j = the part's share of the stored energy


def _system(beam: Beam, kind: str, plane, scales=None):
    scales = scales or {}
    if kind == "violin":
        return lambda w: _transverse_system(beam, w, plane, scales.get("bending", 1.0))
    if kind == "longitudinal":
        return lambda w: _rod_system(beam, w, [s.mass_per_material_length for s in beam.segments],
                                     [s.axial * scales.get("stretch", 1.0) for s in beam.segments])
    return lambda w: _rod_system(beam, w, [s.polar_inertia for s in beam.segments],
                                 [s.shear * scales.get("torsion", 1.0) + s.tension_torsion for s in beam.segments])


def wire_modes(beam: Beam, fmax: float, kinds=("violin", "longitudinal", "torsion")) -> list[WireMode]:
    """The modes of a wire with both clamps held, up to ``fmax`` (Hz), from the roots of the
    determinant of its boundary and continuity equations (the poles of its dynamic stiffness).

    Roots are bracketed on a grid of 1/40 of the string (or rod) fundamental and refined by
    Brent's method to rounding; each part's energy fraction ∂ ln ω²/∂ ln X_j comes from the
    implicit derivative of the determinant (complex steps in X_j and in ω).
    """
    import scipy.optimize   # here, not at the top: it costs ~100 ms of every tf and noise command's start

    out = []
    for kind in kinds:
        planes = (0, 1) if kind == "violin" else (None,)
        base = _fundamental(beam, kind)
        if not np.isfinite(base) or base <= 0 or base > fmax:
            continue
        for plane in planes:
            det = _system(beam, kind, plane)
            step = max(base / 40, fmax / MAX_GRID)   # a heavy, slack wire: at most MAX_GRID samples
            grid = np.arange(0.0, fmax * 1.02 + step, step) * 2 * np.pi
            grid[0] = 1e-3 * grid[1]
            values = np.array([_scaled_det(det(x)).real for x in grid])
            number = 0
            for a, b, va, vb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
                if va == 0 or np.sign(va) == np.sign(vb):
                    continue
                root = scipy.optimize.brentq(lambda x: _scaled_det(det(x)).real, a, b, xtol=1e-14 * b, rtol=1e-15)
                if root / (2 * np.pi) > fmax:
                    break
                number += 1
                out.append(WireMode(kind, number, plane, root / (2 * np.pi), _fractions(beam, kind, plane, root)))
    return out


def _fundamental(beam: Beam, kind: str) -> float:
    """The uniform-wire estimate of the fundamental (Hz), for the root-bracketing grid."""
    mass = sum(s.mass_per_material_length * s.material_length for s in beam.segments)
    length = sum(s.material_length for s in beam.segments)
    if kind == "violin":
        return np.sqrt(beam.tension / (beam.mass / beam.length)) / (2 * beam.length)
    if kind == "longitudinal":
        stiffness = 1 / sum(s.material_length / s.axial for s in beam.segments)
        return np.sqrt(stiffness * length / (mass / length)) / (2 * length)
    if any(not s.shear + s.tension_torsion > 0 or not s.polar_inertia > 0 for s in beam.segments):
        return np.nan   # torsion switched off: no torsion waves
    stiffness = 1 / sum(s.material_length / (s.shear + s.tension_torsion) for s in beam.segments)
    inertia = sum(s.polar_inertia * s.material_length for s in beam.segments) / length
    return np.sqrt(stiffness * length / inertia) / (2 * length)


def _fractions(beam: Beam, kind: str, plane, root: float) -> dict:
    """∂ ln ω²/∂ ln X_j at a root ω of det S(ω, X) = 0: −2 (∂det/∂ ln X_j) / (ω ∂det/∂ω).

    Both derivatives by complex steps (the determinant is analytic in ω and in each modulus),
    with one fixed real scaling of the rows, which does not move the root.
    """
    det = _system(beam, kind, plane)
    mat = det(root)
    scale = np.max(np.abs(mat), axis=1)
    scale = np.where(scale > 0, scale, 1.0)[:, None]
    h = STEP
    d_omega = np.linalg.det(det(root * (1 + 1j * h)) / scale).imag / (h * root)
    out = {}
    for part in PARTS:
        d_part = np.linalg.det(_system(beam, kind, plane, {part: 1 + 1j * h})(root) / scale).imag / h
        out[part] = float(-2 * d_part / (root * d_omega)) if d_omega else 0.0
    return out


# -- a model's wire as a beam ------------------------------------------------------------------

def flexure_shifts(wire, tension: float) -> tuple[float, float]:
    """How far each clamp lies behind its flexure point, m: the solved shift at a clamp end,
    a = √(E I_min / T) behind a given flexure point (the clamp the flexure point stands for)."""
    a = wire.flexure_shift(tension) if tension > 0 and min(wire.bending_moments) > 0 else 0.0
    return (wire.shift1 if wire.clamp1 is not None else a, wire.shift2 if wire.clamp2 is not None else a)


def wire_beam(wire, tension: float, chord: float) -> Beam:
    """The beam of a :class:`~sus_cli.mechanics.wire.Wire` with mass, at its static tension (N) and
    chord (m, between its flexure points).

    Transverse waves run between the clamps (chord + both flexure shifts, loaded), with the mass
    conserved: μ = ρ A/(1 + T/(E A)) per loaded length. Longitudinal and torsion waves run along
    the unstretched length l0 between the flexure points, as the static stretch and torsion do,
    so that their static limits are the static wire's k and torsion stiffness. Necks (length as
    unstretched) sit at both ends with their own section, mass and bending stiffness.
    """
    rho, youngs = wire.density, wire.youngs_modulus
    thin_area = wire.area
    thin_moments = wire.bending_moments if not wire.neck_length else (thin_area**2 / (4 * np.pi),) * 2
    shear = wire.shear_modulus if wire.torsion else 0.0
    l0 = wire.unstretched_length
    axial_scale = 1.0
    if wire.fixed_stiffness is not None:   # a given stiffness: E A l0 / compliance → that stiffness
        axial_scale = wire.fixed_stiffness * wire.compliance / youngs

    def piece(length_loaded, length_material, area, moments, torsion_constant):
        strain = tension / (youngs * area)
        polar = torsion_constant   # round sections: J_p = J; ribbons use the wire's own polar moment
        if wire.neck_length == 0:
            polar = wire.polar_moment
        gj = shear * torsion_constant
        tension_torsion = tension * polar / area if wire.torsion else 0.0
        if wire.fixed_torsion_stiffness is not None:
            gj, tension_torsion = wire.fixed_torsion_stiffness * l0, 0.0
        return Segment(length_loaded, length_material, rho * area / (1 + strain), rho * area,
                       (youngs * moments[0], youngs * moments[1]), youngs * area * axial_scale, gj,
                       rho * polar if wire.torsion else 0.0, tension_torsion)

    a1, a2 = flexure_shifts(wire, tension)
    total = chord + a1 + a2
    if not wire.neck_length:
        return Beam((piece(total, l0, thin_area, thin_moments, wire.torsion_constant),), tension)
    neck = wire.neck_length
    neck_loaded = neck * (1 + tension / (youngs * wire.neck_area))
    ends = piece(neck_loaded, neck, wire.neck_area, wire.bending_moments, wire.neck_torsion_constant)
    middle = piece(total - 2 * neck_loaded, l0 - 2 * neck, thin_area, thin_moments, wire.torsion_constant)
    return Beam((ends, middle, ends), tension)
