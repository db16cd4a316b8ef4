# tutorial: a small two-stage suspension that shows every element kind, written to be copied.
#
# A vertical spring with an explicit preload holds a massless float (a "GAS filter"
# tip that only moves vertically); one wire hangs the upper mass from it; two blade
# springs in the upper mass carry the lower mass on two wires (a mirrored pair); an
# eddy-current damper acts between the support and the upper mass. All numbers are
# made up, of the size of a small table-top prototype.
name: tutorial
description: tutorial model - spring with preload, float, blades, wires, damper
frame: ligo                     # x longitudinal, y transverse, z up

parameters:
  g: 9.81
  m_upper: 5.0                  # kg
  m_lower: 2.0                  # kg
  l_top: 0.3                    # m, loaded length of the top wire
  l_low: 0.25                   # m, loaded length of the lower wires
  d: 0.005                      # m, flexure points above/below the COMs
  sep: 0.04                     # m, half-separation of the lower wires in y
  f_spring: 1.2                 # Hz, vertical frequency of the top spring with the whole load
  k_spring: (2*pi*f_spring)**2 * (m_upper + m_lower)
  k_blade: 0.5 * (2*pi*3.0)**2 * m_lower

gravity: g

materials:
  steel: {youngs_modulus: 2.0e11, shear_modulus: 7.8e10}

support: {id: "00", label: frame}

bodies:
  - id: U
    label: upper mass
    mass: m_upper
    inertia: [0.02, 0.02, 0.03]          # kg m^2, about the COM, body axes
    position: [0, 0, -l_top - d]
    shape: {box: [0.1, 0.1, 0.05]}
  - id: L
    label: lower mass
    mass: m_lower
    inertia: [0.004, 0.004, 0.006]
    position: [0, 0, -l_top - 2*d - l_low - d]
    shape: {cylinder: {radius: 0.05, length: 0.04, axis: x}}

floats:
  - id: gas                             # a massless junction free along the support's z only
    on: "00"
    free: [z]

springs:
  - name: gas
    from: {body: "00"}
    to: {float: gas}
    stiffness: [0, 0, k_spring, 0, 0, 0]        # diagonal: x, y, z, yaw, pitch, roll
    preload: [0, 0, (m_upper + m_lower)*g, 0, 0, 0]   # upward force on the float at rest

blades:                                  # a blade is a float + a vertical spring, flat under load
  - {name: B, on: U, tip: [0, sep, -d], stiffness: k_blade, mirror: y}

wires:
  - name: top
    from: {float: gas}
    to: {body: U, at: [0, 0, d]}
    material: steel
    radius: 150e-6
    length: {loaded: l_top}
  - name: lower
    from: {blade: B}
    to: {body: L, at: [0, sep, d]}
    material: steel
    radius: 100e-6
    length: {loaded: l_low}
    mirror: y

dampers:
  - name: eddy
    from: {body: "00", at: [0, 0, -0.3]}
    to: {body: U}
    damping: [2.0, 2.0, 2.0, 0.01, 0.01, 0.01]   # N s/m and N m s/rad
