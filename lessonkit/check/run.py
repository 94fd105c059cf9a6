"""What ``lessonkit check`` does with parsed arguments: read, analyse, summarise (one estimate, several
estimates compared against one truth, or a directory of runs); the command line is :mod:`.cli`."""
from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from .. import __version__
from . import analysis as A
from . import report as Rp
from .bags import read_bag_tracks
from .readers import CheckError, check_covariances, clean, is_bag, read_track
from .stats import across_runs_stats
from .track import DIMS

__all__ = ["run_check", "run_estimates", "run_directory", "RUN_SUFFIXES"]

RUN_SUFFIXES = (".csv", ".tum", ".txt", ".kitti", ".bag", ".mcap", ".db3")
DROP_REASONS = ("nan", "duplicate stamp", "skip-first")


def _existing(path, flag):
    if not Path(path).is_file():
        raise CheckError(f"{flag} {path}: no such file")
    return path


def _log(args, msg):
    if not args.quiet:
        import sys

        print(msg, file=sys.stderr, flush=True)


def _prepare(tr, name, args, skip=True):
    tr = clean(tr, name, skip_first=args.skip_first if skip else 0.0)
    check_covariances(tr, name)
    return tr


def _load(path, topic, name, args, frame=None, fmt="auto", skip=True):
    return _prepare(read_track(path, topic, progress=not args.quiet, frame=frame, fmt=fmt), name, args, skip)


def _read_info(role, tr, paired=None):
    """What was read for one track: file, topic, type, frames, counts read / dropped / paired."""
    m = tr.meta
    read = int(m.get("messages", len(tr) + sum(tr.exclusions.get(r, 0) for r in DROP_REASONS)))
    info = {"role": role, "file": m.get("file", tr.source), "format": m.get("format", "bag" if m.get("topic") else ""),
            "topic": m.get("topic"), "type": m.get("type", tr.kind), "frame_id": m.get("frame_id") or None,
            "child_frame_id": m.get("child_frame_id"), "read": read,
            "dropped": {r: int(tr.exclusions[r]) for r in DROP_REASONS if tr.exclusions.get(r)},
            "used": len(tr)}
    if tr.exclusions.get("uninitialised covariance"):
        info["uninitialised_covariance"] = int(tr.exclusions["uninitialised covariance"])
    if m.get("covariance"):
        info["covariance"] = m["covariance"]
    if paired is not None:
        info["paired"] = int(paired)
        info["unpaired"] = int(len(tr) - paired)
    return info


def describe_read(info):
    """One line of the terminal's "read" block."""
    where = Path(info["file"]).name + (f" {info['topic']}" if info.get("topic") else "")
    kind = info.get("type") or info.get("format")
    frame = ""
    if info.get("frame_id"):
        frame = ", frame " + "/".join(info["frame_id"]) + (f" -> {info['child_frame_id']}" if info.get("child_frame_id") else "")
    counts = f"{info['read']} read"
    if "paired" in info:
        counts += f", {info['paired']} paired, {info['unpaired']} unpaired"
    dropped = "; ".join(f"{n} dropped ({r})" for r, n in info["dropped"].items())
    if dropped:
        counts += "; " + dropped
    if info.get("uninitialised_covariance"):
        counts += f"; {info['uninitialised_covariance']} with an uninitialised covariance (not in the consistency test)"
    if info.get("covariance"):
        counts += f"; covariance {info['covariance']}"
    return f"{info['role']:<9} {where} [{kind}{frame}]: {counts}"


def _frame_warning(est_info, truth_info, align):
    """'estimate in map, truth in odom: ...' when both frames are known, differ and nothing aligns them."""
    fe, ft = est_info.get("frame_id"), truth_info.get("frame_id")
    if align != "none" or not fe or not ft or set(fe) & set(ft):
        return None
    return (f"estimate in {'/'.join(fe)}, truth in {'/'.join(ft)}: different frames and no alignment; "
            "align them with --align se or posyaw (or give a truth in the estimate's frame)")


def _sources(args):
    """``(estimates [(label, path, topic)], shared bag path or None)`` from the command line."""
    paths = [Path(p) for p in args.path]
    ests = args.est or []
    if len(paths) == 1 and is_bag(paths[0]):
        if not ests:
            read_track(paths[0])   # raises, listing the topics present
        return [(e, paths[0], e) for e in dict.fromkeys(ests)], paths[0]
    if len(ests) > 1:
        raise CheckError("--est names topics of one bag; with several files give one --est (or none) for all")
    out = []
    for p in paths:
        if not p.exists():
            raise CheckError(f"{p}: no such file or directory")
        if p.is_dir() and not is_bag(p):
            raise CheckError(f"{p}: a directory of runs is checked on its own (lessonkit check DIR --truth-dir ...)")
        out.append((p.name, p, ests[0] if ests and is_bag(p) else None))
    return out, None


def _verdicts(cons, prefix=""):
    out = {}
    for name, st in cons.items():
        m, band = st["mean"], st["band"]
        out[prefix + name] = {"verdict": st["verdict"], "mean": m, "dof": st["dof"], "p_value": st["p_value"],
                              "detail": f"mean {m:.2f} vs [{band[0]:.2f}, {band[1]:.2f}], {st['dof']} DoF"}
    return out


def run_estimates(args):
    """One or several estimates against one truth (or a second topic): ``(summary, figures)``.

    Several estimates give ``{"mode": "comparison", "estimates": [summary, ...], "comparison": [...]}``."""
    sources, bag = _sources(args)
    truth_is_file = args.truth is not None and Path(args.truth).exists()
    if args.truth is not None and not truth_is_file and bag is None:
        raise CheckError(f"--truth {args.truth}: no such file (a topic name is only valid when PATH is a bag)")
    if args.against and bag is None:
        raise CheckError("--against names a second topic of the same bag; PATH is not a bag")
    if args.against and len(sources) > 1:
        raise CheckError("--against compares one estimate with a second topic; give one --est")
    got = {}
    if bag is not None:
        topics = [s[2] for s in sources] + ([args.truth] if args.truth and not truth_is_file else []) \
            + ([args.against] if args.against else [])
        frames = {args.truth: args.truth_frame} if args.truth_frame and args.truth and not truth_is_file else None
        got = read_bag_tracks(bag, list(dict.fromkeys(topics)), progress=not args.quiet, frames=frames)
    truth = other = None
    if args.truth and not truth_is_file:
        truth = _prepare(got[args.truth], "truth", args, skip=False)
    elif truth_is_file:
        tp = Path(args.truth)
        truth = _load(tp, args.truth_topic if is_bag(tp) else None, "truth", args,
                      frame=args.truth_frame if is_bag(tp) else None, fmt=args.truth_format or args.format, skip=False)
    if truth is not None:
        truth.t = truth.t + args.t_offset
    if args.against:
        other = _prepare(got[args.against], "other estimate", args)
    results = []
    for label, path, topic in sources:
        est = got[topic] if bag is not None else read_track(path, topic, progress=not args.quiet, fmt=args.format)
        est = _prepare(est, "estimate" if len(sources) == 1 else f"estimate {label}", args)
        if truth is not None and (est.kind == "kitti") != (truth.kind == "kitti"):
            raise CheckError("KITTI files carry no stamps and pair by line: give a KITTI estimate with a KITTI truth")
        if truth is not None and est.kind == "kitti" and len(est) != len(truth):
            raise CheckError(f"KITTI files pair by line: the estimate {path} has {len(est)} poses, the truth "
                             f"{len(truth)}")
        results.append(_one(args, label, est, truth, other))
    if len(results) == 1:
        return results[0]
    summaries = [s for s, _ in results]
    rows = [_comparison_row(s) for s in summaries]
    summary = {"tool": "lessonkit check", "version": __version__, "mode": "comparison",
               "inputs": {"path": [str(p) for p in args.path], "est": args.est, "truth": args.truth},
               "estimates": summaries, "comparison": rows, "notes": [],
               "protocol": summaries[0]["protocol"]}
    figures = [("Comparison", Rp.comparison_table(rows))]
    for (s, figs) in results:
        figures += [(f"{s['label']}: {h}", body) for h, body in figs]
    return summary, figures


def _comparison_row(s):
    acc = s.get("accuracy", {})
    row = {"estimate": s["label"], "verdict": None, "pairs": s.get("association", {}).get("pairs"),
           "ATE (m)": acc.get("ate_rmse_m"), "ATE rot (deg)": acc.get("ate_rot_rmse_deg"),
           f"RPE {acc.get('rpe_delta', '')} (m)": acc.get("rpe_rmse_m"),
           f"RPE {acc.get('rpe_delta', '')} rot (deg)": acc.get("rpe_rot_rmse_deg")}
    for b, st in s.get("consistency", {}).items():
        row[f"{b} NEES"] = st["mean"]
    for name, v in s["verdicts"].items():
        row[f"{name} verdict"] = v["verdict"]
    return row


def _one(args, label, est, truth, other):
    """Summary and figures of one estimate."""
    innov = est
    if args.innovations:
        if est.nu is not None:
            raise CheckError("--innovations: the estimate's CSV already logs innovations (nu_* columns); give one source")
        from .files import read_csv_track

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
                             confidence=args.confidence, window=args.window, interpolate=args.interpolate,
                             delta=args.delta, delta_unit=args.delta_unit)
        mode = "truth"
    paired = res.summary["association"]["pairs"] if res is not None else None
    read = [_read_info("estimate", est, paired)]
    if truth is not None:
        read.append(_read_info("truth", truth))
    if other is not None:
        read.append(_read_info("other", other))
    summary = {"tool": "lessonkit check", "version": __version__, "mode": mode, "label": label,
               "inputs": {"path": str(args.path[0]) if len(args.path) == 1 else [str(p) for p in args.path],
                          "est": args.est, "truth": args.truth, "against": args.against},
               "estimate": {"source": est.source, "type": est.kind, "poses": len(est), "exclusions": est.exclusions,
                            "covariance_dims": [d for d, c in zip(DIMS, est.covered if est.covered is not None
                                                                  else [False] * 6) if c]},
               "read": read, "notes": [], "warnings": []}
    if truth is not None:
        summary["truth"] = {"source": truth.source, "type": truth.kind, "poses": len(truth), "exclusions": truth.exclusions}
        w = _frame_warning(read[0], read[1], args.align)
        if w:
            summary["warnings"].append(w)
    if other is not None:
        w = _frame_warning(read[0], read[-1], "none")
        if w:
            summary["warnings"].append(w.replace("truth in", "the other estimate in"))
    if paired is not None:
        base = read[0]["read"] - read[0]["dropped"].get("skip-first", 0)
        if base and paired / base < args.min_paired:
            summary["warnings"].append(f"only {paired} of the estimate's {base} poses ({paired / base:.0%}) were paired "
                                       f"with the {'truth' if truth is not None else 'other estimate'} (below "
                                       f"--min-paired {args.min_paired:.0%}): check the clocks (--t-offset) and "
                                       "--t-max-diff")
    verdicts, figures = {}, []
    if res is not None:
        summary.update({k: v for k, v in res.summary.items() if k != "notes"})
        summary["notes"] += res.summary["notes"]
        summary["protocol"] = _protocol(args, res.summary, mode)
        cons = res.summary["consistency"]
        verdicts.update(_verdicts(cons, "difference: " if mode == "against" else ""))
        headline = next((v["verdict"] for v in verdicts.values() if v["verdict"] != "consistent"), "consistent")
        colour = Rp.VERDICT_COLOURS[headline] if cons else Rp.VERDICT_COLOURS["not assessed"]
    else:
        summary["protocol"] = ["No truth and no second estimator: only the NIS (innovation) check is possible."]
        colour = Rp.palette.HONEST
    if nis is not None:
        summary["nis"] = nis
        verdicts["NIS"] = {"verdict": nis["verdict"], "mean": nis["mean"], "dof": nis["dof"], "p_value": nis["p_value"],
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
        table = {"ATE (m)": acc["ate_rmse_m"]}
        if "ate_rot_rmse_deg" in acc:
            table["ATE rotation (deg)"] = acc["ate_rot_rmse_deg"]
        table[f"RPE, {acc['rpe_delta']} (m)"] = acc["rpe_rmse_m"]
        if "rpe_rot_rmse_deg" in acc:
            table[f"RPE rotation, {acc['rpe_delta']} (deg)"] = acc["rpe_rot_rmse_deg"]
        table.update({"drift (% of path)": acc["drift_percent"], "path length (m)": acc["path_length_m"],
                      "alignment": res.summary["alignment"]["mode"], "scale": res.summary["alignment"]["scale"]})
        summary["accuracy_table"] = table
    if args.out:
        figures = _figures_single(res, nis, est, summary, colour, t0, mode)
    return summary, figures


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
        unit = "metres of the truth's path" if args.delta_unit == "m" else "frames"
        out.append(f"Accuracy: ATE = RMSE of aligned position errors (m) and rotation angles (deg); RPE = RMSE of the "
                   f"translation (m) and rotation angle (deg) of the relative-pose errors over {args.delta:g} {unit}, "
                   "consecutive segments (evo_rpe --delta/--delta_unit, all_pairs off); drift = terminal error / "
                   "path length.")
    return out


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
            figs.append(("Error per axis with the claimed ±3σ envelope",
                         f"<div class=fig>{Rp.fig_errors(res, colour, t0)}</div>"))
        else:
            figs.append(("Error per axis", f"<div class=fig>{Rp.fig_errors(res, colour, t0)}</div>"))
        if cons:
            lanes = [(name, res.truth.t[res.nees[name][2]], res.nees[name][0], st) for name, st in cons.items()]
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
    return {_ASSOC_LABELS.get(k, k.replace("_", " ")): v for k, v in a.items()}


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


def run_directory(args):
    """A directory of runs of one scenario (``lessonkit check runs/ --truth-dir truth/``): per-run and across-run statistics."""
    root = args.path[0]
    runs = _runs_in(root)
    if not runs:
        raise CheckError(f"{root}: holds no run files ({', '.join(RUN_SUFFIXES)} or ROS 2 bag directories)")
    truths = _runs_in(args.truth_dir) if args.truth_dir else {}
    if args.truth_dir:
        missing = sorted(set(runs) - set(truths))
        if missing:
            raise CheckError(f"--truth-dir {args.truth_dir}: no truth file for run(s) {', '.join(missing[:5])}"
                             f"{' ...' if len(missing) > 5 else ''} (truth files are matched by name)")
    per_run, results, reads = {}, {}, {}
    for k, (name, path) in enumerate(runs.items(), 1):
        _log(args, f"  run {k}/{len(runs)}: {name}")
        est = _load(path, (args.est or [None])[0] if is_bag(path) else None, f"run {name} estimate", args, fmt=args.format)
        if args.truth_dir:
            tp = truths[name]
            truth = _load(tp, args.truth_topic if is_bag(tp) else None, f"run {name} truth", args,
                          frame=args.truth_frame if is_bag(tp) else None, fmt=args.truth_format or args.format,
                          skip=False)
        elif args.truth and is_bag(path):
            truth = _load(path, args.truth, f"run {name} truth", args, frame=args.truth_frame, skip=False)
        else:
            raise CheckError("a campaign needs --truth-dir DIR (or --truth TOPIC when the runs are bags)")
        truth.t = truth.t + args.t_offset
        res = A.analyse_pair(truth, est, align_mode=args.align, t_max_diff=args.t_max_diff, dims=args.dims,
                             confidence=args.confidence, window=args.window, interpolate=args.interpolate,
                             delta=args.delta, delta_unit=args.delta_unit)
        results[name] = res
        reads[name] = [_read_info("estimate", est, res.summary["association"]["pairs"]), _read_info("truth", truth)]
        per_run[name] = {"accuracy": {k2: v for k2, v in res.summary["accuracy"].items()},
                         "consistency": {b: {"mean": st["mean"], "verdict": st["verdict"], "tau": st["tau"]}
                                         for b, st in res.summary["consistency"].items()},
                         "association": res.summary["association"], "read": reads[name]}
    blocks = set.intersection(*(set(r.nees) for r in results.values()))
    camp, notes = {}, []
    T = min(min(len(r.nees[b][0]) for b in blocks) if blocks else len(r.truth) for r in results.values())
    lens = {len(r.truth) for r in results.values()}
    if len(lens) > 1:
        notes.append(f"Runs have {min(lens)} to {max(lens)} associated poses; the per-time average uses the first {T} "
                     "samples of each (runs are aligned by sample index from their start).")
    for b in sorted(blocks, key=["position", "orientation", "pose"].index):
        Q = np.stack([r.nees[b][0][:T] for r in results.values()])
        taus = [r.summary["consistency"][b]["tau"] for r in results.values()]
        camp[b] = across_runs_stats(Q, results[next(iter(results))].nees[b][1], taus, confidence=args.confidence)
    if not camp:
        notes.append("No covariance in the runs: accuracy only.")
    first = next(iter(results.values()))
    verdicts = {}
    for b, st in camp.items():
        verdicts[b] = {"verdict": st["verdict"], "mean": st["mean"], "dof": st["dof"], "p_value": st["p_value"],
                       "detail": f"{st['runs']} runs; per-time average inside its band {st['fraction_inside_band'] * 100:.0f} % of the time"}
    if not verdicts:
        verdicts["consistency"] = {"verdict": "not assessed", "detail": "no covariance"}
    ates = np.array([r.summary["accuracy"]["ate_rmse_m"] for r in results.values()])
    summary = {"tool": "lessonkit check", "version": __version__, "mode": "campaign",
               "inputs": {"path": str(root), "truth_dir": args.truth_dir, "est": args.est},
               "runs": per_run, "campaign": camp, "verdicts": verdicts, "notes": notes,
               "read": [dict(r, run=n) for n, rs in reads.items() for r in rs],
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
        rrows = "".join(f"<tr><td>{html.escape(str(n))}</td><td class=num>{v['accuracy']['ate_rmse_m']:.4f}</td>"
                        + "".join(f"<td>{v['consistency'].get(b, {}).get('verdict', '–')}</td>" for b in camp)
                        + "</tr>" for n, v in per_run.items())
        figures.append(("Runs", "<div class=scroll><table><tr><th>run</th><th>ATE (m)</th>" + "".join(f"<th>{b} (this run)</th>" for b in camp)
                        + f"</tr>{rrows}</table></div>"))
        figures.append(("First run: trajectory", f"<div class=fig>{Rp.fig_trajectory(first, Rp.palette.HONEST)}</div>"))
    return summary, figures


def run_check(args):
    """Run one check from parsed arguments; returns ``(summary, figures)``."""
    if not 0 < args.confidence < 1:
        raise CheckError(f"--confidence: expected a probability in (0, 1), got {args.confidence}")
    if args.window is not None and args.window < 1:
        raise CheckError(f"--window: expected a positive number of samples, got {args.window}")
    if not (args.skip_first >= 0 and np.isfinite(args.skip_first)):
        raise CheckError(f"--skip-first: expected seconds >= 0, got {args.skip_first}")
    if not (np.isfinite(args.delta) and args.delta > 0):
        raise CheckError(f"--delta: expected a positive number of frames or metres, got {args.delta:g}")
    if not 0 <= args.min_paired <= 1:
        raise CheckError(f"--min-paired: expected a fraction in [0, 1], got {args.min_paired}")
    for p in args.path:
        if not Path(p).exists():
            raise CheckError(f"{p}: no such file or directory")
    first = Path(args.path[0])
    if first.is_dir() and not is_bag(first):
        if len(args.path) > 1:
            raise CheckError("a directory of runs is checked on its own: give one DIR")
        return run_directory(args)
    if args.truth_dir:
        raise CheckError("--truth-dir is for a directory of runs; PATH is a single file")
    return run_estimates(args)
