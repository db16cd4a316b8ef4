"""SUMCON save files (T. Sekiguchi's SUMCON/visUtil, "Suspension Model Usage Notes") read directly.

The six files in tests/data/sumcon/ store SUMCON's own results: equilibrium (subminvars),
reduced stiffness and mass matrices (matKvv, matMvv), damping matrix (matGvv) and every
eigenfrequency (eigenf). They were computed by Mathematica from the same inputs, so they are
an independent reference for sus's rebuild: bodies, wires, GAS filters, inverted pendulums,
dampers, several grounds, and the older format without save$vspr.
"""

import gzip
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app
from sus_cli.errors import ModelError
from sus_cli.mechanics.equilibrium import solve_equilibrium
from sus_cli.model import sumcon_save
from sus_cli.model.compiler import compile_model
from sus_cli.model.mathematica import evaluate, parse_definitions
from sus_cli.studies.sumcon_check import check

DATA = Path(__file__).parent / "data" / "sumcon"
FILES = ["170704_TypeBpPR3", "fabian_test", "Preisolator_Prototype", "MultiSAS_forplot", "TypeB_SR2_190801",
         "ETMX_wHL200707"]
# measured (2026-12-15): eigenfrequencies 3e-13 .. 8e-11; the Type-A ETMX file 2e-8, all in its
# 0.19 mHz heat-link chain mode, whose eigenvalue is 1e-14 of the largest (its K agrees to 2e-13)
EIGEN_TOLERANCE = {"ETMX_wHL200707": 1e-7}
# the ETMX heat-link bodies hang on soft chains: sus's equilibrium is 2e-9 m from SUMCON's
EQUILIBRIUM_TOLERANCE = {"ETMX_wHL200707": 1e-8}


def path(name: str) -> Path:
    return DATA / f"{name}.m.gz"


@pytest.fixture(scope="module")
def files():
    """name -> (sus's check against the stored results, the file's elements, has save$vspr), each file read once."""
    out = {}
    for name in FILES:
        save = sumcon_save.load(path(name))
        out[name] = (check(path(name)), sumcon_save.model_dict(save), save.has("save$vspr"))
    return out


@pytest.fixture(scope="module")
def checks(files):
    return {name: value[0] for name, value in files.items()}


# ---- the parser -------------------------------------------------------------------------------

def test_numbers_strings_rules_and_arithmetic():
    defs = parse_definitions('a = {1, 2., .5, -3.25*^-6, 1.5*^6, 2.`15.9}\n'
                             'b = {"x\\"y", True, False, p -> 0.5, "TypeB\\\\SR2"}\n'
                             '(* a comment *) c = 0.52 + yg\nd = 2 x - y/4 + 3^2\n'
                             'e = {1.5 + 0.25*I, Sqrt[4.]}\n'
                             'f /: f::usage = "line \\\ncontinued"\n', "t.m")
    assert evaluate(defs["a"]) == [1, 2.0, 0.5, -3.25e-6, 1.5e6, 2.0]
    assert evaluate(defs["b"]) == ['x"y', True, False, ("p", 0.5), "TypeB\\SR2"]
    assert evaluate(defs["c"], {"yg": 1.0}) == pytest.approx(1.52)
    assert evaluate(defs["d"], {"x": 3.0, "y": 2.0}) == pytest.approx(6 - 0.5 + 9)
    assert evaluate(defs["e"]) == [1.5 + 0.25j, 2.0]
    assert "f::usage" in defs
    with pytest.raises(ModelError, match=r"t\.m:3:.*unknown symbol yg"):
        evaluate(defs["c"], file="t.m")   # nothing is evaluated that is not given
    with pytest.raises(ModelError, match=r"t\.m:1:6: cannot evaluate"):   # in floats: no 10^8-digit integer
        evaluate(parse_definitions("a = 2^1000000000", "t.m")["a"], file="t.m")


@pytest.mark.parametrize("text, where, what", [
    ("a = {1, 2,\n  {3, 4}", "t.m:2:9", "ends in the middle"),          # truncated
    ("a = {1, 2}}\n", "t.m:1:11", "unexpected '}'"),
    ("a = {1, 2 ! 3}\n", "t.m:1:11", "unexpected character '!'"),
    ("a = {1, 2}\nb {3}\n", "t.m:2:3", "expected '=' after b"),
    ("a = " + "{" * 150 + "}" * 150, "t.m:1:105", "nesting deeper than 100"),   # no recursion error
    ("a = 1*^999999\n", "t.m:1:5", "number out of range"),
])
def test_parse_errors_name_line_and_column(text, where, what):
    with pytest.raises(ModelError) as err:
        parse_definitions(text, "t.m")
    assert str(err.value).startswith(where) and what in str(err.value)


# ---- the six files against their stored results -----------------------------------------------

@pytest.mark.parametrize("name", FILES)
def test_reproduces_the_stored_results(files, name):
    c, raw, _ = files[name]
    assert c.status == "reproduced", c.message
    assert c.eigenfrequency < EIGEN_TOLERANCE.get(name, 1e-9)
    assert c.equilibrium < EQUILIBRIUM_TOLERANCE.get(name, 1e-10)
    assert c.stiffness < 1e-12          # reduced over the GAS floats, as SUMCON's matKvv
    assert c.mass < 1e-12
    # SUMCON's stored state is an equilibrium of sus's potential: the residual is rounding
    assert c.residual < 1e-9 * c.weight
    assert c.support_stiffness < 1e-11     # matKpv: how the ground drives the bodies
    # matMpv agrees but where a GAS filter sits on an inverted pendulum's top: SUMCON drops its
    # centre of percussion there (it differentiates by the top's height symbol, which is no
    # coordinate: the top's height is the ground's); sus keeps c = 10^(dB/20) F/g
    tops = {ip["top"] for ip in raw["inverted_pendulums"]}
    dropped = [10 ** (g["CoP_dB"] / 20) * g["preload_F"] / 9.81 for g in raw["gas_springs"]
               if g["CoP_enabled"] and {raw["wires"][g["wire"] - 1]["body1"], raw["wires"][g["wire"] - 1]["body2"]} & tops]
    assert c.support_mass == pytest.approx(max(dropped, default=0.0), abs=1e-12)


def test_every_element_kind_is_covered(files, checks):
    kinds = {}
    for name, (_, raw, has_vspr) in files.items():
        kinds[name] = {k for k in ("gas_springs", "inverted_pendulums", "dampers") if raw[k]}
        kinds[name] |= {"no save$vspr"} if not has_vspr else set()
        kinds[name] |= {"grounds"} if sum(b["is_ground"] for b in raw["bodies"]) > 1 else set()
    assert kinds["fabian_test"] == {"no save$vspr"}
    assert kinds["Preisolator_Prototype"] == {"gas_springs", "inverted_pendulums"}
    assert kinds["TypeB_SR2_190801"] == {"gas_springs", "inverted_pendulums", "dampers"}
    assert kinds["ETMX_wHL200707"] == {"gas_springs", "inverted_pendulums", "dampers", "grounds"}
    # the eddy-current dampers: SUMCON's G reproduced exactly (velocities of the two points)
    assert checks["TypeB_SR2_190801"].damping < 1e-12
    assert checks["ETMX_wHL200707"].damping < 1e-12
    # heat links enter only SUMCON's complex Kc, and sus's dynamics only (test_heat_links): the real part
    # of Kc is SUMCON's, K and the modes still agree; nothing of them is left "not rebuilt"
    assert checks["ETMX_wHL200707"].complex_stiffness < 1e-12
    assert not any("save$HL" in n for n in checks["ETMX_wHL200707"].not_rebuilt)
    assert all(checks[name].complex_stiffness is None for name in FILES[:-1])


@pytest.mark.parametrize("name", FILES[:4])
def test_from_sumcons_own_start(name):
    """From save$initpos (where SUMCON's search started), not the stored state, sus finds the same equilibrium."""
    stored = sumcon_save.stored_results(sumcon_save.load(path(name)))
    compiled = compile_model(sumcon_save.read_sumcon_save(path(name), start="initial"))
    eq = solve_equilibrium(compiled)
    for key, value in stored["subminvars"].items():
        ours = key if key in compiled.index else "y" + key[1:]   # SUMCON's hGAS1 is sus's float yGAS1
        assert eq.x[compiled.index[ours]] == pytest.approx(value, abs=1e-9), key


def test_inverted_pendulum_coordinates_are_sumcons(checks):
    model = sus_cli.load_model(path("Preisolator_Prototype"))
    assert model.coordinates[:3] == ["xF0", "zF0", "yawF0"]   # SUMCON's allvars: the IP top has x, z, yaw
    mats = model.equilibrium().matrices
    mvp = mats.block(mats.M, "var", "param")
    params = [model.compiled.names[k] for k in mats.param]
    # centre of percussion: -10^(-80/20) × 1050 kg (overcompensated), and × <r²> = 0.36 m² in yaw
    assert mvp[0, params.index("xg")] == pytest.approx(-0.105, rel=1e-12)
    assert mvp[2, params.index("yawg")] == pytest.approx(-0.0377988912, rel=1e-9)


# ---- stale files --------------------------------------------------------------------------------

def _edited(tmp_path, old: str, new: str, name="170704_TypeBpPR3") -> Path:
    text = gzip.decompress(path(name).read_bytes()).decode()
    assert text.count(old) == 1
    target = tmp_path / f"{name}_edited.m"
    target.write_text(text.replace(old, new))
    return target


STALE_EDIT = ("{0, 0.0055, 0}, 1, 0.5134,", "{0, 0.004, 0}, 1, 0.5134,")   # g-F2-1 lower clamp, as in 190805_TypeBpPR3


def test_a_stale_file_is_diagnosed_from_the_file(tmp_path):
    c = check(_edited(tmp_path, *STALE_EDIT))
    assert c.status == "stale"
    # the F2 clamp 1.5 mm lower: the stored state is off by about k_GAS × 1.5 mm on F2's height
    assert c.residual > 1e-4 * c.weight and c.residual_at == "yF2"
    assert "stale" in c.message and "residual" in c.message
    result = CliRunner().invoke(app, ["import", "sumcon", str(_edited(tmp_path, *STALE_EDIT)), "--check", "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["files"][0]["status"] == "stale"


# ---- bad input ----------------------------------------------------------------------------------

def _bad(tmp_path, text: str) -> Path:
    target = tmp_path / "bad.m"
    target.write_text(text)
    return target


def _one_line_error(target: Path, *args) -> str:
    for command in (["modes", str(target)], ["import", "sumcon", str(target), *args]):
        result = CliRunner().invoke(app, command)
        assert result.exit_code == 1, result.output
        assert "Traceback" not in result.output
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


def test_truncated_file(tmp_path):
    text = gzip.decompress(path("fabian_test").read_bytes()).decode()
    line = _one_line_error(_bad(tmp_path, text[:text.index("save$wire2")] + "save$wire2 = {{4, 1, 2, {-0.005,"))
    assert "bad.m:54:" in line and "truncated" in line


def test_unknown_save_key(tmp_path):
    text = gzip.decompress(path("fabian_test").read_bytes()).decode()
    line = _one_line_error(_bad(tmp_path, text.replace("save$initpos =", "save$initpoz =")))
    assert "bad.m:9:1: save$initpoz: unknown SUMCON key" in line


def test_list_of_the_wrong_shape(tmp_path):
    text = gzip.decompress(path("fabian_test").read_bytes()).decode()
    line = _one_line_error(_bad(tmp_path, text.replace("{4, {0, 0., 0}, 1, {0, 0., 0}, 1, 0.585,",
                                                       "{4, {0, 0., 0}, 1, {0, 0.}, 1, 0.585,")))
    assert "bad.m:27:" in line and "save$wire[[1]][[4]]" in line and "3 numbers" in line


def test_body_index_out_of_range(tmp_path):
    text = gzip.decompress(path("fabian_test").read_bytes()).decode()
    line = _one_line_error(_bad(tmp_path, text.replace("{4, {0, 0., 0}, 1, {0, 0., 0}, 1, 0.585,",
                                                       "{4, {0, 0., 0}, 7, {0, 0., 0}, 1, 0.585,")))
    assert "bad.m:27:" in line and "save$wire[[1]][[3]]" in line and "body index 7 out of range 1..4" in line


def test_a_gas_filter_off_axis(tmp_path):
    text = gzip.decompress(path("MultiSAS_forplot").read_bytes()).decode()
    line = _one_line_error(_bad(tmp_path, text.replace('{0., 1, 0.}, "GAS0"', '{0.6, 0.8, 0.}, "GAS0"')))
    assert "bad.m:25:58: save$vspr[[1]][[7]]: only working directions" in line


def test_not_a_save_file_and_one_output(tmp_path):
    result = CliRunner().invoke(app, ["import", "sumcon", "model.yaml"])
    assert result.exit_code == 1 and "ends in .m or .m.gz" in result.stderr
    result = CliRunner().invoke(app, ["import", "sumcon", str(path(FILES[0])), str(path(FILES[1])), "-o", "x.yaml"])
    assert result.exit_code == 1 and "one input file" in result.stderr


# ---- the YAML import ----------------------------------------------------------------------------

def test_import_writes_yaml_that_gives_the_same_model(tmp_path):
    target = tmp_path / "sr2.yaml"
    result = CliRunner().invoke(app, ["import", "sumcon", str(path("TypeB_SR2_190801")), "-o", str(target)])
    assert result.exit_code == 0, result.output
    text = target.read_text()
    assert "inverted_pendulums:" in text and "# save$wire[[4]] F0-F1-1" in text and "frame: virgo" in text
    ours = sus_cli.load_model(target).modes().frequencies
    direct = sus_cli.load_model(path("TypeB_SR2_190801")).modes().frequencies
    assert np.allclose(ours, direct, rtol=1e-12, atol=0)
    # never overwritten without --force
    target.write_text("mine")
    result = CliRunner().invoke(app, ["import", "sumcon", str(path("fabian_test")), "-o", str(target)])
    assert result.exit_code == 1 and "--force" in result.stderr and target.read_text() == "mine"
    result = CliRunner().invoke(app, ["import", "sumcon", str(path("fabian_test")), "-o", str(target), "--force"])
    assert result.exit_code == 0 and "fabian_test" in target.read_text()


def test_every_command_reads_a_save_file():
    result = CliRunner().invoke(app, ["modes", str(path("Preisolator_Prototype")), "--json"])
    assert result.exit_code == 0, result.output
    ours = sorted(m["frequency"] for m in json.loads(result.stdout)["modes"])
    stored = sumcon_save.stored_results(sumcon_save.load(path("Preisolator_Prototype")))["eigenf"]
    assert np.allclose(ours, np.sort(stored), rtol=1e-9)
    result = CliRunner().invoke(app, ["import", "sumcon", str(path("fabian_test")), "--check"])
    assert result.exit_code == 0 and "reproduced" in result.stdout


def test_losses_of_inverted_pendulums_gas_filters_and_wires():
    """SUMCON's complex stiffness Kc: k (1 + i/Q) for IP legs and GAS filters, k (1 + iφ) for a
    wire's stretch and torsion, φ the material's; sus's wire bending loss is its own model."""
    model = sus_cli.load_model(path("Preisolator_Prototype"))
    stored = sumcon_save.stored_results(sumcon_save.load(path("Preisolator_Prototype")))["matKvvc"]
    mats = model.equilibrium().matrices
    kc = mats.K.astype(complex)
    for part in mats.parts:
        kc[np.ix_(part.idx, part.idx)] += 1j * part.phi(1.0) * part.local
    keff, _ = mats.effective(kc)
    at = model.coordinates.index
    for name in ("yPL", "yawF0", "yawPL"):      # GAS + stretch; IP yaw (1/Q_yaw, Σ k r²/Q); torsion
        assert keff[at(name), at(name)].imag == pytest.approx(stored[at(name), at(name)].imag, rel=1e-9), name
    # the legs' 3 × 80 N/m at Q = 10 (24 N/m) plus the wire's bending loss: 0.0023 N/m in SUMCON, 0.0046 in sus
    assert keff[at("xF0"), at("xF0")].imag == pytest.approx(stored[at("xF0"), at("xF0")].imag, rel=2e-4)


def test_a_material_without_a_positive_youngs_modulus(tmp_path):
    text = gzip.decompress(path("fabian_test").read_bytes()).decode()
    line = _one_line_error(_bad(tmp_path, text.replace('{"Maraging Steel", 8., 195,', '{"Maraging Steel", 8., -195,')))
    assert "bad.m:" in line and "save$mat[[1]][[3]]" in line and "Young's modulus must be positive (got -195 GPa)" in line
