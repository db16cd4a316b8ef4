"""Speed of `sus noise quad --budget` (compute part) with the wires' mass against the massless
wires (`--without violin`), on the same 1000 frequencies from 1 Hz to 5 kHz, in the same run.

Target ratio <= 2 (issue 10). Each run builds a fresh Dynamics, so the wires' dynamic stiffness
(one exact beam per distinct wire, 1000 frequencies, with its loss derivatives) is included.

    python benchmarks/bench_violin.py [--repeats 20]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()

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
