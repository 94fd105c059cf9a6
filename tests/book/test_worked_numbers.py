"""The numbers the book prints, read back from its executed notebooks, against the lesson's figures.

Each glued value was computed on the page by lessonkit (or scipy/numpy) at build time; here it is
compared with the number the source lesson publishes, to the precision the lesson quotes it.
"""
import math

import pytest

# (chapter, glue name, lesson figure, absolute tolerance: half a unit of the lesson's last digit)
LESSON = [
    # Chapter 0: the lie
    ("00-the-lie", "ch0_rmse", 0.50, 5e-3),
    ("00-the-lie", "ch0_corridor_a", 1.5, 5e-2),
    ("00-the-lie", "ch0_corridor_b", 0.15, 5e-3),
    ("00-the-lie", "ch0_mass_3sigma", 99.7, 5e-2),
    ("00-the-lie", "ch0_nse_a", 1.0, 5e-2),
    ("00-the-lie", "ch0_nse_b", 100.0, 5e-1),
    ("00-the-lie", "ch0_p1", 0.317, 5e-4),
    ("00-the-lie", "ch0_cutoff", 3.84, 5e-3),
    ("00-the-lie", "ch0_z95", 1.96, 5e-3),
    ("00-the-lie", "ch0_outside_factor", 3.3, 5e-2),          # times the corridor's half-width
    # Chapter 8's one-step mismatch, cited in Chapter 0: actual 1.25 (reports 0.5) vs honest 0.8
    ("00-the-lie", "ch0_fs_actual_over", 1.25, 5e-3),
    ("00-the-lie", "ch0_fs_reported_over", 0.5, 5e-2),
    ("00-the-lie", "ch0_fs_actual_honest", 0.8, 5e-2),
    # Chapter 1: error metrics, the five-step run
    ("01-error-metrics", "ch1_sum_x", 0.55, 5e-3),
    ("01-error-metrics", "ch1_mean_x", 0.11, 5e-3),
    ("01-error-metrics", "ch1_sum_y", 0.30, 5e-3),
    ("01-error-metrics", "ch1_mean_y", 0.06, 5e-3),
    ("01-error-metrics", "ch1_sum_pos", 0.85, 5e-3),
    ("01-error-metrics", "ch1_mean_pos", 0.17, 5e-3),
    ("01-error-metrics", "ch1_rmse_x", 0.332, 5e-4),
    ("01-error-metrics", "ch1_rmse_y", 0.245, 5e-4),
    ("01-error-metrics", "ch1_rmse_pos", 0.412, 5e-4),
    ("01-error-metrics", "ch1_terminal", 0.1, 5e-3),
    ("01-error-metrics", "ch1_max", 0.583, 5e-4),
    ("01-error-metrics", "ch1_ratio", 4.1, 5e-2),
    # Chapter 1: the ten-run aggregation and its box plot
    ("01-error-metrics", "ch1_runs_sum_good", 2.82, 5e-3),
    ("01-error-metrics", "ch1_runs_mean", 0.692, 5e-4),
    ("01-error-metrics", "ch1_runs_median", 0.315, 5e-4),
    ("01-error-metrics", "ch1_runs_max", 4.10, 5e-3),
    ("01-error-metrics", "ch1_runs_failures", 1, 0),
    ("01-error-metrics", "ch1_q1", 0.300, 5e-4),
    ("01-error-metrics", "ch1_q3", 0.3375, 5e-5),
    ("01-error-metrics", "ch1_iqr", 0.0375, 5e-5),
    ("01-error-metrics", "ch1_fence", 0.3938, 6e-5),
    ("01-error-metrics", "ch1_runs_mean_passing", 0.313, 5e-4),
    ("01-error-metrics", "ch1_runs_median_passing", 0.310, 5e-4),
    ("01-error-metrics", "ch1_ecdf_before_tail", 0.90, 5e-3),
    # Chapter 2: NEES
    ("02-nees", "ch2_lo1", 0.051, 5e-4),
    ("02-nees", "ch2_hi1", 7.38, 5e-3),
    ("02-nees", "ch2_lo50", 1.484, 5e-4),
    ("02-nees", "ch2_hi50", 2.591, 5e-4),
    ("02-nees", "ch2_inv_xx_diag", 11.111, 5e-4),
    ("02-nees", "ch2_inv_yy_diag", 25.0, 5e-4),
    ("02-nees", "ch2_nees_diag", 5.0, 5e-4),
    ("02-nees", "ch2_det", 0.0032, 5e-6),
    ("02-nees", "ch2_inv_xx", 12.5, 5e-4),
    ("02-nees", "ch2_inv_xy", -6.25, 5e-4),
    ("02-nees", "ch2_inv_yy", 28.125, 5e-4),
    ("02-nees", "ch2_pe1", 6.25, 5e-4),
    ("02-nees", "ch2_pe2", -13.125, 5e-4),
    ("02-nees", "ch2_nees_corr", 7.125, 5e-4),
    ("02-nees", "ch2_avg_over", 1, 0),
    ("02-nees", "ch2_avg_expected", 7.1, 5e-2),               # the lesson's 50-run average
    ("02-nees", "ch2_avg_single_passes", 1, 0),               # a single 7.1 passes [0.051, 7.38]
    ("02-nees", "ch2_q_gate_factor", 2.236, 5e-4),            # sqrt(5), when P and S scale together
    # Chapter 3: NIS
    ("03-nis", "ch3_det", 7.0, 5e-4),
    ("03-nis", "ch3_inv11", 0.2857, 5e-5),
    ("03-nis", "ch3_inv12", -0.1429, 5e-5),
    ("03-nis", "ch3_inv22", 0.5714, 5e-5),
    ("03-nis", "ch3_sn1", 0.4571, 5e-5),
    ("03-nis", "ch3_sn2", -0.6286, 5e-5),
    ("03-nis", "ch3_nis", 1.0514, 5e-5),
    ("03-nis", "ch3_lo1", 0.051, 5e-4),
    ("03-nis", "ch3_hi1", 7.378, 5e-4),
    ("03-nis", "ch3_gate2", 9.21, 5e-3),
    ("03-nis", "ch3_right_lo", 1.627, 5e-4),
    ("03-nis", "ch3_right_hi", 2.411, 5e-4),
    ("03-nis", "ch3_nis_true", 1.0, 5e-4),
    ("03-nis", "ch3_nis_f", 16.0, 5e-4),
    ("03-nis", "ch3_gate1", 6.63, 5e-3),
    ("03-nis", "ch3_nis_f_rejected", 1, 0),
    ("03-nis", "ch3_win_example_alarm", 1, 0),
    ("03-nis", "ch3_z95", 1.96, 5e-3),
    # Chapter 4: CRLB
    ("04-crlb", "ch4_info_1", 0.25, 5e-4),
    ("04-crlb", "ch4_info", 6.25, 5e-4),
    ("04-crlb", "ch4_crlb", 0.16, 5e-4),
    ("04-crlb", "ch4_crlb_sd", 0.4, 5e-3),
    ("04-crlb", "ch4_var_mean", 0.16, 5e-4),
    ("04-crlb", "ch4_eff_mean", 1.0, 5e-3),
    ("04-crlb", "ch4_var_lazy", 0.4, 5e-3),
    ("04-crlb", "ch4_eff_lazy", 0.4, 5e-3),
    ("04-crlb", "ch4_wasted", 60.0, 5e-1),
    ("04-crlb", "ch4_crlb_half_sigma", 0.04, 5e-4),
    ("04-crlb", "ch4_rx_indep", 0.5, 5e-3),
    ("04-crlb", "ch4_rx_var_indep", 2.0, 5e-3),
    ("04-crlb", "ch4_rx_sd_indep", 1.414, 5e-4),
    ("04-crlb", "ch4_rx_sd1", 2.0, 5e-3),
    ("04-crlb", "ch4_rx_sd_gain_indep", 29.0, 5e-1),
]


@pytest.mark.parametrize("chapter,name,expected,tol", LESSON, ids=[f"{c[:2]}:{n}" for c, n, _, _ in LESSON])
def test_glued_value_matches_lesson(glue, chapter, name, expected, tol):
    assert name in glue[chapter], f"{chapter} does not glue {name!r}"
    got = glue[chapter][name]
    assert isinstance(got, float), f"{name} glued as {got!r}, not a number"
    assert got == pytest.approx(expected, abs=tol), f"{chapter}:{name} = {got}, lesson says {expected}"


def test_ch0_ten_sigma_tail_probability(glue):
    """P(|Z| > 10) = 1.5e-23: compare in relative terms, it is far below any absolute tolerance."""
    assert glue["00-the-lie"]["ch0_p10"] == pytest.approx(1.5e-23, rel=0.05)


def test_ch2_campaign_is_overconfident_in_turns_and_within_reason_elsewhere(glue):
    g = glue["02-nees"]
    assert g["ch2_camp_turn_max"] > g["ch2_camp_hi"] * 10          # turns blow far past the band
    assert g["ch2_camp_turn_factor"] == pytest.approx(g["ch2_camp_turn_max"] / g["ch2_camp_n"])
    assert g["ch2_camp_leg_under"] == 1.0                            # straight legs: below the band
    # judged step by step: the three shares partition the judged steps, and both failures occur
    shares = g["ch2_camp_share_over"] + g["ch2_camp_share_under"] + g["ch2_camp_share_ok"]
    assert shares == pytest.approx(100.0)
    assert g["ch2_camp_share_over"] > 20 and g["ch2_camp_share_under"] > 20
    # NEES is correlated in time, which is why the whole-run average is not judged by a band
    assert g["ch2_camp_lag1"] > 0.3
    # the Monte Carlo check of chi-square(2): mean 2 within sampling error of 100k draws (sd 2/sqrt(N))
    assert abs(g["ch2_mc_mean"] - 2.0) < 5 * 2.0 / math.sqrt(g["ch2_mc_draws"])


def test_ch3_monitor_catches_fault_and_spiral_diverges(glue):
    g = glue["03-nis"]
    assert 0 < g["ch3_mon_latency"] < g["ch3_K"]                      # alarm within one window
    assert g["ch3_mon_after_mean"] > g["ch3_right_hi"]
    assert g["ch3_sp_first_reject"] >= g["ch3_sp_turn_start"]         # fine until the turn
    assert g["ch3_sp_err_B"] > 10 * g["ch3_sp_claim_B"]               # smug: error >> claim
    assert g["ch3_sp_err_A_max"] < g["ch3_sp_err_B"] / 10


def test_ch4_correlated_receivers_and_monte_carlo(glue):
    g = glue["04-crlb"]
    rho, info1 = g["ch4_rho"], g["ch4_rx_info1"]
    # two equal sensors with correlation rho: I = 2 / (sigma^2 (1 + rho))
    assert g["ch4_rx_corr"] == pytest.approx(2 * info1 / (1 + rho), rel=1e-12)
    assert rho == pytest.approx(0.8)
    # 200k data sets: the variance of a variance estimate has relative sd sqrt(2 / M)
    rel = 5 * math.sqrt(2 / g["ch4_mc_sets"])
    assert g["ch4_mc_var_mean"] == pytest.approx(0.16, rel=rel)
    assert g["ch4_mc_var_lazy"] == pytest.approx(0.40, rel=rel)
    # the lesson's "median is about 64 % efficient": exactly 2/pi asymptotically, a little more at n = 25
    assert g["ch4_median_eff_asym"] == pytest.approx(0.637, abs=5e-4)
    assert g["ch4_median_eff_asym"] < g["ch4_median_eff_exact"] < 0.66
    assert g["ch4_mc_eff_median"] == pytest.approx(g["ch4_median_eff_exact"], rel=rel)


def test_ch4_kalman_filter_attains_the_bound_and_ekf_does_not_beat_it(glue):
    g = glue["04-crlb"]
    assert g["ch4_kf_max_rel_diff"] < 1e-9
    assert g["ch4_ekf_ratio_late"] > 1.0
    assert 0 < g["ch4_ekf_eff_late"] < 1.0


# --------------------------------------------------------------------------------------------------
# Issue 10: the corrected statements and the added lesson content, chapters 0-4
# --------------------------------------------------------------------------------------------------
def test_ch0_coupling_and_check_yourself(glue):
    g = glue["00-the-lie"]
    # the overconfident gain costs accuracy: actual variance above the honest filter's, and above
    # what it reports (the ratio is its expected NEES, 2.5)
    assert g["ch0_fs_actual_over"] > g["ch0_fs_actual_honest"]
    assert g["ch0_fs_actual_over"] / g["ch0_fs_reported_over"] == pytest.approx(2.5)
    # B's corridor holds the drone P(|Z| < 0.3) of the time
    assert g["ch0_b_containment"] == pytest.approx(100 * (2 * 0.6179114222 - 1), abs=1e-6)
    assert g["ch0_cutoff"] == pytest.approx(g["ch0_z95"] ** 2)          # one-sided chi2(1) = z^2
    assert g["ch0_q_one_in"] == pytest.approx(22.0, abs=0.05)           # 1 / P(|Z| > 2)
    assert (g["ch0_q_sd_factor"], g["ch0_q_var_factor"]) == (2.0, 4.0)


def test_ch1_anatomies_and_time_outside(glue):
    g = glue["01-error-metrics"]
    for k in ("steady", "turns", "drift", "reconv"):
        assert g[f"ch1_an_{k}_rmse"] >= g[f"ch1_an_{k}_mae"] > 0        # RMSE >= MAE always
        assert 0 <= g[f"ch1_an_{k}_outside"] <= 100
    assert g["ch1_an_steady_outside"] < 5                                # steady stays inside
    assert g["ch1_an_drift_terminal"] == pytest.approx(g["ch1_an_drift_worst"])  # grows to the end
    # the reconverging run: terminal error inside the envelope, yet long outside it
    assert g["ch1_an_reconv_terminal"] < g["ch1_an_envelope"]
    assert g["ch1_an_reconv_term_inside"] == "inside"
    assert g["ch1_an_reconv_outside"] > 30
    assert g["ch1_an_reconv_term_ratio"] > 10
    assert g["ch1_worst_step"] == 3.0
    # dropping the failed run lowers the mean by 55 % (0.692 -> 0.313) and the median by 1.6 %
    assert g["ch1_runs_mean_shift"] == pytest.approx(100 * (0.692 - 0.94 / 3) / 0.692, abs=1e-6)
    assert g["ch1_runs_median_shift"] == pytest.approx(100 * 0.005 / 0.315, abs=1e-6)
    assert g["ch1_runs_n_pass"] == 9.0


def test_ch2_aggregate_check_from_a_campaign(glue):
    g = glue["02-nees"]
    # the campaign's average is within Monte Carlo error of its expectation c n (sd c n sqrt(2/(N n)))
    sd = g["ch2_avg_expected"] * math.sqrt(2 / (50 * 2))
    assert abs(g["ch2_avg_example"] - g["ch2_avg_expected"]) < 4 * sd
    assert g["ch2_avg_example"] > g["ch2_hi50"] and g["ch2_avg_verdict"] == "overconfident"
    assert g["ch2_avg_expected"] < g["ch2_hi1"]                          # a single 7.1 would pass
    assert g["ch2_q_verdict"] == "underconfident"


def test_ch2_bias_or_scale(glue):
    g = glue["02-nees"]
    # noncentral chi-square: mean n + lambda, variance 2 (n + 2 lambda); scale: c n and 2 n c^2
    assert g["ch2_b_ncx2_mean"] == pytest.approx(2 + g["ch2_b_lam"])
    assert g["ch2_b_var_bias"] == pytest.approx(2 * (2 + 2 * g["ch2_b_lam"]))
    assert g["ch2_b_expected_scale"] == g["ch2_b_expected_bias"]        # same mean by design
    # 40k draws each: means within 5 standard errors, variances within 10 %
    se = math.sqrt(g["ch2_b_var_scale"] / g["ch2_b_mc_draws"])
    assert abs(g["ch2_b_mc_mean_scale"] - g["ch2_b_expected_scale"]) < 5 * se
    assert abs(g["ch2_b_mc_mean_bias"] - g["ch2_b_expected_bias"]) < 5 * se
    assert g["ch2_b_mc_var_scale"] == pytest.approx(g["ch2_b_var_scale"], rel=0.1)
    assert g["ch2_b_mc_var_bias"] == pytest.approx(g["ch2_b_var_bias"], rel=0.1)
    # the split is exact, and Hotelling's test (from scratch) agrees with statsmodels' test_mvmean
    for k in ("scale", "bias"):
        assert g[f"ch2_b_{k}_split_err"] < 1e-10
        assert g[f"ch2_b_{k}_p"] == pytest.approx(g[f"ch2_b_{k}_p_statsmodels"], rel=1e-9)
        assert g[f"ch2_b_{k}_verdict"] == "overconfident"
    assert g["ch2_b_scale_found"] == "no bias" and g["ch2_b_bias_found"] == "bias"
    assert g["ch2_b_bias_bias"] > g["ch2_b_bias_spread"]                # the excess is all mean
    assert g["ch2_b_scale_spread"] > 10 * g["ch2_b_scale_bias"]         # the excess is all spread


def test_ch3_whiteness_tests(glue):
    g = glue["03-nis"]
    assert g["ch3_w_bound"] == pytest.approx(1.959963985 / math.sqrt(g["ch3_w_N"]))
    assert g["ch3_w_honest_verdict"] == "white" and g["ch3_w_both_verdict"] == "white"
    assert g["ch3_w_low_verdict"] == "not white" and g["ch3_w_high_verdict"] == "not white"
    assert g["ch3_w_low_r1"] > g["ch3_w_bound"]                          # too little Q: positive
    assert g["ch3_w_high_r1"] < -g["ch3_w_bound"]                        # too much Q: negative
    # scaling Q, R and P0 together leaves the innovations' whiteness alone and scales NIS
    assert g["ch3_w_both_acf_diff"] < 1e-12
    assert g["ch3_w_both_nis_ratio"] == pytest.approx(g["ch3_w_both_factor"], rel=1e-9)
    # lessonkit's Ljung-Box agrees with statsmodels' acorr_ljungbox, and the from-scratch code with both
    for k in ("honest", "low", "high", "both"):
        assert g[f"ch3_w_{k}_lb_diff"] < 1e-9
    assert g["ch3_lb_scratch_vs_lk"] < 1e-9 and g["ch3_lb_scratch_vs_sm"] < 1e-9
    assert g["ch3_w_chi2_crit"] == pytest.approx(18.307, abs=5e-4)


def test_ch3_bias_test_and_its_blind_spot(glue):
    g = glue["03-nis"]
    for ch in ("gnss_x", "gnss_y", "lidar_x"):
        assert g[f"ch3_b_{ch}_before_verdict"] == "no bias"
    assert g["ch3_b_gnss_x_after_verdict"] == "biased" and g["ch3_b_gnss_x_after_mean"] < 0
    assert g["ch3_b_lidar_x_after_verdict"] == "biased" and g["ch3_b_lidar_x_after_mean"] > 0
    assert g["ch3_b_gnss_y_after_verdict"] == "no bias"                   # the control channel
    assert g["ch3_b_w_lidar"] == pytest.approx(0.8) and g["ch3_b_pull"] == pytest.approx(0.4)
    assert g["ch3_b_alone_verdict"] == "no bias"                          # absorbed into the state


def test_ch3_monitor_window_tradeoff_and_worked_example(glue):
    g = glue["03-nis"]
    lat = [g[f"ch3_trade_{k}_latency"] for k in (20, 50, 100)]
    eps = [g[f"ch3_trade_{k}_episodes"] for k in (20, 50, 100)]
    his = [g[f"ch3_trade_{k}_hi"] for k in (20, 50, 100)]
    assert lat == sorted(lat) and lat[0] < lat[-1]                       # longer window: slower
    assert eps == sorted(eps, reverse=True) and eps[0] > eps[-1]         # ...and fewer episodes
    assert his == sorted(his, reverse=True)                              # ...and a narrower band
    for k in (20, 50, 100):                                              # about 5 % whatever K
        assert 2 < g[f"ch3_trade_{k}_false"] < 10
    assert g["ch3_win_example"] == pytest.approx(g["ch3_mon_after_mean"])
    assert g["ch3_bug_verdict"] == "underconfident" and g["ch3_right_verdict"] == "consistent"
    assert g["ch3_sp_into_turn"] == g["ch3_sp_first_reject"] - g["ch3_sp_turn_start"]
    assert 30 < g["ch3_nis_cdf_pct"] < 50                                # 1.05 is unremarkable


def test_ch4_curvature_race_and_trimmed_mean(glue):
    g = glue["04-crlb"]
    for n in (5, 25, 100):                                               # curvature -N / sigma^2
        assert g[f"ch4_curv_{n}"] == pytest.approx(g[f"ch4_curv_{n}_exact"], rel=1e-6)
        assert g[f"ch4_curv_{n}_exact"] == -n / 4.0
    # the 10 % trimmed mean: 0.943 for large Gaussian samples; trimming whole samples at N = 25
    # cuts 8 % from each end, so the finite-sample efficiency is a little higher, still below 1
    assert g["ch4_trim_eff_asym"] == pytest.approx(0.943, abs=5e-4)
    assert g["ch4_trim_eff_asym"] < g["ch4_mc_eff_trim"] < 1.0
    assert g["ch4_mc_eff_median"] < g["ch4_mc_eff_trim"]
    assert g["ch4_trim_cut"] == 2.0 and g["ch4_trim_cut_pct"] == 8.0
    assert g["ch4_race_eff_first10_100"] == pytest.approx(0.1, rel=0.05)  # 10 / N at N = 100
    assert g["ch4_race_eff_median_100"] == pytest.approx(2 / math.pi, rel=0.05)


def test_ch4_ekf_is_consistent_but_inefficient(glue):
    g = glue["04-crlb"]
    assert g["ch4_ekf_verdict_start"] == "overconfident"
    assert g["ch4_ekf_nees_start"] > g["ch4_ekf_band_hi"]
    assert g["ch4_ekf_late_inside"] > 50                                  # mostly inside late on
    assert g["ch4_ekf_band_lo"] < g["ch4_ekf_nees_late"] < g["ch4_ekf_band_hi"]
    assert g["ch4_ekf_late_over"] == pytest.approx(100 * (g["ch4_ekf_ratio_late"] - 1))
    assert g["ch4_ekf_late_over"] > 20                                   # outside the 10-20 % rule
    assert g["ch4_ekf_rule_verdict"].startswith("further from the floor")
    assert g["ch4_deployed_good_over"] == pytest.approx(100 * (math.sqrt(0.17 / 0.16) - 1))


def test_ch4_filterpy_filters_through_the_harness_race_the_same_floor(glue):
    g = glue["04-crlb"]
    assert g["ch4_fp_runs"] == 200
    assert g["ch4_fp_gap_sd"] < 3.0                       # the batched EKF and filterpy's EKF agree
    for key in ("ch4_fp_ekf_ratio_late", "ch4_fp_ukf_ratio_late"):
        assert 1.0 < g[key] < 1.6                          # above the floor, never through it
    words = g["ch4_fp_ukf_md"]
    close = abs(g["ch4_fp_ukf_ratio_late"] - g["ch4_fp_ekf_ratio_late"]) / g["ch4_fp_ekf_ratio_late"] < 0.05
    assert ("buy little" in words) == close
