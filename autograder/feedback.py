"""Per-student feedback HTML: our messages only.

Built from a :class:`autograder.verdict.SubmissionResult`, never from the executed notebook, so it
cannot contain the hidden tests' code, their inputs, their expected values or a traceback of theirs.
Visible checks may show what the function returned; hidden checks only say passed / failed and the
hint.
"""
from __future__ import annotations

import html
from pathlib import Path

from autograder import atomic
from autograder.records import Status
from lessonkit.palette import ALARM, BAND, HONEST, INK, TRUTH

_CSS = f"""
body{{font-family:system-ui,sans-serif;max-width:52rem;margin:2rem auto;padding:0 1rem;color:{INK};line-height:1.45}}
h1{{font-size:1.4rem}} h2{{font-size:1.1rem;margin-top:1.6rem}}
.status{{display:inline-block;padding:.1rem .5rem;border-radius:.3rem;background:{BAND}}}
.status.bad{{background:{ALARM};color:#fff}} .ok{{color:{TRUTH}}} .fail{{color:{ALARM}}}
li{{margin:.25rem 0}} .note{{border-left:4px solid {HONEST};padding:.3rem .6rem;margin:.4rem 0}}
table{{border-collapse:collapse}} td,th{{padding:.2rem .6rem;border-bottom:1px solid {BAND};text-align:left}}
"""


def render(result) -> str:
    """The feedback page of one submission (a complete HTML document, all text escaped)."""
    e = html.escape
    bad = result.status != Status.GRADED
    out = ["<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
           f"<title>Feedback: {e(result.assignment)} - {e(result.student)}</title>",
           f"<style>{_CSS}</style></head><body>",
           f"<h1>{e(result.assignment)}: feedback for {e(result.student)}</h1>",
           f"<p>Score: <strong>{result.score:g} / {result.max_score:g}</strong> "
           f"<span class='status{' bad' if bad else ''}'>{e(result.status)}</span></p>"]
    for note in result.notes:
        out.append(f"<p class='note'>{e(note)}</p>")
    out.append("<table><tr><th>part</th><th>score</th></tr>")
    for name, p in result.parts.items():
        out.append(f"<tr><td>{e(name)}</td><td>{p.score:g} / {p.points:g}</td></tr>")
    for gid, (pts, score) in getattr(result, "manual", {}).items():
        shown = "pending (your instructor grades it)" if score is None else f"{score:g} / {pts:g}"
        out.append(f"<tr><td>{e(gid)} (written answer)</td><td>{e(shown)}</td></tr>")
    out.append("</table>")
    if getattr(result, "pending", 0):
        out.append(f"<p class='note'>{result.pending:g} point(s) of written answers are pending: your "
                   "instructor grades them by hand; this score does not include them yet.</p>")
    for name, p in result.parts.items():
        out.append(f"<h2>{e(name)}: {p.score:g} / {p.points:g}</h2>")
        for note in p.notes:
            out.append(f"<p class='note'>{e(note)}</p>")
        out.append("<ul>")
        for i, c in enumerate(p.cases, 1):
            kind = "visible" if c.visible else "hidden"
            if c.passed:
                out.append(f"<li class='ok'>check {i} ({kind}, {c.points:g} pt): passed</li>")
            else:
                out.append(f"<li class='fail'>check {i} ({kind}, {c.points:g} pt): failed - {e(c.message)}</li>")
        out.append("</ul>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def write(result, feedback_dir) -> Path:
    """Write ``<feedback_dir>/<student>/<assignment>/<assignment>.html`` (nbgrader's layout)."""
    path = Path(feedback_dir) / result.student / result.assignment / f"{result.assignment}.html"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic.write_text(path, render(result))  # a full disk leaves the previous page, not half of one
    return path
