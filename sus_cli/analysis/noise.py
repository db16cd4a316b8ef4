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
from .assembly import columns_of, group_operator, nonzero_columns, part_entries, static_store, weighted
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
    u = dyn.solve_block(f, sub, np.broadcast_to(o[sub], (f.size, sub.size))[..., None])[..., 0]   # (F, block)
    ns = sub.size
    where = np.full(dyn.solved.size, -1)
    where[sub] = np.arange(sub.size)

    massive = {w.element for w in dyn.wires}

    def part_label(part):
        if group_by != "element":
            return f"{part.group} {part.family}"
        if part.element in massive and part.family == "bending":   # a wire with mass bends along all of it
            return f"{part.element}/bending"
        return part.tag

    # the parts that share a label, a loss angle and a temperature are merged into one entry
    keys: dict = {}   # key -> (label, φ or None for a damper, temperature)
    lossy, phis, indices = dyn.lossy_phis(f)
    dampers = list(dyn.mats.dampers)
    owner = []
    for part, phi, index in zip(lossy, phis, indices):
        label = part_label(part)
        key = (label, index, part.temperature)   # equal φ arrays, equal indices
        keys.setdefault(key, (label, phi, part.temperature))
        owner.append(key)
    for damper in dampers:
        label = damper.element if group_by == "element" else damper.group
        key = (label, "viscous", damper.temperature)
        keys.setdefault(key, (label, None, damper.temperature))
        owner.append(key)
    order = {key: n for n, key in enumerate(keys)}
    entries = part_entries(dyn.mats, lossy + dampers, dyn.positions(np.arange(len(dyn.names)))[0],
                           dyn.positions(np.arange(len(dyn.names)))[1])
    rows, cols, values, key_at = entries.select(0, np.array([order[key] for key in owner], dtype=int))
    inside = (where[rows] >= 0) & (where[cols] >= 0)
    a, b = where[rows[inside]], where[cols[inside]]
    # Re(u_a* u_b) = Re(u_b* u_a): the entries (a, b) and (b, a) share one position a ≤ b (half the products)
    flat, at = np.unique(np.minimum(a, b) * ns + np.maximum(a, b), return_inverse=True)
    # uᴴ K_j u of every entry j at once: Re(u_a* u_b) at the entries' positions, times their values
    energies = weighted(_outer(u, flat, ns), group_operator(at, key_at[inside], values[inside], flat.size,
                                                           len(keys)))       # (F, keys)
    # the entries of the elements with a coordinate in the block (even if all their values there are 0)
    in_block = _items_in_block(dyn, lossy + dampers, sub)
    present = set(np.array([order[key] for key in owner], dtype=int)[in_block].tolist())

    # the wires' mass: uᴴ ΔD_j(ω) u at each frequency, added to the energy of part j's entry; the
    # copies of a wire that share its arrays and its entry take one product (analysis.violin.pair_operator)
    extra: dict = {}
    rounding: dict = {}
    if dyn.wires:
        def entry_keys(losses):   # copies whose φ differ by rounding only share one product
            return tuple((part_label(part), dyn.phi_key(part, f), part.temperature) for part, _ in losses)

        for inc, (columns, q_op), losses in dyn.wire_entries(f, sub, key=entry_keys).values():
            touched = nonzero_columns(q_op)
            weights = weighted(_outer(u, touched, ns), columns_of(q_op, touched).T)   # (F, pairs): Re uᴴ Q_p u
            d = inc.derivative[:, columns]
            parts = [part for part, _ in losses[0]]
            split = (ENTRY_PART[columns][:, None] == np.array([p.family for p in parts])[None]).astype(float)
            energy = (d * weights) @ split                                  # (F, parts): uᴴ ΔD_j u
            # within ~1e-8 of a wire's own mode ΔD ~ 1/(ω − ω_n)²: its rounding, not a sign error
            scales = (np.abs(d) * np.abs(weights)) @ split
            for n, (part, phi) in enumerate(losses[0]):
                key = (part_label(part), dyn.phi_index(part, f), part.temperature)
                keys.setdefault(key, (key[0], phi, part.temperature))
                present.add(list(keys).index(key))
                extra[key] = extra.get(key, 0.0) + energy[:, n]
                rounding[key] = rounding.get(key, 0.0) + scales[:, n]

    # every entry at once: elastic and bending parts dissipate φ uᴴ K_j u per radian, a damper ω uᴴ G u
    listed = [(n, key, value) for n, (key, value) in enumerate(keys.items()) if n in present]
    energy = np.zeros((f.size, len(listed)))
    weight = np.ones((f.size, len(listed)))
    tolerance = np.zeros((f.size, len(listed)))
    for i, (n, key, (label, phi, temperature)) in enumerate(listed):
        if n < energies.shape[1]:
            energy[:, i] = energies[:, n]
        if key in extra:
            energy[:, i] += extra[key]
        if key in rounding:
            tolerance[:, i] = 1e-10 * phi * rounding[key] / w
    lossy_at = [i for i, (_, _, (_, phi, _)) in enumerate(listed) if phi is not None]
    if lossy_at:   # φ/ω of every lossy entry in one operation (a damper's weight stays 1)
        weight[:, lossy_at] = (np.array([listed[i][2][1] for i in lossy_at]) / w).T
    dissipation = weight * energy
    check_dissipation(dissipation, [label for _, _, (label, _, _) in listed], tolerance)
    labels = list(dict.fromkeys(label for _, _, (label, _, _) in listed))
    where_label = {label: k for k, label in enumerate(labels)}
    into = np.zeros((len(listed), len(labels)))
    temperatures: dict[str, float] = {}
    for i, (_, _, (label, _, temperature)) in enumerate(listed):
        into[i, where_label[label]] = 4 * K_BOLTZMANN * temperature
        temperatures[label] = temperature
    psd = dissipation @ into                                              # (F, labels)
    contributions = {label: psd[:, k].copy() for k, label in enumerate(labels)}
    total = psd.sum(axis=1) if labels else np.zeros(f.size)
    return Noise(frequency=f, psd=total, unit=output.unit, contributions=contributions, temperatures=temperatures)


def _items_in_block(dyn: Dynamics, items: list, sub: np.ndarray) -> np.ndarray:
    """Whether each lossy part or damper has a coordinate in the block ``sub`` (positions in the solved
    coordinates): static, so once per linearisation, block and list of items."""
    store = static_store(dyn.mats)
    key = ("noise items", sub.tobytes(), tuple(id(item) for item in items))
    if key not in store:
        where = np.full(dyn.solved.size, -1)
        where[sub] = np.arange(sub.size)
        solved = [dyn.positions(item.idx)[0] for item in items]
        store[key] = np.array([bool(np.any((q >= 0) & (where[np.maximum(q, 0)] >= 0))) for q in solved], dtype=bool)
    return store[key]


def _outer(u: np.ndarray, flat: np.ndarray, size: int) -> np.ndarray:
    """Re(u*_a u_b) at the flat positions a·size + b, (F, positions)."""
    a, b = flat // size, flat % size
    real, imag = np.ascontiguousarray(u.real.T), np.ascontiguousarray(u.imag.T)   # (size, F): whole rows gathered
    return (real[a] * real[b] + imag[a] * imag[b]).T


def check_dissipation(dissipation: np.ndarray, tags: list, rounding=0.0) -> None:
    """Refuse a negative dissipation beyond rounding (1e-9 of each column's largest, or ``rounding`` per
    frequency), naming the first entry (column, ``tags``) that has one."""
    scale = np.max(np.abs(dissipation), axis=0, initial=0.0)
    bad = np.any(dissipation < -np.maximum(1e-9 * scale, rounding), axis=0)
    if np.any(bad):
        raise SusError(f"negative dissipation in {tags[int(np.argmax(bad))]}: a loss bookkeeping bug, please report it")
