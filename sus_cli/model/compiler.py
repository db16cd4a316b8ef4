"""Schema → numeric model: parameters resolved, frames, energy terms, coordinate index.

Coordinate classes follow from the model: body DOFs are *vars*, the support's
DOFs are *params*, and the free DOFs of floats and blade tips are *floats*.
Symmetric copies (``mirror``) are expanded here with systematic names
(``UIM.+x-y``); any copy can be overridden through ``copies``.
"""

from __future__ import annotations

import copy as _copy
import dataclasses
import itertools
from dataclasses import dataclass, field

import numpy as np
import pydantic

from . import schema
from ..mechanics.elements import Actuator, Damper, Gravity, Inertia, InertialCoupling, Spring, Term, WireStretch
from ..mechanics.losses import LossContext, Section, build_loss
from ..errors import ModelError
from .conventions import FRAMES
from ..mechanics.kinematics import BodyFrame, FloatFrame, Frame, OffsetFrame, rotation
from .parameters import ExpressionError, evaluate, resolve_parameters
from .files import Source

@dataclass
class Coordinate:
    name: str
    kind: str      # "var", "float" or "param"
    owner: str     # body, support or float id
    dof: str       # model-frame DOF name


@dataclass
class BodyInfo:
    id: str
    label: str | None
    mass: float
    inertia: np.ndarray   # internal axes
    frame: BodyFrame
    shape: dict | None
    is_support: bool = False


@dataclass
class WireInfo:
    name: str
    term: WireStretch
    loaded_length: float | None     # m, between the two end points at equilibrium
    nominal_length: float


@dataclass
class CompiledModel:
    """The numeric model: everything the analyses need, in SI units and internal axes."""

    name: str
    description: str
    file: str
    frame: str
    order: tuple
    parameters: dict[str, float]
    gravity: float
    coordinates: list[Coordinate]
    nominal: np.ndarray
    frames: dict[str, Frame]
    bodies: list[BodyInfo]
    support: BodyInfo
    terms: list[Term]
    wires: list[WireInfo]
    springs: list[Spring]
    blades: list[str]
    floats: list[str]
    dampers: list[Damper]
    inertias: list[Inertia]
    actuators: list = field(default_factory=list)
    temperature: float = 290.0
    named_inputs: dict = field(default_factory=dict)
    named_outputs: dict = field(default_factory=dict)
    unsupported: list[str] = field(default_factory=list)  # bodies with no elastic path to the support

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.coordinates]

    def indices(self, kind: str) -> np.ndarray:
        return np.array([i for i, c in enumerate(self.coordinates) if c.kind == kind], dtype=int)

    @property
    def index(self) -> dict[str, int]:
        return {c.name: i for i, c in enumerate(self.coordinates)}


def validate(source: Source) -> schema.Model:
    """Validate raw data against the schema; the first error becomes a ModelError with position."""
    if not isinstance(source.data, dict):
        raise source.error((), "a model file is a mapping of keys (name, bodies, wires, ...)")
    try:
        return schema.Model.model_validate(source.data)
    except pydantic.ValidationError as exc:
        raise _pydantic_error(source, exc, ()) from None


def _pydantic_error(source: Source, exc: pydantic.ValidationError, prefix: tuple) -> ModelError:
    """The first validation error as a ModelError; all of them ride along as ``.others``."""
    errors = [_one_pydantic_error(source, err, prefix) for err in exc.errors()]
    seen, unique = set(), []
    for e in errors:  # a union reports one error per branch at the same key: keep the first
        if (e.line, e.column, e.key) not in seen:
            seen.add((e.line, e.column, e.key))
            unique.append(e)
    first = unique[0]
    first.others = unique[1:]
    return first


def _one_pydantic_error(source: Source, err: dict, prefix: tuple) -> ModelError:    # drop union-branch tags (e.g. 'float', 'str', 'list[...]') that are not real keys
    loc = []
    node = _at(source.data, prefix)
    for part in err["loc"]:
        part = "from" if part == "from_" else part
        if isinstance(node, dict) and part in node:
            node = node[part]
            loc.append(part)
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
            loc.append(part)
        elif err["type"] in ("missing", "extra_forbidden") and isinstance(node, dict) and isinstance(part, str):
            loc.append(part)
            break
    path = prefix + tuple(loc)
    kind = err["type"]
    if kind == "extra_forbidden":
        message = f"unknown key '{loc[-1]}'"
        path_for_pos = path
    elif kind == "missing":
        message = f"missing required key '{loc[-1]}'"
        path_for_pos = path[:-1]
    else:
        message = err["msg"]
        if message.startswith("Value error, "):
            message = message[len("Value error, "):]
        if "input" in err and kind not in ("model_type", "dict_type", "list_type"):
            value = err["input"]
            if isinstance(value, (int, float, str)) and not isinstance(value, bool):
                message += f" (got {value!r})"
        path_for_pos = path
    file, line, column = source.where(path_for_pos)
    from .files import format_path

    return ModelError(message, file=file, line=line, column=column, key=format_path(path))


def _at(data, path):
    for p in path:
        try:
            data = data[p]
        except (KeyError, IndexError, TypeError):
            return None
    return data


# -- mirroring -----------------------------------------------------------------------------
def _neg(value):
    if isinstance(value, (int, float)):
        return -value
    return f"-({value})"


def _reflect_point(point, axes_idx):
    out = list(point)
    for a in axes_idx:
        out[a] = _neg(out[a])
    return out


def _six_signs(frame: str, axis: str) -> list[int]:
    """Sign of each model-order 6-vector component under the reflection axis -> -axis."""
    spec = FRAMES[frame]
    signs = []
    for dof in spec.dofs:
        if dof in ("x", "y", "z"):
            signs.append(-1 if dof == axis else 1)
        else:  # a rotation about the reflected axis keeps its sign, the other two flip
            signs.append(1 if spec.angle_axis[dof] == axis else -1)
    return signs


def _reflect_six(values, signs):
    if values is None or isinstance(values, str):
        return values
    if values and isinstance(values[0], list):
        return [[v if signs[i] * signs[j] > 0 else _neg(v) for j, v in enumerate(row)]
                for i, row in enumerate(values)]
    return [v if signs[i] > 0 else _neg(v) for i, v in enumerate(values)]


def _deep_merge(base: dict, override: dict) -> dict:
    out = dict(base)
    for k, v in override.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = v
    return out


@dataclass
class Copy:
    name: str        # full name, e.g. "UIM.+x-y"
    base: str        # declared name, e.g. "UIM"
    signs: dict      # axis -> +1 / -1
    item: object     # validated schema element
    path: tuple      # path of the declaring element in the file


def expand(section: str, items: list, cls, source: Source, frame: str, key: str = "name") -> list[Copy]:
    """Expand mirrored elements into their copies, applying per-copy overrides."""
    out = []
    for i, item in enumerate(items):
        path = (section, i)
        base = getattr(item, key)
        mirror = item.mirror
        axes = [] if mirror is None else ([mirror] if isinstance(mirror, str) else list(mirror))
        if len(set(axes)) != len(axes):
            raise source.error(path + ("mirror",), "an axis is listed twice")
        combos = list(itertools.product((1, -1), repeat=len(axes)))
        suffixes = {}
        for signs in combos:
            suffixes["".join(("+" if s > 0 else "-") + a for s, a in zip(signs, axes))] = dict(zip(axes, signs))
        for suffix in (item.copies or {}):
            if suffix not in suffixes:
                known = ", ".join(suffixes) or "none (the element is not mirrored)"
                raise source.error(path + ("copies", suffix), f"unknown copy '{suffix}' (copies: {known})")
        raw = item.model_dump(by_alias=True, exclude={"mirror", "copies"}, exclude_none=True, warnings=False)
        for suffix, signs in suffixes.items():
            data = _copy.deepcopy(raw)
            flipped = [a for a in axes if signs[a] < 0]
            idx = ["xyz".index(a) for a in flipped]
            for end in ("from", "to"):
                if end in data:
                    data[end]["at"] = _reflect_point(data[end]["at"], idx)
                    if "angles" in data[end]:
                        for a in flipped:
                            ang = data[end]["angles"]  # yaw, pitch, roll in model naming order
                            names = ("yaw", "pitch", "roll")
                            data[end]["angles"] = [v if FRAMES[frame].angle_axis[names[k]] == a else _neg(v)
                                                   for k, v in enumerate(ang)]
            for field_name in ("tip", "at"):
                if field_name in data and isinstance(data[field_name], list):
                    data[field_name] = _reflect_point(data[field_name], idx)
            for a in flipped:
                signs6 = _six_signs(frame, a)
                for field_name in ("stiffness", "preload", "damping"):
                    if field_name in data and isinstance(data[field_name], list):
                        data[field_name] = _reflect_six(data[field_name], signs6)
            override = (item.copies or {}).get(suffix)
            if override:
                data = _deep_merge(data, override)
            try:
                validated = cls.model_validate(data)
            except pydantic.ValidationError as exc:
                prefix = path + (("copies", suffix) if override else ())
                raise _pydantic_error(source, exc, prefix) from None
            name = f"{base}.{suffix}" if suffix else base
            out.append(Copy(name=name, base=base, signs=signs, item=validated, path=path))
    return out


# -- compilation ---------------------------------------------------------------------------
class _Compiler:
    def __init__(self, source: Source, model: schema.Model, params: dict[str, float]):
        self.source = source
        self.model = model
        self.params = params
        self.spec = FRAMES[model.frame]
        self.axes = self.spec.axes
        self.coordinates: list[Coordinate] = []
        self.nominal: list[float] = []
        self.frames: dict[str, Frame] = {}
        self.copies: dict[str, dict[str, Copy]] = {}  # section -> full name -> copy

    # values
    def num(self, value, path) -> float:
        try:
            return evaluate(value, self.params)
        except ExpressionError as exc:
            raise self.source.error(path, str(exc)) from None

    def vec(self, values, path) -> np.ndarray:
        return np.array([self.num(v, path + (i,)) for i, v in enumerate(values)])

    def point(self, values, path) -> np.ndarray:
        """A model-frame point or vector in internal axes."""
        return self.axes @ self.vec(values, path)

    def positive(self, value, path, what) -> float:
        v = self.num(value, path)
        if not v > 0:
            raise self.source.error(path, f"{what} must be positive (got {v:g})")
        return v

    def six(self, values, path, what) -> np.ndarray:
        """A 6-vector or 6×6 matrix in model order -> internal slot order."""
        perm = list(self.spec.perm)
        if values and isinstance(values[0], list):
            mat = np.array([[self.num(v, path + (i, j)) for j, v in enumerate(row)] for i, row in enumerate(values)])
            if not np.allclose(mat, mat.T, rtol=1e-12, atol=0):
                raise self.source.error(path, f"{what} matrix must be symmetric")
        else:
            mat = np.diag(self.vec(values, path))
        return mat[np.ix_(perm, perm)]

    # coordinates
    def add_coords(self, owner: str, kind: str, dofs, values) -> list[int]:
        out = []
        for dof, value in zip(dofs, values):
            out.append(len(self.coordinates))
            self.coordinates.append(Coordinate(f"{dof}{owner}", kind, owner, dof))
            self.nominal.append(float(value))
        return out

    def nominal_of(self, frame: BodyFrame) -> np.ndarray:
        """Nominal position of a body frame's origin, in model-frame axes."""
        g0 = min(frame.index6)  # a body's coordinates are consecutive, in model order
        return np.array(self.nominal[g0:g0 + 3])

    def body_frame(self, owner: str, kind: str, position) -> BodyFrame:
        idx = self.add_coords(owner, kind, self.spec.dofs, list(position) + [0.0, 0.0, 0.0])
        return BodyFrame(owner, [idx[m] for m in self.spec.perm])

    def run(self) -> CompiledModel:
        m, src = self.model, self.source
        self.gravity = self.positive(m.gravity, ("gravity",), "gravity")
        self.g_vector = np.array([0.0, 0.0, -self.gravity])
        self.temperature = self.positive(m.temperature, ("temperature",), "temperature")
        self.terms: list[Term] = []
        self.inertias: list = []
        self._materials()
        # coordinates: bodies (vars) first, then floats and blade tips, then the support (params)
        bodies = self._body_infos()
        self.frames[m.support.id] = _Placeholder(m.support.id)  # floats may sit on the support
        blade_copies = expand("blades", m.blades, schema.Blade, src, m.frame)
        float_copies = expand("floats", m.floats, schema.Float, src, m.frame, key="id")
        self.copies["blades"] = {c.name: c for c in blade_copies}
        self.copies["floats"] = {c.name: c for c in float_copies}
        self.blade_kind = {c.name: c.item.model or m.blade_model for c in blade_copies}
        float_names = self._floats(float_copies, blade_copies)
        float_names += self._full_blade_tips(blade_copies, bodies)
        support = self._support()
        for b in bodies:
            self.terms.append(Gravity(f"gravity {b.id}", b.frame, b.mass, self.g_vector))
            self.inertias.append(Inertia(b.id, b.frame, b.mass, b.inertia))
        springs = [self._blade(c) for c in blade_copies]
        springs += [self._spring(c) for c in expand("springs", m.springs, schema.Spring, src, m.frame)]
        self.terms.extend(springs)
        wires = [self.wire(c) for c in expand("wires", m.wires, schema.Wire, src, m.frame)]
        self.terms.extend(w.term for w in wires)
        dampers = [self._damper(c) for c in expand("dampers", m.dampers, schema.Damper, src, m.frame)]
        self.inertias += [self._coupling(k, ic) for k, ic in enumerate(m.inertial_couplings)]
        actuators = [self._actuator(c) for c in expand("actuators", m.actuators, schema.Actuator, src, m.frame)]
        model = CompiledModel(
            name=m.name, description=m.description, file=src.file, frame=m.frame, order=self.spec.order,
            parameters=self.params, gravity=self.gravity, coordinates=self.coordinates,
            nominal=np.array(self.nominal), frames=self.frames, bodies=bodies, support=support,
            terms=self.terms, wires=wires, springs=springs, blades=[c.name for c in blade_copies],
            floats=float_names, dampers=dampers, inertias=self.inertias, actuators=actuators,
            temperature=self.temperature, named_inputs=dict(m.inputs), named_outputs=dict(m.outputs))
        model.unsupported = unsupported_bodies(model)
        return model

    def _materials(self):
        """Material numbers by name, and every named loss checked once (even if unused)."""
        self.materials = {}
        for name, mat in self.model.materials.items():
            values = {}
            for key in ("youngs_modulus", "shear_modulus", "poisson_ratio", "density", "specific_heat",
                        "thermal_conductivity", "thermal_expansion", "dlnE_dT", "loss_angle", "surface_loss_depth"):
                value = getattr(mat, key)
                if value is not None:
                    values[key] = self.num(value, ("materials", name, key))
                    if key not in ("dlnE_dT", "poisson_ratio") and values[key] < 0:
                        raise self.source.error(("materials", name, key),
                                                f"{key} must not be negative (got {values[key]:g})")
            self.materials[name] = values
        for name in self.model.losses:
            self.build_loss(name, ("losses", name))

    def _body_infos(self) -> list[BodyInfo]:
        bodies: list[BodyInfo] = []
        for i, b in enumerate(self.model.bodies):
            path = ("bodies", i)
            if b.id in self.frames or b.id == self.model.support.id:
                raise self.source.error(path + ("id",), f"duplicate id '{b.id}'")
            mass = self.positive(b.mass, path + ("mass",), "mass")
            inertia = self.inertia(b.inertia, path + ("inertia",))
            frame = self.body_frame(b.id, "var", self.vec(b.position, path + ("position",)))
            self.frames[b.id] = frame
            bodies.append(BodyInfo(b.id, b.label, mass, inertia, frame, self.shape(b.shape, path + ("shape",))))
        return bodies

    def _floats(self, float_copies, blade_copies) -> list[str]:
        """Float frames: declared floats and the tips of xtra-lite and lite blades."""
        src = self.source
        specs = []  # (name, parent id, anchor, free DOF names, free slots, path)
        for c in float_copies:
            f = c.item
            slots = []
            for k, dof in enumerate(f.free):
                slot = self.spec.perm.index(self.spec.dofs.index(dof))
                if slot in slots:
                    raise src.error(c.path + ("free", k), f"DOF '{dof}' listed twice")
                slots.append(slot)
            specs.append((c.name, f.on, self.point(f.at, c.path + ("at",)), f.free, slots, c.path))
        vertical = self.spec.dofs[self.spec.perm[2]]
        for c in blade_copies:
            if self.blade_kind[c.name] != "full":  # full tips are 6-DOF bodies
                specs.append((c.name, c.item.on, self.point(c.item.tip, c.path + ("tip",)), [vertical], [2], c.path))
        names = []
        for name, parent, anchor, dofs, slots, path in specs:
            if name in self.frames:
                raise src.error(path, f"duplicate id '{name}' (bodies, floats and blades share one namespace)")
            parent_frame = self.frames.get(parent)
            if parent_frame is None:
                raise src.error(path + ("on",), f"unknown body '{parent}'" + self._known())
            # a float's DOFs are ordered as in the model frame's coordinate order
            order = sorted(range(len(slots)), key=lambda k: self.spec.dofs.index(dofs[k]))
            kind = "var" if self.blade_kind.get(name) == "lite" else "float"  # a lite tip has mass
            idx = self.add_coords(name, kind, [dofs[k] for k in order], [0.0] * len(slots))
            self.frames[name] = FloatFrame(name, parent_frame, anchor, {slots[k]: g for k, g in zip(order, idx)})
            names.append(name)
        return names

    def _full_blade_tips(self, blade_copies, bodies) -> list[str]:
        """'full' blade tips: 6-DOF rigid bodies at the tip; nominal = host's nominal pose + tip."""
        src, m = self.source, self.model
        names = []
        for c in blade_copies:
            if self.blade_kind[c.name] != "full":
                continue
            b = c.item
            if c.name in self.frames:
                raise src.error(c.path, f"duplicate id '{c.name}'")
            if b.on == m.support.id:
                host_pos = self.vec(m.support.position, ("support", "position"))
            else:
                host_pos = next((self.nominal_of(bb.frame) for bb in bodies if bb.id == b.on), None)
            if host_pos is None:
                raise src.error(c.path + ("on",), f"unknown body '{b.on}' (a full blade sits in a body or "
                                                  "the support)" + self._known())
            tip = host_pos + self.axes.T @ self.point(b.tip, c.path + ("tip",))
            self.frames[c.name] = self.body_frame(c.name, "var", tip)
            names.append(c.name)
        return names

    def _support(self) -> BodyInfo:
        """The support's coordinates (params, last) and frame, put under the floats on it."""
        m = self.model
        frame = self.body_frame(m.support.id, "param", self.vec(m.support.position, ("support", "position")))
        placeholder = self.frames[m.support.id]
        self.frames[m.support.id] = frame
        for fr in self.frames.values():
            if isinstance(fr, FloatFrame):
                _replace_parent(fr, placeholder, frame)
        return BodyInfo(m.support.id, m.support.label, 0.0, np.zeros((3, 3)), frame,
                        self.shape(m.support.shape, ("support", "shape")), True)

    def _blade(self, c: Copy) -> Spring:
        """A blade's spring (vertical k, other DOFs for full tips), tip mass and loss."""
        b, src, kind = c.item, self.source, self.blade_kind[c.name]
        k = self.positive(b.stiffness, c.path + ("stiffness",), "blade stiffness")
        tip = self.frames[c.name]
        kmat = np.zeros((6, 6))
        if kind == "full":
            if b.tip_stiffness is None:
                raise src.error(c.path, "a full blade needs tip_stiffness (the tip's 6-DOF stiffness)")
            kmat = self.six(b.tip_stiffness, c.path + ("tip_stiffness",), "tip_stiffness")
        kmat[2, :] = kmat[:, 2] = 0.0
        kmat[2, 2] = k
        preload = np.zeros(6)
        flat: tuple = (2,) if kind != "full" else (0, 1, 2, 3, 4, 5)
        if b.preload is not None:
            preload[2] = self.num(b.preload, c.path + ("preload",))
            flat = tuple(sl for sl in flat if sl != 2)
        if kind in ("lite", "full"):
            if b.tip_mass is None:
                raise src.error(c.path, f"a {kind} blade needs tip_mass")
            mass = self.positive(b.tip_mass, c.path + ("tip_mass",), "tip_mass")
            inertia = np.zeros((3, 3))
            if b.tip_inertia is not None:
                inertia = self.inertia(b.tip_inertia, c.path + ("tip_inertia",))
            elif kind == "full":
                raise src.error(c.path, "a full blade needs tip_inertia")
            self.terms.append(Gravity(f"gravity {c.name}", tip, mass, self.g_vector))
            self.inertias.append(Inertia(c.name, tip, mass, inertia))
        base = OffsetFrame(f"{c.name} base", self.frames[b.on], self.point(b.tip, c.path + ("tip",)))
        spring = Spring(f"blade {c.name}", base, tip, kmat, preload, flat)
        material = self.material(b.material, c.path + ("material",))
        section = Section("none")
        if b.thickness is not None:
            section = Section("blade", thickness=self.positive(b.thickness, c.path + ("thickness",), "thickness"))
        loss = b.loss if b.loss is not None else (self.model.materials[b.material].loss if b.material else None)
        spring.group = f"blade {c.base}"
        spring.losses = self.part_losses({"elastic": loss}, c, b.material, material, section, b.temperature)
        return spring

    def _spring(self, c: Copy) -> Spring:
        s = c.item
        fa = self.end_frame(s.from_, c, "from", allow_angles=True)
        fb = self.end_frame(s.to, c, "to", allow_angles=True)
        kmat = self.semidefinite(s.stiffness, c.path + ("stiffness",), "stiffness")
        if s.preload == "flat":
            preload, flat = np.zeros(6), self.flat_slots(s, c, fb)
        else:
            preload, flat = self.six_vector(s.preload, c.path + ("preload",)), ()
        spring = Spring(f"spring {c.name}", fa, fb, kmat, preload, flat)
        spring.group = f"spring {c.base}"
        spring.losses = self.part_losses({"elastic": s.loss}, c, None, None, Section("none"), s.temperature)
        return spring

    def _damper(self, c: Copy) -> Damper:
        d = c.item
        fa = self.end_frame(d.from_, c, "from", allow_angles=True)
        fb = self.end_frame(d.to, c, "to", allow_angles=True)
        damper = Damper(f"damper {c.name}", fa, fb, self.semidefinite(d.damping, c.path + ("damping",), "damping"))
        damper.group = f"damper {c.base}"
        damper.temperature = self.temperature if d.temperature is None else \
            self.positive(d.temperature, c.path + ("temperature",), "temperature")
        return damper

    def _coupling(self, k: int, ic) -> InertialCoupling:
        path = ("inertial_couplings", k)
        frames = []
        for j, body in enumerate(ic.between):
            frame = self.frames.get(body)
            if not isinstance(frame, BodyFrame):
                raise self.source.error(path + ("between", j), f"unknown body '{body}'" + self._bodies())
            frames.append(frame)
        return InertialCoupling(ic.name, frames[0], frames[1], self.num(ic.mass, path + ("mass",)),
                                self.unit(ic.direction, path + ("direction",), "direction"))

    def _actuator(self, c: Copy) -> Actuator:
        a = c.item
        return Actuator(c.name, self.end_frame(a.from_, c, "from"), self.end_frame(a.to, c, "to"),
                        self.unit(a.direction, c.path + ("direction",), "direction"))

    def unit(self, values, path, what) -> np.ndarray:
        """A model-frame direction as a unit vector in internal axes."""
        v = self.point(values, path)
        if np.linalg.norm(v) == 0:
            raise self.source.error(path, f"{what} must not be zero")
        return v / np.linalg.norm(v)

    def semidefinite(self, values, path, what) -> np.ndarray:
        """A 6×6 (or diagonal) stiffness or damping that must be positive semi-definite."""
        mat = self.six(values, path, what)
        if np.linalg.eigvalsh(mat).min() < -1e-12 * max(1.0, np.abs(mat).max()):
            raise self.source.error(path, f"{what} matrix must be positive semi-definite")
        return mat

    def _known(self) -> str:
        names = [k for k in self.frames]
        return f" (known: {', '.join(names)})" if names else ""

    def shape(self, shape, path):
        """A body shape with numbers, in internal axes: {"kind", sizes..., "axis": unit vector}."""
        if shape is None:
            return None
        if shape.box is not None:
            size = np.abs(self.point(shape.box, path + ("box",)))
            return {"kind": "box", "size": size}
        spec = shape.cylinder if shape.cylinder is not None else shape.cone
        key = "cylinder" if shape.cylinder is not None else "cone"
        axis = self.axes @ np.eye(3)["xyz".index(spec.axis)]
        length = self.positive(spec.length, path + (key, "length"), "length")
        if key == "cylinder":
            r = self.positive(spec.radius, path + (key, "radius"), "radius")
            return {"kind": "cone", "radius1": r, "radius2": r, "length": length, "axis": axis}
        r1 = self.num(spec.radius1, path + (key, "radius1"))
        r2 = self.num(spec.radius2, path + (key, "radius2"))
        return {"kind": "cone", "radius1": r1, "radius2": r2, "length": length, "axis": axis}

    def material(self, name, path):
        if name is None:
            return None
        if name not in self.materials:
            known = ", ".join(self.materials) or "none declared"
            raise self.source.error(path, f"unknown material '{name}' (materials: {known})")
        return self.materials[name]

    def build_loss(self, ref, path):
        return build_loss(ref, named=self.model.losses, materials=self.materials, parameters=self.params,
                          num=self.num, error=self.source.error, path=path)

    def part_losses(self, refs: dict, c: "Copy", material_name, material, section, temperature) -> dict:
        """{part: (Loss, LossContext)} for the parts that have a loss."""
        temp = self.temperature if temperature is None else \
            self.positive(temperature, c.path + ("temperature",), "temperature")
        out = {}
        for part, ref in refs.items():
            if ref is None:
                continue
            loss = self.build_loss(ref, c.path + ("loss",))
            out[part] = (loss, LossContext(part=part, material=material, material_name=material_name,
                                           section=section, temperature=temp,
                                           where=f"{self.source.file}: {c.name} {part}"))
        return out

    def inertia(self, value, path) -> np.ndarray:
        if value and isinstance(value[0], list):
            mat = np.array([[self.num(v, path + (i, j)) for j, v in enumerate(row)] for i, row in enumerate(value)])
            if not np.allclose(mat, mat.T, rtol=1e-12, atol=0):
                raise self.source.error(path, "inertia tensor must be symmetric")
        else:
            mat = np.diag(self.vec(value, path))
        eig = np.linalg.eigvalsh(mat)
        if eig.min() <= 0:
            raise self.source.error(path, f"inertia tensor must be positive definite (eigenvalues {', '.join(f'{e:g}' for e in eig)})")
        return self.axes @ mat @ self.axes.T

    def six_vector(self, values, path) -> np.ndarray:
        v = self.vec(values, path)
        return v[list(self.spec.perm)]

    def end_frame(self, end: schema.End, c: Copy, which: str, allow_angles=False) -> Frame:
        path = c.path + (which,)
        target = end.target
        if end.kind in ("blade", "float"):
            section = "blades" if end.kind == "blade" else "floats"
            target = self.resolve_copy(section, target, c, path + (end.kind,))
        elif target not in self.frames or isinstance(self.frames[target], FloatFrame):
            raise self.source.error(path + ("body",), f"unknown body '{target}'" + self._bodies())
        base = self.frames[target]
        at = self.point(end.at, path + ("at",))
        rot = None
        if end.angles is not None:
            if not allow_angles:
                raise self.source.error(path + ("angles",), "angles are only meaningful for springs and dampers")
            ang_model = self.vec(end.angles, path + ("angles",))  # yaw, pitch, roll
            rot = rotation(ang_model, self.spec.order)
        if not at.any() and rot is None:
            return base
        return OffsetFrame(f"{target}@{list(at)}", base, at, rot)

    def _bodies(self) -> str:
        names = [k for k, f in self.frames.items() if isinstance(f, BodyFrame)]
        return f" (bodies: {', '.join(names)})"

    def resolve_copy(self, section: str, ref: str, c: Copy, path) -> str:
        table = self.copies[section]
        if ref in table:
            return ref
        matches = [k for k, v in table.items() if v.base == ref]
        if not matches:
            known = ", ".join(sorted({v.base for v in table.values()})) or "none"
            raise self.source.error(path, f"unknown {section[:-1]} '{ref}' ({section}: {known})")
        if len(matches) == 1:
            return matches[0]
        target_signs = table[matches[0]].signs
        want = {}
        for axis in target_signs:
            if axis not in c.signs:
                raise self.source.error(path, f"'{ref}' is mirrored in {axis} but this element is not: "
                                              f"name one copy ({', '.join(matches)})")
            want[axis] = c.signs[axis]
        for k in matches:
            if table[k].signs == want:
                return k
        raise self.source.error(path, f"no copy of '{ref}' matches")  # pragma: no cover

    def flat_slots(self, s: schema.Spring, c: Copy, fb: Frame) -> tuple:
        """Preload components that equilibrium sets so that the spring sits at Δ = 0.

        All six, unless frame B is a float hanging from frame A's point: then only the
        float's free DOFs (the others are zero by construction).
        """
        if isinstance(fb, FloatFrame) and s.to.angles is None and not any(
                self.num(v, c.path + ("to", "at", i)) for i, v in enumerate(s.to.at)):
            fa = self.frames.get(s.from_.target)
            if s.from_.kind != "body" or fa is not fb.parent or s.from_.angles is not None or \
                    not np.allclose(self.point(s.from_.at, c.path + ("from", "at")), fb.anchor):
                raise self.source.error(c.path + ("preload",), "preload 'flat' on a float needs 'from' to be "
                                        "the float's own anchor point")
            return tuple(sorted(fb.free))
        return (0, 1, 2, 3, 4, 5)

    def wire(self, c: Copy) -> WireInfo:
        w, src, path = c.item, self.source, c.path
        self.material(w.material, path + ("material",))
        material = self.model.materials.get(w.material) if w.material is not None else None
        mpath = ("materials", w.material)
        if w.youngs_modulus is not None:
            youngs = self.positive(w.youngs_modulus, path + ("youngs_modulus",), "youngs_modulus")
        else:
            youngs = self.positive(material.youngs_modulus, mpath + ("youngs_modulus",), "youngs_modulus")
        shear = 0.0
        if w.torsion and w.torsion_stiffness is None:
            if w.shear_modulus is not None:
                shear = self.positive(w.shear_modulus, path + ("shear_modulus",), "shear_modulus")
            elif material is not None and material.shear_modulus is not None:
                shear = self.positive(material.shear_modulus, mpath + ("shear_modulus",), "shear_modulus")
            elif material is not None and material.poisson_ratio is not None:
                nu = self.num(material.poisson_ratio, mpath + ("poisson_ratio",))
                shear = youngs / (2 * (1 + nu))
            else:
                raise src.error(path + ("torsion",), "torsion needs a shear_modulus (or the material's "
                                                     "poisson_ratio); or set torsion: false")
        width_axis = None
        if w.radius is not None:
            r = self.positive(w.radius, path + ("radius",), "radius")
            area, jt, jp = np.pi * r**2, np.pi * r**4 / 2, np.pi * r**4 / 2
            section = Section("round", radius=r)
            moments = (np.pi * r**4 / 4, np.pi * r**4 / 4)
        else:
            wd = self.positive(w.ribbon.width, path + ("ribbon", "width"), "ribbon width")
            th = self.positive(w.ribbon.thickness, path + ("ribbon", "thickness"), "ribbon thickness")
            a, b = max(wd, th), min(wd, th)
            area = wd * th
            jt = a * b**3 * (1 / 3 - 0.21 * (b / a) * (1 - (b / a) ** 4 / 12))  # Roark's rectangle
            jp = (wd * th**3 + th * wd**3) / 12
            section = Section("ribbon", width=wd, thickness=th)
            moments = (wd * th**3 / 12, th * wd**3 / 12)
            if w.ribbon.width_axis is not None:
                width_axis = self.unit(w.ribbon.width_axis, path + ("ribbon", "width_axis"), "width_axis")
        f1 = self.end_frame(w.from_, c, "from")
        f2 = self.end_frame(w.to, c, "to")
        clamps = []
        for which, end in (("from", w.from_), ("to", w.to)):
            if end.clamp is None:
                clamps.append(None)
                continue
            clamps.append(self.unit(end.clamp, path + (which, "clamp"), "clamp direction"))
        # the clamp point is the end's 'at'; keep the end frames at the body and move points in the term
        p1, p2 = np.zeros(3), np.zeros(3)
        if clamps[0] is not None and isinstance(f1, OffsetFrame):
            f1, p1 = f1.base, f1.at
        if clamps[1] is not None and isinstance(f2, OffsetFrame):
            f2, p2 = f2.base, f2.at
        bending_ends = {True: (1, 2), False: (), "from": (1,), "to": (2,)}[w.bending]
        loaded = None
        if w.length.loaded is not None:
            loaded = self.positive(w.length.loaded, path + ("length", "loaded"), "wire length")
            l0 = loaded
        else:
            l0 = self.positive(w.length.unstretched, path + ("length", "unstretched"), "wire length")
        neck = (0.0, 0.0, 0.0)
        bending_section = section
        if w.neck is not None:
            if w.radius is None:
                raise src.error(path + ("neck",), "necks are for round wires (give 'radius')")
            rn = self.positive(w.neck.radius, path + ("neck", "radius"), "neck radius")
            ln = self.positive(w.neck.length, path + ("neck", "length"), "neck length")
            neck = (np.pi * rn**2, ln, np.pi * rn**4 / 2)
            moments = (np.pi * rn**4 / 4, np.pi * rn**4 / 4)   # the wire bends in its necks
            bending_section = Section("round", radius=rn)
        term = WireStretch(f"wire {c.name}", f1, p1, f2, p2, youngs, area, l0,
                           shear_modulus=shear, torsion_constant=jt, polar_moment=jp, torsion=w.torsion,
                           bending_ends=bending_ends, bending_moments=moments, width_axis=width_axis,
                           neck_area=neck[0], neck_length=neck[1], neck_torsion_constant=neck[2],
                           clamp1=clamps[0], clamp2=clamps[1])
        if w.stiffness is not None:
            term.fixed_stiffness = self.positive(w.stiffness, path + ("stiffness",), "stiffness")
        if w.torsion_stiffness is not None:
            if not w.torsion:
                raise src.error(path + ("torsion_stiffness",), "torsion_stiffness with torsion: false")
            term.fixed_torsion_stiffness = self.positive(w.torsion_stiffness, path + ("torsion_stiffness",),
                                                         "torsion_stiffness")
        term.group = f"wire {c.base}"
        loss = w.loss if w.loss is not None else (material.loss if material is not None else None)
        if isinstance(loss, schema.WireLoss):
            refs = {"stretch": loss.stretch, "torsion": loss.torsion, "bending": loss.bending}
        else:
            refs = {"stretch": loss, "torsion": loss, "bending": loss}
        if not w.torsion:
            refs.pop("torsion")
        if not bending_ends:
            refs.pop("bending")
        term.losses = self.part_losses(refs, c, w.material, self.materials.get(w.material), section,
                                       w.temperature)
        if "bending" in term.losses:
            loss, ctx = term.losses["bending"]
            term.losses["bending"] = (loss, dataclasses.replace(ctx, section=bending_section))
        if w.neck is not None and 2 * neck[1] >= l0:
            raise src.error(path + ("neck", "length"), "the two necks are longer than the wire")
        nominal_length = _nominal_length(term, np.array(self.nominal), self.spec.order)
        if nominal_length < 1e-9:
            raise src.error(path, "wire has zero length: its two ends coincide in the nominal geometry")
        return WireInfo(c.name, term, loaded, nominal_length)


class _Placeholder(Frame):
    """Stands in for the support frame until its coordinates exist."""

    def __init__(self, name):
        self.name = name
        self.deps = ()


def _replace_parent(frame: FloatFrame, old, new):
    if frame.parent is old:
        frame.parent = new
        frame.deps = tuple(new.deps) + tuple(frame.free.values())
    elif isinstance(frame.parent, FloatFrame):
        _replace_parent(frame.parent, old, new)
        frame.deps = tuple(frame.parent.deps) + tuple(frame.free.values())


def _nominal_length(term: WireStretch, x: np.ndarray, order) -> float:
    from ..mechanics.kinematics import Context

    ctx = Context(x, term.deps, order)
    with np.errstate(divide="ignore", invalid="ignore"):
        return term.length(ctx)


def _root(frame: Frame) -> str:
    while isinstance(frame, (FloatFrame, OffsetFrame)):
        frame = frame.parent if isinstance(frame, FloatFrame) else frame.base
    return frame.name


def unsupported_bodies(model: CompiledModel) -> list[str]:
    """Bodies with no elastic path (wire or spring) to the support."""
    parent = {}

    def find(a):
        parent.setdefault(a, a)
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    def union(a, b):
        parent[find(a)] = find(b)

    for term in model.terms:
        owners = [_root(f) for f in term.owners()]
        for a, b in zip(owners, owners[1:]):
            union(a, b)
    root = find(model.support.id)
    return [b.id for b in model.bodies if find(b.id) != root]


SWITCHES = ("torsion", "bending", "losses", "dampers", "couplings")


def compile_model(source: Source, overrides: dict | None = None, without=()) -> CompiledModel:
    """Validate and compile parsed YAML into a numeric model.

    ``without`` switches terms off for this run (seed 000: bending "usually omitted for
    speed"; comparing with the old MATLAB models needs torsion off): any of "torsion"
    (wire torsion), "bending" (wire bending loss), "losses" (every loss), "dampers",
    "couplings" (inertial couplings).
    """
    unknown = set(without) - set(SWITCHES)
    if unknown:
        raise ModelError(f"--without: unknown term {', '.join(sorted(unknown))!r} (choose from {', '.join(SWITCHES)})")
    model = validate(source)
    params = resolve_parameters(model.parameters, overrides, source)
    compiled = _Compiler(source, model, params).run()
    for term in compiled.terms:
        if isinstance(term, WireStretch):
            if "torsion" in without:
                term.torsion = False
                term.losses = {k: v for k, v in term.losses.items() if k != "torsion"}
            if "bending" in without:
                term.bending_ends = ()
        if "losses" in without and getattr(term, "losses", None):
            term.losses = {}
    if "dampers" in without:
        compiled.dampers = []
    if "couplings" in without:
        compiled.inertias = [i for i in compiled.inertias if not isinstance(i, InertialCoupling)]
    return compiled
