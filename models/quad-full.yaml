# aLIGO quad (QUAD v14), "full" blades: each blade tip is a 6-DOF rigid body (mass 33/140
# of its blade) held by a 6-DOF spring: the v14 vertical stiffness and uniform-beam values
# for the other five (see the parameters in models/quad.yaml, whose header gives the sources).
extends: quad.yaml
name: quad-full
description: aLIGO quad (QUAD v14), full blades (6-DOF tip bodies on 6-DOF springs)
blade_model: full
