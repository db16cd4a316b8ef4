"""The table of ``sus import sumcon --check``: one row per save file, sus's rebuild against its stored results."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

_STYLE = {"reproduced": "green", "stale": "yellow", "differs": "red", "error": "red", "unsupported": "yellow"}


def _num(v, fmt=".0e") -> str:
    return "" if v is None else format(v, fmt)


def check_table(rows: list[dict]) -> Table:
    """``rows`` are :meth:`sus_cli.studies.sumcon_check.Check.as_dict` results."""
    table = Table(title="sus's rebuild against the stored results (max relative differences; "
                        "eq in m, rad; F/W: residual force at the stored equilibrium / weight)", title_justify="left")
    damped = any(r.get("damping") is not None for r in rows)   # a G column only when a file has dampers
    linked = any(r.get("complex_stiffness") is not None for r in rows)   # Re Kc only when one has heat links
    table.add_column("file", min_width=14, overflow="fold")
    for name in ("status", "n", "eigenf", "eq", "K", "M") + (("G",) if damped else ()) + (("Re Kc",) if linked else ()) \
            + ("F/W",):
        table.add_column(name, justify="left" if name == "status" else "right", no_wrap=True)
    for r in rows:
        ratio = None if r.get("residual") is None or not r.get("weight") else r["residual"] / r["weight"]
        cells = [Path(r["file"]).name, f"[{_STYLE.get(r['status'], 'white')}]{r['status']}[/]",
                 str(r.get("coordinates") or ""), _num(r.get("eigenfrequency")), _num(r.get("equilibrium")),
                 _num(r.get("stiffness")), _num(r.get("mass"))]
        table.add_row(*cells, *([_num(r.get("damping"))] if damped else []),
                      *([_num(r.get("complex_stiffness"))] if linked else []), _num(ratio))
    return table


def notes(rows: list[dict]) -> list[str]:
    """One line per file: the verdict and what was not rebuilt."""
    out = []
    for r in rows:
        message = r["message"]   # an error's message names its file (and line) already
        out.append(message if message.startswith(f"{r['file']}:") else f"{r['file']}: {message}")
        out += [f"{r['file']}: not rebuilt: {n}" for n in r.get("not_rebuilt", [])]
    return out
