"""Cost of one evaluation of all energy terms of a model (value, exact gradient and Hessian), and of
its linearisation: the batched evaluation (``mechanics/potential.py``: all wires, springs and
weights as stacked arrays) against the terms evaluated one by one with their closed forms (what
``mechanics/newton.evaluate`` did before the batch) and against the composed second-order jets
those closed forms replaced, in the same run.

The two baselines are kept here: the term-by-term loop (and its linearisation) as it was, and the
composed-jet wire, spring and gravity energies patched in for the third column only. All three
give the same values to rounding, checked here. Alternating the three, so machine load hits them
alike; medians and best of ``--repeats``. ``--model`` takes a bundled name or a file (a chain of
benchmarks/chain.py).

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


def term_by_term(terms, x, order):
    """The baseline: each term's own energy jet over its Context, added block by block."""
    from sus_cli.mechanics.kinematics import Context

    n = x.shape[0]
    energy, grad, hess = 0.0, np.zeros(n), np.zeros((n, n))
    gabs, habs = np.zeros(n), np.zeros((n, n))
    shared, contexts = {}, {}
    for term in terms:
        idx = list(term.deps)
        ctx = contexts[id(term)] = Context(x, idx, order, shared)
        e = term.energy(ctx)
        energy += float(e.val)
        block = np.ix_(idx, idx)
        grad[idx] += e.grad
        gabs[idx] += np.abs(e.grad)
        hess[block] += e.hess
        habs[block] += np.abs(e.hess)
    return energy, grad, hess, gabs, habs, contexts


def linearise_term_by_term(model, x, terms):
    """The baseline linearisation: K, the rounding magnitudes and the loss parts term by term
    (the mass and damping matrices are left out: they are the same code on both sides)."""
    import copy

    from sus_cli.mechanics.linearise import Part

    *_, contexts = term_by_term(terms, x, model.order)
    n = x.shape[0]
    K, magnitude, parts = np.zeros((n, n)), np.zeros((n, n)), []
    for term in terms:
        idx = np.array(term.deps, dtype=int)
        ctx = contexts[id(term)]
        hess = term.energy(ctx).hess
        K[np.ix_(idx, idx)] += hess
        magnitude[np.ix_(idx, idx)] += np.abs(hess).max(initial=0.0)
        tension = term.tension(ctx)
        blocks = [(p, "elastic", p, local) for p, local in term.elastic_parts(ctx)]
        blocks += [(p, "bending", term.loss_only_family, local) for p, local in term.bending_parts(ctx, tension)]
        for part, kind, family, local in blocks:
            loss, context = term.losses.get(family, (None, None))
            if context is not None:
                context = copy.copy(context)
                context.tension = tension
            magnitude[np.ix_(idx, idx)] += np.abs(local).max(initial=0.0)
            parts.append(Part(tag=f"{term.name}/{part}", element=term.name, group=term.group or term.name,
                              part=part, kind=kind, family=family, idx=idx, local=local, loss=loss, context=context))
    return 0.5 * (K + K.T), parts


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="quad")
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args()
    from sus_cli.api import load_model
    from sus_cli.mechanics.linearise import linearise
    from sus_cli.mechanics.potential import Potential

    model = load_model(args.model)
    eq = model.equilibrium()
    compiled, x, terms = model.compiled, eq.x, eq.terms
    n = x.shape[0]
    batch = Potential(terms, n, compiled.order).evaluate(x)
    loop = term_by_term(terms, x, compiled.order)
    with composed():
        slow = term_by_term(terms, x, compiled.order)
    scale = np.max(np.abs(slow[2]))
    print(f"{args.model}: {len(terms)} terms, {n} coordinates; largest difference of the Hessians, batched: "
          f"{np.max(np.abs(batch.hess - loop[2])) / scale:.1e}, composed jets: "
          f"{np.max(np.abs(slow[2] - loop[2])) / scale:.1e} of the largest entry")
    potential = Potential(terms, n, compiled.order)   # built once per solve: its index arrays
    runs = {
        "evaluate, batched": lambda: potential.evaluate(x),
        "building the batches": lambda: Potential(terms, n, compiled.order),
        "evaluate, term by term": lambda: term_by_term(terms, x, compiled.order),
        "evaluate, composed jets": lambda: term_by_term(terms, x, compiled.order),
        "linearise, batched": lambda: linearise(compiled, x, terms),
        "linearise, term by term": lambda: linearise_term_by_term(compiled, x, terms),
    }
    times = {k: [] for k in runs}
    for _ in range(args.repeats):
        for name, fn in runs.items():
            with (composed() if "composed" in name else contextlib.nullcontext()):
                t0 = time.perf_counter()
                fn()
                times[name].append(time.perf_counter() - t0)
    base = {"evaluate": statistics.median(times["evaluate, batched"]),
            "linearise": statistics.median(times["linearise, batched"])}
    for name, ts in times.items():
        what = "evaluate" if name.startswith("building") else name.split(",")[0]
        print(f"{name:26s} median {1e3 * statistics.median(ts):8.2f} ms (best {1e3 * min(ts):8.2f}); "
              f"{statistics.median(ts) / base[what]:5.2f}x the batched (medians)")


if __name__ == "__main__":
    main()
