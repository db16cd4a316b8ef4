"""Fit model parameters to measured transfer functions and mode lists (``sus fit``).

Weighted least squares with ``scipy.optimize.least_squares`` (trust-region reflective: bounded,
each parameter scaled by its start value). The residuals:

* a transfer-function point: the complex log-ratio r = ln(H_model/H_measured), its real part
  (log-magnitude) and its imaginary part (phase, rad, wrapped to ±π), each divided by the
  point's relative 1σ (:meth:`MeasuredTF.uncertainty`: from the file, or from coherence and
  number of averages);
* a measured mode: (f_model − f_measured)/σ_f, the measured mode paired with a model mode at
  every evaluation (:func:`sus_cli.studies.compare.pair_mode_list`: by frequency and, where the
  shape is measured, by its MAC with the model's shapes).

Uncertainties come from the Jacobian J of the weighted residuals at the solution, the
covariance C = (JᵀJ)⁻¹ (from its singular values; directions whose singular value is below
``RCOND`` times the largest are *unconstrained*, and the parameters in them are named). When
some measurement has no uncertainty its residuals have unit weight (relative differences)
and C is scaled by χ²/dof.

The model is evaluated through one small interface, a function {parameter: value} → model
(anything with ``.modes()`` and ``.transfer(inputs, outputs, f)``): :func:`variants` builds it
through the variant path (:class:`sus_cli.studies.variants.Variants`: the file read once, each
equilibrium warm-started from the nominal one).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import SusError, UsageError
from .compare import check_mode_range, check_range, pair_mode_list, predict

RCOND = 1e-6          # singular values below this times the largest: an unconstrained direction
CORRELATED = 0.95     # |correlation| above this is reported
FAILED = 1e6          # the residual of a parameter vector whose model cannot be evaluated


GAIN_PREFIX = "gain:"   # the name of a free channel gain: gain:CHANNEL


@dataclass
class FreeParameter:
    name: str
    start: float
    lower: float = -math.inf
    upper: float = math.inf
    channel: str | None = None   # a channel of the map whose calibration gain this is (None: a model parameter)

    @property
    def scale(self) -> float:
        return abs(self.start) if self.start != 0 else 1.0


def _bounds(text: str, flag: str) -> tuple[str, float, float]:
    """(name, lower, upper) of ``NAME`` or ``NAME=LO:HI`` (either bound may be empty)."""
    name, sep, bounds = text.partition("=")
    lo, hi = -math.inf, math.inf
    if sep:
        left, colon, right = bounds.partition(":")
        if not colon:
            raise UsageError(f"{flag} {text}: bounds are LO:HI (e.g. m3=35:45; either may be empty)")
        try:
            lo = float(left) if left.strip() else -math.inf
            hi = float(right) if right.strip() else math.inf
        except ValueError:
            raise UsageError(f"{flag} {text}: bounds are numbers, LO:HI") from None
        if not lo < hi:
            raise UsageError(f"{flag} {text}: the lower bound must be below the upper bound")
    return name.strip(), lo, hi


def parse_free(texts: list[str], parameters: dict[str, float], required: bool = True) -> list[FreeParameter]:
    """``NAME`` or ``NAME=LO:HI`` (either bound may be empty) for parameters of the model."""
    out = []
    for text in texts:
        name, lo, hi = _bounds(text, "--free")
        if name not in parameters:
            if not parameters:
                raise UsageError(f"--free {text}: the model has no parameters (name its numbers under parameters:)")
            known = ", ".join(list(parameters)[:12]) + (", ..." if len(parameters) > 12 else "")
            raise UsageError(f"--free {text}: the model has no parameter {name!r} (it has {known})")
        if any(p.name == name for p in out):
            raise UsageError(f"--free {name} is given twice")
        start = float(parameters[name])
        if not lo < start < hi:
            raise UsageError(f"--free {text}: the start value {start:g} is outside the bounds: widen them or "
                             f"start elsewhere with --set {name}=VALUE")
        out.append(FreeParameter(name, start, lo, hi))
    if not out and required:
        raise UsageError("give at least one --free NAME[=LO:HI] (a model parameter to fit)")
    return out


def parse_free_gains(texts: list[str], bounds: list) -> list[FreeParameter]:
    """``CHANNEL`` or ``CHANNEL=LO:HI``: calibration gains of the channel map to fit, each starting
    at the map's value, for channels the measured transfer functions (``bounds``, BoundTF) use."""
    gains = {}
    for b in bounds:
        gains.update(b.channel_gains or {})
    out = []
    for text in texts:
        channel, lo, hi = _bounds(text, "--free-gain")
        if channel not in gains:
            used = ", ".join(list(gains)[:6]) or "none: give the channel map with --map"
            raise UsageError(f"--free-gain {text}: no measured transfer function uses a mapped channel "
                             f"{channel!r} (channels in use: {used})")
        if any(p.channel == channel for p in out):
            raise UsageError(f"--free-gain {channel} is given twice")
        start = gains[channel]
        if not lo < start < hi:
            raise UsageError(f"--free-gain {text}: the map's gain {start:g} is outside the bounds: widen them "
                             "or change the gain in the map file")
        out.append(FreeParameter(GAIN_PREFIX + channel, start, max(lo, 0.0), hi, channel=channel))
    return out


def variants(model, overrides: dict | None = None) -> Callable[[dict], object]:
    """{parameter: value} → the model with those overrides (on top of ``overrides``): the variant
    path (the file read once, each equilibrium warm-started from the nominal one), which gives
    ``load_model(model, overrides=…)``'s results to the equilibrium's tolerance."""
    from .variants import Variants

    family = Variants(model, overrides)
    return family.model


def source_variants(source, overrides: dict | None = None) -> Callable[[dict], object]:
    """The same for model data already read (a :class:`~sus_cli.model.files.Source`)."""
    from ..api import Model
    from ..model.compiler import compile_model

    base = dict(overrides or {})

    def evaluate(values: dict):
        return Model(compile_model(source, {**base, **values}))

    return evaluate


@dataclass
class Problem:
    """The measurements a fit matches: bound transfer functions and mode lists."""

    tfs: list = field(default_factory=list)          # BoundTF
    mode_lists: list = field(default_factory=list)   # ModeList

    def check(self, model):
        """Refuse measurements outside the model's range (before any fitting)."""
        modes = model.modes()
        for b in self.tfs:
            check_range(b.measured.f, modes.frequencies, b.measured.file, b.measured.line)
        for ml in self.mode_lists:
            check_mode_range(modes, ml)

    @property
    def absolute(self) -> bool:
        """Whether every residual has a measured uncertainty (else C is scaled by χ²/dof)."""
        return all(b.measured.uncertainty() is not None for b in self.tfs) and \
            all(m.sigma for ml in self.mode_lists for m in ml.modes)

    def residuals(self, model, gains: dict | None = None) -> np.ndarray:
        """The weighted residuals of a model (dimensionless); ``gains`` ({channel: gain}) replace the
        map's calibration gains of those channels."""
        out = []
        for b in self.tfs:
            H = predict(model, b, gains)
            with np.errstate(divide="ignore", invalid="ignore"):
                r = np.log(H / b.measured.H)
            sigma = b.measured.uncertainty()
            sigma = 1.0 if sigma is None else sigma
            out += [r.real / sigma, np.angle(np.exp(1j * r.imag)) / sigma]
        if self.mode_lists:
            modes = model.modes()
            for ml in self.mode_lists:
                index = pair_mode_list(modes, ml)
                f_model = modes.frequencies[index]
                f = ml.frequencies
                sigma = np.array([m.sigma if m.sigma else m.frequency for m in ml.modes])
                out.append((f_model - f) / sigma)
        return np.concatenate(out)

    def names(self) -> list[str]:
        """A label for each residual (for tables and tests)."""
        out = []
        for b in self.tfs:
            out += [f"{b.label} ln|H| {f:g} Hz" for f in b.measured.f]
            out += [f"{b.label} phase {f:g} Hz" for f in b.measured.f]
        for ml in self.mode_lists:
            out += [f"mode {m.label or ''} {m.frequency:g} Hz".replace("  ", " ") for m in ml.modes]
        return out


@dataclass
class FitResult:
    parameters: list            # FreeParameter
    best: np.ndarray
    sigma: np.ndarray           # 1σ, the parameters' units
    correlation: np.ndarray
    chi2: float
    dof: int
    start_chi2: float
    evaluations: int
    converged: bool
    message: str
    absolute: bool              # σ from the measured uncertainties (else scaled by χ²/dof)
    unconstrained: list         # names of parameters in near-zero singular directions
    correlated: list            # [(a, b, ρ)] with |ρ| > CORRELATED
    singular_values: np.ndarray  # of J in scaled parameters (relative to the largest)
    residuals: np.ndarray       # weighted, at the best point
    start_residuals: np.ndarray

    @property
    def values(self) -> dict[str, float]:
        return {p.name: float(v) for p, v in zip(self.parameters, self.best)}

    @property
    def model_values(self) -> dict[str, float]:
        """The fitted model parameters (without the channel gains)."""
        return {p.name: float(v) for p, v in zip(self.parameters, self.best) if p.channel is None}

    @property
    def gains(self) -> dict[str, float]:
        """The fitted channel gains, {channel: gain}."""
        return {p.channel: float(v) for p, v in zip(self.parameters, self.best) if p.channel is not None}

    @property
    def reduced_chi2(self) -> float:
        return self.chi2 / self.dof if self.dof > 0 else float("nan")


def fit(evaluate: Callable[[dict], object], problem: Problem, parameters: list[FreeParameter], *,
        max_evaluations: int = 200, tolerance: float = 1e-8,
        progress: Callable[[int, float], None] | None = None) -> FitResult:
    """Fit ``parameters`` so the models ``evaluate`` gives match ``problem``'s measurements.

    ``tolerance`` is least_squares' xtol, ftol and gtol: the fit stops when a step changes the
    (scaled) parameters or χ² by less than this fraction."""
    from scipy.optimize import least_squares

    scale = np.array([p.scale for p in parameters])
    u0 = np.array([p.start for p in parameters]) / scale
    lower = np.array([p.lower for p in parameters]) / scale
    upper = np.array([p.upper for p in parameters]) / scale
    def split(x):
        """({model parameter: value}, {channel: gain}) of a parameter vector (in its units)."""
        values = {p.name: float(v) for p, v in zip(parameters, x) if p.channel is None}
        return values, {p.channel: float(v) for p, v in zip(parameters, x) if p.channel is not None}

    last = {}   # the last model built: a step in a channel gain only needs no new model

    def model_for(values):
        key = tuple(values.items())
        if last.get("key") != key:
            last.update(key=key, model=evaluate(values))
        return last["model"]

    start_values, start_gains = split([p.start for p in parameters])
    start_model = model_for(start_values)
    problem.check(start_model)
    r0 = problem.residuals(start_model, start_gains)
    if not np.all(np.isfinite(r0)):
        raise UsageError("the model's residuals at the start values are not finite (a measured value of 0?)")
    count = [1]   # the start model

    def residuals(u):
        if np.array_equal(u, u0):   # least_squares starts where the checks above already evaluated
            return r0
        count[0] += 1
        values, gains = split(u * scale)
        try:
            r = problem.residuals(model_for(values), gains)
        except SusError:   # e.g. no equilibrium for this parameter vector: a very bad point
            return np.full(r0.size, FAILED)
        if not np.all(np.isfinite(r)):
            return np.full(r0.size, FAILED)
        if progress is not None:
            progress(count[0], float(r @ r))
        return r

    solution = least_squares(residuals, u0, bounds=(lower, upper), method="trf", x_scale=1.0,
                             diff_step=1e-6, xtol=tolerance, ftol=tolerance, gtol=tolerance,
                             max_nfev=max_evaluations)
    u = solution.x
    r = solution.fun     # the residuals at the solution (no extra evaluation)
    J = solution.jac
    n, k = r.size, u.size
    dof = n - k
    chi2 = float(r @ r)
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    s_rel = s / s[0] if s.size and s[0] > 0 else np.zeros_like(s)
    floor = max(s[0] * RCOND, 1e-300) if s.size else 1.0
    cov_u = (vt.T / np.maximum(s, floor) ** 2) @ vt
    absolute = problem.absolute
    if not absolute and dof > 0:
        cov_u = cov_u * chi2 / dof
    sd_u = np.sqrt(np.diag(cov_u))
    correlation = cov_u / np.outer(sd_u, sd_u)
    names = [p.name for p in parameters]
    unconstrained = []
    for i in np.nonzero(s_rel < RCOND)[0]:
        for j in np.nonzero(np.abs(vt[i]) > 0.1)[0]:
            if names[j] not in unconstrained:
                unconstrained.append(names[j])
    correlated = [(names[a], names[b], float(correlation[a, b])) for a in range(k) for b in range(a + 1, k)
                  if abs(correlation[a, b]) > CORRELATED]
    converged = solution.status > 0
    message = solution.message if converged else (f"did not converge in {max_evaluations} model evaluations "
                                                  f"({solution.message})")
    return FitResult(parameters, u * scale, sd_u * scale, correlation, chi2, dof, float(r0 @ r0), count[0],
                     converged, message, absolute, unconstrained, correlated, s_rel, r, r0)


def fit_dict(result: FitResult, files: list[str]) -> dict:
    """The JSON of ``sus fit --json``."""
    return {
        "converged": result.converged, "message": result.message, "evaluations": result.evaluations,
        "measurements": files, "residuals": int(result.residuals.size), "dof": result.dof,
        "chi2": result.chi2, "reduced_chi2": result.reduced_chi2 if result.dof > 0 else None,
        "start_chi2": result.start_chi2,
        "uncertainties": "measured" if result.absolute else "scaled by chi2/dof (a measurement has no uncertainty)",
        "parameters": [{"name": p.name, "channel": p.channel, "start": p.start, "best": float(b), "sigma": float(s),
                        "lower": None if math.isinf(p.lower) else p.lower,
                        "upper": None if math.isinf(p.upper) else p.upper,
                        "unconstrained": p.name in result.unconstrained}
                       for p, b, s in zip(result.parameters, result.best, result.sigma)],
        "correlation": result.correlation.tolist(),
        "singular_values": result.singular_values.tolist(),
        "unconstrained": result.unconstrained,
        "correlated": [{"a": a, "b": b, "correlation": c} for a, b, c in result.correlated],
    }


def extends_name(model: str, output) -> str:
    """What the fitted file's ``extends:`` names: a bundled model by name, else the model file's path
    relative to the output's folder (which ``extends`` requires to hold the model, or a folder above it)."""
    import os
    from pathlib import Path

    from ..model.files import bundled_models, locate_model

    path, _ = locate_model(model)
    if path.suffix not in (".yaml", ".yml"):
        raise UsageError(f"-o: a fitted model extends its original, and 'extends' takes YAML models only "
                         f"({model} is not one)")
    bundled = bundled_models()
    for name, bundled_path in bundled.items():
        if Path(bundled_path).resolve() == Path(path).resolve():
            return name
    folder = Path(output).resolve().parent
    target = Path(path).resolve()
    if not target.is_relative_to(folder):
        raise UsageError(f"-o {output}: the fitted model extends {model}, so it must be written in that model's "
                         f"folder (or a folder above it), e.g. -o {Path(path).parent / Path(output).name}")
    return os.path.relpath(target, folder).replace(os.sep, "/")


def fitted_yaml(result: FitResult, extends: str, files: list[str], version: str = "",
                held: dict | None = None) -> str:
    """A model file that extends the original and overrides only the fitted parameters (and the
    ``held`` overrides the fit was made with, ``--set``), with the fit's figures in its comment header."""
    names = [p.name for p in result.parameters]
    width = max(9, *(len(n) for n in names))
    plural = "s" if len(names) != 1 else ""
    lines = [f"# Fitted by sus fit{' ' + version if version else ''}: {len(names)} parameter{plural} against "
             f"{result.residuals.size} residuals from", *[f"#   {f}" for f in files],
             f"# {'converged' if result.converged else 'NOT CONVERGED (the best point found)'}: {result.message}",
             f"# chi2/dof = {result.chi2:.6g}/{result.dof} = {result.reduced_chi2:.4g} (start: "
             f"{result.start_chi2:.6g}); uncertainties "
             + ("from the measured uncertainties" if result.absolute else "scaled by chi2/dof"),
             "#", f"# {'parameter':<{width}}  {'start':>14}  {'best':>14}  {'1 sigma':>11}"]
    for p, b, s in zip(result.parameters, result.best, result.sigma):
        flag = "  (unconstrained)" if p.name in result.unconstrained else ""
        lines.append(f"# {p.name:<{width}}  {p.start:>14.8g}  {b:>14.8g}  {s:>11.3g}{flag}")
    lines += ["#", "# correlation matrix:", "# " + " " * width + "".join(f"  {n[:7]:>7}" for n in names)]
    for n, row in zip(names, result.correlation):
        lines.append(f"# {n:<{width}}" + "".join(f"  {v:>7.3f}" for v in row))
    if result.unconstrained:
        lines.append(f"# not constrained by the data: {', '.join(result.unconstrained)}")
    for a, b, c in result.correlated:
        lines.append(f"# correlated: {a} and {b} ({c:+.4f})")
    gains = [(p, b, s) for p, b, s in zip(result.parameters, result.best, result.sigma) if p.channel is not None]
    if gains:
        lines += ["#", "# fitted channel gains (not model parameters: put them in the channel map file):"]
        lines += [f"#   {p.channel}: {{gain: {float(b)!r}}}   # map: {p.start:.8g}, 1 sigma {s:.3g}" for p, b, s in gains]
    fitted = {p.name for p in result.parameters}
    entries = []
    for name, value in (held or {}).items():
        if name not in fitted:   # an expression stays a (quoted) expression
            shown = json.dumps(value) if isinstance(value, str) else repr(float(value))
            entries.append(f"  {name}: {shown}   # held (--set)")
    entries += [f"  {p.name}: {float(b)!r}" for p, b in zip(result.parameters, result.best) if p.channel is None]
    lines += [f"extends: {extends}", "parameters:" if entries else "parameters: {}", *entries]
    return "\n".join(lines) + "\n"


def figure_panels(start_model, best_model, problem: Problem, gains: dict | None = None) -> tuple[list, list]:
    """The panels of ``figures.bode_against`` for a fit: every measured TF and mode list against
    the model at the start values and at the best fit (with the fitted gains)."""
    panels = [{"label": b.label, "f": b.measured.f, "measured": b.measured.H, "coherence": b.measured.coherence,
               "models": [("start", predict(start_model, b)), ("fitted", predict(best_model, b, gains))]}
              for b in problem.tfs]
    mode_panels = []
    for ml in problem.mode_lists:
        lists = []
        for name, m in (("start", start_model), ("fitted", best_model)):
            modes = m.modes()
            lists.append((name, modes.frequencies[pair_mode_list(modes, ml)]))
        mode_panels.append({"label": ml.file, "measured": ml.frequencies, "sigma": [m.sigma for m in ml.modes],
                            "models": lists})
    return panels, mode_panels
