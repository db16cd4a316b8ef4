"""Name the main numbers of an imported SUMCON model as parameters, so that studies can vary them.

A SUMCON save file holds numbers only. ``sus import sumcon -o`` writes them as ``parameters:``
named after SUMCON's own bodies, wires, GAS filters and inverted pendulums (``save$bdn``,
``save$wire``, ``save$vspr``, ``save$IP`` names; any character that cannot be in a name
becomes ``_``), and the elements refer to them, so ``sus sweep``, ``sus mc`` and ``--set``
address them (``--set m_TM=22``):

* ``m_<body>``, ``Ixx_<body>``, ``Iyy_<body>``, ``Izz_<body>``: mass (kg) and the diagonal of
  the inertia tensor (kg m², Virgo/KAGRA axes; off-diagonal terms stay numbers);
* ``L_<wire>``: SUMCON's wire length L (m; the unstretched length is L − 2λ, λ the bending
  length from the nominal tension, a number), ``k_<wire>``: its axial stiffness k_stretch (N/m);
* ``k_<GAS>``, ``F_<GAS>``: a GAS filter's stiffness (N/m) and preload (N); its centre of
  percussion c = 10^(dB/20) F/g follows F;
* ``k_<IP>_<leg>``, ``load_<IP>``: an inverted pendulum's effective leg stiffnesses (N/m) and
  load (kg); its centre of percussion ±10^(dB/20)·load follows the load.

Every expression evaluates to the very number the direct reading of the file gives, so the
imported model is the same model (tested).
"""

from __future__ import annotations

import re

import numpy as np


def _name(prefix: str, label: str, taken: dict) -> str:
    """A parameter name ``prefix_label`` (non-name characters → ``_``), unique among ``taken``."""
    base = f"{prefix}_{re.sub(r'[^0-9A-Za-z_]', '_', str(label))}"
    name, k = base, 2
    while name in taken:
        name, k = f"{base}_{k}", k + 1
    return name


def parameterise(raw: dict, data: dict) -> dict:
    """Replace the main numbers of ``data`` (from :func:`sus_cli.model.sumcon.convert` of ``raw``) by
    parameter names, in place; returns {name: (value, where it came from)} in the file's order."""
    params: dict = {}

    def add(prefix, label, value, origin) -> str:
        name = _name(prefix, label, params)
        params[name] = (float(value), origin)
        return name

    raw_bodies = [b for b in raw["bodies"] if not b["is_ground"]]
    by_name = {b["name"]: k for k, b in enumerate(raw["bodies"])}
    for body, b in zip(data["bodies"], raw_bodies):
        where = f"save$mass[[{by_name[b['name']] + 1}]]"
        body["mass"] = add("m", body["id"], b["mass"], where)
        inertia = [list(row) for row in b["inertia"]]
        for axis, letter in enumerate("xyz"):
            inertia[axis][axis] = add(f"I{letter}{letter}", body["id"], b["inertia"][axis][axis], where)
        body["inertia"] = inertia
    for wire, w in zip(data["wires"], raw["wires"]):
        where = f"save$wire[[{w['index']}]]"
        length = add("L", w["name"], w["length_L"], where)
        bending = 2 * np.sqrt(w["E_GPa"] * 1e9 * np.pi * w["neck_diameter"] ** 4 / 64 / w["tension_T"])
        wire["length"] = {"unstretched": f"{length} - {float(bending)!r}"}
        wire["stiffness"] = add("k", w["name"], w["k_stretch"], where)
    gas = {g["name"]: (k, g) for k, g in enumerate(raw["gas_springs"])}
    forces = {}
    for spring in data["springs"]:
        k, g = gas[spring["name"]]
        where = f"save$vspr[[{k + 1}]]"
        axis = "xyz".index(next(a for a, v in zip("xyz", g["direction"]) if v))
        spring["stiffness"][axis] = add("k", g["name"], g["k"], where)
        spring["preload"][axis] = forces[g["name"]] = add("F", g["name"], g["preload_F"], where)
    for coupling in data["inertial_couplings"]:
        g = gas[coupling["name"].removesuffix(" percussion")][1]
        coupling["mass"] = f"{10 ** (g['CoP_dB'] / 20)!r} * {forces[g['name']]} / {raw['g']!r}"
    for k, (pendulum, ip) in enumerate(zip(data["inverted_pendulums"], raw["inverted_pendulums"])):
        where = f"save$IP[[{k + 1}]]"
        pendulum["stiffness"] = [add("k", f"{ip['name']}_{m + 1}", value, where) for m, value in enumerate(ip["k"])]
        load = pendulum["load"] = add("load", ip["name"], ip["load_mass"], where)
        if "percussion" in pendulum:
            level = 10 ** (ip["CoP_dB"] / 20)
            pendulum["percussion"] = f"{-level if ip['overcompensated'] else level!r} * {load}"
    return params
