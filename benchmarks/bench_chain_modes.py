"""How `sus modes` scales with the size of a model: N-stage pendulum chains (benchmarks/chain.py),
in one process, N = 10, 20, 50, 100 by default.

For each chain: compiling the YAML text, the equilibrium (Newton on the batched exact Hessian,
then the linearisation and the stability checks), the linearisation alone (again, at the
solution), the eigen-solve (`normal_modes`) and Q with dilution (`with_losses`); the fastest of
``--repeats`` runs of each (machine noise only adds time). The baseline, in the same run, is one
dense generalised eigen-solve `scipy.linalg.eigh(K, M)` of the chain's own size (6 N): the floor
of any modes computation, so `modes / eigh` is a ratio that does not depend on the machine.
The scaling exponents are the slopes of log(time) against log(N) between the two largest N.
Target (issue 14): modes of a 100-stage chain ≤ 1 s in-process.

    python benchmarks/bench_chain_modes.py [--stages 10 20 50 100] [--repeats 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from chain import chain_model  # noqa: E402


def best(fn, repeats: int):
    """(fastest time in s, last result) of ``repeats`` calls of ``fn``."""
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def measure(stages: int, repeats: int) -> dict:
    import scipy.linalg

    import sus_cli
    from sus_cli.analysis.modes import normal_modes, with_losses
    from sus_cli.mechanics.equilibrium import solve_equilibrium
    from sus_cli.mechanics.linearise import linearise

    text = chain_model(stages)
    t_compile, model = best(lambda: sus_cli.loads_model(text), repeats)
    compiled = model.compiled
    t_equilibrium, eq = best(lambda: solve_equilibrium(compiled), repeats)
    t_linearise, _ = best(lambda: linearise(compiled, eq.x, eq.terms), repeats)
    mats = eq.matrices
    keff, _ = mats.effective()
    mvv = mats.block(mats.M, "var", "var")
    magnitude = mats.block(mats.magnitude, "var", "var")
    names = [compiled.names[i] for i in mats.var]
    t_eigen, modes = best(lambda: normal_modes(keff, mvv, names, magnitude=magnitude, held=eq.held), repeats)
    t_losses, _ = best(lambda: with_losses(normal_modes(keff, mvv, names, magnitude=magnitude, held=eq.held), mats),
                       repeats)
    t_losses = max(t_losses - t_eigen, 0.0)
    t_floor, _ = best(lambda: scipy.linalg.eigh(keff, mvv), repeats)
    lowest = min(m.frequency for m in modes.modes if not m.zero)
    return {"stages": stages, "coordinates": int(mats.var.size), "compile_s": t_compile,
            "equilibrium_s": t_equilibrium, "linearise_s": t_linearise, "eigen_s": t_eigen,
            "q_dilution_s": t_losses, "modes_s": t_equilibrium + t_eigen + t_losses,
            "eigh_floor_s": t_floor, "lowest_hz": lowest, "iterations": eq.iterations}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stages", type=int, nargs="+", default=[10, 20, 50, 100])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args()
    from sus_cli.api import limit_blas_threads

    limit_blas_threads()
    rows = [measure(n, args.repeats) for n in args.stages]
    slopes = {}
    if len(rows) >= 2:
        a, b = rows[-2], rows[-1]
        for key in ("compile_s", "equilibrium_s", "linearise_s", "eigen_s", "q_dilution_s", "modes_s"):
            if a[key] > 0 and b[key] > 0:
                slopes[key] = math.log(b[key] / a[key]) / math.log(b["stages"] / a["stages"])
    if args.json:
        print(json.dumps({"rows": rows, "exponents": slopes}, indent=2))
        return
    print(f"{'N':>4} {'coords':>6} {'compile':>9} {'equilibrium':>12} {'(linearise)':>12} {'eigen':>9} "
          f"{'Q, dilution':>12} {'modes':>9} {'eigh floor':>11} {'modes/floor':>12}")
    for r in rows:
        print(f"{r['stages']:>4} {r['coordinates']:>6} {1e3 * r['compile_s']:>7.0f}ms {1e3 * r['equilibrium_s']:>10.0f}ms "
              f"{1e3 * r['linearise_s']:>10.0f}ms {1e3 * r['eigen_s']:>7.0f}ms {1e3 * r['q_dilution_s']:>10.0f}ms "
              f"{1e3 * r['modes_s']:>7.0f}ms {1e3 * r['eigh_floor_s']:>9.1f}ms {r['modes_s'] / r['eigh_floor_s']:>11.1f}x")
    if slopes:
        print("scaling exponents (time ∝ N^p, between the two largest N): "
              + ", ".join(f"{k[:-2]} {v:.2f}" for k, v in slopes.items()))
    last = rows[-1]
    print(f"modes of the {last['stages']}-stage chain (equilibrium + eigen + Q): {last['modes_s']:.2f} s "
          f"(target ≤ 1 s at N = 100); lowest mode {last['lowest_hz']:.4g} Hz")


if __name__ == "__main__":
    main()
