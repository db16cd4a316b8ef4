"""Measurement readers (CSV, mode lists, DTT XML through dttxml), the channel map and `sus compare`."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app
from sus_cli.errors import ModelError
from sus_cli.studies import channelmap, compare, measurements, peaks
from helpers import one_line_error

DATA = Path(__file__).parent / "data"
DAMPED = DATA / "quad_damped.yaml"
DTT = DATA / "quad_top_pitch_dtt.xml"
DTT_MAP = DATA / "quad_top_dtt_map.yaml"
runner = CliRunner()


@pytest.fixture(scope="module")
def damped():
    return sus_cli.load_model(DAMPED)


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


# --- CSV ------------------------------------------------------------------------------------------

def test_csv_real_imag_and_magnitude_phase_give_the_same_tf(tmp_path):
    f = np.array([0.5, 1.0, 2.0])
    H = np.array([1 + 1j, -2 + 0.5j, 0.1 - 3j])
    a = write(tmp_path, "a.csv", "# excitation: F_x0\n# response: x0\n# averages: 7\nfrequency [Hz],real,imag,coherence\n"
              + "".join(f"{x},{float(h.real)!r},{float(h.imag)!r},0.9\n" for x, h in zip(f, H)))
    b = write(tmp_path, "b.csv", "freq, magnitude [dB], phase [rad]\n"
              + "".join(f"{x}, {float(20 * np.log10(abs(h)))!r}, {float(np.angle(h))!r}\n" for x, h in zip(f, H)))
    c = write(tmp_path, "c.csv", "f,mag,phase [deg],sigma\n"
              + "".join(f"{x},{float(abs(h))!r},{float(np.degrees(np.angle(h)))!r},0.05\n" for x, h in zip(f, H)))
    ta, tb, tc = (measurements.read_csv(p) for p in (a, b, c))
    for t in (ta, tb, tc):
        assert np.allclose(t.f, f) and np.allclose(t.H, H, rtol=1e-12)
    assert (ta.excitation, ta.response, ta.averages) == ("F_x0", "x0", 7)
    # Bendat & Piersol: sigma = sqrt((1 - coh) / (2 n coh)), here n = 7, coh = 0.9
    assert ta.uncertainty() == pytest.approx(np.full(3, np.sqrt(0.1 / (2 * 7 * 0.9))))
    assert np.all(tc.uncertainty() == 0.05) and tb.uncertainty() is None


@pytest.mark.parametrize("text, where, what", [
    ("frequency,real,imag,bogus\n1,2,3,4\n", ":1:", "unknown column 'bogus'"),
    ("frequency,real,imag\n1,2,3\n2,x,3\n", ":3:3: real:", "not a number"),
    ("frequency,real,imag\n1,2,3\n-2,1,3\n", ":3:1:", "frequency must be positive"),
    ("frequency,real\n1,2\n", ":1:", "give both real and imag"),
    ("frequency,real,imag,coherence\n1,2,3,1.5\n", ":2:", "coherence must be between 0 and 1"),
    ("frequency [kHz],real,imag\n1,2,3\n", "", "frequency unit must be Hz"),
    ("# only a comment\n", "", "no header row"),
    ("frequency,mag,phase [grad]\n1,2,3\n", ":1:", "phase unit must be deg or rad"),
    ("# averages: many\nfrequency,real,imag\n1,2,3\n", ":1:", "averages must be a positive whole number"),
])
def test_bad_csv_is_one_located_error(tmp_path, text, where, what):
    path = write(tmp_path, "bad.csv", text)
    with pytest.raises(ModelError) as err:
        measurements.read_csv(path)
    message = str(err.value)
    assert message.startswith(str(path) + where) and what in message and "\n" not in message


# --- mode lists -----------------------------------------------------------------------------------

def test_mode_lists_yaml_and_csv(tmp_path):
    y = write(tmp_path, "m.yaml", "modes:\n  - {frequency: 0.44, sigma: 0.001, label: x3, q: 1e5}\n  - 0.98\n")
    c = write(tmp_path, "m.csv", "frequency [Hz],sigma,label\n0.44,0.001,x3\n0.98,0.002,\n")
    my = measurements.read_mode_yaml(y)
    mc = measurements.read_csv(c)
    assert isinstance(mc, measurements.ModeList)
    assert my.frequencies.tolist() == mc.frequencies.tolist() == [0.44, 0.98]
    assert (my.modes[0].label, my.modes[0].sigma, my.modes[0].q) == ("x3", 0.001, 1e5)
    assert my.modes[1].sigma is None and mc.modes[1].sigma == 0.002 and mc.modes[1].label is None


@pytest.mark.parametrize("text, where, what", [
    ("modes:\n  - {frequency: 1.0}\n  - {frequncy: 2.0}\n", ":3:6: modes[1].frequncy:", "unknown key"),
    ("modes:\n  - {frequency: 1.0, sigma: -0.1}\n", ":2:22: modes[0].sigma:", "must be a positive number"),
    ("modes:\n  - {label: x3}\n", ":2:5: modes[0]:", "missing frequency"),
    ("mode: [1.0]\n", ":1:1:", "a mode list is a mapping with a 'modes' list"),
])
def test_bad_mode_list_is_one_located_error(tmp_path, text, where, what):
    path = write(tmp_path, "bad.yaml", text)
    with pytest.raises(ModelError) as err:
        measurements.read_mode_yaml(path)
    assert str(err.value).startswith(str(path) + where) and what in str(err.value)


# --- DTT ------------------------------------------------------------------------------------------

def test_dtt_file_is_what_the_script_writes():
    """The committed file is reproduced by tests/data/make_dtt.py (so the script documents it)."""
    sys.path.insert(0, str(DATA))
    try:
        import make_dtt
    finally:
        sys.path.remove(str(DATA))
    model = sus_cli.load_model(DAMPED)
    outputs = [s for s, _ in make_dtt.RESPONSES.values()]
    tf = model.transfer("F_pitch0", outputs, make_dtt.FREQUENCIES)
    responses = [g / make_dtt.EXCITATION_GAIN * tf.data[:, k, 0] for k, (_, g) in enumerate(make_dtt.RESPONSES.values())]
    text = make_dtt.dtt_xml(make_dtt.FREQUENCIES, responses, [make_dtt.coherence(make_dtt.FREQUENCIES)] * 2)
    assert text == DTT.read_text()


def test_dtt_read_back_through_dttxml(damped):
    tfs = measurements.dtt_transfer_functions(DTT)
    assert [(t.excitation, t.response) for t in tfs] == [
        ("X1:SUS-QUAD_M0_TEST_P_EXC", "X1:SUS-QUAD_M0_DAMP_P_IN1"), ("X1:SUS-QUAD_M0_TEST_P_EXC", "X1:SUS-QUAD_M0_DAMP_L_IN1")]
    f = np.logspace(np.log10(0.2), np.log10(8.0), 60)
    pitch = measurements.read_dtt(DTT, "X1:SUS-QUAD_M0_TEST_P_EXC", "X1:SUS-QUAD_M0_DAMP_P_IN1")
    assert pitch.averages == 10
    assert np.allclose(pitch.f, f, rtol=1e-7)          # stored as float32
    coh = 0.95 + 0.049 * (0.5 + 0.5 * np.cos(2 * np.pi * np.log10(f)))
    assert np.allclose(pitch.coherence, coh, rtol=1e-6)
    # the map's calibrations: -1e6 counts/rad over 100 counts/(N m) times the model's pitch0/F_pitch0
    cmap = channelmap.read_channel_map(DTT_MAP)
    bound = channelmap.bind(pitch, cmap, damped)
    assert (bound.input, bound.output, bound.factor) == ("F_pitch0", "pitch0", -1e4)
    direct = damped.transfer("F_pitch0", "pitch0", pitch.f).data[:, 0, 0]
    assert np.allclose(pitch.H, -1e4 * direct, rtol=3e-7)   # complex64 rounding
    assert np.allclose(compare.predict(damped, bound), pitch.H, rtol=3e-7)


@pytest.mark.parametrize("text, what", [
    ("<a><b/></a>\n", "not a DTT (diaggui LIGO_LW) file"),
    ('<?xml version="1.0"?>\n<LIGO_LW Name="x">\n<LIGO_LW Name="Result[0]"', ":3:"),
    ('<?xml version="1.0"?>\n<LIGO_LW Name="x"></LIGO_LW>\n', "no transfer function in this DTT file"),
    ("", "not a DTT file: XML syntax error"),
])
def test_corrupt_or_unrelated_xml_is_one_line_error(tmp_path, text, what):
    path = write(tmp_path, "meas.xml", text)
    result = runner.invoke(app, ["compare", "quad", "--measured", str(path)])
    one_line_error(result, str(path), what)


# --- channel map ----------------------------------------------------------------------------------

MAP = """channels:
  X1:SUS-QUAD_M0_TEST_P_EXC: {signal: F_pitch0, gain: 100}
  X1:SUS-QUAD_M0_DAMP_P_IN1: {signal: pitch0, gain: 1.0e6, sign: -1}
"""


@pytest.mark.parametrize("text, where, what", [
    (MAP.replace("signal: pitch0", "signal: pitch9"), ":3:31: channels.X1:SUS-QUAD_M0_DAMP_P_IN1.signal:",
     "not a model output"),
    (MAP.replace("signal: F_pitch0", "signal: F_bogus"), ":2:31: channels.X1:SUS-QUAD_M0_TEST_P_EXC.signal:",
     "not a model input"),
    (MAP + "measurements:\n  - {excitation: X1:SUS-QUAD_M0_TEST_P_EXC, response: X1:NOPE}\n",
     ":5:", "unknown channel 'X1:NOPE'"),
    (MAP.replace("gain: 100", "gain: -100"), ":2:", "gain must be a positive number"),
    (MAP.replace("sign: -1", "sign: 2"), ":3:", "sign must be 1 or -1"),
    (MAP.replace("signal: F_pitch0,", "signl: F_pitch0,"), ":2:", "unknown key"),
])
def test_bad_map_is_one_located_error(tmp_path, text, where, what):
    path = write(tmp_path, "map.yaml", text)
    result = runner.invoke(app, ["compare", str(DAMPED), "--measured", str(DTT), "--map", str(path)])
    line = one_line_error(result, what)
    assert line.startswith(f"error: {path}{where}"), line


def test_channel_not_in_the_map(tmp_path):
    path = write(tmp_path, "map.yaml", MAP)   # lacks the DAMP_L channel of the file's second TF
    result = runner.invoke(app, ["compare", str(DAMPED), "--measured", str(DTT), "--map", str(path)])
    one_line_error(result, str(DTT), "response channel 'X1:SUS-QUAD_M0_DAMP_L_IN1' is not in the channel map")


# --- peaks ------------------------------------------------------------------------------------------

def test_peak_of_a_damped_oscillator():
    """|H| = 1/|f0² − f² + i f f0/Q| peaks at f0 √(1 − 1/(2Q²)) (closed form); the finder gets it
    to a fraction of the grid spacing."""
    f = np.logspace(-1, 1, 400)
    for f0, Q in ((0.7, 10.0), (2.3, 3.0)):
        H = 1 / (f0**2 - f**2 + 1j * f * f0 / Q)
        found = peaks.find_peaks(f, H)
        assert found.size == 1
        assert found[0] == pytest.approx(f0 * np.sqrt(1 - 1 / (2 * Q**2)), rel=2e-3)


def test_pair_modes_is_one_to_one():
    assert peaks.pair_modes(np.array([1.0, 1.05]), np.array([0.5, 1.02, 1.5])).tolist() == [1, 2] or \
        peaks.pair_modes(np.array([1.0, 1.05]), np.array([0.5, 1.02, 1.5])).tolist() == [0, 1]
    assert peaks.pair_modes(np.array([1.0, 2.0]), np.array([0.99, 1.01, 2.02])).tolist() == [0, 2]


# --- sus compare ------------------------------------------------------------------------------------

def test_compare_dtt_with_map_end_to_end(tmp_path):
    plot = tmp_path / "compare.png"
    result = runner.invoke(app, ["compare", str(DAMPED), "--measured", str(DTT), "--map", str(DTT_MAP), "--json",
                                 "--plot", str(plot)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert [t["output"] for t in data["transfer_functions"]] == ["pitch0", "x0"]
    for t in data["transfer_functions"]:
        assert t["median_abs_log_ratio"] < 1e-6 and t["coherent_points"] == 60   # the data are the model's
    assert plot.stat().st_size > 10_000
    again = runner.invoke(app, ["compare", str(DAMPED), "--measured", str(DTT), "--map", str(DTT_MAP),
                                "--plot", str(plot)])
    one_line_error(again, str(plot), "--force")


def test_compare_mode_list_and_resonances(tmp_path, damped):
    modes = damped.modes()
    # a made-up measurement: the model's first four modes 1 % high, labelled by their coordinates
    lines = [f"  - {{frequency: {float(m.frequency * 1.01)!r}, sigma: {float(m.frequency * 0.005)!r}, "
             f"label: {m.dominant(0.0)[0][0]}}}"
             for m in modes.modes[:4]]
    path = write(tmp_path, "modes.yaml", "modes:\n" + "\n".join(lines) + "\n")
    result = runner.invoke(app, ["compare", str(DAMPED), "--measured", str(path), "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["mode_lists"][0]["modes"]
    assert [r["mode"] for r in rows] == [1, 2, 3, 4]
    for r, m in zip(rows, modes.modes):
        assert r["difference"] == pytest.approx(-0.01 * m.frequency, rel=1e-9)
        assert r["pull"] == pytest.approx(-2.0, rel=1e-6)
    plot = tmp_path / "modes.png"
    table = runner.invoke(app, ["compare", str(DAMPED), "--measured", str(path), "--plot", str(plot)])
    assert table.exit_code == 0 and "Measured modes" in table.output
    assert plot.stat().st_size > 5_000


def test_compare_peaks_of_a_csv_are_near_model_modes(tmp_path, damped):
    f = np.logspace(np.log10(0.2), np.log10(8), 400)
    H = damped.transfer("F_x0", "x0", f).data[:, 0, 0]
    path = write(tmp_path, "x0.csv", "# excitation: F_x0\n# response: x0\nfrequency,real,imag\n"
                 + "".join(f"{float(a)!r},{float(h.real)!r},{float(h.imag)!r}\n" for a, h in zip(f, H)))
    result = runner.invoke(app, ["compare", str(DAMPED), "--measured", str(path), "--json"])
    assert result.exit_code == 0, result.output
    tf = json.loads(result.stdout)["transfer_functions"][0]
    assert tf["median_abs_log_ratio"] < 1e-12
    assert len(tf["peaks"]) >= 3
    # damped peaks sit near, not at, the undamped modes: within 5 %
    assert all(abs(p["difference"]) < 0.05 * p["model"] for p in tf["peaks"])


def test_measured_frequencies_outside_the_model_range(tmp_path):
    path = write(tmp_path, "hf.csv", "# excitation: F_x0\n# response: x0\nfrequency,real,imag\n1,1,0\n500,1,0\n")
    result = runner.invoke(app, ["compare", "quad", "--measured", str(path)])
    one_line_error(result, str(path), "500 Hz is outside the model's range", "--fmax")
    ok = runner.invoke(app, ["compare", "quad", "--measured", str(path), "--fmax", "100", "--json"])
    assert ok.exit_code == 0, ok.output
    modes = write(tmp_path, "m.yaml", "modes:\n  - 0.5\n  - 90.0\n")
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(modes)]), f"{modes}:3:",
                   "measured mode 90 Hz is outside the model's range")


def test_unnamed_signals_and_unknown_names(tmp_path):
    path = write(tmp_path, "t.csv", "frequency,real,imag\n1,1,0\n")
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(path)]), "the excitation is not named")
    ok = runner.invoke(app, ["compare", "quad", "--measured", str(path), "--in", "F_x0", "--out", "x0", "--json"])
    assert ok.exit_code == 0, ok.output
    bad = write(tmp_path, "b.csv", "# excitation: F_x0\n# response: x9\nfrequency,real,imag\n1,1,0\n")
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(bad)]), "response 'x9' is not a model output")
    one_line_error(runner.invoke(app, ["compare", "quad"]), "--measured")
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(tmp_path / "nope.csv")]), "nope.csv")


def test_empty_missing_and_odd_files(tmp_path):
    empty = write(tmp_path, "empty.yaml", "\n")
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(empty)]), f"{empty}:1:1:",
                   "the file is empty")
    folder = tmp_path / "folder.xml"
    folder.mkdir()
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(folder)]), str(folder),
                   "not a regular file")
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(tmp_path / "none.csv")]),
                   "none.csv: cannot read file")
    odd = write(tmp_path, "tf.json", "{}")
    one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(odd)]), "unknown measurement file type")


def test_labels_keep_close_modes_of_different_types_apart():
    """The quad's yaw1 and pitch1 modes are 0.15 % apart: noisy measurements can come in the other
    order, and their labels still pair them with the right model modes."""
    from sus_cli.analysis.modes import Mode, Modes

    names = ["yaw1", "pitch1"]
    model = Modes(names, [Mode(1, 3.0206, 0.0, np.array([1.0, 0.1]), False, names=names),
                          Mode(2, 3.0250, 0.0, np.array([0.1, 1.0]), False, names=names)])
    swapped = measurements.ModeList("m", [measurements.MeasuredMode(3.0240, 0.003, label="yaw1"),
                                          measurements.MeasuredMode(3.0215, 0.003, label="pitch1")])
    assert compare.pair_mode_list(model, swapped).tolist() == [0, 1]
    unlabelled = measurements.ModeList("m", [measurements.MeasuredMode(3.0240, 0.003),
                                             measurements.MeasuredMode(3.0215, 0.003)])
    assert compare.pair_mode_list(model, unlabelled).tolist() == [1, 0]   # by frequency alone


# --- mode shapes and the MAC ------------------------------------------------------------------------

TOP = ["x0", "y0", "z0", "yaw0", "pitch0", "roll0"]   # the top-mass coordinates a measurement sees


def measured_shape(mode, rng, noise=0.1):
    """A mode's shape seen on the top mass only, with Gaussian noise of ``noise`` times its largest amplitude."""
    phi = np.array([mode.amplitude(c) for c in TOP])
    phi = phi + noise * np.max(np.abs(phi)) * rng.standard_normal(phi.size)
    return [measurements.ShapeEntry(c, float(a), "m") for c, a in zip(TOP, phi)]


def test_mac_of_the_model_shapes_is_one_on_the_diagonal():
    """MAC of a shape with itself is 1 and is blind to scale and sign; of two modes of a symmetric
    problem (orthogonal shapes on the coordinates used) it is 0; computed here by hand."""
    from sus_cli.analysis.modes import Mode, Modes

    names = ["a", "b", "c"]
    model = Modes(names, [Mode(1, 1.0, 0.0, np.array([1.0, 1.0, 0.0]) / np.sqrt(2), False, names=names),
                          Mode(2, 2.0, 0.0, np.array([1.0, -1.0, 0.5]) / 1.5, False, names=names)])
    ml = measurements.ModeList("m", [
        measurements.MeasuredMode(1.0, shape=[measurements.ShapeEntry("a", -3.0, "m"),
                                              measurements.ShapeEntry("b", -3.0, "m")]),
        measurements.MeasuredMode(2.0, shape=[measurements.ShapeEntry("a", 1.0, "m"),
                                              measurements.ShapeEntry("c", 1.0, "m")]),
        measurements.MeasuredMode(3.0)])
    mac = compare.mac_matrix(model, ml)
    assert mac[0] == pytest.approx([1.0, 0.0], abs=1e-15)
    # (a, c) = (1, 1) against (1/√2, 0): 1/2; against (1, 0.5)/1.5: (1.5)²/(2 · 1.25) = 0.9
    assert mac[1] == pytest.approx([0.5, 0.9], rel=1e-12)
    assert np.all(np.isnan(mac[2]))


def test_shapes_pair_close_modes_with_swapped_frequencies():
    """The quad's pitch1 and yaw1 modes (2.991 and 3.014 Hz) measured with noise that swaps their
    frequencies: by frequency alone they pair crosswise; with their shapes seen on the top mass
    (10 % noise) they pair right, for every noise seed."""
    modes = sus_cli.load_model("quad").modes()
    pitch, yaw = modes.modes[16], modes.modes[17]
    assert pitch.dominant(0.3)[0][0] == "pitch1" and yaw.dominant(0.3)[0][0] == "yaw1"
    f_pitch, f_yaw = 3.0160, 2.9950        # 1.7σ and 1.3σ of noise off their modes, crossed
    plain = measurements.ModeList("m", [measurements.MeasuredMode(f_pitch, 0.015),
                                        measurements.MeasuredMode(f_yaw, 0.015)])
    assert compare.pair_mode_list(modes, plain).tolist() == [17, 16]   # crosswise
    rng = np.random.default_rng(3)
    for _ in range(20):
        shaped = measurements.ModeList("m", [
            measurements.MeasuredMode(f_pitch, 0.015, shape=measured_shape(pitch, rng)),
            measurements.MeasuredMode(f_yaw, 0.015, shape=measured_shape(yaw, rng))])
        assert compare.pair_mode_list(modes, shaped).tolist() == [16, 17]
        mac = compare.mac_matrix(modes, shaped)
        assert mac[0, 16] > 0.8 and mac[0, 17] < 0.2 and mac[1, 17] > 0.8 and mac[1, 16] < 0.2


def test_mode_shapes_from_yaml_and_csv_and_the_compare_table(tmp_path):
    modes = sus_cli.load_model("quad").modes()
    pitch, yaw = modes.modes[16], modes.modes[17]
    amp = lambda m, c: float(m.amplitude(c))  # noqa: E731
    yaml_file = write(tmp_path, "modes.yaml", "modes:\n"
                      f"  - {{frequency: 3.016, sigma: 0.015, shape: {{pitch0: {amp(pitch, 'pitch0')!r}, "
                      f"yaw0: {amp(pitch, 'yaw0')!r}, x0: {amp(pitch, 'x0')!r}}}}}\n"
                      f"  - {{frequency: 2.995, sigma: 0.015, shape: {{pitch0: {amp(yaw, 'pitch0')!r}, "
                      f"yaw0: {amp(yaw, 'yaw0')!r}, x0: {amp(yaw, 'x0')!r}}}}}\n")
    csv_file = write(tmp_path, "modes.csv", "frequency,sigma,shape:pitch0,shape:yaw0, shape: x0\n"
                     + "".join(f"{f},0.015,{amp(m, 'pitch0')!r},{amp(m, 'yaw0')!r},{amp(m, 'x0')!r}\n"
                               for f, m in ((3.016, pitch), (2.995, yaw))))
    a, b = measurements.read_mode_yaml(yaml_file), measurements.read_csv(csv_file)
    for ml in (a, b):
        assert [[(e.coordinate, e.amplitude) for e in m.shape] for m in ml.modes] == \
            [[(c, amp(m, c)) for c in ("pitch0", "yaw0", "x0")] for m in (pitch, yaw)]
    result = runner.invoke(app, ["compare", "quad", "--measured", str(csv_file), "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["mode_lists"][0]["modes"]
    assert [r["mode"] for r in rows] == [17, 18]
    assert [r["mac"] for r in rows] == pytest.approx([1.0, 1.0], rel=1e-12)   # the model's own shapes
    table = runner.invoke(app, ["compare", "quad", "--measured", str(yaml_file)])
    assert table.exit_code == 0 and "MAC" in table.output and "1.000" in table.output
    # a CSV mode without a value in a shape column simply has that coordinate unmeasured
    partial = write(tmp_path, "partial.csv", "frequency,shape:pitch0,shape:yaw0\n3.0,1.0,\n3.1,,\n")
    got = measurements.read_csv(partial)
    assert [[e.coordinate for e in m.shape] for m in got.modes] == [["pitch0"], []]


@pytest.mark.parametrize("name, text, where, what", [
    ("m.yaml", "modes:\n  - {frequency: 3.0, shape: {pitch0: 1.0, pitch9: 0.1}}\n",
     ":2:43: modes[0].shape.pitch9:", "unknown coordinate 'pitch9' in a measured mode shape"),
    ("m.yaml", "modes:\n  - frequency: 3.0\n    shape:\n      pitch0: big\n", ":4:7: modes[0].shape.pitch0:",
     "a shape amplitude is a finite number"),
    ("m.yaml", "modes:\n  - {frequency: 3.0, shape: [1, 2]}\n", ":2:", "a mode shape is a mapping"),
    ("m.yaml", "modes:\n  - {frequency: 3.0, shape: {pitch0: 0}}\n", ":2:", "needs a nonzero amplitude"),
    ("m.csv", "frequency,shape:pitch0,shape:yawww\n3.0,1.0,0.2\n", ":2:9: shape:yawww:",
     "unknown coordinate 'yawww'"),
    ("m.csv", "frequency,shape:pitch0\n3.0,1.0\n3.1,x\n", ":3:5: shape:pitch0:",
     "a shape amplitude is a number, m or rad (got 'x')"),
    ("m.csv", "frequency,shape:\n3.0,1.0\n", ":1:11:", "a shape column names its coordinate"),
    ("m.csv", "frequency,real,imag,shape:pitch0\n3.0,1.0,0,1\n", ":1:", "shape columns belong to a mode list"),
])
def test_bad_mode_shape_is_one_located_error(tmp_path, name, text, where, what):
    path = write(tmp_path, name, text)
    line = one_line_error(runner.invoke(app, ["compare", "quad", "--measured", str(path)]), what)
    assert line.startswith(f"error: {path}{where}"), line
