"""The course palette: one colour per role, used by every matplotlib figure and every widget.

truth = teal, honest filter = warm orange, overconfident filter = purple. The JS widgets receive these
values from ``lessonkit/widgets/static/_constants.js``, which is generated from this module
(``python -m lessonkit.widgets._contract``), and their stylesheet's ``--lk-*`` variables are written
from it too (``lessonkit.widgets._base.widget_css``): no colour is typed a second time.
"""
TRUTH = "#14847a"          # teal
HONEST = "#e07b28"         # warm orange
OVERCONFIDENT = "#7b3fa0"  # purple
UNDERCONFIDENT = "#3a6fb0" # blue: the third regime, used sparingly
MEASUREMENT = "#8a8f98"    # grey dots
BAND = "#d9dde3"           # chi-square band shading
ALARM = "#c62828"          # alarm red
INK = "#1f2933"            # axes and text

PALETTE = {
    "truth": TRUTH,
    "honest": HONEST,
    "overconfident": OVERCONFIDENT,
    "underconfident": UNDERCONFIDENT,
    "measurement": MEASUREMENT,
    "band": BAND,
    "alarm": ALARM,
    "ink": INK,
}

#: the neutral greys and tints of the widgets' chrome (muted text, grid lines, panels), beside the palette
NEUTRALS = {
    "white": "#ffffff",
    "muted": "#4b5563",     # secondary text
    "grid": "#eef0f3",      # grid lines
    "panel": "#f6f7f9",     # off-scale and button panels
    "panel_hover": "#eceef2",
    "hidden": "#f3f4f6",    # a lane blanked in deployment mode
    "paper": "#fafbfc",     # the trial grid's background
    "shade": "#e6e9ee",     # turn spans
    "alarm_tint": "#fdecea",  # a fault or publish span
    "lamp_off": "#cfd3da",
}
