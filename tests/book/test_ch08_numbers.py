"""Chapter 8 (the lab): the 1-D mismatch arithmetic against the lesson's figures, the verdicts the preset
campaigns compute, the corrected claim about scaling Q and R, and the chapter's from-scratch code against
lessonkit.

Tolerances are half a unit of the lesson's last quoted digit.
"""
import re

import numpy as np
import pytest
from scipy import stats

import lessonkit as lk
from book_paths import BOOK
from lessonkit.widgets import LAB_PRESETS

CH = "08-lab"

LESSON = [
    ("ch8_K", 0.5, 5e-2),
    ("ch8_reported", 0.5, 5e-2),
    ("ch8_act_a", 0.25, 5e-3), ("ch8_act_b", 1.0, 5e-3),
    ("ch8_actual", 1.25, 5e-3),
    ("ch8_ratio", 2.5, 5e-2),
    ("ch8_lo1", 0.00098, 5e-6), ("ch8_hi1", 5.02, 5e-3),
    ("ch8_lo50", 0.647, 5e-4), ("ch8_hi50", 1.428, 5e-4),
    ("ch8_Kh", 0.2, 5e-2),
    ("ch8_hon_a", 0.64, 5e-3), ("ch8_hon_b", 0.16, 5e-3),
    ("ch8_hon_actual", 0.8, 5e-2), ("ch8_hon_reported", 0.8, 5e-2),
]


@pytest.mark.parametrize("name,expected,tol", LESSON, ids=[n for n, _, _ in LESSON])
def test_glued_value_matches_lesson(glue, name, expected, tol):
    g = glue[CH]
    assert name in g, f"{CH} does not glue {name!r}"
    assert isinstance(g[name], float), f"{name} glued as {g[name]!r}, not a number"
    assert g[name] == pytest.approx(expected, abs=tol)


def test_single_step_versus_campaign(glue):
    g = glue[CH]
    assert g["ch8_single_verdict"] == "consistent"           # one step at 2.5 does not trip [0.00098, 5.02]
    assert g["ch8_camp_verdict"] == "overconfident"          # the 50-run average does
    # P(2.5 chi2_1 outside the single-step band), computed independently
    lo, hi = stats.chi2.ppf([0.025, 0.975], 1)
    p = stats.chi2.sf(hi / 2.5, 1) + stats.chi2.cdf(lo / 2.5, 1)
    assert g["ch8_p_single"] == pytest.approx(100 * p, rel=1e-9)
    assert g["ch8_p_single"] < 25 and g["ch8_p_camp"] > 99
    assert g["ch8_1d_verdict"] == "overconfident"
    assert abs(g["ch8_mc_nees"] - 2.5) < 0.03                # 200k draws: sd of the mean ~ 0.008


def test_honest_gain_beats_the_overconfident_one(glue):
    g = glue[CH]
    assert g["ch8_reported"] < g["ch8_hon_actual"] < g["ch8_actual"]


# preset -> (NEES verdict, NIS verdict) the campaigns must compute
EXPECTED = {
    "honest": ("consistent", "consistent"),
    "e1": ("overconfident", "overconfident"),
    "e2": ("underconfident", "underconfident"),
    "e3": ("overconfident", "overconfident"),
    "e4": ("underconfident", "underconfident"),
}
TAG = {"honest": "honest", "overconfident_r": "e1", "underconfident_r": "e2", "q_near_zero": "e3",
       "both_scaled": "e4"}


@pytest.mark.parametrize("tag", sorted(EXPECTED))
def test_preset_campaign_verdicts(glue, tag):
    g = glue[CH]
    nees_v, nis_v = EXPECTED[tag]
    assert g[f"ch8_{tag}_nees_verdict"] == nees_v
    assert g[f"ch8_{tag}_nis_verdict"] == nis_v


def test_presets_on_the_page_are_the_widgets(glue):
    g = glue[CH]
    for key, tag in TAG.items():
        for dial, value in LAB_PRESETS[key]["dials"].items():
            assert g[f"ch8_{tag}_{dial}"] == value, (key, dial)
    assert set(TAG) == set(LAB_PRESETS)


def test_accuracy_of_the_presets(glue):
    g = glue[CH]
    assert g["ch8_e1_rmse_rel"] > 5 and g["ch8_e2_rmse_rel"] > 5 and g["ch8_e3_rmse_rel"] > 50
    assert abs(g["ch8_e4_rmse_rel"]) < 0.01                   # compensating: RMSE unchanged
    # smug divergence with a gate: most measurements rejected, the track lost
    assert g["ch8_e3g_rejected"] > 50 and 0.3 < g["ch8_hg_rejected"] < 3
    assert g["ch8_e3g_rmse"] > 20 * g["ch8_hg_rmse"]
    assert g["ch8_e3_claim_sd"] < g["ch8_honest_claim_sd"]
    assert g["ch8_e3_final_err"] > 5 * g["ch8_e3_end_claim_sd"]


def test_scaling_q_r_and_p0_together_changes_only_the_scale(glue):
    g = glue[CH]
    assert g["ch8_dk_all"] < 1e-12                            # same gain at every step
    assert g["ch8_est_diff_all"] < 1e-9                       # same estimates
    assert g["ch8_nis_times"] == pytest.approx(g["ch8_e4_factor"], rel=1e-9)   # NIS divided by c
    # with P0 left alone the gain only agrees in the steady state
    assert g["ch8_dk_first"] > 0.1 and g["ch8_settle_s"] > 0


def test_fixing_the_scale_with_r_alone_undoes_the_ratio(glue):
    g = glue[CH]
    assert g["ch8_wf_ronly_nis_verdict"] == "consistent"      # NIS alone is fooled ...
    assert g["ch8_wf_ronly_nees_verdict"] == "underconfident"  # ... NEES is not
    assert g["ch8_wf_ronly_white"] < 50 < 80 < g["ch8_wf_honest_white"]
    assert g["ch8_wf_ronly_acf1"] < -0.05 < 0.05 < g["ch8_wf_qsmall_acf1"]
    assert g["ch8_wf_ronly_rmse_rel"] > 5
    # Q and R together: innovations (whiteness), RMSE unchanged; NIS back to m
    assert g["ch8_wf_both_white"] == g["ch8_wf_e4_white"] == g["ch8_wf_honest_white"]
    assert g["ch8_wf_both_acf1"] == pytest.approx(g["ch8_wf_e4_acf1"], abs=1e-9)
    assert g["ch8_wf_both_rmse"] == pytest.approx(g["ch8_wf_honest_rmse"], rel=1e-9)
    assert g["ch8_wf_both_nis"] == pytest.approx(2.0, abs=1e-9)
    assert g["ch8_wf_fresh_nis_verdict"] == "consistent" == g["ch8_wf_fresh_nees_verdict"]


def test_check_yourself_answers(glue):
    g = glue[CH]
    assert g["ch8_q1_ratio"] == pytest.approx(0.85, abs=1e-12)
    assert g["ch8_q1_verdict50"] == "consistent"
    n = int(g["ch8_q1_runs_needed"])
    assert lk.chi2_band(1, runs=n)[0] > 0.85 >= lk.chi2_band(1, runs=n - 1)[0]
    assert g["ch8_q3_verdict"] == "underconfident"


def test_from_scratch_fusion_step_agrees_with_lessonkit():
    """The chapter's visible from-scratch cell, executed here, against lessonkit.fusion_step_1d and chi2_band."""
    text = (BOOK / f"{CH}.md").read_text(encoding="utf-8")
    cells = re.findall(r"^```\{code-cell\} ipython3\n(.*?)^```", text, re.S | re.M)
    src = [c for c in cells if "R_f, R_true =" in c and ":tags:" not in c]
    assert len(src) == 1
    ns = {"print": lambda *a, **k: None}
    exec(compile(src[0], f"{CH}.md", "exec"), ns)
    lib = lk.fusion_step_1d(ns["prior"], ns["R_f"], ns["R_true"])
    assert ns["K"] == pytest.approx(lib["K"], abs=1e-15)
    assert ns["reported"] == pytest.approx(lib["reported"], abs=1e-15)
    assert ns["actual"] == pytest.approx(lib["actual"], abs=1e-15)
    assert ns["actual"] / ns["reported"] == pytest.approx(lib["ratio"], abs=1e-15)
    honest = lk.fusion_step_1d(ns["prior"], ns["R_true"], ns["R_true"])
    assert ns["K_h"] == pytest.approx(honest["K"], abs=1e-15)
    assert tuple(stats.chi2.ppf([0.025, 0.975], 50) / 50) == pytest.approx(lk.chi2_band(1, runs=50), abs=1e-12)


def test_check_yourself_1_detection_power(glue):
    """Issue 24 item 4: at the run count where the band's lower end passes 0.85 the mismatch is caught
    about half the time; 80 % power takes about 608 runs. Checked here by simulation of the N-run
    average (0.85 x chi2(1) per run) and with the gamma distribution."""
    g = glue[CH]
    ratio, n_edge, n_power = g["ch8_q1_ratio"], int(g["ch8_q1_runs_needed"]), int(g["ch8_q1_runs_power"])
    assert n_edge == 316 and n_power == 608 and g["ch8_q1_power"] == 80

    def power(N):   # the N-run average is ratio * Gamma(N/2, scale 2) / N
        lo, hi = lk.chi2_band(1, runs=N)
        avg = stats.gamma(N / 2, scale=2 * ratio / N)
        return avg.cdf(lo) + avg.sf(hi)

    assert g["ch8_q1_power_at_needed"] == pytest.approx(100 * power(n_edge), abs=1e-9)
    assert g["ch8_q1_power_at_needed"] == pytest.approx(51, abs=0.5)
    assert power(n_power) >= 0.80 > power(n_power - 1)
    rng = np.random.default_rng(0)
    lo, hi = lk.chi2_band(1, runs=n_edge)
    sims = ratio * rng.chisquare(n_edge, size=200_000) / n_edge
    assert np.mean((sims < lo) | (sims > hi)) == pytest.approx(power(n_edge), abs=0.005)


def _tau_from_runs(per_run):
    k = per_run.shape[1]
    return float(np.clip(k * per_run.mean(axis=1).var(ddof=1) / per_run.var(ddof=1), 1.0, k))


def test_time_average_bands_and_no_verdict_flips(glue):
    """Issue 24 item 5: the table's time averages (50 runs x 350 steps) have their own, far narrower band;
    for the honest filter's white NIS about [1.970, 2.030] against one step's [1.48, 2.59]."""
    g = glue[CH]
    steps = int(g["ch8_t_steps"])
    assert steps == int(g["ch8_steps"] - g["ch8_start"]) == 350
    d = LAB_PRESETS["honest"]["dials"]
    world = lk.World(lk.sim.constant_velocity(dt=g["ch8_dt"], q=d["q_true"], r=d["r_true"]))
    belief = lk.Belief.from_model(world.model.with_noise(q=d["q_f"], r=d["r_f"]))
    res = lk.run_campaign(50, int(g["ch8_steps"]), 8, world, belief)
    start = int(g["ch8_start"])
    for stat, dof in (("nees", 4), ("nis", 2)):
        tau = g[f"ch8_t_{stat}_tau"]
        assert tau == pytest.approx(_tau_from_runs(getattr(res, stat)[:, start:]), rel=1e-9)
        lo, hi = lk.time_average_band(dof, 50, steps, tau)
        assert (g[f"ch8_t_{stat}_lo"], g[f"ch8_t_{stat}_hi"]) == pytest.approx((lo, hi), rel=1e-12)
        assert lo <= g[f"ch8_honest_{stat}"] <= hi
        assert g[f"ch8_camp_{stat}_lo"] < lo and hi < g[f"ch8_camp_{stat}_hi"]
    # white NIS: tau near 1, and the band near the tau = 1 band of the issue
    assert 1.0 <= g["ch8_t_nis_tau"] < 1.4
    assert lk.time_average_band(2, 50, 350) == pytest.approx((1.970, 2.030), abs=5e-4)
    assert (g["ch8_t_nis_lo"], g["ch8_t_nis_hi"]) == pytest.approx((1.970, 2.030), abs=5e-3)
    # correlated NEES: tau well above 1
    assert g["ch8_t_nees_tau"] > 3
    assert g["ch8_t_flips"] == 0 and g["ch8_t_flips_md"] == "every verdict in the table is the same against them"
