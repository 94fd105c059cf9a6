"""Distribution widget, Python side: traits and validation, the reference against lessonkit.metrics and
the lesson's ten-run numbers, and the fallback figure."""
from __future__ import annotations

import struct

import numpy as np
import pytest
import traitlets

from lessonkit.metrics import aggregate_runs, five_number_summary
from lessonkit.widgets import Distribution, registry
from lessonkit.widgets.distribution import LESSON_RUNS, distribution_reference, runs_with_worst


def test_registered_with_the_lessons_ten_runs_and_defaults():
    assert registry()["distribution"] is Distribution
    w = Distribution()
    assert w.runs == LESSON_RUNS and len(w.runs) == 10
    assert w.defaults == {"drop_failed": False, "worst_rmse": None}
    assert w.mean is None and w.outliers == []          # outputs arrive from the front end
    assert Distribution.probe[0] == "Worst run's RMSE (m)"


def test_validation():
    w = Distribution()
    with pytest.raises(traitlets.TraitError, match="runs"):
        w.runs = [0.3, 0.4]
    with pytest.raises(traitlets.TraitError, match="runs"):
        w.runs = [0.3, -0.1, 0.4]
    with pytest.raises(traitlets.TraitError, match="runs"):
        w.runs = [0.3, float("nan"), 0.4]
    with pytest.raises(traitlets.TraitError):
        w.worst_rmse = 100.0
    w.worst_rmse = 2.0
    w.worst_rmse = None           # back to the data
    assert w.reference()["failed_runs"] == [4.1]


def test_lesson_numbers_mean_moves_median_barely():
    """Lesson: mean 0.692 -> 0.313 m, median 0.315 -> 0.310 m, Q1 0.300, Q3 0.3375, fence 0.3938."""
    all_runs = distribution_reference(LESSON_RUNS)
    dropped = distribution_reference(LESSON_RUNS, drop_failed=True)
    assert round(all_runs["mean"], 3) == 0.692 and round(dropped["mean"], 3) == 0.313
    assert round(all_runs["median"], 3) == 0.315 and round(dropped["median"], 3) == 0.310
    assert (all_runs["q1"], all_runs["q3"]) == pytest.approx((0.300, 0.3375))
    assert all_runs["fence"] == pytest.approx(0.3375 + 1.5 * 0.0375)
    assert all_runs["outliers"] == [4.1] and dropped["outliers"] == []
    assert (all_runs["n_shown"], dropped["n_shown"]) == (10, 9)
    # the widget's reference agrees with lessonkit's run aggregation
    agg = aggregate_runs(LESSON_RUNS, all_runs["fence"])
    assert dropped["mean"] == pytest.approx(agg["mean_passing"]) and dropped["median"] == pytest.approx(agg["median_passing"])


def test_worst_run_moves_the_mean_and_never_the_median():
    means, medians = [], set()
    for w in (0.5, 1.0, 2.0, 4.0, 8.0):
        r = distribution_reference(LESSON_RUNS, worst=w)
        means.append(r["mean"])
        medians.add(r["median"])
    assert means == sorted(means) and len(medians) == 1
    tame = distribution_reference(LESSON_RUNS, worst=0.36, drop_failed=True)
    assert tame["failed_runs"] == [] and tame["n_shown"] == 10
    assert runs_with_worst(LESSON_RUNS, 0.36).max() == 0.36


@pytest.mark.parametrize("seed", range(5))
def test_reference_equals_lessonkit_on_random_runs(seed):
    rng = np.random.default_rng(seed)
    runs = np.concatenate([0.3 + 0.02 * rng.standard_normal(15), rng.uniform(1, 5, size=seed % 3)]).tolist()
    ref = distribution_reference(runs, drop_failed=True)
    s = five_number_summary(runs)
    kept = np.array(runs)[np.array(runs) <= s["upper_fence"]]
    assert ref["mean"] == pytest.approx(kept.mean()) and ref["median"] == pytest.approx(np.median(kept))
    assert ref["q1"] == pytest.approx(np.quantile(kept, 0.25)) and ref["q3"] == pytest.approx(np.quantile(kept, 0.75))


@pytest.mark.parametrize("controls", [{"drop_failed": False, "worst_rmse": None}, {"drop_failed": True, "worst_rmse": None},
                                      {"drop_failed": False, "worst_rmse": 0.36}])
def test_fallback_is_a_png(controls):
    png = Distribution._render_fallback(controls)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert width >= 500 and height >= 250


def test_fallback_follows_custom_runs():
    """The static figure shows the runs the widget was given, not the lesson's."""
    custom = Distribution(runs=[0.2, 0.21, 0.25, 0.3, 1.5])
    assert custom.fallback_controls()["runs"] == (0.2, 0.21, 0.25, 0.3, 1.5)
    assert custom.fallback_html() != Distribution().fallback_html()
    assert Distribution().fallback_html() == Distribution().fallback_html()   # cached and deterministic


@pytest.mark.parametrize("kwargs, name", [
    ({"runs": [0.3, 0.4]}, "runs"),
    ({"runs": [[0.3, 0.4, 0.5]]}, "runs"),
    ({"runs": [0.3, float("nan"), 0.4]}, "runs"),
    ({"runs": [0.3, -0.1, 0.4]}, "runs"),
    ({"runs": LESSON_RUNS, "worst": -1.0}, "worst"),
    ({"runs": LESSON_RUNS, "worst": float("inf")}, "worst"),
    ({"runs": LESSON_RUNS, "worst": "4.1"}, "worst"),
])
def test_reference_rejects_bad_input_naming_the_argument(kwargs, name):
    with pytest.raises(ValueError) as info:
        distribution_reference(**kwargs)
    assert str(info.value).startswith(name + ":"), str(info.value)
