"""A study's outputs on one frequency grid, and the wires with mass of a variant.

The batched evaluation (every output of a sample on the grid of the outputs' distinct
frequencies, one transfer function per input) is checked against asking each output at its
own frequency (the route before it, written out here), and one value against ``sus tf``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from sus_cli.cli import app
from sus_cli.studies.outputs import evaluate, parse_outputs
from sus_cli.studies.variants import Variants

WHAT = ("tf:x00:x3@1", "tf:x00:x3@10", "tf:x00:pitch3@3", "tf:F_yaw3:yaw3@1", "noise:x3@10", "noise:pitch3@1",
        "coupling:F_yaw3:pitch3/yaw3@1", "coupling:F_yaw3:pitch3/yaw3@10", "coupling:x00:pitch3/x3@3")


@pytest.fixture(scope="module")
def quad():
    return Variants("quad")


def one_at_a_time(model, outputs) -> np.ndarray:
    """Each output at its own frequency: a new frequency grid for every output."""
    values = []
    for o in outputs:
        if o.kind == "tf":
            h = complex(model.transfer(o.input, o.output, f=[o.frequency])[o.output, o.input][0])
            values += [abs(h), math.degrees(math.atan2(h.imag, h.real))]
        elif o.kind == "noise":
            values.append(float(model.noise(o.output, f=[o.frequency]).asd[0]))
        else:
            tf = model.transfer(o.input, [o.output, o.reference], f=[o.frequency])
            values.append(abs(tf[o.output, o.input][0]) / abs(tf[o.reference, o.input][0]))
    return np.array(values)


def asymmetric(quad, scale=1.0):
    """A sample with each UIM wire's break-off point off by its own amount (pitch couples to yaw)."""
    copies = quad.copies_using("d0")
    d0 = quad.parameters["d0"]
    offsets = scale * np.array([1.3e-4, -0.7e-4, 0.4e-4, -1.1e-4])[:len(copies)]
    return {c: {"d0": d0 + dx} for c, dx in zip(copies, offsets)}


@pytest.mark.parametrize("sample", ["nominal", "asymmetric"])
def test_one_grid_equals_each_output_at_its_own_frequency(quad, sample):
    _, outputs = parse_outputs(list(WHAT))
    copies = asymmetric(quad) if sample == "asymmetric" else None
    if copies is None:   # the nominal quad: pitch3 does not respond to a yaw torque (symmetry)
        outputs = [o for o in outputs if not (o.kind == "coupling" and o.input == "F_yaw3")]
    batched = evaluate(quad.model(copy_overrides=copies, as_built=True), outputs)
    each = one_at_a_time(quad.model(copy_overrides=copies, as_built=True), outputs)
    assert batched.shape == each.shape == (sum(len(o.columns()) for o in outputs),)
    assert np.all(np.isfinite(batched)) and np.all(batched[[0, 2]] > 0)
    assert np.max(np.abs(batched - each) / np.abs(each)) < 1e-12
    if sample == "asymmetric":   # the couplings a wire's break-off error makes are there, not rounding
        assert batched[-3] > 1e-6


def test_one_grid_value_agrees_with_sus_tf(quad):
    """|x3/x00| at 1 Hz of the batched evaluation against ``sus tf`` on its own grid (0.1, 1, 10 Hz),
    from a model loaded anew: another grid, another build (the equilibrium's tolerance)."""
    _, outputs = parse_outputs(["tf:x00:x3@10", "noise:x3@1", "tf:x00:x3@1"])
    values = evaluate(quad.nominal, outputs)
    result = CliRunner().invoke(app, ["tf", "quad", "--in", "x00", "--out", "x3", "--fmin", "0.1", "--fmax", "10",
                                      "--points", "3", "--json"])
    assert result.exit_code == 0, result.output
    response = json.loads(result.output)["responses"][0]
    expected = complex(response["real"][1], response["imag"][1])
    assert values[3] == pytest.approx(abs(expected), rel=1e-9)
    assert values[4] == pytest.approx(math.degrees(math.atan2(expected.imag, expected.real)), rel=1e-6)
    expected10 = complex(response["real"][2], response["imag"][2])
    assert values[0] == pytest.approx(abs(expected10), rel=1e-9)


def test_a_variant_reuses_the_wires_structure_and_recomputes_their_numbers(quad):
    """A variant that changes the fibres' length and one UIM wire's break-off point: its wires with
    mass, found with the nominal model's structure, are those found from nothing, to the bit; their
    beams have the variant's lengths and tensions, not the nominal ones."""
    from sus_cli.analysis import violin

    copies = quad.copies_using("d0")
    variant = quad.model({"l3": 0.61}, {copies[0]: {"d0": quad.parameters["d0"] + 2e-4}}, as_built=True)
    eq = variant.equilibrium()
    violin.massive_wires(quad.nominal.compiled, quad.nominal_equilibrium)   # the structure, from the nominal model
    reused = violin._massive_wires(variant.compiled, eq)
    violin._STRUCTURE.clear()
    fresh = violin._massive_wires(variant.compiled, eq)
    nominal = {w.name: w for w in violin.massive_wires(quad.nominal.compiled, quad.nominal_equilibrium)}
    assert [w.name for w in reused] == [w.name for w in fresh] == list(nominal) and len(fresh) == 14
    for a, b in zip(reused, fresh):
        assert np.array_equal(a.idx, b.idx) and np.array_equal(a.jacobian, b.jacobian)
        assert np.array_equal(a.axes, b.axes) and a.beam == b.beam
        assert {k: id(p) for k, p in a.parts.items()} == {k: id(p) for k, p in b.parts.items()}
        assert a.parts and set(a.parts) <= {"bending", "stretch", "torsion"}
    by_name = {w.name: w for w in reused}
    for name in ("fibre.+x+y", "fibre.-x-y"):
        # cut 10 mm longer (as built), at about the same tension: the beam is as much longer as the
        # stretched wire between its flexure points (the flexure shifts move a little with the tension)
        longer = by_name[name].beam.length - nominal[name].beam.length
        assert longer == pytest.approx(eq.lengths[name] - quad.nominal_equilibrium.lengths[name], rel=1e-4)
        assert longer == pytest.approx(0.01, rel=0.02)
    moved = by_name[copies[0]]   # the wire whose break-off point moved: its tension and clamp geometry
    assert moved.beam.tension != nominal[copies[0]].beam.tension
    assert not np.array_equal(moved.jacobian, nominal[copies[0]].jacobian)


def test_a_changed_structure_is_not_reused():
    """The same wires without their losses: other lossy parts, so not the nominal structure."""
    from sus_cli.analysis import violin
    from sus_cli.api import load_model

    lossy = load_model("quad")
    lossless = load_model("quad", without=("losses",))
    assert all(w.parts for w in violin.massive_wires(lossy.compiled, lossy.equilibrium()))
    assert not any(w.parts for w in violin.massive_wires(lossless.compiled, lossless.equilibrium()))


@pytest.mark.parametrize("sample", ["nominal", "asymmetric"])
def test_one_wire_pair_operator_equals_the_summed_route(quad, sample):
    """The direct pair operator of one wire against the general route, which sums the entries of
    several wires (here the wire and a wire with J = 0: the same sums); dense and sparse blocks."""
    from sus_cli.analysis import violin

    model = quad.model(copy_overrides=asymmetric(quad) if sample == "asymmetric" else None, as_built=True)
    dyn = model.dynamics
    f = np.array([1.0, 10.0])
    labels = dyn.blocks(f)
    checked = 0
    for wire in dyn.wires:
        q, _ = dyn.positions(wire.idx)
        for label in np.unique(labels[q[q >= 0]]):
            pos = np.nonzero(labels == label)[0]
            where = np.full(dyn.solved.size, -1)
            where[pos] = np.arange(pos.size)
            at = np.where(q >= 0, where[np.maximum(q, 0)], -1)
            keep = np.nonzero(at >= 0)[0]
            one = [(at[keep], wire.jacobian[:, keep])]
            columns, operator = violin.pair_operator(one, pos.size)
            columns_sum, summed = violin.pair_operator(one + [(at[keep], 0 * wire.jacobian[:, keep])], pos.size)
            assert np.array_equal(columns, columns_sum) and columns.size
            if isinstance(summed, np.ndarray):
                assert isinstance(operator, np.ndarray) and np.array_equal(operator, summed)
            else:
                summed.eliminate_zeros()
                assert np.array_equal(operator.indptr, summed.indptr)
                assert np.array_equal(operator.indices, summed.indices) and np.array_equal(operator.data, summed.data)
            checked += 1
    assert checked >= 14
