// Node tests of the distribution widget's numerics against lessonkit.metrics (five_number_summary,
// ecdf) and the Python reference of the widget (lessonkit.widgets.distribution.distribution_reference),
// values from tests/js/make_chapter1_fixtures.py; then the lesson's numbers.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { fiveNumberSummary, ecdf } from "../../lessonkit/widgets/static/lessonkit_core.js";
import { distributionState, shiftVerdict } from "../../lessonkit/widgets/static/distribution.js";

const fx = JSON.parse(readFileSync(new URL("./chapter1_fixtures.json", import.meta.url), "utf8")).distribution;
const close = (a, b, what, rel = 1e-12) =>
  assert.ok(Math.abs(a - b) <= 1e-14 + rel * Math.abs(b), `${what}: got ${a}, expected ${b}`);
const KEYS = {
  min: "min",
  q1: "q1",
  median: "median",
  q3: "q3",
  max: "max",
  iqr: "iqr",
  lowerFence: "lower_fence",
  upperFence: "upper_fence",
  whiskerLow: "whisker_low",
  whiskerHigh: "whisker_high",
};

test("fiveNumberSummary equals lessonkit.metrics.five_number_summary (numpy linear quartiles)", () => {
  for (const [name, { x, summary }] of Object.entries(fx.samples)) {
    const s = fiveNumberSummary(x);
    for (const [js, py] of Object.entries(KEYS)) close(s[js], summary[py], `${name}.${py}`);
    assert.equal(s.outliers.length, summary.outliers.length, `${name}: number of outliers`);
    s.outliers.forEach((v, i) => {
      close(v, summary.outliers[i], `${name}.outliers[${i}]`);
    });
  }
  assert.throws(() => fiveNumberSummary([]), /non-empty/);
});

test("ecdf equals lessonkit.metrics.ecdf, ties included", () => {
  for (const [name, { x, ecdf: ref }] of Object.entries(fx.samples)) {
    const e = ecdf(x);
    assert.deepEqual(e.x, ref.x, `${name}: sorted values`);
    e.F.forEach((v, i) => {
      close(v, ref.F[i], `${name}: F[${i}]`);
    });
  }
});

test("the widget's state equals the Python reference for every control setting", () => {
  for (const { runs, worst, drop_failed: dropFailed, expected: ref } of fx.states) {
    const st = distributionState(fx.samples[runs].x, { worst, dropFailed });
    const what = `${runs}, worst ${worst}, drop ${dropFailed}`;
    close(st.mean, ref.mean, `${what}: mean`);
    for (const [js, py] of [
      ["median", "median"],
      ["q1", "q1"],
      ["q3", "q3"],
      ["iqr", "iqr"],
      ["upperFence", "fence"],
    ])
      close(st.shown[js], ref[py], `${what}: ${py}`);
    assert.equal(st.kept.length, ref.n_shown, `${what}: runs shown`);
    assert.deepEqual(st.shown.outliers.length, ref.outliers.length, `${what}: outliers`);
    assert.deepEqual(
      st.data.filter((_, i) => st.failed[i]),
      ref.failed_runs,
      `${what}: failed runs`,
    );
    for (const [js, py] of [
      ["meanAll", "mean_all"],
      ["medianAll", "median_all"],
      ["meanPassing", "mean_passing"],
      ["medianPassing", "median_passing"],
    ])
      close(st[js], ref[py], `${what}: ${py}`);
  }
});

test("the lesson's ten runs: Q1 0.300, median 0.315, Q3 0.3375, fence 0.394, one outlier at 4.10", () => {
  const runs = fx.samples.lesson.x,
    s = fiveNumberSummary(runs),
    ref = fx.samples.lesson.summary;
  assert.deepEqual(s.outliers, [Math.max(...runs)]);
  assert.equal(s.upperFence.toFixed(4), ref.upper_fence.toFixed(4));
  // toggling the failed run moves the mean a lot and the median a little
  const all = distributionState(runs),
    drop = distributionState(runs, { dropFailed: true });
  assert.equal(all.mean.toFixed(3), all.meanAll.toFixed(3));
  assert.equal(drop.mean.toFixed(3), all.meanPassing.toFixed(3));
  assert.ok(all.mean - drop.mean > 0.5 * all.mean, `mean ${all.mean} -> ${drop.mean}`);
  assert.ok(all.median - drop.median < 0.02 * all.median, `median ${all.median} -> ${drop.median}`);
  assert.match(shiftVerdict(all), /the mean is the summary the outlier moves/);
  // the worst run's slider: the mean follows it, the median does not move at all
  const medians = new Set(),
    means = [];
  for (const w of [0.5, 1, 2, 4, 8]) {
    const st = distributionState(runs, { worst: w });
    medians.add(st.median);
    means.push(st.mean);
  }
  assert.equal(medians.size, 1);
  assert.deepEqual(
    means,
    [...means].sort((a, b) => a - b),
  );
  // a worst run inside the fence is not a failure: nothing to remove
  const tame = distributionState(runs, { worst: 0.36, dropFailed: true });
  assert.equal(tame.nFailed, 0);
  assert.equal(tame.kept.length, runs.length);
  assert.match(shiftVerdict(tame), /No run lies beyond the fence/);
  assert.throws(() => distributionState([0.3, 0.4]), /at least 3/);
});
