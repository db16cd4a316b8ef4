"""Pictures of a model against measurements: Bode plots with ratio and coherence panels, mode lists."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..report.plots import save_figure

MEASURED = {"color": "black", "lw": 0, "marker": ".", "ms": 3, "label": "measured"}
MODEL_STYLES = [{"color": "#1f77b4", "lw": 1.5}, {"color": "#d62728", "lw": 1.5, "ls": "--"}]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _frequency_ticks(ax):
    """Plain numbers at 1, 2 and 5 per decade on a log frequency axis (not 10^0 and nothing between)."""
    from matplotlib.ticker import FuncFormatter

    def label(value, _):
        mantissa = value / 10 ** np.floor(np.log10(value) + 1e-9)
        return f"{value:g}" if round(mantissa, 6) in (1.0, 2.0, 5.0) else ""

    ax.xaxis.set_major_formatter(FuncFormatter(label))
    ax.xaxis.set_minor_formatter(FuncFormatter(label))


def bode_against(path: Path, title: str, panels: list[dict], mode_panels: list[dict] = (), *,
                 force: bool = False) -> Path:
    """One column per transfer function: magnitude, phase (degrees), |model/measured| and coherence.

    ``panels``: [{"label", "unit", "f", "measured", "coherence", "models": [(name, complex array)],
    "peaks": [Hz]}]; ``mode_panels``: [{"label", "measured": [Hz], "sigma": [Hz|None], "models":
    [(name, [Hz])]}], drawn as measured/model frequency ratios.
    """
    plt = _pyplot()
    columns = len(panels) + len(mode_panels)
    rows = 4 if panels else 1      # mode lists alone need one row
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns + 1, 9 if panels else 3.6), squeeze=False,
                             sharex="col", gridspec_kw={"height_ratios": [3, 2, 1.5, 1.2][:rows]})
    for col, panel in enumerate(panels):
        mag, ph, ratio, coh = axes[:, col]
        f, meas = panel["f"], panel["measured"]
        mag.loglog(f, np.abs(meas), **MEASURED)
        ph.semilogx(f, np.degrees(np.angle(meas)), **{**MEASURED, "label": None})
        for (name, H), style in zip(panel["models"], MODEL_STYLES):
            mag.loglog(f, np.abs(H), label=name, **style)
            ph.semilogx(f, np.degrees(np.angle(H)), **style)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio.semilogx(f, np.abs(H / meas), **style)
        for fp in panel.get("peaks", []):
            mag.axvline(fp, color="0.6", lw=0.6, ls=":")
        ratio.axhline(1, color="0.5", lw=0.8)
        if panel.get("coherence") is not None:
            coh.semilogx(f, panel["coherence"], color="black", lw=1)
            coh.set_ylim(0, 1.05)
        else:
            coh.text(0.5, 0.5, "no coherence in the file", transform=coh.transAxes, ha="center", va="center",
                     color="0.4")
        mag.set_title(panel["label"], fontsize=9)
        mag.set_ylabel(f"|H| ({panel['unit']})" if panel.get("unit") else "|H|")
        ph.set_ylabel("phase (deg)")
        ph.set_ylim(-190, 190)
        ph.set_yticks([-180, -90, 0, 90, 180])
        ratio.set_ylabel("|model / measured|")
        coh.set_ylabel("coherence")
        coh.set_xlabel("frequency (Hz)")
        for ax in (mag, ph, ratio, coh):
            ax.grid(True, which="both", alpha=0.3)
            _frequency_ticks(ax)
        mag.legend(fontsize=8, loc="best")
    for j, panel in enumerate(mode_panels):
        col = len(panels) + j
        top = axes[0, col]
        for ax in axes[1:, col]:
            ax.axis("off")
        f = np.asarray(panel["measured"], dtype=float)
        for (name, model_f), style in zip(panel["models"], MODEL_STYLES):
            top.semilogx(f, np.asarray(model_f) / f, marker="o", ms=4, lw=0, color=style["color"], label=name)
        sigma = panel.get("sigma")
        if sigma is not None and all(s is not None for s in sigma):
            top.errorbar(f, np.ones_like(f), yerr=np.asarray(sigma, dtype=float) / f, fmt="none", color="black",
                         lw=0.8, label="measured ±1σ")
        top.axhline(1, color="0.5", lw=0.8)
        top.set_title(Path(panel["label"]).name, fontsize=9)
        top.set_ylabel("model / measured frequency")
        top.set_xlabel("measured mode frequency (Hz)")
        top.grid(True, which="both", alpha=0.3)
        _frequency_ticks(top)
        top.tick_params(axis="x", which="both", labelbottom=True)
        top.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    try:
        return save_figure(fig, Path(path), force=force)
    finally:
        plt.close(fig)
