"""Pictures of studies: a sweep's tracked mode frequencies, a Monte Carlo histogram."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..report.files import check_writable
from ..report.plots import save_figure

DOF_COLOURS = {"x": "#1f77b4", "y": "#ff7f0e", "z": "#2ca02c", "yaw": "#d62728", "pitch": "#9467bd",
               "roll": "#8c564b"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def sweep(path: Path, result, title: str, *, log_x: bool = False, force: bool = False) -> Path:
    """Frequency (Hz, log) against the swept parameter: one line per tracked mode, coloured by
    the DOF that dominates it over most of the sweep."""
    if len(result.varied) != 1:
        raise UsageError("--plot draws sweeps of one parameter (this sweep varies "
                         f"{', '.join(result.varied)})")
    path = check_writable(path, force)
    plt = _pyplot()
    x = result.inputs[:, 0]
    fig, ax = plt.subplots(figsize=(9, 6))
    seen = set()
    for k, label in enumerate(result.labels):
        f = result.frequencies[:, k]
        live = np.isfinite(f) & (f > 0)
        if not live.any():
            continue
        dofs, counts = np.unique(result.dofs[result.ok, k], return_counts=True)
        dof = str(dofs[np.argmax(counts)])
        colour = DOF_COLOURS.get(dof, "#404040")
        ax.plot(x[live], f[live], "-", marker="." if live.sum() < 30 else None, color=colour, lw=1.3,
                label=dof if dof not in seen else None)
        seen.add(dof)
    failed = ~result.ok
    for xf in x[failed]:
        ax.axvline(xf, color="#bbbbbb", lw=0.8, ls=":")
    ax.set_yscale("log")
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(result.varied[0])
    ax.set_ylabel("frequency (Hz)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    order = [d for d in DOF_COLOURS if d in seen]
    handles = {h.get_label(): h for h in ax.get_lines() if not h.get_label().startswith("_")}
    ax.legend([handles[d] for d in order], order, title="dominant DOF", loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize=9)
    fig.tight_layout()
    save_figure(fig, path, force=force)
    plt.close(fig)
    return path


def histogram(path: Path, result, key: str, title: str, *, force: bool = False) -> Path:
    """Histogram of one output of a Monte Carlo study over its samples."""
    path = check_writable(path, force)
    values = result.output(key)
    values = values[np.isfinite(values)]
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.hist(values, bins=max(5, min(50, int(np.sqrt(values.size)) + 1)), color="#1f77b4", alpha=0.8, edgecolor="white")
    unit = result.unit(key)
    ax.set_xlabel(f"{key} ({unit})" if unit else key)
    ax.set_ylabel("samples")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path, force=force)
    plt.close(fig)
    return path
