"""The one way sus writes a file.

Every writer (state-space exports, CSV tables, plots, animations) goes through
:func:`write_atomic`, with one guarantee: the target is replaced in one step or not at
all. The content goes to a temporary file beside the target (same directory, so the final
rename is atomic on POSIX and Windows), is flushed to disk, and is then renamed over the
target; on any error the temporary file is removed and the target is left as it was. An
existing target is refused unless ``force`` is given, so a user's file is never lost by
accident.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Union

from ..errors import UsageError

Content = Union[bytes, str, Callable[[Path], None]]


def check_writable(path: Path, force: bool = False) -> Path:
    """Refuse a target that exists (unless ``force``) or whose directory does not; before any work."""
    path = Path(path)
    if path.is_dir():
        raise UsageError(f"{path} is a directory, not a file name")
    if path.exists() and not force:
        raise UsageError(f"{path} exists: overwrite it with force=True (--force)")
    if not path.parent.exists():
        raise UsageError(f"{path}: no such directory {path.parent}")
    return path


def write_atomic(path: Path, content: Content, *, force: bool = False) -> Path:
    """Write ``content`` to ``path`` atomically.

    ``content`` is the bytes or text (UTF-8) to write, or a function that writes the file
    it is given (e.g. ``fig.savefig``); that temporary file keeps the target's suffix, so
    format detection by extension works.
    """
    path = check_writable(path, force)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        if callable(content):
            content(tmp)
        else:
            data = content.encode("utf-8") if isinstance(content, str) else content
            with open(tmp, "wb") as fh:
                fh.write(data)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
