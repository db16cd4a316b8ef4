"""A worker task for tests/test_studies.py that dies on sample 2, as a crashed worker process would."""

import os

from sus_cli.studies.executors import run_batch


def dying_batch(job, samples):
    if any(s.index == 2 for s in samples):
        os._exit(3)
    return run_batch(job, samples)
