# aLIGO quad (QUAD v14), "lite" blades: each blade tip has mass (33/140 of its blade) and
# moves only along the z axis of the body it is clamped in (constrained in 5 DOFs, elastic
# in 1). Everything else is models/quad.yaml; see its header for the sources.
extends: quad.yaml
name: quad-lite
description: aLIGO quad (QUAD v14), lite blades (massive tips, one DOF each)
blade_model: lite
