"""A KAGRA Type-Bp payload saved by SUMCON (T. Sekiguchi, "Suspension Model Usage Notes"): sus loads it and reproduces
SUMCON's stored equilibrium, reduced matrices and all 36 eigenfrequencies."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.cli import app

PATH = Path(__file__).parent / "data" / "kagra_typebp_pr3.json"
STORED = json.loads(PATH.read_text())["stored"]


@pytest.fixture(scope="module")
def kagra():
    return sus_cli.load_model(PATH)


def test_all_36_eigenfrequencies(kagra):
    ours = kagra.modes().frequencies
    theirs = np.array(STORED["eigenf"])
    assert ours.size == 36
    assert np.allclose(ours, theirs, rtol=1e-10, atol=0)   # measured: 4.3e-12


def test_equilibrium_and_gas_floats(kagra):
    eq = kagra.equilibrium()
    index = kagra.compiled.index
    for name, value in STORED["subminvars"].items():
        ours = eq.x[index["y" + name[1:]]] if name.startswith("h") else eq.x[index[name]]
        assert ours == pytest.approx(value, abs=1e-10), name
    # preload F differs from the tension T: the keystones sit (F - T)/k away, -4.0 and -10.5 mm
    assert eq.x[index["yGAS1"]] == pytest.approx(-4.0e-3, abs=1e-4)


def test_reduced_matrices(kagra):
    mats = kagra.equilibrium().matrices
    keff, kvp = mats.effective()
    mvv = mats.block(mats.M, "var", "var")
    # SUMCON's vars are ordered like sus's coordinates (x, y, z, pitch, yaw, roll per body)
    assert kagra.coordinates == json.loads(PATH.read_text())["vars"]
    kref = np.array(STORED["matKvv_reduced"])
    mref = np.array(STORED["matMvv"])
    # Mathematica's Chop[] zeroed |x| < 1e-10 in the stored matrices; sus's exact zeros come
    # out as rounding noise of order 1e-13 of the largest stiffness
    assert np.allclose(keff, kref, rtol=1e-9, atol=1e-12 * np.abs(kref).max())
    assert np.allclose(mvv, mref, rtol=1e-12, atol=1e-10)
    # the support coupling that ground transfer functions use (C_xs(eff) of "Suspension Modeling in Mathematica")
    kpv_ref = np.array(STORED["matKpv_reduced"])
    assert np.allclose(kvp, kpv_ref, rtol=1e-9, atol=1e-12 * np.abs(kref).max())  # Chop level; our angles are ~1e-12 rad, not 0
    # the GAS2 centre of percussion couples F2 and IM inertially, GAS1's couples F2 to the ground
    i, j = kagra.coordinates.index("yF2"), kagra.coordinates.index("yIM")
    assert mvv[i, j] == pytest.approx(0.05311, rel=1e-4)
    mvp = mats.block(mats.M, "var", "param")
    assert np.allclose(mvp, np.array(STORED["matMpv"]), rtol=1e-12, atol=1e-10)
    params = [kagra.compiled.names[k] for k in mats.param]
    assert mvp[i, params.index("yg")] == pytest.approx(0.165032, rel=1e-5)


def test_cli_runs_on_the_json():
    result = CliRunner().invoke(app, ["modes", str(PATH), "--json"])
    assert result.exit_code == 0, result.output
    assert len(json.loads(result.stdout)["modes"]) == 36
