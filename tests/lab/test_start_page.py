"""The start page (exercises/START.ipynb, written from course.toml by ``python -m autograder.start``),
the student bundle's copy of it, and lab/start.py's command lines for ``make lab`` and
``make instructor-lab`` (the servers themselves are tried in test_student_lab.py)."""
from __future__ import annotations

import argparse
import importlib.util
import json

import pytest

from autograder import start
from autograder.__main__ import main as autograder_main
from autograder.course import load

from lab_server import REPO


def _lab_start():
    spec = importlib.util.spec_from_file_location("lab_start", REPO / "lab" / "start.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _cells(path):
    return [c["source"] for c in json.loads(path.read_text())["cells"]]


def test_the_committed_start_page_is_the_one_the_manifest_gives():
    assert not start.stale(), "exercises/START.ipynb is out of date: run python -m autograder.start"
    assert start.main(["--check"]) == 0


def test_a_start_page_saved_by_jupyterlab_is_still_up_to_date(tmp_path):
    nb = json.loads(start.START.read_text())
    nb["metadata"]["language_info"] = {"name": "python", "version": "3.11.7", "file_extension": ".py"}
    for cell in nb["cells"]:
        cell["source"] = cell["source"].splitlines(keepends=True)   # how JupyterLab writes sources
    saved = tmp_path / "START.ipynb"
    saved.write_text(json.dumps(nb))
    assert not start.stale(saved)
    nb["cells"][0]["source"] = ["# Start somewhere else\n"]
    saved.write_text(json.dumps(nb))
    assert start.stale(saved)
    assert start.stale(tmp_path / "missing.ipynb")


def test_the_start_page_lists_every_exercise_in_course_order_with_its_chapter():
    text = "\n".join(_cells(start.START))
    course = load()
    positions = []
    for assignment in course.assignments():
        chapter = course.assignment_chapter(assignment)
        row = next(line for line in text.splitlines() if f"[{assignment}]" in line)
        assert f"({assignment}/{assignment}.ipynb)" in row
        assert f"({start.LOCAL_SITE}{chapter.page}.html)" in row           # the site's page
        assert f"(../book/{chapter.page}.md)" in row                        # the chapter as a live notebook
        assert (REPO / "exercises" / assignment / f"{assignment}.ipynb").is_file()
        assert (REPO / "book" / f"{chapter.page}.md").is_file()
        positions.append(text.index(f"[{assignment}]"))
    assert positions == sorted(positions)
    for needed in ("visible checks", "hidden checks run at grading", "Validate", "YOUR CODE HERE"):
        assert needed in text, needed


def test_render_refuses_a_site_without_its_slash():
    with pytest.raises(ValueError, match="site"):
        start.render(site="https://example.org/course")


def test_the_bundle_has_the_start_page_and_no_solutions(tmp_path, capsys):
    out = tmp_path / "bundle"
    assert autograder_main(["bundle", str(out), "--site", "https://course.example/"]) == 0
    assert "jupyter lab START.ipynb" in capsys.readouterr().out
    text = "\n".join(_cells(out / "START.ipynb"))
    for assignment in load().assignments():
        assert f"(exercises/{assignment}/{assignment}.ipynb)" in text
        assert (out / "exercises" / assignment / f"{assignment}.ipynb").is_file()
    assert "https://course.example/02-nees.html" in text and "../book/" not in text
    names = {p.name for p in out.rglob("*")}
    assert not names & {"solutions", "reference.py", "cases.py", "mistakes.py", "autograder"}
    readme = (out / "README.md").read_text()
    assert "jupyter lab START.ipynb" in readme and "@jupyter/nbgrader:formgrader" in readme


def test_the_student_command_uses_the_student_configuration_and_the_instructor_one_does_not(tmp_path):
    lab = _lab_start()
    args = lab.parser().parse_args(["--port", "9999", "--state", str(tmp_path), "--", "--ServerApp.token=t"])
    argv, env = lab.command(args)
    assert "--ip=127.0.0.1" in argv and "--port=9999" in argv and argv[-1] == "--ServerApp.token=t"
    assert env["JUPYTER_CONFIG_DIR"] == str(REPO / "lab" / "student")
    assert env["JUPYTERLAB_WORKSPACES_DIR"] == str(tmp_path / "workspaces")
    argv, env = lab.command(lab.parser().parse_args(["--instructor"]))
    assert env.get("JUPYTER_CONFIG_DIR") != str(REPO / "lab" / "student")
    with pytest.raises(ValueError, match="port"):
        lab.command(argparse.Namespace(port=0, root=str(REPO), instructor=False, state=str(tmp_path), extra=[]))


def test_the_seeded_workspace_opens_the_start_page_and_is_kept_once_there(tmp_path):
    lab = _lab_start()
    assert lab.seed_workspace(tmp_path) is True
    saved = json.loads(next(tmp_path.glob("*.jupyterlab-workspace")).read_text())
    assert saved["data"]["notebook:exercises/START.ipynb"]["data"]["path"] == "exercises/START.ipynb"
    assert saved["data"]["file-browser-filebrowser:cwd"]["path"] == "exercises"
    assert lab.seed_workspace(tmp_path) is False       # a student's own layout is not overwritten


@pytest.mark.slow   # loading the configuration imports jupyter_server, Jupytext and nbgrader's handlers (seconds)
def test_the_student_configuration_refuses_what_is_not_the_exercises_or_the_book():
    ns = {"get_config": __import__("traitlets.config", fromlist=["Config"]).Config,
          "__file__": str(REPO / "lab" / "student" / "jupyter_server_config.py")}
    exec(compile((REPO / "lab" / "student" / "jupyter_server_config.py").read_text(), "cfg", "exec"), ns)
    refused = ns["refused"]
    for path in ("solutions", "solutions/ch02-nees/reference.py", "/autograder/rules.py", "tests", "build",
                 "lessonkit.egg-info", "Makefile", "lab/student/jupyter_server_config.py", "pyproject.toml",
                 "exercises/../solutions/ch02-nees/cases.py", "book/../tests", "./solutions"):
        assert refused(path), path
    for path in ("", "exercises", "exercises/ch02-nees/ch02-nees.ipynb", "book/02-nees.md", "jupytext.toml"):
        assert not refused(path), path
    config = ns["c"]
    assert config.ServerApp.jpserver_extensions["nbgrader.server_extensions.formgrader"] is False
    assert config.ServerApp.jpserver_extensions["nbgrader.server_extensions.validate_assignment"] is True
    page = json.loads((REPO / "lab" / "student" / "labconfig" / "page_config.json").read_text())
    assert {"@jupyter/nbgrader:formgrader", "@jupyter/nbgrader:create-assignment", "@jupyter/nbgrader:course-list",
            "@jupyterlab/apputils-extension:announcements"} <= set(page["disabledExtensions"])
    assert "@jupyter/nbgrader:validate-assignment" not in page["disabledExtensions"]
    overrides = json.loads((REPO / "lab" / "student" / "settings" / "overrides.json").read_text())
    assert overrides["@jupyterlab/docmanager-extension:plugin"]["defaultViewers"]["markdown"] == "Jupytext Notebook"
