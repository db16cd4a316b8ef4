"""The one way sus writes a file.

Every writer (state-space exports, CSV tables, plots, animations) goes through
:func:`write_atomic`, with three guarantees:

* the target appears (or is replaced) in one step or not at all: the content goes to a
  temporary file beside the target (same directory, so publishing it is atomic), is flushed
  to disk and then published; on any error the temporary file is removed and the target is
  left as it was;
* without ``force`` nothing that exists is ever overwritten, even if it appears while sus
  is writing (another process, a dangling symbolic link): the file is published with
  ``os.link``, which fails if the name is taken (``O_CREAT | O_EXCL`` where the file system
  has no hard links); with ``force`` it is renamed over the target (``os.replace``);
* every failure (a missing or read-only directory, a directory in the way, a full disk)
  is a one-line :class:`~sus_cli.errors.UsageError` naming the file.

Default file names come from :func:`safe_stem`, a plain base name in the current directory.
"""

from __future__ import annotations

import errno
import os
import re
import secrets
from pathlib import Path
from typing import Callable, Union

from ..errors import UsageError

Content = Union[bytes, str, Callable[[Path], None]]

_STEM_MAX = 100          # leaves room for "_mode12.png", "_ss.mat" under any NAME_MAX
_RESERVED = frozenset(["CON", "PRN", "AUX", "NUL", *(f"COM{i}" for i in range(10)),
                       *(f"LPT{i}" for i in range(10))])   # Windows device names
# link() errors that mean "this file system has no hard links", not "the name is taken"
_NO_LINKS = {errno.EPERM, errno.EXDEV, errno.EMLINK, errno.ENOSYS,
             getattr(errno, "ENOTSUP", errno.EPERM), getattr(errno, "EOPNOTSUPP", errno.EPERM)}


def safe_stem(text, fallback: str = "model") -> str:
    """``text`` as a file name stem that stays in the current directory.

    Only ASCII letters, digits, ``_``, ``-`` and ``.`` are kept (any run of other characters,
    spaces, newlines and NUL included, becomes one ``_``); path separators join the parts
    that are not ``.`` or ``..`` (``../../x`` -> ``x``, ``/tmp/evil`` -> ``tmp_evil``); no
    ``..``; no ``.``, ``-`` or ``_`` at either end (no hidden files, nothing that reads as an
    option); at most 100 characters; Windows device names get a ``_`` in front. A name with nothing left (``""``, ``"../.."``, ``"???"``) gives ``fallback``.
    """
    parts = [part for part in re.split(r"[/\\]+", str(text)) if part.strip(".")]   # no "..", "."
    stem = re.sub(r"[^A-Za-z0-9_.\-]+", "_", "_".join(parts))
    stem = re.sub(r"\.{2,}", ".", stem)
    stem = stem.strip("._-")[:_STEM_MAX].rstrip("._-")
    if not stem:
        return fallback
    if stem.split(".")[0].upper() in _RESERVED:
        stem = "_" + stem
    return stem


def _shown(path) -> str:
    """A path for a one-line message: control characters (a newline in a name) escaped."""
    text = str(path)
    if any(ord(ch) < 32 or ord(ch) == 127 for ch in text):
        return repr(text)[1:-1]
    return text


class WriteError(UsageError, OSError):
    """A file sus could not write: a one-line user error (the CLI prints ``error: ...``) that
    is also an ``OSError``, with the ``errno`` of the failure, for callers that catch those."""


def _exists_error(path: Path) -> UsageError:
    return UsageError(f"{_shown(path)} exists: overwrite it with force=True (--force)")


def _os_error(path: Path, exc: OSError) -> WriteError:
    error = _describe(path, exc)
    error.errno = exc.errno
    return error


def _describe(path: Path, exc: OSError) -> WriteError:
    if isinstance(exc, FileExistsError):
        return WriteError(str(_exists_error(path)))
    if isinstance(exc, IsADirectoryError) or (os.path.isdir(path) and not os.path.islink(path)):
        return WriteError(f"{_shown(path)} is a directory, not a file name")
    if isinstance(exc, PermissionError):
        return WriteError(f"cannot write {_shown(path)}: permission denied in {_shown(path.parent)}")
    if isinstance(exc, FileNotFoundError):
        return WriteError(f"{_shown(path)}: no such directory {_shown(path.parent)}")
    reason = exc.strerror or str(exc) or type(exc).__name__
    return WriteError(f"cannot write {_shown(path)}: {_shown(reason)}")


def check_writable(path: Path, force: bool = False) -> Path:
    """Refuse, before any work, a target that exists (unless ``force``; a dangling symbolic
    link counts), is a directory, or whose directory is missing or not writable."""
    path = Path(path)
    parent = path.parent
    if path.is_dir():
        raise UsageError(f"{_shown(path)} is a directory, not a file name")
    if os.path.lexists(path) and not force:
        raise _exists_error(path)
    if not parent.exists():
        raise UsageError(f"{_shown(path)}: no such directory {_shown(parent)}")
    if not parent.is_dir():
        raise UsageError(f"{_shown(path)}: {_shown(parent)} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"cannot write {_shown(path)}: permission denied in {_shown(parent)}")
    return path


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _temp_file(path: Path) -> tuple[int, Path]:
    """A new, empty, exclusive temporary file beside ``path``, keeping its suffix."""
    suffix = path.suffix[:16]
    for _ in range(100):
        tmp = path.with_name(f".{path.stem[:40]}.{secrets.token_hex(4)}.tmp{suffix}")
        try:
            return os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY | getattr(os, "O_BINARY", 0), 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary file name", str(path.parent))


def _sync_dir(directory: Path) -> None:
    """Make the new directory entry durable (POSIX; best effort)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _publish_exclusive(tmp: Path, path: Path) -> None:
    """Give ``tmp``'s content the name ``path`` only if that name is free, atomically."""
    try:
        os.link(tmp, path)   # FileExistsError if anything (even a dangling link) took the name
        return
    except FileExistsError:
        raise
    except (AttributeError, NotImplementedError):
        pass
    except OSError as exc:
        if exc.errno not in _NO_LINKS:
            raise
    # no hard links here (FAT, some network file systems): create the name exclusively and copy
    fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY | getattr(os, "O_BINARY", 0), 0o666)
    try:
        try:
            _write_all(fd, Path(tmp).read_bytes())
            os.fsync(fd)
        finally:
            os.close(fd)
    except BaseException:
        os.unlink(path)      # the name is ours (O_EXCL): take back the partial file
        raise


def write_atomic(path: Path, content: Content, *, force: bool = False) -> Path:
    """Write ``content`` to ``path`` atomically; refuse an existing ``path`` unless ``force``.

    ``content`` is the bytes or text (UTF-8) to write, or a function that writes the file
    it is given (e.g. ``fig.savefig``); that temporary file keeps the target's suffix, so
    format detection by extension works. Any ``OSError`` becomes a one-line ``UsageError``;
    other errors of ``content`` propagate. Either way no temporary file is left behind.
    """
    path = check_writable(path, force)
    tmp = None
    try:
        try:
            fd, tmp = _temp_file(path)
            try:
                if not callable(content):
                    _write_all(fd, content.encode("utf-8") if isinstance(content, str) else bytes(content))
                    os.fsync(fd)
            finally:
                os.close(fd)
            if callable(content):
                content(tmp)
                fd = os.open(tmp, os.O_RDWR | getattr(os, "O_BINARY", 0))
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
            if force:
                os.replace(tmp, path)
                tmp = None
            else:
                _publish_exclusive(tmp, path)
        except OSError as exc:
            raise _os_error(path, exc) from exc
        _sync_dir(path.parent)
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
    return path
