"""Write ``lab_data.json`` beside this file: the Chapter 8 lab's configurations run as campaigns (the
ch08-lab checks' data, read by ``cases.py``).

Run from the repository root (needs lessonkit; the grader and the notebooks only read the JSON)::

    .venv/bin/python solutions/ch08-lab/make_lab_data.py

Each configuration is a preset of the lab widget (``lessonkit.widgets.LAB_PRESETS``), or a tuning row
of Chapter 8's workflow table, run exactly as the chapter's table runs it: ``lessonkit.paired_campaigns``
with the lab's time step and steps, 50 runs, the steps after the first 50 (5 s) only. For each run it
keeps the run's time-averaged NEES (4 states), its mean squared position error per axis, and the same
error of the honestly tuned filter on the same seeds. Values are rounded to 4 significant digits (the
cases' expected values are computed from the rounded data). tests/grading/test_library.py checks that
the file is current.
"""
from __future__ import annotations

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "lab_data.json"
RUNS, START = 50, 50

#: name -> (seed, dials); seed 8 is Chapter 8's table, seed 21 a fresh world for hidden checks, seed 34 the
#: mystery configurations the notebook shows unlabelled, seed 55 another for hidden checks
CONFIGS = {
    "e1": (8, "overconfident_r"), "honest": (8, "honest"), "e4": (8, "both_scaled"),
    "e2": (8, "underconfident_r"), "e3": (8, "q_near_zero"),
    "honest_21": (21, "honest"), "e2_21": (21, "underconfident_r"), "e4_21": (21, "both_scaled"),
    "e1_21": (21, "overconfident_r"),
    "r_only": (8, {"r_true": 1.0, "q_true": 1.0, "r_f": 1.0, "q_f": 10.0}),
    "both_half": (21, {"r_true": 1.0, "q_true": 1.0, "r_f": 0.5, "q_f": 0.5}),
    # the mystery configurations (shown without their dials, seed 34) and one more for hidden checks
    "m_both_down": (34, {"r_true": 1.0, "q_true": 1.0, "r_f": 0.2, "q_f": 0.2}),
    "m_honest": (34, "honest"),
    "m_r_up": (34, {"r_true": 1.0, "q_true": 1.0, "r_f": 4.0, "q_f": 1.0}),
    "m_both_up": (34, {"r_true": 1.0, "q_true": 1.0, "r_f": 4.0, "q_f": 4.0}),
    "h_r_down": (55, {"r_true": 1.0, "q_true": 1.0, "r_f": 0.25, "q_f": 1.0}),
}


def _g(v):
    return float(f"{float(v):.4g}")


def generate():
    import lessonkit as lk
    from lessonkit.widgets import LAB_PRESETS, Lab

    lab = Lab()
    pos = list(lk.sim.POSITION_AXES)
    out = {}
    for name, (seed, dials) in CONFIGS.items():
        d = LAB_PRESETS[dials]["dials"] if isinstance(dials, str) else dials
        world = lk.World(lk.sim.constant_velocity(lab.dt, d["q_true"], d["r_true"]))
        belief = lk.Belief.from_model(world.model.with_noise(q=d["q_f"], r=d["r_f"]))
        res = lk.paired_campaigns(RUNS, lab.steps, seed, {"f": belief, "h": lk.Belief()}, world)
        f, h = res["f"], res["h"]
        nees_runs = f.nees[:, START:].mean(axis=1)
        sq = (f.errors[:, START:][..., pos] ** 2).mean(axis=(1, 2))
        sq_h = (h.errors[:, START:][..., pos] ** 2).mean(axis=(1, 2))
        out[name] = {"seed": seed, "dials": d, "runs": RUNS, "start": START, "dof": 4,
                     "verdict": f.summary(start=START)["nees_verdict"],
                     "nees_runs": [_g(v) for v in nees_runs], "sq_err_runs": [_g(v) for v in sq],
                     "honest_sq_err_runs": [_g(v) for v in sq_h]}
    return out


def main():
    OUT.write_text(json.dumps(generate(), indent=1) + "\n")
    print(OUT.relative_to(HERE.parent))


if __name__ == "__main__":
    main()
