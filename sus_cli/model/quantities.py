"""Numbers of a model file: parameter expressions evaluated, checked, and put in internal axes.

Every number in a model file may be an expression of the parameters. :class:`Quantities`
evaluates one at a key path, so an error names the file, line, column and key, and turns
model-frame points, directions, 6-vectors and 6×6 matrices into sus's internal axes
(:mod:`sus_cli.model.conventions`).
"""

from __future__ import annotations

import numpy as np

from .conventions import Convention
from .files import Source
from .parameters import ExpressionError, evaluate

MAX_MAGNITUDE = 1e30   # of any number of a model (SI units: Young's moduli are ~1e11)
MIN_MAGNITUDE = 1e-30  # of any number but zero (loss angles are ~1e-9); squared it underflows to 0


class Quantities:
    """Evaluates and checks the numbers of one model file."""

    def __init__(self, source: Source, params: dict[str, float], convention: Convention):
        self.source = source
        self.params = params
        self.convention = convention
        self.axes = convention.axes

    def error(self, path, message: str):
        return self.source.error(path, message)

    def num(self, value, path) -> float:
        try:
            v = evaluate(value, self.params)
        except ExpressionError as exc:
            raise self.source.error(path, str(exc)) from None
        if abs(v) > MAX_MAGNITUDE:   # no suspension number is this large; squared it overflows the solvers
            raise self.source.error(path, f"number too large (got {v:g}, at most {MAX_MAGNITUDE:g} in size)")
        if v != 0 and abs(v) < MIN_MAGNITUDE:
            raise self.source.error(path, f"number too small (got {v:g}: zero, or at least {MIN_MAGNITUDE:g} in size)")
        return v

    def vec(self, values, path) -> np.ndarray:
        return np.array([self.num(v, path + (i,)) for i, v in enumerate(values)])

    def point(self, values, path) -> np.ndarray:
        """A model-frame point or vector in internal axes."""
        return self.axes @ self.vec(values, path)

    def positive(self, value, path, what) -> float:
        v = self.num(value, path)
        if not v > 0:
            raise self.source.error(path, f"{what} must be positive (got {v:g})")
        return v

    def unit(self, values, path, what) -> np.ndarray:
        """A model-frame direction as a unit vector in internal axes."""
        v = self.point(values, path)
        if np.linalg.norm(v) == 0:
            raise self.source.error(path, f"{what} must not be zero")
        return v / np.linalg.norm(v)

    def _matrix(self, values, path, what) -> np.ndarray:
        """A square matrix (list of rows) or the diagonal matrix of a list, checked symmetric."""
        if values and isinstance(values[0], list):
            mat = np.array([[self.num(v, path + (i, j)) for j, v in enumerate(row)] for i, row in enumerate(values)])
            if not np.allclose(mat, mat.T, rtol=1e-12, atol=0):
                raise self.source.error(path, f"{what} must be symmetric")
            return mat
        return np.diag(self.vec(values, path))

    def six(self, values, path, what) -> np.ndarray:
        """A 6-vector or 6×6 matrix in model order -> a 6×6 matrix in internal slot order."""
        perm = list(self.convention.perm)
        return self._matrix(values, path, f"{what} matrix")[np.ix_(perm, perm)]

    def six_vector(self, values, path) -> np.ndarray:
        return self.vec(values, path)[list(self.convention.perm)]

    def semidefinite(self, values, path, what) -> np.ndarray:
        """A 6×6 (or diagonal) stiffness or damping that must be positive semi-definite."""
        mat = self.six(values, path, what)
        if np.linalg.eigvalsh(mat).min() < -1e-12 * max(1.0, np.abs(mat).max()):
            raise self.source.error(path, f"{what} matrix must be positive semi-definite")
        return mat

    def inertia(self, value, path) -> np.ndarray:
        """A 3×3 inertia tensor (or its diagonal), positive definite, in internal axes (kg·m²)."""
        mat = self._matrix(value, path, "inertia tensor")
        eig = np.linalg.eigvalsh(mat)
        if eig.min() <= 0:
            raise self.source.error(path, "inertia tensor must be positive definite "
                                          f"(eigenvalues {', '.join(f'{e:g}' for e in eig)})")
        return self.axes @ mat @ self.axes.T

    def shape(self, shape, path):
        """A body shape with numbers, in internal axes: {"kind", sizes..., "axis": unit vector}."""
        if shape is None:
            return None
        if shape.box is not None:
            return {"kind": "box", "size": np.abs(self.point(shape.box, path + ("box",)))}
        spec = shape.cylinder if shape.cylinder is not None else shape.cone
        key = "cylinder" if shape.cylinder is not None else "cone"
        axis = self.axes @ np.eye(3)["xyz".index(spec.axis)]
        length = self.positive(spec.length, path + (key, "length"), "length")
        if key == "cylinder":
            r = self.positive(spec.radius, path + (key, "radius"), "radius")
            return {"kind": "cone", "radius1": r, "radius2": r, "length": length, "axis": axis}
        r1 = self.num(spec.radius1, path + (key, "radius1"))
        r2 = self.num(spec.radius2, path + (key, "radius2"))
        return {"kind": "cone", "radius1": r1, "radius2": r2, "length": length, "axis": axis}
