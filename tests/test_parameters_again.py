"""A variant's parameters re-evaluated from the last resolution of the same mapping
(``parameters._resolve_again``): only the names a changed value reaches, the same values to the bit as
a resolution from scratch, the same errors, and a resolution from scratch whenever an expression changed."""

import math

import pytest

from sus_cli.api import read_model_source
from sus_cli.errors import ModelError
from sus_cli.model import parameters
from sus_cli.model.validate import validate


@pytest.fixture
def quad_parameters():
    _, _, source = read_model_source("quad")
    return validate(source).parameters, source


def from_scratch(monkeypatch, mapping, overrides, source):
    with monkeypatch.context() as m:
        m.setattr(parameters, "_LAST", {})
        return parameters.resolve_parameters(mapping, overrides, source)


@pytest.mark.parametrize("overrides", [{"m3": 41.0}, {"radius_tm": 0.2, "m2": 38}, {"m3": 39.6},
                                       {"m3": "m2 * 1.01"}, {"r3": 2.5e-4, "l3": 0.61}])
def test_again_equals_from_scratch_to_the_bit(monkeypatch, quad_parameters, overrides):
    mapping, source = quad_parameters
    parameters.resolve_parameters(mapping, {"m1": 22.0}, source)   # the last resolution: another override
    evaluated = []
    evaluate = parameters.evaluate
    monkeypatch.setattr(parameters, "evaluate", lambda e, ns: evaluated.append(e) or evaluate(e, ns))
    again = parameters.resolve_parameters(mapping, overrides, source)
    monkeypatch.setattr(parameters, "evaluate", evaluate)
    expected = from_scratch(monkeypatch, mapping, overrides, source)
    assert list(again) == list(expected)
    assert all(again[k] == expected[k] and math.copysign(1, again[k]) == math.copysign(1, expected[k]) for k in again)
    if all(not isinstance(v, str) for v in overrides.values()):   # only what the changes reach
        assert len(evaluated) < len(mapping) / 2
    else:
        assert len(evaluated) >= len(mapping)   # an expression changed: all of them, from scratch


def test_again_gives_the_same_error(monkeypatch, quad_parameters):
    mapping, source = quad_parameters
    parameters.resolve_parameters(mapping, None, source)
    with pytest.raises(ModelError) as again:
        parameters.resolve_parameters(mapping, {"m3": float("nan")}, source)
    with pytest.raises(ModelError) as scratch:
        from_scratch(monkeypatch, mapping, {"m3": float("nan")}, source)
    assert str(again.value) == str(scratch.value) and "m3" in str(again.value)
    with pytest.raises(ModelError, match="override of unknown parameter 'nope'"):
        parameters.resolve_parameters(mapping, {"nope": 1.0}, source)
    with pytest.raises(ModelError, match="cycle"):   # an expression: resolved from scratch, its cycle found
        parameters.resolve_parameters(mapping, {"m2": "I2x * 2"}, source)
