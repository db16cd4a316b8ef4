"""The JSON contracts of ``--json``: one plain dict per command, in one place.

Every command that prints JSON builds it here, so the shapes README.md documents are
the shapes in this file. Numbers are SI: Hz, m, rad, N, N·m, K; arrays are lists.
"""

from __future__ import annotations

import numpy as np

from ..model.conventions import FRAMES


def modes_dict(model, modes, threshold: float) -> dict:
    """`sus modes --json`: every mode, sorted by frequency, with its unit-norm shape."""
    names = modes.coordinates
    return {
        "model": model.name,
        "coordinates": names,
        "modes": [
            {"index": m.index, "frequency": m.frequency, "zero": bool(m.zero), "q": m.q, "dilution": m.dilution,
             "dominant": [{"coordinate": c, "amplitude": a} for c, a in m.dominant(names, threshold)],
             "shape": {c: float(v) for c, v in zip(names, m.shape)}}
            for m in modes.modes
        ],
    }


def shape_dict(model, mode, body_fixed: bool = False) -> dict:
    """`sus modes --shape N --json`: one mode's shape per body and DOF (m and rad, unit 2-norm).

    ``body_fixed`` gives the rotations as small rotations about each body's own axes
    (rx, ry, rz; as in Barton's Mathematica toolkit, e2ni) instead of Euler-angle
    increments: they differ where the equilibrium is tilted.
    """
    c = model.compiled
    names = model.coordinates
    rows = {}
    for co, value in zip((c.coordinates[c.index[n]] for n in names), mode.shape):
        rows.setdefault(co.owner, {})[co.dof] = float(value)
    if body_fixed:
        from ..mechanics.kinematics import Context, angular_velocity_jacobian

        eq = model.equilibrium()
        v = np.zeros(len(c.names))
        v[c.indices("var")] = mode.shape
        axes = FRAMES[c.frame].axis_names  # the internal x, y, z axes in the model's names
        for b in c.bodies:
            idx = list(b.frame.deps)
            _, rot = b.frame.pose(Context(eq.x, idx, c.order))
            w = angular_velocity_jacobian(rot) @ v[idx]     # about the body's internal x, y, z
            row = rows[b.id]
            for dof in ("yaw", "pitch", "roll"):
                row.pop(dof, None)
            for k, axis in enumerate(axes):
                row[f"r{axis}"] = float(w[k])
    return {"model": model.name, "index": mode.index, "frequency": mode.frequency, "shape": rows,
            "rotations": "body-fixed" if body_fixed else "euler"}


def equilibrium_dict(model, eq) -> dict:
    """`sus equilibrium --json`: coordinates (m, rad), tensions (N), residuals (N, N·m)."""
    c = model.compiled
    return {
        "model": model.name,
        "coordinates": {c.names[i]: float(eq.x[i]) for i in c.indices("var")},
        "floats": {c.names[i]: float(eq.x[i]) for i in c.indices("float")},
        "tensions": dict(eq.tensions),
        "unstretched_lengths": dict(eq.unstretched),
        "residual": eq.max_residual,
        "residuals": {c.names[i]: float(eq.residual[i]) for i in np.r_[c.indices("var"), c.indices("float")]},
        "held": list(eq.held),
    }


def summary_dict(model) -> dict:
    """`sus validate --json`: what the compiled model contains."""
    c = model.compiled
    return {
        "model": c.name, "file": c.file, "frame": c.frame, "description": c.description,
        "bodies": [b.id for b in c.bodies], "support": c.support.id,
        "wires": [w.name for w in c.wires], "blades": list(c.blades),
        "springs": [s.name for s in c.springs if not s.blade],
        "floats": list(c.floats), "dampers": [d.name for d in c.dampers],
        "coordinates": {kind: int(c.indices(kind).size) for kind in ("var", "float", "param")},
        "parameters": len(c.parameters),
        "unsupported": list(c.unsupported),
    }


def tf_dict(model, f, responses) -> dict:
    """`sus tf --json`: per input/output pair, magnitude, phase (deg), real and imaginary parts."""
    return {"model": model.name, "frequency": np.asarray(f).tolist(), "responses": [
        {"input": r["input"], "output": r["output"], "unit": r["unit"],
         "magnitude": np.abs(r["value"]).tolist(), "phase": np.degrees(np.angle(r["value"])).tolist(),
         "real": r["value"].real.tolist(), "imag": r["value"].imag.tolist()} for r in responses]}


def noise_dict(model, output, f, asd, unit, temperatures, contributions=None, strain=None) -> dict:
    """`sus noise --json`: the total ASD, its unit, the temperature(s) (K) and the budget.

    ``strain`` is ``{"arm_length": L, "optics": N}`` when the ASD was scaled to strain.
    """
    temps = sorted(set(temperatures))
    data = {"model": model.name, "output": output, "frequency": np.asarray(f).tolist(), "asd": asd.tolist(),
            "unit": unit, "temperature": (temps[0] if len(temps) == 1 else temps) if temps else None}
    if strain is not None:
        data.update(strain=True, arm_length=strain["arm_length"], optics=strain["optics"])
    if contributions is not None:
        data["contributions"] = {k: v.tolist() for k, v in contributions.items()}
    return data


def plot_dict(model, files, mode, views, frequency=None, amplitude=None) -> dict:
    """`sus plot --json`: what was drawn."""
    from .plots3d import default_views   # only `sus plot` needs it: kept off the start-up of the rest

    data = {"model": model.name, "files": [str(p) for p in files], "mode": mode,
            "views": [v if isinstance(v, str) else list(v) for v in (views or default_views(mode))]}
    if mode is not None:
        data.update(frequency=frequency, amplitude=amplitude)
    return data
