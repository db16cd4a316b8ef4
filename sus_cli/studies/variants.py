"""The variant path: many models that differ only in parameter values, cheaply.

A study evaluates one model many times with other parameter values. :class:`Variants`
reads and validates the model file once (no re-reading or re-parsing per variant), compiles
each variant from the validated schema on the nominal model (``compile_model(..., validated=,
base=)``: its mirrored copies expanded once, expression values cached by the values they use,
only the elements a changed parameter reaches built again, the rest and the frames shared, so
the potential's index arrays are shared too), and warm-starts its
equilibrium from the nominal solution (the
free coordinates and the unstretched lengths and preloads the solver determines), so
Newton needs fewer steps. Modes are computed without the Q bookkeeping unless asked.
The results are those of ``load_model(model, overrides=…)`` to the equilibrium's
tolerance (tested to 1e-10); see docs/performance.md for what a variant costs and where
the time goes.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..api import Model, read_model_source
from ..analysis.modes import mode_arrays, normal_modes, with_losses
from ..errors import UsageError
from ..model.compiler import compile_model
from ..model.copies import dependants, expression_names
from ..model.validate import validate


@dataclass
class ModeSet:
    """Modes of one variant: frequencies (Hz) and shapes over the vars (unit norm, columns)."""

    frequencies: np.ndarray     # (modes,)
    shapes: np.ndarray          # (vars, modes)
    zero: np.ndarray            # (modes,) bool: free (rigid-body) modes


class Variants:
    """One model file, read once; :meth:`model` compiles a variant of it and warm-starts it."""

    def __init__(self, model, overrides: dict | None = None, without=(), temperature: float | None = None,
                 second_order: bool = True, expected_variants: float | None = None):
        path, self.note, self.source = read_model_source(model)
        self.schema = validate(self.source)   # validated once: every variant compiles from it
        self.name = str(model)
        self.path = str(path.resolve())   # what worker processes and Dask workers load
        self.overrides = dict(overrides or {})
        self.without = tuple(without)
        self.temperature = temperature
        self.nominal = self._build(self.overrides, None, None)
        self.nominal_equilibrium = self.nominal.equilibrium()
        # each variant's first Newton step completed to second order by the nominal's curvature, when
        # that pays for the variants expected (None: many); a study passes its size, every process alike
        self.expected_variants = (math.inf if expected_variants is None else float(expected_variants)) if second_order else 0.0
        self.nominal_equilibrium.expected_variants = self.expected_variants   # (a study's workers get it in its Job)
        self.incremental = True   # variants rebuild only the elements a changed parameter reaches

    @property
    def file(self) -> str:
        return self.source.file

    @property
    def parameters(self) -> dict[str, float]:
        """The nominal parameter values (with the study's fixed overrides)."""
        return dict(self.nominal.compiled.parameters)

    def _build(self, overrides, copy_overrides, start) -> Model:
        base = self.nominal.compiled if start is not None and self.incremental else None
        compiled = compile_model(self.source, overrides, self.without, self.temperature,
                                 copy_overrides=copy_overrides or None, validated=self.schema, base=base)
        return Model(compiled, source=self.name, start=start)

    def model(self, overrides: dict | None = None, copy_overrides: dict | None = None, as_built: bool = False
              ) -> Model:
        """The variant with these parameter values (and per-copy values), warm-started.

        ``as_built``: the model's design conditions are those of the nominal model, built: a
        wire given by its loaded length keeps the nominal design's unstretched length (plus
        any change of its loaded length: a wire cut too long), a flat blade keeps the
        nominal design's preload. Without it every variant is designed anew (its loaded
        lengths met, its blades flat), as ``load_model(..., overrides=…)`` does.
        """
        merged = {**self.overrides, **(overrides or {})}
        variant = self._build(merged, copy_overrides, self.nominal_equilibrium)
        if as_built:
            self._build_as_designed(variant.compiled)
        return variant

    def _build_as_designed(self, compiled) -> None:
        """Hold the nominal design's unstretched lengths and flat preloads in a fresh compilation
        (before its equilibrium is solved: nothing has used its terms yet). The wires and springs
        changed are copies: a variant may share its other terms with the nominal model."""
        nominal = {w.name: w for w in self.nominal.compiled.wires}
        solved = self.nominal_equilibrium
        replaced = {}
        for k, w in enumerate(compiled.wires):
            if w.loaded_length is not None:
                term = copy.copy(w.term)
                # the change of the loaded length first: an unchanged wire keeps l0 to the bit
                term.unstretched_length = (solved.unstretched[w.name]
                                           + (w.loaded_length - nominal[w.name].loaded_length))
                replaced[id(w.term)] = term
                compiled.wires[k] = dataclasses.replace(w, term=term, loaded_length=None)
        for k, spring in enumerate(compiled.springs):
            if spring.flat_slots:
                own = copy.copy(spring)
                own.preload = np.array(solved.preloads[spring.name], dtype=float)
                own.flat_slots = ()
                replaced[id(spring)] = compiled.springs[k] = own
        compiled.terms = [replaced.get(id(t), t) for t in compiled.terms]

    def check_parameter(self, name: str) -> None:
        if name not in self.nominal.compiled.parameters:
            known = ", ".join(sorted(self.nominal.compiled.parameters))
            raise UsageError(f"unknown parameter '{name}' of {self.file} (parameters: {known})")

    def copies_using(self, parameter: str) -> list[str]:
        """The element copies whose numbers depend on ``parameter`` (directly or through another
        parameter), in model order: the copies a per-copy tolerance varies independently."""
        self.check_parameter(parameter)
        from ..model import schema
        from ..model.mirroring import expand

        model = self.schema
        touched = dependants(model.parameters).get(parameter, {parameter})
        sections = [("blades", schema.Blade, "name"), ("floats", schema.Float, "id"), ("springs", schema.Spring, "name"),
                    ("wires", schema.Wire, "name"), ("dampers", schema.Damper, "name"),
                    ("actuators", schema.Actuator, "name")]
        out = []
        for section, cls, key in sections:
            for c in expand(section, getattr(model, section), cls, self.source, model.frame, key=key):
                data = c.item.model_dump(by_alias=True, exclude_none=True, warnings=False)
                if expression_names(data) & touched:
                    out.append(c.name)
        return out


def mode_set(model: Model, losses: bool = False) -> ModeSet:
    """Frequencies and shapes of a model's modes (Q and dilution only with ``losses``)."""
    eq = model.equilibrium()
    mats = eq.matrices
    keff, _ = mats.effective()
    names = model.compiled.names   # model.var_names, listing the names once rather than once per var
    args = (keff, mats.block(mats.M, "var", "var"), [names[i] for i in mats.var])
    options = dict(magnitude=mats.block(mats.magnitude, "var", "var"), held=eq.held)
    if losses:
        modes = with_losses(normal_modes(*args, **options), mats)
        return ModeSet(frequencies=modes.frequencies, shapes=np.array([m.shape for m in modes.modes]).T,
                       zero=np.array([m.zero for m in modes.modes]))
    found = mode_arrays(*args, **options)   # the same numbers without the Mode objects
    return ModeSet(frequencies=found.frequencies, shapes=found.shapes, zero=found.zero)
