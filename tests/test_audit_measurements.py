"""Measurement CSVs with mistakes a careless user makes (found in an audit of sus compare and
sus fit): one line naming the file and line, exit code 1."""

import pytest
from typer.testing import CliRunner

from sus_cli.cli import app

cli = CliRunner()


@pytest.mark.parametrize("text, message", [
    ("frequency,real,imag\n1,2,3\n1.5,2,3,4\n", "c.csv:3:9: 4 cells, but the header (line 1) names 3 columns"),
    ("frequency,real,imag\n1,2,3\n2,0,0\n", "c.csv:3: a measured transfer function of 0 has no logarithm"),
    ("frequency,magnitude,phase\n1,0,0\n", "c.csv:2: a measured transfer function of 0"),
])
@pytest.mark.parametrize("command", [["compare"], ["fit", "--free", "m3"]])
def test_bad_transfer_function_csv(tmp_path, monkeypatch, text, message, command):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.csv").write_text(text)
    result = cli.invoke(app, [command[0], "quad", "--measured", "c.csv", "--in", "x00", "--out", "x3", *command[1:]])
    assert result.exit_code == 1 and "Traceback" not in result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {message}"), lines


def test_mode_comparison_numbers_are_whole_on_80_columns():
    """The compare table had eight bordered columns: on an 80-column terminal rich cut the
    numbers to '0.3258…' and '+0.000…'."""
    from pathlib import Path

    modes = Path(__file__).parents[1] / "docs" / "measurements" / "quad_modes.yaml"
    result = cli.invoke(app, ["compare", "quad", "--measured", str(modes)], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    body = result.stdout.split("\n", 1)[1]   # the title may be cut (it names the file)
    assert "…" not in body and "+0.000535" in body and "0.325845" in body


def test_mc_output_names_are_whole_on_80_columns():
    result = cli.invoke(app, ["mc", "quad", "--tolerance", "m3=normal(40,0)", "--samples", "1", "--what",
                              "coupling:F_yaw3:pitch3/yaw3@1"], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    assert "…" not in result.stdout
    assert "coupling:F_yaw3:pitch3/yaw3@1" in "".join(line.split("│")[1].strip() for line in result.stdout.splitlines()
                                                     if line.startswith("│"))
