"""The self-contained HTML report and the JSON summary of ``lessonkit check``.

The HTML has no external reference: CSS inline, figures as plain inline SVG (:mod:`.svg`, no matplotlib; long series
are decimated for drawing only; every statistic uses all samples).
"""
from __future__ import annotations

import html
import json
import math

import numpy as np

from .. import palette
from . import svg as S

__all__ = ["VERDICT_COLOURS", "json_summary", "html_report", "decimate", "read_table", "comparison_table", "fmt"]

VERDICT_COLOURS = {"consistent": palette.HONEST, "overconfident": palette.OVERCONFIDENT,
                   "underconfident": palette.UNDERCONFIDENT, "inconsistent": palette.OVERCONFIDENT,
                   "not assessed": palette.MEASUREMENT}
MAX_DRAW = 4000
MEANING = {
    "overconfident": "the errors are larger than the claimed covariance allows (P too small): the filter "
                     "claims more certainty than it has; downstream gates and fusion will trust it too much.",
    "underconfident": "the errors are smaller than claimed (P inflated): safe but wasteful; fused with other "
                      "sources it is under-weighted.",
    "consistent": "the average NEES lies inside its band once time correlation is accounted for: no evidence "
                  "against the claimed covariance at this confidence.",
    "inconsistent": "some blocks claim too much certainty and others too little (e.g. position P too "
                    "small, heading P too large): the covariance is wrong in shape, not just in scale.",
    "not assessed": "no covariance (or no truth) to test: only accuracy is reported.",
}


def decimate(n, limit=MAX_DRAW):
    """Indices that keep at most ``limit`` of ``n`` evenly spaced samples (first and last kept)."""
    if n <= limit:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, limit).round().astype(int))


def _clean(obj):
    """JSON-ready copy: private keys (``_...``) dropped, numpy scalars / arrays converted, NaN -> None."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items() if not str(k).startswith("_")}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def json_summary(summary):
    """The summary as a JSON string (indent 2)."""
    return json.dumps(_clean(summary), indent=2, allow_nan=False)


# ------------------------------------------------------------------------------------------------
# figures (plain SVG from :mod:`.svg`; the engineer's install has no matplotlib)
# ------------------------------------------------------------------------------------------------
def fig_trajectory(res, colour):
    """Top view of the reference and the estimate (equal metres per pixel on both axes)."""
    i = decimate(len(res.truth))
    ref = palette.TRUTH if res.labels[0] == "truth" else palette.MEASUREMENT   # teal is for truth only
    p = S.Panel("y (m)", height=380, equal=True, xlabel="x (m)")
    p.line(res.truth.p[i, 0], res.truth.p[i, 1], ref, width=3.6, label=res.labels[0])   # wide: shows under the estimate
    p.line(res.est.p[i, 0], res.est.p[i, 1], colour, width=1.8, dash="7 4", label=res.labels[1])
    p.marker(res.truth.p[0, 0], res.truth.p[0, 1], ref)
    return S.figure([p], title=f"Trajectory: {res.labels[0]} and {res.labels[1]}, top view", sharex=False)


def fig_errors(res, colour, t0):
    """Per-axis error with the claimed +-3 sigma envelope (where the message's variance is initialised)."""
    axes_list = [("x", 0, "m"), ("y", 1, "m")] + ([] if res.planar else [("z", 2, "m")])
    if res.e_r is not None:
        axes_list += [("yaw", 5, "deg")] if res.planar else [("roll", 3, "deg"), ("pitch", 4, "deg"), ("yaw", 5, "deg")]
    i = decimate(len(res.truth))
    t = res.truth.t[i] - t0
    cov = res.est.cov
    panels = []
    for name, d, unit in axes_list:
        e = res.e_p[i, d] if d < 3 else res.e_r[i, d - 3]
        k = 180 / math.pi if unit == "deg" else 1.0
        p = S.Panel(f"{name} ({unit})", height=130)
        if cov is not None and res.est.covered[d]:
            var = cov[i, d, d]
            sig = np.where((var > 0) & (var < 1e5), 3 * np.sqrt(np.abs(var)), np.nan) * k
            p.band(t, -sig, sig, label=res.labels[3], name=f"±3σ {name}")
        p.hline(0, palette.TRUTH, width=1.2)
        p.line(t, e * k, colour, width=1.4, label=res.labels[2], name=f"error {name}")
        panels.append(p)
    return S.figure(panels, title="Error per axis" + (" with the claimed ±3σ envelope" if cov is not None else ""),
                    xlabel="time since start (s)")


def fig_lanes(lanes, t0, title_unit="NEES"):
    """One lane per statistic: samples, windowed mean, the window band and the dof line (log scale)."""
    panels = []
    for name, t, q, st in lanes:
        colour = VERDICT_COLOURS[st["verdict"]]
        i = decimate(len(q))
        W = st["window"]
        wm = st["_window_means"]
        top = max(st["dof"] * 4, float(np.quantile(q, 0.995)) * 1.5, (max(wm) * 1.5 if len(wm) else 0))
        bottom = min(st["dof"] * 0.05, (min(wm) * 0.7 if len(wm) else 1.0), st["window_band"][0] * 0.7)
        p = S.Panel(f"{name}\n{title_unit} ({st['dof']} DoF)", height=170, ylog=True,   # over- and underconfidence both show
                    ylim=(max(bottom, 1e-4), top))
        if len(wm):
            lo, hi = st["window_band"]
            p.hspan(lo, hi, label=f"band for a {W}-sample window (τ-corrected)")
        p.dots(t[i] - t0, q[i], palette.MEASUREMENT, label="per sample", name=f"{name} per sample")
        if len(wm):
            tc = t[: len(wm) * W].reshape(len(wm), W).mean(axis=1) - t0
            p.step(tc, wm, colour, width=2.2, label=f"{W}-sample mean", name=f"{name} {W}-sample mean")
        p.hline(st["dof"], palette.INK, width=1.2, dash="2 3", label="expected mean = DoF")
        panels.append(p)
    return S.figure(panels, title=f"{title_unit} per sample and windowed mean against the band",
                    xlabel="time since start (s)")


def fig_coverage(cons):
    """Fraction of samples inside their 95 % ellipsoid per block, with its interval."""
    names = list(cons)
    p = S.Panel("", height=52 * len(names) + 10, xlim=(0, 105), ylim=(len(names) - 0.4, -0.6),
                yticklabels=names, xlabel="samples inside their 95 % ellipsoid (%)")
    for k, name in enumerate(names):
        st = cons[name]
        lo, hi = st["coverage95_interval"]
        p.hbar(k, st["coverage95"] * 100, VERDICT_COLOURS[st["verdict"]], lo * 100, hi * 100,
               f"{st['coverage95'] * 100:.1f} %", name=f"coverage {name}")
    p.vline(95, palette.TRUTH, width=1.8, dash="6 4", label="95 % expected")
    return S.figure([p], title="95 % ellipsoid coverage per block", sharex=False)


def fig_campaign(camp, dt):
    """Per-time NEES averaged over the runs against the chi-square band of the average (linear scale)."""
    panels = []
    for name, st in camp.items():
        pt = st["_per_time"]
        k = np.arange(len(pt)) * dt
        lo, hi = st["band_per_time"]
        p = S.Panel(f"{name}\nNEES ({st['dof']} DoF)", height=170, ylim=(0, max(hi * 1.6, float(pt.max()) * 1.15)))
        p.hspan(lo, hi, label=f"χ²({st['runs']}·{st['dof']})/{st['runs']} 95 % band")
        p.line(k, pt, VERDICT_COLOURS[st["verdict"]], width=1.6, label=f"average over {st['runs']} runs",
               name=f"{name} average over runs")
        p.hline(st["dof"], palette.INK, width=1.2, dash="2 3")
        panels.append(p)
    return S.figure(panels, title="Per-time NEES averaged over runs", xlabel="time since run start (s)")


# ------------------------------------------------------------------------------------------------
# HTML
# ------------------------------------------------------------------------------------------------
CSS = f"""
body{{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:{palette.INK};max-width:1000px;
margin:24px auto;padding:0 18px;line-height:1.45}}
h1{{font-size:1.5em;margin-bottom:.2em}} h2{{font-size:1.15em;margin-top:1.8em;border-bottom:1px solid #e1e4e8;
padding-bottom:.2em}}
.sub{{color:#5b6470;margin-top:0;overflow-wrap:anywhere}}
.scroll{{overflow-x:auto;max-width:100%}}
.badges{{display:flex;flex-wrap:wrap;gap:10px;margin:14px 0}}
.badge{{border-radius:8px;padding:8px 14px;color:#fff;min-width:140px}}
.badge b{{display:block;font-size:1.05em}} .badge span{{font-size:.85em;opacity:.95}}
table{{border-collapse:collapse;font-size:.9em;margin:8px 0}}
td,th{{border-bottom:1px solid #e6e8eb;padding:4px 10px;text-align:left;vertical-align:top}}
th{{background:#f5f6f8}} td.num{{text-align:right;font-variant-numeric:tabular-nums}}
.fig{{flex:1 1 420px;min-width:0;max-width:760px}} .fig svg{{display:block;width:100%;height:auto}}
@media (max-width:520px){{body{{padding:0 10px}}}}
@media (min-width:720px){{.lk-fig{{font-size:12px}}}}
.note{{background:#fff8e6;border-left:4px solid {palette.HONEST};padding:6px 12px;margin:8px 0}}
.proto li{{margin:3px 0}} code{{background:#f3f4f6;padding:0 3px;border-radius:3px}}
.row{{display:flex;flex-wrap:wrap;gap:24px;align-items:flex-start}}
"""


def _badge(label, verdict, detail):
    c = VERDICT_COLOURS.get(verdict, palette.MEASUREMENT)
    return (f'<div class="badge" style="background:{c}" data-verdict="{html.escape(verdict)}">'
            f'<span>{html.escape(label)}</span><b>{html.escape(verdict)}</b><span>{html.escape(detail)}</span></div>')


def fmt(v, nd=3):
    if isinstance(v, float):
        return f"{v:.{nd}g}" if abs(v) < 1e-3 or abs(v) >= 1e5 else f"{v:.{nd}f}"
    return html.escape(str(v))


def _stats_table(cons, kind="NEES"):
    rows = ["<tr><th>block</th><th>DoF</th><th>samples</th><th>mean " + kind + "</th><th>τ (samples)</th>"
            "<th>N<sub>eff</sub></th><th>95 % band (τ-corrected)</th><th>verdict</th>"
            "<th>band for independent samples</th><th>95 % coverage</th></tr>"]
    for name, st in cons.items():
        rows.append(
            f"<tr><td>{html.escape(name)}</td><td class=num>{st['dof']}</td><td class=num>{st['samples']}</td>"
            f"<td class=num>{st['mean']:.3f}</td><td class=num>{st['tau']:.1f}</td><td class=num>{st['n_eff']:.0f}</td>"
            f"<td class=num>[{st['band'][0]:.3f}, {st['band'][1]:.3f}]</td><td><b>{st['verdict']}</b></td>"
            f"<td class=num>[{st['band_if_independent'][0]:.3f}, {st['band_if_independent'][1]:.3f}] → "
            f"{st['verdict_if_independent']}</td>"
            f"<td class=num>{st['coverage95'] * 100:.1f} % [{st['coverage95_interval'][0] * 100:.1f}, "
            f"{st['coverage95_interval'][1] * 100:.1f}]</td></tr>")
    return "<div class=scroll><table>" + "".join(rows) + "</table></div>"


def _kv_table(d):
    rows = "".join(f"<tr><th>{html.escape(str(k))}</th><td class=num>{fmt(v)}</td></tr>" for k, v in d.items()
                   if not str(k).startswith("_"))
    return f"<div class=scroll><table>{rows}</table></div>"


def html_report(summary, figures):
    """The report page: header, verdict badges, figures, tables and the protocol."""
    title = summary.get("title", "lessonkit check")
    parts = [f"<!doctype html><html lang=en><head><meta charset=utf-8><title>{html.escape(title)}</title>"
             f"<meta name=viewport content='width=device-width,initial-scale=1'><style>{CSS}</style></head><body>"]
    parts.append(f"<h1>{html.escape(title)}</h1><p class=sub>{html.escape(summary.get('subtitle', ''))}</p>")
    badges = []
    for s in summary.get("estimates", []):
        srv = s["run_verdict"]
        badges.append(_badge(s["label"], srv["verdict"], f"run verdict; {srv['method']}"))
    rv = summary.get("run_verdict")
    if rv is not None and rv["tests"] > 1:
        flagged = ", ".join(rv["rejected"]) or "no block"
        badges.append(_badge("run verdict", rv["verdict"], f"{rv['method']}; rejected: {flagged}"))
    for label, v in summary.get("verdicts", {}).items():
        badges.append(_badge(label, v["verdict"], v.get("detail", "")))
    parts.append('<div class="badges">' + "".join(badges) + "</div>")
    seen = [v["verdict"] for v in summary.get("verdicts", {}).values()]
    seen += [rv["verdict"]] if rv is not None else []
    meaning = [f"<li><b>{w}</b>: {MEANING[w]}</li>" for w in MEANING if w in seen]
    if meaning:
        parts.append("<ul class=proto>" + "".join(meaning) + "</ul>")
    for note in summary.get("warnings", []):
        parts.append(f'<p class="note warning"><b>Warning:</b> {html.escape(note)}</p>')
    for s in summary.get("estimates", []):
        for note in s.get("warnings", []):
            parts.append(f'<p class="note warning"><b>Warning ({html.escape(s["label"])}):</b> {html.escape(note)}</p>')
    for note in summary.get("notes", []):
        parts.append(f'<p class="note">{html.escape(note)}</p>')
    reads = summary.get("read") or [dict(r, estimate=s["label"]) for s in summary.get("estimates", []) for r in s["read"]]
    if reads:
        parts.append("<h2>What was read</h2>" + read_table(reads))
    for heading, body in figures:
        parts.append(f"<h2>{html.escape(heading)}</h2>{body}")
    proto = summary.get("protocol", [])
    parts.append("<h2>Protocol</h2><ul class=proto>" + "".join(f"<li>{html.escape(p)}</li>" for p in proto) + "</ul>")
    parts.append(f"<p class=sub>Generated by lessonkit check {html.escape(summary.get('version', ''))}. "
                 "Every number above is in the JSON summary (<code>--json</code>).</p></body></html>")
    return "".join(parts)


_READ_COLUMNS = (("estimate", "estimate"), ("role", "role"), ("file", "file"), ("topic", "topic"), ("type", "message type / format"),
                 ("frame_id", "frame_id"), ("read", "read"), ("used", "used"), ("paired", "paired"),
                 ("unpaired", "unpaired"), ("dropped", "dropped"), ("uninitialised_covariance",
                                                                    "uninitialised covariance (not tested)"))


def read_table(reads):
    """The files, topics, message types, frames and counts behind a report."""
    cols = [(k, h) for k, h in _READ_COLUMNS if any(r.get(k) not in (None, {}, []) for r in reads)]
    def cell(r, k):
        v = r.get(k)
        if isinstance(v, dict):
            v = ", ".join(f"{n} ({why})" for why, n in v.items()) or "0"
        elif isinstance(v, list):
            v = ", ".join(v)
        return html.escape("–" if v is None else str(v))
    head = "".join(f"<th>{html.escape(h)}</th>" for _, h in cols)
    body = "".join("<tr>" + "".join(f"<td>{cell(r, k)}</td>" for k, _ in cols) + "</tr>" for r in reads)
    return f"<div class=scroll><table><tr>{head}</tr>{body}</table></div>"


def comparison_table(rows):
    """One row per estimate: its run verdict, accuracy and per-block NEES."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = "".join("<tr>" + "".join(f"<td class=num>{fmt(r.get(k)) if r.get(k) is not None else '–'}</td>" for k in keys)
                   + "</tr>" for r in rows)
    return f"<div class=scroll><table class=comparison><tr>{head}</tr>{body}</table></div>"


def stats_table(cons, kind="NEES"):
    return _stats_table(cons, kind)


def kv_table(d):
    return _kv_table(d)
