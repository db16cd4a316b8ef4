"""Running a study's samples: chunks on disk as they finish, ``--resume``, progress.

While a study runs, finished samples are written in chunks to ``<output>.partial/``
(``chunk-NNNNN.npz``, plain arrays, no pickles) next to the output file, with the study
itself in ``study.json``. An interrupted study keeps every chunk written; ``--resume``
reads them, checks that they belong to the same study, and runs only the samples that are
missing. When the study is complete the output is written and the partial folder removed.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..report.files import write_atomic
from .executors import SampleResult

CHUNK_SAMPLES = 200   # results per chunk file
CHUNK_SECONDS = 10.0  # or sooner, if this much time has passed


def partial_folder(output: Path) -> Path:
    return output.with_name(output.name + ".partial")


class Chunks:
    """The partial results of one study on disk."""

    def __init__(self, folder: Path, study: dict, resume: bool, force: bool):
        self.folder = folder
        self.study = study
        stored = folder / "study.json"
        if folder.exists():
            if resume:
                if not stored.exists() or json.loads(stored.read_text()) != study:
                    raise UsageError(f"{folder}: these partial results belong to another study "
                                     "(a different model, variations, outputs or seed): nothing resumed")
            elif force:
                shutil.rmtree(folder)
            else:
                raise UsageError(f"{folder} holds the partial results of an interrupted study: use --resume "
                                 "to complete it, or --force to start again")
        elif resume:
            raise UsageError(f"--resume: no partial results at {folder}")
        folder.mkdir(exist_ok=True)
        if not stored.exists():
            write_atomic(stored, json.dumps(study, sort_keys=True), force=True)
        self.count = len(list(folder.glob("chunk-*.npz")))

    def load(self) -> dict[int, SampleResult]:
        out = {}
        for path in sorted(self.folder.glob("chunk-*.npz")):
            with np.load(path, allow_pickle=False) as data:
                for k, index in enumerate(data["index"]):
                    ok = bool(data["ok"][k])
                    out[int(index)] = SampleResult(int(index), ok, reason=str(data["reason"][k]),
                                                   frequencies=data["frequencies"][k] if ok else None,
                                                   shapes=data["shapes"][k] if ok else None,
                                                   values=data["values"][k] if ok else None)
        return out

    def write(self, results: list[SampleResult], n_modes: int, n_vars: int, n_values: int):
        if not results:
            return
        k = len(results)
        freq = np.full((k, n_modes), np.nan)
        shapes = np.full((k, n_vars, n_modes), np.nan)
        values = np.full((k, n_values), np.nan)
        for i, r in enumerate(results):
            if r.ok:
                freq[i], shapes[i], values[i] = r.frequencies, r.shapes, r.values
        arrays = dict(index=np.array([r.index for r in results]), ok=np.array([r.ok for r in results]),
                      reason=np.array([r.reason for r in results], dtype=str), frequencies=freq, shapes=shapes,
                      values=values)
        path = self.folder / f"chunk-{self.count:05d}.npz"

        def save(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)

        write_atomic(path, save, force=False)
        self.count += 1

    def remove(self):
        shutil.rmtree(self.folder, ignore_errors=True)


def run(job, samples, executor, sizes: tuple[int, int, int], *, chunks: Chunks | None = None, progress=None
        ) -> dict[int, SampleResult]:
    """Run every sample not already in ``chunks``; returns all results by sample index.

    ``sizes`` = (modes, vars, output values) of every sample; ``progress(done, total)`` is
    called as samples finish.
    """
    done = chunks.load() if chunks is not None else {}
    todo = [s for s in samples if s.index not in done]
    total = len(samples)
    buffer, last = [], time.monotonic()
    if progress:
        progress(len(done), total)
    try:
        for result in executor.run(job, todo):
            done[result.index] = result
            buffer.append(result)
            if chunks is not None and (len(buffer) >= CHUNK_SAMPLES or time.monotonic() - last > CHUNK_SECONDS):
                chunks.write(buffer, *sizes)
                buffer, last = [], time.monotonic()
            if progress:
                progress(len(done), total)
    finally:   # an interrupted study keeps what it finished
        if chunks is not None:
            chunks.write(buffer, *sizes)
        executor.close()
    return done


def execute(study, variants, samples, inputs, varied, *, reference_of=None, executor=None, output=None,
            resume=False, force=False, progress=None):
    """Run a study's samples and track their modes; returns a :class:`~.results.StudyResult`.

    ``reference_of(i)`` gives the sample whose tracked modes sample ``i`` is matched against
    (a sweep's grid neighbour, computed before ``i``), or None for the nominal modes.
    ``output`` (a path) turns on the chunks of partial results and ``--resume``.
    """
    from . import outputs as outs
    from .executors import InProcess, Job
    from .results import StudyResult, output_columns
    from .tracking import dominant_dof, match
    from .variants import mode_set

    want_modes, others = outs.parse_outputs(study.what)
    model_ref = variants.path
    job = Job(model=model_ref, overrides=tuple(sorted(study.overrides.items())), without=tuple(study.without),
              temperature=study.temperature, outputs=tuple(others), as_built=study.built,
              expected_variants=variants.expected_variants)
    nominal = mode_set(variants.nominal)
    outs.check_signals(variants.nominal, others)
    columns = output_columns(others, variants.nominal)
    n_modes, n_vars = nominal.frequencies.size, nominal.shapes.shape[0]
    chunks = None
    if output is not None:
        chunks = Chunks(partial_folder(Path(output)), study.record(), resume, force)
    results = run(job, samples, executor or InProcess(), (n_modes, n_vars, len(columns)), chunks=chunks,
                  progress=progress)

    names = variants.nominal.var_names
    mats = variants.nominal_equilibrium.matrices
    mass = mats.block(mats.M, "var", "var")
    n = len(samples)
    freq = np.full((n, n_modes), np.nan)
    dofs = np.full((n, n_modes), "", dtype=object)
    macs = np.full((n, n_modes), np.nan)
    values = np.full((n, len(columns)), np.nan)
    ok = np.zeros(n, dtype=bool)
    reasons = [""] * n
    tracked_shapes: dict[int, np.ndarray] = {}
    for s in samples:   # in sample order: a sweep's neighbour is tracked before the point
        r = results[s.index]
        i = s.index
        if not r.ok:
            reasons[i] = r.reason or "failed"
            continue
        ok[i] = True
        ref = reference_of(i) if reference_of else None
        while ref is not None and ref not in tracked_shapes:   # a failed neighbour: go further back
            ref = reference_of(ref)
        reference = tracked_shapes[ref] if ref is not None else nominal.shapes
        order, m = match(reference, r.shapes, mass)
        freq[i] = r.frequencies[order]
        tracked_shapes[i] = r.shapes[:, order]
        macs[i] = m
        dofs[i] = [dominant_dof(tracked_shapes[i][:, k], names) for k in range(n_modes)]
        values[i] = r.values
    return StudyResult(record=study.record(), varied=list(varied), inputs=np.asarray(inputs, dtype=float).reshape(n, -1),
                       ok=ok, reasons=reasons, frequencies=freq, dofs=dofs, macs=macs, values=values,
                       columns=columns, modes=want_modes, labels=[f"f{k + 1}" for k in range(n_modes)])


def finish(output) -> None:
    """The study's output is written: its partial results are no longer needed."""
    shutil.rmtree(partial_folder(Path(output)), ignore_errors=True)
