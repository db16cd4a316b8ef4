"""Cost of one evaluation of the batched potential (``mechanics/potential.py``) against the same
module at an earlier commit, in one process: the full evaluation (energy, gradient, Hessian), the
gradient-only one (``evaluate(x, False)``), building a ``Potential`` for a variant (its layout
kept), a variant's first evaluation by difference (``Difference`` of the lowest stage's wires,
and of the test mass's weight) and every wire's bending parts (the linearisation's rounding scale).

The baseline is read from git (``git show COMMIT:sus_cli/mechanics/potential.py``) and loaded as
a module of its own beside the current one, so both evaluate the same term objects; the two
alternate repeat by repeat, so machine load hits them alike. Medians and best of ``--repeats``;
the ratios (new / baseline, medians) are the figures to read. It also prints the largest
difference between the two of energy, gradient and Hessian, relative to the largest entry.

    python benchmarks/bench_potential.py [--model quad] [--repeats 400] [--baseline COMMIT]
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
# main before the faster evaluation (the commit this benchmark was written against)
BASELINE = "93e12fba2f094a24eaa01370128e7af491d8c5db"
# the functions of other modules the potential calls that changed with it: the baseline calls
# their versions at the baseline commit (the classes, which it must share, are the current ones)
BASELINE_FUNCTIONS = {"kinematics": ("rotation_derivatives_batch",)}


def baseline_module(commit: str, name: str):
    """The module ``sus_cli.mechanics.<name>`` as it was at ``commit``, under a name of its own,
    importing the current package's other modules."""
    shown = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:sus_cli/mechanics/{name}.py"],
                           capture_output=True, text=True)
    if shown.returncode:
        raise SystemExit(f"bench_potential.py: sus_cli/mechanics/{name}.py at {commit[:10]} is not in this "
                         f"repository (a shallow clone?): give another with --baseline COMMIT")
    source = shown.stdout
    spec = importlib.util.spec_from_loader(f"sus_cli.mechanics._baseline_{name}", loader=None)
    module = importlib.util.module_from_spec(spec)
    module.__package__ = "sus_cli.mechanics"
    sys.modules[spec.name] = module
    exec(compile(source, f"{commit[:10]}:sus_cli/mechanics/{name}.py", "exec"), module.__dict__)
    return module


def baseline_potential(commit: str):
    """The potential module as it was at ``commit``, calling the functions of BASELINE_FUNCTIONS as
    they were then."""
    potential = baseline_module(commit, "potential")
    for name, functions in BASELINE_FUNCTIONS.items():
        module = baseline_module(commit, name)
        for function in functions:
            setattr(potential, function, getattr(module, function))
    return potential


def largest_differences(a, b) -> tuple[float, float, float]:
    """|Δ energy| / |energy|, max |Δ gradient| / max |gradient|, max |Δ Hessian| / max |Hessian|."""
    def rel(u, v):
        scale = np.max(np.abs(v))
        return float(np.max(np.abs(u - v)) / scale) if scale else float(np.max(np.abs(u - v)))
    return rel(np.asarray(a.energy), np.asarray(b.energy)), rel(a.grad, b.grad), rel(a.hess, b.hess)


def fibre_variant(terms):
    """The positions of the wires of the lowest stage (the fibres) and copies of them 1 % shorter."""
    from sus_cli.mechanics.wire import Wire

    wires = [k for k, t in enumerate(terms) if type(t) is Wire]
    lowest = max(terms[k].frame2.deps for k in wires)
    changed = [k for k in wires if terms[k].frame2.deps == lowest]
    variant = list(terms)
    for k in changed:
        variant[k] = copy.copy(terms[k])
        variant[k].unstretched_length *= 0.99
    return variant, changed


def weight_variant(terms):
    """The position of the last weight (the test mass's) and a copy of it 1 g heavier per 40 kg."""
    from sus_cli.mechanics.elements import Gravity

    k = [k for k, t in enumerate(terms) if type(t) is Gravity][-1]
    variant = list(terms)
    variant[k] = copy.copy(terms[k])
    variant[k].mass *= 1.000025
    return variant, [k]


def all_bending(evaluation):
    """Every wire's bending parts at its static tension (what the linearisation's rounding scale reads)."""
    batch, state = evaluation.potential.wires, evaluation.wire_state
    return batch.bending(range(len(batch.wires)), state, evaluation.poses, state["tension"])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="quad")
    parser.add_argument("--repeats", type=int, default=400)
    parser.add_argument("--baseline", default=BASELINE)
    args = parser.parse_args()
    from sus_cli.api import load_model
    from sus_cli.mechanics import potential as current

    old = baseline_potential(args.baseline)
    model = load_model(args.model)
    eq = model.equilibrium()
    x, terms, order = eq.x, eq.terms, model.compiled.order
    n = x.shape[0]
    variant, changed = fibre_variant(terms)
    heavier, weight = weight_variant(terms)
    modules = {"new": current, "baseline": old}
    potentials = {k: m.Potential(terms, n, order) for k, m in modules.items()}
    references = {k: p.evaluate(x) for k, p in potentials.items()}
    e, g, h = largest_differences(references["new"], references["baseline"])
    bending = max(float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
                  for x_parts, y_parts in zip(all_bending(references["new"]), all_bending(references["baseline"]))
                  for (_, a), (_, b) in zip(x_parts, y_parts))
    print(f"{args.model}: {len(terms)} terms, {n} coordinates; new against baseline {args.baseline[:10]}: "
          f"energy {e:.1e}, gradient {g:.1e}, Hessian {h:.1e}, bending parts {bending:.1e} (relative to the "
          f"largest entry)")
    runs = {
        "evaluate": lambda k: potentials[k].evaluate(x),
        "evaluate, no Hessian": lambda k: potentials[k].evaluate(x, False),
        "Potential(...) of a variant": lambda k: modules[k].Potential(variant, n, order),
        f"Difference, {len(changed)} lowest wires": lambda k: modules[k].Difference(references[k], variant, changed),
        "Difference, 1 weight": lambda k: modules[k].Difference(references[k], heavier, weight),
        "bending parts, all wires": lambda k: all_bending(references[k]),
    }
    times = {(name, k): [] for name in runs for k in modules}
    for repeat in range(args.repeats):
        for name, fn in runs.items():
            for k in (list(modules) if repeat % 2 else list(modules)[::-1]):   # either goes first by turns
                t0 = time.perf_counter()
                fn(k)
                times[name, k].append(time.perf_counter() - t0)
    for name in runs:
        new, base = times[name, "new"], times[name, "baseline"]
        print(f"{name:28s} new {1e3 * statistics.median(new):6.3f} ms (best {1e3 * min(new):6.3f}), "
              f"baseline {1e3 * statistics.median(base):6.3f} ms (best {1e3 * min(base):6.3f}): "
              f"{statistics.median(new) / statistics.median(base):5.2f}x")


if __name__ == "__main__":
    main()
