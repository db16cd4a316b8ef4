"""analysis/modes.mode_arrays: the variant path's modes without Mode objects, checked against
a plain generalised eigen-solve and against normal_modes (the same numbers to the bit)."""

import numpy as np
import pytest
import scipy.linalg

from sus_cli.analysis.modes import mode_arrays, normal_modes
from sus_cli.api import load_model
from sus_cli.errors import EquilibriumError
from sus_cli.studies.variants import Variants, mode_set


def same_as_normal_modes(found, modes):
    assert np.array_equal(found.frequencies, modes.frequencies)
    assert np.array_equal(found.shapes, np.array([m.shape for m in modes.modes]).T)
    assert found.zero.tolist() == [m.zero for m in modes.modes]
    assert found.eigenvalues.tolist() == [m.eigenvalue for m in modes.modes]


def test_quad_frequencies_are_the_plain_eigen_solve_and_normal_modes_bit_for_bit():
    model = load_model("quad")
    mats = model.equilibrium().matrices
    keff, _ = mats.effective()
    mvv = mats.block(mats.M, "var", "var")
    args = (keff, mvv, model.var_names)
    found = mode_arrays(*args, magnitude=mats.block(mats.magnitude, "var", "var"))
    # independent: one dense eigh of the whole pair (no blocks, no sorting of our own)
    w = scipy.linalg.eigh(keff, mvv, eigvals_only=True)
    assert np.allclose(found.frequencies, np.sqrt(w) / (2 * np.pi), rtol=1e-9, atol=0)
    # unit shapes, largest entry positive, each an eigenvector of its frequency
    assert np.allclose(np.linalg.norm(found.shapes, axis=0), 1.0, rtol=1e-15)
    big = np.argmax(np.abs(found.shapes), axis=0)
    assert np.all(found.shapes[big, np.arange(big.size)] > 0)
    lam = (2 * np.pi * found.frequencies) ** 2
    assert np.allclose(keff @ found.shapes, mvv @ found.shapes * lam, rtol=0, atol=1e-9 * np.abs(keff).max())
    same_as_normal_modes(found, normal_modes(*args, magnitude=mats.block(mats.magnitude, "var", "var")))


def test_zero_held_and_degenerate_modes_as_normal_modes():
    # a zero mode (exact), a degenerate pair (two equal uncoupled springs), a held body's rigid mode
    k = np.diag([0.0, 4.0, 4.0 + 1e-15, 9.0, 1e-20])
    m = np.diag([1.0, 1.0, 1.0, 2.0, 1.0])
    names = ["a", "b", "c", "d", "e"]
    found = mode_arrays(k, m, names, magnitude=np.abs(k), held=["e"])
    assert found.zero.tolist() == [True, True, False, False, False]
    assert found.frequencies[2:] == pytest.approx(np.sqrt([4.0, 4.0, 4.5]) / (2 * np.pi), rel=1e-14)
    same_as_normal_modes(found, normal_modes(k, m, names, magnitude=np.abs(k), held=["e"]))
    with pytest.raises(EquilibriumError, match="not finite"):
        mode_arrays(np.array([[np.inf]]), np.eye(1), ["a"])


def test_a_variants_mode_set_is_its_normal_modes():
    variant = Variants("quad").model({"m3": 39.63})
    modes = variant.modes()
    ours = mode_set(variant)
    assert np.array_equal(ours.frequencies, modes.frequencies)
    assert np.array_equal(ours.shapes, np.array([m.shape for m in modes.modes]).T)
    assert np.array_equal(mode_set(variant, losses=True).frequencies, modes.frequencies)
