"""SUMCON's angular-velocity approximation (``angular_velocity: sumcon``) against its definition.

T. Sekiguchi's "Suspension Model Usage Notes" give SUMCON's body-frame rotation rates as
Ω(pitch, yaw)·(ṗitch, ẏaw, ṙoll), Ω = [[cos y cos p, 0, 0], [cos y sin p, cos p, 0],
[−sin y, −sin p, 1]], and its rotational kinetic energy as q̇ᵀ Ωᵀ I Ω q̇ (with the ½ of every
kinetic energy: at zero angles SUMCON's stored matMvv is I itself). The expected matrices
here are built by hand with numpy from the equilibrium angles and the bodies' inertia, in
the Virgo/KAGRA frame (pitch about x, yaw about y, roll about z; R = Rz(roll) Ry(yaw) Rx(pitch)).
"""

import gzip
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import sus_cli
from sus_cli.api import Model
from sus_cli.cli import app
from sus_cli.model import sumcon_save
from sus_cli.model.compiler import compile_model

DATA = Path(__file__).parent / "data" / "sumcon"
FILES = ["170704_TypeBpPR3", "fabian_test", "Preisolator_Prototype", "MultiSAS_forplot", "TypeB_SR2_190801"]


def sumcon_omega(pitch, yaw):
    """SUMCON's Ω (Usage Notes), rows: rates about the body's x, y, z; columns: ṗ, ẏ, ṙ."""
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array([[cy * cp, 0, 0], [cy * sp, cp, 0], [-sy, -sp, 1]])


def exact_omega(pitch, yaw, roll):
    """vee(Rᵀ ∂R/∂θ) of R = Rz(roll) Ry(yaw) Rx(pitch), by central differences of R."""
    def rot(p, y, r):
        cx, sx, cy, sy, cz, sz = np.cos(p), np.sin(p), np.cos(y), np.sin(y), np.cos(r), np.sin(r)
        rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        return rz @ ry @ rx

    angles, h = np.array([pitch, yaw, roll]), 1e-6
    r0, out = rot(*angles), np.zeros((3, 3))
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        w = r0.T @ (rot(*(angles + step)) - rot(*(angles - step))) / (2 * h)
        out[:, k] = [w[2, 1], w[0, 2], w[1, 0]]
    return out


TILTED = """
name: a body held tilted
frame: virgo
angular_velocity: {av}
bodies:
  - {{id: B, mass: 3.0, position: [0, -0.2, 0],
     inertia: [[0.05, 0.004, -0.003], [0.004, 0.08, 0.002], [-0.003, 0.002, 0.11]]}}
springs:
  - {{name: s, from: {{body: "00", at: [0, -0.2, 0]}}, to: {{body: B}},
     stiffness: [1000, 1000, 1000, 50, 40, 30], preload: [0, 3 * 9.81, 0, 0.6, 0.24, -0.15]}}
"""


def _rotation_block(model, body):
    """(equilibrium pitch, yaw, roll; M over them), the model's coordinates in the Virgo frame."""
    eq = model.equilibrium()
    at = [model.coordinates.index(f"{a}{body}") for a in ("pitch", "yaw", "roll")]
    return eq.x[[model.compiled.index[f"{a}{body}"] for a in ("pitch", "yaw", "roll")]], \
        eq.matrices.M[np.ix_(at, at)]


def test_a_tilted_body_has_sumcons_mass_matrix():
    """A body held at pitch 12 mrad, yaw 6 mrad, roll −5 mrad by a spring's preload torques: with
    ``sumcon`` its rotational M is Ωᵀ I Ω, with ``exact`` it is JᵀIJ of the exact rates; the two
    differ at first order in the angles (measured: 9.6e-4 kg m² against I ~ 0.1, i.e. I·θ)."""
    inertia = np.array([[0.05, 0.004, -0.003], [0.004, 0.08, 0.002], [-0.003, 0.002, 0.11]])
    sumcon = sus_cli.loads_model(TILTED.format(av="sumcon"))
    exact = sus_cli.loads_model(TILTED.format(av="exact"))
    angles, m_sumcon = _rotation_block(sumcon, "B")
    angles_exact, m_exact = _rotation_block(exact, "B")
    assert np.array_equal(angles, angles_exact)           # the kinetic energy does not move the equilibrium
    pitch, yaw, roll = angles
    assert 0.01 < pitch < 0.015 and 0.005 < yaw < 0.007 and -0.006 < roll < -0.004
    omega = sumcon_omega(pitch, yaw)
    assert np.allclose(m_sumcon, omega.T @ inertia @ omega, rtol=0, atol=1e-15)
    jac = exact_omega(pitch, yaw, roll)
    assert np.allclose(m_exact, jac.T @ inertia @ jac, rtol=0, atol=1e-10)   # central differences: ~1e-11
    difference = np.abs(m_exact - m_sumcon).max()
    assert 5e-4 < difference < 2e-3                    # order I θ: 0.1 kg m² × 1e-2
    # the translations are m either way
    at = [sumcon.coordinates.index(f"{a}B") for a in "xyz"]
    assert np.allclose(sumcon.equilibrium().matrices.M[np.ix_(at, at)], 3.0 * np.eye(3), rtol=0, atol=1e-15)


def test_at_level_equilibria_both_give_the_stored_mass_matrix():
    """Every body of the five files hangs level (their largest stored angle is 5e-17 rad; the
    Type-A file's 2e-9 rad on a heat-link body is a remnant of SUMCON's search, where sus's is
    0): both kinetic energies give SUMCON's stored matMvv to rounding."""
    for name in FILES:
        path = DATA / f"{name}.m.gz"
        stored = sumcon_save.stored_results(sumcon_save.load(path))
        angles = [abs(v) for k, v in stored["subminvars"].items() if k.startswith(("pitch", "yaw", "roll"))]
        assert max(angles) < 1e-16, name
        for av in ("exact", "sumcon"):
            model = Model(compile_model(sumcon_save.read_sumcon_save(path, angular_velocity=av)))
            mats = model.equilibrium().matrices
            mvv = mats.block(mats.M, "var", "var")
            assert np.abs(mvv - stored["matMvv"]).max() < 1e-12 * np.abs(stored["matMvv"]).max(), (name, av)


def _tilted_save_file(tmp_path) -> Path:
    """fabian_test with the intermediate mass's suspension point moved 0.2 mm along z and 0.1 mm
    along x off its centre of mass: the chain hangs pitched and rolled by ~1e-2 rad."""
    text = gzip.decompress((DATA / "fabian_test.m.gz").read_bytes()).decode()
    old = "{4, {0, 0., 0}, 1, {0, 0., 0}, 1, 0.585,"
    assert text.count(old) == 1
    target = tmp_path / "fabian_tilted.m"
    target.write_text(text.replace(old, "{4, {0, 0., 0}, 1, {0.0001, 0., 0.0002}, 1, 0.585,"))
    return target


def test_a_tilted_save_file_with_sumcons_kinetic_energy(tmp_path):
    """Every body of a save file forced to hang tilted: ``sumcon`` gives Ωᵀ I Ω of its save$mass
    inertia at sus's equilibrium angles (pitch −8.3 mrad, roll 4.1 mrad), body by body; the exact M
    differs at order θ (its eigenfrequencies by up to 3.4e-5)."""
    path = _tilted_save_file(tmp_path)
    save = sumcon_save.load(path)
    inertia = {b["name"]: np.array(b["inertia"]) for b in sumcon_save.model_dict(save)["bodies"]}
    models = {av: Model(compile_model(sumcon_save.read_sumcon_save(path, angular_velocity=av)))
              for av in ("sumcon", "exact")}
    largest = 0.0
    for body in ("IM", "RM", "optic"):
        angles, m_sumcon = _rotation_block(models["sumcon"], body)
        _, m_exact = _rotation_block(models["exact"], body)
        pitch, yaw, roll = angles
        largest = max(largest, abs(pitch), abs(roll))
        omega = sumcon_omega(pitch, yaw)
        assert np.allclose(m_sumcon, omega.T @ inertia[body] @ omega, rtol=0, atol=1e-15), body
        jac = exact_omega(pitch, yaw, roll)
        assert np.allclose(m_exact, jac.T @ inertia[body] @ jac, rtol=0, atol=1e-10), body
        # first order: |Δ M| ~ I θ
        assert np.abs(m_exact - m_sumcon).max() > 0.2 * np.abs(inertia[body]).max() * max(abs(pitch), abs(roll)), body
    assert 3e-3 < largest < 3e-2
    # --check rebuilds with SUMCON's kinetic energy, and finds the edited file stale (its stored
    # results are for the level chain)
    result = CliRunner().invoke(app, ["import", "sumcon", str(path), "--check"])
    assert result.exit_code == 0 and "stale" in result.stdout


def test_sumcon_angular_velocity_needs_the_virgo_frame(tmp_path):
    target = tmp_path / "ligo.yaml"
    target.write_text(TILTED.format(av="sumcon").replace("frame: virgo", "frame: ligo").lstrip("\n"))
    result = CliRunner().invoke(app, ["modes", str(target)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "ligo.yaml:3:" in lines[0] and "angular_velocity" in lines[0] \
        and "frame: virgo" in lines[0]
    target.write_text(TILTED.format(av="approximate").lstrip("\n"))
    result = CliRunner().invoke(app, ["modes", str(target)])
    assert result.exit_code == 1 and "ligo.yaml:3:1: angular_velocity" in result.stderr \
        and "'exact' or 'sumcon'" in result.stderr and len(result.stderr.strip().splitlines()) == 1
