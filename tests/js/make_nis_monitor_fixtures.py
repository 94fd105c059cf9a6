"""Write tests/js/nis_monitor_fixtures.json: what tests/js/nis_monitor.test.mjs compares the widget's JS with.

Every number comes from lessonkit (``sim.run_filter`` on filterpy, ``consistency.NISMonitor``,
``chi2_band``, ``innovation_autocorrelation``) or numpy, never typed in. Regenerate with
``python tests/js/make_nis_monitor_fixtures.py``; tests/widgets/test_nis_monitor.py fails when the
committed JSON is stale.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lessonkit.consistency import NISMonitor, chi2_band, innovation_autocorrelation
from lessonkit.widgets.nis_monitor import MODEL, simulate_channel

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "nis_monitor_fixtures.json"
WINDOWS = (5, 20, 100)
SCENARIOS = {
    "bias": {"fault": "bias", "bias_m": 2.0},
    "dropout": {"fault": "dropout", "dropout_fraction": 0.5},
    "noise": {"fault": "noise", "noise_factor": 3.0},
    "manoeuvre": {"fault": "manoeuvre", "weave_accel": 0.5},
}
STEPS, FAULT_STEP = 240, 120


def _row(r):
    return r.tolist() if np.all(np.isfinite(r)) else None


def scenario(kw, seed):
    """One faulted stream: measurements, filterpy's innovations/S/NIS, and NISMonitor at each window."""
    truth, z, x0, run = simulate_channel(fault_step=FAULT_STEP, steps=STEPS, seed=seed, **kw)
    monitors = {}
    for K in WINDOWS:
        mon = NISMonitor(m=2, window=K)
        rows = {"windowed": [], "alarm": [], "full": [], "count": []}
        last = (None, False, False, 0)
        for k in range(STEPS):
            if np.all(np.isfinite(run.innovations[k])):      # a lost fix: the monitor is not updated
                r = mon.update(run.innovations[k], run.S[k])
                last = (r["windowed"], r["alarm"], r["full"], r["count"])
            for key, v in zip(rows, last):
                rows[key].append(v)
        alarm = np.asarray(rows["alarm"], bool)
        after = np.flatnonzero(alarm[FAULT_STEP:])
        onsets = [k for k in range(FAULT_STEP) if alarm[k] and not (k > 0 and alarm[k - 1])]
        monitors[str(K)] = {**rows, "alarm_step": int(FAULT_STEP + after[0]) if after.size else None,
                            "false_alarms": len(onsets), "band": list(chi2_band(2, K))}
    return {"kw": kw, "seed": seed, "x0": x0.tolist(), "z": [_row(r) for r in z],
            "innovations": [_row(r) for r in run.innovations], "S": run.S.tolist(),
            "nis": [float(v) if np.isfinite(v) else None for v in run.nis],
            "monitors": monitors}


def build():
    out = {"model": MODEL, "steps": STEPS, "fault_step": FAULT_STEP, "windows": list(WINDOWS),
           "scenarios": {name: scenario(kw, seed=11 + i) for i, (name, kw) in enumerate(SCENARIOS.items())}}
    rng = np.random.default_rng(4)
    white = rng.standard_normal(120)
    coloured = np.convolve(rng.standard_normal(124), np.ones(5) / 5, mode="valid")
    out["acf"] = {}
    for name, x in (("white", white), ("coloured", coloured)):
        res = innovation_autocorrelation(x, max_lag=15)
        out["acf"][name] = {"x": x.tolist(), "acf": res["acf"][:, 0].tolist(), "bound": res["bound"],
                            "outside": int(res["outside"][0])}
    return out


def main():
    FIXTURE.write_text(json.dumps(build(), separators=(",", ":")) + "\n")
    print(f"wrote {FIXTURE}")


if __name__ == "__main__":
    main()
