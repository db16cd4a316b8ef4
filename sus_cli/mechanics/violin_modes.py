"""Component modes of a wire with mass (Craig–Bampton), from its exact dynamic stiffness.

A wire between its two clamps is a component whose boundary coordinates are the 12 local
clamp coordinates of :mod:`sus_cli.mechanics.violin` (per end: two transverse displacements
and slopes, the axial displacement and the twist). Its motion is the static constraint
shapes ψ (the static wire that each unit boundary motion produces, the others held) plus its
fixed-interface modes φ_n (the modes with both clamps held: violin modes in each bending
plane, longitudinal and torsion modes). In those coordinates (Craig–Bampton)

    M = [[M_bb, M_bη], [M_ηb, diag(m_n)]],     K = [[K_bb(0), 0], [0, diag(m_n ω_n²)]]

and eliminating the modal coordinates η gives back the exact dynamic stiffness as its
partial-fraction expansion in ω²,

    K(ω) = K(0) − ω² M_bb − ω⁴ Σ_n g_n g_nᵀ / (m_n (ω_n² − ω²)),      g_n = M_bη[:, n],

exact when every mode is kept; keeping the first N is exact at ω = 0 and to first order in
ω² (the wire's mass), and near each kept mode has its pole exactly. So both matrices are
read off the exact dynamic stiffness (no mode shapes are needed): M_bb = −∂K/∂ω² at ω = 0
(the mass of the constraint shapes: the wire's rigid-body mass distributed to its ends), and
g_n gᵀ_n / m_n = Res K / ω_n⁴, the residue of K in ω² at the mode (rank one).

Each modal coordinate is scaled so that its modal mass m_n is half the wire's mass (half its
polar moment of inertia for torsion): for a string, a uniform rod and a torsion rod, whose
modes are sin(nπξ/L), η is then the amplitude at the antinode (m, or rad); for a tensioned
beam and a necked fibre it is that to O(a/L).

Units: SI (m, kg, rad, s); ω in rad/s, frequencies in Hz.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .violin import AXIAL, TRANSVERSE_A, TRANSVERSE_B, TWIST, Beam, longitudinal, torsional, transverse, wire_modes

# the wave types of a wire: (kind, plane, local coordinates, dynamic stiffness over them)
WAVES = (("violin", 0, TRANSVERSE_A, lambda beam, w: transverse(beam, w, 0)),
         ("violin", 1, TRANSVERSE_B, lambda beam, w: transverse(beam, w, 1)),
         ("longitudinal", None, AXIAL, longitudinal),
         ("torsion", None, TWIST, torsional))

MASS_STEP = 0.02   # ω steps (fractions of the wave's fundamental) of the extrapolation of −∂K/∂ω² to ω = 0
POLE_STEP = 1e-4   # ω² offset (relative) on either side of a mode at which its residue is read


@dataclass(frozen=True)
class ComponentMode:
    """One fixed-interface mode of a wire: its frequency and its coupling to the clamps.

    ``participation`` is g = M_bη[:, n] over the 12 local clamp coordinates (kg, or kg·m for
    slopes and twist, per unit η), for the modal mass ``modal_mass`` (kg, or kg·m² for
    torsion: half the wire's mass or polar moment of inertia).
    """

    kind: str               # "violin", "longitudinal", "torsion"
    plane: int | None       # violin: 0 (bending about the width axis e₁, moving along e₂), 1 (along e₁)
    number: int             # n = 1, 2, ...
    frequency: float        # Hz, both clamps held
    modal_mass: float       # m_n
    participation: np.ndarray  # (12,)
    fractions: dict         # part -> its share of the mode's stored energy (∂ ln ω²/∂ ln X_j)


def constraint_mass(beam: Beam) -> np.ndarray:
    """M_bb (12 × 12): the mass matrix of the wire's static constraint shapes, −∂K/∂ω² at ω = 0.

    K(ω) − K(0) = −x M_bb − x² S − … in x = ω², so (K(0) − K(ω))/x is M_bb + x S + …; its
    values at ω = h, 2h, 3h (h = MASS_STEP of each wave's fundamental) extrapolated to x = 0
    (quadratically in x) leave an error ~ (π h/ω₁)⁶ ≈ 1e-9, far below the rounding of K.
    """
    out = np.zeros((12, 12))
    for kind, plane, idx, stiffness in WAVES:
        base = 2 * np.pi * fundamental(beam, kind)
        if not np.isfinite(base) or base <= 0:
            continue   # no such wave (torsion switched off): no mass either
        h = MASS_STEP * base
        x = (h * np.arange(1, 4)) ** 2
        k = stiffness(beam, np.r_[0.0, np.sqrt(x)]).real
        slopes = (k[0] - k[1:]) / x[:, None, None]
        # Lagrange weights at x = 0 for the nodes x, 4x, 9x: (9·4)/(3·8), −9/(3·5), 4/(8·5)
        mass = 1.5 * slopes[0] - 0.6 * slopes[1] + 0.1 * slopes[2]
        out[np.ix_(idx, idx)] = 0.5 * (mass + mass.T)
    return out


def component_modes(beam: Beam, count: int, kinds=("violin", "longitudinal", "torsion")) -> list[ComponentMode]:
    """The first ``count`` fixed-interface modes of the wire per bending plane (violin) and per
    kind (longitudinal, torsion), with their participations, sorted by kind, plane and number.

    The frequencies are :func:`sus_cli.mechanics.violin.wire_modes`' (roots of the clamped
    wire's determinant); the participation is read off the residue of the dynamic stiffness at
    the mode: (x − x_n) K(x) at x = x_n (1 ± POLE_STEP), averaged (the regular part cancels to
    O(POLE_STEP²)), is x_n² g gᵀ / m_n, whose largest eigenpair gives g.
    """
    out = []
    found: dict = {}   # kind -> its modes (both bending planes come out of one search)
    for kind, plane, idx, stiffness in WAVES:
        if kind not in kinds or count < 1:
            continue
        if kind not in found:
            found[kind] = _first_modes(beam, kind, count)
        modes = [m for m in found[kind] if m.plane == plane][:count]
        if not modes:
            continue
        modal_mass = 0.5 * (beam.mass if kind == "violin" else
                            sum(s.mass_per_material_length * s.material_length for s in beam.segments)
                            if kind == "longitudinal" else
                            sum(s.polar_inertia * s.material_length for s in beam.segments))
        x = (2 * np.pi * np.array([m.frequency for m in modes])) ** 2
        offsets = np.array([1 + POLE_STEP, 1 - POLE_STEP])
        grid = np.sqrt(np.outer(x, offsets)).ravel()
        k = stiffness(beam, grid).real.reshape(len(modes), 2, len(idx), len(idx))
        residues = 0.5 * (POLE_STEP * x[:, None, None] * (k[:, 0] - k[:, 1]))   # (x − x_n) K, averaged
        for mode, xn, res in zip(modes, x, residues):
            values, vectors = np.linalg.eigh(0.5 * (res + res.T))
            top = int(np.argmax(np.abs(values)))
            g = np.sqrt(abs(values[top]) * modal_mass) / xn * vectors[:, top]
            first = np.nonzero(np.abs(g) > 1e-6 * np.max(np.abs(g)))[0][0]
            g = g if g[first] > 0 else -g    # a fixed sign (end 1 moves positively): deterministic exports
            full = np.zeros(12)
            full[idx] = g
            out.append(ComponentMode(kind, plane, mode.number, mode.frequency, modal_mass, full, mode.fractions))
    return out


def _first_modes(beam: Beam, kind: str, count: int) -> list:
    """At least the first ``count`` clamped modes of one kind (in each bending plane), searching up
    in frequency."""
    base = fundamental(beam, kind)
    if not np.isfinite(base) or base <= 0:
        return []
    planes = (0, 1) if kind == "violin" else (None,)
    fmax = base * (count + 0.5)
    while True:
        modes = wire_modes(beam, fmax, kinds=(kind,))
        enough = all(sum(1 for m in modes if m.plane == p) >= count for p in planes)
        if enough or fmax > 64 * base * (count + 1):   # necks lower the harmonics, never by 64×
            return modes
        fmax *= 2


def fundamental(beam: Beam, kind: str) -> float:
    """The uniform-wire estimate of a wave's fundamental (Hz): string, rod or torsion rod on the
    whole wire (nan when the wire has no such wave)."""
    length = sum(s.material_length for s in beam.segments)
    if kind == "violin":
        return np.sqrt(beam.tension * beam.length / beam.mass) / (2 * beam.length) if beam.mass > 0 else np.nan
    if kind == "longitudinal":
        inertia = sum(s.mass_per_material_length * s.material_length for s in beam.segments)
        compliance = sum(s.material_length / s.axial for s in beam.segments if s.axial)
        if not inertia > 0 or not compliance > 0:
            return np.nan
        return np.sqrt(length / (compliance * inertia / length)) / (2 * length)
    if any(not s.shear + s.tension_torsion > 0 or not s.polar_inertia > 0 for s in beam.segments):
        return np.nan
    compliance = sum(s.material_length / (s.shear + s.tension_torsion) for s in beam.segments)
    inertia = sum(s.polar_inertia * s.material_length for s in beam.segments)
    return np.sqrt(length / (compliance * inertia / length)) / (2 * length)
