"""YAML reading with positions, numbers in every notation, safe parameter expressions."""

import pytest

from sus_cli.errors import ModelError
from sus_cli.model.parameters import evaluate, ExpressionError, resolve_parameters, parse_assignments
from sus_cli.model.files import parse_yaml


def test_numbers_in_any_notation_are_numbers():
    src = parse_yaml("a: 1e-3\nb: 540e-6\nc: .5\nd: 3\ne: '1e-3'\nf: 00\ng: -2.5E+2\n")
    assert src.data == {"a": 1e-3, "b": 540e-6, "c": 0.5, "d": 3, "e": "1e-3", "f": "00", "g": -250.0}


def test_positions_are_recorded():
    src = parse_yaml("name: x\nbodies:\n  - id: 1\n    mass: 2\n")
    assert src.positions[("bodies", 0, "mass")] == (4, 5)
    assert src.locate(("bodies", 0, "mass", "deeper")) == (4, 5)


def test_duplicate_key_is_an_error():
    with pytest.raises(ModelError, match=r"f.yaml:2:1: a: duplicate key 'a'"):
        parse_yaml("a: 1\na: 2\n", file="f.yaml")


def test_yaml_syntax_error_has_a_position():
    with pytest.raises(ModelError, match=r"f.yaml:2:\d+: YAML syntax error"):
        parse_yaml("a: [1, 2\nb: 3\n", file="f.yaml")


def test_expressions_are_evaluated_safely():
    assert evaluate("sqrt(a**2 + 4) * pi", {"a": 0.0}) == pytest.approx(2 * 3.141592653589793)
    with pytest.raises(ExpressionError, match="undefined name 'b'"):
        evaluate("b + 1", {})
    for evil in ("__import__('os').system('true')", "open('/etc/passwd')", "(1).__class__"):
        with pytest.raises(ExpressionError):
            evaluate(evil, {})


def test_parameters_in_dependency_order_with_overrides():
    src = parse_yaml("parameters:\n  c: a + b\n  a: 2\n  b: a * 3\n")
    params = src.data["parameters"]
    assert resolve_parameters(params, None, src) == {"c": 8.0, "a": 2.0, "b": 6.0}
    assert resolve_parameters(params, {"a": 1.0}, src) == {"c": 4.0, "a": 1.0, "b": 3.0}
    assert resolve_parameters(params, {"b": "a - 2"}, src)["c"] == 2.0


def test_parameter_cycle_is_reported_with_its_path():
    src = parse_yaml("parameters:\n  a: b + 1\n  b: c * 2\n  c: a\n", file="m.yaml")
    with pytest.raises(ModelError, match=r"m.yaml:\d+:3: parameters\.\w: parameter cycle: a -> b -> c -> a"):
        resolve_parameters(src.data["parameters"], None, src)


def test_unknown_override_is_reported():
    src = parse_yaml("parameters:\n  a: 1\n", file="m.yaml")
    with pytest.raises(ModelError, match="unknown parameter 'zz'"):
        resolve_parameters(src.data["parameters"], {"zz": 1.0}, src)


def test_parse_assignments():
    assert parse_assignments(["m3=40", "l3 = 2*l2"]) == {"m3": 40.0, "l3": "2*l2"}
    with pytest.raises(ModelError):
        parse_assignments(["m3"])


def test_extends_merges_and_reports_its_errors(tmp_path):
    from sus_cli.model.files import read_yaml

    base = tmp_path / "base.yaml"
    base.write_text("name: base\nparameters:\n  a: 1\n  b: 2\nbodies: []\n")
    child = tmp_path / "child.yaml"
    child.write_text("extends: base.yaml\nname: child\nparameters:\n  b: 3\n")
    src = read_yaml(child)
    assert src.data["name"] == "child" and src.data["parameters"] == {"a": 1, "b": 3}
    # errors point at the file each key came from
    assert src.where(("parameters", "a"))[:2] == (str(base), 3)
    assert src.where(("parameters", "b"))[:2] == (str(child), 4)
    missing = tmp_path / "missing.yaml"
    missing.write_text("extends: nowhere.yaml\nname: x\n")
    with pytest.raises(ModelError, match=r"missing.yaml:1:1: extends: no such model to extend"):
        read_yaml(missing)
    loop = tmp_path / "loop.yaml"
    loop.write_text("extends: loop.yaml\nname: x\n")
    with pytest.raises(ModelError, match="goes round in a circle"):
        read_yaml(loop)


def test_extends_falls_back_to_a_bundled_model(tmp_path):
    from sus_cli.model.files import read_yaml

    lonely = tmp_path / "my-lite.yaml"   # copied without quad.yaml next to it
    lonely.write_text("extends: quad.yaml\nname: my-lite\nblade_model: lite\n")
    src = read_yaml(lonely)
    assert src.data["name"] == "my-lite" and len(src.data["wires"]) == 4
