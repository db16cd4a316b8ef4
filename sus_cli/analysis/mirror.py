"""A block of A(f) split by the model's mirror symmetry into an even and an odd block.

A mirrored element (``mirror: y``) has copies named ``top.+y`` and ``top.-y`` (model/mirroring.py).
The reflection y → −y maps each coordinate of one copy onto the same coordinate of the other, and
each coordinate of an unmirrored body onto itself, with the sign the reflection gives its degree of
freedom: −1 for the translation along the mirrored axis and for the rotations about the two
others, +1 for the rest. This signed permutation P (a change of basis with Pᵀ = P⁻¹) commutes
with A(f) when the model is symmetric; then in the basis of sums and differences of the mirrored
pairs (and the unmirrored coordinates of each sign)

    T A Tᵀ = [[A_even, 0], [0, A_odd]]

and a 30 × 30 block becomes a 17 × 17 and a 13 × 13 one (quad-full: 3.8 times fewer flops). The
names only propose P: :meth:`sus_cli.analysis.response.Dynamics.mirror_split` accepts it only if P
commutes with K, M, G, the losses' imaginary part and the wires' mass at seven frequencies, entry by
entry, to the rounding rule the block detection uses (1e4 ulps of the terms' scale), so a model
with a real asymmetry is never split.

Units: those of the matrices; T is dimensionless (entries 1 and ±1/√2).
"""

from __future__ import annotations

import re

import numpy as np

from ..model.conventions import FRAMES

SUFFIX = re.compile(r"\.((?:[+-][a-z])+)$")   # the copies' names: "U.+x-y"


def partner_owner(owner: str, axis: str) -> str:
    """The name of the mirror image of ``owner`` across ``axis`` (itself if not mirrored across it)."""
    match = SUFFIX.search(owner)
    if match is None:
        return owner
    signs = {a: s for s, a in re.findall(r"([+-])([a-z])", match.group(1))}
    if axis not in signs:
        return owner
    signs[axis] = "+" if signs[axis] == "-" else "-"
    return owner[:match.start()] + "." + "".join(s + a for a, s in signs.items())


def mirror_axes(coordinates) -> list[str]:
    """The axes some coordinate's owner is mirrored across (from the copies' names)."""
    axes = set()
    for c in coordinates:
        match = SUFFIX.search(c.owner or "")
        if match:
            axes.update(a for _, a in re.findall(r"([+-])([a-z])", match.group(1)))
    return sorted(axes)


def signed_permutation(coordinates, frame: str, axis: str):
    """(partner, sign) over ``coordinates`` (a list of Coordinate: name, owner, dof): the position of
    each one's mirror image across ``axis`` and its sign, or None if some image is not in the list."""
    where = {(c.owner, c.dof): n for n, c in enumerate(coordinates)}
    partner = np.empty(len(coordinates), dtype=int)
    sign = np.empty(len(coordinates))
    for n, c in enumerate(coordinates):
        image = partner_owner(c.owner or "", axis)
        if (image, c.dof) not in where:
            return None
        partner[n] = where[(image, c.dof)]
        sign[n] = FRAMES[frame].reflection_sign(c.dof, axis)
    return partner, sign


def even_odd_bases(partner: np.ndarray, sign: np.ndarray):
    """(T_even, T_odd): orthonormal rows spanning P v = v and P v = −v, for (P v)[partner[a]] =
    sign[a] v[a]; None if P is not an involution of these coordinates or one side is empty."""
    n = partner.size
    if np.any(partner[partner] != np.arange(n)) or np.any(sign[partner] != sign):
        return None
    even, odd = [], []
    root = 1 / np.sqrt(2)
    for a in range(n):
        b = partner[a]
        if b == a:
            row = np.zeros(n)
            row[a] = 1.0
            (even if sign[a] > 0 else odd).append(row)
        elif a < b:   # e_a ± sign_a e_b: P maps e_a to sign_a e_b and e_b to sign_a e_a
            plus, minus = np.zeros(n), np.zeros(n)
            plus[a], plus[b], minus[a], minus[b] = root, root * sign[a], root, -root * sign[a]
            even.append(plus)
            odd.append(minus)
    if not even or not odd:
        return None
    return np.array(even), np.array(odd)


def commutes(values: np.ndarray, scale: np.ndarray, positions: np.ndarray, size: int,
             partner: np.ndarray, sign: np.ndarray) -> bool:
    """Whether X = P X Pᵀ entry by entry within the rounding ``scale`` (of X and its image), for X
    given by its entries ``values`` (..., P) at the flat ``positions`` of a size × size matrix."""
    dense = np.zeros(values.shape[:-1] + (size * size,), dtype=values.dtype)
    rounding = np.zeros(dense.shape)
    dense[..., positions] = values
    rounding[..., positions] = scale
    a, b = np.divmod(np.arange(size * size), size)
    image = partner[a] * size + partner[b]
    mismatch = np.abs(dense[..., image] * (sign[a] * sign[b]) - dense)
    return bool(np.all(mismatch <= rounding + rounding[..., image]))


def reduced_map(basis: np.ndarray, positions: np.ndarray, size: int):
    """(the flat positions 0 … m² − 1 of the m × m block T A Tᵀ; Z (P, m²) with T A Tᵀ = A[positions] @ Z)
    for T = ``basis`` (m, size): all of T A Tᵀ's entries, so that it needs no scatter before its solve."""
    m = basis.shape[0]
    a, b = np.divmod(positions, size)
    Z = np.einsum("kp,lp->pkl", basis[:, a], basis[:, b]).reshape(positions.size, m * m)
    return np.arange(m * m), Z
