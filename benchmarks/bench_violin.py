"""Speed of `sus noise quad --budget` (compute part) with the wires' mass against the massless
wires (`--without violin`), on the same 1000 frequencies from 1 Hz to 5 kHz, in the same run.

Target ratio <= 2 (issue 10). Each run builds a fresh Dynamics, so the wires' dynamic stiffness
(one exact beam per distinct wire, 1000 frequencies, with its loss derivatives) is included.

    python benchmarks/bench_violin.py [--repeats 20]
    python benchmarks/bench_violin.py --baseline DIR   # massless: another checkout's code

The issue's target is "within 2x today's time for the massless model": with ``--baseline DIR``
(a checkout of the code the issue was filed against, e.g. ``git worktree add DIR d7a4366^1``)
the massless budget is timed on that code and the budget with mass on this one, each in its own
fresh process, alternately (so the machine's load hits both alike).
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


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def worker(kind: str, repeats: int) -> None:
    """Time one model's budget in this process (the code on sys.path) and print it as JSON."""
    import sus_cli
    from sus_cli.analysis.noise import thermal_noise
    from sus_cli.analysis.response import Dynamics

    f = np.logspace(0, np.log10(5000), 1000)
    # the baseline's code may predate wires with mass: there, every wire is massless anyway
    model = sus_cli.load_model("quad", **({"without": ("violin",)} if kind == "massless-here" else {}))
    model.equilibrium()

    def job():
        dyn = Dynamics(model)
        thermal_noise(dyn, dyn.output("x3"), f)
    print(json.dumps(median_time(job, repeats)))


def against_baseline(directory: str, repeats: int, rounds: int = 5) -> None:
    """The budget with mass here against the massless budget of the checkout in `directory`."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def run(kind, path):
        env = dict(os.environ, PYTHONPATH=path)
        out = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", kind,
                              "--repeats", str(repeats)], env=env, check=True,
                             capture_output=True, text=True).stdout
        return json.loads(out.splitlines()[-1])

    for _ in range(rounds):
        (t0, m0), (t1, m1) = run("baseline", os.path.abspath(directory)), run("massive", here)
        print(f"massless at {directory}: {t0 * 1e3:6.1f} ms (fastest {m0 * 1e3:6.1f})   "
              f"with mass here {t1 * 1e3:6.1f} ms (fastest {m1 * 1e3:6.1f})   "
              f"ratio of medians {t1 / t0:4.2f}, of fastest {m1 / m0:4.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--baseline", metavar="DIR", help="time the massless budget on this checkout")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        return worker(args.worker, args.repeats)
    if args.baseline:
        return against_baseline(args.baseline, args.repeats)

    import sus_cli
    from sus_cli.analysis.noise import thermal_noise
    from sus_cli.analysis.response import Dynamics

    f = np.logspace(0, np.log10(5000), 1000)
    massive = sus_cli.load_model("quad")
    massless = sus_cli.load_model("quad", without=("violin",))
    for model in (massive, massless):
        model.equilibrium()   # the static part is measured by bench_modes.py

    def run(model):
        def job():
            dyn = Dynamics(model)
            thermal_noise(dyn, dyn.output("x3"), f)
        return job

    rows = []
    for _ in range(3):   # alternate, so that the machine's load hits both alike
        rows.append((median_time(run(massless), args.repeats), median_time(run(massive), args.repeats)))
    for (t0, m0), (t1, m1) in rows:
        print(f"massless {t0 * 1e3:6.1f} ms (fastest {m0 * 1e3:6.1f})   with mass {t1 * 1e3:6.1f} ms "
              f"(fastest {m1 * 1e3:6.1f})   ratio of medians {t1 / t0:4.2f}, of fastest {m1 / m0:4.2f}")


if __name__ == "__main__":
    main()
