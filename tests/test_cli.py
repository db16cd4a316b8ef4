"""The command line through typer's CliRunner: output contracts and every bad-input case."""

import json
import re
import textwrap

import pytest
from typer.testing import CliRunner

from helpers import TUTORIAL
from sus_cli.cli import app

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_modes_json_contract():
    result = run("modes", "quad", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["model"] == "quad"
    assert len(data["coordinates"]) == 24 and "x3" in data["coordinates"]
    modes = data["modes"]
    assert [m["index"] for m in modes] == list(range(1, 25))
    freqs = [m["frequency"] for m in modes]
    assert freqs == sorted(freqs)
    for m in modes:
        assert set(m["shape"]) == set(data["coordinates"])
        assert sum(v * v for v in m["shape"].values()) == pytest.approx(1.0)
        for d in m["dominant"]:
            assert abs(d["amplitude"]) >= 0.3
            assert d["amplitude"] == pytest.approx(m["shape"][d["coordinate"]])


def test_modes_table_default_model():
    result = run("modes")
    assert result.exit_code == 0
    assert "Normal modes of quad" in result.stdout
    assert re.search(r"pitch3\([+-]0\.\d+\)", result.stdout)


def test_modes_threshold_and_set():
    a = json.loads(run("modes", TUTORIAL, "--json", "--threshold", "0.9").stdout)
    assert all(abs(d["amplitude"]) >= 0.9 for m in a["modes"] for d in m["dominant"])
    b = json.loads(run("modes", TUTORIAL, "--json", "--set", "m_lower=3").stdout)
    assert b["modes"][-1]["frequency"] != a["modes"][-1]["frequency"]


def test_equilibrium_json_contract():
    result = run("equilibrium", "quad", "--json")
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert {"coordinates", "floats", "tensions", "residual"} <= set(data)
    assert len(data["tensions"]) == 14
    assert data["residual"] < 1e-8
    assert data["coordinates"]["z3"] < data["coordinates"]["z2"] < data["coordinates"]["z0"]


def test_validate_summary():
    result = run("validate", "quad")
    assert result.exit_code == 0
    assert "24 vars, 6 floats, 6 params" in result.stdout
    data = json.loads(run("validate", TUTORIAL, "--json").stdout)
    assert data["coordinates"] == {"var": 12, "float": 3, "param": 6}
    assert data["dampers"] == ["damper eddy"]


def test_help_has_examples():
    for command in ("modes", "equilibrium", "validate"):
        result = run(command, "--help")
        assert result.exit_code == 0
        assert "Example: sus " in result.stdout


GOOD = """\
name: bad
parameters:
  m: 2.0
  L: 0.5
bodies:
  - id: 1
    mass: m
    inertia: [0.01, 0.01, 0.01]
    position: [0, 0, -L]
wires:
  - name: w
    from: {body: "00"}
    to: {body: 1}
    youngs_modulus: 2e11
    radius: 1e-4
    length: {loaded: L}
    torsion: false
"""


def write(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize("old, new, where, message", [
    ("  m: 2.0\n", "  m: [2.0\n", None, "YAML syntax error"),
    ("name: bad\n", "name: bad\ncolour: red\n", ":2:1: colour:", "unknown key 'colour'"),
    ("    mass: m\n", "    mass: [1, 2]\n", ":7:5: bodies[0].mass:", "valid number"),
    ("    mass: m\n", "", ":6:5: bodies[0].mass:", "missing required key 'mass'"),
    ('    to: {body: 1}\n', '    to: {body: 7}\n', ":13:", "unknown body '7'"),
    ("  L: 0.5\n", "  L: 2 * m2\n  m2: L\n", ":4:3: parameters.L:", "parameter cycle"),
    ("  L: 0.5\n", "  L: 0.5 * q\n", ":4:3: parameters.L:", "undefined name 'q'"),
    ("  m: 2.0\n", "  m: -2.0\n", ":7:5: bodies[0].mass:", "mass must be positive (got -2)"),
    ("    length: {loaded: L}\n", "    length: {loaded: -1}\n", ":16:", "wire length must be positive"),
    ('    to: {body: 1}\n', '    to: {body: 1, at: [0, 0, L]}\n', ":11:5: wires[0]:", "wire has zero length"),
    ("    inertia: [0.01, 0.01, 0.01]\n", "    inertia: [[1, 2, 0], [2, 1, 0], [0, 0, 1]]\n", ":8:5: bodies[0].inertia:",
     "positive definite"),
    ("    radius: 1e-4\n", "", ":11:5: wires[0]:", "exactly one of 'radius'"),
    ("    youngs_modulus: 2e11\n", "    material: unobtainium\n", ":14:5: wires[0].material:", "unknown material"),
])
def test_bad_input_gives_one_line_with_position(tmp_path, old, new, where, message):
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new, 1))
    before = path.read_text()
    result = run("modes", path)
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"error: {path}")
    if where:
        assert where in lines[0], lines[0]
    assert message in lines[0]
    assert "Traceback" not in result.output
    assert path.read_text() == before  # nothing the user had is touched


def test_good_fixture_is_good(tmp_path):
    assert run("modes", write(tmp_path, GOOD)).exit_code == 0


def test_unknown_bundled_model():
    result = run("modes", "qaud")
    assert result.exit_code == 1
    assert "unknown model 'qaud'" in result.stderr and "quad" in result.stderr


def test_bad_set_value():
    result = run("modes", "quad", "--set", "nonsense=1")
    assert result.exit_code == 1 and "unknown parameter 'nonsense'" in result.stderr
    result = run("modes", "quad", "--set", "m3")
    assert result.exit_code == 1 and "NAME=VALUE" in result.stderr


def test_debug_shows_the_traceback():
    result = run("modes", "qaud", "--debug")
    assert result.exit_code == 1 and result.exception is not None


def test_body_without_elastic_path_warns_and_shows_zero_modes(tmp_path):
    text = GOOD + textwrap.dedent("""\
    """)
    text = text.replace("wires:", "  - {id: loose, mass: 1, inertia: [0.01, 0.01, 0.01], position: [0, 0.5, -0.5]}\nwires:")
    result = run("modes", write(tmp_path, text), "--json")
    assert result.exit_code == 0, result.output
    assert "no elastic path to the support for bodies loose" in result.stderr
    data = json.loads(result.stdout)
    zero = [m for m in data["modes"] if m["zero"]]
    # the loose body's 6, plus pitch, roll and yaw of the body hung at its COM without torsion
    assert len(zero) == 6 + 3
    assert all(m["frequency"] == 0.0 for m in zero)


def test_unstable_equilibrium_is_reported(tmp_path):
    """An inverted pendulum: a body held up by a spring hinge below its COM, too soft in pitch."""
    text = """\
    name: inverted
    bodies:
      - {id: 1, mass: 1.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, 0.5]}
    springs:
      - name: hinge
        from: {body: "00"}
        to: {body: 1, at: [0, 0, -0.5]}
        stiffness: [1e6, 1e6, 1e6, 1e3, 1.0, 1.0]
        preload: [0, 0, 9.81, 0, 0, 0]
    """
    result = run("modes", write(tmp_path, text))
    assert result.exit_code == 1
    assert "unstable" in result.stderr and ("pitch1" in result.stderr or "x1" in result.stderr)


def test_mode_shape_per_body():
    modes = json.loads(run("modes", "quad", "--json").stdout)["modes"]
    result = run("modes", "quad", "--shape", "2", "--json")
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["index"] == 2 and set(data["shape"]) == {"0", "1", "2", "3"}
    assert data["shape"]["3"]["x"] == pytest.approx(modes[1]["shape"]["x3"])
    table = run("modes", "quad", "--shape", "2")
    assert "test mass" in table.stdout and "pitch" in table.stdout
    bad = run("modes", "quad", "--shape", "0")
    assert bad.exit_code == 1 and "--shape must be between 1 and 24" in bad.stderr


def test_validate_lists_every_schema_error(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: bad\ncolour: red\nbodies:\n  - {id: 1, mass: [1], inertia: [1, 1, 1], position: [0, 0, 0]}\n"
                    "  - {id: 2, inertia: [1, 1, 1], position: [0, 0, 0]}\n")
    result = run("validate", path)
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert [ln.split(": ")[1].split(":")[1] for ln in lines] == ["2", "4", "5"]   # in file order
    assert "unknown key 'colour'" in lines[0] and "missing required key 'mass'" in lines[2]
    # other commands stop at the first
    assert len(run("modes", path).stderr.strip().splitlines()) == 1
