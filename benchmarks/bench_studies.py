"""Cost of one quad variant, and of a Monte Carlo study on 1 and 2 local workers and a Dask LocalCluster.

Ratios in one run, so machine load hits both sides alike:

* the variant path (``sus_cli.studies.variants``: source read once, equilibrium warm-started,
  modes without Q) against the one-at-a-time path ``load_model("quad", overrides=…).modes()``,
  alternately, on the same parameter values (``m3`` moved by a few grams each time), with the
  variant path's CPU time (``time.process_time``: what other processes' load changes least), its
  time by parts and the evaluations of the potential one variant needs, its CPU time without the
  second-order first step (``Variants(..., second_order=False)``: a gradient-only trial and a chord
  step), and what the nominal's curvature costs once (the first variant's extra time);
* a Monte Carlo study of the quad (modes + two TF points, per-copy d0 tolerances) in this
  process, on 2 local worker processes, and on a LocalCluster with 2 worker processes, the three
  taking turns in ``--rounds`` rounds (a long run's minutes see the machine's speed drift: a
  study run on each executor in turn, minutes apart, measured that drift as much as the workers).

    python benchmarks/bench_studies.py [--variants 40] [--samples 200] [--rounds 5]    # --samples 0: the variants only
    python benchmarks/bench_studies.py --baseline DIR [--variants 40] [--rounds 5]

``--baseline DIR``: issue 11's "≥ 12× faster than today's per-variant cost", side by side: the
one-at-a-time variant (``load_model("quad", overrides=…).modes()``) of the checkout in DIR (the code
of the day the issue was filed: ``git worktree add --detach DIR 2541cb6``) against the variant path
here, each in its own fresh process with one BLAS thread (what "on one core" asks; OpenBLAS's
spinning threads would otherwise count in the baseline's time), taking turns for ``--rounds`` rounds.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np


def counting_evaluations(counts: dict, terms: int):
    """Wrap Potential.evaluate to count the variant path's evaluations by kind (restored by the caller)."""
    from sus_cli.mechanics.potential import Potential

    evaluate = Potential.evaluate

    def counted(self, x, hessian=True):
        kind = "of the replaced terms" if len(self.terms) < terms else "full" if hessian else "gradients only"
        counts[kind] = counts.get(kind, 0) + 1
        return evaluate(self, x, hessian)

    Potential.evaluate = counted
    return evaluate


def per_variant(repeats: int):
    from sus_cli.api import load_model
    from sus_cli.mechanics.potential import Potential
    from sus_cli.studies.variants import Variants, mode_set

    variants = Variants("quad")
    first_order = Variants("quad", second_order=False)   # the same with a chord step instead
    setup = []
    for v in (variants, first_order):   # the first variant of each: the curvature built for the first
        t0 = time.process_time()
        mode_set(v.model({"m3": 39.6 + 0.0005}))
        setup.append(time.process_time() - t0)
    one, fast, cpu, worst = [], [], [], 0.0
    parts = {"compile": [], "equilibrium": [], "modes": []}
    counts: dict = {}
    chord = {"cpu": [], "worst": 0.0, "setup": setup[0] - setup[1]}
    for k in range(repeats):
        m3 = 39.6 + 0.001 * (k + 1)
        t0 = time.perf_counter()
        a = load_model("quad", overrides={"m3": m3}).modes().frequencies
        t1, c1 = time.perf_counter(), time.process_time()
        variant = variants.model({"m3": m3})
        t2 = time.perf_counter()
        variant.equilibrium()
        t3 = time.perf_counter()
        b = mode_set(variant).frequencies
        t4, c4 = time.perf_counter(), time.process_time()
        c = mode_set(first_order.model({"m3": m3})).frequencies
        chord["cpu"].append(time.process_time() - c4)
        cpu.append(c4 - c1)
        one.append(t1 - t0)
        fast.append(t4 - t1)
        for key, dt in zip(parts, (t2 - t1, t3 - t2, t4 - t3)):
            parts[key].append(dt)
        worst = max(worst, float(np.max(np.abs(a - b) / a)))
        chord["worst"] = max(chord["worst"], float(np.max(np.abs(a - c) / a)))
    # the evaluations of one more variant counted (not timed)
    evaluate = counting_evaluations(counts, len(variants.nominal.compiled.terms))
    try:
        variants.model({"m3": 39.6 + 0.001 * repeats / 2}).equilibrium()
    finally:
        Potential.evaluate = evaluate
    return one, fast, cpu, worst, parts, counts, chord


def study_time(executor, samples: int, seed: int = 1):
    from sus_cli.studies.distributions import parse_tolerance
    from sus_cli.studies.mc import run_mc
    from sus_cli.studies.study import Study
    from sus_cli.studies.variants import Variants

    study = Study("mc", "quad", tolerances=(parse_tolerance("d0+=normal(0, 1e-4)"),), samples=samples, seed=seed,
                  what=("modes", "tf:x00:x3@1", "tf:x00:x3@10"))
    variants = Variants("quad")
    t0 = time.perf_counter()
    result = run_mc(study, variants, executor=executor)
    return time.perf_counter() - t0, result


def sample_parts(samples: int) -> dict:
    """CPU time (ms) per Monte Carlo sample of the study above by part, in this process: compile,
    equilibrium, modes, the Dynamics, finding the wires with mass, the outputs (the TF points)."""
    from sus_cli.studies import outputs
    from sus_cli.studies.distributions import parse_tolerance
    from sus_cli.studies.mc import draws
    from sus_cli.studies.study import Study
    from sus_cli.studies.variants import Variants, mode_set

    study = Study("mc", "quad", tolerances=(parse_tolerance("d0+=normal(0, 1e-4)"),), samples=samples, seed=1,
                  what=("modes", "tf:x00:x3@1", "tf:x00:x3@10"))
    variants = Variants("quad")
    _, others = outputs.parse_outputs(study.what)
    parts = dict.fromkeys(("compile", "equilibrium", "modes", "dynamics", "wires", "outputs"), 0.0)
    for sample in draws(study, variants)[0]:
        clock = [time.process_time()]
        model = variants.model(sample.overrides, sample.copy_overrides, as_built=True)
        for step in (model.equilibrium, lambda: mode_set(model), lambda: model.dynamics,
                     lambda: model.dynamics.wires, lambda: outputs.evaluate(model, others)):
            clock.append(time.process_time())
            step()
        clock.append(time.process_time())
        for key, start, stop in zip(parts, clock, clock[1:]):
            parts[key] += 1e3 * (stop - start) / samples
    return parts


def side_by_side_worker(kind: str, repeats: int) -> None:
    """Time ``repeats`` m3 variants in this process with the code on sys.path (wall clock; one
    BLAS thread, set by the caller's environment) and print (median, fastest) in seconds as JSON."""
    if kind == "baseline":
        from sus_cli.api import load_model

        load_model("quad").modes()

        def variant(overrides):
            load_model("quad", overrides=overrides).modes()
    else:
        from sus_cli.studies.variants import Variants, mode_set

        variants = Variants("quad")
        mode_set(variants.model({"m3": 39.6 + 0.0005}))   # the curvature built

        def variant(overrides):
            mode_set(variants.model(overrides))
    times = []
    for k in range(repeats):
        t0 = time.perf_counter()
        variant({"m3": 39.6 + 0.001 * (k + 1)})
        times.append(time.perf_counter() - t0)
    print(json.dumps([statistics.median(times), min(times)]))


def against_baseline(directory: str, repeats: int, rounds: int) -> None:
    """The baseline checkout's one-at-a-time variant against the variant path here, in turns."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def run(kind, path):
        env = dict(os.environ, PYTHONPATH=path, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
        out = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", kind,
                              "--variants", str(repeats)], env=env, check=True, capture_output=True,
                             text=True).stdout
        return json.loads(out.splitlines()[-1])

    ratios = []
    for r in range(rounds):
        (t0, b0), (t1, b1) = run("baseline", os.path.abspath(directory)), run("variant", here)
        ratios.append(t0 / t1)
        print(f"round {r + 1}: one at a time at {directory}: median {1e3 * t0:6.1f} ms (best {1e3 * b0:6.1f}); "
              f"variant path here: median {1e3 * t1:5.2f} ms (best {1e3 * b1:5.2f}); {t0 / t1:5.1f}x")
    print(f"speed-up over the baseline's one-at-a-time variant, ratio of medians: {min(ratios):.1f}-{max(ratios):.1f}x "
          f"(issue 11's target: 12x)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=40)
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=5, help="the executors take turns in this many rounds")
    parser.add_argument("--baseline", metavar="DIR", help="the one-at-a-time variant of this checkout, side by side")
    parser.add_argument("--worker", choices=("baseline", "variant"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        return side_by_side_worker(args.worker, args.variants)
    if args.baseline:
        return against_baseline(args.baseline, args.variants, args.rounds)
    from sus_cli.studies import executors

    one, fast, cpu, worst, parts, counts, chord = per_variant(args.variants)
    print(f"one variant, load_model(...).modes(): median {1e3 * statistics.median(one):.1f} ms, "
          f"best {1e3 * min(one):.1f} ms")
    print(f"one variant, variant path:            median {1e3 * statistics.median(fast):.1f} ms, "
          f"best {1e3 * min(fast):.1f} ms")
    print(f"  the variant path's CPU time (time.process_time): median {1e3 * statistics.median(cpu):.2f} ms, "
          f"best {1e3 * min(cpu):.2f} ms (issue 11's target: 5 ms)")
    print(f"speed-up (medians): {statistics.median(one) / statistics.median(fast):.2f}x; "
          f"largest relative frequency difference {worst:.1e}")
    print("  the variant path by parts (medians): "
          + ", ".join(f"{key} {1e3 * statistics.median(ts):.1f} ms" for key, ts in parts.items()))
    print("  evaluations of the potential in one variant's equilibrium: "
          + ", ".join(f"{n} {kind}" for kind, n in counts.items()))
    print(f"  without the second-order first step (Variants(second_order=False)), CPU time: median "
          f"{1e3 * statistics.median(chord['cpu']):.2f} ms, best {1e3 * min(chord['cpu']):.2f} ms; "
          f"largest relative frequency difference {chord['worst']:.1e}")
    print(f"  the nominal's curvature, built once (the first variant's extra CPU time): {1e3 * chord['setup']:.0f} ms")
    if args.samples <= 0:
        return

    try:
        from distributed import LocalCluster
    except ImportError:
        LocalCluster = None
        print("  (dask.distributed not installed: no LocalCluster figure)")
    # The three executors take turns, round by round (a study of samples/rounds samples each, its
    # own seed per round), so that a drift of the machine's speed over the minutes of a long run
    # hits all three alike; the results of each round must be identical whatever the executor.
    rounds = max(1, min(args.rounds, args.samples))
    sizes = [args.samples // rounds + (r < args.samples % rounds) for r in range(rounds)]
    totals = {"in-process": 0.0, "2 local workers": 0.0, "LocalCluster, 2 worker processes": 0.0}
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") \
        if LocalCluster else None
    try:
        for r, size in enumerate(sizes):
            serial, ref = study_time(executors.InProcess(), size, seed=1 + r)
            totals["in-process"] += serial
            local, res = study_time(executors.LocalProcesses(2), size, seed=1 + r)
            assert np.array_equal(ref.frequencies, res.frequencies, equal_nan=True)
            totals["2 local workers"] += local
            line = f"  round {r + 1}/{rounds}, {size} samples: in-process {serial:.1f} s, 2 local workers {local:.1f} s"
            if cluster is not None:
                dask, res = study_time(executors.DaskCluster(cluster.scheduler_address), size, seed=1 + r)
                assert np.array_equal(ref.frequencies, res.frequencies, equal_nan=True)
                totals["LocalCluster, 2 worker processes"] += dask
                line += f", LocalCluster {dask:.1f} s"
            print(line + " (identical results)")
    finally:
        if cluster is not None:
            cluster.close()
    serial = totals["in-process"]
    print(f"Monte Carlo, {args.samples} samples (modes + 2 TF points) in {rounds} rounds, in-process: {serial:.1f} s "
          f"({1e3 * serial / args.samples:.1f} ms per sample)")
    for label, total in list(totals.items())[1:]:
        if total:
            print(f"  {label}: {total:.1f} s, speed-up {serial / total:.2f}x (identical results)")
    parts = sample_parts(min(args.samples, 100))
    print(f"  CPU per sample by part ({min(args.samples, 100)} samples): {sum(parts.values()):.1f} ms = "
          + ", ".join(f"{key} {ms:.1f}" for key, ms in parts.items()))


if __name__ == "__main__":
    main()
