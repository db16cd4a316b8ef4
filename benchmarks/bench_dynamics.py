"""Speed of `sus noise quad --budget` and `sus tf quad --in x00 --out x3` (compute part, massless
wires: `--without violin`) and of the same for quad-full, against pygwinc's suspQuad on the same
1000 frequencies, in the same run.

pygwinc solves two 1-D chains in closed form; sus solves the full 3-D model (the quad: 24 vars +
6 floats, in its independent blocks) with a complex K(f) built from ~60 lossy parts. Each run
builds a fresh Dynamics (φ of every part, loss groups, blocks, mirror checks, support force,
solves), after the equilibrium (bench_modes.py); what does not depend on the frequencies (the
blocks' operators, the mirror split's bases and maps) is kept per linearisation, like the
equilibrium, so the timed runs reuse it. The last lines time the first analysis of a fresh
linearisation, which builds it too (--cold runs of each; 0 to skip). Targets (issue 14): quad ≤ 2,
quad-full ≤ 4. The runs of the four jobs and pygwinc's alternate, so that the machine's load hits
all alike; one BLAS thread (the package's setting).

    python benchmarks/bench_dynamics.py [--repeats 20] [--rounds 3] [--cold 5]
"""

from __future__ import annotations

import argparse
import copy
import os
import statistics
import time

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--cold", type=int, default=5, help="first analyses of fresh linearisations")
    args = parser.parse_args()

    import gwinc
    from gwinc.suspension import suspQuad

    import sus_cli
    from sus_cli.analysis.noise import thermal_noise
    from sus_cli.analysis.response import Dynamics

    f = np.logspace(0, 3, 1000)
    sus = copy.deepcopy(gwinc.load_budget("aLIGO").ifo.Suspension)
    models = {name: sus_cli.load_model(name, without=("violin",)) for name in ("quad", "quad-full")}
    for model in models.values():
        model.equilibrium()  # the static part is measured by bench_modes.py

    def noise(model):
        dyn = Dynamics(model)
        thermal_noise(dyn, dyn.output("x3"), f)

    def tf(model):
        dyn = Dynamics(model)
        dyn.transfer([dyn.input("x00")], [dyn.output("x3")], f)

    jobs = {"pygwinc suspQuad": lambda: suspQuad(f, sus)}
    for name, model in models.items():
        jobs[f"sus noise {name} --budget"] = lambda model=model: noise(model)
        jobs[f"sus tf {name} --in x00 --out x3"] = lambda model=model: tf(model)
    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores, 1000 frequencies, compute part")
    for _ in range(args.rounds):
        times = {name: [] for name in jobs}
        for _ in range(args.repeats):
            for name, job in jobs.items():   # interleaved
                start = time.perf_counter()
                job()
                times[name].append(time.perf_counter() - start)
        base = statistics.median(times["pygwinc suspQuad"])
        fastest = min(times["pygwinc suspQuad"])
        for name, values in times.items():
            print(f"{name:36s} median {statistics.median(values) * 1e3:6.2f} ms (fastest {min(values) * 1e3:6.2f})"
                  f"   ratio of medians {statistics.median(values) / base:4.2f}, of fastest {min(values) / fastest:4.2f}")
        print()

    if args.cold:   # the same jobs on a new equilibrium each time (not timed): its static operators built too
        times = {name: [] for name in jobs if name.startswith("sus")}
        for _ in range(args.cold):
            for name in ("quad", "quad-full"):
                fresh = {job: sus_cli.load_model(name, without=("violin",)) for job in ("noise", "tf")}
                for job, model in fresh.items():
                    model.equilibrium()
                    label = next(label for label in times if label.startswith(f"sus {job} {name} "))
                    start = time.perf_counter()
                    (noise if job == "noise" else tf)(model)
                    times[label].append(time.perf_counter() - start)
        for label, values in times.items():
            print(f"{label + ', first on a new linearisation':58s} median {statistics.median(values) * 1e3:6.2f} ms"
                  f" (fastest {min(values) * 1e3:6.2f})")


if __name__ == "__main__":
    main()
