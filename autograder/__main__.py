"""``python -m autograder``: scaffold an assignment, release the exercises, grade submissions.

    python -m autograder new chNN-slug                  # an example assignment in solutions/chNN-slug/
    python -m autograder release [NAME ...] [--solutions DIR] [--exercises DIR] [--check]
    python -m autograder bundle OUT [--book book/_build/html] [--site URL]   # + START.ipynb
    python -m autograder grade SUBMISSIONS --assignment NAME --out grades.csv
                               [--jobs N] [--timeout S] [--db URL] [--no-sandbox]
                               [--disk-quota MIB] [--nproc N]
                               [--lms canvas|moodle] [--cluster tcp://HOST:8786] ...

Besides grades.csv, grade writes report.html and misconceptions.csv (the class report) beside it.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _release(args) -> int:
    from autograder import build, release

    names = args.names or None
    if args.check:
        sources = build.stale(args.solutions, names)
        for name in sources:
            print(f"out of date: solutions/{name}/{name}.ipynb (run: python -m autograder release)")
        stale = release.stale(args.solutions, args.exercises, names)
        for name in stale:
            print(f"out of date: exercises/{name}/{name}.ipynb (run: python -m autograder release)")
        return 1 if stale or sources else 0
    for name in names or build.assignments(args.solutions):   # the source notebooks first
        build.write(name, args.solutions)
    for path in release.release(args.solutions, args.exercises, names):
        print(f"wrote {path}")
    return 0


def _new(args) -> int:
    from autograder.new import scaffold

    try:
        folder = scaffold(args.name)
    except ValueError as exc:
        print(f"autograder: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {folder} (an example assignment; course.toml lists it). Next: python -m autograder release "
          f"{args.name}")
    return 0


def _bundle(args) -> int:
    from autograder import release, start

    try:
        files = release.bundle(args.out, args.exercises, args.book)
        book = (Path(args.out) / "book").is_dir()
        site = args.site if args.site else ("book/" if book else None)
        note = ("The chapter links open the book's pages in this folder (`book/`)." if site == "book/" else
                f"The chapter links go to the course website ({site})." if site else
                "Your instructor tells you where the course website is.")
        files.append(start.write(Path(args.out) / "START.ipynb", site=site, chapters_live=None, book_note=note,
                                 exercises="exercises/"))
    except (release.ReleaseError, ValueError) as exc:
        print(f"autograder: {exc}", file=sys.stderr)
        return 2
    with open(Path(args.out) / "README.md", "a", encoding="utf-8") as readme:
        readme.write(STUDENT_LAB)
    print(f"wrote the student bundle ({len(files)} items, no solutions) to {args.out}; "
          f"students open it with: cd {args.out} && jupyter lab START.ipynb")
    return 0


#: how a student works with the bundle in JupyterLab on their own machine (appended to its README)
STUDENT_LAB = """
## In JupyterLab on your own machine

    pip install numpy scipy jupyterlab nbgrader     # nbgrader only for the Validate button
    cd <this folder>
    jupyter lab START.ipynb

`START.ipynb` lists the exercises in the order of the book and says how the checks, the hints and
Validate work. nbgrader also adds instructor tools (Formgrader, Create Assignment, the Assignment and
Course lists) that a student does not need; to hide them:

    jupyter labextension disable @jupyter/nbgrader:formgrader @jupyter/nbgrader:create-assignment \\
        @jupyter/nbgrader:course-list @jupyter/nbgrader:assignment-list @jupyter/nbgrader:menu
"""


def grade_records(args):
    """The ``grade`` flags as the records :func:`autograder.grade.grade_batch` takes:
    ``(GradeOptions, Sandbox)`` (ValueError naming the field for a bad value)."""
    from autograder.records import Cluster, GradeOptions, Lms, Sandbox

    options = GradeOptions(jobs=args.jobs, timeout=args.timeout, submission_timeout=args.submission_timeout,
                           solutions=args.solutions, feedback_dir=args.feedback, db=args.db, json_out=args.json,
                           zip_regexp=args.zip_regexp, progress=not args.no_progress,
                           lms=Lms(args.lms, out=args.lms_out, assignment_id=args.lms_assignment_id) if args.lms else None,
                           cluster=Cluster(args.cluster) if args.cluster else None)
    sandbox = Sandbox(enabled=not args.no_sandbox, nproc=args.nproc,
                      disk_quota=None if args.disk_quota is None else args.disk_quota * 1024 ** 2)
    return options, sandbox


def _grade(args) -> int:
    from autograder import grade

    try:
        options, sandbox = grade_records(args)
    except ValueError as exc:  # a bad flag value, named
        print(f"autograder: {exc}", file=sys.stderr)
        return 2
    try:
        results = grade.grade_batch(args.submissions, args.assignment, args.out, options, sandbox)
    except grade.GradingError as exc:
        print(f"autograder: {exc}", file=sys.stderr)
        return 2
    counts = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    print(f"graded {len(results)} submission(s) of {args.assignment}: "
          + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) + f"; grades in {args.out}")
    out_dir = Path(args.out).resolve().parent
    print(f"class report: {out_dir / 'report.html'} (and {out_dir / 'misconceptions.csv'})")
    if args.lms:
        from autograder.lms import default_path
        print(f"{args.lms} import file: {args.lms_out or default_path(args.lms, out_dir)}")
    return grade.exit_code(results)


def main(argv=None) -> int:
    from autograder.config import DEFAULT_CELL_TIMEOUT, DISK_QUOTA, NPROC, without_iri_format_checker

    without_iri_format_checker()   # before anything imports nbformat: seconds off every command
    from autograder.collect import ZIP_REGEXP

    ap = argparse.ArgumentParser(prog="python -m autograder", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    n = sub.add_parser("new", help="scaffold a working example assignment in solutions/chNN-slug/")
    n.add_argument("name", help="the assignment's name, chNN-slug (e.g. ch11-weighted-mean)")
    n.set_defaults(func=_new)
    r = sub.add_parser("release", help="rebuild the source notebooks, regenerate exercises/ (nbgrader generate_assignment)")
    r.add_argument("names", nargs="*", metavar="NAME", help="only these assignments (default: all)")
    r.add_argument("--solutions", type=Path, default=None, help="solutions folder (default: the repo's)")
    r.add_argument("--exercises", type=Path, default=None, help="exercises folder (default: the repo's)")
    r.add_argument("--check", action="store_true", help="only report exercises that are out of date")
    r.set_defaults(func=_release)
    b = sub.add_parser("bundle", help="write what students get: released notebooks (+ the built book), no solutions")
    b.add_argument("out", type=Path, help="an empty or new folder")
    b.add_argument("--exercises", type=Path, default=None, help="released notebooks (default: the repo's exercises/)")
    b.add_argument("--book", type=Path, default=None, help="a built book to include (e.g. book/_build/html)")
    b.add_argument("--site", default=None, metavar="URL",
                   help="the course website (ending in /): START.ipynb links each chapter's page there "
                        "(default: the bundle's book/ when --book is given)")
    b.set_defaults(func=_bundle)
    g = sub.add_parser("grade", help="grade a folder (nbgrader layout) or an LMS zip of submissions")
    g.add_argument("submissions", type=Path, help="SUBMISSIONS/<student>/<assignment>/<assignment>.ipynb or a zip")
    g.add_argument("--assignment", required=True, help="assignment name, e.g. ch02-nees")
    g.add_argument("--out", required=True, type=Path, help="grades CSV to write")
    g.add_argument("--jobs", type=int, default=2, help="parallel workers (default 2)")
    g.add_argument("--timeout", type=int, default=DEFAULT_CELL_TIMEOUT, help="seconds per cell (default 30)")
    g.add_argument("--submission-timeout", type=float, default=None,
                   help="wall-clock seconds per submission (default max(120, 10 x --timeout))")
    g.add_argument("--db", default=None, help="gradebook SQLAlchemy URL (default sqlite:///<out dir>/gradebook.db)")
    g.add_argument("--no-sandbox", action="store_true", help="run kernels without bubblewrap (trusted code only)")
    g.add_argument("--disk-quota", type=int, default=None, metavar="MIB",
                   help="writable space per submission in MiB, a RAM-backed tmpfs (default "
                        f"{DISK_QUOTA // 1024 ** 2}, or $AUTOGRADER_DISK_QUOTA in bytes)")
    g.add_argument("--nproc", type=int, default=None, metavar="N",
                   help=f"processes + threads per student kernel (default {NPROC}, or $AUTOGRADER_NPROC)")
    g.add_argument("--solutions", type=Path, default=None, help="solutions folder (default: the repo's)")
    g.add_argument("--feedback", type=Path, default=None, help="feedback folder (default <out dir>/feedback)")
    g.add_argument("--json", type=Path, default=None, help="also write the full results as JSON")
    g.add_argument("--zip-regexp", default=ZIP_REGEXP,
                   help="file name pattern of an LMS zip (default: nbgrader ZipCollect names, then Canvas's and Moodle's)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    g.add_argument("--lms", choices=("canvas", "moodle"), default=None,
                   help="also write the grades in this LMS's import format (default file <out dir>/<lms>-grades.csv)")
    g.add_argument("--lms-out", type=Path, default=None, help="where to write the LMS import file")
    g.add_argument("--lms-assignment-id", type=int, default=None,
                   help="Canvas: the assignment's numeric id (in its URL), so the import updates that assignment")
    g.add_argument("--cluster", default=None, metavar="ADDRESS",
                   help="grade on a dask.distributed scheduler's workers, e.g. tcp://scheduler-host:8786 "
                        "(--jobs is then ignored: the workers' threads set the parallelism)")
    g.set_defaults(func=_grade)
    args = ap.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
