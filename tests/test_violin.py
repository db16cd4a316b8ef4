"""Wires with mass: the exact dynamic stiffness of a tensioned beam against closed forms,
a finite-element discretisation of the same beam, and the static (massless) wire."""

import numpy as np
import pytest

from helpers import model, tensioned_beam_elements
from sus_cli.analysis.violin import clamp_jacobian, massive_wires
from sus_cli.mechanics import violin
from sus_cli.mechanics.kinematics import Context

# an aLIGO-like fused-silica fibre: 205 µm radius, 0.6 m between the clamps, 39.6 kg / 4
R, E, RHO, L = 205e-6, 7.2e10, 2200.0, 0.6
T = 39.6 * 9.81 / 4
A, I = np.pi * R**2, np.pi * R**4 / 4
G_SHEAR = E / (2 * 1.17)
J = np.pi * R**4 / 2


def fibre(moments=(I, I), tension=T, length=L):
    return violin.uniform_beam(length, tension, RHO, A, E, moments, G_SHEAR, J, J)


@pytest.mark.parametrize("plane", [0, 1])
def test_violin_modes_against_the_bending_corrected_string(plane):
    """f_n = (n/2L) √(T/μ) [1 + 2a/L + (1 + n²π²/2)(a/L)²], a = √(EI/T), to 1e-4 for n = 1…5."""
    modes = [m for m in violin.wire_modes(fibre(), 2500, kinds=("violin",)) if m.plane == plane]
    a, mu = np.sqrt(E * I / T), RHO * A
    assert [m.number for m in modes] == [1, 2, 3, 4, 5]
    for m in modes:
        n = m.number
        closed = n / (2 * L) * np.sqrt(T / mu) * (1 + 2 * a / L + (1 + n**2 * np.pi**2 / 2) * (a / L) ** 2)
        assert m.frequency == pytest.approx(closed, rel=1e-4)
        # the bending energy fraction: the violin mode's dilution, (2a/L)(1 + n²π² a/(2L)) to O((a/L)²)
        assert m.fractions["bending"] == pytest.approx(2 * a / L * (1 + n**2 * np.pi**2 * a / (2 * L)), rel=2e-2)


def test_string_formula_when_the_bending_stiffness_vanishes():
    beam = fibre(moments=(I * 1e-16, I * 1e-16))
    modes = [m for m in violin.wire_modes(beam, 2500, kinds=("violin",)) if m.plane == 0]
    for m in modes:
        assert m.frequency == pytest.approx(m.number / (2 * L) * np.sqrt(T / (RHO * A)), rel=1e-7)


def test_longitudinal_and_torsion_modes_of_the_fixed_rod():
    beam = violin.uniform_beam(L, T, RHO, A, E, (I, I), G_SHEAR, J, J)
    rod = [m for m in violin.wire_modes(beam, 12000, kinds=("longitudinal",))]
    assert len(rod) == 2
    for m in rod:
        assert m.frequency == pytest.approx(m.number / (2 * L) * np.sqrt(E / RHO), rel=1e-6)
        assert m.fractions["stretch"] == pytest.approx(1, rel=1e-9)
    untensioned = violin.uniform_beam(L, 0.0, RHO, A, E, (I, I), G_SHEAR, J, J)
    for m in violin.wire_modes(untensioned, 8000, kinds=("torsion",)):
        assert m.frequency == pytest.approx(m.number / (2 * L) * np.sqrt(G_SHEAR * J / (RHO * J)), rel=1e-6)
    # under tension the torsion stiffness is G J + T J_p/A, and G J's energy share is the rest
    for m in violin.wire_modes(beam, 8000, kinds=("torsion",)):
        kappa = G_SHEAR * J + T * J / A
        assert m.frequency == pytest.approx(m.number / (2 * L) * np.sqrt(kappa / (RHO * J)), rel=1e-6)
        assert m.fractions["torsion"] == pytest.approx(G_SHEAR * J / kappa, rel=1e-9)


def finite_element_transverse(w, length, mu, ei, tension, elements=200):
    """Hermite-cubic tensioned beam elements (consistent mass), interior condensed: 4 × 4 at the ends.

    A uniform mesh: Hermite cubics converge as (h/a)⁴ with a = √(EI/T) the boundary layer."""
    K, M = tensioned_beam_elements(length, mu, ei, tension, elements)
    n = K.shape[0]
    D = K - w**2 * M
    ends = np.r_[0, 1, n - 2, n - 1]
    inner = np.arange(2, n - 2)
    return D[np.ix_(ends, ends)] - D[np.ix_(ends, inner)] @ np.linalg.solve(D[np.ix_(inner, inner)],
                                                                             D[np.ix_(inner, ends)])


@pytest.mark.parametrize("frequency", [0.0, 120.0, 700.0])
def test_transverse_dynamic_stiffness_equals_a_finite_element_beam(frequency):
    """A stiffer beam (a/L = 0.05) so that the mesh resolves the boundary layer quickly."""
    ei = (0.05 * L) ** 2 * T
    mu = RHO * A
    w = 2 * np.pi * frequency
    exact = violin.transverse_segment(np.array([w]), L, mu, ei, T)[0].real
    fe = finite_element_transverse(w, L, mu, ei, T)
    scale = np.sqrt(np.abs(np.diag(exact))[:, None] * np.abs(np.diag(exact))[None, :])
    assert np.max(np.abs(exact - fe) / scale) < 1e-6


def test_necked_chain_equals_a_finite_element_beam_with_necks():
    """Three segments condensed exactly equal one finite-element mesh with the necks' EI and μ."""
    ei_thin, ei_neck, mu_thin, mu_neck, neck = 0.03**2 * T * 0.2, 0.03**2 * T, RHO * A, 4 * RHO * A, 0.05
    seg = [violin.Segment(neck, neck, mu_neck, mu_neck, (ei_neck,) * 2, 1.0, 1.0, 1.0, 0.0),
           violin.Segment(L - 2 * neck, L - 2 * neck, mu_thin, mu_thin, (ei_thin,) * 2, 1.0, 1.0, 1.0,
                          0.0)]
    beam = violin.Beam((seg[0], seg[1], seg[0]), T)
    w = 2 * np.pi * 300.0
    exact = violin.transverse(beam, [w], 0)[0].real
    # FE: each piece meshed on its own, assembled, the two joints condensed along with the interiors
    pieces = [finite_element_transverse(w, s.length, s.mass_per_length, s.bending[0], T, n)
              for s, n in ((seg[0], 100), (seg[1], 500), (seg[0], 100))]
    fe = violin._chain([p[None] for p in pieces], 2)[0]
    scale = np.sqrt(np.abs(np.diag(exact))[:, None] * np.abs(np.diag(exact))[None, :])
    assert np.max(np.abs(exact - fe) / scale) < 1e-6


def test_dynamic_stiffness_is_symmetric_and_its_loss_parts_are_passive():
    beam = fibre(moments=(I, 3 * I))
    w = 2 * np.pi * np.logspace(0, np.log10(6000), 400)
    K = violin.local_stiffness(beam, w)
    assert np.max(np.abs(K.imag)) == 0
    assert np.max(np.abs(K - np.swapaxes(K, 1, 2))) <= 1e-12 * np.max(np.abs(K), axis=(1, 2)).max()
    for part, D in violin.loss_derivatives(beam, w).items():
        assert np.max(np.abs(D - np.swapaxes(D, 1, 2))) <= 1e-9 * np.max(np.abs(D))
        # in units scaled by the diagonal (metres and radians differ by 1e4 in these entries)
        scale = 1 / np.sqrt(np.maximum(np.abs(np.diagonal(D, axis1=1, axis2=2)), 1e-300))
        scaled = D * scale[:, :, None] * scale[:, None, :]
        smallest = np.linalg.eigvalsh(0.5 * (scaled + np.swapaxes(scaled, 1, 2)))[:, 0]
        assert np.all(smallest >= -1e-8), part   # Im K = Σ φ_j D_j ≥ 0 for every φ_j ≥ 0


def test_the_loss_derivative_is_the_first_order_imaginary_part():
    """D_j = X_j ∂K/∂X_j: K with E I (1 + iφ) has imaginary part φ D_bending to O(φ²)."""
    beam = fibre()
    w = 2 * np.pi * np.array([3.0, 300.0, 800.0])
    phi = 1e-6
    lossy = violin.local_stiffness(beam, w, {"bending": 1 + 1j * phi})
    D = violin.loss_derivatives(beam, w)["bending"]
    assert np.max(np.abs(lossy.imag - phi * D)) < 1e-5 * phi * np.max(np.abs(D))


def clamped_pair(radius=205e-6, length=0.6):
    """A fibre between clamps at a support and a test mass (clamp ends: the static model is the
    clamped beam exactly, apart from terms of order e^(−L/a))."""
    return model(f"""
    name: clamped fibre
    gravity: 9.81
    materials:
      silica: {{youngs_modulus: 7.2e10, poisson_ratio: 0.17, density: 2200, loss_angle: 1e-7}}
    bodies:
      - {{id: 1, mass: 10, inertia: [0.1, 0.1, 0.1], position: [0, 0, -{length}]}}
    wires:
      - name: w
        from: {{body: "00", clamp: [0, 0, -1]}}
        to: {{body: 1, clamp: [0, 0, 1]}}
        material: silica
        radius: {radius}
        length: {{loaded: {length}}}
    """)


@pytest.mark.parametrize("frequency", [0.0, 1e-5, 1e-4])
def test_static_limit_equals_the_massless_wire(frequency):
    """Jᵀ K_beam(ω → 0) J equals the static wire term's exact Hessian, and D_j(ω → 0) its loss parts,
    to 1e-12. At 1e-4 Hz the wire's own inertia changes K by ~1e-15 (∝ ω²), while k² written as the
    difference (√(T² + 4 E I μ ω²) − T)/(2 E I) lost ~1e-10 of the bending part to cancellation."""
    sus = clamped_pair()
    eq = sus.equilibrium()
    (wire,) = massive_wires(sus.compiled, eq)
    term = eq.solved(sus.compiled.wires[0].term)
    ctx = Context(eq.x, list(term.deps), sus.compiled.order)
    hessian = term.energy(ctx).hess
    w = [2 * np.pi * frequency]
    static = wire.jacobian.T @ violin.local_stiffness(wire.beam, w)[0].real @ wire.jacobian
    assert np.max(np.abs(static - hessian)) < 1e-12 * np.max(np.abs(hessian))
    derivs = {p: wire.jacobian.T @ d[0] @ wire.jacobian for p, d in violin.loss_derivatives(wire.beam, w).items()}
    parts = {}
    for part in eq.matrices.parts:
        parts[part.family] = parts.get(part.family, 0) + part.local
    for family in ("stretch", "torsion", "bending"):
        assert np.max(np.abs(derivs[family] - parts[family])) < 1e-12 * np.max(np.abs(parts[family])), family


def test_the_low_frequency_inertia_is_quadratic_in_omega():
    """K(ω) − K(0) ∝ ω² as ω → 0 (the wire's consistent mass): the transverse coefficient the same at
    0.01 Hz and 0.1 Hz to 1e-6 (the ω⁴ term is ~(f/f_violin)² ~ 4e-8 of it, K's rounding ~1e-7 of the
    increment at 0.01 Hz); k² written as the difference (√(T² + 4 E I μ ω²) − T)/(2 E I) was 3e-4 off."""
    beam = fibre()
    w = 2 * np.pi * np.array([0.0, 1e-2, 1e-1])
    for plane in (0, 1):
        K = violin.transverse(beam, w, plane).real
        low, high = (K[1] - K[0]) / w[1] ** 2, (K[2] - K[0]) / w[2] ** 2
        assert np.max(np.abs(low - high)) < 1e-6 * np.max(np.abs(high))


def test_clamp_jacobian_moves_the_clamp_with_its_body():
    """A rigid translation of both bodies along the wire moves both clamps by the same u·δp; a yaw of
    the lower body twists the wire by that angle."""
    sus = clamped_pair()
    eq = sus.equilibrium()
    term = eq.solved(sus.compiled.wires[0].term)
    ctx = Context(eq.x, list(term.deps), sus.compiled.order)
    jac, axes = clamp_jacobian(term, ctx, eq.tensions["w"], np.array([0.0, 0, -1]))
    names = [sus.compiled.names[i] for i in term.deps]
    z = np.array([1.0 if n in ("z00", "z1") else 0.0 for n in names])
    local = jac @ z
    assert local[violin.AXIAL] == pytest.approx([-1, -1])   # u points down
    yaw = np.array([1.0 if n == "yaw1" else 0.0 for n in names])
    assert (jac @ yaw)[violin.TWIST] == pytest.approx([0, -1])
