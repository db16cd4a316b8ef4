"""A study's results: tracked arrays, the tidy table, summaries, and the files they go to.

The tidy table has one row per sample × output: ``sample``, the value of every varied
quantity, ``output`` (``f3``: tracked mode 3's frequency; ``tf:x00:x3@1``, ``phase:…``,
``noise:…``, ``coupling:…``), ``value``, ``unit``, ``dof`` (the dominant DOF of a mode at
that sample), ``mac`` (its shape's MAC with the mode it was tracked from) and ``status``
(``ok``, or why the sample failed: one row ``output = fault`` per failed sample). Files:
CSV (``.csv``), Parquet (``.parquet``, needs pyarrow) or JSON; the study and the sus
version are in the metadata (Parquet schema metadata, CSV ``#`` header lines, JSON keys).
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..report.files import write_atomic
from ..version import __version__

FORMATS = (".csv", ".parquet", ".json")


@dataclass
class StudyResult:
    record: dict                  # the study (Study.record())
    varied: list[str]             # column names of the varied quantities
    inputs: np.ndarray            # (samples, varied) their values
    ok: np.ndarray                # (samples,) bool
    reasons: list[str]            # (samples,) why a sample failed, "" if it did not
    frequencies: np.ndarray       # (samples, modes) tracked: column k is mode k throughout; NaN if failed
    dofs: np.ndarray              # (samples, modes) dominant DOF of each tracked mode
    macs: np.ndarray              # (samples, modes) MAC with the shape it was tracked from
    values: np.ndarray            # (samples, columns) the other outputs
    columns: list[tuple[str, str]]  # (key, unit) of each value column
    modes: bool = True            # mode frequencies are outputs
    labels: list[str] = field(default_factory=list)  # "f1" ... per mode

    @property
    def n(self) -> int:
        return self.ok.size

    def output(self, key: str) -> np.ndarray:
        """The values of one output (``f3``, ``tf:x00:x3@1`` ...) over the samples (NaN if failed)."""
        if key in self.labels:
            return self.frequencies[:, self.labels.index(key)]
        keys = [k for k, _ in self.columns]
        if key in keys:
            return self.values[:, keys.index(key)]
        raise UsageError(f"unknown output '{key}' (outputs: {', '.join(self.labels + keys)})")

    def unit(self, key: str) -> str:
        """The unit of one output (Hz for a mode frequency)."""
        self.output(key)
        return "Hz" if key in self.labels else dict(self.columns)[key]

    def rows(self):
        """The tidy table, one dict per sample × output."""
        for s in range(self.n):
            base = {"sample": s}
            base.update({name: float(self.inputs[s, j]) for j, name in enumerate(self.varied)})
            if not self.ok[s]:
                yield {**base, "output": "fault", "value": float("nan"), "unit": "", "dof": "", "mac": float("nan"),
                       "status": self.reasons[s]}
                continue
            if self.modes:
                for k, label in enumerate(self.labels):
                    yield {**base, "output": label, "value": float(self.frequencies[s, k]), "unit": "Hz",
                           "dof": str(self.dofs[s, k]), "mac": float(self.macs[s, k]), "status": "ok"}
            for j, (key, unit) in enumerate(self.columns):
                yield {**base, "output": key, "value": float(self.values[s, j]), "unit": unit, "dof": "",
                       "mac": float("nan"), "status": "ok"}

    def metadata(self) -> dict:
        return {"sus_version": __version__, "study": self.record}


def output_columns(outputs, model=None) -> list[tuple[str, str]]:
    """(key, unit) of every number of the non-mode outputs, the units those of ``model``'s
    signals (``m/N``, ``rad/√Hz``); without a model, the keys only (units empty)."""
    def tf_unit(o, out):
        return model.transfer(o.input, out, f=[o.frequency]).unit(out, o.input) if model is not None else ""

    cols = []
    for o in outputs:
        if o.kind == "tf":
            cols += [(o.text, tf_unit(o, o.output)), ("phase:" + o.text, "deg")]
        elif o.kind == "noise":
            cols.append((o.text, f"{model.noise(o.output, f=[o.frequency]).unit}/√Hz" if model is not None else ""))
        else:   # |OUT/IN| / |REF/IN|: the input's unit cancels
            out, ref = (tf_unit(o, name).partition("/")[0] for name in (o.output, o.reference))
            cols.append((o.text, "1" if out == ref else f"{out}/{ref}"))
    return cols


def check_output_path(path: Path | None, force: bool) -> None:
    from ..report.files import check_writable

    if path is None:
        return
    if Path(path).suffix.lower() not in FORMATS:
        raise UsageError(f"--output {path}: the file name must end in .csv, .parquet or .json")
    if Path(path).suffix.lower() == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise UsageError("Parquet output needs pyarrow: pip install pyarrow (the studies extra), or write .csv") from None
    check_writable(Path(path), force)


def write(result: StudyResult, path: Path, force: bool = False) -> None:
    """The tidy table to ``path`` (.csv, .parquet or .json) with the study in its metadata."""
    suffix = Path(path).suffix.lower()
    rows = list(result.rows())
    names = ["sample", *result.varied, "output", "value", "unit", "dof", "mac", "status"]
    meta = result.metadata()
    if suffix == ".json":
        write_atomic(Path(path), json.dumps({**meta, "rows": [_json_row(r) for r in rows]}, indent=1) + "\n",
                     force=force)
    elif suffix == ".csv":
        buffer = io.StringIO()
        buffer.write(f"# sus {__version__}\n# study: {json.dumps(meta['study'], sort_keys=True)}\n")
        writer = csv.DictWriter(buffer, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
        write_atomic(Path(path), buffer.getvalue(), force=force)
    else:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist(rows) if rows else pa.table({n: [] for n in names})
        table = table.replace_schema_metadata({"sus_version": __version__,
                                               "study": json.dumps(meta["study"], sort_keys=True)})

        def save(tmp):
            pq.write_table(table, tmp)

        write_atomic(Path(path), save, force=force)


def _json_row(row: dict) -> dict:
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in row.items()}


def summary(result: StudyResult, percentiles=(5, 50, 95)) -> list[dict]:
    """Per output: samples, mean, standard deviation and percentiles over the samples that ran."""
    keys = list(result.labels if result.modes else []) + [k for k, _ in result.columns]
    out = []
    for key in keys:
        v = result.output(key)
        v = v[np.isfinite(v)]
        entry = {"output": key, "samples": int(v.size)}
        if v.size:
            entry.update(mean=float(np.mean(v)), std=float(np.std(v, ddof=1)) if v.size > 1 else 0.0,
                         **{f"p{p}": float(np.percentile(v, p)) for p in percentiles})
            if key in result.labels:
                k = result.labels.index(key)
                dofs, counts = np.unique(result.dofs[result.ok, k], return_counts=True)
                entry["dof"] = str(dofs[np.argmax(counts)])
        out.append(entry)
    return out


def histogram(values: np.ndarray, bins: int = 20):
    values = values[np.isfinite(values)]
    counts, edges = np.histogram(values, bins=bins) if values.size else (np.zeros(0, int), np.zeros(1))
    return counts, edges
