"""Measured transfer functions and mode lists: CSV, YAML and Diagnostic Test Tools (DTT) XML files.

Three kinds of file hold what a suspension measurement gives:

* a transfer-function CSV: a header row naming the columns, ``frequency`` plus either
  ``real``/``imag`` or ``magnitude``/``phase``, optional ``coherence`` (magnitude-squared,
  0…1) and ``sigma`` (the relative 1σ uncertainty of the transfer function: of ln|H| and of
  the phase in rad). Units go in the header, in brackets: ``frequency [Hz]``,
  ``magnitude [dB]`` (default: plain ratio), ``phase [rad]`` (default: degrees). Comment
  lines ``# key: value`` before the header name the ``excitation`` and ``response``
  (channels of a map file, or model signals such as ``F_pitch0`` and ``pitch0``) and the
  number of ``averages``;
* a measured mode list, CSV (columns ``frequency``, optional ``sigma`` in Hz, ``q``,
  ``label`` and one ``shape:COORDINATE`` column per measured coordinate of the mode shapes)
  or YAML (``modes:`` a list of ``{frequency, sigma, q, label, shape}`` mappings, ``shape`` a
  mapping {coordinate: amplitude}); shape amplitudes are in m and rad like the model's, their
  overall scale and sign are free (only the MAC with a model mode is used);
* a DTT XML file (LIGO_LW) saved by diaggui, read with the ``dttxml`` package; a
  measurement is picked by its excitation (channel A) and response channel names.

Every reader returns plain data (:class:`MeasuredTF`, :class:`ModeList`); every bad file is
one :class:`~sus_cli.errors.ModelError` naming the file, line and column.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..model.files import parse_yaml, read_text as read_model_text

MAX_DTT_BYTES = 500 * 2**20   # a DTT file with many channels and points is tens of MB


def read_text(path: Path) -> str:
    """The text of a measurement or map file, with the checks and one-line errors of model files."""
    try:
        return read_model_text(Path(path), regular_only=True)
    except ModelError as exc:
        raise ModelError(exc.message.replace("model file", "file"), file=exc.file, line=exc.line,
                         column=exc.column, key=exc.key) from None


@dataclass
class MeasuredTF:
    """One measured transfer function ``response / excitation`` at frequencies ``f`` (Hz)."""

    file: str
    f: np.ndarray                       # Hz
    H: np.ndarray                       # complex, in the file's units (counts/counts, m/N, ...)
    excitation: str | None = None       # a channel of the map file or a model input signal
    response: str | None = None         # a channel of the map file or a model output signal
    coherence: np.ndarray | None = None  # magnitude-squared coherence, 0..1
    sigma: np.ndarray | None = None     # relative 1σ of H (of ln|H| and of the phase, rad)
    averages: int | None = None
    line: int | None = None             # where in the file it starts (for errors)

    @property
    def label(self) -> str:
        return f"{self.response or '?'}/{self.excitation or '?'}"

    def uncertainty(self) -> np.ndarray | None:
        """The relative 1σ of each point: ``sigma`` if the file gives it, else from the coherence
        γ² and the number of averages n, σ = √((1 − γ²) / (2 n γ²)) (J. S. Bendat and A. G. Piersol,
        "Random Data", the random error of a frequency-response estimate); None if neither is known."""
        if self.sigma is not None:
            return self.sigma
        if self.coherence is None:
            return None
        n = self.averages or 1
        coh = np.clip(self.coherence, 1e-12, 1 - 1e-12)
        return np.sqrt((1 - coh) / (2 * n * coh))


@dataclass
class ShapeEntry:
    """One measured amplitude of a mode shape, with where the file gives it (for errors)."""

    coordinate: str
    amplitude: float                 # m or rad (the overall scale of a shape is free)
    file: str
    line: int | None = None
    column: int | None = None
    key: str | None = None


@dataclass
class MeasuredMode:
    frequency: float                 # Hz
    sigma: float | None = None       # Hz, 1σ
    q: float | None = None
    label: str | None = None
    line: int | None = None
    shape: list[ShapeEntry] = field(default_factory=list)   # measured amplitudes (empty: none)


@dataclass
class ModeList:
    file: str
    modes: list[MeasuredMode] = field(default_factory=list)

    @property
    def frequencies(self) -> np.ndarray:
        return np.array([m.frequency for m in self.modes])


def read_yaml_source(path):
    """A YAML measurement or map file with the positions of its keys (for file:line:key errors)."""
    text = read_text(Path(path))
    if not text.strip():
        raise ModelError("the file is empty", file=str(path), line=1, column=1)
    return parse_yaml(text, file=str(path))


# --- CSV ---------------------------------------------------------------------------------------------

_UNIT = re.compile(r"^\s*([A-Za-z_ ]+?)\s*(?:[\[(]\s*([^\])]*)\s*[\])])?\s*$")
_COLUMNS = {
    "frequency": "frequency", "freq": "frequency", "f": "frequency",
    "real": "real", "re": "real", "imag": "imag", "im": "imag", "imaginary": "imag",
    "magnitude": "magnitude", "mag": "magnitude", "abs": "magnitude",
    "phase": "phase", "coherence": "coherence", "coh": "coherence",
    "sigma": "sigma", "uncertainty": "sigma", "q": "q", "label": "label",
}
_META = {"excitation", "response", "averages", "input", "output"}
SHAPE_PREFIX = "shape:"   # a mode-list column of measured shape amplitudes: shape:pitch3


def _header(text: str, file: str):
    """(metadata, header line number, column names → (index, unit), data rows with line numbers)."""
    meta, rows, header, header_line = {}, [], None, None
    for number, raw in enumerate(io.StringIO(text), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#") or line.startswith("%"):
            key, sep, value = line.lstrip("#% ").partition(":")
            if sep and key.strip().lower() in _META:
                meta[key.strip().lower()] = (value.strip(), number)
            continue
        cells = next(csv.reader([line], skipinitialspace=True))
        if header is None:
            header, header_line = cells, number
        else:
            rows.append((number, cells))
    if header is None:
        raise ModelError("no header row: the first line that is not a comment names the columns "
                         "(frequency, real, imag | magnitude, phase, coherence, sigma)", file=file)
    columns = {}
    for i, cell in enumerate(header):
        if cell.strip().lower().startswith(SHAPE_PREFIX):
            coordinate = cell.strip()[len(SHAPE_PREFIX):].strip()
            if not coordinate:
                raise ModelError(f"column {cell!r}: a shape column names its coordinate (shape:pitch3)", file=file,
                                 line=header_line, column=_cell_column(text, header_line, i))
            name = SHAPE_PREFIX + coordinate
            if name in columns:
                raise ModelError(f"column {name!r} appears twice", file=file, line=header_line)
            columns[name] = (i, "")
            continue
        m = _UNIT.match(cell)
        name = _COLUMNS.get(m.group(1).strip().lower()) if m else None
        if name is None:
            raise ModelError(f"unknown column {cell!r} (known: frequency, real, imag, magnitude, phase, "
                             "coherence, sigma, q, label, shape:COORDINATE)", file=file, line=header_line,
                             column=_cell_column(text, header_line, i))
        if name in columns:
            raise ModelError(f"column {name!r} appears twice", file=file, line=header_line)
        columns[name] = (i, (m.group(2) or "").strip())
    if "frequency" not in columns:
        raise ModelError("no frequency column", file=file, line=header_line)
    for number, cells in rows:   # a cell beyond the header's columns is data the reader would drop
        if len(cells) > len(header):
            raise ModelError(f"{len(cells)} cells, but the header (line {header_line}) names {len(header)} columns",
                             file=file, line=number, column=_cell_column(text, number, len(header)))
    return meta, header_line, columns, rows


def _cell_column(text: str, line: int, index: int) -> int:
    row = text.splitlines()[line - 1]
    return sum(len(c) + 1 for c in row.split(",")[:index]) + 1


def _numbers(rows, columns, name, file, text, required=True):
    if name not in columns:
        return None
    index = columns[name][0]
    out = np.empty(len(rows))
    for k, (number, cells) in enumerate(rows):
        try:
            out[k] = float(cells[index])
        except (IndexError, ValueError):
            value = cells[index] if index < len(cells) else ""
            raise ModelError(f"not a number ({value!r})" if value else "missing value", file=file,
                             line=number, column=_cell_column(text, number, index), key=name) from None
        if not np.isfinite(out[k]):
            raise ModelError("not a finite number", file=file, line=number,
                             column=_cell_column(text, number, index), key=name)
    return out


def _check_frequencies(f, rows, file, text, columns):
    index = columns["frequency"][0]
    for k, (number, _) in enumerate(rows):
        if not f[k] > 0:
            raise ModelError(f"frequency must be positive (got {f[k]:g} Hz)", file=file, line=number,
                             column=_cell_column(text, number, index), key="frequency")
    unit = columns["frequency"][1].lower()
    if unit not in ("", "hz"):
        raise ModelError(f"frequency unit must be Hz (got {unit!r})", file=file, key="frequency")


def is_tf_csv(columns) -> bool:
    return bool({"real", "imag", "magnitude", "phase"} & set(columns))


def read_csv(path) -> MeasuredTF | ModeList:
    """A transfer function or a mode list, from the columns of a CSV file."""
    file = str(path)
    text = read_text(Path(path))
    meta, header_line, columns, rows = _header(text, file)
    if not rows:
        raise ModelError("no data rows below the header", file=file, line=header_line)
    if not is_tf_csv(columns):
        return _mode_list_csv(file, text, columns, rows)
    shape = [name for name in columns if name.startswith(SHAPE_PREFIX)]
    if shape:
        raise ModelError(f"column {shape[0]!r}: shape columns belong to a mode list, not a transfer function",
                         file=file, line=header_line)
    f = _numbers(rows, columns, "frequency", file, text)
    _check_frequencies(f, rows, file, text, columns)
    if "real" in columns or "imag" in columns:
        if not {"real", "imag"} <= set(columns):
            raise ModelError("give both real and imag columns", file=file, line=header_line)
        H = _numbers(rows, columns, "real", file, text) + 1j * _numbers(rows, columns, "imag", file, text)
    else:
        if not {"magnitude", "phase"} <= set(columns):
            raise ModelError("give both magnitude and phase columns", file=file, line=header_line)
        mag = _numbers(rows, columns, "magnitude", file, text)
        munit = columns["magnitude"][1].lower()
        if munit == "db":
            mag = 10 ** (mag / 20)
        elif munit not in ("", "abs", "1"):
            raise ModelError(f"magnitude unit must be dB or empty (a plain ratio), got {munit!r}", file=file,
                             line=header_line, key="magnitude")
        punit = columns["phase"][1].lower()
        if punit not in ("", "deg", "degree", "degrees", "rad", "radian", "radians"):
            raise ModelError(f"phase unit must be deg or rad (got {punit!r})", file=file, line=header_line,
                             key="phase")
        phase = _numbers(rows, columns, "phase", file, text)
        H = mag * np.exp(1j * (phase if punit.startswith("rad") else np.radians(phase)))
    if np.any(H == 0):   # the comparison and the fit are on ln(model/measured)
        k = int(np.argmax(H == 0))
        raise ModelError("a measured transfer function of 0 has no logarithm: drop the point or give its value",
                         file=file, line=rows[k][0])
    coherence = _numbers(rows, columns, "coherence", file, text)
    if coherence is not None and not np.all((coherence >= 0) & (coherence <= 1)):
        k = int(np.argmax((coherence < 0) | (coherence > 1)))
        raise ModelError("coherence must be between 0 and 1 (magnitude-squared)", file=file, line=rows[k][0],
                         key="coherence")
    sigma = _numbers(rows, columns, "sigma", file, text)
    if sigma is not None and not np.all(sigma > 0):
        k = int(np.argmax(~(sigma > 0)))
        raise ModelError("sigma must be positive (the relative 1σ of the transfer function)", file=file,
                         line=rows[k][0], key="sigma")
    averages = None
    if "averages" in meta:
        value, number = meta["averages"]
        try:
            averages = int(value)
            assert averages >= 1
        except (ValueError, AssertionError):
            raise ModelError(f"averages must be a positive whole number (got {value!r})", file=file,
                             line=number, key="averages") from None
    excitation = (meta.get("excitation") or meta.get("input") or (None,))[0]
    response = (meta.get("response") or meta.get("output") or (None,))[0]
    return MeasuredTF(file=file, f=f, H=H, excitation=excitation, response=response, coherence=coherence,
                      sigma=sigma, averages=averages, line=header_line)


def _mode_list_csv(file, text, columns, rows) -> ModeList:
    f = _numbers(rows, columns, "frequency", file, text)
    _check_frequencies(f, rows, file, text, columns)
    sigma = _numbers(rows, columns, "sigma", file, text)
    q = _numbers(rows, columns, "q", file, text)
    modes = []
    for k, (number, cells) in enumerate(rows):
        if sigma is not None and not sigma[k] > 0:
            raise ModelError("sigma must be positive (Hz)", file=file, line=number, key="sigma")
        label = None
        if "label" in columns and columns["label"][0] < len(cells):
            label = cells[columns["label"][0]].strip() or None
        shape = []
        for name, (index, _) in columns.items():
            if not name.startswith(SHAPE_PREFIX):
                continue
            cell = cells[index].strip() if index < len(cells) else ""
            if not cell:
                continue   # this coordinate not measured for this mode
            where = dict(file=file, line=number, column=_cell_column(text, number, index), key=name)
            try:
                amplitude = float(cell)
            except ValueError:
                raise ModelError(f"a shape amplitude is a number, m or rad (got {cell!r})", **where) from None
            if not np.isfinite(amplitude):
                raise ModelError("a shape amplitude is a finite number", **where)
            shape.append(ShapeEntry(name[len(SHAPE_PREFIX):], amplitude, **where))
        _check_shape(shape, file, number)
        modes.append(MeasuredMode(float(f[k]), None if sigma is None else float(sigma[k]),
                                  None if q is None else float(q[k]), label, number, shape))
    return ModeList(file, modes)


def _check_shape(shape: list[ShapeEntry], file: str, line: int | None, key: str | None = None):
    if shape and not any(e.amplitude != 0 for e in shape):
        raise ModelError("a measured mode shape needs a nonzero amplitude", file=file, line=line, key=key)


# --- YAML mode lists ---------------------------------------------------------------------------------

def read_mode_yaml(path) -> ModeList:
    """``modes:`` a list of mappings {frequency (Hz), sigma (Hz), q, label, shape} or of plain
    frequencies; ``shape`` is a mapping {coordinate: amplitude (m or rad)}."""
    file = str(path)
    source = read_yaml_source(path)
    data = source.data
    if not isinstance(data, dict) or "modes" not in data:
        raise source.error((), "a mode list is a mapping with a 'modes' list")
    unknown = [k for k in data if k not in ("modes", "description")]
    if unknown:
        raise source.error((unknown[0],), "unknown key (a mode list has 'modes' and 'description')")
    items = data["modes"]
    if not isinstance(items, list) or not items:
        raise source.error(("modes",), "'modes' must be a non-empty list")
    modes = []
    for i, item in enumerate(items):
        path_ = ("modes", i)
        if isinstance(item, (int, float)) and not isinstance(item, bool):
            item = {"frequency": item}
        if not isinstance(item, dict):
            raise source.error(path_, "a mode is a frequency (Hz) or a mapping {frequency, sigma, q, label, shape}")
        for key in item:
            if key not in ("frequency", "sigma", "q", "label", "shape"):
                raise source.error(path_ + (key,), "unknown key (a mode has frequency, sigma, q, label, shape)")
        if "frequency" not in item:
            raise source.error(path_, "missing frequency (Hz)")
        values = {}
        for key in ("frequency", "sigma", "q"):
            value = item.get(key)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) \
                    or not value > 0:
                raise source.error(path_ + (key,), f"must be a positive number (got {value!r})")
            values[key] = float(value)
        label = item.get("label")
        shape = _yaml_shape(source, path_ + ("shape",), item["shape"]) if "shape" in item else []
        modes.append(MeasuredMode(values["frequency"], values.get("sigma"), values.get("q"),
                                  None if label is None else str(label), source.locate(path_)[0], shape))
    return ModeList(file, modes)


def _yaml_shape(source, path, shape) -> list[ShapeEntry]:
    """A measured shape, {coordinate: amplitude (m or rad)}."""
    from ..model.files import format_path

    if not isinstance(shape, dict) or not shape:
        raise source.error(path, "a mode shape is a mapping {coordinate: amplitude}, e.g. {pitch3: 1.0, yaw3: 0.1}")
    out = []
    for coordinate, amplitude in shape.items():
        where = path + (coordinate,)
        if isinstance(amplitude, bool) or not isinstance(amplitude, (int, float)) or not np.isfinite(amplitude):
            raise source.error(where, f"a shape amplitude is a finite number, m or rad (got {amplitude!r})")
        file, line, column = source.where(where)
        out.append(ShapeEntry(str(coordinate), float(amplitude), file, line, column, format_path(where)))
    file, line, _ = source.where(path)
    _check_shape(out, file, line, format_path(path))
    return out


# --- DTT XML -----------------------------------------------------------------------------------------

def dtt_transfer_functions(path) -> list[MeasuredTF]:
    """Every transfer function (response/excitation, with coherence when stored) of a DTT XML file
    (its results; the reference traces saved with them are left out)."""
    file = str(path)
    access = _dtt_access(file)
    out = []
    for excitation, result in sorted(access.results.get("TF", {}).items()):
        if re.search(r"\(REF\d+\)$", str(excitation)):   # a reference trace saved with the file, not this measurement
            continue
        for response in result.channelB:
            out.append(_dtt_tf(access, file, str(excitation), str(response)))
    if not out:
        raise ModelError("no transfer function in this DTT file (a swept-sine or broadband "
                         "transfer-function result is needed)", file=file)
    return out


def read_dtt(path, excitation: str, response: str) -> MeasuredTF:
    """The transfer function ``response / excitation`` (channel names) of a DTT XML file."""
    file = str(path)
    access = _dtt_access(file)
    pairs = [(str(a), str(b)) for a, r in access.results.get("TF", {}).items() for b in r.channelB]
    if (excitation, response) not in pairs:
        listed = ", ".join(f"{b}/{a}" for a, b in pairs[:6]) or "none"
        raise ModelError(f"no transfer function {response}/{excitation} in this file (it has {listed})", file=file)
    return _dtt_tf(access, file, excitation, response)


def _dtt_access(file: str):
    import warnings
    import xml.etree.ElementTree as etree

    try:
        with warnings.catch_warnings():   # dttxml's dependency 'declarative' warns about Python 2 on import
            warnings.simplefilter("ignore", DeprecationWarning)
            import dttxml
    except ImportError:  # pragma: no cover - an optional dependency
        raise ModelError("reading DTT XML files needs the dttxml package: pip install dttxml (the measurements extra)",
                         file=file) from None
    import os
    import stat

    try:
        info = os.stat(file)
    except OSError as exc:
        raise ModelError(f"cannot read file: {exc.strerror or type(exc).__name__}", file=file) from None
    if not stat.S_ISREG(info.st_mode):
        raise ModelError("cannot read file: not a regular file", file=file)
    if info.st_size > MAX_DTT_BYTES:
        raise ModelError(f"file too large ({info.st_size / 2**20:.0f} MB, at most {MAX_DTT_BYTES // 2**20} MB)",
                         file=file)
    try:
        return dttxml.DiagAccess(file)
    except etree.ParseError as exc:
        line, column = getattr(exc, "position", (None, None))
        raise ModelError("not a DTT file: XML syntax error", file=file, line=line,
                         column=None if column is None else column + 1) from None
    except Exception as exc:   # dttxml raises bare KeyError/AttributeError/... on a file it does not understand
        raise ModelError(f"not a DTT (diaggui LIGO_LW) file: dttxml cannot read it ({type(exc).__name__}"
                         f"{': ' + str(exc)[:60] if str(exc) else ''})", file=file) from None


def _dtt_tf(access, file: str, excitation: str, response: str) -> MeasuredTF:
    try:
        holder = access.xfer(response, excitation)
        f = np.asarray(holder.FHz, dtype=float)
        H = np.asarray(holder.xfer, dtype=complex)
        averages = getattr(holder, "averages", None)
        try:
            coherence = np.asarray(holder.coh, dtype=float)
        except (KeyError, AttributeError):
            coherence = None
    except Exception as exc:
        raise ModelError(f"DTT transfer function {response}/{excitation} cannot be read ({type(exc).__name__})",
                         file=file) from None
    good = f > 0    # an aborted sweep pads its frequencies with zeros
    if not np.any(good):
        raise ModelError(f"DTT transfer function {response}/{excitation} has no positive frequencies", file=file)
    if coherence is not None and coherence.shape != f.shape:
        coherence = None
    return MeasuredTF(file=file, f=f[good], H=H[good], excitation=excitation, response=response,
                      coherence=None if coherence is None else np.clip(coherence[good], 0, 1),
                      averages=int(averages) if averages else None)


# --- any file ----------------------------------------------------------------------------------------

def read_measurements(path) -> list[MeasuredTF | ModeList]:
    """What a measurement file holds: CSV (a TF or a mode list), YAML (a mode list) or DTT XML (its TFs)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".xml":
        return dtt_transfer_functions(path)
    if suffix in (".yaml", ".yml"):
        return [read_mode_yaml(path)]
    if suffix in (".csv", ".txt", ".dat"):
        return [read_csv(path)]
    raise ModelError("unknown measurement file type: use .csv (a transfer function or a mode list), "
                     ".yaml (a mode list) or .xml (DTT)", file=str(path))
