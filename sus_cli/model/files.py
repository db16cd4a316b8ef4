"""Read YAML while remembering where every key and value came from.

The model data is built from PyYAML's node tree (``yaml.compose``) rather than
``yaml.safe_load`` so that

* every mapping key and sequence item has a (line, column) for error messages;
* duplicate keys are an error instead of silently keeping the last one;
* unquoted scalars that look like numbers in any notation (``1e-3``, ``540e-6``,
  ``.5``) are numbers: YAML 1.1 reads ``1e-3`` as a string. Quoted scalars stay
  strings (and are then parameter expressions).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import yaml

from ..errors import ModelError

# libyaml's parser when PyYAML has it (same nodes and marks, several times faster)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_INT = re.compile(r"^[-+]?[0-9]+$")
_FLOAT = re.compile(r"^[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?$")


@dataclass
class Source:
    """Parsed YAML data plus the position of every key path in it."""

    data: object
    file: str
    positions: dict = field(default_factory=dict)  # path tuple -> (line, column), 1-based
    files: dict = field(default_factory=dict)      # path tuple -> file, for keys from an 'extends' base

    def where(self, path) -> tuple[str, int | None, int | None]:
        """(file, line, column) of the longest prefix of ``path`` that exists."""
        path = tuple(path)
        while path:
            if path in self.positions:
                return (self.files.get(path, self.file),) + tuple(self.positions[path])
            path = path[:-1]
        return (self.file,) + tuple(self.positions.get((), (None, None)))

    def locate(self, path) -> tuple[int | None, int | None]:
        return self.where(path)[1:]

    def error(self, path, message: str) -> ModelError:
        file, line, column = self.where(path)
        return ModelError(message, file=file, line=line, column=column, key=format_path(path))


def format_path(path) -> str:
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _scalar(node: yaml.ScalarNode):
    value = node.value
    if node.style:  # quoted or block scalar (plain is None, or "" with libyaml): keep as a string
        return value
    if node.tag == "tag:yaml.org,2002:null" or value in ("", "~", "null", "Null", "NULL"):
        return None
    if value in ("true", "True", "TRUE", "yes", "Yes", "on", "On"):
        return True
    if value in ("false", "False", "FALSE", "no", "No", "off", "Off"):
        return False
    text = value.replace("_", "")
    if len(text) > 1 and text[0] == "0" and text.isdigit():
        return value  # "00", "007": identifiers such as the support id, not octal numbers
    if _INT.match(text):
        # more digits than any float holds: the float (inf), which the schema refuses as not finite
        return int(text) if len(text) <= 300 else float(text)
    if _FLOAT.match(text):
        return float(text)
    if text.lower() in (".inf", "+.inf"):
        return float("inf")
    if text.lower() == "-.inf":
        return float("-inf")
    if text.lower() == ".nan":
        return float("nan")
    return value


def _build(node, path, positions, file):
    positions.setdefault(path, (node.start_mark.line + 1, node.start_mark.column + 1))
    if isinstance(node, yaml.ScalarNode):
        return _scalar(node)
    if isinstance(node, yaml.SequenceNode):
        out = []
        for i, item in enumerate(node.value):
            positions[path + (i,)] = (item.start_mark.line + 1, item.start_mark.column + 1)
            out.append(_build(item, path + (i,), positions, file))
        return out
    if isinstance(node, yaml.MappingNode):
        out = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise ModelError("mapping keys must be plain names", file=file,
                                 line=key_node.start_mark.line + 1, column=key_node.start_mark.column + 1,
                                 key=format_path(path))
            key = key_node.value  # keys stay strings: body ids like 00 must not become 0
            sub = path + (key,)
            if key in out:
                raise ModelError(f"duplicate key '{key}'", file=file, line=key_node.start_mark.line + 1,
                                 column=key_node.start_mark.column + 1, key=format_path(sub))
            positions[sub] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
            out[key] = _build(value_node, sub, positions, file)
        return out
    raise ModelError(f"unsupported YAML node {node!r}", file=file)


def parse_yaml(text: str, file: str = "<string>") -> Source:
    """Parse YAML text into plain data with positions; syntax errors become ModelError."""
    try:
        node = yaml.compose(text, Loader=_LOADER)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or "syntax error"
        raise ModelError(f"YAML syntax error: {problem}", file=file,
                         line=mark.line + 1 if mark else None,
                         column=mark.column + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        raise ModelError(f"YAML error: {exc}", file=file) from None
    positions: dict = {}
    data = {} if node is None else _build(node, (), positions, file)
    return Source(data=data, file=file, positions=positions)


def read_yaml(path: Path, _stack: tuple = ()) -> Source:
    """Read a model file; ``extends: base.yaml`` merges it over its base (recursively)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelError(f"cannot read model file: {exc.strerror}", file=str(path)) from None
    source = parse_yaml(text, file=str(path))
    data = source.data
    if not isinstance(data, dict) or "extends" not in data:
        return source
    ref = data["extends"]
    if not isinstance(ref, str):
        raise source.error(("extends",), "extends names a model file (relative to this one) or a bundled model")
    base_path = Path(path).parent / ref
    if not base_path.exists():  # a bundled model, by name or file name (quad, quad.yaml)
        bundled = bundled_models()
        base_path = bundled.get(ref, bundled.get(Path(ref).stem, base_path))
    if not Path(base_path).exists():
        raise source.error(("extends",), f"no such model to extend: {ref}")
    key = Path(base_path).resolve()
    if key in _stack or key == Path(path).resolve():
        raise source.error(("extends",), f"'extends' goes round in a circle through {ref}")
    base = read_yaml(base_path, _stack + (Path(path).resolve(),))
    files = {p: base.files.get(p, base.file) for p in base.positions}
    positions = dict(base.positions)
    merged = _merge(base.data, {k: v for k, v in data.items() if k != "extends"}, (), positions, files, source)
    return Source(data=merged, file=source.file, positions=positions, files=files)


def _merge(base, child, path, positions, files, source):
    """Mappings merge key by key (recursively); anything else in the child replaces the base."""
    if isinstance(base, dict) and isinstance(child, dict):
        out = dict(base)
        for k, v in child.items():
            out[k] = _merge(base.get(k), v, path + (k,), positions, files, source)
        return out
    # the child's value replaces the base's: its positions and file replace them too
    for p in [p for p in positions if p[:len(path)] == path]:
        del positions[p]
        files.pop(p, None)
    for p, pos in source.positions.items():
        if p[:len(path)] == path:
            positions[p] = pos
    return child


def bundled_models() -> dict[str, Path]:
    """Bundled model names -> paths (the models/ folder shipped in the package)."""
    out = {}
    for folder in _model_folders():
        for path in sorted(folder.glob("*.yaml")):
            out.setdefault(path.stem, path)
    return out


def _model_folders():
    packaged = Path(str(resources.files("sus_cli"))) / "models"
    repo = Path(__file__).resolve().parents[2] / "models"  # a source checkout / editable install
    return [p for p in (packaged, repo) if p.is_dir()]


def locate_model(model: str | Path) -> tuple[Path, str | None]:
    """(path, note) of a YAML file, or of a bundled model given by name (``quad``, ``toy``).

    A missing ``quad.yaml`` (no directory part) that names a bundled model resolves to that
    bundled model, with a note saying so (``note`` is None otherwise).
    """
    path = Path(model)
    text = str(model)
    bundled = bundled_models()
    if path.exists():
        return path, None
    if path.suffix in (".yaml", ".yml") and "/" not in text and path.stem in bundled:
        return bundled[path.stem], (f"no file {text} here: using the bundled model '{path.stem}'")
    if path.suffix in (".yaml", ".yml", ".json") or "/" in text:
        hint = f" (a bundled model '{path.stem}' exists: name it without the path)" if path.stem in bundled else \
            f" (bundled models: {', '.join(bundled)})"
        raise ModelError("no such model file" + hint, file=text)
    if text in bundled:
        return bundled[text], None
    raise ModelError(f"unknown model '{model}': not a file and not a bundled model "
                     f"(bundled: {', '.join(bundled) or 'none'})")


def resolve_model_path(model: str | Path) -> Path:
    """The path of a model file or bundled model (see :func:`locate_model`)."""
    return locate_model(model)[0]
