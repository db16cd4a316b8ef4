"""Read YAML while remembering where every key and value came from.

The model data is built from PyYAML's node tree (``yaml.compose``) rather than
``yaml.safe_load`` so that

* every mapping key and sequence item has a (line, column) for error messages;
* duplicate keys are an error instead of silently keeping the last one;
* unquoted scalars that look like numbers in any notation (``1e-3``, ``540e-6``,
  ``.5``) are numbers: YAML 1.1 reads ``1e-3`` as a string. Quoted scalars stay
  strings (and are then parameter expressions).

A model file is data, never code, and reading one is bounded: at most :data:`MAX_BYTES`,
UTF-8, no YAML aliases (``*name``: a few hundred bytes of them can expand to gigabytes),
at most :data:`MAX_NESTING` levels of nesting; YAML tags are ignored. ``extends`` names
a regular ``.yaml``/``.yml`` file in the model's own folder (or below it) or a bundled model.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ..errors import ModelError

# libyaml's parser when PyYAML has it (same nodes and marks, several times faster)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

MAX_BYTES = 5 * 1024 * 1024   # a model file (the bundled ones are below 100 kB)
MAX_NESTING = 100             # levels of mappings and sequences
MAX_NAME = 255                # characters of an 'extends' name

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


def _line_column(text: str, index: int) -> tuple[int, int]:
    """1-based (line, column) of a character index."""
    index = max(0, min(index, len(text)))
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def _check_events(text: str, file: str):
    """Refuse aliases and too deep nesting, from the event stream (iterative, before composing)."""
    depth = 0
    for event in yaml.parse(text, Loader=_LOADER):
        if isinstance(event, yaml.AliasEvent):
            mark = event.start_mark
            raise ModelError(f"YAML aliases (*{str(event.anchor)[:40]}) are not supported: write the value out "
                             "(or use 'extends' to reuse a model)", file=file, line=mark.line + 1,
                             column=mark.column + 1)
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_NESTING:
                mark = event.start_mark
                raise ModelError(f"nested too deeply (more than {MAX_NESTING} levels)", file=file,
                                 line=mark.line + 1, column=mark.column + 1)
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


def parse_yaml(text: str, file: str = "<string>") -> Source:
    """Parse YAML text into plain data with positions; syntax errors become ModelError."""
    if len(text) > MAX_BYTES:
        raise ModelError(f"model file too large ({len(text) / 2**20:.1f} MB, at most {MAX_BYTES // 2**20} MB)",
                         file=file)
    try:
        _check_events(text, file)
        node = yaml.compose(text, Loader=_LOADER)
    except yaml.reader.ReaderError as exc:   # a control character: its position, as line:column
        if isinstance(exc.character, int):
            what = f"character U+{exc.character:04X}"
        else:
            what = f"byte {exc.character!r}"
        index = exc.position
        if not isinstance(exc.name, str) or exc.name != "<unicode string>" or index > len(text):
            index = len(text.encode("utf-8")[:index].decode("utf-8", errors="ignore"))
        line, column = _line_column(text, index)
        raise ModelError(f"YAML error: {what} is not allowed in a YAML file", file=file,
                         line=line, column=column) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or "syntax error"
        raise ModelError(f"YAML syntax error: {problem}", file=file,
                         line=mark.line + 1 if mark else None,
                         column=mark.column + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        raise ModelError(f"YAML error: {str(exc).splitlines()[0][:120]}", file=file) from None
    except RecursionError:
        raise ModelError(f"nested too deeply (more than {MAX_NESTING} levels)", file=file) from None
    if node is None or (isinstance(node, yaml.ScalarNode) and not node.style and node.value in ("", "~", "null")):
        raise ModelError("the model file is empty: a model is a mapping of keys (name, bodies, wires, ...)",
                         file=file, line=1, column=1)
    positions: dict = {}
    data = _build(node, (), positions, file)
    return Source(data=data, file=file, positions=positions)


def read_text(path: Path, regular_only: bool = False) -> str:
    """The text of a model file: at most MAX_BYTES, UTF-8 (a bad byte is reported at its line and column).

    ``regular_only`` refuses anything but a regular file (a FIFO, a device, a directory) before
    opening it, so a named pipe or ``/dev/zero`` can neither block nor be read.
    """
    file = str(path)
    try:
        info = os.stat(path)
        if stat.S_ISDIR(info.st_mode):
            raise ModelError("cannot read model file: it is a directory", file=file)
        if regular_only and not stat.S_ISREG(info.st_mode):
            raise ModelError("cannot read model file: not a regular file", file=file)
        if stat.S_ISREG(info.st_mode) and info.st_size > MAX_BYTES:
            raise ModelError(f"model file too large ({info.st_size / 2**20:.1f} MB, at most "
                             f"{MAX_BYTES // 2**20} MB)", file=file)
        with open(path, "rb") as fh:
            data = fh.read(MAX_BYTES + 1)
    except ModelError:
        raise
    except OSError as exc:
        raise ModelError(f"cannot read model file: {exc.strerror or type(exc).__name__}", file=file) from None
    except ValueError:   # a NUL in the name
        raise ModelError("cannot read model file: invalid file name", file=file) from None
    if len(data) > MAX_BYTES:
        raise ModelError(f"model file too large (more than {MAX_BYTES // 2**20} MB)", file=file)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        start = data.rfind(b"\n", 0, exc.start) + 1
        line = data.count(b"\n", 0, exc.start) + 1
        column = len(data[start:exc.start].decode("utf-8", errors="replace")) + 1
        raise ModelError(f"not UTF-8 text: byte 0x{data[exc.start]:02x} cannot be decoded (save the file as UTF-8)",
                         file=file, line=line, column=column) from None


def _base_path(ref, path: Path, source: Source) -> Path:
    """The file an 'extends' names: in the model's folder (or below), or a bundled model."""
    if not isinstance(ref, str) or not ref.strip():
        raise source.error(("extends",), "extends names a model file (relative to this one) or a bundled model")
    if len(ref) > MAX_NAME or "\0" in ref or any(ord(ch) < 32 for ch in ref):
        raise source.error(("extends",), "not a valid file name (too long, or control characters)")
    bundled = bundled_models()
    name = Path(ref)
    if not name.suffix and "/" not in ref and "\\" not in ref:
        if ref in bundled:
            return bundled[ref]
        raise source.error(("extends",), f"no such model to extend: {short(ref)} (a file name ends in .yaml or "
                                         f".yml; bundled models: {', '.join(bundled) or 'none'})")
    if name.suffix not in (".yaml", ".yml"):
        raise source.error(("extends",), f"not a .yaml or .yml file name (got {short(ref)})")
    if name.is_absolute() or ref.startswith("~") or ".." in name.parts or "\\" in ref:
        raise source.error(("extends",), "absolute paths and '..' are not allowed: name a file in this model's "
                                         f"folder (or below it) or a bundled model (got {short(ref)})")
    folder = Path(path).parent
    base = folder / name
    try:
        found = base.exists() or base.is_symlink()
        if found and not base.resolve().is_relative_to(folder.resolve()):
            raise source.error(("extends",), f"{short(ref)} leads out of this model's folder")
    except OSError as exc:
        raise source.error(("extends",), f"cannot read {short(ref)}: {exc.strerror or 'invalid name'}") from None
    if not found and "/" not in ref and name.stem in bundled:  # a bundled model by file name (quad.yaml)
        return bundled[name.stem]
    if not found:
        raise source.error(("extends",), f"no such model to extend: {short(ref)}")
    try:
        if not stat.S_ISREG(os.stat(base).st_mode):
            raise source.error(("extends",), f"{short(ref)} is not a regular file")
    except OSError as exc:
        raise source.error(("extends",), f"cannot read {short(ref)}: {exc.strerror or 'invalid name'}") from None
    return base


def short(text: str, limit: int = 60) -> str:
    return repr(text) if len(text) <= limit else repr(text[:limit]) + "..."


def read_yaml(path: Path, _stack: tuple = ()) -> Source:
    """Read a model file; ``extends: base.yaml`` merges it over its base (recursively)."""
    text = read_text(path, regular_only=bool(_stack))
    source = parse_yaml(text, file=str(path))
    data = source.data
    if not isinstance(data, dict) or "extends" not in data:
        return source
    ref = data["extends"]
    base_path = _base_path(ref, Path(path), source)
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
    # the folder a wheel installs (sus_cli/models; what importlib.resources.files("sus_cli") names
    # for a package on disk, without its ~5 ms first call), then a source checkout's
    packaged = Path(__file__).resolve().parents[1] / "models"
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
