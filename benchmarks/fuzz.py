"""Run the model-file fuzzer (tests/fuzzing.py) at scale and write docs/reliability.md.

    python benchmarks/fuzz.py [--cases 10000] [--seed 1] [--limit 10] [--workers 2] [--no-write]

Each case is a seeded mutation of a bundled model or docs/examples model, run through the
CLI in a forked worker with a time limit. The goals: 0 tracebacks, 0 runs over the limit,
0 canary files, every error one line, at least 99 % of the errors with file:line:column
(the rest: whole-model conditions, counted apart).
"""

from __future__ import annotations

import argparse
import collections
import datetime
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HISTORY = "## History"  # docs/reliability.md from this heading on is written by hand
sys.path.insert(0, str(ROOT / "tests"))

from fuzzing import run_cases  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--limit", type=float, default=10.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-write", action="store_true", help="print only; leave docs/reliability.md alone")
    parser.add_argument("--failures", metavar="FILE.json", help="also write every failing case (text, command) here")
    args = parser.parse_args()
    start = time.monotonic()

    def progress(k):
        if k % 500 == 0:
            print(f"{k} cases, {time.monotonic() - start:.0f} s", file=sys.stderr)

    result = run_cases(args.cases, seed=args.seed, limit=args.limit, workers=args.workers, progress=progress)
    elapsed = time.monotonic() - start
    counts = result["counts"]
    errors = counts["located"] + counts["error"]
    located = counts["located"] / errors if errors else 1.0
    kinds = collections.Counter((f["outcome"], f["detail"].split(":")[0][:70]) for f in result["failures"])
    lines = [f"| {outcome} | {detail or '–'} | {n} |" for (outcome, detail), n in kinds.most_common(15)]
    load = os.getloadavg()[0]
    report = f"""# Reliability: the model-file fuzzer

`python benchmarks/fuzz.py` runs seeded mutations of the bundled models and docs/examples
(deleted and duplicated lines, numbers turned negative, zero, NaN, infinite, huge or into
strings, swapped references, broken indentation, stray and undecodable bytes, truncation,
hostile expressions and YAML aliases, hostile `extends:` targets and model names) through
the CLI, each case in a forked worker with a {args.limit:g} s limit, and counts how each ends
(`tests/fuzzing.py` says how a case is classified). `tests/test_fuzz.py` runs 300 of them in
every test run with the same goals.

Last run: {datetime.date.today().isoformat()}, {args.cases} cases, seed {args.seed}, {elapsed:.0f} s on
{args.workers} workers (load average {load:.1f} at the end); the slowest case took {result['slowest']:.1f} s.

| outcome | cases | goal |
|---|---|---|
| exit 0 | {counts['ok']} | |
| error with file:line:column | {counts['located']} | |
| error of the whole model (unstable, …; names coordinates) | {counts['whole_model']} | |
| error about a command-line value (a coordinate the mutation removed) | {counts['usage']} | |
| error without a location | {counts['error']} | ≤ 1 % of located + unlocated ({100 * (1 - located):.2f} %) |
| error on more than one line | {counts['multiline']} | 0 |
| traceback | {counts['traceback']} | 0 |
| over {args.limit:g} s | {counts['timeout']} | 0 |
| a canary file created | {counts['canary']} | 0 |

What the failures were (outcome, first words of the message; up to 15 kinds):

| outcome | detail | cases |
|---|---|---|
{chr(10).join(lines) if lines else '| – | none | 0 |'}
"""
    print(report)
    if args.failures:
        import json

        Path(args.failures).write_text(json.dumps(result["failures"], indent=1), encoding="utf-8")
    if not args.no_write:
        page = ROOT / "docs" / "reliability.md"
        # The hand-written history below the marker survives a new run.
        old = page.read_text(encoding="utf-8") if page.exists() else ""
        history = old[old.index(HISTORY):] if HISTORY in old else ""
        page.write_text(report + ("\n" + history if history else ""), encoding="utf-8")
        print("wrote docs/reliability.md", file=sys.stderr)


if __name__ == "__main__":
    main()
