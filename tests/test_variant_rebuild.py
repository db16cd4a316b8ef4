"""A variant compiled on its nominal model (``compile_model(base=)``: only the elements a changed
parameter reaches built again) holds, to the bit, the numbers of a full compilation, and leaves
the nominal model as it was."""

import re
from pathlib import Path

import numpy as np
import pytest

from sus_cli.api import read_model_source
from sus_cli.mechanics.equilibrium import solve_equilibrium
from sus_cli.model.compiler import compile_model
from sus_cli.model.validate import validate
from sus_cli.studies.variants import Variants, mode_set

DAMPED = Path(__file__).parent / "data" / "quad_damped.yaml"


def same(a, b, path="model", seen=None):
    """Assert that a and b hold the same numbers, recursively (objects by their attributes,
    arrays and floats exactly); object identity is not compared."""
    seen = set() if seen is None else seen
    if (id(a), id(b)) in seen:
        return
    seen.add((id(a), id(b)))
    assert type(a) is type(b), f"{path}: {type(a).__name__} != {type(b).__name__}"
    if isinstance(a, np.ndarray):
        assert a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True), path
    elif isinstance(a, dict):
        assert list(a) == list(b), f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            same(a[k], b[k], f"{path}[{k!r}]", seen)
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), f"{path}: length {len(a)} != {len(b)}"
        for k, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{k}]", seen)
    elif isinstance(a, float):
        assert a == b or (a != a and b != b), f"{path}: {a!r} != {b!r}"
        assert np.copysign(1.0, a) == np.copysign(1.0, b), f"{path}: sign of zero"
    elif isinstance(a, (int, str, bool, type(None), frozenset, set, bytes)) or callable(a):
        assert a == b or callable(a), f"{path}: {a!r} != {b!r}"
    elif hasattr(a, "__dict__") or hasattr(a, "__slots__"):
        names = sorted(set(getattr(a, "__dict__", {})) | set(getattr(type(a), "__slots__", ())))
        for name in names:
            if name == "build":   # what a later compilation may reuse, not the model's numbers
                continue
            same(getattr(a, name, None), getattr(b, name, None), f"{path}.{name}", seen)
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def compiled_pair(model, overrides, copy_overrides=None):
    _, _, source = read_model_source(model)
    schema = validate(source)
    nominal = compile_model(source, validated=schema)
    full = compile_model(source, overrides, validated=schema, copy_overrides=copy_overrides)
    rebuilt = compile_model(source, overrides, validated=schema, base=nominal, copy_overrides=copy_overrides)
    return nominal, full, rebuilt


def shared_terms(a, b) -> int:
    return len({id(t) for t in a.terms} & {id(t) for t in b.terms})


@pytest.mark.parametrize("model, overrides, copy_overrides, rebuilt_wires, rebuilt_bodies", [
    ("quad", {"m3": 39.7}, None, 0, 1),            # a body's mass and inertias: its weight and inertia only
    ("quad", {"r3": 2.1e-4}, None, 4, 0),          # the fibres' radius: the four fibres
    ("quad", {"m3": 39.7, "r2": 3.2e-4}, None, 4, 1),
    (str(DAMPED), {"m3": 39.65}, None, 0, 1),      # dampers shared too
    # per-copy values (a Monte Carlo study's tolerances): only those wire copies
    ("quad", {}, {"UIM.+x-y": {"d0": 0.0011}}, 1, 0),
    ("quad", {"m3": 39.7}, {"UIM.+x-y": {"d0": 0.0011}, "UIM.-x-y": {"d0": 0.0009}, "fibre.+x+y": {"r3": 2.1e-4}},
     3, 1),
])
def test_a_variant_on_its_nominal_model_has_the_numbers_of_a_full_compilation(model, overrides, copy_overrides,
                                                                             rebuilt_wires, rebuilt_bodies):
    nominal, full, rebuilt = compiled_pair(model, overrides, copy_overrides)
    same(full, rebuilt)
    assert shared_terms(full, nominal) == 0          # the full compilation builds everything anew
    new_wires = [w for w, n in zip(rebuilt.wires, nominal.wires) if w.term is not n.term]
    assert len(new_wires) == rebuilt_wires
    # every term but the weights of the bodies whose mass or inertia uses a changed parameter and
    # the rebuilt wires is the nominal model's own
    assert shared_terms(rebuilt, nominal) == len(nominal.terms) - rebuilt_bodies - rebuilt_wires
    assert sum(b is not n for b, n in zip(rebuilt.bodies, nominal.bodies)) == rebuilt_bodies
    solved_full, solved_rebuilt = solve_equilibrium(full), solve_equilibrium(rebuilt)
    np.testing.assert_array_equal(solved_full.x, solved_rebuilt.x)
    np.testing.assert_array_equal(solved_full.matrices.K, solved_rebuilt.matrices.K)


def test_a_parameter_of_the_layout_compiles_in_full():
    # d0 moves a wire's break-off and so the bodies' positions (the frames and coordinates)
    nominal, full, rebuilt = compiled_pair("quad", {"d0": 0.0011})
    same(full, rebuilt)
    assert shared_terms(rebuilt, nominal) == 0
    # blade stiffness kb2 follows m2: the blades (the layout) change, so m2 compiles in full too
    nominal, full, rebuilt = compiled_pair("quad", {"m2": 39.7})
    same(full, rebuilt)
    assert shared_terms(rebuilt, nominal) == 0
    # a blade copy's own value changes the layout; a shared d0 moves the bodies
    for overrides, copies in (({}, {"N.+y": {"dn": 0.0011}}), ({"d0": 0.0011}, {"UIM.+x-y": {"d0": 0.0012}})):
        nominal, full, rebuilt = compiled_pair("quad", overrides, copies)
        same(full, rebuilt)
        assert shared_terms(rebuilt, nominal) == 0


def test_a_per_copy_value_of_an_unknown_copy_is_refused_with_a_base_too():
    from sus_cli.errors import ModelError

    with pytest.raises(ModelError, match=re.escape("per-copy override of unknown element copy 'UIM.+x+z'")):
        compiled_pair("quad", {}, {"UIM.+x+z": {"d0": 0.0011}})


def test_unchanged_parameters_share_every_element_and_body():
    nominal, full, rebuilt = compiled_pair("quad", {})
    same(nominal, rebuilt)
    assert shared_terms(rebuilt, nominal) == len(nominal.terms)
    assert all(b is n for b, n in zip(rebuilt.bodies, nominal.bodies))


def test_variants_leave_the_nominal_model_and_each_other_alone():
    variants = Variants("quad")
    before = compile_model(variants.source, validated=variants.schema)
    built = variants.model({"m3": 39.8}, as_built=True)   # changes copies of shared wires and blades
    designed = variants.model({"m3": 39.8})
    same(before, variants.nominal.compiled)
    assert built.compiled.wires[0].loaded_length is None and designed.compiled.wires[0].loaded_length is not None
    variants.incremental = False
    full = variants.model({"m3": 39.8}, as_built=True)
    same(full.compiled, built.compiled)
    # the same numbers; the solves differ in their path only (the incremental variant shares the
    # nominal's terms, so its first step is by difference): the same modes to the solver's tolerance
    np.testing.assert_allclose(mode_set(full).frequencies, mode_set(built).frequencies, rtol=1e-10, atol=0)


def test_modes_alone_build_no_loss_parts_and_asking_for_them_gives_the_same_q():
    variants = Variants("quad")
    variant = variants.model({"m3": 39.65})
    mode_set(variant)
    assert callable(variant.equilibrium().matrices.loss_parts)   # the frequencies did not need them
    from sus_cli.api import load_model
    reference = load_model("quad", overrides={"m3": 39.65}).modes()
    q = mode_set(variants.model({"m3": 39.65}), losses=True)
    modes = variant.modes()
    assert isinstance(variant.equilibrium().matrices.loss_parts, list)
    np.testing.assert_allclose([m.q for m in modes.modes], [m.q for m in reference.modes], rtol=1e-9)
    np.testing.assert_allclose(q.frequencies, reference.frequencies, rtol=1e-10)


def test_variants_share_the_index_arrays_of_the_potential_and_evaluate_as_a_fresh_one():
    from sus_cli.mechanics import potential as potential_module
    from sus_cli.mechanics.potential import Potential

    variants = Variants("quad")
    a, b = variants.model({"m3": 39.65}).compiled, variants.model({"r3": 2.1e-4}).compiled
    n = len(a.coordinates)
    pa, pb = Potential(a.terms, n, a.order), Potential(b.terms, n, b.order)
    assert pa.table is pb.table and pa.flat_hess is pb.flat_hess   # one structure, one layout
    x = variants.nominal_equilibrium.x
    shared = pb.evaluate(x)
    potential_module._LAYOUTS.clear()
    fresh_potential = Potential(b.terms, n, b.order)
    assert fresh_potential.table is not pb.table
    fresh = fresh_potential.evaluate(x)
    assert shared.energy == fresh.energy
    np.testing.assert_array_equal(shared.grad, fresh.grad)
    np.testing.assert_array_equal(shared.hess, fresh.hess)
    # another structure (a full compilation: its own frames; fewer terms) gets its own layout
    full = compile_model(variants.source, {"m3": 39.65}, validated=variants.schema)
    assert Potential(full.terms, n, full.order).table is not fresh_potential.table
    fewer = Potential(b.terms[:-1], n, b.order)
    assert fewer.flat_hess is not fresh_potential.flat_hess
    np.testing.assert_array_equal(fewer.evaluate(x).hess + Potential(b.terms[-1:], n, b.order).evaluate(x).hess,
                                  fresh.hess)


def test_a_sumcon_model_with_heat_links_and_dampers():
    # KAGRA's ETMX (SUMCON, imported): heat links in the dynamics, many bodies
    model = str(Path(__file__).parent / "data" / "sumcon" / "ETMX_wHL200707.m.gz")
    _, _, source = read_model_source(model)
    mass = validate(source).parameters["m_TM"]
    nominal, full, rebuilt = compiled_pair(model, {"m_TM": float(mass) * 1.01})
    same(full, rebuilt)
    assert any(type(t).__name__ == "HeatLink" for t in rebuilt.terms)
    # the test mass's weight is built again (its mass is m_TM), every other term is shared
    assert shared_terms(rebuilt, nominal) == len(nominal.terms) - 1
