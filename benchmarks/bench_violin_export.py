"""Speed of `sus export quad --violin 3` (compute part): the state space with the wires' first three
violin modes per bending plane against the massless one (`sus export quad`) and against the quad's
equilibrium, in the same run.

Target: well under a second (issue 10). Each run builds the state space from the solved equilibrium
(as `sus export` does after loading): for --violin, the wires' component modes (roots of each distinct
wire's clamped determinant, residues of its dynamic stiffness), their mass mapped to the bodies, and
the larger A, B, C, D.

    python benchmarks/bench_violin_export.py [--repeats 10]
"""

from __future__ import annotations

import argparse

from bench_violin import median_time   # (this folder is on the path when a benchmark runs as a script)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args()

    import sus_cli
    from sus_cli.mechanics.equilibrium import solve_equilibrium

    quad = sus_cli.load_model("quad")
    quad.equilibrium()

    def export(violin):
        return lambda: quad.state_space(violin=violin)

    def equilibrium():
        solve_equilibrium(quad.compiled)

    for _ in range(3):   # alternate, so that the machine's load hits all alike
        (t0, m0), (t3, m3), (te, me) = (median_time(export(0), args.repeats), median_time(export(3), args.repeats),
                                        median_time(equilibrium, max(2, args.repeats // 3)))
        print(f"massless {t0 * 1e3:6.1f} ms   --violin 3 {t3 * 1e3:6.1f} ms (fastest {m3 * 1e3:6.1f})   "
              f"equilibrium {te * 1e3:6.1f} ms   ratio to massless {t3 / t0:5.1f}, to the equilibrium {t3 / te:4.2f}")


if __name__ == "__main__":
    main()
