"""Write tests/js/chapter1_fixtures.json: reference values for the Chapter 1 widgets' Node tests.

Every expected number is computed here by lessonkit.metrics (RMSE, MAE, terminal error, time outside
the envelope, five-number summary, ECDF) or numpy, never typed in; the runs the anatomy widget shows are
generated with the Python mirror of the widgets' RNG (lessonkit.widgets._jsrng), so the Node tests check
both the generator and the summaries. Run ``python tests/js/make_chapter1_fixtures.py`` after changing
it; tests/widgets/test_anatomy.py regenerates the values and fails if the committed JSON is stale.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from lessonkit.metrics import ecdf, error_over_time, five_number_summary
from lessonkit.widgets._jsrng import JsRng
from lessonkit.widgets.anatomy import REGIMES, scenario, summary
from lessonkit.widgets.distribution import LESSON_RUNS, distribution_reference

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "chapter1_fixtures.json"
ENVELOPES = [0.5, 1.0, 2.0]


def rng_fixture():
    out = []
    for seed in (0, 1, 6, 123456789, 2**32 - 1):
        u, n = JsRng(seed), JsRng(seed)
        out.append({"seed": seed, "uniform": [u.uniform() for _ in range(20)], "normal": n.normals(21).tolist()})
    return out


def anatomy_fixture():
    runs = {}
    for regime in REGIMES:
        r = scenario(regime, seed=6, steps=300, dt=0.1)
        runs[regime] = {
            "truth": r["truth"][::25].tolist(),   # a sample of the track (every 25th step)
            "norm": error_over_time(r["truth"], r["est"]).tolist(),
            "in_turn": r["in_turn"].astype(int).tolist(),
            "summary": {str(env): summary(r["truth"], r["est"], env) for env in ENVELOPES},
        }
    # summaries of an arbitrary error signal (not the widget's), incl. a norm exactly on the envelope
    rng = np.random.default_rng(101)
    truth = rng.normal(size=(37, 2)) * 3.0
    est = truth + rng.normal(size=(37, 2)) * [0.4, 0.9]
    truth[5], est[5] = [2.0, 1.0], [2.0, 0.0]                  # ||e|| = 1.0 exactly: inside a 1 m envelope
    generic = {"norm": error_over_time(truth, est).tolist(),
               "summary": {str(env): summary(truth, est, env) for env in ENVELOPES}}
    return {"seed": 6, "steps": 300, "dt": 0.1, "runs": runs, "generic": generic}


def _summary(x):
    s = five_number_summary(x)
    out = {k: v for k, v in dataclasses.asdict(s).items() if k != "outliers"}
    out["outliers"] = s.outliers.tolist()
    return out


def distribution_fixture():
    rng = np.random.default_rng(7)
    samples = {
        "lesson": LESSON_RUNS,
        "lesson_without_failure": LESSON_RUNS[:-1],
        "three": [0.5, 0.1, 0.3],
        "ties": [0.3, 0.3, 0.3, 0.31, 0.31, 0.29, 0.3, 2.0, 0.3],
        "even_24": (0.3 + 0.02 * rng.standard_normal(24)).round(4).tolist(),
        "heavy_tail_31": np.concatenate([0.3 + 0.03 * rng.standard_normal(29), [3.2, 5.5]]).tolist(),
        "low_outlier": [0.01, 0.30, 0.31, 0.32, 0.30, 0.29, 0.33],
    }
    summaries = {}
    for name, x in samples.items():
        xs, F = ecdf(x)
        summaries[name] = {"x": list(map(float, x)), "summary": _summary(x), "ecdf": {"x": xs.tolist(), "F": F.tolist()}}
    states = []
    for runs in ("lesson", "heavy_tail_31"):
        for worst in (None, 0.36, 8.0):
            for drop in (False, True):
                ref = distribution_reference(samples[runs], worst, drop)
                states.append({"runs": runs, "worst": worst, "drop_failed": drop, "expected": ref})
    return {"samples": summaries, "states": states}


def build():
    return {"rng": rng_fixture(), "anatomy": anatomy_fixture(), "distribution": distribution_fixture()}


def main():
    FIXTURE.write_text(json.dumps(build(), indent=1) + "\n")
    print(f"wrote {FIXTURE}")


if __name__ == "__main__":
    main()
