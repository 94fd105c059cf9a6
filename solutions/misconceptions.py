"""Wrong-but-plausible solutions, one list per assignment, for end-to-end grading tests.

Each entry::

    name                 short identifier
    replaces             the function (contract name) whose solution this source replaces
    source               a complete ``def`` (uses ``np``, ``stats``, ``math`` and earlier functions)
    expected_lost_parts  exactly the parts that lose points (including later parts whose function
                         calls the replaced one, as in a real notebook)
    hint_substring       appears in the hint of every failed check of the parts that test the
                         replaced function (a cascaded part keeps its own hint)

See solutions/REFERENCE.md, "Misconceptions".
"""
from __future__ import annotations

MISCONCEPTIONS = {
    "ch01-error-metrics": [
        {"name": "terminal error reported as RMSE", "replaces": "rmse_combined",
         "source": "def rmse_combined(truth, est):\n"
                   "    err = np.asarray(truth, float) - np.asarray(est, float)\n"
                   "    return float(np.linalg.norm(err[-1]))\n",
         "expected_lost_parts": ["rmse_combined"], "hint_substring": "not the terminal error"},
        {"name": "combined RMSE as the mean of the per-axis RMSEs", "replaces": "rmse_combined",
         "source": "def rmse_combined(truth, est):\n"
                   "    err = np.asarray(truth, float) - np.asarray(est, float)\n"
                   "    return float(np.mean(np.sqrt(np.mean(err**2, axis=0))))\n",
         "expected_lost_parts": ["rmse_combined"], "hint_substring": "Pythagorean sum"},
        {"name": "RMSE averaged over axes instead of time", "replaces": "rmse_per_axis",
         "source": "def rmse_per_axis(truth, est):\n"
                   "    err = np.asarray(truth, float) - np.asarray(est, float)\n"
                   "    return [float(v) for v in np.sqrt(np.mean(err**2, axis=1))]\n",
         "expected_lost_parts": ["rmse_per_axis"], "hint_substring": "average over time"},
        {"name": "failed run dropped before aggregating", "replaces": "aggregate_runs",
         "source": "def aggregate_runs(run_values, fail_threshold):\n"
                   "    v = np.asarray(run_values, float)\n"
                   "    ok = v[v <= fail_threshold]\n"
                   "    return {'median': float(np.median(ok)), 'mean': float(np.mean(ok)),\n"
                   "            'max': float(np.max(ok)), 'failures': int(np.sum(v > fail_threshold))}\n",
         "expected_lost_parts": ["aggregate_runs"], "hint_substring": "ALL runs"},
        {"name": "raw angle difference, no wrapping", "replaces": "angle_error",
         "source": "def angle_error(truth, est):\n"
                   "    d = np.asarray(truth, float) - np.asarray(est, float)\n"
                   "    return float(d) if d.ndim == 0 else [float(x) for x in d]\n",
         "expected_lost_parts": ["angle_error"], "hint_substring": "wrapped"},
    ],
    "ch02-nees": [
        {"name": "explicit inverse", "replaces": "nees",
         "source": "def nees(e, P):\n"
                   "    e = np.asarray(e, float)\n"
                   "    return float(e @ np.linalg.inv(P) @ e)\n",
         "expected_lost_parts": ["nees"], "hint_substring": "explicit inverse"},
        {"name": "diagonal of P only", "replaces": "nees",
         "source": "def nees(e, P):\n"
                   "    e = np.asarray(e, float)\n"
                   "    return float(np.sum(e**2 / np.diag(P)))\n",
         "expected_lost_parts": ["nees"], "hint_substring": "correlation"},
        {"name": "whitening by standard deviations", "replaces": "whiten",
         "source": "def whiten(e, P):\n"
                   "    return [float(x) for x in np.asarray(e, float) / np.sqrt(np.diag(P))]\n",
         "expected_lost_parts": ["whiten"], "hint_substring": "Cholesky"},
        {"name": "band not divided by runs", "replaces": "nees_band",
         "source": "def nees_band(dof, runs, confidence=0.95):\n"
                   "    a = 1 - confidence\n"
                   "    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof)\n"
                   "    return float(lo), float(hi)\n",
         "expected_lost_parts": ["nees_band", "nees_verdict"], "hint_substring": "divide"},
        {"name": "single-run band for a campaign average", "replaces": "nees_verdict",
         "source": "def nees_verdict(average, dof, runs, confidence=0.95):\n"
                   "    lo, hi = nees_band(dof, 1, confidence)\n"
                   "    return 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'\n",
         "expected_lost_parts": ["nees_verdict"], "hint_substring": "N-run band"},
    ],
    "ch03-nis": [
        {"name": "state dimension as the NIS DOF", "replaces": "nis_band",
         "source": "def nis_band(H, window=1, confidence=0.95):\n"
                   "    n = np.asarray(H).shape[1]\n"
                   "    a = 1 - confidence\n"
                   "    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], window * n) / window\n"
                   "    return float(lo), float(hi)\n",
         "expected_lost_parts": ["nis_band"], "hint_substring": "measurement dimension"},
        {"name": "gate on the Mahalanobis distance (square root)", "replaces": "gate_accepts",
         "source": "def gate_accepts(nu, S, probability=0.99):\n"
                   "    nu = np.asarray(nu, float)\n"
                   "    d = np.sqrt(nu @ np.linalg.solve(S, nu))\n"
                   "    return bool(d <= stats.chi2.ppf(probability, len(nu)))\n",
         "expected_lost_parts": ["gate_accepts"], "hint_substring": "not its square root"},
        {"name": "explicit inverse", "replaces": "nis",
         "source": "def nis(nu, S):\n"
                   "    nu = np.asarray(nu, float)\n"
                   "    return float(nu @ np.linalg.inv(S) @ nu)\n",
         "expected_lost_parts": ["nis"], "hint_substring": "explicit inverse"},
        {"name": "single-step band for the window average", "replaces": "first_alarm",
         "source": "def first_alarm(nis_values, m, window, confidence=0.95):\n"
                   "    x = np.asarray(nis_values, float)\n"
                   "    a = 1 - confidence\n"
                   "    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], m)\n"
                   "    for t in range(window - 1, len(x)):\n"
                   "        w = x[t - window + 1:t + 1].mean()\n"
                   "        if w < lo or w > hi:\n"
                   "            return t\n"
                   "    return -1\n",
         "expected_lost_parts": ["first_alarm"], "hint_substring": "chi2.ppf(q, window m) / window"},
    ],
    "ch04-crlb": [
        {"name": "information adds even for correlated receivers", "replaces": "fused_variance",
         "source": "def fused_variance(noise_cov):\n"
                   "    return float(1.0 / np.sum(1.0 / np.diag(noise_cov)))\n",
         "expected_lost_parts": ["fused_correlated"], "hint_substring": "only for independent noise"},
        {"name": "CRLB as a standard deviation", "replaces": "crlb_gaussian_mean",
         "source": "def crlb_gaussian_mean(n, sigma):\n"
                   "    return float(sigma / math.sqrt(n))\n",
         "expected_lost_parts": ["crlb_gaussian_mean"], "hint_substring": "not a standard deviation"},
        {"name": "efficiency upside down", "replaces": "efficiency",
         "source": "def efficiency(crlb, variance):\n"
                   "    return float(variance / crlb)\n",
         "expected_lost_parts": ["efficiency"], "hint_substring": "not the inverse ratio"},
    ],
    "ch05-campaigns": [
        {"name": "runs scale linearly with CI shrink", "replaces": "runs_for_ci_shrink",
         "source": "def runs_for_ci_shrink(runs, factor):\n"
                   "    return int(math.ceil(runs * factor))\n",
         "expected_lost_parts": ["runs_for_ci_shrink"], "hint_substring": "not f times"},
        {"name": "forgot the factor 2 of the covariance term", "replaces": "paired_difference_variance",
         "source": "def paired_difference_variance(var_a, var_b, rho):\n"
                   "    return var_a + var_b, var_a + var_b - rho * math.sqrt(var_a * var_b)\n",
         "expected_lost_parts": ["paired_difference_variance"], "hint_substring": "factor 2"},
        {"name": "RMSE CI from the square root of the half-width", "replaces": "mse_rmse_ci",
         "source": "def mse_rmse_ci(mse, s, runs, confidence=0.95):\n"
                   "    z = stats.norm.ppf(1 - (1 - confidence) / 2)\n"
                   "    half = z * s / math.sqrt(runs)\n"
                   "    r = math.sqrt(mse)\n"
                   "    return (mse - half, mse + half), (r - math.sqrt(half), r + math.sqrt(half))\n",
         "expected_lost_parts": ["mse_rmse_ci"], "hint_substring": "square root of the MSE CI"},
    ],
    "ch06-trajectories": [
        {"name": "no determinant fix in Umeyama", "replaces": "umeyama_2d",
         "source": "def umeyama_2d(gt, est):\n"
                   "    g, e = np.asarray(gt, float), np.asarray(est, float)\n"
                   "    mg, me = g.mean(0), e.mean(0)\n"
                   "    U, _, Vt = np.linalg.svd((g - mg).T @ (e - me) / len(g))\n"
                   "    R = U @ Vt\n"
                   "    return R.tolist(), (mg - R @ me).tolist()\n",
         "expected_lost_parts": ["umeyama_2d"], "hint_substring": "never a reflection"},
        {"name": "RPE on absolute positions", "replaces": "rpe",
         "source": "def rpe(gt, est, delta=1):\n"
                   "    d = np.asarray(est, float)[delta:] - np.asarray(gt, float)[delta:]\n"
                   "    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))\n",
         "expected_lost_parts": ["rpe"], "hint_substring": "motion increments"},
        {"name": "drift over start-to-end distance", "replaces": "drift_rate",
         "source": "def drift_rate(gt, est):\n"
                   "    g, e = np.asarray(gt, float), np.asarray(est, float)\n"
                   "    return float(100 * np.linalg.norm(e[-1] - g[-1]) / np.linalg.norm(g[-1] - g[0]))\n",
         "expected_lost_parts": ["drift_rate"], "hint_substring": "path"},
    ],
    "ch07-trials": [
        {"name": "Wald interval instead of Wilson", "replaces": "wilson",
         "source": "def wilson(k, n, confidence=0.95):\n"
                   "    p = k / n\n"
                   "    z = stats.norm.ppf(1 - (1 - confidence) / 2)\n"
                   "    h = z * math.sqrt(p * (1 - p) / n)\n"
                   "    return p - h, p + h\n",
         "expected_lost_parts": ["wilson"], "hint_substring": "Wald"},
        {"name": "statsmodels instead of the formula", "replaces": "wilson",
         "source": "def wilson(k, n, confidence=0.95):\n"
                   "    from statsmodels.stats.proportion import proportion_confint\n"
                   "    return proportion_confint(k, n, alpha=1 - confidence, method='wilson')\n",
         "expected_lost_parts": ["wilson"], "hint_substring": "formula"},
        {"name": "SPL averaged over successes only", "replaces": "spl",
         "source": "def spl(episodes):\n"
                   "    terms = [short / max(short, act) for s, short, act in episodes if s]\n"
                   "    return sum(terms) / len(terms) if terms else 0.0\n",
         "expected_lost_parts": ["spl"], "hint_substring": "ALL episodes"},
        {"name": "one-sided z in the sample size", "replaces": "trials_per_arm",
         "source": "def trials_per_arm(p1, p2, alpha=0.05, power=0.8):\n"
                   "    za, zb = stats.norm.ppf(1 - alpha), stats.norm.ppf(power)\n"
                   "    pbar = (p1 + p2) / 2\n"
                   "    root = za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))\n"
                   "    return int(math.ceil(root**2 / (p1 - p2)**2))\n",
         "expected_lost_parts": ["trials_per_arm"], "hint_substring": "Two-sided"},
    ],
    "ch08-lab": [
        {"name": "actual variance computed with the assumed R", "replaces": "fusion_step_1d",
         "source": "def fusion_step_1d(prior, r_assumed, r_true):\n"
                   "    K = prior / (prior + r_assumed)\n"
                   "    reported = (1 - K) * prior\n"
                   "    actual = (1 - K)**2 * prior + K**2 * r_assumed\n"
                   "    return {'K': K, 'reported': reported, 'actual': actual, 'ratio': actual / reported}\n",
         "expected_lost_parts": ["mismatched_step", "campaign_detects"], "hint_substring": "true R"},
        {"name": "every low NEES called underconfident", "replaces": "lab_regime",
         "source": "def lab_regime(average_nees, dof, runs, rmse, honest_rmse, confidence=0.95, rmse_tolerance=0.05):\n"
                   "    a = 1 - confidence\n"
                   "    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs\n"
                   "    return 'overconfident' if average_nees > hi else 'underconfident' if average_nees < lo else 'honest'\n",
         "expected_lost_parts": ["lab_regime"], "hint_substring": "compensating"},
        {"name": "single-step band for a campaign", "replaces": "campaign_detects",
         "source": "def campaign_detects(prior, r_assumed, r_true, runs, confidence=0.95):\n"
                   "    ratio = fusion_step_1d(prior, r_assumed, r_true)['ratio']\n"
                   "    a = 1 - confidence\n"
                   "    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], 1)\n"
                   "    return bool(ratio < lo or ratio > hi)\n",
         "expected_lost_parts": ["campaign_detects"], "hint_substring": "runs-averaged"},
    ],
    "ch09-drills": [
        {"name": "variance factor upside down", "replaces": "diagnose_average_nees",
         "source": "def diagnose_average_nees(average, dof, runs, confidence=0.95):\n"
                   "    a = 1 - confidence\n"
                   "    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof) / runs\n"
                   "    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'\n"
                   "    f = average / dof\n"
                   "    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': math.sqrt(f)}\n",
         "expected_lost_parts": ["drill_factors"], "hint_substring": "not average / dof"},
        {"name": "band not divided by runs", "replaces": "diagnose_average_nees",
         "source": "def diagnose_average_nees(average, dof, runs, confidence=0.95):\n"
                   "    a = 1 - confidence\n"
                   "    lo, hi = stats.chi2.ppf([a / 2, 1 - a / 2], runs * dof)\n"
                   "    v = 'overconfident' if average > hi else 'underconfident' if average < lo else 'consistent'\n"
                   "    f = dof / average\n"
                   "    return {'verdict': v, 'band': (lo, hi), 'variance_factor': f, 'gate_width_factor': math.sqrt(f)}\n",
         "expected_lost_parts": ["drill_verdict", "drill_band"], "hint_substring": "divided by"},
        {"name": "Wald intervals for the claim check", "replaces": "wilson_overlap",
         "source": "def wilson_overlap(k1, n1, k2, n2, confidence=0.95):\n"
                   "    z = stats.norm.ppf(1 - (1 - confidence) / 2)\n"
                   "    def iv(k, n):\n"
                   "        p = k / n\n"
                   "        h = z * math.sqrt(p * (1 - p) / n)\n"
                   "        return p - h, p + h\n"
                   "    (a, b), (c, d) = iv(k1, n1), iv(k2, n2)\n"
                   "    return bool(a <= d and c <= b)\n",
         "expected_lost_parts": ["wilson_overlap"], "hint_substring": "not Wald"},
    ],
    "ch10-mission-margin": [
        {"name": "two-sided z for a one-sided spec", "replaces": "breakeven_drift",
         "source": "def breakeven_drift(length, sd, radius, target=0.95):\n"
                   "    z = stats.norm.ppf(1 - (1 - target) / 2)\n"
                   "    return float((radius - z * sd) / length)\n",
         "expected_lost_parts": ["breakeven_drift", "drift_headroom"], "hint_substring": "one-sided"},
        {"name": "drift in percent instead of a fraction", "replaces": "mission_pass_probability",
         "source": "def mission_pass_probability(drift_fraction, length, sd, radius):\n"
                   "    return float(stats.norm.cdf((radius - drift_fraction / 100 * length) / sd))\n",
         "expected_lost_parts": ["mission_pass_probability"], "hint_substring": "as a fraction"},
    ],
}
