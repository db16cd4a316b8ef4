"""One builder per element kind: bodies, blades, springs, dampers, inertial couplings, actuators.

Each builder turns one validated (and mirrored) element into its mechanics object, with
its losses and temperature; switches of a run (``without``) are decided here, so a
compiled term is never changed afterwards. Wires have their own module
(:mod:`sus_cli.model.wires`).
"""

from __future__ import annotations

import numpy as np

from ..mechanics.elements import Actuator, Damper, Gravity, HeatLink, Inertia, InertialCoupling, LegWeight, Spring
from ..mechanics.jet import scalar
from ..mechanics.kinematics import FloatFrame, Frame, OffsetFrame
from ..mechanics.sections import Section
from . import schema
from .compiled import BodyInfo
from .materials import Materials
from .mirroring import Copy
from .topology import Topology


def body_terms(body: BodyInfo, g_vector: np.ndarray, angular_velocity: str = "exact") -> tuple[Gravity, Inertia]:
    """The weight and the kinetic energy of a rigid body (``angular_velocity``: "exact" or "sumcon")."""
    return (Gravity(f"gravity {body.id}", body.frame, body.mass, g_vector),
            Inertia(body.id, body.frame, body.mass, body.inertia, angular_velocity))


def blade(c: Copy, kind: str, topo: Topology, mats: Materials, g_vector) -> tuple[Spring, list, list]:
    """A blade's spring (vertical k; all six DOFs for full tips), and its tip's weight and inertia.

    Returns (spring, [Gravity], [Inertia]): a lite or full tip has mass, an xtra-lite one none.
    """
    b, q = c.item, topo.q
    k = q.positive(b.stiffness, c.path + ("stiffness",), "blade stiffness")
    tip = topo.frames[c.name]
    kmat = np.zeros((6, 6), dtype=np.result_type(k, float))   # complex under a complex step
    if kind == "full":
        if b.tip_stiffness is None:
            raise q.error(c.path, "a full blade needs tip_stiffness (the tip's 6-DOF stiffness)")
        kmat = q.six(b.tip_stiffness, c.path + ("tip_stiffness",), "tip_stiffness")
        kmat = kmat.astype(np.result_type(kmat, k))
    kmat[2, :] = kmat[:, 2] = 0.0
    kmat[2, 2] = k
    preload = np.zeros(6)
    flat: tuple = (2,) if kind != "full" else (0, 1, 2, 3, 4, 5)
    if b.preload is not None:
        value = q.num(b.preload, c.path + ("preload",))
        preload = preload.astype(np.result_type(value, float))
        preload[2] = value
        flat = tuple(sl for sl in flat if sl != 2)
    weights, inertias = [], []
    if kind in ("lite", "full"):
        if b.tip_mass is None:
            raise q.error(c.path, f"a {kind} blade needs tip_mass")
        mass = q.positive(b.tip_mass, c.path + ("tip_mass",), "tip_mass")
        inertia = np.zeros((3, 3))
        if b.tip_inertia is not None:
            inertia = q.inertia(b.tip_inertia, c.path + ("tip_inertia",))
        elif kind == "full":
            raise q.error(c.path, "a full blade needs tip_inertia")
        weights.append(Gravity(f"gravity {c.name}", tip, mass, g_vector))
        inertias.append(Inertia(c.name, tip, mass, inertia))
    root = OffsetFrame(f"{c.name} base", topo.frames[b.on], q.point(b.tip, c.path + ("tip",)))
    mats.get(b.material, c.path + ("material",))
    section = Section("none")
    if b.thickness is not None:
        section = Section("blade", thickness=q.positive(b.thickness, c.path + ("thickness",), "thickness"))
    loss = b.loss if b.loss is not None else mats.declared_loss(b.material)
    spring = Spring(f"blade {c.name}", root, tip, kmat, preload, flat, blade=True, group=f"blade {c.base}",
                    losses=mats.part_losses({"elastic": loss}, c, b.material, section, b.temperature))
    return spring, weights, inertias


def spring(c: Copy, topo: Topology, mats: Materials) -> Spring:
    """A 6-DOF spring between two frames, with a given preload or one that keeps it flat."""
    s, q = c.item, topo.q
    fa = topo.end_frame(s.from_, c, "from", allow_angles=True)
    fb = topo.end_frame(s.to, c, "to", allow_angles=True)
    kmat = q.semidefinite(s.stiffness, c.path + ("stiffness",), "stiffness")
    if s.preload == "flat":
        preload, flat = np.zeros(6), _flat_slots(s, c, fb, topo)
    else:
        preload, flat = q.six_vector(s.preload, c.path + ("preload",)), ()
    return Spring(f"spring {c.name}", fa, fb, kmat, preload, flat, group=f"spring {c.base}",
                  losses=mats.part_losses({"elastic": s.loss}, c, None, Section("none"), s.temperature))


def _flat_slots(s: schema.Spring, c: Copy, fb: Frame, topo: Topology) -> tuple:
    """Preload components that the equilibrium sets so that the spring sits at Δ = 0.

    All six, unless frame B is a float hanging from frame A's point: then only the
    float's free DOFs (the others are zero by construction).
    """
    q = topo.q
    if isinstance(fb, FloatFrame) and s.to.angles is None and not any(
            q.num(v, c.path + ("to", "at", i)) for i, v in enumerate(s.to.at)):
        fa = topo.frames.get(s.from_.target)
        if s.from_.kind != "body" or fa is not fb.parent or s.from_.angles is not None or \
                not np.allclose(q.point(s.from_.at, c.path + ("from", "at")), fb.anchor):
            raise q.error(c.path + ("preload",), "preload 'flat' on a float needs 'from' to be "
                                                 "the float's own anchor point")
        return tuple(sorted(fb.free))
    return (0, 1, 2, 3, 4, 5)


def damper(c: Copy, topo: Topology, mats: Materials) -> Damper:
    """A viscous damper between two frames, at its own temperature for its thermal noise."""
    d, q = c.item, topo.q
    fa = topo.end_frame(d.from_, c, "from", allow_angles=True)
    fb = topo.end_frame(d.to, c, "to", allow_angles=True)
    return Damper(f"damper {c.name}", fa, fb, q.semidefinite(d.damping, c.path + ("damping",), "damping"),
                  group=f"damper {c.base}",
                  temperature=mats.element_temperature(d.temperature, c.path + ("temperature",)),
                  velocity=d.velocity)


def heat_link(c: Copy, topo: Topology, mats: Materials) -> HeatLink:
    """A spring between two points (SUMCON's heat link), in the dynamics only or in the potential,
    with its loss and temperature."""
    h, q = c.item, topo.q
    fa = topo.end_frame(h.from_, c, "from")
    fb = topo.end_frame(h.to, c, "to")
    kmat = q.semidefinite(h.stiffness, c.path + ("stiffness",), "stiffness")
    rest = None
    if h.rest_separation is not None:
        if h.stiffness_in == "potential":
            raise q.error(c.path + ("rest_separation",), "rest_separation is for stiffness_in: dynamics (a heat "
                                                          "link in the potential exerts no force at the equilibrium)")
        rest = q.point(h.rest_separation, c.path + ("rest_separation",))
    return HeatLink(f"heat link {c.name}", fa, fb, kmat, stiffness_in=h.stiffness_in, rest_separation=rest,
                    group=f"heat link {c.base}",
                    losses=mats.part_losses({"loss": h.loss}, c, None, Section("none"), h.temperature))


def inertial_coupling(k: int, ic: schema.InertialCoupling, topo: Topology) -> InertialCoupling:
    """A centre-of-percussion kinetic term c (d·ṗ_A)(d·ṗ_B) between two bodies."""
    q, path = topo.q, ("inertial_couplings", k)
    frames = [topo.body(body, path + ("between", j)) for j, body in enumerate(ic.between)]
    return InertialCoupling(ic.name, frames[0], frames[1], q.num(ic.mass, path + ("mass",)),
                            q.unit(ic.direction, path + ("direction",), "direction"))


def actuator(c: Copy, topo: Topology) -> Actuator:
    """A unit force along a direction between two frames (a coil-magnet pair)."""
    a = c.item
    return Actuator(c.name, topo.end_frame(a.from_, c, "from"), topo.end_frame(a.to, c, "to"),
                    topo.q.unit(a.direction, c.path + ("direction",), "direction"))


def inverted_pendulum(c: Copy, topo: Topology, mats: Materials, g_vector) -> tuple[list, list[InertialCoupling]]:
    """An inverted-pendulum stage (SUMCON's save$IP) as exact energy terms.

    The top's frame (made by the topology) has its own horizontal position and yaw and the
    base's height + leg length L, pitch and roll. Each leg m pivots on the base below its
    head on the top; it carries W_m = load g / n. Its flexure is a spring of stiffness
    k_m + W_m/L between the head and the point L above the pivot along the base's vertical,
    horizontal in the base's axes (k_m with the leg's loss, W_m/L lossless); its load is a
    :class:`LegWeight` at the leg's tip (the anti-spring −W_m/L from the true vertical). On
    a level base the leg's stiffness is k_m, SUMCON's effective stiffness, and its loss
    φ k_m as SUMCON's k_m (1 + i/Q); a tilted base couples as k_m L + W_m. The flexures'
    yaw stiffness is a spring at the top's centre; the centre of percussion is a kinetic
    term (c/n) v_head·v_pivot per leg along both horizontal axes (c couples the
    translations, c⟨r²⟩ the yaws). Returns (terms, couplings).
    """
    ip, q = c.item, topo.q
    top = topo.frames[ip.top]
    base = topo.frames[top.base]
    if len(ip.stiffness) != len(ip.legs):
        raise q.error(c.path + ("stiffness",), f"one stiffness per leg: {len(ip.legs)} legs, "
                                               f"{len(ip.stiffness)} stiffnesses")
    length = scalar(top.anchor[2])   # a float (complex under a complex step)
    if not length > 0:
        raise q.error(c.path + ("top",), f"the top '{ip.top}' must be above its base (the leg length is "
                                         f"the height difference, got {length:g} m)")
    load = q.num(ip.load, c.path + ("load",))
    if not load >= 0:
        raise q.error(c.path + ("load",), f"load must not be negative (got {load:g} kg)")
    n = len(ip.legs)
    weight = load * scalar(np.sqrt(g_vector @ g_vector)) / n   # |g| (np.linalg.norm is not analytic)
    up = np.array([0.0, 0.0, 1.0])
    percussion = q.num(ip.percussion, c.path + ("percussion",))
    terms, couplings = [], []
    for m, leg in enumerate(ip.legs):
        at = q.point(leg, c.path + ("legs", m))
        if abs(at[2]) > 1e-12:
            raise q.error(c.path + ("legs", m), "a leg position is horizontal: its vertical component must be 0")
        k = q.num(ip.stiffness[m], c.path + ("stiffness", m))
        if not k >= 0:
            raise q.error(c.path + ("stiffness", m), f"leg stiffness must not be negative (got {k:g})")
        rest = OffsetFrame(f"{c.name} leg {m + 1} rest", base, top.anchor + at)
        pivot = OffsetFrame(f"{c.name} leg {m + 1} pivot", base, top.anchor + at - length * up)
        head = OffsetFrame(f"{c.name} leg {m + 1} head", top, at)
        kmat = np.zeros((6, 6), dtype=np.result_type(k, float))   # complex under a complex step
        kmat[0, 0] = kmat[1, 1] = k
        terms.append(Spring(f"inverted pendulum {c.name} leg {m + 1}", rest, head, kmat, np.zeros(6),
                            group=f"inverted pendulum {c.base}",
                            losses=mats.part_losses({"elastic": ip.loss}, c, None, Section("none"), ip.temperature)))
        if weight:
            # the flexure's W/L that the load's anti-spring cancels: lossless, so that the loss
            # (1/Q, measured on the stage) acts on the effective stiffness k, as in SUMCON
            kmat = np.zeros((6, 6), dtype=np.result_type(weight / length, float))
            kmat[0, 0] = kmat[1, 1] = weight / length
            terms.append(Spring(f"inverted pendulum {c.name} leg {m + 1} compensation", rest, head, kmat,
                                np.zeros(6), group=f"inverted pendulum {c.base}"))
            terms.append(LegWeight(group=f"inverted pendulum {c.base}", name=f"inverted pendulum {c.name} leg "
                                   f"{m + 1} load", pivot=pivot, head=head, length=length, weight=weight, up=up))
        if percussion:
            for axis in (0, 1):
                couplings.append(InertialCoupling(f"{c.name} leg {m + 1} percussion", head, pivot, percussion / n,
                                                  np.eye(3)[axis]))
    kyaw = q.num(ip.yaw_stiffness, c.path + ("yaw_stiffness",))
    if not kyaw >= 0:
        raise q.error(c.path + ("yaw_stiffness",), f"yaw stiffness must not be negative (got {kyaw:g})")
    if kyaw:
        kmat = np.zeros((6, 6), dtype=np.result_type(kyaw, float))
        kmat[3, 3] = kyaw
        centre = OffsetFrame(f"{c.name} centre", base, top.anchor)
        terms.append(Spring(f"inverted pendulum {c.name} yaw", centre, top, kmat, np.zeros(6),
                            group=f"inverted pendulum {c.base}",
                            losses=mats.part_losses({"elastic": ip.yaw_loss}, c, None, Section("none"),
                                                    ip.temperature)))
    return terms, couplings
