"""The model-file schema (model/records.py) against pydantic itself.

The schema's classes are records that pydantic-core validates against a core schema
translated from their annotations (to keep pydantic's model construction off the start-up
path). Here pydantic builds its own BaseModel twin of every class from the same
declarations, and the two must agree: the same core schema (normalised: references inlined,
metadata dropped), and the same values and errors on every bundled and test model, on
thousands of mutated ones and on the parts the mirroring validates one at a time.
"""

import copy
import math
import typing
from dataclasses import replace
from pathlib import Path

import pydantic
import pytest
from pydantic_core import ValidationError

from sus_cli.model import records, schema
from sus_cli.model.files import parse_yaml, read_yaml
from sus_cli.model.validate import pydantic_error

ROOT = Path(__file__).resolve().parents[1]
RECORDS = [v for v in vars(schema).values() if isinstance(v, type) and issubclass(v, records.Record)
           and v not in (records.Record, schema.Base)]
MODEL_FILES = sorted([*ROOT.glob("models/*.yaml"), *ROOT.glob("tests/data/*.yaml"),
                      *ROOT.glob("docs/examples/**/*.yaml")])


# --- pydantic's twin of each record class, built from the same declarations ---

def _twin_hint(hint, twins):
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is typing.Annotated:
        meta = []
        for m in hint.__metadata__:
            if isinstance(m, records.Before):
                meta.append(pydantic.BeforeValidator(m.function))
            else:
                meta.append(pydantic.Field(min_length=m.min_length, max_length=m.max_length))
        return typing.Annotated[(_twin_hint(args[0], twins), *meta)]
    if origin in (typing.Union, __import__("types").UnionType):
        return typing.Union[tuple(_twin_hint(a, twins) for a in args)]
    if origin is list:
        return list[_twin_hint(args[0], twins)]
    if origin is dict:
        return dict[_twin_hint(args[0], twins), _twin_hint(args[1], twins)]
    if isinstance(hint, type) and issubclass(hint, records.Record):
        return _twin(hint, twins)
    return hint


def _twin(cls, twins):
    if cls.__name__ in twins:
        return twins[cls.__name__] or cls.__name__   # a class being built: a forward reference
    twins[cls.__name__] = None
    fields = {}
    for name, (hint, spec) in cls.fields().items():
        default = ... if spec.required else spec.default
        if isinstance(default, records.Record):
            default = _twin(type(default), twins).model_validate(default.model_dump())
        fields[name] = (_twin_hint(hint, twins), pydantic.Field(default, alias=spec.alias, min_length=spec.min_length,
                                                                max_length=spec.max_length))
    namespace = {"__annotations__": {n: hint for n, (hint, _) in fields.items()},
                 **{n: field for n, (_, field) in fields.items()},
                 "model_config": pydantic.ConfigDict(extra="forbid", populate_by_name=True, defer_build=True),
                 **{f"check_{i}": pydantic.model_validator(mode="after")(f) for i, f in enumerate(records.checks(cls))}}
    model = type(cls.__name__, (pydantic.BaseModel,), namespace)
    for prop in ("kind", "target"):   # End's properties, used by nothing here but kept alike
        if prop in cls.__dict__:
            setattr(model, prop, cls.__dict__[prop])
    twins[cls.__name__] = model
    return model


@pytest.fixture(scope="module")
def twins():
    made = {}
    for cls in RECORDS:
        _twin(cls, made)
    for model in made.values():
        model.model_rebuild(_types_namespace=made)
    return made


# --- core schemas, normalised ---

def _normal(schema, defs, stack=()):
    """A comparable form: definition references inlined (a recursive one named), classes and
    functions by name, defaults as plain data, metadata and refs dropped."""
    if isinstance(schema, list):
        return [_normal(s, defs, stack) for s in schema]
    if not isinstance(schema, dict):
        if isinstance(schema, type):
            return schema.__name__
        if callable(schema):
            return schema.__qualname__
        return schema
    if schema.get("type") == "definitions":
        for d in schema["definitions"]:
            defs[d["ref"]] = d
        return _normal(schema["schema"], defs, stack)
    if schema.get("type") == "definition-ref":
        ref = schema["schema_ref"]
        if ref in stack:
            return ("recursive", ref.split(":")[0].rsplit(".", 1)[-1])
        return _normal(defs[ref], defs, stack + (ref,))
    out = {}
    for key, value in schema.items():
        if key in ("metadata", "ref", "serialization"):
            continue
        if key == "default" and hasattr(value, "model_dump"):
            value = value.model_dump()
        out[key] = _normal(value, defs, stack + ((schema["ref"],) if "ref" in schema else ()))
    return out


def _pydantic_core_schema(model):
    return model.__pydantic_core_schema__


def _record_core_schema(cls):
    return records.core_schema_of(cls)


@pytest.mark.parametrize("cls", RECORDS, ids=lambda c: c.__name__)
def test_core_schema_is_pydantics(cls, twins):
    ours = _normal(_record_core_schema(cls), {})
    theirs = _normal(_pydantic_core_schema(twins[cls.__name__]), {})
    assert ours == theirs


# --- behaviour: values and errors ---

def _branchless(data, loc):
    """An error location with pydantic-core's union-branch tags (``str``, ``function-after[...]``,
    whose spelling depends on how the schema's definitions are laid out) as ``<branch>``; the
    CLI drops them (model/validate.py)."""
    out, node = [], data
    for part in loc:
        if isinstance(node, dict) and part in node or isinstance(node, list) and isinstance(part, int) \
                and part < len(node):
            node = node[part]
            out.append(part)
        else:
            out.append(part if isinstance(part, int) or part in ("from_",) else "<branch>")
            node = None
    return tuple(out)


def _outcome(cls, data, source=None):
    try:
        return "ok", cls.model_validate(data).model_dump(by_alias=True, exclude_none=True, warnings=False)
    except ValidationError as exc:
        raw = [(e["type"], _branchless(data, e["loc"]), e["msg"]) for e in exc.errors()]
        if source is None:
            return "error", raw
        first = pydantic_error(replace(source, data=data), exc, ())   # what the user sees
        return "error", raw, [str(e) for e in [first, *first.others]]


def _same(data, twins, cls=schema.ModelFile, source=None):
    ours, theirs = _outcome(cls, data, source), _outcome(twins[cls.__name__], data, source)
    assert ours == theirs
    return ours


@pytest.mark.parametrize("path", MODEL_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_model_files_validate_as_with_pydantic(path, twins):
    source = read_yaml(path)
    data = source.data
    _same(data, twins, source=source)
    for section, cls in [("blades", schema.Blade), ("wires", schema.Wire), ("springs", schema.Spring),
                         ("floats", schema.Float), ("dampers", schema.Damper)]:
        for item in data.get(section, []) if isinstance(data, dict) else []:
            _same(item, twins, cls)


BAD_VALUES = [None, True, "x", 3, 2.5, float("nan"), 10**400, [], [1, 2], [[1, 2, 3]] * 3, {}, {"unknown": 1}]


def _leaves(data, path=()):
    yield path
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _leaves(v, path + (i,))


def _replaced(data, path, value):
    """``data`` with the value at ``path`` replaced (new containers along the path only)."""
    if not path:
        return value
    out = copy.copy(data)
    out[path[0]] = _replaced(data[path[0]], path[1:], value)
    return out


@pytest.mark.parametrize("name", ["quad", "toy"])
def test_mutated_models_validate_as_with_pydantic(name, twins):
    """Every key of a bundled model replaced by each of a dozen wrong (or right) values."""
    source = read_yaml(ROOT / "models" / f"{name}.yaml")
    data = source.data
    outcomes = {"ok": 0, "error": 0}
    for path in list(_leaves(data))[1:]:
        for value in BAD_VALUES:
            outcomes[_same(_replaced(data, path, value), twins, source=source)[0]] += 1
    for key in ("bogus", "from_", "from"):   # unknown keys; a key by its Python name
        outcomes[_same({**data, key: 1}, twins, source=source)[0]] += 1
    assert outcomes["ok"] > 100 and outcomes["error"] > 1000   # both kinds of outcome were compared


def test_errors_carry_pydantics_messages():
    """Spot checks of messages the CLI shows (independent of the twin)."""
    src = parse_yaml("name: m\nbodies: [{id: 1, mass: x, inertia: [1, 2], position: [0, 0, 0], colour: red}]\n")
    with pytest.raises(ValidationError) as exc:
        schema.ModelFile.model_validate(src.data)
    found = {(e["type"], e["loc"]) for e in exc.value.errors()}
    assert ("extra_forbidden", ("bodies", 0, "colour")) in found
    assert any(t == "too_short" and loc[:3] == ("bodies", 0, "inertia") for t, loc in found)
    messages = [e["msg"] for e in exc.value.errors()]
    assert "Extra inputs are not permitted" in messages


def test_records_dump_and_defaults():
    a = schema.End.model_validate({"body": 3})
    b = schema.End.model_validate({"body": 3})
    assert a.body == "3" and a.at == [0, 0, 0] and a.kind == "body" and a.target == "3"
    assert a.at is not b.at            # mutable defaults are copied, as pydantic's
    assert a == b and a != schema.End.model_validate({"body": 4})
    w = schema.Wire.model_validate({"name": "w", "from": {"body": "00"}, "to": {"body": 1}, "radius": 1e-4,
                                    "material": "steel", "length": {"loaded": 1}})
    dumped = w.model_dump(by_alias=True, exclude={"mirror", "copies"}, exclude_none=True)
    assert dumped["from"] == {"body": "00", "at": [0, 0, 0]} and "mirror" not in dumped and "ribbon" not in dumped
    assert w.model_dump()["from_"]["blade"] is None
    assert schema.ModelFile.model_validate({"name": "m", "bodies": [{"id": 1, "mass": 1, "inertia": [1, 1, 1],
                                                                     "position": [0, 0, 0]}]}).support.id == "00"
    assert math.isfinite(w.radius)
