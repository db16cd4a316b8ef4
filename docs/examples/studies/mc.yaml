# A Monte Carlo study of the quad: each of the four UIM wires' lower break-off heights d0
# gets its own error (sigma 0.1 mm), and the pitch-yaw cross-coupling of the optic is
# recorded with the mode frequencies. Run it: sus mc --study docs/examples/studies/mc.yaml
study: mc
model: quad
tolerances:
  - d0+=normal(0, 1e-4)        # per copy: four independent d0s
samples: 4
seed: 1
what: [modes, "coupling:F_yaw3:pitch3/yaw3@1"]
limits: ["coupling:F_yaw3:pitch3/yaw3@1<0.05"]
