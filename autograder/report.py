"""The class report: what an instructor reads after ``grade`` (``report.html`` and ``misconceptions.csv``).

Built from the batch's :class:`autograder.verdict.SubmissionResult` list and the assignment's spec only
(never from the executed notebooks): the score distribution, each part's mean and its share of
students at full, partial and zero marks, how many students reproduced each known misconception of
the assignment's ``mistakes.py`` (with the part's hint and the book section to reteach, from its
``cases.py``), the parts lost for reasons the grader did not recognise, the
submissions that timed out, whose kernel died, that were invalid or that the grader failed on, and the
slowest submissions.

The page is one self-contained HTML file: inline CSS and SVG, no script, no font, no image or link
that leaves the file, so it opens offline in any browser (tested in Chromium at 1280 and 390 px).
"""
from __future__ import annotations

import csv
import html
import math
import statistics
from dataclasses import dataclass, field
from pathlib import Path

from autograder import atomic
from autograder.records import Status
from autograder.rules import FORBIDDEN
from autograder.verdict import misconception_rules
from lessonkit.palette import ALARM, BAND, HONEST, INK, OVERCONFIDENT, TRUTH

#: the statuses listed as problems (every one but ``graded``)
PROBLEM_STATUSES = (Status.TIMED_OUT, Status.KERNEL_DIED, Status.INVALID, Status.ERROR)
SLOWEST = 10
NONE = "<span class='muted'>none</span>"


def hint_of(spec, part_name: str) -> tuple[str, str]:
    """``(question, book section)`` of a part (its record in the assignment's ``cases.py``)."""
    part = spec.parts[part_name]
    return part.question, part.where


@dataclass
class MisconceptionRow:
    name: str
    parts: list              # parts of the function it replaces, where the grader looks for it
    question: str
    where: str
    students: list = field(default_factory=list)


@dataclass
class PartRow:
    name: str
    points: float
    mean: float
    full: int
    partial: int
    zero: int
    unrecognised: list = field(default_factory=list)   # students who lost points, no known misconception


@dataclass
class ClassSummary:
    assignment: str
    max_score: float
    n: int
    scores: list
    statuses: dict
    parts: list
    misconceptions: list
    forbidden: dict          # rule id -> students
    problems: list           # (student, status, first note)
    integrity: list          # (student, what: tampering or the parts zeroed for copied answers)
    slowest: list            # (student, seconds, status)
    pending: int             # submissions with written answers still to grade


def summarise(spec, results) -> ClassSummary:
    """Everything the report shows, as data (the tests read it, the HTML and the CSV render it)."""
    results = list(results)
    statuses = {}
    for r in results:
        statuses[r.status] = statuses.get(r.status, 0) + 1
    lost_by = {m.name: set(m.loses) for m in spec.mistakes}

    def explained(r):  # the parts a recognised misconception is made in (later parts are carried forward)
        return set().union(*[lost_by.get(p.misconception, set()) for p in r.parts.values() if p.misconception])

    parts = []
    for name, part in spec.parts.items():
        got = [r.parts[name].score for r in results if name in r.parts]
        full = sum(1 for s in got if s >= part.points - 1e-9)
        zero = sum(1 for s in got if s <= 1e-9)
        row = PartRow(name, part.points, statistics.fmean(got) if got else 0.0, full, len(got) - full - zero, zero)
        row.unrecognised = [r.student for r in results if name in r.parts and r.status != Status.INVALID
                            and r.parts[name].score < part.points - 1e-9
                            and not r.parts[name].misconception and not r.parts[name].forbidden
                            and name not in explained(r)]
        parts.append(row)
    mis = []
    for m in spec.mistakes:
        own = [p for p in spec.parts.values() if p.function == m.replaces]
        lost = [p.name for p in own if p.name in m.loses] or [p.name for p in own]
        question, where = hint_of(spec, lost[0]) if lost else ("", "")
        question = m.hint or question     # the question these students were asked (hints by failure mode)
        broken = sorted(misconception_rules(spec, m))
        if broken:  # what these students were told is the rule's hint, not the part's question
            told = next(r["hint"] for r in FORBIDDEN if r["id"] == broken[0])
            question, _, reread = told.partition(" - reread ")
            where = reread or where
        row = MisconceptionRow(m.name, lost, question, where)
        row.students = [r.student for r in results
                        if any(p.misconception == m.name for p in r.parts.values())]
        mis.append(row)
    forbidden = {}
    for r in results:
        for p in r.parts.values():
            for rule in p.forbidden:
                if r.student not in forbidden.setdefault(rule, []):
                    forbidden[rule].append(r.student)
    problems = [(r.student, r.status, r.notes[0] if r.notes else "") for r in results
                if r.status in PROBLEM_STATUSES]
    integrity = []
    for r in results:
        what = []
        if getattr(r, "tampering", None):
            what.append("tampers with the grading machinery: " + "; ".join(r.tampering))
        what += [f"{name}: hard-coded answers ({p.copied})" for name, p in r.parts.items() if getattr(p, "copied", "")]
        if what:
            integrity.append((r.student, what))
    timed = [(r.student, float(r.seconds), r.status) for r in results if getattr(r, "seconds", None) is not None]
    slowest = sorted(timed, key=lambda t: (-t[1], t[0]))[:SLOWEST]
    return ClassSummary(spec.name, spec.max_score, len(results), [r.score for r in results], statuses, parts,
                        mis, forbidden, problems, integrity, slowest,
                        sum(1 for r in results if getattr(r, "pending", 0)))


# ---- the misconception matrix -------------------------------------------------------------------------
def write_misconceptions_csv(path, spec, results) -> Path:
    """``student_id, status, score`` then one 0/1 column per known misconception (``misconceptions.py``
    order) and one per FORBIDDEN rule broken in the batch (``forbidden:<id>``)."""
    summary = summarise(spec, results)
    names = [m.name for m in summary.misconceptions]
    rules = sorted(summary.forbidden)
    path = Path(path)
    with atomic.open_atomic(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["student_id", "status", "score"] + names + [f"forbidden:{r}" for r in rules])
        for r in results:
            hit = {p.misconception for p in r.parts.values() if p.misconception}
            broke = {x for p in r.parts.values() for x in p.forbidden}
            w.writerow([r.student, r.status, f"{r.score:g}"] + [int(n in hit) for n in names]
                       + [int(x in broke) for x in rules])
    return path


# ---- HTML -------------------------------------------------------------------------------------------
_CSS = f"""
*{{box-sizing:border-box}}
body{{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;color:{INK};line-height:1.45;margin:0;background:#fff}}
main{{max-width:64rem;margin:0 auto;padding:1.2rem 1rem 3rem}}
h1{{font-size:1.5rem;margin:.2rem 0 .4rem}} h2{{font-size:1.15rem;margin:2rem 0 .5rem;
  border-bottom:2px solid {BAND};padding-bottom:.2rem}}
p.lead{{margin:.2rem 0 1rem;color:{INK}}}
.cards{{display:flex;flex-wrap:wrap;gap:.6rem;margin:.8rem 0}}
.card{{flex:1 1 8.5rem;border:1px solid {BAND};border-radius:.4rem;padding:.5rem .7rem}}
.card b{{display:block;font-size:1.35rem}} .card span{{font-size:.85rem}}
.card.bad{{border-color:{ALARM}}} .card.bad b{{color:{ALARM}}}
.scroll{{overflow-x:auto;-webkit-overflow-scrolling:touch}}
table{{border-collapse:collapse;width:100%;font-size:.92rem}}
th,td{{text-align:left;vertical-align:top;padding:.35rem .5rem;border-bottom:1px solid {BAND}}}
th{{background:#f4f6f8;font-weight:600}} td.num,th.num{{text-align:right;white-space:nowrap}}
.bar{{display:flex;height:1rem;min-width:8rem;border-radius:.2rem;overflow:hidden;background:{BAND}}}
.bar i{{display:block;height:100%}}
.full{{background:{TRUTH}}} .partial{{background:{HONEST}}} .zero{{background:{ALARM}}}
.key{{font-size:.85rem;margin:.3rem 0}} .key i{{display:inline-block;width:.8rem;height:.8rem;
  border-radius:.15rem;vertical-align:-.1rem;margin:0 .25rem 0 .6rem}}
.count{{font-weight:700;font-size:1.05rem}} .where{{color:{OVERCONFIDENT};font-weight:600}}
.muted{{color:#5b6570;font-size:.88rem}}
details summary{{cursor:pointer;color:{INK}}} details{{margin-top:.2rem}}
code,.id{{font-family:ui-monospace,"DejaVu Sans Mono",monospace;font-size:.86rem}}
.status{{display:inline-block;padding:0 .4rem;border-radius:.25rem;background:{BAND};white-space:nowrap}}
.status.bad{{background:{ALARM};color:#fff}}
svg{{width:100%;max-width:46rem;height:auto;display:block}}
@media (max-width:36rem){{main{{padding:.8rem .6rem 2rem}} h1{{font-size:1.25rem}} td,th{{padding:.3rem .35rem}}
  .hide-narrow{{display:none}} svg text.minor{{display:none}}
  table.stack thead{{display:none}} table.stack tr{{display:block;border-bottom:2px solid {BAND};padding:.4rem 0}}
  table.stack td{{display:block;border:0;padding:.12rem .2rem;text-align:left}}
  table.stack td[data-label]::before{{content:attr(data-label) ": ";font-weight:600}}
  table.stack td.num{{text-align:left}}}}
"""


def _fmt(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".") if not float(x).is_integer() else f"{x:g}"


def _histogram_svg(scores, max_score) -> str:
    """Bars of the number of students per score bin (ten equal bins of [0, max], the last one closed)."""
    e = html.escape
    nbins = 10 if max_score > 0 else 1
    width = max_score / nbins if max_score > 0 else 1.0
    counts = [0] * nbins
    for s in scores:
        counts[min(nbins - 1, max(0, int(math.floor(s / width + 1e-9))))] += 1
    W, H, left, right, top, bottom = 500, 270, 48, 14, 20, 56
    pw, ph = W - left - right, H - top - bottom
    top_count = max(counts + [1])
    step = max(1, math.ceil(top_count / 5))
    ymax = step * math.ceil(top_count / step)
    out = [f'<svg viewBox="0 0 {W} {H}" role="img" aria-labelledby="hist-title" font-size="14" '
           f'font-family="system-ui,sans-serif"><title id="hist-title">Score distribution: students per '
           f'score bin, out of {e(_fmt(max_score))} points</title>']
    for k in range(0, ymax + 1, step):
        y = top + ph - ph * k / ymax
        out.append(f'<line x1="{left}" x2="{W - right}" y1="{y:.1f}" y2="{y:.1f}" stroke="{BAND}"/>'
                   f'<text x="{left - 6}" y="{y + 4:.1f}" text-anchor="end" fill="{INK}">{k}</text>')
    bw = pw / nbins
    for i, c in enumerate(counts):
        x = left + i * bw
        h = ph * c / ymax
        colour = TRUTH if i == nbins - 1 else (ALARM if i == 0 else HONEST)
        lo, hi = i * width, (i + 1) * width
        label = f"{_fmt(lo)} to {_fmt(hi)} points: {c} student{'s' if c != 1 else ''}"
        out.append(f'<rect x="{x + 2:.1f}" y="{top + ph - h:.1f}" width="{bw - 4:.1f}" height="{h:.1f}" '
                   f'fill="{colour}"><title>{e(label)}</title></rect>')
        if c:
            out.append(f'<text x="{x + bw / 2:.1f}" y="{top + ph - h - 4:.1f}" text-anchor="middle" '
                       f'fill="{INK}" font-weight="600">{c}</text>')
    for i in range(nbins + 1):
        x = left + i * bw
        minor = ' class="minor"' if i % 2 else ""   # every other label is hidden on a phone
        out.append(f'<line x1="{x:.1f}" x2="{x:.1f}" y1="{top + ph}" y2="{top + ph + 5}" stroke="{INK}"/>'
                   f'<text{minor} x="{x:.1f}" y="{top + ph + 19}" text-anchor="middle" fill="{INK}">'
                   f'{e(_fmt(i * width))}</text>')
    if scores:
        mean = statistics.fmean(scores)
        xm = left + pw * (mean / max_score if max_score else 0)
        out.append(f'<line x1="{xm:.1f}" x2="{xm:.1f}" y1="{top}" y2="{top + ph}" stroke="{OVERCONFIDENT}" '
                   f'stroke-width="2" stroke-dasharray="6 4"/>'
                   f'<text x="{min(xm + 5, W - right - 90):.1f}" y="{top + 12}" fill="{OVERCONFIDENT}" '
                   f'font-weight="600">mean {e(_fmt(round(mean, 2)))}</text>')
    out.append(f'<line x1="{left}" x2="{W - right}" y1="{top + ph}" y2="{top + ph}" stroke="{INK}"/>'
               f'<text x="{left + pw / 2}" y="{H - 8}" text-anchor="middle" fill="{INK}">score (points out of '
               f'{e(_fmt(max_score))})</text>'
               f'<text transform="translate(15 {top + ph / 2}) rotate(-90)" text-anchor="middle" '
               f'fill="{INK}">students</text></svg>')
    return "".join(out)


def _bar(full, partial, zero) -> str:
    n = max(1, full + partial + zero)
    segs = "".join(f'<i class="{cls}" style="width:{100 * k / n:.2f}%" title="{cls}: {k}"></i>'
                   for cls, k in (("full", full), ("partial", partial), ("zero", zero)) if k)
    return f'<div class="bar" aria-hidden="true">{segs}</div>'


def _pct(k, n) -> str:
    return f"{100 * k / n:.0f}%" if n else "-"


def _students(ids, limit=60) -> str:
    e = html.escape
    if not ids:
        return ""
    shown = ", ".join(f'<span class="id">{e(s)}</span>' for s in ids[:limit])
    more = f" and {len(ids) - limit} more (see misconceptions.csv)" if len(ids) > limit else ""
    return f"<details><summary>{len(ids)} student{'s' if len(ids) != 1 else ''}</summary>{shown}{more}</details>"


def render(spec, results, *, title=None) -> str:
    """The class report of one graded batch (a complete, self-contained HTML document)."""
    e = html.escape
    s = summarise(spec, results)
    n = s.n
    mean = statistics.fmean(s.scores) if s.scores else 0.0
    median = statistics.median(s.scores) if s.scores else 0.0
    full_marks = sum(1 for x in s.scores if x >= s.max_score - 1e-9)
    bad = sum(s.statuses.get(k, 0) for k in PROBLEM_STATUSES)
    title = title or f"Class report: {spec.name}"
    out = ["<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
           "<meta name='viewport' content='width=device-width, initial-scale=1'>",
           f"<title>{e(title)}</title><style>{_CSS}</style></head><body><main>",
           f"<h1>{e(title)}</h1>",
           f"<p class='lead'>{n} submission{'s' if n != 1 else ''}, out of {e(_fmt(s.max_score))} points. "
           "Every figure below comes from the grader's verdicts (the same ones as grades.csv); "
           "the misconception matrix is in misconceptions.csv beside this file.</p>",
           "<div class='cards'>",
           f"<div class='card'><b>{e(_fmt(round(mean, 2)))}</b><span>mean score ({_pct(mean, s.max_score)})</span></div>",
           f"<div class='card'><b>{e(_fmt(round(median, 2)))}</b><span>median score</span></div>",
           f"<div class='card'><b>{full_marks}</b><span>at full marks ({_pct(full_marks, n)})</span></div>",
           f"<div class='card{' bad' if bad else ''}'><b>{bad}</b><span>timed out, died, invalid or "
           "grader error</span></div>", "</div>"]
    if s.pending:
        out.append(f"<p class='muted'>{s.pending} submission(s) have written answers still to grade in "
                   "formgrader; their scores here leave those points out.</p>")
    status_line = ", ".join(f"{k} {e(st)}" for st, k in sorted(s.statuses.items(), key=lambda t: -t[1]))
    out.append(f"<p class='muted'>Statuses: {status_line}.</p>")

    out.append("<h2 id='distribution'>Score distribution</h2>")
    out.append(_histogram_svg(s.scores, s.max_score))

    out.append("<h2 id='parts'>Parts</h2>")
    out.append("<p class='key'>Share of students at<i class='full'></i>full<i class='partial'></i>partial"
               "<i class='zero'></i>zero marks.</p>")
    out.append("<div class='scroll'><table class='stack'><thead><tr><th>part</th><th class='num'>mean</th>"
               "<th class='num'>full</th><th class='num'>partial</th><th class='num'>zero</th>"
               "<th class='hide-narrow'>share</th><th>lost points, not a known misconception</th></tr></thead><tbody>")
    for p in s.parts:
        out.append(f"<tr><td><code>{e(p.name)}</code></td>"
                   f"<td class='num' data-label='mean'>{e(_fmt(round(p.mean, 2)))} / {e(_fmt(p.points))}</td>"
                   f"<td class='num' data-label='full'>{_pct(p.full, n)}</td>"
                   f"<td class='num' data-label='partial'>{_pct(p.partial, n)}</td>"
                   f"<td class='num' data-label='zero'>{_pct(p.zero, n)}</td>"
                   f"<td>{_bar(p.full, p.partial, p.zero)}</td>"
                   f"<td data-label='lost points, not a known misconception'>{_students(p.unrecognised) or NONE}</td></tr>")
    out.append("</tbody></table></div>")

    out.append("<h2 id='misconceptions'>Known misconceptions: what to reteach</h2>")
    ranked = sorted(s.misconceptions, key=lambda m: -len(m.students))
    out.append("<p class='muted'>A student counts when the values their function returned equal the "
               "misconception's own on every check of the part (the assignment's mistakes.py).</p>")
    out.append("<div class='scroll'><table class='stack'><thead><tr><th class='num'>students</th><th>misconception</th>"
               "<th>part</th><th>hint the students got</th><th>book section to reread</th></tr></thead><tbody>")
    for m in ranked:
        out.append(f"<tr><td class='num'><span class='count'>{len(m.students)}</span> "
                   f"<span class='muted'>({_pct(len(m.students), n)})</span></td>"
                   f"<td><strong>{e(m.name)}</strong>{_students(m.students)}</td>"
                   f"<td data-label='part'>{', '.join(f'<code>{e(x)}</code>' for x in m.parts)}</td>"
                   f"<td data-label='hint'>{e(m.question)}</td>"
                   f"<td data-label='reread' class='where'>{e(m.where)}</td></tr>")
    out.append("</tbody></table></div>")
    if s.forbidden:
        hints = {r["id"]: r["hint"] for r in FORBIDDEN}
        out.append("<h3>Forbidden references</h3><div class='scroll'><table class='stack'><thead><tr><th class='num'>students"
                   "</th><th>rule</th><th>what the students were told</th></tr></thead><tbody>")
        for rule, ids in sorted(s.forbidden.items(), key=lambda t: -len(t[1])):
            out.append(f"<tr><td class='num'><span class='count'>{len(ids)}</span></td>"
                       f"<td><code>{e(rule)}</code>{_students(ids)}</td>"
                       f"<td data-label='told'>{e(hints.get(rule, ''))}</td></tr>")
        out.append("</tbody></table></div>")

    out.append("<h2 id='problems'>Timed out, died, invalid</h2>")
    if s.problems:
        out.append("<div class='scroll'><table class='stack'><thead><tr><th>student</th><th>status</th><th>what happened</th>"
                   "</tr></thead><tbody>")
        for student, status, note in s.problems:
            out.append(f"<tr><td class='id'>{e(student)}</td><td><span class='status bad'>{e(status)}</span></td>"
                       f"<td>{e(note)}</td></tr>")
        out.append("</tbody></table></div>")
    else:
        out.append("<p>None: every submission ran to the end.</p>")

    if s.integrity:
        out.append("<h2 id='integrity'>Tampering and copied answers</h2>")
        out.append("<p class='muted'>Zeroed by the grader on evidence (the feedback tells the student why); "
                   "worth a conversation.</p>")
        out.append("<div class='scroll'><table class='stack'><thead><tr><th>student</th><th>evidence</th>"
                   "</tr></thead><tbody>")
        for student, what in s.integrity:
            out.append(f"<tr><td class='id'>{e(student)}</td><td>{'<br>'.join(e(w) for w in what)}</td></tr>")
        out.append("</tbody></table></div>")

    out.append("<h2 id='slowest'>Slowest submissions</h2>")
    if s.slowest:
        out.append("<div class='scroll'><table><thead><tr><th>student</th><th class='num'>seconds</th>"
                   "<th>status</th></tr></thead><tbody>")
        for student, secs, status in s.slowest:
            cls = " bad" if status in PROBLEM_STATUSES else ""
            out.append(f"<tr><td class='id'>{e(student)}</td><td class='num'>{secs:.1f}</td>"
                       f"<td><span class='status{cls}'>{e(status)}</span></td></tr>")
        out.append("</tbody></table></div>")
        secs = [r.seconds for r in results if getattr(r, "seconds", None) is not None]
        out.append(f"<p class='muted'>Median {statistics.median(secs):.1f} s per submission "
                   "(wall clock of one grading run: kernel start, the notebook, the checks).</p>")
    else:
        out.append("<p>No submission was run.</p>")
    out.append("</main></body></html>")
    return "\n".join(out) + "\n"


def write(spec, results, out_dir) -> tuple[Path, Path]:
    """Write ``<out_dir>/report.html`` and ``<out_dir>/misconceptions.csv``; returns both paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    page = out_dir / "report.html"
    atomic.write_text(page, render(spec, results))
    return page, write_misconceptions_csv(out_dir / "misconceptions.csv", spec, results)
