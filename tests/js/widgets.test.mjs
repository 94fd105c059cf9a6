// Node tests of the widgets' pure computations (no DOM): the lab's fast filter vs the generic Kalman
// step, the four Chapter 8 experiments' regimes, the lie's containment counters, the prober's verdicts.
import { test } from "node:test";
import assert from "node:assert/strict";
import * as lab from "../../lessonkit/widgets/static/lab.js";
import * as lie from "../../lessonkit/widgets/static/the_lie.js";
import * as prober from "../../lessonkit/widgets/static/nees_prober.js";
import { chi2Band, mean } from "../../lessonkit/widgets/static/lessonkit_core.js";

// Same dial values as lessonkit/widgets/lab.py PRESETS (tests/widgets checks the Python side).
const BASE = { steps: 400, dt: 0.1, window: 20, hide_truth: false, r_true: 1, q_true: 1 };
const EXPERIMENTS = {
  honest: [{ r_f: 1, q_f: 1 }, "HONEST"],
  overconfident_r: [{ r_true: 4, r_f: 0.4, q_f: 1 }, "OVERCONFIDENT"],
  underconfident_r: [{ r_f: 10, q_f: 1 }, "UNDERCONFIDENT"],
  q_near_zero: [{ r_f: 1, q_f: 0.01 }, "OVERCONFIDENT"],
  both_scaled: [{ r_f: 10, q_f: 10 }, "COMPENSATING"],
};

test("lab: the flat CV filter equals the generic kfPredict/kfUpdate filter", () => {
  const noise = lab.labNoise(3, 120);
  for (const dials of [
    { r_f: 1, q_f: 1 },
    { r_f: 0.05, q_f: 20 },
    { r_f: 30, q_f: 1e-4 },
  ]) {
    const p = { ...BASE, steps: 120, ...dials };
    const { truth, meas } = lab.labTruth(noise, p);
    const fast = lab.labFilter(noise, truth, meas, p),
      ref = lab.labFilterReference(noise, truth, meas, p);
    for (let k = 0; k < 120; k++) {
      assert.ok(Math.abs(fast.nees[k] - ref.nees[k]) <= 1e-8 * ref.nees[k], `NEES step ${k}`);
      assert.ok(Math.abs(fast.nis[k] - ref.nis[k]) <= 1e-8 * ref.nis[k], `NIS step ${k}`);
      for (let i = 0; i < 4; i++)
        assert.ok(Math.abs(fast.est[k][i] - ref.est[k][i]) <= 1e-8 * (1 + Math.abs(ref.est[k][i])));
    }
  }
});

test("lab: each Chapter 8 experiment lands in its regime for every one of 10 seeds", () => {
  for (let seed = 0; seed < 10; seed++) {
    const noise = lab.labNoise(seed, 400);
    for (const [name, [dials, regime]] of Object.entries(EXPERIMENTS)) {
      if (name === "honest") continue; // honest is a 95% statement per test; checked below
      const c = lab.labCompute({ ...BASE, ...dials }, noise);
      assert.equal(c.regime, regime, `${name}, seed ${seed}: NEES ${c.avgNees}, NIS ${c.avgNis}`);
    }
  }
});

test("lab: honest tuning passes its tests on most seeds (false-alarm rate near the nominal level)", () => {
  let honest = 0,
    nisOk = 0;
  const seeds = 40;
  for (let seed = 0; seed < seeds; seed++) {
    const c = lab.labCompute({ ...BASE, r_f: 1, q_f: 1 }, lab.labNoise(seed, 400));
    if (c.regime === "HONEST") honest++;
    if (c.nisState === "ok") nisOk++;
  }
  assert.ok(nisOk >= 34, `NIS in band on ${nisOk}/${seeds} seeds`);
  assert.ok(honest >= 30, `HONEST on ${honest}/${seeds} seeds`);
  // the widget's default seed (11) must show the honest picture
  assert.equal(lab.labCompute({ ...BASE, r_f: 1, q_f: 1 }, lab.labNoise(11, 400)).regime, "HONEST");
});

test("lab: experiment 4 keeps the track (RMSE) but shrinks NEES/NIS; experiment 1 costs accuracy", () => {
  const noise = lab.labNoise(11, 400);
  const honest = lab.labCompute({ ...BASE, r_f: 1, q_f: 1 }, noise);
  const both = lab.labCompute({ ...BASE, r_f: 10, q_f: 10 }, noise);
  assert.ok(Math.abs(both.rmse - honest.rmse) / honest.rmse < 0.05, `RMSE ${both.rmse} vs ${honest.rmse}`);
  assert.ok(both.avgNees < honest.avgNees / 5 && both.avgNis < honest.avgNis / 5);
  const over = lab.labCompute({ ...BASE, r_true: 4, r_f: 0.4, q_f: 1 }, noise);
  assert.ok(over.rmse > over.rmseHonest, "a wrong gain gives a worse track than the honest one");
  // hide truth: the regime comes from NIS alone
  const hidden = lab.labCompute({ ...BASE, r_true: 4, r_f: 0.4, q_f: 1, hide_truth: true }, noise);
  assert.equal(hidden.regime, "OVERCONFIDENT");
});

test("lab: effective sample size is T for white noise and much smaller for a random walk", () => {
  const w = Array.from(lab.labNoise(5, 2000).v, (v) => v[0]);
  const ess = lab.effectiveSampleSize(w);
  assert.ok(ess > 1400 && ess <= 2000, `white ESS ${ess}`);
  let s = 0;
  const walk = w.map((v) => (s += v));
  assert.ok(lab.effectiveSampleSize(walk) < 100);
});

test("the lie: equal RMSE, A contains ~95%, B almost never, and raising B's sigma heals it", () => {
  const sim = lie.simulateLie({ seed: 7, steps: 200, sigmaTrue: 0.5 });
  assert.equal(sim.rmseA.toFixed(6), "0.500000");
  assert.equal(sim.rmseB.toFixed(6), "0.500000");
  const a = lie.containment(sim.eA, 0.5),
    b = lie.containment(sim.eB, 0.05);
  assert.ok(a > 0.9 && a < 0.99, `A ${a}`);
  assert.ok(b < 0.1, `B ${b}`);
  let prev = -1;
  for (const s of [0.05, 0.1, 0.2, 0.3, 0.5, 1.0]) {
    const c = lie.containment(sim.eB, s);
    assert.ok(c >= prev);
    prev = c;
  }
  assert.ok(lie.containment(sim.eB, 0.5) > 0.9);
});

test("nees prober: honest claim is consistent; shrinking P -> overconfident, inflating -> underconfident", () => {
  const z = prober.proberDraws(2, 50),
    P0 = [
      [0.09, 0.02],
      [0.02, 0.04],
    ];
  const at = (pScale, rho = 1 / 3) => prober.proberState(z, { claimedP0: P0, pScale, rho });
  assert.equal(at(1).verdict, "consistent");
  assert.equal(at(0.3).verdict, "overconfident");
  assert.equal(at(4).verdict, "underconfident");
  // the average scales exactly as 1 / pScale
  assert.ok(Math.abs(at(0.5).avg - 2 * at(1).avg) < 1e-12);
  const [lo, hi] = chi2Band(2, 50);
  assert.deepEqual(at(1).bandN, [lo, hi]);
  // a correlation the claim does not have (opposite tilt) inflates NEES: tr(P^-1 Sigma) = (2 + 2/3 * 0.8) / (8/9)
  const big = prober.proberDraws(9, 20000);
  const st = prober.proberState(big, { claimedP0: P0, pScale: 1, rho: -0.8 });
  const expected = (2 + (2 / 3) * 0.8) / (8 / 9);
  assert.ok(Math.abs(mean(st.nees) - expected) < 0.05 * expected, `${mean(st.nees)} vs ${expected}`);
});

test("lab lanes: values beyond the log axis are listed for edge marks, not silently pinned", () => {
  assert.deepEqual(lab.LANE_AXIS, [0.01, 1000]);
  assert.deepEqual(lab.offAxis([5, 2000, 0.001, 999, 1e6], lab.LANE_AXIS), { above: [1, 4], below: [2] });
  assert.deepEqual(lab.offAxis([0.01, 1000], lab.LANE_AXIS), { above: [], below: [] });
});
