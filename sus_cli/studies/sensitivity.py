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

For ∂f/∂p: f = √λ / 2π, so p/f · ∂f/∂p = p/(2λ) · ∂λ/∂p. A degenerate group of modes (a
pendulum's x/y pair) has the derivatives of its reduced eigenproblem; the eigen route reports
them when they agree (the parameter keeps the degeneracy) and NaN when they split, since the
split modes are shapes of the perturbation's choosing, not the nominal ones.
Transfer-function and noise outputs have central differences only.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg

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
            raise SusError(f"{variants.file}: the exact derivative by '{name}' cannot be taken: a number it "
                           f"reaches is not carried as complex by sus ({exc}); please report this model") from None
    var = compiled.indices("var")
    return d.K_condensed[:var.size, :var.size], d.M[np.ix_(var, var)]


def degenerate_clusters(lam: np.ndarray) -> list[np.ndarray]:
    """The modes in groups whose eigenvalues lie within DEGENERATE (relative) of a neighbour's."""
    order = np.argsort(lam)
    groups, current = [], [order[0]] if order.size else []
    for a, b in zip(order[:-1], order[1:]):
        if abs(lam[b] - lam[a]) <= DEGENERATE * max(abs(lam[a]), abs(lam[b]), 1e-300):
            current.append(b)
        else:
            groups.append(np.array(current))
            current = [b]
    if current:
        groups.append(np.array(current))
    return groups


def eigenvalue_derivatives(lam, phi, mass, dk, dm, clusters, value: float = 1.0) -> np.ndarray:
    """dλ_k/dp of each mode (rad²/s² per unit of p): φᵀ (dK − λ dM) φ / (φᵀ M φ) of a separated
    mode; for a degenerate group of modes the eigenvalues of that matrix over the group (with
    respect to its Φᵀ M Φ), which are its modes' derivatives. They belong to shapes of the
    group's own choosing, so a group whose derivatives differ has none for the nominal shapes
    (NaN); one whose derivatives agree (the parameter keeps the symmetry, as a pendulum's length
    its x/y pair) has that one derivative. They agree when they differ by less than DEGENERATE of
    the largest or of λ/|p| (``value`` p: a normalised sensitivity of 1e-6), so that a pair the
    parameter does not move at all (derivatives 0 to rounding) has 0."""
    out = np.full(lam.size, np.nan)
    for group in clusters:
        shapes = phi[:, group]
        reduced = shapes.T @ (dk - lam[group].mean() * dm) @ shapes
        gram = shapes.T @ mass @ shapes
        if group.size == 1:
            out[group] = reduced[0, 0] / gram[0, 0]
            continue
        mu = scipy.linalg.eigh(0.5 * (reduced + reduced.T), 0.5 * (gram + gram.T), eigvals_only=True)
        if np.ptp(mu) <= DEGENERATE * max(np.max(np.abs(mu)), abs(lam[group].mean() / value), 1e-300):
            out[group] = mu.mean()
    return out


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
    clusters = degenerate_clusters(lam)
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
        dlam = eigenvalue_derivatives(lam, phi, m0, dk, dm, clusters, p0)
        with np.errstate(divide="ignore", invalid="ignore"):
            eig[:, j] = np.where(lam > 0, p0 / (2 * lam) * dlam, np.nan)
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
