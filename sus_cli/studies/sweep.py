"""``sus sweep``: a grid over one or more parameters, modes tracked from grid neighbour to neighbour.

Every point is an independent variant (:mod:`.variants`); points run in any order on any
executor, and the modes of each point are then matched to those of its grid neighbour
(:func:`.tracking.predecessor`) by MAC, so that mode k keeps its identity through crossings
and veerings. Mode k is the k-th lowest at the first point of the grid.
"""

from __future__ import annotations

import itertools

import numpy as np

from .executors import Sample
from .runner import execute
from .tracking import predecessor


def grid(study):
    """(index tuples in C order, parameter values per point)."""
    axes = [v.values() for v in study.vary]
    shape = tuple(a.size for a in axes)
    indices = list(itertools.product(*(range(n) for n in shape)))
    values = np.array([[axes[d][i[d]] for d in range(len(axes))] for i in indices], dtype=float)
    return indices, values


def run_sweep(study, variants, **kwargs):
    indices, values = grid(study)
    names = [v.name for v in study.vary]
    samples = [Sample(k, overrides=dict(zip(names, map(float, row)))) for k, row in enumerate(values)]
    position = {idx: k for k, idx in enumerate(indices)}

    def reference_of(k):
        prev = predecessor(indices[k])
        return None if prev is None else position[prev]

    return execute(study, variants, samples, values, names, reference_of=reference_of, **kwargs)
