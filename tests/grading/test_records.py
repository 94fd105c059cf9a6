"""The grader's typed records (autograder/records.py): what ``grade``'s flags become, what a bad value
is told, what travels to a worker, and the statuses written to grades.csv. No grading runs here."""
import ast
import csv
import inspect
import io
import json
from pathlib import Path

import pytest

from autograder.records import Cluster, GradeOptions, Lms, RawResult, Sandbox, Status, Task

AUTOGRADER = Path(__file__).resolve().parents[2] / "autograder"


def test_grade_batch_takes_at_most_eight_parameters():
    from autograder.grade import grade_batch

    params = inspect.signature(grade_batch).parameters
    assert list(params)[:3] == ["submissions", "assignment", "out"]
    assert len(params) <= 8, list(params)


def _cli(monkeypatch, tmp_path, *flags):
    """The records the command line hands to grade_batch (grade_batch itself replaced)."""
    from autograder import __main__ as cli

    seen = {}

    def fake(submissions, assignment, out, options, sandbox):
        seen.update(args=(submissions, assignment, out), options=options, sandbox=sandbox)
        return []
    monkeypatch.setattr("autograder.grade.grade_batch", fake)
    assert cli.main(["grade", str(tmp_path / "subs"), "--assignment", "ch02-nees", "--out",
                     str(tmp_path / "g.csv"), *flags]) == 0
    return seen


def test_every_grade_flag_lands_in_its_field(monkeypatch, tmp_path):
    got = _cli(monkeypatch, tmp_path, "--jobs", "3", "--timeout", "12", "--submission-timeout", "90.5",
               "--db", "sqlite:///x.db", "--no-sandbox", "--disk-quota", "64", "--nproc", "40",
               "--solutions", "sol", "--feedback", "fb", "--json", "r.json", "--zip-regexp", r"(?P<student_id>\w+)",
               "--no-progress", "--lms", "canvas", "--lms-out", "c.csv", "--lms-assignment-id", "5150",
               "--cluster", "tcp://127.0.0.1:8786")
    assert got["options"] == GradeOptions(jobs=3, timeout=12, submission_timeout=90.5, solutions=Path("sol"),
                                          feedback_dir=Path("fb"), db="sqlite:///x.db", json_out=Path("r.json"),
                                          zip_regexp=r"(?P<student_id>\w+)", progress=False,
                                          lms=Lms("canvas", out=Path("c.csv"), assignment_id=5150),
                                          cluster=Cluster("tcp://127.0.0.1:8786"))
    assert got["sandbox"] == Sandbox(enabled=False, disk_quota=64 * 1024 ** 2, nproc=40)
    assert got["options"].deadline == 90.5


def test_defaults_are_the_documented_ones(monkeypatch, tmp_path):
    from autograder import config

    got = _cli(monkeypatch, tmp_path)
    assert got["options"] == GradeOptions() and got["sandbox"] == Sandbox()
    o, s = got["options"], got["sandbox"]
    assert (o.jobs, o.timeout, o.lms, o.cluster, o.progress) == (2, config.DEFAULT_CELL_TIMEOUT, None, None, True)
    assert o.deadline == max(120, 10 * config.DEFAULT_CELL_TIMEOUT)
    assert (s.enabled, s.memory, s.disk_quota, s.nproc) == (True, config.DEFAULT_MEMORY, None, None)


@pytest.mark.parametrize("make, field", [
    (lambda: GradeOptions(jobs=0), "jobs"),
    (lambda: GradeOptions(jobs=1.5), "jobs"),
    (lambda: GradeOptions(timeout=True), "timeout"),
    (lambda: GradeOptions(submission_timeout=-1), "submission_timeout"),
    (lambda: GradeOptions(solutions=3), "solutions"),
    (lambda: GradeOptions(db="gradebook.db"), "db"),
    (lambda: GradeOptions(zip_regexp="(unclosed"), "zip_regexp"),
    (lambda: GradeOptions(progress="no"), "progress"),
    (lambda: GradeOptions(lms="canvas"), "lms"),
    (lambda: GradeOptions(cluster="tcp://h:8786"), "cluster"),
    (lambda: Lms("blackboard"), "kind"),
    (lambda: Lms("canvas", assignment_id="12a"), "assignment_id"),
    (lambda: Cluster("tcp://h:8786/extra path"), "address"),
    (lambda: Cluster("tcp://h:8786", connect_timeout=0), "connect_timeout"),
    (lambda: Cluster("tcp://h:8786", workers_timeout="soon"), "workers_timeout"),
    (lambda: Sandbox(disk_quota=1000), "disk_quota"),
    (lambda: Sandbox(nproc=8), "nproc"),
    (lambda: Task("s", "a", "nb", "tpl", "job", 0, Sandbox()), "timeout"),
    (lambda: Task("", "a", "nb", "tpl", "job", 5, Sandbox()), "student"),
    (lambda: Task("s", "a", "nb", "tpl", "job", 5, {"enabled": True}), "sandbox"),
])
def test_a_bad_value_names_its_field(make, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        make()


def test_a_bad_flag_is_a_usage_error(tmp_path, capsys):
    from autograder import __main__ as cli

    code = cli.main(["grade", str(tmp_path), "--assignment", "ch02-nees", "--out", str(tmp_path / "g.csv"),
                     "--lms", "canvas", "--lms-assignment-id", "-3"])
    assert code == 2 and "autograder: assignment_id: expected Canvas's numeric assignment id" in capsys.readouterr().err


def test_records_are_frozen():
    import dataclasses

    for record in (GradeOptions(), Sandbox(), Lms("moodle"), Cluster("h:8786"),
                   Task("s", "a", "nb", "tpl", "job", 5, Sandbox())):
        with pytest.raises(dataclasses.FrozenInstanceError):
            record.__setattr__(dataclasses.fields(record)[0].name, None)


def test_a_task_travels_as_json_and_comes_back_equal():
    task = Task(student="ada", assignment="ch02-nees", notebook=Path("/s/ada.ipynb"), template="/t", job_dir="/j/ada",
                timeout=8, sandbox=Sandbox(memory=10 ** 9, disk_quota=64 * 2 ** 20, nproc=40),
                hide=[Path("/repo"), "/sol"], keep_autograded=True)
    line = json.dumps(task.to_json())
    assert Task.from_json(json.loads(line)) == task
    assert task.notebook == "/s/ada.ipynb" and task.hide == ("/repo", "/sol")


def test_status_text_is_what_the_csv_and_json_show():
    assert [s.value for s in Status] == ["graded", "kernel died", "timed out", "invalid", "error"]
    buf = io.StringIO()
    csv.writer(buf).writerow(list(Status))
    assert buf.getvalue() == "graded,kernel died,timed out,invalid,error\r\n"
    assert json.dumps([Status.KERNEL_DIED]) == '["kernel died"]' and f"{Status.TIMED_OUT}" == "timed out"
    assert Status("kernel died") is Status.KERNEL_DIED and Status.ERROR == "error"


@pytest.mark.parametrize("raw, status", [
    (RawResult(success=True), Status.GRADED),
    (RawResult(success=True, kernel_died=True), Status.KERNEL_DIED),
    (RawResult(success=False, timed_out=True), Status.TIMED_OUT),
    (RawResult(kernel_died=True, whole_timeout=True), Status.TIMED_OUT),
    (RawResult(), Status.INVALID),
])
def test_what_a_worker_reports_decides_the_status(raw, status):
    assert raw.status is status
    assert RawResult.of(json.loads(json.dumps(raw.to_dict()))) == raw


def _imports():
    """``{module: autograder modules it imports}``, at module level or inside functions alike."""
    mods = {p.stem for p in AUTOGRADER.glob("*.py")}
    graph = {}
    for p in AUTOGRADER.glob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module == "autograder":
                deps |= {a.name for a in node.names if a.name in mods}
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("autograder."):
                deps.add(node.module.split(".")[1])
            elif isinstance(node, ast.Import):
                deps |= {a.name.split(".")[1] for a in node.names if a.name.startswith("autograder.")}
        graph[p.stem] = deps - {p.stem}
    return graph


def test_no_import_cycle_in_autograder():
    import graphlib

    graph = _imports()
    assert graph["grade"] >= {"cluster", "pool", "records"} and "grade" not in graph["cluster"]
    graphlib.TopologicalSorter(graph).prepare()   # raises CycleError on any cycle


def test_the_grading_modules_call_no_private_function_of_another():
    mine = ("grade", "cluster", "worker", "pool", "sandbox", "collect", "config", "feedback", "report", "lms",
            "gradebook", "atomic", "records", "__main__")
    found = []
    for name in mine:
        tree = ast.parse((AUTOGRADER / f"{name}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("autograder"):
                found += [f"{name}: {a.name}" for a in node.names if a.name.startswith("_")]
            if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__") \
                    and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")):
                found.append(f"{name}:{node.lineno}: .{node.attr}")
    assert found == []
