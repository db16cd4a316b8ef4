"""Materials and losses of a model file: numbers resolved once, every named loss checked.

An element's loss is attached per part ("stretch", "torsion", "bending" for wires,
"elastic" for springs and blades), with the context the loss model needs (material,
section, temperature); see :mod:`sus_cli.mechanics.losses`.
"""

from __future__ import annotations

from ..mechanics.losses import LossContext, build_loss
from ..mechanics.sections import Section
from . import schema
from .files import format_path
from .quantities import Quantities

_EMPTY_LOSS = "a loss needs at least one of structural, thermoelastic, surface, expression, sum " \
              "(or, for a wire, stretch, torsion, bending)"

MATERIAL_KEYS = ("youngs_modulus", "shear_modulus", "poisson_ratio", "density", "specific_heat",
                 "thermal_conductivity", "thermal_expansion", "dlnE_dT", "loss_angle", "surface_loss_depth",
                 "breaking_strength")
SIGNED = ("dlnE_dT", "poisson_ratio")   # may be negative


class Materials:
    """Material numbers by name, and the losses of element parts."""

    def __init__(self, q: Quantities, model: schema.ModelFile, temperature: float,
                 temperature_override: float | None = None, lossless: bool = False):
        self.q = q
        self.model = model
        self.temperature = temperature              # K, the model's default
        self.override = temperature_override        # K, replaces every element's temperature
        self.lossless = lossless                    # "without losses": no part gets a loss
        self.values: dict[str, dict] = {}
        for name, mat in model.materials.items():
            values = {}
            for key in MATERIAL_KEYS:
                value = getattr(mat, key)
                if value is not None:
                    values[key] = q.num(value, ("materials", name, key))
                    if key not in SIGNED and values[key] < 0:
                        raise q.error(("materials", name, key), f"{key} must not be negative (got {values[key]:g})")
            if "poisson_ratio" in values and not -1 < values["poisson_ratio"] <= 0.5:
                raise q.error(("materials", name, "poisson_ratio"),
                              f"poisson_ratio must be above -1 and at most 0.5 (got {values['poisson_ratio']:g})")
            self.values[name] = values
        for name, mat in model.materials.items():
            if isinstance(mat.loss, schema.WireLoss) and not _has_parts(mat.loss):
                raise q.error(("materials", name, "loss"), _EMPTY_LOSS)
        for i, wire in enumerate(model.wires):
            if isinstance(wire.loss, schema.WireLoss) and not _has_parts(wire.loss):
                raise q.error(("wires", i, "loss"), _EMPTY_LOSS)
        for name in model.losses:  # every named loss checked once, even if unused
            self.build_loss(name, ("losses", name))

    def get(self, name, path) -> dict | None:
        """Resolved numbers of material ``name`` (None for no material)."""
        if name is None:
            return None
        if name not in self.values:
            known = ", ".join(self.values) or "none declared"
            raise self.q.error(path, f"unknown material '{name}' (materials: {known})")
        return self.values[name]

    def declared_loss(self, name):
        """The default loss of a material as declared (None without one)."""
        return self.model.materials[name].loss if name is not None else None

    def build_loss(self, ref, path, material_name=None):
        if isinstance(ref, schema.WireLoss):   # a material's per-part loss reaching a blade or spring
            whose = f" (material '{material_name}' declares one)" if material_name else ""
            raise self.q.error(path, "a loss per part (stretch, torsion, bending) is for wires: "
                                     f"this element needs one loss{whose}")
        return build_loss(ref, named=self.model.losses, materials=self.values, parameters=self.q.params,
                          num=self.q.num, error=self.q.error, path=path)

    def element_temperature(self, value, path) -> float:
        """An element's temperature (K): the override, its own, or the model's."""
        if self.override is not None:
            return self.override
        if value is None:
            return self.temperature
        return self.q.positive(value, path, "temperature")

    def part_losses(self, refs: dict, c, material_name, section: Section, temperature, sections=None) -> dict:
        """{part: (Loss, LossContext)} for the parts that have a loss.

        ``sections`` may give a part its own section (a necked fibre bends in its necks).
        """
        temp = self.element_temperature(temperature, c.path + ("temperature",))
        material = self.values.get(material_name) if material_name is not None else None
        out = {}
        for part, ref in refs.items():
            if ref is None:
                continue
            path = c.path + ("loss",)
            loss = self.build_loss(ref, path, material_name)
            file, line, column = self.q.source.where(path)
            out[part] = (loss, LossContext(part=part, material=material, material_name=material_name,
                                           section=(sections or {}).get(part, section), temperature=temp,
                                           where=f"{c.name} {part}",
                                           location=(file, line, column, format_path(path))))
        return {} if self.lossless else out  # built (so checked) even when switched off


def _has_parts(loss: schema.WireLoss) -> bool:
    return any(getattr(loss, k) is not None for k in ("stretch", "torsion", "bending"))
