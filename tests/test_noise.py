"""Thermal noise and losses against closed forms, hand calculations and pygwinc's formulas."""

import numpy as np
import pytest

from helpers import G, LOSSY_TEMPERATURE, lossy_pendulum, model
from sus_cli.analysis.noise import K_BOLTZMANN, thermal_noise
from sus_cli.analysis.response import Dynamics

T0 = LOSSY_TEMPERATURE




def test_single_pendulum_noise_matches_the_closed_form():
    """Clamped at the top, point mass: φ_pend = φ_wire a/(2L), S = 4kT kφ/(ω[(k − mω²)² + (kφ)²])."""
    phi_w, r, L, m = 1e-3, 1e-4, 0.5, 1.0
    sus = lossy_pendulum("from", phi_w, r, L, m)
    dyn = Dynamics(sus)
    f = np.logspace(-1, 2, 400)
    result = thermal_noise(dyn, dyn.output("x1"), f)
    E, I, T = 2.0e11, np.pi * r**4 / 4, m * G
    a = np.sqrt(E * I / T)
    k = m * G / L
    phi = phi_w * a / (2 * L)
    w = 2 * np.pi * f
    closed = 4 * K_BOLTZMANN * T0 * k * phi / (w * ((k - m * w**2) ** 2 + (k * phi) ** 2))
    assert np.max(np.abs(result.psd / closed - 1)) < 0.01
    # and the mode's Q is 1 / φ_pend
    mode = max(sus.modes(), key=lambda o: abs(o.shape[sus.coordinates.index("x1")]))
    assert mode.q == pytest.approx(1 / phi, rel=1e-3)
    assert mode.dilution == pytest.approx(2 * L / a, rel=1e-3)


def test_pendulum_bent_at_both_ends_has_twice_the_loss():
    """The mass does not tilt (wire at its COM, large inertia is irrelevant): φ = φ_wire a / L."""
    sus_top = lossy_pendulum("from")
    sus_both = lossy_pendulum("true")
    q_top = max(sus_top.modes(), key=lambda o: abs(o.shape[0])).q
    mode = max(sus_both.modes(), key=lambda o: abs(o.shape[sus_both.coordinates.index("x1")]))
    # at the lower end the clamp is fixed in the body; the body is free to pitch, but in the
    # x mode it hardly does (its pitch has only the bending stiffness): the lower bend adds ~ as much
    assert mode.q == pytest.approx(q_top / 2, rel=0.02)


def test_fdt_total_equals_minus_im_of_the_admittance(quad):
    dyn = Dynamics(quad)
    f = np.logspace(0, 3, 200)
    out = dyn.output("x3")
    result = thermal_noise(dyn, out, f)
    A = dyn.dynamic_matrix(f)[:, :, dyn.solved]
    o = out.vector[dyn.solved]
    u = np.linalg.solve(A, np.broadcast_to(o, (f.size, o.size))[..., None])[..., 0]
    direct = -4 * K_BOLTZMANN * T0 * np.imag(u @ o) / (2 * np.pi * f)
    assert np.allclose(result.psd, direct, rtol=1e-9, atol=0)
    assert all(np.all(c >= 0) for c in result.contributions.values())
    # the fibres' bending dominates the test-mass noise in the detection band (10-100 Hz)
    band = (f > 10) & (f < 100)
    fibre = result.contributions["wire fibre bending"]
    assert np.all(fibre[band] > 0.5 * result.psd[band])


def test_thermoelastic_parameters_of_an_aligo_fibre():
    """205 µm radius fused-silica fibre at the static stress of 39.6 kg on 4 fibres."""
    from sus_cli.mechanics.losses import thermoelastic_parameters
    from sus_cli.mechanics.sections import Section

    silica = {"youngs_modulus": 7.2e10, "density": 2.2e3, "specific_heat": 772.0, "thermal_conductivity": 1.38,
              "thermal_expansion": 3.9e-7, "dlnE_dT": 1.52e-4}
    r, tension = 205e-6, 39.6 * G / 4
    tau, delta = thermoelastic_parameters(silica, Section("round", radius=r), T0, tension)
    # by hand: τ = 0.0737·4 ρ C r²/κ = 0.2948 × 2200 × 772 × (205e-6)² / 1.38 = 0.01525 s
    assert tau == pytest.approx(0.2948 * 2200 * 772 * 205e-6**2 / 1.38, rel=1e-3)
    assert tau == pytest.approx(0.01525, rel=1e-3)
    # σ = T/A = 97.12 / 1.320e-7 = 7.356e8 Pa; α − σβ/E = 3.9e-7 − 1.553e-6 = −1.163e-6
    # Δ = E T/(ρC) (α − σβ/E)² = 1.2294e7 × 1.353e-12 = 1.663e-5
    assert delta == pytest.approx(1.663e-5, rel=3e-3)
    # Debye peak at f = 1/(2πτ) = 10.44 Hz
    assert 1 / (2 * np.pi * tau) == pytest.approx(10.44, rel=1e-3)
    # and against pygwinc's own implementation
    gsus = pytest.importorskip("gwinc.suspension")
    w = 2 * np.pi * np.logspace(0, 3, 50)
    A = np.pi * r**2
    ours = delta * w * tau / (1 + (w * tau) ** 2)
    theirs = gsus.wireTELoss(w, tension, A, np.pi * r**4 / 4, T0, 3.9e-7, 1.52e-4, 2.2e3, 772, 1.38, 7.2e10)
    assert np.allclose(ours, theirs, rtol=1e-12)


def test_blade_thermoelastic_matches_pygwinc():
    gsus = pytest.importorskip("gwinc.suspension")
    from sus_cli.mechanics.losses import thermoelastic_parameters
    from sus_cli.mechanics.sections import Section

    maraging = {"youngs_modulus": 187e9, "density": 7800.0, "specific_heat": 460.0, "thermal_conductivity": 20.0,
                "thermal_expansion": 11e-6, "dlnE_dT": 0.0}
    tau, delta = thermoelastic_parameters(maraging, Section("blade", thickness=4.2e-3), T0)
    w = 2 * np.pi * np.logspace(-1, 2, 30)
    ours = delta * w * tau / (1 + (w * tau) ** 2)
    theirs = gsus.bladeTELoss(w, 4.2e-3, T0, 11e-6, 0, 7800, 460, 20, 187e9)
    assert np.allclose(ours, theirs, rtol=1e-12)


def test_expression_and_sum_losses():
    sus = model("""
    name: spring with expression loss
    losses:
      rising: {expression: "1e-3 * (1 + f / 10)"}
      both: {sum: [rising, {structural: 1e-3}]}
    bodies:
      - {id: 1, mass: 2.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.1]}
    springs:
      - {name: s, from: {body: "00", at: [0, 0, -0.1]}, to: {body: 1}, stiffness: [100, 100, 100, 1, 1, 1],
         preload: [0, 0, 2 * 9.81, 0, 0, 0], loss: both}
    """)
    dyn = Dynamics(sus)
    f = np.array([1.0, 10.0, 100.0])
    part = dyn.mats.parts[0]
    assert np.allclose(part.phi(f), 1e-3 * (1 + f / 10) + 1e-3)
    # a spring with loss φ: S_z = 4kT kφ/(ω[(k − mω²)² + (kφ)²]) exactly (a spring's loss is not diluted)
    result = thermal_noise(dyn, dyn.output("z1"), f)
    k, m, w = 100.0, 2.0, 2 * np.pi * f
    phi = part.phi(f)
    closed = 4 * K_BOLTZMANN * 290 * k * phi / (w * ((k - m * w**2) ** 2 + (k * phi) ** 2))
    assert np.allclose(result.psd, closed, rtol=1e-9)


def test_damper_noise_is_viscous():
    """A damper c at 290 K on a mass-spring: S = 4kTc / |k − mω² + iωc|²."""
    sus = model("""
    name: damped spring
    bodies:
      - {id: 1, mass: 2.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.1]}
    springs:
      - {name: s, from: {body: "00", at: [0, 0, -0.1]}, to: {body: 1}, stiffness: [100, 100, 100, 1, 1, 1],
         preload: [0, 0, 2 * 9.81, 0, 0, 0]}
    dampers:
      - {name: d, from: {body: "00", at: [0, 0, -0.1]}, to: {body: 1}, damping: [0.5, 0.5, 0.5, 0, 0, 0]}
    """)
    dyn = Dynamics(sus)
    f = np.logspace(-1, 1, 50)
    result = thermal_noise(dyn, dyn.output("x1"), f)
    w = 2 * np.pi * f
    closed = 4 * K_BOLTZMANN * 290 * 0.5 / np.abs(100 - 2 * w**2 + 1j * w * 0.5) ** 2
    assert np.allclose(result.psd, closed, rtol=1e-9)
    assert list(result.contributions) == ["damper d"]


def test_per_element_temperature():
    sus = model("""
    name: cold spring
    temperature: 290
    bodies:
      - {id: 1, mass: 2.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.1]}
    springs:
      - {name: s, from: {body: "00", at: [0, 0, -0.1]}, to: {body: 1}, stiffness: [100, 100, 100, 1, 1, 1],
         preload: [0, 0, 2 * 9.81, 0, 0, 0], loss: {structural: 1e-3}, temperature: 20}
    """)
    dyn = Dynamics(sus)
    f = np.array([0.5, 5.0])
    result = thermal_noise(dyn, dyn.output("x1"), f)
    w = 2 * np.pi * f
    closed = 4 * K_BOLTZMANN * 20 * 100 * 1e-3 / (w * ((100 - 2 * w**2) ** 2 + 0.1**2))
    assert np.allclose(result.psd, closed, rtol=1e-9)
