"""The widget mechanism: one anywidget base class whose front end runs in JupyterLab AND on a static page.

``LessonWidget`` subclasses name their ES module (``_module = "the_lie.js"``); the class's ``_esm`` is
assembled, without a bundler, from ``static/_constants.js`` (generated from Python, see
:mod:`lessonkit.widgets._contract`), then ``static/lessonkit_core.js``, then the widget's module, with
the ``export`` keywords of the first two and every ``import ... from "./lessonkit_core.js"`` /
``"./_constants.js"`` line removed. The result is one valid ES module with a default export
``{ render({ model, el }) }``.

``_repr_mimebundle_`` returns the live widget view (used by JupyterLab) and ``text/html``: a static
fallback figure in ``<noscript>``, a container ``<div>`` and a ``<script type="module">`` that imports the
same ES module from a Blob URL and renders it against a small in-page model built from the widget's
JSON state (``get``/``set``/``on``/``off``/``save_changes``/``send``). No require.js, no CDN, no request to
any other host, so a Jupyter Book page (myst-nb preferring ``text/html``) runs the widget with no kernel.

Adding a widget is adding two files, nothing else (no list to edit: a subclass that sets
``widget_name`` registers itself, and ``lessonkit.widgets`` imports every module of the package):

1. ``static/<name>.js``: first line ``import { ...helpers } from "./lessonkit_core.js";``, then
   ``function render({ model, el }) { const root = makeRoot(el, "<name>", "Title"); ... }`` and
   ``export default { render };``. Build controls with ``rangeControl``/``checkboxControl``/
   ``selectControl``/``buttonControl`` (native, labelled), draw SVG strings with the core helpers, write
   outputs back with ``setAndSave(model, {...})``, redraw on ``model.on("change:<trait>", ...)``, and give
   a Reset button that applies ``model.get("defaults")``. Pure computations go in exported functions so
   Node can test them (``tests/js/``).

   Plots (phones first; ``tests/widgets/test_every_widget_browser.py`` checks 390 px and 1280 px: no
   SVG text under 10 CSS px, no sideways scroll): make every plot its own SVG with the core's
   ``figure(parent, { cls, draw: (W) => svg })`` and call ``fig.update()`` from your redraw. ``draw``
   receives the container's measured width ``W`` in CSS pixels and returns ``svgOpen(W, H, label) ...
   "</svg>"``: the viewBox is as wide as the screen's box, so one user unit is one CSS pixel and a
   ``size: 12`` label is 12 px on any screen. Lay the panel out from ``W`` (axes box
   ``W - margins``, heights clamped, ``tickCount(box.width, 60)`` ticks, short titles); keep text
   >= 11 units. Put two plots that belong side by side in ``h("div", {class: "lk-row"})``: they sit
   side by side when the row is >= 560 px wide and stack on a phone (``lessonkit.css``). Put legends in
   HTML (``legendHtml([[colour, label, "line"|"dot"|"dash"|"box"], ...])``) so they wrap. A
   ResizeObserver re-draws a figure when its width changes (window resize, a JupyterLab output that was
   not attached at render time: it is first drawn at ``fallbackWidth``); call ``fig.disconnect()`` in
   the cleanup ``render`` returns. For speed (16 ms median input-to-redraw, ``benchmarks/widgets.py``),
   ``draw`` may return layers ``[svgOpen(W, H, label) + base, svgLayer(W, H) + overlay]``: stacked
   SVGs with one viewBox, each re-parsed only when its markup changed, so what a slider or a cursor
   moves goes in the overlay and the static axes and data stay put (``the_lie``, ``anatomy``); every
   ``innerHTML`` write should go through ``setHtml``, which skips unchanged markup. Worked examples: ``the_lie`` (one figure), ``nees_prober`` and
   ``lab`` (figures in an ``lk-row``), ``anatomy`` (a figure beside an ``lk-side`` text panel),
   ``distribution``. If the Python side must reproduce the browser's random draws (a fallback figure or
   a Node fixture of exactly what the widget shows), use ``lessonkit.widgets._jsrng.JsRng(seed)``, the
   mirror of the core's ``makeRng`` (tests/js/anatomy.test.mjs checks they agree).
2. ``<name>.py``: ``class X(LessonWidget)`` with ``widget_name``, ``_module``, ``caption``, ``alt``, the
   traits (controls tagged ``sync=True, control=True``; outputs ``sync=True``) and a classmethod
   ``probe = (label, [values])`` (the heaviest control and a sweep of its values, used by the browser
   tests at 390 px and 1280 px and by ``benchmarks/widgets.py``), and a classmethod
   ``_render_fallback(controls) -> PNG bytes``: the static figure for readers without JavaScript,
   drawn in the same module with matplotlib and the course palette (``figure_png`` and
   ``style_axes`` below do the shared part).

The contract with Python (``static/_constants.js``, generated; never edit it): ``STATE_ORDER`` is
``lessonkit.sim.STATE_ORDER`` (``x, vx, y, vy``) in both languages; the JS core lays its
constant-velocity state out as ``JS_STATE_ORDER`` (``lessonkit.sim.JS_STATE_ORDER``, ``x, y, vx, vy``)
and indexes it only by the names ``IX, IY, IVX, IVY`` (``POSITION_AXES``, ``VELOCITY_AXES``); convert
at the one boundary (``sim.to_js_order`` / ``toPyOrder``). ``PALETTE`` and ``NEUTRALS`` are
:mod:`lessonkit.palette`'s; a widget's scenario constants are its class attribute ``js_constants``
(read in JS as ``WIDGET_CONSTANTS.<name>``) and its sliders' ranges are its control traits' ``min``/
``max`` (``TRAIT_RANGES.<name>.<trait>``). After changing any of them run
``python -m lessonkit.widgets._contract`` (a test fails while the file is stale).
"""
from __future__ import annotations

import base64
import html
import json
import re
import uuid
from functools import lru_cache
from pathlib import Path

import anywidget
import traitlets as t

STATIC = Path(__file__).resolve().parent / "static"
CORE_FILE = "lessonkit_core.js"
CONSTANTS_FILE = "_constants.js"
_REGISTRY: dict = {}   # data-widget name -> LessonWidget subclass, filled by __init_subclass__
_DPI = 80

_EXPORT_DECL = re.compile(r"^export\s+(?=(?:async\s+)?(?:function|const|let|class)\b)", re.M)
_CORE_IMPORT = re.compile(r"^import\s*\{[^}]*\}\s*from\s*[\"']\./lessonkit_core\.js[\"'];?[ \t]*\n", re.M)
_SHARED_IMPORT = re.compile(r"^import\s*\{[^}]*\}\s*from\s*[\"']\./(?:lessonkit_core|_constants)\.js[\"'];?[ \t]*\n", re.M)
# the core's re-export of the generated constants (``export { PALETTE, ... };``): one module needs none
_REEXPORT = re.compile(r"^export\s*\{[^}]*\}\s*;?[ \t]*\n", re.M)
# Traits every ipywidget carries that mean nothing on a static page.
_SKIP_STATE = {"layout", "tabbable", "tooltip", "keys"}


@lru_cache(maxsize=None)
def assemble_esm(module_file: str) -> str:
    """Return the single ES module for ``static/<module_file>``: core (un-exported) + widget module.

    >>> src = assemble_esm("the_lie.js")
    >>> "export default" in src and "import {" not in src
    True
    """
    constants = (STATIC / CONSTANTS_FILE).read_text(encoding="utf-8")
    core = (STATIC / CORE_FILE).read_text(encoding="utf-8")
    own = (STATIC / module_file).read_text(encoding="utf-8")
    if not _CORE_IMPORT.search(own):
        raise ValueError(f"module_file: {module_file} must import its helpers from './lessonkit_core.js'")
    constants = _EXPORT_DECL.sub("", constants)
    core = _EXPORT_DECL.sub("", _REEXPORT.sub("", _SHARED_IMPORT.sub("", core)))
    own = _SHARED_IMPORT.sub("", own)
    return (f"// ---- {CONSTANTS_FILE}\n{constants}\n// ---- {CORE_FILE}\n{core}\n"
            f"// ---- {module_file}\n{own}")


@lru_cache(maxsize=None)
def widget_css() -> str:
    """The shared stylesheet (every rule is scoped under ``.lessonkit-widget``), after the palette's variables.

    ``--lk-<name>`` for every colour of :data:`lessonkit.palette.PALETTE` and ``NEUTRALS`` (``_`` -> ``-``),
    so ``lessonkit.css`` writes ``var(--lk-truth)`` and never a hex code.
    """
    from .. import palette

    colours = {**palette.PALETTE, **palette.NEUTRALS}
    variables = " ".join(f"--lk-{name.replace('_', '-')}: {value};" for name, value in colours.items())
    return f".lessonkit-widget {{ {variables} }}\n" + (STATIC / "lessonkit.css").read_text(encoding="utf-8")


def _script_json(value) -> str:
    """JSON that is safe inside a ``<script>`` element (no ``</script>`` or ``<!--`` can appear)."""
    s = json.dumps(value, allow_nan=False, separators=(",", ":"))
    return s.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


# The in-page loader. %(...)s fields are filled with script-safe JSON.
_LOADER = """<script type="module">
const host = document.getElementById(%(host_id)s);
const state = %(state)s;
const esm = %(esm)s;
const css = %(css)s;
if (!document.querySelector('style[data-lessonkit-css]')) {
  const style = document.createElement("style");
  style.setAttribute("data-lessonkit-css", "");
  style.textContent = css;
  document.head.append(style);
}
const listeners = new Map();
const model = {
  get: (key) => state[key],
  set(key, value) {
    const old = state[key];
    state[key] = value;
    if (old !== value) for (const cb of [...(listeners.get("change:" + key) || [])]) cb({ name: key, old, new: value });
  },
  on(event, cb) { if (!listeners.has(event)) listeners.set(event, new Set()); listeners.get(event).add(cb); },
  off(event, cb) { if (!event) listeners.clear(); else if (!cb) listeners.delete(event); else listeners.get(event)?.delete(cb); },
  save_changes() {},
  send() {},
};
const url = URL.createObjectURL(new Blob([esm], { type: "text/javascript" }));
try {
  const mod = await import(url);
  const widget = typeof mod.default === "function" ? await mod.default() : mod.default;
  await widget.render({ model, el: host });
  host.lessonkitModel = model;
} catch (err) {
  host.textContent = "This interactive figure failed to load: " + err;
  console.error(err);
} finally {
  URL.revokeObjectURL(url);
}
</script>"""


class LessonWidget(anywidget.AnyWidget):
    """Base class of the course widgets: anywidget front end + a self-contained ``text/html`` bundle.

    Subclasses set ``widget_name`` (the ``data-widget`` value), ``_module`` (their file in ``static/``),
    ``caption`` (one line) and ``alt`` (alt text), and implement the classmethod
    ``_render_fallback(controls: dict) -> bytes`` (a PNG of the widget at those control values).
    Defining such a subclass registers it under its ``widget_name`` (see :func:`registry`).
    Control traits (``tag(sync=True, control=True)``) get a ``defaults`` entry so the front end's Reset
    button restores them.
    """

    widget_name: str = ""
    _module: str = ""
    #: the widget's scenario constants shared with its JS (``{JS name: JSON value}``), written into the
    #: generated ``static/_constants.js`` as ``WIDGET_CONSTANTS.<widget_name>`` (the JS never retypes them)
    js_constants: dict = {}
    caption: str = ""
    alt: str = ""
    #: the widget's heaviest control and a sweep of values to give it, in the slider's own units:
    #: ``(label text, [value, ...])``. The browser tests move it at both page widths and
    #: ``benchmarks/widgets.py`` times input-to-redraw with it.
    probe: tuple = ()

    _css = widget_css()
    defaults = t.Dict(help="default values of the control traits (read by the Reset button)").tag(sync=True)

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if not cls.__dict__.get("_module"):
            return   # e.g. the per-instance subclasses anywidget makes; they are not new widgets
        cls._esm = assemble_esm(cls._module)
        name = cls.__dict__.get("widget_name", "")
        if not re.fullmatch(r"[a-z][a-z0-9_]*", name or ""):
            raise TypeError(f"{cls.__name__}.widget_name: expected a lower_snake_case name, got {name!r}")
        if len(cls.__dict__.get("probe", ())) != 2 or not cls.probe[1]:
            raise TypeError(f"{cls.__name__}.probe: expected (label of its heaviest control, [values])")
        if "_render_fallback" not in cls.__dict__:
            raise TypeError(f"{cls.__name__}: a widget must define the classmethod _render_fallback(controls)")
        other = _REGISTRY.get(name)
        if other is not None and other.__qualname__ != cls.__qualname__:
            raise TypeError(f"{cls.__name__}.widget_name: {name!r} is already used by {other.__name__}")
        _REGISTRY[name] = cls

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.defaults = {name: tr.default_value for name, tr in self.traits(control=True).items()}

    # ------------------------------------------------------------------ state and static rendering
    def static_state(self) -> dict:
        """The widget's public JSON state (what the in-page model serves): synced traits minus internals."""
        state = self.get_state()
        return {k: v for k, v in state.items() if not k.startswith("_") and k not in _SKIP_STATE}

    def control_values(self) -> dict:
        """Current values of the control traits (the dials a reader can move)."""
        return {name: getattr(self, name) for name in self.traits(control=True)}

    def fallback_controls(self) -> dict:
        """What ``_render_fallback`` receives: the control values; a widget whose static figure also
        depends on data traits adds them here (as hashable values, e.g. tuples)."""
        return self.control_values()

    def fallback_html(self) -> str:
        """``<figure>`` with the static PNG (base64), its alt text and the one-line caption."""
        # anywidget's add_traits swaps each instance's class for a fresh subclass; key on the declared one
        declared = next(c for c in type(self).__mro__ if "_module" in c.__dict__)
        png = _cached_png(declared, tuple(sorted(self.fallback_controls().items())))
        b64 = base64.b64encode(png).decode("ascii")
        return (f'<figure class="lessonkit-fallback" data-fallback="{self.widget_name}">'
                f'<img src="data:image/png;base64,{b64}" alt="{html.escape(self.alt)}" style="max-width:100%">'
                f"<figcaption>{html.escape(self.caption)}</figcaption></figure>")

    def static_html(self) -> str:
        """Self-contained HTML: ``<noscript>`` fallback + container + module script running the widget."""
        host_id = f"lessonkit-{self.widget_name}-{uuid.uuid4().hex[:10]}"
        loader = _LOADER % {
            "host_id": _script_json(host_id),
            "state": _script_json(self.static_state()),
            "esm": _script_json(self._esm),
            "css": _script_json(self._css),
        }
        return (f'<div class="lessonkit-static" data-lessonkit-static="{self.widget_name}">'
                f"<noscript>{self.fallback_html()}</noscript>"
                f'<div id="{host_id}" class="lessonkit-host"></div>{loader}</div>')

    def _repr_mimebundle_(self, **kwargs):
        bundle = super()._repr_mimebundle_(**kwargs)
        if bundle is None:  # pragma: no cover - anywidget returns None only without a view
            return None
        data, metadata = bundle
        data["text/html"] = self.static_html()
        return data, metadata


def registry() -> dict:
    """``{data-widget name: widget class}`` for every widget defined so far, in definition order.

    >>> import lessonkit.widgets
    >>> registry()["the_lie"].__name__
    'TheLie'
    """
    return dict(_REGISTRY)


def figure_png(fig) -> bytes:
    """PNG bytes of a matplotlib ``Figure`` (the fallback figures' resolution)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI)
    return buf.getvalue()


def style_axes(ax) -> None:
    """The course's axes style: light grid below the data, no top/right spines."""
    from .. import palette

    ax.grid(True, color=palette.BAND, linewidth=0.6)
    ax.set_axisbelow(True)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


@lru_cache(maxsize=32)
def _cached_png(cls, controls: tuple) -> bytes:
    """Render (and remember) a widget class's fallback figure for one setting of its controls."""
    return cls._render_fallback(dict(controls))


def static_page(widgets, title="lessonkit widgets") -> str:
    """A complete HTML page showing each widget's ``text/html`` bundle (for tests and benchmarks).

    >>> from lessonkit.widgets import TheLie
    >>> page = static_page([TheLie()])
    >>> 'data-lessonkit-static="the_lie"' in page
    True
    """
    body = "\n".join(f"<section>{w._repr_mimebundle_()[0]['text/html']}</section>" for w in widgets)
    return (f'<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
            f'<link rel="icon" href="data:,"></head><body>\n{body}\n</body></html>\n')
