"""Pictures are drawn headless (Agg) and written as real, non-empty images."""

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app
from sus_cli.mechanics.kinematics import Context
from sus_cli.report.plots3d import default_scale, mode_displacement, scene, extent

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
    from PIL import Image

    frames = Image.open(tmp_path / "m3.gif")
    assert frames.size == (500, 550) and frames.n_frames == 24   # 5 x 5.5 in at 100 dpi, 24 frames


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
    _, span = extent(sc)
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


# --- Bode plots and budgets, drawn directly -------------------------------------------

def _lines(fig_axes):
    return [line for line in fig_axes.get_lines()]


@pytest.fixture
def captured(monkeypatch):
    """The figures plots.py saves (kept open for inspection)."""
    from sus_cli.report import plots

    figs = []
    real = plots.save_figure

    def keep(fig, path, **kw):
        figs.append(fig)
        return real(fig, path, **kw)

    monkeypatch.setattr(plots, "save_figure", keep)
    return figs


def test_bode_units_unwrapped_phase_and_zero_curves(tmp_path, captured):
    from sus_cli.report import plots

    f = np.logspace(-1, 1, 200)
    s = 2j * np.pi * f
    w0 = 2 * np.pi
    h = (w0**2 / (s**2 + 0.5 * w0 * s + w0**2)) ** 3  # three pole pairs: phase to -540°
    responses = [{"input": "a", "output": "b", "unit": "m/m", "value": h},
                 {"input": "a", "output": "c", "unit": "m/m", "value": np.zeros_like(h)}]
    path = plots.bode(tmp_path / "bode.png", f, responses, "test")
    assert path.read_bytes()[:4] == b"\x89PNG"
    ax_mag, ax_ph = captured[0].axes
    assert ax_mag.get_ylabel() == "magnitude (m/m)"
    assert len(ax_mag.get_lines()) == 1 and len(ax_mag.get_legend().get_texts()) == 1
    assert any("identically zero" in t.get_text() and "a → c" in t.get_text() for t in ax_mag.texts)
    phase = ax_ph.get_lines()[0].get_ydata()
    assert phase[-1] == pytest.approx(-540, abs=15) and np.all(np.abs(np.diff(phase)) < 90)
    lo, hi = ax_ph.get_ylim()
    assert lo <= phase.min() and hi >= phase.max() and hi - lo < 900
    assert all(t % 90 == 0 for t in ax_ph.get_yticks())


def test_bode_mixed_units_and_all_zero(tmp_path, captured):
    from sus_cli.report import plots

    f = np.logspace(-1, 1, 50)
    one = np.ones_like(f, dtype=complex)
    plots.bode(tmp_path / "a.png", f, [{"input": "a", "output": "b", "unit": "m/m", "value": one},
                                       {"input": "a", "output": "p", "unit": "rad/m", "value": -one}], "t")
    assert "legend" in captured[0].axes[0].get_ylabel()
    plots.bode(tmp_path / "z.png", f, [{"input": "a", "output": "b", "unit": "m/m", "value": 0 * one}], "t")
    ax = captured[1].axes[0]
    assert not ax.get_lines() and any("identically zero" in t.get_text() for t in ax.texts)


def test_budget_others_style_range_and_hidden_contributions(tmp_path, captured):
    from sus_cli.report import plots

    f = np.logspace(0, 3, 100)
    parts = {f"c{k}": 1e-18 / f * (k + 1) for k in range(10)}
    parts["tiny"] = 1e-40 * np.ones_like(f)  # far below the visible range
    total = np.sqrt(sum(a**2 for a in parts.values()))
    plots.budget(tmp_path / "b.png", f, total, parts, "m/sqrt(Hz)", "budget", top=8)
    ax = captured[0].axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    others = next(line for name, line in lines.items() if "others" in name)
    assert others.get_label().startswith("3 others") and others.get_linestyle() == "--"
    colours = [line.get_color() for name, line in lines.items() if name.startswith("c")]
    assert len(colours) == 8 and others.get_color() not in colours and len(set(colours)) == 8
    assert "tiny" not in lines
    lo, hi = ax.get_ylim()
    assert lo == pytest.approx(total.min() * 1e-3) and total.max() < hi < 10 * total.max()


def test_plot_writers_refuse_to_overwrite(tmp_path):
    from sus_cli.errors import UsageError
    from sus_cli.report import plots, plots3d

    f = np.logspace(0, 1, 10)
    path = tmp_path / "p.png"
    path.write_bytes(b"old")
    r = [{"input": "a", "output": "b", "unit": "m/m", "value": np.ones(10, dtype=complex)}]
    toy = sus_cli.load_model("toy")
    for write in (lambda **kw: plots.bode(path, f, r, "t", **kw),
                  lambda **kw: plots.budget(path, f, np.ones(10), {}, "m", "t", **kw),
                  lambda **kw: plots3d.plot(toy, path, **kw)):
        with pytest.raises(UsageError, match="force=True"):
            write()
        assert path.read_bytes() == b"old"
        write(force=True)
        assert path.read_bytes()[:4] == b"\x89PNG"
        path.write_bytes(b"old")
    gif = tmp_path / "m.gif"
    gif.write_bytes(b"old")
    with pytest.raises(UsageError, match="force=True"):
        plots3d.animate(toy, gif, 1, frames=2)
    assert gif.read_bytes() == b"old"


@pytest.mark.parametrize("name, count", [("quad", 6), ("quad-lite", 6), ("quad-full", 6), ("triple", 6), ("toy", 0)])
def test_blades_are_found_and_drawn_at_their_tips(name, count):
    from sus_cli.report.plots3d import blades

    model = sus_cli.load_model(name)
    found = blades(model)
    assert len(found) == count == len(model.compiled.blades)
    sc = scene(model, model.equilibrium().x)
    assert len(sc["blades"]) == count
    x = model.equilibrium().x
    for (root, tip), plate in zip(found, sc["blades"]):
        # the plate ends at the blade's tip frame; its root edge is level with it (flat under load)
        ctx = Context(x, list(tip.deps), model.compiled.order)
        assert plate.shape == (3, 3) and np.allclose(plate[2], tip.pose(ctx)[0].val)
        assert plate[0][2] == pytest.approx(plate[2][2], abs=1e-6)


def test_axis_names_follow_the_model_frame():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sus_cli.report.plots3d import label_axes

    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    label_axes(ax, np.zeros(3), 1.0, "virgo", 22, -55)
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("z (m)", "x (m)", "y (m)")
    label_axes(ax, np.zeros(3), 1.0, "ligo", 5, 0)  # front: x points at the viewer
    assert "towards viewer" in ax.get_xlabel() and ax.get_ylabel() == "y (m)"
    # side (azimuth −90°): the viewer looks from −y, so +y points away from them
    label_axes(ax, np.zeros(3), 1.0, "ligo", 5, -90)
    assert ax.get_ylabel() == "y (away from viewer)" and ax.get_xlabel() == "x (m)"
    # the camera really is on the −y side: a point at −y projects nearer than one at +y
    from mpl_toolkits.mplot3d import proj3d
    ax.view_init(5, -90)
    fig.canvas.draw()
    near = proj3d.proj_transform(0, -1, 0, ax.get_proj())[2]
    far = proj3d.proj_transform(0, 1, 0, ax.get_proj())[2]
    assert near < far
    plt.close(fig)


@pytest.mark.parametrize("view", [(30, -40), (30, 40), (45, 130), (20, -60)])
def test_a_custom_views_axis_labels_stay_inside_the_picture(tmp_path, captured, view):
    # at 30,-40 the z label stood beyond the right edge (tight_layout does not see 3-D axis labels):
    # every axis label and tick label of an ELEV,AZIM view lies within the figure
    from sus_cli.report import plots3d

    plots3d.plot(sus_cli.load_model("quad"), tmp_path / "v.png", views=[view])
    fig = captured[-1]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    ax = fig.axes[0]
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        texts = [axis.label] + [t.label1 for t in axis.get_major_ticks() if t.label1.get_text()]
        for text in texts:
            if not text.get_text():
                continue
            extent = text.get_window_extent(renderer)
            assert box.x0 <= extent.x0 and extent.x1 <= box.x1 and box.y0 <= extent.y0 and extent.y1 <= box.y1, \
                (view, text.get_text(), extent, box)
