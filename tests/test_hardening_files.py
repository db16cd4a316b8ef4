"""Hardening of the file writers: no clobbering even under a race, one-line errors without
debris for every way a write can fail, default names that stay in the working directory,
inert exports of hostile model text, and quiet closed pipes."""

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sus_cli.cli import app
from sus_cli.errors import UsageError
from sus_cli.report import export, files
from sus_cli.report.files import check_writable, safe_stem, write_atomic

ROOT = Path(__file__).resolve().parents[1]
CONTENTS = [b"new\n", "new\n", lambda p: Path(p).write_bytes(b"new\n")]


def listing(directory):
    return sorted(p.name for p in Path(directory).iterdir())


def one_line(exc_or_text):
    text = str(exc_or_text)
    assert "\n" not in text.strip() and "\r" not in text, text
    return text


# --- the race: a file that appears between the check and the publish ------------------

@pytest.fixture
def intruder(monkeypatch):
    """Make a file appear at the target right after write_atomic checked it."""
    real = files.check_writable

    def check_then_intrude(path, force=False):
        out = real(path, force)
        Path(path).write_text("the intruder's content\n")
        return out

    monkeypatch.setattr(files, "check_writable", check_then_intrude)


@pytest.fixture(params=["link", "no hard links"])
def publish(request, monkeypatch):
    """Both ways of publishing without force: os.link, and O_EXCL where links are refused."""
    if request.param == "no hard links":
        def no_link(src, dst, *a, **k):
            raise PermissionError(errno.EPERM, "Operation not permitted")

        monkeypatch.setattr(os, "link", no_link)
    return request.param


@pytest.mark.parametrize("content", CONTENTS)
def test_race_never_clobbers_the_file_that_appeared(tmp_path, intruder, publish, content):
    path = tmp_path / "out.csv"
    with pytest.raises(UsageError, match="exists") as info:
        write_atomic(path, content)
    one_line(info.value)
    assert path.read_text() == "the intruder's content\n"
    assert listing(tmp_path) == ["out.csv"]


def test_race_with_force_replaces(tmp_path, intruder):
    path = tmp_path / "out.csv"
    write_atomic(path, "new\n", force=True)
    assert path.read_text() == "new\n" and listing(tmp_path) == ["out.csv"]


@pytest.mark.parametrize("content", CONTENTS)
def test_new_file_without_hard_links(tmp_path, publish, content):
    path = tmp_path / "out.csv"
    write_atomic(path, content)
    assert path.read_bytes() == b"new\n" and listing(tmp_path) == ["out.csv"]
    mode = path.stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask          # an ordinary file, not the 0600 of a temp file


def test_fallback_write_failure_takes_back_its_partial_file(tmp_path, publish, monkeypatch):
    if publish == "link":
        pytest.skip("only the O_EXCL fallback copies")
    real_fsync = os.fsync
    calls = []

    def fsync(fd):
        calls.append(fd)
        if len(calls) == 2:   # the first syncs the temp file, the second the published copy
            raise OSError(errno.ENOSPC, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    with pytest.raises(UsageError, match="No space left on device"):
        write_atomic(tmp_path / "out.csv", "new\n")
    assert listing(tmp_path) == []


def test_dangling_symlink_counts_as_existing(tmp_path):
    link = tmp_path / "out.m"
    link.symlink_to(tmp_path / "nowhere.m")
    with pytest.raises(UsageError, match="exists"):
        check_writable(link)
    with pytest.raises(UsageError, match="exists"):
        write_atomic(link, "new\n")
    assert link.is_symlink() and not (tmp_path / "nowhere.m").exists()
    assert listing(tmp_path) == ["out.m"]


def test_dangling_symlink_appearing_in_the_race(tmp_path, monkeypatch, publish):
    real = files.check_writable
    path = tmp_path / "out.m"

    def check_then_link(p, force=False):
        out = real(p, force)
        path.symlink_to(tmp_path / "nowhere.m")
        return out

    monkeypatch.setattr(files, "check_writable", check_then_link)
    with pytest.raises(UsageError, match="exists"):
        write_atomic(path, "new\n")
    assert path.is_symlink() and not (tmp_path / "nowhere.m").exists()
    assert listing(tmp_path) == ["out.m"]


def test_force_replaces_a_symlink_not_its_target(tmp_path):
    target = tmp_path / "theirs.txt"
    target.write_text("not yours\n")
    link = tmp_path / "out.txt"
    link.symlink_to(target)
    write_atomic(link, "new\n", force=True)
    assert not link.is_symlink() and link.read_text() == "new\n"
    assert target.read_text() == "not yours\n"


# --- every failure is one line, without debris -----------------------------------------

def enospc(monkeypatch, what="write"):
    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, what, full)


@pytest.mark.parametrize("what", ["write", "fsync"])
@pytest.mark.parametrize("force", [False, True])
def test_full_disk(tmp_path, monkeypatch, what, force):
    path = tmp_path / "old.m" if force else tmp_path / "new.m"
    if force:
        path.write_text("% a good old export\n")
    enospc(monkeypatch, what)
    with pytest.raises(UsageError, match=r"cannot write .*: No space left on device$") as info:
        write_atomic(path, "x" * 100_000, force=force)
    one_line(info.value)
    assert isinstance(info.value, OSError) and info.value.errno == errno.ENOSPC
    assert listing(tmp_path) == (["old.m"] if force else [])
    if force:
        assert path.read_text() == "% a good old export\n"


def test_full_disk_inside_a_renderer(tmp_path):
    def renderer(p):
        Path(p).write_bytes(b"half a picture")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(UsageError, match="No space left on device"):
        write_atomic(tmp_path / "pic.png", renderer)
    assert listing(tmp_path) == []


@pytest.fixture
def read_only(tmp_path, monkeypatch):
    """A directory nobody may create files in (faked: the tests may run as root)."""
    directory = tmp_path / "ro"
    directory.mkdir()
    (directory / "old.csv").write_text("old\n")
    real_open, real_access = os.open, os.access

    def guarded_open(path, flags, *args, **kwargs):
        if Path(path).parent == directory and flags & os.O_CREAT:
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real_open(path, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", guarded_open)
    return directory, real_access


def test_read_only_directory(read_only, monkeypatch):
    directory, real_access = read_only
    for name, force in (("new.csv", False), ("old.csv", True)):
        with pytest.raises(UsageError, match="permission denied") as info:
            write_atomic(directory / name, "new\n", force=force)
        one_line(info.value)
    # and the early check, where the OS says so (os.access)
    monkeypatch.setattr(os, "access", lambda p, mode, **k: Path(p) != directory and real_access(p, mode))
    with pytest.raises(UsageError, match="permission denied"):
        check_writable(directory / "new.csv")
    assert listing(directory) == ["old.csv"] and (directory / "old.csv").read_text() == "old\n"


@pytest.mark.parametrize("force", [False, True])
def test_directory_as_target(tmp_path, force):
    (tmp_path / "d").mkdir()
    with pytest.raises(UsageError, match="is a directory") as info:
        write_atomic(tmp_path / "d", "x", force=force)
    one_line(info.value)
    assert listing(tmp_path) == ["d"] and listing(tmp_path / "d") == []


@pytest.mark.parametrize("force", [False, True])
def test_directory_appearing_in_the_race(tmp_path, monkeypatch, force):
    real = files.check_writable
    path = tmp_path / "out.csv"

    def check_then_mkdir(p, force=False):
        out = real(p, force)
        path.mkdir()
        (path / "inside").write_text("keep\n")
        return out

    monkeypatch.setattr(files, "check_writable", check_then_mkdir)
    with pytest.raises(UsageError, match="is a directory" if force else "exists"):
        write_atomic(path, "new\n", force=force)
    assert listing(tmp_path) == ["out.csv"] and (path / "inside").read_text() == "keep\n"


def test_missing_directory_and_a_file_as_directory(tmp_path):
    with pytest.raises(UsageError, match="no such directory"):
        write_atomic(tmp_path / "nowhere" / "out.csv", "x", force=True)
    (tmp_path / "file").write_text("x")
    with pytest.raises(UsageError, match="is not a directory"):
        write_atomic(tmp_path / "file" / "out.csv", "x", force=True)
    assert listing(tmp_path) == ["file"]


def test_directory_vanishing_during_the_write(tmp_path):
    directory = tmp_path / "d"
    directory.mkdir()

    def renderer(p):
        Path(p).unlink()
        directory.rmdir()

    with pytest.raises(UsageError, match="no such directory") as info:
        write_atomic(directory / "pic.png", renderer)
    one_line(info.value)


def test_a_newline_in_the_file_name_stays_one_line(tmp_path):
    with pytest.raises(UsageError) as info:
        write_atomic(tmp_path / "no\nsuch" / "a\nb.csv", "x")
    one_line(info.value)


def test_long_names_leave_room_for_the_temp_file(tmp_path):
    path = tmp_path / ("x" * 250 + ".csv")
    write_atomic(path, "ok\n")
    assert listing(tmp_path) == [path.name]


# --- the same failures through the command line ----------------------------------------

LOSSY = """\
name: "../../evil\\nname"
description: "x'); system('touch PWNED'); %"
temperature: 290
materials:
  steel: {youngs_modulus: 2.0e11, loss_angle: 1e-3}
losses:
  bend: {structural: true}
bodies:
  - {id: 1, mass: 1.0, inertia: [1e-3, 1e-3, 1e-3], position: [0, 0, -0.5]}
wires:
  - name: w
    from: {body: "00"}
    to: {body: 1}
    material: steel
    radius: 1e-4
    length: {loaded: 0.5}
    torsion: false
    bending: from
    loss: {bending: bend}
"""


@pytest.fixture
def work(tmp_path, monkeypatch):
    """An empty working directory with a hostile-named lossy pendulum beside it."""
    model = tmp_path / "model.yaml"
    model.write_text(LOSSY)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    return model, cwd


# the file option of each writing command, as (arguments before FILE, suffix)
WRITERS = {
    "export": (["export", "{model}", "-o"], ".m"),
    "export-mat": (["export", "{model}", "-o"], ".mat"),
    "plot": (["plot", "{model}", "-o"], ".png"),
    "plot-animate": (["plot", "{model}", "--mode", "4", "-o", "pic.png", "--animate"], ".gif"),
    "tf-csv": (["tf", "{model}", "--in", "x00", "--out", "x1", "--points", "50", "--csv"], ".csv"),
    "tf-plot": (["tf", "{model}", "--in", "x00", "--out", "x1", "--points", "50", "--plot"], ".png"),
    "noise-csv": (["noise", "{model}", "--out", "x1", "--points", "50", "--csv"], ".csv"),
    "noise-plot": (["noise", "{model}", "--out", "x1", "--points", "50", "--plot"], ".png"),
}


def invoke(model, writer, target, *extra):
    args, _ = WRITERS[writer]
    argv = [a.format(model=model) for a in args] + [str(target), *extra]
    return CliRunner().invoke(app, argv)


def assert_one_error(result, pattern=None):
    assert result.exit_code == 1, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.stdout + result.stderr
    if pattern:
        assert pattern in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("writer", WRITERS)
def test_cli_failures_are_one_line_without_debris(work, monkeypatch, writer):
    model, cwd = work
    suffix = WRITERS[writer][1]
    # a missing directory, a directory as target (with and without --force)
    assert_one_error(invoke(model, writer, cwd / "nowhere" / f"out{suffix}"), "no such directory")
    (cwd / f"dir{suffix}").mkdir()
    for extra in ((), ("--force",)):
        assert_one_error(invoke(model, writer, cwd / f"dir{suffix}", *extra), "is a directory")
    # an existing file without --force
    old = cwd / f"old{suffix}"
    old.write_bytes(b"the user's file")
    assert_one_error(invoke(model, writer, old), "use --force to overwrite it")
    # a full disk while writing over it with --force (fsync: every kind of content syncs)
    enospc(monkeypatch, "fsync")
    assert_one_error(invoke(model, writer, old, "--force"), "No space left on device")
    monkeypatch.undo()
    monkeypatch.chdir(cwd)
    assert old.read_bytes() == b"the user's file"
    assert listing(cwd) == sorted([f"dir{suffix}", f"old{suffix}"])


@pytest.mark.parametrize("writer", ["export", "tf-csv", "noise-plot", "plot"])
def test_cli_read_only_directory(work, monkeypatch, writer):
    model, cwd = work
    directory = cwd / "ro"
    directory.mkdir()
    real_open = os.open

    def guarded_open(path, flags, *args, **kwargs):
        if Path(path).parent == directory and flags & os.O_CREAT:
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real_open(path, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", guarded_open)
    assert_one_error(invoke(model, writer, directory / f"out{WRITERS[writer][1]}"), "permission denied")
    assert listing(directory) == []


def test_cli_race_keeps_the_intruder(work, intruder):
    model, cwd = work
    result = invoke(model, "tf-csv", cwd / "tf.csv")
    assert_one_error(result, "exists")
    assert (cwd / "tf.csv").read_text() == "the intruder's content\n"
    assert listing(cwd) == ["tf.csv"]


# --- default names ----------------------------------------------------------------------

@pytest.mark.parametrize("text, stem", [
    ("quad", "quad"), ("quad lite", "quad_lite"), ("quad-lite.v2", "quad-lite.v2"),
    ("../../x", "x"), ("/tmp/evil", "tmp_evil"), ("a/../b", "a_b"), ("..\\..\\win", "win"),
    ("two\nlines", "two_lines"), ("nul\0byte", "nul_byte"), (".hidden", "hidden"), ("-rf", "rf"),
    ("a..b", "a.b"), ("trailing.", "trailing"), ("ü-mass", "mass"), ("x_", "x"), ("CON", "_CON"),
    ("", "model"), ("..", "model"), ("/", "model"), ("\n\0", "model"), ("äöü", "model"), ("...", "model"),
    ("_", "model"),
])
def test_safe_stem(text, stem):
    assert safe_stem(text) == stem


@pytest.mark.parametrize("text", ["a" * 10_000, "../" * 500 + "x", "x/" * 300, "\n" * 300 + "y", "é" * 300])
def test_safe_stem_is_a_short_plain_name(text, tmp_path):
    stem = safe_stem(text)
    assert 0 < len(stem) <= 100
    assert Path(stem).name == stem and stem not in (".", "..") and not stem.startswith((".", "-"))
    assert (tmp_path / stem).resolve().parent == tmp_path.resolve()


def test_safe_stem_fallback():
    assert safe_stem("///", fallback="picture") == "picture"


@pytest.mark.parametrize("name", ["../../x", "/tmp/evil", "a" * 300, "", "..", "end", "\n\0"])
def test_default_stem_is_safe(name):
    import re

    stem = export.default_stem(name)
    assert re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,59}_ss", stem), stem
    assert len(stem) <= 63


def test_cli_default_names_stay_here(work):
    model, cwd = work
    runner = CliRunner()
    result = runner.invoke(app, ["plot", str(model)])
    assert result.exit_code == 0, result.stderr
    result = runner.invoke(app, ["export", str(model), "--format", "json", "--format", "matlab"])
    assert result.exit_code == 0, result.stderr
    assert listing(cwd) == ["evil_name.png", "evil_name_ss.json", "evil_name_ss.m"]
    assert listing(cwd.parent) == ["cwd", "model.yaml"]


# --- hostile text in exports is inert and round-trips ------------------------------------

HOSTILE = {
    "name": "evil'\n); system('touch PWNED_NAME'); %{\n",
    "description": "100% \"quoted\"; system(\"touch PWNED_DESC\") \r\n%}\n unicode: äöü ✓ 日本",
    "output": "x'; system('touch PWNED_SIGNAL'); '%\n",
    "input": "näme\"; eval('system(\"touch PWNED_IN\")')",
}


@pytest.fixture(scope="module")
def hostile_export():
    import sus_cli

    model = sus_cli.load_model("toy")
    ss = model.state_space()
    model.compiled.name = HOSTILE["name"]
    model.compiled.description = HOSTILE["description"]
    ss.outputs = list(ss.outputs)
    ss.outputs[0] = HOSTILE["output"]
    ss.inputs = list(ss.inputs)
    ss.inputs[0] = HOSTILE["input"]
    return model, ss


def test_hostile_octave_script_executes_nothing(hostile_export, tmp_path):
    import shutil

    octave = shutil.which("octave-cli") or shutil.which("octave")
    if octave is None:
        pytest.skip("no octave")
    model, ss = hostile_export
    path = tmp_path / (export.default_stem(HOSTILE["name"]) + ".m")
    assert path.name == "evil_system_touch_PWNED_NAME_ss.m"
    export.write_matlab(path, ss, model)
    run = subprocess.run([octave, "--no-gui", "--quiet", "--norc", "--eval",
                          f"cd('{tmp_path}'); {path.stem}; disp(size(A, 1)); "
                          "printf('%s|%s\\n', OutputName{1}, InputName{1})"],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    if "control" in run.stderr and run.returncode != 0:
        pytest.skip("octave without the control package")
    assert run.returncode == 0, run.stderr
    assert not list(tmp_path.glob("PWNED*")), run.stdout
    assert listing(tmp_path) == [path.name]
    # the names arrive as data (control characters as spaces, quotes as they were)
    last = run.stdout.strip().splitlines()[-1]
    assert last == (HOSTILE["output"].replace("\n", " ") + "|" + HOSTILE["input"]), run.stdout


def test_hostile_names_round_trip_json_mat_npz(hostile_export, tmp_path):
    import scipy.io

    model, ss = hostile_export
    export.write_json(tmp_path / "s.json", ss, model)
    data = json.loads((tmp_path / "s.json").read_text(encoding="utf-8"))
    assert data["model"] == HOSTILE["name"] and data["description"] == HOSTILE["description"]
    assert data["OutputName"][0] == HOSTILE["output"] and data["InputName"][0] == HOSTILE["input"]

    export.write_npz(tmp_path / "s.npz", ss, model)
    with np.load(tmp_path / "s.npz", allow_pickle=False) as npz:
        assert str(npz["model"]) == HOSTILE["name"] and str(npz["description"]) == HOSTILE["description"]
        assert npz["OutputName"][0] == HOSTILE["output"] and npz["InputName"][0] == HOSTILE["input"]

    export.write_mat(tmp_path / "s.mat", ss, model)
    mat = scipy.io.loadmat(tmp_path / "s.mat")
    assert str(mat["model"][0]) == HOSTILE["name"] and str(mat["description"][0]) == HOSTILE["description"]
    names = [str(np.ravel(item)[0]) for item in np.ravel(mat["OutputName"])]
    assert names[0] == HOSTILE["output"]
    names = [str(np.ravel(item)[0]) for item in np.ravel(mat["InputName"])]
    assert names[0] == HOSTILE["input"]


# --- a closed stdout ----------------------------------------------------------------------

@pytest.mark.parametrize("args", [["modes", "quad", "--json"], ["equilibrium", "toy", "--csv", "-"],
                                  ["tf", "quad", "--in", "x00", "--out", "x3", "--points", "3000", "--json"],
                                  ["modes", "toy"]])
def test_closed_stdout_is_quiet(args):
    read, write = os.pipe()
    os.close(read)     # the reader is gone before sus writes a byte (like `| head -c 0`)
    try:
        run = subprocess.run([sys.executable, "-m", "sus_cli.cli", *args], stdout=write,
                             stderr=subprocess.PIPE, text=True, timeout=300,
                             env={**os.environ, "PYTHONPATH": str(ROOT)})
    finally:
        os.close(write)
    assert run.returncode == 1
    assert run.stderr == "", run.stderr


def test_stdout_closed_after_a_partial_read():
    """`sus tf ... --json | head -c 10`: the reader leaves after the first bytes."""
    proc = subprocess.Popen([sys.executable, "-m", "sus_cli.cli", "tf", "quad", "--in", "x00", "--out", "x3",
                             "--points", "3000", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.stdout.read(10) == b'{\n  "model'
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=300)
    # 1 if the rest of the output met the closed pipe, 0 if it was all in the pipe already
    assert proc.returncode in (0, 1) and err == "", err


def test_broken_pipe_at_the_final_flush_is_quiet(monkeypatch, capsys):
    """What is still buffered when the command ends meets the closed pipe: exit 1, no traceback."""
    import io

    class Closed(io.StringIO):
        def flush(self):
            if self.getvalue():
                raise BrokenPipeError(errno.EPIPE, "Broken pipe")

    monkeypatch.setattr(sys, "stdout", Closed())
    with pytest.raises(SystemExit) as info:
        app(["modes", "toy", "--json"])
    assert info.value.code == 1
    assert capsys.readouterr().err == ""
