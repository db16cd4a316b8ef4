"""The fast frequency-domain paths against a slow dense reference written here.

The reference builds A(f) = K − ω²M + iωG + i Σ_parts φ_p(f) B_p + Σ_wires Jᵀ L(ω) J over all solved
coordinates the plain way (a dense block per part, the full 12 × 12 L of each wire with mass), its
support coupling −A_qp s likewise, and solves the whole system densely at every frequency. Dynamics
assembles A from the parts' entries by sums over loss groups and sparse pair operators, solves the
independent blocks only (a large block banded, per frequency) and computes the noise budget's
energies from entries, and splits a block by the model's mirror symmetry into the even and odd
halves of the mirrored copies' sums and differences: every one of those methods is checked here, on
the quad (with and without the wires' mass), quad-full (symmetric, and one blade tip 0.1 mm higher:
no split), the toy and chains (symmetric, and one wire 1 mm off: one block, solved banded)."""

import sys
from pathlib import Path

import numpy as np
import pytest

import sus_cli
from sus_cli.analysis import assembly, response
from sus_cli.analysis.noise import K_BOLTZMANN, thermal_noise
from sus_cli.analysis.response import Dynamics
from sus_cli.analysis.violin import WireDynamics

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from chain import chain_model  # noqa: E402

F = np.logspace(0, np.log10(3000), 120)


def reference_matrices(dyn: Dynamics, f: np.ndarray):
    """(A_qq, A_qp) of the full system (F, ns, ns) and (F, ns, np), the plain dense way."""
    w = 2 * np.pi * f
    mats = dyn.mats
    order = np.r_[dyn.solved, dyn.param]
    full = (mats.K[np.ix_(order, order)][None] - (w**2)[:, None, None] * mats.M[np.ix_(order, order)][None]
            + 1j * w[:, None, None] * mats.G[np.ix_(order, order)][None])
    where = np.full(len(dyn.names), -1)
    where[order] = np.arange(order.size)
    for part in mats.parts:
        if part.loss is None:
            continue
        at = where[part.idx]
        keep = at >= 0
        full[np.ix_(np.arange(f.size), at[keep], at[keep])] += \
            1j * part.phi(f)[:, None, None] * part.local[np.ix_(keep, keep)][None]
    for wire, stiffness, derivatives in WireDynamics(dyn.wires).increments(f):
        L = stiffness + 1j * sum(wire.parts[p].phi(f)[:, None, None] * d for p, (d, _) in derivatives.items())
        at = where[wire.idx]
        keep = at >= 0
        j = wire.jacobian[:, keep]
        full[np.ix_(np.arange(f.size), at[keep], at[keep])] += np.einsum("ai,fab,bj->fij", j, L, j)
    ns = dyn.solved.size
    return full[:, :ns, :ns], full[:, :ns, ns:]


def reference_transfer(dyn, inputs, outputs, f, labels=None):
    """The responses by dense solves of the reference A: of the whole system, or block by block for
    ``labels`` (each block's rows of the right-hand side, as the old dense path solved them)."""
    A, A_qp = reference_matrices(dyn, f)
    rhs = np.stack([-(A_qp @ dyn.input(i).vector[dyn.param]) for i in inputs], axis=-1)
    if labels is None:
        x = np.linalg.solve(A, rhs)
    else:
        x = np.zeros(rhs.shape, dtype=complex)
        for label in np.unique(labels):
            sub = np.nonzero(labels == label)[0]
            x[:, sub] = np.linalg.solve(A[np.ix_(np.arange(f.size), sub, sub)], rhs[:, sub])
    return np.stack([np.einsum("a,fak->fk", dyn.output(o).vector[dyn.solved], x) for o in outputs], axis=1)


def physical_entries_agree(fast, slow, tolerance):
    """Each physical response within ``tolerance`` of its peak. Entries below 1e-9 of the largest
    response of all vanish by symmetry or nearly (rounding noise in the dense solve, dropped or
    rounding in the blocks) and need only stay below 1e-8 of it."""
    peak = np.max(np.abs(slow), axis=0)
    largest = np.max(peak)
    real = peak > 1e-9 * largest
    error = np.max(np.abs(fast - slow), axis=0)
    assert np.all(error[real] <= tolerance * peak[real]), np.max(error[real] / peak[real])
    assert np.all(np.max(np.abs(fast), axis=0) <= np.where(real, 2 * peak, 1e-8 * largest))


def normwise_agree(fast, slow, tolerance):
    """At each frequency and for each input, within ``tolerance`` of the largest coordinate's response.
    Inputs whose responses are all below 1e-9 of the largest of all (the chain's pitch00: its wires
    hang on the pitch axis) are rounding in both."""
    error = np.max(np.abs(fast - slow), axis=1)
    largest = np.max(np.abs(slow), axis=1)
    real = np.max(largest, axis=0) > 1e-9 * np.max(largest)
    assert np.all((error <= tolerance * largest)[:, real]), np.max((error / largest)[:, real])


def chain(stages, offset=0.0):
    return sus_cli.loads_model(chain_model(stages, offset))


def quad_full_tip_higher(height=1e-4):
    """quad-full with the top blade's −y tip ``height`` (m) higher than its mirror image: no mirror symmetry."""
    import copy

    from sus_cli.api import Model
    from sus_cli.model.compiler import compile_model
    from sus_cli.model.files import read_yaml, resolve_model_path

    source = read_yaml(resolve_model_path("quad-full"))
    data = copy.deepcopy(source.data)
    blade = next(b for b in data["blades"] if b["name"] == "top")
    blade["copies"] = {"-y": {"tip": [0, "-nn0", height]}}
    source.data = data
    return Model(compile_model(source))


# a model, the body whose coordinates are the outputs, whether it has symmetric blocks, and the
# tolerances of its transfer functions and noise. quad-full's are 1e-9 and 3e-8: its matrices are
# ill-conditioned (the blades' large stiffnesses nearly cancel: rebuilding its K with other rounding
# at 3e-16 of each entry's scale moves its eigenvalues by 3e-9, docs/performance.md), so two sums of
# the same terms in different orders (A equal to 1e-13, as tested) give responses 4e-10 apart at
# their peaks and a noise 1.5e-8 apart at 1 Hz
MODELS = {
    "quad": (lambda: sus_cli.load_model("quad"), "3", True, 1e-10, 1e-9),
    "quad massless": (lambda: sus_cli.load_model("quad", without=("violin",)), "3", True, 1e-10, 1e-9),
    "quad-full": (lambda: sus_cli.load_model("quad-full"), "3", True, 1e-9, 3e-8),
    "quad-full, one blade tip 0.1 mm higher": (quad_full_tip_higher, "3", False, 1e-9, 3e-8),
    "toy": (lambda: sus_cli.load_model("toy"), "TM", True, 1e-10, 1e-9),
    "chain 12": (lambda: chain(12), "12", True, 1e-10, 1e-9),
    "chain 12, one wire 1 mm off": (lambda: chain(12, 0.001), "12", False, 1e-8, 1e-9),
}


@pytest.fixture(scope="module", params=list(MODELS))
def dynamics(request):
    load, body, symmetric, tf_tolerance, noise_tolerance = MODELS[request.param]
    dyn = Dynamics(load())
    dyn.body, dyn.symmetric, dyn.tolerances = body, symmetric, (tf_tolerance, noise_tolerance)
    return dyn


def test_the_assembled_dynamic_matrix_equals_the_dense_reference(dynamics):
    """A(f) of every block, from entries and operators, equals the reference to 1e-13 of the scale of
    its row and column (√|A_aa A_bb|): the same sums in another order; what the blocks leave out is
    below 1e-9 of the row and column's scale without cancellation (√(S_aa S_bb), S = |K| + ω²|M|:
    A's own diagonal vanishes near a resonance — quad-full's pitch2 at 1.14 Hz — while a dropped
    coupling is rounding of the terms, the block detection's 1e4 ulps (2e-12) of their own
    magnitudes, which in quad-full are up to ~600x a row's diagonal: its blades' near-cancelling
    stiffnesses; the largest found is 7e-11)."""
    A, _ = reference_matrices(dynamics, F)
    diagonal = np.abs(np.diagonal(A, axis1=1, axis2=2))
    scale = np.sqrt(diagonal[:, :, None] * diagonal[:, None, :])
    mats, solved = dynamics.mats, dynamics.solved
    uncancelled = (np.abs(np.diag(mats.K))[solved][None]
                   + (2 * np.pi * F[:, None])**2 * np.abs(np.diag(mats.M))[solved][None])
    coupling_scale = np.sqrt(uncancelled[:, :, None] * uncancelled[:, None, :])
    labels = dynamics.blocks(F)
    for label in np.unique(labels):
        sub = np.nonzero(labels == label)[0]
        fast = dynamics.dynamic_matrix(F, sub)
        slow = A[np.ix_(np.arange(F.size), sub, sub)]
        assert np.max(np.abs(fast - slow) / scale[np.ix_(np.arange(F.size), sub, sub)]) < 1e-13
        # its even and odd halves under the mirror symmetry (if it splits): T A Tᵀ of the reference's block,
        # to the same relative rounding (scale |T| S |T|ᵀ), and nothing couples the halves beyond rounding
        halves = dynamics.mirror_split(F, sub)
        for basis, half in halves:
            m = basis.shape[0]
            values = np.zeros((F.size, m * m), dtype=complex)
            values[:, half.positions] = dynamics._values(F, half)
            block_scale = np.abs(basis) @ scale[np.ix_(np.arange(F.size), sub, sub)] @ np.abs(basis).T
            assert np.max(np.abs(values.reshape(F.size, m, m) - basis @ slow @ basis.T) / block_scale) < 1e-13
        if halves:
            (even, _), (odd, _) = halves
            cross_scale = np.abs(even) @ coupling_scale[np.ix_(np.arange(F.size), sub, sub)] @ np.abs(odd).T
            assert np.max(np.abs(even @ slow @ odd.T) / cross_scale) < 1e-9
        # and nothing of A couples this block to another beyond its rounding
        others = np.nonzero(labels != label)[0]
        if others.size:
            outside = A[np.ix_(np.arange(F.size), sub, others)]
            assert np.max(np.abs(outside) / coupling_scale[np.ix_(np.arange(F.size), sub, others)]) < 1e-9


def test_the_transfer_functions_equal_the_dense_solve(dynamics):
    """Blocks from entries (banded for a large block) and the support force from entries, against dense
    solves of the reference A block by block (the old dense path): 1e-10 of each response's peak (quad-full:
    1e-9, see MODELS), the outputs one body's six coordinates. The chain with a wire 1 mm off is one block of 72, solved
    banded: there cond(A) reaches 4e7 at 1 Hz, so two backward-stable solves agree to ~1e-9 of the
    largest coordinate's response, not entry by entry."""
    inputs = [dynamics.names[i] for i in dynamics.param]
    everything = [dynamics.names[i] for i in dynamics.solved]
    body = [everything.index(dof + dynamics.body) for dof in ("x", "y", "z", "yaw", "pitch", "roll")]
    fast = dynamics.transfer([dynamics.input(i) for i in inputs], [dynamics.output(o) for o in everything], F)
    slow = reference_transfer(dynamics, inputs, everything, F, dynamics.blocks(F))
    if dynamics.symmetric:
        physical_entries_agree(fast[:, body], slow[:, body], dynamics.tolerances[0])
    else:
        normwise_agree(fast, slow, dynamics.tolerances[0])


def test_the_noise_total_equals_the_dense_admittance(dynamics):
    """Σ of the budget's entries (energies from entries and pair operators) against
    −4 k_B T Im(oᵀ A⁻¹ o)/ω of the dense reference over the output's block, for models at one
    temperature."""
    temperatures = {p.temperature for p in dynamics.mats.parts if p.loss is not None}
    temperatures |= {d.temperature for d in dynamics.mats.dampers}
    if len(temperatures) != 1:
        pytest.skip("several temperatures: the admittance form does not hold")
    (temperature,) = temperatures
    A, _ = reference_matrices(dynamics, F)
    output = "x" + dynamics.body
    o = dynamics.output(output).vector[dynamics.solved]
    sub = dynamics.block_of(F, np.nonzero(o)[0])
    u = np.linalg.solve(A[np.ix_(np.arange(F.size), sub, sub)], np.broadcast_to(o[sub], (F.size, sub.size))[..., None])
    u, o = u[..., 0], o[sub]
    direct = -4 * K_BOLTZMANN * temperature * np.imag(u @ o) / (2 * np.pi * F)
    result = thermal_noise(dynamics, dynamics.output(output), F, group_by="element")
    assert np.max(np.abs(result.psd - direct) / direct) < dynamics.tolerances[1]


def test_the_mirror_split_only_where_the_symmetry_holds():
    """quad-full's two blocks of 30 split into halves of 17 and 13 under its y mirror (the chain's x, pitch
    and the mirrored blade tips' sums; yaw and their differences), the quad's y/z/roll block of 18 into
    7 + 11, blocks with no mirrored pair not at all; with one blade tip 0.1 mm higher (a real asymmetry,
    caught on K beyond 1e7 times its rounding) nothing splits. A solve that needs one half only (the
    symmetric x3) or both (a force on one blade tip) equals the dense solve of the block."""
    full = Dynamics(sus_cli.load_model("quad-full"))
    names = [full.names[i] for i in full.solved]
    labels = full.blocks(F)
    split = {}
    for label in np.unique(labels):
        sub = np.nonzero(labels == label)[0]
        halves = full.mirror_split(F, sub)
        split[names[sub[0]]] = sorted(basis.shape[0] for basis, _ in halves)
        for basis, _ in halves:   # orthonormal rows, each a sum or a difference of a mirrored pair, or one coordinate
            assert np.allclose(basis @ basis.T, np.eye(basis.shape[0]), rtol=0, atol=1e-15)
            assert set(np.round(np.abs(basis[basis != 0]), 12)) <= {1.0, np.round(np.sqrt(0.5), 12)}
    assert split == {"x0": [13, 17], "y0": [13, 17]}
    x_block = np.nonzero(labels == labels[names.index("x3")])[0]
    for target in ("x3", "xtop.+y"):
        rhs = np.zeros((F.size, x_block.size, 1), dtype=complex)
        rhs[:, list(x_block).index(names.index(target))] = 1.0
        expected = np.linalg.solve(full.dynamic_matrix(F, x_block), rhs)
        assert np.max(np.abs(full.solve_block(F, x_block, rhs) - expected)) < 1e-9 * np.max(np.abs(expected))

    quad = Dynamics(sus_cli.load_model("quad"))
    labels = quad.blocks(F)
    sizes = sorted(tuple(sorted(b.shape[0] for b, _ in quad.mirror_split(F, np.nonzero(labels == label)[0])))
                   for label in np.unique(labels))
    assert sizes == [(), (), (7, 11)]

    tilted = Dynamics(quad_full_tip_higher())
    labels = tilted.blocks(F)
    assert all(not tilted.mirror_split(F, np.nonzero(labels == label)[0]) for label in np.unique(labels))


def test_phi_is_shared_only_by_parts_with_the_same_loss_and_numbers():
    """Dynamics.phi evaluates φ once per distinct loss and context: every part (the static ones and the
    wires' with mass) still gets exactly its own part.phi(f), and the quad's 62 lossy parts take fewer
    evaluations (mirrored copies and stages of one material share them)."""
    dyn = Dynamics(sus_cli.load_model("quad"))
    parts = [part for part in dyn.mats.parts if part.loss is not None]
    parts += [part for wire in dyn.wires for part in wire.parts.values()]
    for part in parts:
        assert np.array_equal(dyn.phi(part, F), part.phi(F)), part.tag
    evaluated = {id(dyn.phi(part, F)) for part in parts}
    assert len(evaluated) < len({id(part) for part in parts})


def test_each_budget_entry_equals_its_dense_energy():
    """The massless quad: every contribution 4 k_B T φ uᴴ B u / ω from the parts' dense blocks (and the
    dampers' ω uᴴ G u) with the same u, to 1e-12 of the total."""
    dyn = Dynamics(sus_cli.load_model("quad", without=("violin",)))
    for output in ("x3", "yaw3", "z3"):
        o = dyn.output(output).vector[dyn.solved]
        sub = dyn.block_of(F, np.nonzero(o)[0])
        u = np.zeros((F.size, dyn.solved.size), dtype=complex)
        u[:, sub] = dyn.solve_block(F, sub, np.broadcast_to(o[sub], (F.size, sub.size))[..., None])[..., 0]
        where = np.full(len(dyn.names), -1)
        where[dyn.solved] = np.arange(dyn.solved.size)
        expected: dict = {}
        for part in dyn.mats.parts:
            if part.loss is None:
                continue
            at = where[part.idx]
            keep = at >= 0
            if not np.any(keep) or not np.any(np.isin(at[keep], sub)):
                continue
            block = u[:, at[keep]]
            energy = np.einsum("fa,ab,fb->f", block.conj(), part.local[np.ix_(keep, keep)], block).real
            label = f"{part.group} {part.family}"
            expected[label] = expected.get(label, 0.0) + \
                4 * K_BOLTZMANN * part.temperature * part.phi(F) * energy / (2 * np.pi * F)
        result = thermal_noise(dyn, dyn.output(output), F)
        lossy = {k for k in result.contributions if k in expected}
        assert lossy == set(expected)
        for label in lossy:
            assert np.max(np.abs(result.contributions[label] - expected[label]) / result.psd) < 1e-12, label


def test_a_large_block_is_solved_banded():
    """The asymmetric chain is one block of 72 coordinates: solved through the banded layout (whose band
    is narrow after the reverse Cuthill–McKee order), as the transfer-function test above checks."""
    dyn = Dynamics(chain(12, 0.001))
    labels = dyn.blocks(F)
    assert np.unique(labels).size == 1 and labels.size > assembly.DENSE_BLOCK
    sub = np.arange(labels.size)
    rhs = np.ones((F.size, sub.size, 1), dtype=complex)
    whole = dyn.solve_block(F, sub, rhs)
    layout = dyn._block(F, sub).layout
    assert layout and layout.lower + layout.upper + 1 < labels.size / 3
    old = response.CHUNK_BYTES
    try:   # built and solved a few frequencies at a time (bounded memory): the same numbers
        response.CHUNK_BYTES = 48 * dyn._block(F, sub).positions.size * 7
        assert np.max(np.abs(dyn.solve_block(F, sub, rhs) - whole)) <= 1e-13 * np.max(np.abs(whole))
    finally:
        response.CHUNK_BYTES = old


def test_dense_and_banded_solves_of_one_matrix_agree():
    """The chunked dense solve and the banded solve against numpy's solve, on a random banded system."""
    rng = np.random.default_rng(1)
    n, f = 90, 7
    i, j = np.indices((n, n))
    band = np.abs(i - j) <= 3
    A = (rng.normal(size=(f, n, n)) + 1j * rng.normal(size=(f, n, n))) * band + 8 * np.eye(n)
    order = rng.permutation(n)            # scrambled: the layout must find the band again
    A = A[:, order][:, :, order]
    positions = np.nonzero(A[0].ravel() != 0)[0]
    rhs = rng.normal(size=(f, n, 2)) + 0j
    expected = np.linalg.solve(A, rhs)
    values = A.reshape(f, -1)[:, positions]
    layout = assembly.banded_layout(positions, n)
    assert layout is not None and layout.lower + layout.upper + 1 <= 2 * 7 + 1
    assert np.max(np.abs(assembly.banded_solve(layout, values, rhs) - expected)) < 1e-12 * np.max(np.abs(expected))
    old = assembly.CHUNK_BYTES
    try:
        assembly.CHUNK_BYTES = 16 * n * n * 2   # two frequencies per chunk
        assert np.max(np.abs(assembly.dense_solve(values, positions, n, rhs) - expected)) < \
            1e-12 * np.max(np.abs(expected))
    finally:
        assembly.CHUNK_BYTES = old


def test_a_singular_large_block_is_a_one_line_error():
    """LAPACK's banded solver finding a zero pivot is the same SusError as the dense one's."""
    n, f = 80, 2
    positions = np.arange(n) * (n + 1)    # a diagonal matrix with one zero
    values = np.ones((f, n), dtype=complex)
    values[1, 5] = 0.0
    layout = assembly.banded_layout(positions, n)
    with pytest.raises(np.linalg.LinAlgError):
        assembly.banded_solve(layout, values, np.ones((f, n, 1), dtype=complex))


def test_a_negative_dissipation_is_refused_naming_its_entry():
    """The budget's check of all entries at once: a column below −1e-9 of its own largest (or below its
    rounding tolerance) is refused with that entry's name; one within it passes."""
    from sus_cli.analysis.noise import check_dissipation

    good = np.ones((5, 3))
    good[2, 1] = -0.5e-9   # within 1e-9 of its column's largest
    check_dissipation(good, ["a", "b", "c"], np.zeros((5, 3)))
    bad = good.copy()
    bad[3, 2] = -1e-6
    with pytest.raises(sus_cli.SusError, match="negative dissipation in c:"):
        check_dissipation(bad, ["a", "b", "c"], np.zeros((5, 3)))
    tolerated = np.zeros((5, 3))
    tolerated[3, 2] = 2e-6   # a wire mode's rounding, per frequency
    check_dissipation(bad, ["a", "b", "c"], tolerated)
