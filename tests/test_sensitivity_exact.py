"""The exact sensitivity route (``eigen``: the complex step through compile, equilibrium and
condensation, sus_cli/mechanics/complex_step.py) against independent answers: closed forms of a
pendulum and of a two-mass chain with their analytic derivatives, the central differences of the
whole pipeline on the quad, and Richardson-extrapolated differences of re-solved matrices (a model
with clamps, a float with a preload and four-wire self-stresses too)."""

import math
import textwrap

import numpy as np
import pytest
from typer.testing import CliRunner

from helpers import G
from sus_cli.cli import app
from sus_cli.model.compiler import compile_model
from sus_cli.mechanics.complex_step import STEP, derivatives
from sus_cli.studies.sensitivity import exact_derivatives, sensitivities
from sus_cli.studies.variants import Variants

E, SHEAR, RADIUS, MASS, LENGTH = 2.0e11, 8.0e10, 2e-4, 2.0, 1.0
STEEL = f"{{youngs_modulus: {E}, shear_modulus: {SHEAR}}}"


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def pendulum(tmp_path, length_kind):
    return write(tmp_path, f"pendulum_{length_kind}.yaml", f"""
        name: pendulum
        parameters: {{L: {LENGTH}, m: {MASS}, r: {RADIUS}}}
        materials: {{steel: {STEEL}}}
        bodies:
          - {{id: 1, mass: m, inertia: [0.01, 0.01, 0.01], position: [0, 0, -L]}}
        wires:
          - {{name: w, from: {{body: "00"}}, to: {{body: 1}}, material: steel, radius: r,
              length: {{{length_kind}: L}}}}
        """)


def by_dof(s, dof):
    rows = [k for k, d in enumerate(s.dofs) if d == dof]
    assert len(rows) == 1, s.dofs
    return rows[0]


def test_pendulum_with_unstretched_length_against_closed_forms(tmp_path):
    """x/y: √(g/ℓ), ℓ = L(1 + ε), ε = m g/(E A); z: √(E A/(L m)); yaw: √(κ/I), κ = (G J + T J/A)/L
    with J = π r⁴/2 and T = m g: each p/f ∂f/∂p in closed form."""
    s = sensitivities(Variants(pendulum(tmp_path, "unstretched")), ["L", "m", "r"])
    area = math.pi * RADIUS ** 2
    eps = MASS * G / (E * area)
    a, b = SHEAR * math.pi * RADIUS ** 4 / 2, MASS * G * RADIUS ** 2 / 2   # G J and T J/A
    expected = {"x": [-0.5, -0.5 * eps / (1 + eps), eps / (1 + eps)],
                "y": [-0.5, -0.5 * eps / (1 + eps), eps / (1 + eps)],   # the degenerate pair: one derivative
                "z": [-0.5, -0.5, 1.0],
                "yaw": [-0.5, 0.5 * b / (a + b), 0.5 * (4 * a + 2 * b) / (a + b)]}
    frequency = {"x": math.sqrt(G / (LENGTH * (1 + eps))), "z": math.sqrt(E * area / (LENGTH * MASS)),
                 "yaw": math.sqrt((a + b) / LENGTH / 0.01)}
    for dof, values in expected.items():
        k = by_dof(s, dof)
        assert s.frequencies[k] * 2 * math.pi == pytest.approx(frequency[dof if dof != "y" else "x"], rel=1e-9)
        np.testing.assert_allclose(s.eigen[k], values, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(s.difference[k], values, rtol=1e-6, atol=1e-9)   # the other route
    assert np.isnan(s.eigen[s.frequencies == 0]).all()   # pitch and roll: free, no sensitivity


def test_pendulum_with_loaded_length_has_mass_sensitivity_zero(tmp_path):
    """A wire given by its loaded length L: f = √(g/L)/2π whatever the mass, so −1/2 and 0 exactly."""
    s = sensitivities(Variants(pendulum(tmp_path, "loaded")), ["L", "m"])
    for dof in ("x", "y"):
        k = by_dof(s, dof)
        assert s.frequencies[k] * 2 * math.pi == pytest.approx(math.sqrt(G / LENGTH), rel=1e-12)
        assert s.eigen[k, 0] == pytest.approx(-0.5, rel=1e-12)
        assert abs(s.eigen[k, 1]) < 1e-12


M1, M2, L1, L2 = 3.0, 2.0, 0.6, 0.4


def chain(tmp_path):
    return write(tmp_path, "chain.yaml", f"""
        name: two-mass chain
        parameters: {{m1: {M1}, m2: {M2}, L1: {L1}, L2: {L2}, r: {RADIUS}}}
        materials: {{steel: {STEEL}}}
        bodies:
          - {{id: 1, mass: m1, inertia: [0.01, 0.01, 0.01], position: [0, 0, -L1]}}
          - {{id: 2, mass: m2, inertia: [0.01, 0.01, 0.01], position: [0, 0, -L1 - L2]}}
        wires:
          - {{name: upper, from: {{body: "00"}}, to: {{body: 1}}, material: steel, radius: r,
              length: {{unstretched: L1}}, torsion: false}}
          - {{name: lower, from: {{body: 1}}, to: {{body: 2}}, material: steel, radius: r,
              length: {{unstretched: L2}}, torsion: false}}
        """)


def chain_closed_form(p: str, direction: str):
    """(λ, dλ/dp) of the two modes of a two-mass chain: det(K − λM) = 0 and its implicit derivative
    −F_p/F_λ. Vertically K = [[k1 + k2, −k2], [−k2, k2]], k = E A/L (unstretched); horizontally the
    same with k → T/ℓ, T1 = (m1 + m2) g, T2 = m2 g, ℓ = L (1 + T/(E A))."""
    ea = E * math.pi * RADIUS ** 2
    m1, m2, l1, l2 = M1, M2, L1, L2
    dm1, dm2 = float(p == "m1"), float(p == "m2")
    if direction == "z":
        k1, k2 = ea / l1, ea / l2
        dk1 = -k1 / l1 if p == "L1" else 0.0
        dk2 = -k2 / l2 if p == "L2" else 0.0
    else:
        t1, t2 = (m1 + m2) * G, m2 * G
        k1, k2 = t1 * ea / (l1 * (ea + t1)), t2 * ea / (l2 * (ea + t2))   # T/ℓ
        dk1 = ea ** 2 / (l1 * (ea + t1) ** 2) * G * (dm1 + dm2) - (k1 / l1 if p == "L1" else 0.0)
        dk2 = ea ** 2 / (l2 * (ea + t2) ** 2) * G * dm2 - (k2 / l2 if p == "L2" else 0.0)
    k11, k22, k12 = k1 + k2, k2, -k2
    d11, d22, d12 = dk1 + dk2, dk2, -dk2
    out = []
    for lam in np.roots([m1 * m2, -(m1 * k22 + m2 * k11), k11 * k22 - k12 ** 2]):
        f_lam = -m1 * (k22 - lam * m2) - m2 * (k11 - lam * m1)
        f_p = (d11 - lam * dm1) * (k22 - lam * m2) + (k11 - lam * m1) * (d22 - lam * dm2) - 2 * k12 * d12
        out.append((lam, -f_p / f_lam))
    return out


def test_two_mass_chain_against_its_analytic_derivative(tmp_path):
    params = ["m1", "m2", "L1", "L2"]
    s = sensitivities(Variants(chain(tmp_path)), params)
    omega2 = (2 * math.pi * s.frequencies) ** 2
    checked = 0
    for direction, dofs in (("z", {"z"}), ("x", {"x", "y"})):
        for j, p in enumerate(params):
            value = {"m1": M1, "m2": M2, "L1": L1, "L2": L2}[p]
            for lam, dlam in chain_closed_form(p, direction):
                modes = [k for k in range(len(s.dofs)) if abs(omega2[k] - lam) < 1e-8 * lam]
                assert modes and {s.dofs[k].rstrip("12") for k in modes} <= dofs, (direction, lam)
                for k in modes:   # x and y: a degenerate pair with one derivative
                    assert s.eigen[k, j] == pytest.approx(value / (2 * lam) * dlam, rel=1e-9, abs=1e-12)
                    checked += 1
    assert checked == 2 * 4 + 4 * 4


@pytest.fixture(scope="module")
def quad():
    return Variants("quad")


def test_quad_agrees_with_central_differences_of_the_pipeline(quad):
    """Mass, wire length, flexure height (d0, the quad's pitch geometry) and blade stiffness."""
    s = sensitivities(quad, ["m3", "l3", "d0", "kb1"])
    for j, p in enumerate(s.params):
        both = np.isfinite(s.eigen[:, j]) & np.isfinite(s.difference[:, j])
        assert both.sum() >= 20, p
        scale = np.maximum(np.abs(s.difference[both, j]), 1e-2)
        assert np.max(np.abs(s.difference[both, j] - s.eigen[both, j]) / scale) < 1e-6, p


def richardson(variants, p, rel, quantity):
    """(4 D(h/2) − D(h))/3 of central differences D of ``quantity(model)``: O(h⁴)."""
    p0 = variants.parameters[p]
    h = rel * abs(p0)

    def central(step):
        return (quantity(variants.model({p: p0 + step})) - quantity(variants.model({p: p0 - step}))) / (2 * step)

    return (4 * central(h / 2) - central(h)) / 3


def condensed_stiffness(model):
    return model.equilibrium().matrices.effective()[0]


@pytest.mark.parametrize("name, p, rel, tol", [
    ("quad", "l3", 3e-3, 1e-9),     # loaded lengths, blades flat under load (floats), four-fibre self-stress
    ("quad", "m3", 3e-3, 1e-9),
    ("toy", "l_tm", 1e-2, 1e-8),    # clamps (flexure shifts a = √(E I/T)), a float with a preload
    ("toy", "k_gas", 1e-2, 1e-8),
    ("toy", "m_im", 3e-2, 1e-8),    # the tensions move the flexure shifts (without their derivative: 3e-2 off)
    ("toy", "m_tm", 1e-2, 1e-7),    # (0.26 off without; the differences' own floor here is ~2e-8)
])
def test_condensed_stiffness_against_richardson_differences(name, p, rel, tol):
    variants = Variants(name)
    dk, dm = exact_derivatives(variants, p)
    reference = richardson(variants, p, rel, condensed_stiffness)
    assert np.max(np.abs(dk - reference)) <= tol * np.max(np.abs(reference))


def test_quad_frequency_sensitivities_against_richardson(quad):
    """Well separated modes (no other within 1 %): p/f ∂f/∂p to ~1e-9 of Richardson differences of the
    tracked frequencies."""
    from sus_cli.studies.tracking import match
    from sus_cli.studies.variants import mode_set

    nominal = mode_set(quad.nominal)
    mats = quad.nominal_equilibrium.matrices
    m0 = mats.block(mats.M, "var", "var")
    f0 = nominal.frequencies
    s = sensitivities(quad, ["l3"])

    def frequencies(model):
        modes = mode_set(model)
        return modes.frequencies[match(nominal.shapes, modes.shapes, m0)[0]]

    reference = richardson(quad, "l3", 3e-3, frequencies) * quad.parameters["l3"] / f0
    gaps = np.array([np.min(np.abs(np.delete(f0, k) - f0[k])) / f0[k] for k in range(f0.size)])
    separated = (gaps > 1e-2) & ~nominal.zero
    assert separated.sum() >= 10
    np.testing.assert_allclose(s.eigen[separated, 0], reference[separated], rtol=0, atol=5e-10)   # seen: 4e-11


def test_the_real_parts_are_the_solvers_matrices(quad):
    """The per-term jets at the stepped state carry the batched potential's Hessian and the mass
    matrix in their real parts (two assemblies of the same matrices)."""
    compiled = quad.nominal.compiled
    stepped = compile_model(quad.source, {"m3": np.complex128(compiled.parameters["m3"] + 1j * STEP)},
                            validated=quad.schema)
    d = derivatives(compiled, quad.nominal_equilibrium, stepped)
    mats = quad.nominal_equilibrium.matrices
    assert np.max(np.abs(d.K_value - mats.K)) <= 1e-13 * np.max(np.abs(mats.K))
    assert np.max(np.abs(d.M_value - mats.M)) <= 1e-13 * np.max(np.abs(mats.M))
    # m3 is the test mass's: dM/dp is 1 on its three translations and its inertias' share elsewhere
    names = compiled.names
    for dof in ("x3", "y3", "z3"):
        assert d.M[names.index(dof), names.index(dof)] == pytest.approx(1.0, rel=1e-12)


def test_a_parameter_not_carried_as_complex_is_one_line(tmp_path, monkeypatch):
    """A number cast to float on the way would drop the derivative silently: the route refuses."""
    import sus_cli.mechanics.complex_step as complex_step

    def dropping(model, equilibrium, stepped, step=STEP):
        np.asarray([1 + 1j]).astype(float)   # what a float cast of a complex number does
        raise AssertionError("not reached")

    monkeypatch.setattr("sus_cli.studies.sensitivity.derivatives", dropping)
    assert complex_step.derivatives is not dropping
    result = CliRunner().invoke(app, ["sensitivity", str(pendulum(tmp_path, "loaded")), "--params", "L"])
    assert result.exit_code == 1
    lines = [line for line in result.output.strip().splitlines() if line]
    assert len(lines) == 1 and "the exact derivative by 'L' cannot be taken" in lines[0]
    assert "Traceback" not in result.output


@pytest.mark.parametrize("text, derivative", [
    ("sqrt(a)", lambda a: 0.5 / math.sqrt(a)),
    ("sin(a) + cos(a) + tan(a)", lambda a: math.cos(a) - math.sin(a) + 1 / math.cos(a) ** 2),
    ("asin(a / 2) + acos(a / 3) + atan(a)", lambda a: 0.5 / math.sqrt(1 - a * a / 4) - (1 / 3) / math.sqrt(1 - a * a / 9)
     + 1 / (1 + a * a)),
    ("atan2(a, 2) + atan2(-1, a)", lambda a: 2 / (4 + a * a) + 1 / (1 + a * a)),
    ("sinh(a) + cosh(a) + tanh(a)", lambda a: math.cosh(a) + math.sinh(a) + 1 / math.cosh(a) ** 2),
    ("exp(a) + log(a) + log10(a)", lambda a: math.exp(a) + 1 / a + 1 / (a * math.log(10))),
    ("hypot(a, 2) + radians(a) + degrees(a)", lambda a: a / math.hypot(a, 2) + math.pi / 180 + 180 / math.pi),
    ("abs(-a) + min(a, 2) + max(a, 0.1) + a**3 + 2**a", lambda a: 1 + 1 + 1 + 3 * a * a + math.log(2) * 2 ** a),
])
def test_parameter_functions_take_the_complex_step(text, derivative):
    """Every function of the parameter expressions (sus_cli/model/parameters.py) differentiates
    exactly under the complex step: Im f(a + ih)/h against its derivative written out."""
    from sus_cli.model.parameters import evaluate

    a = 0.7
    value = evaluate(text, {"a": np.complex128(a + 1j * STEP)})
    assert value.real == pytest.approx(evaluate(text, {"a": a}), rel=1e-15)
    assert value.imag / STEP == pytest.approx(derivative(a), rel=1e-13)


def test_a_degenerate_pair_has_a_derivative_only_while_the_parameter_keeps_it(tmp_path):
    """A wire above the centre of mass couples x with pitch and y with roll: two degenerate pairs
    while I_x = I_y. A parameter shared by both keeps them degenerate (one derivative, as the
    difference route's); one of the two inertias alone splits them: no derivative for the
    nominal shapes (NaN), whatever the difference route's tracking makes of them."""
    path = write(tmp_path, "offset.yaml", f"""
        name: offset pendulum
        parameters: {{I: 0.01, Ix: I, Iy: I, m: 2.0}}
        materials: {{steel: {STEEL}}}
        bodies:
          - {{id: 1, mass: m, inertia: [Ix, Iy, 0.01], position: [0, 0, -1]}}
        wires:
          - {{name: w, from: {{body: "00"}}, to: {{body: 1, at: [0, 0, 0.02]}}, material: steel, radius: {RADIUS},
              length: {{loaded: 0.98}}}}
        """)
    s = sensitivities(Variants(path), ["I", "Iy"])
    pairs = [k for k, d in enumerate(s.dofs) if d in ("x", "y", "pitch", "roll")]
    assert len(pairs) == 4
    np.testing.assert_allclose(s.eigen[pairs, 0], s.difference[pairs, 0], rtol=1e-6, atol=1e-9)
    assert np.all(np.abs(s.eigen[pairs, 0]) > 1e-3)   # the inertia moves them
    assert np.isnan(s.eigen[pairs, 1]).all()
