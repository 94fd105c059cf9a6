"""The run's one book build, started in the background and shared by the pytest-xdist workers.

tests/conftest.py starts it when the collected tests include book tests (``pytest_collection_finish``);
the ``built_book`` fixture (tests/book/conftest.py) waits for its exit status. The first process to take
the starter lock starts it; the others find it started. The directory is named after the xdist run
(``PYTEST_XDIST_TESTRUNUID``, the same in every worker), so two runs never share one.
"""
from __future__ import annotations

import fcntl
import os
import subprocess
import sys
import tempfile
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_SOLO = f"solo-{os.getpid()}-{uuid.uuid4().hex[:8]}"   # a run without xdist: this process alone


def book_build_dir() -> Path:
    """The directory the run's one background book build reports in (shared by the xdist workers)."""
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID") or _SOLO
    d = Path(tempfile.gettempdir()) / f"lessonkit-book-build-{run}"
    d.mkdir(exist_ok=True)
    return d


def start_book_build() -> None:
    """Start book/build.py once per run (the first process to get the lock starts it; it writes its exit
    status to ``rc`` when done)."""
    d = book_build_dir()
    lock = open(d / "starter.lock", "a")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.close()
        return
    if (d / "started").exists():
        lock.close()
        return
    (d / "started").write_text(str(os.getpid()))
    root = ROOT
    script = (f"import subprocess, sys\n"
              f"p = subprocess.run([sys.executable, {str(root / 'book' / 'build.py')!r}, '--quiet'], cwd={str(root)!r},"
              f" stdout=open({str(d / 'build.log')!r}, 'w'), stderr=subprocess.STDOUT)\n"
              f"open({str(d / 'rc.tmp')!r}, 'w').write(str(p.returncode))\n"
              f"import os; os.replace({str(d / 'rc.tmp')!r}, {str(d / 'rc')!r})\n")
    subprocess.Popen([sys.executable, "-c", script],   # in pytest's process group: Ctrl-C stops it too
                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    lock.close()
