"""The wire builder: material, section, ends, length, losses of one wire copy.

A wire end is a clamp (break-off point plus clamp direction; the equilibrium puts the
flexure point a = √(E I / T) beyond it) or a given flexure point; a wire is given by its
loaded length (the equilibrium solves its unstretched length) or its unstretched length.
Necks (thick ends of a fused-silica fibre) add compliance in series and are where the
fibre bends.
"""

from __future__ import annotations

import numpy as np

from ..mechanics.jet import scalar
from ..mechanics.kinematics import OffsetFrame, point_value
from ..mechanics.sections import Section
from ..mechanics.wire import Wire
from . import schema
from .compiled import WireInfo
from .materials import Materials
from .mirroring import Copy
from .topology import Topology

BENDING_ENDS = {True: (1, 2), False: (), "from": (1,), "to": (2,)}


def wire(c: Copy, topo: Topology, mats: Materials, without=frozenset()) -> WireInfo:
    """One wire copy; ``without`` may switch off its "torsion" or "bending" for this run."""
    w, q, path = c.item, topo.q, c.path
    material = mats.get(w.material, path + ("material",)) or {}
    mpath = ("materials", w.material)
    if w.youngs_modulus is not None:
        youngs = q.positive(w.youngs_modulus, path + ("youngs_modulus",), "youngs_modulus")
    else:
        youngs = q.positive(material["youngs_modulus"], mpath + ("youngs_modulus",), "youngs_modulus")
    torsion = w.torsion and "torsion" not in without
    shear = _shear_modulus(c, q, material, youngs) if torsion and w.torsion_stiffness is None else 0.0

    section, width_axis = _section(c, q)
    bending_section = section
    neck_section = None
    if w.neck is not None:
        if w.radius is None:
            raise q.error(path + ("neck",), "necks are for round wires (give 'radius')")
        neck_section = Section.round(q.positive(w.neck.radius, path + ("neck", "radius"), "neck radius"))
        neck_length = q.positive(w.neck.length, path + ("neck", "length"), "neck length")
        bending_section = neck_section   # the wire bends in its necks

    f1 = topo.end_frame(w.from_, c, "from")
    f2 = topo.end_frame(w.to, c, "to")
    clamps = [None if end.clamp is None else q.unit(end.clamp, path + (which, "clamp"), "clamp direction")
              for which, end in (("from", w.from_), ("to", w.to))]
    # the clamp point is the end's 'at': keep the end frames at the body and move the points in the term
    p1, p2 = np.zeros(3), np.zeros(3)
    if clamps[0] is not None and isinstance(f1, OffsetFrame):
        f1, p1 = f1.base, f1.at
    if clamps[1] is not None and isinstance(f2, OffsetFrame):
        f2, p2 = f2.base, f2.at

    bending_ends = () if "bending" in without else BENDING_ENDS[w.bending]
    loaded = None
    if w.length.loaded is not None:
        loaded = q.positive(w.length.loaded, path + ("length", "loaded"), "wire length")
        l0 = loaded
    else:
        l0 = q.positive(w.length.unstretched, path + ("length", "unstretched"), "wire length")
    if neck_section is not None and 2 * neck_length >= l0:
        raise q.error(path + ("neck", "length"), "the two necks are longer than the wire")

    loss = w.loss if w.loss is not None else mats.declared_loss(w.material)
    if isinstance(loss, schema.WireLoss):   # a loss per part
        refs = {"stretch": loss.stretch, "torsion": loss.torsion, "bending": loss.bending}
    else:
        refs = {"stretch": loss, "torsion": loss, "bending": loss}
    if not torsion:
        refs.pop("torsion")
    if not bending_ends:
        refs.pop("bending")
    losses = mats.part_losses(refs, c, w.material, section, w.temperature, sections={"bending": bending_section})

    term = Wire(f"wire {c.name}", f1, p1, f2, p2, youngs, section.area, l0,
                shear_modulus=shear, torsion_constant=section.torsion_constant, polar_moment=section.polar_moment,
                torsion=torsion, bending_ends=bending_ends, bending_moments=bending_section.bending_moments,
                width_axis=width_axis,
                neck_area=neck_section.area if neck_section else 0.0,
                neck_length=neck_length if neck_section else 0.0,
                neck_torsion_constant=neck_section.torsion_constant if neck_section else 0.0,
                clamp1=clamps[0], clamp2=clamps[1], group=f"wire {c.base}", losses=losses)
    if w.stiffness is not None:
        term.fixed_stiffness = q.positive(w.stiffness, path + ("stiffness",), "stiffness")
    if w.torsion_stiffness is not None:
        if not w.torsion:
            raise q.error(path + ("torsion_stiffness",), "torsion_stiffness with torsion: false")
        term.fixed_torsion_stiffness = q.positive(w.torsion_stiffness, path + ("torsion_stiffness",),
                                                  "torsion_stiffness")
    if w.violin and "violin" not in without:
        term.density = _density(c, q, material)
    nominal_length = _nominal_length(term, np.array(topo.nominal), topo.convention.order)
    if nominal_length < 1e-9:
        raise q.error(path, "wire has zero length: its two ends coincide in the nominal geometry")
    return WireInfo(c.name, term, loaded, nominal_length, material=w.material)


def _density(c: Copy, q, material: dict) -> float:
    """ρ of the wire's material (kg/m³), or 0 (massless) when the material does not give it."""
    if material.get("density") is None:
        return 0.0
    return q.positive(material["density"], ("materials", c.item.material, "density"), "density")


def _shear_modulus(c: Copy, q, material: dict, youngs: float) -> float:
    """G from the wire, its material, or the material's Poisson ratio (E / 2(1 + ν))."""
    w, path, mpath = c.item, c.path, ("materials", c.item.material)
    if w.shear_modulus is not None:
        return q.positive(w.shear_modulus, path + ("shear_modulus",), "shear_modulus")
    if material.get("shear_modulus") is not None:
        return q.positive(material["shear_modulus"], mpath + ("shear_modulus",), "shear_modulus")
    if material.get("poisson_ratio") is not None:
        return youngs / (2 * (1 + material["poisson_ratio"]))
    raise q.error(path + ("torsion",), "torsion needs a shear_modulus (or the material's "
                                       "poisson_ratio); or set torsion: false")


def _section(c: Copy, q) -> tuple[Section, np.ndarray | None]:
    """The wire's cross-section, and a ribbon's width direction (internal axes) if given."""
    w, path = c.item, c.path
    if w.radius is not None:
        return Section.round(q.positive(w.radius, path + ("radius",), "radius")), None
    wd = q.positive(w.ribbon.width, path + ("ribbon", "width"), "ribbon width")
    th = q.positive(w.ribbon.thickness, path + ("ribbon", "thickness"), "ribbon thickness")
    width_axis = None
    if w.ribbon.width_axis is not None:
        width_axis = q.unit(w.ribbon.width_axis, path + ("ribbon", "width_axis"), "width_axis")
    return Section.ribbon(wd, th), width_axis


def _nominal_length(term: Wire, x: np.ndarray, order) -> float:
    """The chord between the wire's two ends in the nominal geometry (m), a value only."""
    p1, p2 = term.ends()
    with np.errstate(divide="ignore", invalid="ignore"):
        d = point_value(term.frame2, x, order, p2) - point_value(term.frame1, x, order, p1)
        return scalar(np.sqrt(d @ d))   # a float (complex under a complex step)
