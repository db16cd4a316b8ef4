"""Normal modes: the generalised symmetric eigenproblem K_eff e = ω² M e over the vars."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

# an eigenvalue below this fraction of the largest is a zero (rigid-body) mode
ZERO_MODE_TOLERANCE = 1e-10


@dataclass
class Mode:
    index: int                 # 1-based, sorted by frequency
    frequency: float           # Hz; 0 for a zero mode
    eigenvalue: float          # ω², (rad/s)²
    shape: np.ndarray          # over the vars, unit 2-norm (m and rad), largest entry positive
    zero: bool                 # a free (rigid-body) mode
    q: float | None = None          # quality factor from all losses at the mode frequency
    dilution: float | None = None   # stored energy / energy in lossy parts (dissipation dilution)
    names: list[str] = field(default_factory=list, repr=False)  # the coordinates ``shape`` is over

    def dominant(self, threshold: float = 0.3, names=None) -> list[tuple[str, float]]:
        """(coordinate, amplitude) whose |amplitude| is at least ``threshold``, largest first.

        (Older code passed the coordinate names first: ``dominant(names, 0.3)`` still works.)
        """
        if isinstance(threshold, (list, tuple)):   # the old signature dominant(names, threshold)
            threshold, names = (0.3 if names is None else names), threshold
        names = self.names if names is None else names
        order = np.argsort(-np.abs(self.shape), kind="stable")
        return [(names[i], float(self.shape[i])) for i in order if abs(self.shape[i]) >= threshold]

    def amplitude(self, coordinate: str) -> float:
        """The shape's amplitude on one coordinate (m or rad, unit-norm shape)."""
        return float(self.shape[self.names.index(coordinate)])


@dataclass
class Modes:
    names: list[str]       # the coordinates (vars) the shapes are over, in matrix order
    modes: list[Mode]

    @property
    def coordinates(self) -> list[str]:
        """The same as :attr:`names` (the older spelling)."""
        return self.names

    @property
    def frequencies(self) -> np.ndarray:
        return np.array([m.frequency for m in self.modes])

    def __len__(self):
        return len(self.modes)

    def __getitem__(self, i) -> Mode:
        return self.modes[i]


def normal_modes(k_eff: np.ndarray, mass: np.ndarray, names: list[str]) -> Modes:
    """Modes of K_eff e = ω² M e; ``mass`` must be positive definite."""
    w, v = scipy.linalg.eigh(k_eff, mass)
    scale = max(np.max(np.abs(w)), 0.0) if w.size else 0.0
    modes = []
    for k in np.argsort(w, kind="stable"):
        lam = float(w[k])
        zero = bool(abs(lam) <= ZERO_MODE_TOLERANCE * scale or scale == 0.0)
        shape = v[:, k] / np.linalg.norm(v[:, k])
        big = int(np.argmax(np.abs(shape)))
        if shape[big] < 0:
            shape = -shape
        freq = 0.0 if zero else float(np.sqrt(max(lam, 0.0)) / (2 * np.pi))
        modes.append(Mode(index=len(modes) + 1, frequency=freq, eigenvalue=0.0 if zero else lam,
                          shape=shape, zero=zero, names=list(names)))
    return Modes(names=list(names), modes=modes)


@dataclass
class EnergyFractions:
    """Energies of mode shapes (one entry per shape), each shape with its floats relaxed.

    stored      vᵀ K v, twice the stored energy (J per unit amplitude²)
    lossy       Σ_j vᵀ K_j v over the lossy parts (bending parts: vᵀ B_b v)
    dissipated  Σ_j φ_j(f) vᵀ K_j v: the structural energy lost per radian (× 2)
    viscous     vᵀ G v (dampers), to be multiplied by ω
    """

    stored: np.ndarray
    lossy: np.ndarray
    dissipated: np.ndarray
    viscous: np.ndarray


def energy_fractions(mats, shapes: np.ndarray, f: np.ndarray) -> EnergyFractions:
    """Energy bookkeeping of shapes over the vars (nv × k) at their frequencies f (k, Hz)."""
    V = mats.extend(shapes)                         # over all coordinates, one column per shape
    stored = np.einsum("am,ab,bm->m", V, mats.K, V)
    lossy = np.zeros(V.shape[1])
    dissipated = np.zeros(V.shape[1])
    for part in mats.parts:
        if part.loss is None:
            continue
        Vp = V[part.idx]
        e = np.einsum("am,ab,bm->m", Vp, part.local, Vp)
        lossy += e
        dissipated += part.phi(f) * e
    viscous = np.einsum("am,ab,bm->m", V, mats.G, V)
    return EnergyFractions(stored, lossy, dissipated, viscous)


def with_losses(modes: Modes, mats) -> Modes:
    """Q and dissipation dilution of each mode from the energy fractions of its shape.

    The shape over the vars is extended to the floats by their static relaxation
    q_f = −K_ff⁻¹ K_fv e. With stored energy E = ½ vᵀ K v, each lossy part j stores
    E_j = ½ vᵀ K_j v (bending parts: ½ vᵀ B_b v) and
    1/Q = Σ_j φ_j(f_mode) E_j / E + ω vᵀ G v / (vᵀ K v),  dilution = E / Σ_j E_j.
    """
    live = [m for m in modes.modes if not m.zero]
    if not live:
        return modes
    f = np.array([m.frequency for m in live])
    e = energy_fractions(mats, np.array([m.shape for m in live]).T, f)
    inverse_q = e.dissipated + 2 * np.pi * f * e.viscous
    for k, mode in enumerate(live):
        if e.stored[k] <= 0:
            continue
        mode.q = float(e.stored[k] / inverse_q[k]) if inverse_q[k] > 0 else None
        mode.dilution = float(e.stored[k] / e.lossy[k]) if e.lossy[k] > 0 else None
    return modes
