"""Release (nbgrader generate_assignment) and the grader's refusals, without grading anything."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from autograder import grade, release, sandbox

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def fresh():
    return release.generate(REPO / "solutions")


def test_committed_exercises_are_what_release_generates(fresh):
    assert sorted(fresh) == sorted(p.name for p in (REPO / "exercises").iterdir() if p.is_dir())
    for name, nb in fresh.items():
        committed = json.loads((REPO / "exercises" / name / f"{name}.ipynb").read_text())
        assert release.normalise(committed) == release.normalise(nb), \
            f"exercises/{name} is out of date: run python -m autograder release"


def test_release_strips_solutions_and_hidden_tests(fresh):
    for name, nb in fresh.items():
        text = json.dumps(nb)
        assert "BEGIN HIDDEN TESTS" not in text and "BEGIN SOLUTION" not in text, name
        src = json.loads((REPO / "solutions" / name / f"{name}.ipynb").read_text())
        assert "BEGIN HIDDEN TESTS" in json.dumps(src) and "BEGIN SOLUTION" in json.dumps(src)
        stubs = [c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("solution")]
        assert stubs and all("raise NotImplementedError()" in "".join(c["source"]) for c in stubs
                             if c["cell_type"] == "code")
        assert all("".join(c["source"]).strip() == "YOUR ANSWER HERE" for c in stubs if c["cell_type"] == "markdown")
        tests = [c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("grade")]
        assert tests and all(c["metadata"]["nbgrader"]["locked"] for c in tests if c["cell_type"] == "code")


def test_normalise_sees_a_changed_cell(fresh):
    name, nb = next(iter(fresh.items()))
    changed = json.loads(json.dumps(nb))
    changed["cells"][0]["source"] = "edited"
    assert release.normalise(changed) != release.normalise(nb)


def test_refuses_without_bwrap_unless_told(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(sandbox, "bwrap_path", lambda: None)
    with pytest.raises(grade.GradingError, match="--no-sandbox"):
        grade.check_sandbox()
    from autograder.__main__ import main

    code = main(["grade", str(tmp_path), "--assignment", "ch02-nees", "--out", str(tmp_path / "g.csv")])
    assert code == 2 and "bwrap" in capsys.readouterr().err


def test_kernel_argv_hides_and_limits(tmp_path):
    job = {k: tmp_path / k for k in ("work", "runtime", "emit", "home", "tmp")}
    for d in job.values():
        d.mkdir()
    job["emit_file"] = job["emit"] / "records.jsonl"
    argv = sandbox.kernel_argv(job, hide=[REPO, REPO / "solutions"], memory=10**9, uid=61234)
    joined = " ".join(argv)
    assert argv[0].endswith("bwrap") and "--unshare-net" in argv and "--cap-drop" in argv
    # the repository is covered by its own tmpfs, or (a clone under /tmp, as CI's may be) by /tmp's
    under_tmp = Path("/tmp") in REPO.resolve().parents
    assert (f"--tmpfs {REPO}" in joined) != under_tmp and "--tmpfs /tmp " in joined
    assert f"--bind {job['emit']} {job['emit']}" in joined
    assert "--as=1000000000" in joined and argv[-2:] == ["-f", "{connection_file}"]
    assert "--clearenv" in argv and f"AUTOGRADER_EMIT {job['emit_file']}" in joined
    # a hidden folder that holds the system (say, grading from /usr) is left alone, or nothing starts
    argv = sandbox.kernel_argv(job, hide=[Path("/usr"), Path("/")], uid=61234)
    assert "--tmpfs /usr" not in " ".join(argv) and "--tmpfs / " not in " ".join(argv)


def test_a_submission_past_its_deadline_is_stopped(tmp_path):
    """The pool kills a worker that overruns and reports a whole-submission timeout (no grading)."""
    got = []
    from autograder.records import Sandbox, Task

    task = Task(student="s", assignment="a", notebook=str(tmp_path / "x.ipynb"), template=str(tmp_path),
                job_dir=str(tmp_path / "job"), timeout=1, sandbox=Sandbox(enabled=False, memory=10**9))
    grade.WorkerPool(1, deadline=0.2).run([task], lambda t, r: got.append(r))
    assert got and got[0].whole_timeout and got[0].records == [] and got[0].status.value == "timed out"


def test_cli_help_lists_the_commands():
    out = subprocess.run([sys.executable, "-m", "autograder", "grade", "--help"], capture_output=True, text=True)
    for flag in ("--assignment", "--out", "--jobs", "--timeout", "--db", "--no-sandbox"):
        assert flag in out.stdout


def test_student_bundle_has_the_notebooks_and_no_solutions(tmp_path):
    from autograder.__main__ import main

    out = tmp_path / "bundle"
    assert main(["bundle", str(out)]) == 0
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    names = sorted(p.name for p in (REPO / "exercises").iterdir() if p.is_dir())
    assert files == sorted([f"exercises/{n}/{n}.ipynb" for n in names] + ["README.md", "START.ipynb"])
    text = "\n".join((out / f).read_text() for f in files)
    assert "BEGIN SOLUTION" not in text and "BEGIN HIDDEN" not in text and "Model answer" not in text
    for case in ("np.array([1.0, 0.5, -0.2])",):  # a hidden input of ch02-nees
        assert case not in text
    assert main(["bundle", str(out)]) == 2  # never over an existing bundle


def _completed(name):
    """A student's completed copy of the released notebook: each solution cell holds the reference
    function (as a student who solved it would write), each written answer some text."""
    from autograder.spec import load_spec

    nb = json.loads((REPO / "exercises" / name / f"{name}.ipynb").read_text())
    spec = load_spec(REPO / "solutions", name)
    sources = dict(zip(spec.functions, spec.reference_sources()))
    for cell in nb["cells"]:
        meta = cell["metadata"].get("nbgrader", {})
        if meta.get("solution") and cell["cell_type"] == "code":
            cell["source"] = sources[meta["grade_id"]]
        elif meta.get("solution"):
            cell["source"] = "My answer, with the chapter's numbers."
    return nb


@pytest.mark.grading
@pytest.mark.timeout(900)
def test_nbgrader_validate_agrees_with_the_checks(tmp_path, monkeypatch):
    """nbgrader's own Validate (the validator the lab extension's button and `nbgrader validate` run):
    a notebook whose visible checks all pass validates as a success, the blank release does not."""
    from nbgrader.validator import Validator
    from traitlets.config import Config

    monkeypatch.delenv("AUTOGRADER_EMIT", raising=False)
    monkeypatch.delenv("AUTOGRADER_REFERENCE", raising=False)
    cases = [("ch02-nees", _completed("ch02-nees"), True), ("ch07-trials", _completed("ch07-trials"), True),
             ("ch02-nees", json.loads((REPO / "exercises" / "ch02-nees" / "ch02-nees.ipynb").read_text()), False)]
    for k, (name, nb, ok) in enumerate(cases):
        path = tmp_path / str(k) / f"{name}.ipynb"
        path.parent.mkdir()
        path.write_text(json.dumps(nb))
        c = Config()
        c.Execute.timeout = 120
        results = Validator(config=c).validate(str(path))
        assert not results.get("changed") and not results.get("type_changed"), (name, results)
        failed = results.get("failed", [])
        if ok:
            assert failed == [], (name, [f["raw_error"][:300] for f in failed])
        else:
            # every test cell fails, and so does every written answer left empty ("You did not provide a
            # response.")
            graded = [c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("grade")]
            assert len(failed) == len(graded), (name, len(failed), [f["source"][:60] for f in failed])
            assert any(c["cell_type"] == "markdown" for c in graded), name
