"""Heat links (SUMCON's save$HL): springs k (1 + iφ) between two points, in the dynamics only
(SUMCON's Kc) or in the potential, against closed forms and against the complex stiffness Kc
that the Type-A save file stores."""

from pathlib import Path

import numpy as np
import pytest

import sus_cli
from helpers import model
from sus_cli.analysis.noise import K_BOLTZMANN, thermal_noise
from sus_cli.analysis.response import Dynamics
from sus_cli.errors import ModelError
from sus_cli.model import sumcon_save

DATA = Path(__file__).parent / "data" / "sumcon"

SPRING = """
name: mass on a spring{extra_name}
bodies:
  - {{id: 1, mass: 2.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.1]}}
springs:
  - {{name: s, from: {{body: "00", at: [0, 0, -0.1]}}, to: {{body: 1}}, stiffness: [100, 100, 100, 1, 1, 1],
     preload: [0, 0, 2 * 9.81, 0, 0, 0]}}
{extra}
"""
LINK = """
heat_links:
  - {name: h, from: {body: "00", at: [0, 0.05, -0.1]}, to: {body: 1, at: [0, 0.05, 0]},
     stiffness: [3, 3, 3, 0, 0, 0], loss: {structural: 0.01}}
"""


def _pair(link=LINK):
    return model(SPRING.format(extra_name="", extra="")), model(SPRING.format(extra_name=" and a heat link",
                                                                               extra=link))


def _kc(mats):
    """SUMCON's complex stiffness Kc at 1 Hz: K, the real stiffness of the dynamics only, i φ of each part."""
    mats = mats.dynamic()
    kc = mats.K.astype(complex)
    for part in mats.parts:
        kc[np.ix_(part.idx, part.idx)] += 1j * part.phi(1.0) * part.local
    return kc


def test_a_heat_link_in_the_dynamics_only():
    """Nothing in the potential (equilibrium, K, modes) as in SUMCON; k (1 + iφ) Jᵀ J in Kc, with J the
    displacement of the body's point (0, a, 0): K_xx = k, K_x,yaw = −k a, K_yaw,yaw = k a², each × (1 + iφ)."""
    plain, linked = _pair()
    assert np.array_equal(plain.equilibrium().x, linked.equilibrium().x)
    assert np.array_equal(plain.equilibrium().matrices.K, linked.equilibrium().matrices.K)
    assert np.allclose(plain.modes().frequencies, linked.modes().frequencies, rtol=0, atol=0)
    mats = linked.equilibrium().matrices
    at = linked.coordinates.index
    added = _kc(mats) - plain.equilibrium().matrices.K
    k, phi, a = 3.0, 0.01, 0.05
    assert added[at("x1"), at("x1")] == pytest.approx(k * (1 + 1j * phi), rel=1e-12)
    assert added[at("z1"), at("z1")] == pytest.approx(k * (1 + 1j * phi), rel=1e-12)
    assert added[at("x1"), at("yaw1")] == pytest.approx(-k * a * (1 + 1j * phi), rel=1e-12)
    assert added[at("yaw1"), at("yaw1")] == pytest.approx(k * a**2 * (1 + 1j * phi), rel=1e-12)
    assert added[at("roll1"), at("roll1")] == pytest.approx(k * a**2 * (1 + 1j * phi), rel=1e-12)
    assert abs(added[at("pitch1"), at("pitch1")]) < 1e-15
    assert [p.tag for p in mats.parts if p.loss is not None] == ["heat link h/loss"]


LINK_AT_COM = LINK.replace("[0, 0.05, -0.1]", "[0, 0, -0.1]").replace("[0, 0.05, 0]", "[0, 0, 0]")


def test_heat_link_thermal_noise_is_its_loss():
    """S_z = 4 kT φk_h / (ω |k + k_h − mω² + iφk_h|²): the link's loss, on the spring's and the link's
    real stiffness (the link at the centre of mass: z alone)."""
    _, linked = _pair(LINK_AT_COM)
    dyn = Dynamics(linked)
    f = np.array([0.3, 1.1, 10.0])
    result = thermal_noise(dyn, dyn.output("z1"), f)
    w = 2 * np.pi * f
    closed = 4 * K_BOLTZMANN * 290 * 0.03 / (w * np.abs(100 + 3 - 2 * w**2 + 0.03j) ** 2)
    assert np.allclose(result.psd, closed, rtol=1e-9)
    assert list(result.contributions) == ["heat link h loss"]


def test_a_heat_link_in_the_potential_moves_the_modes():
    """stiffness_in: potential: a real spring with no force at the equilibrium: the equilibrium stays,
    K_zz = 100 + 3 N/m, so the vertical mode is √(103/2)/2π, and Kc = K + iφ k there."""
    plain, linked = _pair(LINK_AT_COM.replace("loss: {structural: 0.01}", "loss: {structural: 0.01}, "
                                                                            "stiffness_in: potential"))
    assert np.allclose(plain.equilibrium().x, linked.equilibrium().x, rtol=0, atol=1e-15)
    at = linked.coordinates.index
    mats = linked.equilibrium().matrices
    assert mats.K_dynamic is None
    assert mats.K[at("z1"), at("z1")] == pytest.approx(103.0, rel=1e-12)
    assert _kc(mats)[at("z1"), at("z1")] == pytest.approx(103 + 0.03j, rel=1e-12)
    frequencies = np.sort(linked.modes().frequencies)
    assert np.isclose(frequencies, np.sqrt(103 / 2) / (2 * np.pi), rtol=1e-12).sum() == 3   # x, y, z
    assert not np.isclose(np.sort(plain.modes().frequencies), np.sqrt(103 / 2) / (2 * np.pi), rtol=1e-6).any()


WIRE = """
name: a mass on a wire{extra_name}
bodies:
  - {{id: 1, mass: 2.0, inertia: [0.01, 0.01, 0.01], position: [0, 0, -0.5]}}
wires:
  - {{name: w, from: {{body: "00", at: [0, 0, 0]}}, to: {{body: 1, at: [0, 0, 0]}}, radius: 0.0005,
     youngs_modulus: 2e11, shear_modulus: 7.7e10, length: {{unstretched: 0.5}}}}
{extra}
"""


def test_a_mass_on_a_wire_with_a_heat_link_to_the_ground():
    """A point-like mass m on a wire clamped at its centre of mass, a heat link k (1 + iφ) from the ground
    to the same point along x: the force-to-x tf is 1/(k_pend + k (1 + iφ) − m ω²) with k_pend = m g / l
    (l the loaded length), and 1/tf grows by exactly k (1 + iφ) at every frequency (a rank-one change)."""
    link = ('heat_links:\n  - {name: h, from: {body: "00", at: [0.3, 0, -0.5]}, to: {body: 1}, '
            'stiffness: [5, 0, 0, 0, 0, 0], loss: {structural: 0.02}}')
    plain = model(WIRE.format(extra_name="", extra=""))
    linked = model(WIRE.format(extra_name=" and a heat link", extra=link))
    f = np.array([1e-3, 0.05, 0.3, 2.0, 30.0])
    w = 2 * np.pi * f
    tf_plain = plain.transfer("F_x1", "x1", f)["x1", "F_x1"]
    tf_linked = linked.transfer("F_x1", "x1", f)["x1", "F_x1"]
    assert np.allclose(1 / tf_linked - 1 / tf_plain, 5 * (1 + 0.02j), rtol=1e-9)
    length = -linked.equilibrium().x[linked.compiled.index["z1"]]   # the wire hangs from (0, 0, 0)
    closed = 1 / (2.0 * 9.81 / length + 5 * (1 + 0.02j) - 2.0 * w**2)
    assert np.allclose(tf_linked[:3], closed[:3], rtol=1e-6)   # the wire's own stretch/violin far above


def test_the_geometric_term_of_a_rest_separation():
    """A link from the ground at (0, 0, 0) to the point c = 0.05 m above the centre of mass (which hangs at
    z = −0.1): separation (0, 0, −0.05). With rest separation 0 its force k·(−0.05) along z, never seen by
    the equilibrium, adds the geometric term f_z ∂²z_p/∂pitch² = (−k 0.05)(−c) to K_pitch,pitch, besides
    Jᵀ k J = k c²; with the rest separation the equilibrium's, none."""
    k, c = 3.0, 0.05
    base = ('heat_links:\n  - {name: h, from: {body: "00", at: [0, 0, 0]}, to: {body: 1, at: [0, 0, 0.05]}, '
            'stiffness: [3, 3, 3, 0, 0, 0], loss: {structural: 0.01}')
    plain = model(SPRING.format(extra_name="", extra=""))
    k_plain = plain.equilibrium().matrices.K
    for rest, geometric in (("[0, 0, 0]", k * c * c), ("[0, 0, -0.05]", 0.0)):
        linked = model(SPRING.format(extra_name=f" and a heat link at rest {rest}",
                                     extra=base + f", rest_separation: {rest}}}"))
        at = linked.coordinates.index
        added = _kc(linked.equilibrium().matrices).real - k_plain
        assert added[at("pitch1"), at("pitch1")] == pytest.approx(k * c * c + geometric, rel=1e-12), rest
        assert added[at("roll1"), at("roll1")] == pytest.approx(k * c * c + geometric, rel=1e-12), rest
        assert added[at("x1"), at("pitch1")] == pytest.approx(k * c, rel=1e-12), rest
        assert added[at("z1"), at("z1")] == pytest.approx(k, rel=1e-12), rest


def test_the_type_a_heat_links_give_sumcons_kc():
    """ETMX_wHL200707: its four heat links (7 strands × 0.5 N/m, Q = 100) join the marionette's
    recoil mass MNR to the heat-link chains' last bodies HL3, HL23: between them the heat link is
    the only element, and sus's Kc there, real and imaginary, is SUMCON's stored matKvvc; K and
    the modes stay SUMCON's (test_sumcon_save). The real part of Kc, K plus the heat links' Hessian
    of ½ N Δᵀ k Δ (with its geometric term: Δ keeps the 0.19 m vertical separation), is SUMCON's
    everywhere (measured 1.5e-13 of its largest entry; 14 N/m apart without the heat links)."""
    path = DATA / "ETMX_wHL200707.m.gz"
    stored = sumcon_save.stored_results(sumcon_save.load(path))
    model_ = sus_cli.load_model(path)
    assert model_.coordinates == stored["allvars"]
    mats = model_.equilibrium().matrices
    keff, _ = mats.effective(_kc(mats))
    names = model_.coordinates
    chains = [i for i, n in enumerate(names) if n.endswith(("HL3", "HL23"))]
    mnr = [i for i, n in enumerate(names) if n.endswith("MNR")]
    ours, theirs = keff[np.ix_(chains, mnr)], stored["matKvvc"][np.ix_(chains, mnr)]
    assert np.abs(theirs.imag).max() == pytest.approx(0.07)          # 2 links × 7 × 0.5 N/m / Q
    assert np.abs(theirs.real).max() == pytest.approx(7.0)           # 2 links × 7 × 0.5 N/m
    assert np.abs(ours.imag - theirs.imag).max() < 1e-9 * np.abs(theirs.imag).max()    # measured 6e-11
    assert np.abs(ours.real - theirs.real).max() < 1e-9 * np.abs(theirs.real).max()    # measured 6e-11
    ref = stored["matKvvc"].real
    assert np.abs(keff.real - ref).max() < 1e-12 * np.abs(ref).max()
    k_only, _ = mats.effective()
    assert np.abs(k_only - ref).max() == pytest.approx(14.0, rel=1e-6)   # MNR's x, z: 4 links × 3.5 N/m
    # the geometric term: SUMCON's pitch of HL3 is N k Jᵀ J less 0.04 N m/rad (its force × the curvature)
    i = names.index("pitchHL3")
    assert keff[i, i].real - k_only[i, i] == pytest.approx(ref[i, i] - stored["matKvv"][i, i], rel=1e-9)
    assert -0.05 < ref[i, i] - stored["matKvv"][i, i] < 0
    # vertically the heat link adds to the wires' stretch loss, which is SUMCON's too
    for name in ("yHL3", "yHL23", "yMNR"):
        i = names.index(name)
        assert keff[i, i].imag == pytest.approx(stored["matKvvc"][i, i].imag, rel=1e-9), name
    # the other diagonals differ only by the wires' bending loss, which is sus's own: up to 0.078 N/m
    # on MNR's x and z (of 18537 N/m), 6e-5 N m/rad on the chains' pitch (of 1.38)
    diagonal = np.abs(np.diag(keff).imag - np.diag(stored["matKvvc"]).imag)
    assert diagonal[[names.index(n) for n in ("xMNR", "zMNR")]].max() == pytest.approx(0.0777, abs=1e-3)


def _edited(tmp_path, old, new):
    import gzip

    text = gzip.open(DATA / "ETMX_wHL200707.m.gz", "rt", encoding="utf-8").read()
    assert old in text
    target = tmp_path / "edited.m"
    target.write_text(text.replace(old, new, 1), encoding="utf-8")
    return target


def test_measured_stiffness_tables_are_refused_at_their_key(tmp_path):
    target = _edited(tmp_path, '{{"", "", "", "", "", ""}, ', '{{"kHLx", "", "", "", "", ""}, ')
    with pytest.raises(ModelError) as err:
        sumcon_save.model_dict(sumcon_save.load(target))
    text = str(err.value)
    assert "save$HL[[1]][[9]]" in text and "edited.m:" in text and "not supported" in text
    assert "\n" not in text


def test_rotational_heat_link_stiffness_is_refused(tmp_path):
    target = _edited(tmp_path, "{0, 0, 0, 0, 0, 0}, \n       {0, 0, 0, 0, 0, 0}",
                     "{0, 0, 0, 1., 0, 0}, \n       {0, 0, 0, 0, 0, 0}")
    with pytest.raises(ModelError) as err:
        sumcon_save.model_dict(sumcon_save.load(target))
    assert "save$HL[[1]][[8]]" in str(err.value) and "translational" in str(err.value)


def test_imported_yaml_keeps_the_heat_links(tmp_path):
    from typer.testing import CliRunner

    from sus_cli.cli import app

    target = tmp_path / "etmx.yaml"
    result = CliRunner().invoke(app, ["import", "sumcon", str(DATA / "ETMX_wHL200707.m.gz"), "-o", str(target)])
    assert result.exit_code == 0, result.output
    text = target.read_text()
    assert "heat_links:" in text and "# save$HL heat link HL1p: 7.0 strands" in text
    assert 'stiffness: [3.5, 3.5, 3.5, 0.0, 0.0, 0.0]' in text
    direct = sus_cli.load_model(DATA / "ETMX_wHL200707.m.gz").equilibrium()
    imported = sus_cli.load_model(target).equilibrium()
    ours = {p.tag: p.local for p in imported.matrices.parts if p.tag.startswith("heat link")}
    theirs = {p.tag: p.local for p in direct.matrices.parts if p.tag.startswith("heat link")}
    assert sorted(ours) == sorted(theirs) and len(ours) == 4
    for tag in ours:
        assert np.allclose(ours[tag], theirs[tag], rtol=1e-9, atol=1e-12)
    assert "stiffness_in: \"dynamics\"" in text and "rest_separation: [" in text
    assert np.allclose(imported.matrices.K_dynamic, direct.matrices.K_dynamic, rtol=1e-9, atol=1e-12)


def test_save_viscous_is_the_state_space_conversion():
    """save$viscous: SUMCON's MATLAB export damps with G + Im Kc · diag(1/(2π f_n)) (mod$SaveMATLAB),
    all f_n = 1 Hz here: sus's state space at --damping-frequency 1 has the same damping between
    the heat-link chains and MNR (only heat links act there), from SUMCON's stored matrices."""
    from sus_cli.analysis.statespace import build_state_space

    path = DATA / "ETMX_wHL200707.m.gz"
    save = sumcon_save.load(path)
    stored = sumcon_save.stored_results(save)
    viscous = np.array(save.value("save$viscous"), dtype=float)
    assert viscous.size == len(stored["allvars"]) and np.all(viscous == 1.0)
    note = sumcon_save.viscous_note(save)
    assert "--damping-frequency 1" in note and "\n" not in note
    theirs = stored["matGvv"] + stored["matKvvc"].imag @ np.diag(1 / (2 * np.pi * viscous))
    model_ = sus_cli.load_model(path)
    ss = build_state_space(model_, inputs=["x" + model_.compiled.support.id], outputs=["xTM"],
                           damping="viscous", damping_frequency=1.0)
    names = stored["allvars"]
    chains = [i for i, n in enumerate(names) if n.endswith(("HL3", "HL23"))]
    mnr = [i for i, n in enumerate(names) if n.endswith("MNR")]
    block = np.ix_(chains, mnr)
    assert np.abs(theirs[block]).max() == pytest.approx(0.07 / (2 * np.pi))
    assert np.abs(ss.G[block] - theirs[block]).max() < 1e-9 * np.abs(theirs[block]).max()
    # the eddy-current damper MDeddy (only it joins MD and F1): its G, as SUMCON exports it
    md = [i for i, n in enumerate(names) if n.endswith("MD")]
    f1 = [i for i, n in enumerate(names) if n.endswith("F1")]
    block = np.ix_(md, f1)
    assert np.abs(theirs[block]).max() > 0
    assert np.abs(ss.G[block] - theirs[block]).max() < 1e-9 * np.abs(theirs[block]).max()


def test_a_bad_save_viscous_is_a_located_error(tmp_path):
    target = _edited(tmp_path, "save$viscous = {1., ", "save$viscous = {0., ")
    with pytest.raises(ModelError) as err:
        sumcon_save.unsupported(sumcon_save.load(target))
    text = str(err.value)
    assert "edited.m:" in text and "save$viscous" in text and "positive frequencies" in text and "\n" not in text
    from typer.testing import CliRunner

    from sus_cli.cli import app

    result = CliRunner().invoke(app, ["import", "sumcon", str(target), "-o", str(tmp_path / "x.yaml")])
    assert result.exit_code == 1 and "save$viscous" in result.stderr and "Traceback" not in result.output
    assert not (tmp_path / "x.yaml").exists()


@pytest.mark.parametrize("link, where, what", [
    ('stiffness: [3, 3, 3, 0, 0, 0]}', "8:5", "missing required key 'loss'"),
    ('stiffness: [3, -3, 3, 0, 0, 0], loss: {structural: 0.01}}', "8:68", "positive semi-definite"),
    ('stiffness: [3, 3, 3, 0, 0, 0], loss: {structural: 0.01}, stiffness_in: potential, '
     'rest_separation: [0, 0, 0]}', "8:150", "rest_separation is for stiffness_in: dynamics"),
    ('stiffness: [3, 3, 3, 0, 0, 0], loss: {structural: 0.01}, stiffness_in: kc}', "8:125", "'dynamics' or 'potential'"),
    ('stiffness: [3, 3, 3, 0, 0, 0], loss: {structural: 0.01}, rest_separation: [0, 0]}', "8:125", "at least 3 items"),
])
def test_a_bad_heat_link_is_a_located_error(tmp_path, link, where, what):
    from typer.testing import CliRunner

    from sus_cli.cli import app

    target = tmp_path / "bad.yaml"
    target.write_text(SPRING.format(extra_name="", extra="heat_links:\n  - {name: h, from: {body: \"00\", at: "
                                    "[0, 0, -0.1]}, to: {body: 1}, " + link).lstrip("\n"))
    result = CliRunner().invoke(app, ["modes", str(target)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and f"bad.yaml:{where}: heat_links[0]" in lines[0] and what in lines[0]


def test_violin_states_keep_the_heat_links_stiffness():
    """`export --violin N` (the wires' modes as states) sees the heat link's real stiffness as the exported
    model without them does: the static force-to-x compliance is 1/(m g/l + k) either way (a wire with mass
    changes the inertia, not the static stiffness)."""
    from sus_cli.analysis.statespace import build_state_space

    link = ('heat_links:\n  - {name: h, from: {body: "00", at: [0.3, 0, -0.5]}, to: {body: 1}, '
            'stiffness: [5, 0, 0, 0, 0, 0], loss: {structural: 0.02}}')
    text = WIRE.format(extra_name=" and a heat link", extra=link).replace(
        "youngs_modulus: 2e11, shear_modulus: 7.7e10,", "material: steel,").replace(
        "bodies:", "materials: {steel: {youngs_modulus: 2e11, shear_modulus: 7.7e10, density: 7800}}\nbodies:", 1)
    linked = model(text)
    length = -linked.equilibrium().x[linked.compiled.index["z1"]]
    static = 1 / (2.0 * 9.81 / length + 5)
    for violin in (0, 1):
        ss = build_state_space(linked, inputs=["F_x1"], outputs=["x1"], damping="none", violin=violin)
        assert ss.frequency_response(np.array([1e-4]))[0, 0, 0].real == pytest.approx(static, rel=1e-6)
