# aLIGO quadruple pendulum, main chain, "QUAD file version 14" (2005) design parameters.
#
# Variant: xtra-lite blades (each blade tip is a massless float that moves along the
# z axis of the body it is clamped in), wires with stretch and torsion, bending loss at
# every flexure point. quad-lite.yaml and quad-full.yaml extend this file with the
# other two blade models of Barton's Mathematica toolkit (massive tips with one DOF;
# 6-DOF tip bodies).
# Losses and thermal data: pygwinc's aLIGO model (gwinc/ifo/aLIGO/ifo.yaml): C70 steel wires (bulk + thermoelastic), fused-silica
# fibres (bulk + surface + thermoelastic), maraging-steel blades (bulk + thermoelastic),
# all at 290 K. Young's moduli stay the v14 ones (2.2e11, 7e10), as in quadopt.m.
# Sources: the public MATLAB design script quadopt.m (QUAD v14) of the Torrie/Strain/
# Barton models (M. Barton, "Suspension Dynamics Modeling for (TAMA and) LIGO and KAGRA";
# LIGO-T020205); steel shear modulus
# 8.0e10 Pa and fused-silica Poisson ratio 0.17 are handbook values (not in v14).
# Geometry: the d's are heights of the effective flexure points from the COM planes,
# so wire ends are declared at the flexure points and the wire lengths are the loaded
# lengths between them.
# Frame: LIGO (x longitudinal, y transverse, z up). Bodies 0 (top mass) … 3 (test mass),
# support 00, so `sus tf --in x00 --out x3` is "support x to optic x".
name: quad
description: aLIGO quad (QUAD v14), xtra-lite blades, wires with stretch and torsion
frame: ligo

parameters:
  g: 9.81
  # masses (kg) and moments of inertia (kg m^2)
  mn: 22.11
  m1: 22.011
  m2: 39.6
  m3: 39.6
  Inx: 0.4558
  Iny: 0.0712
  Inz: 0.4547
  I1x: 0.5174
  I1y: 0.0598
  I1z: 0.5205
  radius_tm: 0.17           # fused-silica cylinders, axis along x
  thickness_tm: 0.2
  I2x: m2 * radius_tm**2 / 2
  I2y: m2 * (radius_tm**2 / 4 + thickness_tm**2 / 12)
  I3x: m3 * radius_tm**2 / 2
  I3y: m3 * (radius_tm**2 / 4 + thickness_tm**2 / 12)
  # wires: loaded lengths between flexure points (m), radii (m)
  ln: 0.445
  l1: 0.3085
  l2: 0.341
  l3: 0.6
  rn: 540e-6
  r1: 350e-6
  r2: 310e-6
  r3: 200e-6
  # flexure-point heights from the COM planes (m)
  dm: 0.001
  dn: 0.001
  d0: 0.001
  d1: 0.001
  d2: 0.001
  d3: 0.001
  d4: 0.001
  # half-separations along x (front/back) and y (left/right), upper end -> lower end (m)
  su: 0.003
  si: 0.003
  sl: 0.015
  nn0: 0.25
  nn1: 0.09
  n0: 0.2
  n1: 0.06
  n2: 0.14
  n3: 0.17 + 0.0062
  n4: 0.17 + 0.0012
  n5: 0.17 + 0.0012
  # vertical distances between COMs (m)
  tln: sqrt(ln**2 - (nn0 - nn1)**2) + dm
  tl1: sqrt(l1**2 - (n0 - n1)**2) + dn + d0
  tl2: sqrt(l2**2 - (n2 - n3)**2) + d1 + d2
  tl3: sqrt(l3**2 - (n4 - n5)**2) + d3 + d4
  # uncoupled blade frequencies (Hz); stiffness per blade k = 1/2 (2 pi f)^2 m
  # blades (maraging steel, v14 design data): length, width, thickness (m)
  Lbn: 0.48
  wbn: 0.095
  tbn: 4.3e-3
  Lb1: 0.42
  wb1: 0.059
  tb1: 4.6e-3
  Lb2: 0.37
  wb2: 0.049
  tb2: 4.2e-3
  Eb: 187e9
  Gb: 72e9
  rho_b: 7800
  # blade tips for the lite and full variants (quad-lite.yaml, quad-full.yaml):
  # tip mass = 33/140 of the blade's mass (a uniform cantilever's effective tip mass);
  # the tip's other five stiffnesses from uniform-beam formulas (axial EA/L, in-plane
  # 3EI/L^3, bending EI/L, torsion GJ/L); representative, not v14 numbers
  mtn: 33/140 * rho_b * Lbn * wbn * tbn
  mt1: 33/140 * rho_b * Lb1 * wb1 * tb1
  mt2: 33/140 * rho_b * Lb2 * wb2 * tb2
  fbn: 2.33
  fb1: 2.48
  fb2: 1.78
  kbn: 0.5 * (2 * pi * fbn)**2 * mn
  kb1: 0.5 * (2 * pi * fb1)**2 * m1
  kb2: 0.5 * (2 * pi * fb2)**2 * m2

gravity: g

temperature: 290

materials:
  steel:                          # C70 steel wires
    youngs_modulus: 2.2e11
    shear_modulus: 8.0e10
    density: 7800
    specific_heat: 486
    thermal_conductivity: 49
    thermal_expansion: 12e-6
    dlnE_dT: -2.5e-4
    loss_angle: 2e-4
    loss: wire
  silica:                         # fused-silica fibres
    youngs_modulus: 7e10
    poisson_ratio: 0.17
    density: 2200
    specific_heat: 772
    thermal_conductivity: 1.38
    thermal_expansion: 3.9e-7
    dlnE_dT: 1.52e-4
    loss_angle: 4.1e-10
    surface_loss_depth: 1.5e-2
    loss: fibre
  maraging:                       # maraging-steel blades
    youngs_modulus: 187e9
    density: 7800
    specific_heat: 460
    thermal_conductivity: 20
    thermal_expansion: 11e-6
    dlnE_dT: 0
    loss_angle: 1e-4
    loss: blade

losses:
  wire: {structural: true, thermoelastic: true}     # thermoelastic acts on bending only
  fibre: {structural: true, surface: true, thermoelastic: true}
  blade: {structural: true, thermoelastic: true}

support: {id: "00", label: support structure}

bodies:
  - id: 0
    label: top mass
    mass: mn
    inertia: [Inx, Iny, Inz]
    position: [0, 0, -tln]
    shape: {box: [0.13, 0.5, 0.084]}
  - id: 1
    label: upper intermediate mass
    mass: m1
    inertia: [I1x, I1y, I1z]
    position: [0, 0, -tln - tl1]
    shape: {box: [0.13, 0.4, 0.11]}
  - id: 2
    label: penultimate mass
    mass: m2
    inertia: [I2x, I2y, I2y]
    position: [0, 0, -tln - tl1 - tl2]
    shape: {cylinder: {radius: radius_tm, length: thickness_tm, axis: x}}
  - id: 3
    label: test mass
    mass: m3
    inertia: [I3x, I3y, I3y]
    position: [0, 0, -tln - tl1 - tl2 - tl3]
    shape: {cylinder: {radius: radius_tm, length: thickness_tm, axis: x}}

blades:                       # flat under load; xtra-lite here: massless tips (blade_model)
  - name: top
    on: "00"
    tip: [0, nn0, 0]
    stiffness: kbn
    material: maraging
    thickness: tbn
    mirror: y
    tip_mass: mtn
    tip_inertia: [mtn * wbn**2 / 12, mtn * (Lbn/4)**2 / 12, mtn * (Lbn/4)**2 / 12]
    tip_stiffness: [Eb*wbn*tbn/Lbn, 3*Eb*tbn*wbn**3/12/Lbn**3, 0, Eb*tbn*wbn**3/12/Lbn,
                    Eb*wbn*tbn**3/12/Lbn, Gb*wbn*tbn**3/3/Lbn]
  - name: N
    on: 0
    tip: [0, n0, -dn]
    stiffness: kb1
    material: maraging
    thickness: tb1
    mirror: y
    tip_mass: mt1
    tip_inertia: [mt1 * wb1**2 / 12, mt1 * (Lb1/4)**2 / 12, mt1 * (Lb1/4)**2 / 12]
    tip_stiffness: [Eb*wb1*tb1/Lb1, 3*Eb*tb1*wb1**3/12/Lb1**3, 0, Eb*tb1*wb1**3/12/Lb1,
                    Eb*wb1*tb1**3/12/Lb1, Gb*wb1*tb1**3/3/Lb1]
  - name: U
    on: 1
    tip: [0, n2, -d1]
    stiffness: kb2
    material: maraging
    thickness: tb2
    mirror: y
    tip_mass: mt2
    tip_inertia: [mt2 * wb2**2 / 12, mt2 * (Lb2/4)**2 / 12, mt2 * (Lb2/4)**2 / 12]
    tip_stiffness: [Eb*wb2*tb2/Lb2, 3*Eb*tb2*wb2**3/12/Lb2**3, 0, Eb*tb2*wb2**3/12/Lb2,
                    Eb*wb2*tb2**3/12/Lb2, Gb*wb2*tb2**3/3/Lb2]

wires:
  - name: top
    from: {blade: top}
    to: {body: 0, at: [0, nn1, dm]}
    material: steel
    radius: rn
    length: {loaded: ln}
    mirror: y
  - name: UIM
    from: {blade: N, at: [su, 0, 0]}
    to: {body: 1, at: [su, n1, d0]}
    material: steel
    radius: r1
    length: {loaded: l1}
    mirror: [x, y]
  - name: PUM
    from: {blade: U, at: [si, 0, 0]}
    to: {body: 2, at: [si, n3, d2]}
    material: steel
    radius: r2
    length: {loaded: l2}
    mirror: [x, y]
  - name: fibre
    from: {body: 2, at: [sl, n4, -d3]}
    to: {body: 3, at: [sl, n5, d4]}
    material: silica
    radius: r3
    length: {loaded: l3}
    mirror: [x, y]
