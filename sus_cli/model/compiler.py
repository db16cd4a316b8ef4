"""Schema → compiled model: the orchestration of one compilation.

Parameters are resolved, the coordinates and frames laid out (:mod:`.topology`), mirrored
elements expanded (:mod:`.mirroring`), and every element built by its own builder
(:mod:`.builders`, :mod:`.wires`) with its materials and losses (:mod:`.materials`).
Switches of a run (``without``) and a temperature override are decided by the builders,
so the compiled terms are final.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError
from ..mechanics.elements import HeatLink
from . import builders, schema
from .compiled import CompiledModel
from .conventions import FRAMES
from .copies import expression_names, fresh_name
from .files import Source
from .materials import Materials
from .mirroring import Copy, expand
from .parameters import resolve_parameters
from .plausibility import plausibility_warnings
from .quantities import Quantities
from .topology import Topology, unsupported_bodies
from .validate import validate
from .wires import wire

SWITCHES = ("torsion", "bending", "losses", "dampers", "couplings", "violin")


def compile_model(source: Source, overrides: dict | None = None, without=(), temperature: float | None = None,
                  copy_overrides: dict | None = None, validated=None, base: CompiledModel | None = None
                  ) -> CompiledModel:
    """Validate and compile parsed YAML into a numeric model.

    ``overrides`` replace parameter values or expressions (dependants are re-evaluated).
    ``without`` switches terms off for this run (Barton's toolkit omits bending "for speed";
    comparing with the old MATLAB models needs torsion off): any of "torsion" (wire torsion),
    "bending" (wire bending loss), "losses" (every loss), "dampers", "couplings" (inertial
    couplings), "violin" (the wires' mass: every wire massless). ``temperature`` (K) replaces
    the model's and every element's temperature.
    ``copy_overrides`` gives one copy of an element its own parameter values
    (``{"UIM.+x-y": {"d0": 0.0015}}``, see :mod:`.copies`).
    ``validated``: the schema of ``source`` as :func:`~.validate.validate` returned it, when the
    caller compiles one source many times (a study's variants; compiling never changes it).
    ``base``: a model compiled from the same ``validated`` schema with the same ``without`` and
    ``temperature`` (a study's nominal model): only the elements a changed parameter reaches are
    built again, the rest are shared with it (:func:`_rebuild`; the same numbers, to the bit, as a
    full compilation). Per-copy values of wires, heat links, dampers and actuators rebuild those
    copies; when a changed parameter reaches the layout (frames, coordinates, blades, floats,
    springs, materials), or a per-copy value another copy, it compiles in full.
    """
    without = frozenset(without)
    unknown = without - set(SWITCHES)
    if unknown:
        raise ModelError(f"without: unknown term {', '.join(sorted(unknown))!r} (choose from {', '.join(SWITCHES)})")
    if temperature is not None and not temperature > 0:
        raise ModelError(f"temperature must be positive (got {temperature:g} K)")
    model = validate(source) if validated is None else validated
    expand_copies = _expansions(model) if validated is not None else expand
    params = resolve_parameters(model.parameters, overrides, source)
    namespace, renames = _copy_parameters(model, source, params, overrides, copy_overrides)
    if base is not None and validated is not None:
        rebuilt = _rebuild(base, model, source, params, namespace, renames, expand_copies, without, temperature)
        if rebuilt is not None:
            return rebuilt
    q = Quantities(source, namespace, FRAMES[model.frame])
    gravity = q.positive(model.gravity, ("gravity",), "gravity")
    g_vector = np.array([0.0, 0.0, -gravity])
    model_temperature = temperature if temperature is not None else \
        q.positive(model.temperature, ("temperature",), "temperature")
    mats = Materials(q, model, model_temperature, temperature, lossless="losses" in without)
    topo = Topology(q, model)

    # coordinates: bodies (vars) first, then floats and blade tips, then the support (params)
    bodies = topo.bodies()
    blade_copies = expand_copies("blades", model.blades, schema.Blade, source, model.frame, renames=renames)
    float_copies = expand_copies("floats", model.floats, schema.Float, source, model.frame, key="id", renames=renames)
    blade_kind = {c.name: c.item.model or model.blade_model for c in blade_copies}
    float_names = topo.floats(float_copies, blade_copies, blade_kind)
    float_names += topo.full_blade_tips(blade_copies, blade_kind, bodies)
    support = topo.support()

    terms, inertias = [], []
    if model.angular_velocity == "sumcon" and model.frame != "virgo":   # its Ω is for SUMCON's rotation order
        raise source.error(("angular_velocity",), "angular_velocity: sumcon (SUMCON's approximation) needs frame: virgo")
    for body in bodies:
        weight, inertia = builders.body_terms(body, g_vector, model.angular_velocity)
        terms.append(weight)
        inertias.append(inertia)
    springs = []
    for c in blade_copies:
        spring, weights, tip_inertias = builders.blade(c, blade_kind[c.name], topo, mats, g_vector)
        springs.append(spring)
        terms += weights
        inertias += tip_inertias
    springs += [builders.spring(c, topo, mats)
                for c in expand_copies("springs", model.springs, schema.Spring, source, model.frame, renames=renames)]
    couplings = [builders.inertial_coupling(k, ic, topo) for k, ic in enumerate(model.inertial_couplings)]
    pendulum_terms = []
    for k, ip in enumerate(model.inverted_pendulums):
        legs, percussion = builders.inverted_pendulum(Copy(ip.name, ip.name, {}, ip, ("inverted_pendulums", k)),
                                                      topo, mats, g_vector)
        pendulum_terms += legs
        couplings += percussion
    terms += springs + pendulum_terms
    wire_copies = expand_copies("wires", model.wires, schema.Wire, source, model.frame, renames=renames)
    wires = [wire(c, topo, mats, without) for c in wire_copies]
    terms += [w.term for w in wires]
    link_copies = expand_copies("heat_links", model.heat_links, schema.HeatLink, source, model.frame, renames=renames)
    terms += [builders.heat_link(c, topo, mats) for c in link_copies]
    damper_copies = expand_copies("dampers", model.dampers, schema.Damper, source, model.frame, renames=renames)
    dampers = [builders.damper(c, topo, mats) for c in damper_copies]
    actuator_copies = expand_copies("actuators", model.actuators, schema.Actuator, source, model.frame,
                                    renames=renames)
    actuators = [builders.actuator(c, topo) for c in actuator_copies]

    compiled = CompiledModel(
        name=model.name, description=model.description, file=source.file, frame=model.frame,
        order=q.convention.order, parameters=params, gravity=gravity, coordinates=topo.coordinates,
        nominal=np.array(topo.nominal), frames=topo.frames, bodies=bodies, support=support,
        terms=terms, wires=wires, springs=springs, blades=[c.name for c in blade_copies],
        floats=float_names, dampers=[] if "dampers" in without else dampers,
        inertias=inertias + ([] if "couplings" in without else couplings), actuators=actuators,
        temperature=model_temperature, named_inputs=dict(model.inputs), named_outputs=dict(model.outputs),
        materials=mats.values)
    if copy_overrides:
        known = {c.name for c in blade_copies + float_copies} | {w.name for w in wires} | \
            {s.name for s in springs} | {d.name for d in dampers} | {a.name for a in actuators}
        unknown = sorted(set(copy_overrides) - known)
        if unknown:
            raise ModelError(f"per-copy override of unknown element copy '{unknown[0]}' "
                             f"(copies: {', '.join(sorted(known))})", file=source.file)
    compiled.unsupported = unsupported_bodies(terms, bodies, support.id)
    compiled.warnings = plausibility_warnings(compiled)
    if not copy_overrides:
        compiled.build = Build(model, id(source), without, temperature, topo, _layout_names(model), {
            "wires": [(c, expression_names(_fields(c))) for c in wire_copies],
            "heat_links": [(c, expression_names(_fields(c))) for c in link_copies],
            "dampers": [(c, expression_names(_fields(c))) for c in damper_copies],
            "actuators": [(c, expression_names(_fields(c))) for c in actuator_copies]}, _body_names(model))
    return compiled


# sections whose elements can be rebuilt one by one (nothing else refers to them while compiling),
# and the fields of a body that only its own weight and inertia read
ELEMENT_SECTIONS = ("wires", "heat_links", "dampers", "actuators")
BODY_NUMBERS = ("mass", "inertia")


@dataclass
class Build:
    """What a compilation leaves for a later one of the same schema (``compile_model(base=)``):
    the layout it built and, per rebuildable element copy, the names its expressions use."""

    schema: object
    source: int                 # id of the Source
    without: frozenset
    temperature: float | None
    topology: Topology
    layout_names: set           # names used by everything except the element sections and bodies' numbers
    copies: dict                # section -> [(copy, names its fields use)], in model order
    body_names: list = field(default_factory=list)   # per body, the names its mass and inertia use


def _fields(c: Copy) -> dict:
    return c.item.model_dump(by_alias=True, exclude_none=True, warnings=False)


def _body_names(model) -> list[set[str]]:
    """Per body, every name its mass and inertia use: a body none of whose names changed keeps its
    weight and inertia (the same numbers)."""
    data = model.model_dump(by_alias=True, exclude_none=True, warnings=False)
    return [expression_names({k: v for k, v in b.items() if k in BODY_NUMBERS}) for b in data.get("bodies", [])]


def _layout_names(model) -> set[str]:
    """Every name used by the schema outside the rebuildable element sections and the bodies'
    masses and inertias (parameter definitions excluded: a changed value is seen where it is used)."""
    data = model.model_dump(by_alias=True, exclude_none=True, warnings=False)
    for key in ELEMENT_SECTIONS + ("parameters",):
        data.pop(key, None)
    data["bodies"] = [{k: v for k, v in b.items() if k not in BODY_NUMBERS} for b in data.get("bodies", [])]
    return expression_names(data)


def _rebuild(base: CompiledModel, model, source: Source, params: dict, namespace: dict, renames: dict,
             expand_copies, without, temperature):
    """``base`` with new parameter values: the weights and inertias of the bodies whose mass or
    inertia uses a changed parameter, and the elements whose expressions use a changed parameter
    (or a copy's own value), built again by the same builders
    on ``base``'s frames, every other term shared with ``base``; None when the layout itself
    changes (compile in full)."""
    build = base.build
    if (build is None or build.schema is not model or build.source != id(source) or build.without != without
            or build.temperature != temperature or set(params) != set(base.parameters)):
        return None
    element_copies = {c.name for copies in build.copies.values() for c, _ in copies}
    if not set(renames) <= element_copies:   # a blade's or float's own values: the layout (or unknown)
        return None
    changed = {name for name, value in namespace.items()
               if name not in base.parameters or value != base.parameters[name]}
    if changed & build.layout_names:
        return None
    q = Quantities(source, namespace, FRAMES[model.frame])
    topo = copy.copy(build.topology)   # the same frames and copies; expressions read the new values
    topo.q = q
    model_temperature = base.temperature
    # the materials and named losses use no changed name (they are the layout's), so their numbers
    # are base's: read again (with the new names, for the elements' own losses) only for an element
    mats = None
    replaced = {}   # id(old term or inertia) -> new one
    bodies = []
    g_vector = np.array([0.0, 0.0, -base.gravity])
    # the full compilation puts the bodies' weights and inertias first, in body order
    for i, (b, info, old_weight, old_inertia) in enumerate(zip(model.bodies, base.bodies, base.terms, base.inertias)):
        if old_weight.frame is not info.frame or old_inertia.frame is not info.frame:
            return None
        if i < len(build.body_names) and not build.body_names[i] & changed:   # its numbers are base's
            bodies.append(info)
            continue
        path = ("bodies", i)
        body = dataclasses.replace(info, mass=q.positive(b.mass, path + ("mass",), "mass"),
                                   inertia=q.inertia(b.inertia, path + ("inertia",)))
        bodies.append(body)
        weight, inertia = builders.body_terms(body, g_vector, model.angular_velocity)
        replaced[id(old_weight)], replaced[id(old_inertia)] = weight, inertia
    old_elements = {"wires": base.wires, "dampers": base.dampers, "actuators": base.actuators,
                    "heat_links": [t for t in base.terms if type(t) is HeatLink]}
    new_elements = {}
    classes = {"wires": schema.Wire, "heat_links": schema.HeatLink, "dampers": schema.Damper,
               "actuators": schema.Actuator}
    for section, copies in build.copies.items():
        old = old_elements[section]
        if section == "dampers" and "dampers" in without:
            old = [None] * len(copies)
        own = [c for c, _ in copies]
        if renames:   # the copies as the full compilation expands them: those with own values renamed
            own = expand_copies(section, getattr(model, section), classes[section], source, model.frame,
                                key="name", renames=renames)
        if len(old) != len(copies) or len(own) != len(copies):
            return None
        new = []
        for (c, names), mine, element in zip(copies, own, old):
            if mine.name != c.name:
                return None
            if renames.get(c.name) or names & changed:
                if mats is None:
                    mats = Materials(q, model, model_temperature, temperature, lossless="losses" in without)
                element = _build_element(section, mine, topo, mats, without)
            new.append(element)
        new_elements[section] = new
    for w_old, w_new in zip(base.wires, new_elements["wires"]):
        replaced[id(w_old.term)] = w_new.term
    for old, new in zip(old_elements["heat_links"], new_elements["heat_links"]):
        replaced[id(old)] = new
    compiled = dataclasses.replace(
        base, parameters=params, bodies=bodies, terms=[replaced.get(id(t), t) for t in base.terms],
        springs=list(base.springs),
        wires=new_elements["wires"], dampers=base.dampers if "dampers" in without else new_elements["dampers"],
        inertias=[replaced.get(id(t), t) for t in base.inertias], actuators=new_elements["actuators"],
        materials=base.materials if mats is None else mats.values)
    compiled.warnings = plausibility_warnings(compiled)
    return compiled


def _build_element(section: str, c: Copy, topo: Topology, mats: Materials, without):
    if section == "wires":
        return wire(c, topo, mats, without)
    if section == "heat_links":
        return builders.heat_link(c, topo, mats)
    if section == "dampers":
        return builders.damper(c, topo, mats)
    return builders.actuator(c, topo)


def _copy_parameters(model, source, params, overrides, copy_overrides):
    """The namespace of the model's numbers and each copy's renames: a copy with its own
    parameter values sees every parameter they change under a fresh name (:mod:`.copies`)."""
    if not copy_overrides:
        return params, {}
    namespace, renames = dict(params), {}
    for copy_name, values in copy_overrides.items():
        own = resolve_parameters(model.parameters, {**(overrides or {}), **values}, source)
        mapping = {}
        for name, value in own.items():
            if value != params[name]:
                mapping[name] = fresh_name(name, copy_name, namespace)
                namespace[mapping[name]] = value
        renames[copy_name] = mapping
    return namespace, renames


_EXPANDED: dict = {}   # id(schema) -> (schema, {(section, renames): copies}), for the schemas of running studies
MAX_SCHEMAS = 8


def _expansions(model):
    """:func:`~.mirroring.expand` of one validated schema, memoised: a study compiles its schema
    for every variant, and the copies depend only on the schema and the copies' renames (the
    numbers in them are expressions, evaluated per variant)."""
    entry = _EXPANDED.get(id(model))
    if entry is None or entry[0] is not model:
        if len(_EXPANDED) >= MAX_SCHEMAS:
            _EXPANDED.clear()
        entry = _EXPANDED[id(model)] = (model, {})
    memo = entry[1]

    def copies(section, items, cls, source, frame, key="name", renames=None):
        renamed = frozenset((name, frozenset(mapping.items())) for name, mapping in (renames or {}).items())
        k = (section, id(source), frame, key, renamed)
        if k not in memo:
            memo[k] = expand(section, items, cls, source, frame, key=key, renames=renames)
        return memo[k]

    return copies
