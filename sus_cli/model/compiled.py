"""The compiled model: everything the analyses need, in SI units and internal axes.

Coordinate classes follow from the model: body DOFs are *vars*, the support's DOFs are
*params*, and the free DOFs of floats and massless blade tips are *floats* (a "lite" blade
tip has mass, so its DOF is a var).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..mechanics.elements import Actuator, Damper, Spring, Term
from ..mechanics.kinematics import BodyFrame, Frame
from ..mechanics.wire import Wire


@dataclass
class Coordinate:
    name: str      # "<dof><owner>": x3, pitch2, zUIM.+x-y
    kind: str      # "var", "float" or "param"
    owner: str     # body, support or float id
    dof: str       # model-frame DOF name


@dataclass
class BodyInfo:
    id: str
    label: str | None
    mass: float           # kg
    inertia: np.ndarray   # kg·m², internal axes
    frame: BodyFrame
    shape: dict | None    # for pictures: {"kind", sizes..., "axis"} in internal axes


@dataclass
class WireInfo:
    name: str                       # the copy's name: "fibre.+x+y"
    term: Wire
    loaded_length: float | None     # m, between the two end points at equilibrium
    nominal_length: float           # m, between the end points in the nominal geometry
    material: str | None = None     # the material's name


@dataclass
class CompiledModel:
    """The numeric model: everything the analyses need, in SI units and internal axes."""

    name: str
    description: str
    file: str
    frame: str                      # "ligo" or "virgo" (model/conventions.py)
    order: tuple                    # rotation order
    parameters: dict[str, float]
    gravity: float                  # m/s²
    coordinates: list[Coordinate]
    nominal: np.ndarray             # nominal coordinates (m, rad): the equilibrium search starts here
    frames: dict[str, Frame]
    bodies: list[BodyInfo]
    support: BodyInfo
    terms: list[Term]               # every potential-energy term
    wires: list[WireInfo]
    springs: list[Spring]           # blade springs (``blade=True``) and declared springs
    blades: list[str]
    floats: list[str]
    dampers: list[Damper]
    inertias: list                  # Inertia and InertialCoupling (kinetic-energy terms)
    actuators: list[Actuator] = field(default_factory=list)
    temperature: float = 290.0      # K, the model's default
    named_inputs: dict = field(default_factory=dict)
    named_outputs: dict = field(default_factory=dict)
    unsupported: list[str] = field(default_factory=list)  # bodies with no elastic path to the support
    warnings: list[str] = field(default_factory=list)     # plausibility warnings and notes, one line each
    materials: dict = field(default_factory=dict)          # material name -> resolved numbers (SI)
    # what a later compilation of the same schema may reuse (model/compiler.py Build), or None
    build: object = field(default=None, repr=False, compare=False)

    @property
    def names(self) -> list[str]:
        """Names of all coordinates, in matrix order."""
        return [c.name for c in self.coordinates]

    def indices(self, kind: str) -> np.ndarray:
        return np.array([i for i, c in enumerate(self.coordinates) if c.kind == kind], dtype=int)

    @property
    def index(self) -> dict[str, int]:
        return {c.name: i for i, c in enumerate(self.coordinates)}
