"""Bad input to the studies as a careless user gives it (found in an audit of sweep, mc and
sensitivity): each is one line naming the flag, or the study file's line and key, exit code 1,
no traceback, and nothing is computed or written first."""

import re

import pytest
from typer.testing import CliRunner

from sus_cli.cli import app
from helpers import one_line_error

cli = CliRunner()


@pytest.mark.parametrize("args, message", [
    (["mc", "quad", "--tolerance", "m3=normal(40,1)", "--samples", "2", "--seed", "-1"], "--seed must be"),
    (["mc", "quad", "--tolerance", "m3=normal(40,1)"], "give --samples N"),
    (["mc", "quad", "--tolerance", "m3=normal(40,1)", "--samples", "2", "--histogram", "f1"], "give --plot"),
    (["mc", "quad", "--tolerance", "m3=normal(40,1)", "--samples", "2", "--limit", "f99>1"],
     "--limit f99>1: unknown output 'f99'"),
    (["sweep", "quad", "--vary", "m3=30:50:2", "--vary", "m3=1:2:2"], "--vary m3 is given twice"),
    (["sweep", "quad", "--vary", "m3=30:50:2", "--what", "tf:x00:x33@1"], "--what tf:x00:x33@1: output 'x33'"),
    (["sweep", "quad", "--vary", "m3=30:50:2", "--what", "coupling:F_yaw3:pitch3/x3@1"],
     "x3 does not respond to F_yaw3 at 1 Hz"),
])
def test_bad_command_lines(args, message):
    assert message in one_line_error(cli.invoke(app, args))


def test_an_unknown_limit_writes_nothing(tmp_path):
    out = tmp_path / "mc.csv"
    one_line_error(cli.invoke(app, ["mc", "quad", "--tolerance", "m3=normal(40,1)", "--samples", "2",
                                    "--limit", "f99>1", "-o", str(out)]))
    assert list(tmp_path.iterdir()) == []


STUDY = "study: sweep\nmodel: quad\nvary: ['m3=30:50:2']\n"
MC = "study: mc\nmodel: quad\ntolerances: ['m3=normal(40,1)']\nsamples: 2\n"


@pytest.mark.parametrize("text, message", [
    (MC + "seed: -1\n", r"study.yaml:5:1: seed: must be a whole number ≥ 0"),
    ("", r"study.yaml:1:1: the study file is empty"),
    (STUDY + "what: ['tf:x00:x33@1']\n", r"study.yaml:4:\d+: what\[0\]: tf:x00:x33@1: output 'x33'"),
    ("study: sweep\nmodel: nosuch.yaml\nvary: ['m3=30:50:2']\n", r"study.yaml:2:\d+: model: nosuch.yaml: no such"),
    (STUDY + "set: {m33: 4}\n", r"study.yaml:4:\d+: set: .*unknown parameter 'm33'"),
    (STUDY + "without: [torsoin]\n", r"study.yaml:4:\d+: without: unknown term 'torsoin'"),
    (STUDY + "temperature: -4\n", r"study.yaml:4:\d+: temperature: .*positive"),
    (MC + "limits: ['f99>1']\n", r"study.yaml:5:\d+: limits\[0\]: f99>1: unknown output 'f99'"),
    ("study: sweep\nmodel: quad\nvary: ['m3=30:50:2', 'm3=1:2:2']\n", r"study.yaml:3:\d+: vary\[1\]: m3 is given twice"),
])
def test_bad_study_files(tmp_path, text, message):
    path = tmp_path / "study.yaml"
    path.write_text(text)
    kind = "mc" if text.startswith("study: mc") else "sweep"
    line = one_line_error(cli.invoke(app, [kind, "--study", str(path)]))
    assert re.search(message, line), line


def test_a_missing_study_file_is_named_a_study_file(tmp_path):
    line = one_line_error(cli.invoke(app, ["sweep", "--study", str(tmp_path / "nosuch.yaml")]))
    assert "cannot read study file" in line


def test_the_tidy_table_has_the_units_of_the_signals(tmp_path):
    """A force input's TF is in m/N and a noise ASD of x3 in m/√Hz (they were "1" and "1/√Hz")."""
    import csv

    out = tmp_path / "sweep.csv"
    result = cli.invoke(app, ["sweep", "quad", "--vary", "m3=39:40:1", "--what", "tf:F_x3:x3@1", "--what",
                              "noise:pitch3@10", "--what", "coupling:F_x3:pitch3/x3@1", "--what",
                              "coupling:F_yaw3:pitch3/yaw3@1", "--what", "tf:x00:pitch3@1", "-o", str(out)])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(line for line in out.read_text().splitlines() if not line.startswith("#")))
    units = {r["output"]: r["unit"] for r in rows}
    assert units["tf:F_x3:x3@1"] == "m/N" and units["phase:tf:F_x3:x3@1"] == "deg"
    assert units["noise:pitch3@10"] == "rad/√Hz"
    assert units["coupling:F_x3:pitch3/x3@1"] == "rad/m" and units["coupling:F_yaw3:pitch3/yaw3@1"] == "1"
    assert units["tf:x00:pitch3@1"] == "rad/m"


def test_an_unknown_histogram_output_writes_nothing(tmp_path):
    out, plot = tmp_path / "mc.csv", tmp_path / "h.png"
    line = one_line_error(cli.invoke(app, ["mc", "quad", "--tolerance", "m3=normal(40,1)", "--samples", "2",
                                           "--plot", str(plot), "--histogram", "f99", "-o", str(out)]))
    assert "--histogram f99: unknown output" in line
    assert list(tmp_path.iterdir()) == []


def test_the_histogram_axis_has_the_unit(tmp_path, monkeypatch):
    from sus_cli.studies import plots

    labels = []
    real = plots.save_figure
    monkeypatch.setattr(plots, "save_figure", lambda fig, *a, **k: (labels.append(fig.axes[0].get_xlabel()),
                                                                      real(fig, *a, **k)))
    result = cli.invoke(app, ["mc", "quad", "--tolerance", "m3=normal(40,1)", "--samples", "2", "--plot",
                              str(tmp_path / "h.png"), "--histogram", "f1"])
    assert result.exit_code == 0, result.output
    assert labels == ["f1 (Hz)"]


def test_sensitivity_outputs_show_their_units():
    """An output's value sat under the header 'f (Hz)' with no unit (|x3/x00| is m/m, its phase deg)."""
    result = cli.invoke(app, ["sensitivity", "quad", "--params", "m3", "--what", "tf:x00:x3@1"],
                        env={"COLUMNS": "120"})
    assert result.exit_code == 0, result.output
    rows = {line.split("│")[1].strip(): line.split("│")[3].strip() for line in result.stdout.splitlines()
            if line.startswith("│")}
    assert rows["tf:x00:x3@1"] == "m/m" and rows["phase:tf:x00:x3@1"] == "deg"
