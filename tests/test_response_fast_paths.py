"""The frequency domain's fast paths of issue 14 against the plain ways they replace.

* φ of all parts in one array operation (losses.phi_of_terms from Loss.phi_terms) against each
  loss's own ``phi``: bit for bit, and a φ above 1 still refused with the part's own message;
* a small block's A(f) as one real product (assembly.stacked_operator) against the strided
  assembly it replaced and against the dense reference's full solve (the whole system, not block
  by block): the transfer functions to 1e-10 of their peaks (quad-full: 1e-9, for the reason
  given in tests/test_dynamics_paths.py: its ill-conditioned matrices move two sums of the same
  terms in different orders apart by ~5e-10 at its peaks, on the code before this work too);
* what is kept per linearisation (the mirror split's static part, the losses' terms): a second
  Dynamics of the same equilibrium, which reuses them, gives the first one's numbers exactly.
"""

import numpy as np
import pytest

import sus_cli
from sus_cli.analysis.noise import thermal_noise
from sus_cli.analysis.response import Dynamics
from sus_cli.mechanics.losses import LossContext, Structural, Sum, Surface, Thermoelastic, phi_of_terms
from sus_cli.mechanics.sections import Section

from test_dynamics_paths import F, physical_entries_agree, reference_transfer

SILICA = {"youngs_modulus": 72e9, "density": 2200.0, "specific_heat": 772.0, "thermal_conductivity": 1.38,
          "thermal_expansion": 3.9e-7, "dlnE_dT": 1.52e-4, "loss_angle": 4e-10, "surface_loss_depth": 1.5e-11}


def silica_context(part, section, tension=0.0):
    return LossContext(part=part, material=SILICA, material_name="silica", section=section, temperature=290.0,
                       tension=tension)


def test_the_terms_give_each_loss_bit_for_bit():
    """Constants, thermoelastic peaks (a round fibre under tension, a blade), surface losses and sums of
    them, nested: phi_of_terms over all at once equals each loss's phi exactly, on a grid that spans
    the peaks; a stretch part's thermoelastic term is 0."""
    f = np.logspace(-2, 5, 701)
    fibre = Section(kind="round", radius=2e-4)
    blade = Section(kind="blade", thickness=2e-3, width=0.05)
    peak = Thermoelastic(None, {"silica": SILICA})
    cases = [
        (Structural(1e-6), silica_context("bending", fibre)),
        (Structural(None), silica_context("bending", fibre)),
        (peak, silica_context("bending", fibre, tension=20.0)),
        (peak, silica_context("stretch", fibre, tension=20.0)),
        (peak, silica_context("elastic", blade)),
        (Surface(None), silica_context("torsion", fibre)),
        (Sum([Structural(None), peak, Surface(2e-11)]), silica_context("bending", fibre, tension=7.0)),
        (Sum([Sum([Structural(3e-7), peak]), Structural(1e-8)]), silica_context("elastic", blade)),
    ]
    values = phi_of_terms([loss.phi_terms(ctx) for loss, ctx in cases], f)
    for (loss, ctx), value in zip(cases, values):
        assert np.array_equal(value, loss.phi(f, ctx)), loss
    assert not np.any(values[3])
    assert np.ptp(values[2]) > 0.5 * np.max(values[2])   # the grid holds the peak, not a constant


@pytest.mark.parametrize("name", ["quad", "quad-full", "toy", "triple"])
def test_every_part_gets_its_own_phi(name):
    """Dynamics.phi (one array operation per grid for all the model's losses) equals each lossy part's
    own phi bit for bit, the wires' with mass included."""
    dyn = Dynamics(sus_cli.load_model(name))
    parts = [part for part in dyn.mats.parts if part.loss is not None]
    parts += [part for wire in dyn.wires for part in wire.parts.values()]
    assert parts
    for part in parts:
        assert np.array_equal(dyn.phi(part, F), part.phi(F)), part.tag


def test_a_loss_angle_above_one_is_refused_with_the_parts_message():
    """A part whose φ exceeds 1 somewhere on the grid: the one-array path hands it to the part's phi, whose
    ModelError (naming the element part and the frequency) is what a transfer function raises."""
    model = sus_cli.load_model("quad", without=("violin",))
    dyn = Dynamics(model)
    part = next(p for p in dyn.mats.parts if p.loss is not None and p.family == "bending")
    old = part.loss
    try:
        part.loss = Structural(2.0)
        with pytest.raises(sus_cli.ModelError) as expected:
            part.phi(F)
        fresh = Dynamics(model)
        with pytest.raises(sus_cli.ModelError) as raised:
            fresh.transfer([fresh.input("x00")], [fresh.output("x3")], F)
        assert str(raised.value) == str(expected.value) and "is above 1" in str(raised.value)
        assert "\n" not in str(raised.value)
    finally:
        part.loss = old


@pytest.mark.parametrize("name", ["quad", "quad-full"])
def test_the_stacked_product_equals_the_strided_assembly(name):
    """Every block's and mirror half's A(f) from the one real product equals the strided assembly (K − ω² M
    written in place, then the losses and iωG added) to 1e-15 of its largest entry at each frequency."""
    dyn = Dynamics(sus_cli.load_model(name, without=("violin",)))
    labels = dyn.blocks(F)
    checked = 0
    for label in np.unique(labels):
        sub = np.nonzero(labels == label)[0]
        blocks = [dyn._block(F, sub)] + [half for _, half in dyn.mirror_split(F, sub)]
        for block in blocks:
            fast = dyn._values(F, block)
            assert block.stacked is not False
            stacked, block.stacked = block.stacked, False
            try:
                strided = dyn._values(F, block)
            finally:
                block.stacked = stacked
            scale = np.max(np.abs(strided), axis=1, keepdims=True)
            assert np.max(np.abs(fast - strided) / scale) < 1e-15
            checked += 1
    assert checked == (5 if name == "quad" else 6)


@pytest.mark.parametrize("name, without, tolerance", [("quad", (), 1e-10), ("quad", ("violin",), 1e-10),
                                                      ("quad-full", ("violin",), 1e-9)])
def test_the_benchmarked_responses_equal_the_full_dense_solve(name, without, tolerance):
    """The benchmark's transfer functions (x00 → x3, pitch3) and the other directions' (yaw, y, z), through
    the blocks, mirror halves and the stacked product, against one dense solve of the reference's whole
    A(f) (all solved coordinates together, floats included: their Schur complement)."""
    dyn = Dynamics(sus_cli.load_model(name, without=without))
    inputs, outputs = ["x00", "yaw00", "y00", "z00"], ["x3", "pitch3", "yaw3", "y3", "z3", "roll3"]
    fast = dyn.transfer([dyn.input(i) for i in inputs], [dyn.output(o) for o in outputs], F)
    slow = reference_transfer(dyn, inputs, outputs, F)
    physical_entries_agree(fast, slow, tolerance)


def test_a_second_dynamics_reuses_the_static_parts_to_the_same_numbers():
    """The mirror split's static part and the losses' terms are kept per linearisation: a second Dynamics
    of the same equilibrium gives the first one's transfer function and noise budget exactly."""
    model = sus_cli.load_model("quad-full", without=("violin",))

    def run(f):
        dyn = Dynamics(model)
        tf = dyn.transfer([dyn.input("x00")], [dyn.output("x3")], f)
        noise = thermal_noise(dyn, dyn.output("x3"), f)
        return tf, noise.psd, noise.contributions

    first, second = run(F), run(F)
    assert np.array_equal(first[0], second[0]) and np.array_equal(first[1], second[1])
    assert first[2].keys() == second[2].keys()
    assert all(np.array_equal(first[2][k], second[2][k]) for k in first[2])


def test_two_grids_with_the_same_size_and_ends_are_not_confused():
    """One Dynamics asked on a log-spaced grid and then on a linear one with the same size and ends (and
    back): each answer equals a fresh Dynamics' on that grid (the per-grid cache was keyed by size and
    ends only, so the second grid got the first one's φ and loss groups)."""
    model = sus_cli.load_model("quad", without=("violin",))
    log, linear = np.logspace(0, 2, 50), np.linspace(1, 100, 50)
    dyn = Dynamics(model)

    def tf(d, f):
        return d.transfer([d.input("x00")], [d.output("x3")], f)

    first, second, third = tf(dyn, log), tf(dyn, linear), tf(dyn, log)
    assert np.array_equal(second, tf(Dynamics(model), linear))
    assert np.array_equal(first, third) and np.array_equal(first, tf(Dynamics(model), log))


def _part_entries_part_by_part(parts, solved_row, param_row):
    """The lossy parts' entries written out part by part and kind by kind (the straightforward
    loop that assembly.part_entries does in one array operation)."""
    kinds, rows, cols, values, owners = [], [], [], [], []
    for n, part in enumerate(parts):
        size = part.idx.size
        a, b = np.divmod(np.arange(size * size), size)
        value = part.local.ravel()
        nz = value != 0
        a, b, value = a[nz], b[nz], value[nz]
        for kind, r, c in ((0, solved_row[part.idx[a]], solved_row[part.idx[b]]),
                           (1, solved_row[part.idx[a]], param_row[part.idx[b]]),
                           (2, param_row[part.idx[a]], param_row[part.idx[b]])):
            for k in range(value.size):
                if r[k] >= 0 and c[k] >= 0:
                    kinds.append(kind), rows.append(r[k]), cols.append(c[k]), values.append(value[k]), owners.append(n)
    return np.array(kinds), np.array(rows), np.array(cols), np.array(values), np.array(owners)


@pytest.mark.parametrize("name", ["quad", "quad-full", "toy"])
def test_part_entries_equal_the_part_by_part_loop(name):
    """The lossy parts' entries in one array operation: the same entries, in the same order (the
    order the summed matrices' rounding depends on), as placing them part by part."""
    from sus_cli.analysis.assembly import part_entries

    mats = sus_cli.load_model(name).equilibrium().matrices
    n = mats.K.shape[0]
    rng = np.random.default_rng(3)
    solved = rng.random(n) < 0.7
    solved_row = np.where(solved, np.cumsum(solved) - 1, -1)
    param_row = np.where(~solved, np.cumsum(~solved) - 1, -1)
    entries = part_entries(mats, mats.parts, solved_row, param_row)
    expected = _part_entries_part_by_part(mats.parts, solved_row, param_row)
    for got, want in zip((entries.kind, entries.row, entries.col, entries.value, entries.part), expected):
        assert got.shape == want.shape and np.array_equal(got, want)
