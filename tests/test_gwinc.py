"""Cross-check against pygwinc's 1-D quad (gwinc.suspension.suspQuad, aLIGO ifo.yaml).

tests/data/gwinc_quad.yaml is a sus model with pygwinc's masses, stage lengths, wires,
tapered fibres, blades and materials (see its header). Measured on 2026-12-13, the ASD
ratio sus/pygwinc of the horizontal test-mass thermal noise over 10–100 Hz is 0.988–1.018
with pygwinc's dilution computed from the geometry, as sus does (0.959–1.018 with the
stock ifo.yaml dilution factors 106/80/87 for the upper stages, which sus does not use).
That was with massless wires. With the wires' mass (the default when the materials give a
density) the ratio is 0.964–0.988: this file's fibres have 45 mm necks with their mass,
which pygwinc's uniform continuum fibre, K = N T k (cos kL + ka sin kL)/(sin kL − 2ka cos kL),
does not have (its EndLength only sets the bounce mode), and flexure points 0.59 m apart
where pygwinc's clamps are. Declared as pygwinc idealises it, the ratio is 1.0005–1.001
(tests/test_violin_models.py, docs/dynamics.md). The test allows 5 %.
"""

import copy
from pathlib import Path

import numpy as np
import pytest

import sus_cli
from sus_cli.analysis.noise import K_BOLTZMANN, thermal_noise
from sus_cli.analysis.response import Dynamics

gwinc = pytest.importorskip("gwinc")

MODEL = Path(__file__).parent / "data" / "gwinc_quad.yaml"


def gwinc_horizontal_psd(f, computed_dilution=True):
    from gwinc.suspension import suspQuad

    sus = copy.deepcopy(gwinc.load_budget("aLIGO").ifo.Suspension)
    if computed_dilution:
        for stage in sus.Stage:
            stage.Dilution = float("nan")
    hforce = suspQuad(f, sus)[0]
    w = 2 * np.pi * f
    return sum(4 * K_BOLTZMANN * sus.Temp * np.abs(np.imag(h)) / w for h in hforce)


def test_horizontal_test_mass_noise_agrees_with_pygwinc():
    f = np.logspace(1, 2, 60)
    sus = sus_cli.load_model(MODEL)
    dyn = Dynamics(sus)
    ours = thermal_noise(dyn, dyn.output("x3"), f).psd
    ratio = np.sqrt(ours / gwinc_horizontal_psd(f))
    assert np.all(np.abs(ratio - 1) < 0.05), (ratio.min(), ratio.max())
    stock = np.sqrt(ours / gwinc_horizontal_psd(f, computed_dilution=False))
    assert np.all(np.abs(stock - 1) < 0.06)


def test_stage_frequencies_match_the_1d_chain():
    """With vertical wires and d = 0 the longitudinal modes are those of pygwinc's chain K = Mg/L."""
    sus = sus_cli.load_model(MODEL)
    masses = np.array([22.1, 21.8, 39.6, 39.6])
    lengths = np.array([0.416, 0.277, 0.341, 0.59])
    weights = 9.81 * np.cumsum(masses[::-1])[::-1]
    k = weights / lengths
    K = np.diag(k + np.r_[k[1:], 0]) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    expected = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(np.diag(masses), K)).real)) / (2 * np.pi)
    xs = [f"x{i}" for i in range(4)]
    names = sus.coordinates
    got = sorted(m.frequency for m in sus.modes()
                 if sum(m.shape[names.index(x)] ** 2 for x in xs) > 0.99)
    assert np.allclose(got, expected, rtol=1e-6)
