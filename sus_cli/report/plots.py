"""Pictures: Bode plots and noise budgets (matplotlib, imported only when plotting)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def bode(path: Path, f: np.ndarray, responses: list[dict], title: str) -> None:
    """Log-log magnitude and phase (degrees) against frequency (Hz)."""
    plt = _pyplot()
    fig, (ax_mag, ax_ph) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5),
                                        gridspec_kw={"height_ratios": [2, 1]})
    for r in responses:
        label = f"{r['input']} → {r['output']} ({r['unit']})"
        ax_mag.loglog(f, np.abs(r["value"]), label=label)
        ax_ph.semilogx(f, np.degrees(np.angle(r["value"])), label=label)
    ax_mag.set_ylabel("magnitude")
    ax_mag.set_title(title)
    ax_mag.grid(True, which="both", alpha=0.3)
    ax_mag.legend(fontsize="small")
    ax_ph.set_ylabel("phase (deg)")
    ax_ph.set_xlabel("frequency (Hz)")
    ax_ph.set_yticks([-180, -90, 0, 90, 180])
    ax_ph.set_ylim(-190, 190)
    ax_ph.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def budget(path: Path, f: np.ndarray, total: np.ndarray, contributions: dict, unit: str, title: str,
           top: int = 8) -> None:
    """A noise budget: the total ASD and its largest contributions."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5))
    ax.loglog(f, total, color="black", lw=2.5, label="total")
    ranked = sorted(contributions.items(), key=lambda kv: -np.max(kv[1] / np.maximum(total, 1e-300)))
    for name, asd in ranked[:top]:
        ax.loglog(f, asd, lw=1.2, label=name)
    if len(ranked) > top:
        rest = np.sqrt(sum(a**2 for _, a in ranked[top:]))
        ax.loglog(f, rest, lw=1, ls="--", color="grey", label=f"{len(ranked) - top} others")
    ax.set_ylim(total.min() / 30, total.max() * 3)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"ASD ({unit})")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", loc="upper right")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def _save(fig, path: Path) -> None:
    """Write atomically: never leave a half-written picture in place of a good one."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=120)
    tmp.replace(path)
