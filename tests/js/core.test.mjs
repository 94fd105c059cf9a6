// Node tests of the widgets' shared numerics (lessonkit/widgets/static/lessonkit_core.js) against
// values Python computed with scipy / statsmodels / filterpy / numpy (tests/js/make_fixtures.py).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as core from "../../lessonkit/widgets/static/lessonkit_core.js";

const fx = JSON.parse(readFileSync(new URL("./fixtures.json", import.meta.url), "utf8"));

function close(actual, expected, { rel = 1e-9, abs = 0 } = {}, what = "") {
  const tol = abs + rel * Math.abs(expected);
  assert.ok(Math.abs(actual - expected) <= tol, `${what}: got ${actual}, expected ${expected} (tol ${tol})`);
}
function closeMat(A, B, opts, what) {
  const a = A.flat(),
    b = B.flat();
  assert.equal(a.length, b.length, `${what}: size`);
  a.forEach((v, i) => {
    close(v, b[i], opts, `${what}[${i}]`);
  });
}

test("palette equals lessonkit/palette.py", () => {
  assert.deepEqual(core.PALETTE, fx.palette);
});

test("chi-square quantiles match scipy.stats.chi2.ppf to 1e-6 relative", () => {
  let worst = 0;
  for (const { p, k, x } of fx.chi2_ppf) {
    const got = core.chi2Quantile(p, k);
    worst = Math.max(worst, Math.abs(got - x) / x);
    close(got, x, { rel: 1e-6 }, `chi2.ppf(${p}, ${k})`);
  }
  assert.ok(worst < 1e-6);
});

test("chi-square CDF and normal quantile match scipy", () => {
  for (const { x, k, cdf } of fx.chi2_cdf)
    close(core.chi2Cdf(x, k), cdf, { rel: 1e-9, abs: 1e-14 }, `chi2.cdf(${x}, ${k})`);
  for (const { p, z } of fx.norm_ppf) close(core.normPpf(p), z, { rel: 1e-9, abs: 1e-12 }, `norm.ppf(${p})`);
});

test("chi-square bands: lesson's 50-run band for 2 states is [1.48, 2.59]", () => {
  for (const { k, N, band } of fx.chi2_band) {
    const got = core.chi2Band(k, N);
    close(got[0], band[0], { rel: 1e-6 }, `band lo k=${k} N=${N}`);
    close(got[1], band[1], { rel: 1e-6 }, `band hi k=${k} N=${N}`);
  }
  const [lo, hi] = core.chi2Band(2, 50);
  assert.equal(lo.toFixed(2), "1.48");
  assert.equal(hi.toFixed(2), "2.59");
});

test("Wilson interval matches statsmodels proportion_confint(method='wilson')", () => {
  for (const { k, n, interval } of fx.wilson) {
    const [lo, hi] = core.wilsonInterval(k, n);
    close(lo, interval[0], { rel: 1e-9, abs: 1e-12 }, `wilson lo ${k}/${n}`);
    close(hi, interval[1], { rel: 1e-9, abs: 1e-12 }, `wilson hi ${k}/${n}`);
  }
});

test("percentile matches numpy.percentile (linear)", () => {
  for (const { q, value } of fx.percentile.cases)
    close(core.percentile(fx.percentile.sample, q), value, { rel: 1e-12 }, `q${q}`);
});

test("one Kalman predict + update step matches filterpy", () => {
  const s = fx.kalman_step;
  const m = core.cvModel(s.dt, s.q);
  closeMat(m.F, s.F, { rel: 1e-12 }, "F");
  closeMat(m.Q, s.Q, { rel: 1e-12 }, "Q");
  const pred = core.kfPredict(s.x0, s.P0, m.F, m.Q);
  closeMat([pred.x], [s.predicted.x], { rel: 1e-10, abs: 1e-12 }, "x-");
  closeMat(pred.P, s.predicted.P, { rel: 1e-10, abs: 1e-12 }, "P-");
  const up = core.kfUpdate(pred.x, pred.P, s.z, m.H, s.R);
  closeMat([up.x], [s.updated.x], { rel: 1e-9, abs: 1e-12 }, "x+");
  closeMat(up.P, s.updated.P, { rel: 1e-9, abs: 1e-12 }, "P+");
  closeMat([up.y], [s.updated.y], { rel: 1e-9, abs: 1e-12 }, "y");
  closeMat(up.S, s.updated.S, { rel: 1e-9, abs: 1e-12 }, "S");
  close(up.nis, s.updated.nis, { rel: 1e-9 }, "NIS");
});

test("a 30-step Kalman run reproduces filterpy's states and NIS", () => {
  const r = fx.kalman_run;
  const m = core.cvModel(r.dt, r.q);
  const R = [
    [r.r, 0],
    [0, r.r],
  ];
  let x = r.x0,
    P = r.P0;
  r.z.forEach((z, i) => {
    ({ x, P } = core.kfPredict(x, P, m.F, m.Q));
    const up = core.kfUpdate(x, P, z, m.H, R);
    ({ x, P } = up);
    close(up.nis, r.nis[i], { rel: 1e-8 }, `NIS step ${i}`);
    closeMat([x], [r.x[i]], { rel: 1e-8, abs: 1e-10 }, `x step ${i}`);
  });
});

test("2-D Umeyama matches the SVD solution", () => {
  for (const c of fx.umeyama) {
    const got = core.umeyama2d(c.src, c.dst, c.with_scale);
    closeMat(got.R, c.R, { abs: 1e-10 }, "R");
    closeMat([got.t], [c.t], { abs: 1e-9 }, "t");
    close(got.s, c.s, { rel: 1e-10 }, "s");
  }
});

test("Cholesky solve agrees with Gaussian elimination and rejects indefinite matrices", () => {
  const A = [
    [4, 1, 0.5, 0],
    [1, 3, 0.2, 0.1],
    [0.5, 0.2, 2, 0.3],
    [0, 0.1, 0.3, 1],
  ];
  const b = [1, -2, 0.5, 3];
  const x1 = core.solveSPD(A, b),
    x2 = core.solve(A, b);
  x1.forEach((v, i) => {
    close(v, x2[i], { rel: 1e-12, abs: 1e-14 }, `x[${i}]`);
  });
  const back = core.matVec(A, x1);
  back.forEach((v, i) => {
    close(v, b[i], { abs: 1e-12 }, `Ax[${i}]`);
  });
  assert.throws(
    () =>
      core.cholesky([
        [1, 2],
        [2, 1],
      ]),
    /not positive definite/,
  );
  // NEES of the lesson's worked example: e = [0.3, -0.4], P = [[0.09, 0.02], [0.02, 0.04]] -> 7.125
  close(
    core.mahalanobisSquared(
      [0.3, -0.4],
      [
        [0.09, 0.02],
        [0.02, 0.04],
      ],
    ),
    7.125,
    { rel: 1e-12 },
    "NEES",
  );
});

test("seeded RNG is reproducible and roughly standard normal", () => {
  const a = core.makeRng(42).normals(20000),
    b = core.makeRng(42).normals(20000);
  assert.deepEqual(Array.from(a), Array.from(b));
  const m = core.mean(a),
    v = core.mean(Array.from(a, (x) => (x - m) ** 2));
  assert.ok(Math.abs(m) < 0.03, `mean ${m}`);
  assert.ok(Math.abs(v - 1) < 0.04, `variance ${v}`);
  assert.notDeepEqual(Array.from(core.makeRng(43).normals(5)), Array.from(a.slice(0, 5)));
});
