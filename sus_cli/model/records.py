"""Declarative records validated by pydantic-core: the machinery under model/schema.py.

A record class lists its keys as annotated class attributes, as a pydantic model does
(``radius: Num | None = None``), with :class:`Field` for a key whose name in the file is not a
Python name or for length limits, :class:`Before` for a conversion before validation and
:func:`check` for a check of the whole record after it. The first validation of a class
translates its annotations into the core schema pydantic would generate for the same
declarations, and pydantic-core (pydantic's own validator, which ``import pydantic``
already loads) validates against it, so the values and every error (type, location,
message) are pydantic's. ``tests/test_schema.py`` checks the translation against pydantic's
on every class.

Why not pydantic's BaseModel itself: building its model classes cost ~110 ms at every
start of ``sus`` (the importing of pydantic's machinery and the classes' construction), a
sixth of ``sus modes quad``; this translation costs ~3 ms, on first use.
"""

from __future__ import annotations

import types
import typing

from pydantic_core import SchemaValidator, core_schema

_REQUIRED = object()
# what pydantic-core sets on every instance it builds
_CORE_ATTRIBUTES = ("__dict__", "__pydantic_extra__", "__pydantic_fields_set__", "__pydantic_private__")
_CONFIG = {"extra_fields_behavior": "forbid", "validate_by_alias": True, "validate_by_name": True}


class Field:
    """A key's default, its name in the file (``alias``) and its length limits (lists)."""

    def __init__(self, default=_REQUIRED, *, alias: str | None = None, min_length: int | None = None,
                 max_length: int | None = None):
        self.default, self.alias = default, alias
        self.min_length, self.max_length = min_length, max_length

    @property
    def required(self) -> bool:
        return self.default is _REQUIRED


class Before:
    """A function applied to the raw value before it is validated (``Annotated[str, Before(f)]``)."""

    def __init__(self, function):
        self.function = function


def check(method):
    """Mark a method ``check(self) -> self`` that validates the whole record after its keys
    (pydantic's ``model_validator(mode="after")``); a ValueError it raises is a located error."""
    method.record_check = True
    return method


class Record:
    """A validated record: its keys are attributes. ``model_validate`` and ``model_dump`` have
    pydantic's names and meaning (the parts of them sus uses)."""

    __slots__ = _CORE_ATTRIBUTES

    def __init__(self, **data):
        """A validated record from keyword arguments, defaults for the rest (``Support()``)."""
        validated = type(self).model_validate(data)
        for name in _CORE_ATTRIBUTES:
            object.__setattr__(self, name, getattr(validated, name))

    @classmethod
    def model_validate(cls, data):
        """Validate raw data (dicts, lists, numbers, strings); raises pydantic_core.ValidationError."""
        validator = cls.__dict__.get("_validator")
        if validator is None:
            validator = cls._validator = SchemaValidator(core_schema_of(cls))
        return validator.validate_python(data)

    @classmethod
    def fields(cls) -> dict[str, tuple]:
        """Each key: (type annotation, Field). In declaration order, a base class's keys first."""
        found = cls.__dict__.get("_fields")
        if found is None:
            hints = typing.get_type_hints(cls, include_extras=True)
            found = {}
            for name, hint in hints.items():
                if name.startswith("_"):
                    continue
                default = next((k.__dict__[name] for k in cls.__mro__ if name in k.__dict__), _REQUIRED)
                found[name] = (hint, default if isinstance(default, Field) else Field(default))
            cls._fields = found
        return found

    def model_dump(self, *, by_alias: bool = False, exclude=(), exclude_none: bool = False,
                   warnings: bool = True) -> dict:
        """The record as plain data (new lists and dicts), as pydantic's ``model_dump``: every key,
        by its file name with ``by_alias``; ``exclude_none`` leaves out the keys whose value is None
        (at every level of records, not inside free-form dicts). ``warnings`` is accepted for
        pydantic's signature; there are none."""
        out = {}
        for name, (_, spec) in type(self).fields().items():
            value = getattr(self, name)
            if name in exclude or (exclude_none and value is None):
                continue
            out[spec.alias if by_alias and spec.alias else name] = _dump(value, by_alias, exclude_none)
        return out

    def __eq__(self, other):
        return type(self) is type(other) and all(getattr(self, n) == getattr(other, n) for n in self.fields())

    __hash__ = None   # mutable, as pydantic's models (and so defaults are copied, not shared)

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(f'{n}={getattr(self, n)!r}' for n in self.fields())})"


def _dump(value, by_alias, exclude_none):
    if isinstance(value, Record):
        return value.model_dump(by_alias=by_alias, exclude_none=exclude_none)
    if isinstance(value, (list, tuple)):
        return [_dump(v, by_alias, exclude_none) for v in value]
    if isinstance(value, dict):
        return {k: _dump(v, by_alias, exclude_none) for k, v in value.items()}
    return value


def _ref(cls) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


class _Translation:
    """Type annotations → pydantic-core schemas, each record class once (as a definition, so
    recursive records such as LossSpec work, and shared by the validators of all classes)."""

    def __init__(self):
        self.done: dict[str, dict] = {}
        self.hints: dict = {}

    def definitions(self, cls) -> list[dict]:
        """The definitions of ``cls`` and of every record translated so far (a superset of what
        ``cls`` refers to: pydantic-core ignores the rest)."""
        self.record(cls)
        return list(self.done.values())

    def record(self, cls) -> dict:
        ref = _ref(cls)
        if ref not in self.done:
            self.done[ref] = {}   # placeholder: a record that refers to itself finds its ref
            fields = {}
            for name, (hint, spec) in cls.fields().items():
                schema = _limited(self.of(hint), spec)
                if not spec.required:
                    schema = core_schema.with_default_schema(schema, default=spec.default)
                fields[name] = core_schema.model_field(schema, validation_alias=spec.alias,
                                                       serialization_alias=spec.alias)
            schema = core_schema.model_schema(
                cls, core_schema.model_fields_schema(fields, model_name=cls.__name__, computed_fields=[]),
                custom_init=False, root_model=False, config={**_CONFIG, "title": cls.__name__})
            for method in checks(cls):
                schema = core_schema.no_info_after_validator_function(method, schema)
            schema["ref"] = ref
            self.done[ref] = schema
        return core_schema.definition_reference_schema(ref)

    def of(self, hint) -> dict:
        try:
            return self.hints[hint]
        except KeyError:
            schema = self.hints[hint] = self._of(hint)
            return schema
        except TypeError:   # an unhashable annotation (a list in Literal)
            return self._of(hint)

    def _of(self, hint) -> dict:
        origin, args = typing.get_origin(hint), typing.get_args(hint)
        if origin is typing.Annotated:
            schema = self.of(args[0])
            for meta in hint.__metadata__:
                if isinstance(meta, Before):
                    schema = core_schema.no_info_before_validator_function(meta.function, schema)
                elif isinstance(meta, Field):
                    schema = _limited(schema, meta)
                else:
                    raise TypeError(f"unknown annotation {meta!r}")
            return schema
        if origin in (typing.Union, types.UnionType):
            kept = [a for a in args if a is not type(None)]
            schema = self.of(kept[0]) if len(kept) == 1 else core_schema.union_schema([self.of(a) for a in kept])
            return core_schema.nullable_schema(schema) if len(kept) < len(args) else schema
        if origin is typing.Literal:
            return core_schema.literal_schema(list(args))
        if origin is list:
            return core_schema.list_schema(self.of(args[0]))
        if origin is dict or hint is dict:
            keys, values = args or (typing.Any, typing.Any)
            return core_schema.dict_schema(self.of(keys), self.of(values))
        if isinstance(hint, type) and issubclass(hint, Record):
            return self.record(hint)
        simple = {str: core_schema.str_schema, float: core_schema.float_schema, int: core_schema.int_schema,
                  bool: core_schema.bool_schema, typing.Any: core_schema.any_schema}
        if hint in simple:
            return simple[hint]()
        raise TypeError(f"no schema for the annotation {hint!r}")


_TRANSLATION = _Translation()


def core_schema_of(cls) -> dict:
    """The pydantic-core schema of a record class (its definitions and a reference to it)."""
    return core_schema.definitions_schema(core_schema.definition_reference_schema(_ref(cls)),
                                          _TRANSLATION.definitions(cls))


def _limited(schema: dict, spec: Field) -> dict:
    limits = {"min_length": spec.min_length, "max_length": spec.max_length}
    return {**schema, **{k: v for k, v in limits.items() if v is not None}}


def checks(cls) -> list:
    """The check methods of a record class, a base class's first."""
    seen, out = set(), []
    for klass in reversed(cls.__mro__):   # as pydantic orders model validators
        for name, value in klass.__dict__.items():
            if getattr(value, "record_check", False) and name not in seen:
                seen.add(name)
                out.append(getattr(cls, name))
    return out
