"""Studies of many models: sweeps, Monte Carlo, sensitivities, study files, executors and resuming.

Every check is against something independent of the study code: the pendulum's closed form
√(g/l)/2π, the one-at-a-time path ``load_model(..., overrides=…)``, the nominal model, a
finite-difference linearisation of the coupling, and two independent derivative routes.
"""

import json
import math
import textwrap

import numpy as np
import pytest
from typer.testing import CliRunner

from helpers import G, STEEL, pendulum_yaml
from sus_cli.api import load_model
from sus_cli.cli import app
from sus_cli.studies import executors, runner as study_runner
from sus_cli.studies.distributions import parse_tolerance
from sus_cli.studies.mc import draws, run_mc
from sus_cli.studies.sensitivity import sensitivities
from sus_cli.studies.study import Study, parse_vary, read_study
from sus_cli.studies.sweep import run_sweep
from sus_cli.studies.tracking import mac, match, predecessor
from sus_cli.studies.variants import Variants

cli = CliRunner()

E, RADIUS, MASS = 2.0e11, 2e-4, 2.0


def run(*args):
    return cli.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def pendulum(tmp_path_factory):
    path = tmp_path_factory.mktemp("studies") / "pendulum.yaml"
    path.write_text(textwrap.dedent(pendulum_yaml(length=1.0, mass=MASS, radius=RADIUS)))
    return path


@pytest.fixture(scope="module")
def quad():
    return Variants("quad")


def pendulum_frequency(length):
    """√(g/l)/2π with l the stretched length L (1 + m g / (E A)) of a point mass on a massless wire."""
    stretched = length * (1 + MASS * G / (E * math.pi * RADIUS ** 2))
    return math.sqrt(G / stretched) / (2 * math.pi)


def test_pendulum_sweep_follows_closed_form(pendulum):
    study = Study("sweep", str(pendulum), vary=(parse_vary("L=0.5:2:7"),))
    result = run_sweep(study, Variants(pendulum))
    assert result.ok.all()
    lengths = np.linspace(0.5, 2, 7)
    x_mode = [k for k in range(len(result.labels)) if set(result.dofs[:, k]) == {"x"}]
    assert len(x_mode) == 1
    expected = np.array([pendulum_frequency(L) for L in lengths])
    np.testing.assert_allclose(result.frequencies[:, x_mode[0]], expected, rtol=1e-9)


def test_quad_m3_sweep_reproduces_set(quad):
    study = Study("sweep", "quad", vary=(parse_vary("m3=30:50:3"),), what=("modes", "tf:x00:x3@1"))
    result = run_sweep(study, quad)
    for k, m3 in enumerate([30.0, 50.0, 40.0][:0] or [30.0, 40.0, 50.0]):
        one = load_model("quad", overrides={"m3": m3})
        f = one.modes().frequencies
        np.testing.assert_allclose(np.sort(result.frequencies[k]), f, rtol=1e-10, atol=0)
        h = one.transfer("x00", "x3", f=[1.0])["x3", "x00"][0]
        assert result.values[k, 0] == pytest.approx(abs(h), rel=1e-10)


def test_tracking_follows_a_crossing():
    # two modes whose frequencies cross: the shapes keep their identity, the sort order does not
    mass = np.eye(2)
    a, b = np.array([1.0, 0.1]), np.array([-0.1, 1.0])
    order, m = match(np.c_[a, b], np.c_[b, a], mass)
    assert list(order) == [1, 0] and np.allclose(m, 1.0)
    assert mac(np.c_[a], np.c_[b], mass)[0, 0] == pytest.approx(0.0, abs=1e-30)
    assert predecessor((2, 0)) == (1, 0) and predecessor((1, 3)) == (1, 2) and predecessor((0, 0)) is None


def test_per_copy_values_match_a_shared_override(quad):
    copies = quad.copies_using("d0")
    assert copies == ["UIM.+x+y", "UIM.+x-y", "UIM.-x+y", "UIM.-x-y"]
    each = quad.model(copy_overrides={c: {"d0": 0.0012} for c in copies}).modes().frequencies
    shared = load_model("quad", overrides={"d0": 0.0012}).modes().frequencies
    np.testing.assert_allclose(each, shared, rtol=1e-10)


@pytest.mark.parametrize("build", ["as-built", "design"])
def test_mc_with_zero_spread_is_nominal(quad, build):
    study = Study("mc", "quad", tolerances=(parse_tolerance("d0+=normal(0, 0)"),), samples=1, seed=3, build=build)
    result = run_mc(study, quad)
    nominal = load_model("quad").modes().frequencies
    assert result.ok.all() and result.inputs.shape == (1, 4)
    np.testing.assert_allclose(result.frequencies[0], nominal, rtol=1e-10)


def test_as_built_holds_the_cut_lengths(quad):
    """As built, a wire keeps its nominal unstretched length (plus the change of its loaded length);
    designed anew, the loaded length is met again."""
    l1 = quad.parameters["l1"]
    built = quad.model(copy_overrides={"UIM.+x+y": {"l1": l1 + 1e-4}}, as_built=True).equilibrium()
    nominal = quad.nominal_equilibrium
    assert built.unstretched["UIM.+x+y"] == pytest.approx(nominal.unstretched["UIM.+x+y"] + 1e-4, abs=1e-15)
    assert built.unstretched["UIM.-x-y"] == nominal.unstretched["UIM.-x-y"]
    designed = quad.model(copy_overrides={"UIM.+x+y": {"l1": l1 + 1e-4}}).equilibrium()
    assert designed.lengths["UIM.+x+y"] == pytest.approx(l1 + 1e-4, rel=1e-9)


def test_pitch_yaw_coupling_is_linear_in_sigma(quad):
    """Independent copy tolerances break the symmetry: pitch3 ← yaw torque appears, and at small σ
    it is the finite-difference linearisation Σ_i (∂r/∂d0_i) δ_i (r = pitch3/yaw3 under F_yaw3)."""
    coupling = "coupling:F_yaw3:pitch3/yaw3@1"
    copies = quad.copies_using("d0")
    d0, h = quad.parameters["d0"], 1e-7

    def ratio(model):
        tf = model.transfer("F_yaw3", ["pitch3", "yaw3"], f=[1.0])
        return tf["pitch3", "F_yaw3"][0] / tf["yaw3", "F_yaw3"][0]

    assert abs(ratio(quad.nominal)) < 1e-12    # symmetric: no coupling
    slopes = np.array([(ratio(quad.model(copy_overrides={c: {"d0": d0 + h}}, as_built=True)) -
                        ratio(quad.model(copy_overrides={c: {"d0": d0 - h}}, as_built=True))) / (2 * h)
                       for c in copies])
    spreads = []
    for sigma in (1e-7, 2e-7):
        study = Study("mc", "quad", tolerances=(parse_tolerance(f"d0+=normal(0, {sigma})"),), samples=2, seed=7,
                      what=(coupling,))
        result = run_mc(study, quad)
        deltas = result.inputs - d0
        predicted = np.abs(deltas @ slopes)
        np.testing.assert_allclose(result.output(coupling), predicted, rtol=2e-3)
        spreads.append(result.output(coupling))
    np.testing.assert_allclose(spreads[1] / spreads[0], 2.0, rtol=2e-3)   # same seed, twice the σ


def test_sensitivity_of_pendulum_length_is_minus_half(pendulum):
    s = sensitivities(Variants(pendulum), ["L"])
    live = s.frequencies > 0
    np.testing.assert_allclose(s.difference[live, 0], -0.5, rtol=1e-6)
    finite = live & np.isfinite(s.eigen[:, 0])
    assert finite.sum() >= 2   # the x/y pair is degenerate: only the eigen route leaves it out
    np.testing.assert_allclose(s.eigen[finite, 0], -0.5, rtol=1e-6)


def test_sensitivity_methods_agree_on_the_quad(quad):
    s = sensitivities(quad, ["m3"])
    both = np.isfinite(s.eigen[:, 0])
    assert both.sum() >= 20
    scale = np.maximum(np.abs(s.difference[both, 0]), 1e-2)
    assert np.max(np.abs(s.difference[both, 0] - s.eigen[both, 0]) / scale) < 1e-6


def _pendulum_mc(pendulum, samples=6):
    return Study("mc", str(pendulum), tolerances=(parse_tolerance("L=uniform(0.9, 1.1)"),
                                                  parse_tolerance("m+=normal(0, 0.1)")),
                 samples=samples, seed=11, what=("modes", "tf:x00:x1@0.3"))


def _same(a, b):
    assert np.array_equal(a.inputs, b.inputs)
    assert np.array_equal(a.frequencies, b.frequencies, equal_nan=True)
    assert np.array_equal(a.values, b.values, equal_nan=True)


def test_same_seed_same_results_on_every_executor(pendulum):
    study = _pendulum_mc(pendulum)
    variants = Variants(pendulum)
    serial = run_mc(study, variants, executor=executors.InProcess())
    local = run_mc(study, variants, executor=executors.LocalProcesses(2))
    _same(serial, local)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cl:
        cluster = run_mc(study, variants, executor=executors.DaskCluster(cl.scheduler_address))
    _same(serial, cluster)
    # the draws depend on the seed and the sample only
    first, _, _ = draws(_pendulum_mc(pendulum, samples=3), variants)
    assert [s.overrides for s in first] == [s.overrides for s in draws(study, variants)[0][:3]]


def test_a_designed_quad_sweep_is_the_same_on_one_or_two_processes():
    # the quad's four wires on one body leave a self-stress: its variants' singular Newton systems
    # are solved on null spaces seeded by the nominal model, so a worker that starts with another
    # sample than the main process gets the same bits (it did not when the first variant seeded them)
    from sus_cli.studies.study import study_variants

    study = Study("sweep", "quad", vary=(parse_vary("m3=39.5:39.7:6"),), what=("modes",))
    variants = study_variants(study)
    serial = run_sweep(study, variants, executor=executors.InProcess())
    local = run_sweep(study, variants, executor=executors.LocalProcesses(2))
    _same(serial, local)


def test_faults_are_recorded_and_the_study_goes_on(pendulum):
    study = Study("sweep", str(pendulum), vary=(parse_vary("L=-1:1:3"),))   # L = -1 and 0 cannot be built
    result = run_sweep(study, Variants(pendulum))
    assert list(result.ok) == [False, False, True]
    assert "positive" in result.reasons[0] or "L" in result.reasons[0]
    rows = [r for r in result.rows() if r["sample"] == 0]
    assert rows == [{**rows[0], "output": "fault"}] and rows[0]["status"] == result.reasons[0]


class _Interrupted:
    """Runs some samples, then stops as a Ctrl-C would."""
    workers = 1

    def __init__(self, after):
        self.after, self.ran = after, []

    def run(self, job, samples):
        for k, s in enumerate(samples):
            if k == self.after:
                raise KeyboardInterrupt
            self.ran.append(s.index)
            yield executors.run_sample(job, s)

    def close(self):
        pass


def test_resume_completes_an_interrupted_study(pendulum, tmp_path, monkeypatch):
    monkeypatch.setattr(study_runner, "CHUNK_SAMPLES", 2)
    study, variants = _pendulum_mc(pendulum), Variants(pendulum)
    out = tmp_path / "mc.csv"
    with pytest.raises(KeyboardInterrupt):
        run_mc(study, variants, executor=_Interrupted(4), output=out)
    assert len(list(study_runner.partial_folder(out).glob("chunk-*.npz"))) >= 2
    from sus_cli.errors import UsageError

    with pytest.raises(UsageError, match="--resume"):
        run_mc(study, variants, output=out)
    again = _Interrupted(10 ** 6)
    resumed = run_mc(study, variants, executor=again, output=out, resume=True)
    assert again.ran == [4, 5]                    # only the missing samples ran
    _same(resumed, run_mc(study, variants))
    other = _pendulum_mc(pendulum, samples=7)
    with pytest.raises(UsageError, match="another study"):
        run_mc(other, variants, output=out, resume=True)


def test_cli_sweep_writes_parquet_and_plot(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    out, png = tmp_path / "sweep.parquet", tmp_path / "sweep.png"
    result = run("sweep", "quad", "--vary", "m3=38:42:2", "--workers", "1", "-o", out, "--plot", png)
    assert result.exit_code == 0, result.output
    table = pq.read_table(out)
    meta = table.schema.metadata
    assert json.loads(meta[b"study"])["vary"][0]["name"] == "m3" and meta[b"sus_version"]
    rows = table.to_pylist()
    assert len(rows) == 2 * 24 and {r["output"] for r in rows} == {f"f{k}" for k in range(1, 25)}
    assert png.stat().st_size > 10_000
    again = run("sweep", "quad", "--vary", "m3=38:42:2", "--workers", "1", "-o", out)
    assert again.exit_code == 1 and "--force" in again.output   # nothing overwritten


def test_cli_mc_json_and_csv(pendulum, tmp_path):
    out = tmp_path / "mc.csv"
    result = run("mc", pendulum, "--tolerance", "L+=normal(0,0.01)", "--samples", 4, "--seed", 2, "--workers", 1,
                 "--limit", "f4<0.5", "-o", out, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["samples"] == 4 and data["study"]["seed"] == 2
    breaks = {b["sample"] for b in data["broken"]}
    lines = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")]
    assert lines[0].startswith("sample,L@w,output,value")   # the one copy that uses L
    f4 = {int(ln.split(",")[0]): float(ln.split(",")[3]) for ln in lines[1:] if ",f4," in ln}
    assert breaks == {s for s, v in f4.items() if not v < 0.5}


def test_cli_sensitivity_json(pendulum):
    result = run("sensitivity", pendulum, "--params", "L", "--json")
    assert result.exit_code == 0, result.output
    modes = json.loads(result.stdout)["modes"]
    assert modes[-1]["difference"]["L"] == pytest.approx(-0.5, rel=1e-6)


def test_study_file_is_the_same_study(tmp_path, pendulum):
    path = tmp_path / "study.yaml"
    path.write_text(f"study: sweep\nmodel: {pendulum.name}\nvary: ['L=0.5:1:2']\n")
    (tmp_path / pendulum.name).write_text(pendulum.read_text())
    from_file = run("sweep", "--study", path, "--json", "--workers", 1)
    from_flags = run("sweep", tmp_path / pendulum.name, "--vary", "L=0.5:1:2", "--json", "--workers", 1)
    assert from_file.exit_code == 0, from_file.output
    a, b = json.loads(from_file.stdout), json.loads(from_flags.stdout)
    assert a["points"] == b["points"]


@pytest.mark.parametrize("text, message", [
    ("study: sweep\nmodel: quad\nvary: ['m3=1:2:0']\n", r"study.yaml:3:\d+: vary\[0\]: .*at least 1"),
    ("study: mc\nmodel: quad\ntolerances: ['d0=normal(0,-1)']\nsamples: 2\n", r"study.yaml:3:\d+: tolerances\[0\]: .*sigma"),
    ("study: sweep\nmodel: quad\nvary: ['m3=1:2:3']\nbogus: 1\n", r"study.yaml:4:\d+: bogus: unknown key"),
    ("study: mc\nmodel: quad\ntolerances: ['d0=normal(0,1)']\nsamples: zero\n", r"study.yaml:4:\d+: samples:"),
    ("study: sweep\nmodel: quad\nvary:\n  - m3=1:2:2\n  - nope=1:2:2\n", r"study.yaml:5:\d+: vary\[1\]: unknown parameter 'nope'"),
    ("study: sweep\nmodel: quad\n", r"study.yaml:1:\d+: study: a sweep needs 'vary'"),
])
def test_bad_study_files(tmp_path, text, message):
    path = tmp_path / "study.yaml"
    path.write_text(text)
    result = run("mc" if "mc" in text.split("\n")[0] else "sweep", "--study", path)
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in result.output
    import re
    assert re.search(message, lines[0]), lines[0]


@pytest.mark.parametrize("args, message", [
    (["sweep", "quad", "--vary", "nope=1:2:3"], "unknown parameter 'nope'"),
    (["sweep", "quad", "--vary", "m3=1:2:0"], "N must be at least 1"),
    (["sweep", "quad", "--vary", "m3=1:2"], "NAME=START:STOP:N"),
    (["mc", "quad", "--tolerance", "d0=normal(0,-1)", "--samples", "2"], "sigma must not be negative"),
    (["mc", "quad", "--tolerance", "d0=uniform(2,1)", "--samples", "2"], "a ≤ b"),
    (["mc", "quad", "--tolerance", "d0=poisson(1)", "--samples", "2"], "unknown distribution"),
    (["mc", "quad", "--tolerance", "d0@UIM.+x+z=normal(0,1e-4)", "--samples", "1"], "not a copy that uses d0"),
    (["mc", "quad", "--tolerance", "d0=normal(0,1)", "--samples", "0"], "--samples must be at least 1"),
    (["mc", "quad", "--tolerance", "d0=normal(0,1)", "--samples", "1", "--resume"], "give -o"),
    (["sweep", "quad", "--vary", "m3=1:2:2", "--what", "tf:x00@1"], "tf:IN:OUT@F"),
    (["sensitivity", "quad", "--params", "nope"], "unknown parameter 'nope'"),
    (["sweep", "quad", "--vary", "m3=1:2:2", "--workers", "0"], "--workers must be at least 1"),
])
def test_bad_command_lines(args, message):
    result = run(*args)
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines


def test_blas_is_single_threaded():
    from threadpoolctl import threadpool_info

    import sus_cli.api  # noqa: F401  (limits the threads when imported)

    blas = [i for i in threadpool_info() if i["user_api"] == "blas"]
    assert blas and all(i["num_threads"] == 1 for i in blas)


def test_a_dying_worker_is_a_fault_and_the_study_goes_on(pendulum):
    from studies_worker import dying_batch

    study = _pendulum_mc(pendulum, samples=5)
    result = run_mc(study, Variants(pendulum), executor=executors.LocalProcesses(2, task=dying_batch))
    assert list(result.ok) == [True, True, False, True, True]
    assert "worker process died" in result.reasons[2]
    _same_rows = run_mc(study, Variants(pendulum))
    np.testing.assert_array_equal(result.frequencies[result.ok], _same_rows.frequencies[result.ok])


def test_unknown_copy_is_an_error():
    from sus_cli.errors import ModelError
    from sus_cli.model.compiler import compile_model
    from sus_cli.model.files import locate_model, read_yaml

    source = read_yaml(locate_model("quad")[0])
    with pytest.raises(ModelError, match=r"unknown element copy 'UIM\.\+x\+z'.*UIM\.\+x\+y"):
        compile_model(source, copy_overrides={"UIM.+x+z": {"d0": 0.002}})


def test_warm_start_reaches_the_same_equilibrium(quad, pendulum):
    from sus_cli.mechanics.equilibrium import solve_equilibrium
    from sus_cli.model.compiler import compile_model

    compiled = compile_model(quad.source, {"m3": 41.0, "d0": 0.0012})
    cold = solve_equilibrium(compiled)
    warm = solve_equilibrium(compiled, start=quad.nominal_equilibrium)
    assert warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.x, cold.x, rtol=0, atol=1e-12)
    stiffness = {w.name: w.term.stiffness for w in compiled.wires}
    for name, tension in cold.tensions.items():
        # the four wires on a body leave a self-stress that the solver fixes to its tolerance:
        # tensions to 1e-9, so unstretched lengths l0 = l − T/k to 1e-9 × T/k
        assert warm.tensions[name] == pytest.approx(tension, rel=1e-9)
        assert abs(warm.unstretched[name] - cold.unstretched[name]) <= 1e-9 * tension / stiffness[name]
    np.testing.assert_allclose(warm.matrices.K, cold.matrices.K, rtol=1e-8, atol=1e-8 * np.abs(cold.matrices.K).max())
    with pytest.raises(ValueError, match="another structure"):
        solve_equilibrium(compiled, start=Variants(pendulum).nominal_equilibrium)
