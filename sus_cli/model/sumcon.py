"""Read a model saved by T. Sekiguchi's SUMCON/visUtil ("Suspension Model Usage Notes"), as plain JSON.

The JSON holds SUMCON's bodies, wires, GAS filters and parameters (see
tests/data/kagra_typebp_pr3.json in the source tree). This module turns it into sus's model data, so
that every command runs on it (`sus modes kagra_typebp_pr3.json`), following SUMCON's
conventions exactly:

* the Virgo/KAGRA frame with SUMCON's rotation order (sus's `frame: virgo`);
* a wire end is moved along its clamp direction by the bending length
  λ = √(E π d⁴/64 / T) with the neck diameter d and the *nominal* tension T of the file,
  and the unstretched length is L0 = L − 2λ;
* the axial and torsion stiffnesses are the file's (k_stretch, k_torsion; the torsion acts
  on the yaw difference, which is sus's twist about a vertical wire to first order);
* a GAS filter is a massless float inside the clamp of its wire, free along its working
  direction, with E = ½ k h² − F h (preload F, which need not equal the load);
* its centre of percussion adds the kinetic term c·v_A·v_B, c = 10^(dB/20) F/g, between
  the two bodies its wire joins.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import ModelError
from .files import Source

AXES = {(1, 0, 0): "x", (0, 1, 0): "y", (0, 0, 1): "z"}


def is_sumcon(data) -> bool:
    return isinstance(data, dict) and "bodies" in data and "wires" in data and "gas_springs" in data


def read_sumcon(path: Path) -> Source:
    """A sus Source (model data without positions) from a SUMCON JSON file."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ModelError(f"cannot read SUMCON JSON: {exc}", file=str(path)) from None
    if not is_sumcon(data):
        raise ModelError("not a SUMCON model (needs bodies, wires and gas_springs)", file=str(path))
    return Source(data=convert(data, Path(path).stem), file=str(path), positions={})


def convert(d: dict, name: str) -> dict:
    """SUMCON's saved model → sus model data."""
    ground = next(b for b in d["bodies"] if b.get("is_ground"))
    gid = ground["name"]
    # a further ground (SUMCON allows several) is a point of the first: its references move there
    offsets = {b["name"]: np.array(b.get("offset", [0.0, 0.0, 0.0])) for b in d["bodies"] if b.get("is_ground")}

    def end(body, at):
        if body in offsets:
            return {"body": gid, "at": (np.asarray(at, dtype=float) + offsets[body]).tolist()}
        return {"body": body, "at": list(at)}

    ips = d.get("inverted_pendulums", [])
    by_name = {b["name"]: b for b in d["bodies"]}
    tops = {ip["top"]: ip for ip in ips}
    bodies = []
    for b in d["bodies"]:
        if b.get("is_ground"):
            continue
        position = list(b.get("start_position", b["init_position"]))
        if b["name"] in tops:   # SUMCON's IP top sits at the base's height plus the leg length
            ip = tops[b["name"]]
            base = by_name[ip["base"]]
            position[1] = base["init_position"][1] + np.asarray(offsets.get(ip["base"], np.zeros(3)))[1] + ip["length"]
        bodies.append({"id": b["name"], "mass": b["mass"], "inertia": b["inertia"], "position": position})
    gas_by_wire = {g["wire"]: g for g in d["gas_springs"]}
    floats, springs, couplings, wires = [], [], [], []
    g = d.get("g", 9.81)
    for w in d["wires"]:
        E = w["E_GPa"] * 1e9
        lam = np.sqrt(E * np.pi * w["neck_diameter"] ** 4 / 64 / w["tension_T"])
        p1 = (np.array(w["p1"]) + lam * np.array(w["clamp_dir1"])).tolist()
        p2 = (np.array(w["p2"]) + lam * np.array(w["clamp_dir2"])).tolist()
        ends = [end(w["body1"], p1), end(w["body2"], p2)]
        gas = gas_by_wire.get(w["index"])
        if gas is not None:
            side = gas["side"] - 1
            axis = AXES.get(tuple(int(round(v)) for v in gas["direction"]))
            if axis is None or not np.allclose(np.linalg.norm(gas["direction"]), 1):
                raise ModelError(f"GAS {gas['name']}: only axis-aligned working directions are supported")
            fid = gas["name"]
            anchor = ends[side]
            floats.append({"id": fid, "on": anchor["body"], "at": anchor["at"], "free": [axis]})
            k6 = [0.0] * 6
            f6 = [0.0] * 6
            k6["xyz".index(axis)] = gas["k"]
            f6["xyz".index(axis)] = gas["preload_F"]
            spring = {"name": fid, "from": dict(anchor), "to": {"float": fid}, "stiffness": k6, "preload": f6}
            if gas.get("Q"):   # SUMCON's complex stiffness k (1 + i/Q)
                spring["loss"] = {"structural": 1 / gas["Q"]}
            springs.append(spring)
            ends[side] = {"float": fid}
            if gas.get("CoP_enabled"):
                c = 10 ** (gas["CoP_dB"] / 20) * gas["preload_F"] / g
                # with the ground, it couples a body to the support only (M_pv: transfer functions)
                couplings.append({"name": f"{fid} percussion", "between": [end(w["body1"], p1)["body"],
                                                                           end(w["body2"], p2)["body"]], "mass": c,
                                  "direction": gas["direction"]})
        for copy in range(int(w.get("copies", 1))):
            wire = {"name": w["name"] if w.get("copies", 1) == 1 else f"{w['name']}#{copy + 1}",
                    "from": ends[0], "to": ends[1], "youngs_modulus": E, "radius": w["neck_diameter"] / 2,
                    "stiffness": w["k_stretch"], "torsion_stiffness": w["k_torsion"],
                    "length": {"unstretched": w["length_L"] - 2 * lam}, "bending": True}
            if w.get("loss_angle"):   # the material's loss angle, on stretch and torsion as in SUMCON's Kc
                wire["loss"] = {"stretch": {"structural": w["loss_angle"]}, "torsion": {"structural": w["loss_angle"]},
                                "bending": {"structural": w["loss_angle"]}}
            wires.append(wire)
    dampers = [{"name": dm["name"], "from": end(dm["body1"], dm["p1"]), "to": end(dm["body2"], dm["p2"]),
                "damping": dm["damping"], "velocity": "points"}
               for dm in d.get("dampers", []) if isinstance(dm, dict) and "damping" in dm]
    # a heat link: N strands of stiffness k between its two points, in SUMCON's Kc only (k (1 + i/Q)):
    # sus's heat link in the dynamics, N k with loss 1/Q (Virgo axes and SUMCON's x, y, z, pitch, yaw,
    # roll order); SUMCON's separation Δ = p1 − p2 + (span x, 0, span z) vanishes at p2 − p1 = (span x, 0, span z)
    heat_links = []
    for h in d.get("heat_links", []):
        k = h["strands"] * np.asarray(h["stiffness"], dtype=float)
        heat_links.append({"name": h["name"], "from": end(h["body1"], h["p1"]), "to": end(h["body2"], h["p2"]),
                           "stiffness": (np.diag(k) if np.array_equal(k, np.diag(np.diag(k))) else k).tolist(),
                           "loss": {"structural": 1 / h["Q"]}, "stiffness_in": "dynamics",
                           "rest_separation": [float(h["span"][0]), 0.0, float(h["span"][2])]})
    pendulums = []
    for ip in ips:
        base = end(ip["base"], [0, 0, 0])["body"]
        pendulum = {"name": ip["name"], "base": base, "top": ip["top"], "legs": ip["legs"], "stiffness": ip["k"],
                    "yaw_stiffness": ip["k_yaw"], "load": ip["load_mass"], "loss": {"structural": 1 / ip["Q"]},
                    "yaw_loss": {"structural": 1 / ip["Q_yaw"]}}
        if ip["CoP_enabled"]:
            # SUMCON's centre of percussion of the legs: c = 10^(dB/20) × load mass, negative when
            # the legs' counterweights overcompensate (the only case the saved files use)
            c = 10 ** (ip["CoP_dB"] / 20) * ip["load_mass"]
            pendulum["percussion"] = -c if ip["overcompensated"] else c
        pendulums.append(pendulum)
    return {
        "name": name, "description": "SUMCON model (" + d.get("source", {}).get("file", "JSON") + ")",
        "frame": "virgo", "gravity": g, "support": {"id": gid, "position": list(ground.get("init_position", [0, 0, 0]))},
        "bodies": bodies, "floats": floats, "springs": springs, "wires": wires,
        "inertial_couplings": couplings, "dampers": dampers, "heat_links": heat_links,
        "inverted_pendulums": pendulums,
    }
