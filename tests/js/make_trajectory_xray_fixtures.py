"""Write tests/js/trajectory_xray_fixtures.json: the trajectory X-ray's paths and metrics from Python.

Paths come from :func:`lessonkit.widgets.trajectory_xray.xray_paths`; ATE (none / SE / Sim), RPE, drift,
path length and the Umeyama transforms from :mod:`lessonkit.trajectory`; the loop's three morphs also
from evo's APE / RPE. tests/js/trajectory_xray.test.mjs compares the widget's JS with them. Run
``python tests/js/make_trajectory_xray_fixtures.py`` after changing it; tests/widgets/test_trajectory_xray.py
fails when the committed JSON is stale.
"""
from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np

from lessonkit import trajectory as tr
from lessonkit.widgets.trajectory_xray import LOOP, MODES, PATHS, xray_paths

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "trajectory_xray_fixtures.json"
AMOUNTS = (0.0, 0.5, 1.0, 1.7)


def build():
    cases = []
    for path in PATHS:
        for mode in MODES:
            for amount in AMOUNTS:
                gt, est = xray_paths(path, mode, amount)
                case = {"path": path, "mode": mode, "amount": amount, "gt": gt.tolist(), "est": est.tolist(),
                        "rpe": tr.rpe(gt, est), "rpe_3": tr.rpe(gt, est, 3), "rpe_10": tr.rpe(gt, est, min(10, len(gt) - 1)),
                        "drift": tr.drift_rate(gt, est),
                        "length": tr.path_length(gt), "ate": {}}
                for name, align in (("none", None), ("se", "se"), ("sim", "sim")):
                    d = tr.ate_details(gt, est, align=align)
                    case["ate"][name] = {"rmse": d.rmse, "errors": d.errors.tolist(), "aligned": d.aligned.tolist(),
                                         "theta": math.atan2(d.R[1, 0], d.R[0, 0]), "t": d.t.tolist(), "s": d.s}
                cases.append(case)
    return {"loop": LOOP, "cases": cases, "evo": evo_cases()}


def evo_cases():
    """evo's APE (none / SE / Sim alignment) and per-frame RPE on the default loop's three morphs."""
    from evo.core import metrics
    from evo.core.trajectory import PosePath3D

    def path(xy):
        xyz = np.column_stack([xy, np.zeros(len(xy))])
        return PosePath3D(positions_xyz=xyz, orientations_quat_wxyz=np.tile([1.0, 0, 0, 0], (len(xy), 1)))

    out = []
    for mode in MODES:
        gt, est = xray_paths("loop", mode, 1.0)
        row = {"mode": mode}
        for name, scale in (("none", None), ("se", False), ("sim", True)):
            traj = copy.deepcopy(path(est))
            if scale is not None:
                traj.align(path(gt), correct_scale=scale)
            ape = metrics.APE(metrics.PoseRelation.translation_part)
            ape.process_data((path(gt), traj))
            row[f"ate_{name}"] = float(ape.get_statistic(metrics.StatisticsType.rmse))
        rel = metrics.RPE(metrics.PoseRelation.translation_part, delta=1, delta_unit=metrics.Unit.frames, all_pairs=True)
        rel.process_data((path(gt), path(est)))
        row["rpe"] = float(rel.get_statistic(metrics.StatisticsType.rmse))
        out.append(row)
    return out


def main():
    FIXTURE.write_text(json.dumps(build()) + "\n")
    print(f"wrote {FIXTURE}")


if __name__ == "__main__":
    main()
