"""Plain inline SVG for the check report's figures (no matplotlib: the engineer's install lacks it).

A figure is a column of panels sharing one width. Each panel has its own y axis (linear or log), a
shared or own x axis, ticks, grid, axis labels and any of: lines, steps, dots, shaded bands between
two curves, horizontal spans, horizontal rules and horizontal bars. The output scales to its container
(``viewBox`` with ``width:100%``); at 390 px the text stays at 10 px or more (the view box is
:data:`WIDTH` units wide and text is at least :data:`FONT` units).
"""
from __future__ import annotations

import html
import itertools
import math

import numpy as np

from .. import palette

__all__ = ["WIDTH", "FONT", "Panel", "figure", "nice_ticks", "log_ticks"]

WIDTH = 560          # view-box units; the page shows it between 350 and 760 px wide
FONT = 16            # smallest text, in view-box units (>= 10 px at 350 px wide)
GRID = "#e6e8eb"
SPINE = "#9aa1a9"
_CLIP_IDS = itertools.count(1)
CHAR = 0.56          # average glyph width / font size, for laying out legends and margins


def _f(v):
    return f"{v:.1f}".rstrip("0").rstrip(".") if math.isfinite(v) else "0"


def _e(s):
    return html.escape(str(s), quote=True)


def nice_ticks(lo, hi, n=5):
    """About ``n`` round tick values covering [lo, hi]."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / max(n, 1)
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    k0, k1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
    return [round(k * step, 12) + 0.0 for k in range(k0, k1 + 1)]   # + 0.0: no -0.0


def log_ticks(lo, hi):
    """Decades inside [lo, hi] (with 2 and 5 between them when fewer than three decades show)."""
    a, b = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    mult = (1, 2, 5) if math.log10(hi / lo) <= 2 else (1,)
    vals = (round(m * 10.0 ** k, 12) for k in range(a, b + 1) for m in mult)
    return [v for v in vals if lo <= v <= hi]


def _label(v, ticks):
    if not ticks:
        return ""
    span = max(abs(t) for t in ticks) or 1.0
    if span >= 1e5 or (span < 1e-3 and v != 0):
        return f"{v:.0e}".replace("e+0", "e").replace("e-0", "e-")
    steps = np.diff(sorted(ticks)) if len(ticks) > 1 else np.array([abs(v) or 1.0])
    nd = max(0, -math.floor(math.log10(float(np.min(steps)) or 1.0) + 1e-9))
    if all(float(t).is_integer() for t in ticks):
        nd = 0
    return f"{v:.{nd}f}".replace("-", "−")


def _text_width(s, size=FONT):
    return len(str(s)) * size * CHAR


class Panel:
    """One plotting area. Add items, then give the list of panels to :func:`figure`."""

    def __init__(self, ylabel="", height=150, ylog=False, ylim=None, xlim=None, xlabel="", equal=False,
                 yticklabels=None):
        self.ylabel, self.height, self.ylog, self.ylim, self.xlim = ylabel, height, ylog, ylim, xlim
        self.xlabel, self.equal, self.yticklabels = xlabel, equal, yticklabels
        self.items = []
        self.legend = []     # (kind, colour, label, extra)

    # ------------------------------------------------------------------ items
    def line(self, x, y, colour, width=1.6, dash=None, label=None, name=None):
        self.items.append(("line", np.asarray(x, float), np.asarray(y, float), colour, width, dash, name or label))
        if label:
            self.legend.append(("line", colour, label, (width, dash)))

    def step(self, x, y, colour, width=2.0, label=None, name=None):
        """A step curve centred on each x (matplotlib's ``where='mid'``)."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        if len(x) > 1:
            mid = (x[1:] + x[:-1]) / 2
            edges = np.concatenate([[x[0] - (mid[0] - x[0])], mid, [x[-1] + (x[-1] - mid[-1])]])
        else:
            edges = np.array([x[0] - 0.5, x[0] + 0.5]) if len(x) else np.array([])
        xs = np.repeat(edges, 2)[1:-1]
        ys = np.repeat(y, 2)
        self.items.append(("line", xs, ys, colour, width, None, name or label))
        if label:
            self.legend.append(("line", colour, label, (width, None)))

    def dots(self, x, y, colour, size=2.4, opacity=0.55, label=None, name=None):
        self.items.append(("dots", np.asarray(x, float), np.asarray(y, float), colour, size, opacity, name or label))
        if label:
            self.legend.append(("dot", colour, label, None))

    def band(self, x, lo, hi, colour=palette.BAND, label=None, name=None):
        """Shade between two curves (gaps where either is not finite)."""
        self.items.append(("band", np.asarray(x, float), np.asarray(lo, float), np.asarray(hi, float), colour,
                           name or label))
        if label:
            self.legend.append(("box", colour, label, None))

    def hspan(self, lo, hi, colour=palette.BAND, label=None):
        self.items.append(("hspan", float(lo), float(hi), colour, label))
        if label:
            self.legend.append(("box", colour, label, None))

    def hline(self, y, colour=palette.INK, width=1.0, dash=None, label=None):
        self.items.append(("hline", float(y), colour, width, dash, label))
        if label:
            self.legend.append(("line", colour, label, (width, dash)))

    def vline(self, x, colour=palette.INK, width=1.4, dash=None, label=None):
        self.items.append(("vline", float(x), colour, width, dash, label))
        if label:
            self.legend.append(("line", colour, label, (width, dash)))

    def hbar(self, k, value, colour, lo=None, hi=None, text=None, name=None):
        self.items.append(("hbar", int(k), float(value), colour, lo, hi, text, name))

    def marker(self, x, y, colour, r=4.5):
        self.items.append(("marker", float(x), float(y), colour, r))

    # ------------------------------------------------------------------ ranges
    def _xy(self):
        xs, ys = [], []
        for it in self.items:
            kind = it[0]
            if kind in ("line", "dots"):
                xs.append(it[1]), ys.append(it[2])
            elif kind == "band":
                xs.append(it[1]), ys.extend([it[2], it[3]])
            elif kind == "hspan":
                ys.append(np.array(it[1:3]))
            elif kind == "hline":
                ys.append(np.array([it[1]]))
            elif kind == "vline":
                xs.append(np.array([it[1]]))
            elif kind == "marker":
                xs.append(np.array([it[1]])), ys.append(np.array([it[2]]))
        cat = lambda a: np.concatenate([v.ravel() for v in a]) if a else np.array([])  # noqa: E731 - local helper
        x, y = cat(xs), cat(ys)
        return x[np.isfinite(x)], y[np.isfinite(y) & ((y > 0) if self.ylog else True)]

    def xrange(self):
        if self.xlim is not None:
            return self.xlim
        x, _ = self._xy()
        return (float(x.min()), float(x.max())) if len(x) else (0.0, 1.0)

    def yrange(self):
        if self.ylim is not None:
            return self.ylim
        _, y = self._xy()
        if not len(y):
            return (0.1, 10.0) if self.ylog else (-1.0, 1.0)
        lo, hi = float(y.min()), float(y.max())
        if self.ylog:
            return lo / 1.3, hi * 1.3
        pad = (hi - lo) * 0.06 or max(abs(hi), 1.0) * 0.1
        return lo - pad, hi + pad


def _dash(d):
    return f' stroke-dasharray="{d}"' if d else ""


def _legend(entries, x0, y0, width):
    """Legend items laid out left to right, wrapping; returns (svg, height)."""
    out, x, y, line_h = [], x0, y0, FONT * 1.5
    for kind, colour, label, extra in entries:
        w = 26 + 6 + _text_width(label) + 18
        if x > x0 and x + w > x0 + width:
            x, y = x0, y + line_h
        cy = y + line_h / 2
        if kind == "line":
            lw, dash = extra
            out.append(f'<line x1="{_f(x)}" y1="{_f(cy)}" x2="{_f(x + 26)}" y2="{_f(cy)}" stroke="{colour}" '
                       f'stroke-width="{max(lw, 1.6)}"{_dash(dash)}/>')
        elif kind == "dot":
            out.append(f'<circle cx="{_f(x + 13)}" cy="{_f(cy)}" r="3" fill="{colour}"/>')
        else:
            out.append(f'<rect x="{_f(x)}" y="{_f(cy - 7)}" width="26" height="14" fill="{colour}"/>')
        out.append(f'<text x="{_f(x + 32)}" y="{_f(cy)}" dominant-baseline="central">{_e(label)}</text>')
        x += w
    return "".join(out), (y - y0 + line_h if entries else 0)


def _points(px, py):
    return " ".join(f"{_f(a)},{_f(b)}" for a, b in zip(px, py))


def _runs(mask):
    """(start, stop) of each run of True in ``mask``."""
    m = np.concatenate([[False], mask, [False]]).astype(int)
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def figure(panels, title="", sharex=True, xlabel="", legend_from=0, width=WIDTH, left=None):
    """The SVG text of a column of panels. ``legend_from`` = index of the panel whose legend is drawn on top
    (or None for no legend); ``title`` becomes the accessible name."""
    ylabels = [p for p in panels if p.yticklabels is not None]
    tick_w = max([_text_width(t) for p in ylabels for t in p.yticklabels] + [_text_width("−0.00")])
    left = left if left is not None else 12 + FONT * 1.2 * max(1, max(len(p.ylabel.split("\n")) for p in panels)) + tick_w + 8
    right, gap = 14, 24
    plot_w = width - left - right
    legend_svg, legend_h = ("", 0)
    if legend_from is not None and panels[legend_from].legend:
        legend_svg, legend_h = _legend(panels[legend_from].legend, left, 6, plot_w)
    body = []
    y = legend_h + 12
    if sharex:
        xr = [p.xrange() for p in panels]
        shared = (min(a for a, _ in xr), max(b for _, b in xr))
    for k, p in enumerate(panels):
        x0, x1 = shared if sharex else p.xrange()
        y0, y1 = p.yrange()
        h = p.height
        if p.equal:   # same metres per pixel on both axes: widen the shorter range
            sx, sy = (x1 - x0) / plot_w, (y1 - y0) / h
            s = max(sx, sy) or 1.0
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            x0, x1, y0, y1 = cx - s * plot_w / 2, cx + s * plot_w / 2, cy - s * h / 2, cy + s * h / 2
        if x1 == x0:
            x0, x1 = x0 - 0.5, x0 + 0.5
        if y1 == y0:
            y0, y1 = y0 - 0.5, y0 + 0.5
        top = y

        def X(v, x0=x0, x1=x1):
            return left + (np.asarray(v, float) - x0) / (x1 - x0) * plot_w

        if p.ylog:
            l0, l1 = math.log10(y0), math.log10(y1)

            def Y(v, l0=l0, l1=l1, top=top, h=h):
                v = np.asarray(v, float)
                with np.errstate(divide="ignore", invalid="ignore"):
                    lv = np.where(v > 0, np.log10(np.where(v > 0, v, 1.0)), np.nan)
                return top + h - (np.clip(lv, l0 - 1, l1 + 1) - l0) / (l1 - l0) * h
            yt = log_ticks(y0, y1)
        else:
            def Y(v, y0=y0, y1=y1, top=top, h=h):
                return top + h - (np.asarray(v, float) - y0) / (y1 - y0) * h
            yt = nice_ticks(y0, y1, max(3, int(h // 32)))
        xt = nice_ticks(x0, x1, 6)
        clip = f"lkclip{next(_CLIP_IDS)}"   # unique in the page: several figures share one document
        g = [f'<g class="panel" data-ylabel="{_e(p.ylabel)}">',
             f'<clipPath id="{clip}"><rect x="{_f(left)}" y="{_f(top)}" width="{_f(plot_w)}" height="{_f(h)}"/></clipPath>']
        # grid and ticks
        if p.yticklabels is None:
            for v in yt:
                py = float(Y(v))
                g.append(f'<line x1="{_f(left)}" y1="{_f(py)}" x2="{_f(left + plot_w)}" y2="{_f(py)}" stroke="{GRID}"/>')
                lab = _label(v, yt) if not p.ylog else (f"{v:g}" if 1e-3 <= v < 1e4 else f"{v:.0e}")
                g.append(f'<text x="{_f(left - 6)}" y="{_f(py)}" text-anchor="end" dominant-baseline="central" '
                         f'class="tick">{_e(lab)}</text>')
        else:
            for i, lab in enumerate(p.yticklabels):
                py = float(Y(i))
                g.append(f'<text x="{_f(left - 8)}" y="{_f(py)}" text-anchor="end" dominant-baseline="central" '
                         f'class="tick">{_e(lab)}</text>')
        for v in xt:
            px = float(X(v))
            g.append(f'<line x1="{_f(px)}" y1="{_f(top)}" x2="{_f(px)}" y2="{_f(top + h)}" stroke="{GRID}"/>')
            if not sharex or k == len(panels) - 1:
                g.append(f'<text x="{_f(px)}" y="{_f(top + h + FONT + 2)}" text-anchor="middle" class="tick">'
                         f'{_e(_label(v, xt))}</text>')
        # data
        d = [f'<g clip-path="url(#{clip})">']
        for it in p.items:
            kind = it[0]
            if kind == "hspan":
                _, lo, hi, colour, name = it
                a, b = float(Y(hi)), float(Y(lo))
                d.append(f'<rect class="band" x="{_f(left)}" y="{_f(a)}" width="{_f(plot_w)}" height="{_f(b - a)}" '
                         f'fill="{colour}"{_name(name)}/>')
            elif kind == "band":
                _, xs, lo, hi, colour, name = it
                ok = np.isfinite(xs) & np.isfinite(lo) & np.isfinite(hi)
                for s, e in _runs(ok):
                    px = X(xs[s:e])
                    pts = _points(np.concatenate([px, px[::-1]]), np.concatenate([Y(hi[s:e]), Y(lo[s:e])[::-1]]))
                    d.append(f'<polygon class="band" points="{pts}" fill="{colour}"{_name(name)}/>')
            elif kind == "hline":
                _, v, colour, w, dash, name = it
                py = float(Y(v))
                d.append(f'<line x1="{_f(left)}" y1="{_f(py)}" x2="{_f(left + plot_w)}" y2="{_f(py)}" stroke="{colour}" '
                         f'stroke-width="{w}"{_dash(dash)}/>')
            elif kind == "vline":
                _, v, colour, w, dash, name = it
                px = float(X(v))
                d.append(f'<line x1="{_f(px)}" y1="{_f(top)}" x2="{_f(px)}" y2="{_f(top + h)}" stroke="{colour}" '
                         f'stroke-width="{w}"{_dash(dash)}/>')
        for it in p.items:
            kind = it[0]
            if kind == "line":
                _, xs, ys, colour, w, dash, name = it
                px, py = X(xs), Y(ys)
                ok = np.isfinite(px) & np.isfinite(py)
                segs = [_points(px[s:e], py[s:e]) for s, e in _runs(ok) if e - s > 1]
                if segs:
                    path = " ".join("M" + s.replace(" ", " L", ) for s in segs)
                    d.append(f'<path class="series" d="{path}" fill="none" stroke="{colour}" stroke-width="{w}" '
                             f'stroke-linejoin="round"{_dash(dash)}{_name(name)}/>')
            elif kind == "dots":
                _, xs, ys, colour, size, op, name = it
                px, py = X(xs), Y(ys)
                ok = np.isfinite(px) & np.isfinite(py)
                path = "".join(f"M{_f(a)} {_f(b)}h0" for a, b in zip(px[ok], py[ok]))
                d.append(f'<path class="series dots" d="{path}" stroke="{colour}" stroke-width="{size}" '
                         f'stroke-linecap="round" stroke-opacity="{op}"{_name(name)}/>')
            elif kind == "hbar":
                _, i, v, colour, lo, hi, text, name = it
                cy = float(Y(i))
                bh = min(28.0, h / max(len(p.yticklabels or [1]), 1) * 0.55)
                d.append(f'<rect class="series bar" x="{_f(left)}" y="{_f(cy - bh / 2)}" width="{_f(float(X(v)) - left)}" '
                         f'height="{_f(bh)}" fill="{colour}"{_name(name)}/>')
                if lo is not None:
                    d.append(f'<line x1="{_f(float(X(lo)))}" y1="{_f(cy)}" x2="{_f(float(X(hi)))}" y2="{_f(cy)}" '
                             f'stroke="{palette.INK}" stroke-width="1.8"/>')
            elif kind == "marker":
                _, mx, my, colour, r = it
                d.append(f'<circle cx="{_f(float(X(mx)))}" cy="{_f(float(Y(my)))}" r="{r}" fill="{colour}"/>')
        d.append("</g>")
        g.extend(d)
        for it in p.items:   # a bar's value: inside the bar in white when it fits, else right of its interval
            if it[0] == "hbar" and it[6]:
                _, i, v, colour, lo, hi, text, name = it
                cy = float(Y(i))
                end = float(X(v))
                if end - left > _text_width(text) + 14:
                    g.append(f'<text x="{_f(left + 7)}" y="{_f(cy)}" dominant-baseline="central" fill="#fff" '
                             f'font-weight="600" class="value">{_e(text)}</text>')
                else:
                    g.append(f'<text x="{_f(float(X(max(v, hi if hi is not None else v))) + 6)}" y="{_f(cy)}" '
                             f'dominant-baseline="central" class="value">{_e(text)}</text>')
        # spines and the y label
        g.append(f'<path d="M{_f(left)} {_f(top)}V{_f(top + h)}H{_f(left + plot_w)}" fill="none" stroke="{SPINE}"/>')
        lines = p.ylabel.split("\n")
        for j, text in enumerate(lines):
            cx = 12 + FONT * 0.9 + j * FONT * 1.2
            cy = top + h / 2
            g.append(f'<text class="ylabel" x="{_f(cx)}" y="{_f(cy)}" text-anchor="middle" '
                     f'transform="rotate(-90 {_f(cx)} {_f(cy)})">{_e(text)}</text>')
        g.append("</g>")
        body.append("".join(g))
        y = top + h + (gap if sharex and k < len(panels) - 1 else FONT + 12)
        if not sharex and p.xlabel:
            body.append(f'<text class="xlabel" x="{_f(left + plot_w / 2)}" y="{_f(y + FONT * 0.6)}" '
                        f'text-anchor="middle">{_e(p.xlabel)}</text>')
            y += FONT + 12
    if sharex and xlabel:
        body.append(f'<text class="xlabel" x="{_f(left + plot_w / 2)}" y="{_f(y + FONT * 0.6)}" '
                    f'text-anchor="middle">{_e(xlabel)}</text>')
        y += FONT + 10
    height = math.ceil(y + 6)
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" width="100%" '
            f'role="img" aria-label="{_e(title)}" class="lk-fig" font-family="system-ui,-apple-system,Segoe UI,'
            f'Roboto,sans-serif" font-size="{FONT}" fill="{palette.INK}" style="width:100%;height:auto">'
            f"<title>{_e(title)}</title>{legend_svg}{''.join(body)}</svg>")


def _name(name):
    return f' data-series="{_e(name)}"' if name else ""
