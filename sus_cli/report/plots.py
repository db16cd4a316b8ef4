"""Pictures: Bode plots and noise budgets (matplotlib, imported only when plotting).

Every picture is written through :func:`save_figure`, i.e. atomically by
:func:`sus_cli.report.files.write_atomic`, and an existing file is refused unless ``force``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .files import check_writable, write_atomic
from .plot_canvas import DPI, new_figure, plain_log_labels, tight_margins

# matplotlib's default cycle without its grey, which is reserved for "others" in budgets
CYCLE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf"]
OTHERS_STYLE = {"color": "#404040", "ls": "--", "lw": 1.2}


def save_figure(fig, path: Path, *, force: bool = False, dpi: float = DPI) -> Path:
    """Write a matplotlib figure atomically (format from the suffix); refuse to overwrite unless ``force``."""
    return write_atomic(Path(path), lambda tmp: fig.savefig(tmp, dpi=dpi), force=force)


def _phase_axis(ax, phases: list[np.ndarray]) -> None:
    """Limits and ticks in multiples of 90° that cover the (unwrapped) phases."""
    if not phases:
        lo, hi = -180.0, 180.0
    else:
        lo = min(float(np.nanmin(p)) for p in phases)
        hi = max(float(np.nanmax(p)) for p in phases)
        lo, hi = 90.0 * np.floor(lo / 90.0 - 0.05), 90.0 * np.ceil(hi / 90.0 + 0.05)
        if hi - lo < 180.0:  # at least half a turn, centred on the data
            mid = 90.0 * round((lo + hi) / 180.0)
            lo, hi = mid - 90.0, mid + 90.0
    step = 90.0
    while (hi - lo) / step > 8:
        step *= 2
    ax.set_yticks(np.arange(step * np.ceil(lo / step), hi + 1e-9, step))
    ax.set_ylim(lo - 0.04 * (hi - lo), hi + 0.04 * (hi - lo))


def bode(path: Path, f: np.ndarray, responses: list[dict], title: str, *, force: bool = False) -> Path:
    """Log-log magnitude and unwrapped phase (degrees) against frequency (Hz).

    ``responses`` are dicts with ``input``, ``output``, ``unit`` and complex ``value`` over
    ``f``. Responses that are identically zero cannot be drawn on a log axis: they are
    listed in a note on the figure instead."""
    path = check_writable(path, force)
    f = np.asarray(f, dtype=float)
    fig = new_figure(8, 6.5)
    ax_mag, ax_ph = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    drawn, zero, phases = [], [], []
    for k, r in enumerate(responses):
        value = np.asarray(r["value"], dtype=complex)
        name = f"{r['input']} → {r['output']}"
        if not np.any(value != 0):
            zero.append(name)
            continue
        colour = CYCLE[k % len(CYCLE)]
        label = f"{name} ({r['unit']})"
        ax_mag.loglog(f, np.abs(value), color=colour, label=label)
        nonzero = value != 0  # a zero at a single frequency has no phase: leave a gap there
        phase = np.full(f.shape, np.nan)
        phase[nonzero] = np.degrees(np.unwrap(np.angle(value[nonzero])))
        ax_ph.semilogx(f, phase, color=colour, label=label)
        phases.append(phase[nonzero])
        drawn.append(r)
    units = sorted({r["unit"] for r in (drawn or responses)})
    ax_mag.set_ylabel(f"magnitude ({units[0]})" if len(units) == 1 else "magnitude (units in legend)")
    ax_mag.set_title(title)
    ax_mag.grid(True, which="both", alpha=0.3)
    if drawn:
        ax_mag.legend(fontsize="small")
    else:
        ax_mag.set_xscale("log")
        ax_ph.set_xscale("log")
        ax_mag.set_xlim(f.min(), f.max())
        ax_mag.set_yticks([])
        ax_mag.text(0.5, 0.5, "every response is identically zero", transform=ax_mag.transAxes,
                    ha="center", va="center", fontsize=12, color="#404040")
    if zero and drawn:
        shown = ", ".join(zero[:6]) + (f" and {len(zero) - 6} more" if len(zero) > 6 else "")
        ax_mag.text(0.01, 0.01, f"identically zero (not drawn): {shown}", transform=ax_mag.transAxes,
                    ha="left", va="bottom", fontsize=7.5, color="#404040",
                    bbox={"facecolor": "white", "edgecolor": "#bbbbbb", "alpha": 0.85, "pad": 2})
    ax_ph.set_ylabel("phase (deg, unwrapped)")
    ax_ph.set_xlabel("frequency (Hz)")
    _phase_axis(ax_ph, phases)
    ax_ph.grid(True, which="both", alpha=0.3)
    for ax in (ax_mag, ax_ph):
        plain_log_labels(ax)
    tight_margins(fig)
    return save_figure(fig, path, force=force)


def budget(path: Path, f: np.ndarray, total: np.ndarray, contributions: dict, unit: str, title: str,
           top: int = 8, *, force: bool = False) -> Path:
    """A noise budget: the total ASD and its largest contributions.

    The visible range runs from 1e-3 of the total's minimum to a little above its maximum;
    contributions that stay below it, or below 1e-3 of the total, over the whole band, and
    those beyond the ``top`` largest (ranked by their largest share of the total), are summed in quadrature into one "others" line (dashed dark grey, a style no
    contribution uses)."""
    path = check_writable(path, force)
    total = np.asarray(total, dtype=float)
    fig = new_figure(8, 5.5)
    ax = fig.subplots()
    positive = total[np.isfinite(total) & (total > 0)]
    if positive.size:
        lo, hi = positive.min() * 1e-3, positive.max() * 3
        ax.loglog(f, total, color="black", lw=2.5, label="total")
    else:
        lo, hi = 1e-30, 1.0
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.text(0.5, 0.5, "the total noise is identically zero", transform=ax.transAxes,
                ha="center", va="center", fontsize=12, color="#404040")
    scale = np.maximum(total, 1e-300)
    ranked = sorted(contributions.items(), key=lambda kv: -np.max(np.asarray(kv[1]) / scale))
    # what matters: above the visible range, and at least 1e-3 of the total, somewhere in the band
    visible = [(name, asd) for name, asd in ranked
               if np.max(asd) >= lo and np.max(np.asarray(asd) / scale) >= 1e-3][:top]
    shown = {name for name, _ in visible}
    rest = [asd for name, asd in ranked if name not in shown]
    for k, (name, asd) in enumerate(visible):
        ax.loglog(f, asd, lw=1.2, color=CYCLE[k % len(CYCLE)], label=name)
    if rest:
        others = np.sqrt(sum(np.asarray(a) ** 2 for a in rest))
        label = f"{len(rest)} other{'s' if len(rest) > 1 else ''} (quadrature sum)"
        if np.max(others) < lo:
            label += f", below {lo:.0e}"
        ax.loglog(f, others, label=label, **OTHERS_STYLE)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"ASD ({unit})")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if positive.size:
        ax.legend(fontsize="small", loc="upper right")
    plain_log_labels(ax)
    tight_margins(fig)
    return save_figure(fig, path, force=force)
