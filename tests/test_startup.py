"""What a command's start loads (no timing here: benchmarks/bench_modes.py measures it).

BLAS is limited to one thread without threadpoolctl when sus is imported before numpy (the
limit is put in the environment while OpenBLAS loads, then the environment is restored),
and with it otherwise (tests/test_studies.py, test_blas_is_single_threaded); a plain
command loads none of the heavy modules it does not use.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _python(code: str, **env) -> str:
    base = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         env={**base, "PYTHONPATH": str(ROOT), **env})
    assert run.returncode == 0, run.stderr
    return run.stdout.strip().splitlines()[-1]


BLAS_CHECK = ("import os, sys, json\nimport sus_cli\nloaded = 'threadpoolctl' in sys.modules\n"
              "env = os.environ.get('OPENBLAS_NUM_THREADS')\nfrom threadpoolctl import threadpool_info\n"
              "print(json.dumps([loaded, env, [i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas']]))")


@pytest.mark.parametrize("preset", [None, "3"])
def test_blas_is_limited_when_it_loads_and_the_environment_is_kept(preset):
    loaded, env, threads = json.loads(_python(BLAS_CHECK, **({"OPENBLAS_NUM_THREADS": preset} if preset else {})))
    assert threads and all(t == 1 for t in threads)
    assert env == preset          # what the user had (or nothing) is left as it was
    assert not loaded             # the limit cost nothing: threadpoolctl was not needed


def test_a_plain_command_loads_only_what_it_uses():
    heavy = ["matplotlib", "scipy.sparse", "scipy.optimize", "pydantic.main", "typer._adapters", "threadpoolctl",
             "rich"]
    code = ("import sys\nfrom sus_cli.cli import app\nfor args in (['modes', 'toy', '--json'], ['modes', 'toy']):\n"
            "    try:\n        app(args)\n    except SystemExit:\n        pass\n"
            f"print('loaded:', *[m for m in {heavy!r} if m in sys.modules])")
    assert _python(code) == "loaded:"


def _commands():
    from typer.main import get_command_name

    from sus_cli.cli import app

    return [c.name or get_command_name(c.callback.__name__) for c in app.registered_commands] + \
        [g.name for g in app.registered_groups]


RUNS = [[name, "--help"] for name in _commands()] + [
    ["modes", "toy", "--json"], ["modes", "toy", "--threshold", "x"], ["modes", "toy", "--bogus"], ["tf", "toy"],
    ["validate", "toy"], ["export", "toy", "--format", "bogus"], ["import", "sumcon", "--help"],
    ["import", "sumcon", "model.txt"], ["import"], ["mode", "toy"], ["--version"], [], ["--help"]]


@pytest.mark.parametrize("args", RUNS, ids=" ".join)
def test_the_narrowed_app_runs_as_the_whole_app(args):
    """sus_cli/cli/lazy.py: the app with only the command being run says and does the same."""
    from typer.testing import CliRunner

    from sus_cli.cli import app
    from sus_cli.cli.lazy import narrowed

    one = narrowed(app, args)
    if args and args[0] in _commands():
        assert len(one.registered_commands) + len(one.registered_groups) == 1   # it was narrowed
    whole, narrow = CliRunner().invoke(app, args), CliRunner().invoke(one, args)
    assert (narrow.exit_code, narrow.output) == (whole.exit_code, whole.output)


def test_the_bundled_models_are_found_where_importlib_resources_says():
    """model/files.py finds the packaged folder from its own path (importlib.resources' first call
    costs ~5 ms of every start): the same models as importlib.resources and the checkout's folder."""
    from importlib import resources

    from sus_cli.model.files import bundled_models

    folders = [Path(str(resources.files("sus_cli"))) / "models", ROOT / "models"]
    expected = {}
    for folder in (f for f in folders if f.is_dir()):
        for path in sorted(folder.glob("*.yaml")):
            expected.setdefault(path.stem, path.resolve())
    assert {k: v.resolve() for k, v in bundled_models().items()} == expected and "quad" in expected


GC_REPORT = ("import atexit, gc, sys\n"
             "atexit.register(lambda: print('gc:', gc.isenabled(), gc.get_freeze_count(), file=sys.stderr))\n")


def _gc_state(tmp_path, args):
    """(collector on at exit, objects frozen) of a process, reported by a sitecustomize at exit."""
    (tmp_path / "sitecustomize.py").write_text(GC_REPORT)
    base = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    run = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path,
                         env={**base, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])})
    assert run.returncode == 0, run.stderr
    line = [x for x in run.stderr.splitlines() if x.startswith("gc:")][-1].split()
    return line[1] == "True", int(line[2])


def test_the_command_freezes_what_its_imports_made_and_a_library_import_does_not(tmp_path):
    """sus_cli/__init__.py pauses the cyclic collector for the import; only the sus command then
    leaves the imported objects out of later collections (gc.freeze). The collector is on after."""
    on, frozen = _gc_state(tmp_path, [sys.executable, "-m", "sus_cli.cli", "modes", "toy", "--json"])
    assert on and frozen > 10_000
    script = Path(sys.executable).parent / "sus"
    if script.exists():   # the console script (an installed sus)
        on, frozen = _gc_state(tmp_path, [str(script), "modes", "toy", "--json"])
        assert on and frozen > 10_000
    for code in ("import sus_cli; sus_cli.load_model('toy').modes()", "import numpy; import sus_cli.cli"):
        assert _gc_state(tmp_path, [sys.executable, "-c", code]) == (True, 0)
