"""The Python interface: Model methods agree with the lower-level calls, and the model-level
options (temperature override, plausibility warnings, bundled-model fallback) do what they say."""

import numpy as np
import pytest

import sus_cli
from helpers import LOSSY_TEMPERATURE, lossy_pendulum, model, pendulum_yaml
from sus_cli.analysis.noise import thermal_noise
from sus_cli.analysis.response import Dynamics


def test_transfer_has_named_signals_and_equals_the_dynamics(quad):
    f = np.array([0.1, 0.45, 1.0, 10.0])
    tf = quad.transfer(["x00", "F_x3"], ["x3", "pitch3"], f)
    dyn = Dynamics(quad)
    exact = dyn.transfer([dyn.input("x00"), dyn.input("x3")], [dyn.output("x3"), dyn.output("pitch3")], f)
    assert np.array_equal(tf["x3", "x00"], exact[:, 0, 0])
    assert np.array_equal(tf["pitch3", "F_x3"], exact[:, 1, 1])
    assert tf.unit("x3", "x00") == "m/m" and tf.unit("pitch3", "F_x3") == "rad/N"
    assert np.allclose(tf.magnitude("x3", "x00"), np.abs(exact[:, 0, 0]))
    with pytest.raises(sus_cli.UsageError, match="no output 'y3'"):
        tf["y3", "x00"]
    default = quad.transfer("x00", "x3")
    assert default.frequency.size == 1000 and default.frequency[0] == pytest.approx(0.01)


def test_noise_equals_thermal_noise(quad):
    f = np.array([5.0, 20.0, 100.0])
    noise = quad.noise("x3", f)
    dyn = Dynamics(quad)
    direct = thermal_noise(dyn, dyn.output("x3"), f)
    assert np.array_equal(noise.psd, direct.psd)
    assert set(noise.contributions) == set(direct.contributions)


def test_dominant_needs_no_names(quad):
    mode = quad.modes()[0]
    assert mode.dominant() == mode.dominant(quad.var_names, 0.3) == mode.dominant(0.3)
    assert mode.dominant(0.5) == [(n, a) for n, a in mode.dominant() if abs(a) >= 0.5]
    assert mode.amplitude("pitch3") == pytest.approx(mode.shape[quad.var_names.index("pitch3")])


def test_temperature_override_scales_the_noise_of_a_structural_loss():
    """Fluctuation–dissipation: with a temperature-independent φ the PSD is ∝ T; Q is unchanged."""
    f = np.array([1.0, 10.0])
    warm = lossy_pendulum("from")
    cold = lossy_pendulum("from", wire_temperature=100, temperature=20.0)
    assert cold.compiled.temperature == 20.0
    ratio = cold.noise("x1", f).psd / warm.noise("x1", f).psd
    assert np.allclose(ratio, 20.0 / LOSSY_TEMPERATURE, rtol=1e-12)   # the wire's own 100 K is overridden too
    q_cold, q_warm = ([m.q for m in x.modes()] for x in (cold, warm))
    assert [q is None for q in q_cold] == [q is None for q in q_warm]
    assert [q for q in q_cold if q] == pytest.approx([q for q in q_warm if q], rel=1e-12)
    with pytest.raises(sus_cli.ModelError, match="temperature must be positive"):
        sus_cli.load_model("quad", temperature=-4)


def test_temperature_override_reaches_dampers():
    tutorial = sus_cli.load_model("docs/examples/tutorial.yaml", temperature=4.0)
    assert [d.temperature for d in tutorial.compiled.dampers] == [4.0] * len(tutorial.compiled.dampers)


@pytest.mark.parametrize("change, words", [
    ("r: 2e-4", None),
    ("r: 0.15", "(radius 0.15 m) is implausibly thick"),
    ("L: 500", "length 500 m is implausibly long"),
])
def test_plausibility_warnings(change, words):
    text = pendulum_yaml().replace("r: 0.0002", change.replace("L: 500", "r: 0.0002")) if "r:" in change else \
        pendulum_yaml(length=500)
    loaded = model(text)
    if words is None:
        assert loaded.compiled.warnings == []
    else:
        assert any(words in w for w in loaded.compiled.warnings), loaded.compiled.warnings


def test_density_and_stress_warnings():
    base = pendulum_yaml(mass=2.0)
    dense = base.replace("inertia: [0.01, 0.01, 0.01],", "inertia: [0.01, 0.01, 0.01], shape: {box: [0.01, 0.01, 0.01]},")
    assert any("far from any solid" in w for w in model(dense).compiled.warnings)   # 2e6 kg/m³
    weak = base.replace("shear_modulus: 8.0e10}", "shear_modulus: 8.0e10, breaking_strength: 1e5}")
    loaded = model(weak)
    assert not any("stress" in w for w in loaded.warnings)       # not known before the equilibrium
    loaded.equilibrium()
    stress = 2.0 * 9.81 / (np.pi * 2e-4**2) / 1e6                # MPa
    assert any(f"stress {stress:.4g} MPa" in w and "breaking strength 0.1 MPa" in w for w in loaded.warnings)
    for name in sus_cli.bundled_models():                        # the bundled models are plausible
        quiet = sus_cli.load_model(name)
        quiet.equilibrium()
        assert quiet.warnings == [], name


def test_a_missing_yaml_named_like_a_bundled_model_falls_back(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    loaded = sus_cli.load_model("quad.yaml")
    assert loaded.compiled.name == sus_cli.load_model("quad").compiled.name
    assert loaded.warnings[0] == "no file quad.yaml here: using the bundled model 'quad'"
    with pytest.raises(sus_cli.ModelError, match="no such model file.*bundled model 'quad' exists"):
        sus_cli.load_model("elsewhere/quad.yaml")
    with pytest.raises(sus_cli.ModelError, match="no such model file.*bundled models: "):
        sus_cli.load_model("mine.yaml")


def test_plot_mode_writes_a_picture(tmp_path, quad):
    path = tmp_path / "m1.png"
    scale = quad.plot_mode(1, path)
    assert path.stat().st_size > 10_000 and scale > 0
    with pytest.raises(sus_cli.UsageError, match="exists"):
        quad.plot_mode(1, path)
    with pytest.raises(sus_cli.UsageError, match="mode must be between 1 and 24"):
        quad.plot_mode(99, tmp_path / "x.png")


def test_lazy_reexports():
    assert sus_cli.Dynamics is Dynamics
    assert sus_cli.thermal_noise is thermal_noise
    assert sus_cli.frequencies(1, 10, 3)[1] == pytest.approx(np.sqrt(10))
