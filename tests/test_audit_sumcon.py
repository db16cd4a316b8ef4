"""SUMCON save files and sus import sumcon as a careless user uses them (an audit): one-line
errors naming the file (and line), exit code 1, nothing written."""

import gzip
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sus_cli.cli import app

cli = CliRunner()
DATA = Path(__file__).parent / "data" / "sumcon"


def one_line_error(result) -> str:
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    return lines[0]


def test_output_that_is_not_yaml_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    line = one_line_error(cli.invoke(app, ["import", "sumcon", str(DATA / "fabian_test.m.gz"), "-o", "a.txt"]))
    assert "-o a.txt" in line and ".yaml" in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", [["modes"], ["import", "sumcon", "--check"], ["import", "sumcon", "-o", "x.yaml"]])
def test_a_truncated_save_file_is_located(tmp_path, monkeypatch, command):
    monkeypatch.chdir(tmp_path)
    text = gzip.decompress((DATA / "fabian_test.m.gz").read_bytes()).decode()
    (tmp_path / "cut.m").write_text(text[:3000])
    argv = [*command[:2], "cut.m", *command[2:]] if command[0] == "import" else [command[0], "cut.m"]
    line = one_line_error(cli.invoke(app, argv))
    assert line.startswith("error: cut.m:") and "truncated" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.m"]
