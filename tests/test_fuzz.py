"""Mutated model files never crash, hang, run code or leave a multi-line error (tests/fuzzing.py).

A few hundred seeded cases per run, the same every time; ``python benchmarks/fuzz.py`` runs
10⁴ and writes docs/reliability.md. A failure prints the case (seed model, command and the
mutated text) so it can become a regression test of its own.
"""

import pytest

from fuzzing import run_cases

CASES = 300
SEED = 20261215


@pytest.fixture(scope="module")
def outcome():
    return run_cases(CASES, seed=SEED, limit=10.0)


def _show(failures, kinds):
    picked = [f for f in failures if f["outcome"] in kinds][:3]
    return "\n\n".join(f"case {f['index']} ({f['seed_model']}, sus {' '.join(f['command'])}): {f['outcome']} "
                       f"{f['detail']}\n--- mutated file ---\n{f['text'][:1500]}" for f in picked)


def test_no_traceback_hang_or_canary(outcome):
    counts = outcome["counts"]
    assert sum(counts.values()) == CASES
    bad = counts["traceback"] + counts["timeout"] + counts["canary"]
    assert bad == 0, f"{counts}\n" + _show(outcome["failures"], ("traceback", "timeout", "canary"))


def test_every_error_is_one_line(outcome):
    assert outcome["counts"]["multiline"] == 0, _show(outcome["failures"], ("multiline",))


def test_errors_name_file_line_and_column(outcome):
    counts = outcome["counts"]
    errors = counts["located"] + counts["error"]
    assert errors > CASES // 4          # the mutations do produce errors
    assert counts["located"] >= 0.99 * errors, f"{counts}\n" + _show(outcome["failures"], ("error",))
