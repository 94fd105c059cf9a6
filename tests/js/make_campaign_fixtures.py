"""Write tests/js/campaign_fixtures.json: the campaign widget's numbers computed by lessonkit.

The noise draws are numpy standard normals; the world is built from them in numpy, the filter is
:func:`lessonkit.campaign.batch_filter` and every statistic comes from :mod:`lessonkit.campaign` /
:mod:`lessonkit.consistency`, never typed in. tests/js/campaign.test.mjs feeds the same draws to the
widget's JS and compares. Run ``python tests/js/make_campaign_fixtures.py`` after changing it;
tests/widgets/test_campaign_widget.py fails when the committed JSON is stale.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lessonkit import campaign as lc
from lessonkit import sim
from lessonkit.consistency import chi2_band
from lessonkit.widgets.campaign import SCENARIO

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "campaign_fixtures.json"
RUNS, STEP, SEED = 12, 30, 20261216
MISMATCHES = (1.0, 4.0, 0.25)


def draws(rng, runs, steps):
    """Per run: u (4) initial error, w (steps x 4) process, v (steps x 2) measurement; JS state order."""
    return [{"u": rng.standard_normal(4), "w": rng.standard_normal((steps, 4)), "v": rng.standard_normal((steps, 2))}
            for _ in range(runs)]


def world(noise, mismatch):
    """Truth (M, T, 4) and initial estimates (M, 4) in lessonkit's order, measurements (M, T, 2)."""
    s, T = SCENARIO, SCENARIO["steps"]
    model = sim.constant_velocity(dt=s["dt"], q=mismatch * s["q"], r=mismatch * s["r"])
    F = sim.to_js_order(sim.to_js_order(model.F, axis=-1), axis=-2)
    L = np.linalg.cholesky(sim.to_js_order(sim.to_js_order(model.Q, axis=-1), axis=-2))
    x0, p0 = np.array(s["x0"], float), np.array(s["p0"], float)
    truth, meas, xhat0 = [], [], []
    for nz in noise:
        x = x0.copy()
        X = np.empty((T, 4))
        for k in range(T):
            if k > 0:
                x = F @ x + L @ nz["w"][k]
            X[k] = x
        truth.append(sim.from_js_order(X, axis=-1))
        meas.append(X[:, :2] + np.sqrt(mismatch * s["r"]) * nz["v"])
        xhat0.append(sim.from_js_order(x0 - np.sqrt(p0) * nz["u"]))
    return np.array(truth), np.array(meas), np.array(xhat0)


def run(noise, mismatch, q_filter):
    s = SCENARIO
    truth, meas, xhat0 = world(noise, mismatch)
    f = sim.constant_velocity(dt=s["dt"], q=q_filter, r=s["r"])
    P0 = np.diag(sim.from_js_order(np.array(s["p0"], float)))
    return lc.batch_filter(meas, f.F, f.H, f.Q, f.R, xhat0, P0, truth=truth)


def per_run_mse(res):
    e = res.errors[..., list(sim.POSITION_AXES)]
    return np.einsum("mtj,mtj->m", e, e) / (2 * e.shape[1])


def build():
    rng = np.random.default_rng(SEED)
    T = SCENARIO["steps"]
    n1, n2 = draws(rng, RUNS, T), draws(rng, RUNS, T)
    cases = []
    for m in MISMATCHES:
        A, B, B2 = run(n1, m, SCENARIO["q"]), run(n1, m, SCENARIO["qB"]), run(n2, m, SCENARIO["qB"])
        pos = list(sim.POSITION_AXES)
        band = A.rmse_band(axes=pos)
        emp = A.empirical_covariance(STEP, axes=pos)
        pred = A.predicted_covariance(STEP, axes=pos)
        a, b, b2 = per_run_mse(A), per_run_mse(B), per_run_mse(B2)
        ci = lc.mse_confidence_interval(a)
        pd, ud = lc.paired_difference(b, a), lc.paired_difference(b2, a)
        cases.append({
            "mismatch": m,
            "errors": A.errors[..., pos].tolist(),
            "predicted": [A.predicted_covariance(k, axes=pos).tolist() for k in range(T)],
            "mse_a": a.tolist(), "mse_b": b.tolist(), "mse_b2": b2.tolist(),
            "band": {"lo": band.lo.tolist(), "median": band.median.tolist(), "hi": band.hi.tolist(), "rmse": band.rmse.tolist()},
            "empirical": emp.tolist(),
            "ratio": lc.variance_ratio(np.diag(emp), np.diag(pred))["ratio"].tolist(),
            "ratio_band": list(chi2_band(1, runs=2 * (RUNS - 1))),
            "mse_ci": {"mse": ci["mse"], "mse_ci": list(ci["mse_ci"]), "rmse": ci["rmse"], "rmse_ci": list(ci["rmse_ci"])},
            "ci_first_5": list(lc.mse_confidence_interval(a[:5])["rmse_ci"]),
            "paired_ci": list(pd["ci"]), "unpaired_ci": list(ud["ci_unpaired"]), "rho": pd["rho"],
            "variance_reduction": pd["variance_reduction"],
        })

    def as_lists(ns):
        return [{k: v.ravel().tolist() for k, v in nz.items()} for nz in ns]

    return {"scenario": SCENARIO, "runs": RUNS, "step": STEP, "noise1": as_lists(n1), "noise2": as_lists(n2), "cases": cases}


def main():
    FIXTURE.write_text(json.dumps(build()) + "\n")
    print(f"wrote {FIXTURE}")


if __name__ == "__main__":
    main()
