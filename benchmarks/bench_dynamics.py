"""Speed of `sus noise quad --budget` and `sus tf quad --in x00 --out x3` (compute part)
against pygwinc's suspQuad on the same 1000 frequencies, in the same run.

pygwinc solves two 1-D chains in closed form; sus solves the full 3-D model (24 vars +
6 floats) with a complex K(f) built from ~50 lossy parts. Target ratio <= 10.

    python benchmarks/bench_dynamics.py [--repeats 20]
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import numpy as np


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()

    import gwinc
    from gwinc.suspension import suspQuad

    import sus_cli
    from sus_cli.analysis.noise import thermal_noise
    from sus_cli.analysis.response import Dynamics

    f = np.logspace(0, 3, 1000)
    sus = copy.deepcopy(gwinc.load_budget("aLIGO").ifo.Suspension)
    model = sus_cli.load_model("quad")
    model.equilibrium()  # the static part is measured by bench_modes.py

    def ours_noise():
        dyn = Dynamics(model)
        thermal_noise(dyn, dyn.output("x3"), f)

    def ours_tf():
        dyn = Dynamics(model)
        dyn.transfer([dyn.input("x00")], [dyn.output("x3")], f)

    def theirs():
        suspQuad(f, sus)

    t_gwinc = best_of(theirs, args.repeats)
    t_noise = best_of(ours_noise, args.repeats)
    t_tf = best_of(ours_tf, args.repeats)
    print(f"pygwinc suspQuad, 1000 frequencies:      {t_gwinc * 1e3:7.1f} ms")
    print(f"sus noise quad --budget (compute part):  {t_noise * 1e3:7.1f} ms   ratio {t_noise / t_gwinc:.1f}")
    print(f"sus tf quad --in x00 --out x3 (compute): {t_tf * 1e3:7.1f} ms   ratio {t_tf / t_gwinc:.1f}")


if __name__ == "__main__":
    main()
