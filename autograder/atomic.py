"""Atomic file writes: a crash or a full disk mid-write leaves the previous file, never a truncated one.

:func:`write_text` / :func:`write_bytes` / :func:`open_atomic` write into a temporary file in the
destination's own directory (so the final rename never crosses a file system), flush and ``fsync`` it,
then ``os.replace`` it onto the destination (atomic on POSIX: a reader sees the old file or the new one)
and ``fsync`` the directory so the rename itself survives a power cut. On any error the temporary file
is removed and the destination is left as it was.

The gradebook is a database, not a file: :func:`autograder.gradebook.record` stores a whole batch in
one database transaction instead (see its docstring).
"""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


def _fsync_dir(directory: Path):
    try:
        fd = os.open(directory, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:  # some file systems refuse fsync on a directory; the rename is still atomic
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def open_atomic(path, mode: str = "w", *, encoding: str | None = "utf-8", newline: str | None = None,
                perms: int | None = None):
    """``with open_atomic(path, "w") as f: ...``: ``f`` is a temporary file that replaces ``path`` only
    when the block ends without an error. ``mode`` is ``"w"`` (text) or ``"wb"``. The new file gets
    ``perms`` or, by default, the old file's permission bits (0644 for a new file)."""
    if mode not in ("w", "wb"):
        raise ValueError(f"mode: expected 'w' or 'wb', got {mode!r}")
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if perms is None:
        try:
            perms = path.stat().st_mode & 0o7777
        except FileNotFoundError:
            perms = 0o644
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        kw = {} if "b" in mode else {"encoding": encoding, "newline": newline}
        with os.fdopen(fd, mode, **kw) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, perms)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(directory)


def write_bytes(path, data: bytes, **kw) -> Path:
    """Replace ``path`` by ``data`` atomically (see :func:`open_atomic`)."""
    with open_atomic(path, "wb", **kw) as f:
        f.write(data)
    return Path(path)


def write_text(path, text: str, *, encoding: str = "utf-8", newline: str | None = None, **kw) -> Path:
    """Replace ``path`` by ``text`` atomically (see :func:`open_atomic`)."""
    with open_atomic(path, "w", encoding=encoding, newline=newline, **kw) as f:
        f.write(text)
    return Path(path)
