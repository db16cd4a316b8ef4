"""A model against measurements: transfer functions side by side, resonances against model modes.

The numbers ``sus compare`` prints:

* per transfer function, the ratio model/measured at every measured frequency and the median of
  |ln(model/measured)| over the coherent band (points of coherence ≥ 0.9 where the file has
  coherence, else every point): 0.1 means the model is typically 10 % off;
* the resonances found in the data (:func:`sus_cli.studies.peaks.find_peaks`) next to the
  nearest model mode, with the frequency difference;
* per mode list, each measured mode paired one-to-one with a model mode
  (:func:`pair_mode_list`: by frequency and, where the shape is measured, by the MAC of the
  measured and the model shape; a label naming a coordinate, ``pitch3``, pairs preferably with
  a mode that moves that coordinate), the difference in Hz and in σ, and the MAC.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError
from .channelmap import BoundTF
from .measurements import ModeList
from .peaks import find_peaks, nearest, pair_modes

MAC_SIGMA = 0.1       # a shape mismatch 1 − MAC of this costs as much in pairing as 1σ of frequency
COHERENT = 0.9        # coherence of the band the summary numbers are taken over
RANGE_FACTOR = 10.0   # measured frequencies up to this times the highest model mode (see check_range)


def check_range(f: np.ndarray, mode_frequencies: np.ndarray, file: str, line: int | None = None,
                what: str = "measured frequency"):
    """Refuse measured frequencies far above the model's modes: above ten times the highest
    mode frequency of the suspension (its bodies rigid; wires with a density add their violin
    modes to the transfer functions, wires without are massless) the comparison is not what the
    model is made for, and a measurement that reaches there is more likely a wrong file."""
    top = float(np.max(mode_frequencies)) * RANGE_FACTOR
    bad = np.asarray(f) > top
    if np.any(bad):
        raise ModelError(f"{what} {float(np.asarray(f)[bad][0]):g} Hz is outside the model's range (up to "
                         f"{top:.3g} Hz, {RANGE_FACTOR:g} × its highest mode): use --fmax to drop the points "
                         "above it", file=file, line=line)


def predict(model, bound: BoundTF, gains: dict | None = None) -> np.ndarray:
    """The model's transfer function in the measurement's units at the measured frequencies (complex);
    ``gains`` ({channel: gain}) replace the map's calibration gains of those channels."""
    tf = model.transfer(bound.input, bound.output, bound.measured.f)
    return bound.factor_with(gains) * tf.data[:, 0, 0]


def band(bound: BoundTF, fmin: float | None, fmax: float | None) -> BoundTF:
    """The same measurement restricted to fmin ≤ f ≤ fmax (None: no limit)."""
    from dataclasses import replace

    m = bound.measured
    keep = np.ones(m.f.size, dtype=bool)
    if fmin is not None:
        keep &= m.f >= fmin
    if fmax is not None:
        keep &= m.f <= fmax
    if not np.any(keep):
        raise ModelError(f"no measured point of {m.label} between --fmin and --fmax", file=m.file)
    cut = lambda a: None if a is None else a[keep]  # noqa: E731
    return replace(bound, measured=replace(m, f=m.f[keep], H=m.H[keep], coherence=cut(m.coherence),
                                           sigma=cut(m.sigma)))


@dataclass
class TFComparison:
    label: str
    input: str
    output: str
    file: str
    f: np.ndarray
    measured: np.ndarray
    model: np.ndarray
    coherence: np.ndarray | None
    median_abs_log_ratio: float
    coherent_points: int
    peaks: list = field(default_factory=list)   # [{measured, model, mode, difference}]

    @property
    def ratio(self) -> np.ndarray:
        return self.model / self.measured


@dataclass
class ModeComparison:
    file: str
    rows: list   # [{label, measured, sigma, model, mode, difference, pull, mac, dominant}]


def compare_tf(model, bound: BoundTF, modes) -> TFComparison:
    m = bound.measured
    check_range(m.f, modes.frequencies, m.file, m.line)
    H = predict(model, bound)
    with np.errstate(divide="ignore", invalid="ignore"):
        log_ratio = np.abs(np.log(H / m.H))
    coherent = np.isfinite(log_ratio)
    if m.coherence is not None:
        coherent &= m.coherence >= COHERENT
    median = float(np.median(log_ratio[coherent])) if np.any(coherent) else float("nan")
    peaks = []
    found = find_peaks(m.f, m.H, m.coherence)
    freqs = modes.frequencies
    for fp, k in zip(found, nearest(found, freqs)):
        if k < 0:
            continue
        peaks.append({"measured": float(fp), "model": float(freqs[k]), "mode": int(k) + 1,
                      "difference": float(freqs[k] - fp), "dominant": _dominant(modes[k])})
    return TFComparison(bound.label, bound.input, bound.output, m.file, m.f, m.H, H, m.coherence, median,
                        int(np.count_nonzero(coherent)), peaks)


def _dominant(mode) -> str:
    return ", ".join(name for name, _ in mode.dominant(0.3)[:2])


def mac_matrix(modes, measured: ModeList) -> np.ndarray | None:
    """The modal assurance criterion MAC = (φₘ·φ)² / ((φₘ·φₘ)(φ·φ)) of each measured shape φₘ
    with each model shape φ, both over the measured mode's coordinates only (measured × model;
    NaN where a measured mode has no shape, 0 for a model mode that does not move those
    coordinates). D. J. Ewins, "Modal Testing: Theory, Practice and Application". None when no
    measured mode has a shape."""
    if not any(m.shape for m in measured.modes):
        return None
    check_shapes(modes, measured)
    index = {name: i for i, name in enumerate(modes.names)}
    model = np.array([mode.shape for mode in modes.modes]).T          # (coordinates, model modes)
    out = np.full((len(measured.modes), model.shape[1]), np.nan)
    for i, m in enumerate(measured.modes):
        if not m.shape:
            continue
        phi = np.array([e.amplitude for e in m.shape])
        sub = model[[index[e.coordinate] for e in m.shape], :]
        norms = (phi @ phi) * np.sum(sub * sub, axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            out[i] = np.where(norms > 0, (phi @ sub) ** 2 / norms, 0.0)
    return out


def check_shapes(modes, measured: ModeList):
    """Every measured shape coordinate must be a coordinate of the model, once per mode."""
    names = set(modes.names)
    for m in measured.modes:
        seen = set()
        for e in m.shape:
            if e.coordinate not in names:
                known = ", ".join(list(modes.names)[:10])
                raise ModelError(f"unknown coordinate {e.coordinate!r} in a measured mode shape (the model's "
                                 f"coordinates: {known}, ...)", file=e.file, line=e.line, column=e.column, key=e.key)
            if e.coordinate in seen:
                raise ModelError(f"coordinate {e.coordinate!r} appears twice in a mode shape", file=e.file,
                                 line=e.line, column=e.column, key=e.key)
            seen.add(e.coordinate)


def pair_mode_list(modes, measured: ModeList, mac: np.ndarray | None = None) -> np.ndarray:
    """The model mode (0-based index) of each measured mode: one to one, minimising
    Σ (Δf/σ)² + Σ ((1 − MAC)/MAC_SIGMA)² over the measured modes (the second sum over those
    whose shape is measured; ``mac`` is :func:`mac_matrix`'s, computed if not given). A label that
    is a coordinate name (``pitch3``) pairs preferably with a mode that has an amplitude of at
    least 0.3 on that coordinate (of its unit-norm shape), which keeps two close modes of
    different types (the quad's yaw1 and pitch1 modes, 0.15 % apart) apart."""
    freqs = modes.frequencies
    f = measured.frequencies
    if f.size > freqs.size:
        raise ModelError(f"{f.size} measured modes but the model has only {freqs.size}", file=measured.file)
    sigma = np.array([m.sigma if m.sigma else m.frequency for m in measured.modes])
    names = set(modes.names)
    mismatch = None
    labels = [m.label if m.label in names else None for m in measured.modes]
    if any(labels):
        kinds = [{name for name, _ in mode.dominant(0.3)} for mode in modes.modes]
        mismatch = np.array([[label is not None and label not in kind for kind in kinds] for label in labels])
    if mac is None:
        mac = mac_matrix(modes, measured)
    extra = None if mac is None else np.nan_to_num(((1 - mac) / MAC_SIGMA) ** 2, nan=0.0)
    return pair_modes(f, freqs, sigma, mismatch, extra)


def check_mode_range(modes, measured: ModeList):
    """A measured mode more than twice above the model's highest (or below half its lowest) has no
    model mode to be compared with."""
    check_shapes(modes, measured)
    freqs = modes.frequencies[modes.frequencies > 0]
    for m in measured.modes:
        if m.frequency > 2 * freqs.max() or m.frequency < 0.5 * freqs.min():
            raise ModelError(f"measured mode {m.frequency:g} Hz is outside the model's range "
                             f"({freqs.min():.4g}–{freqs.max():.4g} Hz)", file=measured.file, line=m.line,
                             key="frequency")


def compare_modes(modes, measured: ModeList) -> ModeComparison:
    check_mode_range(modes, measured)
    mac = mac_matrix(modes, measured)
    index = pair_mode_list(modes, measured, mac)
    rows = []
    for i, (m, k) in enumerate(zip(measured.modes, index)):
        model_f = float(modes.frequencies[k])
        diff = model_f - m.frequency
        rows.append({"label": m.label, "measured": m.frequency, "sigma": m.sigma, "model": model_f,
                     "mode": int(k) + 1, "difference": diff, "pull": diff / m.sigma if m.sigma else None,
                     "mac": float(mac[i, k]) if m.shape else None, "dominant": _dominant(modes[k])})
    return ModeComparison(measured.file, rows)


def comparison_dict(model, tfs: list[TFComparison], mode_lists: list[ModeComparison]) -> dict:
    """The JSON of ``sus compare --json``: summary numbers, peaks and mode pairs (no arrays of points)."""
    out = {"model": model.name, "transfer_functions": [], "mode_lists": []}
    for c in tfs:
        out["transfer_functions"].append({
            "measurement": c.label, "file": c.file, "input": c.input, "output": c.output,
            "points": int(c.f.size), "coherent_points": c.coherent_points,
            "median_abs_log_ratio": None if not np.isfinite(c.median_abs_log_ratio) else c.median_abs_log_ratio,
            "peaks": c.peaks})
    for c in mode_lists:
        out["mode_lists"].append({"file": c.file, "modes": c.rows})
    return out


def gather(model, files, map_file=None, input_signal=None, output_signal=None, fmin=None, fmax=None):
    """(bound transfer functions, mode lists) of measurement files for a model.

    ``map_file`` is the channel map (None: the files' names are model signals);
    ``input_signal``/``output_signal`` (``--in``/``--out``) name the signals of a single
    transfer function whose file does not; ``fmin``/``fmax`` keep only the band between them.
    """
    from .channelmap import bind, read_channel_map, select
    from .measurements import MeasuredTF, read_measurements

    cmap = read_channel_map(map_file) if map_file is not None else None
    tfs, mode_lists = [], []
    for file in files:
        for item in read_measurements(file):
            (mode_lists if isinstance(item, ModeList) else tfs).append(item)
    tfs = select(tfs, cmap)
    if (input_signal or output_signal) and len(tfs) != 1:
        raise ModelError(f"--in/--out name the signals of one measured transfer function (there are {len(tfs)}):"
                         " name them in the files ('# excitation: ...') or in a --map file")
    bounds = [band(bind(t, cmap, model, input_signal, output_signal), fmin, fmax) for t in tfs
              if isinstance(t, MeasuredTF)]
    if fmin is not None or fmax is not None:
        from dataclasses import replace

        mode_lists = [replace(ml, modes=[m for m in ml.modes if (fmin is None or m.frequency >= fmin)
                                         and (fmax is None or m.frequency <= fmax)]) for ml in mode_lists]
        mode_lists = [ml for ml in mode_lists if ml.modes]
    if not bounds and not mode_lists:
        raise ModelError("no measurement to use: give --measured FILE (a transfer function or mode list)")
    return bounds, mode_lists


def figure_panels(model, tfs: list[TFComparison], mode_lists: list[ModeComparison]) -> tuple[list, list]:
    """The panels of ``figures.bode_against`` for a comparison: (transfer functions, mode lists)."""
    panels = [{"label": c.label, "f": c.f, "measured": c.measured, "coherence": c.coherence,
               "models": [(model.name, c.model)], "peaks": [p["measured"] for p in c.peaks]} for c in tfs]
    mode_panels = [{"label": c.file, "measured": [r["measured"] for r in c.rows], "sigma": [r["sigma"] for r in c.rows],
                    "models": [(model.name, [r["model"] for r in c.rows])]} for c in mode_lists]
    return panels, mode_panels
