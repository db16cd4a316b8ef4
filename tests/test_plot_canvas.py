"""The canvas pictures are drawn on (report/plot_canvas.py): its PNG encoder against
matplotlib's own writer (PIL), its quick import against matplotlib's plain one, and the
3-D picture's batched wires and built ticks against the scene and matplotlib's locator.
No timing here: benchmarks/bench_modes.py measures the commands."""

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import sus_cli
from sus_cli.report import plot_canvas, plots3d

ROOT = Path(__file__).resolve().parents[1]


def _pixels(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


def _sample_figure(width=3.0, height=2.0):
    fig = plot_canvas.new_figure(width, height)
    ax = fig.add_subplot()
    x = np.linspace(0, 10, 200)
    ax.plot(x, np.sin(x), label="sin")
    ax.fill_between(x, 0, np.cos(x), alpha=0.3)
    ax.set_title("α → β")   # text outside Latin-1 in the picture, not in the metadata
    ax.legend()
    return fig


@pytest.mark.parametrize("transparent", [False, True])
def test_png_is_what_matplotlib_writes(transparent):
    """Decoded by PIL, sus's PNG has matplotlib's pixels (opaque: RGB; transparent: RGBA,
    with its alpha), its resolution and its Software text."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = _sample_figure()
    ours, theirs = io.BytesIO(), io.BytesIO()
    fig.savefig(ours, format="png", dpi=97, transparent=transparent, metadata={"Title": "t", "Author": None})
    FigureCanvasAgg(fig)   # matplotlib's own canvas: PIL writes the file
    fig.savefig(theirs, format="png", dpi=97, transparent=transparent, metadata={"Title": "t", "Author": None})
    a, b = _pixels(ours.getvalue()), _pixels(theirs.getvalue())
    assert a.shape == b.shape == (194, 291, 4)
    assert np.array_equal(a, b)
    assert (a[..., 3] < 255).any() == transparent
    image = Image.open(io.BytesIO(ours.getvalue()))
    assert image.mode == ("RGBA" if transparent else "RGB")
    assert image.info["dpi"] == pytest.approx((97, 97), abs=0.01)
    assert image.info["Software"] == f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
    assert image.info["Title"] == "t" and "Author" not in image.info
    image.verify()   # chunk lengths and CRCs


def test_png_options_for_pil_and_other_formats_go_to_matplotlib(tmp_path):
    fig = _sample_figure()
    fig.savefig(tmp_path / "a.png", pil_kwargs={"compress_level": 9})
    fig.savefig(tmp_path / "b.png")
    assert np.array_equal(_pixels((tmp_path / "a.png").read_bytes()), _pixels((tmp_path / "b.png").read_bytes()))
    fig.savefig(tmp_path / "c.pdf")
    fig.savefig(tmp_path / "d.svg")
    assert (tmp_path / "c.pdf").read_bytes()[:5] == b"%PDF-" and b"<svg" in (tmp_path / "d.svg").read_bytes()


def test_encoder_on_odd_images():
    """Rows and channels in the right order, the up filter modulo 256 (a gradient that wraps)."""
    rng = np.random.default_rng(1)
    for shape in [(1, 1, 4), (3, 7, 4), (64, 33, 4)]:
        rgba = rng.integers(0, 256, shape, dtype=np.uint8)
        for alpha in (None, 255):
            if alpha is not None:
                rgba[..., 3] = alpha
            assert np.array_equal(_pixels(plot_canvas.encode_png(rgba, 100.0)), rgba)


def _run(*codes: str) -> list[str]:
    """The last line each program prints, the programs run side by side in fresh processes."""
    runs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}) for code in codes]
    lines = []
    for run in runs:
        out, err = run.communicate()
        assert run.returncode == 0, err
        lines.append(out.strip().splitlines()[-1])
    return lines


PLOT = ("import sys\n{before}\nfrom sus_cli.cli import app\n"
        "try:\n    app(['plot', 'toy', '--mode', '2', '-o', {path!r}, '--force'])\nexcept SystemExit:\n    pass\n"
        "import matplotlib.artist, matplotlib.lines as l\n"
        "line = l.Line2D([0], [0]); line.set(color='red', lw=3)\n"
        "print(bool(l.Line2D.set.__doc__), line.get_color(), line.get_linewidth(),"
        " 'Properties' in matplotlib.artist.kwdoc(l.Line2D))")


def test_quick_import_draws_the_same_picture(tmp_path):
    """`sus plot` imports matplotlib without the artists' set() docstrings (the speed-up);
    the picture is the one drawn with matplotlib imported as usual, artists' set() works,
    and matplotlib's kwdoc is back afterwards."""
    quick, plain = tmp_path / "quick.png", tmp_path / "plain.png"
    assert _run(PLOT.format(before="", path=str(quick)),
                PLOT.format(before="import matplotlib.figure", path=str(plain))) == \
        ["False red 3.0 True", "True red 3.0 True"]
    assert np.array_equal(_pixels(quick.read_bytes()), _pixels(plain.read_bytes()))


def test_import_leaves_an_imported_matplotlib_alone():
    code = ("import matplotlib.lines as l\nfrom sus_cli.report import plot_canvas\n"
            "plot_canvas.import_matplotlib(quick=True)\nimport mpl_toolkits.mplot3d.art3d as a\n"
            "print(bool(a.Line3D.set.__doc__))")
    assert _run(code) == ["True"]


@pytest.fixture
def drawn_figures(monkeypatch):
    figs = []
    real = plots3d._margins

    def keep(fig, views):
        figs.append(fig)
        real(fig, views)

    monkeypatch.setattr(plots3d, "_margins", keep)
    return figs


def test_every_wire_and_blade_is_drawn(tmp_path, drawn_figures):
    """The wires (and the blades' centre lines) are drawn as one NaN-broken line each:
    its pieces are exactly the scene's segments."""
    from mpl_toolkits.mplot3d.art3d import Line3D

    quad = sus_cli.load_model("quad")
    sc = plots3d.scene(quad, quad.equilibrium().x)
    plots3d.plot(quad, tmp_path / "q.png")
    ax = drawn_figures[0].axes[0]
    lines = [line for line in ax.get_lines() if isinstance(line, Line3D)]
    pieces = []
    for line in lines:
        points = np.array(line.get_data_3d()).T
        assert np.all(np.isnan(points[2::3]))
        pieces.append([(points[k], points[k + 1]) for k in range(0, len(points), 3)])
    blade_mid = [((p[0] + p[1]) / 2, p[2]) for p in sc["blades"]]
    assert len(lines) == 2 and len(pieces[0]) == len(sc["blades"]) == 6 and len(pieces[1]) == len(sc["wires"]) == 14
    for drawn, expected in zip(pieces, [blade_mid, sc["wires"]]):
        assert np.allclose(np.array(drawn, dtype=float), np.array(expected, dtype=float))


def test_ticks_are_the_round_ones_inside_the_limits(tmp_path, drawn_figures):
    from matplotlib.ticker import MaxNLocator

    plots3d.plot(sus_cli.load_model("triple"), tmp_path / "t.png")
    for ax in drawn_figures[0].axes:
        for axis, (lo, hi) in zip((ax.xaxis, ax.yaxis, ax.zaxis), (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())):
            expected = [t for t in MaxNLocator(5).tick_values(lo, hi) if lo <= t <= hi]
            assert 3 <= len(expected) <= 6
            assert np.allclose(axis.get_ticklocs(), expected)


def _value(label: str) -> float:
    """The number a plain log label shows (2×10⁻¹ → 0.2), read back from its characters."""
    normal = label.translate(str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789"))
    coefficient, _, power = normal.rpartition("×")
    assert power.startswith("10"), label
    return float(coefficient or 1) * 10.0 ** int(power[2:])


@pytest.mark.parametrize("lo, hi", [(0.3, 0.9), (0.1, 2.0), (1.0, 1e3), (1e-26, 1e-13), (2e-3, 7e-2)])
def test_plain_log_labels_label_matplotlibs_ticks_with_their_values(lo, hi):
    """Drawn on a log axis, the plain labels are on the ticks matplotlib labels (mathtext),
    and each shows its tick's value."""
    from matplotlib.ticker import LogFormatterSciNotation

    labelled = {}
    for plain in (False, True):
        fig = plot_canvas.new_figure(4, 3)
        ax = fig.add_subplot()
        ax.loglog([lo, hi], [lo, hi])
        ax.set_xlim(lo, hi)
        if plain:
            plot_canvas.plain_log_labels(ax)
        else:
            assert type(ax.xaxis.get_major_formatter()) is LogFormatterSciNotation   # what plain replaces
        fig.canvas.draw()
        labelled[plain] = {(which, t.get_position()[0]): t.get_text()
                           for which in ("major", "minor") for t in ax.xaxis.get_ticklabels(which=which)
                           if t.get_text()}
    mathtext, plain = labelled[False], labelled[True]
    assert mathtext and mathtext.keys() == plain.keys()
    for (which, x), label in plain.items():
        assert "$" not in label and _value(label) == pytest.approx(x, rel=1e-9)
        assert mathtext[(which, x)].startswith("$\\mathdefault{")


def test_plain_text_leaves_other_labels():
    assert plot_canvas.plain_text("$\\mathdefault{10^{-2}}$") == "10⁻²"
    assert plot_canvas.plain_text("$\\mathdefault{2\\times10^{3}}$") == "2×10³"
    for other in ["", "0.5", "$\\mathdefault{10^{-2.50}}$", "$x^2$", "$\\mathdefault{\\alpha}$"]:
        assert plot_canvas.plain_text(other) == other


def test_tight_margins_are_tight_layouts_and_leave_no_engine():
    def figure():
        fig = plot_canvas.new_figure(5, 4)
        top, bottom = fig.subplots(2, 1, sharex=True)
        top.set_title("a long title of a plot")
        top.set_ylabel("magnitude (m/m)")
        bottom.set_xlabel("frequency (Hz)")
        bottom.semilogx([0.1, 100], [1, 2])
        return fig

    ours, theirs = figure(), figure()
    plot_canvas.tight_margins(ours)
    theirs.tight_layout()
    params = ("left", "right", "top", "bottom", "wspace", "hspace")
    assert [getattr(ours.subplotpars, p) for p in params] == [getattr(theirs.subplotpars, p) for p in params]
    assert ours.get_layout_engine() is None and theirs.get_layout_engine() is not None


def test_plain_log_labels_leave_tex_to_tex():
    import matplotlib
    from matplotlib.ticker import LogFormatterSciNotation

    fig = plot_canvas.new_figure(4, 3)
    ax = fig.add_subplot()
    ax.loglog([1, 100], [1, 100])
    with matplotlib.rc_context({"text.usetex": True}):
        plot_canvas.plain_log_labels(ax)
    assert type(ax.xaxis.get_major_formatter()) is LogFormatterSciNotation
    plot_canvas.plain_log_labels(ax)
    assert type(ax.xaxis.get_major_formatter()) is plot_canvas.plain_log_formatter()


def test_command_drawing_pauses_the_collector_and_gives_it_back():
    import gc

    assert gc.isenabled()
    with pytest.raises(RuntimeError):
        with plot_canvas.command_drawing():
            assert not gc.isenabled()
            raise RuntimeError("a picture that fails")
    assert gc.isenabled()
    gc.disable()
    try:
        with plot_canvas.command_drawing():
            pass
        assert not gc.isenabled()   # what the caller had
    finally:
        gc.enable()
