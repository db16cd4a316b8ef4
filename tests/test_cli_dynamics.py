"""`sus tf` and `sus noise` through the CLI: contracts, files, and bad input."""

import csv
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from helpers import TUTORIAL
from sus_cli.cli import app

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_tf_json_contract():
    result = run("tf", "quad", "--in", "x00", "--out", "x3", "--out", "pitch3", "--points", "50", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert len(data["frequency"]) == 50
    assert [(r["input"], r["output"], r["unit"]) for r in data["responses"]] == [
        ("x00", "x3", "m/m"), ("x00", "pitch3", "rad/m")]
    r = data["responses"][0]
    z = np.array(r["real"]) + 1j * np.array(r["imag"])
    assert np.allclose(np.abs(z), r["magnitude"]) and np.allclose(np.degrees(np.angle(z)), r["phase"])


def test_tf_table_csv_and_plot(tmp_path):
    result = run("tf", "--in", "x00", "--out", "x3", "--points", "30")
    assert result.exit_code == 0 and "x00 → x3" in result.stdout
    csv_path, png = tmp_path / "tf.csv", tmp_path / "tf.png"
    result = run("tf", TUTORIAL, "--in", "zU - zL", "--out", "zL", "--points", "40",
                 "--csv", csv_path, "--plot", png)
    assert result.exit_code == 0, result.output
    with csv_path.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][0] == "frequency (Hz)" and len(rows) == 41
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_noise_budget_adds_up():
    result = run("noise", "quad", "--out", "x3", "--budget", "--points", "80", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["unit"] == "m/sqrt(Hz)" and data["temperature"] == 290
    total = np.array(data["asd"]) ** 2
    parts = sum(np.array(v) ** 2 for v in data["contributions"].values())
    assert np.allclose(parts, total, rtol=1e-10)
    assert "wire fibre bending" in data["contributions"]


def test_noise_strain_scaling():
    a = json.loads(run("noise", "--out", "x3", "--points", "10", "--json").stdout)
    b = json.loads(run("noise", "--out", "x3", "--points", "10", "--strain", "--arm-length", "3995",
                       "--optics", "4", "--json").stdout)
    assert np.allclose(np.array(b["asd"]), np.array(a["asd"]) * 2 / 3995, rtol=1e-12)
    assert b["unit"] == "1/sqrt(Hz)"


def test_noise_plot(tmp_path):
    png = tmp_path / "noise.png"
    result = run("noise", "--out", "x3", "--budget", "--plot", png, "--points", "100")
    assert result.exit_code == 0, result.output
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("args, message", [
    (["tf", "quad", "--in", "x00", "--out", "x9"], "unknown coordinate 'x9'"),
    (["tf", "quad", "--in", "x00", "--out", "x3*x2"], "not a linear expression"),
    (["tf", "quad", "--in", "x00", "--out", "x3", "--fmin", "10", "--fmax", "1"], "below --fmax"),
    (["tf", "quad", "--in", "x00", "--out", "x3", "--points", "0"], "--points must be positive"),
    (["tf", "quad", "--out", "x3"], "at least one --in"),
    (["noise", "quad"], "--out"),
    (["tf", "quad", "--in", "x00", "--out", "x3", "--plot", "tf.txt"], ".png"),
])
def test_bad_command_line_values(args, message):
    result = run(*args)
    assert result.exit_code == 1
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


BASE = """\
name: lossy
materials:
  steel: {youngs_modulus: 2e11}
losses:
  bad: {structural: -1e-3}
bodies:
  - {id: 1, mass: 1, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.5]}
wires:
  - {name: w, from: {body: "00"}, to: {body: 1}, material: steel, radius: 1e-4,
     length: {loaded: 0.5}, torsion: false, loss: bad}
"""


@pytest.mark.parametrize("old, new, message", [
    ("", "", "loss angle must not be negative (got -0.001)"),
    ("bad: {structural: -1e-3}", "bad: {thermoelastic: unobtainium}", "unknown material 'unobtainium'"),
    ("bad: {structural: -1e-3}", "ok: {structural: 1e-3}", "unknown loss 'bad' (losses: ok)"),
    ("bad: {structural: -1e-3}", "bad: {structural: true}", "needs the material's loss_angle"),
    ("bad: {structural: -1e-3}", "bad: {thermoelastic: true}", "thermoelastic loss needs material 'steel'"),
])
def test_bad_losses(tmp_path, old, new, message):
    path = tmp_path / "lossy.yaml"
    path.write_text(BASE.replace(old, new) if old else BASE)
    result = run("noise", path, "--out", "x1", "--points", "5")
    assert result.exit_code == 1, result.output
    assert message in result.stderr, result.stderr
    assert str(path) in result.stderr


def test_tf_warns_about_a_response_that_is_zero_everywhere():
    result = run("tf", "toy", "--in", "yIM - yIRM", "--out", "zTM", "--points", "20")
    assert result.exit_code == 0
    assert "warning: yIM - yIRM → zTM is zero at every frequency" in result.stderr
    result = run("tf", "toy", "--in", "zIM - zIRM", "--out", "zTM", "--points", "20")
    assert result.exit_code == 0 and "warning" not in result.stderr


def test_tf_table_has_units():
    out = " ".join(run("tf", "quad", "--in", "x00", "--out", "pitch3", "--points", "20").stdout.split())
    assert "f (Hz)" in out and "(rad/m)" in out and "phase (°)" in out


LOSSLESS = """\
name: lossless
bodies:
  - {id: 1, mass: 1, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.5]}
wires:
  - {name: w, from: {body: "00"}, to: {body: 1}, youngs_modulus: 2e11, radius: 1e-4,
     length: {loaded: 0.5}, torsion: false}
"""


def test_noise_warns_when_the_model_has_no_losses(tmp_path):
    path = tmp_path / "lossless.yaml"
    path.write_text(LOSSLESS)
    result = run("noise", path, "--out", "x1", "--points", "5", "--json")
    assert result.exit_code == 0, result.output
    assert "warning: lossless has no losses" in result.stderr
    assert json.loads(result.stdout)["asd"] == [0.0] * 5
    assert "no losses" in run("noise", "quad", "--out", "x3", "--points", "5", "--without", "losses").stderr
    assert "warning" not in run("noise", "quad", "--out", "x3", "--points", "5").stderr


def test_noise_strain_states_arm_length_and_optics(tmp_path):
    data = json.loads(run("noise", "--out", "x3", "--points", "5", "--strain", "--arm-length", "3000",
                          "--optics", "2", "--json").stdout)
    assert data["strain"] is True and data["arm_length"] == 3000 and data["optics"] == 2
    table = " ".join(run("noise", "--out", "x3", "--points", "5", "--strain", "--arm-length", "3000",
                         "--optics", "2").stdout.split())
    assert "strain for 2 optics, 3000 m arms" in table and "1/sqrt(Hz)" in table
    plain = " ".join(run("noise", "--out", "x3", "--points", "5").stdout.split())
    assert "290 K" in plain and "m/sqrt(Hz)" in plain and "strain" not in plain


def test_noise_temperature():
    a = json.loads(run("noise", "--out", "x3", "--points", "5", "--json").stdout)
    b = json.loads(run("noise", "--out", "x3", "--points", "5", "--json", "--temperature", "72.5").stdout)
    assert b["temperature"] == 72.5
    assert np.allclose(np.array(b["asd"]) ** 2, np.array(a["asd"]) ** 2 * 72.5 / a["temperature"], rtol=1e-10)
    bad = run("noise", "--out", "x3", "--temperature", "-1")
    assert bad.exit_code == 1 and "--temperature must be positive" in bad.stderr


def test_noise_refuses_two_outputs_instead_of_dropping_one():
    result = run("noise", "quad", "--out", "x3", "--out", "y3")
    assert result.exit_code == 1 and "one --out per run (got 2: x3, y3)" in result.stderr
