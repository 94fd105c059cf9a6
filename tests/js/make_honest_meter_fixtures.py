"""Write tests/js/honest_meter_fixtures.json: what tests/js/honest_meter.test.mjs compares the widget's JS with.

lessonkit.trials gives the Wilson intervals (checked there against statsmodels, and here too), scipy the
binomial probabilities behind paper mode's expected number of discarded batches. Regenerate with
``python tests/js/make_honest_meter_fixtures.py``; tests/widgets/test_honest_meter.py fails when the
committed JSON is stale.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from scipy import stats
from statsmodels.stats.proportion import proportion_confint

from lessonkit.trials import binomial_range, wilson_interval
from lessonkit.widgets.honest_meter import BATCH, PUBLISH_AT

HERE = Path(__file__).resolve().parent
FIXTURE = HERE / "honest_meter_fixtures.json"
COUNTS = [(0, 1), (1, 1), (0, 20), (17, 20), (20, 20), (15, 20), (150, 200), (170, 200), (3, 7), (1, 1000), (999, 1000)]
PAIRS = [((17, 20), (150, 200)), ((17, 20), (14, 20)), ((170, 200), (150, 200)), ((85, 100), (75, 100)),
         ((20, 20), (10, 20)), ((300, 400), (340, 400)), ((0, 5), (5, 5))]


def build():
    wilson = []
    for k, n in COUNTS:
        lo, hi = wilson_interval(k, n)
        slo, shi = proportion_confint(k, n, alpha=0.05, method="wilson")
        wilson.append({"k": k, "n": n, "interval": [lo, hi], "statsmodels": [float(slo), float(shi)]})
    pairs = []
    for (ka, na), (kb, nb) in PAIRS:
        a, b = wilson_interval(ka, na), wilson_interval(kb, nb)
        pairs.append({"a": [ka, na], "b": [kb, nb], "separated": bool(a[0] > b[1] or b[0] > a[1])})
    need = math.ceil(PUBLISH_AT * BATCH - 1e-9)
    paper = []
    for p in (0.6, 0.75, 0.85):
        q = float(stats.binom.sf(need - 1, BATCH, p))   # one batch reaches 90 %
        paper.append({"p": p, "p_publish": q, "mean_discarded": (1 - q) / q, "sd_discarded": math.sqrt(1 - q) / q})
    pmf = [{"k": k, "n": BATCH, "p": p, "pmf": float(stats.binom.pmf(k, BATCH, p))} for p in (0.3, 0.75) for k in (0, 5, 15, 18, 20)]
    return {"wilson": wilson, "pairs": pairs, "paper": paper, "need": need, "pmf": pmf,
            "binomial_range_75_20": list(binomial_range(0.75, 20))}


def main():
    FIXTURE.write_text(json.dumps(build(), indent=1) + "\n")
    print(f"wrote {FIXTURE}")


if __name__ == "__main__":
    main()
