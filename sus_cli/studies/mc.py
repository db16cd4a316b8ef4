"""``sus mc``: Monte Carlo over build tolerances, modes tracked to the nominal modes.

Sample k draws its values from its own generator, ``default_rng(SeedSequence(seed).spawn(N)[k])``
(:func:`draws`), in the order of the tolerances and, within a tolerance, of the copies it
addresses: the values depend on the seed and k only, never on the executor, the number of
workers or which samples were already done (``--resume``). A per-copy tolerance gives each
copy its own value through :mod:`sus_cli.model.copies`.
"""

from __future__ import annotations

import numpy as np

from ..errors import UsageError
from .executors import Sample
from .runner import execute


def targets(study, variants) -> list[tuple[object, str | None]]:
    """(tolerance, copy or None for a shared value) of every number a sample draws, in order."""
    out = []
    for t in study.tolerances:
        variants.check_parameter(t.parameter)
        if t.scope == "all":
            out.append((t, None))
            continue
        copies = variants.copies_using(t.parameter)
        if t.scope == "each":
            out += [(t, c) for c in copies] if copies else [(t, None)]
        elif t.scope in copies:
            out.append((t, t.scope))
        else:
            raise UsageError(f"--tolerance {t.text}: '{t.scope}' is not a copy that uses {t.parameter} "
                             f"(copies: {', '.join(copies) or 'none'})")
    return out


def column(tolerance, copy) -> str:
    return tolerance.parameter if copy is None else f"{tolerance.parameter}@{copy}"


def draws(study, variants) -> tuple[list[Sample], np.ndarray, list[str]]:
    """The samples of a Monte Carlo study and the value of every drawn number in each."""
    where = targets(study, variants)
    names = [column(t, c) for t, c in where]
    if len(set(names)) < len(names):
        raise UsageError("two tolerances address the same parameter and copy: "
                         + ", ".join(sorted({n for n in names if names.count(n) > 1})))
    nominal = variants.parameters
    seeds = np.random.SeedSequence(study.seed).spawn(study.samples)
    samples, values = [], np.zeros((study.samples, len(where)))
    for k, seed in enumerate(seeds):
        rng = np.random.default_rng(seed)
        overrides, copies = {}, {}
        for j, (t, copy) in enumerate(where):
            v = t.distribution.draw(rng)
            if t.offset:
                v += nominal[t.parameter]
            values[k, j] = v
            if copy is None:
                overrides[t.parameter] = v
            else:
                copies.setdefault(copy, {})[t.parameter] = v
        samples.append(Sample(k, overrides=overrides, copy_overrides=copies))
    return samples, values, names


def run_mc(study, variants, **kwargs):
    samples, values, names = draws(study, variants)
    return execute(study, variants, samples, values, names, reference_of=None, **kwargs)


def broken(result, limits) -> list[tuple[int, str, float]]:
    """(sample, limit, value) of every sample that breaks a limit (a failed sample breaks them all)."""
    out = []
    for lim in limits:
        v = result.output(lim.output)
        for s in range(result.n):
            if not result.ok[s] or lim.broken(float(v[s])):
                out.append((s, lim.text, float(v[s])))
    return out
