// campaign (Chapter 5): build a Monte Carlo campaign run by run and read evidence off it.
// Scenario: a 2-D constant-velocity target (state in the core's JS_STATE_ORDER, indexed by IX, IY, IVX, IVY; dt = 1 s), white-acceleration
// process noise of intensity mismatch * q and position measurements with variance mismatch * r per
// axis; the filter (A) assumes q and r (honest at mismatch = 1). Filter B assumes 2 q. One linear
// Kalman filter's covariance recursion never looks at the data, so P_k and K_k are computed once and
// every run only propagates its state (update with z_k, log, then predict: lessonkit.campaign's order).
// Per run: position error e_k = truth_k - estimate_k; per-run MSE = mean over steps and both axes of e^2.
import {
  IX,
  IY,
  IVX,
  IVY,
  STATE_DIM,
  logRange,
  TRAIT_RANGES,
  WIDGET_CONSTANTS,
  PALETTE,
  NEUTRALS,
  makeRng,
  cholesky,
  matMul,
  transpose,
  matAdd,
  matSub,
  solve,
  cvModel,
  chi2Band,
  normPpf,
  svgOpen,
  axes,
  polyline,
  dots,
  ellipseFromCov,
  legend,
  scaleLinear,
  niceTicks,
  text,
  fmt,
  makeRoot,
  h,
  uid,
  figure,
  rangeControl,
  checkboxControl,
  buttonControl,
  setAndSave,
} from "./lessonkit_core.js";

// the scenario (lessonkit/widgets/campaign.py's SCENARIO) and the sliders' ranges (Campaign's traits), via _constants.js
export const { SCENARIO } = WIDGET_CONSTANTS.campaign;
const RANGES = TRAIT_RANGES.campaign;
const MAX_RUNS = RANGES.runs.max;
export const K95 = Math.sqrt(5.991464547107979); // sqrt(chi2.ppf(0.95, 2)): 95% ellipse radius in sigmas
const UNPAIRED_OFFSET = 1000003; // independent seeds for filter B when seeds are not paired

// Standard-normal draws of one run: initial error (4), process noise (steps x 4), measurement noise
// (steps x 2), flat Float64Arrays. Run i of a campaign has its own stream, so appending runs never
// changes the earlier ones.
export function runSeed(seed, i) {
  let a = (Math.imul(seed >>> 0, 0x9e3779b1) ^ Math.imul((i + 1) >>> 0, 0x85ebca6b)) >>> 0;
  a = Math.imul(a ^ (a >>> 16), 0x7feb352d) >>> 0;
  return (a ^ (a >>> 15)) >>> 0;
}
export function runNoise(seed, i, steps) {
  const rng = makeRng(runSeed(seed, i));
  return { u: rng.normals(STATE_DIM), w: rng.normals(STATE_DIM * steps), v: rng.normals(2 * steps) };
}

// The filter's data-free covariance recursion: gains K_k (4 x 2) and posterior position blocks P_k.
export function gainSequence({ dt, q, r, steps, p0 }) {
  const { F, Q, H } = cvModel(dt, q);
  const R = [
    [r, 0],
    [0, r],
  ];
  let P = p0.map((v, i) => p0.map((_, j) => (i === j ? v : 0)));
  const K = [],
    Ppos = [];
  for (let k = 0; k < steps; k++) {
    const PHt = matMul(P, transpose(H));
    const S = matAdd(matMul(H, PHt), R);
    const Kk = transpose(solve(S, transpose(PHt)));
    P = matSub(P, matMul(matMul(Kk, S), transpose(Kk)));
    P = P.map((row, i) => row.map((v, j) => 0.5 * (v + P[j][i])));
    K.push(Kk.flat());
    Ppos.push([
      [P[IX][IX], P[IX][IY]],
      [P[IY][IX], P[IY][IY]],
    ]);
    P = matAdd(matMul(matMul(F, P), transpose(F)), Q);
  }
  return { K, Ppos };
}

// One run's world at a noise scale: truth x_0 = x0, x_k = F x_{k-1} + L_Q w_k (Q = mismatch * Q(q));
// z_k = [x, y] + sqrt(mismatch r) v_k; initial estimate x0 - L_0 u (truth - estimate ~ N(0, diag(p0))).
// Returns flat Float64Arrays truth (steps x 4) and meas (steps x 2), and the initial estimate.
// `parts` = "all" (the world), "det" (no process/measurement noise) or "noise" (only the noise, x0 = 0,
// exact initial estimate): the filter is linear, so errors(all) = errors(det) + sqrt(mismatch) errors(noise).
export function runWorld(noise, { dt, q, r, steps, x0, p0 }, mismatch, parts = "all") {
  const Lq = cholesky(cvModel(dt, q * mismatch).Q).flat(),
    sr = Math.sqrt(r * mismatch);
  const N = STATE_DIM,
    truth = new Float64Array(N * steps),
    meas = new Float64Array(2 * steps);
  const useNoise = parts !== "det",
    x = parts === "noise" ? new Array(N).fill(0) : x0.slice(),
    w = noise.w,
    v = noise.v;
  for (let k = 0; k < steps; k++) {
    if (k > 0) {
      x[IX] += dt * x[IVX];
      x[IY] += dt * x[IVY];
      if (useNoise)
        for (let i = 0; i < N; i++) {
          let a = 0;
          for (let j = 0; j <= i; j++) a += Lq[N * i + j] * w[N * k + j];
          x[i] += a;
        }
    }
    for (let i = 0; i < N; i++) truth[N * k + i] = x[i];
    meas[2 * k] = x[IX] + (useNoise ? sr * v[2 * k] : 0);
    meas[2 * k + 1] = x[IY] + (useNoise ? sr * v[2 * k + 1] : 0);
  }
  const xhat0 = parts === "noise" ? new Array(N).fill(0) : x0.map((val, j) => val - Math.sqrt(p0[j]) * noise.u[j]);
  return { truth, meas, xhat0 };
}

// Run the filter with fixed gains over one world: position errors (steps x 2, flat) and the per-run MSE.
export function runFilter(world, gains, dt, steps) {
  const { truth, meas, xhat0 } = world,
    K = gains.K;
  const x = Float64Array.from(xhat0),
    err = new Float64Array(2 * steps);
  let se = 0;
  const N = STATE_DIM;
  for (let k = 0; k < steps; k++) {
    const Kk = K[k],
      y0 = meas[2 * k] - x[IX],
      y1 = meas[2 * k + 1] - x[IY];
    for (let i = 0; i < N; i++) x[i] += Kk[2 * i] * y0 + Kk[2 * i + 1] * y1;
    const ex = truth[N * k + IX] - x[IX],
      ey = truth[N * k + IY] - x[IY];
    err[2 * k] = ex;
    err[2 * k + 1] = ey;
    se += ex * ex + ey * ey;
    x[IX] += dt * x[IVX];
    x[IY] += dt * x[IVY];
  }
  return { err, mse: se / (2 * steps) };
}

// A run split into its initial-error part e1 and its unit-noise part e2 (see runWorld), for filter A,
// and the quadratic coefficients of every filter's per-run MSE in s = sqrt(mismatch):
// MSE(s) = (c11 + 2 s c12 + s^2 c22) / (2 steps). Filter B is run on the same world and on `noise2`.
export function runParts(noise, noise2, sc, gA, gB) {
  const T = sc.steps,
    coef = (a, b) => {
      let c11 = 0,
        c12 = 0,
        c22 = 0;
      for (let i = 0; i < 2 * T; i++) {
        c11 += a[i] * a[i];
        c12 += a[i] * b[i];
        c22 += b[i] * b[i];
      }
      return [c11, c12, c22];
    };
  const det = runWorld(noise, sc, 1, "det"),
    unit = runWorld(noise, sc, 1, "noise");
  const a1 = runFilter(det, gA, sc.dt, T).err,
    a2 = runFilter(unit, gA, sc.dt, T).err;
  const b = coef(runFilter(det, gB, sc.dt, T).err, runFilter(unit, gB, sc.dt, T).err);
  const det2 = runWorld(noise2, sc, 1, "det"),
    unit2 = runWorld(noise2, sc, 1, "noise");
  const b2 = coef(runFilter(det2, gB, sc.dt, T).err, runFilter(unit2, gB, sc.dt, T).err);
  return { a1, a2, cA: coef(a1, a2), cB: b, cB2: b2 };
}
const mseAt = (c, s, T) => (c[0] + 2 * s * c[1] + s * s * c[2]) / (2 * T);

// numpy-style percentiles (linear interpolation) of an already sorted array.
function pctSorted(v, q) {
  const hh = (v.length - 1) * (q / 100),
    lo = Math.floor(hh),
    hi = Math.min(lo + 1, v.length - 1);
  return v[lo] + (hh - lo) * (v[hi] - v[lo]);
}
// lessonkit.campaign.rmse_band of position errors: per step, percentiles of |e| over runs and the RMSE.
export function rmseBand(errs, steps, percentiles = [5, 50, 95]) {
  const M = errs.length,
    bands = percentiles.map(() => new Float64Array(steps)),
    rmse = new Float64Array(steps);
  const col = new Float64Array(M);
  for (let k = 0; k < steps; k++) {
    let s2 = 0;
    for (let i = 0; i < M; i++) {
      const ex = errs[i][2 * k],
        ey = errs[i][2 * k + 1];
      const n2 = ex * ex + ey * ey;
      s2 += n2;
      col[i] = Math.sqrt(n2);
    }
    col.sort();
    percentiles.forEach((p, j) => {
      bands[j][k] = pctSorted(col, p);
    });
    rmse[k] = Math.sqrt(s2 / M);
  }
  return { percentiles, bands, rmse };
}
// Unbiased sample covariance (2 x 2) of the runs' position errors at one step.
export function empiricalCov(errs, k) {
  const M = errs.length;
  let mx = 0,
    my = 0;
  for (const e of errs) {
    mx += e[2 * k];
    my += e[2 * k + 1];
  }
  mx /= M;
  my /= M;
  let sxx = 0,
    sxy = 0,
    syy = 0;
  for (const e of errs) {
    const dx = e[2 * k] - mx,
      dy = e[2 * k + 1] - my;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  return [
    [sxx / (M - 1), sxy / (M - 1)],
    [sxy / (M - 1), syy / (M - 1)],
  ];
}
// lessonkit.campaign.mse_confidence_interval: normal-approximation CI of the MSE and its RMSE image.
export function mseCI(sq, confidence = 0.95) {
  const M = sq.length,
    z = normPpf(0.5 + confidence / 2);
  let m = 0;
  for (const v of sq) m += v;
  m /= M;
  let ss = 0;
  for (const v of sq) ss += (v - m) * (v - m);
  const s = Math.sqrt(ss / (M - 1)),
    se = s / Math.sqrt(M),
    lo = m - z * se,
    hi = m + z * se;
  return {
    mse: m,
    s,
    se,
    mse_ci: [lo, hi],
    rmse: Math.sqrt(m),
    rmse_ci: [Math.sqrt(Math.max(lo, 0)), Math.sqrt(hi)],
    runs: M,
    z,
  };
}
// The RMSE CI with the first m runs, for m = 2..M (running sums: one pass).
export function ciByRuns(sq, confidence = 0.95) {
  const z = normPpf(0.5 + confidence / 2),
    out = [];
  let n = 0,
    mean = 0,
    m2 = 0;
  for (const v of sq) {
    n += 1;
    const d = v - mean;
    mean += d / n;
    m2 += d * (v - mean);
    if (n >= 2) {
      const se = Math.sqrt(m2 / (n - 1) / n);
      out.push([n, Math.sqrt(mean), Math.sqrt(Math.max(mean - z * se, 0)), Math.sqrt(mean + z * se)]);
    }
  }
  return out;
}
// lessonkit.campaign.paired_difference(a, b): d_i = a_i - b_i; paired CI mean(d) -/+ z sd(d)/sqrt(M);
// the "as if independent" CI uses sqrt((var_a + var_b) / M).
export function pairedDifference(a, b, confidence = 0.95) {
  const M = a.length,
    z = normPpf(0.5 + confidence / 2);
  let ma = 0,
    mb = 0;
  for (let i = 0; i < M; i++) {
    ma += a[i];
    mb += b[i];
  }
  ma /= M;
  mb /= M;
  let va = 0,
    vb = 0,
    cab = 0,
    vd = 0;
  const md = ma - mb;
  for (let i = 0; i < M; i++) {
    const da = a[i] - ma,
      db = b[i] - mb,
      dd = a[i] - b[i] - md;
    va += da * da;
    vb += db * db;
    cab += da * db;
    vd += dd * dd;
  }
  va /= M - 1;
  vb /= M - 1;
  cab /= M - 1;
  vd /= M - 1;
  const seP = Math.sqrt(vd / M),
    seU = Math.sqrt((va + vb) / M);
  return {
    mean_difference: md,
    ci: [md - z * seP, md + z * seP],
    se_paired: seP,
    ci_unpaired: [md - z * seU, md + z * seU],
    se_unpaired: seU,
    var_a: va,
    var_b: vb,
    cov_ab: cab,
    rho: va > 0 && vb > 0 ? cab / Math.sqrt(va * vb) : NaN,
    var_paired: vd,
    var_unpaired: va + vb,
    variance_reduction: vd > 0 ? (va + vb) / vd : Infinity,
    runs: M,
  };
}
// Consistency overlay at step k: empirical vs predicted per-axis variance, and the honest band of
// their ratio ((M - 1) s^2 / sigma^2 ~ chi2(M - 1) per axis; the two axes together 2 (M - 1) dof).
export function overlayAt(errs, Ppos, k) {
  const M = errs.length,
    emp = empiricalCov(errs, k),
    pred = Ppos[k];
  const ratio = [emp[0][0] / pred[0][0], emp[1][1] / pred[1][1]];
  const meanRatio = (ratio[0] + ratio[1]) / 2,
    band = chi2Band(1, 2 * (M - 1));
  const verdict = meanRatio > band[1] ? "overconfident" : meanRatio < band[0] ? "underconfident" : "consistent";
  return { emp, pred, ratio, meanRatio, band, verdict };
}

// Everything one redraw needs, from per-run noise lists (world 1, and world 2 for unpaired filter B).
// `cache` keeps the gains and each run's parts, so a new mismatch costs O(M T) and appending runs
// computes only the new ones.
// Fill `cache` with every run's parts (see runParts) for these noise lists: once per seed, so that
// moving any control later only combines cached parts.
export function campaignPrepare(noise1, noise2, sc = SCENARIO, cache = {}) {
  if (!cache.gA) {
    cache.gA = gainSequence(sc);
    cache.gB = gainSequence({ ...sc, q: sc.qB });
    cache.parts = [];
    cache.noise = [];
    cache.err = [];
  }
  for (let i = 0; i < noise1.length; i++) {
    if (cache.noise[i] !== noise1[i]) {
      cache.parts[i] = runParts(noise1[i], noise2[i], sc, cache.gA, cache.gB);
      cache.noise[i] = noise1[i];
      cache.err[i] = null;
    }
  }
  return cache;
}

export function campaignCompute(noise1, noise2, { mismatch, step }, sc = SCENARIO, cache = {}) {
  const M = noise1.length,
    T = sc.steps,
    s = Math.sqrt(mismatch);
  if (!cache.gA) {
    cache.gA = gainSequence(sc);
    cache.gB = gainSequence({ ...sc, q: sc.qB });
    cache.parts = [];
    cache.noise = [];
  }
  // each run's errors at this mismatch are kept until the mismatch changes (appending runs adds only theirs)
  if (cache.errScale !== s) {
    cache.errScale = s;
    cache.err = [];
  }
  const errA = new Array(M),
    mseA = new Float64Array(M),
    mseB = new Float64Array(M),
    mseB2 = new Float64Array(M);
  for (let i = 0; i < M; i++) {
    if (cache.noise[i] !== noise1[i]) {
      cache.parts[i] = runParts(noise1[i], noise2[i], sc, cache.gA, cache.gB);
      cache.noise[i] = noise1[i];
      cache.err[i] = null;
    }
    const p = cache.parts[i];
    let e = cache.err[i];
    if (!e) {
      e = new Float64Array(2 * T);
      for (let j = 0; j < 2 * T; j++) e[j] = p.a1[j] + s * p.a2[j];
      cache.err[i] = e;
    }
    errA[i] = e;
    mseA[i] = mseAt(p.cA, s, T);
    mseB[i] = mseAt(p.cB, s, T);
    mseB2[i] = mseAt(p.cB2, s, T);
  }
  const band = rmseBand(errA, T);
  const ov = overlayAt(errA, cache.gA.Ppos, step);
  const ci = mseCI(mseA);
  const pd = pairedDifference(mseB, mseA),
    ud = pairedDifference(mseB2, mseA);
  return {
    M,
    T,
    errA,
    mseA,
    mseB,
    mseB2,
    band,
    ov,
    ci,
    ciRuns: ciByRuns(mseA),
    pairedCI: pd.ci,
    unpairedCI: ud.ci_unpaired,
    paired: pd,
    unpaired: ud,
    Ppos: cache.gA.Ppos,
  };
}

// ---------------------------------------------------------------- drawing (each plot its own small SVG)
// Each plot function takes the SVG's width W (CSS px: core figure() draws at the measured width, one user
// unit per pixel) and lays its box out from it.
const FS = 13; // plot text size (px)

function errorPlot(c, step, clipId, W = 400) {
  const H = 262,
    box = { left: 64, top: 30, width: W - 78, height: 172 };
  const T = c.T,
    showBand = c.M > 10;
  let ymax = 0;
  if (showBand) for (const v of c.band.bands[2]) ymax = Math.max(ymax, v);
  else for (const e of c.errA) for (let k = 0; k < T; k++) ymax = Math.max(ymax, Math.hypot(e[2 * k], e[2 * k + 1]));
  ymax = Math.max(ymax * 1.08, 0.5);
  const x = scaleLinear(0, T - 1, box.left, box.left + box.width),
    y = scaleLinear(0, ymax, box.top + box.height, box.top);
  let s = svgOpen(W, H, `Position error over time of ${c.M} runs${showBand ? ": median and 5-95% band" : ""}`);
  s += text(8, 18, showBand ? `${c.M} runs: median and 5–95% band` : `${c.M} runs: one error curve each`, {
    size: FS + 1,
    weight: "bold",
  });
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(0, T - 1, 5),
    yTicks: niceTicks(0, ymax, 4),
    xLabel: "time (s)",
    yLabel: "error (m)",
    size: FS - 1,
  });
  s += `<defs><clipPath id="${clipId}"><rect x="${box.left}" y="${box.top}" width="${box.width}" height="${box.height}"/></clipPath></defs><g clip-path="url(#${clipId})">`;
  if (showBand) {
    const lo = c.band.bands[0],
      md = c.band.bands[1],
      hi = c.band.bands[2];
    const pts = [];
    for (let k = 0; k < T; k++) pts.push(`${x(k).toFixed(1)},${y(hi[k]).toFixed(1)}`);
    for (let k = T - 1; k >= 0; k--) pts.push(`${x(k).toFixed(1)},${y(lo[k]).toFixed(1)}`);
    s += `<polygon class="lk-band" points="${pts.join(" ")}" fill="${PALETTE.honest}" fill-opacity="0.25" stroke="none"/>`;
    s += polyline(
      Array.from(md, (v, k) => [x(k), y(v)]),
      { stroke: PALETTE.honest, width: 2.4, cls: "lk-median" },
    );
  } else {
    for (const e of c.errA) {
      const pts = [];
      for (let k = 0; k < T; k++) pts.push([x(k), y(Math.hypot(e[2 * k], e[2 * k + 1]))]);
      s += polyline(pts, { stroke: PALETTE.honest, width: 1.3, opacity: 0.75, cls: "lk-spaghetti" });
    }
  }
  s +=
    `</g><line class="lk-marker" x1="${x(step).toFixed(1)}" x2="${x(step).toFixed(1)}" y1="${box.top}" ` +
    `y2="${box.top + box.height}" stroke="${PALETTE.ink}" stroke-width="1.5" stroke-dasharray="4 3"/>`;
  s += legend(
    box.left + 8,
    H - 8,
    [[PALETTE.honest, showBand ? "median (line), 5–95% (band)" : "|error| of each run (a band once M > 10)"]],
    FS - 1,
  );
  return `${s}</svg>`;
}

function overlayPlot(c, step, clipId, W = 400) {
  const H = 380,
    box = { left: 66, top: 30, width: W - 100, height: 270 };
  const ov = c.ov,
    pts = c.errA.map((e) => [e[2 * step], e[2 * step + 1]]);
  const eig = (P) => (P[0][0] + P[1][1]) / 2 + Math.hypot((P[0][0] - P[1][1]) / 2, P[0][1]);
  // equal aspect: half-widths lim (east) and lim * height / width (north) must hold both ellipses and the cloud
  const r = K95 * Math.sqrt(Math.max(eig(ov.pred), c.M > 2 ? eig(ov.emp) : 0));
  let rx = r,
    ry = r;
  for (const [a, b] of pts) {
    rx = Math.max(rx, Math.abs(a));
    ry = Math.max(ry, Math.abs(b));
  }
  const lim = 1.1 * Math.max(rx, (ry * box.width) / box.height);
  const ppm = box.width / (2 * lim),
    ylim = box.height / 2 / ppm;
  const x = scaleLinear(-lim, lim, box.left, box.left + box.width),
    y = scaleLinear(-ylim, ylim, box.top + box.height, box.top);
  const col =
    ov.verdict === "overconfident"
      ? PALETTE.overconfident
      : ov.verdict === "underconfident"
        ? PALETTE.underconfident
        : PALETTE.honest;
  let s = svgOpen(W, H, `Error cloud of ${c.M} runs at t = ${step} s with the predicted and empirical 95% ellipses`);
  s += text(8, 18, `errors at t = ${step} s across ${c.M} runs`, { size: FS + 1, weight: "bold" });
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(-lim, lim, 4),
    yTicks: niceTicks(-ylim, ylim, 4),
    xLabel: "east error (m)",
    yLabel: "north error (m)",
    size: FS - 1,
  });
  s += `<defs><clipPath id="${clipId}"><rect x="${box.left}" y="${box.top}" width="${box.width}" height="${box.height}"/></clipPath></defs><g clip-path="url(#${clipId})">`;
  s += dots(
    pts.map(([a, b]) => [x(a), y(b)]),
    { r: 2.6, fill: PALETTE.ink, opacity: 0.6, cls: "lk-cloud" },
  );
  s += ellipseFromCov(x(0), y(0), ov.pred, K95, ppm, ppm, {
    stroke: col,
    width: 2.2,
    dash: "6 4",
    cls: "lk-ellipse-predicted",
  });
  if (c.M > 2)
    s += ellipseFromCov(x(0), y(0), ov.emp, K95, ppm, ppm, {
      stroke: PALETTE.truth,
      width: 2.2,
      cls: "lk-ellipse-empirical",
    });
  s += `</g>${legend(
    box.left,
    H - 24,
    [
      [col, "filter's predicted 95% (dashed)"],
      [PALETTE.truth, "empirical 95% of the cloud"],
    ],
    FS - 1,
  )}`;
  return `${s}</svg>`;
}

function ciPlot(c, W = 400) {
  const H = 250,
    box = { left: 70, top: 30, width: W - 84, height: 160 };
  // at most ~120 points per curve (every k-th M; the last M always drawn)
  const all = c.ciRuns,
    k = Math.max(1, Math.ceil(all.length / 120));
  const rows = all.filter((_r, i) => i % k === 0 || i === all.length - 1),
    mMax = Math.max(c.M, 10);
  let ymax = 0,
    ymin = Infinity;
  for (const r of rows) {
    ymax = Math.max(ymax, r[3]);
    ymin = Math.min(ymin, r[2]);
  }
  if (!rows.length) {
    ymin = 0;
    ymax = 1;
  }
  ymin = Math.max(0, ymin - 0.05 * (ymax - ymin));
  ymax += 0.05 * (ymax - ymin) + 1e-6;
  const x = scaleLinear(0, mMax, box.left, box.left + box.width),
    y = scaleLinear(ymin, ymax, box.top + box.height, box.top);
  let s = svgOpen(W, H, `Campaign RMSE and its 95% confidence interval as runs accumulate (M = ${c.M})`);
  s += text(8, 18, "RMSE and its 95% CI as M grows", { size: FS + 1, weight: "bold" });
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(0, mMax, 5),
    yTicks: niceTicks(ymin, ymax, 4),
    xLabel: "runs M",
    yLabel: "RMSE (m)",
    yFmt: (v) => v.toFixed(2),
    size: FS - 1,
  });
  if (rows.length) {
    const up = rows.map((r) => `${x(r[0]).toFixed(1)},${y(r[3]).toFixed(1)}`),
      dn = rows
        .slice()
        .reverse()
        .map((r) => `${x(r[0]).toFixed(1)},${y(r[2]).toFixed(1)}`);
    s += `<polygon class="lk-ci-band" points="${up.concat(dn).join(" ")}" fill="${PALETTE.honest}" fill-opacity="0.22"/>`;
    s += polyline(
      rows.map((r) => [x(r[0]), y(r[1])]),
      { stroke: PALETTE.honest, width: 2 },
    );
  }
  s += legend(box.left + 8, H - 8, [[PALETTE.honest, "RMSE of the first M runs; 95% CI shaded"]], FS - 1);
  return `${s}</svg>`;
}

function comparePlot(c, paired, W = 400) {
  const H = 210,
    box = { left: 16, top: 56, width: W - 32, height: 96 };
  const pc = c.pairedCI,
    uc = c.unpairedCI;
  let lo = Math.min(0, uc[0], pc[0]),
    hi = Math.max(0, uc[1], pc[1]);
  const pad = 0.08 * (hi - lo || 1);
  lo -= pad;
  hi += pad;
  const x = scaleLinear(lo, hi, box.left, box.left + box.width);
  let s = svgOpen(
    W,
    H,
    `Filter B minus filter A, per-run MSE difference with 95% confidence intervals, ${paired ? "paired" : "independent"} seeds`,
  );
  s += text(box.left, 18, "MSE of filter B − filter A, 95% CI", { size: FS + 1, weight: "bold" });
  s += text(box.left, 38, "B assumes 2× the process noise", { size: FS - 1, fill: NEUTRALS.muted });
  s += `<line x1="${x(0).toFixed(1)}" x2="${x(0).toFixed(1)}" y1="${box.top - 6}" y2="${box.top + box.height}" stroke="${PALETTE.ink}" stroke-width="1"/>`;
  s += axes({
    box: { ...box, top: box.top + box.height, height: 0 },
    x,
    y: (v) => v,
    xTicks: niceTicks(lo, hi, 4),
    xLabel: "difference (m²)",
    grid: false,
    size: FS - 1,
  }).replace(/<rect[^>]*\/>/, "");
  const bar = (ci, yy, label, active, cls) => {
    const m = (ci[0] + ci[1]) / 2,
      colour = active ? PALETTE.honest : PALETTE.measurement;
    let g = `<g class="${cls}" data-active="${active}">`;
    g +=
      `<line x1="${x(ci[0]).toFixed(1)}" x2="${x(ci[1]).toFixed(1)}" y1="${yy}" y2="${yy}" stroke="${colour}" ` +
      `stroke-width="${active ? 8 : 5}" stroke-linecap="butt"${active ? "" : ' stroke-dasharray="5 3"'}/>`;
    g += `<circle cx="${x(m).toFixed(1)}" cy="${yy}" r="${active ? 5 : 3.5}" fill="${PALETTE.ink}"/>`;
    g += text(box.left + 2, yy - 10, label, { size: FS - 1, weight: active ? "bold" : "normal" });
    return `${g}</g>`;
  };
  s += bar(uc, box.top + 26, `independent seeds ±${fmt((uc[1] - uc[0]) / 2, 3)}`, !paired, "lk-ci-unpaired");
  if (paired) s += bar(pc, box.top + 72, `paired seeds ±${fmt((pc[1] - pc[0]) / 2, 3)}`, true, "lk-ci-paired");
  else
    s += text(box.left + 2, box.top + 66, "tick “Paired seeds” to compare per seed", {
      size: FS - 1,
      fill: NEUTRALS.muted,
    });
  return `${s}</svg>`;
}

const VERDICT_TEXT = {
  overconfident: "the cloud spills outside the predicted ellipse: P too small (overconfident)",
  underconfident: "the predicted ellipse dwarfs the cloud: P too large (underconfident)",
  consistent: "cloud and predicted ellipse agree within the sampling spread of M runs",
};

function render({ model, el }) {
  const root = makeRoot(el, "campaign", "Monte Carlo campaign: from anecdotes to evidence");
  const controls = h("div", { class: "lk-controls" });
  const sc = { ...SCENARIO, steps: model.get("steps") };
  const runsC = rangeControl(controls, {
    name: "runs",
    label: "Runs M",
    ...RANGES.runs,
    step: 1,
    value: model.get("runs"),
    format: (v) => String(v),
    fromSlider: (v) => Math.round(v),
  });
  const add = buttonControl(controls, { name: "add_runs", label: "Add 10 runs" });
  const stepC = rangeControl(controls, {
    name: "step",
    label: "Timestep t (s)",
    min: 0,
    max: sc.steps - 1,
    step: 1,
    value: model.get("step"),
    format: (v) => `${v} s`,
    fromSlider: (v) => Math.round(v),
  });
  const mis = rangeControl(controls, {
    name: "mismatch",
    label: "World noise ÷ assumed",
    ...logRange(RANGES.mismatch),
    step: 0.05,
    value: model.get("mismatch"),
    toSlider: (v) => Math.log10(v),
    fromSlider: (s) => +(10 ** s).toPrecision(3),
    format: (v) => `×${v.toPrecision(3)}`,
  });
  const pairedC = checkboxControl(controls, { name: "paired", label: "Paired seeds", checked: model.get("paired") });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const status = h("div", { class: "lk-readout", "aria-live": "polite" });
  // two rows of two plots (side by side when a row is >= 560 px wide, stacked on a phone)
  const rows = [h("div", { class: "lk-row" }), h("div", { class: "lk-row" })];
  // each plot is drawn at its container's measured width (core figure()): two per row on a desktop
  // page, stacked on a phone; a figure whose markup did not change is not re-parsed
  let view = null; // { c, step, paired } of the last redraw, read by the figures' draw functions
  const clipA = uid("lk-campaign-clip"),
    clipB = uid("lk-campaign-clip");
  const plots = [
    ["lk-errors", (W) => errorPlot(view.c, view.step, clipA, W)],
    ["lk-overlay", (W) => overlayPlot(view.c, view.step, clipB, W)],
    ["lk-ci", (W) => ciPlot(view.c, W)],
    ["lk-compare", (W) => comparePlot(view.c, view.paired, W)],
  ];
  const figs = plots.map(([cls, draw], i) =>
    figure(rows[i >> 1], { cls, draw: (W) => (view ? draw(W) : ""), fallbackWidth: 400 }),
  );
  const note = h("div", { class: "lk-note" });
  root.append(controls, status, ...rows, note);

  const cache = {};
  const noise1 = [],
    noise2 = [];
  let noiseSeed = null,
    batching = false;
  // every run the slider can reach is drawn and filtered once per seed (a few tens of ms, at the first
  // drawing), so moving M, the mismatch, the step or the toggle only combines cached per-run parts
  function ensureNoise(seed, M) {
    if (seed !== noiseSeed) {
      noise1.length = 0;
      noise2.length = 0;
      noiseSeed = seed;
    }
    const n = Math.max(M, MAX_RUNS),
      start = noise1.length;
    for (let i = start; i < n; i++) {
      noise1.push(runNoise(seed, i, sc.steps));
      noise2.push(runNoise(seed, i + UNPAIRED_OFFSET, sc.steps));
    }
    if (noise1.length !== start) campaignPrepare(noise1, noise2, sc, cache);
  }
  // the world and the filters only change with M and the mismatch; the step and the toggle only redraw
  let last = null,
    lastKey = "";
  function redraw() {
    if (batching) return;
    const t0 = performance.now();
    const M = model.get("runs"),
      seed = model.get("seed"),
      mismatch = model.get("mismatch"),
      paired = model.get("paired");
    const step = Math.min(Math.max(model.get("step"), 0), sc.steps - 1);
    ensureNoise(seed, M);
    const key = `${seed}/${M}/${mismatch}`;
    let c;
    if (key === lastKey) {
      c = { ...last, ov: overlayAt(last.errA, last.Ppos, step) };
    } else {
      c = campaignCompute(noise1.slice(0, M), noise2.slice(0, M), { mismatch, step }, sc, cache);
      last = c;
      lastKey = key;
    }
    const t1 = performance.now();
    view = { c, step, paired };
    for (const f of figs) f.update();
    const ov = c.ov,
      ci = c.ci,
      shown = paired ? c.pairedCI : c.unpairedCI;
    const excl = shown[0] > 0 || shown[1] < 0;
    status.innerHTML =
      `<span class="lk-verdict" data-verdict="${ov.verdict}">${ov.verdict.toUpperCase()}</span>` +
      `<span class="lk-stat">empirical ÷ predicted variance at t = ${step} s: east <b data-stat="ratio_x">${fmt(ov.ratio[0])}</b>, ` +
      `north <b data-stat="ratio_y">${fmt(ov.ratio[1])}</b>; their mean <b data-stat="ratio_mean">${fmt(ov.meanRatio)}</b> ` +
      `against the honest band [${fmt(ov.band[0])}, ${fmt(ov.band[1])}] for that mean ` +
      `(actual σ ≈ ×<span data-stat="sigma_factor">${fmt(Math.sqrt(ov.meanRatio))}</span> the claimed)</span>` +
      `<span class="lk-stat lk-a">RMSE per axis <b data-stat="rmse">${fmt(ci.rmse, 3)}</b> m, 95% CI ` +
      `[<span data-stat="rmse_ci">${fmt(ci.rmse_ci[0], 3)}, ${fmt(ci.rmse_ci[1], 3)}</span>] m from ${c.M} ` +
      `runs</span>` +
      `<span class="lk-stat">B − A: ${paired ? "paired" : "independent"} CI [${fmt(shown[0], 3)}, ${fmt(shown[1], 3)}] ` +
      `m²: <b data-stat="compare">${excl ? (shown[0] > 0 ? "B is worse" : "B is better") : "cannot tell"}</b></span>`;
    note.textContent =
      `${ov.verdict[0].toUpperCase() + ov.verdict.slice(1)}: ${VERDICT_TEXT[ov.verdict]}. A variance ratio of 4 means the actual σ is twice the claimed one on that axis. ` +
      `Pairing: both filters see the same seeds, so their per-run MSEs correlate (ρ = ${fmt(c.paired.rho)}) ` +
      `and the shared luck cancels: the difference's variance is ${fmt(c.paired.variance_reduction, 1)}× smaller ` +
      `than for independent campaigns.`;
    runsC.set(M);
    stepC.set(step);
    mis.set(mismatch);
    pairedC.set(paired);
    const t2 = performance.now();
    root.dataset.computeMs = (t1 - t0).toFixed(3);
    root.dataset.drawMs = (t2 - t1).toFixed(3);
    setAndSave(model, {
      variance_ratio: ov.ratio,
      mean_ratio: ov.meanRatio,
      ratio_band: ov.band,
      verdict: ov.verdict,
      band_shown: c.M > 10,
      rmse: ci.rmse,
      rmse_ci: ci.rmse_ci,
      mse: ci.mse,
      mse_ci: ci.mse_ci,
      mean_difference: c.paired.mean_difference,
      paired_ci: c.pairedCI,
      unpaired_ci: c.unpairedCI,
      variance_reduction: c.paired.variance_reduction,
    });
  }
  function batch(values) {
    batching = true;
    try {
      setAndSave(model, values);
    } finally {
      batching = false;
    }
    redraw();
  }
  runsC.input.addEventListener("input", () => batch({ runs: runsC.get() }));
  add.addEventListener("click", () => batch({ runs: Math.min(MAX_RUNS, model.get("runs") + 10) }));
  stepC.input.addEventListener("input", () => batch({ step: stepC.get() }));
  // the marker can also be dragged on the error plot (the slider stays the keyboard control)
  const ERR_BOX = { left: 64, right: 14 }; // errorPlot's horizontal margins, in viewBox units
  function stepAt(ev) {
    const svg = figs[0].el.querySelector("svg");
    if (!svg) return null;
    const r = svg.getBoundingClientRect(),
      W = svg.viewBox.baseVal.width,
      u = ((ev.clientX - r.left) / r.width) * W;
    const f = (u - ERR_BOX.left) / (W - ERR_BOX.left - ERR_BOX.right);
    return Math.min(sc.steps - 1, Math.max(0, Math.round(f * (sc.steps - 1))));
  }
  let dragging = false;
  const errEl = figs[0].el;
  errEl.style.cursor = "ew-resize";
  errEl.style.touchAction = "pan-y"; // a sideways drag moves the marker, a vertical one scrolls
  errEl.addEventListener("pointerdown", (ev) => {
    const k = stepAt(ev);
    if (k === null) return;
    dragging = true;
    errEl.setPointerCapture?.(ev.pointerId);
    if (k !== model.get("step")) batch({ step: k });
  });
  errEl.addEventListener("pointermove", (ev) => {
    if (!dragging) return;
    const k = stepAt(ev);
    if (k !== null && k !== model.get("step")) batch({ step: k });
  });
  for (const type of ["pointerup", "pointercancel"])
    errEl.addEventListener(type, () => {
      dragging = false;
    });
  mis.input.addEventListener("input", () => batch({ mismatch: mis.get() }));
  pairedC.input.addEventListener("change", () => batch({ paired: pairedC.get() }));
  reset.addEventListener("click", () => batch(model.get("defaults")));
  const keys = ["runs", "step", "mismatch", "paired", "seed"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    for (const k of keys) model.off(`change:${k}`, redraw);
    for (const f of figs) f.disconnect();
  };
}

export default { render };
