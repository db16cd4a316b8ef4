"""Rich tables and ``--json`` contracts of the studies."""

from __future__ import annotations

import numpy as np

from ..version import __version__
from .results import summary


def _num(v):
    return None if v is None or not np.isfinite(v) else float(v)


def _fmt(v, digits=5):
    return "—" if v is None or not np.isfinite(v) else f"{v:.{digits}g}"


def _majority(dofs) -> str:
    dofs = [d for d in dofs if d]
    if not dofs:
        return ""
    values, counts = np.unique(dofs, return_counts=True)
    return str(values[np.argmax(counts)])


def sweep_dict(result) -> dict:
    return {"sus_version": __version__, "study": result.record, "parameters": result.varied,
            "points": [{"values": dict(zip(result.varied, map(float, result.inputs[s]))), "ok": bool(result.ok[s]),
                        "reason": result.reasons[s] or None,
                        "modes": [{"mode": label, "frequency": _num(result.frequencies[s, k]),
                                   "dof": str(result.dofs[s, k]) or None, "mac": _num(result.macs[s, k])}
                                  for k, label in enumerate(result.labels)] if result.modes else [],
                        "outputs": {key: _num(result.values[s, j]) for j, (key, _) in enumerate(result.columns)}}
                       for s in range(result.n)]}


def sweep_table(result):
    from rich.table import Table

    n = result.n
    shown = list(range(n)) if n <= 7 else sorted({0, n // 4, n // 2, (3 * n) // 4, n - 1})
    table = Table(title=f"sweep over {', '.join(result.varied)}: {n} points, {int((~result.ok).sum())} failed "
                        "(modes tracked by shape; Hz)")
    table.add_column("mode", justify="right")
    table.add_column("dof")
    for s in shown:
        table.add_column(", ".join(f"{_fmt(x, 4)}" for x in result.inputs[s]), justify="right")
    if result.modes:
        for k, label in enumerate(result.labels):
            table.add_row(label, _majority(result.dofs[result.ok, k]),
                          *[_fmt(result.frequencies[s, k]) for s in shown])
    for j, (key, unit) in enumerate(result.columns):
        table.add_row(key, unit, *[_fmt(result.values[s, j]) for s in shown])
    for s in range(n):
        if not result.ok[s]:
            table.caption = (table.caption or "") + f"point {s} failed: {result.reasons[s]}\n"
    return table


def mc_dict(result, breaks) -> dict:
    return {"sus_version": __version__, "study": result.record, "samples": result.n,
            "failed": [{"sample": s, "reason": result.reasons[s]} for s in range(result.n) if not result.ok[s]],
            "summary": [{k: (_num(v) if isinstance(v, float) else v) for k, v in e.items()} for e in summary(result)],
            "broken": [{"sample": s, "limit": lim, "value": _num(v)} for s, lim, v in breaks],
            "varied": result.varied}


def mc_table(result, breaks):
    from rich.console import Group
    from rich.table import Table

    table = Table(title=f"Monte Carlo: {result.n} samples, {int((~result.ok).sum())} failed")
    for name, justify in (("output", "left"), ("dof", "left"), ("mean", "right"), ("std", "right"),
                          ("p5", "right"), ("p50", "right"), ("p95", "right")):   # a long output name folds, whole
        table.add_column(name, justify=justify, overflow="fold" if name == "output" else "ellipsis")
    for e in summary(result):
        table.add_row(e["output"], e.get("dof", ""), *[_fmt(e.get(k)) for k in ("mean", "std", "p5", "p50", "p95")])
    parts = [table]
    if breaks:
        bad = Table(title=f"{len(breaks)} limit breaks")
        for name in ("sample", "limit", "value"):
            bad.add_column(name)
        for s, lim, v in breaks[:50]:
            bad.add_row(str(s), lim, _fmt(v) if result.ok[s] else f"failed: {result.reasons[s]}")
        parts.append(bad)
    return Group(*parts)


def sensitivity_dict(result, record) -> dict:
    return {"sus_version": __version__, "study": record, "parameters": result.nominal,
            "modes": [{"mode": k + 1, "frequency": float(f), "dof": result.dofs[k],
                       "difference": {p: _num(result.difference[k, j]) for j, p in enumerate(result.params)},
                       "eigen": {p: _num(result.eigen[k, j]) for j, p in enumerate(result.params)}}
                      for k, f in enumerate(result.frequencies)],
            "outputs": [{"output": key, "value": _num(result.values[i]),
                         "difference": {p: _num(result.output_difference[i, j]) for j, p in enumerate(result.params)}}
                        for i, (key, _) in enumerate(result.columns)]}


def sensitivity_table(result):
    from rich.table import Table

    table = Table(title="normalised sensitivities p/f · ∂f/∂p (central differences; "
                        "the exact eigenvalue derivative in --json)")
    table.add_column("mode", justify="right")
    table.add_column("f (Hz)", justify="right")
    table.add_column("dof")
    for p in result.params:
        table.add_column(p, justify="right")
    for k, f in enumerate(result.frequencies):
        table.add_row(str(k + 1), _fmt(f), result.dofs[k], *[_fmt(result.difference[k, j], 4)
                                                             for j in range(len(result.params))])
    if result.columns:   # the outputs' values are not frequencies: their units go beside them
        table.add_section()
    for i, (key, unit) in enumerate(result.columns):
        table.add_row(key, _fmt(result.values[i]), unit, *[_fmt(result.output_difference[i, j], 4)
                                                            for j in range(len(result.params))])
    return table


def comparison_tables(model, tfs, mode_lists) -> list:
    """``sus compare``: per measured TF its peaks beside the nearest model modes, per mode list
    each measured mode beside its model mode (Δf, pull, MAC when shapes were measured)."""
    from rich import box
    from rich.table import Table

    tables = []
    for c in tfs:
        median = c.median_abs_log_ratio
        where = f"{c.coherent_points} coherent points" if c.coherence is not None else f"{c.f.size} points"
        table = Table(title=f"{c.label} ({c.output} / {c.input}): median |ln(model/measured)| = "
                            f"{median:.3g} over {where}")
        table.add_column("measured peak (Hz)", justify="right")
        table.add_column("nearest model mode", justify="right")
        table.add_column("f (Hz)", justify="right")
        table.add_column("model − measured (Hz)", justify="right")
        table.add_column("type")
        for p in c.peaks:
            table.add_row(f"{p['measured']:.5g}", str(p["mode"]), f"{p['model']:.5g}", f"{p['difference']:+.3g}",
                          p["dominant"])
        if not c.peaks:
            table.caption = "no resonance peak found in the data"
        tables.append(table)
    for c in mode_lists:
        # without vertical rules, numbers stay whole on an 80-column terminal (headers and types wrap)
        table = Table(title=f"Measured modes of {c.file} against {model.name}", box=box.SIMPLE_HEAVY,
                      caption="Δf = model − measured")
        shapes = any(r["mac"] is not None for r in c.rows)   # a MAC column only for measured shapes
        for name in ("label", "measured\n(Hz)", "±σ\n(Hz)", "model\nmode", "model\n(Hz)", "Δf\n(Hz)", "Δf/σ",
                     *(["MAC"] if shapes else []), "type"):
            numeric = name not in ("label", "type")
            table.add_column(name, justify="right" if numeric else "left", no_wrap=numeric)
        for r in c.rows:
            mac = [f"{r['mac']:.3f}" if r["mac"] is not None else "–"] if shapes else []
            table.add_row(r["label"] or "", f"{r['measured']:.6g}", f"{r['sigma']:.2g}" if r["sigma"] else "–",
                          str(r["mode"]), f"{r['model']:.6g}", f"{r['difference']:+.3g}",
                          f"{r['pull']:+.2f}" if r["pull"] is not None else "–", *mac, r["dominant"])
        tables.append(table)
    return tables


def fit_tables(result) -> tuple[list, list[str]]:
    """``sus fit``: the parameters with 1σ (and their correlation matrix), and the notes for
    stderr (parameters the data do not constrain, strongly correlated pairs)."""
    from rich.table import Table

    table = Table(title=f"Fit: chi2/dof = {result.chi2:.5g}/{result.dof} = {result.reduced_chi2:.4g} "
                        f"(start {result.start_chi2:.5g}), {result.evaluations} model evaluations",
                  caption=("uncertainties from the measured uncertainties" if result.absolute else
                           "uncertainties scaled by chi2/dof (a measurement has no uncertainty)")
                          + f"; {result.message}")
    for name in ("parameter", "start", "best", "1σ", "σ/|best|", "note"):
        table.add_column(name, justify="left" if name in ("parameter", "note") else "right")
    for p, b, s in zip(result.parameters, result.best, result.sigma):
        note = "unconstrained" if p.name in result.unconstrained else ""
        table.add_row(p.name, f"{p.start:.8g}", f"{b:.8g}", f"{s:.3g}", f"{s / abs(b):.2g}" if b else "–", note)
    tables = [table]
    names = [p.name for p in result.parameters]
    if len(names) > 1:
        corr = Table(title="Correlation matrix")
        corr.add_column("")
        for n in names:
            corr.add_column(n, justify="right")
        for n, row in zip(names, result.correlation):
            corr.add_row(n, *[f"{v:+.3f}" for v in row])
        tables.append(corr)
    notes = []
    if result.unconstrained:
        notes.append(f"warning: the data do not constrain {', '.join(result.unconstrained)} (near-zero singular "
                     "values of the Jacobian): their values are not determined, only combinations of them")
    for a, b, c in result.correlated:
        notes.append(f"note: {a} and {b} are correlated ({c:+.4f}): the data constrain mainly a combination of them")
    return tables, notes
