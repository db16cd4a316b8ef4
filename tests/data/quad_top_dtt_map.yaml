# Channel map of tests/data/quad_top_pitch_dtt.xml (written by tests/data/make_dtt.py): a channel
# reads sign × gain × the model signal.
channels:
  X1:SUS-QUAD_M0_TEST_P_EXC: {signal: F_pitch0, gain: 100}           # counts per N·m
  X1:SUS-QUAD_M0_DAMP_P_IN1: {signal: pitch0, gain: 1.0e6, sign: -1}  # counts per rad
  X1:SUS-QUAD_M0_DAMP_L_IN1: {signal: x0, gain: 1.0e6}                # counts per m
measurements:
  - {excitation: X1:SUS-QUAD_M0_TEST_P_EXC, response: X1:SUS-QUAD_M0_DAMP_P_IN1}
  - {excitation: X1:SUS-QUAD_M0_TEST_P_EXC, response: X1:SUS-QUAD_M0_DAMP_L_IN1}
