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
