"""A study: the model, its variations, the outputs and the seed, as data.

The three commands build a :class:`Study` from their flags; a study file (``study.yaml``)
holds the same, so a study is reproducible and versionable (``sus sweep --study study.yaml``).
The file is read like a model file (:mod:`sus_cli.model.files`: positions of every key,
duplicate keys refused) and validated with pydantic, so a mistake is one line naming the
file, line, column and key::

    study: mc                       # sweep, mc or sensitivity
    model: quad                     # bundled name, or a path relative to this file
    set: {m3: 40}                   # fixed overrides (as --set)
    tolerances:                     # mc: as --tolerance
      - d0+=normal(0, 1e-4)
    samples: 200
    seed: 1
    what: [modes, "coupling:F_yaw3:pitch3/yaw3@1"]
    limits: ["f1>0.4"]
    build: as-built                 # or design (default: mc as-built, sweep design)

    vary: ["m3=30:50:11"]           # sweep: as --vary; log: [m3] for log spacing
    params: [m3, l3]                # sensitivity: as --params; step: 1e-4
"""

from __future__ import annotations

import math
import re
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Literal

import pydantic

from ..errors import ModelError, UsageError
from ..model.sumcon_save import is_save_file
from .distributions import Tolerance, parse_tolerance
from .outputs import parse_outputs


@dataclass(frozen=True)
class Vary:
    name: str
    start: float
    stop: float
    points: int
    log: bool = False

    def values(self):
        import numpy as np

        if self.log:
            return np.geomspace(self.start, self.stop, self.points)
        return np.linspace(self.start, self.stop, self.points)


@dataclass(frozen=True)
class Limit:
    output: str      # an output key: f3, tf:x00:x3@1, coupling:...
    op: str          # "<" or ">"
    value: float

    @property
    def text(self) -> str:
        return f"{self.output}{self.op}{self.value:g}"

    def broken(self, value: float) -> bool:
        return not (value < self.value if self.op == "<" else value > self.value)


@dataclass
class Study:
    kind: str                                   # "sweep", "mc" or "sensitivity"
    model: str
    overrides: dict = field(default_factory=dict)
    without: tuple = ()
    temperature: float | None = None
    what: tuple = ()                            # --what texts
    vary: tuple = ()                            # Vary (sweep)
    tolerances: tuple = ()                      # Tolerance (mc)
    samples: int = 0
    seed: int = 0
    limits: tuple = ()                          # Limit (mc)
    params: tuple = ()                          # sensitivity
    step: float = 1e-4                          # sensitivity: relative central-difference step
    file: str | None = None                     # the study file, if any
    build: str | None = None                    # "as-built" or "design"; default: mc as-built, sweep design
    locations: dict = field(default_factory=dict)  # parameter -> (file, line, column, key) in the study file
    keys: dict = field(default_factory=dict)       # (key, index or None) -> (file, line, column, key) in the file

    @property
    def built(self) -> bool:
        """Samples are variants of the nominal design as built (see Variants.model)."""
        return (self.build or ("as-built" if self.kind == "mc" else "design")) == "as-built"

    @property
    def size(self) -> int:
        """Number of models the study evaluates (grid points or samples)."""
        if self.kind == "sweep":
            return math.prod(v.points for v in self.vary)
        return self.samples

    def record(self) -> dict:
        """The study as plain data: the output's metadata and the identity of partial results."""
        out = {"kind": self.kind, "model": self.model, "set": dict(self.overrides), "without": list(self.without),
               "temperature": self.temperature, "what": list(self.what),
               "build": "as-built" if self.built else "design"}
        if self.kind == "sweep":
            out["vary"] = [asdict(v) for v in self.vary]
        if self.kind == "mc":
            out.update(tolerances=[t.text for t in self.tolerances], samples=self.samples, seed=self.seed,
                       limits=[lim.text for lim in self.limits])
        if self.kind == "sensitivity":
            out.update(params=list(self.params), step=self.step)
        return out


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def parse_vary(text: str, log_names=()) -> Vary:
    """``NAME=START:STOP:N`` (``--vary``)."""
    m = re.match(rf"^\s*([A-Za-z_]\w*)\s*=\s*({_NUMBER}):({_NUMBER}):(\S+)\s*$", text)
    if not m:
        raise UsageError(f"--vary {text!r}: use NAME=START:STOP:N (e.g. m3=30:50:11)")
    name, start, stop, n = m.groups()
    try:
        points = int(n)
    except ValueError:
        raise UsageError(f"--vary {text!r}: N must be a whole number (got {n})") from None
    if points < 1:
        raise UsageError(f"--vary {text!r}: N must be at least 1 (got {points})")
    start, stop = float(start), float(stop)
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise UsageError(f"--vary {text!r}: START and STOP must be finite")
    log = name in log_names
    if log and not (start > 0 and stop > 0):
        raise UsageError(f"--vary {text!r}: a --log grid needs positive START and STOP")
    return Vary(name, start, stop, points, log)


def check_grid(vary) -> None:
    """A parameter varied twice would be a grid whose second axis silently overrides the first."""
    seen = set()
    for v in vary:
        if v.name in seen:
            raise UsageError(f"--vary {v.name} is given twice: give each parameter one grid")
        seen.add(v.name)


def check_seed(seed: int) -> None:
    if seed < 0:
        raise UsageError(f"--seed must be a whole number ≥ 0 (got {seed})")


def parse_limit(text: str) -> Limit:
    m = re.match(rf"^\s*(\S+?)\s*([<>])\s*({_NUMBER})\s*$", text)
    if not m:
        raise UsageError(f"--limit {text!r}: use OUTPUT<VALUE or OUTPUT>VALUE (e.g. f1>0.4)")
    return Limit(m.group(1), m.group(2), float(m.group(3)))


def build_mode(as_built: bool | None) -> str | None:
    """``--as-built/--design``: "as-built", "design", or None for the kind's default."""
    return None if as_built is None else ("as-built" if as_built else "design")


def sweep_study(model: str, vary: list[str], log: list[str] = (), sets: list[str] = (), without=(), what=(),
                as_built: bool | None = None) -> Study:
    """A sweep from the command line's texts: ``--vary NAME=START:STOP:N`` (a grid over all),
    ``--log NAME``, ``--set NAME=VALUE``, ``--without``, ``--what``."""
    from ..model.parameters import parse_assignments

    if not vary:
        raise UsageError("give at least one --vary NAME=START:STOP:N (or --study FILE)")
    logs = set(log or [])
    grid = tuple(parse_vary(v, logs) for v in vary)
    check_grid(grid)
    unknown = logs - {v.name for v in grid}
    if unknown:
        raise UsageError(f"--log {sorted(unknown)[0]}: not a --vary parameter")
    return Study("sweep", model, parse_assignments(list(sets or [])), tuple(without or ()), what=tuple(what or ()),
                 vary=grid, build=build_mode(as_built))


def mc_study(model: str, tolerances: list[str], samples: int | None, seed: int = 0, limits: list[str] = (),
             sets: list[str] = (), without=(), what=(), as_built: bool | None = None) -> Study:
    """A Monte Carlo study from the command line's texts: ``--tolerance NAME=DIST``,
    ``--samples``, ``--seed``, ``--limit OUTPUT<V``, ``--set``, ``--without``, ``--what``."""
    from ..model.parameters import parse_assignments

    if not tolerances:
        raise UsageError("give at least one --tolerance NAME=normal(mu,sigma) (or --study FILE)")
    if samples is None:
        raise UsageError("give --samples N (the number of samples to draw)")
    if samples < 1:
        raise UsageError(f"--samples must be at least 1 (got {samples})")
    check_seed(seed)
    return Study("mc", model, parse_assignments(list(sets or [])), tuple(without or ()), what=tuple(what or ()),
                 tolerances=tuple(parse_tolerance(t) for t in tolerances), samples=samples, seed=seed,
                 limits=tuple(parse_limit(x) for x in limits or []), build=build_mode(as_built))


def sensitivity_study(model: str, params: list[str] = (), step: float = 1e-4, sets: list[str] = (), without=(),
                      what=()) -> Study:
    """A sensitivity study from the command line's texts (``--params``, default all; ``--step``)."""
    from ..model.parameters import parse_assignments

    return Study("sensitivity", model, parse_assignments(list(sets or [])), tuple(without or ()),
                 what=tuple(what or ()), params=tuple(params or ()), step=step)


def study_from(kind: str, study_file: Path | None, model: str | None, flags_given: bool, build) -> Study:
    """The study of ``--study FILE`` (which then holds the model and the variations: no flags
    beside it), or ``build(model)`` from the flags (the model defaults to the quad)."""
    if study_file is not None:
        if model is not None or flags_given:
            raise UsageError("--study holds the model and the variations: give them in the file, not as flags")
        return read_study(study_file, kind)
    return build(model or "quad")


class _StudyFile(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid")

    study: Literal["sweep", "mc", "sensitivity"]
    model: str
    set: dict[str, float | str] = {}
    without: list[str] = []
    temperature: float | None = None
    what: list[str] = []
    vary: list[str] = []
    log: list[str] = []
    tolerances: list[str] = []
    samples: int | None = None
    seed: int = 0
    limits: list[str] = []
    params: list[str] = []
    step: float = 1e-4
    build: Literal["as-built", "design"] | None = None


def read_study(path: Path, kind: str | None = None) -> Study:
    """A study file, validated: every mistake is a ModelError at its file:line:column and key."""
    from ..model.files import read_text, parse_yaml
    from ..model.validate import pydantic_error

    try:
        text = read_text(Path(path), regular_only=True)
    except ModelError as exc:
        exc.message = exc.message.replace("model file", "study file")
        raise
    if not text.strip():
        raise ModelError("the study file is empty: it is a mapping of keys (study, model, vary, tolerances, ...)",
                         file=str(path), line=1, column=1)
    source = parse_yaml(text, file=str(path))
    if not isinstance(source.data, dict):
        raise source.error((), "a study file is a mapping of keys (study, model, vary, tolerances, ...)")
    try:
        data = _StudyFile.model_validate(source.data)
    except pydantic.ValidationError as exc:
        raise pydantic_error(source, exc, ()) from None
    if kind is not None and data.study != kind:
        raise source.error(("study",), f"this is a {data.study} study: run it with sus {data.study}")

    def located(key, index, parse):
        try:
            return parse()
        except UsageError as exc:
            raise source.error((key, index) if index is not None else (key,),
                               re.sub(r"^--[\w-]+ ", "", str(exc))) from None

    model = data.model
    candidate = Path(path).parent / model
    if (candidate.suffix in (".yaml", ".yml", ".json") or is_save_file(candidate)) and candidate.exists():
        model = str(candidate.resolve())
    vary = tuple(located("vary", i, lambda t=t: parse_vary(t, data.log)) for i, t in enumerate(data.vary))
    for i in range(len(vary)):
        located("vary", i, lambda i=i: check_grid(vary[:i + 1]))
    located("seed", None, lambda: check_seed(data.seed))
    tolerances = tuple(located("tolerances", i, lambda t=t: parse_tolerance(t)) for i, t in enumerate(data.tolerances))
    limits = tuple(located("limits", i, lambda t=t: parse_limit(t)) for i, t in enumerate(data.limits))
    located("what", None, lambda: parse_outputs(data.what))
    if data.study == "sweep" and not vary:
        raise source.error(("study",), "a sweep needs 'vary' (e.g. vary: [\"m3=30:50:11\"])")
    if data.study == "mc":
        if not tolerances:
            raise source.error(("study",), "a Monte Carlo study needs 'tolerances'")
        if data.samples is None or data.samples < 1:
            raise source.error(("samples",) if data.samples is not None else ("study",),
                               "a Monte Carlo study needs samples ≥ 1")
    if data.step <= 0 or data.step >= 0.1:
        raise source.error(("step",), f"step must be between 0 and 0.1 (got {data.step:g})")
    keys = {}
    for key in ("model", "set", "without", "temperature", "what", "limits"):
        if key in source.data:
            keys[(key, None)] = source.where((key,)) + (key,)
            for i in range(len(source.data[key]) if isinstance(source.data[key], list) else 0):
                keys[(key, i)] = source.where((key, i)) + (f"{key}[{i}]",)
    locations = {}
    for key, items, name_of in (("vary", vary, lambda v: v.name), ("tolerances", tolerances, lambda t: t.parameter),
                                ("params", data.params, lambda p: p)):
        for i, item in enumerate(items):
            locations.setdefault(name_of(item), source.where((key, i)) + (f"{key}[{i}]",))
    return Study(kind=data.study, model=model, overrides=dict(data.set), without=tuple(data.without),
                 temperature=data.temperature, what=tuple(data.what), vary=vary, tolerances=tolerances,
                 samples=data.samples or 0, seed=data.seed, limits=limits, params=tuple(data.params),
                 step=data.step, file=str(path), build=data.build, locations=locations, keys=keys)


@contextmanager
def located(study: Study, key: str, index: int | None = None):
    """An unlocated error about ``key`` of a study file becomes one at that key's line in the file."""
    try:
        yield
    except (UsageError, ModelError) as exc:
        where = study.keys.get((key, index)) or study.keys.get((key, None))
        if where is None or getattr(exc, "line", None) is not None:   # no file, or located (in the model file)
            raise
        file, line, column, name = where
        message = re.sub(rf"^(--[\w-]+:? |{key}: )", "", str(exc))
        raise ModelError(message, file=file, line=line, column=column, key=name) from None


def study_variants(study: Study):
    """The study's :class:`~.variants.Variants`, with every name the study uses checked before
    any sample runs: parameters, copies, ``--what`` signals and ``--limit`` outputs (in a study
    file, each error at its key)."""
    from .outputs import check_signals
    from .variants import Variants

    try:
        variants = Variants(study.model, study.overrides, study.without, study.temperature,
                            expected_variants=study.size)
    except (UsageError, ModelError) as exc:
        text = str(exc)
        key = ("set" if "override" in text else "without" if text.startswith("without") else
               "temperature" if text.startswith("temperature") else "model")
        with located(study, key):
            raise
    check_model_names(study, variants)
    for i, text in enumerate(study.what):
        with located(study, "what", i):
            check_signals(variants.nominal, parse_outputs([text])[1])
    known = output_keys(study, variants)
    for i, lim in enumerate(study.limits):
        if lim.output not in known:
            with located(study, "limits", i):
                raise UsageError(f"--limit {lim.text}: unknown output '{lim.output}' (outputs: {', '.join(known)})")
    return variants


def output_keys(study: Study, variants) -> list[str]:
    """The names of the outputs a study's result will have (``f1`` …, ``tf:x00:x3@1``, ``phase:…``)."""
    from .results import output_columns

    _, others = parse_outputs(study.what)
    return [f"f{k + 1}" for k in range(len(variants.nominal.var_names))] + [k for k, _ in output_columns(others)]


def check_model_names(study: Study, variants) -> None:
    """Unknown parameter or copy names are one-line errors (naming the study file when there is one)."""
    names = [v.name for v in study.vary] + [t.parameter for t in study.tolerances] + list(study.params)
    for name in names:
        try:
            variants.check_parameter(name)
        except UsageError as exc:
            if name in study.locations:
                file, line, column, key = study.locations[name]
                raise ModelError(str(exc), file=file, line=line, column=column, key=key) from None
            if study.file:
                raise ModelError(str(exc), file=study.file) from None
            raise
