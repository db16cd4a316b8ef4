"""The one atomic writer (report/files.py) and the MATLAB-safe names and text of exports."""

import os

import pytest

import sus_cli
from sus_cli.errors import UsageError
from sus_cli.report import export
from sus_cli.report.files import check_writable, write_atomic


@pytest.mark.parametrize("content", [b"new\n", "new\n", lambda p: p.write_bytes(b"new\n")])
def test_refuses_to_overwrite_without_force(tmp_path, content):
    path = tmp_path / "out.txt"
    path.write_text("old\n")
    with pytest.raises(UsageError, match=r"exists: overwrite it with force=True \(--force\)"):
        write_atomic(path, content)
    assert path.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


@pytest.mark.parametrize("content", [b"new\n", "new\n", lambda p: p.write_bytes(b"new\n")])
def test_overwrites_with_force(tmp_path, content):
    path = tmp_path / "out.txt"
    path.write_text("old\n")
    assert write_atomic(path, content, force=True) == path
    assert path.read_text() == "new\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_writes_a_new_file(tmp_path):
    path = tmp_path / "new.txt"
    write_atomic(path, "ünïcode\n")
    assert path.read_bytes() == "ünïcode\n".encode("utf-8")


def test_callable_gets_a_temp_path_with_the_target_suffix(tmp_path):
    seen = []

    def writer(p):
        seen.append(p)
        p.write_text("x")

    write_atomic(tmp_path / "pic.png", writer)
    assert seen[0].suffix == ".png" and seen[0].parent == tmp_path and seen[0].name != "pic.png"


@pytest.mark.parametrize("existing", [True, False])
def test_failing_writer_leaves_the_target_and_no_temp_file(tmp_path, existing):
    path = tmp_path / "pic.png"
    if existing:
        path.write_bytes(b"good old picture")

    def broken(p):
        p.write_bytes(b"half a pic")  # a partial temp file that must be cleaned up
        raise RuntimeError("renderer crashed")

    with pytest.raises(RuntimeError, match="renderer crashed"):
        write_atomic(path, broken, force=True)
    assert [p.name for p in tmp_path.iterdir()] == (["pic.png"] if existing else [])
    if existing:
        assert path.read_bytes() == b"good old picture"


def test_failing_fsync_leaves_the_target(tmp_path, monkeypatch):
    path = tmp_path / "quad.m"
    path.write_text("% a good old export\n")

    def broken(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", broken)
    with pytest.raises(UsageError, match="disk full") as info:
        write_atomic(path, b"half", force=True)
    assert isinstance(info.value, OSError)  # still an OSError for callers that catch those
    assert path.read_text() == "% a good old export\n"
    assert [p.name for p in tmp_path.iterdir()] == ["quad.m"]


def test_missing_directory(tmp_path):
    path = tmp_path / "nowhere" / "out.txt"
    with pytest.raises(UsageError, match="no such directory"):
        write_atomic(path, "x")
    with pytest.raises(UsageError, match="no such directory"):
        check_writable(path, force=True)
    assert not (tmp_path / "nowhere").exists()


def test_directory_as_target(tmp_path):
    with pytest.raises(UsageError, match="is a directory"):
        write_atomic(tmp_path, "x", force=True)


# --- exports ---------------------------------------------------------------------------

@pytest.mark.parametrize("text, name", [
    ("quad", "quad"), ("quad-lite", "quad_lite"), ("quad lite v2.1", "quad_lite_v2_1"),
    ("3dof", "m3dof"), ("_x", "m_x"), ("", "m"), ("end", "end_"), ("a" * 80, "a" * 63),
    ("ü-mass", "m__mass"),
])
def test_matlab_name(text, name):
    assert export.matlab_name(text) == name


def test_default_stem_is_a_matlab_identifier():
    import re

    assert export.default_stem("quad") == "quad_ss"
    assert export.default_stem("quad-lite") == "quad_lite_ss"
    for model in ("quad-lite", "3 stage", "x" * 100, "end"):
        assert re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,62}", export.default_stem(model))


@pytest.fixture(scope="module")
def hostile():
    """A small model whose name, description and a signal carry newlines and quotes."""
    model = sus_cli.load_model("toy")
    ss = model.state_space()
    c = model.compiled
    c.name = "toy'\ndisp('NAME ESCAPED')"
    c.description = "line one\r\ndelete('*.m') % two\n%{\nthree"
    ss.outputs = list(ss.outputs)
    ss.outputs[0] = "x'\n); disp('SIGNAL ESCAPED'); %"
    return model, ss


def test_matlab_script_text_stays_inert(hostile):
    model, ss = hostile
    script = export.matlab_script(ss, model)
    for line in script.splitlines():
        stripped = line.strip()
        # model-supplied text never starts a line: every line is a comment, one of the
        # script's own statements, a matrix row, or a closing bracket
        assert (stripped.startswith("%") or stripped == "" or stripped[0] in "[]-0123456789.}"
                or stripped.split(" ")[0] in {"if", "pkg", "end", "sys", "A", "B", "C", "D", "M", "K", "G",
                                              "StateName", "InputName", "OutputName"}
                or stripped.startswith(("A =", "B ="))), line
        assert "ESCAPED')" not in line or line.lstrip().startswith(("%", "OutputName")), line
    assert "\r" not in script
    out = next(line for line in script.splitlines() if line.startswith("OutputName"))
    # quotes doubled inside the MATLAB string, newline gone
    assert "'x'' ); disp(''SIGNAL ESCAPED''); %'" in out
    assert out.count("'") % 2 == 0


def test_hostile_names_survive_octave(hostile, tmp_path):
    """If Octave is installed: the script runs and prints nothing the model smuggled in."""
    import shutil
    import subprocess

    octave = shutil.which("octave-cli") or shutil.which("octave")
    if octave is None:
        pytest.skip("no octave")
    model, ss = hostile
    path = tmp_path / (export.default_stem("hostile-model") + ".m")
    export.write_matlab(path, ss, model)
    run = subprocess.run([octave, "--no-gui", "--quiet", "--eval",
                          f"cd('{tmp_path}'); {path.stem}; disp(size(A, 1)); disp(OutputName{{1}})"],
                         capture_output=True, text=True, timeout=300)
    if "control" in run.stderr and run.returncode != 0:
        pytest.skip("octave without the control package")
    assert run.returncode == 0, run.stderr
    assert "ESCAPED\n" not in run.stdout
    assert "x' ); disp('SIGNAL ESCAPED'); %" in run.stdout


def test_export_writers_refuse_to_overwrite(hostile, tmp_path):
    model, ss = hostile
    for writer, suffix in ((export.write_matlab, ".m"), (export.write_mat, ".mat"),
                           (export.write_json, ".json"), (export.write_npz, ".npz")):
        path = tmp_path / ("out" + suffix)
        path.write_text("old")
        with pytest.raises(UsageError, match="force=True"):
            writer(path, ss, model)
        assert path.read_text() == "old"
        writer(path, ss, model, force=True)
        assert path.stat().st_size > 100
