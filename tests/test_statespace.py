"""State-space models against the modes and the exact frequency response; export round trips."""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest
import scipy.io
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app
from sus_cli.analysis.response import Dynamics
from helpers import lossy_pendulum
from pathlib import Path

ROOT = Path(__file__).parent.parent
TUTORIAL = ROOT / "docs" / "examples" / "tutorial.yaml"
KAGRA = Path(__file__).parent / "data" / "kagra_typebp_pr3.json"

runner = CliRunner()


@pytest.fixture(scope="module")
def quad_model():
    """Massless wires: the state space has no violin states, and its checks compare with sus tf."""
    return sus_cli.load_model("quad", without=("violin",))


def test_eigenvalues_are_the_modes(quad_model):
    ss = quad_model.state_space(damping="none")
    ev = np.linalg.eigvals(ss.A)
    assert np.allclose(ev.real, 0, atol=1e-9 * np.abs(ev).max())
    got = np.sort(np.abs(ev.imag))[::2] / (2 * np.pi)
    expected = np.sort(quad_model.modes().frequencies)
    assert np.allclose(got, expected, rtol=1e-9)
    assert ss.states[:2] == ["x0", "y0"] and ss.states[24] == "x0_dot"


def response(ss, f, inp, out):
    """One column of the frequency response. A support input is a displacement: its column
    alone is the response, except for a reaction force, whose ṡ and s̈ feed-through (a damper
    to the support, an inertial coupling) are the extra inputs x00_dot, x00_ddot."""
    G = ss.frequency_response(f)
    o = ss.outputs.index(out)
    w = 2j * np.pi * f
    column = G[:, o, ss.inputs.index(inp)]
    for suffix, factor in (("_dot", w), ("_ddot", w**2)):
        if inp + suffix in ss.inputs:
            if not out.startswith("F_"):
                assert not np.any(G[:, o, ss.inputs.index(inp + suffix)]), "derivative inputs reach only reactions"
            column = column + factor * G[:, o, ss.inputs.index(inp + suffix)]
    return column


def exact(model, f, inputs, outputs):
    dyn = Dynamics(model)
    return dyn.transfer([dyn.input(i) for i in inputs], [dyn.output(o) for o in outputs], f)


def dense(model, f, inputs, outputs):
    """The exact response by one dense solve of (K + i Σ φ_j K_j − ω² M + iωG) over vars and floats,
    a support displacement entering as −A_qs s: no block splitting, no rounding-noise filter."""
    dyn = Dynamics(model)
    mats = dyn.mats
    q, p = dyn.solved, mats.param
    w = 2 * np.pi * f
    A = (mats.K[None] - w[:, None, None] ** 2 * mats.M[None] + 1j * w[:, None, None] * mats.G[None]).astype(complex)
    for part in mats.parts:
        if part.loss is not None:
            A[:, part.idx[:, None], part.idx[None, :]] += 1j * part.phi(f)[:, None, None] * part.local[None]
    rhs = np.stack([-(A[:, q][:, :, p] @ dyn.input(i).vector[p]) for i in inputs], axis=-1)
    x = np.linalg.solve(A[:, q][:, :, q], rhs)
    return np.einsum("oa,fak->fok", np.array([dyn.output(o).vector[q] for o in outputs]), x)


def column_error(ss, model, f, inp, outputs, reference=exact):
    """max |SS − exact| over the outputs, relative to the largest exact response of that input
    (entries zero by symmetry are rounding noise in both)."""
    ex = reference(model, f, [inp], outputs)[:, :, 0]
    got = np.array([response(ss, f, inp if inp in ss.inputs else f"F_{inp}", o) for o in outputs]).T
    return np.max(np.abs(got - ex)) / np.max(np.abs(ex))


@pytest.fixture(scope="module")
def tutorial_lossless():
    return sus_cli.load_model(TUTORIAL, without=("losses",))


@pytest.fixture(scope="module")
def kagra():
    return sus_cli.load_model(KAGRA, without=("losses",))


def test_support_input_is_a_displacement_with_a_damper(tutorial_lossless):
    """The tutorial's eddy-current damper acts between the support and the upper mass, so the
    support couples through G_s ṡ: the displacement column alone must be the whole response
    (with the old (s, ṡ) inputs, sys('xL', 'x00') missed the damper's share)."""
    m = tutorial_lossless
    ss = m.state_space(damping="none")
    assert not any(i.endswith("_dot") for i in ss.inputs)
    assert "xU_dot~" in ss.states and "xU" in ss.states   # y = ż − M⁻¹B1 s: not a velocity
    f = np.logspace(-1, 2, 80)
    for support in ss.supports:
        assert column_error(ss, m, f, support, ss.coordinates) < 1e-9, support
    # pointwise where it matters: the damper's band and above
    for out in ("xU", "xL"):
        ex = exact(m, f, ["x00"], [out])[:, 0, 0]
        assert np.max(np.abs(response(ss, f, "x00", out) / ex - 1)) < 1e-9
    # and a selected model gives the same column
    sel = m.state_space(inputs=["x00"], outputs=["xL"], damping="none")
    assert sel.inputs == ["x00"] and sel.D.shape == (1, 1)
    assert np.allclose(sel.frequency_response(f)[:, 0, 0], response(ss, f, "x00", "xL"), rtol=1e-10)


@pytest.mark.parametrize("F", [0.7, 3.0])
def test_viscous_loss_is_exact_at_the_damping_frequency(F):
    """At f = F the viscous approximation iω Im K(F)/(2πF) is i Im K(F): the SS response is the
    exact one there, for support inputs (damper and lossy couplings to the support), forces and
    reaction forces."""
    m = sus_cli.load_model(TUTORIAL)
    ss = m.state_space(damping="viscous", damping_frequency=F, reaction_forces=True)
    f = np.array([F])
    reactions = [o for o in ss.outputs if o.startswith("F_")]
    for inp in ("x00", "z00", "pitch00", "xL", "zU"):
        assert column_error(ss, m, f, inp, ss.coordinates) < 1e-8, inp
        assert column_error(ss, m, f, inp, reactions) < 1e-8, inp
    # the damper and the loss make F_x00 grow as ṡ
    assert np.any(ss.D[ss.outputs.index("F_x00"), ss.inputs.index("x00_dot")])


def test_kagra_centre_of_percussion_support_input(kagra):
    """The KAGRA Type-Bp payload has GAS centre-of-percussion terms: M_s ≠ 0 to the ground, so
    z = q + M⁻¹M_s s differs from q and the output needs the feed-through −M⁻¹M_s s."""
    ss = kagra.state_space(damping="none")
    assert np.any(ss.position_shift) and any(s.endswith("~") and "_dot" not in s for s in ss.states)
    assert not any(i.endswith("dot") for i in ss.inputs)
    f = np.logspace(-1, 2, 60)
    for support in ss.supports:
        assert column_error(ss, kagra, f, support, ss.coordinates, reference=dense) < 1e-8, support
    for support in ("xg", "yg", "zg"):
        assert column_error(ss, kagra, f, support, ss.coordinates) < 1e-8, support
    for inp, out in (("xg", "xTM"), ("yg", "yTM"), ("zg", "zTM")):
        ex = exact(kagra, f, [inp], [out])[:, 0, 0]
        assert np.max(np.abs(response(ss, f, inp, out) / ex - 1)) < 1e-8, (inp, out)


@pytest.mark.parametrize("which", ["tutorial", "kagra"])
def test_reaction_forces_follow_the_exact_response(which, tutorial_lossless, kagra):
    m = tutorial_lossless if which == "tutorial" else kagra
    ss = m.state_space(damping="none", reaction_forces=True)
    reactions = [f"F_{s}" for s in ss.supports]
    assert ss.outputs[-len(reactions):] == reactions
    extra = [i for i in ss.inputs if i.endswith("dot")]
    assert extra == [f"{s}_dot" for s in ss.supports] + [f"{s}_ddot" for s in ss.supports]
    assert not np.any(ss.B[:, [ss.inputs.index(i) for i in extra]])
    assert not np.any(ss.D[:-len(reactions), [ss.inputs.index(i) for i in extra]])
    # the damper to the support feeds ṡ through, the KAGRA GAS inertia s̈
    key = "x00_dot" if which == "tutorial" else "yg_ddot"
    assert np.any(ss.D[-len(reactions):, ss.inputs.index(key)])
    f = np.logspace(-1, 2, 60)
    for inp in ss.supports + ss.coordinates:
        assert column_error(ss, m, f, inp, reactions) < 1e-8, inp
    # an output selected as F_<support> is the same row
    sel = m.state_space(outputs=[reactions[0]], damping="none")
    assert sel.outputs == [reactions[0]]
    i = sel.inputs.index(ss.supports[0])
    assert np.allclose(sel.frequency_response(f)[:, 0, i],
                       ss.frequency_response(f)[:, ss.outputs.index(reactions[0]), ss.inputs.index(ss.supports[0])])


def test_as_control_without_python_control(quad_model, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "control", None)
    ss = quad_model.state_space(inputs=["x00"], outputs=["x3"])
    with pytest.raises(sus_cli.errors.UsageError, match=r"pip install control"):
        ss.as_control()


def test_low_loss_response_equals_sus_tf(quad_model):
    """Off resonance both approximations follow the exact TF (documented: < 0.5 %)."""
    dyn = Dynamics(quad_model)
    f = np.logspace(-1, 1, 100)
    exact = dyn.transfer([dyn.input("x00"), dyn.input("x3")], [dyn.output("x3")], f)[:, 0, :]
    for damping in ("viscous", "modal"):
        ss = quad_model.state_space(damping=damping)
        assert np.max(np.abs(response(ss, f, "x00", "x3") / exact[:, 0] - 1)) < 5e-3
        assert np.max(np.abs(response(ss, f, "F_x3", "x3") / exact[:, 1] - 1)) < 5e-3


def test_viscous_loss_scales_each_mode_by_f_mode_over_f():
    """At a resonance the peak height goes as 1/loss. Viscous damping at F gives a mode with
    constant (structural) φ the loss φ f_mode/F, so its peak is F/f_mode times the exact one.
    (On the quad, whose wires also have thermoelastic loss ∝ f below ~70 Hz, the factor is
    smaller: that part of the loss is nearly viscous already.)"""
    sus = lossy_pendulum("from", phi=1e-3)
    dyn = Dynamics(sus)
    mode = max(sus.modes(), key=lambda o: abs(o.shape[sus.coordinates.index("x1")]))
    f = np.array([mode.frequency])
    exact = dyn.transfer([dyn.input("x1")], [dyn.output("x1")], f)[0, 0, 0]
    for F in (1.0, 3.0):
        ss = sus.state_space(damping="viscous", damping_frequency=F)
        ratio = abs(response(ss, f, "F_x1", "x1")[0] / exact)
        assert ratio == pytest.approx(F / mode.frequency, rel=1e-3)
    modal = sus.state_space(damping="modal")
    assert abs(response(modal, f, "F_x1", "x1")[0] / exact) == pytest.approx(1, rel=1e-3)


def test_modal_damping_keeps_the_quad_peaks(quad_model):
    dyn = Dynamics(quad_model)
    f = quad_model.modes().frequencies
    exact = dyn.transfer([dyn.input("x3")], [dyn.output("x3")], f)[:, 0, 0]
    modal = quad_model.state_space(damping="modal")
    assert np.max(np.abs(response(modal, f, "F_x3", "x3") / exact - 1)) < 0.01


def test_reaction_forces_are_newtons_third_law(quad_model):
    ss = quad_model.state_space(reaction_forces=True)
    dc = ss.C @ np.linalg.solve(-ss.A, ss.B) + ss.D
    o = ss.outputs.index("F_x00")
    # a static force on the optic reaches the support whole; a static support shift makes none
    assert dc[o, ss.inputs.index("F_x3")] == pytest.approx(1.0, rel=1e-6)
    assert abs(dc[o, ss.inputs.index("x00")]) < 1e-6 * np.abs(dc[o]).max()
    oz = ss.outputs.index("F_z00")
    assert dc[oz, ss.inputs.index("F_z2")] == pytest.approx(1.0, rel=1e-6)


def test_selected_inputs_and_outputs(quad_model):
    ss = quad_model.state_space(inputs=["x00", "x3", "zIM" if False else "z1"], outputs=["x3", "pitch3 - pitch2"])
    assert ss.inputs == ["x00", "F_x3", "F_z1"]   # a support input is a displacement, no x00_dot
    assert ss.outputs == ["x3", "pitch3 - pitch2"]
    assert ss.B.shape == (48, 3) and ss.C.shape == (2, 48)


def test_mat_round_trip(tmp_path, quad_model):
    path = tmp_path / "quad.mat"
    result = runner.invoke(app, ["export", "quad", "--mat", str(path)])
    assert result.exit_code == 0, result.output
    data = scipy.io.loadmat(path)
    ss = quad_model.state_space()
    for key in ("A", "B", "C", "D", "M", "K", "G"):
        assert np.array_equal(data[key], getattr(ss, key)), key
    assert [str(n[0]) for n in data["StateName"].ravel()] == ss.states
    assert [str(n[0]) for n in data["InputName"].ravel()] == ss.inputs
    assert [str(n[0]) for n in data["OutputName"].ravel()] == ss.outputs
    assert np.allclose(data["mode_frequencies"].ravel(), quad_model.modes().frequencies)
    assert np.array_equal(data["K_eff_real"] + 1j * data["K_eff_imag"], ss.K_eff)
    # deterministic: the same export twice is the same bytes
    again = tmp_path / "again.mat"
    runner.invoke(app, ["export", "quad", "--mat", str(again)])
    assert path.read_bytes() == again.read_bytes()


def read_m_matrix(text, name):
    body = re.search(rf"^{name} = \[\n(.*?)\];$", text, re.S | re.M).group(1)
    return np.array([[float(v) for v in row.split()] for row in body.split(";\n")])


def test_matlab_script_numbers_reproduce_A(tmp_path, quad_model, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["export", "--matlab"])
    assert result.exit_code == 0, result.output
    assert "wrote quad_ss.m" in result.stderr
    text = (tmp_path / "quad_ss.m").read_text()
    ss = quad_model.state_space()
    for key in ("A", "B", "C", "D"):
        assert np.array_equal(read_m_matrix(text, key), getattr(ss, key)), key
    assert "sys = ss(A, B, C, D, 'StateName', StateName" in text
    assert "/work/" not in text and "Created on" not in text
    # a second export refuses to overwrite, --force does
    result = runner.invoke(app, ["export", "--matlab"])
    assert result.exit_code == 1 and "use --force" in result.stderr
    assert runner.invoke(app, ["export", "--matlab", "--force"]).exit_code == 0


@pytest.mark.skipif(shutil.which("octave-cli") is None, reason="GNU Octave is not installed")
def test_matlab_script_runs_in_octave(tmp_path):
    path = tmp_path / "toy_ss.m"
    assert runner.invoke(app, ["export", "toy", "--matlab", str(path)]).exit_code == 0
    script = (f"run('{path}'); e = eig(sys.a); f = sort(abs(imag(e)))(1:2:end) / (2*pi); "
              "printf('%d %d %.12g\\n', size(sys.a, 1), numel(sys.inputname), f(end));")
    out = subprocess.run(["octave-cli", "--no-window-system", "--eval", script], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    n, n_in, fmax = out.stdout.split()[-3:]
    ss = sus_cli.load_model("toy").state_space()
    assert int(n) == ss.A.shape[0] == 48 and int(n_in) == len(ss.inputs)
    # the damped eigenvalues Octave finds in sys are those of the exported A
    assert float(fmax) == pytest.approx(np.abs(np.linalg.eigvals(ss.A).imag).max() / (2 * np.pi), rel=1e-9)


def test_json_and_npz(tmp_path):
    js, npz = tmp_path / "toy.json", tmp_path / "toy.npz"
    assert runner.invoke(app, ["export", "toy", "--json", str(js), "--npz", str(npz)]).exit_code == 0
    data = json.loads(js.read_text())
    archive = np.load(npz)
    assert np.array_equal(np.array(data["A"]), archive["A"])
    assert list(archive["StateName"]) == data["StateName"]
    stdout = runner.invoke(app, ["export", "toy", "--json"])
    assert json.loads(stdout.stdout)["A"] == data["A"]


def test_python_control_and_scipy(quad_model):
    control = pytest.importorskip("control")
    sys = quad_model.system(inputs=["x00"], outputs=["x3"])
    assert isinstance(sys, control.StateSpace)
    assert sys.input_labels == ["x00"] and sys.output_labels == ["x3"]
    A, B, C, D = quad_model.state_space(inputs=["x00"], outputs=["x3"]).as_scipy()
    import scipy.signal

    scipy.signal.StateSpace(A, B, C, D)


@pytest.mark.parametrize("args, message", [
    (["export", "quad"], "choose a format"),
    (["export", "quad", "--mat", "--damping", "fancy"], "damping must be viscous, modal or none"),
    (["export", "quad", "--mat", "--damping-frequency", "0"], "must be positive"),
    (["export", "quad", "--mat", "--outputs", "x9"], "unknown coordinate 'x9'"),
])
def test_bad_export_options(args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, args)
    assert result.exit_code == 1
    assert message in result.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(shutil.which("octave-cli") is None, reason="GNU Octave is not installed")
def test_octave_bode_of_the_support_column_is_sus_tf(tmp_path):
    """The documented recipe bode(sys('xL', 'x00')) on the exported script, evaluated by Octave's
    freqresp, equals the exact TF (sus tf --in x00 --out xL) on the tutorial, whose damper acts
    between the support and the upper mass (lossless, so the state space is exact)."""
    path = tmp_path / "tutorial_ss.m"
    result = runner.invoke(app, ["export", str(TUTORIAL), "--matlab", str(path), "--without", "losses",
                                 "--damping", "none"])
    assert result.exit_code == 0, result.output
    f = np.array([0.5, 2.0, 10.0, 100.0])
    script = (f"run('{path}'); h = squeeze(freqresp(sys('xL', 'x00'), 2*pi*[{' '.join(map(str, f))}])); "
              "printf('%.17g %.17g\\n', [real(h(:)) imag(h(:))].');")
    out = subprocess.run(["octave-cli", "--no-window-system", "--eval", script], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    values = [complex(float(a), float(b)) for a, b in (line.split() for line in out.stdout.strip().splitlines())]
    ex = exact(sus_cli.load_model(TUTORIAL, without=("losses",)), f, ["x00"], ["xL"])[:, 0, 0]
    assert np.max(np.abs(np.array(values) / ex - 1)) < 1e-9


def test_force_inputs_are_named_once(quad):
    """``F_x3`` and ``x3`` name the same force input ``F_x3`` (never ``F_F_x3``); a combination is bracketed."""
    ss = quad.state_space(inputs=["x00", "F_x3", "x2", "x3 - x2"], outputs=["x3"])
    assert ss.inputs == ["x00", "F_x3", "F_x2", "F[x3 - x2]"]
    assert np.array_equal(ss.B[:, 1], quad.state_space(inputs=["x3"], outputs=["x3"]).B[:, 0])
