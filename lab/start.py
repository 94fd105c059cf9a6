"""Start JupyterLab on the course: the student lab (``make lab``) or the instructor's (``make instructor-lab``).

    python lab/start.py [--instructor] [--port 8888] [--state build/lab] [--root DIR] [-- jupyter lab options]

The student lab serves the repository's top with only ``exercises/`` and ``book/`` reachable (the server
configuration in lab/student/ refuses every other path: solutions/, autograder/, tests/, build/, ...),
opens on exercises/START.ipynb with the file browser in exercises/, opens the chapters (``book/*.md``) as
Jupytext notebooks, and leaves out nbgrader's instructor tools (Formgrader, Create Assignment, the
Assignment and Course lists) and JupyterLab's news prompt; nbgrader's Validate button stays.

The instructor lab is plain JupyterLab at the repository's top, with every nbgrader extension.

Both bind 127.0.0.1. The student lab keeps its workspace and user settings under ``--state`` (default
build/lab, git-ignored), not in the user's ~/.jupyter, and seeds the default workspace (the start page
and the exercises folder) when there is none yet, so a student's own layout is kept between starts.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
STUDENT_CONFIG = HERE / "student"
START_PAGE = "exercises/START.ipynb"


def start_workspace() -> dict:
    """The student's first layout: the start page in the main area, the file browser open in exercises/."""
    widget = f"notebook:{START_PAGE}"
    return {
        "data": {
            "layout-restorer:data": {
                "main": {"dock": {"type": "tab-area", "currentIndex": 0, "widgets": [widget]}, "current": widget},
                "left": {"collapsed": False, "visible": True, "current": "filebrowser", "widgets": ["filebrowser"]},
                "right": {"collapsed": True, "visible": True, "widgets": []},
            },
            widget: {"data": {"path": START_PAGE, "factory": "Notebook"}},
            "file-browser-filebrowser:cwd": {"path": "exercises"},
        },
        "metadata": {"id": "default"},
    }


def seed_workspace(workspaces_dir: Path) -> bool:
    """Write the default workspace into ``workspaces_dir`` unless there is one; True when written."""
    from jupyterlab_server.workspaces_handler import WorkspacesManager

    manager = WorkspacesManager(str(workspaces_dir))
    if any(w.get("metadata", {}).get("id") in ("default", "/default") for w in manager.list_workspaces()):
        return False
    manager.save("default", json.dumps(start_workspace()))
    return True


def command(args) -> tuple[list[str], dict]:
    """The ``jupyter lab`` command line and environment for ``args`` (parsed by :func:`parser`)."""
    if not 0 < args.port < 65536:
        raise ValueError(f"port: expected a TCP port 1-65535, got {args.port}")
    if not Path(args.root).is_dir():
        raise ValueError(f"root: expected a folder to serve, got {args.root!r}")
    jupyter = Path(sys.executable).with_name("jupyter")
    argv = [str(jupyter if jupyter.exists() else "jupyter"), "lab", "--ip=127.0.0.1", f"--port={args.port}",
            "--no-browser", f"--ServerApp.root_dir={Path(args.root).resolve()}"]
    if os.geteuid() == 0:
        argv.append("--allow-root")
    env = dict(os.environ)
    if not args.instructor:
        state = Path(args.state).resolve()
        env.update(JUPYTER_CONFIG_DIR=str(STUDENT_CONFIG),
                   JUPYTERLAB_SETTINGS_DIR=str(state / "user-settings"),
                   JUPYTERLAB_WORKSPACES_DIR=str(state / "workspaces"))
    return argv + list(args.extra), env


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python lab/start.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--instructor", action="store_true", help="the instructor's lab (every nbgrader tool)")
    ap.add_argument("--port", type=int, default=8888, help="port on 127.0.0.1 (default 8888)")
    ap.add_argument("--state", default=str(REPO / "build" / "lab"),
                    help="the student lab's workspaces and user settings (default build/lab)")
    ap.add_argument("--root", default=str(REPO),
                    help="the folder served (default: the repository; the tests serve a copy)")
    ap.add_argument("extra", nargs="*", help="more `jupyter lab` options, after --")
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        argv, env = command(args)
    except ValueError as exc:
        print(f"lab/start.py: {exc}", file=sys.stderr)
        return 2
    if not args.instructor and seed_workspace(Path(env["JUPYTERLAB_WORKSPACES_DIR"])):
        print(f"student lab: opens on {START_PAGE} (workspace in {env['JUPYTERLAB_WORKSPACES_DIR']})")
    os.chdir(args.root)   # nbgrader's Validate reads nbgrader_config.py from the server's folder too
    os.execvpe(argv[0], argv, env)   # the same process: stop it by this PID
    return 0


if __name__ == "__main__":
    sys.exit(main())
