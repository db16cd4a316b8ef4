"""Pictures are drawn headless (Agg) and written as real, non-empty images."""

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app
from sus_cli.report.plots3d import default_scale, mode_displacement, scene, _extent

runner = CliRunner()


@pytest.mark.parametrize("args, name", [
    (["plot", "quad", "--mode", "1"], "quad_mode1.png"),
    (["plot", "toy"], "toy.png"),
    (["plot", "triple", "--mode", "2", "--view", "iso", "--view", "30,-40", "--out", "t.png"], "t.png"),
])
def test_plot_writes_an_image(tmp_path, monkeypatch, args, name):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    data = (tmp_path / name).read_bytes()
    assert data[:4] == b"\x89PNG" and len(data) > 20_000


def test_animation(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["plot", "toy", "--mode", "3", "--animate", "m3.gif", "--out", "m3.png"])
    assert result.exit_code == 0, result.output
    gif = (tmp_path / "m3.gif").read_bytes()
    assert gif[:6] in (b"GIF89a", b"GIF87a") and len(gif) > 20_000


@pytest.mark.parametrize("args, message", [
    (["plot", "quad", "--mode", "99"], "between 1 and 24"),
    (["plot", "quad", "--animate", "x.gif"], "--animate needs --mode"),
    (["plot", "quad", "--mode", "1", "--view", "sideways"], "--view 'sideways'"),
    (["plot", "quad", "--out", "x.txt"], ".png"),
])
def test_bad_plot_options(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, args)
    assert result.exit_code == 1 and message in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_scene_geometry_matches_the_equilibrium():
    quad = sus_cli.load_model("quad")
    eq = quad.equilibrium()
    sc = scene(quad, eq.x)
    # the fibres run between the PUM and the test mass, 0.6 m long
    lengths = [np.linalg.norm(p2 - p1) for p1, p2 in sc["wires"]]
    assert lengths[-1] == pytest.approx(0.6, rel=1e-9)
    assert sc["bodies"][3]["origin"][2] == pytest.approx(eq.x[quad.compiled.index["z3"]])
    # the default amplitude moves the fastest body point by 4 % of the model's size
    mode = quad.modes()[0]
    v = mode_displacement(quad, mode)
    _, span = _extent(sc)
    assert 0 < default_scale(quad, v, span) * np.abs(mode.shape).max() < 1


def test_plot_json(tmp_path, monkeypatch):
    import json

    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["plot", "quad", "--mode", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["files"] == ["quad_mode2.png"] and data["mode"] == 2
    assert data["frequency"] == pytest.approx(sus_cli.load_model("quad").modes()[1].frequency)
    assert data["amplitude"] > 0
