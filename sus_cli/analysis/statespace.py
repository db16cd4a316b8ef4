"""State-space models: x = (q, q̇) over the vars, floats eliminated.

Equations of motion (seed 002, floats eliminated by Schur complement):

    M q̈ + G_vv q̇ + K_eff q = f − K_vp(eff) s − G_vp ṡ − M_vp s̈

Inputs u = (s, ṡ, f): support displacements *and* velocities (the dampers and the
structural-loss approximation couple to ṡ, seed 000's u = (s, ṡ, f)), then forces and
torques on the vars and actuators. If the model has an inertial coupling to the support
(M_vp ≠ 0, e.g. a centre-of-percussion term), support accelerations s̈ are inputs too.
Outputs y = selected coordinates, and optionally the reaction forces on the support.

Structural loss has no exact real state-space form. Two approximations:

* ``viscous`` (seed 002): K(f) is evaluated at one damping frequency F and its imaginary
  part becomes viscous damping Im K_eff(F) / (2πF); each mode's loss is then scaled by
  f_mode / F (exact at F, too little damping below it, too much above);
* ``modal``: each mode keeps its own Q: G = M Φ diag(ω_i / Q_i) Φᵀ M with Φ the
  mass-normalised modes; couplings to the support use Im K_vp(eff)(f_i) per mode is not
  possible, so the support coupling's loss is taken at F as in ``viscous``.

Dampers enter exactly (G). A damper on a float would make the float a first-order state;
that is refused with a clear message.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..errors import UsageError
from .response import Dynamics

ANGLES = ("yaw", "pitch", "roll")


@dataclass
class StateSpace:
    """dx/dt = A x + B u, y = C x + D u, with names for every state, input and output."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    # second-order form M q̈ + G q̇ + K q = F_s s + F_v ṡ + F_a s̈ + F_f f
    M: np.ndarray = None
    K: np.ndarray = None          # real part used in A
    G: np.ndarray = None          # total viscous damping used in A
    K_eff: np.ndarray = None      # complex K_eff at the damping frequency
    K_vp_eff: np.ndarray = None   # complex K_vp(eff) at the damping frequency
    coordinates: list[str] = field(default_factory=list)
    supports: list[str] = field(default_factory=list)
    damping: str = "viscous"
    damping_frequency: float = 1.0

    def frequency_response(self, f: np.ndarray) -> np.ndarray:
        """C (iω − A)⁻¹ B + D, shape (F, outputs, inputs)."""
        w = 2 * np.pi * np.asarray(f, dtype=float)
        n = self.A.shape[0]
        eye = np.eye(n)
        sys = 1j * w[:, None, None] * eye[None] - self.A[None]
        x = np.linalg.solve(sys, np.broadcast_to(self.B, (w.size,) + self.B.shape))
        return self.C[None] @ x + self.D[None]

    def as_control(self):
        """A python-control StateSpace with names (needs the optional 'control' package)."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, states=self.states, inputs=self.inputs,
                          outputs=self.outputs)

    def as_scipy(self):
        """(A, B, C, D), as scipy.signal.StateSpace takes them."""
        return self.A, self.B, self.C, self.D


def build_state_space(model, inputs: list[str] | None = None, outputs: list[str] | None = None, *,
                      damping: str = "viscous", damping_frequency: float = 1.0,
                      reaction_forces: bool = False) -> StateSpace:
    """State-space model of a loaded model (a :class:`sus_cli.Model`)."""
    if damping not in ("viscous", "modal", "none"):
        raise UsageError(f"--damping must be viscous, modal or none (got {damping!r})")
    if not damping_frequency > 0:
        raise UsageError(f"--damping-frequency must be positive (got {damping_frequency:g})")
    dyn = Dynamics(model)
    mats = dyn.mats
    c = model.compiled
    names = c.names
    var, flo, par = mats.var, mats.float, mats.param
    if mats.float.size and np.any(mats.G[np.ix_(flo, flo)]) or np.any(mats.G[np.ix_(var, flo)]):
        raise UsageError("a damper acts on a float: the float would be a first-order state, which the "
                         "state-space export does not support")

    # complex stiffness at the damping frequency, floats eliminated
    F = np.array([damping_frequency])
    kc = mats.K.astype(complex)
    if damping != "none":
        for part in mats.parts:
            if part.loss is not None:
                kc[np.ix_(part.idx, part.idx)] += 1j * dyn.phi(part, F)[0] * part.local
    keff_c, kvp_c = mats.effective(kc)
    M = mats.block(mats.M, "var", "var")
    Mvp = mats.block(mats.M, "var", "param")
    Gvv = mats.block(mats.G, "var", "var")
    Gvp = mats.block(mats.G, "var", "param")
    K = keff_c.real
    wF = 2 * np.pi * damping_frequency
    if damping == "viscous":
        G = Gvv + keff_c.imag / wF
    elif damping == "modal":
        G = Gvv + _modal_damping(dyn, K, M)
    else:
        G = Gvv.copy()
    Gs = Gvp + kvp_c.imag / wF  # support coupling's loss as viscous at F
    Ks = kvp_c.real

    nv = var.size
    coords = [names[i] for i in var]
    supports = [names[i] for i in par]

    # inputs
    force_inputs: list[tuple[str, np.ndarray]] = []
    sel_supports = list(supports)
    if inputs:
        sel_supports = []
        for text in inputs:
            sig = dyn.input(text)
            if sig.kind == "displacement":
                coeffs = sig.vector[par]
                if np.count_nonzero(coeffs) != 1 or coeffs[np.nonzero(coeffs)[0][0]] != 1:
                    raise UsageError(f"--inputs {text!r}: a support input must be one support coordinate")
                sel_supports.append(supports[int(np.nonzero(coeffs)[0][0])])
            else:
                force_inputs.append((_force_name(text), sig.vector))
    else:
        for i in var:
            force_inputs.append((f"F_{names[i]}", np.eye(len(names))[i]))
        for act in c.actuators:
            sig = dyn.input(act.name)
            force_inputs.append((act.name, sig.vector))
    sidx = [supports.index(s) for s in sel_supports]
    accel = bool(np.any(Mvp)) and bool(sidx)

    Minv = scipy.linalg.inv(M)
    A = np.block([[np.zeros((nv, nv)), np.eye(nv)], [-Minv @ K, -Minv @ G]])
    cols = []
    in_names = []
    for k in sidx:
        cols.append(np.r_[np.zeros(nv), -Minv @ Ks[:, k]])
        in_names.append(supports[k])
    for k in sidx:
        cols.append(np.r_[np.zeros(nv), -Minv @ Gs[:, k]])
        in_names.append(f"{supports[k]}_dot")
    if accel:
        for k in sidx:
            cols.append(np.r_[np.zeros(nv), -Minv @ Mvp[:, k]])
            in_names.append(f"{supports[k]}_ddot")
    for name, vec in force_inputs:
        fvec = vec[var] - mats.block(mats.K, "var", "float") @ scipy.linalg.solve(
            mats.block(mats.K, "float", "float"), vec[flo]) if flo.size else vec[var]
        cols.append(np.r_[np.zeros(nv), Minv @ fvec])
        in_names.append(name)
    B = np.array(cols).T if cols else np.zeros((2 * nv, 0))

    # outputs
    rows, drows, out_names = [], [], []
    selected = outputs or coords
    for text in selected:
        sig = dyn.output(text)
        if np.any(sig.vector[flo]):
            raise UsageError(f"--outputs {text!r}: float coordinates are eliminated in the state space")
        rows.append(np.r_[sig.vector[var], np.zeros(nv)])
        drows.append(np.zeros(B.shape[1]))
        out_names.append(text)
    if reaction_forces:
        # force of the suspension on the support: −∂V/∂s = −(K_pv q + K_pp s) − G_pv q̇ − G_pp ṡ
        kpp = _support_stiffness(mats, kc)
        gpp = mats.block(mats.G, "param", "param")
        for k, sname in enumerate(supports):
            rows.append(np.r_[-Ks.T[k], -Gs.T[k]])
            d = np.zeros(B.shape[1])
            for j, kk in enumerate(sidx):
                d[j] = -kpp.real[k, kk]
                d[len(sidx) + j] = -gpp[k, kk] - kpp.imag[k, kk] / wF
            drows.append(d)
            out_names.append(f"F_{sname}")
    C = np.array(rows)
    D = np.array(drows)
    states = coords + [f"{n}_dot" for n in coords]
    return StateSpace(A=A, B=B, C=C, D=D, states=states, inputs=in_names, outputs=out_names,
                      M=M, K=K, G=G, K_eff=keff_c, K_vp_eff=kvp_c, coordinates=coords, supports=supports,
                      damping=damping, damping_frequency=damping_frequency)


def _force_name(text: str) -> str:
    return f"F_{text}" if text.replace("_", "").isalnum() or "." in text else f"F[{text}]"


def _support_stiffness(mats, kc):
    """S_eff = S − C_sq Q⁻¹ C_qs over the params (complex)."""
    par, flo = mats.param, mats.float
    kpp = kc[np.ix_(par, par)]
    if flo.size:
        kpf = kc[np.ix_(par, flo)]
        kff = kc[np.ix_(flo, flo)]
        kpp = kpp - kpf @ np.linalg.solve(kff, kpf.T)
    return kpp


def _modal_damping(dyn, K, M):
    """G = M Φ diag(ω_i/Q_i) Φᵀ M, Φ mass-normalised, each mode with the Q of its own losses.

    1/Q_i = Σ_j φ_j(f_i) E_j / E from the energy fractions of mode i (floats relaxed), the
    dampers excluded (they enter G exactly).
    """
    mats = dyn.mats
    w2, phi = scipy.linalg.eigh(K, M)
    n = mats.n
    kff = mats.block(mats.K, "float", "float")
    kfv = mats.block(mats.K, "float", "var")
    rates = np.zeros(w2.size)
    for k in range(w2.size):
        if w2[k] <= 0:
            continue
        f = np.array([np.sqrt(w2[k]) / (2 * np.pi)])
        v = np.zeros(n)
        v[mats.var] = phi[:, k]
        if mats.float.size:
            v[mats.float] = -np.linalg.solve(kff, kfv @ phi[:, k])
        stored = v @ mats.K @ v
        loss = sum(part.phi(f)[0] * (v[part.idx] @ part.local @ v[part.idx])
                   for part in mats.parts if part.loss is not None)
        rates[k] = np.sqrt(w2[k]) * loss / stored if stored > 0 else 0.0
    return M @ phi @ np.diag(rates) @ phi.T @ M
