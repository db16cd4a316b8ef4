"""Defects the model-file fuzzer found (tests/fuzzing.py), each kept as a small test."""

import re
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.csgraph

import sus_cli
from sus_cli.analysis.modes import connected_groups

MODELS = Path(__file__).resolve().parents[1] / "models"


def _variant(tmp_path, name, pattern, replacement):
    text = (MODELS / f"{name}.yaml").read_text()
    changed = re.sub(pattern, replacement, text, count=1, flags=re.M)
    assert changed != text
    path = tmp_path / "model.yaml"
    path.write_text(changed)
    return path


def test_a_blade_without_thickness_and_a_thermoelastic_material_is_a_located_error(tmp_path):
    """The blade's section had no area: the thermoelastic Δ divided by zero (ZeroDivisionError)."""
    path = _variant(tmp_path, "quad", r"^    thickness: tb1\n", "")
    with pytest.raises(sus_cli.ModelError, match="thermoelastic loss needs the element's cross-section") as info:
        sus_cli.load_model(path).modes()
    assert info.value.line is not None and info.value.key.startswith("blades[")


def test_a_mass_of_1e_308_is_refused_at_its_key(tmp_path):
    """LAPACK's generalised eigensolver failed (LinAlgError) on masses 1e-308 to 12 kg; such a
    number is now refused where it is written."""
    path = _variant(tmp_path, "toy", r"^  m_im: 31\.1$", "  m_im: 1e-308")
    with pytest.raises(sus_cli.ModelError, match=r"number too small") as info:
        sus_cli.load_model(path)
    assert info.value.key.endswith("mass") and info.value.line is not None


def test_an_eigensolver_failure_is_an_equilibrium_error(monkeypatch, quad):
    """Should LAPACK fail on some other conditioning, the user gets one line naming the masses."""
    import scipy.linalg

    from sus_cli.mechanics import equilibrium

    def failing(*args, **kwargs):
        raise np.linalg.LinAlgError("the algorithm failed to compute an eigenvalue")

    def not_positive_definite(*args, **kwargs):   # K_eff not positive definite: the eigenvalues decide
        raise np.linalg.LinAlgError("Matrix is not positive definite")

    monkeypatch.setattr(equilibrium.scipy.linalg, "eigh", failing)
    monkeypatch.setattr(equilibrium.np.linalg, "cholesky", not_positive_definite)
    with pytest.raises(sus_cli.EquilibriumError, match="could not be solved: the masses and inertias span"):
        equilibrium.solve_equilibrium(quad.compiled)
    assert scipy.linalg.eigh is failing

@pytest.mark.parametrize("n, p", [(1, 0.0), (6, 0.0), (30, 0.03), (30, 0.2), (80, 0.01)])
def test_connected_groups_is_the_graph_partition(n, p):
    """The breadth-first grouping used by the mode solver against scipy's connected components."""
    rng = np.random.default_rng(n + int(100 * p))
    a = rng.random((n, n)) < p
    a = a | a.T | np.eye(n, dtype=bool)
    mine = connected_groups(a)
    reference = scipy.sparse.csgraph.connected_components(scipy.sparse.csr_matrix(a), directed=False)[1]
    assert np.array_equal(mine[:, None] == mine[None, :], reference[:, None] == reference[None, :])


def test_json_output_never_holds_nan(monkeypatch):
    """JSON has no NaN: a non-finite result is an error, never invalid JSON (once printed NaN)."""
    from typer.testing import CliRunner

    from sus_cli import cli
    from sus_cli.report import json as contracts

    real = contracts.modes_dict
    monkeypatch.setattr(contracts, "modes_dict", lambda *a, **k: {**real(*a, **k), "bad": float("nan")})
    result = CliRunner().invoke(cli.app, ["modes", "quad", "--json"])
    assert result.exit_code == 1 and result.stdout == ""
    assert result.stderr.strip().startswith("error: a result is not a finite number")


def test_a_radius_of_1e_308_is_refused_at_its_key(tmp_path):
    """r² underflowed to 0 and the stress T/A divided by zero (ZeroDivisionError)."""
    path = _variant(tmp_path, "quad", r"^  r3: 200e-6$", "  r3: 1e-308")
    with pytest.raises(sus_cli.ModelError, match=r"number too small \(got 1e-308") as info:
        sus_cli.load_model(path)
    assert info.value.key.endswith(".radius") and info.value.line is not None


def test_a_loss_angle_above_one_is_a_located_error(tmp_path):
    """dlnE_dT = −1e12 gave the fibres φ ~ 1e26 and a singular K(f) (LinAlgError)."""
    path = _variant(tmp_path, "quad", r"^    dlnE_dT: 1\.52e-4$", '    dlnE_dT: "-1e12"')
    model = sus_cli.load_model(path)
    with pytest.raises(sus_cli.ModelError, match="is above 1, where the small-loss model does not hold") as info:
        model.modes()
    assert info.value.line is not None
    with pytest.raises(sus_cli.ModelError, match="is above 1"):
        model.transfer("x00", "x3", points=20)


def test_a_singular_dynamic_matrix_is_an_error_not_a_lapack_failure():
    """A lossless, undamped resonance exactly on the frequency grid makes K − ω²M singular."""
    from helpers import model, pendulum_yaml

    pendulum = model(pendulum_yaml(), without=("losses",))
    dyn = pendulum.dynamics
    lowest = pendulum.modes()[0]
    A = dyn.dynamic_matrix(np.array([lowest.frequency]))
    A[0] = 0.0                                     # exactly singular, as LAPACK would find it
    with pytest.raises(sus_cli.SusError, match="singular at one of the frequencies"):
        dyn.solve(A, np.ones((1, A.shape[1], 1)))
