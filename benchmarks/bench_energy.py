"""Cost of one evaluation of all energy terms of a model (value, exact gradient and Hessian), and of
its linearisation, with the closed-form derivatives against the composed second-order jets they
replaced, in the same run.

The baseline is the composed-jet formulation of the wire, spring and gravity energies (what
``mechanics/wire.py`` and ``mechanics/elements.py`` computed before the closed forms), patched in
for the baseline runs only; both give the same values to rounding, checked here. Alternating
the two, so machine load hits both alike; medians and best of ``--repeats``.

    python benchmarks/bench_energy.py [--model quad] [--repeats 40]
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import time

import numpy as np


def composed_wire_energy(self, ctx):
    """The wire energy as composed jets (the baseline)."""
    from sus_cli.mechanics.jet import sqrt, stack

    key = ("composed chord", id(self))
    if key not in ctx.cache:
        p1, p2 = self.ends()
        d = self.frame2.point(ctx, p2) - self.frame1.point(ctx, p1)
        ctx.cache[key] = (d, sqrt(d @ d))
    d, length = ctx.cache[key]
    k, l0 = self.stiffness, self.unstretched_length
    stretch = length - l0
    e = stretch * stretch * (0.5 * k)
    if self.torsion:
        _, r1 = self.frame1.pose(ctx)
        _, r2 = self.frame2.pose(ctx)
        q = r2 @ r1.T
        v = stack([q[2, 1] - q[1, 2], q[0, 2] - q[2, 0], q[1, 0] - q[0, 1]], ctx.n) * 0.5
        theta = (d @ v) / length
        kappa = self.torsion_stiffness
        if self.fixed_torsion_stiffness is None:
            kappa = kappa + stretch * k * (self.polar_moment / self.area) / l0
        e = e + kappa * theta * theta * 0.5
    return e


def composed_spring_energy(self, ctx):
    from sus_cli.mechanics.elements import relative_pose

    delta = relative_pose(self.frame_a, self.frame_b, ctx)
    return (delta @ (self.stiffness_matrix @ delta)) * 0.5 - delta @ self.preload


def composed_gravity_energy(self, ctx):
    origin, _ = self.frame.pose(ctx)
    return origin @ (-self.mass * self.g_vector)


@contextlib.contextmanager
def composed():
    from sus_cli.mechanics.elements import Gravity, Spring
    from sus_cli.mechanics.wire import Wire

    saved = Wire.energy, Spring.energy, Gravity.energy
    Wire.energy, Spring.energy, Gravity.energy = composed_wire_energy, composed_spring_energy, composed_gravity_energy
    try:
        yield
    finally:
        Wire.energy, Spring.energy, Gravity.energy = saved


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="quad")
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args()
    from sus_cli.api import load_model
    from sus_cli.mechanics.linearise import linearise
    from sus_cli.mechanics.newton import evaluate

    model = load_model(args.model)
    eq = model.equilibrium()
    compiled, x, terms = model.compiled, eq.x, eq.terms
    fast = evaluate(terms, x, compiled.order)
    with composed():
        slow = evaluate(terms, x, compiled.order)
    scale = np.max(np.abs(slow[2]))
    print(f"{args.model}: {len(terms)} terms; largest difference of the Hessians "
          f"{np.max(np.abs(fast[2] - slow[2])) / scale:.1e} of the largest entry, of the gradients "
          f"{np.max(np.abs(fast[1] - slow[1])) / np.max(np.abs(slow[1])):.1e}")
    times = {k: [] for k in ("evaluate", "evaluate (composed)", "linearise", "linearise (composed)")}
    for _ in range(args.repeats):
        for name, patch in (("", contextlib.nullcontext), (" (composed)", composed)):
            with patch():
                t0 = time.perf_counter()
                evaluate(terms, x, compiled.order)
                t1 = time.perf_counter()
                linearise(compiled, x, terms)
                t2 = time.perf_counter()
            times["evaluate" + name].append(t1 - t0)
            times["linearise" + name].append(t2 - t1)
    for what in ("evaluate", "linearise"):
        new, old = times[what], times[what + " (composed)"]
        print(f"{what:10s} closed forms: median {1e3 * statistics.median(new):.2f} ms (best {1e3 * min(new):.2f}); "
              f"composed jets: median {1e3 * statistics.median(old):.2f} ms (best {1e3 * min(old):.2f}); "
              f"speed-up {statistics.median(old) / statistics.median(new):.2f}x of medians, "
              f"{min(old) / min(new):.2f}x of the best")


if __name__ == "__main__":
    main()
