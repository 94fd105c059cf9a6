"""lessonkit: the numerical core of *Evaluating State Estimators*.

Every public function is importable from the package root (``from lessonkit import nees``). Submodules
are imported lazily on first use, so ``import lessonkit`` stays cheap for the widgets and the grader.

Chapters: metrics (1), consistency (2-3), information (4), campaign (5), trajectory (6), trials (7),
margins (8, 10); sim holds the models and truth generators; plots the book's figures.
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

_API = {
    "metrics": [
        "error_signal", "rmse_per_axis", "rmse", "error_over_time", "terminal_error", "mae",
        "time_outside_envelope", "wrap_angle",
        "aggregate_runs", "five_number_summary", "ecdf",
    ],
    "consistency": [
        "nees", "nis", "chi2_band", "bounds_sheet", "validation_gate", "consistency_verdict",
        "NISMonitor", "innovation_autocorrelation", "innovation_mean_test",
    ],
    "information": ["crlb_gaussian_mean", "efficiency", "fused_information",
                    "fisher_information_gaussian_mean", "posterior_crlb", "ekf_vs_pcrlb"],
    "campaign": [
        "run_campaign", "rmse_band", "empirical_covariance", "mse_confidence_interval",
        "runs_for_ci_width", "paired_difference", "paired_variance", "variance_ratio",
        "CampaignResult",
    ],
    "trajectory": ["umeyama", "ate", "rpe", "drift_rate", "read_tum", "write_tum", "ate_details",
                   "rpe_details", "path_length"],
    "trials": [
        "wilson_interval", "wald_interval", "binomial_range", "spl", "poisson_rate_interval",
        "winners_curse", "two_proportion_sample_size", "wilson_center_halfwidth",
    ],
    "margins": ["fusion_step_1d", "mission_pass_probability", "breakeven_drift"],
}
_WHERE = {name: mod for mod, names in _API.items() for name in names}
_SUBMODULES = set(_API) | {"sim", "plots", "palette", "widgets"}

__all__ = sorted(_WHERE) + sorted(_SUBMODULES)


def __getattr__(name):
    if name in _WHERE:
        value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module 'lessonkit' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
