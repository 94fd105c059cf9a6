"""The self-contained HTML report and the JSON summary of ``lessonkit check``.

The HTML has no external reference: CSS inline, figures as inline SVG drawn by matplotlib (long series
are decimated for drawing only; every statistic uses all samples).
"""
from __future__ import annotations

import html
import io
import json
import math

import numpy as np

from .. import palette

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
# figures
# ------------------------------------------------------------------------------------------------
NO_MATPLOTLIB = ("<p class=note>Figures are drawn with matplotlib, which this install lacks (the engineer's "
                 "<code>lessonkit[check]</code> install leaves it out): <code>pip install matplotlib</code> adds them. "
                 "Every number is in the tables and the JSON summary.</p>")


def _figure_or_note(draw):
    """A figure function that returns :data:`NO_MATPLOTLIB` instead of an SVG when matplotlib is missing."""
    import functools

    @functools.wraps(draw)
    def wrapper(*a, **k):
        try:
            import matplotlib  # noqa: F401 - only whether it is there
        except ImportError:
            return NO_MATPLOTLIB
        return draw(*a, **k)
    return wrapper


def _svg(fig):
    import matplotlib.pyplot as plt

    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight", dpi=110)
    plt.close(fig)
    text = buf.getvalue()
    return text[text.index("<svg"):]


def _style(ax):
    ax.grid(True, color="#e6e8eb", lw=0.6)
    for s in ("top", "right"):
        ax.spines[s].set_visible(False)
    ax.tick_params(colors=palette.INK, labelsize=8)


def _figure(*a, **k):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    plt.rcParams.update({"svg.fonttype": "none", "font.size": 9, "axes.labelcolor": palette.INK,
                         "axes.edgecolor": "#9aa1a9"})
    return plt.subplots(*a, **k)


@_figure_or_note
def fig_trajectory(res, colour):
    fig, ax = _figure(figsize=(5.6, 4.4))
    i = decimate(len(res.truth))
    ref = palette.TRUTH if res.labels[0] == "truth" else palette.MEASUREMENT   # teal is for truth only
    ax.plot(res.truth.p[i, 0], res.truth.p[i, 1], color=ref, lw=1.8, label=res.labels[0])
    ax.plot(res.est.p[i, 0], res.est.p[i, 1], color=colour, lw=1.2, ls="--", label=res.labels[1])
    ax.plot(*res.truth.p[0, :2], "o", color=ref, ms=5)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(frameon=False, fontsize=8)
    _style(ax)
    return _svg(fig)


@_figure_or_note
def fig_errors(res, colour, t0):
    """Per-axis error with the claimed +-3 sigma envelope (where the message's variance is initialised)."""
    axes_list = [("x", 0, "m"), ("y", 1, "m")] + ([] if res.planar else [("z", 2, "m")])
    if res.e_r is not None:
        axes_list += [("yaw", 5, "deg")] if res.planar else [("roll", 3, "deg"), ("pitch", 4, "deg"), ("yaw", 5, "deg")]
    n = len(axes_list)
    fig, axs = _figure(n, 1, figsize=(9.6, 1.45 * n + 0.4), sharex=True, squeeze=False)
    i = decimate(len(res.truth))
    t = res.truth.t[i] - t0
    cov = res.est.cov
    for ax, (name, d, unit) in zip(axs[:, 0], axes_list):
        e = res.e_p[i, d] if d < 3 else res.e_r[i, d - 3]
        k = 180 / math.pi if unit == "deg" else 1.0
        if cov is not None and res.est.covered[d]:
            var = cov[i, d, d]
            sig = np.where((var > 0) & (var < 1e5), 3 * np.sqrt(np.abs(var)), np.nan) * k
            ax.fill_between(t, -sig, sig, color=palette.BAND, lw=0, label=res.labels[3])
        ax.plot(t, e * k, color=colour, lw=0.9, label=res.labels[2])
        ax.axhline(0, color=palette.TRUTH, lw=0.8)
        ax.set_ylabel(f"{name} ({unit})")
        _style(ax)
    axs[0, 0].legend(frameon=False, fontsize=8, loc="lower left", bbox_to_anchor=(0, 1.0), ncol=3)
    axs[-1, 0].set_xlabel("time since start (s)")
    return _svg(fig)


@_figure_or_note
def fig_lanes(lanes, t0, title_unit="NEES"):
    """One lane per statistic: samples, windowed mean, the window band and the dof line."""
    n = len(lanes)
    fig, axs = _figure(n, 1, figsize=(9.6, 1.7 * n + 0.4), squeeze=False)
    for ax, (name, t, q, st) in zip(axs[:, 0], lanes):
        colour = VERDICT_COLOURS[st["verdict"]]
        i = decimate(len(q))
        ax.plot(t[i] - t0, q[i], ".", ms=1.6, color=palette.MEASUREMENT, alpha=0.5, label="per sample",
                rasterized=True)
        W = st["window"]
        wm = st["_window_means"]
        if len(wm):
            tc = t[: len(wm) * W].reshape(len(wm), W).mean(axis=1) - t0
            lo, hi = st["window_band"]
            ax.axhspan(lo, hi, color=palette.BAND, lw=0, label=f"band for a {W}-sample window (τ-corrected)")
            ax.step(tc, wm, where="mid", color=colour, lw=1.5, label=f"{W}-sample mean")
        ax.axhline(st["dof"], color=palette.INK, lw=0.8, ls=":", label="expected mean = DoF")
        top = max(st["dof"] * 4, float(np.quantile(q, 0.995)) * 1.5, (max(wm) * 1.5 if len(wm) else 0))
        bottom = min(st["dof"] * 0.05, (min(wm) * 0.7 if len(wm) else 1.0), st["window_band"][0] * 0.7)
        ax.set_yscale("log")   # over- and underconfidence both stay visible
        ax.set_ylim(max(bottom, 1e-4), top)
        ax.set_ylabel(f"{name}\n{title_unit} ({st['dof']} DoF)")
        _style(ax)
    axs[0, 0].legend(frameon=False, fontsize=7.5, loc="lower left", bbox_to_anchor=(0, 1.0), ncol=4)
    axs[-1, 0].set_xlabel("time since start (s)")
    return _svg(fig)


@_figure_or_note
def fig_coverage(cons):
    names = list(cons)
    fig, ax = _figure(figsize=(6.4, 0.6 * len(names) + 1.0))
    for k, name in enumerate(names):
        st = cons[name]
        lo, hi = st["coverage95_interval"]
        c = VERDICT_COLOURS[st["verdict"]]
        ax.barh(k, st["coverage95"] * 100, color=c, height=0.55, zorder=2)
        ax.plot([lo * 100, hi * 100], [k, k], color=palette.INK, lw=1.2, zorder=3)
        ax.text(min(st["coverage95"] * 100 + 1, 101), k + 0.32, f"{st['coverage95'] * 100:.1f} %", fontsize=8,
                color=palette.INK)
    ax.axvline(95, color=palette.TRUTH, lw=1.2, ls="--", label="95 % expected")
    ax.legend(frameon=False, fontsize=8, loc="lower left", bbox_to_anchor=(0, 1.0))
    ax.set_yticks(range(len(names)), names)
    ax.set_xlim(0, 105)
    ax.set_ylim(-0.6, len(names) - 0.2)
    ax.set_xlabel("samples inside their 95 % ellipsoid (%)")
    _style(ax)
    return _svg(fig)


@_figure_or_note
def fig_campaign(camp, dt):
    n = len(camp)
    fig, axs = _figure(n, 1, figsize=(9.6, 1.7 * n + 0.4), squeeze=False)
    for ax, (name, st) in zip(axs[:, 0], camp.items()):
        pt = st["_per_time"]
        k = np.arange(len(pt)) * dt
        lo, hi = st["band_per_time"]
        ax.axhspan(lo, hi, color=palette.BAND, lw=0, label=f"χ²({st['runs']}·{st['dof']})/{st['runs']} 95 % band")
        ax.plot(k, pt, color=VERDICT_COLOURS[st["verdict"]], lw=1.1, label=f"average over {st['runs']} runs")
        ax.axhline(st["dof"], color=palette.INK, lw=0.8, ls=":")
        # linear scale: an average over runs stays near its DoF (plain tick labels read better than 4x10^0)
        ax.set_ylim(0, max(hi * 1.6, float(pt.max()) * 1.15))
        ax.set_ylabel(f"{name}\nNEES ({st['dof']} DoF)")
        _style(ax)
    axs[0, 0].legend(frameon=False, fontsize=7.5, loc="lower left", bbox_to_anchor=(0, 1.0), ncol=3)
    axs[-1, 0].set_xlabel("time since run start (s)")
    return _svg(fig)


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
.fig svg{{max-width:100%;height:auto}}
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
