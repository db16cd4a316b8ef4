"""The channel map: measured channel names → model signals, with calibration gains and signs.

A YAML file such as::

    channels:
      K1:VIS-PR3_IM_TEST_P_EXC: {signal: F_pitch1, gain: 1.0e-3}   # counts per N·m
      K1:VIS-PR3_IM_OSEM_P_OUT: {signal: pitch1, gain: 2.0e5, sign: -1}   # counts per rad
    measurements:                     # optional: which transfer functions of the files to use
      - {excitation: K1:VIS-PR3_IM_TEST_P_EXC, response: K1:VIS-PR3_IM_OSEM_P_OUT}

A channel reads ``sign × gain × signal`` (``signal`` any model input or output: a coordinate,
``F_<coordinate>``, an actuator or sensor the model declares, a linear combination), so a
measured ``response / excitation`` is the model's ``signal_r / signal_e`` times
``(sign_r gain_r) / (sign_e gain_e)``. Every mistake is one error at its file:line:key.
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

from ..errors import ModelError, SusError
from ..model.files import Source
from .measurements import MeasuredTF, read_yaml_source


@dataclass
class Channel:
    name: str
    signal: str
    gain: float = 1.0
    sign: int = 1
    path: tuple = ()          # its key path in the map file (for errors)

    @property
    def factor(self) -> float:
        return self.sign * self.gain


@dataclass
class ChannelMap:
    source: Source
    channels: dict
    measurements: list       # [(excitation, response, key path)], empty: every mapped TF

    def error(self, path, message) -> ModelError:
        return self.source.error(path, message)


@dataclass
class BoundTF:
    """A measured TF bound to model signals: the model predicts ``factor × H_model(input → output)``."""

    measured: MeasuredTF
    input: str
    output: str
    factor: float = 1.0

    @property
    def label(self) -> str:
        return self.measured.label if self.measured.excitation else f"{self.output}/{self.input}"


def read_channel_map(path) -> ChannelMap:
    source = read_yaml_source(path)
    data = source.data
    if not isinstance(data, dict) or "channels" not in data:
        raise source.error((), "a channel map is a mapping with 'channels' (and optional 'measurements')")
    for key in data:
        if key not in ("channels", "measurements", "description"):
            raise source.error((key,), "unknown key (a channel map has channels, measurements, description)")
    if not isinstance(data["channels"], dict) or not data["channels"]:
        raise source.error(("channels",), "'channels' maps each channel name to {signal, gain, sign}")
    channels = {}
    for name, spec in data["channels"].items():
        path_ = ("channels", name)
        if isinstance(spec, str):
            spec = {"signal": spec}
        if not isinstance(spec, dict):
            raise source.error(path_, "a channel is a model signal name or a mapping {signal, gain, sign}")
        for key in spec:
            if key not in ("signal", "gain", "sign"):
                raise source.error(path_ + (key,), "unknown key (a channel has signal, gain, sign)")
        signal = spec.get("signal")
        if not isinstance(signal, str) or not signal.strip():
            raise source.error(path_ + ("signal",) if "signal" in spec else path_,
                               "needs a model signal name (x3, F_pitch1, an actuator, 'zIM - zIRM')")
        gain = spec.get("gain", 1.0)
        if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not np.isfinite(gain) or not gain > 0:
            raise source.error(path_ + ("gain",), f"gain must be a positive number (got {gain!r}); "
                                                  "a sign goes in 'sign'")
        sign = spec.get("sign", 1)
        if sign not in (1, -1) or isinstance(sign, bool):
            raise source.error(path_ + ("sign",), f"sign must be 1 or -1 (got {sign!r})")
        channels[name] = Channel(name, signal.strip(), float(gain), int(sign), path_)
    measurements = []
    items = data.get("measurements") or []
    if not isinstance(items, list):
        raise source.error(("measurements",), "a list of {excitation, response}")
    for i, item in enumerate(items):
        path_ = ("measurements", i)
        if not isinstance(item, dict) or set(item) != {"excitation", "response"}:
            raise source.error(path_, "each measurement is {excitation: CHANNEL, response: CHANNEL}")
        for key in ("excitation", "response"):
            if item[key] not in channels:
                raise source.error(path_ + (key,), f"unknown channel {item[key]!r}: not in 'channels'")
        measurements.append((item["excitation"], item["response"], path_))
    return ChannelMap(source, channels, measurements)


def select(tfs: list[MeasuredTF], cmap: ChannelMap | None) -> list[MeasuredTF]:
    """The measured TFs to use: those the map's ``measurements`` list names (all of them must exist),
    or every TF of the files."""
    if cmap is None or not cmap.measurements:
        return tfs
    out = []
    for excitation, response, path in cmap.measurements:
        found = [t for t in tfs if t.excitation == excitation and t.response == response]
        if not found:
            raise cmap.error(path, f"no measured transfer function {response}/{excitation} in the files given")
        out += found
    return out


def bind(tf: MeasuredTF, cmap: ChannelMap | None, model, input_signal: str | None = None,
         output_signal: str | None = None) -> BoundTF:
    """Bind a measured TF to model signals (through the map, or its names are model signals)."""
    dyn = model.dynamics
    factor = 1.0
    ends = []
    for role, name, given, check in (("excitation", tf.excitation, input_signal, dyn.input),
                                     ("response", tf.response, output_signal, dyn.output)):
        if given is not None:
            signal, where = given, None
        elif name is None:
            raise ModelError(f"the {role} is not named: add a comment line '# {role}: NAME' above the header "
                             f"(a channel of the map file or a model signal), or give --in/--out", file=tf.file)
        elif cmap is not None and name in cmap.channels:
            channel = cmap.channels[name]
            signal, where = channel.signal, channel.path + ("signal",)
            factor *= channel.factor if role == "response" else 1 / channel.factor
        elif cmap is not None:
            raise ModelError(f"{role} channel {name!r} is not in the channel map {cmap.source.file}",
                             file=tf.file, line=tf.line)
        else:
            signal, where = name, None
        try:
            check(signal)
        except SusError as exc:
            what = "input" if role == "excitation" else "output"
            if where is not None:
                raise cmap.error(where, f"not a model {what}: {exc}") from None
            raise ModelError(f"{role} {signal!r} is not a model {what} ({exc}); map measured channel names "
                             "to model signals with --map", file=tf.file, line=tf.line) from None
        ends.append(signal)
    return BoundTF(tf, ends[0], ends[1], factor)
