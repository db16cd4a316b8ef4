"""Cross-sections of wires, ribbons and blades: area, torsion constant, second moments.

Computed once per section, in SI units (m², m⁴), and used by the wire term (stretch,
torsion, bending) and by the loss models (thermoelastic time constants, surface loss).

* round wire of radius r: A = π r², J = J_p = π r⁴/2, I = π r⁴/4 about any diameter;
* ribbon of width w and thickness t: A = w t, J from Roark's rectangle
  a b³ (1/3 − 0.21 (b/a)(1 − (b/a)⁴/12)) with a ≥ b, J_p = (w t³ + t w³)/12,
  I = w t³/12 about the width axis and t w³/12 about the thickness axis;
* blade: only its thickness matters (thermoelastic and surface loss);
* none: a spring with no geometry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Section:
    """A cross-section; ``kind`` is "round", "ribbon", "blade" or "none"."""

    kind: str
    radius: float = 0.0       # m (round)
    width: float = 0.0        # m (ribbon)
    thickness: float = 0.0    # m (ribbon, blade)

    @staticmethod
    def round(radius: float) -> "Section":
        return Section("round", radius=radius)

    @staticmethod
    def ribbon(width: float, thickness: float) -> "Section":
        return Section("ribbon", width=width, thickness=thickness)

    @property
    def area(self) -> float:
        """A, m²."""
        if self.kind == "round":
            return np.pi * self.radius**2
        return self.width * self.thickness

    @property
    def torsion_constant(self) -> float:
        """J (torsion: G J per unit length), m⁴."""
        if self.kind == "round":
            return np.pi * self.radius**4 / 2
        a, b = max(self.width, self.thickness), min(self.width, self.thickness)
        return a * b**3 * (1 / 3 - 0.21 * (b / a) * (1 - (b / a) ** 4 / 12))  # Roark's rectangle

    @property
    def polar_moment(self) -> float:
        """J_p, the polar second moment (the tension term T J_p/A of the torsion stiffness), m⁴."""
        if self.kind == "round":
            return np.pi * self.radius**4 / 2
        w, t = self.width, self.thickness
        return (w * t**3 + t * w**3) / 12

    @property
    def bending_moments(self) -> tuple[float, float]:
        """(I about the width axis, I about the other principal axis), m⁴."""
        if self.kind == "round":
            i = np.pi * self.radius**4 / 4
            return i, i
        w, t = self.width, self.thickness
        return w * t**3 / 12, t * w**3 / 12
