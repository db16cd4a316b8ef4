"""What the variant path caches gives what compiling afresh gives: expression values keyed by the
values they use (signed zeros apart), and a study's validated schema and mirrored copies."""

import math

import numpy as np
import pytest

import sus_cli
from sus_cli.api import read_model_source
from sus_cli.mechanics.equilibrium import solve_equilibrium
from sus_cli.model.compiler import compile_model
from sus_cli.model.parameters import ExpressionError, evaluate
from sus_cli.model.validate import validate


def test_expression_values_follow_the_values_of_their_names():
    assert evaluate("2 * a + b", {"a": 1.5, "b": 1.0}) == 4.0
    assert evaluate("2 * a + b", {"a": 2.5, "b": 1.0}) == 6.0     # not the cached 4.0
    assert evaluate("2 * a + b", {"a": 1.5, "b": 1.0, "c": 9.0}) == 4.0
    # a zero keeps its sign: -0.0 and 0.0 compare equal but are different keys
    assert math.copysign(1.0, evaluate("a * 1", {"a": 0.0})) == 1.0
    assert math.copysign(1.0, evaluate("a * 1", {"a": -0.0})) == -1.0
    assert math.copysign(1.0, evaluate("atan2(a, -1)", {"a": -0.0})) == -1.0
    assert math.copysign(1.0, evaluate("atan2(a, -1)", {"a": 0.0})) == 1.0
    for _ in range(2):   # an error is never cached as a value
        with pytest.raises(ExpressionError, match="undefined name 'b'"):
            evaluate("a + b", {"a": 1.0})


def test_compiling_from_the_validated_schema_equals_compiling_the_source():
    _, _, source = read_model_source("quad")
    schema = validate(source)
    copy_overrides = {"UIM.+x-y": {"d0": 0.0011}}
    for overrides, copies in (({"m3": 39.7}, None), ({"d4": 0.00105}, copy_overrides), ({"m3": 39.7}, None)):
        fresh = solve_equilibrium(compile_model(source, overrides, copy_overrides=copies))
        cached = solve_equilibrium(compile_model(source, overrides, copy_overrides=copies, validated=schema))
        np.testing.assert_array_equal(fresh.x, cached.x)
        np.testing.assert_array_equal(fresh.matrices.K, cached.matrices.K)
        assert fresh.tensions == cached.tensions
    # the nominal model is untouched by the variants compiled from its schema
    nominal = sus_cli.load_model("quad").modes().frequencies
    again = sus_cli.Model(compile_model(source, validated=schema)).modes().frequencies
    np.testing.assert_array_equal(nominal, again)
