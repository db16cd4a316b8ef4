"""The two frames a model can be written in, and how their names map to sus's internal axes.

Internally sus uses LIGO's axes (x longitudinal along the beam, y transverse, z up) and
the angle slots yaw (about z), pitch (about y), roll (about x), with
R = Rz(yaw)·Ry(pitch)·Rx(roll). A model may instead be written in the Virgo/KAGRA frame
of T. Sekiguchi's SUMCON ("Suspension Model Usage Notes"): x transverse, y vertical,
z longitudinal, with R = Rz(roll)·Ry(yaw)·Rx(pitch) in its own axes. Coordinates,
shapes, tables and plot axes always use the names of the model's own frame (lower case,
as the coordinates are named: ``x3``, ``pitch3``); this module is the only place that
knows both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mechanics.kinematics import ORDER_LIGO, ORDER_VIRGO

ANGLES = ("yaw", "pitch", "roll")


@dataclass(frozen=True)
class Convention:
    """One frame: DOF names in coordinate order and their mapping to the internal slots."""

    name: str
    dofs: tuple            # model-frame DOF names, in the order of a body's coordinates
    perm: tuple            # for each internal slot (x, y, z, yaw, pitch, roll): the model DOF index feeding it
    axes: np.ndarray       # internal vector = axes @ model vector
    order: tuple           # rotation order (mechanics.kinematics)
    angle_axis: dict       # angle DOF name -> the model axis it rotates about

    @property
    def axis_names(self) -> tuple[str, str, str]:
        """Model-frame names of the internal x, y, z axes (for plot axes and body-fixed rotations)."""
        return tuple(self.dofs[self.perm[k]] for k in range(3))

    @property
    def vertical(self) -> str:
        """The model-frame name of the vertical axis."""
        return self.axis_names[2]

    def slot(self, dof: str) -> int:
        """Internal slot (0..5) of a model-frame DOF name."""
        return self.perm.index(self.dofs.index(dof))

    def reflection_sign(self, dof: str, axis: str) -> int:
        """The sign a DOF's coordinate takes under the reflection axis → −axis: −1 for the
        translation along the axis, +1 for the other two; a rotation about the reflected axis
        keeps its sign, the other two flip (angles are axial vectors)."""
        if dof in self.angle_axis:
            return 1 if self.angle_axis[dof] == axis else -1
        return -1 if dof == axis else 1


FRAMES = {
    "ligo": Convention("ligo", ("x", "y", "z", "yaw", "pitch", "roll"), (0, 1, 2, 3, 4, 5), np.eye(3),
                       ORDER_LIGO, {"yaw": "z", "pitch": "y", "roll": "x"}),
    # Virgo/KAGRA: x transverse, y vertical, z longitudinal; internal x = z, y = x, z = y
    "virgo": Convention("virgo", ("x", "y", "z", "pitch", "yaw", "roll"), (2, 0, 1, 4, 3, 5),
                        np.array([[0.0, 0, 1], [1, 0, 0], [0, 1, 0]]), ORDER_VIRGO,
                        {"pitch": "x", "yaw": "y", "roll": "z"}),
}
