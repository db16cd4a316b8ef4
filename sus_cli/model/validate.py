"""Raw model data → the validated schema, with every error at its file:line:column.

pydantic reports errors against its own locations (union-branch tags, ``from_`` for
``from``); they are mapped back onto the key paths of the file, so each error names the
file, line, column and dotted key of the value that is wrong.
"""

from __future__ import annotations

from pydantic_core import ValidationError   # pydantic.ValidationError itself, without pydantic's import

from ..errors import ModelError
from . import schema
from .files import Source, format_path


def validate(source: Source) -> schema.ModelFile:
    """Validate raw data against the schema; the first error becomes a ModelError with position."""
    if not isinstance(source.data, dict):
        raise source.error((), "a model file is a mapping of keys (name, bodies, wires, ...)")
    try:
        return schema.ModelFile.model_validate(source.data)
    except ValidationError as exc:
        raise pydantic_error(source, exc, ()) from None


def pydantic_error(source: Source, exc: ValidationError, prefix: tuple) -> ModelError:
    """The first validation error as a ModelError; all of them ride along as ``.others``."""
    errors = [_one_error(source, err, prefix) for err in exc.errors()]
    seen, unique = set(), []
    for e in errors:  # a union reports one error per branch at the same key: keep the first
        if (e.line, e.column, e.key) not in seen:
            seen.add((e.line, e.column, e.key))
            unique.append(e)
    first = unique[0]
    first.others = unique[1:]
    return first


def _one_error(source: Source, err: dict, prefix: tuple) -> ModelError:
    # drop union-branch tags (e.g. 'float', 'str', 'function-after[...]') that are not real keys;
    # a missing or unknown key is the last part of the location (never a tag)
    kind = err["type"]
    named_key = kind in ("missing", "extra_forbidden") and err["loc"] and isinstance(err["loc"][-1], str)
    loc = []
    node = _at(source.data, prefix)
    for part in err["loc"][:-1] if named_key else err["loc"]:
        part = "from" if part == "from_" else part
        if isinstance(node, dict) and part in node:
            node = node[part]
            loc.append(part)
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
            loc.append(part)
    if named_key:
        loc.append("from" if err["loc"][-1] == "from_" else err["loc"][-1])
    path = prefix + tuple(loc)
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
                shown = repr(value)
                message += f" (got {shown if len(shown) <= 60 else shown[:60] + '...'})"
        path_for_pos = path
    file, line, column = source.where(path_for_pos)
    return ModelError(message, file=file, line=line, column=column, key=format_path(path))


def _at(data, path):
    for p in path:
        try:
            data = data[p]
        except (KeyError, IndexError, TypeError):
            return None
    return data
