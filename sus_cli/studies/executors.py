"""Where the samples of a study run: in this process, in local worker processes, or on Dask.

A study is a list of independent samples; an executor runs :func:`run_batch` on batches
of them and yields each :class:`SampleResult` as it finishes (in any order: the results are
put back in sample order afterwards, and every sample's numbers depend only on the sample,
never on which worker ran it or when). Workers build the model once per study
(:func:`variants_for`) and run single-threaded (BLAS limited to one thread, as everywhere
in sus: see sus_cli/api.py).

* :class:`InProcess`: ``--workers 1``, no processes;
* :class:`LocalProcesses`: ``--workers N`` local processes (``concurrent.futures``); when a
  worker dies the unfinished samples run again in a new pool, and a sample that kills its
  worker when run alone in its own process is recorded as a fault;
* :class:`DaskCluster`: ``--scheduler ADDRESS``, an existing ``dask.distributed`` cluster
  (needs Dask: the ``studies`` extra, ``pip install '.[studies]'``). sus starts no scheduler of its own.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..errors import SusError, UsageError


@dataclass(frozen=True)
class Job:
    """What every sample of one study computes: picklable, sent to every worker."""

    model: str                      # model file (absolute path) or bundled name
    overrides: tuple = ()           # fixed (name, value) overrides of the study
    without: tuple = ()
    temperature: float | None = None
    outputs: tuple = ()             # outputs.Output
    losses: bool = False            # Q and dilution of each mode (not needed for frequencies)
    as_built: bool = False          # hold the nominal design's unstretched lengths and preloads
    expected_variants: float = math.inf   # the study's size: whether variants use the second-order step


@dataclass
class Sample:
    index: int
    overrides: dict = field(default_factory=dict)        # parameter -> value
    copy_overrides: dict = field(default_factory=dict)   # copy name -> {parameter: value}


@dataclass
class SampleResult:
    index: int
    ok: bool
    reason: str = ""                          # why a sample failed (one line)
    frequencies: np.ndarray | None = None     # Hz, sorted
    shapes: np.ndarray | None = None          # (vars, modes)
    values: np.ndarray | None = None          # the outputs' numbers, outputs.Output.columns order


_CACHE: dict = {}   # Job -> Variants, one per worker process


def variants_for(job: Job):
    """The study's model, built once per process."""
    from .variants import Variants

    if job not in _CACHE:
        _CACHE.clear()
        _CACHE[job] = Variants(job.model, dict(job.overrides), job.without, job.temperature,
                               expected_variants=job.expected_variants)
    return _CACHE[job]


def run_sample(job: Job, sample: Sample) -> SampleResult:
    """One model of the study; a model error, a missing or unstable equilibrium is a fault."""
    from . import outputs as outs
    from .variants import mode_set

    try:
        model = variants_for(job).model(sample.overrides, sample.copy_overrides, as_built=job.as_built)
        modes = mode_set(model, job.losses)
        values = outs.evaluate(model, list(job.outputs))
    except SusError as exc:
        return SampleResult(sample.index, False, reason=_one_line(exc))
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        return SampleResult(sample.index, False, reason=f"{type(exc).__name__}: {_one_line(exc)}")
    return SampleResult(sample.index, True, frequencies=modes.frequencies, shapes=modes.shapes, values=values)


def run_batch(job: Job, samples: list[Sample]) -> list[SampleResult]:
    from ..api import limit_blas_threads

    limit_blas_threads()
    return [run_sample(job, s) for s in samples]


def _context():
    """Worker processes forked from a server that has imported sus already (forkserver, where
    POSIX has it): a new worker starts in milliseconds, not the second an import takes."""
    import multiprocessing

    if os.name != "posix":
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["sus_cli.api", "sus_cli.studies.executors", "sus_cli.studies.variants"])
    return context


def _one_line(exc) -> str:
    return " ".join(str(exc).split())


def batches(samples: list[Sample], size: int) -> list[list[Sample]]:
    return [samples[i:i + size] for i in range(0, len(samples), size)]


class InProcess:
    workers = 1

    def run(self, job: Job, samples: list[Sample]):
        for s in samples:
            yield run_sample(job, s)

    def close(self):
        pass


class LocalProcesses:
    """``workers`` local processes; batches of samples so that each task is worth sending."""

    def __init__(self, workers: int, task=None):
        self.workers = workers
        self.task = task or run_batch   # a module-level function (job, samples) -> results

    def run(self, job: Job, samples: list[Sample]):
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        size = max(1, min(20, len(samples) // (4 * self.workers) or 1))
        pending = batches(samples, size)
        context = _context()
        isolate = False
        while pending:
            if isolate:   # no batch finished last round: run one sample alone, in its own process
                sample, pending = pending[0][0], pending[1:]
                with ProcessPoolExecutor(1, mp_context=context) as pool:
                    try:
                        yield from pool.submit(self.task, job, [sample]).result()
                    except BrokenProcessPool:
                        yield SampleResult(sample.index, False,
                                           reason="the worker process died while running this sample")
                isolate = False
                continue
            broken, finished = [], 0
            with ProcessPoolExecutor(self.workers, mp_context=context) as pool:
                futures = {pool.submit(self.task, job, b): b for b in pending}
                for future in as_completed(futures):
                    try:
                        results = future.result()
                    except BrokenProcessPool:
                        broken.append(futures[future])
                        continue
                    finished += 1
                    yield from results
            # a worker died: every batch that did not finish runs again, one sample per task
            pending = [[s] for b in broken for s in b]
            isolate = bool(pending) and finished == 0

    def close(self):
        pass


class DaskCluster:
    """Runs on an existing dask.distributed scheduler at ``address``."""

    def __init__(self, address: str):
        try:
            from distributed import Client
        except ImportError:
            raise UsageError("--scheduler needs Dask: pip install 'dask[distributed]' (the studies extra)") from None
        try:
            self.client = Client(address, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise UsageError(f"--scheduler {address}: cannot connect ({_one_line(exc)})") from None
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))

    def run(self, job: Job, samples: list[Sample]):
        from distributed import as_completed

        size = max(1, min(20, len(samples) // (4 * self.workers) or 1))
        parts = batches(samples, size)
        futures = self.client.map(run_batch, [job] * len(parts), parts, pure=False)
        which = {f.key: b for f, b in zip(futures, parts)}
        for future in as_completed(futures):
            try:
                yield from future.result()
            except Exception as exc:   # a worker that died (KilledWorker) or a lost connection
                for s in which[future.key]:
                    yield SampleResult(s.index, False, reason=f"the Dask task failed: {_one_line(exc)}")

    def close(self):
        self.client.close()


SMALL_STUDY = 16   # samples: fewer run in this process by default (starting workers costs more)


def executor(workers: int | None = None, scheduler: str | None = None, samples: int | None = None):
    """The executor for ``--workers`` / ``--scheduler``; by default one process per core, or this
    process for a study of fewer than SMALL_STUDY samples."""
    if scheduler:
        return DaskCluster(scheduler)
    if workers is None:
        workers = 1 if samples is not None and samples < SMALL_STUDY else (os.cpu_count() or 1)
    if workers < 1:
        raise UsageError(f"--workers must be at least 1 (got {workers})")
    return InProcess() if workers == 1 else LocalProcesses(workers)
