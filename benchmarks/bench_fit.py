"""Speed of `sus fit` on the quad and coverage of its reported uncertainties.

Speed: a fit of 5 free parameters (m3, I1y, d0, d4, kb1) of tests/data/quad_damped.yaml against
3 measured TFs of 500 points each (top-mass pitch, longitudinal and vertical driving points,
Gaussian noise of 2 %), from the model file's values (offsets of 1.5 to 30 %). Reported as
wall time and as a ratio to one model evaluation (load_model + the 3 TFs) in the same run:
the ratio is what a compile-once variant path would cut (the evaluations themselves).

Coverage (--coverage N): N noise seeds of a fit of the same 5 parameters to the quad's first
24 mode frequencies with 0.1 % uncertainties, each labelled with its largest coordinate; the scatter of (best − true)/σ should be 1 (±20 %).

    python benchmarks/bench_fit.py [--coverage 30]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DAMPED = ROOT / "tests" / "data" / "quad_damped.yaml"
TRUTH = {"m3": 39.6 * 1.01, "I1y": 0.0598 * 0.98, "d0": 0.0012, "d4": 0.0007, "kb1": 2672.224100300226 * 1.015}
PAIRS = (("F_pitch0", "pitch0"), ("F_x0", "x0"), ("F_z0", "z0"))


def speed(points: int = 500, seed: int = 1):
    import sus_cli
    from sus_cli.studies import fit as fitting
    from sus_cli.studies.channelmap import BoundTF
    from sus_cli.studies.measurements import MeasuredTF

    rng = np.random.default_rng(seed)
    truth = sus_cli.load_model(DAMPED, overrides=TRUTH)
    f = np.logspace(np.log10(0.2), np.log10(8.0), points)
    tfs = []
    for i, o in PAIRS:
        H = truth.transfer(i, o, f).data[:, 0, 0]
        H = H * np.exp(0.02 * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)))
        tfs.append(BoundTF(MeasuredTF("synthetic", f, H, i, o, sigma=np.full(f.size, 0.02)), i, o))
    problem = fitting.Problem(tfs, [])

    def one_evaluation():
        problem.residuals(sus_cli.load_model(DAMPED))

    one = []
    for _ in range(5):
        start = time.perf_counter()
        one_evaluation()
        one.append(time.perf_counter() - start)
    params = fitting.parse_free(list(TRUTH), sus_cli.load_model(DAMPED).compiled.parameters)
    start = time.perf_counter()
    result = fitting.fit(fitting.variants(DAMPED), problem, params)
    total = time.perf_counter() - start
    per = statistics.median(one)
    print(f"fit: {total:.1f} s, {result.evaluations} evaluations, chi2/dof {result.reduced_chi2:.4f}, "
          f"{'converged' if result.converged else 'NOT converged'}")
    print(f"one evaluation (load_model + 3 TFs of {points} points): {per * 1e3:.0f} ms (median of 5)")
    print(f"ratio fit / one evaluation: {total / per:.1f}")
    for p, b, s in zip(params, result.best, result.sigma):
        print(f"  {p.name:4s} true {TRUTH[p.name]:.6g}  best {b:.6g} ± {s:.2g}  pull {(b - TRUTH[p.name]) / s:+.2f}")


def coverage(seeds: int):
    import sus_cli
    from sus_cli.studies import fit as fitting
    from sus_cli.studies.measurements import MeasuredMode, ModeList

    true_modes = sus_cli.load_model("quad", overrides=TRUTH).modes()
    truth = true_modes.frequencies
    labels = [m.dominant(0.0)[0][0] for m in true_modes.modes]   # the DOF each mode is measured in
    sigma = 1e-3 * truth
    start_values = sus_cli.load_model("quad").compiled.parameters
    pulls = []
    t0 = time.perf_counter()
    for seed in range(seeds):
        rng = np.random.default_rng(1000 + seed)
        measured = truth + sigma * rng.standard_normal(truth.size)
        ml = ModeList("synthetic", [MeasuredMode(float(f), float(s), label=label)
                                    for f, s, label in zip(measured, sigma, labels)])
        params = fitting.parse_free(list(TRUTH), start_values)
        result = fitting.fit(fitting.variants("quad"), fitting.Problem([], [ml]), params)
        if not result.converged:
            print(f"seed {seed}: not converged ({result.message})")
            continue
        pulls.append([(b - TRUTH[p.name]) / s for p, b, s in zip(params, result.best, result.sigma)])
    pulls = np.array(pulls)
    print(f"coverage: {len(pulls)} seeds in {time.perf_counter() - t0:.0f} s")
    for name, column in zip(TRUTH, pulls.T):
        print(f"  {name:4s} pull mean {column.mean():+.3f}  std {column.std(ddof=1):.3f}")
    print(f"  all  pull std {pulls.std(ddof=1):.3f} (1 ± 0.2 expected; ±{1 / np.sqrt(2 * pulls.size):.3f} "
          f"statistical)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coverage", type=int, default=0, metavar="N", help="also run N coverage seeds")
    parser.add_argument("--points", type=int, default=500)
    args = parser.parse_args()
    speed(args.points)
    if args.coverage:
        coverage(args.coverage)


if __name__ == "__main__":
    main()
