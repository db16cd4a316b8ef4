# GEO-style triple pendulum of M. Barton, "Suspension Modeling in Mathematica": 3 masses,
# 6 blade springs, 10 wires
# (2 blades and 2 wires to the upper mass, 4 blades and 4 wires to the intermediate mass,
# 4 wires to the optic). Variant: xtra-lite blades, wires with stretch and torsion.
#
# No public parameter set was at hand, so these are chosen values in the range of the
# aLIGO small triple suspensions (HSTS): three ~2.9 kg masses (the optic a 150 mm x 75 mm
# fused-silica disc, 2200 kg/m^3 -> 2.92 kg), ~1 m overall; C70 steel wires at 36-65 % of
# the stress of the quad's wires (quad: 7.1e8 Pa top, 7.2e8 Pa UIM; here 4.2e8, 3.7e8,
# 3.9e8 Pa); blades tuned, as in QUAD v14, to uncoupled frequencies of 2.5 Hz (top) and
# 2.7 Hz (intermediate) with k = (2 pi f)^2 m / n for n blades sharing the mass m below;
# flexure points 1 mm from the COM planes as in the v14 quad; materials and losses as in
# models/quad.yaml (pygwinc's aLIGO data). Every number below is one of these choices or
# follows from them.
name: triple
description: GEO-style triple (HSTS-like values), xtra-lite blades, steel wires
frame: ligo
temperature: 290

parameters:
  g: 9.81
  # masses (kg) and their shapes (m)
  m1: 2.9                 # upper mass, a 0.20 x 0.10 x 0.05 m aluminium block
  a1: 0.20
  b1: 0.10
  c1: 0.05
  r2: 0.075               # intermediate mass and optic: discs of radius r, thickness h (axis x)
  h2: 0.075
  m2: 2.9
  m3: pi * r2**2 * h2 * 2200
  # wire lengths between flexure points (loaded), radii
  l1: 0.42
  l2: 0.28
  l3: 0.26
  rw1: 0.18e-3
  rw2: 0.11e-3
  rw3: 0.0762e-3
  d: 0.001                # flexure points from the COM planes
  # attachment half-separations (m): y (left/right), x (front/back)
  ny0: 0.10               # top wires on the support blades
  ny1: 0.05               # top wires on the upper mass
  nb: 0.06                # intermediate blades' tips in the upper mass, y
  sb: 0.005               # ... and x
  nr: r2 + 0.005          # wires loop round the discs' sides
  sl: 0.005               # optic wires, x
  # COM heights
  z1: -(sqrt(l1**2 - (ny0 - ny1)**2) + d)
  z2: z1 - (sqrt(l2**2 - (nr - nb)**2) + 2*d)
  z3: z2 - (l3 + 2*d)
  # blades: uncoupled frequencies (Hz) and stiffness per blade
  f_top: 2.5
  f_int: 2.7
  k_top: (2*pi*f_top)**2 * m1 / 2
  k_int: (2*pi*f_int)**2 * m2 / 4
gravity: g

materials:
  steel:
    {youngs_modulus: 2.12e11, shear_modulus: 8.0e10, density: 7800, specific_heat: 486,
     thermal_conductivity: 49, thermal_expansion: 12e-6, dlnE_dT: -2.5e-4, loss_angle: 2e-4, loss: wire}
  maraging:
    {youngs_modulus: 187e9, density: 7800, specific_heat: 460, thermal_conductivity: 20,
     thermal_expansion: 11e-6, dlnE_dT: 0, loss_angle: 1e-4, loss: blade}

losses:
  wire: {structural: true, thermoelastic: true}
  blade: {structural: true, thermoelastic: true}

support: {id: "00", label: suspension frame}

bodies:
  - id: 1
    label: upper mass
    mass: m1
    inertia: [m1*(b1**2 + c1**2)/12, m1*(a1**2 + c1**2)/12, m1*(a1**2 + b1**2)/12]
    position: [0, 0, z1]
    shape: {box: [a1, b1, c1]}
  - id: 2
    label: intermediate mass
    mass: m2
    inertia: [m2*r2**2/2, m2*(r2**2/4 + h2**2/12), m2*(r2**2/4 + h2**2/12)]
    position: [0, 0, z2]
    shape: {cylinder: {radius: r2, length: h2, axis: x}}
  - id: 3
    label: optic
    mass: m3
    inertia: [m3*r2**2/2, m3*(r2**2/4 + h2**2/12), m3*(r2**2/4 + h2**2/12)]
    position: [0, 0, z3]
    shape: {cylinder: {radius: r2, length: h2, axis: x}}

blades:
  - {name: top, on: "00", tip: [0, ny0, 0], stiffness: k_top, material: maraging, thickness: 2.5e-3, mirror: y}
  - {name: B, on: 1, tip: [sb, nb, -d], stiffness: k_int, material: maraging, thickness: 2.0e-3, mirror: [x, y]}

wires:
  - name: top
    from: {blade: top}
    to: {body: 1, at: [0, ny1, d]}
    material: steel
    radius: rw1
    length: {loaded: l1}
    mirror: y
  - name: int
    from: {blade: B}
    to: {body: 2, at: [sb, nr, d]}
    material: steel
    radius: rw2
    length: {loaded: l2}
    mirror: [x, y]
  - name: optic
    from: {body: 2, at: [sl, nr, -d]}
    to: {body: 3, at: [sl, nr, d]}
    material: steel
    radius: rw3
    length: {loaded: l3}
    mirror: [x, y]
