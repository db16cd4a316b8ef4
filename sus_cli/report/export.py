"""Writers for state-space models: MATLAB/Octave script, .mat, JSON, .npz.

Every writer is deterministic (no timestamps, so exports diff cleanly under version
control) and atomic: the file is written next to its target and renamed into place, so an
interrupted export never leaves a half-written file where a good one was. An existing
file is refused unless ``force``.
"""

from __future__ import annotations

import io
import json
import re
import unicodedata
import zipfile
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..version import __version__
from .files import safe_stem, write_atomic


_KEYWORDS = frozenset(
    "break case catch classdef continue else elseif end for function global if otherwise "
    "parfor persistent return spmd switch try while".split())
_NAME_MAX = 63  # MATLAB's namelengthmax


def matlab_name(text: str) -> str:
    """``text`` as a valid MATLAB identifier (script, function or variable name).

    Letters, digits and underscores only, starting with a letter, at most 63 characters,
    not a keyword: every other character becomes ``_`` ("quad-lite" -> "quad_lite"), a
    name that does not start with a letter gets an ``m`` in front ("3dof" -> "m3dof"),
    a keyword gets a trailing ``_`` ("end" -> "end_").
    """
    name = re.sub(r"[^A-Za-z0-9_]", "_", str(text))
    if not name or not ("a" <= name[0].lower() <= "z"):
        name = "m" + name
    name = name[:_NAME_MAX]
    if name in _KEYWORDS:
        name += "_"
    return name


def default_stem(model_name: str) -> str:
    """Default export file name without suffix: ``<model>_ss`` as a MATLAB identifier.

    MATLAB can ``run`` a script only if its file name is a valid identifier, so
    ``quad-lite`` gives ``quad_lite_ss`` (``quad_lite_ss.m``, ``quad_lite_ss.mat``, ...).
    It is a plain name in the current directory (:func:`~sus_cli.report.files.safe_stem`:
    ``../x`` gives ``x_ss``, a name with nothing usable gives ``model_ss``), and ``_ss``
    survives the 63-character limit.
    """
    return matlab_name(safe_stem(model_name)[:_NAME_MAX - 4] + "_ss")


def _inert(text) -> str:
    """Text on one line: control characters (newlines above all) become spaces.

    A newline in a comment or a string of the .m script would end it, and what follows
    would run as a MATLAB statement; this keeps model-supplied text inert."""
    return "".join(" " if unicodedata.category(ch) in ("Cc", "Zl", "Zp") else ch for ch in str(text))


def _content(ss, model) -> dict:
    """Everything an export holds, as plain arrays and lists."""
    eq = model.equilibrium()
    c = model.compiled
    modes = model.modes()
    return {
        "A": ss.A, "B": ss.B, "C": ss.C, "D": ss.D,
        "StateName": ss.states, "InputName": ss.inputs, "OutputName": ss.outputs,
        "M": ss.M, "K": ss.K, "G": ss.G,
        "K_eff_real": ss.K_eff.real, "K_eff_imag": ss.K_eff.imag,
        "C_xs_real": -ss.K_vp_eff.real, "C_xs_imag": -ss.K_vp_eff.imag,
        "coordinates": ss.coordinates, "supports": ss.supports,
        "equilibrium_names": c.names, "equilibrium_values": eq.x,
        "mode_frequencies": modes.frequencies,
        "mode_q": np.array([m.q if m.q else np.inf for m in modes.modes]),
        "mode_shapes": np.array([m.shape for m in modes.modes]).T,
        "damping": ss.damping, "damping_frequency": ss.damping_frequency,
        "model": c.name, "description": c.description, "generator": f"sus {__version__}",
        **_violin_content(ss),
    }


def _violin_content(ss) -> dict:
    """The wires' modal states (``--violin N``), one entry per state in each list; nothing without them
    (so that an export with massless wires is unchanged)."""
    if not ss.violin:
        return {}
    rows = ss.violin_modes
    return {"violin": ss.violin, "violin_states": [r["state"] for r in rows],
            "violin_wires": [r["wire"] for r in rows], "violin_kinds": [r["kind"] for r in rows],
            "violin_directions": [r["direction"] or "" for r in rows],
            "violin_numbers": np.array([r["number"] for r in rows]),
            "violin_frequencies": np.array([r["frequency"] for r in rows]),
            "violin_q": np.array([r["q"] if r["q"] else np.inf for r in rows]),
            "violin_modal_mass": np.array([r["modal_mass"] for r in rows])}


def _matrix(name: str, mat: np.ndarray) -> str:
    mat = np.atleast_2d(np.asarray(mat, dtype=float))
    if mat.size == 0:
        return f"{name} = zeros({mat.shape[0]}, {mat.shape[1]});\n"
    rows = [" ".join(f"{v:.17g}" for v in row) for row in mat]
    return f"{name} = [\n" + ";\n".join(rows) + "];\n"


def _cell(name: str, items) -> str:
    quoted = ["'" + _inert(s).replace("'", "''") + "'" for s in items]
    return f"{name} = {{" + "; ".join(quoted) + "};\n"


def matlab_script(ss, model) -> str:
    """A MATLAB script (also valid GNU Octave with the control package) defining sys."""
    d = _content(ss, model)
    out = [
        f"% State-space model of '{_inert(d['model'])}' ({_inert(d['description'])})\n",
        f"% written by {_inert(d['generator'])}; regenerate with: sus export {_inert(model.source)} --format matlab (with the same --in/--out)\n",
        "% states: the body coordinates and their velocities (floats eliminated); a state named\n",
        "% with a trailing ~ is shifted by the support input (see StateName and sus's statespace docs)\n",
        "% inputs: support displacements (true displacement inputs), then forces and actuators\n",
        "% outputs: coordinates (and support reaction forces F_*, if exported)\n",
        f"% structural loss as viscous damping: {d['damping']}, at {d['damping_frequency']:g} Hz\n",
        "% second-order form: M q'' + G q' + K q = forces (M, G, K below)\n",
        *([f"% wires with mass: their first {d['violin']} violin modes per bending plane (and of each kind\n",
           "% asked) are states (ViolinState: modal amplitudes, m or rad; ViolinFrequency in Hz with both\n",
           "% clamps held, ViolinQ)\n"]
          if "violin" in d else []),
        "if exist('OCTAVE_VERSION', 'builtin')\n  pkg load control\nend\n",
    ]
    for key in ("A", "B", "C", "D", "M", "K", "G"):
        out.append(_matrix(key, d[key]))
    for key in ("StateName", "InputName", "OutputName"):
        out.append(_cell(key, d[key]))
    if "violin" in d:
        out.append(_cell("ViolinState", d["violin_states"]))
        out.append(_matrix("ViolinFrequency", d["violin_frequencies"][:, None]))
        out.append(_matrix("ViolinQ", d["violin_q"][:, None]))
    out.append("sys = ss(A, B, C, D, 'StateName', StateName, 'InputName', InputName, "
               "'OutputName', OutputName);\n")
    return "".join(out)


def write_matlab(path, ss, model, *, force: bool = False) -> Path:
    return write_atomic(path, matlab_script(ss, model), force=force)


def write_mat(path, ss, model, *, force: bool = False) -> Path:
    """scipy.io.savemat (MATLAB 5 format, readable by MATLAB 7+ and scipy.io.loadmat)."""
    import scipy.io

    d = _content(ss, model)
    data = {}
    for key, value in d.items():
        if isinstance(value, list):
            data[key] = np.array(value, dtype=object)
        else:
            data[key] = value
    buf = io.BytesIO()
    scipy.io.savemat(buf, data, oned_as="column", do_compression=False)
    raw = bytearray(buf.getvalue())
    # the 116-byte text header carries a creation time: make it deterministic
    header = f"MATLAB 5.0 MAT-file, written by {d['generator']}".encode().ljust(116, b" ")
    raw[:116] = header[:116]
    return write_atomic(path, bytes(raw), force=force)


def state_space_dict(ss, model) -> dict:
    d = _content(ss, model)
    out = {key: value.tolist() if isinstance(value, np.ndarray) else value for key, value in d.items()}
    out["mode_q"] = [q if np.isfinite(q) else None for q in d["mode_q"]]  # JSON has no infinity
    if "violin_q" in d:
        out["violin_q"] = [q if np.isfinite(q) else None for q in d["violin_q"]]
    return out


def write_json(path, ss, model, *, force: bool = False) -> Path:
    try:  # JSON has no NaN or infinity: refuse rather than write an invalid file
        text = json.dumps(state_space_dict(ss, model), indent=1, allow_nan=False) + "\n"
    except ValueError:
        raise UsageError(f"{path}: the state space holds a NaN or infinity: nothing written") from None
    return write_atomic(path, text, force=force)


def write_npz(path, ss, model, *, force: bool = False) -> Path:
    """numpy .npz with fixed zip timestamps (np.savez would stamp the current time)."""
    d = _content(ss, model)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as zf:
        for key, value in d.items():
            arr = np.array(value) if not isinstance(value, np.ndarray) else value
            if arr.dtype == object:
                arr = arr.astype(str)
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(arr), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            zf.writestr(info, member.getvalue())
    return write_atomic(path, buf.getvalue(), force=force)
