"""Mode tracking by shape: which mode of one variant is which mode of another.

Frequencies alone mix modes up where they cross or veer; shapes do not. The modal
assurance criterion between shapes a and b, weighted by the mass matrix M (so that metres
and radians are compared by the kinetic energy they carry),

    MAC(a, b) = (aᵀ M b)² / ((aᵀ M a)(bᵀ M b)),

is 1 for the same shape and 0 for M-orthogonal ones. Modes are paired one to one so that
the sum of the MACs is largest (the assignment problem, solved exactly by
``scipy.optimize.linear_sum_assignment``). A sweep tracks each point against its neighbour
on the grid, so identities carry through a crossing; Monte Carlo samples are tracked against
the nominal modes.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment


def mac(reference: np.ndarray, shapes: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """MAC matrix (reference modes × modes) of two sets of shapes (columns) under ``mass``."""
    cross = reference.T @ mass @ shapes
    ra = np.einsum("im,ij,jm->m", reference, mass, reference)
    sb = np.einsum("im,ij,jm->m", shapes, mass, shapes)
    return cross ** 2 / np.outer(ra, sb)


def match(reference: np.ndarray, shapes: np.ndarray, mass: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(order, mac): ``shapes[:, order[k]]`` is the mode that continues reference mode k, with
    MAC ``mac[k]`` between them."""
    m = mac(reference, shapes, mass)
    rows, cols = linear_sum_assignment(-m)
    order = np.empty(m.shape[0], dtype=int)
    order[rows] = cols
    return order, m[rows, cols][np.argsort(rows)]


def dominant_dof(shape: np.ndarray, names: list[str]) -> str:
    """The DOF (x, y, z, yaw, pitch, roll) that carries most of a shape, from its largest entry."""
    name = names[int(np.argmax(np.abs(shape)))]
    for dof in ("pitch", "roll", "yaw", "x", "y", "z"):
        if name.startswith(dof):
            return dof
    return name


def predecessor(index: tuple[int, ...]) -> tuple[int, ...] | None:
    """The grid neighbour a point is tracked from: one step back along the last axis that is
    not at its start, so rows of a 2-D grid start from the previous row's start."""
    for axis in range(len(index) - 1, -1, -1):
        if index[axis] > 0:
            prev = list(index)
            prev[axis] -= 1
            for later in range(axis + 1, len(index)):
                prev[later] = 0
            return tuple(prev)
    return None
