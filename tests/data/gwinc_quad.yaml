# A sus model of pygwinc's aLIGO quad (gwinc/ifo/aLIGO/ifo.yaml, Suspension section), for
# the cross-check in tests/test_gwinc.py. Same masses, stage lengths, wire counts and radii,
# blade stiffnesses and thicknesses, tapered fibres and materials as pygwinc; 290 K.
#
# pygwinc's suspQuad is a 1-D chain: horizontal stiffness Mg/L per stage, bending loss at
# both joints of every stage. To compare like with like, this 3-D model has vertical wires
# with their flexure points at the COM heights (d = 0), so longitudinal motion does not
# couple to pitch; the loaded lengths are pygwinc's stage lengths. The separations below
# are pygwinc-free choices (they only set pitch/roll/yaw, which x3 does not see).
name: gwinc-quad
description: pygwinc aLIGO quad (ifo.yaml Suspension) as a 3-D sus model, for cross-checks
temperature: 290

parameters:
  g: 9.81
  m0: 22.1        # top
  m1: 21.8        # UIM
  m2: 39.6        # PUM
  m3: 39.6        # TM
  L0: 0.416
  L1: 0.277
  L2: 0.341
  L3: 0.59
  z0: -L0
  z1: z0 - L1
  z2: z1 - L2
  z3: z2 - L3
gravity: g

materials:
  c70:
    {youngs_modulus: 212e9, shear_modulus: 80e9, density: 7800, specific_heat: 486,
     thermal_conductivity: 49, thermal_expansion: 12e-6, dlnE_dT: -2.5e-4, loss_angle: 2e-4, loss: bulk_te}
  silica:
    {youngs_modulus: 7.2e10, poisson_ratio: 0.17, density: 2.2e3, specific_heat: 772,
     thermal_conductivity: 1.38, thermal_expansion: 3.9e-7, dlnE_dT: 1.52e-4, loss_angle: 4.1e-10,
     surface_loss_depth: 0.015, loss: fibre}
  maraging:
    {youngs_modulus: 187e9, density: 7800, specific_heat: 460, thermal_conductivity: 20,
     thermal_expansion: 11e-6, dlnE_dT: 0, loss_angle: 1e-4, loss: bulk_te}

losses:
  bulk_te: {structural: true, thermoelastic: true}
  fibre: {structural: true, surface: true, thermoelastic: true}

bodies:
  - {id: 0, mass: m0, inertia: [0.4558, 0.0712, 0.4547], position: [0, 0, z0]}
  - {id: 1, mass: m1, inertia: [0.5174, 0.0598, 0.5205], position: [0, 0, z1]}
  - {id: 2, mass: m2, inertia: [0.57, 0.42, 0.42], position: [0, 0, z2]}
  - {id: 3, mass: m3, inertia: [0.57, 0.42, 0.42], position: [0, 0, z3]}

blades:   # pygwinc's stage K is the vertical stiffness of the stage's two blades together
  - {name: top, on: "00", tip: [0, 0.1, 0], stiffness: 3400 / 2, material: maraging, thickness: 4.3e-3, mirror: y}
  - {name: N, on: 0, tip: [0, 0.1, 0], stiffness: 3900 / 2, material: maraging, thickness: 4.6e-3, mirror: y}
  - {name: U, on: 1, tip: [0, 0.15, 0], stiffness: 5200 / 2, material: maraging, thickness: 4.2e-3, mirror: y}

wires:
  - {name: top, from: {blade: top}, to: {body: 0, at: [0, 0.1, 0]}, material: c70, radius: 520e-6,
     length: {loaded: L0}, mirror: y}
  - {name: UIM, from: {blade: N, at: [0.05, 0, 0]}, to: {body: 1, at: [0.05, 0.1, 0]}, material: c70,
     radius: 350e-6, length: {loaded: L1}, mirror: [x, y]}
  - {name: PUM, from: {blade: U, at: [0.05, 0, 0]}, to: {body: 2, at: [0.05, 0.15, 0]}, material: c70,
     radius: 310e-6, length: {loaded: L2}, mirror: [x, y]}
  - {name: fibre, from: {body: 2, at: [0.05, 0.17, 0]}, to: {body: 3, at: [0.05, 0.17, 0]}, material: silica,
     radius: 205e-6, neck: {radius: 400e-6, length: 45e-3}, length: {loaded: L3}, mirror: [x, y]}
