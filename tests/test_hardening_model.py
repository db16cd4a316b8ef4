"""Hardening of the model files: a mistake gives one located ModelError, never a crash, a hang or code run."""

import json
import os
import re
import time
from pathlib import Path

import pytest

from sus_cli.api import load_model
from sus_cli.errors import ModelError
from sus_cli.model.files import parse_yaml, read_yaml
from sus_cli.model.parameters import ExpressionError, evaluate

MODELS = Path(__file__).resolve().parents[1] / "models"
TOY = (MODELS / "toy.yaml").read_text(encoding="utf-8")
LOCATED = r"^\S+\.yaml:\d+:\d+: "


def toy(tmp_path, old, new, name="m.yaml"):
    """The toy model with one text replaced, written to tmp_path."""
    assert old in TOY, old
    path = tmp_path / name
    path.write_text(TOY.replace(old, new, 1), encoding="utf-8")
    return path


def load_error(path) -> ModelError:
    with pytest.raises(ModelError) as info:
        load_model(str(path)).modes()
    return info.value


# 1. non-finite numbers

@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "1e999", "'nan'", "'-inf'", "'1e308*10'",
                                   "9" * 400, "9" * 5000])
def test_non_finite_parameter_is_located(tmp_path, value):
    err = load_error(toy(tmp_path, "m_im: 31.1", f"m_im: {value}"))
    assert re.match(LOCATED + r"parameters\.m_im: .*must be a finite number", str(err)), str(err)
    assert err.line == 28


@pytest.mark.parametrize("value", [".nan", ".inf", "1e999"])
def test_non_finite_schema_number_is_located(tmp_path, value):
    err = load_error(toy(tmp_path, "radius: 1.25e-3", f"radius: {value}"))
    assert "must be a finite number" in str(err) and err.key == "wires[0].radius" and err.line is not None


def test_non_finite_override_is_refused(tmp_path):
    with pytest.raises(ModelError, match="override m_im: must be a finite number"):
        load_model(str(MODELS / "toy.yaml"), overrides={"m_im": float("nan")})


# 2. expressions: bounded work, clear messages, the sandbox

@pytest.mark.parametrize("expr", ["4000000**4000000", "10**10**10", "exp(1e5)", "9" * 400])
def test_huge_numbers_fail_fast(expr):
    start = time.monotonic()
    with pytest.raises(ExpressionError, match="number too large"):
        evaluate(expr, {})
    assert time.monotonic() - start < 1


def test_long_sums_work_and_deep_nesting_is_a_clear_error():
    assert evaluate("+".join(["1"] * 500), {}) == 500.0
    assert evaluate("(" + "+".join(["1"] * 300) + ") * 2", {}) == 600.0
    with pytest.raises(ExpressionError, match="nested too deeply"):
        evaluate("-" * 990 + "1", {})
    with pytest.raises(ExpressionError, match="too long"):
        evaluate("+".join(["1"] * 2000), {})
    with pytest.raises(ExpressionError):
        evaluate("(" * 400 + "1" + ")" * 400, {})


def test_no_simpleeval_messages_reach_the_user(tmp_path):
    err = load_error(toy(tmp_path, "m_im: 31.1", "m_im: '10**10**10'"))
    assert "Sorry" not in str(err) and re.match(LOCATED + r"parameters\.m_im: number too large", str(err))


def test_fractional_powers_of_big_numbers_work():
    # simpleeval refused any power with an operand above 4e6
    assert evaluate("5e6**0.5", {}) == pytest.approx(5e6 ** 0.5)


@pytest.mark.parametrize("evil", ["__import__('os').system('true')", "open('/etc/passwd')", "exec('1')",
                                  "(1).__class__", "pi.real", "[1][0]", "lambda: 1", "'a' * 10",
                                  "sqrt(x=4)", "1 << 3", "(x for x in [1])"])
def test_expression_sandbox_holds(evil):
    with pytest.raises(ExpressionError):
        evaluate(evil, {})


def test_loss_expression_is_bounded_and_located(tmp_path):
    err = load_error(toy(tmp_path, "loss: {structural: 1e-3}", "loss: {expression: '10**10**10'}"))
    assert re.match(LOCATED + r"springs\[0\]\.loss\.expression: .*number too large", str(err)), str(err)
    assert "Sorry" not in str(err)
    err = load_error(toy(tmp_path, "loss: {structural: 1e-3}", "loss: {expression: 'f.real'}"))
    assert re.match(LOCATED + r"springs\[0\]\.loss\.expression: .*attribute access", str(err)), str(err)
    err = load_error(toy(tmp_path, "loss: {structural: 1e-3}", "loss: {expression: '1e-3 - f'}"))
    assert re.match(LOCATED + r"springs\[0\]\.loss\.expression: .*negative or non-finite", str(err)), str(err)


# 3. YAML denial of service

LAUGHS = "".join(f"{chr(97 + i)}: &{chr(97 + i)} [" + ",".join([f"*{chr(96 + i)}"] * 9) + "]\n" for i in range(1, 9))
LAUGHS = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + LAUGHS


def test_billion_laughs_fails_fast():
    start = time.monotonic()
    with pytest.raises(ModelError, match=r"f\.yaml:2:\d+: YAML aliases \(\*a\) are not supported"):
        parse_yaml(LAUGHS, file="f.yaml")
    assert time.monotonic() - start < 1


def test_self_referencing_alias_is_an_error():
    with pytest.raises(ModelError, match=r"f\.yaml:2:8: YAML aliases"):
        parse_yaml("name: x\na: &a [*a]\n", file="f.yaml")


def test_deep_nesting_is_an_error():
    for text in ("b: " + "[" * 20000 + "]" * 20000, "b: " + "{a: " * 5000 + "1" + "}" * 5000,
                 "b:\n" + "".join("  " * i + "- \n" for i in range(1, 300))):
        with pytest.raises(ModelError, match=r"f\.yaml:\d+:\d+: "):
            parse_yaml(text, file="f.yaml")


def test_huge_file_is_refused(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("name: x\n" + "#" * (6 * 2**20) + "\n")
    with pytest.raises(ModelError, match="model file too large"):
        read_yaml(big)
    with pytest.raises(ModelError, match="model file too large"):
        parse_yaml("#" * (6 * 2**20))


def test_yaml_tags_stay_inert(tmp_path):
    marker = tmp_path / "ran"
    src = parse_yaml(f'a: !!python/object/apply:os.system ["touch {marker}"]\nb: !!binary aGk=\n')
    assert not marker.exists() and src.data["a"] == [f"touch {marker}"] and src.data["b"] == "aGk="


# 4. extends

@pytest.mark.parametrize("ref, message", [
    ("/dev/zero", "not a .yaml or .yml file"),
    ("/etc/passwd", "not a .yaml or .yml file"),
    ("/tmp/base.yaml", "absolute paths and '..' are not allowed"),
    ("../base.yaml", "absolute paths and '..' are not allowed"),
    ("a" * 5000 + ".yaml", "not a valid file name"),
    ("a\0b.yaml", "not a valid file name"),
    ("base.txt", "not a .yaml or .yml file"),
    ("nowhere", "no such model to extend"),
])
def test_extends_refuses_what_it_should(tmp_path, ref, message):
    path = tmp_path / "m.yaml"
    path.write_text(f"extends: {json.dumps(ref)}\nname: x\n")
    with pytest.raises(ModelError) as info:
        read_yaml(path)
    assert re.match(r".*m\.yaml:1:1: extends: ", str(info.value)) and message in str(info.value), str(info.value)
    assert "root:" not in str(info.value)   # never the content of a foreign file


def test_extends_refuses_fifos_and_directories_at_once(tmp_path):
    os.mkfifo(tmp_path / "fifo.yaml")
    (tmp_path / "dir.yaml").mkdir()
    for target in ("fifo.yaml", "dir.yaml"):
        path = tmp_path / "m.yaml"
        path.write_text(f"extends: {target}\nname: x\n")
        with pytest.raises(ModelError, match=r"m\.yaml:1:1: extends: .*is not a regular file"):
            read_yaml(path)


def test_extends_still_reads_subfolders_and_bundled_models(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "base.yml").write_text("name: base\nparameters: {a: 1}\n")
    path = tmp_path / "m.yaml"
    path.write_text("extends: sub/base.yml\nname: child\n")
    assert read_yaml(path).data == {"name": "child", "parameters": {"a": 1}}
    path.write_text("extends: quad\nname: child\n")
    assert read_yaml(path).data["name"] == "child"


def test_extends_symlink_out_of_the_folder_is_refused(tmp_path):
    (tmp_path / "outside.yaml").write_text("name: secret\n")
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "link.yaml").symlink_to(tmp_path / "outside.yaml")
    path = tmp_path / "model" / "m.yaml"
    path.write_text("extends: link.yaml\nname: x\n")
    with pytest.raises(ModelError, match="leads out of this model's folder"):
        read_yaml(path)


# 5. undecodable bytes, control characters, empty files

def test_bad_byte_is_located(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_bytes(b"name: x\nb: \xc3\xa9\xff\n")
    with pytest.raises(ModelError, match=r"m\.yaml:2:5: not UTF-8 text: byte 0xff"):
        read_yaml(path)


def test_control_character_is_located():
    with pytest.raises(ModelError, match=r"f\.yaml:2:7: YAML error: character U\+0001"):
        parse_yaml("name: x\nb: ééé\x01\n", file="f.yaml")


@pytest.mark.parametrize("text", ["", "# nothing\n", "---\n"])
def test_empty_file_is_one_located_error(tmp_path, text):
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(ModelError, match=r"m\.yaml:1:1: the model file is empty"):
        read_yaml(path)


# 6. other crashes from model content

def test_empty_loss_is_located(tmp_path):
    err = load_error(toy(tmp_path, "maraging: {youngs_modulus: 195e9, poisson_ratio: 0.3, loss_angle: 1e-4, loss: bulk}",
                         "maraging: {youngs_modulus: 195e9, poisson_ratio: 0.3, loss_angle: 1e-4, loss: {}}"))
    assert err.key == "materials.maraging.loss" and "a loss needs at least one" in str(err)
    err = load_error(toy(tmp_path, "    material: steel\n", "    material: steel\n    loss: {}\n"))
    assert re.match(LOCATED + r"wires\[\d\]\.loss: a loss needs", str(err)), str(err)


def test_per_part_loss_on_a_spring_material_is_located(tmp_path):
    text = TOY.replace("loss: {structural: 1e-3}}", "loss: {structural: 1e-3}")
    path = tmp_path / "m.yaml"
    path.write_text(text.replace("    preload: [0, preload_gas, 0, 0, 0, 0]\n    loss: {structural: 1e-3}\n",
                                 "    preload: [0, preload_gas, 0, 0, 0, 0]\n    loss: {stretch: bulk}\n"))
    err = load_error(path)
    assert err.line is not None and "springs[0].loss" in str(err)


THERMO = ("steel: {youngs_modulus: 206e9, poisson_ratio: 0.3, loss_angle: 2e-4, loss: bulk}",
          "steel: {youngs_modulus: 206e9, poisson_ratio: 0.3, loss_angle: 2e-4, loss: {thermoelastic: true}, "
          "density: RHO, specific_heat: C, thermal_conductivity: 16, thermal_expansion: 1e-5}")


@pytest.mark.parametrize("key, rho, c", [("density", 0, 500), ("specific_heat", 7800, 0)])
def test_zero_density_or_specific_heat_names_the_material_key(tmp_path, key, rho, c):
    err = load_error(toy(tmp_path, THERMO[0], THERMO[1].replace("RHO", str(rho)).replace("C", str(c), 1)))
    assert err.key == f"materials.steel.{key}" and err.line == 50 and "must be positive" in str(err), str(err)


def test_loss_errors_carry_the_element_position(tmp_path):
    err = load_error(toy(tmp_path, "loss: {structural: 1e-3}", "loss: {thermoelastic: steel}"))
    assert re.match(LOCATED + r"springs\[0\]\.loss: GAS elastic: thermoelastic loss needs material 'steel'",
                    str(err)), str(err)
    assert err.line == 76


def test_cli_prints_one_line_and_exits_1(tmp_path):
    import subprocess
    import sys
    path = toy(tmp_path, "m_im: 31.1", "m_im: '4000000**4000000'")
    root = Path(__file__).resolve().parents[1]
    run = subprocess.run([sys.executable, "-m", "sus_cli.cli", "modes", str(path)], capture_output=True, text=True,
                         timeout=60, env={**os.environ, "PYTHONPATH": str(root)})
    assert run.returncode == 1 and run.stderr.count("\n") == 1 and run.stderr.startswith("error: "), run.stderr


def test_absurdly_large_finite_numbers_are_located(tmp_path):
    # 1e308 is finite, but squared in the equilibrium it overflowed into a numpy ValueError (found by fuzzing)
    err = load_error(toy(tmp_path, "m_irm: 8.9", "m_irm: 1e308"))
    assert err.key == "bodies[1].mass" and "number too large" in str(err) and err.line is not None, str(err)
