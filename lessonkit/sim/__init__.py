"""Models, truth generators, fault injection, single filter runs and ready scenarios (the course's
simulation bench), one subject per submodule: :mod:`.state` (state order), :mod:`.models` (the CV
model), :mod:`.truth` (trajectories and measurements), :mod:`.faults`, :mod:`.runs` (one filterpy run),
:mod:`.scenarios` (for :func:`lessonkit.run_filter_campaign`). Every public name is importable from
``lessonkit.sim``.

Conventions used everywhere in lessonkit:

* State ordering ``[x, vx, y, vy]`` (position in metres, velocity in m/s): each axis is a
  position-velocity block, which is filterpy's ``order_by_dim=True`` layout.
* Rows are time: a trajectory is ``(T, n)``, a batch of runs ``(M, T, n)``; measurements ``(T, m)``.
* Time step ``k`` means the state at ``t = k * dt``; row 0 of a trajectory is the initial state.
* A filter run is *update-then-predict*: the filter's ``(x0, P0)`` is its prior for the state at the
  time of the first measurement; at every step it updates with ``z_k`` (unless missing or gated),
  records the posterior, then predicts to step ``k + 1``.
* Errors are ``truth - estimate`` (as in :func:`lessonkit.error_signal`).

The filter itself is filterpy's :class:`~filterpy.kalman.KalmanFilter`; this module adds nothing inside
the filter, only the logging a consistency evaluation needs (innovation, its covariance, NIS).
"""
from __future__ import annotations

from .faults import FAULT_KINDS, inject_fault
from .models import DEFAULT_DT, DEFAULT_Q, DEFAULT_R, CVModel, constant_velocity
from .runs import FilterRun, run_filter
from .scenarios import CVScenario, RangeBearingScenario, cv_scenario, range_bearing, range_bearing_jacobian, range_bearing_scenario
from .state import JS_STATE_ORDER, POSITION_AXES, STATE_ORDER, VELOCITY_AXES, from_js_order, to_js_order
from .truth import maneuvering_truth, simulate_measurements, simulate_truth

__all__ = [
    "STATE_ORDER",
    "JS_STATE_ORDER",
    "POSITION_AXES",
    "VELOCITY_AXES",
    "to_js_order",
    "from_js_order",
    "CVModel",
    "FilterRun",
    "constant_velocity",
    "simulate_truth",
    "simulate_measurements",
    "maneuvering_truth",
    "inject_fault",
    "FAULT_KINDS",
    "run_filter",
    "CVScenario",
    "cv_scenario",
    "RangeBearingScenario",
    "range_bearing_scenario",
    "range_bearing",
    "range_bearing_jacobian",
    "DEFAULT_DT",
    "DEFAULT_Q",
    "DEFAULT_R",
]

