"""SUMCON save files and sus import sumcon as a careless user uses them (an audit): one-line
errors naming the file (and line), exit code 1, nothing written."""

import gzip
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sus_cli.cli import app
from helpers import one_line_error

cli = CliRunner()
DATA = Path(__file__).parent / "data" / "sumcon"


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



def test_a_study_file_finds_a_save_file_beside_it(tmp_path, monkeypatch):
    """`model:` in a study file is relative to the study file for SUMCON save files too, as for
    YAML (it was 'not a file and not a bundled model'). A save file's main numbers are named
    parameters (m_IM, L_g_IM_1, ...: tests/test_sumcon_parameters.py), so a sensitivity study runs."""
    import json

    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "fabian_test.m.gz").write_bytes((DATA / "fabian_test.m.gz").read_bytes())
    (tmp_path / "sub" / "s.yaml").write_text("study: sensitivity\nmodel: fabian_test.m.gz\nparams: [m_IM]\n")
    monkeypatch.chdir(tmp_path)
    for argv in (["sensitivity", "sub/fabian_test.m.gz", "--params", "m_IM"], ["sensitivity", "--study", "sub/s.yaml"]):
        result = cli.invoke(app, argv + ["--json"])
        assert result.exit_code == 0, result.output
        assert list(json.loads(result.stdout)["modes"][0]["difference"]) == ["m_IM"]


def test_a_parameter_named_twice_is_one_column():
    import json

    result = cli.invoke(app, ["sensitivity", "quad", "--params", "m3", "--params", "m3", "--json"])
    assert result.exit_code == 0, result.output
    assert list(json.loads(result.stdout)["modes"][0]["difference"]) == ["m3"]


def test_fit_of_a_save_file_names_its_parameters():
    line = one_line_error(cli.invoke(app, ["fit", str(DATA / "fabian_test.m.gz"), "--measured",
                                           str(DATA.parents[2] / "docs" / "measurements" / "quad_modes.yaml"),
                                           "--free", "m1"]))
    assert "the model has no parameter 'm1' (it has m_IM, Ixx_IM," in line


def test_check_of_several_files_names_each_error_once(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = gzip.decompress((DATA / "fabian_test.m.gz").read_bytes()).decode()
    (tmp_path / "cut.m").write_text(text[:3000])
    result = cli.invoke(app, ["import", "sumcon", "cut.m", "nosuch.m", str(DATA / "fabian_test.m.gz"), "--check"])
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert "cut.m: cut.m:" not in result.output and "cut.m:51:23: file ends" in result.output
    assert "nosuch.m: cannot read SUMCON save file: No such file or directory\n" in result.output
    assert "[Errno" not in result.output and "reproduced" in result.output


def test_a_model_without_parameters_says_so():
    """The SUMCON JSON extraction has no parameters: sensitivity and fit say so in one line."""
    json_model = str(DATA.parent / "kagra_typebp_pr3.json")
    line = one_line_error(cli.invoke(app, ["sensitivity", json_model]))
    assert "kagra_typebp_pr3.json has no parameters to differentiate by" in line
    line = one_line_error(cli.invoke(app, ["fit", json_model, "--measured",
                                           str(DATA.parents[2] / "docs" / "measurements" / "quad_modes.yaml"),
                                           "--free", "m1"]))
    assert "the model has no parameters" in line and "(it has ," not in line
