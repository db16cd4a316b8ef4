"""Pydantic models of the YAML model file (see docs/model-format.md).

Numbers may be written as numbers or as parameter expressions (strings); the
compiler evaluates them. Ids may be written as numbers (``id: 3``) and are
strings from here on. Unknown keys are errors.

The classes are records of model/records.py: declared as pydantic models are, validated by
pydantic-core against the schema pydantic would build from them. (No ``from __future__
import annotations``: the annotations are evaluated once, here; a class named before it is
defined is quoted.)
"""

import math
from typing import Annotated, Literal, Union

from .records import Before, Field, Record, check


def _id(value):
    if isinstance(value, bool):
        raise ValueError("an id must be a name or a number")
    if isinstance(value, int):   # not through float: a 400-digit id is an id, not an overflow
        return str(value)
    if isinstance(value, float):
        return str(int(value)) if value.is_integer() else str(value)
    return value


def _num(value):
    if isinstance(value, bool):
        raise ValueError("expected a number or an expression, got a boolean")
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError("must be a finite number")   # validate.py adds "(got nan)"
    if isinstance(value, int) and abs(value) > 1e308:
        raise ValueError("must be a finite number (too large for a float)")
    return value


Id = Annotated[str, Before(_id)]
Num = Annotated[Union[float, str], Before(_num)]
Vec3 = Annotated[list[Num], Field(min_length=3, max_length=3)]
Vec6 = Annotated[list[Num], Field(min_length=6, max_length=6)]
Row6 = Annotated[list[Num], Field(min_length=6, max_length=6)]
Mat6 = Annotated[list[Row6], Field(min_length=6, max_length=6)]
Row3 = Annotated[list[Num], Field(min_length=3, max_length=3)]
Mat3 = Annotated[list[Row3], Field(min_length=3, max_length=3)]
Axis = Literal["x", "y", "z"]
Dof = Literal["x", "y", "z", "yaw", "pitch", "roll"]


class Base(Record):
    """Unknown keys are errors; a key is given by its file name (``from``) or its Python name."""


class LossSpec(Base):
    """A loss angle model φ(f); the keys given are added together."""

    structural: Union[Num, bool, None] = None       # constant φ, or true: the material's loss_angle
    thermoelastic: Union[bool, str, None] = None    # true: the element's material; or a material name
    surface: Union[Num, bool, None] = None          # dissipation depth d_s (m), or true: the material's
    expression: str | None = None                   # φ as an expression of f (Hz) and parameters
    sum: list[Union[str, "LossSpec"]] | None = None  # named losses or specs, added

    @check
    def _something(self):
        if all(getattr(self, k) in (None, False) for k in ("structural", "thermoelastic", "surface", "expression", "sum")):
            raise ValueError("a loss needs at least one of structural, thermoelastic, surface, expression, sum")
        return self


LossRef = Union[str, LossSpec]


class WireLoss(Base):
    stretch: LossRef | None = None
    torsion: LossRef | None = None
    bending: LossRef | None = None


class Material(Base):
    youngs_modulus: Num
    shear_modulus: Num | None = None
    poisson_ratio: Num | None = None
    density: Num | None = None                 # kg/m³
    specific_heat: Num | None = None           # J/(kg K)
    thermal_conductivity: Num | None = None    # W/(m K)
    thermal_expansion: Num | None = None       # 1/K
    dlnE_dT: Num | None = None                 # 1/K, temperature coefficient of Young's modulus
    loss_angle: Num | None = None              # bulk structural φ
    surface_loss_depth: Num | None = None      # m, Gretarsson & Harry's d_s
    breaking_strength: Num | None = None       # Pa, ultimate tensile strength (a warning above it)
    loss: Union[LossRef, WireLoss, None] = None  # default loss of elements made of this material


class Shape(Base):
    """For pictures only (SUMCON's Cuboid, x/y/zCylinder, TruncatedCone)."""

    box: Vec3 | None = None                     # full side lengths along the body axes
    cylinder: "CylinderShape | None" = None
    cone: "ConeShape | None" = None             # a truncated cone

    @check
    def _one(self):
        if sum(v is not None for v in (self.box, self.cylinder, self.cone)) != 1:
            raise ValueError("a shape is one of box, cylinder or cone")
        return self


class CylinderShape(Base):
    radius: Num
    length: Num
    axis: Axis = "z"


class ConeShape(Base):
    radius1: Num   # at the -axis end
    radius2: Num   # at the +axis end
    length: Num
    axis: Axis = "z"


class Support(Base):
    id: Id = "00"
    label: str | None = None
    position: Vec3 = [0, 0, 0]
    shape: Shape | None = None


class Body(Base):
    id: Id
    label: str | None = None
    mass: Num
    inertia: Union[Vec3, Mat3]
    position: Vec3
    shape: Shape | None = None


class End(Base):
    """One end of a wire, spring or damper: a point in the frame of a body, blade tip or float."""

    body: Id | None = None
    blade: str | None = None
    float: Id | None = None
    at: Vec3 = [0, 0, 0]
    angles: Vec3 | None = None  # orientation of a spring/damper frame: yaw, pitch, roll (rad)
    clamp: Vec3 | None = None   # wire ends: clamp direction (body frame), 'at' is then the break-off point

    @check
    def _one_target(self):
        given = [k for k in ("body", "blade", "float") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("an end names exactly one of 'body', 'blade' or 'float'")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in ("body", "blade", "float") if getattr(self, k) is not None)

    @property
    def target(self) -> str:
        return getattr(self, self.kind)


Mirror = Union[Axis, list[Axis], None]


class Mirrored(Base):
    mirror: Mirror = None
    copies: dict[str, dict] | None = None  # per-copy overrides, keyed by suffix ("-x+y")


class Length(Base):
    loaded: Num | None = None
    unstretched: Num | None = None

    @check
    def _one(self):
        if (self.loaded is None) == (self.unstretched is None):
            raise ValueError("give exactly one of 'loaded' or 'unstretched'")
        return self


class Ribbon(Base):
    width: Num
    thickness: Num
    width_axis: Vec3 | None = None  # direction of the width in the upper end's body frame (default: x)


class Neck(Base):
    radius: Num   # m, radius of the thick end sections
    length: Num   # m, length of each end section


class Wire(Mirrored):
    name: str
    from_: End = Field(alias="from")
    to: End
    material: str | None = None
    youngs_modulus: Num | None = None
    shear_modulus: Num | None = None
    radius: Num | None = None
    ribbon: Ribbon | None = None
    neck: Neck | None = None        # round wires: thicker end sections (tapered fibres)
    stiffness: Num | None = None         # N/m: the axial stiffness as given (instead of E A / l0)
    torsion_stiffness: Num | None = None  # N m/rad: the torsion stiffness as given (no tension term)
    length: Length
    torsion: bool = True
    bending: Union[bool, Literal["from", "to"]] = True  # bending loss at these ends (no real stiffness)
    violin: bool = True  # the wire's mass (violin, longitudinal, torsion waves) when its density is known
    loss: Union[LossRef, WireLoss, None] = None
    temperature: Num | None = None  # K

    @check
    def _section(self):
        if (self.radius is None) == (self.ribbon is None):
            raise ValueError("give exactly one of 'radius' (round wire) or 'ribbon'")
        if self.material is None and self.youngs_modulus is None:
            raise ValueError("give 'material' or 'youngs_modulus'")
        return self


class Blade(Mirrored):
    name: str
    on: Id
    tip: Vec3
    stiffness: Num
    preload: Num | None = None  # upward force on the tip (N); default: the static load (flat under load)
    material: str | None = None
    thickness: Num | None = None  # m, for the blade's thermoelastic loss
    loss: LossRef | None = None
    temperature: Num | None = None
    model: Literal["xtra-lite", "lite", "full"] | None = None  # default: the file's blade_model
    tip_mass: Num | None = None         # kg, lite and full
    tip_inertia: Union[Vec3, Mat3, None] = None  # kg m², about the tip, full (and lite)
    tip_stiffness: Union[Vec6, Mat6, None] = None  # full: the tip's other five DOFs (vertical: stiffness)


class Float(Mirrored):
    id: Id
    on: Id
    at: Vec3 = [0, 0, 0]
    free: list[Dof] = Field(min_length=1)


class Spring(Mirrored):
    name: str
    from_: End = Field(alias="from")
    to: End
    stiffness: Union[Vec6, Mat6]
    preload: Vec6 | Literal["flat"] = [0, 0, 0, 0, 0, 0]
    loss: LossRef | None = None
    temperature: Num | None = None


class Damper(Mirrored):
    name: str
    from_: End = Field(alias="from")
    to: End
    damping: Union[Vec6, Mat6]
    velocity: Literal["pose", "points"] = "pose"  # points: ṗ_B − ṗ_A at the two ends (SUMCON's dampers)
    temperature: Num | None = None


class HeatLink(Mirrored):
    """A spring between two points (SUMCON's heat links), k (1 + i·loss). ``stiffness_in``:
    "dynamics" (SUMCON's Kc: transfer functions, noise and the state space, not the
    equilibrium, K or the modes; the real part is the Hessian of ½ Δᵀ k Δ, Δ the separation
    less ``rest_separation``) or "potential" (a real spring exerting no force at the
    equilibrium: in K and the modes too)."""

    name: str
    from_: End = Field(alias="from")
    to: End
    stiffness: Union[Vec6, Mat6]       # N/m, N·m/rad, between the two points' displacements
    loss: LossRef                      # its loss angle (SUMCON: structural 1/Q)
    stiffness_in: Literal["dynamics", "potential"] = "dynamics"
    rest_separation: Vec3 | None = None   # m, 'to' minus 'from' where it exerts no force (default: at the equilibrium)
    temperature: Num | None = None


class Actuator(Mirrored):
    """A force between two points along a direction (SUMCON's actuatorlist): coil-magnet pairs."""

    name: str
    from_: End = Field(alias="from")   # the reaction side
    to: End                            # the actuated side
    direction: Vec3                    # force direction, in the 'from' frame


class InertialCoupling(Base):
    """A kinetic term c (d·v_A)(d·v_B) between the COMs of two bodies (a GAS filter's
    centre of percussion: c = 10^(dB/20) F/g along its working direction)."""

    name: str
    between: Annotated[list[Id], Field(min_length=2, max_length=2)]
    mass: Num                 # c, kg
    direction: Vec3 = [0, 0, 1]


class InvertedPendulum(Base):
    """An inverted-pendulum stage (SUMCON's save$IP): the top body moves only horizontally and in yaw
    on its base (its height is the base's + the leg length); each leg has its effective
    horizontal stiffness on a level base (gravity's anti-spring from ``load`` included), the
    flexures add a yaw stiffness, and the legs' centre of percussion a kinetic coupling
    between top and base."""

    name: str
    base: Id                         # the support or a 6-DOF body declared before the top
    top: Id                          # a body: its vertical, pitch and roll follow the base
    legs: Annotated[list[Vec3], Field(min_length=1)]  # horizontal leg positions from the top's centre (m)
    stiffness: Annotated[list[Num], Field(min_length=1)]  # N/m, effective horizontal stiffness per leg
    load: Num = 0.0                  # kg carried by the legs (their gravitational anti-spring and tilt coupling)
    yaw_stiffness: Num = 0.0         # N m/rad
    loss: LossRef | None = None      # of the legs (SUMCON: 1/Q)
    yaw_loss: LossRef | None = None
    percussion: Num = 0.0            # c (kg): kinetic term c v_top·v_base per unit of the legs' motion
    temperature: Num | None = None


class ModelFile(Base):
    name: str
    description: str = ""
    frame: Literal["ligo", "virgo"] = "ligo"
    gravity: Num = 9.81
    temperature: Num = 290.0                    # K, default for every lossy element
    blade_model: Literal["xtra-lite", "lite", "full"] = "xtra-lite"
    # bodies' rotational kinetic energy: exact (Rᵀ Ṙ) or SUMCON's approximate angular velocity
    angular_velocity: Literal["exact", "sumcon"] = "exact"
    extends: str | None = None                  # handled by the loader (model/files.py)
    parameters: dict[str, Num] = {}
    materials: dict[str, Material] = {}
    losses: dict[str, LossSpec] = {}
    support: Support = Support()
    bodies: list[Body] = Field(min_length=1)
    floats: list[Float] = []
    blades: list[Blade] = []
    wires: list[Wire] = []
    springs: list[Spring] = []
    dampers: list[Damper] = []
    heat_links: list[HeatLink] = []
    actuators: list[Actuator] = []
    inertial_couplings: list[InertialCoupling] = []
    inverted_pendulums: list[InvertedPendulum] = []
    inputs: dict[str, str] = {}                  # named inputs: linear expressions of coordinates
    outputs: dict[str, str] = {}                 # named outputs

