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


def test_a_mass_of_1e_308_is_an_error_not_a_lapack_failure(tmp_path):
    """LAPACK's generalised eigensolver failed (LinAlgError) on masses 1e-308 to 12 kg."""
    path = _variant(tmp_path, "toy", r"^  m_im: 31\.1$", "  m_im: 1e-308")
    model = sus_cli.load_model(path)
    assert any("far from any solid" in w for w in model.warnings)
    with pytest.raises(sus_cli.EquilibriumError, match="span 1e-308 to .* too many orders of magnitude"):
        model.equilibrium()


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
