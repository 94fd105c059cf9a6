"""The checks of ch03-nis: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

import numpy as np

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('nis', 'nis', tol=0.0001,
         question='Does your NIS use the full innovation covariance S (its off-diagonal terms too)?',
         where=chapter(3, 'Move the test from the state to the measurement')),
    Part('nis_band', 'nis_band', tol=0.001,
         question='Which dimension sets the degrees of freedom of NIS: the state the filter estimates, or '
                  'the measurement it is tested on?',
         where=chapter(3, 'Move the test from the state to the measurement')),
    Part('gate_accepts', 'gate_accepts', tol=1e-06,
         question='Is the quantity you compare with the chi-square quantile a squared distance, and whose '
                  'dimension sets its degrees of freedom?',
         where=chapter(3, 'The windowed monitor and the validation gate')),
    Part('first_alarm', 'first_alarm', tol=1e-06,
         question='A window average of K steps scatters less than one NIS value: which band describes it, '
                  'and which step does a window belong to?',
         where=chapter(3, 'The windowed monitor and the validation gate')),
    Part('stream_alarm', 'diagnose_stream', tol=1e-06, kind="judgment",
         question='Which statistic of each step does the monitor average, against which band, and which step '
                  'is a window reported at?',
         where=chapter(3, 'The windowed monitor and the validation gate')),
    Part('stream_fault', 'diagnose_stream', tol=1e-06, kind="judgment",
         question='What distinguishes an offset in the innovations from a change in their spread, and how '
                  'precisely do N innovations pin down their mean?',
         where=chapter(3, 'Bias: the innovation mean')),
]


def innovation_stream(seed, steps, onset, kind, size, S, channel=0):
    """Innovations (steps, m) of a mystery filter, N(0, S) until ``onset``; then ``kind`` 'noise' scales
    their covariance by ``size``, 'bias' offsets ``channel`` by ``size`` of its standard deviations,
    'none' changes nothing. Rounded to 3 decimals."""
    S = np.asarray(S, float)
    rng = np.random.default_rng(seed)
    nu = rng.normal(size=(steps, S.shape[0])) @ np.linalg.cholesky(S).T
    if kind == "noise":
        nu[onset:] *= np.sqrt(size)
    elif kind == "bias":
        nu[onset:, channel] += size * np.sqrt(S[channel, channel])
    return np.round(nu, 3)


def _src(x):
    return "np.array(" + repr(np.asarray(x).tolist()) + ")"


_S2 = [[2.0, 0.5], [0.5, 1.0]]
_S1 = [[0.5]]
_S3 = [[1.0, 0.2, 0.0], [0.2, 2.0, 0.3], [0.0, 0.3, 0.5]]


def _stream(seed, steps, onset, kind, size, S, window, channel=0):
    """The source of a hidden stream's arguments to diagnose_stream: the numpy expression of
    :func:`innovation_stream` (the same values), so that the hidden check's source stays short."""
    S = np.asarray(S, float)
    late = f"(np.arange({steps})[:, None] >= {onset})"
    scale = np.sqrt(size) if kind == "noise" else 1.0
    offset = np.zeros(S.shape[0])
    if kind == "bias":
        offset[channel] = size * np.sqrt(S[channel, channel])
    src = (f"np.round(np.random.default_rng({seed}).normal(size=({steps}, {S.shape[0]})) "
           f"@ np.linalg.cholesky(np.array({S.tolist()!r})).T * np.where({late}, {float(scale)!r}, 1.0) "
           f"+ np.where({late}, np.array({offset.tolist()!r}), 0.0), 3)")
    assert np.array_equal(eval(src, {"np": np}), innovation_stream(seed, steps, onset, kind, size, S, channel))
    return f"{src}, np.array({S.tolist()!r}), {window}"


#: three recorded streams of 2-D innovations from filters in steady state, S the same for all three
DATA = (
    "# Three recorded innovation streams (300 steps of 2-D innovations) of filters in steady state, all\n"
    "# claiming the innovation covariance S_CLAIMED; something may go wrong in each, at a step you are not told.\n"
    f"S_CLAIMED = np.array({_S2!r})\n"
    "STREAMS = {\n"
    f"    'p': {_src(innovation_stream(104, 300, 150, 'noise', 2.5, _S2))},\n"
    f"    'q': {_src(innovation_stream(210, 300, 150, 'bias', 1.2, _S2))},\n"
    f"    'r': {_src(innovation_stream(301, 300, 150, 'none', 0.0, _S2))},\n"
    "}\n"
)
# hidden streams: other dimensions, onsets, windows and faults (no false alarm before the fault in any)
_H = [
    _stream(403, 400, 250, "noise", 3.0, _S1, 40),
    _stream(501, 300, 120, "noise", 0.3, _S3, 30),              # the sensor gets quieter than claimed
    _stream(600, 300, 180, "bias", 1.0, _S3, 40, channel=2),
    _stream(729, 250, 100, "bias", -1.3, _S1, 30),
    _stream(800, 300, 150, "none", 0.0, _S3, 40),
    _stream(903, 400, 200, "noise", 1.8, _S2, 60),
]

# recorded NIS streams (m = 2) whose innovation variance jumps 2.5x at step 250; no false alarm before it
_STREAM = "np.random.default_rng(2027).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 100"
_STREAM_SHORT = "np.random.default_rng(2033).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 20"

CASES = [
    Case("nis", "np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])", 0.5, visible=True,
         published=1.0514),
    Case("nis", "np.array([2.0]), np.array([[0.25]])", 0.5),
    Case("nis", "np.array([0.5, -1.0, 0.3]), np.array([[1.0, 0.2, 0.0], [0.2, 2.0, 0.4], [0.0, 0.4, 0.8]])",
         0.5),
    Case("nis_band", "np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])", 0.5, kwargs={"window": 100},
         visible=True, published=[1.627, 2.411]),
    Case("nis_band", "np.array([[1.0, 0]])", 0.5),
    Case("nis_band", "np.eye(3, 6)", 0.5, kwargs={"window": 20, "confidence": 0.99}),
    Case("gate_accepts", "np.array([2.0]), np.array([[0.25]])", 0.25, visible=True, published=False),
    Case("gate_accepts", "np.array([2.0]), np.array([[4.0]])", 0.25, visible=True, published=True),
    Case("gate_accepts", "np.array([2.6, 0.0]), np.eye(2)", 0.25, visible=True, published=True,
         question="A 2-D measurement with NIS 6.76 is ordinary: how many degrees of freedom does your gate's "
                  "threshold have?"),
    Case("gate_accepts", "np.array([4.0, 0.0]), np.eye(2)", 0.25),
    Case("gate_accepts", "np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])", 0.25),
    Case("gate_accepts", "np.array([2.5, 0.0, 0.0]), np.eye(3)", 0.25, kwargs={"probability": 0.9}),
    Case("first_alarm", "np.r_[np.full(10, 2.0), np.full(10, 6.0)], 2, 5", 0.5, visible=True,
         published=12),
    Case("first_alarm", _STREAM, 0.5),
    Case("first_alarm", _STREAM_SHORT, 0.5),
    Case("first_alarm", "np.full(30, 2.0), 2, 10", 0.5),
    Case("first_alarm", "np.r_[np.full(20, 1.0), np.full(20, 0.1)], 1, 8", 0.5),
    Case("stream_alarm", "STREAMS['p'], S_CLAIMED, 50", 0.25, visible=True, published={"alarm": 154},
         select="alarm"),
    Case("stream_alarm", "STREAMS['q'], S_CLAIMED, 50", 0.25, visible=True, published={"alarm": 179},
         select="alarm"),
    Case("stream_alarm", "STREAMS['r'], S_CLAIMED, 50", 0.25, visible=True, published={"alarm": -1},
         select="alarm"),
    *[Case("stream_alarm", h, 0.25, select="alarm") for h in _H],
    Case("stream_fault", "STREAMS['p'], S_CLAIMED, 50", 0.5, visible=True, published={"fault": "noise"},
         select="fault"),
    Case("stream_fault", "STREAMS['q'], S_CLAIMED, 50", 0.5, visible=True, published={"fault": "bias"},
         select="fault"),
    Case("stream_fault", "STREAMS['r'], S_CLAIMED, 50", 0.5, visible=True, published={"fault": "none"},
         select="fault"),
    *[Case("stream_fault", h, 0.5, select="fault") for h in _H],
]
