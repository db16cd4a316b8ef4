"""Suspension thermal noise from the fluctuation–dissipation theorem.

For an output o (a linear combination of coordinates) and u = H o, with
H = A(f)⁻¹ the (complex symmetric) response over vars and floats, every
dissipative element j at its own temperature T_j contributes

    S_j(f) = (4 k_B T_j / ω) · uᴴ (Im K_j(f) + ω G_j) u          (m²/Hz or rad²/Hz)

and the total is their sum; with a single temperature it equals
−4 k_B T Im(oᵀ H o) / ω. A negative contribution would be a bookkeeping bug and
is refused (|Im| would hide it). A wire with mass adds, at each frequency, its part j's
dynamic increment φ_j ΔD_j(ω) to that part's block (:mod:`sus_cli.analysis.violin`), so the
violin peaks appear in the contributions of the wires' bending (and stretch, torsion).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import SusError, UsageError
from .response import Dynamics, Signal
from .violin import ENTRY_PART

K_BOLTZMANN = 1.380649e-23  # J/K (exact, SI 2019)


@dataclass
class Noise:
    frequency: np.ndarray            # Hz
    psd: np.ndarray                  # total, unit²/Hz
    unit: str                        # of the output: m or rad
    contributions: dict = field(default_factory=dict)  # group -> psd
    temperatures: dict = field(default_factory=dict)   # group -> K

    @property
    def asd(self) -> np.ndarray:
        return np.sqrt(self.psd)


def thermal_noise(dyn: Dynamics, output: Signal, f: np.ndarray, group_by: str = "group") -> Noise:
    """Thermal-noise PSD of ``output`` with per-element contributions.

    ``group_by`` is "group" (declared elements, mirrored copies summed, one entry per
    part: "wire fibre bending") or "element" (every copy and part on its own).
    """
    if output.kind != "displacement":
        raise UsageError(f"output {output.label!r}: thermal noise is computed for coordinates, "
                         "not for reaction forces")
    f = np.asarray(f, dtype=float)
    w = 2 * np.pi * f
    o = output.vector[dyn.solved]
    sub = dyn.block_of(f, np.nonzero(o)[0])     # the block the output is in (all, if it spans several)
    A = dyn.dynamic_matrix(f, sub)
    u = dyn.solve(A, np.broadcast_to(o[sub], (f.size, sub.size))[..., None])[..., 0]   # (F, block)
    ns = sub.size
    where = np.full(dyn.solved.size, -1)
    where[sub] = np.arange(sub.size)

    # merge the blocks of parts that share a label, a loss angle and a temperature
    merged: dict = {}

    def add(key, label, phi, temperature, idx, local):
        q = dyn.positions(idx)[0]
        q = np.where(q >= 0, where[np.maximum(q, 0)], -1)   # positions within the output's block
        keep = q >= 0
        if not keep.any():
            return
        if key not in merged:
            merged[key] = (label, phi, temperature, np.zeros((ns, ns)))
        merged[key][3][np.ix_(q[keep], q[keep])] += local[np.ix_(keep, keep)]

    massive = {w.element for w in dyn.wires}

    def part_label(part):
        if group_by != "element":
            return f"{part.group} {part.family}"
        if part.element in massive and part.family == "bending":   # a wire with mass bends along all of it
            return f"{part.element}/bending"
        return part.tag

    for part in dyn.mats.parts:
        if part.loss is None:
            continue
        phi = dyn.phi(part, f)
        label = part_label(part)
        add((label, phi.tobytes(), part.temperature), label, phi, part.temperature, part.idx, part.local)
    for damper in dyn.mats.dampers:
        label = damper.element if group_by == "element" else damper.group
        add((label, "viscous", damper.temperature), label, None, damper.temperature, damper.idx, damper.local)

    contributions: dict[str, np.ndarray] = {}
    temperatures: dict[str, float] = {}
    uc = u.conj()
    # the wires' mass: uᴴ ΔD_j(ω) u at each frequency, added to the energy of part j's entry; the
    # copies of a wire that share its arrays and its entry take one product (analysis.violin.pair_operator)
    extra: dict = {}
    rounding: dict = {}
    if dyn.wires:
        uu = (uc[:, :, None] * u[:, None, :]).reshape(f.size, ns * ns).real   # Re(u* ⊗ u): ΔD is real

        def entry_keys(losses):   # copies whose φ differ by rounding only share one product
            return tuple((part_label(part), dyn.phi_key(part, f), part.temperature) for part, _ in losses)

        for inc, (columns, q_op), losses in dyn.wire_entries(f, sub, key=entry_keys).values():
            weights = uu @ q_op.T                                           # (F, pairs): Re uᴴ Q_p u
            d = inc.derivative[:, columns]
            parts = [part for part, _ in losses[0]]
            split = (ENTRY_PART[columns][:, None] == np.array([p.family for p in parts])[None]).astype(float)
            energies = (d * weights) @ split                                # (F, parts): uᴴ ΔD_j u
            # within ~1e-8 of a wire's own mode ΔD ~ 1/(ω − ω_n)²: its rounding, not a sign error
            scales = (np.abs(d) * np.abs(weights)) @ split
            for n, (part, phi) in enumerate(losses[0]):
                key = (part_label(part), phi.tobytes(), part.temperature)
                if key not in merged:
                    merged[key] = (key[0], phi, part.temperature, np.zeros((ns, ns)))
                extra[key] = extra.get(key, 0.0) + energies[:, n]
                rounding[key] = rounding.get(key, 0.0) + scales[:, n]
    for key, (label, phi, temperature, block) in merged.items():
        energy = np.einsum("fa,fa->f", uc @ block, u).real          # uᴴ K_j u
        energy = energy + extra.get(key, 0.0)
        # elastic and bending parts dissipate φ uᴴ K_j u per radian; a damper ω uᴴ G u
        dissipation = phi * energy / w if phi is not None else energy
        _check(dissipation, label, 1e-10 * phi * rounding[key] / w if key in rounding else 0.0)
        contributions[label] = contributions.get(label, 0.0) + 4 * K_BOLTZMANN * temperature * dissipation
        temperatures[label] = temperature
    total = np.zeros(f.size)
    for psd in contributions.values():
        total = total + psd
    return Noise(frequency=f, psd=total, unit=output.unit, contributions=contributions, temperatures=temperatures)


def _check(dissipation: np.ndarray, tag: str, rounding=0.0) -> None:
    """Refuse a negative dissipation beyond rounding (1e-9 of the largest, or ``rounding`` per frequency)."""
    scale = np.max(np.abs(dissipation), initial=0.0)
    if np.any(dissipation < -np.maximum(1e-9 * scale, rounding)):
        raise SusError(f"negative dissipation in {tag}: a loss bookkeeping bug, please report it")
