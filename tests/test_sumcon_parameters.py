"""An imported SUMCON model names its main numbers as parameters (``sus import sumcon -o``), so that
--set, sus sweep and sus mc vary them, and it is still the model of the save file."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app
from sus_cli.model import sumcon_save

DATA = Path(__file__).parent / "data" / "sumcon"


def _imported(tmp_path, name) -> Path:
    target = tmp_path / f"{name}.yaml"
    result = CliRunner().invoke(app, ["import", "sumcon", str(DATA / f"{name}.m.gz"), "-o", str(target)])
    assert result.exit_code == 0, result.output
    return target


@pytest.mark.parametrize("name", ["Preisolator_Prototype", "fabian_test", "170704_TypeBpPR3"])
def test_the_imported_parameters_give_the_same_model(tmp_path, name):
    """The parameters evaluate to the numbers of the direct reading: the same K, M and eigenfrequencies,
    hence SUMCON's stored ones to the bounds of test_sumcon_save."""
    target = _imported(tmp_path, name)
    imported = sus_cli.load_model(target)
    direct = sus_cli.load_model(DATA / f"{name}.m.gz")
    params = imported.compiled.parameters
    save = sumcon_save.model_dict(sumcon_save.load(DATA / f"{name}.m.gz"))
    for body in (b for b in save["bodies"] if not b["is_ground"]):
        assert params[f"m_{body['name']}"] == body["mass"]
        assert params[f"Iyy_{body['name']}"] == body["inertia"][1][1]
    for wire in save["wires"]:
        key = wire["name"].replace("-", "_")
        assert params[f"L_{key}"] == wire["length_L"] and params[f"k_{key}"] == wire["k_stretch"]
    for gas in save["gas_springs"]:
        assert params[f"k_{gas['name']}"] == gas["k"] and params[f"F_{gas['name']}"] == gas["preload_F"]
    ours, theirs = imported.equilibrium().matrices, direct.equilibrium().matrices
    assert np.array_equal(imported.equilibrium().x, direct.equilibrium().x)
    assert np.array_equal(ours.K, theirs.K) and np.array_equal(ours.M, theirs.M)
    stored = np.sort(sumcon_save.stored_results(sumcon_save.load(DATA / f"{name}.m.gz"))["eigenf"].real)
    frequencies = np.sort(imported.modes().frequencies)
    assert np.abs(frequencies - stored).max() < 1e-9 * stored.max()


def test_a_sweep_of_an_imported_parameter_is_set_at_each_point(tmp_path):
    """sus sweep --vary m_PL=300:340:3 gives at each point the modes of --set m_PL=value; the payload's
    vertical mode moves with its mass (a changed model, not the file's numbers)."""
    target = _imported(tmp_path, "Preisolator_Prototype")
    result = CliRunner().invoke(app, ["sweep", str(target), "--vary", "m_PL=300:340:3", "--json"])
    assert result.exit_code == 0, result.output
    points = json.loads(result.stdout)["points"]
    assert [p["values"]["m_PL"] for p in points] == [300.0, 320.0, 340.0]
    previous = None
    for point in points:
        value = point["values"]["m_PL"]
        result = CliRunner().invoke(app, ["modes", str(target), "--set", f"m_PL={value!r}", "--json"])
        assert result.exit_code == 0, result.output
        reference = sorted(m["frequency"] for m in json.loads(result.stdout)["modes"])
        swept = sorted(m["frequency"] for m in point["modes"])
        assert np.allclose(swept, reference, rtol=1e-9, atol=0), value
        if previous is not None:
            assert not np.allclose(swept, previous, rtol=1e-6)
        previous = swept


def test_monte_carlo_over_imported_parameters(tmp_path):
    target = _imported(tmp_path, "Preisolator_Prototype")
    result = CliRunner().invoke(app, ["mc", str(target), "--tolerance", "m_PL+=normal(0,3)", "--tolerance",
                                      "k_IP_1=normal(80,0.8)", "--samples", "3", "--seed", "1", "--workers", "1",
                                      "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["samples"] == 3 and out["failed"] == [] and sorted(out["varied"]) == ["k_IP_1", "m_PL"]
    # the varied masses and leg stiffness move the modes: the IP's horizontal mode spreads
    assert max(row["std"] for row in out["summary"]) > 1e-5
    # a name the file does not have is an error naming the known ones
    result = CliRunner().invoke(app, ["modes", str(target), "--set", "m_TM=1"])
    assert result.exit_code == 1 and "m_TM" in result.stderr and "Traceback" not in result.output


def test_a_save_file_read_directly_has_the_same_parameters(tmp_path):
    """Loading the .m file names the same parameters as its import: --set on either is the same model."""
    target = _imported(tmp_path, "fabian_test")
    direct = sus_cli.load_model(DATA / "fabian_test.m.gz", overrides={"m_optic": 12.0, "Iyy_IM": 0.2})
    imported = sus_cli.load_model(target, overrides={"m_optic": 12.0, "Iyy_IM": 0.2})
    assert direct.compiled.parameters == imported.compiled.parameters
    assert np.array_equal(np.sort(direct.modes().frequencies), np.sort(imported.modes().frequencies))
    nominal = np.sort(sus_cli.load_model(DATA / "fabian_test.m.gz").modes().frequencies)
    assert not np.allclose(np.sort(direct.modes().frequencies), nominal, rtol=1e-6)
