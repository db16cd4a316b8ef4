"""typer's conversion of option values, without loading pydantic's model machinery.

typer (≥ 0.2x) converts every option value with a pydantic ``TypeAdapter``: the first
conversion imports pydantic's schema generation and each adapter builds a schema, ~60 ms
of every ``sus`` command (a fifth of the bare imports of numpy, scipy and pydantic). The
values sus's options take (str, int, float, bool, Path and lists of str) are converted here
with pydantic-core, which pydantic itself uses, against the core schema pydantic builds for
the same types, so values and error messages are typer's own; any other type, or a value of
an unexpected kind, goes to typer's own conversion. ``tests/test_cli_coercion.py`` compares
the two on every option of every command.

:func:`install` puts this in place (once, when the CLI is imported); with a typer that does
not convert through pydantic it does nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

_FALLBACK = object()   # "not a value this module converts": typer's own conversion takes it


def install() -> bool:
    """Route typer's conversion of sus's option types through :func:`runtime_param`. True if done."""
    import typer.core

    original = getattr(typer.core, "build_runtime_param", None)
    if original is None or getattr(original, "sus_light", False):
        return original is not None
    light = _light_builder(original)
    if light is None:
        return False
    typer.core.build_runtime_param = light
    return True


def _light_builder(original):
    try:   # typer's internals this relies on; another typer keeps its own conversion
        from typer._click.exceptions import BadParameter
        from typer._coercion import RuntimeParam
        from typer._display import get_error_msg
        from typer._param_types import coerce_cli_path
    except ImportError:
        return None
    from pydantic_core import SchemaValidator, ValidationError, core_schema

    # the core schemas of pydantic's TypeAdapter(float) and TypeAdapter(int)
    numbers = {float: SchemaValidator(core_schema.float_schema()).validate_python,
               int: SchemaValidator(core_schema.int_schema()).validate_python}

    @dataclass(frozen=True)
    class LightRuntimeParam(RuntimeParam):
        convert: Callable = None
        descriptor: Any = None

        def _coerce_value(self, value, param, ctx):
            try:
                out = self.convert(value, param, ctx)
            except ValidationError as exc:   # as typer's AdapterRuntimeParam reports it
                raise BadParameter(get_error_msg(exc), ctx=ctx, param=param) from exc
            if out is _FALLBACK:
                return original(self.descriptor)._coerce_value(value, param=param, ctx=ctx)
            return out

    def leaf(annotation, info):
        """value, param, ctx -> converted value (or _FALLBACK), for one plain type; None if not handled."""
        if info.parser is not None:
            return None
        if annotation is str:
            return lambda v, p, c: v if type(v) is str else _FALLBACK
        if annotation is bool:
            return lambda v, p, c: v if type(v) is bool else _FALLBACK
        if annotation in numbers and info.min is None and info.max is None and not info.clamp:
            check = numbers[annotation]
            return lambda v, p, c: check(v) if type(v) in (str, int, float) else _FALLBACK
        if annotation is Path and info.path_type is None:
            # typer converts a str with TypeAdapter(Path), i.e. Path(str), then checks it
            return lambda v, p, c: (coerce_cli_path(Path(v) if type(v) is str else v, info, path_type=Path,
                                                    param=p, ctx=c) if type(v) is str or isinstance(v, Path)
                                    else _FALLBACK)
        return None

    def build(descriptor):
        annotation, info = descriptor.annotation, descriptor.parameter_info
        convert = None
        if descriptor.file_annotation is None:
            if getattr(annotation, "__origin__", None) is list and annotation.__args__ == (str,):
                item = leaf(str, info)
                if item is not None:
                    def convert(v, p, c):
                        items = list(v) if isinstance(v, (list, tuple)) else [v]
                        out = [item(x, p, c) for x in items]
                        return _FALLBACK if any(x is _FALLBACK for x in out) else out
            elif not hasattr(annotation, "__origin__"):
                convert = leaf(annotation, info)
        if convert is None:
            return original(descriptor)
        return LightRuntimeParam(parameter_info=info, annotation=annotation, convert=convert, descriptor=descriptor)

    build.sus_light = True
    build.original = original
    return build
