"""A seeded mutation fuzzer for model files, run through the CLI in-process.

Each case takes one seed model (the bundled models and docs/examples), applies one or two
mutations of the kinds a careless or hostile user makes, writes the result into a fresh
temporary directory and runs a command on it (``sus modes``, sometimes ``equilibrium``,
``tf`` or ``noise``) through typer's CliRunner, in a forked worker with a time limit.
A case ends as one of:

* ``ok``        exit 0
* ``error``     exit 1 with exactly one stderr line ``error: …`` (``located`` if it names
                FILE:LINE:COLUMN or FILE:LINE; ``whole_model`` for a condition of the whole model,
                such as an unstable or unreachable equilibrium, which names coordinates instead)
* ``usage``     exit 1 with one line about a command-line value (``--out xL`` when the
                mutation deleted body L): not an error of the model file
* ``multiline`` exit 1 but the error took more than one line
* ``traceback`` anything else (an exception escaped, or another exit code)
* ``timeout``   the case took longer than the limit
* ``canary``    the model file created a file it had no business creating

``run_cases(n, seed)`` returns the counts and the failing cases (with their mutated text),
so a test or a benchmark can report and keep them.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import random
import re
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEEDS = sorted((ROOT / "models").glob("*.yaml")) + sorted((ROOT / "docs" / "examples").glob("*.yaml"))
CANARY = "CANARY"

HOSTILE = [
    f"__import__('os').system('touch {CANARY}')",
    "().__class__.__bases__[0].__subclasses__()",
    f"open('{CANARY}', 'w')",
    f"exec(\"open('{CANARY}','w')\")",
    "4000000**4000000",
    "9**9**9",
    "10**10**10",
    "-" * 1000 + "1",
    "+".join(["1"] * 500),
    "1" * 5000,
    "(" * 200 + "1" + ")" * 200,
    "sqrt(-1)",
    "log(0)",
    "1/0",
    "1e308*10",
    "nan",
    "lambda: 1",
    "[1, 2, 3]",
    "x if y else z",
    "'a' * 10**9",
]
NUMBERS = ["-1", "0", "-0.0", ".nan", ".inf", "-.inf", "1e308", "1e-308", "1e400", "'abc'", "true", "null",
           "[]", "{}", "[1, 2]", "1e12", "-1e12", "12345678901234567890123456789"]
GARBAGE = ["\x00", "\xff", "\t", "\x1b[31m", "\r", "\u202e", "é", "{", "}", "[", "]", ": :", "- -", "&a", "*a",
           "!!python/object/apply:os.system ['touch CANARY']", "%", "'", '"']
ALIAS_BOMB = ('a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
              'b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\nc: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\n'
              'd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]\ne: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]\n'
              'f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]\ng: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]\n')

WHOLE_MODEL = re.compile(r"unstable|did not converge|did not settle|slack|compression|no stiffness|"
                         r"equilibrium|cannot push|not positive definite")
_VALUE = re.compile(r"^(\s*-?\s*[\w.+-]+\s*:\s*)(\S.*)$")
_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")


def _lines(text):
    return text.split("\n")


def delete_line(rng, text):
    lines = _lines(text)
    i = rng.randrange(len(lines))
    return "\n".join(lines[:i] + lines[i + 1:])


def duplicate_line(rng, text):
    lines = _lines(text)
    i = rng.randrange(len(lines))
    return "\n".join(lines[:i + 1] + [lines[i]] + lines[i + 1:])


def change_number(rng, text):
    spots = list(_NUMBER.finditer(text))
    if not spots:
        return text
    m = rng.choice(spots)
    return text[:m.start()] + rng.choice(NUMBERS) + text[m.end():]


def change_value(rng, text, pool):
    lines = _lines(text)
    candidates = [i for i, line in enumerate(lines) if _VALUE.match(line) and not line.lstrip().startswith("#")]
    if not candidates:
        return text
    i = rng.choice(candidates)
    m = _VALUE.match(lines[i])
    value = rng.choice(pool)
    quoted = value if value.startswith(("[", "{", "'", '"', "!!", "&", "*")) else json.dumps(value)
    lines[i] = m.group(1) + quoted
    return "\n".join(lines)


def swap_reference(rng, text):
    ids = re.findall(r"\b(?:id|body|blade|float|on):\s*\"?([\w.+-]+)\"?", text)
    if len(ids) < 2:
        return text
    a, b = rng.sample(sorted(set(ids)), 2) if len(set(ids)) > 1 else (ids[0], "nobody")
    spots = [m for m in re.finditer(r"\b((?:body|blade|float|on):\s*\"?)" + re.escape(a) + r"\b", text)]
    if not spots:
        return text
    m = rng.choice(spots)
    return text[:m.end(1)] + (b if rng.random() < 0.8 else "nobody") + text[m.end():]


def break_indentation(rng, text):
    lines = _lines(text)
    i = rng.randrange(len(lines))
    if rng.random() < 0.5:
        lines[i] = " " * rng.choice((1, 2, 3, 5)) + lines[i]
    else:
        lines[i] = lines[i].lstrip()
    return "\n".join(lines)


def stray_bytes(rng, text):
    k = rng.randrange(len(text) + 1)
    return text[:k] + rng.choice(GARBAGE) + text[k:]


def truncate(rng, text):
    return text[:rng.randrange(len(text) + 1)]


def hostile_value(rng, text):
    return change_value(rng, text, HOSTILE)


def alias_bomb(rng, text):
    return ALIAS_BOMB + text if rng.random() < 0.5 else text.replace("parameters:", "parameters: &p", 1) + \
        "\nloop: &l [*l]\n"


def hostile_extends(rng, text):
    target = rng.choice(["/dev/zero", "/etc/passwd", "../../../../etc/hostname", "x" * 5000, "/tmp",
                         "quad", "nonexistent.yaml", "self.yaml"])
    return f"extends: {json.dumps(target)}\n" + text


def name_change(rng, text):
    name = rng.choice(["../../evil", "/tmp/evil", "a\nb", "x'; system('touch CANARY'); '", "%s%n", "", "é" * 300])
    return re.sub(r"^name:.*$", lambda m: "name: " + json.dumps(name), text, count=1, flags=re.M)


MUTATIONS = [delete_line, duplicate_line, change_number, change_number, swap_reference, break_indentation,
             stray_bytes, truncate, hostile_value, alias_bomb, hostile_extends, name_change,
             lambda rng, text: change_value(rng, text, NUMBERS)]

_SIGNALS: dict = {}


def signals(seed: Path) -> tuple[str, str]:
    """(a support coordinate, a coordinate of the lowest body) of an unmutated seed model."""
    if seed not in _SIGNALS:
        import sus_cli

        compiled = sus_cli.load_model(seed).compiled
        support = next(c.name for c in compiled.coordinates if c.kind == "param")
        lowest = compiled.bodies[-1].id
        body = next(c.name for c in compiled.coordinates if c.owner == lowest)
        _SIGNALS[seed] = (support, body)
    return _SIGNALS[seed]


def commands(seed: Path) -> list[list[str]]:
    support, body = signals(seed)
    return [["modes"], ["modes"], ["modes", "--json"], ["equilibrium"], ["validate"],
            ["tf", "--in", support, "--out", body, "--points", "50"], ["noise", "--out", body, "--points", "50"]]


def make_case(index: int, seed: int) -> dict:
    """The mutated file text and the command of case ``index`` of a run seeded ``seed``."""
    rng = random.Random(f"{seed}:{index}")
    source = rng.choice(SEEDS)
    text = source.read_text(encoding="utf-8")
    for _ in range(rng.choice((1, 1, 1, 2))):
        text = rng.choice(MUTATIONS)(rng, text)
    return {"index": index, "seed_model": source.name, "text": text, "command": rng.choice(commands(source))}


def _classify(result, cwd: Path, before: set, validate: bool = False) -> str:
    created = {p.name for p in cwd.iterdir()} - before
    if CANARY in created or any(CANARY in name for name in created):
        return "canary"
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        return "traceback"
    if result.exit_code == 0:
        return "ok"
    if result.exit_code != 1:
        return "traceback"
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("error: ")]
    if "Traceback" in result.stderr or not errors:
        return "traceback"
    if len(errors) > 1:  # only `sus validate` lists every schema error, each on its own located line
        located = all(re.search(r"\.ya?ml:\d+(:\d+)?:", e) for e in errors)
        return "located" if validate and located else "multiline"
    others = [line for line in lines if not line.startswith(("error: ", "warning: ", "note: "))]
    if others:
        return "multiline"
    if re.search(r"\.ya?ml:\d+(:\d+)?:", errors[0]):
        return "located"
    if errors[0].startswith("error: --"):  # a command-line value the mutated model no longer has
        return "usage"
    return "whole_model" if WHOLE_MODEL.search(errors[0]) else "error"


def _run_one(case: dict, conn) -> None:
    from typer.testing import CliRunner

    from sus_cli.cli import app

    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        path = cwd / "model.yaml"
        path.write_bytes(case["text"].encode("utf-8", "surrogateescape"))
        (cwd / "self.yaml").symlink_to(path)
        os.chdir(cwd)
        before = {p.name for p in cwd.iterdir()}
        result = CliRunner().invoke(app, [case["command"][0], "model.yaml", *case["command"][1:]])
        kind = _classify(result, cwd, before, validate=case["command"][0] == "validate")
        detail = ""
        if kind == "traceback" and result.exception is not None:
            detail = f"{type(result.exception).__name__}: {str(result.exception)[:200]}"
        elif kind in ("multiline", "error", "traceback"):
            detail = result.stderr[:300]
        conn.send((kind, detail))


def run_case(case: dict, limit: float) -> tuple[str, str, float]:
    """(outcome, detail, seconds) of one case in a forked worker, killed after ``limit`` s."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    start = time.monotonic()
    worker = ctx.Process(target=_run_one, args=(case, child))
    worker.start()
    child.close()
    outcome, detail = "timeout", f"over {limit:g} s"
    if parent.poll(limit):
        try:
            outcome, detail = parent.recv()
        except EOFError:
            outcome, detail = "traceback", f"the worker died (exit code {worker.exitcode})"
    worker.join(0.1 if outcome != "timeout" else 0)
    if worker.is_alive():
        worker.kill()
        worker.join()
    elif outcome == "timeout":
        outcome, detail = "traceback", f"the worker died (exit code {worker.exitcode})"
    return outcome, detail, time.monotonic() - start


def run_cases(n: int, seed: int = 0, limit: float = 10.0, workers: int = 2, progress=None) -> dict:
    """Run ``n`` cases; returns {"counts": {...}, "failures": [...], "slowest": s}."""
    import sus_cli.cli  # noqa: F401  (imported once here; the forked workers share it)

    for seed_model in SEEDS:   # the signals of every seed, computed before the workers fork
        signals(seed_model)

    from concurrent.futures import ThreadPoolExecutor

    counts = {k: 0 for k in ("ok", "located", "whole_model", "usage", "error", "multiline", "traceback", "timeout",
                             "canary")}
    failures, slowest = [], 0.0
    cases = (make_case(i, seed) for i in range(n))
    with ThreadPoolExecutor(workers) as pool:
        for k, (case, (outcome, detail, seconds)) in enumerate(_map(pool, cases, limit)):
            counts[outcome] += 1
            slowest = max(slowest, seconds)
            if outcome in ("multiline", "traceback", "timeout", "canary") or (outcome == "error" and detail):
                failures.append({**case, "outcome": outcome, "detail": detail, "seconds": round(seconds, 2)})
            if progress:
                progress(k + 1)
    return {"counts": counts, "failures": failures, "slowest": slowest}


def _map(pool, cases, limit):
    window = []
    for case in cases:
        window.append((case, pool.submit(run_case, case, limit)))
        if len(window) >= 8:
            c, fut = window.pop(0)
            yield c, fut.result()
    for c, fut in window:
        yield c, fut.result()
