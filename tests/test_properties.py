"""Property tests: closed forms hold across parameter space, not only at hand-picked points."""

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from helpers import G, model, pendulum_yaml


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(length=st.floats(0.05, 3.0), mass=st.floats(0.1, 100.0), radius=st.floats(5e-5, 2e-3))
def test_pendulum_swing_and_bounce_everywhere(length, mass, radius):
    m = model(pendulum_yaml(length, mass, radius, torsion="false"))
    eq = m.equilibrium()
    k = 2.0e11 * np.pi * radius**2 / length
    stretched = length + mass * G / k
    assert np.isclose(eq.lengths["w"], stretched, rtol=1e-10)
    names = m.coordinates
    by = {n: max(m.modes(), key=lambda o: abs(o.shape[names.index(n)])).frequency for n in ("x1", "z1")}
    assert np.isclose(by["x1"], np.sqrt(G / stretched) / (2 * np.pi), rtol=1e-8)
    assert np.isclose(by["z1"], np.sqrt(k / mass) / (2 * np.pi), rtol=1e-8)


@settings(max_examples=15, deadline=None)
# offsets of at least a nanometre (or none): model numbers below 1e-30 in size are refused as unit slips
@given(offset=st.floats(-0.02, 0.02).filter(lambda v: v == 0 or abs(v) >= 1e-9))
@example(offset=4.4782836602322296e-05)
def test_attachment_offset_tilts_and_keeps_the_wire_vertical(offset):
    """A body hung by one wire from a point (o, 0, d) off its COM tilts until that point is
    straight above the COM, which hangs below the support point: tan(pitch) = −o/d."""
    m = model(f"""
    name: offset
    bodies:
      - {{id: 1, mass: 2.0, inertia: [0.01, 0.02, 0.03], position: [0, 0, -0.5]}}
    wires:
      - {{name: w, from: {{body: "00"}}, to: {{body: 1, at: [{offset}, 0, 0.05]}},
         youngs_modulus: 2e11, radius: 2e-4, length: {{loaded: 0.45}}, torsion: false}}
    """)
    eq = m.equilibrium()
    i = m.compiled.index
    assert abs(eq.x[i["x1"]]) < 1e-9 and abs(eq.x[i["y1"]]) < 1e-9
    # to the equilibrium's force tolerance: a residual torque of 1e-11 × the weight (2e-10 N·m)
    # over the pitch stiffness m g d ≈ 1 N·m/rad is 2e-10 rad (the code before 2026-12-15 gives
    # the same 1.5e-8 relative error at offset 4.48e-5 m, which hypothesis found)
    assert np.isclose(np.tan(eq.x[i["pitch1"]]), -offset / 0.05, rtol=1e-8, atol=5e-10)
