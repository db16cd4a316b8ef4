"""``sus sensitivity``: normalised sensitivities p/f · ∂f/∂p of every mode (and output) to parameters.

Two independent routes, checked against each other in the tests:

* ``difference``: central differences of the whole pipeline, f(p(1+h)) and f(p(1−h)),
  each variant re-solved and its modes tracked to the nominal ones by MAC (h = ``step``,
  1e-4 by default): O(h²) truncation, and the equilibrium's rounding over 2h.
* ``eigen``: the eigenvalue derivative at the nominal model, exact to rounding,
  ∂λ_k/∂p = φ_kᵀ (dK/dp − λ_k dM/dp) φ_k / (φ_kᵀ M φ_k), with K the condensed stiffness and M
  the mass over the vars, and dK/dp, dM/dp their total derivatives through the equilibrium by
  the complex step (:mod:`sus_cli.mechanics.complex_step`: the model compiled with p + i h,
  h = 1e-30; the equilibrium's shift dq*/dp = −(∂R/∂z)⁻¹ ∂R/∂p by the implicit-function theorem,
  with its loaded-length and flat-blade design conditions; then the Hessian at q* + i h dq*/dp).
  No difference is taken and no variant is solved: it shares nothing with the first route but
  the nominal equilibrium.

For ∂f/∂p: f = √λ / 2π, so p/f · ∂f/∂p = p/(2λ) · ∂λ/∂p. A degenerate pair of modes has
no single derivative; the eigen route then reports NaN for them.
Transfer-function and noise outputs have central differences only.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import SusError, UsageError
from ..mechanics.complex_step import STEP, derivatives
from ..model.compiler import compile_model
from . import outputs as outs
from .tracking import match
from .variants import mode_set

DEGENERATE = 1e-6   # relative eigenvalue separation below which a pair is degenerate


@dataclass
class Sensitivities:
    params: list[str]
    nominal: dict[str, float]           # parameter values
    frequencies: np.ndarray             # (modes,) nominal, Hz
    dofs: list[str]                     # (modes,) dominant DOF
    difference: np.ndarray              # (modes, params) p/f ∂f/∂p by central differences
    eigen: np.ndarray                   # (modes, params) by the exact eigenvalue derivative (complex step)
    columns: list[tuple[str, str]]      # other outputs
    values: np.ndarray                  # (columns,) nominal
    output_difference: np.ndarray       # (columns, params) p/v ∂v/∂p


def exact_derivatives(variants, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(dK_eff/dp, dM_vv/dp) of the nominal model by parameter ``name``, exact (complex step):
    K_eff the stiffness condensed over the vars (N/m … per unit of p), M_vv the mass over them."""
    compiled = variants.nominal.compiled
    value = np.complex128(compiled.parameters[name] + 1j * STEP)
    with warnings.catch_warnings():
        # a cast to float on the way would drop the derivative silently: make it an error instead
        warnings.simplefilter("error", np.exceptions.ComplexWarning)
        try:
            stepped = compile_model(variants.source, {**variants.overrides, name: value}, variants.without,
                                    variants.temperature, validated=variants.schema)
            d = derivatives(compiled, variants.nominal_equilibrium, stepped)
        except np.exceptions.ComplexWarning as exc:
            raise SusError(f"{variants.file}: the exact derivative by '{name}' cannot be taken ({exc}: a "
                           "number of this model is not carried as complex); the difference route stands") from None
    var = compiled.indices("var")
    return d.K_condensed[:var.size, :var.size], d.M[np.ix_(var, var)]


def sensitivities(variants, params, what=(), step: float = 1e-4) -> Sensitivities:
    from .results import output_columns
    from .tracking import dominant_dof

    if not 0 < step < 0.1:
        raise UsageError(f"--step must be between 0 and 0.1 (got {step:g})")
    _, others = outs.parse_outputs(what)
    nominal_model = variants.nominal
    modes = mode_set(nominal_model)
    mats = nominal_model.equilibrium().matrices
    m0 = mats.block(mats.M, "var", "var")
    lam = (2 * np.pi * modes.frequencies) ** 2
    values0 = outs.evaluate(nominal_model, others)
    names = nominal_model.var_names
    params = list(dict.fromkeys(params)) or [p for p in variants.parameters]   # each once
    if not params:   # an empty table would look like an answer
        raise UsageError(f"{variants.file} has no parameters to differentiate by (name its numbers under parameters:)")
    nominal = variants.parameters
    nm = modes.frequencies.size
    diff = np.full((nm, len(params)), np.nan)
    eig = np.full((nm, len(params)), np.nan)
    out_diff = np.full((values0.size, len(params)), np.nan)
    phi = modes.shapes
    gen_mass = np.einsum("im,ij,jm->m", phi, m0, phi)
    separated = np.ones(nm, dtype=bool)
    for k in range(nm):
        others_lam = np.delete(lam, k)
        if others_lam.size and np.min(np.abs(others_lam - lam[k])) <= DEGENERATE * max(lam[k], 1e-300):
            separated[k] = False
    for j, p in enumerate(params):
        variants.check_parameter(p)
        p0 = nominal[p]
        if p0 == 0:
            raise UsageError(f"parameter '{p}' is 0: a normalised sensitivity p/f ∂f/∂p is 0 there")
        h = step * abs(p0)
        plus, minus = variants.model({p: p0 + h}), variants.model({p: p0 - h})
        mp, mm = mode_set(plus), mode_set(minus)
        fp = mp.frequencies[match(phi, mp.shapes, m0)[0]]
        fm = mm.frequencies[match(phi, mm.shapes, m0)[0]]
        with np.errstate(divide="ignore", invalid="ignore"):
            diff[:, j] = p0 / modes.frequencies * (fp - fm) / (2 * h)
        dk, dm = exact_derivatives(variants, p)
        dlam = (np.einsum("im,ij,jm->m", phi, dk, phi) - lam * np.einsum("im,ij,jm->m", phi, dm, phi)) / gen_mass
        with np.errstate(divide="ignore", invalid="ignore"):
            eig[:, j] = np.where(separated & (lam > 0), p0 / (2 * lam) * dlam, np.nan)
        if values0.size:
            vp, vm = outs.evaluate(plus, others), outs.evaluate(minus, others)
            with np.errstate(divide="ignore", invalid="ignore"):
                out_diff[:, j] = p0 / values0 * (vp - vm) / (2 * h)
    zero = modes.zero
    diff[zero] = np.nan
    eig[zero] = np.nan
    return Sensitivities(params=params, nominal={p: nominal[p] for p in params}, frequencies=modes.frequencies,
                         dofs=[dominant_dof(phi[:, k], names) for k in range(nm)], difference=diff, eigen=eig,
                         columns=output_columns(others, nominal_model), values=values0, output_difference=out_diff)
