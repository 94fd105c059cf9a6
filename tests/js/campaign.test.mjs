// Node tests of the campaign widget's numerics against lessonkit (tests/js/make_campaign_fixtures.py):
// the same standard-normal draws go through the widget's JS world + fixed-gain filter and through
// numpy + lessonkit.campaign.batch_filter; the band, overlay, CIs and paired comparison must agree.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as cw from "../../lessonkit/widgets/static/campaign.js";

const fx = JSON.parse(readFileSync(new URL("./campaign_fixtures.json", import.meta.url), "utf8"));
const toNoise = (list) =>
  list.map((n) => ({ u: Float64Array.from(n.u), w: Float64Array.from(n.w), v: Float64Array.from(n.v) }));
const noise1 = toNoise(fx.noise1),
  noise2 = toNoise(fx.noise2);

function close(a, b, tol, what) {
  assert.ok(Math.abs(a - b) <= tol * (1 + Math.abs(b)), `${what}: got ${a}, expected ${b}`);
}
function closeAll(a, b, tol, what) {
  assert.equal(a.length, b.length, `${what}: length`);
  a.forEach((v, i) => {
    close(v, b[i], tol, `${what}[${i}]`);
  });
}

test("the JS scenario is the fixture's (the one lessonkit/widgets/campaign.py declares)", () => {
  assert.deepEqual(cw.SCENARIO, fx.scenario);
});

for (const cs of fx.cases) {
  test(`mismatch ${cs.mismatch}: errors, covariances, band, overlay and CIs match lessonkit`, () => {
    const c = cw.campaignCompute(noise1, noise2, { mismatch: cs.mismatch, step: fx.step }, cw.SCENARIO, {});
    for (let i = 0; i < fx.runs; i++) closeAll(Array.from(c.errA[i]), cs.errors[i].flat(), 1e-9, `errors run ${i}`);
    for (let k = 0; k < cw.SCENARIO.steps; k++)
      closeAll(c.Ppos[k].flat(), cs.predicted[k].flat(), 1e-10, `P step ${k}`);
    closeAll(Array.from(c.mseA), cs.mse_a, 1e-9, "MSE A");
    closeAll(Array.from(c.mseB), cs.mse_b, 1e-9, "MSE B (paired)");
    closeAll(Array.from(c.mseB2), cs.mse_b2, 1e-9, "MSE B (independent)");
    closeAll(Array.from(c.band.bands[0]), cs.band.lo, 1e-9, "5th percentile");
    closeAll(Array.from(c.band.bands[1]), cs.band.median, 1e-9, "median");
    closeAll(Array.from(c.band.bands[2]), cs.band.hi, 1e-9, "95th percentile");
    closeAll(Array.from(c.band.rmse), cs.band.rmse, 1e-9, "RMSE per step");
    closeAll(c.ov.emp.flat(), cs.empirical.flat(), 1e-9, "empirical covariance");
    closeAll(c.ov.ratio, cs.ratio, 1e-9, "variance ratio");
    closeAll(c.ov.band, cs.ratio_band, 1e-8, "ratio band");
    close(c.ci.mse, cs.mse_ci.mse, 1e-9, "MSE");
    close(c.ci.rmse, cs.mse_ci.rmse, 1e-9, "RMSE");
    closeAll(c.ci.mse_ci, cs.mse_ci.mse_ci, 1e-9, "MSE CI");
    closeAll(c.ci.rmse_ci, cs.mse_ci.rmse_ci, 1e-9, "RMSE CI");
    const five = c.ciRuns.find((r) => r[0] === 5);
    closeAll(five.slice(2), cs.ci_first_5, 1e-9, "RMSE CI of the first 5 runs");
    closeAll(c.pairedCI, cs.paired_ci, 1e-9, "paired CI");
    closeAll(c.unpairedCI, cs.unpaired_ci, 1e-9, "unpaired CI");
    close(c.paired.rho, cs.rho, 1e-9, "rho");
    close(c.paired.variance_reduction, cs.variance_reduction, 1e-8, "variance reduction");
  });
}

test("the linear split (initial-error part + sqrt(mismatch) x noise part) equals simulating the world directly", () => {
  const sc = cw.SCENARIO,
    gA = cw.gainSequence(sc);
  for (const m of [0.1, 1, 3.7]) {
    const c = cw.campaignCompute(noise1, noise2, { mismatch: m, step: 5 }, sc, {});
    for (let i = 0; i < 3; i++) {
      const direct = cw.runFilter(cw.runWorld(noise1[i], sc, m), gA, sc.dt, sc.steps);
      closeAll(Array.from(c.errA[i]), Array.from(direct.err), 1e-10, `run ${i} at ${m}`);
      close(c.mseA[i], direct.mse, 1e-10, `MSE run ${i} at ${m}`);
    }
  }
});

test("appending runs leaves the earlier runs unchanged (run i has its own seed stream)", () => {
  const a = cw.runNoise(5, 3, 40),
    b = cw.runNoise(5, 3, 40),
    c = cw.runNoise(5, 4, 40),
    d = cw.runNoise(6, 3, 40);
  assert.deepEqual(Array.from(a.w), Array.from(b.w));
  assert.notDeepEqual(Array.from(a.w), Array.from(c.w));
  assert.notDeepEqual(Array.from(a.w), Array.from(d.w));
  const sc = cw.SCENARIO,
    cache = {},
    list1 = [],
    list2 = [];
  for (let i = 0; i < 30; i++) {
    list1.push(cw.runNoise(5, i, sc.steps));
    list2.push(cw.runNoise(5, i + 1000003, sc.steps));
  }
  const small = cw.campaignCompute(list1.slice(0, 20), list2.slice(0, 20), { mismatch: 1, step: 30 }, sc, cache);
  const big = cw.campaignCompute(list1, list2, { mismatch: 1, step: 30 }, sc, cache);
  assert.deepEqual(Array.from(big.mseA.subarray(0, 20)), Array.from(small.mseA));
});

test("the widget's default campaign tells the lesson's story", () => {
  const sc = cw.SCENARIO,
    at = (M, mismatch) => {
      const l1 = [],
        l2 = [];
      for (let i = 0; i < M; i++) {
        l1.push(cw.runNoise(5, i, sc.steps));
        l2.push(cw.runNoise(5, i + 1000003, sc.steps));
      }
      return cw.campaignCompute(l1, l2, { mismatch, step: 30 }, sc, {});
    };
  // the ratio tracks the mismatch (steady state: empirical = mismatch x predicted); honest is consistent
  const ratios = [0.25, 1, 4].map((m) => at(200, m).ov.meanRatio);
  assert.ok(ratios[0] < ratios[1] && ratios[1] < ratios[2], `${ratios}`);
  assert.ok(Math.abs(ratios[2] / ratios[1] - 4) < 0.5, `ratio at x4 / ratio at x1 = ${ratios[2] / ratios[1]}`);
  assert.equal(at(200, 1).ov.verdict, "consistent");
  assert.equal(at(200, 4).ov.verdict, "overconfident");
  assert.equal(at(200, 0.25).ov.verdict, "underconfident");
  // paired seeds: a much narrower CI for the comparison, which excludes zero where independent ones do not
  const c = at(50, 1),
    w = (ci) => ci[1] - ci[0];
  assert.ok(w(c.pairedCI) < w(c.unpairedCI) / 2, `${c.pairedCI} vs ${c.unpairedCI}`);
  assert.ok(c.pairedCI[0] > 0, "paired: B (2x q) is worse");
  // the RMSE CI narrows like 1/sqrt(M): 4x the runs, about half the width
  const w50 = w(at(50, 1).ci.rmse_ci),
    w200 = w(at(200, 1).ci.rmse_ci);
  assert.ok(w200 / w50 > 0.35 && w200 / w50 < 0.7, `width ratio ${w200 / w50}`);
});

test("a cache prepared for all runs gives the same campaign as computing runs on demand", () => {
  const sc = cw.SCENARIO,
    cache = cw.campaignPrepare(noise1, noise2, sc, {});
  for (const m of [0.5, 2]) {
    const a = cw.campaignCompute(noise1.slice(0, 7), noise2.slice(0, 7), { mismatch: m, step: 10 }, sc, cache);
    const b = cw.campaignCompute(noise1.slice(0, 7), noise2.slice(0, 7), { mismatch: m, step: 10 }, sc, {});
    assert.deepEqual(Array.from(a.mseA), Array.from(b.mseA));
    assert.deepEqual(a.pairedCI, b.pairedCI);
    assert.deepEqual(a.ov.ratio, b.ov.ratio);
  }
});
