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
