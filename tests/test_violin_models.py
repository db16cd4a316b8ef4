"""Wires with mass in whole models: the bundled quad, pygwinc's quad, the switches and the CLI."""

import json
from pathlib import Path

import numpy as np
import pytest

import sus_cli
from helpers import model
from sus_cli.analysis.noise import K_BOLTZMANN, thermal_noise

DATA = Path(__file__).parent / "data" / "gwinc_quad.yaml"


@pytest.fixture(scope="module")
def quads():
    return sus_cli.load_model("quad"), sus_cli.load_model("quad", without=("violin",))


def fibre_modes(sus, direction="x", fmax=2000.0):
    rows = [r for r in sus.wire_modes(fmax) if r["group"] == "wire fibre"]
    return [m for m in rows[0]["modes"] if m["direction"] == direction]


def test_quad_first_fibre_violin_mode_is_near_496_hz(quads):
    """The string formula on the flexure length with the mass conserved (μ = ρ A l0/L) gives 496.6 Hz;
    the density per unstretched length taken per loaded length (ρ A) would give 493.9 Hz."""
    sus, _ = quads
    eq = sus.equilibrium()
    (first,) = [m for m in fibre_modes(sus) if m["number"] == 1]
    tension, length, l0 = eq.tensions["fibre.+x+y"], eq.lengths["fibre.+x+y"], eq.unstretched["fibre.+x+y"]
    area = np.pi * 200e-6**2
    conserved = np.sqrt(tension / (2200 * area * l0 / length)) / (2 * length)
    assert first["frequency"] == pytest.approx(496.6, abs=0.1)
    assert first["frequency"] == pytest.approx(conserved, rel=2e-4)   # bending: O((a/L)²) on the flexure length
    assert np.sqrt(tension / (2200 * area)) / (2 * length) == pytest.approx(493.9, abs=0.1)
    assert first["q"] == pytest.approx(5.6e8, rel=0.05)
    # every wire copy is listed, with violin modes in two directions
    rows = sus.wire_modes(1000)
    assert len(rows) == len(sus.compiled.wires)
    for row in rows:
        kinds = {(m["kind"], m["number"]) for m in row["modes"]}
        assert ("violin", 1) in kinds
        assert sum(1 for m in row["modes"] if m["number"] == 1 and m["kind"] == "violin") == 2


def test_quad_noise_at_low_frequency_is_unchanged(quads):
    """10–50 Hz within 1 % of the massless wires (the change grows as (f/f_violin)²: 2.8 % at 100 Hz,
    where the fibres' bending energy per unit end motion falls as their mass loads them)."""
    sus, massless = quads
    f = np.logspace(1, np.log10(50), 40)
    ratio = sus.noise("x3", f).asd / massless.noise("x3", f).asd
    assert np.all(np.abs(ratio - 1) < 0.01), (ratio.min(), ratio.max())
    f = np.logspace(-3, -1.5, 10)     # and below the pendulum modes the response is the massless one
    tf = np.abs(sus.transfer("x00", "x3", f)["x3", "x00"] / massless.transfer("x00", "x3", f)["x3", "x00"])
    assert np.all(np.abs(tf - 1) < 1e-5)


def test_massive_wires_transmit_more_toward_their_violin_modes(quads):
    """Far above the pendulum modes each stage passes K₁₂/(m ω²); a string's K₁₂ grows from T/L to
    T k/sin(kL): the support → optic ratio is the product over the four stages of x/sin x, x = π f/f₁."""
    sus, massless = quads
    f = np.array([40.0, 70.0, 100.0])
    ratio = np.abs(sus.transfer("x00", "x3", f)["x3", "x00"] / massless.transfer("x00", "x3", f)["x3", "x00"])
    expected = np.ones_like(f)
    for group in ("wire top", "wire UIM", "wire PUM", "wire fibre"):
        row = [r for r in sus.wire_modes(800) if r["group"] == group][0]
        f1 = [m["frequency"] for m in row["modes"] if m["kind"] == "violin" and m["number"] == 1][0]
        x = np.pi * f / f1
        expected *= x / np.sin(x)
    assert ratio == pytest.approx(expected, rel=0.01)


def test_switches_make_wires_massless():
    text = """
    name: one wire
    materials:
      steel: {youngs_modulus: 2.0e11, shear_modulus: 8.0e10, density: 7800, loss_angle: 1e-4}
    bodies:
      - {id: 1, mass: 1, inertia: [1e-3, 1e-3, 1e-3], position: [0, 0, -0.5]}
    wires:
      - {name: w, from: {body: "00"}, to: {body: 1}, material: steel, radius: 1e-4, length: {loaded: 0.5},
         loss: {structural: true}VIOLIN}
    """
    with_mass = model(text.replace("VIOLIN", ""))
    assert len(with_mass.wire_modes(2000)) == 1
    assert with_mass.wire_modes(2000)[0]["modes"]
    assert model(text.replace("VIOLIN", ", violin: false")).wire_modes(2000) == []
    assert model(text.replace("VIOLIN", ""), without=("violin",)).wire_modes(2000) == []
    f = np.array([0.3, 700.0])
    a = with_mass.noise("x1", f).asd
    b = model(text.replace("VIOLIN", ", violin: false")).noise("x1", f).asd
    assert a[0] == pytest.approx(b[0], rel=1e-3, abs=0) and a[1] != pytest.approx(b[1], rel=1e-2, abs=0)
    # the budget still adds up: with one temperature the sum is −4kT Im(oᵀ H o)/ω
    dyn = with_mass.dynamics
    f = np.linspace(100, 3000, 50)
    noise = thermal_noise(dyn, dyn.output("x1"), f)
    o = dyn.output("x1").vector[dyn.solved]
    h = np.linalg.solve(dyn.dynamic_matrix(f), np.broadcast_to(o, (f.size, o.size))[..., None])[..., 0] @ o
    assert noise.psd == pytest.approx(-4 * K_BOLTZMANN * 290 * h.imag / (2 * np.pi * f), rel=1e-9, abs=0)


def gwinc_variant():
    """tests/data/gwinc_quad.yaml with the fibre as pygwinc idealises it: a uniform beam of the thin
    section's mass per unstretched length (ρ C kept, for the thermoelastic loss), the necks' bending
    stiffness, 0.59 m between the clamps (flexure points 2a inside), necks short (10 mm) so that
    their extra mass is negligible."""
    tension, youngs = 39.6 * 9.81 / 4, 7.2e10
    a = np.sqrt(youngs * np.pi * 400e-6**4 / 4 / tension)
    strain = tension / (youngs * np.pi * 205e-6**2)
    text = DATA.read_text()
    for old, new in (("length: {loaded: L3}", f"length: {{loaded: L3 - {2 * a:.9g}}}"),
                     ("density: 2.2e3, specific_heat: 772",
                      f"density: {2200 * (1 + strain):.12g}, specific_heat: {772 / (1 + strain):.12g}"),
                     ("length: 45e-3}", "length: 10e-3}")):
        assert old in text
        text = text.replace(old, new)
    return sus_cli.loads_model(text, file=str(DATA))


def test_gwinc_quad_violin_peaks_and_noise():
    gwinc = pytest.importorskip("gwinc")
    from test_gwinc import gwinc_horizontal_psd

    del gwinc
    sus = gwinc_variant()
    dyn = sus.dynamics
    # the first three fibre violin peaks (x) within 0.2 % of pygwinc's
    peaks = []
    for mode in fibre_modes(sus)[:3]:
        grid = mode["frequency"] * (1 + np.linspace(-3e-3, 3e-3, 3001))
        peaks.append(grid[np.argmax(gwinc_horizontal_psd(grid))])
        assert mode["frequency"] == pytest.approx(peaks[-1], rel=2e-3)
    # the horizontal test-mass noise within 5 % from 10 Hz to 1.6 kHz away from the peaks (±1 % around
    # each wire mode of sus and each of pygwinc's), and within 0.5 % from 10 to 100 Hz
    f = np.logspace(1, np.log10(1600), 500)
    ratio = np.sqrt(thermal_noise(dyn, dyn.output("x3"), f).psd / gwinc_horizontal_psd(f))
    centres = peaks + [m["frequency"] for r in sus.wire_modes(1700) for m in r["modes"]]
    away = np.all(np.abs(f[:, None] / np.array(centres)[None, :] - 1) > 0.01, axis=1)
    assert np.all(np.abs(ratio[away] - 1) < 0.05), (ratio[away].min(), ratio[away].max())
    low = f <= 100
    assert np.all(np.abs(ratio[low] - 1) < 0.005), (ratio[low].min(), ratio[low].max())


def zoom_peak(asd, lo, hi, points=101):
    """(f, asd) at the maximum of a narrow resonance in [lo, hi] (Hz): grids shrunk around the largest
    sample until the step is below 1e-12 of the frequency (a violin line is ~1e-9 wide)."""
    while True:
        grid = np.linspace(lo, hi, points)
        values = asd(grid)
        k = int(np.argmax(values))
        if grid[1] - grid[0] < 1e-12 * grid[k]:
            return grid[k], values[k]
        lo, hi = grid[max(k - 2, 0)], grid[min(k + 2, points - 1)]


def test_gwinc_quad_violin_peak_heights():
    """Heights against pygwinc's own susceptibility with every loss on (suspQuad's fifth output):
    its per-joint sum of |Im h| (each joint's loss alone) overestimates a high-Q line by orders of
    magnitude, since with the fibre's loss off the line is nearly undamped (docs/dynamics.md)."""
    gwinc = pytest.importorskip("gwinc")
    import copy

    from gwinc.suspension import suspQuad

    ifo = copy.deepcopy(gwinc.load_budget("aLIGO").ifo.Suspension)
    for stage in ifo.Stage:
        stage.Dilution = float("nan")

    def theirs(f):
        return np.sqrt(4 * K_BOLTZMANN * ifo.Temp * np.abs(suspQuad(f, ifo)[4].imag) / (2 * np.pi * f))

    sus = gwinc_variant()
    dyn = sus.dynamics
    out = dyn.output("x3")

    def ours(f):
        return np.sqrt(thermal_noise(dyn, out, f).psd)

    for mode in fibre_modes(sus)[:3]:
        f0 = mode["frequency"]
        f_ours, h_ours = zoom_peak(ours, f0 * (1 + 1e-9), f0 * (1 + 3e-5))   # just above the clamped mode
        f_theirs, h_theirs = zoom_peak(theirs, f_ours * (1 - 3e-4), f_ours * (1 + 3e-4), points=601)
        assert f_ours == pytest.approx(f_theirs, rel=2e-3)
        assert h_ours == pytest.approx(h_theirs, rel=0.3)


def test_cli_lists_wire_modes(tmp_path):
    from typer.testing import CliRunner

    from sus_cli.cli import app

    runner = CliRunner()
    out = runner.invoke(app, ["modes", "quad", "--violin", "--violin-fmax", "600", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["violin"]["fmax"] == 600
    fibre = [w for w in data["violin"]["wires"] if w["wire"] == "fibre.+x+y"][0]
    assert [m["number"] for m in fibre["modes"]] == [1, 1]
    assert {m["direction"] for m in fibre["modes"]} == {"x", "y"}
    table = runner.invoke(app, ["modes", "quad", "--violin", "--violin-fmax", "600"])
    assert table.exit_code == 0 and "fibre ×4" in table.stdout and "496.6" in table.stdout
    bad = runner.invoke(app, ["modes", "quad", "--violin", "--violin-fmax", "-1"])
    assert bad.exit_code == 1 and "must be positive" in bad.output and "Traceback" not in bad.output
    massless = runner.invoke(app, ["modes", "quad", "--violin", "--without", "violin", "--json"])
    assert json.loads(massless.stdout)["violin"]["wires"] == []
    wrong = tmp_path / "bad.yaml"
    wrong.write_text((Path(__file__).resolve().parents[1] / "models" / "quad.yaml").read_text()
                     .replace("    radius: r3\n", "    radius: r3\n    violin: maybe\n"))
    located = runner.invoke(app, ["modes", str(wrong), "--violin"])
    assert located.exit_code == 1 and "bad.yaml:" in located.output and "violin" in located.output
