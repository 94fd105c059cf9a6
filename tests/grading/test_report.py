"""The class report (report.html, misconceptions.csv) of a realistic class, and the data it is built on.

The class is ``nees_graded`` (tests/grading/nees_class.py: a submission of ch02-nees for each case,
graded once per session). Its expected contents come from how the class was built (which misconceptions each student
got, which submissions are broken), never from the report itself.
"""
import csv
import functools
import http.server
import re
import threading
from pathlib import Path

import pytest

from autograder import report
from autograder.spec import assignments, load_spec
from autograder.verdict import grade

import library

REPO = Path(__file__).resolve().parents[2]


# ---- the data: misconceptions are recorded machine-readably (no kernels, fast) --------------------------
@pytest.mark.parametrize("name", assignments(REPO / "solutions"))
def test_each_misconception_is_recorded_on_the_part_it_replaces(name):
    spec = load_spec(REPO / "solutions", name)
    for m in spec.mistakes:
        ns = library.notebook(spec, [m.source])[0]
        r = grade(spec, "x", {"success": True, "records": library.records(spec, ns)}, "graded")
        own = [p for p in spec.parts.values() if p.function == m.replaces and p.name in m.loses]
        assert own, m.name
        assert any(r.parts[p.name].misconception == m.name for p in own), (m.name, r.to_json())
        assert all(r.parts[p].score < spec.parts[p].points for p in m.loses)
        assert r.to_json()["parts"][own[0].name]["misconception"] in {m.name, None}


def test_forbidden_rules_are_recorded_by_id():
    spec = load_spec(REPO / "solutions", "ch02-nees")
    m = next(x for x in spec.mistakes if x.name == "explicit inverse")
    r = grade(spec, "x", {"success": True, "records": library.records(spec, library.notebook(spec, [m.source])[0])},
              "graded")
    assert r.parts["nees"].forbidden == ["inverse"] and r.parts["nees"].score == 0
    assert r.parts["nees"].misconception == "explicit inverse"   # named although every value was right
    assert r.parts["whiten"].forbidden == [] and r.parts["whiten"].misconception is None


def test_hint_and_section_come_from_the_parts_record():
    spec = load_spec(REPO / "solutions", "ch02-nees")
    question, where = report.hint_of(spec, "nees_band")
    assert (question, where) == (spec.parts["nees_band"].question, spec.parts["nees_band"].where)
    assert where.startswith("Chapter 2, ")


# ---- the realistic class ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def graded(nees_graded):
    out = nees_graded["out"]
    assert (out / "grades.csv").is_file()
    return dict(nees_graded, html=(out / "report.html").read_text(encoding="utf-8"),
                summary=report.summarise(nees_graded["spec"], list(nees_graded["results"].values())))


def test_the_class_was_graded_as_built(graded):
    room, results = graded["room"], graded["results"]
    assert len(results) == len(room) > report.SLOWEST
    for student, entry in room.items():
        r = results[student]
        assert r.status == entry["status"], (student, r.to_json())
        assert sorted({p.misconception for p in r.parts.values() if p.misconception}) == sorted(entry["mistakes"]), \
            (student, r.to_json())


def test_misconception_counts_match_the_class(graded):
    room = graded["room"]
    want = {}
    for student, entry in room.items():
        for m in entry["mistakes"]:
            want.setdefault(m, []).append(student)
    got = {m.name: sorted(m.students) for m in graded["summary"].misconceptions}
    assert got == {m.name: sorted(want.get(m.name, [])) for m in graded["spec"].mistakes}
    assert got["diagonal of P only"] and len(got["diagonal of P only"]) == max(len(v) for v in got.values())
    page = graded["html"]
    # the table ranks them by count (the class gives them different counts, the most common one alone on top)
    table = page[page.index("<h2 id='misconceptions'>"):page.index("<h2 id='problems'>")]
    ranked = re.findall(r"<tr><td class='num'><span class='count'>(\d+)</span>[^\n]*?<strong>([^<]+)</strong>", table)
    counts = [int(c) for c, _ in ranked]
    assert len(ranked) == len(graded["spec"].mistakes) and counts == sorted(counts, reverse=True), ranked
    assert ranked[0][1] == "diagonal of P only" and counts[0] > counts[1] > counts[-1], ranked
    for m in graded["summary"].misconceptions:   # each row: the count, the name, the hint, the section
        question, where = report.hint_of(graded["spec"], m.parts[0])
        mistake = next(x for x in graded["spec"].mistakes if x.name == m.name)
        question = mistake.hint or question      # the question aimed at this mistake, when it has one
        if m.name == "explicit inverse":         # the students were told the FORBIDDEN rule's hint
            from autograder.rules import FORBIDDEN
            question, where = next(r["hint"] for r in FORBIDDEN if r["id"] == "inverse").split(" - reread ")
            assert (m.question, m.where) == (question, where)
        row = re.search(r"<tr><td class='num'><span class='count'>(\d+)</span>[^\n]*?<strong>"
                        + re.escape(m.name.replace("'", "&#x27;")) + r"</strong>.*?</tr>", page)
        assert row, m.name
        assert int(row.group(1)) == len(m.students)
        assert question.replace("'", "&#x27;") in row.group(0) and where.replace("'", "&#x27;") in row.group(0)


def test_part_shares_match_the_grades(graded):
    spec, results = graded["spec"], list(graded["results"].values())
    for row in graded["summary"].parts:
        scores = [r.parts[row.name].score for r in results]
        pts = spec.parts[row.name].points
        assert row.mean == pytest.approx(sum(scores) / len(scores))
        assert (row.full, row.zero) == (sum(s == pts for s in scores), sum(s == 0 for s in scores))
        assert row.full + row.partial + row.zero == len(results)
    # the half-done student lost every part but nees for no known reason
    half = next(s for s, e in graded["room"].items() if e.get("half"))
    unknown = {row.name for row in graded["summary"].parts if half in row.unrecognised}
    assert unknown == set(spec.parts) - {"nees"}
    # a later part that fails because it calls a misconceived function is explained, not "unknown"
    band = next(s for s, e in graded["room"].items() if e["mistakes"] == ["band not divided by runs"])
    assert not any(band in row.unrecognised for row in graded["summary"].parts)


def test_problems_and_slowest_are_listed(graded):
    room, s, page = graded["room"], graded["summary"], graded["html"]
    bad = {st: e["status"] for st, e in room.items() if e["status"] != "graded"}
    assert {(st, status) for st, status, _ in s.problems} == set(bad.items())
    assert set(bad.values()) == {"timed out", "kernel died", "invalid"}
    for student, status in bad.items():
        assert re.search(rf"<td class='id'>{student}</td><td><span class='status bad'>{status}</span>", page)
    looper = next(st for st, e in room.items() if e.get("loops"))
    assert s.slowest[0][0] == looper and s.slowest[0][1] >= 10   # the 10 s cell timeout
    assert len(s.slowest) == report.SLOWEST
    assert [t[1] for t in s.slowest] == sorted((t[1] for t in s.slowest), reverse=True)


def test_misconceptions_csv_is_the_student_by_misconception_matrix(graded):
    room, spec = graded["room"], graded["spec"]
    with open(graded["out"] / "misconceptions.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    names = [m.name for m in spec.mistakes]
    assert list(rows[0])[:3 + len(names)] == ["student_id", "status", "score"] + names
    assert sorted(r["student_id"] for r in rows) == sorted(room)
    for r in rows:
        assert {n for n in names if r[n] == "1"} == set(room[r["student_id"]]["mistakes"]), r
        assert all(r[n] in ("0", "1") for n in names)
        assert float(r["score"]) == pytest.approx(graded["results"][r["student_id"]].score)
    assert {r["student_id"] for r in rows if r.get("forbidden:inverse") == "1"} == {
        st for st, e in room.items() if "explicit inverse" in e["mistakes"]}


def test_report_is_self_contained(graded):
    page = graded["html"]
    assert "<script" not in page and "<link" not in page and "<img" not in page and "@import" not in page
    assert not re.search(r"(src|href)\s*=", page) and "url(" not in page
    assert "http://" not in page and "https://" not in page
    from lessonkit.palette import ALARM, HONEST, TRUTH
    assert TRUTH in page and HONEST in page and ALARM in page


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.mark.parametrize("width", [1280, 390])
def test_report_in_chromium(graded, browser, width, tmp_path):
    """Served from 127.0.0.1: no other request, no console error, nothing wider than the screen, the
    figures and tables there; a full-page screenshot is kept for a human to look at."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(graded["out"])))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    try:
        page = browser.new_page(viewport={"width": width, "height": 900})
        requests, errors = [], []
        page.on("request", lambda req: requests.append(req.url))
        page.on("console", lambda msg: errors.append(msg.text) if msg.type == "error" else None)
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(base + "report.html", wait_until="load")
        assert requests == [base + "report.html"], requests
        assert errors == []
        assert page.evaluate("document.documentElement.scrollWidth") <= width
        svg = page.locator("#distribution + svg")
        box = svg.bounding_box()
        assert box and box["width"] >= min(width - 40, 400) and box["height"] > 150
        assert page.locator("svg rect").count() == 10
        assert page.locator("h2").all_inner_texts() == [
            "Score distribution", "Parts", "Known misconceptions: what to reteach", "Timed out, died, invalid",
            "Slowest submissions"]
        body = page.inner_text("body")
        assert "diagonal of P only" in body and "Chapter 2, 'The statistic'" in body
        for h in page.locator("td.where").all():   # every section to reread is visible, not clipped
            b = h.bounding_box()
            assert b and b["x"] >= 0 and b["x"] + b["width"] <= width + 1
        shot = tmp_path / f"report-{width}.png"
        page.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 20_000
        page.close()
    finally:
        server.shutdown()


def test_tampering_and_copied_answers_are_listed(tiny_graded):
    """The hostile classroom's report names the students zeroed on evidence, from the verdicts' own fields."""
    import classroom

    spec = load_spec(classroom.TINY, classroom.NAME)
    results = list(tiny_graded["results"].values())
    s = report.summarise(spec, results)
    listed = dict(s.integrity)
    want = {r.student for r in results
            if (r.notes and r.notes[0].startswith("No points: the notebook tampers"))
            or any("hard-coded answers earn no points" in n for p in r.parts.values() for n in p.notes)}
    assert set(listed) == want and {"monkeypatch", "transformer", "hardcode", "sneaky_transformer"} <= want
    assert "IPython transformers" in " ".join(listed["transformer"])
    assert "the function changed between the checks of one cell" in " ".join(listed["sneaky_transformer"])
    page = (tiny_graded["out"] / "report.html").read_text(encoding="utf-8")
    assert "<h2 id='integrity'>Tampering and copied answers</h2>" in page
    for student in want:
        assert f"<td class='id'>{student}</td>" in page
