"""Renderers: rich tables for people, plain dicts for --json."""

from __future__ import annotations

import numpy as np


def format_dominant(dominant) -> str:
    return "  ".join(f"{name}({amp:+.3f})" for name, amp in dominant)


def modes_dict(model, modes, threshold: float) -> dict:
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


def modes_table(model, modes, threshold: float):
    from rich.table import Table

    table = Table(title=f"Normal modes of {model.name}", caption=model.compiled.description or None)
    table.add_column("N", justify="right")
    table.add_column("f (Hz)", justify="right")
    lossy = any(m.q is not None for m in modes.modes)
    if lossy:
        table.add_column("Q", justify="right")
        table.add_column("dilution", justify="right")
    table.add_column(f"type (|amplitude| ≥ {threshold:g})")
    for m in modes.modes:
        freq = "0 (free)" if m.zero else f"{m.frequency:.6g}"
        extra = []
        if lossy:
            extra = [f"{m.q:.3g}" if m.q else "–", f"{m.dilution:.3g}" if m.dilution else "–"]
        table.add_row(str(m.index), freq, *extra, format_dominant(m.dominant(modes.coordinates, threshold)))
    return table


def equilibrium_dict(model, eq) -> dict:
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


def equilibrium_tables(model, eq):
    from rich.table import Table

    c = model.compiled
    data = equilibrium_dict(model, eq)
    coords = Table(title=f"Equilibrium of {model.name}")
    coords.add_column("coordinate")
    coords.add_column("value", justify="right")
    coords.add_column("unit")
    coords.add_column("nominal", justify="right")
    coords.add_column("residual", justify="right")
    for i in np.r_[c.indices("var"), c.indices("float")]:
        co = c.coordinates[i]
        angle = co.dof in ("yaw", "pitch", "roll")
        coords.add_row(co.name, f"{eq.x[i]:.9g}", "rad" if angle else "m", f"{c.nominal[i]:.6g}",
                       f"{eq.residual[i]:.2e} {'N·m' if angle else 'N'}")
    wires = Table(title="Wires")
    wires.add_column("wire")
    wires.add_column("tension (N)", justify="right")
    wires.add_column("length (m)", justify="right")
    wires.add_column("unstretched (m)", justify="right")
    for name, t in eq.tensions.items():
        wires.add_row(name, f"{t:.6g}", f"{eq.lengths[name]:.9g}", f"{eq.unstretched[name]:.9g}")
    return [coords, wires], f"largest residual force/torque: {data['residual']:.3g}"


def summary(model) -> tuple[dict, list]:
    c = model.compiled
    counts = {kind: int(c.indices(kind).size) for kind in ("var", "float", "param")}
    data = {
        "model": c.name, "file": c.file, "frame": c.frame, "description": c.description,
        "bodies": [b.id for b in c.bodies], "support": c.support.id,
        "wires": [w.name for w in c.wires], "blades": list(c.blades),
        "springs": [s.name for s in c.springs if not s.name.startswith("blade ")],
        "floats": list(c.floats), "dampers": [d.name for d in c.dampers],
        "coordinates": counts, "parameters": len(c.parameters),
        "unsupported": list(c.unsupported),
    }
    rows = [
        ("frame", c.frame),
        ("bodies", f"{len(c.bodies)}: " + ", ".join(f"{b.id}" + (f" ({b.label})" if b.label else "") for b in c.bodies)),
        ("support", c.support.id),
        ("wires", f"{len(c.wires)}: " + ", ".join(w.name for w in c.wires)),
        ("blades", f"{len(c.blades)}: " + ", ".join(c.blades)),
        ("springs", f"{len(data['springs'])}: " + ", ".join(data["springs"])),
        ("floats", f"{len(c.floats)}: " + ", ".join(c.floats)),
        ("dampers", f"{len(c.dampers)}: " + ", ".join(data["dampers"])),
        ("coordinates", f"{counts['var']} vars, {counts['float']} floats, {counts['param']} params"),
        ("parameters", str(len(c.parameters))),
    ]
    return data, rows


def shape_dict(model, mode, body_fixed: bool = False) -> dict:
    """One mode's shape per body and DOF (m and rad, unit 2-norm over the coordinates).

    ``body_fixed`` gives the rotations as small rotations about each body's own axes
    (rx, ry, rz; seed 001's e2ni) instead of Euler-angle increments: they differ where the
    equilibrium is tilted.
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
        axes = {"ligo": ("x", "y", "z"), "virgo": ("z", "x", "y")}[c.frame]  # internal x, y, z in model names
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


def shape_table(model, mode, body_fixed: bool = False):
    from rich.table import Table

    data = shape_dict(model, mode, body_fixed)
    dofs = {"ligo": ("x", "y", "z", "yaw", "pitch", "roll"), "virgo": ("x", "y", "z", "pitch", "yaw", "roll")}
    if body_fixed:
        dofs = {"ligo": ("x", "y", "z", "rx", "ry", "rz"), "virgo": ("x", "y", "z", "rx", "ry", "rz")}
    table = Table(title=f"{model.name} mode {mode.index}: {mode.frequency:.6g} Hz (m and rad, unit norm"
                        f"{'; rotations about body axes' if body_fixed else ''})")
    table.add_column("body")
    for dof in dofs[model.compiled.frame]:
        table.add_column(dof, justify="right")
    labels = {b.id: b.label or b.id for b in model.compiled.bodies}
    for owner, values in data["shape"].items():
        if owner not in labels:
            continue
        cells = [f"{values[d]:.6g}" if d in values and abs(values[d]) >= 1e-4 else
                 ("0" if d in values else "") for d in dofs[model.compiled.frame]]
        table.add_row(f"{owner} ({labels[owner]})" if owner in labels and labels[owner] != owner else owner, *cells)
    return table
