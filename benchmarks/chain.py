"""An N-stage pendulum chain, for measuring how sus scales with the size of a model.

Each stage is a 1 kg box hanging from the one above (the first from the support) on two steel
wires 0.2 m long, 40 mm apart in y, with flexure points 2 mm from the COMs (so pitch, yaw and
roll are all stiff) and a structural and thermoelastic loss on every wire (the thermoelastic φ(f)
depends on the radius, so each stage's bending has a loss group of its own): 6 N coordinates, 2 N
wires and their stretch, torsion and bending loss parts. Upper wires are thicker, so every wire is stressed
alike (its radius scales with the square root of the mass it carries).

    python benchmarks/chain.py 100 > /tmp/chain100.yaml     # write one
    sus modes /tmp/chain100.yaml

Used by benchmarks/bench_chain.py; `chain_model(n)` returns the YAML text.
"""
from __future__ import annotations

import math
import sys

STAGE_LENGTH = 0.2     # m, loaded wire length of each stage
FLEXURE = 0.002        # m, flexure points above and below each COM
RADIUS_ONE = 50e-6     # m, the radius of a wire carrying half of one stage (stress ~ 620 MPa)


def chain_model(stages: int, offset: float = 0.0) -> str:
    """The YAML text of a `stages`-stage chain (stages >= 1).

    ``offset`` (m) moves the lower end of one wire (the +y copy of the middle stage's) along x: any
    nonzero value breaks both mirror symmetries, so that the model is one block (no independent
    x/pitch, y/roll, z and yaw parts)."""
    if stages < 1:
        raise ValueError("a chain needs at least one stage")
    pitch = STAGE_LENGTH + 2 * FLEXURE
    lines = [
        f"name: chain{stages}",
        f"description: {stages}-stage pendulum chain (benchmarks/chain.py)",
        "frame: ligo",
        "materials:",
        "  steel: {youngs_modulus: 2.0e11, shear_modulus: 7.8e10, density: 7800, loss_angle: 2e-4, loss: wire,",
        "          specific_heat: 486, thermal_conductivity: 49, thermal_expansion: 12e-6, dlnE_dT: -2.5e-4}",
        "losses:",
        "  wire: {structural: true, thermoelastic: true}   # thermoelastic: a φ(f) of its own per stage",
        'support: {id: "00", label: frame}',
        "bodies:",
    ]
    for k in range(1, stages + 1):
        lines.append(f"  - {{id: {k}, mass: 1.0, inertia: [0.002, 0.002, 0.003], "
                     f"position: [0, 0, {-k * pitch:.6f}], shape: {{box: [0.08, 0.08, 0.05]}}}}")
    lines.append("wires:")
    for k in range(1, stages + 1):
        parent = '"00"' if k == 1 else str(k - 1)
        above = "" if k == 1 else f", at: [0, 0.02, {-FLEXURE}]"
        radius = RADIUS_ONE * math.sqrt(stages - k + 1)
        copies = ""
        if offset and k == (stages + 1) // 2:
            copies = f", copies: {{'+y': {{to: {{at: [{offset!r}, 0.02, {FLEXURE}]}}}}}}"
        lines.append(f"  - {{name: w{k}, from: {{body: {parent}{above or ', at: [0, 0.02, 0]'}}}, "
                     f"to: {{body: {k}, at: [0, 0.02, {FLEXURE}]}}, material: steel, "
                     f"radius: {radius:.4e}, length: {{loaded: {STAGE_LENGTH}}}, mirror: y{copies}}}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.stdout.write(chain_model(int(sys.argv[1]) if len(sys.argv) > 1 else 10))
