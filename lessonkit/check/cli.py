"""``lessonkit check``: is my estimator honest? A consistency and accuracy report from its logs.

Usage::

    lessonkit check FILE|DIR [--est TOPIC] [--truth TOPIC|FILE | --truth-dir DIR | --against TOPIC]
                    [--align none|first|se|sim] [--t-max-diff S] [--t-offset S] [--dims auto|2d|3d]
                    [--window N] [--out report.html] [--json summary.json]
                    [--fail-on VERDICT[,VERDICT]] [--quiet]

Exit status: 0 done (no verdict in ``--fail-on``), 1 a verdict listed in ``--fail-on`` was reached,
2 a user error (bad file, missing topic, bad data: one line on stderr, no traceback).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from .. import __version__
from . import analysis as A
from . import report as Rp
from .readers import CheckError, check_covariances, clean, is_bag, read_bag_tracks, read_csv_track, read_track

__all__ = ["main", "run_check"]

_CSV_HELP = """CSV columns (one header line, comma separated, '#' lines ignored):
  t (or time/timestamp) seconds; x, y[, z] metres;
  orientation: qx, qy, qz, qw  or  yaw (rad)  (optional);
  covariance: cov_<a>_<b>, a, b in x y z roll pitch yaw, e.g. cov_x_x, cov_x_y, cov_y_y, cov_yaw_yaw
    (rotational part about the world axes, rad^2; a dimension without its variance is not assessed);
  innovations (optional, for NIS): nu_0 .. nu_<m-1> and S_<i>_<j> for i <= j (nu = nan on a row: no update).
A bag carries no innovations (no ROS message has them): pass them as a CSV of t, nu_*, S_*_* with --innovations."""

FAIL_WORDS = ("overconfident", "underconfident", "inconsistent", "not-assessed")
RUN_SUFFIXES = (".csv", ".tum", ".txt", ".bag", ".mcap", ".db3")


def _parser():
    p = argparse.ArgumentParser(prog="lessonkit", description="Tools of the course Evaluating State Estimators.")
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="consistency (NEES/NIS) and accuracy (ATE/RPE) report of an estimator's logs",
                       description=__doc__.split("Usage::")[0].strip(), formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog=_CSV_HELP)
    c.add_argument("path", help="a bag (.bag, .mcap, .db3 or ROS 2 bag directory), a CSV/TUM file, or a directory of runs")
    c.add_argument("--est", metavar="TOPIC", help="estimate topic (bags): nav_msgs/Odometry or PoseWithCovarianceStamped")
    g = c.add_mutually_exclusive_group()
    g.add_argument("--truth", metavar="TOPIC|FILE", help="truth: a topic of the same bag, or a TUM/CSV file / another bag")
    g.add_argument("--truth-dir", metavar="DIR", help="campaign: truth files named like the runs in PATH")
    g.add_argument("--against", metavar="TOPIC", help="no truth: compare with a second estimator's topic")
    c.add_argument("--truth-topic", metavar="TOPIC", help="topic to read when --truth / --truth-dir names bags")
    c.add_argument("--truth-frame", metavar="FRAME",
                   help="truth from a tf2_msgs/TFMessage topic (e.g. --truth /tf): the transforms of this child frame")
    c.add_argument("--align", choices=("none", "first", "se", "sim"), default="none",
                   help="alignment of the estimate onto the truth (default none: same frame)")
    c.add_argument("--t-max-diff", type=float, default=0.01, metavar="S",
                   help="max |dt| for associating stamps, seconds (default 0.01, as evo)")
    c.add_argument("--innovations", metavar="FILE.csv",
                   help="NIS from a CSV of innovations (t, nu_0.., S_i_j..) logged beside a bag or file; "
                        "ROS messages carry no innovations, so bags get NIS only this way")
    c.add_argument("--interpolate", action="store_true",
                   help="evaluate the truth at the estimate's stamps (linear position, slerp orientation) between "
                        "truth stamps each within --t-max-diff, instead of pairing nearest stamps")
    c.add_argument("--t-offset", type=float, default=0.0, metavar="S", help="added to the truth stamps, seconds")
    c.add_argument("--dims", choices=("auto", "2d", "3d"), default="auto",
                   help="planar (x, y, yaw) or 3-D; auto: planar when z, roll and pitch are zero in both")
    c.add_argument("--window", type=int, default=None, metavar="N", help="samples per window of the NEES lanes")
    c.add_argument("--confidence", type=float, default=0.95, help="band confidence (default 0.95)")
    c.add_argument("--out", metavar="report.html", help="write the self-contained HTML report")
    c.add_argument("--json", metavar="summary.json", help="write the JSON summary")
    c.add_argument("--fail-on", metavar="VERDICT[,VERDICT]", default="",
                   help="exit 1 when a verdict is one of: " + ", ".join(FAIL_WORDS))
    c.add_argument("--quiet", action="store_true", help="no progress or summary on the terminal")
    return p


def _existing(path, flag):
    if not Path(path).is_file():
        raise CheckError(f"{flag} {path}: no such file")
    return path


def _log(args, msg):
    if not args.quiet:
        print(msg, file=sys.stderr, flush=True)


def _load(path, topic, name, args, frame=None):
    tr = read_track(path, topic, progress=not args.quiet, frame=frame)
    tr = clean(tr, name)
    check_covariances(tr, name)
    return tr


def _protocol(args, res_summary, mode):
    if getattr(args, "interpolate", False) and mode != "against":
        out = [f"Association: the truth interpolated at each estimate stamp (linear position, slerp orientation) "
               f"between two truth stamps each within {args.t_max_diff} s of it; truth stamps offset by "
               f"{args.t_offset} s; estimate poses without such a bracket counted as unpaired."]
    else:
        out = [f"Association: nearest stamp within {args.t_max_diff} s (evo's --t_max_diff rule); "
               f"truth stamps offset by {args.t_offset} s; unpaired poses counted, not interpolated."]
    if mode == "against":
        out.append("No truth: d = p_other − p_est with covariance P_est + P_other, assuming independent errors.")
    else:
        al = res_summary["alignment"]
        out.append(f"Alignment: {al['mode']} (R, t, s in the JSON summary); the covariance is rotated with the "
                   "estimate, P' = J P Jᵀ, J = blockdiag(sR, R).")
    dims = res_summary["dims"]
    out.append(("Planar data: " if res_summary["planar"] else "3-D data: ")
               + "; ".join(f"{k} = ({' '.join(v)}), {len(v)} DoF" for k, v in dims.items()) + ".")
    out.append("Errors: position truth − estimate (world frame); orientation Log(R_true R_estᵀ) as a rotation "
               "vector about the world axes (the small-angle roll/pitch/yaw of the ROS covariance).")
    out.append("One run: the run-average NEES is judged against χ²(n·N_eff)/N_eff with N_eff = N/τ, since a filter's "
               "errors are correlated in time. τ = 1 + 2 Σ ρ_k is the NEES series' integrated autocorrelation time, "
               "ρ_k = ‖Γ_k‖²/‖Γ_0‖² (Isserlis) from a vector autoregression of the whitened errors L⁻¹e (Yule-Walker, "
               "order by BIC). Each block is a separate test at confidence "
               f"{args.confidence}. The band for independent samples is shown for comparison only.")
    out.append("Coverage: share of samples with NEES ≤ χ²₀.₉₅(n) (95 % ellipsoid), Wilson interval on N_eff.")
    if mode != "against":
        out.append("Accuracy: ATE = RMSE of aligned position errors; RPE = translation part of 1-frame relative poses in "
                   "the local frame (evo RPE translation_part, delta 1 frame); drift = terminal error / path length.")
    return out


def _verdicts(cons, prefix=""):
    out = {}
    for name, st in cons.items():
        m, band = st["mean"], st["band"]
        out[prefix + name] = {"verdict": st["verdict"], "mean": m, "dof": st["dof"],
                              "detail": f"mean {m:.2f} vs [{band[0]:.2f}, {band[1]:.2f}], {st['dof']} DoF"}
    return out


def _prepare(tr, name):
    tr = clean(tr, name)
    check_covariances(tr, name)
    return tr


def _tracks_from(args):
    """(truth or None, estimate, other estimate or None) for a single-run check; the topics of one bag
    are read in a single pass."""
    src = Path(args.path)
    truth_is_file = args.truth is not None and Path(args.truth).exists()
    if args.truth is not None and not truth_is_file and not is_bag(src):
        raise CheckError(f"--truth {args.truth}: no such file (a topic name is only valid when PATH is a bag)")
    if args.against and not is_bag(src):
        raise CheckError("--against names a second topic of the same bag; PATH is not a bag")
    if is_bag(src):
        if not args.est:
            read_track(src)   # raises, listing the topics present
        topics = [args.est] + ([args.truth] if args.truth and not truth_is_file else []) + \
                 ([args.against] if args.against else [])
        frames = {args.truth: args.truth_frame} if args.truth_frame and args.truth and not truth_is_file else None
        got = read_bag_tracks(src, list(dict.fromkeys(topics)), progress=not args.quiet, frames=frames)
        est = _prepare(got[args.est], "estimate")
        truth = _prepare(got[args.truth], "truth") if args.truth and not truth_is_file else None
        other = _prepare(got[args.against], "other estimate") if args.against else None
    else:
        est, truth, other = _load(src, None, "estimate", args), None, None
    if truth_is_file:
        tpath = Path(args.truth)
        truth = _load(tpath, args.truth_topic if is_bag(tpath) else None, "truth", args,
                      frame=args.truth_frame if is_bag(tpath) else None)
    if truth is not None:
        truth.t = truth.t + args.t_offset
    return truth, est, other


def run_single(args):
    truth, est, other = _tracks_from(args)
    innov = est
    if args.innovations:
        if est.nu is not None:
            raise CheckError("--innovations: the estimate's CSV already logs innovations (nu_* columns); give one source")
        innov = clean(read_csv_track(_existing(args.innovations, "--innovations"), innovations_only=True), "innovations")
        check_covariances(innov, "innovations")
    nis = A.nis_stats(innov, confidence=args.confidence, window=args.window)
    t0 = est.t[0]
    if args.against:
        res = A.analyse_against(est, other, t_max_diff=args.t_max_diff, dims=args.dims, confidence=args.confidence,
                                window=args.window)
        mode = "against"
    elif truth is None:
        res, mode = None, "nis"
    else:
        res = A.analyse_pair(truth, est, align_mode=args.align, t_max_diff=args.t_max_diff, dims=args.dims,
                             confidence=args.confidence, window=args.window, interpolate=args.interpolate)
        mode = "truth"
    summary = {"tool": "lessonkit check", "version": __version__, "mode": mode,
               "inputs": {"path": str(args.path), "est": args.est, "truth": args.truth, "against": args.against},
               "estimate": {"source": est.source, "type": est.kind, "poses": len(est), "exclusions": est.exclusions,
                            "covariance_dims": [d for d, c in zip(("x", "y", "z", "roll", "pitch", "yaw"),
                                                                  est.covered if est.covered is not None else [False] * 6) if c]},
               "notes": []}
    if truth is not None:
        summary["truth"] = {"source": truth.source, "type": truth.kind, "poses": len(truth), "exclusions": truth.exclusions}
    verdicts, figures = {}, []
    if res is not None:
        summary.update({k: v for k, v in res.summary.items() if k != "notes"})
        summary["notes"] += res.summary["notes"]
        summary["protocol"] = _protocol(args, res.summary, mode)
        cons = res.summary["consistency"]
        label = "difference: " if mode == "against" else ""
        verdicts.update(_verdicts(cons, label))
        headline = next((v["verdict"] for v in verdicts.values() if v["verdict"] != "consistent"), "consistent")
        colour = Rp.VERDICT_COLOURS[headline] if cons else Rp.VERDICT_COLOURS["not assessed"]
    else:
        summary["protocol"] = ["No truth and no second estimator: only the NIS (innovation) check is possible."]
        colour = Rp.palette.HONEST
    if nis is not None:
        summary["nis"] = nis
        verdicts["NIS"] = {"verdict": nis["verdict"], "mean": nis["mean"], "dof": nis["dof"],
                           "detail": f"mean {nis['mean']:.2f} vs [{nis['band'][0]:.2f}, {nis['band'][1]:.2f}], {nis['dof']} DoF"}
        summary["protocol"].append("NIS: logged innovations ν with their S (from the estimate's CSV or --innovations; "
                                   "ROS messages carry none), νᵀS⁻¹ν ~ χ²(m), rows without an update "
                                   "skipped; judged like NEES (τ-corrected band).")
    if nis is None and innov.nu is None:
        summary["notes"].append("No innovations logged: NIS not computed. ROS pose messages carry none; give them as "
                                "nu_*/S_*_* columns of the estimate's CSV or as a separate CSV with --innovations.")
    if args.innovations:
        summary["inputs"]["innovations"] = args.innovations
    if not verdicts:
        verdicts["consistency"] = {"verdict": "not assessed",
                                   "detail": "no covariance in the estimate" if not est.has_cov else "no truth"}
        if not est.has_cov:
            summary["notes"].append("No covariance in the estimate (e.g. a TUM file): accuracy only. "
                                    "Log the covariance (CSV cov_* columns, Odometry, PoseWithCovarianceStamped) "
                                    "to test whether the filter is honest.")
    summary["verdicts"] = verdicts
    if res is not None and mode == "truth":
        acc = res.summary["accuracy"]
        verdicts_acc = {"ATE (m)": acc["ate_rmse_m"], "RPE, 1 frame (m)": acc["rpe_rmse_m"],
                        "drift (% of path)": acc["drift_percent"], "path length (m)": acc["path_length_m"],
                        "alignment": res.summary["alignment"]["mode"], "scale": res.summary["alignment"]["scale"]}
        summary["accuracy_table"] = verdicts_acc
    if args.out:
        figures = _figures_single(res, nis, est, summary, colour, t0, mode)
    return summary, figures


def _figures_single(res, nis, est, summary, colour, t0, mode):
    figs = []
    tables = []
    if res is not None:
        cons = res.summary["consistency"]
        if cons:
            tables.append(("Consistency (NEES" + (" of the difference" if mode == "against" else "") + ")",
                           Rp.stats_table(cons)))
        if mode == "truth":
            tables.append(("Accuracy (alignment: " + res.summary["alignment"]["mode"] + ")",
                           Rp.kv_table(summary["accuracy_table"])))
        figs.append(("Trajectory", f'<div class="row"><div class=fig>{Rp.fig_trajectory(res, colour)}</div>'
                                   f'<div>{Rp.kv_table(_assoc_rows(summary))}</div></div>'))
        if res.est.cov is not None:
            figs.append(("Error per axis with the claimed ±2σ envelope",
                         f"<div class=fig>{Rp.fig_errors(res, colour, t0)}</div>"))
        else:
            figs.append(("Error per axis", f"<div class=fig>{Rp.fig_errors(res, colour, t0)}</div>"))
        if cons:
            lanes = [(name, res.truth.t, res.nees[name][0], st) for name, st in cons.items()]
            figs.append(("NEES lanes with their bands", f"<div class=fig>{Rp.fig_lanes(lanes, t0)}</div>"))
            figs.append(("95 % ellipsoid coverage", f"<div class=fig>{Rp.fig_coverage(cons)}</div>"))
    if nis is not None:
        tables.append(("Innovations (NIS)", Rp.stats_table({"NIS": nis}, "NIS")))
        figs.append(("NIS lane", f"<div class=fig>{Rp.fig_lanes([('NIS', nis['_t'], nis['_q'], nis)], t0, 'NIS')}</div>"))
    return tables + figs


_ASSOC_LABELS = {"method": "association", "t_max_diff_s": "time tolerance (s)", "estimate_poses": "estimate poses",
                 "truth_poses": "truth poses", "other_poses": "other estimate's poses", "pairs": "pairs used",
                 "estimate_unpaired": "estimate poses unpaired", "max_abs_dt_s": "largest |Δt| of a pair (s)",
                 "max_truth_gap_s": "largest truth gap bridged (s)"}


def _assoc_rows(summary):
    a = summary.get("association", {})
    rows = {_ASSOC_LABELS.get(k, k.replace("_", " ")): v for k, v in a.items()}
    for who in ("estimate", "truth"):
        for reason, n in summary.get(who, {}).get("exclusions", {}).items():
            rows[f"{who} rows excluded ({reason})"] = n
    return rows


# ------------------------------------------------------------------------------------------------
# campaign
# ------------------------------------------------------------------------------------------------
def _runs_in(d):
    d = Path(d)
    if not d.is_dir():
        raise CheckError(f"{d}: not a directory")
    out = {}
    for p in sorted(d.iterdir()):
        if p.name.startswith("."):
            continue
        if (p.is_dir() and (p / "metadata.yaml").exists()) or (p.is_file() and p.suffix in RUN_SUFFIXES):
            out[p.stem] = p
    return out


def run_campaign(args):
    runs = _runs_in(args.path)
    if not runs:
        raise CheckError(f"{args.path}: holds no run files ({', '.join(RUN_SUFFIXES)} or ROS 2 bag directories)")
    truths = _runs_in(args.truth_dir) if args.truth_dir else {}
    if args.truth_dir:
        missing = sorted(set(runs) - set(truths))
        if missing:
            raise CheckError(f"--truth-dir {args.truth_dir}: no truth file for run(s) {', '.join(missing[:5])}"
                             f"{' ...' if len(missing) > 5 else ''} (truth files are matched by name)")
    per_run, results = {}, {}
    for k, (name, path) in enumerate(runs.items(), 1):
        _log(args, f"  run {k}/{len(runs)}: {name}")
        est = _load(path, args.est if is_bag(path) else None, f"run {name} estimate", args)
        if args.truth_dir:
            tp = truths[name]
            truth = _load(tp, args.truth_topic if is_bag(tp) else None, f"run {name} truth", args,
                          frame=args.truth_frame if is_bag(tp) else None)
        elif args.truth and is_bag(path):
            truth = _load(path, args.truth, f"run {name} truth", args, frame=args.truth_frame)
        else:
            raise CheckError("a campaign needs --truth-dir DIR (or --truth TOPIC when the runs are bags)")
        truth.t = truth.t + args.t_offset
        res = A.analyse_pair(truth, est, align_mode=args.align, t_max_diff=args.t_max_diff, dims=args.dims,
                             confidence=args.confidence, window=args.window, interpolate=args.interpolate)
        results[name] = res
        per_run[name] = {"accuracy": {k2: v for k2, v in res.summary["accuracy"].items()},
                         "consistency": {b: {"mean": st["mean"], "verdict": st["verdict"], "tau": st["tau"]}
                                         for b, st in res.summary["consistency"].items()},
                         "association": res.summary["association"]}
    blocks = set.intersection(*(set(r.nees) for r in results.values()))
    camp, notes = {}, []
    T = min(len(r.truth) for r in results.values())
    lens = {len(r.truth) for r in results.values()}
    if len(lens) > 1:
        notes.append(f"Runs have {min(lens)} to {max(lens)} associated poses; the per-time average uses the first {T} "
                     "samples of each (runs are aligned by sample index from their start).")
    for b in sorted(blocks, key=["position", "orientation", "pose"].index):
        Q = np.stack([r.nees[b][0][:T] for r in results.values()])
        taus = [r.summary["consistency"][b]["tau"] for r in results.values()]
        camp[b] = A.campaign_stats(Q, results[next(iter(results))].nees[b][1], taus, confidence=args.confidence)
    if not camp:
        notes.append("No covariance in the runs: accuracy only.")
    first = next(iter(results.values()))
    verdicts = {}
    for b, st in camp.items():
        verdicts[b] = {"verdict": st["verdict"], "mean": st["mean"], "dof": st["dof"],
                       "detail": f"{st['runs']} runs; per-time average inside its band {st['fraction_inside_band'] * 100:.0f} % of the time"}
    if not verdicts:
        verdicts["consistency"] = {"verdict": "not assessed", "detail": "no covariance"}
    ates = np.array([r.summary["accuracy"]["ate_rmse_m"] for r in results.values()])
    summary = {"tool": "lessonkit check", "version": __version__, "mode": "campaign",
               "inputs": {"path": str(args.path), "truth_dir": args.truth_dir, "est": args.est},
               "runs": per_run, "campaign": camp, "verdicts": verdicts, "notes": notes,
               "accuracy_table": {"runs": len(results), "ATE mean (m)": float(ates.mean()),
                                  "ATE min (m)": float(ates.min()), "ATE max (m)": float(ates.max()),
                                  "alignment": args.align},
               "planar": first.planar, "dims": first.summary["dims"]}
    summary["protocol"] = _protocol(args, first.summary, "truth") + [
        f"Campaign: {len(results)} runs; at each time index the NEES averaged over runs is judged against "
        "χ²(R·n)/R (runs are independent); the verdict uses the grand average against χ²(n·N_eff)/N_eff, "
        "N_eff = R·T/τ with τ the larger of the runs' own τ and the one implied by the spread of the run means."]
    figures = []
    if args.out:
        if camp:
            rows = "".join(f"<tr><td>{b}</td><td class=num>{st['dof']}</td><td class=num>{st['mean']:.3f}</td>"
                           f"<td class=num>[{st['band'][0]:.3f}, {st['band'][1]:.3f}]</td><td><b>{st['verdict']}</b></td>"
                           f"<td class=num>{st['fraction_inside_band'] * 100:.1f} %</td>"
                           f"<td class=num>{st['coverage95'] * 100:.1f} %</td></tr>" for b, st in camp.items())
            figures.append(("Campaign consistency", "<div class=scroll><table><tr><th>block</th><th>DoF</th><th>grand mean NEES</th>"
                            "<th>band (N<sub>eff</sub>)</th><th>verdict</th><th>per-time average inside χ²(R n)/R</th>"
                            f"<th>95 % coverage</th></tr>{rows}</table></div>"))
            dt = float(np.median(np.diff(first.truth.t)))
            figures.append(("Per-time NEES averaged over runs", f"<div class=fig>{Rp.fig_campaign(camp, dt)}</div>"))
        rrows = "".join(f"<tr><td>{html_escape(n)}</td><td class=num>{v['accuracy']['ate_rmse_m']:.4f}</td>"
                        + "".join(f"<td>{v['consistency'].get(b, {}).get('verdict', '–')}</td>" for b in camp)
                        + "</tr>" for n, v in per_run.items())
        figures.append(("Runs", "<div class=scroll><table><tr><th>run</th><th>ATE (m)</th>" + "".join(f"<th>{b} (this run)</th>" for b in camp)
                        + f"</tr>{rrows}</table></div>"))
        figures.append(("First run: trajectory", f"<div class=fig>{Rp.fig_trajectory(first, Rp.palette.HONEST)}</div>"))
    return summary, figures


def html_escape(s):
    import html
    return html.escape(str(s))


# ------------------------------------------------------------------------------------------------
def run_check(args):
    """Run one check from parsed arguments; returns ``(summary, figures)``."""
    if not 0 < args.confidence < 1:
        raise CheckError(f"--confidence: expected a probability in (0, 1), got {args.confidence}")
    if args.window is not None and args.window < 1:
        raise CheckError(f"--window: expected a positive number of samples, got {args.window}")
    p = Path(args.path)
    if not p.exists():
        raise CheckError(f"{args.path}: no such file or directory")
    if p.is_dir() and not is_bag(p):
        return run_campaign(args)
    if args.truth_dir:
        raise CheckError("--truth-dir is for a directory of runs; PATH is a single file")
    return run_single(args)


def _fail_set(text):
    words = {w.strip() for w in text.split(",") if w.strip()}
    bad = words - set(FAIL_WORDS)
    if bad:
        raise CheckError(f"--fail-on: unknown verdict(s) {', '.join(sorted(bad))}; expected {', '.join(FAIL_WORDS)}")
    if "inconsistent" in words:
        words |= {"overconfident", "underconfident"}
    return words


def _terminal(summary):
    lines = []
    for name, v in summary["verdicts"].items():
        lines.append(f"  {name:<26} {v['verdict']:<15} {v.get('detail', '')}")
    acc = summary.get("accuracy_table")
    if acc:
        lines.append("  " + ", ".join(f"{k} {Rp._fmt(v) if isinstance(v, float) else v}" for k, v in acc.items()))
    return "\n".join(lines)


def main(argv=None):
    """Console entry point (``lessonkit``); returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        fail = _fail_set(args.fail_on)
        summary, figures = run_check(args)
        got = {v["verdict"].replace(" ", "-") for v in summary["verdicts"].values()}
        hit = sorted(got & fail)
        summary["fail_on"] = {"verdicts": sorted(fail), "hit": hit}
        if args.json:
            Path(args.json).write_text(Rp.json_summary(summary), encoding="utf-8")
        if args.out:
            summary["title"] = "Is the estimator honest? " + Path(str(args.path)).name
            summary["subtitle"] = f"lessonkit check · {summary['mode']} · {args.path}"
            Path(args.out).write_text(Rp.html_report(summary, figures), encoding="utf-8")
        if not args.quiet:
            print(_terminal(summary))
            for n in summary.get("notes", []):
                print("  note: " + n)
            if args.out:
                print(f"  report: {args.out}")
        if hit:
            print(f"lessonkit check: failing on {', '.join(hit)} (--fail-on)", file=sys.stderr)
            return 1
        return 0
    except CheckError as exc:
        print(f"lessonkit check: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"lessonkit check: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
