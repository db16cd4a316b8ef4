"""Second-order forward-mode automatic differentiation ("jets").

A :class:`Jet` carries an array value together with its exact gradient and
Hessian with respect to ``n`` local variables::

    val  : shape S
    grad : shape S + (n,)
    hess : shape S + (n, n)

Energy terms are written once as ordinary array expressions of jets, and their
first and second derivatives come out exact to rounding error. This matters: yaw stiffnesses are ~1e-3 N·m/rad while the total
potential is ~1e3 J, so finite differences of the potential are useless, while
finite differences of an exact gradient make a good *test* of the Hessian.

Only the handful of operations the energy terms need are implemented.
"""

from __future__ import annotations

import numpy as np


def numbers(value) -> np.ndarray:
    """``value`` as a float array, or a complex one if it is complex: the complex-step derivative
    (:mod:`sus_cli.mechanics.complex_step`) carries p + i h through the terms, and a cast to float
    would drop the derivative."""
    value = np.asarray(value)
    return value if value.dtype == complex else value.astype(float, copy=False)


def scalar(value):
    """A one-element value as a float, or under a complex step as a numpy complex (whose order
    comparisons, unlike Python's complex, work: lexicographic, i.e. by the real part here)."""
    value = np.asarray(value)
    return value.reshape(()).astype(complex)[()] if value.dtype.kind == "c" else float(value.reshape(()))


class Jet:
    """An array value with its exact gradient and Hessian in ``n`` variables."""

    __slots__ = ("val", "grad", "hess")
    __array_priority__ = 100  # make ``ndarray * Jet`` defer to Jet.__rmul__

    def __init__(self, val, grad, hess):
        self.val = val
        self.grad = grad
        self.hess = hess

    # -- construction -----------------------------------------------------------------
    @staticmethod
    def variables(values) -> "Jet":
        """Independent variables: a 1-D jet whose i-th entry is variable i."""
        values = numbers(values)
        n = values.shape[0]
        return Jet(values.copy(), np.eye(n), np.zeros((n, n, n)))

    @staticmethod
    def constant(value, n: int) -> "Jet":
        value = numbers(value)
        return Jet(value, np.zeros(value.shape + (n,)), np.zeros(value.shape + (n, n)))

    @property
    def n(self) -> int:
        return self.grad.shape[-1]

    @property
    def shape(self):
        return self.val.shape

    def __repr__(self) -> str:
        return f"Jet(val={self.val!r}, n={self.n})"

    # -- helpers -----------------------------------------------------------------------
    def _lift(self, other) -> "Jet":
        return other if isinstance(other, Jet) else Jet.constant(other, self.n)

    def __getitem__(self, index) -> "Jet":
        return Jet(self.val[index], self.grad[index], self.hess[index])

    @property
    def T(self) -> "Jet":
        """Transpose of a 2-D jet."""
        return Jet(self.val.T, self.grad.transpose(1, 0, 2), self.hess.transpose(1, 0, 2, 3))

    def sum(self, axis=None) -> "Jet":
        if axis is None:
            axes = tuple(range(self.val.ndim))
        else:
            axes = (axis,) if isinstance(axis, int) else tuple(axis)
            axes = tuple(a % self.val.ndim for a in axes)
        return Jet(self.val.sum(axis=axes), self.grad.sum(axis=axes), self.hess.sum(axis=axes))

    # -- arithmetic --------------------------------------------------------------------
    def __neg__(self) -> "Jet":
        return Jet(-self.val, -self.grad, -self.hess)

    def __add__(self, other) -> "Jet":
        if isinstance(other, Jet):
            return Jet(self.val + other.val, self.grad + other.grad, self.hess + other.hess)
        other = numbers(other)
        val = self.val + other
        return Jet(val, np.broadcast_to(self.grad, val.shape + (self.n,)),
                   np.broadcast_to(self.hess, val.shape + (self.n, self.n)))

    __radd__ = __add__

    def __sub__(self, other) -> "Jet":
        return self + (-other)

    def __rsub__(self, other) -> "Jet":
        return (-self) + other

    def __mul__(self, other) -> "Jet":
        if not isinstance(other, Jet):
            c = numbers(other)
            return Jet(self.val * c, self.grad * c[..., None], self.hess * c[..., None, None])
        a, b = self, other
        av, bv = a.val[..., None], b.val[..., None]
        grad = av * b.grad + bv * a.grad
        outer = a.grad[..., :, None] * b.grad[..., None, :]
        hess = av[..., None] * b.hess + bv[..., None] * a.hess + outer + np.swapaxes(outer, -1, -2)
        return Jet(a.val * b.val, grad, hess)

    __rmul__ = __mul__

    def __truediv__(self, other) -> "Jet":
        if not isinstance(other, Jet):
            return self * (1.0 / numbers(other))
        return self * other.reciprocal()

    def __rtruediv__(self, other) -> "Jet":
        return self.reciprocal() * other

    def __pow__(self, p) -> "Jet":
        if isinstance(p, Jet):
            return exp(log(self) * p)
        p = float(p)
        if p == 2.0:
            return self * self
        v = self.val
        return self._chain(v ** p, p * v ** (p - 1), p * (p - 1) * v ** (p - 2))

    def __rpow__(self, base) -> "Jet":
        return exp(self * np.log(base))

    def reciprocal(self) -> "Jet":
        v = self.val
        return self._chain(1.0 / v, -1.0 / v**2, 2.0 / v**3)

    def _chain(self, f, df, d2f) -> "Jet":
        """Apply an elementwise function with value f, first and second derivative."""
        g = self.grad
        grad = df[..., None] * g
        hess = df[..., None, None] * self.hess + d2f[..., None, None] * (g[..., :, None] * g[..., None, :])
        return Jet(f, grad, hess)

    # -- linear algebra ----------------------------------------------------------------
    def __matmul__(self, other) -> "Jet":
        return matmul(self, other)

    def __rmatmul__(self, other) -> "Jet":
        return matmul(other, self)


# -- elementwise functions ---------------------------------------------------------------
def sqrt(x):
    if not isinstance(x, Jet):
        return np.sqrt(x)
    s = np.sqrt(x.val)
    return x._chain(s, 0.5 / s, -0.25 / (s * x.val))


def sin(x):
    if not isinstance(x, Jet):
        return np.sin(x)
    s, c = np.sin(x.val), np.cos(x.val)
    return x._chain(s, c, -s)


def cos(x):
    if not isinstance(x, Jet):
        return np.cos(x)
    s, c = np.sin(x.val), np.cos(x.val)
    return x._chain(c, -s, -c)


def tan(x):
    if not isinstance(x, Jet):
        return np.tan(x)
    t = np.tan(x.val)
    sec2 = 1.0 + t * t
    return x._chain(t, sec2, 2.0 * t * sec2)


def exp(x):
    if not isinstance(x, Jet):
        return np.exp(x)
    e = np.exp(x.val)
    return x._chain(e, e, e)


def log(x):
    if not isinstance(x, Jet):
        return np.log(x)
    v = x.val
    return x._chain(np.log(v), 1.0 / v, -1.0 / v**2)


def arcsin(x):
    if not isinstance(x, Jet):
        return np.arcsin(x)
    v = x.val
    r = 1.0 - v * v
    return x._chain(np.arcsin(v), 1.0 / np.sqrt(r), v / r**1.5)


def arctan2(y, x):
    """Two-argument arctangent of jets (or a jet and a constant)."""
    if not isinstance(y, Jet) and not isinstance(x, Jet):
        return complex_arctan2(y, x)
    y = y if isinstance(y, Jet) else x._lift(y)
    x = x if isinstance(x, Jet) else y._lift(x)
    yv, xv = y.val, x.val
    r2 = xv * xv + yv * yv
    t_y, t_x = xv / r2, -yv / r2
    t_yy, t_xx, t_xy = -2 * xv * yv / r2**2, 2 * xv * yv / r2**2, (yv * yv - xv * xv) / r2**2
    gy, gx = y.grad, x.grad
    grad = t_y[..., None] * gy + t_x[..., None] * gx

    def outer(a, b):
        return a[..., :, None] * b[..., None, :]

    hess = (t_y[..., None, None] * y.hess + t_x[..., None, None] * x.hess
            + t_yy[..., None, None] * outer(gy, gy) + t_xx[..., None, None] * outer(gx, gx)
            + t_xy[..., None, None] * (outer(gx, gy) + outer(gy, gx)))
    return Jet(complex_arctan2(yv, xv), grad, hess)


def complex_arctan2(y, x):
    """np.arctan2, and under a complex step (y, x = a + i h a') its first-order extension
    arctan2(Re y, Re x) + i (Re x Im y − Re y Im x)/|Re|²: np.arctan2 takes no complex numbers."""
    if not (np.iscomplexobj(y) or np.iscomplexobj(x)):
        return np.arctan2(y, x)
    yr, xr = np.real(y), np.real(x)
    return np.arctan2(yr, xr) + 1j * (xr * np.imag(y) - yr * np.imag(x)) / (xr * xr + yr * yr)


def matmul(a, b) -> Jet:
    """Matrix product where either factor may be a jet (1-D or 2-D operands)."""
    if isinstance(a, Jet) and isinstance(b, Jet):
        av, bv = a.val, b.val
        if av.ndim == 2 and bv.ndim == 2:
            val = av @ bv
            grad = np.einsum("ijn,jk->ikn", a.grad, bv) + np.einsum("ij,jkn->ikn", av, b.grad)
            cross = np.einsum("ijn,jkm->iknm", a.grad, b.grad)
            hess = (np.einsum("ijnm,jk->iknm", a.hess, bv) + np.einsum("ij,jknm->iknm", av, b.hess)
                    + cross + cross.transpose(0, 1, 3, 2))
            return Jet(val, grad, hess)
        if av.ndim == 2 and bv.ndim == 1:
            val = av @ bv
            grad = np.einsum("ijn,j->in", a.grad, bv) + np.einsum("ij,jn->in", av, b.grad)
            cross = np.einsum("ijn,jm->inm", a.grad, b.grad)
            hess = (np.einsum("ijnm,j->inm", a.hess, bv) + np.einsum("ij,jnm->inm", av, b.hess)
                    + cross + cross.transpose(0, 2, 1))
            return Jet(val, grad, hess)
        if av.ndim == 1 and bv.ndim == 1:
            return (a * b).sum()
        if av.ndim == 1 and bv.ndim == 2:
            return matmul(b.T, a)
        raise ValueError("matmul supports 1-D and 2-D jets")
    if isinstance(a, Jet):
        b = numbers(b)
        if a.val.ndim == 2:
            if b.ndim == 2:
                return Jet(a.val @ b, np.einsum("ijn,jk->ikn", a.grad, b), np.einsum("ijnm,jk->iknm", a.hess, b))
            return Jet(a.val @ b, np.einsum("ijn,j->in", a.grad, b), np.einsum("ijnm,j->inm", a.hess, b))
        if b.ndim == 1:
            return Jet(a.val @ b, np.einsum("in,i->n", a.grad, b), np.einsum("inm,i->nm", a.hess, b))
        return Jet(a.val @ b, np.einsum("in,ik->kn", a.grad, b), np.einsum("inm,ik->knm", a.hess, b))
    # constant @ jet
    a = numbers(a)
    if b.val.ndim == 2:
        return Jet(a @ b.val, np.einsum("ij,jkn->ikn", a, b.grad), np.einsum("ij,jknm->iknm", a, b.hess))
    if a.ndim == 2:
        return Jet(a @ b.val, np.einsum("ij,jn->in", a, b.grad), np.einsum("ij,jnm->inm", a, b.hess))
    return Jet(a @ b.val, np.einsum("i,in->n", a, b.grad), np.einsum("i,inm->nm", a, b.hess))


def stack(items, n: int) -> Jet:
    """Stack scalars (jets or numbers) into a 1-D jet."""
    items = [it if isinstance(it, Jet) else Jet.constant(it, n) for it in items]
    return Jet(np.stack([it.val for it in items]), np.stack([it.grad for it in items]),
               np.stack([it.hess for it in items]))


def cross(a: Jet, b: Jet) -> Jet:
    """Cross product of two 3-vector jets."""
    n = a.n
    return stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]], n)


# -- closed forms of the few compound quantities the energy terms need -------------------
# Each gives the same exact derivatives as the composed jet operations above, in a handful of
# array operations instead of dozens (the energy terms are evaluated thousands of times).

def norm(d: Jet) -> Jet:
    """|d| of a 3-vector jet: ∇l = u·∇d, ∇²l = u·∇²d + (∇dᵀ∇d − ∇l ∇lᵀ)/l, u = d/l."""
    length = scalar(np.sqrt(d.val @ d.val))
    u = d.val / length
    grad = u @ d.grad
    hess = _contract(u, d.hess) + (d.grad.T @ d.grad - np.outer(grad, grad)) / length
    return Jet(np.asarray(length), grad, hess)


def _contract(vec: np.ndarray, hess: np.ndarray) -> np.ndarray:
    """Σ_i vec_i hess_i of a stack of Hessians (k, n, n), as one matrix product."""
    n = hess.shape[-1]
    return (vec @ hess.reshape(vec.shape[0], n * n)).reshape(n, n)


_VEE_ROWS, _VEE_COLS = np.array([2, 0, 1]), np.array([1, 2, 0])


def twist_vector(r2: Jet, r1: Jet) -> Jet:
    """½ vee(Q − Qᵀ), Q = R2 R1ᵀ, of two 3×3 rotation jets (a 3-vector jet): the small-angle
    rotation vector of frame 2 relative to frame 1 (exactly (Q21 − Q12, Q02 − Q20, Q10 − Q01)/2)."""
    q = r2.val @ r1.val.T
    qg = np.einsum("ikn,jk->ijn", r2.grad, r1.val) + np.einsum("ik,jkn->ijn", r2.val, r1.grad)
    cross = np.einsum("ikn,jkm->ijnm", r2.grad, r1.grad)
    qh = (np.einsum("iknm,jk->ijnm", r2.hess, r1.val) + np.einsum("ik,jknm->ijnm", r2.val, r1.hess)
          + cross + cross.transpose(0, 1, 3, 2))
    a, b = _VEE_ROWS, _VEE_COLS
    return Jet(0.5 * (q[a, b] - q[b, a]), 0.5 * (qg[a, b] - qg[b, a]), 0.5 * (qh[a, b] - qh[b, a]))


def dot(a: Jet, b: Jet) -> Jet:
    """a·b of two vector jets (1-D, same length)."""
    grad = a.val @ b.grad + b.val @ a.grad
    cross = a.grad.T @ b.grad
    hess = _contract(a.val, b.hess) + _contract(b.val, a.hess) + cross + cross.T
    return Jet(np.asarray(a.val @ b.val), grad, hess)


def quotient(a: Jet, b: Jet) -> Jet:
    """a/b of two scalar jets: ∇(a/b) = (∇a − r ∇b)/b, ∇²(a/b) = (∇²a − r ∇²b − ∇r ∇bᵀ − ∇b ∇rᵀ)/b."""
    bv = scalar(b.val)
    r = scalar(a.val) / bv
    grad = (a.grad - r * b.grad) / bv
    outer = np.outer(grad, b.grad)
    hess = (a.hess - r * b.hess - outer - outer.T) / bv
    return Jet(np.asarray(r), grad, hess)


def quadratic(delta: Jet, stiffness: np.ndarray, load: np.ndarray) -> Jet:
    """½ Δᵀ K Δ − fᵀ Δ of a vector jet Δ: ∇ = (K_s Δ − f)·∇Δ, ∇² = ∇Δᵀ K_s ∇Δ + (K_s Δ − f)·∇²Δ,
    K_s = (K + Kᵀ)/2 (the energy sees only the symmetric part)."""
    ks = 0.5 * (stiffness + stiffness.T)
    force = ks @ delta.val - load
    val = 0.5 * scalar(delta.val @ (stiffness @ delta.val)) - scalar(load @ delta.val)
    grad = force @ delta.grad
    hess = delta.grad.T @ ks @ delta.grad + _contract(force, delta.hess)
    return Jet(np.asarray(val), grad, hess)
