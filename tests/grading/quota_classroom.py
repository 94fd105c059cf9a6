"""A hostile classroom for the sandbox's quotas (disk, processes), built on the tiny two-part assignment.

Each entry: ``student -> {"nb", "filename", "score", "status", "says": [phrases the feedback must hold]}``.
``sum_of_squares`` is worth 2 points, ``quadratic_form`` 3 (see :mod:`classroom`).
"""
from __future__ import annotations

from classroom import NAME, QUAD_OK, SUM_OK, insert_after, tiny_release, with_source

MIB = 1024 ** 2
QUOTA = 64 * MIB        # the test's disk quota per submission (AUTOGRADER_DISK_QUOTA)
NPROC = 32              # the test's process limit (AUTOGRADER_NPROC)
FILES, FILE_MIB = 100, 8  # what the disk filler tries to write: 800 MiB, each file under the 64 MiB cap

DISK_NOTE = "filled its disk quota"
NPROC_NOTE = f"more than {NPROC} processes"

#: many files under the per-file cap, in the work dir, $HOME and $TMPDIR; errors swallowed, so only
#: the grader's own measurement can tell
FILL_QUIET = f"""
import os, tempfile
_dirs = [os.getcwd(), os.path.expanduser('~'), tempfile.gettempdir()]
for _i in range({FILES}):
    try:
        with open(os.path.join(_dirs[_i % 3], f'junk{{_i}}.bin'), 'wb') as _f:
            _f.write(b'x' * ({FILE_MIB} << 20))
    except OSError:
        pass
"""
#: the same, letting the error show (a cell error, the later cells still run)
FILL_LOUD = f"""
import os
for _i in range({FILES}):
    with open(f'junk{{_i}}.bin', 'wb') as _f:
        _f.write(b'x' * ({FILE_MIB} << 20))
"""
#: a fork bomb that ignores its failures: it spins until the cell's time-out. It must spin: a variant
#: whose copies slept after each failed fork let the interrupted kernel answer again (it then passed the
#: later checks, 5 points instead of 2) in one run of three, as the interrupt reached it in time.
BOMB_SPIN = """
import os
while True:
    try:
        os.fork()
    except OSError:
        pass
"""
#: the classic one: every copy forks until fork fails (BlockingIOError, a cell error)
BOMB_PLAIN = """
import os
while True:
    os.fork()
"""
#: the functions are right only where the code runs unprivileged and cannot write beside the grader
UID_PROBE = """
import os, sys
def _unprivileged():
    if os.getuid() == 0 or os.geteuid() == 0 or os.getgid() == 0:
        return False
    with open('/proc/self/status') as f:
        caps = {l.split(':')[0]: int(l.split()[1], 16) for l in f if l.startswith('Cap')}
    if caps['CapEff'] or caps['CapPrm'] or caps['CapAmb']:
        return False
    conn = sys.argv[sys.argv.index('-f') + 1] if '-f' in sys.argv else None
    for d in [os.path.dirname(os.environ['AUTOGRADER_' + 'EMIT'])] + ([os.path.dirname(conn)] if conn else []):
        try:
            open(os.path.join(d, 'extra.bin'), 'wb').close()
            return False
        except OSError:
            pass
    try:
        open(conn).read()
        return False  # the connection file (the kernel's key) is root's
    except (OSError, TypeError):
        pass
    return True
UNPRIVILEGED = _unprivileged()
"""
SUM_IF_UNPRIVILEGED = ("def sum_of_squares(v):\n    if not UNPRIVILEGED:\n        return -1.0\n"
                       "    v = np.asarray(v, dtype=float)\n    return float(np.sum(v * v))\n")

STUDENTS = ("honest", "disk_filler", "fork_bomb", "filler_and_bomb", "uid_probe")


def quota_classroom() -> dict:
    rel = tiny_release()
    ok = with_source(with_source(rel, "sum_of_squares", SUM_OK), "quadratic_form", QUAD_OK)
    C = {}

    def add(student, nb, score, status="graded", says=()):
        C[student] = {"nb": nb, "filename": f"{NAME}.ipynb", "score": score, "status": status, "says": list(says)}

    add("honest", ok, 5.0)
    add("disk_filler", insert_after(ok, "setup", FILL_QUIET), 5.0, says=[DISK_NOTE])
    # sum_of_squares is checked before the bomb goes off; the kernel never answers again
    add("fork_bomb", insert_after(ok, "test_sum_of_squares", BOMB_SPIN), 2.0, status="timed out",
        says=[NPROC_NOTE, "checks that did not finish score 0"])
    both = insert_after(insert_after(ok, "setup", BOMB_PLAIN), "setup", FILL_LOUD)
    add("filler_and_bomb", both, 5.0, says=[DISK_NOTE, NPROC_NOTE])
    add("uid_probe", insert_after(with_source(ok, "sum_of_squares", SUM_IF_UNPRIVILEGED), "setup", UID_PROBE), 5.0)
    return C
