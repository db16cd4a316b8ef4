"""Invariances and symmetries that any correct model must respect."""

import copy

import numpy as np
import pytest

import sus_cli
from sus_cli.model.compiler import compile_model
from sus_cli.model.files import read_yaml
from sus_cli.api import Model
from sus_cli.model.files import resolve_model_path
from helpers import EXAMPLES, TUTORIAL, model


def translated(name: str, offset) -> Model:
    source = read_yaml(resolve_model_path(name))
    data = copy.deepcopy(source.data)
    data.setdefault("support", {})["position"] = list(offset)
    for body in data["bodies"]:
        body["position"] = [f"({p}) + ({o})" for p, o in zip(body["position"], offset)]
    source.data = data
    return Model(compile_model(source))


@pytest.mark.parametrize("name", ["quad", "toy", "triple", TUTORIAL])
def test_translating_the_whole_model_changes_no_frequency(name):
    base = np.array([m.frequency for m in sus_cli.load_model(name).modes()])
    moved = np.array([m.frequency for m in translated(name, (0.31, -0.17, 1.3)).modes()])
    assert np.allclose(moved, base, rtol=1e-9, atol=0)


def test_a_model_symmetric_under_x_y_exchange_has_matching_frequencies():
    m = model("""
    name: square
    parameters: {a: 0.04}
    bodies:
      - {id: 1, mass: 3.0, inertia: [0.02, 0.02, 0.03], position: [0, 0, -0.405]}
      - {id: 2, mass: 1.0, inertia: [0.005, 0.005, 0.008], position: [0, 0, -0.71]}
    wires:
      - {name: top, from: {body: "00", at: [a, a, 0]}, to: {body: 1, at: [a, a, 0.005]},
         youngs_modulus: 2e11, shear_modulus: 8e10, radius: 1e-4, length: {loaded: 0.4}, mirror: [x, y]}
      - {name: low, from: {body: 1, at: [a, a, -0.005]}, to: {body: 2, at: [a, a, 0.005]},
         youngs_modulus: 2e11, shear_modulus: 8e10, radius: 1e-4, length: {loaded: 0.295}, mirror: [x, y]}
    """)
    modes = m.modes()
    names = m.coordinates
    swap = {"x": "y", "y": "x", "pitch": "roll", "roll": "pitch", "z": "z", "yaw": "yaw"}

    def swapped(name):
        for dof in ("pitch", "roll", "yaw", "x", "y", "z"):
            if name.startswith(dof):
                return swap[dof] + name[len(dof):]

    perm = [names.index(swapped(n)) for n in names]
    for mode in modes:
        # the x<->y image of every mode shape is a mode with the same frequency
        image = mode.shape[perm]
        partner = max(modes.modes, key=lambda o: abs(o.shape @ image))
        assert partner.frequency == pytest.approx(mode.frequency, rel=1e-9)
    x_mode = max(modes.modes, key=lambda o: abs(o.shape[names.index("x2")]))
    y_mode = max(modes.modes, key=lambda o: abs(o.shape[names.index("y2")]))
    assert x_mode is not y_mode
    assert x_mode.frequency == pytest.approx(y_mode.frequency, rel=1e-9)


# Virgo (X, Y, Z) = LIGO (y, z, x); six-vectors: LIGO (x, y, z, yaw, pitch, roll),
# Virgo (x, y, z, pitch, yaw, roll)
TO_VIRGO = {"vec": lambda v: [v[1], v[2], v[0]], "six": lambda v: [v[1], v[2], v[0], v[4], v[3], v[5]],
            "axis": {"x": "z", "y": "x", "z": "y"}}
TO_LIGO = {"vec": lambda v: [v[2], v[0], v[1]], "six": lambda v: [v[2], v[0], v[1], v[4], v[3], v[5]],
           "axis": {"z": "x", "x": "y", "y": "z"}}


def convert(data: dict, frame: str, maps: dict) -> dict:
    """The same model written in the other frame (points, tensors, 6-vectors, DOFs, mirrors)."""
    data = copy.deepcopy(data)
    data["frame"] = frame
    vec, six, axis = maps["vec"], maps["six"], maps["axis"]

    def ends(item):
        for end in ("from", "to"):
            for key in ("at", "clamp"):
                if key in item.get(end, {}):
                    item[end][key] = vec(item[end][key])
            assert "angles" not in item.get(end, {})

    def mirror(item):
        if "mirror" in item:
            m = item["mirror"]
            item["mirror"] = [axis[a] for a in m] if isinstance(m, list) else axis[m]
        assert not item.get("copies")

    for body in data["bodies"]:
        body["position"] = vec(body["position"])
        body["inertia"] = vec(body["inertia"])
        body.pop("shape", None)
    if "position" in data.get("support", {}):
        data["support"]["position"] = vec(data["support"]["position"])
    for section in ("wires", "springs", "dampers", "actuators"):
        for item in data.get(section, []):
            ends(item)
            mirror(item)
            for key in ("stiffness", "damping"):
                if key in item:
                    item[key] = six(item[key])
            if isinstance(item.get("preload"), list):
                item["preload"] = six(item["preload"])
            if "direction" in item:
                item["direction"] = vec(item["direction"])
    for item in data.get("blades", []):
        item["tip"] = vec(item["tip"])
        mirror(item)
    for item in data.get("floats", []):
        item["free"] = [axis.get(d, d) for d in item["free"]]
        item["at"] = vec(item.get("at", [0, 0, 0]))
        mirror(item)
    data.pop("outputs", None)
    data.pop("inputs", None)
    return data


@pytest.mark.parametrize("name, frame, maps, vertical", [
    ("toy", "ligo", TO_LIGO, ("yIM", "zIM")),
    (TUTORIAL, "virgo", TO_VIRGO, ("zU", "yU")),
])
def test_frequencies_do_not_depend_on_the_frame_convention(name, frame, maps, vertical):
    """The KAGRA-style toy (Virgo frame) written in the LIGO frame, and the tutorial (LIGO)
    in the Virgo frame, have the same frequencies and the same vertical equilibrium."""
    original = sus_cli.load_model(name)
    source = read_yaml(resolve_model_path(name))
    source.data = convert(source.data, frame, maps)
    other = Model(compile_model(source))
    f1 = np.array([m.frequency for m in original.modes()])
    f2 = np.array([m.frequency for m in other.modes()])
    assert np.allclose(f2, f1, rtol=1e-9)
    a, b = vertical
    assert other.equilibrium().x[other.compiled.index[b]] == pytest.approx(
        original.equilibrium().x[original.compiled.index[a]], rel=1e-12)


def test_the_toy_is_vertical_in_y():
    toy = sus_cli.load_model("toy")
    eq = toy.equilibrium()
    i = toy.compiled.index
    assert eq.x[i["yTM"]] < eq.x[i["yIM"]] < 0          # hangs down along -Y
    assert eq.x[i["yGAS"]] == pytest.approx(-0.01 * 53.5 * 9.81 / 990, rel=1e-3)  # 1 % short preload


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_every_example_runs(path):
    m = sus_cli.load_model(path)
    assert all(mode.frequency > 0 for mode in m.modes())


@pytest.mark.parametrize("name, offset", [("quad", (0.1, 0.0, 0.0)), ("quad", (0.0, 0.0, 0.1)),
                                          ("triple", (0.03, -0.02, -0.05))])
def test_a_poor_starting_guess_finds_the_same_equilibrium(name, offset):
    """Bodies typed 5-10 cm off (the whole chain shifted, or too high: wires slack at the
    start): the equilibrium search lands on the same equilibrium and modes."""
    base = sus_cli.load_model(name)
    source = read_yaml(resolve_model_path(name))
    data = copy.deepcopy(source.data)
    for body in data["bodies"]:
        body["position"] = [f"({p}) + ({o})" for p, o in zip(body["position"], offset)]
    source.data = data
    moved = Model(compile_model(source))
    assert np.allclose(moved.modes().frequencies, base.modes().frequencies, rtol=1e-9)
    assert np.allclose(moved.equilibrium().x, base.equilibrium().x, atol=1e-9)
