"""The sandboxed kernel: a Jupyter kernelspec whose argv runs ipykernel under bubblewrap.

Inside the sandbox the file system is the host's, read-only, except that

* every *hidden* path (the repository, the solutions, the grading scratch root with every student's
  work, the submissions, the gradebook's folder, ``$HOME``) is covered by an empty read-only tmpfs;
* the Python installation and the ``autograder`` package (``check`` lives there) are bound back
  read-only, so the kernel starts and the test cells can import ``check``;
* the only writable space is one size-limited tmpfs (``bwrap --size``, :data:`config.DISK_QUOTA`) on
  ``/tmp/space`` (``/tmp`` itself is an empty read-only tmpfs), holding the kernel's working directory
  ``/tmp/space/work``, ``HOME`` and ``TMPDIR``, plus a small one on ``/dev/shm`` (POSIX semaphores for
  multiprocessing): a full quota fails the student's writes with ENOSPC, the host disk never sees
  them, and everything there vanishes with the sandbox. The working directory starts empty: nbgrader
  sends the cells over the kernel protocol and writes the executed notebook itself, outside;
* the kernel's runtime directory (connection file, ipc sockets) and its emit directory are bound from
  the host, but owned by root: the kernel can only append to its pre-created emit file, whose size
  ``RLIMIT_FSIZE`` caps;
* there is no network (``--unshare-net``), no view of other processes (``--unshare-pid``), a clean
  environment (``--clearenv``), and the kernel dies with the grader (``--die-with-parent``);
* the student's code runs as an unprivileged uid claimed by the grading worker (:func:`claim_uid`),
  with no capabilities and ``no_new_privs`` (:mod:`autograder.jail` sets the kernel up as root, then
  drops), under ``RLIMIT_NPROC`` (fork bombs fail with EAGAIN), ``RLIMIT_AS`` (memory bombs raise
  ``MemoryError``) and ``RLIMIT_FSIZE`` (one file).
"""
from __future__ import annotations

import fcntl
import json
import os
import pwd
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import autograder
from autograder import config
from autograder.records import GradingError

KERNEL_NAME = "autograder-sandbox"
DEFAULT_FSIZE = 64 * 1024 ** 2      # bytes, the largest file a kernel may write
SHM_SIZE = 16 * 1024 ** 2           # bytes of /dev/shm (semaphores, small shared arrays)
JAIL = Path(__file__).resolve().parent / "jail.py"
#: inside the sandbox: the one writable file system (on a read-only /tmp) and what lives on it
SANDBOX_SPACE = Path("/tmp/space")
SANDBOX_WORK, SANDBOX_HOME, SANDBOX_TMP = SANDBOX_SPACE / "work", SANDBOX_SPACE / "home", SANDBOX_SPACE / "tmp"
UID_LOCKS = Path("/tmp/autograder-sandbox-uids")  # one lock file per claimed uid, shared by all graders


def bwrap_path():
    """Absolute path of ``bwrap`` or None when bubblewrap is not installed."""
    return shutil.which("bwrap")


def check_sandbox():
    """Raise GradingError unless bubblewrap is installed and can create a sandbox here."""
    bw = bwrap_path()
    if bw is None:
        raise GradingError("bwrap (bubblewrap) is not installed, so student code cannot be sandboxed. "
                           "Install it (apt-get install bubblewrap) or pass --no-sandbox to run student "
                           "code unsandboxed (only for trusted submissions).")
    probe = subprocess.run(probe_argv(bw), capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        raise GradingError(f"bwrap cannot create a sandbox on this machine ({probe.stderr.strip()[:200]}); "
                           "fix that or pass --no-sandbox (only for trusted submissions).")


def kernel_python() -> str:
    """This interpreter, by a path that stays visible in the sandbox: the folders on the way are
    resolved (a worktree's ``.venv`` symlink may sit in a hidden folder), the venv's own entry is kept
    (its ``pyvenv.cfg`` makes it the venv)."""
    exe = Path(sys.executable)
    return str(exe.parent.resolve() / exe.name)


def python_paths():
    """Directories the kernel needs to read: the interpreter, its prefix, the venv, ``autograder``."""
    paths = {Path(sys.prefix), Path(sys.base_prefix), Path(os.path.realpath(sys.executable)).parent,
             Path(sys.executable).parent, Path(autograder.__file__).resolve().parent}
    return sorted({p.resolve() for p in paths if p.exists()})


#: never covered, even when a hidden path would contain them (the kernel needs them to start)
SYSTEM_DIRS = [Path(p) for p in ("/usr", "/bin", "/sbin", "/lib", "/lib64", "/etc", "/dev", "/proc", "/sys")]


def _hideable(p: Path) -> bool:
    return not any(p == s or p in s.parents for s in SYSTEM_DIRS)


def _existing(paths):
    out = []
    for p in paths:
        if p is None:
            continue
        p = Path(p).resolve()
        if p.exists() and p != Path("/") and p not in out:
            out.append(p)
    return sorted(out, key=lambda q: len(q.parts))


def kernel_env(job, *, sandbox=True) -> dict:
    """Environment of the kernel: nothing inherited except PATH and locale."""
    home, tmp = (SANDBOX_HOME, SANDBOX_TMP) if sandbox else (job["home"], job["tmp"])
    return {
        "PATH": f"{Path(kernel_python()).parent}:/usr/local/bin:/usr/bin:/bin",
        "LANG": "C.UTF-8", "LC_ALL": "C.UTF-8",
        "HOME": str(home), "IPYTHONDIR": str(Path(home) / ".ipython"),
        "TMPDIR": str(tmp), "MPLCONFIGDIR": str(Path(home) / ".matplotlib"), "MPLBACKEND": "Agg",
        "AUTOGRADER_EMIT": str(job["emit_file"]),
        "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
        "PYTHONDONTWRITEBYTECODE": "1", "PYTHONNOUSERSITE": "1",
    }


def claim_uid(first=None, count=None):
    """Claim an unprivileged uid for this process's kernels: ``(uid, lock)``; keep ``lock`` open.

    ``RLIMIT_NPROC`` counts the processes of a real uid on the whole host, so two kernels graded side by
    side must not share one: each grading worker takes the first uid of the range that no other
    worker holds (an ``flock`` on ``UID_LOCKS/<uid>``, released when the worker dies, however it dies),
    that ``/etc/passwd`` does not know and that no process runs as. Raises RuntimeError when none is
    free.
    """
    first = config.SANDBOX_UID_FIRST if first is None else int(first)
    count = config.SANDBOX_UID_COUNT if count is None else int(count)
    if first <= 0 or count <= 0:
        raise ValueError(f"first, count: expected positive integers, got {first}, {count}")
    UID_LOCKS.mkdir(mode=0o700, exist_ok=True)
    busy = _running_uids()
    for uid in range(first, first + count):
        try:
            pwd.getpwuid(uid)
            continue  # a real account
        except KeyError:
            pass
        if uid in busy:
            continue
        lock = open(UID_LOCKS / str(uid), "a")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        if uid in _running_uids():  # a kernel of the worker that held it a moment ago, still exiting
            lock.close()
            continue
        return uid, lock
    raise RuntimeError(f"no free sandbox uid in {first}..{first + count - 1} (AUTOGRADER_SANDBOX_UID_FIRST)")


def _running_uids() -> set:
    uids = set()
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                uids.add(os.stat(f"/proc/{d}").st_uid)
            except OSError:
                pass
    return uids


def kernel_argv(job, *, sandbox=True, hide=(), memory=config.DEFAULT_MEMORY, fsize=DEFAULT_FSIZE, uid=None,
                quota=None, nproc=None):
    """argv of the kernelspec for one submission.

    ``job`` maps ``work`` (the submission's folder on the host), ``runtime`` and ``emit`` (directories,
    created by the caller), ``emit_file`` (created by the caller and writable by ``uid``) and, without
    the sandbox, ``home`` and ``tmp``. ``hide`` lists paths to cover. ``uid`` is the unprivileged uid
    the student's code runs as (required when the grader runs as root); ``quota`` the bytes of the
    writable tmpfs, ``nproc`` the process limit. Without ``sandbox`` only the memory and file-size
    limits apply.
    """
    quota = config.DISK_QUOTA if quota is None else int(quota)
    nproc = config.NPROC if nproc is None else int(nproc)
    if not sandbox:
        inner = [kernel_python(), "-m", "ipykernel_launcher", "-f", "{connection_file}"]
        prlimit = shutil.which("prlimit")
        if prlimit:
            inner = [prlimit, f"--as={int(memory)}", f"--fsize={int(fsize)}", "--"] + inner
        return inner
    bw = bwrap_path()
    if bw is None:
        raise RuntimeError("bwrap (bubblewrap) is not installed: refusing to run student code unsandboxed")
    root = os.geteuid() == 0
    if root and (uid is None or int(uid) <= 0):
        raise ValueError(f"uid: expected the unprivileged uid the kernel runs as, got {uid!r}")
    if quota < 1024 ** 2:
        raise ValueError(f"quota: expected at least 1 MiB of writable space, got {quota} bytes")
    writable = _existing([job["runtime"], job["emit"]])
    expose = [p for p in python_paths() if not any(p == w or w in p.parents for w in writable)]
    # /tmp is a fresh empty tmpfs already: hiding it again (the grader's cwd may be /tmp) or a folder in
    # it would only cover the quota space
    hidden = [h for h in _existing(list(hide) + [Path.home()])
              if _hideable(h) and h != Path("/tmp") and Path("/tmp") not in h.parents]
    argv = [bw, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--tmpfs", "/tmp",
            "--perms", "1777", "--size", str(quota), "--tmpfs", str(SANDBOX_SPACE),
            "--perms", "1777", "--size", str(SHM_SIZE), "--tmpfs", "/dev/shm"]
    fresh, made = [Path("/tmp"), SANDBOX_SPACE], {SANDBOX_SPACE}  # new file systems; directories made in them

    def mount(op, target):
        # bwrap makes missing mount points mode 0700, which the sandbox uid could not pass through
        for a in reversed(target.parents):
            if a not in made and any(f in a.parents for f in fresh):
                argv.extend(["--perms", "0755", "--dir", str(a)])
                made.add(a)
        argv.extend([op, str(target)] if op == "--tmpfs" else [op, str(target), str(target)])
        made.add(target)

    for h in hidden:
        mount("--tmpfs", h)
        fresh.append(h)
    for e in expose:
        mount("--ro-bind", e)
    for w in writable:
        mount("--bind", w)
    for h in [Path("/tmp")] + hidden:
        argv += ["--remount-ro", str(h)]
    argv += ["--dir", str(SANDBOX_WORK), "--chdir", str(SANDBOX_WORK), "--unshare-pid", "--unshare-net",
             "--unshare-ipc", "--unshare-uts", "--die-with-parent", "--new-session", "--cap-drop", "ALL"]
    if root:  # jail.py needs these three to set up, then drops to ``uid`` and loses every capability
        argv += ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID", "--cap-add", "CAP_CHOWN"]
    argv += ["--clearenv"]
    for k, v in kernel_env(job).items():
        argv += ["--setenv", k, v]
    inner = [kernel_python(), str(JAIL), "--uid", str(int(uid) if root else -1), f"--as={int(memory)}",
             f"--fsize={int(fsize)}", f"--nproc={nproc}", "--dirs", f"{SANDBOX_WORK}:{SANDBOX_HOME}:{SANDBOX_TMP}",
             "--", "--HistoryManager.enabled=False", "-f", "{connection_file}"]
    return argv + inner


def probe_argv(bw=None) -> list:
    """A tiny sandbox with the features the kernels need (size-limited tmpfs, and as root the
    capabilities jail.py uses): ``check_sandbox`` runs it before grading."""
    bw = bw or bwrap_path()
    argv = [bw, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--perms", "1777",
            "--size", str(1024 ** 2), "--tmpfs", "/tmp", "--unshare-pid", "--unshare-net",
            "--die-with-parent", "--cap-drop", "ALL"]
    if os.geteuid() == 0:
        argv += ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID", "--cap-add", "CAP_CHOWN"]
    return argv + ["true"]


class UsageMonitor:
    """Samples, while a sandbox runs, the peak number of tasks (processes + threads, what
    ``RLIMIT_NPROC`` counts) of the sandbox ``uid`` and the peak bytes used on its quota tmpfs (read
    through ``/proc/<pid>/root``), so that a limit the student's code ran into and kept quiet about
    still shows. ``with UsageMonitor(uid) as m: ...`` then ``m.peak_tasks``, ``m.peak_disk``."""

    def __init__(self, uid, interval=0.2):
        self.uid, self.interval = uid, float(interval)
        self.peak_tasks = self.peak_disk = 0
        self._stop = None

    def sample(self):
        tasks, disk = 0, None
        for d in os.listdir("/proc"):
            if not d.isdigit():
                continue
            try:
                if os.stat(f"/proc/{d}").st_uid != self.uid:
                    continue
                with open(f"/proc/{d}/status") as f:
                    tasks += next((int(line.split()[1]) for line in f if line.startswith("Threads:")), 1)
                if disk is None:
                    st = os.statvfs(f"/proc/{d}/root{SANDBOX_SPACE}")
                    disk = (st.f_blocks - st.f_bfree) * st.f_frsize
            except (OSError, StopIteration, ValueError):
                pass
        self.peak_tasks = max(self.peak_tasks, tasks)
        self.peak_disk = max(self.peak_disk, disk or 0)

    def _run(self):
        while not self._stop.wait(self.interval):
            self.sample()

    def __enter__(self):
        import threading

        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        return False


#: what a kernel that ran into a limit prints (cell errors, streams, tracebacks)
_DISK_FULL = re.compile(r"No space left on device|\[Errno 28\]|ENOSPC|Disk quota exceeded|"
                        r"database or disk is full")
_NPROC = re.compile(r"BlockingIOError: \[Errno 11\]|Resource temporarily unavailable|"
                    r"can't start new thread|fork: retry")


@dataclass(frozen=True)
class LimitsHit:
    """Which sandbox limits a kernel ran into: its disk quota, its process limit."""
    disk: bool = False
    nproc: bool = False


def limits_hit(texts, monitor=None, *, quota=None, nproc=None) -> LimitsHit:
    """Which sandbox limits the kernel ran into: from what it printed (``texts``) or, with a
    :class:`UsageMonitor`, from the peaks it measured (within 1 MiB of the quota; within 2 tasks of the
    process limit)."""
    disk = tasks = False
    if monitor is not None:
        quota = config.DISK_QUOTA if quota is None else int(quota)
        nproc = config.NPROC if nproc is None else int(nproc)
        disk = monitor.peak_disk >= quota - 1024 ** 2
        tasks = monitor.peak_tasks >= nproc - 2
    for t in texts:
        disk = disk or bool(_DISK_FULL.search(t))
        tasks = tasks or bool(_NPROC.search(t))
    return LimitsHit(disk=disk, nproc=tasks)


def limit_notes(hit: LimitsHit, *, quota=None, nproc=None) -> list:
    """The feedback lines for :func:`limits_hit`."""
    quota = config.DISK_QUOTA if quota is None else int(quota)
    nproc = config.NPROC if nproc is None else int(nproc)
    notes = []
    if hit.disk:
        notes.append(f"The notebook filled its disk quota ({quota / 1024 ** 2:g} MiB for its working "
                     "directory, home and temporary files): writes after that failed with 'No space "
                     "left on device'.")
    if hit.nproc:
        notes.append(f"The notebook tried to run more than {nproc} processes and threads at once (a fork "
                     "bomb?): starting more failed with 'Resource temporarily unavailable'.")
    return notes


def write_kernelspec(data_dir, job, **kw) -> str:
    """Write ``<data_dir>/kernels/<KERNEL_NAME>/kernel.json`` for ``job``; returns the kernel name."""
    kdir = Path(data_dir) / "kernels" / KERNEL_NAME
    kdir.mkdir(parents=True, exist_ok=True)
    spec = {"argv": kernel_argv(job, **kw), "display_name": "Python 3 (autograder sandbox)",
            "language": "python", "interrupt_mode": "message",
            "env": kernel_env(job, sandbox=kw.get("sandbox", True))}
    (kdir / "kernel.json").write_text(json.dumps(spec, indent=1))
    return KERNEL_NAME
