// lessonkit_core.js - the shared front-end module of the lessonkit widgets.
//
// Plain ES module, no dependencies, no bundler. Each widget's module is this file (with its `export`
// keywords removed) followed by the widget's own file (with its `import ... from "./lessonkit_core.js"`
// line removed); lessonkit/widgets/_base.py does the concatenation. Node imports this file directly
// (tests/js/*.test.mjs; static/package.json marks the folder as ESM).
//
// Contents: the generated contract with Python (_constants.js), seeded RNG, small dense linear algebra (Cholesky, solve), linear Kalman
// predict/update, regularized gamma + chi-square quantiles, normal quantile, Wilson interval, 2-D
// Umeyama, percentiles, SVG string helpers, responsive figures (`figure`) and native labelled controls.

// ---------------------------------------------------------------- the contract with Python
// State order, palette, widgets' scenario constants and trait ranges come from _constants.js, which is
// generated from lessonkit (python -m lessonkit.widgets._contract); they are re-exported here so a
// widget imports everything from this one module.
import { STATE_ORDER, JS_STATE_ORDER, PALETTE, NEUTRALS, WIDGET_CONSTANTS, TRAIT_RANGES } from "./_constants.js";
export { STATE_ORDER, JS_STATE_ORDER, PALETTE, NEUTRALS, WIDGET_CONSTANTS, TRAIT_RANGES };

// ---------------------------------------------------------------- seeded random numbers
// mulberry32: a 32-bit state generator; returns floats in [0, 1). Same seed -> same stream.
export function mulberry32(seed) {
  let a = seed >>> 0;
  return function next() {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

// makeRng(seed) -> { uniform(), normal(), normals(n) }; normal() uses Box-Muller (both values kept).
export function makeRng(seed) {
  const u = mulberry32(seed);
  let spare = null;
  const rng = {
    uniform: u,
    normal() {
      if (spare !== null) {
        const s = spare;
        spare = null;
        return s;
      }
      let u1 = u();
      while (u1 <= 0) u1 = u();
      const r = Math.sqrt(-2 * Math.log(u1));
      const th = 2 * Math.PI * u();
      spare = r * Math.sin(th);
      return r * Math.cos(th);
    },
    normals(n) {
      const out = new Float64Array(n);
      for (let i = 0; i < n; i++) out[i] = rng.normal();
      return out;
    },
  };
  return rng;
}

// ---------------------------------------------------------------- small dense linear algebra
// Matrices are arrays of row arrays, vectors plain arrays. Sizes here are 2 or 4.
export function zeros(n, m) {
  return Array.from({ length: n }, () => new Array(m).fill(0));
}
export function eye(n) {
  const I = zeros(n, n);
  for (let i = 0; i < n; i++) I[i][i] = 1;
  return I;
}
export function transpose(A) {
  return A[0].map((_, j) => A.map((row) => row[j]));
}
export function matMul(A, B) {
  const n = A.length,
    k = B.length,
    m = B[0].length,
    C = zeros(n, m);
  for (let i = 0; i < n; i++)
    for (let p = 0; p < k; p++) {
      const a = A[i][p];
      if (a === 0) continue;
      for (let j = 0; j < m; j++) C[i][j] += a * B[p][j];
    }
  return C;
}
export function matVec(A, x) {
  return A.map((row) => row.reduce((s, a, j) => s + a * x[j], 0));
}
export function matAdd(A, B) {
  return A.map((row, i) => row.map((a, j) => a + B[i][j]));
}
export function matSub(A, B) {
  return A.map((row, i) => row.map((a, j) => a - B[i][j]));
}
export function matScale(A, s) {
  return A.map((row) => row.map((a) => a * s));
}
export function symmetrize(A) {
  return A.map((row, i) => row.map((a, j) => 0.5 * (a + A[j][i])));
}

// Lower Cholesky factor L with A = L L^T; throws if A is not positive definite.
export function cholesky(A) {
  const n = A.length,
    L = zeros(n, n);
  for (let j = 0; j < n; j++) {
    let d = A[j][j];
    for (let k = 0; k < j; k++) d -= L[j][k] * L[j][k];
    if (!(d > 0)) throw new Error(`cholesky: matrix is not positive definite (pivot ${j} = ${d})`);
    L[j][j] = Math.sqrt(d);
    for (let i = j + 1; i < n; i++) {
      let s = A[i][j];
      for (let k = 0; k < j; k++) s -= L[i][k] * L[j][k];
      L[i][j] = s / L[j][j];
    }
  }
  return L;
}

// Solve L y = b (forward) and L^T x = y (backward) for a Cholesky factor L.
export function forwardSub(L, b) {
  const n = L.length,
    y = new Array(n);
  for (let i = 0; i < n; i++) {
    let s = b[i];
    for (let k = 0; k < i; k++) s -= L[i][k] * y[k];
    y[i] = s / L[i][i];
  }
  return y;
}
export function backSubT(L, y) {
  const n = L.length,
    x = new Array(n);
  for (let i = n - 1; i >= 0; i--) {
    let s = y[i];
    for (let k = i + 1; k < n; k++) s -= L[k][i] * x[k];
    x[i] = s / L[i][i];
  }
  return x;
}
// x = A^{-1} b for symmetric positive definite A, via Cholesky (no explicit inverse).
export function solveSPD(A, b) {
  const L = cholesky(A);
  return backSubT(L, forwardSub(L, b));
}

// General solve A X = B (B a vector or a matrix) by Gaussian elimination with partial pivoting.
export function solve(A, B) {
  const n = A.length,
    isVec = !Array.isArray(B[0]);
  const M = A.map((row) => row.slice());
  const R = isVec ? B.map((b) => [b]) : B.map((row) => row.slice());
  const m = R[0].length;
  for (let c = 0; c < n; c++) {
    let p = c;
    for (let r = c + 1; r < n; r++) if (Math.abs(M[r][c]) > Math.abs(M[p][c])) p = r;
    if (M[p][c] === 0) throw new Error("solve: singular matrix");
    [M[c], M[p]] = [M[p], M[c]];
    [R[c], R[p]] = [R[p], R[c]];
    for (let r = c + 1; r < n; r++) {
      const f = M[r][c] / M[c][c];
      if (f === 0) continue;
      for (let k = c; k < n; k++) M[r][k] -= f * M[c][k];
      for (let k = 0; k < m; k++) R[r][k] -= f * R[c][k];
    }
  }
  for (let c = n - 1; c >= 0; c--)
    for (let k = 0; k < m; k++) {
      let s = R[c][k];
      for (let j = c + 1; j < n; j++) s -= M[c][j] * R[j][k];
      R[c][k] = s / M[c][c];
    }
  return isVec ? R.map((r) => r[0]) : R;
}

// Squared Mahalanobis length v^T M^{-1} v (NEES when v = error, M = P; NIS when v = innovation, M = S).
export function mahalanobisSquared(v, M) {
  const y = forwardSub(cholesky(M), v);
  return y.reduce((s, a) => s + a * a, 0);
}

// ---------------------------------------------------------------- linear Kalman filter
// predict: x <- F x, P <- F P F^T + Q.
export function kfPredict(x, P, F, Q) {
  return { x: matVec(F, x), P: symmetrize(matAdd(matMul(matMul(F, P), transpose(F)), Q)) };
}
// update with z = H x + v, v ~ N(0, R): y = z - H x, S = H P H^T + R, K = P H^T S^{-1} (solved, not
// inverted), x <- x + K y, P <- (I - K H) P (I - K H)^T + K R K^T (Joseph form, as filterpy).
// Returns { x, P, y, S, K, nis } with nis = y^T S^{-1} y.
export function kfUpdate(x, P, z, H, R) {
  const Hx = matVec(H, x);
  const y = z.map((zi, i) => zi - Hx[i]);
  const PHt = matMul(P, transpose(H));
  const S = symmetrize(matAdd(matMul(H, PHt), R));
  const K = transpose(solve(S, transpose(PHt))); // S symmetric: K^T = S^{-1} (P H^T)^T
  const Ky = matVec(K, y);
  const I_KH = matSub(eye(x.length), matMul(K, H));
  const Pn = symmetrize(matAdd(matMul(matMul(I_KH, P), transpose(I_KH)), matMul(matMul(K, R), transpose(K))));
  return { x: x.map((xi, i) => xi + Ky[i]), P: Pn, y, S, K, nis: mahalanobisSquared(y, S) };
}

// Constant-velocity state. STATE_ORDER is lessonkit.sim.STATE_ORDER ([x, vx, y, vy]) in both languages;
// this module lays the state out as JS_STATE_ORDER ([x, y, vx, vy], lessonkit.sim.JS_STATE_ORDER) and
// indexes it only by these names. Convert to Python's order with toPyOrder.
export const IX = JS_STATE_ORDER.indexOf("x");
export const IY = JS_STATE_ORDER.indexOf("y");
export const IVX = JS_STATE_ORDER.indexOf("vx");
export const IVY = JS_STATE_ORDER.indexOf("vy");
export const STATE_DIM = JS_STATE_ORDER.length;
export const POSITION_AXES = [IX, IY];
export const VELOCITY_AXES = [IVX, IVY];
// A state vector in JS_STATE_ORDER -> lessonkit.sim's STATE_ORDER.
export function toPyOrder(x) {
  return STATE_ORDER.map((name) => x[JS_STATE_ORDER.indexOf(name)]);
}
// Constant-velocity model in JS_STATE_ORDER: white-acceleration intensity q (m^2/s^3), step dt (s).
export function cvModel(dt, q) {
  const F = eye(STATE_DIM),
    Q = zeros(STATE_DIM, STATE_DIM),
    H = zeros(2, STATE_DIM);
  const a = (q * dt ** 3) / 3,
    b = (q * dt ** 2) / 2,
    c = q * dt;
  POSITION_AXES.forEach((p, i) => {
    const v = VELOCITY_AXES[i];
    F[p][v] = dt;
    Q[p][p] = a;
    Q[p][v] = b;
    Q[v][p] = b;
    Q[v][v] = c;
    H[i][p] = 1;
  });
  return { F, Q, H };
}

// ---------------------------------------------------------------- special functions, chi-square
const LANCZOS = [
  0.99999999999980993, 676.5203681218851, -1259.1392167224028, 771.32342877765313, -176.61502916214059,
  12.507343278686905, -0.13857109526572012, 9.9843695780195716e-6, 1.5056327351493116e-7,
];
// log Gamma(x) for x > 0 (Lanczos, g = 7; ~15 significant digits).
export function lgamma(x) {
  if (x < 0.5) return Math.log(Math.PI / Math.sin(Math.PI * x)) - lgamma(1 - x);
  x -= 1;
  let s = LANCZOS[0];
  for (let i = 1; i < 9; i++) s += LANCZOS[i] / (x + i);
  const t = x + 7.5;
  return 0.5 * Math.log(2 * Math.PI) + (x + 0.5) * Math.log(t) - t + Math.log(s);
}

// Regularized lower incomplete gamma P(a, x) = gamma(a, x) / Gamma(a): series for x < a + 1,
// Lentz continued fraction for Q = 1 - P otherwise.
export function gammaP(a, x) {
  if (x <= 0) return 0;
  const lnPre = a * Math.log(x) - x - lgamma(a);
  if (x < a + 1) {
    let ap = a,
      sum = 1 / a,
      del = sum;
    for (let n = 0; n < 100000; n++) {
      ap += 1;
      del *= x / ap;
      sum += del;
      if (Math.abs(del) < Math.abs(sum) * 1e-16) break;
    }
    return sum * Math.exp(lnPre);
  }
  return 1 - gammaQcf(a, x, lnPre);
}
function gammaQcf(a, x, lnPre) {
  const tiny = 1e-300;
  let b = x + 1 - a,
    c = 1 / tiny,
    d = 1 / b,
    h = d;
  for (let i = 1; i < 100000; i++) {
    const an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (Math.abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (Math.abs(c) < tiny) c = tiny;
    d = 1 / d;
    const del = d * c;
    h *= del;
    if (Math.abs(del - 1) < 1e-16) break;
  }
  return Math.exp(lnPre) * h;
}
export function chi2Cdf(x, k) {
  return x <= 0 ? 0 : gammaP(k / 2, x / 2);
}
export function chi2Pdf(x, k) {
  if (x < 0) return 0;
  if (x === 0) return k === 2 ? 0.5 : k < 2 ? Infinity : 0;
  return Math.exp((k / 2 - 1) * Math.log(x) - x / 2 - (k / 2) * Math.LN2 - lgamma(k / 2));
}

// Standard normal quantile: Acklam's rational approximation, then one Halley step on erfc.
const ACK_A = [
  -3.969683028665376e1, 2.209460984245205e2, -2.759285104469687e2, 1.38357751867269e2, -3.066479806614716e1,
  2.506628277459239,
];
const ACK_B = [
  -5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1,
];
const ACK_C = [
  -7.784894002430293e-3, -3.223964580411365e-1, -2.400758277161838, -2.549732539343734, 4.374664141464968,
  2.938163982698783,
];
const ACK_D = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
export function normCdf(z) {
  return z < 0 ? 0.5 * gammaQ(0.5, (z * z) / 2) : 1 - 0.5 * gammaQ(0.5, (z * z) / 2);
}
function gammaQ(a, x) {
  if (x <= 0) return 1;
  if (x < a + 1) return 1 - gammaP(a, x);
  return gammaQcf(a, x, a * Math.log(x) - x - lgamma(a));
}
export function normPpf(p) {
  if (!(p > 0 && p < 1)) throw new Error(`normPpf: p must be in (0, 1), got ${p}`);
  let q, r, x;
  if (p < 0.02425) {
    q = Math.sqrt(-2 * Math.log(p));
    x =
      (((((ACK_C[0] * q + ACK_C[1]) * q + ACK_C[2]) * q + ACK_C[3]) * q + ACK_C[4]) * q + ACK_C[5]) /
      ((((ACK_D[0] * q + ACK_D[1]) * q + ACK_D[2]) * q + ACK_D[3]) * q + 1);
  } else if (p <= 1 - 0.02425) {
    q = p - 0.5;
    r = q * q;
    x =
      ((((((ACK_A[0] * r + ACK_A[1]) * r + ACK_A[2]) * r + ACK_A[3]) * r + ACK_A[4]) * r + ACK_A[5]) * q) /
      (((((ACK_B[0] * r + ACK_B[1]) * r + ACK_B[2]) * r + ACK_B[3]) * r + ACK_B[4]) * r + 1);
  } else {
    q = Math.sqrt(-2 * Math.log(1 - p));
    x =
      -(((((ACK_C[0] * q + ACK_C[1]) * q + ACK_C[2]) * q + ACK_C[3]) * q + ACK_C[4]) * q + ACK_C[5]) /
      ((((ACK_D[0] * q + ACK_D[1]) * q + ACK_D[2]) * q + ACK_D[3]) * q + 1);
  }
  for (let i = 0; i < 2; i++) {
    // Halley refinement
    const e = normCdf(x) - p;
    const u = e * Math.sqrt(2 * Math.PI) * Math.exp((x * x) / 2);
    x -= u / (1 + (x * u) / 2);
  }
  return x;
}

// Chi-square quantile: Wilson-Hilferty start, then Newton on t = log x for P(k/2, x/2) = p.
export function chi2Quantile(p, k) {
  if (!(p > 0 && p < 1)) throw new Error(`chi2Quantile: p must be in (0, 1), got ${p}`);
  if (!(k > 0)) throw new Error(`chi2Quantile: k must be > 0, got ${k}`);
  const z = normPpf(p),
    h = 2 / (9 * k);
  let x = k * (1 - h + z * Math.sqrt(h)) ** 3;
  if (!(x > 0) || x < 1e-3 * k) {
    // lower tail: P(a, x/2) ~ (x/2)^a / Gamma(a + 1)
    const a = k / 2;
    x = 2 * Math.exp((Math.log(p) + lgamma(a + 1)) / a);
  }
  let t = Math.log(x);
  for (let i = 0; i < 100; i++) {
    const xi = Math.exp(t);
    const f = chi2Cdf(xi, k) - p;
    const dfdt = chi2Pdf(xi, k) * xi;
    if (!(dfdt > 0)) break;
    let step = f / dfdt;
    if (step > 2) step = 2;
    else if (step < -2) step = -2;
    t -= step;
    if (Math.abs(step) < 1e-14) break;
  }
  return Math.exp(t);
}

// Central band of the average of N independent chi-square(k) samples:
// [chi2.ppf((1 - c)/2, N k) / N, chi2.ppf((1 + c)/2, N k) / N]. chi2Band(2, 50) ~ [1.484, 2.591].
export function chi2Band(k, N = 1, confidence = 0.95) {
  const a = (1 - confidence) / 2;
  return [chi2Quantile(a, N * k) / N, chi2Quantile(1 - a, N * k) / N];
}

// Wilson score interval for k successes in n trials: centre (k + z^2/2)/(n + z^2), half-width
// z/(n + z^2) * sqrt(k (n - k)/n + z^2/4). wilsonInterval(17, 20) ~ [0.640, 0.948].
export function wilsonInterval(k, n, confidence = 0.95) {
  const z = normPpf(0.5 + confidence / 2),
    z2 = z * z;
  const centre = (k + z2 / 2) / (n + z2);
  const half = (z / (n + z2)) * Math.sqrt((k * (n - k)) / n + z2 / 4);
  return [Math.max(0, centre - half), Math.min(1, centre + half)];
}

// ---------------------------------------------------------------- 2-D Umeyama alignment
// Find s, R (rotation), t minimising sum |dst_i - (s R src_i + t)|^2 for point lists [[x, y], ...].
// In 2-D the SVD reduces to an angle: theta = atan2(sum (a_x b_y - a_y b_x), sum (a.b)) over centred
// points, s = |(sum a.b, sum a x b)| / sum |a|^2 (or 1 without scale), t = mu_dst - s R mu_src.
export function umeyama2d(src, dst, withScale = false) {
  const n = src.length;
  if (n < 2 || dst.length !== n) throw new Error("umeyama2d: need two equal-length lists of >= 2 points");
  let mx = 0,
    my = 0,
    nx = 0,
    ny = 0;
  for (let i = 0; i < n; i++) {
    mx += src[i][0];
    my += src[i][1];
    nx += dst[i][0];
    ny += dst[i][1];
  }
  mx /= n;
  my /= n;
  nx /= n;
  ny /= n;
  let dot = 0,
    cross = 0,
    varS = 0;
  for (let i = 0; i < n; i++) {
    const ax = src[i][0] - mx,
      ay = src[i][1] - my,
      bx = dst[i][0] - nx,
      by = dst[i][1] - ny;
    dot += ax * bx + ay * by;
    cross += ax * by - ay * bx;
    varS += ax * ax + ay * ay;
  }
  const theta = Math.atan2(cross, dot),
    c = Math.cos(theta),
    s0 = Math.sin(theta);
  const s = withScale ? Math.hypot(dot, cross) / varS : 1;
  const R = [
    [c, -s0],
    [s0, c],
  ];
  const t = [nx - s * (c * mx - s0 * my), ny - s * (s0 * mx + c * my)];
  return { R, t, s, theta };
}

// ---------------------------------------------------------------- descriptive statistics
export function mean(a) {
  let s = 0;
  for (const v of a) s += v;
  return s / a.length;
}
// Percentile q in [0, 100] with linear interpolation between order statistics (numpy's default).
export function percentile(a, q) {
  const v = Array.from(a).sort((x, y) => x - y),
    n = v.length;
  const h = (n - 1) * (q / 100),
    lo = Math.floor(h),
    hi = Math.min(lo + 1, n - 1);
  return v[lo] + (h - lo) * (v[hi] - v[lo]);
}
// Box-plot numbers as lessonkit.metrics.five_number_summary: numpy's linear quartiles, Tukey's fences
// q1 - 1.5 iqr and q3 + 1.5 iqr, whiskers at the most extreme points inside the fences, outliers
// (sorted) strictly beyond them.
export function fiveNumberSummary(values) {
  const v = Array.from(values).sort((a, b) => a - b),
    n = v.length;
  if (!n) throw new Error("fiveNumberSummary: values must be non-empty");
  const q = (p) => {
    const hq = (n - 1) * p,
      lo = Math.floor(hq),
      hi = Math.min(lo + 1, n - 1);
    return v[lo] + (hq - lo) * (v[hi] - v[lo]);
  };
  const q1 = q(0.25),
    median = q(0.5),
    q3 = q(0.75),
    iqr = q3 - q1;
  const lowerFence = q1 - 1.5 * iqr,
    upperFence = q3 + 1.5 * iqr;
  const inside = v.filter((x) => x >= lowerFence && x <= upperFence);
  return {
    min: v[0],
    q1,
    median,
    q3,
    max: v[n - 1],
    iqr,
    lowerFence,
    upperFence,
    whiskerLow: inside[0],
    whiskerHigh: inside[inside.length - 1],
    outliers: v.filter((x) => x < lowerFence || x > upperFence),
  };
}
// Empirical CDF as lessonkit.metrics.ecdf: sorted values x and F = k / N at the k-th.
export function ecdf(values) {
  const x = Array.from(values).sort((a, b) => a - b),
    n = x.length;
  return { x, F: x.map((_, i) => (i + 1) / n) };
}
// Trailing moving average over `w` samples (shorter at the start).
export function movingAverage(a, w) {
  const out = new Float64Array(a.length);
  let s = 0;
  for (let i = 0; i < a.length; i++) {
    s += a[i];
    if (i >= w) s -= a[i - w];
    out[i] = s / Math.min(i + 1, w);
  }
  return out;
}
export function histogram(values, lo, hi, bins) {
  const counts = new Array(bins).fill(0),
    width = (hi - lo) / bins;
  let over = 0;
  for (const v of values) {
    if (v >= hi) {
      over++;
      continue;
    }
    if (v < lo) continue;
    counts[Math.min(bins - 1, Math.floor((v - lo) / width))]++;
  }
  return { edges: Array.from({ length: bins + 1 }, (_, i) => lo + i * width), counts, over, width };
}

// ---------------------------------------------------------------- SVG string helpers
export function esc(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
}
export function fmt(v, d = 2) {
  return Number.isFinite(v) ? v.toFixed(d) : "–";
}
// Linear and log scales: f(v) maps data to pixels.
export function scaleLinear(d0, d1, r0, r1) {
  const k = (r1 - r0) / (d1 - d0);
  return (v) => r0 + (v - d0) * k;
}
export function scaleLog(d0, d1, r0, r1) {
  const l0 = Math.log10(d0),
    k = (r1 - r0) / (Math.log10(d1) - l0);
  return (v) => r0 + (Math.log10(Math.max(v, d0 * 1e-3)) - l0) * k;
}
export function niceTicks(lo, hi, count = 5) {
  const span = hi - lo,
    step0 = span / count,
    mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => span / s <= count) || 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step)
    out.push(Math.abs(v) < 1e-12 * span ? 0 : v);
  return out;
}
export function svgOpen(width, height, label) {
  return `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${width} ${height}" width="100%" role="img" aria-label="${esc(label)}"><title>${esc(label)}</title>`;
}
// Opening tag of an overlay layer (see `figure`): same viewBox as its base, hidden from screen readers
// (the base's label describes the figure).
export function svgLayer(width, height) {
  return `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${width} ${height}" width="100%" aria-hidden="true">`;
}
export function text(
  x,
  y,
  s,
  { anchor = "start", size = 12, fill = PALETTE.ink, weight = "normal", cls = "", rotate = 0 } = {},
) {
  const tr = rotate ? ` transform="rotate(${rotate} ${x.toFixed(1)} ${y.toFixed(1)})"` : "";
  return `<text x="${x.toFixed(1)}" y="${y.toFixed(1)}" text-anchor="${anchor}" font-size="${size}" fill="${fill}" font-weight="${weight}"${cls ? ` class="${cls}"` : ""}${tr}>${esc(s)}</text>`;
}
// Axes box: frame, ticks with labels, axis titles. box = {left, top, width, height}; x, y scales.
export function axes({
  box,
  x,
  y,
  xTicks = [],
  yTicks = [],
  xLabel = "",
  yLabel = "",
  xFmt = (v) => String(+v.toFixed(6)),
  yFmt = (v) => String(+v.toFixed(6)),
  grid = true,
  size = 11,
}) {
  const { left, top, width, height } = box,
    bottom = top + height,
    right = left + width;
  let s = `<g class="lk-axes">`;
  if (grid)
    for (const t of yTicks)
      s += `<line x1="${left}" x2="${right}" y1="${y(t).toFixed(1)}" y2="${y(t).toFixed(1)}" stroke="${NEUTRALS.grid}"/>`;
  s += `<rect x="${left}" y="${top}" width="${width}" height="${height}" fill="none" stroke="${PALETTE.ink}" stroke-width="1"/>`;
  for (const t of xTicks) {
    const px = x(t).toFixed(1);
    s += `<line x1="${px}" x2="${px}" y1="${bottom}" y2="${bottom + 4}" stroke="${PALETTE.ink}"/>${text(+px, bottom + 5 + size, xFmt(t), { anchor: "middle", size })}`;
  }
  for (const t of yTicks) {
    const py = y(t).toFixed(1);
    s += `<line x1="${left - 4}" x2="${left}" y1="${py}" y2="${py}" stroke="${PALETTE.ink}"/>${text(left - 6, +py + size / 3, yFmt(t), { anchor: "end", size })}`;
  }
  if (xLabel) s += text(left + width / 2, bottom + 10 + 2 * size, xLabel, { anchor: "middle", size: size + 1 });
  if (yLabel)
    s += text(Math.max(left - 4 * size, size + 3), top + height / 2, yLabel, {
      anchor: "middle",
      size: size + 1,
      rotate: -90,
    });
  return `${s}</g>`;
}
export function polyline(points, { stroke = PALETTE.ink, width = 1.5, dash = "", opacity = 1, cls = "" } = {}) {
  const d = points.map(([px, py]) => `${px.toFixed(1)},${py.toFixed(1)}`).join(" ");
  const extra =
    (dash ? ` stroke-dasharray="${dash}"` : "") +
    (opacity < 1 ? ` stroke-opacity="${opacity}"` : "") +
    (cls ? ` class="${cls}"` : "");
  return `<polyline points="${d}" fill="none" stroke="${stroke}" stroke-width="${width}" stroke-linejoin="round"${extra}/>`;
}
// Many dots as one path of zero-length round-capped segments (much faster than one <circle> each).
export function dots(points, { r = 2.5, fill = PALETTE.ink, opacity = 1, cls = "" } = {}) {
  if (!points.length) return "";
  const d = points.map(([px, py]) => `M${px.toFixed(1)} ${py.toFixed(1)}h0`).join("");
  return `<path d="${d}" stroke="${fill}" stroke-width="${2 * r}" stroke-linecap="round" fill="none"${opacity < 1 ? ` stroke-opacity="${opacity}"` : ""}${cls ? ` class="${cls}"` : ""}/>`;
}
export function rect(x0, y0, x1, y1, { fill = PALETTE.band, opacity = 1, stroke = "none", cls = "" } = {}) {
  const x = Math.min(x0, x1),
    y = Math.min(y0, y1);
  return (
    `<rect x="${x.toFixed(1)}" y="${y.toFixed(1)}" width="${Math.abs(x1 - x0).toFixed(1)}" height="${Math.abs(y1 - y0).toFixed(1)}" ` +
    `fill="${fill}"${opacity < 1 ? ` fill-opacity="${opacity}"` : ""} stroke="${stroke}"${cls ? ` class="${cls}"` : ""}/>`
  );
}
// Ellipse {v : v^T P^{-1} v = k^2} around (cx, cy) in pixels; sx, sy = pixels per data unit (y axis is
// flipped on screen, so the off-diagonal changes sign). Eigen-decomposition of the 2x2 pixel covariance.
export function ellipseFromCov(
  cx,
  cy,
  P,
  k,
  sx,
  sy,
  { stroke = PALETTE.ink, width = 1, fill = "none", opacity = 1, dash = "", cls = "" } = {},
) {
  const a = sx * sx * P[0][0],
    b = -sx * sy * P[0][1],
    d = sy * sy * P[1][1];
  const m = (a + d) / 2,
    r = Math.hypot((a - d) / 2, b);
  const l1 = m + r,
    l2 = Math.max(m - r, 0);
  const ang = (0.5 * Math.atan2(2 * b, a - d) * 180) / Math.PI;
  return (
    `<ellipse cx="${cx.toFixed(1)}" cy="${cy.toFixed(1)}" rx="${(k * Math.sqrt(l1)).toFixed(2)}" ` +
    `ry="${(k * Math.sqrt(l2)).toFixed(2)}" transform="rotate(${ang.toFixed(2)} ${cx.toFixed(1)} ${cy.toFixed(1)})" ` +
    `fill="${fill}" stroke="${stroke}" stroke-width="${width}"${opacity < 1 ? ` fill-opacity="${opacity}"` : ""}${dash ? ` stroke-dasharray="${dash}"` : ""}${cls ? ` class="${cls}"` : ""}/>`
  );
}
// Legend rows: [[colour, label, kind("line" | "dot")], ...] drawn from (x, y) downwards.
export function legend(x, y, rows, size = 11) {
  let s = "";
  rows.forEach(([colour, label, kind], i) => {
    const yy = y + i * (size + 5);
    s +=
      kind === "dot"
        ? `<circle cx="${x + 8}" cy="${yy - 4}" r="3.5" fill="${colour}"/>`
        : `<line x1="${x}" x2="${x + 16}" y1="${yy - 4}" y2="${yy - 4}" stroke="${colour}" stroke-width="2.5"/>`;
    s += text(x + 22, yy, label, { size });
  });
  return s;
}

// One horizontal legend row at baseline y: items [[colour, label, "line" | "dot"], ...].
export function legendRow(x, y, items) {
  let s = "",
    xx = x;
  for (const [col, label, kind] of items) {
    s +=
      kind === "dot"
        ? `<circle cx="${xx + 8}" cy="${y - 4}" r="3.5" fill="${col}"/>`
        : `<line x1="${xx}" x2="${xx + 16}" y1="${y - 4}" y2="${y - 4}" stroke="${col}" stroke-width="2.5"/>`;
    s += text(xx + 22, y, label, { size: 11 });
    xx += 40 + 6.5 * label.length;
  }
  return s;
}

// How many ticks fit along an axis `px` CSS pixels long with about `spacing` pixels between labels.
export function tickCount(px, spacing = 70, min = 2, max = 10) {
  return Math.max(min, Math.min(max, Math.floor(px / spacing)));
}

// ---------------------------------------------------------------- responsive figures
// Every plot is its own <svg> inside its own <div class="lk-figure">, drawn in CSS pixels: the SVG's
// viewBox is as wide as the container measured on screen, so one user unit is one CSS pixel, a
// `size: 11` label is 11 px on a phone and on a desktop, and the drawing function lays the plot out for
// the width it is given (fewer ticks, a taller-than-wide panel, a legend that wraps). Side-by-side plots
// go in a `<div class="lk-row">`: side by side when the row is at least 560 px wide, stacked below that
// (lessonkit.css). A ResizeObserver re-draws a
// figure (on the next animation frame) when its width changes: window resizes, a JupyterLab cell that
// was not attached yet, a scrollbar appearing.
//
//   const fig = figure(row, { cls: "lk-track", draw: (W) => svgOpen(W, 300, "label") + ... + "</svg>" });
//   fig.update();           // call from the widget's redraw(); draw() reads the widget's current state
//
// `draw(W)` returns the SVG markup for width W (CSS px). Before the element has a width (not attached
// yet) it is drawn at `fallbackWidth`. Keep text >= 11 user units (tests check >= 10 CSS px).
// `draw(W)` may instead return layers, [base, overlay, ...]: full <svg> strings with the same viewBox,
// stacked on top of each other; only a layer whose markup changed is re-parsed, so put what moves often
// (a cursor, a marker, the one curve a slider drives) in an overlay over the static axes and data.
export function figure(parent, { cls = "", draw, fallbackWidth = 640, label = "" }) {
  const el = h("div", { class: `lk-figure ${cls}`.trim() });
  if (label) el.dataset.figure = label;
  parent.append(el);
  let measured = 0,
    drawn = 0,
    pending = false;
  const fig = {
    el,
    width() {
      if (!measured) measured = Math.floor(el.clientWidth || 0); // once; afterwards the observer updates it
      return measured || fallbackWidth;
    },
    update() {
      const w = fig.width(),
        out = draw(w);
      drawn = w;
      if (typeof out === "string") {
        if (el.lkLayers) {
          el.lkLayers = null;
          el.lkHtml = null;
        }
        setHtml(el, out);
        return;
      }
      // layers [base, overlay, ...]: each a full <svg> with the same viewBox, stacked; a layer whose
      // markup did not change is not touched (e.g. a moving cursor over a static plot)
      if (!el.lkLayers || el.lkLayers.length !== out.length) {
        el.lkLayers = out.map(() => h("div", { class: "lk-layer" }));
        el.lkHtml = null;
        el.replaceChildren(...el.lkLayers);
        el.classList.add("lk-layered");
      }
      out.forEach((markup, i) => {
        setHtml(el.lkLayers[i], markup);
      });
    },
    disconnect() {},
  };
  if (typeof ResizeObserver !== "undefined") {
    const ro = new ResizeObserver((entries) => {
      const w = Math.floor(entries[entries.length - 1].contentRect.width);
      if (!w) return;
      measured = w;
      if (w === drawn || pending) return;
      pending = true;
      requestAnimationFrame(() => {
        pending = false;
        if (measured !== drawn) fig.update();
      });
    });
    ro.observe(el);
    fig.disconnect = () => ro.disconnect();
  }
  return fig;
}

// Replace an element's markup only when it changed (re-parsing identical SVG/HTML is the costly part).
export function setHtml(el, html) {
  if (el.lkHtml === html) return false;
  el.innerHTML = html;
  el.lkHtml = html;
  return true;
}

// Legend as HTML (wraps on narrow screens, text at the widget's font size): items
// [[colour, label, "line" | "dot" | "dash" | "box"], ...].
export function legendHtml(items, cls = "") {
  const key = { line: "lk-key-line", dot: "lk-key-dot", dash: "lk-key-dash", box: "lk-key-box" };
  return `<div class="lk-legend${cls ? ` ${cls}` : ""}">${items
    .map(
      ([col, label, kind = "line"]) =>
        `<span class="lk-key"><i class="${key[kind] || key.line}" style="--lk-key:${col}"></i>${esc(label)}</span>`,
    )
    .join("")}</div>`;
}

// ---------------------------------------------------------------- DOM: root and native controls
let _uid = 0;
export function uid(prefix) {
  _uid += 1;
  return `${prefix}-${_uid}-${Math.floor(Math.random() * 1e6).toString(36)}`;
}
export function h(tag, attrs = {}, children = []) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "text") e.textContent = v;
    else if (k === "class") e.className = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}
// Root element required by the widget contract: <div class="lessonkit-widget" data-widget=NAME>.
// `data-lm-suppress-shortcuts` asks JupyterLab (Lumino) to leave the keys pressed inside an element alone.
// Lumino matches a shortcut's selector from the event's target upwards and stops at the first element with
// the attribute, and notebook command-mode bindings (ArrowLeft/Right/Up/Down) match the focused element
// itself (".jp-Notebook.jp-mod-commandMode ... :focus"), so every control carries it as well as the root:
// the arrow keys then move a focused slider (tests/widgets/test_jupyterlab.py).
const KEYS_TO_CONTROL = { "data-lm-suppress-shortcuts": "true" };
// The widget's root.
export function makeRoot(el, name, title) {
  const root = h("div", {
    class: "lessonkit-widget",
    "data-widget": name,
    role: "group",
    "aria-label": title,
    ...KEYS_TO_CONTROL,
  });
  root.append(h("div", { class: "lk-title", text: title }));
  el.replaceChildren(root);
  return root;
}
// Range slider with a <label> and a live <output>. `toSlider`/`fromSlider` map model values to the
// slider's own scale (e.g. log10 for dials spanning decades).
// A trait's range {min, max} (TRAIT_RANGES) as the range of a log10 slider.
export function logRange({ min, max }) {
  return { min: Math.log10(min), max: Math.log10(max) };
}
export function rangeControl(
  parent,
  { name, label, min, max, step, value, format = (v) => String(v), toSlider = (v) => v, fromSlider = (v) => v },
) {
  const id = uid(`lk-${name}`);
  const wrap = h("div", { class: "lk-control lk-range" });
  const lab = h("label", { for: id, text: label });
  const input = h("input", {
    id,
    type: "range",
    min: String(min),
    max: String(max),
    step: String(step),
    name,
    "data-control": name,
    ...KEYS_TO_CONTROL,
  });
  const out = h("output", { for: id, "aria-live": "off" });
  wrap.append(lab, input, out);
  parent.append(wrap);
  const ctl = {
    input,
    get: () => fromSlider(parseFloat(input.value)),
    set(v) {
      input.value = String(toSlider(v));
      out.textContent = format(v);
      input.setAttribute("aria-valuetext", format(v));
    },
  };
  ctl.set(value);
  return ctl;
}
export function checkboxControl(parent, { name, label, checked }) {
  const id = uid(`lk-${name}`);
  const wrap = h("div", { class: "lk-control lk-check" });
  const input = h("input", { id, type: "checkbox", name, "data-control": name, ...KEYS_TO_CONTROL });
  input.checked = !!checked;
  wrap.append(input, h("label", { for: id, text: label }));
  parent.append(wrap);
  return {
    input,
    get: () => input.checked,
    set(v) {
      input.checked = !!v;
    },
  };
}
export function selectControl(parent, { name, label, options, value }) {
  const id = uid(`lk-${name}`);
  const wrap = h("div", { class: "lk-control lk-select" });
  const sel = h("select", { id, name, "data-control": name, ...KEYS_TO_CONTROL });
  for (const [v, t] of options) sel.append(h("option", { value: v, text: t }));
  sel.value = value;
  wrap.append(h("label", { for: id, text: label }), sel);
  parent.append(wrap);
  return {
    input: sel,
    get: () => sel.value,
    set(v) {
      sel.value = v;
    },
  };
}
export function buttonControl(parent, { name, label }) {
  const b = h("button", {
    type: "button",
    class: "lk-button",
    name,
    "data-control": name,
    ...KEYS_TO_CONTROL,
    text: label,
  });
  parent.append(b);
  return b;
}
// Write several model values, then save once (one round trip to the kernel in JupyterLab).
export function setAndSave(model, values) {
  for (const [k, v] of Object.entries(values)) model.set(k, v);
  model.save_changes();
}
