"""Paths of the SUMCON reader that no stored file takes, on small save files written here, against
closed forms: an inverted pendulum that is not overcompensated, and pendulums hanging on a body.

SUMCON's inverted-pendulum stiffness is the legs' *effective* horizontal stiffness (its interface
computes it from the stage's resonance as k = load (2π f)² / 3 per leg, ``mod$CalcIPStiff``), and
its centre-of-percussion level (dB) is the high-frequency saturation of the stage's
transmissibility, |H(∞)| = 10^(dB/20): with the kinetic coupling c v_top·v_ground, the top of mass
M obeys M ẍ + c ẍ_g + k (1 + i/Q)(x − x_g) = 0, so H = (k (1 + i/Q) + c ω²)/(k (1 + i/Q) − M ω²)
and c = ±10^(dB/20) M. Legs whose counterweights overcompensate (c < 0) give a notch at
ω² = k/|c|; without overcompensation (c > 0) there is none and H(∞) = −c/M.
"""

import numpy as np
import pytest

import sus_cli
from sus_cli.model import sumcon_save

MATERIAL = 'save$mat = {{"Steel", 7.8, 200, 0.3, 1., -4, "test"}}\n'


def _write(tmp_path, name, text):
    target = tmp_path / f"{name}.m"
    target.write_text(text)
    return target


def _ip_file(tmp_path, overcompensated: bool, cop_db=-40.0, load=100.0, k=30.0, q=50.0):
    """A ground and an inverted-pendulum top of mass = load on three legs of 0.5 m."""
    flag = "True" if overcompensated else "False"
    text = ('save$bdn = {{True, "g"}, {False, "T"}}\n'
            'save$bodypos = {{xg, yg, zg, pitchg, yawg, rollg}, {xT, 0.5 + yg, zT, pitchg, yawT, rollg}}\n'
            'save$initpos = {{0, 0, 0}, {0, 0.5, 0}}\n'
            f'save$mass = {{{{0, {{{{0, 0, 0}}, {{0, 0, 0}}, {{0, 0, 0}}}}}}, '
            f'{{{load!r}, {{{{20, 0, 0}}, {{0, 40, 0}}, {{0, 0, 20}}}}}}}}\n'
            + MATERIAL + 'save$wire = {}\n'
            f'save$IP = {{{{1, 2, {{{{0.6, 0}}, {{-0.3, -0.5196}}, {{-0.3, 0.5196}}}}, {{{k!r}, {k!r}, {k!r}, 10.}}, '
            f'{{{q!r}, {q!r}, {q!r}, 1000}}, "IP", 0.5, {cop_db!r}, {flag}, {load!r}, True}}}}\n')
    return _write(tmp_path, "ip_over" if overcompensated else "ip_under", text)


@pytest.mark.parametrize("overcompensated", [False, True])
def test_an_inverted_pendulums_transmissibility(tmp_path, overcompensated):
    load, k, q, cop_db = 100.0, 30.0, 50.0, -40.0
    model = sus_cli.load_model(_ip_file(tmp_path, overcompensated, cop_db, load, k, q))
    assert model.coordinates == ["xT", "zT", "yawT"]
    c = (-1 if overcompensated else 1) * 10 ** (cop_db / 20) * load
    stiffness = 3 * k * (1 + 1j / q)
    # the resonance: SUMCON's own k = load (2π f)² / 3 (the load's anti-spring is inside k)
    frequencies = np.sort(model.modes().frequencies)
    assert np.isclose(frequencies, np.sqrt(3 * k / load) / (2 * np.pi), rtol=1e-9).sum() == 2   # x and z
    f = np.array([0.01, 0.2, 0.5, 3.0, 40.0, 400.0])
    w = 2 * np.pi * f
    closed = (stiffness + c * w**2) / (stiffness - load * w**2)
    for axis in "xz":
        ours = model.transfer(f"{axis}g", f"{axis}T", f)[f"{axis}T", f"{axis}g"]
        assert np.allclose(ours, closed, rtol=1e-9, atol=0), axis
    # at high frequency the transmissibility saturates at the CoP level, −c/M: negative (no notch)
    # without overcompensation, positive beyond a notch at ω² = k/|c| with it
    far = model.transfer("xg", "xT", [1e4])["xT", "xg"][0]
    assert abs(far) == pytest.approx(10 ** (cop_db / 20), rel=1e-4)
    assert np.sign(far.real) == (1 if overcompensated else -1)
    grid = np.logspace(-1, 2, 2000)
    magnitude = np.abs(model.transfer("xg", "xT", grid)["xT", "xg"])
    notch = grid[np.argmin(magnitude)]
    if overcompensated:
        assert notch == pytest.approx(np.sqrt(3 * k / abs(c)) / (2 * np.pi), rel=5e-3)
        assert magnitude.min() < 0.1 * 10 ** (cop_db / 20)
    else:
        assert magnitude.min() > 0.9 * 10 ** (cop_db / 20)   # no notch: it falls monotonically to |H(∞)|


def _double_pendulum_file(tmp_path):
    """Ground → 1 m wire → A (20 kg) → 0.8 m wire → B (10 kg), each wire clamped at the bodies' centres of
    mass (clamp directions 0: no bending length), the lower one hanging on a body, not the ground."""
    wire = ('{{{b1}, {{0, 0, 0}}, {b2}, {{0, 0, 0}}, 1, {length!r}, 0.0004, 0, 0.0004, {tension!r}, {{0, 0, 0}}, '
            '{{0, 0, 0}}, "{name}", {kz!r}, 0.01}}')
    wires = ", ".join([wire.format(b1=3, b2=1, length=1.0, tension=30 * 9.81, name="g-A", kz=2e5),
                       wire.format(b1=1, b2=2, length=0.8, tension=10 * 9.81, name="A-B", kz=1e5)])
    text = ('save$bdn = {{False, "A"}, {False, "B"}, {True, "g"}}\n'
            'save$initpos = {{0, -1, 0}, {0, -1.8, 0}, {0, 0, 0}}\n'
            'save$mass = {{20, {{0.3, 0, 0}, {0, 0.3, 0}, {0, 0, 0.3}}}, {10, {{0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}}}, '
            '{0, {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}}}\n' + MATERIAL + f'save$wire = {{{wires}}}\n')
    return _write(tmp_path, "double", text)


def test_a_pendulum_hanging_on_a_body(tmp_path):
    """Two point-like masses in series (the lower wire's upper end on body A): the horizontal modes are
    those of the double pendulum, det(K − ω² M) = 0 with K = [[T1/l1 + T2/l2, −T2/l2], [−T2/l2, T2/l2]],
    T1 = (m_A + m_B) g, T2 = m_B g, l the loaded lengths; the vertical ones those of the two springs."""
    model = sus_cli.load_model(_double_pendulum_file(tmp_path))
    eq = model.equilibrium()
    at = model.compiled.index
    y_a, y_b = eq.x[at["yA"]], eq.x[at["yB"]]
    g = sumcon_save.GRAVITY
    l1, l2 = -y_a, y_a - y_b
    # SUMCON's unstretched length is L − 2λ, λ = √(E π d⁴/64 / T) with the file's T (Interface.m's
    # wirelist), and the wires stretch by their load: l = L − 2λ + T/k_stretch
    t1, t2 = 30 * g, 10 * g
    lam1, lam2 = (np.sqrt(200e9 * np.pi * 0.0004**4 / 64 / t) for t in (t1, t2))
    assert l1 == pytest.approx(1.0 - 2 * lam1 + t1 / 2e5, rel=1e-12)
    assert l2 == pytest.approx(0.8 - 2 * lam2 + t2 / 1e5, rel=1e-12)
    k = np.array([[t1 / l1 + t2 / l2, -t2 / l2], [-t2 / l2, t2 / l2]])
    mass = np.diag([20.0, 10.0])
    pendulum = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(mass, k)).real)) / (2 * np.pi)
    vertical = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(mass, np.array([[3e5, -1e5], [-1e5, 1e5]]))).real)) \
        / (2 * np.pi)
    ours = np.sort(model.modes().frequencies)
    for expected in list(pendulum) + list(vertical):
        # each pendulum mode twice (x and z), each vertical one once
        assert np.isclose(ours, expected, rtol=1e-9).sum() == (2 if expected in pendulum else 1), expected
    # the lower wire's tension is the lower body's weight: it hangs on A, not on the ground
    lower = next(w for w in model.compiled.wires if w.name == "A-B")
    assert lower.term.frame1.name == "A"
    assert eq.tensions["A-B"] == pytest.approx(t2, rel=1e-12) and eq.tensions["g-A"] == pytest.approx(t1, rel=1e-12)
