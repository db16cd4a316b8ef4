"""Schema → compiled model: the orchestration of one compilation.

Parameters are resolved, the coordinates and frames laid out (:mod:`.topology`), mirrored
elements expanded (:mod:`.mirroring`), and every element built by its own builder
(:mod:`.builders`, :mod:`.wires`) with its materials and losses (:mod:`.materials`).
Switches of a run (``without``) and a temperature override are decided by the builders,
so the compiled terms are final.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from . import builders, schema
from .compiled import CompiledModel
from .conventions import FRAMES
from .copies import fresh_name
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
                  copy_overrides: dict | None = None, validated=None) -> CompiledModel:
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
    wires = [wire(c, topo, mats, without) for c in expand_copies("wires", model.wires, schema.Wire, source, model.frame, renames=renames)]
    terms += [w.term for w in wires]
    terms += [builders.heat_link(c, topo, mats)
              for c in expand_copies("heat_links", model.heat_links, schema.HeatLink, source, model.frame, renames=renames)]
    dampers = [builders.damper(c, topo, mats)
               for c in expand_copies("dampers", model.dampers, schema.Damper, source, model.frame, renames=renames)]
    actuators = [builders.actuator(c, topo)
                 for c in expand_copies("actuators", model.actuators, schema.Actuator, source, model.frame, renames=renames)]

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
    return compiled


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
