# Measured mode frequencies of a quad (synthetic: the bundled quad with m3 = 40.5 kg instead of
# 39.6 kg, each frequency with Gaussian noise of 0.1 %, the 1σ given as sigma). Labels name the
# coordinate a mode is dominated by, which pairs it with the model's modes of that type.
# Used by the examples of docs/fitting.md, `sus compare --help` and `sus fit --help` (it lives in
# docs/measurements/, not docs/examples/, which holds models).
description: quad mode frequencies, synthetic (m3 = 40.5 kg)
modes:
  - {frequency: 0.32531, sigma: 0.00033, label: pitch3}
  - {frequency: 0.43932, sigma: 0.00044, label: x3}
  - {frequency: 0.46543, sigma: 0.00047, label: y3}
  - {frequency: 0.59087, sigma: 0.00059, label: yaw3}
  - {frequency: 0.66840, sigma: 0.00067, label: z3}
  - {frequency: 0.75934, sigma: 0.00076, label: roll1}
  - {frequency: 0.98992, sigma: 0.00099, label: pitch0}
  - {frequency: 1.05465, sigma: 0.00105, label: y2}
  - {frequency: 1.19207, sigma: 0.00119, label: pitch0}
  - {frequency: 1.34094, sigma: 0.00134, label: yaw3}
  - {frequency: 1.50979, sigma: 0.00151, label: pitch0}
  - {frequency: 1.98924, sigma: 0.00199, label: x0}
