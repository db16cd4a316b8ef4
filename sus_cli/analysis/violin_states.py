"""The wires' own modes as extra coordinates of a model: component-mode synthesis (Craig–Bampton).

Each wire with mass (:func:`sus_cli.analysis.violin.massive_wires`) is a component whose
boundary coordinates are its 12 clamp coordinates c = J x. Its interior is its static
constraint shapes plus its first N fixed-interface modes per bending plane (the violin modes:
N counts per direction) and, when asked (``kinds``), its first N longitudinal and N torsion
modes (:mod:`sus_cli.mechanics.violin_modes`). Over (x, η), η the modal coordinates:

    M_ext = [[M + Σ Jᵀ M_bb J, Σ Jᵀ g], [Σ gᵀ J, diag(m_n)]],   K_ext = [[K, 0], [0, diag(m_n ω_n²)]]

K is the model's static stiffness, unchanged: the massless wire's stiffness is the static
condensation of the component, and only the wire's mass (M_bb, g) is added, so eliminating η
gives A(f) of :mod:`sus_cli.analysis.response` (the exact dynamic-stiffness increments)
except for the modes not kept (exact at ω → 0 and to first order in ω², each kept mode's pole
exact). The constraint mass of every wave type is there whether or not its modes are kept.
A massless float that a wire with mass moves (a blade tip) carries part of the wire's mass, so
it becomes a coordinate with that mass (its own resonance, the blade tip against the wire's end
mass, is in the dynamic stiffness too: 3.3–4.7 kHz for the quad's tips); the other floats carry none
and stay eliminated by the exact static condensation.

Losses: each modal coordinate gets the loss of its mode in the dynamic stiffness, as a
viscous damping at its own frequency, G_n = m_n ω_n / Q_n with 1/Q_n = Σ_j φ_j(f_n) E_j/E
(the mode's energy fractions, as in :func:`sus_cli.analysis.violin.mode_table`), so that the
mode keeps its Q with its dilution.

Units: SI; frequencies in Hz.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..errors import UsageError
from ..mechanics.violin import beam_key
from ..mechanics.violin_modes import component_modes, constraint_mass
from .violin import massive_wires

KINDS = ("violin", "longitudinal", "torsion")   # the wires' kinds of modes; violin alone by default
AXIS_NAME = 0.75   # a transverse direction is named by the model axis it is mostly along (above 1/√2: unique)


@dataclass
class ViolinStates:
    """The wires' modal coordinates, and their mass over the coordinates of ``matrices``.

    ``matrices``: the model's matrices with the floats that carry wire mass (``floats``, by
    name) moved to the vars, after them; ``mass`` ((nv + np)² over its vars | params): the wires'
    constraint mass Σ Jᵀ M_bb J; ``coupling`` ((nv + np) × k): Σ Jᵀ g; per modal coordinate its
    name, modal mass (kg, or kg·m² for torsion), stiffness m_n ω_n² and damping m_n ω_n / Q_n
    (N·s/m; 0 without losses), and one table row (wire, kind, direction, number, frequency in
    Hz, q, modal mass).
    """

    count: int
    matrices: object = None
    floats: list = field(default_factory=list)
    names: list = field(default_factory=list)
    rows: list = field(default_factory=list)
    mass: np.ndarray = None
    coupling: np.ndarray = None
    modal_mass: np.ndarray = None
    stiffness: np.ndarray = None
    damping: np.ndarray = None


def violin_states(model, count: int, kinds=("violin",)) -> ViolinStates:
    """The first ``count`` modes per bending plane (and per kind, of ``kinds``: "violin",
    "longitudinal", "torsion") of every wire with mass of a loaded model (a
    :class:`sus_cli.Model`), as extra coordinates (see the module docstring)."""
    if count < 1:
        raise UsageError(f"violin (--violin) must be at least 1 mode per direction (got {count})")
    unknown = [k for k in kinds if k not in KINDS]
    if unknown or not kinds:
        raise UsageError(f"violin kinds (--violin-kinds) must be some of {', '.join(KINDS)} (got "
                         f"{', '.join(map(str, kinds)) or 'none'})")
    from ..model.conventions import FRAMES

    compiled = model.compiled
    eq = model.equilibrium()
    mats = eq.matrices.dynamic()   # as the dynamics sees them: with the heat links' real stiffness
    wires = massive_wires(compiled, eq)
    if not wires:
        raise UsageError(f"{model.source}: violin states need wires with mass, and no wire of this model has one "
                         "(a wire has mass when its material gives a density, unless --without violin or "
                         "'violin: false' switches it off)")
    convention = FRAMES[compiled.frame]
    n = len(compiled.names)
    cache: dict = {}
    mass = np.zeros((n, n))
    columns, out = [], ViolinStates(count)
    damping, stiffness, modal = [], [], []
    for wire in wires:
        key = beam_key(wire.beam)
        if key not in cache:
            cache[key] = (constraint_mass(wire.beam), component_modes(wire.beam, count, kinds))
        local_mass, modes = cache[key]
        mass[np.ix_(wire.idx, wire.idx)] += wire.jacobian.T @ local_mass @ wire.jacobian
        for mode in modes:
            column = np.zeros(n)
            column[wire.idx] = wire.jacobian.T @ mode.participation
            columns.append(column)
            w = 2 * np.pi * mode.frequency
            q = _quality(wire, mode)
            modal.append(mode.modal_mass)
            stiffness.append(mode.modal_mass * w**2)
            damping.append(mode.modal_mass * w / q if q else 0.0)
            direction = _direction(wire, mode, convention)
            out.names.append(".".join([mode.kind, wire.name] + ([direction] if direction else [])
                                      + [str(mode.number)]))
            out.rows.append({"state": out.names[-1], "wire": wire.name, "kind": mode.kind,
                             "direction": direction, "number": mode.number, "frequency": mode.frequency,
                             "q": q, "modal_mass": mode.modal_mass})
    # a float that a wire with mass moves (a blade tip) carries part of the wire's mass: it becomes a
    # coordinate; the other floats have none (M is positive semidefinite: zero diagonal, zero row),
    # so their static condensation stays exact
    carries = np.array([f for f in mats.float if mass[f, f] > 0], dtype=int)
    out.floats = [compiled.names[f] for f in carries]
    out.matrices = dataclasses.replace(mats, var=np.r_[mats.var, carries].astype(int),
                                       float=np.array([f for f in mats.float if f not in carries], dtype=int))
    kept = np.r_[out.matrices.var, out.matrices.param].astype(int)
    out.mass = mass[np.ix_(kept, kept)]
    out.coupling = np.array(columns).reshape(len(columns), n).T[kept]
    out.modal_mass, out.stiffness, out.damping = np.array(modal), np.array(stiffness), np.array(damping)
    return out


def _quality(wire, mode) -> float | None:
    """Q = 1 / Σ_j φ_j(f_n) E_j/E of a wire's mode (None without losses), as the mode table has it."""
    inverse = 0.0
    for part, fraction in mode.fractions.items():
        if part in wire.parts and fraction > 0:
            inverse += float(wire.parts[part].phi(np.array([mode.frequency]))[0]) * fraction
    return 1 / inverse if inverse > 0 else None


def _direction(wire, mode, convention) -> str | None:
    """The name of a violin mode's displacement direction: the model axis it is mostly along
    (component ≥ AXIS_NAME; the two planes never share one), else its bending plane ("t1": bending
    about the width axis, "t2"); None for the other kinds."""
    if mode.kind != "violin":
        return None
    vector = convention.axes.T @ wire.axes[1 if mode.plane == 0 else 0]
    k = int(np.argmax(np.abs(vector)))
    return convention.dofs[k] if abs(vector[k]) >= AXIS_NAME else f"t{mode.plane + 1}"
