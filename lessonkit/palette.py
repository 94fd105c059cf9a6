"""The course palette: one colour per role, used by every matplotlib figure and every widget.

truth = teal, honest filter = warm orange, overconfident filter = purple. The JS widgets read the same
values (``lessonkit/widgets/static/`` mirrors them; a test checks they agree).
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
