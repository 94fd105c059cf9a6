"""Write tests/js/crlb_race_fixtures.json: what tests/js/crlb_race.test.mjs compares the widget's JS with.

numpy gives the three estimators and their variances on a fixed matrix of draws; scipy the Gaussian
log-likelihood; lessonkit.information the Fisher information, the CRLB and the median's exact variance.
Regenerate with ``python tests/js/make_crlb_race_fixtures.py``; tests/widgets/test_crlb_race.py fails
when the committed JSON is stale.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy import stats

from lessonkit.information import crlb_gaussian_mean, efficiency, fisher_information_gaussian_mean, median_variance_gaussian
from lessonkit.widgets.crlb_race import TRUE_VALUE

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "crlb_race_fixtures.json"
N_VALUES = (1, 2, 3, 9, 10, 11, 24, 25, 40)
MEDIAN_N = (25, 51, 101, 199)   # odd N: lessonkit's exact median variance is a 1-D quadrature there


def build():
    rng = np.random.default_rng(8)
    draws = rng.standard_normal((60, max(N_VALUES)))
    est = {}
    for n in N_VALUES:
        m, f10, med = draws[:, :n].mean(1), draws[:, : min(n, 10)].mean(1), np.median(draws[:, :n], axis=1)
        est[str(n)] = {"mean": m.tolist(), "first10": f10.tolist(), "median": med.tolist(),
                       "var": {"mean": float(m.var()), "first10": float(f10.var()), "median": float(med.var())}}
    z = (TRUE_VALUE + 2.0 * rng.standard_normal(25)).tolist()
    loglik = [{"a": a, "sigma": s, "n": n, "value": float(stats.norm.logpdf(z[:n], a, s).sum())}
              for a in (1.0, 3.0, 4.2) for s in (0.5, 2.0) for n in (1, 25)]
    bounds = [{"n": n, "sigma": s, "crlb": crlb_gaussian_mean(n, s), "information": fisher_information_gaussian_mean(n, s)}
              for n in (1, 10, 25, 200) for s in (0.5, 2.0, 4.0)]
    median_eff = {str(n): efficiency(crlb_gaussian_mean(n, 1.0), median_variance_gaussian(n, 1.0)) for n in MEDIAN_N}
    return {"draws": draws.tolist(), "n_values": list(N_VALUES), "estimates": est, "z": z, "loglik": loglik,
            "bounds": bounds, "median_efficiency": median_eff, "asymptote": 2 / np.pi}


def main():
    FIXTURE.write_text(json.dumps(build(), separators=(",", ":")) + "\n")
    print(f"wrote {FIXTURE}")


if __name__ == "__main__":
    main()
