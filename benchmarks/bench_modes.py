"""End-to-end speed of sus commands against the bare imports they cannot avoid.

Runs each command and the floor `python -c "import numpy, scipy.linalg, yaml, pydantic"`
alternately in fresh processes (so machine noise hits both alike) and reports, per command,
the ratio of medians (the targets of issue 14) and of the fastest runs (machine noise only
adds time). Targets: modes <= 1.3, tf, noise and export <= 1.5, plot <= 2.5. (``export``
writes the MATLAB script; ``export-mat``, not run by default, a .mat file through scipy.io.)

    python benchmarks/bench_modes.py [--repeats 15] [--model quad] [--commands modes,tf,noise,export,plot]
                                     [--compare OTHER_CHECKOUT]

With ``--compare``, each command also runs from another checkout of sus (its directory
first on PYTHONPATH), interleaved with this one, e.g. the code before a change.

sus loads OpenBLAS with one thread (sus_cli/api.py), which the floor does not: the floor is
also timed with ``OPENBLAS_NUM_THREADS=1`` ("bare imports, 1 BLAS thread"), so the part of
a ratio that is OpenBLAS's thread start-up (large on a loaded machine) can be told apart.
Each run's CPU time (user + system, from the child's resource usage) is reported too, as a
ratio to the 1-thread floor's: on a busy machine, where the wall times wait for the other
jobs, it is the steadier measure of what a command costs (a single-threaded process on an
idle machine takes as long as its CPU time, plus file reads from the page cache).

Output goes to /dev/null, as from a script, where the command tables draw themselves without
rich (report/text_table.py). ``--terminal`` gives each sus command a pseudo-terminal instead,
as a user at a shell has: rich is imported and draws the tables in colour (~40 ms more).
"""

from __future__ import annotations

import argparse
import os
import pty
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

# Measure what a user runs: byte-compiled modules. (Some machines set PYTHONDONTWRITEBYTECODE,
# which with an editable install recompiles all of sus_cli on every run; `pip install .`
# byte-compiles at install time.)
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
TARGETS = {"modes": 1.3, "tf": 1.5, "noise": 1.5, "export": 1.5, "export-mat": 1.5, "plot": 2.5}


def arguments(command: str, model: str, scratch: Path) -> list[str]:
    """The command line of each benchmarked command (the files go to a scratch folder)."""
    return {"modes": ["modes", model],
            "tf": ["tf", model, "--in", "x00", "--out", "x3"],
            "noise": ["noise", model, "--out", "x3"],
            "export": ["export", model, "-o", str(scratch / "ss.m"), "--force"],   # the README's MATLAB script
            "export-mat": ["export", model, "-o", str(scratch / "ss.mat"), "--force"],   # + scipy.io
            "plot": ["plot", model, "-o", str(scratch / "model.png"), "--force"]}[command]


def _drain(fd: int) -> None:
    """Read a pseudo-terminal until its other end closes (a full terminal would block the writer)."""
    try:
        while os.read(fd, 65536):
            pass
    except OSError:   # EIO: the child closed its end
        pass


def timed(cmd: list[str], env: dict = ENV, cpu: list | None = None, terminal: bool = False) -> float:
    """Wall seconds of one run; its CPU seconds (user + system) are appended to ``cpu``.
    ``terminal``: the command's standard output is a pseudo-terminal (read and discarded)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    if terminal:
        master, slave = pty.openpty()
        reader = threading.Thread(target=_drain, args=(master,))
        reader.start()
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=slave, stderr=subprocess.DEVNULL, env=env)
        wall = time.perf_counter() - start
        os.close(slave)
        reader.join()
        os.close(master)
    else:
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if cpu is not None:
        cpu.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--model", default="quad")
    parser.add_argument("--commands", default="modes,tf,noise,export,plot")
    parser.add_argument("--compare", metavar="DIR", help="another checkout of sus, timed alongside")
    parser.add_argument("--terminal", action="store_true",
                        help="sus's output on a pseudo-terminal (rich draws the tables) instead of /dev/null")
    args = parser.parse_args()
    sus = shutil.which("sus")
    prefix = [sus] if sus else [sys.executable, "-m", "sus_cli.cli"]
    floor_cmd = [sys.executable, "-c", "import numpy, scipy.linalg, yaml, pydantic"]
    commands = args.commands.split(",")
    other = {**ENV, "PYTHONPATH": os.pathsep.join([str(Path(args.compare).resolve()), ENV.get("PYTHONPATH", "")])} \
        if args.compare else None
    with tempfile.TemporaryDirectory(prefix="sus-bench-") as scratch:
        cmds = {c: prefix + arguments(c, args.model, Path(scratch)) for c in commands}
        for cmd in [*cmds.values(), floor_cmd]:
            timed(cmd, terminal=args.terminal and cmd is not floor_cmd)  # warm the file and bytecode caches
            if other:
                timed(cmd, other, terminal=args.terminal)
        one_thread = {**ENV, "OPENBLAS_NUM_THREADS": "1"}
        times = {c: [] for c in [*commands, *(f"{c} (compared)" for c in commands if other), "floor", "floor1"]}
        cpu = {c: [] for c in times}
        for _ in range(args.repeats):
            for c in commands:   # the floor between every two commands: each ratio is of neighbours
                times[c].append(timed(cmds[c], cpu=cpu[c], terminal=args.terminal))
                times["floor"].append(timed(floor_cmd, cpu=cpu["floor"]))
                times["floor1"].append(timed(floor_cmd, one_thread, cpu=cpu["floor1"]))
                if other:
                    times[f"{c} (compared)"].append(timed(cmds[c], other, cpu=cpu[f"{c} (compared)"],
                                                          terminal=args.terminal))
    f, f0 = statistics.median(times["floor"]), min(times["floor"])
    g, g0 = statistics.median(times["floor1"]), min(times["floor1"])
    where = "a pseudo-terminal" if args.terminal else "/dev/null"
    print(f"{args.repeats} runs of each, load average {os.getloadavg()[0]:.1f}; {' '.join(prefix[-1:])} ...,"
          f" output to {where}")
    print(f"{'bare imports':24s} median {f * 1e3:4.0f} ms, fastest {f0 * 1e3:4.0f} ms")
    print(f"{'  with 1 BLAS thread':24s} median {g * 1e3:4.0f} ms, fastest {g0 * 1e3:4.0f} ms")
    for c in commands:
        for label in [c] + ([f"{c} (compared)"] if other else []):
            s, s0 = statistics.median(times[label]), min(times[label])
            print(f"{'sus ' + label:24s} median {s * 1e3:4.0f} ms, fastest {s0 * 1e3:4.0f} ms;"
                  f" ratio of medians {s / f:.2f} (target <= {TARGETS[c]}), of fastest runs {s0 / f0:.2f};"
                  f" to the 1-thread floor {s / g:.2f} / {s0 / g0:.2f}")
    # CPU time is what the process itself spent, whatever else runs: on a busy machine it is the
    # steadier measure (against the 1-thread floor: OpenBLAS's idle threads spin in the other)
    c1 = statistics.median(cpu["floor1"])
    print(f"CPU time (user + system), medians: bare imports with 1 BLAS thread {c1 * 1e3:4.0f} ms")
    for c in commands:
        for label in [c] + ([f"{c} (compared)"] if other else []):
            s = statistics.median(cpu[label])
            print(f"{'  sus ' + label:24s} {s * 1e3:4.0f} ms, ratio {s / c1:.2f}")

if __name__ == "__main__":
    main()
