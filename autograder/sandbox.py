"""The sandboxed kernel: a Jupyter kernelspec whose argv runs ipykernel under bubblewrap + prlimit.

Inside the sandbox the file system is the host's, read-only, except that

* every *hidden* path (the repository, the solutions, the grading scratch root with every student's
  work, the submissions, the gradebook's folder, ``$HOME``) is covered by an empty read-only tmpfs;
* the Python installation and the ``autograder`` package (``check`` lives there) are bound back
  read-only, so the kernel starts and the test cells can import ``check``;
* only this submission's work dir, its kernel runtime dir (connection file, ipc sockets), its emit dir,
  its HOME and its TMPDIR are writable;
* there is no network (``--unshare-net``), no view of other processes (``--unshare-pid``), no
  capabilities (``--cap-drop ALL``), a clean environment (``--clearenv``), and the kernel dies with
  the grader (``--die-with-parent``);
* ``prlimit`` caps the address space (memory bombs raise ``MemoryError``) and the size of any file
  written (disk bombs fail).
"""
from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import autograder

KERNEL_NAME = "autograder-sandbox"
DEFAULT_MEMORY = 2 * 1024 ** 3      # bytes of address space per kernel
DEFAULT_FSIZE = 64 * 1024 ** 2      # bytes, the largest file a kernel may write


def bwrap_path():
    """Absolute path of ``bwrap`` or None when bubblewrap is not installed."""
    return shutil.which("bwrap")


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


def kernel_env(job) -> dict:
    """Environment of the kernel: nothing inherited except PATH and locale."""
    return {
        "PATH": f"{Path(kernel_python()).parent}:/usr/local/bin:/usr/bin:/bin",
        "LANG": "C.UTF-8", "LC_ALL": "C.UTF-8",
        "HOME": str(job["home"]), "IPYTHONDIR": str(Path(job["home"]) / ".ipython"),
        "TMPDIR": str(job["tmp"]), "MPLCONFIGDIR": str(job["tmp"]), "MPLBACKEND": "Agg",
        "AUTOGRADER_EMIT": str(job["emit_file"]),
        "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
        "PYTHONDONTWRITEBYTECODE": "1", "PYTHONNOUSERSITE": "1",
    }


def kernel_argv(job, *, sandbox=True, hide=(), memory=DEFAULT_MEMORY, fsize=DEFAULT_FSIZE):
    """argv of the kernelspec for one submission.

    ``job`` maps ``work``, ``runtime``, ``emit``, ``home``, ``tmp`` (directories, created by the caller)
    and ``emit_file``. ``hide`` lists paths to cover. Without ``sandbox`` only the limits apply.
    """
    inner = [kernel_python(), "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    prlimit = shutil.which("prlimit")
    if prlimit:
        inner = [prlimit, f"--as={int(memory)}", f"--fsize={int(fsize)}", "--"] + inner
    if not sandbox:
        return inner
    bw = bwrap_path()
    if bw is None:
        raise RuntimeError("bwrap (bubblewrap) is not installed: refusing to run student code unsandboxed")
    writable = _existing([job["work"], job["runtime"], job["emit"], job["home"], job["tmp"]])
    expose = [p for p in python_paths() if not any(p == w or w in p.parents for w in writable)]
    hidden = [h for h in _existing(list(hide) + [Path.home()]) if _hideable(h)]
    argv = [bw, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--tmpfs", "/tmp"]
    for h in hidden:
        argv += ["--tmpfs", str(h)]
    for e in expose:
        argv += ["--ro-bind", str(e), str(e)]
    for w in writable:
        argv += ["--bind", str(w), str(w)]
    for h in [Path("/tmp")] + hidden:
        argv += ["--remount-ro", str(h)]
    argv += ["--chdir", str(job["work"]), "--unshare-pid", "--unshare-net", "--unshare-ipc",
             "--unshare-uts", "--die-with-parent", "--new-session", "--cap-drop", "ALL", "--clearenv"]
    for k, v in kernel_env(job).items():
        argv += ["--setenv", k, v]
    return argv + inner


def write_kernelspec(data_dir, job, **kw) -> str:
    """Write ``<data_dir>/kernels/<KERNEL_NAME>/kernel.json`` for ``job``; returns the kernel name."""
    kdir = Path(data_dir) / "kernels" / KERNEL_NAME
    kdir.mkdir(parents=True, exist_ok=True)
    spec = {"argv": kernel_argv(job, **kw), "display_name": "Python 3 (autograder sandbox)",
            "language": "python", "interrupt_mode": "message", "env": kernel_env(job)}
    (kdir / "kernel.json").write_text(json.dumps(spec, indent=1))
    return KERNEL_NAME
