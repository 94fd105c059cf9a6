"""The first process inside the sandbox: it sets the kernel up as root, then becomes an unprivileged user.

bubblewrap (see :mod:`autograder.sandbox`) starts this file as the sandbox's root with only the
capabilities CAP_SETUID, CAP_SETGID and CAP_CHOWN. In order, it

1. sets the resource limits: address space (``RLIMIT_AS``), size of one file (``RLIMIT_FSIZE``) and
   processes (``RLIMIT_NPROC``, counted by the kernel per *real* uid on the whole host, which is why
   the kernel must really run under a dedicated non-root uid: root ignores the limit, and a user
   namespace that maps to host root would not help);
2. creates the working directory, ``$HOME`` and ``$TMPDIR`` (``--dirs``) in the size-limited tmpfs;
3. initialises ipykernel (``IPKernelApp.initialize``): it reads the connection file, which
   jupyter_client writes readable by root only, and binds the kernel's ipc sockets in the runtime
   directory, which stays root's, so the student's code cannot write there;
4. hands those directories to the sandbox uid, drops every group, sets gid and uid,
   and ``PR_SET_NO_NEW_PRIVS`` (no set-uid program or file capability can bring a privilege back);
   after ``setresuid`` to a non-zero uid the process has no capabilities at all, which it checks;
5. runs the kernel (``IPKernelApp.start``): every line of student code runs after step 4. An
   interrupt (nbgrader's cell time-out) first kills the other processes of the sandbox uid: the
   copies of a fork bomb would otherwise keep spinning and starve the kernel.

Standalone on purpose (the standard library and ipykernel only): the ``autograder`` package the
interpreter would import may be another copy than the grader's.
"""
import argparse
import ctypes
import os
import resource
import signal
import sys

PR_SET_NO_NEW_PRIVS = 38


def parse(argv):
    ap = argparse.ArgumentParser(prog="jail.py")
    ap.add_argument("--uid", type=int, required=True, help="uid (and gid) to run the kernel as; -1: keep")
    ap.add_argument("--as", dest="memory", type=int, required=True, help="RLIMIT_AS, bytes")
    ap.add_argument("--fsize", type=int, required=True, help="RLIMIT_FSIZE, bytes")
    ap.add_argument("--nproc", type=int, required=True, help="RLIMIT_NPROC")
    ap.add_argument("--dirs", required=True, help="WORK:HOME:TMP, created and given to --uid; cwd is WORK")
    ap.add_argument("kernel_args", nargs=argparse.REMAINDER, help="-- then ipykernel's arguments")
    args = ap.parse_args(argv)
    if args.kernel_args[:1] == ["--"]:
        args.kernel_args = args.kernel_args[1:]
    return args


def set_limits(memory, fsize, nproc):
    for res, value in ((resource.RLIMIT_AS, memory), (resource.RLIMIT_FSIZE, fsize),
                       (resource.RLIMIT_NPROC, nproc)):
        resource.setrlimit(res, (value, value))


def chown_tree(top, uid):
    os.lchown(top, uid, uid)
    for root, dirs, files in os.walk(top):
        for name in dirs + files:
            os.lchown(os.path.join(root, name), uid, uid)


def effective_caps() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("CapEff:"):
                return int(line.split()[1], 16)
    return -1


def drop_privileges(uid):
    os.setgroups([])
    os.setresgid(uid, uid, uid)
    os.setresuid(uid, uid, uid)
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_NO_NEW_PRIVS)")
    if os.getuid() != uid or os.geteuid() != uid or os.getgid() != uid or os.getgroups() or effective_caps() != 0:
        raise SystemExit(f"jail.py: could not drop to uid {uid}")


def _others(uid, me):
    """``[(pid, state, ppid)]`` of the other processes of ``uid`` that this PID namespace shows."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit() or int(d) == me:
            continue
        try:
            if os.stat(f"/proc/{d}").st_uid != uid:
                continue
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            out.append((int(d), fields[0], int(fields[1])))
        except (OSError, IndexError, ValueError):
            pass
    return out


def stop_others(uid, rounds=200):
    """SIGKILL every other process of ``uid`` in this sandbox (its own PID namespace: they are all the
    student's, e.g. a fork bomb's copies of the kernel) and reap this process's dead children (zombies
    count against ``RLIMIT_NPROC`` too); returns how many were killed. Sweeps again until none is
    left, since a copy may fork between two sweeps (``RLIMIT_NPROC`` bounds how many there can be)."""
    me, killed = os.getpid(), 0
    for _ in range(rounds):
        procs = _others(uid, me)
        alive = [pid for pid, state, _ in procs if state not in ("Z", "X")]
        for pid in alive:
            try:
                os.kill(pid, signal.SIGKILL)
                killed += 1
            except OSError:
                pass
        for pid, _state, ppid in procs:
            if ppid == me:
                try:
                    os.waitpid(pid, os.WNOHANG)
                except OSError:
                    pass
        if not alive:
            break
    return killed


def interrupt_stops_others(kernel, uid):
    """nbgrader interrupts a cell that runs past its time-out; make that interrupt first stop the
    processes the cell started (a fork bomb's copies would otherwise spin on until the submission's
    end and leave the kernel unable to answer), then deliver SIGINT as ipykernel does."""
    send = kernel._send_interrupt_children

    def send_interrupt():
        stop_others(uid)
        send()

    kernel._send_interrupt_children = send_interrupt


def main(argv=None):
    here = os.path.dirname(os.path.realpath(__file__))
    if sys.path and os.path.realpath(sys.path[0] or ".") == here:
        del sys.path[0]  # this folder holds the grader's modules: not importable by the student
    args = parse(sys.argv[1:] if argv is None else argv)
    set_limits(args.memory, args.fsize, args.nproc)
    dirs = args.dirs.split(":")
    for d in dirs:
        os.makedirs(d, exist_ok=True)
    os.chdir(dirs[0])
    sys.argv = ["ipykernel_launcher"] + args.kernel_args
    from ipykernel.kernelapp import IPKernelApp

    app = IPKernelApp.instance()
    app.initialize(args.kernel_args)
    if args.uid >= 0:
        for d in dirs:
            chown_tree(d, args.uid)
        if hasattr(app.kernel, "_send_interrupt_children"):
            interrupt_stops_others(app.kernel, args.uid)
        drop_privileges(args.uid)
    app.start()


if __name__ == "__main__":
    main()
