"""`sus fit`: synthetic recovery on the quad, coverage of the reported σ, a degenerate pair, the KAGRA
Type-Bp payload fitted back to SUMCON's stored frequencies, bad input, the written model."""

import copy
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app
from sus_cli.errors import UsageError
from sus_cli.model.sumcon import read_sumcon
from sus_cli.studies import fit as fitting
from sus_cli.studies.channelmap import BoundTF
from sus_cli.studies.measurements import MeasuredMode, MeasuredTF, ModeList, read_mode_yaml

DATA = Path(__file__).parent / "data"
DAMPED = DATA / "quad_damped.yaml"
runner = CliRunner()

# the quad's parameters the synthetic measurements are made with: offsets of 1 to 20 % from the model file
TRUTH = {"m3": 39.6 * 1.01, "I1y": 0.0598 * 0.98, "d0": 0.0012, "d4": 0.0007, "kb1": 2672.224100300226 * 1.015}
SIGMA = 0.02   # relative noise of each measured point (of ln|H| and of the phase, rad)


def synthetic_tfs(model, seed, points=150):
    """Top-mass pitch, longitudinal and vertical driving-point TFs with Gaussian noise of SIGMA."""
    rng = np.random.default_rng(seed)
    f = np.logspace(np.log10(0.2), np.log10(8.0), points)
    out = []
    for i, o in (("F_pitch0", "pitch0"), ("F_x0", "x0"), ("F_z0", "z0")):
        H = model.transfer(i, o, f).data[:, 0, 0]
        noisy = H * np.exp(SIGMA * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)))
        out.append(BoundTF(MeasuredTF("synthetic", f, noisy, i, o, sigma=np.full(f.size, SIGMA)), i, o))
    return out


def test_synthetic_recovery_on_the_quad():
    truth_model = sus_cli.load_model(DAMPED, overrides=TRUTH)
    problem = fitting.Problem(synthetic_tfs(truth_model, seed=11), [])
    start = sus_cli.load_model(DAMPED)
    params = fitting.parse_free(list(TRUTH), start.compiled.parameters)
    result = fitting.fit(fitting.variants(DAMPED), problem, params, tolerance=1e-8)
    assert result.converged and result.absolute
    assert result.dof == 3 * 2 * 150 - 5
    # chi2/dof of a correct model and correct sigmas: 1 within 3 standard deviations sqrt(2/dof)
    assert abs(result.reduced_chi2 - 1) < 3 * np.sqrt(2 / result.dof)
    for p, best, sigma in zip(params, result.best, result.sigma):
        assert abs(best - TRUTH[p.name]) < 2 * sigma, (p.name, best, TRUTH[p.name], sigma)
        assert abs(p.start - TRUTH[p.name]) > 3 * sigma   # the start was far off: the fit moved it
    assert result.unconstrained == []


class Chain:
    """Three masses on a chain of three springs (ground–m1–m2–m3), frequencies by numpy's eigensolver."""

    def __init__(self, k):
        m = np.array([2.0, 1.0, 0.5])
        K = np.array([[k[0] + k[1], -k[1], 0], [-k[1], k[1] + k[2], -k[2]], [0, -k[2], k[2]]])
        w2 = np.linalg.eigvalsh(K / np.sqrt(np.outer(m, m)))
        self.frequencies = np.sqrt(w2) / (2 * np.pi)

    def modes(self):
        return SimpleNamespace(frequencies=self.frequencies, names=[], modes=[])


def test_coverage_of_the_reported_sigma():
    """Over many noise seeds the estimates scatter as the reported σ say (pulls of unit width, ±20 %)."""
    truth = np.array([400.0, 150.0, 80.0])
    f_true = Chain(truth).frequencies
    sigma = 0.01 * f_true
    evaluate = lambda values: Chain([values["k1"], values["k2"], 80.0])  # noqa: E731
    pulls = []
    rng = np.random.default_rng(5)
    for _ in range(200):
        measured = f_true + sigma * rng.standard_normal(3)
        ml = ModeList("chain", [MeasuredMode(float(f), float(s)) for f, s in zip(measured, sigma)])
        params = [fitting.FreeParameter("k1", 380.0, 0, np.inf), fitting.FreeParameter("k2", 160.0, 0, np.inf)]
        result = fitting.fit(evaluate, fitting.Problem([], [ml]), params)
        assert result.converged
        pulls.append((result.best - truth[:2]) / result.sigma)
    pulls = np.array(pulls)
    assert np.all(np.abs(pulls.std(axis=0) - 1) < 0.2), pulls.std(axis=0)
    assert np.all(np.abs(pulls.mean(axis=0)) < 0.2), pulls.mean(axis=0)


def test_degenerate_pair_is_reported():
    """Longitudinal and pitch modes see the test-mass radius and thickness only through
    I_y = m (r²/4 + t²/12): the pair is named unconstrained and correlated, with no tight σ."""
    quad = sus_cli.load_model("quad")
    modes = quad.modes()
    chosen = [m for m in modes.modes if m.dominant(0.0)[0][0][:1] == "x" or m.dominant(0.0)[0][0].startswith("pitch")]
    assert len(chosen) == 8
    ml = ModeList("x-pitch", [MeasuredMode(m.frequency, 1e-4 * m.frequency) for m in chosen])
    params = fitting.parse_free(["radius_tm", "thickness_tm"], quad.compiled.parameters)
    result = fitting.fit(fitting.variants("quad"), fitting.Problem([], [ml]), params)
    assert set(result.unconstrained) == {"radius_tm", "thickness_tm"}
    assert [(a, b) for a, b, _ in result.correlated] == [("radius_tm", "thickness_tm")]
    assert np.all(result.sigma / np.abs(result.best) > 1)   # no tight (and so wrong) value
    assert result.singular_values[-1] < fitting.RCOND
    # along the unconstrained direction r²/4 + t²/12 stays put: r dr/2 = -t dt/6, so r and t are
    # anticorrelated, and the ratio of their σ is that of the direction's components
    r, t = result.best
    assert result.correlation[0, 1] < -0.999
    assert result.sigma[0] / result.sigma[1] == pytest.approx((t / 6) / (r / 2), rel=1e-3)


def test_kagra_typebp_fitted_back_to_stored_frequencies():
    """Three masses/inertias of the SUMCON Type-Bp payload 5 % off, fitted to its 36 stored
    eigenfrequencies: the stored values come back to 1e-6."""
    path = DATA / "kagra_typebp_pr3.json"
    stored = json.loads(path.read_text())["stored"]["eigenf"]
    source = read_sumcon(path)
    data = copy.deepcopy(source.data)
    bodies = {b["id"]: b for b in data["bodies"]}
    true = {"m_TM": bodies["TM"]["mass"], "m_IM": bodies["IM"]["mass"], "Iyy_F2": bodies["F2"]["inertia"][1][1]}
    bodies["TM"]["mass"], bodies["IM"]["mass"], bodies["F2"]["inertia"][1][1] = "m_TM", "m_IM", "Iyy_F2"
    data["parameters"] = dict(true)
    source.data = data
    ml = ModeList("SUMCON eigenf", [MeasuredMode(f) for f in stored])
    params = [fitting.FreeParameter(name, value * 1.05) for name, value in true.items()]
    result = fitting.fit(fitting.source_variants(source), fitting.Problem([], [ml]), params, tolerance=1e-8)
    assert result.converged and len(stored) == 36
    for name, best in result.values.items():
        assert best == pytest.approx(true[name], rel=1e-6), name


# --- the command -------------------------------------------------------------------------------------

def mode_file(tmp_path, model, n=8, scale=1.0):
    modes = model.modes().modes[:n]
    text = "modes:\n" + "".join(f"  - {{frequency: {float(m.frequency * scale)!r}, sigma: "
                                f"{float(m.frequency * 1e-3)!r}}}\n" for m in modes)
    path = tmp_path / "modes.yaml"
    path.write_text(text)
    return path


def test_fit_command_writes_a_model_that_reproduces_the_fit(tmp_path):
    truth = sus_cli.load_model("quad", overrides={"m3": 41.0})
    measured = mode_file(tmp_path, truth)
    out = tmp_path / "fitted.yaml"
    result = runner.invoke(app, ["fit", "quad", "--measured", str(measured), "--free", "m3=30:50", "-o", str(out),
                                 "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["converged"] and data["parameters"][0]["best"] == pytest.approx(41.0, rel=1e-7)
    text = out.read_text()
    assert "extends: quad\n" in text and "# chi2/dof" in text and text.count("\n  ") == 1   # one override
    fitted = sus_cli.load_model(out)
    assert fitted.compiled.parameters["m3"] == data["parameters"][0]["best"]
    # the written model gives the fit's residuals
    r = fitting.Problem([], [read_mode_yaml(measured)]).residuals(fitted)
    assert float(r @ r) == pytest.approx(data["chi2"], rel=1e-9, abs=1e-12)
    # an existing file is never overwritten without --force, and nothing is fitted first
    again = runner.invoke(app, ["fit", "quad", "--measured", str(measured), "--free", "m3", "-o", str(out)])
    assert again.exit_code == 1 and "exists" in again.output and "--force" in again.output
    assert out.read_text() == text


def test_fitted_file_keeps_the_set_overrides(tmp_path):
    truth = sus_cli.load_model("quad", overrides={"m3": 41.0, "m2": 40.0, "I1y": "0.06 * 1.01"})
    measured = mode_file(tmp_path, truth)
    out = tmp_path / "fitted.yaml"
    result = runner.invoke(app, ["fit", "quad", "--measured", str(measured), "--free", "m3", "--set", "m2=40",
                                 "--set", "I1y=0.06 * 1.01", "-o", str(out), "--json"])
    assert result.exit_code == 0, result.output
    fitted = sus_cli.load_model(out).compiled.parameters
    assert fitted["m2"] == 40.0 and fitted["I1y"] == pytest.approx(0.0606, rel=1e-12)
    assert fitted["m3"] == pytest.approx(41.0, rel=1e-7)
    assert float(np.sum(json.loads(result.stdout)["chi2"])) < 1e-6


def test_fit_that_does_not_converge_keeps_the_best_point(tmp_path):
    truth = sus_cli.load_model("quad", overrides={"m3": 44.0, "I1y": 0.055})
    measured = mode_file(tmp_path, truth)
    out = tmp_path / "fitted.yaml"
    result = runner.invoke(app, ["fit", "quad", "--measured", str(measured), "--free", "m3", "--free", "I1y",
                                 "--max-evaluations", "3", "-o", str(out)])
    assert result.exit_code == 1
    assert "Correlation matrix" in result.output      # the table of the best point is still shown
    assert "error: the fit did not converge in 3 model evaluations" in result.output
    assert "the best point is kept (written to" in result.output and "Traceback" not in result.output
    text = out.read_text()
    assert "NOT CONVERGED" in text
    best = sus_cli.load_model(out).compiled.parameters["m3"]
    assert best != 39.6 and abs(best - 44.0) < abs(39.6 - 44.0)   # better than the start


@pytest.mark.parametrize("args, what", [
    (["--free", "m99"], "--free m99: the model has no parameter 'm99'"),
    (["--free", "m3=50:60"], "--free m3=50:60: the start value 39.6 is outside the bounds"),
    (["--free", "m3=60:50"], "the lower bound must be below the upper bound"),
    (["--free", "m3=a:b"], "bounds are numbers"),
    ([], "give at least one --free"),
    (["--free", "m3", "-o", "fitted.txt"], "the fitted model is a .yaml file"),
])
def test_bad_fit_input_is_one_line_error(tmp_path, args, what):
    measured = tmp_path / "m.yaml"
    measured.write_text("modes:\n  - 0.44\n")
    result = runner.invoke(app, ["fit", "quad", "--measured", str(measured), *args])
    assert result.exit_code == 1, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and what in lines[0], result.output


def test_fitted_file_must_sit_where_extends_can_find_the_model(tmp_path):
    model = tmp_path / "a" / "quad_copy.yaml"
    model.parent.mkdir()
    model.write_text("extends: quad\n")
    (tmp_path / "b").mkdir()
    assert fitting.extends_name(str(model), tmp_path / "fitted.yaml") == "a/quad_copy.yaml"
    assert fitting.extends_name("quad", tmp_path / "b" / "fitted.yaml") == "quad"
    with pytest.raises(UsageError, match="must be written in that model's folder"):
        fitting.extends_name(str(model), tmp_path / "b" / "fitted.yaml")
    with pytest.raises(UsageError, match="YAML models only"):
        fitting.extends_name(str(DATA / "kagra_typebp_pr3.json"), tmp_path / "fitted.yaml")


def test_fit_pairs_crossing_modes_by_their_shapes():
    """The truth's pitch1 mode (I1y 4 % low: 3.037 Hz) has crossed the yaw1 mode (3.014 Hz) that the
    start model (2.991 Hz) has above it. Fitted to the two measured frequencies with their shapes
    seen on the top mass, the fit pairs by shape and recovers I1y; by frequency alone it pairs the
    measured yaw mode with the model's pitch mode and ends far off."""
    from sus_cli.studies.measurements import ShapeEntry

    true_i1y = 0.0598 * 0.96
    truth = sus_cli.load_model("quad", overrides={"I1y": true_i1y}).modes()
    chosen = [m for m in truth.modes if m.dominant(0.3)[0][0] in ("pitch1", "yaw1")][:2]
    assert [m.dominant(0.3)[0][0] for m in chosen] == ["yaw1", "pitch1"]   # crossed in the truth
    top = ["x0", "y0", "z0", "yaw0", "pitch0", "roll0"]
    rng = np.random.default_rng(7)
    found = {}
    for with_shapes in (True, False):
        ml = ModeList("crossed", [MeasuredMode(m.frequency, 1e-3 * m.frequency, shape=[
            ShapeEntry(c, m.amplitude(c) + 0.05 * rng.standard_normal(), "crossed") for c in top] if with_shapes
            else []) for m in chosen])
        params = fitting.parse_free(["I1y=0.04:0.08"], {"I1y": 0.0598})
        result = fitting.fit(fitting.variants("quad"), fitting.Problem([], [ml]), params)
        found[with_shapes] = (result.best[0], result.sigma[0])
    best, sigma = found[True]
    assert abs(best - true_i1y) < 2 * sigma and sigma < 0.005 * true_i1y
    best, sigma = found[False]
    assert abs(best - true_i1y) > 5 * sigma, found   # biased: paired crosswise


# --- the bad-input cases, through `sus fit` ---------------------------------------------------

DTT = DATA / "quad_top_pitch_dtt.xml"
DTT_MAP = DATA / "quad_top_dtt_map.yaml"
DOCS_CSV = Path(__file__).parents[1] / "docs" / "measurements" / "quad_top_pitch.csv"
MAP = """channels:
  X1:SUS-QUAD_M0_TEST_P_EXC: {signal: F_pitch0, gain: 100}
  X1:SUS-QUAD_M0_DAMP_P_IN1: {signal: pitch0, gain: 1.0e6, sign: -1}
  X1:SUS-QUAD_M0_DAMP_L_IN1: {signal: x0, gain: 1.0e6}
"""


def fit_error(args, *needles):
    result = runner.invoke(app, ["fit", *map(str, args)])
    assert result.exit_code == 1, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in result.output, result.output
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def test_fit_dtt_with_a_channel_map_end_to_end(tmp_path):
    """The DTT file holds the damped quad's own TFs (through the map's gains); a fit of I1y from 3 %
    off comes back to the file's value, and the fitted file reproduces the fit's χ²."""
    out = tmp_path / "fitted.yaml"
    model = tmp_path / "quad_damped.yaml"
    model.write_text(DAMPED.read_text())
    result = runner.invoke(app, ["fit", str(model), "--measured", str(DTT), "--map", str(DTT_MAP), "--free",
                                 "I1y", "--set", "I1y=0.0616", "-o", str(out), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["converged"] and data["residuals"] == 2 * 2 * 60
    assert data["parameters"][0]["start"] == 0.0616
    # float32 storage of the file: I1y back to a few parts in 1e6
    assert data["parameters"][0]["best"] == pytest.approx(0.0598, rel=1e-5)
    fitted = sus_cli.load_model(out)
    from sus_cli.studies import compare

    tfs, _ = compare.gather(fitted, [str(DTT)], DTT_MAP)
    r = fitting.Problem(tfs, []).residuals(fitted)
    assert float(r @ r) == pytest.approx(data["chi2"], rel=1e-6)


@pytest.mark.parametrize("replace, where, what", [
    (("signal: pitch0", "signal: pitch9"), ":3:31: channels.X1:SUS-QUAD_M0_DAMP_P_IN1.signal:", "not a model output"),
    (("signal: F_pitch0", "signal: F_nope"), ":2:31: channels.X1:SUS-QUAD_M0_TEST_P_EXC.signal:",
     "not a model input"),
    (("X1:SUS-QUAD_M0_DAMP_L_IN1", "X1:SUS-QUAD_M0_DAMP_Y_IN1"), "", "response channel 'X1:SUS-QUAD_M0_DAMP_L_IN1' "
     "is not in the channel map"),
])
def test_fit_unknown_channel_or_signal_in_the_map(tmp_path, replace, where, what):
    path = tmp_path / "map.yaml"
    path.write_text(MAP.replace(*replace))
    line = fit_error([DAMPED, "--measured", DTT, "--map", path, "--free", "I1y"], what)
    assert line.startswith(f"error: {path if where else DTT}{where}"), line


def test_fit_measured_frequencies_outside_the_model_range(tmp_path):
    tf = tmp_path / "hf.csv"
    tf.write_text("# excitation: F_x0\n# response: x0\nfrequency,real,imag,sigma\n1,1,0,0.1\n500,1,0,0.1\n")
    fit_error(["quad", "--measured", tf, "--free", "m3"], str(tf), "500 Hz is outside the model's range", "--fmax")
    modes = tmp_path / "m.yaml"
    modes.write_text("modes:\n  - 0.44\n  - {frequency: 90.0, sigma: 0.1}\n")
    fit_error(["quad", "--measured", modes, "--free", "m3"], f"{modes}:3:",
              "measured mode 90 Hz is outside the model's range")
    low = tmp_path / "low.yaml"
    low.write_text("modes:\n  - 0.01\n")
    fit_error(["quad", "--measured", low, "--free", "m3"], f"{low}:2:", "measured mode 0.01 Hz is outside")


def test_fit_bound_that_excludes_the_start_value(tmp_path):
    """Refused before any work, above, below or at a bound; --set moves the start inside, as the error says."""
    truth = sus_cli.load_model("quad", overrides={"m3": 52.0})
    measured = mode_file(tmp_path, truth, n=4)
    for bounds in ("50:60", "20:30", "39.6:45", ":39.6"):
        fit_error(["quad", "--measured", measured, "--free", f"m3={bounds}"],
                  f"--free m3={bounds}: the start value 39.6 is outside the bounds", "--set m3=VALUE")
    ok = runner.invoke(app, ["fit", "quad", "--measured", str(measured), "--free", "m3=50:60", "--set", "m3=55",
                             "--json"])
    assert ok.exit_code == 0, ok.output
    assert json.loads(ok.stdout)["parameters"][0]["best"] == pytest.approx(52.0, rel=1e-7)


def test_fit_bad_shape_entry_is_one_located_error(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("modes:\n  - {frequency: 3.0, sigma: 0.01, shape: {pitch0: 1.0, pitch9: 0.1}}\n")
    line = fit_error(["quad", "--measured", path, "--free", "m3"], "unknown coordinate 'pitch9'")
    assert line.startswith(f"error: {path}:2:56: modes[0].shape.pitch9:"), line


# --- channel gains as free parameters -----------------------------------------------------------------

def test_fit_recovers_a_miscalibrated_channel_gain(tmp_path):
    """The map says the pitch OSEM reads 1.05e6 counts/rad, the DTT file was made with 1e6: fitted
    with I1y (from 3 % off), the gain comes back to 1e6 and I1y to the file's value; the written
    model holds I1y only, the gain goes to its header for the map file."""
    path = tmp_path / "map.yaml"
    path.write_text(MAP.replace("gain: 1.0e6, sign: -1", "gain: 1.05e6, sign: -1"))
    model = tmp_path / "quad_damped.yaml"
    model.write_text(DAMPED.read_text())
    out = tmp_path / "fitted.yaml"
    result = runner.invoke(app, ["fit", str(model), "--measured", str(DTT), "--map", str(path), "--free", "I1y",
                                 "--set", "I1y=0.0616", "--free-gain", "X1:SUS-QUAD_M0_DAMP_P_IN1=5e5:2e6",
                                 "-o", str(out), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    i1y, gain = data["parameters"]
    assert (i1y["channel"], gain["channel"]) == (None, "X1:SUS-QUAD_M0_DAMP_P_IN1")
    assert gain["name"] == "gain:X1:SUS-QUAD_M0_DAMP_P_IN1" and gain["start"] == 1.05e6
    assert gain["best"] == pytest.approx(1e6, rel=1e-5) and i1y["best"] == pytest.approx(0.0598, rel=1e-5)
    text = out.read_text()
    assert "#   X1:SUS-QUAD_M0_DAMP_P_IN1: {gain: " in text
    assert sus_cli.load_model(out).compiled.parameters["I1y"] == i1y["best"]
    assert "gain" not in text.split("extends:")[1]   # no gain among the model's parameters


def test_gains_that_only_enter_as_a_ratio_are_unconstrained():
    """One measured TF sees its excitation and response gains only as g_r/g_e: both free are
    reported unconstrained and fully correlated (scaling both together changes nothing)."""
    from sus_cli.studies import compare

    damped = sus_cli.load_model(DAMPED)
    cmap_path = DATA / "quad_top_dtt_map.yaml"
    tfs, _ = compare.gather(damped, [str(DTT)], cmap_path)
    pitch = [b for b in tfs if b.output == "pitch0"]
    params = fitting.parse_free_gains(["X1:SUS-QUAD_M0_TEST_P_EXC", "X1:SUS-QUAD_M0_DAMP_P_IN1"], pitch)
    assert [p.start for p in params] == [100.0, 1e6]
    calls = []

    def evaluate(values):
        calls.append(values)
        return damped

    result = fitting.fit(evaluate, fitting.Problem(pitch, []), params)
    assert set(result.unconstrained) == set(p.name for p in params)
    assert result.correlation[0, 1] > 0.999
    assert calls == [{}]    # gain steps need no new model


@pytest.mark.parametrize("args, what", [
    (["--free-gain", "X1:NOPE"], "--free-gain X1:NOPE: no measured transfer function uses a mapped channel 'X1:NOPE'"),
    (["--free-gain", "X1:SUS-QUAD_M0_TEST_P_EXC=200:300"], "the map's gain 100 is outside the bounds"),
    (["--free-gain", "X1:SUS-QUAD_M0_TEST_P_EXC", "--free-gain", "X1:SUS-QUAD_M0_TEST_P_EXC"], "given twice"),
    (["--free-gain", "X1:SUS-QUAD_M0_TEST_P_EXC=a:b"], "bounds are numbers"),
])
def test_bad_free_gain_is_one_line_error(args, what):
    fit_error([DAMPED, "--measured", DTT, "--map", DTT_MAP, *args], what)


def test_free_gain_needs_a_map():
    fit_error([DAMPED, "--measured", DOCS_CSV, "--free-gain", "F_pitch0"], "channels in use: none",
              "give the channel map with --map")


def test_only_gains_free_writes_a_model_without_overrides(tmp_path):
    model = tmp_path / "quad_damped.yaml"
    model.write_text(DAMPED.read_text())
    out = tmp_path / "fitted.yaml"
    result = runner.invoke(app, ["fit", str(model), "--measured", str(DTT), "--map", str(DTT_MAP), "--free-gain",
                                 "X1:SUS-QUAD_M0_DAMP_L_IN1", "-o", str(out), "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["parameters"][0]["best"] == pytest.approx(1e6, rel=1e-6)
    assert out.read_text().endswith("extends: quad_damped.yaml\nparameters: {}\n")
    assert sus_cli.load_model(out).compiled.parameters == sus_cli.load_model(model).compiled.parameters
