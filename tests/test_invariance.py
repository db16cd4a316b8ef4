"""Invariances and symmetries that any correct model must respect."""

import copy

import numpy as np
import pytest

import sus_cli
from sus_cli.compiler import compile_model
from sus_cli.source import read_yaml
from sus_cli.api import Model, resolve_model_path
from conftest import model


def translated(name: str, offset) -> Model:
    source = read_yaml(resolve_model_path(name))
    data = copy.deepcopy(source.data)
    data.setdefault("support", {})["position"] = list(offset)
    for body in data["bodies"]:
        body["position"] = [f"({p}) + ({o})" for p, o in zip(body["position"], offset)]
    source.data = data
    return Model(compile_model(source))


@pytest.mark.parametrize("name", ["quad", "toy"])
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


def test_frequencies_do_not_depend_on_the_frame_convention():
    """The same toy written in the Virgo/KAGRA frame (X transverse, Y vertical, Z beam)."""
    ligo = sus_cli.load_model("toy")
    source = read_yaml(resolve_model_path("toy"))
    data = copy.deepcopy(source.data)
    data["frame"] = "virgo"

    def to_virgo(v):  # LIGO (x, y, z) -> Virgo (X, Y, Z) = (y, z, x)
        return [v[1], v[2], v[0]]

    def six(v):  # LIGO (x, y, z, yaw, pitch, roll) -> Virgo (x, y, z, pitch, yaw, roll)
        return [v[1], v[2], v[0], v[4], v[3], v[5]]

    for body in data["bodies"]:
        body["position"] = to_virgo(body["position"])
        body["inertia"] = to_virgo(body["inertia"])
    for section in ("wires", "springs", "dampers"):
        for item in data.get(section, []):
            for end in ("from", "to"):
                if "at" in item[end]:
                    item[end]["at"] = to_virgo(item[end]["at"])
    for item in data["springs"]:
        item["stiffness"] = six(item["stiffness"])
        item["preload"] = six(item["preload"])
    for item in data["dampers"]:
        item["damping"] = six(item["damping"])
    for item in data["blades"]:
        item["tip"] = to_virgo(item["tip"])
    axis = {"x": "z", "y": "x", "z": "y"}
    for section in ("wires", "springs", "dampers", "blades", "floats"):
        for item in data.get(section, []):
            if "mirror" in item:
                item["mirror"] = [axis[a] for a in item["mirror"]] if isinstance(item["mirror"], list) else axis[item["mirror"]]
    for item in data["floats"]:
        item["free"] = [{"x": "z", "y": "x", "z": "y"}.get(d, d) for d in item["free"]]
    source.data = data
    virgo = Model(compile_model(source))
    f_ligo = np.array([m.frequency for m in ligo.modes()])
    f_virgo = np.array([m.frequency for m in virgo.modes()])
    assert np.allclose(f_virgo, f_ligo, rtol=1e-9)
    # the vertical coordinate of the upper mass is y in the Virgo frame
    eq = virgo.equilibrium()
    assert eq.x[virgo.compiled.index["yU"]] == pytest.approx(ligo.equilibrium().x[ligo.compiled.index["zU"]], rel=1e-12)
    bounce = max(virgo.modes().modes, key=lambda o: abs(o.shape[virgo.coordinates.index("yL")]))
    assert bounce.frequency > 1.0
