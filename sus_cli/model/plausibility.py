"""Plausibility checks: likely unit slips in a model, reported as warnings, not errors.

A model can be valid and still describe no suspension anyone built: a wire radius of
0.15 m (meant 0.15 mm), a 500 m wire, a body whose density is far from any solid, a wire
stressed beyond what any wire material survives. sus warns (one line each, on stderr
from the CLI) and carries on, because an unusual design may be intended.
"""

from __future__ import annotations

import numpy as np

MAX_WIRE_RADIUS = 5e-3       # m: suspension wires and fibres are 0.05-2 mm in radius
MAX_WIRE_LENGTH = 20.0       # m: the longest suspension stages are a few metres
DENSITY_RANGE = (100.0, 25_000.0)   # kg/m³: from balsa to beyond osmium (22,600)
MAX_STRESS = 5e9             # Pa: above the breaking strength of every wire material (silica ~4-5 GPa)


def plausibility_warnings(compiled) -> list[str]:
    """Warnings about the compiled model's geometry and masses (before the equilibrium)."""
    out = []
    where = compiled.file
    for w in compiled.wires:
        radius = np.sqrt(w.term.area / np.pi)
        if radius > MAX_WIRE_RADIUS:
            out.append(f"{where}: wire {w.name}: a cross-section of {w.term.area:.3g} m² (radius {radius:.3g} m) is "
                       "implausibly thick for a suspension wire (lengths are in m: 0.15 mm is 1.5e-4)")
        length = w.loaded_length if w.loaded_length is not None else w.term.unstretched_length
        if length > MAX_WIRE_LENGTH:
            out.append(f"{where}: wire {w.name}: length {length:.3g} m is implausibly long for a suspension wire")
    for b in compiled.bodies:
        volume = shape_volume(b.shape)
        if volume:
            density = b.mass / volume
            lo, hi = DENSITY_RANGE
            if not lo <= density <= hi:
                out.append(f"{where}: body {b.id}: mass {b.mass:.4g} kg in a shape of {volume:.3g} m³ is a density "
                           f"of {density:.3g} kg/m³, far from any solid (check the units of mass and shape)")
    return out


def stress_warnings(compiled, tensions: dict[str, float], materials: dict[str, dict]) -> list[str]:
    """Wires stressed above their material's breaking strength (or above any material's)."""
    out = []
    for w in compiled.wires:
        tension = tensions.get(w.name)
        if tension is None:
            continue
        area = min(w.term.area, w.term.neck_area) if w.term.neck_length else w.term.area
        stress = tension / area
        limit = materials.get(w.material or "", {}).get("breaking_strength") or MAX_STRESS
        if stress > limit:
            out.append(f"{compiled.file}: wire {w.name}: stress {stress / 1e6:.4g} MPa at equilibrium is above "
                       f"the breaking strength {limit / 1e6:.4g} MPa")
    return out


def shape_volume(shape) -> float:
    """Volume of a body's drawn shape (m³); 0 without a shape."""
    if not shape:
        return 0.0
    if shape["kind"] == "box":
        return float(np.real(np.prod(shape["size"])))   # the real part under a complex step
    r1, r2, length = shape["radius1"], shape["radius2"], shape["length"]
    return float(np.real(np.pi * length * (r1 * r1 + r1 * r2 + r2 * r2) / 3))
