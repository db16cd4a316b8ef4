"""What a study computes for each model: modes, transfer-function values, noise values, couplings.

Written on the command line as ``--what`` (repeatable):

* ``modes``: every mode frequency (always computed: tracking needs the shapes);
* ``tf:IN:OUT@F``: |OUT/IN| and its phase at F Hz (``tf:x00:x3@1``);
* ``noise:OUT@F``: the thermal-noise ASD of OUT at F Hz (``noise:x3@10``);
* ``coupling:IN:OUT/REF@F``: the cross-coupling |OUT ← IN| / |REF ← IN| at F Hz
  (``coupling:F_yaw3:pitch3/yaw3@1``: pitch of the optic per yaw of the optic, both driven by
  a yaw torque on it).

Signal names are those of ``sus tf`` and ``sus noise`` (coordinates, ``F_<coordinate>``,
actuators, named inputs and outputs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UsageError

KINDS = ("modes", "tf", "noise", "coupling")


@dataclass(frozen=True)
class Output:
    kind: str                 # "tf", "noise" or "coupling"
    output: str
    frequency: float          # Hz
    input: str | None = None
    reference: str | None = None

    @property
    def text(self) -> str:
        """The output as written on the command line (``tf:x00:x3@1``)."""
        if self.kind == "tf":
            return f"tf:{self.input}:{self.output}@{self.frequency:g}"
        if self.kind == "noise":
            return f"noise:{self.output}@{self.frequency:g}"
        return f"coupling:{self.input}:{self.output}/{self.reference}@{self.frequency:g}"

    def columns(self) -> list[tuple[str, str]]:
        """(label, unit) of each number this output gives, in order."""
        if self.kind == "tf":
            return [(f"|{self.output}/{self.input}| @ {self.frequency:g} Hz", ""),
                    (f"phase {self.output}/{self.input} @ {self.frequency:g} Hz", "deg")]
        if self.kind == "noise":
            return [(f"noise {self.output} @ {self.frequency:g} Hz", "/√Hz")]
        return [(f"|{self.output}/{self.reference}| ← {self.input} @ {self.frequency:g} Hz", "")]


def parse_outputs(items) -> tuple[bool, list[Output]]:
    """(modes wanted, the other outputs) from ``--what`` values; no values means modes only."""
    modes, outs = not items, []
    for item in items or []:
        text = item.strip()
        kind, _, rest = text.partition(":")
        if kind == "modes" and not rest:
            modes = True
            continue
        if kind not in KINDS or not rest:
            raise UsageError(f"--what {item!r}: use modes, tf:IN:OUT@F, noise:OUT@F or coupling:IN:OUT/REF@F")
        body, at, freq = rest.rpartition("@")
        if not at:
            raise UsageError(f"--what {item!r}: give the frequency after '@' (e.g. {kind}:…@1)")
        try:
            f = float(freq)
        except ValueError:
            raise UsageError(f"--what {item!r}: frequency {freq!r} is not a number") from None
        if not (math.isfinite(f) and f > 0):
            raise UsageError(f"--what {item!r}: the frequency must be positive (got {freq})")
        parts = body.split(":")
        if kind == "noise" and len(parts) == 1 and parts[0]:
            outs.append(Output("noise", parts[0], f))
        elif kind == "tf" and len(parts) == 2 and all(parts):
            outs.append(Output("tf", parts[1], f, input=parts[0]))
        elif kind == "coupling" and len(parts) == 2 and parts[1].count("/") == 1 and all(parts[1].split("/")):
            out, ref = parts[1].split("/")
            outs.append(Output("coupling", out, f, input=parts[0], reference=ref))
        else:
            raise UsageError(f"--what {item!r}: use tf:IN:OUT@F, noise:OUT@F or coupling:IN:OUT/REF@F")
    return modes, outs


def evaluate(model, outputs: list[Output]) -> np.ndarray:
    """The numbers of every output for one model, in the order of their :meth:`Output.columns`.

    Every output is read off one frequency grid, the outputs' distinct frequencies: the model's
    :class:`~sus_cli.analysis.response.Dynamics` does its work per grid (loss groups, the wires'
    increments, its blocks) once, not once per output. One transfer function per distinct input
    (to every output asked of it) and one noise budget per noise output; the numbers are those of
    asking each output at its own frequency, to rounding (tested to 1e-12).
    """
    if not outputs:
        return np.zeros(0)
    grid = np.array(sorted({o.frequency for o in outputs}), dtype=float)
    column = {f: k for k, f in enumerate(grid)}
    asked: dict[str, list[str]] = {}   # input -> the outputs asked of it, in order
    for o in outputs:
        if o.kind in ("tf", "coupling"):
            names = asked.setdefault(o.input, [])
            for name in (o.output,) if o.kind == "tf" else (o.output, o.reference):
                if name not in names:
                    names.append(name)
    # one call per input, not one for all: the solve decides per call which mirror halves of a block
    # to solve (those some input reaches), so each input is solved as when it is asked alone
    responses = {name: model.transfer(name, names, f=grid) for name, names in asked.items()}
    noises = {o.output: model.noise(o.output, f=grid).asd for o in outputs if o.kind == "noise"}
    values = []
    for o in outputs:
        k = column[o.frequency]
        if o.kind == "tf":
            h = complex(responses[o.input][o.output, o.input][k])
            values += [abs(h), math.degrees(math.atan2(h.imag, h.real))]
        elif o.kind == "noise":
            values.append(float(noises[o.output][k]))
        else:
            tf = responses[o.input]
            reference = abs(tf[o.reference, o.input][k])
            values.append(abs(tf[o.output, o.input][k]) / reference if reference else math.nan)
    return np.array(values, dtype=float)


def check_signals(model, outputs: list[Output]) -> None:
    """Refuse unknown signal names before any sample runs (evaluates each output once)."""
    for o in outputs:
        try:
            value = evaluate(model, [o])
        except UsageError as exc:   # name the --what value, not the --in/--out of sus tf
            raise UsageError(f"--what {o.text}: {exc}") from None
        if o.kind == "coupling" and np.isnan(value[0]):
            raise UsageError(f"--what {o.text}: {o.reference} does not respond to {o.input} at {o.frequency:g} Hz "
                             f"in the nominal model, so the ratio is undefined: choose another reference")
