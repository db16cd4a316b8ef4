"""The Python interface: everything a command does is a call here.

>>> import sus_cli
>>> quad = sus_cli.load_model("quad", overrides={"m3": 40.0})
>>> eq = quad.equilibrium()
>>> eq.tensions["fibre.+x+y"]            # N
>>> [m.frequency for m in quad.modes()]  # Hz
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path

from .model.compiler import CompiledModel, compile_model
from .mechanics.equilibrium import Equilibrium, solve_equilibrium
from .errors import ModelError
from .analysis.modes import Modes, with_losses, normal_modes
from .model.files import bundled_models, parse_yaml, read_yaml, resolve_model_path


class Model:
    """A compiled suspension model with lazily computed equilibrium and modes."""

    def __init__(self, compiled: CompiledModel, source: str | None = None):
        self.compiled = compiled
        self.source = source or compiled.name  # how the user named it (bundled name or path)

    @property
    def name(self) -> str:
        return self.compiled.name

    @property
    def coordinates(self) -> list[str]:
        """Names of the vars (mode coordinates), in matrix order."""
        return [self.compiled.names[i] for i in self.compiled.indices("var")]

    @cached_property
    def _equilibrium(self) -> Equilibrium:
        return solve_equilibrium(self.compiled)

    def equilibrium(self) -> Equilibrium:
        """The static equilibrium (coordinates, tensions, residuals) and matrices about it."""
        return self._equilibrium

    def modes(self) -> Modes:
        """Normal modes about the equilibrium, sorted by frequency."""
        mats = self.equilibrium().matrices
        keff, _ = mats.effective()
        return with_losses(normal_modes(keff, mats.block(mats.M, "var", "var"), self.coordinates), mats)

    def state_space(self, inputs=None, outputs=None, *, damping="viscous", damping_frequency=1.0,
                    reaction_forces=False):
        """The state-space model (:class:`sus_cli.statespace.StateSpace`) with named signals."""
        from .analysis.statespace import build_state_space

        return build_state_space(self, inputs, outputs, damping=damping, damping_frequency=damping_frequency,
                                 reaction_forces=reaction_forces)

    def system(self, *args, **kwargs):
        """A python-control StateSpace if python-control is installed, else the (A, B, C, D) tuple
        that scipy.signal.StateSpace takes. Arguments as for :meth:`state_space`."""
        ss = self.state_space(*args, **kwargs)
        try:
            import control  # noqa: F401
        except ImportError:
            return ss.as_scipy()
        return ss.as_control()


def load_model(model: str | Path = "quad", overrides: dict | None = None, without=()) -> Model:
    """Load a model file or bundled model.

    ``overrides`` replace parameter values or expressions; ``without`` switches terms off
    for this run ("torsion", "bending", "losses", "dampers", "couplings").
    """
    path = resolve_model_path(model)
    if path.suffix == ".json":  # a model saved by SUMCON (seed 002), see sus_cli/sumcon.py
        from .model.sumcon import read_sumcon

        return Model(compile_model(read_sumcon(path), overrides, without), source=str(model))
    return Model(compile_model(read_yaml(path), overrides, without), source=str(model))


def loads_model(text: str, overrides: dict | None = None, file: str = "<string>", without=()) -> Model:
    """Load a model from YAML text (handy in tests and notebooks)."""
    return Model(compile_model(parse_yaml(text, file=file), overrides, without))
