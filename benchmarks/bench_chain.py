"""How the transfer function of an N-stage chain scales with N (issue 14): a 200-point tf from the
support (x00) to the last stage (xN), 0.1–100 Hz, with the wires' mass, in this process.

For each N (benchmarks/chain.py) it reports the equilibrium's time (the static part, measured
for context: `bench_modes.py` and `bench_energy.py` own it), the tf's own time (a fresh Dynamics:
the wires' static part, loss groups, blocks, support force, solves; median of --repeats), its
peak of traced memory (tracemalloc, one run apart from the timed ones, as tracing slows numpy's
small allocations), the block sizes, and the fitted exponent of the tf time in N. With
--asymmetric the chain has one wire 1 mm off (no mirror symmetry left), so the model is one block.
Thread settings are those of the package (one BLAS thread, `sus_cli.api.limit_blas_threads`).

    python benchmarks/bench_chain.py [--stages 10 20 50 100] [--repeats 3] [--asymmetric]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import tracemalloc

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from chain import chain_model  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stages", type=int, nargs="+", default=[10, 20, 50, 100])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--asymmetric", action="store_true", help="one wire 1 mm off: a single block")
    args = parser.parse_args()

    import sus_cli
    from sus_cli.analysis.response import Dynamics, frequencies

    f = frequencies(0.1, 100, 200)
    sizes, times = [], []
    print(f"{os.uname().nodename}: load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores")
    for n in args.stages:
        model = sus_cli.loads_model(chain_model(n, 0.001 if args.asymmetric else 0.0))
        start = time.perf_counter()
        try:
            model.equilibrium()
        except sus_cli.SusError as exc:
            print(f"N = {n:4d}: no equilibrium ({str(exc)[:90]}...)")
            continue
        static = time.perf_counter() - start

        def tf():
            dyn = Dynamics(model)
            dyn.transfer([dyn.input("x00")], [dyn.output(f"x{n}")], f)
            return dyn

        tracemalloc.start()
        dyn = tf()
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        runs = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            tf()
            runs.append(time.perf_counter() - start)
        median = statistics.median(runs)
        blocks = np.bincount(dyn.blocks(f)).tolist()
        sizes.append(n)
        times.append(median)
        print(f"N = {n:4d}: equilibrium {static:6.2f} s   tf {median * 1e3:8.1f} ms (fastest {min(runs) * 1e3:8.1f})"
              f"   peak {peak / 2**20:6.1f} MiB   {dyn.solved.size} coordinates in blocks {blocks}")
    if len(sizes) >= 2:
        slope = np.polyfit(np.log(sizes), np.log(times), 1)[0]
        print(f"tf time ∝ N^{slope:.2f} over N = {', '.join(map(str, sizes))}")


if __name__ == "__main__":
    main()
