"""Compare sus's rebuild of a SUMCON save file with the results the file stores.

A SUMCON save file (T. Sekiguchi, "Suspension Model Usage Notes") keeps SUMCON's equilibrium
(``subminvars``), reduced stiffness and mass matrices (``matKvv``, ``matMvv``; ``matKvv`` is
already condensed over the GAS floats), damping matrix (``matGvv``) and eigenfrequencies
(``eigenf``). :func:`check` rebuilds the model with sus and compares each; it also evaluates
sus's potential at the *stored* equilibrium: if that is not an equilibrium of the stored
inputs (a residual force far above rounding), the file was saved after its inputs were
edited and its results are stale: that is the file's problem, not sus's.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SusError
from ..mechanics.newton import evaluate
from ..model import sumcon_save

STALE_FORCE = 1e-6   # a residual above this fraction of the total weight: the stored state is not an equilibrium
REPRODUCED = 1e-6    # eigenfrequencies within this relative difference: reproduced


@dataclass
class Check:
    """The outcome for one save file; ``status`` is reproduced, stale, differs, unsupported or error."""

    file: str
    status: str
    message: str
    coordinates: int = 0
    eigenfrequency: float | None = None    # max relative difference
    equilibrium: float | None = None       # max |difference| of the stored coordinates (m, rad)
    stiffness: float | None = None         # max |ΔK| / max |K|
    mass: float | None = None              # max |ΔM| / max |M|
    damping: float | None = None           # max |ΔG| / max |G| (if the file has dampers)
    # max |Δ Re Kc| / max |Re Kc| against matKvvc (if the file has heat links: K plus their real stiffness)
    complex_stiffness: float | None = None
    support_stiffness: float | None = None  # max |ΔK_vp| / max |K_vp| (the main ground's columns)
    support_mass: float | None = None      # max |ΔM_vp| (kg, kg m²)
    residual: float | None = None          # max |force| (N, N m) of sus's potential at the stored equilibrium
    residual_at: str | None = None         # the coordinate it acts on
    weight: float | None = None            # total weight (N), the scale of the residual
    not_rebuilt: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def stored_state(model, stored: dict) -> np.ndarray:
    """All of sus's coordinates at SUMCON's stored equilibrium (params at nominal).

    SUMCON's float ``hGAS1`` is sus's ``yGAS1`` (the float's coordinate along its working
    direction, named after the frame's vertical).
    """
    x = model.compiled.nominal.copy()
    index = model.compiled.index
    vertical = _vertical(model)
    for name, value in stored.get("subminvars", {}).items():
        key = name
        if key not in index and name.startswith("h"):
            key = vertical + name[1:]
        if key in index:
            x[index[key]] = float(np.real(value))
    return x


def _vertical(model) -> str:
    from ..model.conventions import FRAMES

    return FRAMES[model.compiled.frame].vertical


def check(path, model=None) -> Check:
    """Rebuild the save file at ``path`` and compare with its stored results."""
    from ..api import Model
    from ..model.compiler import compile_model

    path = Path(path)
    save = sumcon_save.load(path)
    stored = sumcon_save.stored_results(save)
    not_rebuilt = sumcon_save.unsupported(save)
    if "eigenf" not in stored or "subminvars" not in stored:
        return Check(str(path), "unsupported", "the file stores no results (subminvars, eigenf)",
                     not_rebuilt=not_rebuilt)
    try:
        # as SUMCON computes: with its angular velocity (the same M as sus's exact one for level bodies)
        model = model or Model(compile_model(sumcon_save.read_sumcon_save(path, angular_velocity="sumcon")),
                               source=str(path))
        eq = model.equilibrium()
        ours_f = np.sort(model.modes().frequencies)
    except SusError as exc:
        return Check(str(path), "error", str(exc), not_rebuilt=not_rebuilt)
    c = model.compiled
    out = Check(str(path), "", "", coordinates=len(model.coordinates), not_rebuilt=not_rebuilt)
    # residual force of sus's potential at SUMCON's stored equilibrium
    x = stored_state(model, stored)
    grad = evaluate(eq.terms, x, c.order)[1]
    free = [i for i, co in enumerate(c.coordinates) if co.kind in ("var", "float")]
    worst = max(free, key=lambda i: abs(grad[i]))
    out.residual, out.residual_at = float(abs(grad[worst])), c.names[worst]
    out.weight = float(sum(b.mass for b in c.bodies) * c.gravity)
    theirs_f = np.sort(np.real(stored["eigenf"]))
    if theirs_f.size == ours_f.size:
        out.eigenfrequency = float(np.max(np.abs(ours_f - theirs_f) / np.abs(theirs_f)))
    index = c.index
    diffs = [abs(eq.x[index[k]] - x[index[k]]) for k in _stored_keys(model, stored)]
    out.equilibrium = float(max(diffs)) if diffs else None
    mats = eq.matrices
    same_order = stored.get("allvars") == model.coordinates
    if same_order and "matKvv" in stored:
        keff, _ = mats.effective()
        kref = np.real(stored["matKvv"])
        if kref.shape == keff.shape:
            out.stiffness = float(np.abs(keff - kref).max() / np.abs(kref).max())
    if same_order and "matMvv" in stored:
        mref = stored["matMvv"]
        mvv = mats.block(mats.M, "var", "var")
        if mref.shape == mvv.shape:
            out.mass = float(np.abs(mvv - mref).max() / np.abs(mref).max())
    if same_order and "matKpv" in stored:
        _, kvp = mats.effective()
        kref = _support_columns(model, stored, np.real(stored["matKpv"]))
        if kref is not None and kref.shape == kvp.shape and np.nanmax(np.abs(kref)) > 0:
            keep = np.isfinite(kref)
            out.support_stiffness = float(np.abs(kvp - kref)[keep].max() / np.abs(kref[keep]).max())
        mref = _support_columns(model, stored, stored["matMpv"]) if "matMpv" in stored else None
        if mref is not None and mref.shape == kvp.shape:
            keep = np.isfinite(mref)
            out.support_mass = float(np.abs(mats.block(mats.M, "var", "param") - mref)[keep].max())
    if same_order and "matKvvc" in stored and mats.K_dynamic is not None:
        kref = np.real(stored["matKvvc"])
        kc, _ = mats.effective(complex_stiffness(mats))   # condensed complex, as SUMCON condenses its Kc
        if kref.shape == kc.shape:
            out.complex_stiffness = float(np.abs(kc.real - kref).max() / np.abs(kref).max())
    if same_order and "matGvv" in stored and np.abs(stored["matGvv"]).max() > 0:
        gref = stored["matGvv"]
        gvv = mats.block(mats.G, "var", "var")
        if gref.shape == gvv.shape:
            out.damping = float(np.abs(gvv - gref).max() / np.abs(gref).max())
    if out.residual > STALE_FORCE * out.weight:
        out.status = "stale"
        out.message = (f"stale: the stored equilibrium is not an equilibrium of the stored inputs "
                       f"(residual {out.residual:.3g} on {out.residual_at}, {out.residual / out.weight:.2g} of the "
                       "weight): the results were saved for earlier inputs")
    elif out.eigenfrequency is not None and out.eigenfrequency < REPRODUCED:
        out.status = "reproduced"
        out.message = f"reproduced to {out.eigenfrequency:.1e} (eigenfrequencies)"
    else:
        out.status = "differs"
        what = "mode count" if out.eigenfrequency is None else f"eigenfrequencies differ by {out.eigenfrequency:.2g}"
        out.message = f"differs: {what} although the stored equilibrium is one of sus's"
    return out


def complex_stiffness(mats, f: float = 1.0) -> np.ndarray:
    """SUMCON's complex stiffness Kc over all coordinates: the real stiffness the dynamics sees (K and
    the heat links') plus i φ(f) of every lossy part (structural losses: the same at any f)."""
    dynamic = mats.dynamic()
    kc = dynamic.K.astype(complex)
    for part in dynamic.parts:
        kc[np.ix_(part.idx, part.idx)] += 1j * part.phi(f) * part.local
    return kc


def _stored_keys(model, stored) -> list[str]:
    index = model.compiled.index
    vertical = _vertical(model)
    out = []
    for name in stored.get("subminvars", {}):
        key = name if name in index else vertical + name[1:]
        if key in index:
            out.append(key)
    return out


def _support_columns(model, stored, matrix):
    """SUMCON's var × param matrix on sus's support coordinates.

    With several grounds (sus makes the others points of the first), a translation of sus's
    support moves them all: its column is the sum of the grounds' columns; a rotation moves
    the others along arcs, which SUMCON's columns do not give (NaN: not compared).
    """
    allparams = stored.get("allparams", [])
    c = model.compiled
    mats = model.equilibrium().matrices
    names = [c.names[k] for k in mats.param]
    grounds = sorted({p[len(d):] for p in allparams for d in ("pitch",) if p.startswith(d)})
    out = np.full((matrix.shape[0], len(names)), np.nan)
    for j, name in enumerate(names):
        dof = next((d for d in ("pitch", "yaw", "roll", "x", "y", "z") if name.startswith(d)), None)
        if name not in allparams or dof is None:
            return None
        if len(grounds) == 1 or dof in ("x", "y", "z"):
            out[:, j] = sum(matrix[:, allparams.index(dof + g)] for g in grounds if dof + g in allparams)
    return out
