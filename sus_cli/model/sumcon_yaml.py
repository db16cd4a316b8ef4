"""Write a SUMCON save file's model as a readable sus YAML model (``sus import sumcon -o``).

The YAML holds exactly the model data that loading the save file builds
(:func:`sus_cli.model.sumcon_save.read_sumcon_save`), so both give the same results; numbers
are written with all their digits (``repr``). Each element is one line, with a comment above
it saying which SUMCON entry it came from and SUMCON's own numbers that sus derived it from
(the bending length λ, the leg length, the centre-of-percussion level). Text only: the
caller writes it (``report/files.write_atomic``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .sumcon import convert
from .sumcon_parameters import parameterise
from .sumcon_save import SaveFile, model_dict, unsupported


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_value(x)}" for k, x in v.items()) + "}"
    return "[" + ", ".join(_value(x) for x in v) + "]"


def model_yaml(save: SaveFile, name: str) -> str:
    """The YAML text of the save file's model."""
    raw = model_dict(save)
    data = convert(raw, name)
    params = parameterise(raw, data)
    lines = [f"# sus model imported from the SUMCON save file {Path(save.path).name}",
             f"# (SUMCON's own name: {raw['source']['file']}; T. Sekiguchi's SUMCON/visUtil).",
             "# Virgo/KAGRA frame: x transverse, y up, z along the beam; angles pitch (about x), yaw (about y),",
             "# roll (about z), SUMCON's rotation order. Units: SI (kg, m, N, N/m, N m/rad, kg m^2).",
             "# Wire ends are SUMCON's points moved by the bending length lambda = sqrt(E pi d^4/64 / T)",
             "# along the clamp direction (d the neck diameter, T the nominal tension); unstretched length L - 2 lambda.",
             "# Loss angles: the wire material's (stretch, torsion, bending); 1/Q of GAS filters and IP legs."]
    for note in unsupported(save):
        lines.append(f"# {note}")
    lines += ["", f"name: {_value(data['name'])}", f"description: {_value(data['description'])}",
              f"frame: {data['frame']}", f"gravity: {_value(data['gravity'])}",
              "# the bodies' rotational kinetic energy: sus's exact angular velocity; 'sumcon' is SUMCON's",
              "# approximation (the same mass matrix for bodies hanging level; it reproduces SUMCON's M of a tilted one)",
              "angular_velocity: exact"]
    if raw.get("noise_temperature"):
        lines.append(f"# SUMCON's last thermal-noise plot was at {raw['noise_temperature']!r} K (calc$tnT): set the "
                     "payload's temperature here (temperature: 20) or with --temperature")
    lines += ["", "# the main numbers, named after SUMCON's bodies, wires, GAS filters and inverted pendulums, for",
              "# --set, sus sweep --vary and sus mc --tolerance: m_ mass (kg), Ixx_ Iyy_ Izz_ inertia (kg m^2), L_ wire",
              "# length L (m), k_ stiffness (N/m), F_ GAS preload (N), load_ IP load (kg)", "parameters:"]
    entries = [(f"  {k}: {_value(v)}", origin) for k, (v, origin) in params.items()]
    width = max((len(entry) for entry, _ in entries), default=0)
    lines += [f"{entry.ljust(width)}   # {origin}" for entry, origin in entries]
    lines.append("")
    bodies = raw["bodies"]
    ground = next(b for b in bodies if b["is_ground"])
    gi = bodies.index(ground) + 1
    lines.append(f"# save$bdn[[{gi}]]: the ground {ground['name']!r}, at its save$initpos")
    lines.append(f"support: {_value(data['support'])}")
    for b in bodies:
        if b["is_ground"] and b is not ground:
            lines.append(f"# save$bdn[[{bodies.index(b) + 1}]]: a further ground {b['name']!r}, a point of "
                         f"{ground['name']!r} offset by {_value(b['offset'])}: its elements attach there")
    lines += ["", "bodies:"]
    tops = {ip["top"]: ip for ip in raw["inverted_pendulums"]}
    by_id = {b["id"]: b for b in data["bodies"]}
    for i, b in enumerate(bodies):
        if b["is_ground"]:
            continue
        note = f"  # save$bdn/save$mass/save$initpos[[{i + 1}]]: {b['name']}"
        if b["name"] in tops:
            note += f" (top of inverted pendulum {tops[b['name']]['name']}: at its base's height + the leg length " \
                    f"{tops[b['name']]['length']!r} m)"
        lines += [note, f"  - {_value(by_id[b['name']])}"]
    gas_by_name = {g["name"]: (k, g) for k, g in enumerate(raw["gas_springs"])}
    for key, section, origin in (("floats", "floats", "save$vspr"), ("springs", "springs", "save$vspr")):
        if data[key]:
            lines += ["", f"{section}:"]
            for item in data[key]:
                k, gas = gas_by_name[item.get("id", item.get("name"))]
                what = "massless float inside the wire's clamp, free along the working direction" \
                    if key == "floats" else f"GAS spring k = {gas['k']!r} N/m, preload {gas['preload_F']!r} N, Q {gas['Q']!r}"
                lines += [f"  # {origin}[[{k + 1}]] {gas['name']} on wire {gas['wire']}, side {gas['side']}: {what}",
                          f"  - {_value(item)}"]
    lines += ["", "wires:"]
    for k, item in enumerate(data["wires"]):
        w = raw["wires"][k]
        lam = np.sqrt(w["E_GPa"] * 1e9 * np.pi * w["neck_diameter"] ** 4 / 64 / w["tension_T"])
        lines += [f"  # save$wire[[{k + 1}]] {w['name']}: {w['material']}, L = {w['length_L']!r} m, "
                  f"T = {w['tension_T']!r} N, lambda = {float(lam)!r} m; k_stretch and k_torsion as saved",
                  f"  - {_value(item)}"]
    for key, origin, what in (("inertial_couplings", "save$vspr", "centre of percussion c = 10^(dB/20) F/g"),
                              ("dampers", "save$damp", "damper (velocities of its two points, as SUMCON)"),
                              ("heat_links", "save$HL", "heat link"),
                              ("inverted_pendulums", "save$IP", "inverted pendulum")):
        if data.get(key):
            lines += ["", f"{key}:"]
            for k, item in enumerate(data[key]):
                src = gas_by_name[item["name"].removesuffix(" percussion")][1] if key == "inertial_couplings" \
                    else raw[key][k]
                extra = ""
                if key == "inverted_pendulums":
                    extra = (f"; leg length {src['length']!r} m, load {src['load_mass']!r} kg, CoP {src['CoP_dB']!r} dB"
                             f"{' (overcompensated: negative)' if src['overcompensated'] else ''}; legs at (x, 0, z)")
                elif key == "heat_links":
                    extra = (f" {src['name']}: {src['strands']!r} strands x each strand's k, loss 1/Q (Q = {src['Q']!r}); "
                             f"in the dynamics only, as in SUMCON's Kc; span {_value(src['span'])} (x, depth, z)")
                elif key == "inertial_couplings":
                    extra = f": {src['name']}, {src['CoP_dB']!r} dB"
                lines += [f"  # {origin} {what}{extra}", f"  - {_value(item)}"]
    return "\n".join(lines) + "\n"

