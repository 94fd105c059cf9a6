"""``lessonkit check``: is my estimator honest? A consistency and accuracy report from its logs, and a CI gate.

Usage::

    lessonkit check FILE|DIR [FILE ...] [--est TOPIC [--est TOPIC ...]]
                    [--truth TOPIC|FILE | --truth-dir DIR | --against TOPIC]
                    [--align none|first|se|sim|posyaw] [--delta N --delta-unit f|m]
                    [--format auto|tum|csv|kitti|euroc] [--t-max-diff S] [--t-offset S] [--skip-first S]
                    [--out report.html] [--json summary.json]
                    [--fail-on VERDICT[,VERDICT]] [--min-paired FRACTION] [--allow-unassessed] [--quiet] [--debug]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .alignment import ALIGN_MODES
from .readers import FORMATS, CheckError

__all__ = ["main", "EXIT_CODES", "FAIL_WORDS"]

FAIL_WORDS = ("overconfident", "underconfident", "inconsistent", "not-assessed")

#: the exit statuses a pipeline can rely on
EXIT_CODES = {0: "the gate passed (or no --fail-on was given)",
              1: "the --fail-on gate failed: a listed verdict was reached, nothing was assessed (unless "
                 "--allow-unassessed), or less than --min-paired of an estimate was paired",
              2: "bad usage or bad input (one line on stderr naming the file, line or message)",
              3: "an internal error of lessonkit check (a bug; --debug prints the traceback)"}

_EXIT_HELP = "exit status:\n" + "\n".join(f"  {k}  {v}" for k, v in EXIT_CODES.items())

_CSV_HELP = """CSV columns (one header line, comma separated, '#' lines ignored):
  t (or time/timestamp) seconds; x, y[, z] metres;
  orientation: qx, qy, qz, qw  or  yaw (rad)  (optional);
  covariance: cov_<a>_<b>, a, b in x y z roll pitch yaw, e.g. cov_x_x, cov_x_y, cov_y_y, cov_yaw_yaw
    (rotational part about the world axes, rad^2; a dimension without its variance is not assessed;
    a variance of 0 or >= 1e5 in a message means 'unknown': that message is left out of the test);
  innovations (optional, for NIS): nu_0 .. nu_<m-1> and S_<i>_<j> for i <= j (nu = nan on a row: no update).
A bag carries no innovations (no ROS message has them): pass them as a CSV of t, nu_*, S_*_* with --innovations.
Other files: TUM (t x y z qx qy qz qw), KITTI (3x4 pose per line; pairs with a KITTI truth by line),
EuRoC ground truth (data.csv: t [ns], p, q as w x y z)."""

DESCRIPTION = """Consistency (NEES per block, NIS, 95 % coverage, time correlation accounted for) and
accuracy (ATE, RPE, drift) of an estimator's logs: ROS 1/2 bags, MCAP, TUM, CSV, KITTI, EuRoC.
The run verdict, which --fail-on uses, combines the blocks' tests with Holm's correction, so an
honest log fails a 95 % gate about 5 % of the time, not once per block."""


def _fraction(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a fraction in [0, 1], got {text!r}") from None
    if not 0 <= v <= 1:
        raise argparse.ArgumentTypeError(f"expected a fraction in [0, 1], got {text!r}")
    return v


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        """Bad usage: one line on stderr and exit 2, like every other user error."""
        self.exit(2, f"lessonkit check: error: {' '.join(message.split())} (lessonkit check --help)\n")


def _parser():
    c = _Parser(prog="lessonkit check", description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
                epilog=_EXIT_HELP + "\n\n" + _CSV_HELP)
    c.add_argument("path", nargs="+", metavar="FILE|DIR",
                   help="a bag (.bag, .mcap, .db3 or ROS 2 bag directory), a TUM/CSV/KITTI/EuRoC file, several "
                        "estimate files (one comparison table), or a directory of runs")
    c.add_argument("--est", metavar="TOPIC", action="append",
                   help="estimate topic (bags): nav_msgs/Odometry or PoseWithCovarianceStamped; repeat it to "
                        "compare several estimators in one table")
    g = c.add_mutually_exclusive_group()
    g.add_argument("--truth", metavar="TOPIC|FILE", help="truth: a topic of the same bag, or a file / another bag")
    g.add_argument("--truth-dir", metavar="DIR", help="campaign: truth files named like the runs in PATH")
    g.add_argument("--against", metavar="TOPIC", help="no truth: compare with a second estimator's topic")
    c.add_argument("--truth-topic", metavar="TOPIC", help="topic to read when --truth / --truth-dir names bags")
    c.add_argument("--truth-frame", metavar="FRAME",
                   help="truth from a tf2_msgs/TFMessage topic (e.g. --truth /tf): the transforms of this child frame")
    c.add_argument("--format", choices=FORMATS, default="auto",
                   help="format of the text files (default auto: told apart by their first lines)")
    c.add_argument("--truth-format", choices=FORMATS, default=None, help="format of a truth file (default: --format)")
    c.add_argument("--align", choices=ALIGN_MODES, default="none",
                   help="alignment of the estimate onto the truth (default none: same frame); posyaw: yaw + "
                        "translation, 4-DoF least squares (VIO)")
    c.add_argument("--delta", type=float, default=1.0, metavar="N", help="RPE step (default 1)")
    c.add_argument("--delta-unit", choices=("f", "m"), default="f",
                   help="RPE step unit: f frames, m metres of the truth's path (evo's --delta_unit)")
    c.add_argument("--t-max-diff", type=float, default=0.01, metavar="S",
                   help="max |dt| for associating stamps, seconds (default 0.01, as evo)")
    c.add_argument("--innovations", metavar="FILE.csv",
                   help="NIS from a CSV of innovations (t, nu_0.., S_i_j..) logged beside a bag or file; "
                        "ROS messages carry no innovations, so bags get NIS only this way")
    c.add_argument("--interpolate", action="store_true",
                   help="evaluate the truth at the estimate's stamps (linear position, slerp orientation) between "
                        "truth stamps each within --t-max-diff, instead of pairing nearest stamps")
    c.add_argument("--t-offset", type=float, default=0.0, metavar="S", help="added to the truth stamps, seconds")
    c.add_argument("--skip-first", type=float, default=0.0, metavar="S",
                   help="leave out the estimate's first S seconds (a filter's warm-up)")
    c.add_argument("--dims", choices=("auto", "2d", "3d"), default="auto",
                   help="planar (x, y, yaw) or 3-D; auto: planar when z, roll and pitch are zero in both")
    c.add_argument("--window", type=int, default=None, metavar="N", help="samples per window of the NEES lanes")
    c.add_argument("--confidence", type=float, default=0.95, help="band confidence (default 0.95)")
    c.add_argument("--out", metavar="report.html", help="write the self-contained HTML report")
    c.add_argument("--json", metavar="summary.json", help="write the JSON summary")
    c.add_argument("--fail-on", metavar="VERDICT[,VERDICT]", default="",
                   help="exit 1 when the run verdict (blocks combined by Holm) is one of: " + ", ".join(FAIL_WORDS)
                        + "; with a gate, nothing assessed and too few pairs fail it too")
    c.add_argument("--min-paired", type=_fraction, default=0.5, metavar="FRACTION",
                   help="with --fail-on: fail when less than this share of an estimate's poses is paired "
                        "(default 0.5)")
    c.add_argument("--allow-unassessed", action="store_true",
                   help="with --fail-on: pass when no consistency test was possible (no truth, no covariance)")
    c.add_argument("--quiet", action="store_true", help="no progress or summary on the terminal")
    c.add_argument("--debug", action="store_true", help="print the traceback of an internal error")
    return c


def _fail_set(text):
    words = {w.strip() for w in text.split(",") if w.strip()}
    bad = words - set(FAIL_WORDS)
    if bad:
        raise CheckError(f"--fail-on: unknown verdict(s) {', '.join(sorted(bad))}; expected {', '.join(FAIL_WORDS)}")
    if "inconsistent" in words:
        words |= {"overconfident", "underconfident"}
    return words


def _gate(summary, args, fail):
    """Attach the run verdict and the gate's reasons to one estimate's (or a campaign's) summary."""
    from .stats import run_verdict

    rv = run_verdict(summary["verdicts"], args.confidence)
    summary["run_verdict"] = rv
    got = {summary["verdicts"][n]["verdict"] for n in rv["rejected"]}
    if got:
        got.add("inconsistent")
    reasons = sorted(got & fail)
    if rv["verdict"] == "not assessed" and fail:
        if "not-assessed" in fail:
            reasons.append("not-assessed")
        elif not args.allow_unassessed:
            why = summary["verdicts"].get("consistency", {}).get("detail", "no consistency test")
            reasons.append(f"nothing assessed: {why}; --allow-unassessed accepts that")
    if fail:
        for info in summary.get("read", []):
            if "paired" not in info:
                continue
            base = info["read"] - info["dropped"].get("skip-first", 0)
            share = info["paired"] / base if base else 0.0
            if share < args.min_paired:
                who = Path(info["file"]).name + (f" {info['topic']}" if info.get("topic") else "")
                reasons.append(f"paired {share:.0%} of the estimate {who} ({info['paired']} of {base} poses) "
                               f"< --min-paired {args.min_paired:.0%}")
    summary["fail_on"] = {"verdicts": sorted(fail), "hit": reasons}
    return reasons


def _terminal(summary):
    from . import report as Rp
    from .run import describe_read

    lines = []
    for info in summary.get("read", []):
        lines.append("  read " + describe_read(info))
    rv = summary.get("run_verdict")
    if rv is not None:
        lines.append(f"  {'run verdict':<26} {rv['verdict']:<15} {rv['method']}")
    for name, v in summary["verdicts"].items():
        lines.append(f"  {name:<26} {v['verdict']:<15} {v.get('detail', '')}")
    acc = summary.get("accuracy_table")
    if acc:
        lines.append("  " + ", ".join(f"{k} {Rp.fmt(v) if isinstance(v, float) else v}" for k, v in acc.items()))
    for w in summary.get("warnings", []):
        lines.append("  warning: " + w)
    for n in summary.get("notes", []):
        lines.append("  note: " + n)
    return "\n".join(lines)


def _comparison_terminal(summary):
    rows = summary["comparison"]
    keys = [k for k in rows[0] if k != "estimate" and not k.endswith(" verdict")]

    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else ("–" if v is None else str(v))
    cols = ["estimate"] + keys
    cells = [[r["estimate"]] + [fmt(r.get(k)) for k in keys] for r in rows]
    width = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    out = [f"  comparison (one truth, {len(rows)} estimates; run verdicts):",
           "  " + "  ".join(c.ljust(w) for c, w in zip(cols, width))]
    out += ["  " + "  ".join(c.ljust(w) for c, w in zip(row, width)) for row in cells]
    return "\n".join(ln.rstrip() for ln in out)


def _run(args):
    from . import report as Rp
    from .run import run_check

    fail = _fail_set(args.fail_on)
    summary, figures = run_check(args)
    parts = summary["estimates"] if summary["mode"] == "comparison" else [summary]
    hit = []
    for s in parts:
        reasons = _gate(s, args, fail)
        hit += [(f"{s['label']}: " if len(parts) > 1 else "") + r for r in reasons]
        if len(parts) > 1:
            for row in summary["comparison"]:
                if row["estimate"] == s["label"]:
                    row["verdict"] = s["run_verdict"]["verdict"]
    if len(parts) > 1:
        summary["fail_on"] = {"verdicts": sorted(fail), "hit": hit}
    if args.json:
        Path(args.json).write_text(Rp.json_summary(summary), encoding="utf-8")
    if args.out:
        name = ", ".join(Path(str(p)).name for p in args.path)
        summary["title"] = "Is the estimator honest? " + name
        summary["subtitle"] = f"lessonkit check · {summary['mode']} · " + " ".join(str(p) for p in args.path)
        Path(args.out).write_text(Rp.html_report(summary, figures), encoding="utf-8")
    if not args.quiet:
        if len(parts) > 1:
            print(_comparison_terminal(summary))
        for s in parts:
            if len(parts) > 1:
                print(f"  -- {s['label']}")
            print(_terminal(s))
        if args.out:
            print(f"  report: {args.out}")
    if hit:
        print("lessonkit check: failing on " + "; ".join(hit) + " (--fail-on)", file=sys.stderr)
        return 1
    return 0


def main(argv=None):
    """``lessonkit check ...``; returns the exit status (see :data:`EXIT_CODES`)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["check"]:      # called with the subcommand's name (python -m lessonkit.check.cli check ...)
        argv = argv[1:]
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:      # argparse: --help (0) or bad usage (2), already printed
        return int(exc.code or 0)
    import warnings

    try:
        with warnings.catch_warnings():
            if not args.debug:
                warnings.simplefilter("ignore")   # numerical warnings on damaged data: the message says it
            return _run(args)
    except CheckError as exc:
        print("lessonkit check: error: " + " ".join(str(exc).split()), file=sys.stderr)
        return 2
    except (OSError, UnicodeError, MemoryError) as exc:
        print(f"lessonkit check: error: {type(exc).__name__}: " + " ".join(str(exc).split()), file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the edge: a bug must not look like a failed gate
        if args.debug:
            import traceback

            traceback.print_exc()
        msg = " ".join(str(exc).split())[:300]
        print(f"lessonkit check: internal error: {type(exc).__name__}: {msg} (a bug in lessonkit check; "
              "--debug prints the traceback)", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
