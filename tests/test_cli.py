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


# --- one set of flag names, --force, --csv, --version, help ------------------------------

def test_version_and_bundled_models_in_help():
    import sus_cli
    from sus_cli.model.files import bundled_models

    result = run("--version")
    assert result.exit_code == 0 and result.stdout.strip() == f"sus {sus_cli.__version__}"
    for command in ("modes", "tf", "export"):
        text = " ".join(run(command, "--help").stdout.split())
        for name in bundled_models():
            assert name in text, (command, name)


def test_every_command_help_has_an_example():
    import typer.main

    for name, command in typer.main.get_command(app).commands.items():
        assert "Example: sus " in (command.epilog or ""), name
        assert run(name, "--help").exit_code == 0


@pytest.mark.parametrize("args", [
    ["modes", "quad", "--csv", "-"],
    ["equilibrium", "quad", "--csv", "-"],
])
def test_csv_to_stdout_with_units(args):
    import csv
    import io

    result = run(*args)
    assert result.exit_code == 0, result.output
    rows = list(csv.reader(io.StringIO(result.stdout)))
    header = rows[0]
    if args[0] == "modes":
        assert header[:2] == ["mode", "frequency (Hz)"] and "x3 (m)" in header and "pitch3 (rad)" in header
        assert len(rows) == 1 + 24
    else:
        assert header == ["coordinate", "kind", "value", "unit", "nominal", "residual", "residual unit"]
        assert len(rows) == 1 + 24 + 6 and {r[3] for r in rows[1:]} == {"m", "rad"}


def test_csv_file_and_force(tmp_path):
    target = tmp_path / "modes.csv"
    target.write_text("mine\n")
    result = run("modes", "quad", "--csv", target)
    assert result.exit_code == 1 and result.stderr.strip().splitlines() == [
        f"error: {target} exists: use --force to overwrite it"]
    assert target.read_text() == "mine\n" and result.stdout == ""   # refused before any work
    result = run("modes", "quad", "--csv", target, "--force")
    assert result.exit_code == 0 and target.read_text().startswith("mode,frequency (Hz)")
    assert "Normal modes of quad" in result.stdout      # a file does not hide the table


@pytest.mark.parametrize("args, name", [
    (["tf", "quad", "--in", "x00", "--out", "x3", "--points", "5", "--csv"], "tf.csv"),
    (["tf", "quad", "--in", "x00", "--out", "x3", "--points", "5", "--plot"], "tf.png"),
    (["noise", "quad", "--out", "x3", "--points", "5", "--plot"], "noise.png"),
    (["noise", "quad", "--out", "x3", "--points", "5", "--csv"], "noise.csv"),
    (["plot", "toy", "-o"], "toy.png"),
    (["export", "toy", "-o"], "toy.m"),
    (["equilibrium", "toy", "--csv"], "eq.csv"),
])
def test_every_writer_refuses_an_existing_file_unless_force(tmp_path, args, name):
    target = tmp_path / name
    target.write_bytes(b"mine")
    result = run(*args, target)
    assert result.exit_code == 1 and "exists: use --force" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and target.read_bytes() == b"mine"
    result = run(*args, target, "--force")
    assert result.exit_code == 0, result.output
    assert target.stat().st_size > 100 and f"wrote {target}" in result.stderr


def test_missing_directory_is_refused_before_work(tmp_path):
    result = run("tf", "quad", "--in", "x00", "--out", "x3", "--plot", tmp_path / "no" / "tf.png")
    assert result.exit_code == 1 and "no such directory" in result.stderr


def test_json_and_csv_to_stdout_conflict():
    result = run("modes", "quad", "--json", "--csv", "-")
    assert result.exit_code == 1 and "choose one" in result.stderr


def test_export_new_flags(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run("export", "quad-lite", "--format", "matlab", "-o", "q.npz", "--in", "x00", "--in", "F_x3",
                 "--out", "x3")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "quad_lite_ss.m").stat().st_size > 0 and (tmp_path / "q.npz").stat().st_size > 0
    assert "2 inputs, 1 outputs" in result.stderr and "deprecated" not in result.stderr   # x00 (a displacement) and F_x3
    data = json.loads(run("export", "toy", "--json", "--in", "zIM", "--out", "zTM").stdout)
    assert data["InputName"] == ["F_zIM"] and data["OutputName"] == ["zTM"]
    bad = run("export", "quad", "--in", "F_x9", "-o", "x.m")
    assert bad.exit_code == 1 and "--in" in bad.stderr and "unknown coordinate" in bad.stderr
    assert not (tmp_path / "x.m").exists()
    assert "--format fancy" in run("export", "quad", "--format", "fancy").stderr
    assert ".m, .mat, .json or .npz" in run("export", "quad", "-o", "quad.txt").stderr


@pytest.mark.parametrize("args, note, files", [
    (["export", "quad", "--matlab"], "sus export --matlab [FILE] is deprecated", ["quad_ss.m"]),
    (["export", "quad", "--mat", "a.mat", "--npz"], "--npz [FILE] is deprecated", ["a.mat", "quad_ss.npz"]),
    (["export", "quad", "--json", "s.json"], "--json [FILE] is deprecated", ["s.json"]),
    (["export", "quad", "--matlab", "--inputs", "x00", "--outputs", "x3"], "--inputs is deprecated", ["quad_ss.m"]),
    (["plot", "toy", "--out", "t.png"], "sus plot --out FILE is deprecated", ["t.png"]),
])
def test_old_spellings_still_work_with_a_note(tmp_path, monkeypatch, args, note, files):
    monkeypatch.chdir(tmp_path)
    result = run(*args)
    assert result.exit_code == 0, result.output
    assert note in result.stderr and "next release" in result.stderr
    for name in files:
        assert (tmp_path / name).stat().st_size > 0


def test_bare_json_prints_the_state_space_with_old_outputs():
    result = run("export", "toy", "--json", "--outputs", "zTM")
    assert result.exit_code == 0 and json.loads(result.stdout)["OutputName"] == ["zTM"]
    assert "--outputs is deprecated" in result.stderr


def test_units_on_printed_numbers():
    eq = run("equilibrium", "quad").stdout
    assert re.search(r"largest residual force/torque: \S+ N or N·m", eq)
    assert "unit" in eq and "tension (N)" in " ".join(eq.split())


def test_library_messages_name_the_flag():
    from sus_cli.cli import flag_names

    assert flag_names("input 'x9': unknown coordinate 'x9'") == "--in 'x9': unknown coordinate 'x9'"
    assert flag_names("output 'x9': unknown coordinate") == "--out 'x9': unknown coordinate"
    assert flag_names("fmin must be below fmax (got 10 >= 1)") == "--fmin must be below --fmax (got 10 >= 1)"
    assert flag_names("--inputs 'x': a support input") == "--in 'x': a support input"
    assert flag_names("models/x.yaml:3:1: input") == "models/x.yaml:3:1: input"
    # a message about a model file keeps its file name and keys, whatever they are called
    assert flag_names("input.yaml:3:5: bodies[0].inertia: missing", located=True) == \
        "input.yaml:3:5: bodies[0].inertia: missing"
    assert flag_names("q.yaml: parameters.fmin: bad", located=True) == "q.yaml: parameters.fmin: bad"
    assert flag_names("q.yaml: override m3: undefined name 'abc'", located=True) == \
        "q.yaml: --set m3: undefined name 'abc'"
    assert flag_names("without: unknown term 'x'") == "--without: unknown term 'x'"
    assert flag_names("q.yaml: override of unknown parameter 'n'") == "q.yaml: --set names unknown parameter 'n'"
    assert flag_names("expected NAME=VALUE, got 'm3'") == "--set expects NAME=VALUE, got 'm3'"


def test_missing_file_falls_back_to_the_bundled_model_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run("modes", "quad.yaml")
    assert result.exit_code == 0, result.output
    assert "Normal modes of quad" in result.stdout
    warnings = [ln for ln in result.stderr.splitlines() if ln.startswith("warning: ")]
    assert any("quad.yaml" in ln and "bundled" in ln for ln in warnings), result.stderr


@pytest.mark.parametrize("args, message", [
    (["modes", "quad", "--bogus"], "No such option: --bogus (see sus modes --help)"),
    (["tf", "quad", "--points", "abc"], "Invalid value for '--points'"),
    (["plot", "quad", "--mode"], "Option '--mode' requires an argument. (see sus plot --help)"),
    (["bogus"], "No such command 'bogus'"),
])
def test_command_line_mistakes_are_one_line(args, message):
    result = run(*args)
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], result.stderr


def test_warnings_found_at_equilibrium_are_shown():
    result = run("modes", "quad", "--set", "r3=5e-5")
    assert result.exit_code == 0
    assert any(ln.startswith("warning: ") and "breaking strength" in ln for ln in result.stderr.splitlines())


def test_a_model_file_named_like_a_flag_keeps_its_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "input.yaml").write_text("name: x\nbodies:\n  - {id: 1, mass: 1, position: [0, 0, -1]}\n")
    result = run("modes", "input.yaml")
    assert result.exit_code == 1
    assert result.stderr.startswith("error: input.yaml:3:5: bodies[0].inertia: missing required key 'inertia'")
