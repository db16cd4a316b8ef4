"""End-to-end speed of `sus modes quad` against the bare imports it cannot avoid.

Runs both commands alternately in fresh processes (so machine noise hits both alike)
and reports the ratio of the fastest runs (machine noise only adds time) and of medians. The floor is
`python -c "import numpy, scipy.linalg, yaml, pydantic"`; the target ratio is <= 2.0.

    python benchmarks/bench_modes.py [--repeats 15] [--model quad]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time


# Measure what a user runs: byte-compiled modules. (Some machines set PYTHONDONTWRITEBYTECODE,
# which with an editable install recompiles all of sus_cli on every run; `pip install .`
# byte-compiles at install time.)
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def timed(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=ENV)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--model", default="quad")
    args = parser.parse_args()
    sus = shutil.which("sus")
    sus_cmd = [sus, "modes", args.model] if sus else [sys.executable, "-m", "sus_cli.cli", "modes", args.model]
    floor_cmd = [sys.executable, "-c", "import numpy, scipy.linalg, yaml, pydantic"]
    timed(sus_cmd)  # warm the file and bytecode caches
    timed(floor_cmd)
    sus_times, floor_times = [], []
    for _ in range(args.repeats):
        sus_times.append(timed(sus_cmd))
        floor_times.append(timed(floor_cmd))
    s, f = statistics.median(sus_times), statistics.median(floor_times)
    s0, f0 = min(sus_times), min(floor_times)
    print(f"sus modes {args.model}: median {s * 1e3:.0f} ms, fastest {s0 * 1e3:.0f} ms over {args.repeats} runs")
    print(f"bare imports:   median {f * 1e3:.0f} ms, fastest {f0 * 1e3:.0f} ms")
    # machine noise only adds time, so the fastest runs are the steadier estimate of each cost
    print(f"ratio of fastest runs: {s0 / f0:.2f} (target <= 2.0); of medians: {s / f:.2f}")


if __name__ == "__main__":
    main()
