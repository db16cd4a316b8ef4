"""Read a SUMCON save file (``.m`` or ``.m.gz``) as T. Sekiguchi's SUMCON/visUtil writes it.

SUMCON ("Suspension Model Usage Notes") keeps a model as Mathematica definitions named
``save$…`` (the inputs) next to its results (``subminvars``, ``matKvv``, ``eigenf``, …). This
module reads the inputs into the plain structure that :func:`sus_cli.model.sumcon.convert`
turns into sus's model data (the same mapping as for the JSON extraction of one such file,
so there is one design for both), and reads the stored results for ``sus import sumcon --check``.

Layout of each list, from SUMCON's own interface (``Interface.m``: ``mod$SetList``,
``mod$SetVars``, the edit dialogs), 1-based as in Mathematica:

* ``save$bdn``: {is_ground, name} per body; ``save$mass``: {m, 3×3 inertia} (kg, kg m²);
  ``save$initpos``: {x, y, z} of each body's centre of mass (m), the equilibrium's start;
  ``save$bodypos``: the six coordinates of each body (symbols; an IP's top has expressions);
  ``save$shape``: {shape name, 5 sizes} (drawing only); ``save$mat``: {name, density g/cm³,
  E GPa, Poisson ratio, loss mantissa, loss exponent, source}.
* ``save$wire``: {body1, p1, body2, p2, material, L, diameter, neck length, neck diameter,
  tension T, clamp direction 1, clamp direction 2, name, k_stretch, k_torsion}; the points and
  directions are in the frames of the bodies. ``save$wire2`` holds the wire *groups* the
  interface expands into ``save$wire``; the calculation uses ``save$wire`` only.
* ``save$vspr``: {wire, side (1 upper, 2 lower end), k, preload F, CoP on, CoP dB, working
  direction, name, Q}: a GAS filter at one end of a wire (older files have no ``save$vspr``).
* ``save$IP``: {base, top, 3 leg positions {x, z}, {k1, k2, k3, k_yaw}, {Q1, Q2, Q3, Q_yaw},
  name, leg length, CoP dB, overcompensated, load mass, CoP on}.
* ``calc$tnT``: the temperature (K) of SUMCON's last thermal-noise plot, a setting of its
  interface (20 K in some room-temperature files too): not the model's temperature, which is
  sus's default unless ``--temperature`` (or ``temperature:`` in the imported YAML) sets it.
* ``save$HL``: {body1, body2, p1, p2, span {x, depth y, z}, number of strands N, Q, 6×6
  stiffness of one strand, 6×6 names of measured stiffness tables, name}: heat links, which
  SUMCON adds to its complex stiffness ``Kc`` only (``mod$NewHeatLinks``, ``mod$LoadkHL``): sus's
  ``heat_links`` with ``stiffness_in: dynamics``. ``save$damp``: {name, body1, body2, p1,
  p2, 6×6 damping}: magnet and eddy-current dampers (SUMCON's matrix ``G``).
  ``save$viscous``: one conversion frequency (Hz) per coordinate for its MATLAB state-space
  export (:func:`viscous_note`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ModelError
from .mathematica import Node, evaluate, read_save_file

GRAVITY = 9.81   # m/s², the value of SUMCON's unit package (mod/Units.m)

#: every save$ key SUMCON writes, and what sus does with it
SAVE_KEYS = {
    "save$FileName": "the file's name inside SUMCON's save folder (shown in the description)",
    "save$bdn": "bodies: ground flag and name",
    "save$bodypos": "each body's six coordinate symbols",
    "save$mass": "mass and inertia tensor",
    "save$shape": "shape for SUMCON's drawings (not used for physics)",
    "save$initpos": "initial position of each body (start of the equilibrium search)",
    "save$mat": "materials: Young's modulus, Poisson ratio, loss angle",
    "save$wire": "wires, one per entry",
    "save$wire2": "wire groups of SUMCON's interface (expanded into save$wire)",
    "save$vspr": "vertical springs / GAS filters",
    "save$IP": "inverted pendulums",
    "save$HL": "heat links",
    "save$damp": "magnet and eddy-current dampers",
    "save$viscous": "conversion frequencies (structural to viscous damping) of the state-space export",
}


@dataclass
class SaveFile:
    """A parsed save file: its definitions (name → Node) and where it came from."""

    path: str
    nodes: dict
    cache: dict = field(default_factory=dict)

    def has(self, key: str) -> bool:
        return key in self.nodes

    def node(self, key: str) -> Node:
        if key not in self.nodes:
            raise ModelError(f"the save file has no {key}", file=self.path, key=key)
        return self.nodes[key]

    def value(self, key: str, default=None, symbols=None):
        """The evaluated definition (numbers, strings, lists), ``default`` when absent."""
        if key not in self.nodes:
            if default is not None:
                return default
            self.node(key)
        if symbols is None and key in self.cache:
            return self.cache[key]
        out = evaluate(self.nodes[key], symbols, file=self.path)
        if symbols is None:
            self.cache[key] = out
        return out

    def error(self, key: str, index: tuple, message: str) -> ModelError:
        """An error at entry ``index`` (0-based path into the list) of definition ``key``."""
        node = self.nodes.get(key)
        path = key
        for i in index:
            path += f"[[{i + 1}]]"
            if node is not None and node.kind == "list" and 0 <= i < len(node.args):
                node = node.args[i]
        return ModelError(message, file=self.path, line=getattr(node, "line", None),
                          column=getattr(node, "column", None), key=path)


def is_save_file(path) -> bool:
    name = Path(path).name
    return name.endswith(".m") or name.endswith(".m.gz")


_CACHE: dict = {}   # (path, size, mtime) -> SaveFile: a save file is parsed once per process
_CACHE_SIZE = 4


def load(path) -> SaveFile:
    """The parsed save file, its keys checked (an unknown ``save$`` key is an error at its line)."""
    try:
        st = Path(path).stat()
        key = (str(Path(path).resolve()), st.st_size, st.st_mtime_ns)
    except OSError:
        key = None
    if key is not None and key in _CACHE:
        return _CACHE[key]
    save = _load(path)
    if key is not None:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = save
    return save


def _load(path) -> SaveFile:
    nodes, _ = read_save_file(Path(path))
    save = SaveFile(str(path), nodes)
    for key, node in nodes.items():
        base = key.split("::")[0]
        if base.startswith("save$") and base not in SAVE_KEYS and not base.endswith("$comments"):
            line, column = getattr(nodes, "where", {}).get(key, (node.line, node.column))
            raise ModelError(f"unknown SUMCON key {base} (known: {', '.join(sorted(SAVE_KEYS))})",
                             file=save.path, line=line, column=column, key=base)
    for key in ("save$bdn", "save$mass", "save$initpos", "save$mat", "save$wire"):
        save.node(key)
    return save


# ---- shape checks: each says which entry is wrong ---------------------------------------------

def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _vector(save, key, index, v, n=3):
    if not (isinstance(v, list) and len(v) == n and all(_is_number(x) for x in v)):
        raise save.error(key, index, f"expected a list of {n} numbers, found {_short(v)}")
    return [float(x) for x in v]


def _number(save, key, index, v):
    if not _is_number(v):
        raise save.error(key, index, f"expected a number, found {_short(v)}")
    return float(v)


def _entries(save, key, width, default=None):
    """The list ``key`` with each entry checked to have at least ``width`` items."""
    value = save.value(key, default)
    if not isinstance(value, list):
        raise save.error(key, (), f"expected a list, found {_short(value)}")
    for i, entry in enumerate(value):
        if not isinstance(entry, list) or len(entry) < width:
            raise save.error(key, (i,), f"expected a list of {width} items, found {_short(entry)}")
    return value


def _body_index(save, key, index, v, bodies):
    if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= len(bodies):
        raise save.error(key, index, f"body index {_short(v)} out of range 1..{len(bodies)}")
    return bodies[v - 1]["name"]


def _short(v) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


# ---- the model ----------------------------------------------------------------------------------

def unsupported(save: SaveFile) -> list[str]:
    """Elements of the file that sus does not rebuild (each a short description)."""
    out = []
    if save.has("save$viscous"):
        out.append(viscous_note(save))
    return out


def viscous_note(save: SaveFile) -> str:
    """What ``save$viscous`` is, and the sus export that does the same.

    It holds one frequency f_n (Hz) per coordinate for SUMCON's MATLAB state-space export
    (``mod$SaveMATLAB``), which turns the structural damping Im Kc into the viscous damping
    Im Kc / (2π f_n): a setting of that export, not of the model. With one f for every
    coordinate, sus's ``export --damping viscous --damping-frequency f`` is the same conversion.
    """
    values = save.value("save$viscous")
    if not (isinstance(values, list) and values and all(_is_number(v) and v > 0 for v in values)):
        raise save.error("save$viscous", (), f"expected a list of positive frequencies (Hz), found {_short(values)}")
    freqs = sorted({float(v) for v in values})
    if len(freqs) == 1:
        return (f"save$viscous: SUMCON's state-space export converts structural to viscous damping at {freqs[0]:g} Hz "
                f"(not part of the model): sus export --damping viscous --damping-frequency {freqs[0]:g} does the same")
    return (f"save$viscous: SUMCON's state-space export converts structural to viscous damping at per-coordinate "
            f"frequencies {freqs[0]:g}..{freqs[-1]:g} Hz (not part of the model); sus's export takes one "
            "(--damping-frequency)")


def model_dict(save: SaveFile, start: str = "stored") -> dict:
    """The structure :func:`sus_cli.model.sumcon.convert` takes, from the save file's inputs.

    ``start`` is where sus's equilibrium search starts: "stored" (SUMCON's stored
    equilibrium, when the file has one: a large model settles in a few Newton steps) or
    "initial" (the file's save$initpos, where SUMCON's own search started). Either way the
    equilibrium is sus's own; the stored one is only a first guess.
    """
    bdn = _entries(save, "save$bdn", 2)
    bodies = []
    for i, (ground, name) in enumerate(x[:2] for x in bdn):
        if not isinstance(ground, bool) or not isinstance(name, str):
            raise save.error("save$bdn", (i,), "expected {True|False, \"name\"}")
        bodies.append({"name": name, "is_ground": ground})
    if not any(b["is_ground"] for b in bodies):
        raise save.error("save$bdn", (), "no ground body (True) in save$bdn")
    mass = _entries(save, "save$mass", 2)
    initpos = save.value("save$initpos")
    for key, value in (("save$mass", mass), ("save$initpos", initpos)):
        if not isinstance(value, list) or len(value) != len(bodies):
            raise save.error(key, (), f"expected one entry per body ({len(bodies)}), found "
                             f"{len(value) if isinstance(value, list) else _short(value)}")
    for i, b in enumerate(bodies):
        b["mass"] = _number(save, "save$mass", (i, 0), mass[i][0])
        inertia = mass[i][1]
        if not (isinstance(inertia, list) and len(inertia) == 3):
            raise save.error("save$mass", (i, 1), "expected a 3×3 inertia tensor")
        b["inertia"] = [_vector(save, "save$mass", (i, 1, r), row) for r, row in enumerate(inertia)]
        b["init_position"] = _vector(save, "save$initpos", (i,), initpos[i])
    if start == "stored" and save.has("subminvars"):
        stored = stored_equilibrium(save)
        for b in bodies:
            b["start_position"] = [float(np.real(stored.get(f"{dof}{b['name']}", v)))
                                   for dof, v in zip("xyz", b["init_position"])]
    # further grounds (a heat link's anchor) are points of the first one, offset by their initial
    # positions: the same fixed points for K, M and the modes (SUMCON drives them as separate inputs)
    ground = next(b for b in bodies if b["is_ground"])
    for b in bodies:
        b["offset"] = [0.0, 0.0, 0.0]
        if b["is_ground"] and b is not ground:
            b["offset"] = [p - g for p, g in zip(b["init_position"], ground["init_position"])]
            b["ground_of"] = ground["name"]
    materials = []
    for i, m in enumerate(_entries(save, "save$mat", 6)):
        if not _number(save, "save$mat", (i, 2), m[2]) > 0:   # the bending length √(E I / T) needs E > 0
            raise save.error("save$mat", (i, 2), f"Young's modulus must be positive (got {_short(m[2])} GPa)")
        materials.append({"name": m[0], "E_GPa": _number(save, "save$mat", (i, 2), m[2]),
                          "loss_angle": _number(save, "save$mat", (i, 4), m[4]) * 10.0 ** _number(save, "save$mat", (i, 5), m[5])})
    wires = []
    for i, w in enumerate(_entries(save, "save$wire", 15)):
        k = "save$wire"
        mat = w[4]
        if isinstance(mat, bool) or not isinstance(mat, int) or not 1 <= mat <= len(materials):
            raise save.error(k, (i, 4), f"material index {_short(mat)} out of range 1..{len(materials)}")
        wires.append({
            "index": i + 1, "name": w[12] if isinstance(w[12], str) else f"wire{i + 1}",
            "body1": _body_index(save, k, (i, 0), w[0], bodies), "p1": _vector(save, k, (i, 1), w[1]),
            "body2": _body_index(save, k, (i, 2), w[2], bodies), "p2": _vector(save, k, (i, 3), w[3]),
            "E_GPa": materials[mat - 1]["E_GPa"], "material": materials[mat - 1]["name"],
            "loss_angle": materials[mat - 1]["loss_angle"],
            "length_L": _number(save, k, (i, 5), w[5]), "diameter": _number(save, k, (i, 6), w[6]),
            "neck_diameter": _number(save, k, (i, 8), w[8]), "tension_T": _number(save, k, (i, 9), w[9]),
            "clamp_dir1": _vector(save, k, (i, 10), w[10]), "clamp_dir2": _vector(save, k, (i, 11), w[11]),
            "k_stretch": _number(save, k, (i, 13), w[13]), "k_torsion": _number(save, k, (i, 14), w[14]),
        })
        if wires[-1]["tension_T"] <= 0 or wires[-1]["neck_diameter"] <= 0:
            raise save.error(k, (i, 9), "a wire needs a positive tension and neck diameter")
    gas = []
    for i, s in enumerate(_entries(save, "save$vspr", 9, default=[])):
        k = "save$vspr"
        wire = s[0]
        if isinstance(wire, bool) or not isinstance(wire, int) or not 1 <= wire <= len(wires):
            raise save.error(k, (i, 0), f"wire index {_short(wire)} out of range 1..{len(wires)}")
        if s[1] not in (1, 2):
            raise save.error(k, (i, 1), f"side must be 1 (upper end) or 2 (lower end), found {_short(s[1])}")
        direction = _vector(save, k, (i, 6), s[6])
        if direction not in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]):
            raise save.error(k, (i, 6), f"only working directions {{1, 0, 0}}, {{0, 1, 0}} or {{0, 0, 1}} are "
                                        f"supported, found {direction}")
        gas.append({"name": str(s[7]), "wire": wire, "side": s[1], "k": _number(save, k, (i, 2), s[2]),
                    "preload_F": _number(save, k, (i, 3), s[3]), "CoP_enabled": bool(s[4]),
                    "CoP_dB": _number(save, k, (i, 5), s[5]), "direction": _vector(save, k, (i, 6), s[6]),
                    "Q": _number(save, k, (i, 8), s[8])})
    dampers = []
    for i, d in enumerate(_entries(save, "save$damp", 6, default=[])):
        k = "save$damp"
        matrix = d[5]
        if not (isinstance(matrix, list) and len(matrix) == 6):
            raise save.error(k, (i, 5), "expected a 6×6 damping matrix")
        dampers.append({"name": str(d[0]), "body1": _body_index(save, k, (i, 1), d[1], bodies),
                        "body2": _body_index(save, k, (i, 2), d[2], bodies), "p1": _vector(save, k, (i, 3), d[3]),
                        "p2": _vector(save, k, (i, 4), d[4]),
                        "damping": [_vector(save, k, (i, 5, r), row, 6) for r, row in enumerate(matrix)]})
    heat_links = []
    for i, h in enumerate(_entries(save, "save$HL", 10, default=[])):
        k = "save$HL"
        strands = _number(save, k, (i, 5), h[5])
        quality = _number(save, k, (i, 6), h[6])
        matrix, tables = h[7], h[8]
        if not (isinstance(matrix, list) and len(matrix) == 6):
            raise save.error(k, (i, 7), "expected a 6×6 stiffness matrix")
        stiffness = [_vector(save, k, (i, 7, r), row, 6) for r, row in enumerate(matrix)]
        if any(isinstance(row, list) and any(v != "" for v in row) for row in (tables if isinstance(tables, list) else [])):
            raise save.error(k, (i, 8), "a heat link with measured stiffness tables (SUMCON's HeatLink/*.txt files, "
                                        "not in the save file) is not supported")
        if any(stiffness[r][c] for r in range(6) for c in range(6) if r >= 3 or c >= 3):
            raise save.error(k, (i, 7), "only translational heat-link stiffness is supported (no save file here "
                                        "tests the rotational one)")
        if strands <= 0 or quality <= 0:
            raise save.error(k, (i, 5), "a heat link needs a positive number of strands and Q")
        heat_links.append({"name": str(h[9]), "body1": _body_index(save, k, (i, 0), h[0], bodies),
                           "body2": _body_index(save, k, (i, 1), h[1], bodies), "p1": _vector(save, k, (i, 2), h[2]),
                           "p2": _vector(save, k, (i, 3), h[3]), "span": _vector(save, k, (i, 4), h[4]),
                           "strands": strands, "Q": quality, "stiffness": stiffness})
    ips = []
    for i, ip in enumerate(_entries(save, "save$IP", 11, default=[])):
        k = "save$IP"
        legs = ip[2]
        if not (isinstance(legs, list) and legs and all(isinstance(v, list) and len(v) == 2 for v in legs)):
            raise save.error(k, (i, 2), "expected leg positions {{x, z}, …}")
        stiff, quality = ip[3], ip[4]
        for j, (v, what) in enumerate(((stiff, "stiffnesses"), (quality, "Q factors"))):
            if not (isinstance(v, list) and len(v) in (len(legs), len(legs) + 1) and all(_is_number(x) for x in v)):
                raise save.error(k, (i, 3 + j), f"expected {len(legs) + 1} {what} (legs, then yaw)")
        leg_q = {float(x) for x in quality[:len(legs)]}
        if len(leg_q) != 1:
            raise save.error(k, (i, 4), "legs with different Q factors are not supported")
        ips.append({"name": str(ip[5]), "base": _body_index(save, k, (i, 0), ip[0], bodies),
                    "top": _body_index(save, k, (i, 1), ip[1], bodies),
                    "legs": [[_number(save, k, (i, 2, m, 0), v[0]), 0.0, _number(save, k, (i, 2, m, 1), v[1])]
                             for m, v in enumerate(legs)],
                    "k": [float(x) for x in stiff[:len(legs)]],
                    "k_yaw": float(stiff[len(legs)]) if len(stiff) > len(legs) else 0.0,   # version 1.0: none
                    "Q": leg_q.pop(), "Q_yaw": float(quality[len(legs)]) if len(quality) > len(legs) else 1000.0,
                    "length": _number(save, k, (i, 6), ip[6]), "CoP_dB": _number(save, k, (i, 7), ip[7]),
                    "overcompensated": bool(ip[8]), "load_mass": _number(save, k, (i, 9), ip[9]),
                    "CoP_enabled": bool(ip[10])})
    temperature = save.value("calc$tnT", 300) if save.has("calc$tnT") else None   # SUMCON's default: 300 K
    if temperature is not None and not (_is_number(temperature) and temperature > 0):
        raise save.error("calc$tnT", (), f"the thermal-noise temperature must be a positive number of kelvin, "
                                         f"found {_short(temperature)}")
    return {"bodies": bodies, "wires": wires, "gas_springs": gas, "dampers": dampers, "heat_links": heat_links,
            "g": GRAVITY,
            "noise_temperature": temperature,
            "inverted_pendulums": ips,
            "materials": materials,
            "source": {"file": str(save.value("save$FileName", Path(save.path).name))}}


def stored_results(save: SaveFile) -> dict:
    """SUMCON's stored results: coordinate names, equilibrium, reduced matrices, eigenfrequencies."""
    out = {}
    for key in ("allvars", "allparams", "allfloats"):
        if save.has(key):
            node = save.node(key)
            out[key] = [a.value for a in node.args] if node.kind == "list" else []
    if save.has("subminvars"):
        out["subminvars"] = stored_equilibrium(save)
    for key in ("matKvv", "matMvv", "matKpv", "matMpv", "matKvvc", "matGvv", "eigenf"):
        if save.has(key):
            out[key] = np.array(save.value(key), dtype=complex if key.endswith("c") else float)
    return out


def read_sumcon_save(path, start: str = "stored", angular_velocity: str = "exact") -> "Source":
    """A sus Source (model data without positions) from a SUMCON save file (``start``: see :func:`model_dict`;
    ``angular_velocity``: the bodies' kinetic energy, sus's exact one or SUMCON's approximation "sumcon")."""
    from .files import Source
    from .sumcon import convert
    from .sumcon_parameters import parameterise

    save = load(path)
    name = Path(path).name.removesuffix(".gz").removesuffix(".m")
    raw = model_dict(save, start)
    data = convert(raw, name)
    # the main numbers as named parameters, as the imported YAML has them: --set, sweeps and MC vary them
    data["parameters"] = {key: value for key, (value, _) in parameterise(raw, data).items()}
    data["angular_velocity"] = angular_velocity
    data["description"] = f"SUMCON save file {Path(path).name} (T. Sekiguchi's SUMCON/visUtil)"
    return Source(data=data, file=str(path), positions={})


def stored_equilibrium(save: SaveFile) -> dict:
    """SUMCON's stored equilibrium ``subminvars``: coordinate name → value (m, rad; ``h…``: GAS floats)."""
    out = {}
    node = save.node("subminvars")
    if node.kind != "list":
        raise save.error("subminvars", (), "expected a list of rules {name -> value, …}")
    for k, rule in enumerate(node.args):
        if rule.kind != "rule" or rule.args[0].kind != "sym":
            raise save.error("subminvars", (k,), "expected a rule name -> value")
        value = evaluate(rule.args[1], file=save.path)
        if not _is_number(value):
            raise save.error("subminvars", (k,), f"expected a number, found {_short(value)}")
        out[rule.args[0].value] = float(value)
    return out
