"""Write tests/data/quad_top_pitch_dtt.xml: a small Diagnostic Test Tools (diaggui) swept-sine file.

Run from the repository root: ``python tests/data/make_dtt.py``. The file is what diaggui saves
(LIGO_LW XML), cut down to what the ``dttxml`` reader uses:

    <LIGO_LW Name="Diagnostics_Results" Type="...">       the root; every child has a Name
      <LIGO_LW Name="Result[0]" Type="TransferFunction">   one result per excitation
        <Param Name="Subtype" Type="int">3</Param>          3: transfer function B/A as (f, Y), complex64
        <Param Name="Averages">, <Param Name="f0">, <Param Name="df">,
        <Param Name="N">  (frequencies),  <Param Name="M">  (B channels)
        <Param Name="ChannelA">   the excitation (A, the denominator)
        <Param Name="ChannelB[i]">  the responses (B, the numerators)
        <Array Type="floatComplex"><Dim>..</Dim><Stream Encoding="LittleEndian,base64">
            N frequencies (as complex64, real part), then M rows of N values B_i/A
      <LIGO_LW Name="Result[1]" Type="TransferFunction">   the coherence of the same sweep
        <Param Name="Subtype">5</Param>                     5: coherence B/A as (f, Y), float32
        ... the same channels; the stream holds N frequencies then M rows of N coherences

The data: the damped quad of tests/data/quad_damped.yaml driven by a torque on its top mass,
read out as top-mass pitch and longitudinal position, in "counts" through the calibrations of
tests/data/quad_top_dtt_map.yaml (excitation: 100 counts per N·m; responses: −1e6 counts per
rad and 1e6 counts per m), with no noise, a coherence between 0.95 and 0.999 and 10 averages.
"""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
EXCITATION = "X1:SUS-QUAD_M0_TEST_P_EXC"
RESPONSES = {"X1:SUS-QUAD_M0_DAMP_P_IN1": ("pitch0", -1e6), "X1:SUS-QUAD_M0_DAMP_L_IN1": ("x0", 1e6)}
EXCITATION_GAIN = 100.0   # counts per N·m of torque on pitch0
AVERAGES = 10
FREQUENCIES = np.logspace(np.log10(0.2), np.log10(8.0), 60)


def coherence(f: np.ndarray) -> np.ndarray:
    """A smooth made-up coherence, 0.95 to 0.999."""
    return 0.95 + 0.049 * (0.5 + 0.5 * np.cos(2 * np.pi * np.log10(f)))


def _param(name: str, value, kind: str) -> str:
    return f'    <Param Name="{name}" Type="{kind}">{value}</Param>'


def _result(index: int, subtype: int, array_type: str, stream: bytes, n: int, m: int) -> str:
    lines = [f'  <LIGO_LW Name="Result[{index}]" Type="TransferFunction">',
             '    <Time Name="t0" Type="GPS">1400000000.000000000</Time>',
             _param("Subtype", subtype, "int"), _param("Averages", AVERAGES, "int"),
             _param("Window", 1, "int"), _param("AverageType", 0, "int"), _param("BW", 0.1, "double"),
             _param("f0", 0, "double"), _param("df", 0, "double"), _param("N", n, "int"), _param("M", m, "int"),
             _param("ChannelA", EXCITATION, "string")]
    lines += [_param(f"ChannelB[{i}]", name, "string") for i, name in enumerate(RESPONSES)]
    lines += [f'    <Array Name="Result[{index}]" Type="{array_type}">', f"      <Dim>{n}</Dim>",
              f"      <Dim>{m + 1}</Dim>",
              f'      <Stream Type="Local" Encoding="LittleEndian,base64">{base64.b64encode(stream).decode()}</Stream>',
              "    </Array>", "  </LIGO_LW>"]
    return "\n".join(lines)


def dtt_xml(f: np.ndarray, responses: list[np.ndarray], coh: list[np.ndarray]) -> str:
    tf_stream = np.concatenate([f.astype(np.complex64)] + [r.astype(np.complex64) for r in responses]).tobytes()
    coh_stream = np.concatenate([f.astype(np.float32)] + [c.astype(np.float32) for c in coh]).tobytes()
    body = [_result(0, 3, "floatComplex", tf_stream, f.size, len(responses)),
            _result(1, 5, "float", coh_stream, f.size, len(responses))]
    return ('<?xml version="1.0"?>\n<!DOCTYPE LIGO_LW SYSTEM "http://ldas-sw.ligo.caltech.edu/doc/ligolwAPI/html/'
            'ligolw_dtd.txt">\n<LIGO_LW Name="Diagnostics_Results" Type="Diag">\n' + "\n".join(body) + "\n</LIGO_LW>\n")


def main():
    import sus_cli

    model = sus_cli.load_model(HERE / "quad_damped.yaml")
    outputs = [signal for signal, _ in RESPONSES.values()]
    tf = model.transfer("F_pitch0", outputs, FREQUENCIES)
    responses = [gain / EXCITATION_GAIN * tf.data[:, k, 0] for k, (_, gain) in enumerate(RESPONSES.values())]
    coh = [coherence(FREQUENCIES) for _ in responses]
    (HERE / "quad_top_pitch_dtt.xml").write_text(dtt_xml(FREQUENCIES, responses, coh), encoding="utf-8")


if __name__ == "__main__":
    main()
