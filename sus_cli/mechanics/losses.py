"""Loss-angle models φ(f) for the elastic parts of a suspension.

A loss is attached to an element part (a wire's stretch, torsion or bending, a
blade, a spring). The real part of the modulus is held constant (the small-loss
form of Kramers–Kronig, as in Barton's
"Suspension Dynamics Modeling for (TAMA and) LIGO and KAGRA"): an elastic stiffness k becomes k (1 + i φ(f)).

Models (pygwinc's ``suspension.py`` uses the same formulas):

* structural: a constant φ;
* thermoelastic (Zener): φ = Δ ωτ / (1 + ω²τ²), with
  - round wire bending:  τ = 0.0737 · 4 ρ C A / (π κ) (Zener's 1/(4 q0²)), A = π r²
  - ribbon and blade:    τ = ρ C t² / (π² κ)
  - wires: Δ = E T0 / (ρ C) · (α − σ β)², σ = T / (A E)... written (α − σ β / E)² with σ the
    static stress T/A and β = d ln E / dT, so that fused silica's α and its dE/dT cancel
    at σ = α E / β (Cagnoli & Willems 2002);  blades: Δ = E α² T0 / (ρ C);
  - stretch and torsion carry no thermoelastic loss (uniform axial strain and shear
    make no transverse temperature gradient);
* surface (Gretarsson & Harry 1999): φ_s = φ_bulk · μ · d_s, with μ = 2/r for stretch,
  4/r for bending and torsion of a round wire, 2(w + t)/(w t) and that times
  (3w + t)/(w + t) for a ribbon, 6/t for a blade;
* an expression in ``f`` (Hz) and the model's parameters;
* a sum of these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ModelError
from .expressions import ExpressionError, evaluate_expression, parse_expression, short
from .sections import Section

ZENER = 7.37e-2  # 1 / (4 q0²), C. Zener, Phys. Rev. 53, 90 (1938), eq. 12

NUMPY_FUNCTIONS = {
    "sqrt": np.sqrt, "sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log,
    "log10": np.log10, "abs": np.abs, "arctan": np.arctan, "atan": np.arctan, "tanh": np.tanh,
    "minimum": np.minimum, "maximum": np.maximum, "where": np.where,
}


@dataclass
class LossContext:
    """What an element-dependent loss needs to know about its element."""

    part: str                  # "stretch", "torsion", "bending" or "elastic" (springs, blades)
    material: dict | None      # resolved numbers: youngs_modulus, density, ...
    material_name: str | None
    section: Section
    temperature: float         # K
    tension: float = 0.0       # N, static, set after equilibrium
    where: str = ""            # the element part, for error messages ("wire top bending")
    location: tuple = (None, None, None, None)  # (file, line, column, key) of the element's loss

    def error(self, message: str) -> ModelError:
        """A ModelError at the element's loss, naming the element part."""
        file, line, column, key = self.location
        text = f"{self.where}: {message}" if self.where else message
        return ModelError(text, file=file, line=line, column=column, key=key)


class Loss:
    """φ(f): a loss-angle model; ``phi`` returns an array over the frequencies (Hz)."""

    def phi(self, f: np.ndarray, ctx: LossContext) -> np.ndarray:
        raise NotImplementedError

    def phi_terms(self, ctx: LossContext) -> list | None:
        """φ(f) as its terms, in the order ``phi`` adds them: (constant, 0, 0) for a constant, (0, Δ, τ)
        for a Debye peak Δ ωτ / (1 + ω²τ²) (τ in s); None if it is not of that form (an expression).
        The numbers do not depend on f, so many parts' φ can be evaluated in one array operation
        (:func:`phi_of_terms`) that gives the same numbers as ``phi``, bit for bit."""
        return None


@dataclass
class Structural(Loss):
    value: float | None  # None: the material's loss_angle

    def phi(self, f, ctx):
        value = self.value
        if value is None:
            value = _material_value(ctx, "loss_angle", "structural: true")
        return np.full(np.shape(f), float(value))

    def phi_terms(self, ctx):
        value = self.value
        if value is None:
            value = _material_value(ctx, "loss_angle", "structural: true")
        return [(float(value), 0.0, 0.0)]


@dataclass
class Thermoelastic(Loss):
    material: str | None  # None: the element's material
    materials: dict       # name -> resolved numbers
    error: Callable | None = field(default=None, repr=False, compare=False)  # (path, message) -> ModelError

    def phi(self, f, ctx):
        if ctx.part in ("stretch", "torsion"):
            return np.zeros(np.shape(f))
        tau, delta = self._parameters(ctx)
        w = 2 * np.pi * np.asarray(f, dtype=float)
        with np.errstate(all="ignore"):
            value = delta * w * tau / (1 + (w * tau) ** 2)
        if not np.all(np.isfinite(value)):
            raise self.not_finite(ctx, tau, delta)
        return value

    def phi_terms(self, ctx):
        if ctx.part in ("stretch", "torsion"):
            return [(0.0, 0.0, 0.0)]
        tau, delta = self._parameters(ctx)
        return [(0.0, float(delta), float(tau))]

    def not_finite(self, ctx, tau, delta) -> ModelError:
        name = self.material or ctx.material_name or "(none)"
        return ctx.error(f"the thermoelastic loss of material '{name}' is not a finite number "
                         f"(τ = {tau:g} s, Δ = {delta:g}): check its numbers")

    def _parameters(self, ctx):
        """(τ, Δ) of the element, its material's numbers checked."""
        mat = ctx.material if self.material is None else self.materials[self.material]
        need = ("youngs_modulus", "density", "specific_heat", "thermal_conductivity", "thermal_expansion")
        missing = [k for k in need if mat is None or mat.get(k) is None]
        name = self.material or ctx.material_name or "(none)"
        if missing:
            raise ctx.error(f"thermoelastic loss needs material '{name}' to give {', '.join(missing)}")
        for key in ("youngs_modulus", "density", "specific_heat", "thermal_conductivity"):
            if not mat[key] > 0:
                message = f"{key} must be positive for the thermoelastic loss of {ctx.where or 'an element'} " \
                          f"(got {mat[key]:g})"
                if self.error is not None and name in self.materials:
                    raise self.error(("materials", name, key), message)
                raise ctx.error(f"material '{name}': {message}")
        if ctx.section.kind == "none" or not ctx.section.area and ctx.section.kind != "blade" or \
                ctx.section.kind == "blade" and not ctx.section.thickness > 0:
            raise ctx.error("thermoelastic loss needs the element's cross-section (a blade's thickness, "
                            "a wire's radius or ribbon)")
        return thermoelastic_parameters(mat, ctx.section, ctx.temperature, ctx.tension)


def phi_of_terms(terms: list, f: np.ndarray) -> np.ndarray:
    """φ(f) of several losses at once from their :meth:`Loss.phi_terms`, shape (losses, F): the same
    operations, element by element and in the same order, as each loss's ``phi`` (a missing term is
    a constant 0, which adds nothing), so the same numbers bit for bit; not checked (finite, ≤ 1)."""
    f = np.asarray(f, dtype=float)
    w = 2 * np.pi * f
    out = np.zeros((len(terms), f.size))
    depth = max((len(t) for t in terms), default=0)
    padded = np.zeros((depth, len(terms), 3))
    for n, items in enumerate(terms):
        padded[:len(items), n] = items
    for constant, delta, tau in padded.transpose(0, 2, 1):   # the k-th term of every loss
        out += constant[:, None]   # a peak's constant is 0: adding it changes nothing
        peak = np.nonzero(tau != 0)[0]
        if peak.size:
            with np.errstate(all="ignore"):
                out[peak] += delta[peak, None] * w[None] * tau[peak, None] / (1 + (w[None] * tau[peak, None]) ** 2)
    return out


def thermoelastic_parameters(mat: dict, section: Section, temperature: float, tension: float = 0.0):
    """(τ in s, Δ) of the thermoelastic Debye peak of a wire, ribbon or blade."""
    E, rho, C = mat["youngs_modulus"], mat["density"], mat["specific_heat"]
    kappa, alpha = mat["thermal_conductivity"], mat["thermal_expansion"]
    beta = mat.get("dlnE_dT") or 0.0
    if section.kind == "round":
        tau = ZENER * 4 * rho * C * section.area / (np.pi * kappa)
    else:
        tau = rho * C * section.thickness**2 / (kappa * np.pi**2)
    if section.kind == "blade":
        delta = E * alpha**2 * temperature / (rho * C)
    else:
        stress = tension / section.area
        delta = E * temperature / (rho * C) * (alpha - stress * beta / E) ** 2
    return tau, delta


@dataclass
class Surface(Loss):
    depth: float | None  # m; None: the material's surface_loss_depth

    def phi(self, f, ctx):
        return np.full(np.shape(f), self.phi_terms(ctx)[0][0])

    def phi_terms(self, ctx):
        depth = self.depth
        if depth is None:
            depth = _material_value(ctx, "surface_loss_depth", "surface: true")
        bulk = _material_value(ctx, "loss_angle", "surface loss (φ_bulk μ d_s)")
        try:
            value = bulk * surface_factor(ctx.section, ctx.part) * depth
        except (ZeroDivisionError, OverflowError):
            value = math.inf
        if not math.isfinite(value):
            raise ctx.error("the surface loss is not a finite number (a section of zero size?)")
        return [(float(value), 0.0, 0.0)]


def surface_factor(section: Section, part: str) -> float:
    """μ, the surface-to-volume ratio weighted by where the strain energy sits (1/m)."""
    if section.kind == "round":
        return (2.0 if part == "stretch" else 4.0) / section.radius
    if section.kind == "ribbon":
        w, t = section.width, section.thickness
        mu_v = 2 * (w + t) / (w * t)
        return mu_v if part == "stretch" else mu_v * (3 * w + t) / (w + t)
    if section.kind == "blade":
        return 6.0 / section.thickness
    return 0.0


@dataclass
class Expression(Loss):
    text: str
    parameters: dict
    error: Callable | None = field(default=None, repr=False, compare=False)  # message -> ModelError at the text

    def __post_init__(self):
        self.tree = parse_expression(self.text)   # checked (size, depth, allowed syntax) once, when built

    def _fail(self, ctx, message):
        if self.error is not None:
            return self.error(f"{message} (for {ctx.where})" if ctx.where else message)
        return ctx.error(message)

    def phi(self, f, ctx):
        names = {"pi": np.pi, **self.parameters, "f": np.asarray(f, dtype=float)}
        try:
            value = evaluate_expression(self.text, names, NUMPY_FUNCTIONS, tree=self.tree)
            with np.errstate(all="ignore"):
                value = np.broadcast_to(np.asarray(value, dtype=float), np.shape(f)).copy()
        except ExpressionError as exc:
            raise self._fail(ctx, f"loss expression: {exc}") from None
        except (TypeError, ValueError, OverflowError):
            raise self._fail(ctx, f"loss expression {short(self.text)} does not give a number "
                                  f"or an array over f") from None
        if np.any(value < 0) or not np.all(np.isfinite(value)):
            raise self._fail(ctx, f"loss expression {short(self.text)} gives a negative or non-finite φ")
        return value


@dataclass
class Sum(Loss):
    terms: list

    def phi(self, f, ctx):
        out = np.zeros(np.shape(f))
        for term in self.terms:
            out = out + term.phi(f, ctx)
        return out

    def phi_terms(self, ctx):
        out = []
        for term in self.terms:
            more = term.phi_terms(ctx)
            if more is None:
                return None
            out += more
        return out


def _material_value(ctx: LossContext, key: str, what: str) -> float:
    if ctx.material is None or ctx.material.get(key) is None:
        raise ctx.error(f"{what} needs the material's {key}"
                        + (f" (material '{ctx.material_name}')" if ctx.material_name else " (no material)"))
    return float(ctx.material[key])


def build_loss(spec, *, named: dict, materials: dict, parameters: dict, num, error, path, seen=()) -> Loss:
    """Turn a LossSpec (or the name of one) into a Loss.

    ``num(value, path)`` evaluates numbers, ``error(path, message)`` makes a ModelError.
    """
    if isinstance(spec, str):
        if spec not in named:
            known = ", ".join(named) or "none declared"
            raise error(path, f"unknown loss '{spec}' (losses: {known})")
        if spec in seen:
            raise error(path, f"loss '{spec}' refers to itself")
        return build_loss(named[spec], named=named, materials=materials, parameters=parameters, num=num,
                          error=error, path=("losses", spec), seen=seen + (spec,))
    terms: list[Loss] = []
    if spec.structural not in (None, False):
        if spec.structural is True:
            terms.append(Structural(None))
        else:
            value = num(spec.structural, path + ("structural",))
            if value < 0:
                raise error(path + ("structural",), f"loss angle must not be negative (got {value:g})")
            terms.append(Structural(value))
    if spec.thermoelastic not in (None, False):
        name = None if spec.thermoelastic is True else spec.thermoelastic
        if name is not None and name not in materials:
            raise error(path + ("thermoelastic",), f"unknown material '{name}' (materials: "
                                                   f"{', '.join(materials) or 'none declared'})")
        terms.append(Thermoelastic(name, materials, error=error))
    if spec.surface not in (None, False):
        depth = None if spec.surface is True else num(spec.surface, path + ("surface",))
        if depth is not None and depth < 0:
            raise error(path + ("surface",), f"dissipation depth must not be negative (got {depth:g})")
        terms.append(Surface(depth))
    if spec.expression is not None:
        where = path + ("expression",)
        try:
            terms.append(Expression(spec.expression, parameters, error=lambda message: error(where, message)))
        except ExpressionError as exc:
            raise error(where, f"loss expression: {exc}") from None
    for k, item in enumerate(spec.sum or []):
        terms.append(build_loss(item, named=named, materials=materials, parameters=parameters, num=num,
                                error=error, path=path + ("sum", k), seen=seen))
    if not terms:   # a spec with nothing in it (``loss: {}`` seen as a WireLoss elsewhere)
        raise error(path, "a loss needs at least one of structural, thermoelastic, surface, expression, sum")
    return terms[0] if len(terms) == 1 else Sum(terms)
