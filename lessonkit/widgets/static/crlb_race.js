// crlb_race (Chapter 4): N samples z_i = a + v_i, v_i ~ N(0, sigma^2), of a constant a (volts).
// Fisher information I = N / sigma^2 is minus the curvature of the log-likelihood
// l(a) = -N (a - zbar)^2 / (2 sigma^2) + const; the Cramer-Rao bound is CRLB = sigma^2 / N.
// Three unbiased estimators race towards it as N grows: the sample mean (efficient, variance
// sigma^2 / N), the mean of the first 10 samples (variance sigma^2 / min(N, 10)) and the sample median
// (variance -> pi sigma^2 / (2 N), efficiency -> 2 / pi = 0.637). Their variances are Monte Carlo over
// `datasets` simulated data sets (common random numbers: data set j's first N samples for every N).
import {
  TRAIT_RANGES,
  WIDGET_CONSTANTS,
  PALETTE,
  makeRng,
  svgOpen,
  axes,
  dots,
  polyline,
  rect,
  scaleLinear,
  scaleLog,
  niceTicks,
  tickCount,
  text,
  fmt,
  makeRoot,
  h,
  figure,
  legendHtml,
  rangeControl,
  buttonControl,
  setAndSave,
} from "./lessonkit_core.js";

// the constant being estimated (V), the sample sizes of the race and the estimators:
// lessonkit/widgets/crlb_race.py via _constants.js
export const { TRUE_VALUE, N_GRID, ESTIMATORS } = WIDGET_CONSTANTS.crlb_race;
export const ASYMPTOTE_MEDIAN = 2 / Math.PI;

// Standard-normal draws, data set j's sample i at [j * nMax + i].
export function raceDraws(seed, datasets, nMax) {
  return makeRng(seed).normals(datasets * nMax);
}

// k-th smallest (0-based) of a[0..n) in place (Hoare quickselect).
function select(a, n, k) {
  let lo = 0,
    hi = n - 1;
  while (lo < hi) {
    const pivot = a[(lo + hi) >> 1];
    let i = lo,
      j = hi;
    while (i <= j) {
      while (a[i] < pivot) i++;
      while (a[j] > pivot) j--;
      if (i <= j) {
        const t = a[i];
        a[i] = a[j];
        a[j] = t;
        i++;
        j--;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else return a[k];
  }
  return a[k];
}

// The median of x[0..n): the middle order statistic, or the mean of the two middle ones (numpy's rule).
export function median(x, n = x.length, scratch = new Float64Array(n)) {
  for (let i = 0; i < n; i++) scratch[i] = x[i];
  if (n % 2 === 1) return select(scratch, n, (n - 1) >> 1);
  const hiMid = select(scratch, n, n >> 1);
  let loMid = -Infinity;
  for (let i = 0; i < n >> 1; i++) if (scratch[i] > loMid) loMid = scratch[i]; // max of the lower half
  return 0.5 * (loMid + hiMid);
}

// The three estimates from the first n samples of one data set x.
export function estimates(x, n, scratch) {
  let s = 0,
    s10 = 0;
  const n10 = Math.min(n, 10);
  for (let i = 0; i < n; i++) {
    s += x[i];
    if (i < n10) s10 += x[i];
  }
  return { mean: s / n, first10: s10 / n10, median: median(x, n, scratch) };
}

// Population variance (numpy's var, ddof = 0).
export function variance(a) {
  let m = 0;
  for (const v of a) m += v;
  m /= a.length;
  let s = 0;
  for (const v of a) s += (v - m) * (v - m);
  return s / a.length;
}

// Monte Carlo variances of the three estimators at sample size n, for sigma = 1 (they scale as sigma^2).
export function raceVariances(draws, datasets, nMax, n) {
  const mean = new Float64Array(datasets),
    f10 = new Float64Array(datasets),
    med = new Float64Array(datasets);
  const scratch = new Float64Array(n);
  for (let j = 0; j < datasets; j++) {
    const e = estimates(draws.subarray(j * nMax, j * nMax + n), n, scratch);
    mean[j] = e.mean;
    f10[j] = e.first10;
    med[j] = e.median;
  }
  return { mean: variance(mean), first10: variance(f10), median: variance(med) };
}

export function crlb(n, sigma) {
  return (sigma * sigma) / n;
}
export function fisherInformation(n, sigma) {
  return n / (sigma * sigma);
}
export function efficiency(bound, v) {
  return bound / v;
}

// Gaussian log-likelihood of a for data z (sum of log N(z_i; a, sigma^2)).
export function logLikelihood(a, z, sigma) {
  let s = 0;
  for (const zi of z) s += -0.5 * ((zi - a) / sigma) ** 2;
  return s - z.length * (Math.log(sigma) + 0.5 * Math.log(2 * Math.PI));
}

// Second difference of the log-likelihood at a (equals -N / sigma^2 for every a: the curve is a parabola).
export function curvature(a, z, sigma, h = 1e-3) {
  return (logLikelihood(a + h, z, sigma) - 2 * logLikelihood(a, z, sigma) + logLikelihood(a - h, z, sigma)) / (h * h);
}

// Running median of a stream (two heaps: a max-heap of the lower half, a min-heap of the upper half);
// after every push, median() equals numpy.median of everything pushed so far.
export function runningMedian(capacity) {
  const lo = new Float64Array(capacity),
    hi = new Float64Array(capacity);
  let nl = 0,
    nh = 0;
  const up = (a, i, less) => {
    while (i > 0) {
      const p = (i - 1) >> 1;
      if (!less(a[i], a[p])) break;
      const t = a[i];
      a[i] = a[p];
      a[p] = t;
      i = p;
    }
  };
  const down = (a, n, less) => {
    let i = 0;
    for (;;) {
      const l = 2 * i + 1,
        r = l + 1;
      let m = i;
      if (l < n && less(a[l], a[m])) m = l;
      if (r < n && less(a[r], a[m])) m = r;
      if (m === i) return;
      const t = a[i];
      a[i] = a[m];
      a[m] = t;
      i = m;
    }
  };
  const gt = (x, y) => x > y,
    lt = (x, y) => x < y;
  const popLo = () => {
    const top = lo[0];
    lo[0] = lo[--nl];
    down(lo, nl, gt);
    return top;
  };
  const popHi = () => {
    const top = hi[0];
    hi[0] = hi[--nh];
    down(hi, nh, lt);
    return top;
  };
  return {
    reset() {
      nl = 0;
      nh = 0;
    },
    push(x) {
      if (nl === 0 || x <= lo[0]) {
        lo[nl] = x;
        up(lo, nl++, gt);
      } else {
        hi[nh] = x;
        up(hi, nh++, lt);
      }
      if (nl > nh + 1) {
        const v = popLo();
        hi[nh] = v;
        up(hi, nh++, lt);
      } else if (nh > nl) {
        const v = popHi();
        lo[nl] = v;
        up(lo, nl++, gt);
      }
    },
    median() {
      return nl > nh ? lo[0] : 0.5 * (lo[0] + hi[0]);
    },
  };
}

// Monte Carlo variances (sigma = 1) of the three estimators at EVERY N = 1..nMax in one pass over the
// draws: prefix sums for the means, a running median per data set. Returns Float64Arrays indexed by N.
export function raceTable(draws, datasets, nMax) {
  const acc = {};
  for (const e of ESTIMATORS) acc[e] = [new Float64Array(nMax + 1), new Float64Array(nMax + 1)];
  const rm = runningMedian(nMax);
  for (let j = 0; j < datasets; j++) {
    rm.reset();
    let s = 0,
      f10 = 0;
    const off = j * nMax;
    for (let n = 1; n <= nMax; n++) {
      const x = draws[off + n - 1];
      s += x;
      if (n <= 10) f10 = s / n;
      rm.push(x);
      const m = s / n,
        md = rm.median();
      acc.mean[0][n] += m;
      acc.mean[1][n] += m * m;
      acc.first10[0][n] += f10;
      acc.first10[1][n] += f10 * f10;
      acc.median[0][n] += md;
      acc.median[1][n] += md * md;
    }
  }
  const out = {};
  for (const e of ESTIMATORS) {
    const v = new Float64Array(nMax + 1).fill(NaN);
    for (let n = 1; n <= nMax; n++) {
      const mu = acc[e][0][n] / datasets;
      v[n] = Math.max(acc[e][1][n] / datasets - mu * mu, 0);
    }
    out[e] = v;
  }
  return out;
}

// The race for one seed: draws and the variance table, looked up by N.
export function makeRace(seed, datasets, nMax) {
  const draws = raceDraws(seed, datasets, nMax),
    table = raceTable(draws, datasets, nMax);
  const at = (n) => ({ mean: table.mean[n], first10: table.first10[n], median: table.median[n] });
  return { draws, datasets, nMax, at, grid: N_GRID.filter((n) => n <= nMax) };
}

// ---------------------------------------------------------------- drawing
const FS = 13;
const COLOUR = { mean: PALETTE.honest, first10: PALETTE.overconfident, median: PALETTE.underconfident };
const NAME = { mean: "sample mean", first10: "mean of first 10", median: "median" };

function likelihoodSvg({ n, sigma, z }, VW = 400) {
  const narrow = VW < 480,
    H = narrow ? 258 : 244,
    box = { left: 52, top: narrow ? 56 : 44, width: VW - 66, height: 160 };
  const zbar = z.reduce((s, v) => s + v, 0) / n,
    info = fisherInformation(n, sigma);
  const x = scaleLinear(TRUE_VALUE - 4, TRUE_VALUE + 4, box.left, box.left + box.width);
  const y = scaleLinear(-6, 0.3, box.top + box.height, box.top);
  const lmax = logLikelihood(zbar, z, sigma);
  let s = svgOpen(VW, H, `Log-likelihood of a for N = ${n} samples with sigma = ${sigma} V: curvature ${-info}`);
  s += text(box.left, 14, `Log-likelihood, N = ${n}, σ = ${fmt(sigma, 2)} V`, { size: FS, weight: "bold" });
  const half = 1 / Math.sqrt(info); // l drops by 1/2 at zbar +- 1/sqrt(I)
  const clampX = (v) => Math.max(box.left, Math.min(box.left + box.width, v));
  s += rect(clampX(x(zbar - half)), box.top, clampX(x(zbar + half)), box.top + box.height, {
    fill: PALETTE.band,
    opacity: 0.6,
  });
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(TRUE_VALUE - 4, TRUE_VALUE + 4, tickCount(box.width, 40)),
    yTicks: [-6, -4, -2, 0],
    xLabel: "candidate value a (V)",
    yLabel: "",
    size: 12,
  });
  const pts = [];
  for (let i = 0; i <= 160; i++) {
    const a = TRUE_VALUE - 4 + (8 * i) / 160,
      l = logLikelihood(a, z, sigma) - lmax;
    if (l >= -6.2) pts.push([x(a), y(l)]);
  }
  s += polyline(pts, { stroke: PALETTE.honest, width: 2.2, cls: "lk-loglik-curve" });
  s += `<line x1="${x(TRUE_VALUE).toFixed(1)}" x2="${x(TRUE_VALUE).toFixed(1)}" y1="${box.top}" y2="${box.top + box.height}" stroke="${PALETTE.truth}" stroke-width="2"/>`;
  if (x(zbar) >= box.left && x(zbar) <= box.left + box.width) s += dots([[x(zbar), y(0)]], { r: 4, fill: PALETTE.ink });
  const curv = `curvature −N/σ² = ${fmt(-info, 3)} V⁻²`,
    width = `1/√I = ${fmt(half, 3)} V (shaded)`;
  if (VW >= 480) s += text(box.left, 32, `${curv}; ${width}`, { size: 12, cls: "lk-curvature" });
  else s += text(box.left, 31, curv, { size: 12, cls: "lk-curvature" }) + text(box.left, 46, width, { size: 12 });
  return `${s}</svg>${legendHtml([
    [PALETTE.honest, "l(a) − max"],
    [PALETTE.truth, "true a"],
    [PALETTE.ink, "peak: sample mean"],
  ])}`;
}

function varianceSvg(race, n, sigma, VW = 400) {
  const H = 240,
    box = { left: 62, top: 30, width: VW - 78, height: 170 };
  const s2 = sigma * sigma;
  const x = scaleLog(1, race.nMax, box.left, box.left + box.width);
  const v0 = 10 ** Math.floor(Math.log10(s2 / (race.nMax * 1.6))),
    v1 = 10 ** Math.ceil(Math.log10(s2 * 2));
  const y = scaleLog(v0, v1, box.top + box.height, box.top);
  let s = svgOpen(VW, H, "Variance of three estimators against the CRLB floor as N grows");
  s += text(box.left, 14, "Variance vs N, against the floor σ²/N", { size: FS, weight: "bold" });
  const decades = [];
  for (let v = v0; v <= v1 * 1.001; v *= 10) decades.push(+v.toPrecision(1));
  s += axes({
    box,
    x,
    y,
    xTicks: [1, 10, 100].filter((v) => v <= race.nMax),
    yTicks: decades,
    xLabel: "samples N (log)",
    yLabel: "variance (V²)",
    yFmt: (v) => (v >= 0.001 ? String(v) : v.toExponential(0).replace("e-", "e−")),
    size: 12,
  });
  const floor = [];
  for (let i = 0; i <= 40; i++) {
    const nn = race.nMax ** (i / 40);
    floor.push([x(nn), y(s2 / nn)]);
  }
  s += polyline(floor, { stroke: PALETTE.ink, width: 2.2, dash: "6 4", cls: "lk-crlb" });
  const shown = race.grid.filter((g) => g <= n);
  if (!shown.includes(n)) shown.push(n);
  for (const e of ESTIMATORS) {
    const pts = shown.map((g) => [x(g), y(s2 * race.at(g)[e])]);
    s += polyline(pts, { stroke: COLOUR[e], width: 1.8, cls: `lk-var-${e}` });
    s += dots([pts[pts.length - 1]], { r: 4, fill: COLOUR[e] });
  }
  s += `<line x1="${x(n).toFixed(1)}" x2="${x(n).toFixed(1)}" y1="${box.top}" y2="${box.top + box.height}" stroke="${PALETTE.measurement}" stroke-dasharray="3 3"/>`;
  return `${s}</svg>${legendHtml([
    [PALETTE.ink, "CRLB σ²/N", "dash"],
    [COLOUR.mean, "mean"],
    [COLOUR.first10, "first 10"],
    [COLOUR.median, "median"],
  ])}`;
}

function efficiencySvg(race, n, VW = 400) {
  const H = 230,
    box = { left: 52, top: 30, width: VW - 68, height: 160 };
  const x = scaleLog(1, race.nMax, box.left, box.left + box.width),
    y = scaleLinear(0, 1.2, box.top + box.height, box.top);
  let s = svgOpen(VW, H, "Efficiency CRLB / variance of each estimator against N, with the median's 2/pi asymptote");
  s += text(box.left, 14, "Efficiency = CRLB / variance", { size: FS, weight: "bold" });
  s += axes({
    box,
    x,
    y,
    xTicks: [1, 10, 100].filter((v) => v <= race.nMax),
    yTicks: [0, 0.2, 0.4, 0.6, 0.8, 1, 1.2],
    xLabel: "samples N (log)",
    size: 12,
  });
  for (const [v, dash, col, cls] of [
    [1, "", PALETTE.ink, "lk-eff-one"],
    [ASYMPTOTE_MEDIAN, "6 4", COLOUR.median, "lk-asymptote"],
  ]) {
    s +=
      `<line class="${cls}" x1="${box.left}" x2="${box.left + box.width}" y1="${y(v).toFixed(1)}" ` +
      `y2="${y(v).toFixed(1)}" stroke="${col}" stroke-width="1.2"${dash ? ` stroke-dasharray="${dash}"` : ""}/>`;
  }
  s += text(box.left + box.width - 4, y(ASYMPTOTE_MEDIAN) + 16, "2/π ≈ 0.637", {
    anchor: "end",
    size: 12,
    fill: COLOUR.median,
  });
  const shown = race.grid.filter((g) => g <= n);
  if (!shown.includes(n)) shown.push(n);
  for (const e of ESTIMATORS) {
    const pts = shown.map((g) => [x(g), y(Math.min(1.2, 1 / race.at(g)[e] / g))]);
    s += polyline(pts, { stroke: COLOUR[e], width: 1.8, cls: `lk-eff-${e}` });
    s += dots([pts[pts.length - 1]], { r: 4, fill: COLOUR[e] });
  }
  s += `<line x1="${x(n).toFixed(1)}" x2="${x(n).toFixed(1)}" y1="${box.top}" y2="${box.top + box.height}" stroke="${PALETTE.measurement}" stroke-dasharray="3 3"/>`;
  return `${s}</svg>${legendHtml([
    [COLOUR.mean, "mean"],
    [COLOUR.first10, "first 10"],
    [COLOUR.median, "median"],
  ])}`;
}

function render({ model, el }) {
  const root = makeRoot(el, "crlb_race", "CRLB race: three estimators against the Cramér–Rao floor");
  const controls = h("div", { class: "lk-controls" });
  const nMax = model.get("n_max");
  const nC = rangeControl(controls, {
    name: "n",
    label: "Samples N",
    min: 1,
    max: nMax,
    step: 1,
    value: model.get("n"),
    format: (v) => String(v),
  });
  const sC = rangeControl(controls, {
    name: "sigma",
    label: "Noise σ (V)",
    ...TRAIT_RANGES.crlb_race.sigma,
    step: 0.05,
    value: model.get("sigma"),
    format: (v) => `${v.toFixed(2)} V`,
  });
  const race = buttonControl(controls, { name: "race", label: "Race N from 1" });
  const other = buttonControl(controls, { name: "new_data", label: "Another data set" });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const status = h("div", { class: "lk-readout", "aria-live": "polite" });
  const rows = [0, 1].map(() => h("div", { class: "lk-row" }));
  const note = h("div", { class: "lk-note" });
  root.append(controls, status, ...rows, note);
  let cur = null; // the latest state; the figures draw it at their measured width
  const figs = [
    figure(rows[0], { cls: "lk-loglik", draw: (W) => (cur ? likelihoodSvg(cur, W) : "") }),
    figure(rows[0], { cls: "lk-variance", draw: (W) => (cur ? varianceSvg(cur.race, cur.n, cur.sigma, W) : "") }),
    figure(rows[1], { cls: "lk-efficiency", draw: (W) => (cur ? efficiencySvg(cur.race, cur.n, W) : "") }),
  ];

  let R = null,
    rkey = "",
    anim = null,
    batching = false;
  function redraw() {
    if (batching) return;
    const key = `${model.get("seed")}/${model.get("datasets")}/${nMax}`;
    if (key !== rkey) {
      R = makeRace(model.get("seed"), model.get("datasets"), nMax);
      rkey = key;
    }
    const n = Math.max(1, Math.min(nMax, Math.round(model.get("n")))),
      sigma = model.get("sigma");
    const row0 = model.get("shown_dataset") % R.datasets;
    const z = Array.from(R.draws.subarray(row0 * nMax, row0 * nMax + n), (v) => TRUE_VALUE + sigma * v);
    const v1 = R.at(n),
      s2 = sigma * sigma,
      bound = crlb(n, sigma);
    const vars = {},
      eff = {};
    for (const e of ESTIMATORS) {
      vars[e] = s2 * v1[e];
      eff[e] = efficiency(bound, vars[e]);
    }
    cur = { n, sigma, z, race: R };
    for (const f of figs) f.update();
    const theory = {
      mean: "1",
      first10: `${Math.min(n, 10)}/N = ${fmt(Math.min(n, 10) / n)}`,
      median: `→ 2/π = ${fmt(ASYMPTOTE_MEDIAN, 3)}`,
    };
    status.innerHTML =
      `<span class="lk-stat">CRLB σ²/N <b data-stat="crlb">${fmt(bound, 4)}</b> V² (I = <b data-stat="information">${fmt(fisherInformation(n, sigma), 3)}</b> V⁻²)</span>` +
      ESTIMATORS.map(
        (e) =>
          `<span class="lk-stat" style="border-left-color:${COLOUR[e]}">${NAME[e]}: var ${fmt(vars[e], 4)} V², efficiency <b data-stat="eff_${e}">${fmt(eff[e])}</b> (theory ${theory[e]})</span>`,
      ).join("");
    note.textContent =
      `Variances are Monte Carlo over ${R.datasets} simulated data sets (so the sample ` +
      `mean's efficiency wobbles around 1 by about ±${fmt(100 * Math.sqrt(2 / R.datasets), 0)}%). The mean ` +
      `rides on the floor; the first-10 mean stops improving at N = 10; the median settles near 2/π of the ` +
      `information.`;
    nC.set(n);
    sC.set(sigma);
    setAndSave(model, {
      crlb: bound,
      fisher_information: fisherInformation(n, sigma),
      curvature: curvature(TRUE_VALUE, z, sigma),
      variances: vars,
      efficiency: eff,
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
  function stop() {
    if (anim) {
      cancelAnimationFrame(anim);
      anim = null;
      race.textContent = "Race N from 1";
    }
  }
  function tick() {
    const speed = model.get("speed"),
      n = model.get("n");
    if (speed <= 0 || n >= nMax) {
      stop();
      batch({ n: nMax });
      return;
    }
    batch({ n: Math.min(nMax, n + Math.max(1, Math.round((speed * Math.sqrt(n)) / 4))) });
    anim = requestAnimationFrame(tick);
  }
  nC.input.addEventListener("input", () => {
    stop();
    batch({ n: Math.round(nC.get()) });
  });
  sC.input.addEventListener("input", () => batch({ sigma: sC.get() }));
  race.addEventListener("click", () => {
    if (anim) {
      stop();
      return;
    }
    if (model.get("speed") <= 0) {
      batch({ n: nMax });
      return;
    }
    race.textContent = "Stop";
    batch({ n: 1 });
    anim = requestAnimationFrame(tick);
  });
  other.addEventListener("click", () =>
    batch({ shown_dataset: (model.get("shown_dataset") + 1) % model.get("datasets") }),
  );
  reset.addEventListener("click", () => {
    stop();
    batch(model.get("defaults"));
  });
  const keys = ["n", "sigma", "seed", "datasets", "shown_dataset"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    stop();
    for (const f of figs) f.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
