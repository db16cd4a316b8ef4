# toy: a KAGRA-style payload after Sekiguchi's toy110426 example (T. Sekiguchi, "Suspension
# Model Usage Notes", SUMCON/visUtil), in the Virgo/KAGRA
# frame: X transverse, Y vertical (up), Z longitudinal (beam); pitch about X, yaw about Y,
# roll about Z, rotation R = Rz(roll) Ry(yaw) Rx(pitch) as in SUMCON.
#
# A GAS filter at the top (a float free along its working direction Y, whose preload is
# 1 % short of the load it carries, so its tip sits a little below nominal) holds the
# intermediate mass IM on one maraging wire. IM holds the test mass TM and the recoil mass
# RM on four wires each; the intermediate recoil mass IRM hangs from the support on three
# wires around IM. Magnet (eddy-current) dampers act between IRM and IM; coil-magnet
# actuators on RM push TM. Every wire end is a clamp: the flexure points lie
# lambda = sqrt(E I / T) beyond the clamps, with the tensions found at equilibrium
# (SUMCON's "effective bending point compensation"); the wires have thicker necks.
#
# Variant: xtra-lite (massless GAS tip), no centre-of-percussion term. Numbers: masses,
# inertias, wire diameters, necks, Young's moduli and the GAS stiffness are rounded from the
# KAGRA Type-Bp PR3 payload saved by SUMCON (tests/data/kagra_typebp_pr3.json:
# IM 31.1 kg, IR 8.9 kg, RM 12.2 kg, TM 10.2 kg); the geometry is simplified (the upper
# filter F2 and the bottom filter stage are left out) and the damping coefficients are made
# up, of the size of KAGRA's magnet dampers.
name: toy
description: KAGRA-style payload (IM + IRM, TM + RM, GAS filter, magnet dampers), Virgo frame
frame: virgo
temperature: 290

parameters:
  g: 9.81
  m_im: 31.1
  m_irm: 8.9
  m_tm: 10.2
  m_rm: 12.2
  # wire lengths between clamps (loaded), m
  l_top: 0.60
  l_tm: 0.45
  l_rm: 0.45
  # clamp heights from the COM planes, m
  h: 0.02
  # GAS filter: stiffness (N/m) and a preload 1 % below the load (N)
  k_gas: 990
  load: (m_im + m_tm + m_rm) * g
  preload_gas: 0.99 * load
  # IM and TM/RM heights (Y) of the COMs
  y_im: -(l_top + h)
  y_tm: y_im - (l_tm + 2*h)
gravity: g

materials:
  maraging: {youngs_modulus: 195e9, poisson_ratio: 0.3, loss_angle: 1e-4, loss: bulk}
  tungsten: {youngs_modulus: 411e9, poisson_ratio: 0.28, loss_angle: 1e-4, loss: bulk}
  steel: {youngs_modulus: 206e9, poisson_ratio: 0.3, loss_angle: 2e-4, loss: bulk}

losses:
  bulk: {structural: true}

support: {id: G, label: ground (security frame)}

bodies:
  - {id: IM, label: intermediate mass, mass: m_im, inertia: [0.22, 0.317, 0.254], position: [0, y_im, 0],
     shape: {cylinder: {radius: 0.12, length: 0.1, axis: y}}}
  - {id: IRM, label: intermediate recoil mass, mass: m_irm, inertia: [0.176, 0.292, 0.182], position: [0, y_im, 0],
     shape: {cylinder: {radius: 0.2, length: 0.12, axis: y}}}
  - {id: TM, label: test mass, mass: m_tm, inertia: [0.0475, 0.0476, 0.0796], position: [0, y_tm, 0],
     shape: {cylinder: {radius: 0.125, length: 0.095, axis: z}}}
  - {id: RM, label: recoil mass, mass: m_rm, inertia: [0.173, 0.151, 0.214], position: [0, y_tm, 0],
     shape: {cylinder: {radius: 0.16, length: 0.08, axis: z}}}

floats:
  - {id: GAS, on: G, at: [0, 0, 0], free: [y]}    # the GAS filter's keystone: its working direction is Y

springs:
  - name: GAS
    from: {body: G}
    to: {float: GAS}
    stiffness: [0, k_gas, 0, 0, 0, 0]              # x, y, z, pitch, yaw, roll (Virgo order)
    preload: [0, preload_gas, 0, 0, 0, 0]
    loss: {structural: 1e-3}

wires:
  - name: top
    from: {float: GAS, clamp: [0, -1, 0]}
    to: {body: IM, at: [0, h, 0], clamp: [0, 1, 0]}
    material: maraging
    radius: 1.25e-3
    neck: {radius: 1.0e-3, length: 0.0265}
    length: {loaded: l_top}
  - name: irm_a                                  # three wires at 120 degrees round the IRM
    from: {body: G, at: [0.305, 0, 0], clamp: [0, -1, 0]}
    to: {body: IRM, at: [0.305, h, 0], clamp: [0, 1, 0]}
    material: maraging
    radius: 1.0e-3
    length: {loaded: l_top}
  - name: irm_b
    from: {body: G, at: [-0.1525, 0, -0.2641], clamp: [0, -1, 0]}
    to: {body: IRM, at: [-0.1525, h, -0.2641], clamp: [0, 1, 0]}
    material: maraging
    radius: 1.0e-3
    length: {loaded: l_top}
    mirror: z
  - name: tm
    from: {body: IM, at: [0.125, -h, 0.005], clamp: [0, -1, 0]}
    to: {body: TM, at: [0.125, h, 0.005], clamp: [0, 1, 0]}
    material: steel
    radius: 0.1e-3
    length: {loaded: l_tm}
    mirror: [x, z]
  - name: rm
    from: {body: IM, at: [0.145, -h, 0.01], clamp: [0, -1, 0]}
    to: {body: RM, at: [0.145, h, 0.01], clamp: [0, 1, 0]}
    material: tungsten
    radius: 0.3e-3
    length: {loaded: l_rm}
    mirror: [x, z]

dampers:   # magnet dampers between the recoil mass and IM, in all six DOFs
  - name: magnet
    from: {body: IRM}
    to: {body: IM}
    damping: [20, 20, 20, 0.05, 0.05, 0.05]       # N s/m, N m s/rad

actuators:
  - {name: coil_z, from: {body: RM}, to: {body: TM}, direction: [0, 0, 1]}
  - {name: coil_pitch_top, from: {body: RM, at: [0, 0.1, 0]}, to: {body: TM, at: [0, 0.1, 0]}, direction: [0, 0, 1]}

outputs:
  length: zTM
  im_relative_y: yIM - yIRM
