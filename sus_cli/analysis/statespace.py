"""State-space models: the floats eliminated, every support input a true displacement.

Second-order form over the body coordinates (vars) q, the massless floats eliminated by
the package's one Schur complement (:meth:`Matrices.condensed`), support displacements s:

    M q̈ + G q̇ + K q = f − K_s s − G_s ṡ − M_s s̈

K = Re K_eff(F) and K_s = Re K_vp(eff)(F) at the damping frequency F; G holds the dampers
(exact) plus the structural loss as viscous damping (``viscous`` or ``modal``, below);
G_s the dampers to the support plus the support coupling's loss at F, Im K_vp(eff)(F)/(2πF);
M_s = M_vp the inertial coupling to the support (a centre-of-percussion term).

The terms in ṡ and s̈ are absorbed by the standard change of state variables, so that the
input is the displacement s alone (a = M⁻¹M_s, B1 = G a − G_s, B0 = K a − K_s):

    z = q + a s,   y = ż − M⁻¹B1 s
    ż = y + M⁻¹B1 s
    ẏ = −M⁻¹K z − M⁻¹G y + M⁻¹(B0 − G M⁻¹B1) s + M⁻¹ f
    q = z − a s                                        (a feed-through D)

Without support inputs (or without G_s and M_s) z = q and y = q̇. A state that differs is
named with a trailing ``~`` (``x1~``, ``x1_dot~``); :attr:`StateSpace.position_shift` (a)
and :attr:`StateSpace.velocity_shift` (M⁻¹B1) give the shifts.

Reaction forces on the support, F = −K_pv q − G_pv q̇ − M_pv q̈ − K_pp s − G_pp ṡ − M_pp s̈,
are written in the new states. A damper to the support (or the viscous loss
approximation) makes F grow as ṡ, an inertial coupling as s̈: no proper state space has
that. Whenever a reaction force is an output, those feed-throughs are extra inputs
``x00_dot`` / ``x00_ddot`` (after the others, zero columns where the model has no such term)
that reach only the reaction-force outputs (zero B columns): the reaction to a sinusoidal support motion is
G(x00) + iω G(x00_dot) − ω² G(x00_ddot). Coordinate outputs never need them.

Structural loss has no exact real state-space form. Two approximations:

* ``viscous``: K(f) is evaluated at the damping frequency F and its imaginary part becomes
  viscous damping Im K_eff(F) / (2πF); a mode with constant φ then gets the loss
  φ f_mode / F (exact at F, too little damping below it, too much above);
* ``modal``: each mode keeps its own Q: G = M Φ diag(ω_i / Q_i) Φᵀ M with Φ the
  mass-normalised modes and 1/Q_i from the modal energy fractions
  (:func:`sus_cli.analysis.modes.energy_fractions`, the dampers excluded: they are in G
  exactly). The support coupling's loss is still taken at F as in ``viscous``.

A damper on a float would make the float a first-order state; that is refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..errors import UsageError
from .modes import energy_fractions
from .response import Dynamics

# a shift or feed-through coefficient below this fraction of the terms it is made of is rounding
ROUNDING = 1e-10
FREQUENCY_BLOCK_BYTES = 32 * 2**20   # the batched (iω − A) matrices of one block of frequencies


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
    # second-order form M q̈ + G q̇ + K q = f − K_s s − G_s ṡ − M_s s̈ over the vars
    M: np.ndarray = None
    K: np.ndarray = None          # real part used in A
    G: np.ndarray = None          # total viscous damping used in A
    K_eff: np.ndarray = None      # complex K_eff at the damping frequency
    K_vp_eff: np.ndarray = None   # complex K_vp(eff) at the damping frequency
    coordinates: list[str] = field(default_factory=list)
    supports: list[str] = field(default_factory=list)
    damping: str = "viscous"
    damping_frequency: float = 1.0
    # z = q + position_shift s, y = ż − velocity_shift s over the selected support inputs
    position_shift: np.ndarray = None   # vars × support inputs, M⁻¹ M_s
    velocity_shift: np.ndarray = None   # vars × support inputs, M⁻¹ (G M⁻¹ M_s − G_s)
    # the wires' modes kept per direction (0: massless wires), one row per modal coordinate
    violin: int = 0
    violin_modes: list = field(default_factory=list)

    def frequency_response(self, f: np.ndarray) -> np.ndarray:
        """C (iω − A)⁻¹ B + D, shape (F, outputs, inputs).

        Solved for a few frequencies at a time, so that a model with many states (the wires'
        modes: ~400 for the quad with ``violin=3``) needs ~FREQUENCY_BLOCK_BYTES of memory.
        """
        w = 2 * np.pi * np.atleast_1d(np.asarray(f, dtype=float))
        n = self.A.shape[0]
        eye = np.eye(n)
        step = max(1, FREQUENCY_BLOCK_BYTES // (16 * n * n))
        out = np.empty((w.size, self.C.shape[0], self.B.shape[1]), dtype=complex)
        for start in range(0, w.size, step):
            part = w[start:start + step]
            sys = 1j * part[:, None, None] * eye[None] - self.A[None]
            x = np.linalg.solve(sys, np.broadcast_to(self.B, (part.size,) + self.B.shape))
            out[start:start + step] = self.C[None] @ x + self.D[None]
        return out

    def as_control(self):
        """A python-control StateSpace with names (needs the optional 'control' package)."""
        try:
            import control
        except ImportError as exc:
            raise UsageError("a python-control system needs the python-control package: "
                             "pip install control (the control extra), or use as_scipy()") from exc
        return control.ss(self.A, self.B, self.C, self.D, states=self.states, inputs=self.inputs,
                          outputs=self.outputs)

    def as_scipy(self):
        """(A, B, C, D), as scipy.signal.StateSpace takes them."""
        return self.A, self.B, self.C, self.D


def build_state_space(model, inputs: list[str] | None = None, outputs: list[str] | None = None, *,
                      damping: str = "viscous", damping_frequency: float = 1.0,
                      reaction_forces: bool = False, violin: int = 0,
                      violin_kinds=("violin",)) -> StateSpace:
    """State-space model of a loaded model (a :class:`sus_cli.Model`).

    ``inputs``: support coordinates (displacements), body coordinates (forces), actuators
    or linear combinations; default all supports, forces on all body coordinates and the
    actuators. ``outputs``: body coordinates, linear combinations, or reaction forces
    ``F_x00``; default all body coordinates. ``reaction_forces`` adds F_<support> for
    every support coordinate. ``violin`` N > 0 adds the first N violin modes per bending
    plane of every wire with mass as extra coordinates, with the wires' mass (and N
    longitudinal and torsion modes with ``violin_kinds=("violin", "longitudinal",
    "torsion")``; :mod:`sus_cli.analysis.violin_states`).
    """
    if isinstance(violin, bool) or not isinstance(violin, (int, np.integer)) or violin < 0:
        raise UsageError(f"violin (--violin) must be a whole number of modes per direction of each wire, 0 or "
                         f"more (got {violin!r})")
    if not violin and tuple(violin_kinds) != ("violin",):
        raise UsageError("violin_kinds (--violin-kinds) chooses the wire modes that --violin N keeps: give N too")
    if damping not in ("viscous", "modal", "none"):
        raise UsageError(f"damping must be viscous, modal or none (got {damping!r})")
    if not damping_frequency > 0:
        raise UsageError(f"damping_frequency must be positive (got {damping_frequency:g} Hz)")
    dyn = Dynamics(model)
    mats = dyn.mats
    bodies = mats.var.size   # the default inputs and outputs: forces on and motion of the bodies
    wires = None
    if violin:   # the wires' modal coordinates and mass; floats that carry wire mass become vars
        from .violin_states import violin_states

        wires = violin_states(model, int(violin), tuple(violin_kinds))
        mats = wires.matrices
    c = model.compiled
    names = c.names
    var, flo, par = mats.var, mats.float, mats.param
    if flo.size and np.any(mats.G[flo, :]):
        raise UsageError("a damper acts on a float: the float would be a first-order state, which the "
                         "state-space model does not support")

    # complex stiffness at the damping frequency, floats eliminated (vars | params)
    F = np.array([damping_frequency])
    kc = mats.K.astype(complex)
    if damping != "none":
        for part in mats.parts:
            if part.loss is not None:
                kc[np.ix_(part.idx, part.idx)] += 1j * dyn.phi(part, F)[0] * part.local
    nv = var.size
    cond = mats.condensed(kc)
    keff_c, kvp_c, kpp_c = cond[:nv, :nv], cond[:nv, nv:], cond[nv:, nv:]
    M, Ms, Mpp = (mats.block(mats.M, "var", "var"), mats.block(mats.M, "var", "param"),
                  mats.block(mats.M, "param", "param"))
    if wires is not None:   # the wires' constraint mass
        M, Ms, Mpp = M + wires.mass[:nv, :nv], Ms + wires.mass[:nv, nv:], Mpp + wires.mass[nv:, nv:]
    Gvv, Gvp, Gpp = (mats.block(mats.G, "var", "var"), mats.block(mats.G, "var", "param"),
                     mats.block(mats.G, "param", "param"))
    K = keff_c.real
    wF = 2 * np.pi * damping_frequency
    if damping == "viscous":
        G = Gvv + keff_c.imag / wF
    elif damping == "modal":
        G = Gvv + _modal_damping(mats, K, M)
    else:
        G = Gvv.copy()
    Ks, Gs = kvp_c.real, Gvp + kvp_c.imag / wF      # support coupling, its loss as viscous at F
    Kss, Gss = kpp_c.real, Gpp + kpp_c.imag / wF

    coords = [names[i] for i in var]
    supports = [names[i] for i in par]
    nb = nv   # the bodies (and floats that carry wire mass); the wires' modal coordinates follow them
    if wires is not None:
        K, M, G, Ks, Gs, Ms = _with_violin_states(wires, nv, K, M, G, Ks, Gs, Ms, damping)
        coords += wires.names
        nv = M.shape[0]

    # inputs: selected supports (displacements), then generalised forces
    forces: list[tuple[str, np.ndarray]] = []
    sidx = list(range(len(supports)))
    if inputs:
        sidx = []
        for text in inputs:
            sig = dyn.input(text)
            if sig.kind == "displacement":
                coeffs = sig.vector[par]
                hit = np.nonzero(coeffs)[0]
                if hit.size != 1 or coeffs[hit[0]] != 1:
                    raise UsageError(f"input {text!r}: a support input must be one support coordinate")
                sidx.append(int(hit[0]))
            else:
                forces.append((_force_name(text, c), sig.vector))
    else:
        for i in var[:bodies]:
            forces.append((f"F_{names[i]}", np.eye(len(names))[i]))
        for act in c.actuators:
            forces.append((act.name, dyn.input(act.name).vector))
    ns = len(sidx)

    Minv = scipy.linalg.inv(M)
    a = Minv @ Ms[:, sidx]                 # z = q + a s
    B1 = G @ a - Gs[:, sidx]
    B0 = K @ a - Ks[:, sidx]
    b1 = Minv @ B1                         # y = ż − b1 s
    A = np.block([[np.zeros((nv, nv)), np.eye(nv)], [-Minv @ K, -Minv @ G]])
    fvec = np.array([np.r_[mats.condense_force(vec), np.zeros(nv - nb)]
                     for _, vec in forces]).reshape(len(forces), nv).T
    B = np.block([[b1, np.zeros((nv, len(forces)))], [Minv @ (B0 - G @ b1), Minv @ fvec]])
    Dq = np.c_[-a, np.zeros((nv, len(forces)))]      # q = [I 0] x + Dq u
    # the params' share of a force on a float (the floats' static relaxation)
    relax = mats.relaxation()
    fpar = (relax[:, nb:].T @ np.array([vec[flo] for _, vec in forces]).reshape(len(forces), flo.size).T
            if flo.size else np.zeros((par.size, len(forces))))

    # outputs
    rows, drows, vrows, arows, out_names = [], [], [], [], []

    def reaction(r, label):
        """F·r = −(K_pv q + G_pv q̇ + M_pv q̈ + K_pp s + G_pp ṡ + M_pp s̈)·r (+ float forces)."""
        kr, gr, mr = Ks @ r, Gs @ r, Ms @ r
        rows.append(-kr @ np.c_[np.eye(nv), np.zeros((nv, nv))] - gr @ A[:nv] - mr @ A[nv:])
        d = -kr @ Dq - gr @ B[:nv] - mr @ B[nv:]
        d[:ns] -= r @ Kss[:, sidx]
        d[ns:] += r @ fpar
        drows.append(d)
        v = gr @ a - mr @ b1 - r @ Gss[:, sidx]
        vscale = np.abs(gr) @ np.abs(a) + np.abs(mr) @ np.abs(b1) + np.abs(r) @ np.abs(Gss[:, sidx])
        vrows.append(np.where(np.abs(v) > ROUNDING * vscale, v, 0.0))
        acc = mr @ a - r @ Mpp[:, sidx]
        ascale = np.abs(mr) @ np.abs(a) + np.abs(r) @ np.abs(Mpp[:, sidx])
        arows.append(np.where(np.abs(acc) > ROUNDING * ascale, acc, 0.0))
        out_names.append(label)
        reaction_names.append(label)

    reaction_names: list[str] = []
    for text in outputs or coords[:bodies]:
        if text in coords[nb:]:   # a wire's modal coordinate (m, or rad for torsion)
            rows.append(np.r_[np.eye(nv)[coords.index(text)], np.zeros(nv)])
            drows.append(Dq[coords.index(text)])
            vrows.append(np.zeros(ns))
            arows.append(np.zeros(ns))
            out_names.append(text)
            continue
        sig = dyn.output(text)
        if sig.kind == "reaction":
            reaction(sig.vector[par], text)
            continue
        if np.any(sig.vector[flo]):
            raise UsageError(f"output {text!r}: float coordinates are eliminated in the state space")
        cq = np.r_[sig.vector[var], np.zeros(nv - nb)]
        rows.append(np.r_[cq, np.zeros(nv)])
        drows.append(cq @ Dq)
        vrows.append(np.zeros(ns))
        arows.append(np.zeros(ns))
        out_names.append(text)
    if reaction_forces:
        for k, sname in enumerate(supports):
            if f"F_{sname}" not in out_names:
                reaction(np.eye(par.size)[k], f"F_{sname}")
    C = np.array(rows).reshape(len(rows), 2 * nv)
    D = np.array(drows).reshape(len(rows), B.shape[1])
    in_names = [supports[k] for k in sidx] + [name for name, _ in forces]

    # feed-through of ṡ and s̈ into reaction forces: extra inputs whenever a reaction force is an
    # output (zero columns where the model has no such term, so the input list is predictable)
    if any(name in reaction_names for name in out_names):
        Vd = np.array(vrows).reshape(len(rows), ns)
        Ad = np.array(arows).reshape(len(rows), ns)
        B = np.c_[B, np.zeros((2 * nv, 2 * ns))]
        D = np.c_[D, Vd, Ad]
        in_names += [supports[k] + "_dot" for k in sidx] + [supports[k] + "_ddot" for k in sidx]

    # state names: a trailing ~ marks a state shifted by the support input
    pscale = np.abs(a).max(initial=0.0)
    vscale = np.abs(b1).max(initial=0.0)
    zshift = np.any(np.abs(a) > ROUNDING * pscale, axis=1) if ns else np.zeros(nv, bool)
    yshift = zshift | (np.any(np.abs(b1) > ROUNDING * vscale, axis=1) if ns else np.zeros(nv, bool))
    states = ([n + ("~" if s else "") for n, s in zip(coords, zshift)]
              + [f"{n}_dot" + ("~" if s else "") for n, s in zip(coords, yshift)])
    return StateSpace(A=A, B=B, C=C, D=D, states=states, inputs=in_names, outputs=out_names,
                      M=M, K=K, G=G, K_eff=keff_c, K_vp_eff=kvp_c, coordinates=coords, supports=supports,
                      damping=damping, damping_frequency=damping_frequency,
                      position_shift=a, velocity_shift=b1,
                      violin=int(violin), violin_modes=[] if wires is None else wires.rows)


def _with_violin_states(wires, nb: int, K, M, G, Ks, Gs, Ms, damping: str):
    """The second-order matrices over the body coordinates (M and Ms already holding the wires'
    constraint mass) extended by the wires' modal coordinates η: their modal mass and inertial
    coupling to the bodies and the support, their stiffness m_n ω_n², and their loss as viscous
    damping at their own frequency, m_n ω_n / Q_n (none with ``damping="none"``)."""
    k = wires.modal_mass.size
    coupling, coupling_s = wires.coupling[:nb], wires.coupling[nb:]
    zeros = np.zeros((nb, k))
    own = wires.damping if damping != "none" else np.zeros(k)
    return (np.block([[K, zeros], [zeros.T, np.diag(wires.stiffness)]]),
            np.block([[M, coupling], [coupling.T, np.diag(wires.modal_mass)]]),
            np.block([[G, zeros], [zeros.T, np.diag(own)]]),
            np.r_[Ks, np.zeros((k, Ks.shape[1]))], np.r_[Gs, np.zeros((k, Gs.shape[1]))],
            np.r_[Ms, coupling_s.T])


def _force_name(text: str, compiled) -> str:
    """The state-space name of a force input: ``F_x3`` for ``x3`` or ``F_x3``, an actuator's or
    named input's own name, ``F[zIM - zIRM]`` for a combination."""
    if text.startswith("F_") or text in compiled.named_inputs or any(a.name == text for a in compiled.actuators):
        return text
    return f"F_{text}" if text.replace("_", "").isalnum() or "." in text else f"F[{text}]"


def _modal_damping(mats, K, M):
    """G = M Φ diag(ω_i/Q_i) Φᵀ M, Φ mass-normalised, each mode with the Q of its own losses.

    1/Q_i = Σ_j φ_j(f_i) E_j / E from the energy fractions of mode i (floats relaxed), the
    dampers excluded (they enter G exactly).
    """
    w2, phi = scipy.linalg.eigh(K, M)
    rates = np.zeros(w2.size)
    live = np.nonzero(w2 > 0)[0]
    if live.size:
        w = np.sqrt(w2[live])
        e = energy_fractions(mats, phi[:, live], w / (2 * np.pi))
        ok = e.stored > 0
        rates[live[ok]] = w[ok] * e.dissipated[ok] / e.stored[ok]
    return M @ phi @ np.diag(rates) @ phi.T @ M
