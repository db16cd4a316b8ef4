"""Master matrices over (vars | floats | params), split by loss tag, and the Schur complement.

K_master is the exact Hessian of the total potential at a point, assembled
term by term. Each lossy elastic part is kept under its tag
(``wire UIM.+x-y/stretch``); ``K_lossless = K − Σ parts`` holds gravity and the
tension/preload × geometry terms (seed 000, "Dissipation Dilution").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .kinematics import Context


def potential(terms, x: np.ndarray, order, *, hessian: bool = True):
    """Total energy (J), gradient and (optionally) Hessian over all coordinates."""
    n = x.shape[0]
    energy = 0.0
    grad = np.zeros(n)
    hess = np.zeros((n, n)) if hessian else None
    shared: dict = {}
    for term in terms:
        idx = list(term.deps)
        e = term.energy(Context(x, idx, order, shared))
        energy += float(e.val)
        grad[idx] += e.grad
        if hessian:
            hess[np.ix_(idx, idx)] += e.hess
    return energy, grad, hess


@dataclass
class Matrices:
    """Linearised model about an equilibrium, all over the full coordinate list.

    K      real stiffness (exact Hessian of the potential), N/m, N/rad, N·m/rad
    parts  {tag: lossy elastic part of K}; K_lossless = K − Σ parts
    M      mass matrix (kg, kg·m²); zero on floats and params
    G      damping matrix of the dampers (N·s/m ...)
    """

    K: np.ndarray
    parts: dict
    M: np.ndarray
    G: np.ndarray
    var: np.ndarray
    float: np.ndarray
    param: np.ndarray

    @property
    def K_lossless(self) -> np.ndarray:
        return self.K - sum(self.parts.values(), np.zeros_like(self.K))

    def block(self, mat, rows: str, cols: str) -> np.ndarray:
        return mat[np.ix_(getattr(self, rows), getattr(self, cols))]

    def effective(self, mat=None):
        """(K_eff over vars, K_vp_eff vars×params) after eliminating the floats.

        K_eff = K_vv − K_vf K_ff⁻¹ K_fv and K_vp(eff) = K_vp − K_vf K_ff⁻¹ K_fp (seed 001).
        ``mat`` defaults to the real stiffness; a complex K(f) works the same way.
        """
        mat = self.K if mat is None else mat
        kvv = self.block(mat, "var", "var")
        kvp = self.block(mat, "var", "param")
        if self.float.size == 0:
            return kvv, kvp
        kvf = self.block(mat, "var", "float")
        kff = self.block(mat, "float", "float")
        kfp = self.block(mat, "float", "param")
        sol = scipy.linalg.solve(kff, np.hstack([kvf.T, kfp]), assume_a="sym")
        nv = kvv.shape[0]
        return kvv - kvf @ sol[:, :nv], kvp - kvf @ sol[:, nv:]


def scatter(local: np.ndarray, idx, n: int) -> np.ndarray:
    out = np.zeros((n, n))
    out[np.ix_(idx, idx)] = local
    return out


def linearise(model, x: np.ndarray, terms=None) -> Matrices:
    """Exact master stiffness, mass and damping matrices at coordinates ``x``."""
    terms = model.terms if terms is None else terms
    n = x.shape[0]
    K = np.zeros((n, n))
    parts: dict[str, np.ndarray] = {}
    shared: dict = {}
    for term in terms:
        idx = list(term.deps)
        ctx = Context(x, idx, model.order, shared)
        K[np.ix_(idx, idx)] += term.energy(ctx).hess
        for part, local in term.elastic_parts(ctx):
            parts[f"{term.name}/{part}"] = scatter(local, idx, n)
    M = np.zeros((n, n))
    for inertia in model.inertias:
        idx = list(inertia.deps)
        M[np.ix_(idx, idx)] += inertia.local_matrix(Context(x, idx, model.order))
    G = np.zeros((n, n))
    for damper in model.dampers:
        idx = list(damper.deps)
        G[np.ix_(idx, idx)] += damper.local_matrix(Context(x, idx, model.order))
    K = 0.5 * (K + K.T)  # exact up to rounding; symmetrise the rounding away
    return Matrices(K=K, parts=parts, M=0.5 * (M + M.T), G=0.5 * (G + G.T),
                    var=model.indices("var"), float=model.indices("float"), param=model.indices("param"))
