"""Renderers for people: tables (report/text_table.py: plain text, or rich on a terminal; the
--json dicts are in report/json.py), and the rows of --csv tables (units in the header)."""

from __future__ import annotations

import numpy as np

from ..model.conventions import FRAMES

from . import json as contracts
from .text_table import TextTable


def format_dominant(dominant) -> str:
    return "  ".join(f"{name}({amp:+.3f})" for name, amp in dominant)


def modes_table(model, modes, threshold: float):
    table = TextTable(title=f"Normal modes of {model.name}", caption=model.compiled.description or None)
    table.add_column("N", justify="right")
    table.add_column("f (Hz)", justify="right")
    lossy = any(m.q is not None for m in modes.modes)
    if lossy:
        table.add_column("Q", justify="right")
        table.add_column("dilution", justify="right")
    table.add_column(f"type (|amplitude| ≥ {threshold:g}; unit-norm shape, m and rad)")
    for m in modes.modes:
        freq = "0 (free)" if m.zero else f"{m.frequency:.6g}"
        extra = []
        if lossy:
            extra = [f"{m.q:.3g}" if m.q else "–", f"{m.dilution:.3g}" if m.dilution else "–"]
        table.add_row(str(m.index), freq, *extra, format_dominant(m.dominant(modes.coordinates, threshold)))
    return table


def decades(f):
    """Indices of frequencies near each decade (and the ends), for a compact table."""
    marks = 10.0 ** np.arange(np.floor(np.log10(f[0])), np.ceil(np.log10(f[-1])) + 1)
    picks = {0, f.size - 1}
    for m in marks:
        for factor in (1, 3):
            t = m * factor
            if f[0] <= t <= f[-1]:
                picks.add(int(np.argmin(np.abs(np.log(f) - np.log(t)))))
    return sorted(picks)


def tf_table(loaded, f, responses):
    """A few frequencies (near each decade and 3 ×) of each transfer function: magnitude and phase."""
    table = TextTable(title=f"Transfer functions of {loaded.name} (use --plot, --csv or --json for all points)")
    table.add_column("f (Hz)", justify="right")
    for r in responses:
        table.add_column(f"|{r['input']} → {r['output']}| ({r['unit']})", justify="right")
        table.add_column("phase (°)", justify="right")
    for i in decades(f):
        row = [f"{f[i]:.4g}"]
        for r in responses:
            row += [f"{abs(r['value'][i]):.4g}", f"{np.degrees(np.angle(r['value'][i])):.1f}"]
        table.add_row(*row)
    return table


def noise_table(loaded, f, asd, contributions, unit, what, temps):
    """The total noise and its four largest contributions near each decade; (table, number not shown)."""
    temps = sorted(set(temps))
    at = f", {temps[0]:g} K" if len(temps) == 1 else (f", {min(temps):g}–{max(temps):g} K" if temps else "")
    table = TextTable(title=f"Suspension thermal noise of {loaded.name} at {what}{at}: ASD in {unit}")
    table.add_column("f (Hz)", justify="right")
    table.add_column(f"total ({unit})", justify="right", style="bold")
    # the contributions that matter most somewhere in the band
    share = {k: np.max(v / np.maximum(asd, 1e-300)) for k, v in contributions.items()}
    ranked = sorted(contributions, key=lambda k: -share[k])[:4]
    for name in ranked:
        table.add_column(name, justify="right")
    for i in decades(f):
        table.add_row(f"{f[i]:.4g}", f"{asd[i]:.3g}", *[f"{contributions[n][i]:.3g}" for n in ranked])
    return table, len(contributions) - len(ranked)


def equilibrium_tables(model, eq):
    c = model.compiled
    coords = TextTable(title=f"Equilibrium of {model.name}")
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
    wires = TextTable(title="Wires")
    wires.add_column("wire")
    wires.add_column("tension (N)", justify="right")
    wires.add_column("length (m)", justify="right")
    wires.add_column("unstretched (m)", justify="right")
    for name, t in eq.tensions.items():
        wires.add_row(name, f"{t:.6g}", f"{eq.lengths[name]:.9g}", f"{eq.unstretched[name]:.9g}")
    return [coords, wires], f"largest residual force/torque: {eq.max_residual:.3g} N or N·m"


def summary_table(model):
    """`sus validate`: a one-screen summary of the compiled model."""
    from rich.table import Table

    c = model.compiled
    data = contracts.summary_dict(model)
    counts = data["coordinates"]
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
    table = Table(title=f"{data['model']} ({data['file']}): valid", show_header=False)
    table.add_column(style="bold")
    table.add_column()
    for key, value in rows:
        table.add_row(key, value)
    return table


def shape_table(model, mode, body_fixed: bool = False):
    data = contracts.shape_dict(model, mode, body_fixed)
    # Euler-angle increments in the frame's coordinate order, or rotations about the body's x, y, z
    columns = ("x", "y", "z", "rx", "ry", "rz") if body_fixed else FRAMES[model.compiled.frame].dofs
    table = TextTable(title=f"{model.name} mode {mode.index}: {mode.frequency:.6g} Hz (m and rad, unit norm"
                        f"{'; rotations about body axes' if body_fixed else ''})")
    table.add_column("body")
    for dof in columns:
        table.add_column(dof, justify="right")
    labels = {b.id: b.label or b.id for b in model.compiled.bodies}
    for owner, values in data["shape"].items():
        if owner not in labels:
            continue
        cells = [f"{values[d]:.6g}" if d in values and abs(values[d]) >= 1e-4 else
                 ("0" if d in values else "") for d in columns]
        table.add_row(f"{owner} ({labels[owner]})" if owner in labels and labels[owner] != owner else owner, *cells)
    return table


# --- plain tables for --csv: (header, rows), one unit per column in the header -----------

def _angle(co) -> bool:
    return co.dof in ("yaw", "pitch", "roll")


def modes_csv(model, modes):
    """One row per mode: index, frequency, Q, dilution, then the unit-norm shape."""
    c = model.compiled
    names = modes.coordinates
    header = ["mode", "frequency (Hz)", "zero", "Q", "dilution"] + [
        f"{n} ({'rad' if _angle(c.coordinates[c.index[n]]) else 'm'})" for n in names]
    rows = [[m.index, m.frequency, int(bool(m.zero)), "" if m.q is None else m.q,
             "" if m.dilution is None else m.dilution, *m.shape] for m in modes.modes]
    return header, rows


def equilibrium_csv(model, eq):
    """One row per coordinate (vars, then floats): value, nominal, residual."""
    c = model.compiled
    header = ["coordinate", "kind", "value", "unit", "nominal", "residual", "residual unit"]
    rows = []
    for kind in ("var", "float"):
        for i in c.indices(kind):
            co = c.coordinates[i]
            rows.append([co.name, kind, eq.x[i], "rad" if _angle(co) else "m", c.nominal[i], eq.residual[i],
                         "N·m" if _angle(co) else "N"])
    return header, rows


def tf_csv(f, responses):
    """One row per frequency: magnitude and phase of every response."""
    header = ["frequency (Hz)"]
    cols = [f]
    for r in responses:
        name = f"{r['input']}->{r['output']}"
        header += [f"{name} magnitude ({r['unit']})", f"{name} phase (deg)"]
        cols += [np.abs(r["value"]), np.degrees(np.angle(r["value"]))]
    return header, list(zip(*cols))


def noise_csv(f, asd, contributions, unit):
    """One row per frequency: the total ASD and each contribution shown."""
    names = list(contributions)
    header = ["frequency (Hz)", f"total ({unit})"] + [f"{n} ({unit})" for n in names]
    return header, list(zip(f, asd, *[contributions[n] for n in names]))


def csv_text(header, rows) -> str:
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([f"{v:.10g}" if isinstance(v, (float, np.floating)) else v for v in row])
    return buf.getvalue()
