"""Resonances in measured data (peaks of |H|) and the pairing of measured with model modes."""

from __future__ import annotations

import numpy as np


def find_peaks(f: np.ndarray, H: np.ndarray, coherence: np.ndarray | None = None, *,
               prominence_db: float = 6.0, min_coherence: float = 0.5) -> np.ndarray:
    """Frequencies (Hz) of the resonance peaks of |H|: local maxima standing at least
    ``prominence_db`` above their surroundings, at points of coherence ≥ ``min_coherence``
    (when known); each refined by a parabola through the three points around it (in log f, dB)."""
    from scipy.signal import find_peaks as scipy_peaks

    order = np.argsort(f)
    f, H = np.asarray(f)[order], np.asarray(H)[order]
    db = 20 * np.log10(np.maximum(np.abs(H), 1e-300))
    if coherence is not None:
        coherence = np.asarray(coherence)[order]
        db = np.where(coherence >= min_coherence, db, -np.inf)
    found, _ = scipy_peaks(np.where(np.isfinite(db), db, np.nanmin(db[np.isfinite(db)]) if np.any(np.isfinite(db))
                                    else 0), prominence=prominence_db)
    out = []
    x = np.log(f)
    for i in found:
        if 0 < i < f.size - 1 and np.all(np.isfinite(db[i - 1:i + 2])):
            y0, y1, y2 = db[i - 1:i + 2]
            denom = y0 - 2 * y1 + y2
            # parabola vertex on a possibly uneven grid: use the local spacing
            h1, h2 = x[i] - x[i - 1], x[i + 1] - x[i]
            if denom < 0 and abs(h1 - h2) < 0.1 * max(h1, h2):
                shift = 0.5 * (y0 - y2) / denom * (h1 + h2) / 2
                out.append(float(np.exp(x[i] + shift)))
                continue
        out.append(float(f[i]))
    return np.array(out)


def pair_modes(measured: np.ndarray, model: np.ndarray, sigma: np.ndarray | None = None,
               mismatch: np.ndarray | None = None) -> np.ndarray:
    """For each measured frequency, the index of its model mode: the one-to-one assignment that
    minimises Σ (Δf/σ)² (σ = the measured uncertainty, or the frequency itself: a relative
    difference), so two measured modes never share a model mode. ``mismatch`` (measured × model,
    boolean) marks pairs whose types disagree: they cost 10⁶ more, so they are used only when
    nothing else is left. −1 where no model mode is left."""
    from scipy.optimize import linear_sum_assignment

    measured = np.asarray(measured, dtype=float)
    model = np.asarray(model, dtype=float)
    scale = measured if sigma is None else np.asarray(sigma, dtype=float)
    cost = ((model[None, :] - measured[:, None]) / scale[:, None]) ** 2
    if mismatch is not None:
        cost = cost + 1e6 * np.asarray(mismatch, dtype=float)
    rows, cols = linear_sum_assignment(cost)
    out = np.full(measured.size, -1)
    out[rows] = cols
    return out


def nearest(frequencies: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Index of the nearest (in log frequency) of ``targets`` to each of ``frequencies``."""
    targets = np.asarray(targets, dtype=float)
    good = targets > 0
    idx = np.nonzero(good)[0]
    if idx.size == 0:
        return np.full(len(frequencies), -1)
    d = np.abs(np.log(np.asarray(frequencies)[:, None]) - np.log(targets[good][None, :]))
    return idx[np.argmin(d, axis=1)]
