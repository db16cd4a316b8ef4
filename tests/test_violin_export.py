"""The wires' own modes as states (``sus export --violin N``): Craig–Bampton component modes against
closed forms and a finite-element reduction of the same beam, and the exported models against the
exact dynamic stiffness (its roots by the Wittrick–Williams count) and the exact transfer function."""

import json
import textwrap

import numpy as np
import pytest
import scipy.io
import scipy.linalg
from typer.testing import CliRunner

import sus_cli
from helpers import one_line_error, tensioned_beam_elements
from sus_cli.cli import app
from sus_cli.mechanics import violin
from sus_cli.analysis.violin_states import violin_states
from sus_cli.mechanics.violin_modes import component_modes, constraint_mass

runner = CliRunner()

# a fused-silica fibre: 205 µm radius, 0.6 m between the clamps, 98.1 N
R, E, RHO, L, T = 205e-6, 7.2e10, 2200.0, 0.6, 98.1
A, I = np.pi * R**2, np.pi * R**4 / 4
G_SHEAR = E / (2 * 1.17)
J = np.pi * R**4 / 2

ONE_FIBRE = textwrap.dedent(f"""
    name: one fibre
    gravity: 9.81
    materials:
      silica: {{youngs_modulus: {E}, poisson_ratio: 0.17, density: {RHO}, loss_angle: 1e-7}}
    losses:
      fibre: {{structural: true}}
    bodies:
      - {{id: 1, mass: 10, inertia: [0.1, 0.1, 0.1], position: [0, 0, -{L}]}}
    wires:
      - name: fibre
        from: {{body: "00", clamp: [0, 0, -1]}}
        to: {{body: 1, clamp: [0, 0, 1]}}
        material: silica
        radius: {R}
        length: {{loaded: {L}}}
        loss: {{bending: fibre, stretch: fibre, torsion: fibre}}
    """)


def uniform(ei=E * I, tension=T):
    return violin.uniform_beam(L, tension, RHO, A, E, (ei / E, ei / E), G_SHEAR, J, J, strain=tension / (E * A))


# -- the component modes of one wire ------------------------------------------------------------

def test_constraint_mass_and_rod_participations_are_the_closed_forms():
    """Rod and torsion rod: the static shapes are linear, so M_bb = (m/6) [[2, 1], [1, 2]] (m = ρ A l0 and
    ρ J_p l0), and the n-th mode sin(nπξ/l0) couples to the ends by g = m/(nπ) (1, (−1)^(n+1))."""
    beam = uniform()
    l0 = beam.segments[0].material_length
    mass = constraint_mass(beam)
    for idx, m in ((violin.AXIAL, RHO * A * l0), (violin.TWIST, RHO * J * l0)):
        assert mass[np.ix_(idx, idx)] == pytest.approx(m / 6 * np.array([[2, 1], [1, 2]]), rel=1e-8)
    rods = [mode for mode in component_modes(beam, 3) if mode.kind == "longitudinal"]
    assert [mode.number for mode in rods] == [1, 2, 3]
    for mode in rods:
        n, m = mode.number, RHO * A * l0
        assert mode.frequency == pytest.approx(n / (2 * l0) * np.sqrt(E / RHO), rel=1e-9)
        assert mode.modal_mass == pytest.approx(m / 2, rel=1e-12)
        expected = np.zeros(12)
        expected[violin.AXIAL] = m / (n * np.pi) * np.array([1, (-1) ** (n + 1)])
        assert mode.participation == pytest.approx(expected, rel=1e-7, abs=1e-9 * m)


def test_violin_participations_approach_the_string():
    """A tensioned beam's static shapes are the string's (1 − ξ/L, ξ/L) plus boundary layers of
    length a = √(EI/T): M_bb → (m/6)[[2, 1], [1, 2]] and g_n → m/(nπ) on the displacements, to O(a/L)."""
    beam = uniform()
    a = np.sqrt(E * I / T)
    m = beam.mass
    idx = [violin.TRANSVERSE_A[0], violin.TRANSVERSE_A[2]]
    assert constraint_mass(beam)[np.ix_(idx, idx)] == pytest.approx(m / 6 * np.array([[2, 1], [1, 2]]),
                                                                     rel=3 * a / L)
    for mode in component_modes(beam, 3, kinds=("violin",)):
        ends = mode.participation[violin.TRANSVERSE_A if mode.plane == 0 else violin.TRANSVERSE_B][[0, 2]]
        assert np.abs(ends) == pytest.approx(m / (mode.number * np.pi), rel=3 * a / L)
        assert ends[0] * ends[1] * (-1) ** (mode.number + 1) > 0   # even modes move the ends oppositely


def finite_element_craig_bampton(length, mu, ei, tension, elements):
    """Hermite-cubic beam elements (consistent mass, geometric stiffness of the tension), reduced by
    Craig–Bampton: M_bb = Ψᵀ M Ψ over the static constraint shapes Ψ, and each fixed-interface mode's
    frequency and coupling g = Ψᵀ M φ (φ normalised to unit modal mass)."""
    K, M = tensioned_beam_elements(length, mu, ei, tension, elements)
    n = K.shape[0]
    ends, inner = np.r_[0, 1, n - 2, n - 1], np.arange(2, n - 2)
    psi = np.zeros((n, 4))
    psi[ends, np.arange(4)] = 1.0
    psi[inner] = -np.linalg.solve(K[np.ix_(inner, inner)], K[np.ix_(inner, ends)])
    w2, phi = scipy.linalg.eigh(K[np.ix_(inner, inner)], M[np.ix_(inner, inner)])
    coupling = psi.T @ M[:, inner] @ phi
    return psi.T @ M @ psi, np.sqrt(w2) / (2 * np.pi), coupling


def test_component_modes_equal_a_finite_element_reduction_of_the_same_beam():
    """A stiffer beam (a/L = 0.05, as the dynamic-stiffness test against the same elements) so that 300
    elements resolve its boundary layers: M_bb, the frequencies and couplings of the first 3 modes agree
    to 1e-6 (in units scaled by the diagonal: metres and radians differ by 1e2 here)."""
    ei = (0.05 * L) ** 2 * T
    beam = violin.uniform_beam(L, T, RHO, A, E, (ei / E, ei / E), G_SHEAR, J, J)
    mu = beam.segments[0].mass_per_length
    mass_fe, freq_fe, coupling_fe = finite_element_craig_bampton(L, mu, ei, T, 300)
    idx = violin.TRANSVERSE_A
    mass = constraint_mass(beam)[np.ix_(idx, idx)]
    scale = np.sqrt(np.diag(mass_fe))
    assert np.max(np.abs(mass - mass_fe) / np.outer(scale, scale)) < 1e-6
    modes = [mode for mode in component_modes(beam, 3, kinds=("violin",)) if mode.plane == 0]
    for k, mode in enumerate(modes):
        assert mode.frequency == pytest.approx(freq_fe[k], rel=1e-6)
        g = mode.participation[idx] / np.sqrt(mode.modal_mass)   # per unit modal mass, as the FE's
        g_fe = coupling_fe[:, k] * np.sign(g @ coupling_fe[:, k])   # a mode's sign is arbitrary
        assert np.max(np.abs(g - g_fe) / scale) < 1e-6 * np.max(np.abs(g_fe) / scale)


def test_kept_modes_rebuild_the_dynamic_stiffness_below_the_first_omitted_one():
    """K(0) − ω² M_bb − ω⁴ Σ_{n ≤ N} g gᵀ/(m_n (ω_n² − ω²)) is the exact dynamic stiffness but for
    the modes not kept, whose share falls as N grows (~N⁻³ for a string)."""
    beam = uniform()
    w = 2 * np.pi * 300.0
    exact = violin.local_stiffness(beam, [w])[0].real - violin.local_stiffness(beam, [0.0])[0].real
    idx = np.ix_(violin.TRANSVERSE_A[::2], violin.TRANSVERSE_A[::2])   # the two end displacements
    errors = []
    for count in (1, 3, 9):
        rebuilt = -w**2 * constraint_mass(beam)
        for mode in component_modes(beam, count, kinds=("violin",)):
            wn = 2 * np.pi * mode.frequency
            rebuilt -= w**4 * np.outer(mode.participation, mode.participation) / (mode.modal_mass * (wn**2 - w**2))
        errors.append(np.max(np.abs(rebuilt - exact)[idx]) / np.max(np.abs(exact)[idx]))
    assert errors[0] < 0.05 and errors[1] < errors[0] / 10 and errors[2] < errors[1] / 10, errors


# -- the exact references: roots of the dynamic stiffness ----------------------------------------

class ExactModes:
    """The natural frequencies of a model with massive wires, from its exact dynamic stiffness, by the
    Wittrick–Williams count: the number of modes below f is the number of negative eigenvalues of the
    lossless A(f) over the solved coordinates plus the number of the wires' clamped modes below f."""

    def __init__(self, model, fmax):
        self.dyn = model.dynamics
        self.clamped = np.sort([m.frequency for wire in self.dyn.wires for m in violin.wire_modes(wire.beam, fmax)])

    def count(self, f):
        A = self.dyn.dynamic_matrix(np.array([f])).real[0]
        return int(np.sum(np.linalg.eigvalsh(A) < 0)) + int(np.sum(self.clamped < f))

    def assert_kth_root_near(self, k, f, tol):
        """The k-th (1-based) exact natural frequency lies within relative ``tol`` of f."""
        below, above = self.count(f * (1 - tol)), self.count(f * (1 + tol))
        assert below < k <= above, (k, f, below, above)


def eigenfrequencies(ss):
    """Hz, sorted: of the second-order matrices the A matrix is built from (the A matrix's own are checked
    against them)."""
    return np.sort(np.sqrt(np.abs(scipy.linalg.eigh(ss.K, ss.M, eigvals_only=True)))) / (2 * np.pi)


# -- one fibre between the ground and a heavy mass ----------------------------------------------

@pytest.fixture(scope="module")
def one_fibre():
    return sus_cli.loads_model(ONE_FIBRE)


def test_one_fibre_violin_states_have_the_closed_form_and_exact_frequencies(one_fibre):
    """--violin 3: the A matrix's violin frequencies are the string's with the bending correction
    (n/2L)√(T/μ)[1 + 2a/L + (1 + n²π²/2)(a/L)²] to 1e-4 (the formula's own accuracy; the 10 kg mass
    moves the lower clamp by a few 1e-6), the exact dynamic-stiffness roots to 1e-8, and their Q
    1/(φ E_bending/E) with E_bending/E = 2a/L (1 + n²π² a/(2L)) to 2 %."""
    ALL = ("violin", "longitudinal", "torsion")
    ss = one_fibre.state_space(violin=3, violin_kinds=ALL)
    lossless = one_fibre.state_space(violin=3, violin_kinds=ALL, damping="none")
    assert ss.states[:6] == ["x1~", "y1~", "z1~", "yaw1", "pitch1~", "roll1~"]   # (shifted by the support)
    assert [s.rstrip("~") for s in ss.states[6:12]] == [f"violin.fibre.{d}.{n}" for d in "yx" for n in (1, 2, 3)]
    # the A matrix's eigenvalues are ±iω of the second-order form: the wire modes to 1e-12; the body modes
    # to 1e-6 Hz (the rounding ε·|A| of either eigensolver is ~1e-6 rad/s once states reach 14 kHz:
    # 1e-5 to 1e-4 of the 6 mHz yaw mode)
    f = np.sort(np.abs(np.linalg.eigvals(lossless.A).imag))[::2] / (2 * np.pi)
    assert np.allclose(f[6:], eigenfrequencies(lossless)[6:], rtol=1e-12)
    assert np.allclose(f[:6], eigenfrequencies(lossless)[:6], rtol=0, atol=1e-6)
    lam = np.linalg.eigvals(ss.A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    q = np.abs(lam) / (-2 * lam.real)
    assert np.allclose(np.abs(lam[6:]) / (2 * np.pi), f[6:], rtol=1e-12)
    eq = one_fibre.equilibrium()
    tension = eq.tensions["fibre"]
    beam = one_fibre.dynamics.wires[0].beam
    mu, length, a = beam.mass / beam.length, beam.length, np.sqrt(E * I / tension)
    violins = f[6:12]                          # 6 body modes, then the violin modes (two planes each)
    exact = ExactModes(one_fibre, 1600.0)
    for k, (fk, qk) in enumerate(zip(violins, q[6:12])):
        n = k // 2 + 1
        closed = n / (2 * length) * np.sqrt(tension / mu) * (1 + 2 * a / length + (1 + n**2 * np.pi**2 / 2)
                                                              * (a / length) ** 2)
        assert fk == pytest.approx(closed, rel=1e-4)
        exact.assert_kth_root_near(7 + k, fk, 1e-8)
        assert qk == pytest.approx(1 / (1e-7 * 2 * a / length * (1 + n**2 * np.pi**2 * a / (2 * length))), rel=0.02)
    # the rod and torsion modes: (n/2 l0)√(E/ρ) and (n/2 l0)√((G J + T J_p/A)/(ρ J_p)), to 1e-4
    l0 = eq.unstretched["fibre"]
    rods = [r["frequency"] for r in ss.violin_modes if r["kind"] == "longitudinal"]
    twists = [r["frequency"] for r in ss.violin_modes if r["kind"] == "torsion"]
    for n in (1, 2, 3):
        assert np.min(np.abs(f / (n / (2 * l0) * np.sqrt(E / RHO)) - 1)) < 1e-4
        assert rods[n - 1] == pytest.approx(n / (2 * l0) * np.sqrt(E / RHO), rel=1e-9)
        kappa = G_SHEAR * J + tension * J / A
        assert np.min(np.abs(f / (n / (2 * l0) * np.sqrt(kappa / (RHO * J))) - 1)) < 1e-4
        assert twists[n - 1] == pytest.approx(n / (2 * l0) * np.sqrt(kappa / (RHO * J)), rel=1e-6)


def test_one_fibre_carries_its_mass_to_its_ends(one_fibre):
    """The wire's rigid-body mass reaches the body and the support through the constraint shapes: the
    body's z mass grows by m/3 of the fibre and its coupling to the support's z is m/6 (the rod's linear
    static shapes; the rod runs between the flexure points, m = ρ A l0), x likewise to O(a/L) with the
    mass between the clamps; the massless model's stiffness is untouched."""
    ss = one_fibre.state_space(violin=1, damping="none")
    massless = one_fibre.state_space(damping="none")
    m, a = one_fibre.dynamics.wires[0].beam.mass, np.sqrt(E * I / T)
    rod = RHO * A * one_fibre.equilibrium().unstretched["fibre"]
    assert np.array_equal(ss.K[:6, :6], massless.K)
    assert ss.M[2, 2] - massless.M[2, 2] == pytest.approx(rod / 3, rel=1e-7)
    assert ss.M[0, 0] - massless.M[0, 0] == pytest.approx(m / 3, rel=3 * a / L)
    wires = violin_states(one_fibre, 1)
    assert wires.mass[2, 6 + 2] == pytest.approx(rod / 6, rel=1e-7)      # z1 with z00
    assert wires.mass[0, 6 + 0] == pytest.approx(m / 6, rel=3 * a / L)    # x1 with x00


# -- the bundled quad ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def lossless_quad():
    return sus_cli.load_model("quad", without=("losses",))


@pytest.fixture(scope="module")
def exported(lossless_quad):
    return {n: lossless_quad.state_space(["x00"], ["x3"], violin=n, damping="none") for n in (1, 3)}


def test_quad_low_modes_change_by_the_wire_mass_only(lossless_quad, exported):
    """The 24 suspension modes: the exact dynamic-stiffness roots to 1e-8, and moved from the massless
    model's (``sus modes``) by the wires' mass only: the first-order change ½ vᵀ ΔA(f) v / (ω² vᵀ M v),
    ΔA the exact wires' increment, to 2 % of itself (+1e-8); at most 1.1e-4 (the 4.23 Hz mode)."""
    massless = lossless_quad.modes()
    dyn = lossless_quad.dynamics
    mats = dyn.mats
    solved = dyn.solved
    exact = ExactModes(lossless_quad, 20.0)
    changes = []
    for n, ss in exported.items():
        f = eigenfrequencies(ss)[:24]
        for k, (new, mode) in enumerate(zip(f, massless.modes)):
            exact.assert_kth_root_near(k + 1, new, 1e-8)
            v = mats.extend(mode.shape)[solved]
            w2 = (2 * np.pi * mode.frequency) ** 2
            static = mats.K[np.ix_(solved, solved)] - w2 * mats.M[np.ix_(solved, solved)]
            increment = v @ (dyn.dynamic_matrix(np.array([mode.frequency])).real[0] - static) @ v
            first_order = 0.5 * increment / (w2 * (v @ mats.M[np.ix_(solved, solved)] @ v))
            assert new / mode.frequency - 1 == pytest.approx(first_order, rel=0.02, abs=1e-8)
            changes.append(abs(new / mode.frequency - 1))
    assert 1e-4 < max(changes) < 1.2e-4


def test_quad_violin_modes_are_the_exact_dynamic_stiffness_roots(lossless_quad, exported):
    """Below the lowest wire mode not kept, every eigenfrequency of the exported model is the exact root
    of the same index to 2e-6 (N = 1: below 673 Hz, 52 modes, to 2e-7; N = 3: below 1.35 kHz, 92 modes;
    the largest error at the highest harmonic kept of the top wires, which move the blade tips), among
    them the fibres' violin modes at 496.6 Hz (their own table: 496.64 Hz), to 1e-9."""
    exact = ExactModes(lossless_quad, 1500.0)
    table = {r["wire"]: r for r in lossless_quad.wire_modes(1500.0)}
    for n, ss in exported.items():
        omitted = min(m["frequency"] for r in table.values() for m in r["modes"] if m["number"] == n + 1)
        f = eigenfrequencies(ss)
        kept = f[f < omitted * 0.99]
        clamped = sum(1 for r in table.values() for m in r["modes"] if m["frequency"] < omitted * 0.99)
        assert kept.size == 24 + clamped == (52 if n == 1 else 92)
        for k, fk in enumerate(kept[24:], start=25):
            exact.assert_kth_root_near(k, fk, 2e-7 if n == 1 else 2e-6)
            if abs(fk / 496.64 - 1) < 1e-4:
                exact.assert_kth_root_near(k, fk, 1e-9)
        fibre = [m["frequency"] for m in table["fibre.+x+y"]["modes"] if m["kind"] == "violin" and m["number"] == 1]
        near = kept[np.abs(kept / fibre[0] - 1) < 1e-4]
        assert near.size == 8 and fibre[0] == pytest.approx(496.64, abs=0.01)


def test_necked_fibres_and_massive_blade_tips():
    """pygwinc's quad (tapered fibres with 45 mm necks: three segments per fibre) and quad-full (blade tips
    with mass, 6 DOFs) with --violin 2: every kept mode above 1 mHz is the exact root to 1e-6 (quad-full:
    1e-5, at its tips' modes at 160–340 Hz, next to the top wires' violin modes)."""
    from pathlib import Path

    for source, tolerance in ((Path(__file__).parent / "data" / "gwinc_quad.yaml", 1e-6), ("quad-full", 1e-5)):
        model = sus_cli.load_model(source, without=("losses",))
        ss = model.state_space(["x00"], ["x3"], violin=2, damping="none")
        table = model.wire_modes(3000.0)
        omitted = min(m["frequency"] for r in table for m in r["modes"] if m["number"] == 3 or m["kind"] != "violin")
        f = eigenfrequencies(ss)
        exact = ExactModes(model, 3000.0)
        for k, fk in enumerate(f[f < 0.99 * omitted], start=1):
            if fk > 1e-3:    # (pygwinc's quad has a 2e-5 Hz mode: eig's rounding, ~10 %, with or without wires)
                exact.assert_kth_root_near(k, fk, tolerance)


def test_quad_support_to_optic_equals_the_exact_transfer_function(lossless_quad, exported):
    """x00 → x3 of the state space with the wires' modes against ``sus tf`` (with violin), lossless,
    ±1 % away from every body and wire mode: N = 3 within 1e-7 below 10 Hz, 1e-4 to 100 Hz, 2.5e-3 to
    300 Hz and 0.1 to 1 kHz (the modes not kept; N = 6 gives 4e-3 there); the massless state space is
    2× off near 1 kHz."""
    f = np.logspace(-1, 3, 240)
    exact = lossless_quad.transfer("x00", "x3", f)["x3", "x00"]
    peaks = np.r_[[m.frequency for w in lossless_quad.dynamics.wires for m in violin.wire_modes(w.beam, 1100.0)],
                  lossless_quad.modes().frequencies]
    away = np.all(np.abs(f[:, None] / peaks[None] - 1) > 0.01, axis=1)
    error = np.abs(exported[3].frequency_response(f)[:, 0, 0] / exact - 1)
    for top, tolerance in ((10, 1e-7), (100, 1e-4), (300, 2.5e-3), (1000, 0.1)):
        band = away & (f <= top)
        assert np.max(error[band]) < tolerance, (top, np.max(error[band]))
    massless = lossless_quad.state_space(["x00"], ["x3"], damping="none")
    assert np.max(np.abs(massless.frequency_response(f[away])[:, 0, 0] / exact[away] - 1)) > 0.5


def test_quad_reaction_forces_carry_the_wires_mass(lossless_quad):
    """The force on the support (F_x00) from a force on the optic and from the support's own motion, against
    ``sus tf`` with violin, ±1 % away from every mode below 100 Hz, to 2e-4: the wires' mass at the support
    (the top wires' upper ends) makes the reaction grow as s̈, the x00_ddot feed-through."""
    f = np.logspace(0, 2, 60)
    peaks = lossless_quad.modes().frequencies
    away = np.all(np.abs(f[:, None] / peaks[None] - 1) > 0.01, axis=1)
    w = 2 * np.pi * f
    for source in ("F_x3", "x00"):
        exact = lossless_quad.transfer(source, "F_x00", f)["F_x00", source]
        ss = lossless_quad.state_space([source], ["F_x00"], violin=3, damping="none")
        h = ss.frequency_response(f)[:, 0]
        if source == "x00":
            assert ss.inputs == ["x00", "x00_dot", "x00_ddot"] and ss.D[0, 2] < 0   # −M_pp: the wires' mass
            h = h[:, 0] + 1j * w * h[:, 1] - w**2 * h[:, 2]
        else:
            h = h[:, 0]
        assert np.max(np.abs(h / exact - 1)[away]) < 2e-4, source


def test_quad_violin_states_keep_their_q():
    """With losses (--damping modal) each A-matrix eigenvalue at a kept wire mode has the Q of the wire's
    mode in the dynamic-stiffness table (``sus modes --violin``) to 1e-3; the fibres' 5.6e8."""
    quad = sus_cli.load_model("quad")
    ss = quad.state_space(["x00"], ["x3"], violin=1, damping="modal")
    lam = np.linalg.eigvals(ss.A)
    lam = lam[lam.imag > 0]
    f, q = np.abs(lam) / (2 * np.pi), np.abs(lam) / (-2 * lam.real)
    table = {r["wire"]: r for r in quad.wire_modes(600.0)}
    checked = 0
    for row in table.values():
        for mode in row["modes"]:
            near = np.abs(f / mode["frequency"] - 1) < 1e-4
            assert near.any()
            assert np.all(np.abs(q[near] / mode["q"] - 1) < 1e-3), (row["wire"], q[near] / mode["q"])
            checked += 1
    assert checked == 28
    assert table["fibre.+x+y"]["modes"][0]["q"] == pytest.approx(5.6e8, rel=0.01)


# -- names, exports, API and CLI ------------------------------------------------------------------

def test_quad_states_are_named_readably(exported):
    ss = exported[3]
    assert ss.A.shape == (2 * (24 + 6 + 14 * 2 * 3),) * 2     # bodies, blade tips, 2 planes × 3 per wire
    names = [s.rstrip("~") for s in ss.states]   # (a trailing ~: the state is shifted by the support input)
    assert "violin.fibre.+x+y.x.3" in names and "violin.fibre.+x+y.y.1_dot" in names
    assert "ztop.+y" in names            # a blade tip carries top-wire mass: a coordinate now
    assert [r["state"] for r in ss.violin_modes] == [s.rstrip("~") for s in ss.coordinates[30:]]
    assert ss.outputs == ["x3"] and ss.inputs == ["x00"]
    every = sus_cli.load_model("quad").state_space(["F_x3"], ["x3"], violin=1,
                                                   violin_kinds=("violin", "longitudinal", "torsion"))
    assert "torsion.PUM.-x-y.1" in every.states and "longitudinal.UIM.+x+y.1" in every.states
    assert every.A.shape == (2 * (24 + 6 + 14 * 4),) * 2


def test_cli_exports_violin_states_in_every_format(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["export", "quad", "--violin", "1", "--in", "x00", "--in", "F_x2", "--out", "x3",
                                 "--out", "violin.fibre.+x+y.x.1", "-o", "q.mat", "-o", "q.npz", "-o", "q.json",
                                 "-o", "q.m"])
    assert result.exit_code == 0, result.output
    mat = scipy.io.loadmat(tmp_path / "q.mat")
    npz = np.load(tmp_path / "q.npz")
    data = json.loads((tmp_path / "q.json").read_text())
    assert int(mat["violin"][0, 0]) == int(npz["violin"]) == data["violin"] == 1
    names = [str(s[0][0]) for s in mat["violin_states"]]
    assert names == list(npz["violin_states"]) == data["violin_states"]
    assert names[0] == "violin.top.+y.y.1" and len(names) == 14 * 2
    assert np.allclose(mat["A"], npz["A"]) and np.allclose(npz["A"], np.array(data["A"]))
    assert data["OutputName"] == ["x3", "violin.fibre.+x+y.x.1"]
    assert np.allclose(np.ravel(mat["violin_frequencies"]), npz["violin_frequencies"])
    assert data["violin_q"][0] == pytest.approx(npz["violin_q"][0])
    script = (tmp_path / "q.m").read_text()
    assert "ViolinState = {'violin.top.+y.y.1';" in script and "ViolinQ = [" in script
    # without --violin the export holds no violin keys (unchanged files)
    result = runner.invoke(app, ["export", "toy", "-o", "t.npz"])
    assert result.exit_code == 0 and not any(k.startswith("violin") for k in np.load(tmp_path / "t.npz").files)


@pytest.mark.parametrize("args, needles", [
    (["--violin", "-1"], ("--violin", "got -1")),
    (["--violin", "1", "--violin-kinds", "violin,bounce"], ("--violin-kinds", "bounce")),
    (["--violin-kinds", "torsion"], ("--violin-kinds", "give N too")),
    (["--violin", "2", "--without", "violin"], ("no wire of this model has one", "--without violin")),
])
def test_cli_refuses_bad_violin_counts(args, needles, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["export", "quad", "-o", "q.npz"] + args)
    one_line_error(result, *needles)
    assert list(tmp_path.iterdir()) == []


def test_a_model_without_massive_wires_refuses_violin_states():
    toy = sus_cli.load_model("toy")
    with pytest.raises(sus_cli.errors.UsageError, match="toy: violin states need wires with mass"):
        toy.state_space(violin=1)
    with pytest.raises(sus_cli.errors.UsageError, match="whole number"):
        toy.state_space(violin=1.5)
