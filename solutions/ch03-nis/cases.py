"""The checks of ch03-nis: its parts (function, tolerance, hint) and their cases, in notebook order.

A part's ``tol`` is set from the spread of the legitimate alternatives (tested: each deviates by at
most a third of it); visible cases carry the figure the lesson publishes (tested against the
reference); hidden ones use other inputs. See :mod:`autograder.authoring` for the records.
"""
from __future__ import annotations

from autograder.authoring import Case, Part, chapter

PARTS = [
    Part('nis', 'nis', tol=0.0001,
         question='Does your NIS use the full innovation covariance S (its off-diagonal terms too)?',
         where=chapter(3, 'Move the test from the state to the measurement')),
    Part('nis_band', 'nis_band', tol=0.001,
         question='How many degrees of freedom does NIS have: the rows of H or its columns?',
         where=chapter(3, 'Move the test from the state to the measurement')),
    Part('gate_accepts', 'gate_accepts', tol=1e-06,
         question='Is the gate compared with the NIS itself or with its square root, and with how many '
                  'degrees of freedom?',
         where=chapter(3, 'The windowed monitor and the validation gate')),
    Part('first_alarm', 'first_alarm', tol=1e-06,
         question='A window average of K steps has its own band: what are its degrees of freedom, and do '
                  'you divide by K?',
         where=chapter(3, 'The windowed monitor and the validation gate')),
]

# recorded NIS streams (m = 2) whose innovation variance jumps 2.5x at step 250; no false alarm before it
_STREAM = "np.random.default_rng(2027).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 100"
_STREAM_SHORT = "np.random.default_rng(2033).chisquare(2, 400) * np.r_[np.ones(250), np.full(150, 2.5)], 2, 20"

CASES = [
    Case("nis", "np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])", 1.0, visible=True,
         published=1.0514),
    Case("nis", "np.array([2.0]), np.array([[0.25]])", 0.5),
    Case("nis", "np.array([0.5, -1.0, 0.3]), np.array([[1.0, 0.2, 0.0], [0.2, 2.0, 0.4], [0.0, 0.4, 0.8]])",
         0.5),
    Case("nis_band", "np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])", 1.0, kwargs={"window": 100},
         visible=True, published=[1.627, 2.411]),
    Case("nis_band", "np.array([[1.0, 0]])", 0.5),
    Case("nis_band", "np.eye(3, 6)", 0.5, kwargs={"window": 20, "confidence": 0.99}),
    Case("gate_accepts", "np.array([2.0]), np.array([[0.25]])", 0.5, visible=True, published=False),
    Case("gate_accepts", "np.array([2.0]), np.array([[4.0]])", 0.5, visible=True, published=True),
    Case("gate_accepts", "np.array([2.6, 0.0]), np.eye(2)", 0.5, visible=True, published=True,
         question="NIS 6.76 with a 2-D measurement: is your threshold chi2.ppf(0.99, 2) = 9.21, with m the "
                  "measurement dimension, or the 1-DOF 6.63?"),
    Case("gate_accepts", "np.array([4.0, 0.0]), np.eye(2)", 0.5),
    Case("gate_accepts", "np.array([1.2, -0.8]), np.array([[4.0, 1.0], [1.0, 2.0]])", 0.5),
    Case("gate_accepts", "np.array([2.5, 0.0, 0.0]), np.eye(3)", 0.5, kwargs={"probability": 0.9}),
    Case("first_alarm", "np.r_[np.full(10, 2.0), np.full(10, 6.0)], 2, 5", 1.0, visible=True,
         published=12),
    Case("first_alarm", _STREAM, 1.0),
    Case("first_alarm", _STREAM_SHORT, 0.5),
    Case("first_alarm", "np.full(30, 2.0), 2, 10", 0.5),
    Case("first_alarm", "np.r_[np.full(20, 1.0), np.full(20, 0.1)], 1, 8", 0.5),
]
