"""The Python interface: everything a command does is a call here.

>>> import sus_cli
>>> quad = sus_cli.load_model("quad", overrides={"m3": 40.0})
>>> quad.equilibrium().tensions["fibre.+x+y"]          # N
>>> [m.frequency for m in quad.modes()]                # Hz
>>> tf = quad.transfer("x00", "x3", fmin=0.1, fmax=100)
>>> tf["x3", "x00"]                                    # complex, m/m
>>> quad.noise("x3").asd                               # m/√Hz
>>> sys = quad.system(inputs=["x00"], outputs=["x3"])  # python-control StateSpace
"""

from __future__ import annotations

import os
import sys
from functools import cached_property
from pathlib import Path

BLAS_THREADS = 1   # sus's matrices are small (at most a few hundred rows)


def _load_blas(threads: int) -> bool:
    """Import numpy and scipy.linalg with OpenBLAS's thread count in the environment, if neither
    is loaded yet; the environment is left as it was. True if every BLAS is then OpenBLAS, which
    reads the count once, when it loads: the limit then costs nothing (threadpoolctl, which
    inspects every library of the process, costs ~25 ms of each command's start)."""
    if "numpy" in sys.modules or "scipy.linalg" in sys.modules:
        return False
    saved = os.environ.get("OPENBLAS_NUM_THREADS")
    os.environ["OPENBLAS_NUM_THREADS"] = str(threads)
    try:
        import numpy
        import scipy.__config__
        import scipy.linalg  # noqa: F401  (loads scipy's own OpenBLAS)
    finally:
        if saved is None:
            del os.environ["OPENBLAS_NUM_THREADS"]
        else:
            os.environ["OPENBLAS_NUM_THREADS"] = saved
    configs = [getattr(numpy.__config__, "CONFIG", {}), getattr(scipy.__config__, "CONFIG", {})]
    return all("openblas" in c.get("Build Dependencies", {}).get("blas", {}).get("name", "") for c in configs)


_BLAS_LIMITED_AT_LOAD = _load_blas(BLAS_THREADS)

import numpy as np  # noqa: E402  (after _load_blas)

from .analysis.modes import Modes, normal_modes, with_losses
from .errors import UsageError
from .mechanics.equilibrium import Equilibrium, solve_equilibrium
from .model.compiled import CompiledModel
from .model.compiler import compile_model
from .model.files import locate_model, parse_yaml, read_yaml
from .model.plausibility import stress_warnings


def limit_blas_threads(threads: int = BLAS_THREADS) -> None:
    """Run BLAS/LAPACK (OpenBLAS, MKL) on ``threads`` threads, in this process.

    On small matrices a threaded BLAS costs more than it gains, and on a loaded machine its
    spinning threads stall: one 110×110 ``lstsq`` took ~300 ms instead of ~1 ms on a busy
    2-core machine. This is the one place sus sets it; it runs when the api is imported (so
    for every command, notebook and worker process of a study). threadpoolctl limits the
    libraries already loaded, so it runs after numpy and scipy.linalg are imported. (When the
    api is imported before numpy, they are loaded with the limit instead: ``_load_blas``.)
    """
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=threads, user_api="blas")


if not _BLAS_LIMITED_AT_LOAD:
    limit_blas_threads()


class Model:
    """A compiled suspension model with lazily computed equilibrium, modes and dynamics."""

    def __init__(self, compiled: CompiledModel, source: str | None = None, start: Equilibrium | None = None):
        self.compiled = compiled
        self.source = source or compiled.name  # how the user named it (bundled name or path)
        self.start = start  # an equilibrium of a variant of the same structure: warm-starts the search

    @property
    def name(self) -> str:
        return self.compiled.name

    @property
    def var_names(self) -> list[str]:
        """Names of the vars (the coordinates of modes and state space), in matrix order."""
        return [self.compiled.names[i] for i in self.compiled.indices("var")]

    @property
    def coordinates(self) -> list[str]:
        """The same as :attr:`var_names` (the older spelling)."""
        return self.var_names

    @property
    def warnings(self) -> list[str]:
        """Plausibility warnings and notes; wire stresses are checked once the equilibrium is known."""
        out = list(self.compiled.warnings)
        if "_equilibrium" in self.__dict__:
            out += stress_warnings(self.compiled, self._equilibrium.tensions, self.compiled.materials)
        return out

    @cached_property
    def _equilibrium(self) -> Equilibrium:
        return solve_equilibrium(self.compiled, start=self.start)

    def equilibrium(self) -> Equilibrium:
        """The static equilibrium (coordinates, tensions, residuals) and matrices about it."""
        return self._equilibrium

    def modes(self) -> Modes:
        """Normal modes about the equilibrium, sorted by frequency, with Q and dilution."""
        eq = self.equilibrium()
        mats = eq.matrices
        keff, _ = mats.effective()
        return with_losses(normal_modes(keff, mats.block(mats.M, "var", "var"), self.var_names,
                                        magnitude=mats.block(mats.magnitude, "var", "var"), held=eq.held), mats)

    def wire_modes(self, fmax: float = 5000.0) -> list[dict]:
        """Each wire copy's violin, longitudinal and torsion modes with both clamps held, up to
        ``fmax`` Hz (:func:`sus_cli.analysis.violin.mode_table`); wires without density have none."""
        from .analysis.violin import mode_table

        if not fmax > 0:
            raise UsageError(f"the highest wire-mode frequency must be positive (got {fmax:g} Hz)")
        return mode_table(self, fmax)

    @cached_property
    def dynamics(self):
        """The frequency-domain dynamics (:class:`sus_cli.analysis.response.Dynamics`)."""
        from .analysis.response import Dynamics

        return Dynamics(self)

    def transfer(self, inputs, outputs, f=None, *, fmin: float = 0.01, fmax: float = 100.0, points: int = 1000):
        """Transfer functions (:class:`~sus_cli.analysis.response.FrequencyResponse`) from inputs to outputs.

        ``inputs`` and ``outputs`` are signal names or lists of them (``"x00"``, ``"F_x3"``,
        ``"zIM - zIRM"``, ``"F_x00"``); ``f`` is an array of frequencies in Hz, or log-spaced
        from ``fmin`` to ``fmax``. Exact: every loss and damper, complex K(f).
        """
        from .analysis.response import FrequencyResponse, frequencies

        dyn = self.dynamics
        ins = [dyn.input(t) for t in _names(inputs)]
        outs = [dyn.output(t) for t in _names(outputs)]
        f = frequencies(fmin, fmax, points) if f is None else np.atleast_1d(np.asarray(f, dtype=float))
        return FrequencyResponse(f, dyn.transfer(ins, outs, f), ins, outs)

    def noise(self, output: str, f=None, *, fmin: float = 1.0, fmax: float = 1000.0, points: int = 1000,
              group_by: str = "group"):
        """Suspension thermal noise of ``output`` (:class:`~sus_cli.analysis.noise.Noise`: psd, asd,
        contributions per element), by fluctuation–dissipation."""
        from .analysis.noise import thermal_noise
        from .analysis.response import frequencies

        dyn = self.dynamics
        f = frequencies(fmin, fmax, points) if f is None else np.atleast_1d(np.asarray(f, dtype=float))
        return thermal_noise(dyn, dyn.output(output), f, group_by=group_by)

    def state_space(self, inputs=None, outputs=None, *, damping="viscous", damping_frequency=1.0,
                    reaction_forces=False, violin: int = 0, violin_kinds=("violin",)):
        """The state-space model (:class:`sus_cli.analysis.statespace.StateSpace`) with named signals.

        ``violin`` N > 0 adds the first N violin modes per bending plane of every wire with mass
        as states (``violin.fibre.+x+y.x.1`` ...; also N longitudinal and torsion modes with
        ``violin_kinds=("violin", "longitudinal", "torsion")``; :mod:`sus_cli.analysis.violin_states`).
        """
        from .analysis.statespace import build_state_space

        return build_state_space(self, inputs, outputs, damping=damping, damping_frequency=damping_frequency,
                                 reaction_forces=reaction_forces, violin=violin, violin_kinds=violin_kinds)

    def system(self, *args, **kwargs):
        """A python-control ``StateSpace`` with named states, inputs and outputs.

        Needs python-control (``pip install control``, the ``control`` extra); arguments as for
        :meth:`state_space`, whose result also has ``as_scipy()`` and the matrices.
        """
        return self.state_space(*args, **kwargs).as_control()

    def plot_mode(self, mode: int | None, path, *, amplitude: float | None = None, views=None, force: bool = False):
        """Write a 3-D picture of mode ``mode`` (1-based, as in :meth:`modes`), or of the model at
        equilibrium for ``None``; returns the scale the unit-norm shape was drawn with."""
        from .report import plots3d

        if mode is not None and not 1 <= mode <= len(self.var_names):
            raise UsageError(f"mode must be between 1 and {len(self.var_names)} (got {mode})")
        return plots3d.plot(self, Path(path), mode_index=mode, amplitude=amplitude, views=views, force=force)


def _names(signals) -> list[str]:
    return [signals] if isinstance(signals, str) else list(signals)


def read_model_source(model: str | Path):
    """(path, note, source) of a model file or bundled model name: the file read and parsed,
    by its kind (YAML, a SUMCON save file ``.m``/``.m.gz``, or SUMCON JSON); ``note`` says
    which file a bare name resolved to (or is None)."""
    path, note = locate_model(model)
    if path.suffix == ".json":  # a model saved by SUMCON, see sus_cli/model/sumcon.py
        from .model.sumcon import read_sumcon

        return path, note, read_sumcon(path)
    if path.name.endswith((".m", ".m.gz")):  # a SUMCON save file, see sus_cli/model/sumcon_save.py
        from .model.sumcon_save import read_sumcon_save

        return path, note, read_sumcon_save(path)
    return path, note, read_yaml(path)


def load_model(model: str | Path = "quad", overrides: dict | None = None, without=(),
               temperature: float | None = None) -> Model:
    """Load a model file or bundled model.

    ``overrides`` replace parameter values or expressions; ``without`` switches terms off
    for this run ("torsion", "bending", "losses", "dampers", "couplings"); ``temperature``
    (K) replaces the model's and every element's temperature (cryogenic studies).
    """
    path, note, source = read_model_source(model)
    compiled = compile_model(source, overrides, without, temperature)
    if note:
        compiled.warnings.insert(0, note)
    return Model(compiled, source=str(model))


def loads_model(text: str, overrides: dict | None = None, file: str = "<string>", without=(),
                temperature: float | None = None) -> Model:
    """Load a model from YAML text (handy in tests and notebooks)."""
    return Model(compile_model(parse_yaml(text, file=file), overrides, without, temperature))
