// Node tests of the trajectory X-ray's numerics against lessonkit.trajectory and evo
// (tests/js/make_trajectory_xray_fixtures.py): the morphed paths, ATE under none / SE / Sim alignment
// with its transform, RPE, drift, and the Align animation's end point.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as xr from "../../lessonkit/widgets/static/trajectory_xray.js";

const fx = JSON.parse(readFileSync(new URL("./trajectory_xray_fixtures.json", import.meta.url), "utf8"));
function close(a, b, tol, what) {
  assert.ok(Math.abs(a - b) <= tol * (1 + Math.abs(b)), `${what}: got ${a}, expected ${b}`);
}
function closeAll(a, b, tol, what) {
  assert.equal(a.length, b.length, `${what}: length`);
  a.forEach((v, i) => {
    close(v, b[i], tol, `${what}[${i}]`);
  });
}
const angleDiff = (a, b) => Math.atan2(Math.sin(a - b), Math.cos(a - b));

test("the JS loop is the one lessonkit/widgets/trajectory_xray.py declares", () => {
  assert.deepEqual(xr.LOOP, fx.loop);
});

test("paths and metrics match lessonkit.trajectory for every path, morph and size", () => {
  assert.equal(fx.cases.length, 24);
  for (const cs of fx.cases) {
    const what = `${cs.path}/${cs.mode}/${cs.amount}`;
    const { gt, est } = xr.xrayPaths(cs.path, cs.mode, cs.amount);
    closeAll(gt.flat(), cs.gt.flat(), 1e-12, `${what} truth`);
    closeAll(est.flat(), cs.est.flat(), 1e-12, `${what} estimate`);
    close(xr.rpeDetails(gt, est, 1).rmse, cs.rpe, 1e-12, `${what} RPE`);
    close(xr.rpeDetails(gt, est, 3).rmse, cs.rpe_3, 1e-12, `${what} RPE(3)`);
    const d10 = xr.effectiveDelta(10, gt.length);
    close(
      xr.xrayCompute({ path: cs.path, mode: cs.mode, amount: cs.amount, align: "none", rpe_delta: 10 }).rpe,
      cs.rpe_10,
      1e-12,
      `${what} RPE(${d10})`,
    );
    close(xr.driftPercent(gt, est), cs.drift, 1e-10, `${what} drift`);
    close(xr.pathLength(gt), cs.length, 1e-12, `${what} length`);
    for (const align of xr.ALIGNMENTS) {
      const d = xr.ateDetails(gt, est, align),
        ref = cs.ate[align];
      close(d.rmse, ref.rmse, 1e-9, `${what} ATE ${align}`);
      closeAll(d.errors, ref.errors, 1e-8, `${what} ATE errors ${align}`);
      closeAll(d.aligned.flat(), ref.aligned.flat(), 1e-8, `${what} aligned ${align}`);
      if (cs.amount > 0) {
        assert.ok(
          Math.abs(angleDiff(d.theta, ref.theta)) < 1e-9,
          `${what} rotation ${align}: ${d.theta} vs ${ref.theta}`,
        );
        close(d.s, ref.s, 1e-9, `${what} scale ${align}`);
        closeAll(d.t, ref.t, 1e-8, `${what} translation ${align}`);
      }
    }
  }
});

test("the loop's morphs agree with evo's APE and RPE", () => {
  for (const row of fx.evo) {
    const c = xr.xrayCompute({ path: "loop", mode: row.mode, amount: 1, align: "none" });
    close(c.by.none.rmse, row.ate_none, 1e-9, `${row.mode} ATE none`);
    close(c.by.se.rmse, row.ate_se, 1e-9, `${row.mode} ATE SE`);
    close(c.by.sim.rmse, row.ate_sim, 1e-9, `${row.mode} ATE Sim`);
    close(c.rpe, row.rpe, 1e-9, `${row.mode} RPE`);
  }
});

test("the lesson's worked example on the straight path", () => {
  const z = xr.xrayCompute({ path: "straight", mode: "zigzag", amount: 1, align: "none" });
  const d = xr.xrayCompute({ path: "straight", mode: "drift", amount: 1, align: "none" });
  close(z.ate, Math.sqrt(0.032), 1e-12, "ATE Z");
  close(z.rpe, Math.sqrt(0.13), 1e-12, "RPE Z");
  close(d.ate, Math.sqrt(0.06), 1e-12, "ATE D");
  close(d.rpe, 0.1, 1e-12, "RPE D");
  close(d.drift, 10, 1e-12, "drift D");
  // the corrected lesson: D is a straight line at the wrong heading, which SE alignment forgives almost entirely
  assert.ok(d.by.se.rmse < 0.05 * d.by.none.rmse && d.by.sim.rmse < 1e-12);
});

test("ATE/RPE ordering flips between zigzag and drift; SE alignment shrinks the drift's ATE", () => {
  for (const path of xr.PATHS) {
    const z = xr.xrayCompute({ path, mode: "zigzag", amount: 1, align: "none" });
    const d = xr.xrayCompute({ path, mode: "drift", amount: 1, align: "none" });
    assert.ok(z.rpe > 1.5 * z.ate, `${path} zigzag: RPE ${z.rpe} vs ATE ${z.ate}`);
    assert.ok(d.ate > 2 * d.rpe, `${path} drift: ATE ${d.ate} vs RPE ${d.rpe}`);
    assert.ok(d.by.se.rmse < 0.5 * d.by.none.rmse, `${path}: SE ${d.by.se.rmse} vs none ${d.by.none.rmse}`);
    for (const c of [z, d]) assert.ok(c.by.sim.rmse <= c.by.se.rmse + 1e-12 && c.by.se.rmse <= c.by.none.rmse + 1e-12);
  }
  // zigzag loops close: tiny drift; drift mode: 10 % of distance at the lesson's size
  assert.ok(xr.xrayCompute({ path: "loop", mode: "zigzag", amount: 1, align: "none" }).drift < 1);
  // (10 % of the arc length; the polygon through the poses is a little shorter than the arcs)
  const dl = xr.xrayCompute({ path: "loop", mode: "drift", amount: 1, align: "none" }).drift;
  assert.ok(dl > 10 && dl < 10.05, `loop drift ${dl} %`);
});

test("the Align animation starts at the raw estimate and ends exactly at the Umeyama fit", () => {
  const c = xr.xrayCompute({ path: "loop", mode: "drift", amount: 1.3, align: "sim" });
  const from = xr.transformOf(xr.ateDetails(c.est, c.est, "none"), c.est),
    to = xr.transformOf(c.cur, c.est);
  closeAll(xr.tweenPoints(c.est, from, to, 0).flat(), c.est.flat(), 1e-12, "start");
  closeAll(xr.tweenPoints(c.est, from, to, 1).flat(), c.cur.aligned.flat(), 1e-9, "end");
  const mid = xr.tweenPoints(c.est, from, to, 0.5);
  assert.ok(
    mid.some((p, i) => Math.hypot(p[0] - c.est[i][0], p[1] - c.est[i][1]) > 0.1),
    "the middle frame has moved",
  );
});

test("a longer RPE step lets drift into RPE and lets the zigzag cancel", () => {
  const at = (mode, d) => xr.xrayCompute({ path: "loop", mode, amount: 1, align: "none", rpe_delta: d });
  assert.ok(at("drift", 10).rpe > 8 * at("drift", 1).rpe, "drift: RPE grows with the step");
  assert.ok(at("zigzag", 2).rpe < 0.25 * at("zigzag", 1).rpe, "zigzag: an even step spans equal offsets");
  assert.equal(xr.effectiveDelta(10, 5), 4);
});
