"""Symmetric copies: ``mirror: y`` or ``mirror: [x, y]`` expands one declared element into
2 or 4 copies with systematic names (``UIM.+x-y``); ``copies`` overrides any value of one
copy (the asymmetry studies of Barton's "Suspension Dynamics Modeling for (TAMA and) LIGO
and KAGRA": a 1 mm error in one wire's break-off is one line).

A reflection negates the mirrored axis of points and directions; rotations about the
mirrored axis keep their sign and the other two flip; 6-vectors and 6×6 matrices
(stiffness, preload, damping) follow the same signs.
"""

from __future__ import annotations

import copy as _copy
import itertools
from dataclasses import dataclass

from pydantic_core import ValidationError

from .conventions import FRAMES
from .copies import rename
from .files import Source
from .validate import pydantic_error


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
    return [spec.reflection_sign(dof, axis) for dof in spec.dofs]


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


def expand(section: str, items: list, cls, source: Source, frame: str, key: str = "name",
           renames: dict | None = None) -> list[Copy]:
    """Expand mirrored elements into their copies, applying per-copy overrides.

    ``renames`` maps a copy's name to parameter renames in its expressions (the per-copy
    parameter values of :mod:`.copies`)."""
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
                            data[end]["angles"] = [v if FRAMES[frame].reflection_sign(dof, a) > 0 else _neg(v)
                                                   for dof, v in zip(("yaw", "pitch", "roll"), ang)]
            for field_name in ("tip", "at", "rest_separation"):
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
            name = f"{base}.{suffix}" if suffix else base
            if renames and name in renames:
                data = rename(data, renames[name])
            try:
                validated = cls.model_validate(data)
            except ValidationError as exc:
                prefix = path + (("copies", suffix) if override else ())
                raise pydantic_error(source, exc, prefix) from None
            out.append(Copy(name=name, base=base, signs=signs, item=validated, path=path))
    return out
