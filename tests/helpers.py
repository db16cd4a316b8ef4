"""Small analytic models shared by the tests (YAML text, so they exercise the loader too)."""

import textwrap
from pathlib import Path

import numpy as np

import sus_cli

G = 9.81
TUTORIAL = str(Path(__file__).resolve().parents[1] / "docs" / "examples" / "tutorial.yaml")
EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "docs" / "examples").glob("*.yaml"))
STEEL = "{youngs_modulus: 2.0e11, shear_modulus: 8.0e10}"


def model(text: str, **kw):
    return sus_cli.loads_model(textwrap.dedent(text), **kw)


def pendulum_yaml(length=1.0, mass=2.0, radius=2e-4, torsion="true", attach="[0, 0, 0]", inertia="[0.01, 0.01, 0.01]"):
    return f"""
    name: pendulum
    parameters: {{L: {length}, m: {mass}, r: {radius}}}
    materials: {{steel: {STEEL}}}
    bodies:
      - {{id: 1, mass: m, inertia: {inertia}, position: [0, 0, -L]}}
    wires:
      - name: w
        from: {{body: "00"}}
        to: {{body: 1, at: {attach}}}
        material: steel
        radius: r
        length: {{unstretched: L}}
        torsion: {torsion}
    """


LOSSY_TEMPERATURE = 290.0  # K

def lossy_pendulum(bending="from", phi=1e-3, radius=1e-4, length=0.5, mass=1.0, wire_temperature=None, **load):
    """A pendulum with a structural bending loss φ on one wire, at LOSSY_TEMPERATURE
    (or the wire at its own ``wire_temperature``); ``load`` goes to loads_model."""
    own = f"\n        temperature: {wire_temperature}" if wire_temperature is not None else ""
    return model(f"""
    name: lossy pendulum
    temperature: {LOSSY_TEMPERATURE}
    materials:
      steel: {{youngs_modulus: 2.0e11, loss_angle: {phi}}}
    losses:
      bend: {{structural: true}}
    bodies:
      - {{id: 1, mass: {mass}, inertia: [1e-3, 1e-3, 1e-3], position: [0, 0, -{length}]}}
    wires:
      - name: w
        from: {{body: "00"}}
        to: {{body: 1}}
        material: steel
        radius: {radius}
        length: {{loaded: {length}}}
        torsion: false
        bending: {bending}
        loss: {{bending: bend}}{own}
    """, **load)


def one_line_error(result, *needles) -> str:
    """The one line of a CLI error (exit 1, ``error: ...``, no traceback), holding every needle."""
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def tensioned_beam_elements(length, mu, ei, tension, elements):
    """(K, M) of a uniform tensioned beam meshed in Hermite-cubic elements: bending E I, the geometric
    stiffness of the tension T, consistent mass μ per length; coordinates (w, w') per node, node 0 first.

    A second method for the exact dynamic stiffness of mechanics/violin.py: a uniform mesh converges as
    (h/a)⁴, a = √(EI/T) the boundary layer."""
    x = np.linspace(0, length, elements + 1)
    n = 2 * (elements + 1)
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    for e, h in enumerate(np.diff(x)):
        kb = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                   [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
        kg = tension / (30 * h) * np.array([[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
                                            [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]])
        me = mu * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                      [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += kb + kg
        M[s, s] += me
    return K, M
