// Node tests of the honest_meter widget's numerics against lessonkit.trials / statsmodels / scipy
// (tests/js/make_honest_meter_fixtures.py): Wilson intervals, the separation verdict, the binomial
// probabilities, paper mode's discarded batches (a geometric count), and determinism under the seed.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as hm from "../../lessonkit/widgets/static/honest_meter.js";

const fx = JSON.parse(readFileSync(new URL("./honest_meter_fixtures.json", import.meta.url), "utf8"));
function close(a, b, tol, what) {
  assert.ok(Math.abs(a - b) <= tol, `${what}: got ${a}, expected ${b}`);
}

test("Wilson intervals equal lessonkit.trials.wilson_interval (and statsmodels), exact 0 / 1 at the ends", () => {
  for (const { k, n, interval, statsmodels } of fx.wilson) {
    const got = hm.wilson(k, n);
    close(got[0], interval[0], 1e-12, `lo ${k}/${n}`);
    close(got[1], interval[1], 1e-12, `hi ${k}/${n}`);
    close(got[0], statsmodels[0], 1e-9, `statsmodels lo ${k}/${n}`);
    close(got[1], statsmodels[1], 1e-9, `statsmodels hi ${k}/${n}`);
    if (k === 0) assert.equal(got[0], 0);
    if (k === n) assert.equal(got[1], 1);
  }
  assert.deepEqual(hm.wilson(0, 0), [0, 1]); // no trials: no information
});

test("the verdict lamp lights exactly when lessonkit's intervals separate", () => {
  for (const { a, b, separated } of fx.pairs) {
    assert.equal(hm.separated(hm.wilson(...a), hm.wilson(...b)), separated, `${a} vs ${b}`);
    assert.equal(hm.separated(hm.wilson(...b), hm.wilson(...a)), separated, "symmetric");
  }
  assert.ok(fx.pairs.some((p) => p.separated) && fx.pairs.some((p) => !p.separated));
});

test("binomial pmf equals scipy.stats.binom.pmf", () => {
  for (const { k, n, p, pmf } of fx.pmf) close(hm.binomPmf(k, n, p), pmf, 1e-12 + 1e-10 * pmf, `pmf ${k}/${n} p=${p}`);
});

test("paper mode: the published batch reaches 90%, the discarded count is geometric with scipy's rate", () => {
  assert.equal(Math.ceil(hm.PUBLISH_AT * hm.BATCH - 1e-9), fx.need);
  for (const { p, mean_discarded, sd_discarded } of fx.paper) {
    const rounds = 3000;
    let total = 0;
    for (let r = 1; r <= rounds; r++) {
      const res = hm.paperMode(3, r, p);
      assert.equal(res.gaveUp, false);
      assert.ok(res.published >= fx.need);
      assert.ok(
        res.counts.slice(0, -1).every((k) => k < fx.need),
        "every discarded batch missed 90%",
      );
      assert.equal(res.discarded, res.counts.length - 1);
      total += res.discarded;
    }
    const se = sd_discarded / Math.sqrt(rounds);
    close(total / rounds, mean_discarded, 4 * se, `mean discarded at p=${p}`);
  }
  // a weak robot never gets there: paper mode gives up after MAX_BATCHES
  const weak = hm.paperMode(3, 1, 0.2);
  assert.ok(weak.gaveUp && weak.published === null && weak.discarded === hm.MAX_BATCHES);
});

test("trials are a function of the seed: the same counts every time, monotone in the true rate", () => {
  const d = hm.trialDraws(3, 0),
    again = hm.trialDraws(3, 0);
  assert.deepEqual(Array.from(d), Array.from(again));
  assert.notDeepEqual(Array.from(hm.trialDraws(3, 1).slice(0, 20)), Array.from(d.slice(0, 20)));
  let prev = -1;
  for (const p of [0.1, 0.3, 0.5, 0.75, 0.9]) {
    const k = hm.successes(d, p, 200);
    assert.ok(k >= prev);
    prev = k;
  }
  // over many seeds, 20 trials at p = 0.75 spread like Binomial(20, 0.75): central 95% inside lessonkit's range
  const [lo, hi] = fx.binomial_range_75_20;
  let inside = 0,
    sum = 0;
  const seeds = 4000;
  for (let s = 0; s < seeds; s++) {
    const k = hm.successes(hm.trialDraws(s, 0, 20), 0.75, 20);
    sum += k;
    if (k >= lo && k <= hi) inside++;
  }
  close(sum / seeds, 15, 4 * Math.sqrt((20 * 0.75 * 0.25) / seeds), "mean successes");
  assert.ok(inside / seeds >= 0.94, `inside [${lo}, ${hi}]: ${inside / seeds}`);
});

test("a mystery robot's hidden rate is a seeded draw in [0.50, 0.95], to the percent", () => {
  const rates = Array.from({ length: 200 }, (_, r) => hm.mysteryRate(3, r + 1));
  assert.deepEqual(
    rates,
    Array.from({ length: 200 }, (_, r) => hm.mysteryRate(3, r + 1)),
  );
  assert.ok(rates.every((p) => p >= 0.5 && p <= 0.95 && Math.abs(100 * p - Math.round(100 * p)) < 1e-9));
  assert.ok(new Set(rates).size > 30 && Math.min(...rates) < 0.55 && Math.max(...rates) > 0.9);
});
