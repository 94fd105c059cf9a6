// lab (Chapter 8): a 2-D constant-velocity Kalman tracker on a manoeuvring target, with the world's
// noise (R_true, Q_true) and the filter's assumptions (R_f, Q_f) on four dials. State in the core's
// JS_STATE_ORDER (indexed only by IX, IY, IVX, IVY);
// truth x_k = F x_{k-1} + w_k, w_k ~ N(0, Q(q_true)) (the random accelerations are the manoeuvres);
// measurements z_k = [x, y] + v_k, v_k ~ N(0, r_true I). Per step: NEES = e^T P^{-1} e (4 states, needs
// truth) and NIS = y^T S^{-1} y (2 measurements, deployable), windowed averages, chi-square bands.
import {
  WIDGET_CONSTANTS,
  JS_STATE_ORDER,
  IX,
  IY,
  IVX,
  IVY,
  STATE_DIM,
  POSITION_AXES,
  VELOCITY_AXES,
  TRAIT_RANGES,
  logRange,
  PALETTE,
  NEUTRALS,
  makeRng,
  cholesky,
  matVec,
  kfPredict,
  kfUpdate,
  cvModel,
  mahalanobisSquared,
  chi2Band,
  movingAverage,
  svgOpen,
  axes,
  polyline,
  dots,
  ellipseFromCov,
  legendHtml,
  rect,
  scaleLinear,
  scaleLog,
  niceTicks,
  tickCount,
  text,
  fmt,
  makeRoot,
  h,
  uid,
  figure,
  rangeControl,
  checkboxControl,
  selectControl,
  buttonControl,
  setAndSave,
  setHtml,
} from "./lessonkit_core.js";

// initial state and its covariance, from lessonkit/widgets/lab.py (INITIAL_STATE, INITIAL_VARIANCE) by name
const byName = (values) => JS_STATE_ORDER.map((name) => values[name]);
export const X0 = byName(WIDGET_CONSTANTS.lab.INITIAL_STATE);
export const P0 = byName(WIDGET_CONSTANTS.lab.INITIAL_VARIANCE).map((v, i) =>
  JS_STATE_ORDER.map((_, j) => (i === j ? v : 0)),
);

// Standard-normal draws for one seed: initial error (4), process (steps x 4), measurement (steps x 2).
export function labNoise(seed, steps) {
  const rng = makeRng(seed);
  const z0 = Array.from(rng.normals(STATE_DIM));
  const w = Array.from({ length: steps }, () => Array.from(rng.normals(STATE_DIM)));
  const v = Array.from({ length: steps }, () => Array.from(rng.normals(2)));
  return { z0, w, v };
}

export function labTruth(noise, { steps, dt, r_true, q_true }) {
  const { F, Q, H } = cvModel(dt, q_true);
  const Lq = q_true > 0 ? cholesky(Q) : null,
    sr = Math.sqrt(r_true);
  const truth = [],
    meas = [];
  let x = X0.slice();
  for (let k = 0; k < steps; k++) {
    if (k > 0) {
      x = matVec(F, x);
      if (Lq) {
        const w = matVec(Lq, noise.w[k]);
        x = x.map((v, i) => v + w[i]);
      }
    }
    truth.push(x);
    const hx = matVec(H, x);
    meas.push([hx[0] + sr * noise.v[k][0], hx[1] + sr * noise.v[k][1]]); // hx = [x, y] (H's rows)
  }
  return { truth, meas };
}

// Run the filter (assumed r_f, q_f) over the measurements; NEES against the truth, NIS of each update.
// A flat, allocation-free version of kfPredict/kfUpdate for the CV model with H = [I 0], R = r_f I:
// with P = [[A, B], [B^T, C]] in 2x2 blocks (A the positions', C the velocities'; P flat row-major and
// indexed through POSITION_AXES / VELOCITY_AXES), predict is A += dt (B + B^T) + dt^2 C + Qa, B += dt C + Qb,
// C += Qc; update uses S = A + r I, K = [A; B^T] S^{-1} (2x2 Cholesky solves), P -= K S K^T.
// tests/js/lab.test.mjs checks it against the generic kfPredict/kfUpdate (themselves checked vs filterpy).
export function labFilter(noise, truth, meas, { dt, r_f, q_f }) {
  const qa = (q_f * dt ** 3) / 3,
    qb = (q_f * dt ** 2) / 2,
    qc = q_f * dt;
  const L0 = cholesky(P0),
    e0 = matVec(L0, noise.z0);
  const N = STATE_DIM,
    pos = POSITION_AXES,
    vel = VELOCITY_AXES,
    at = (i, j) => N * i + j;
  const x = new Float64Array(N),
    P = new Float64Array(N * N),
    L = new Float64Array(N * N),
    u = new Float64Array(N);
  for (let i = 0; i < N; i++) {
    x[i] = X0[i] + e0[i];
    for (let j = 0; j < N; j++) P[at(i, j)] = P0[i][j];
  }
  const XX = at(IX, IX),
    XY = at(IX, IY),
    YX = at(IY, IX),
    YY = at(IY, IY);
  const T = meas.length,
    est = new Array(T),
    Ppos = new Array(T),
    nees = new Float64Array(T),
    nis = new Float64Array(T);
  const PK = new Float64Array(2 * N); // [A; B^T] columns -> K (N x 2, row-major)
  let se = 0;
  for (let k = 0; k < T; k++) {
    if (k > 0) {
      x[IX] += dt * x[IVX];
      x[IY] += dt * x[IVY];
      // P <- F P F^T + Q, F = [[I, dt I], [0, I]] in the blocks
      for (let i = 0; i < 2; i++)
        for (let j = 0; j < 2; j++) {
          const ia = at(pos[i], pos[j]),
            ib = at(pos[i], vel[j]),
            ibt = at(vel[i], pos[j]),
            ic = at(vel[i], vel[j]);
          const a = P[ia],
            b = P[ib],
            bt = P[ibt],
            c = P[ic];
          P[ia] = a + dt * (b + bt) + dt * dt * c + (i === j ? qa : 0);
          P[ib] = b + dt * c + (i === j ? qb : 0);
          P[ibt] = bt + dt * c + (i === j ? qb : 0);
          P[ic] = c + (i === j ? qc : 0);
        }
    }
    // innovation and its covariance S = H P H^T + R (the A block plus r_f I)
    const y0 = meas[k][0] - x[IX],
      y1 = meas[k][1] - x[IY];
    const s00 = P[XX] + r_f,
      s01 = 0.5 * (P[XY] + P[YX]),
      s11 = P[YY] + r_f;
    const l00 = Math.sqrt(s00),
      l10 = s01 / l00,
      l11 = Math.sqrt(s11 - l10 * l10);
    const w0 = y0 / l00,
      w1 = (y1 - l10 * w0) / l11;
    nis[k] = w0 * w0 + w1 * w1;
    // K = P H^T S^{-1}: solve S k_i = (P H^T)_i for each of the N rows
    for (let i = 0; i < N; i++) {
      const b0 = P[at(i, IX)],
        b1 = P[at(i, IY)];
      const f0 = b0 / l00,
        f1 = (b1 - l10 * f0) / l11;
      const k1 = f1 / l11,
        k0 = (f0 - l10 * k1) / l00;
      PK[2 * i] = k0;
      PK[2 * i + 1] = k1;
    }
    for (let i = 0; i < N; i++) x[i] += PK[2 * i] * y0 + PK[2 * i + 1] * y1;
    // P <- P - K S K^T  (= P - K H P for the optimal gain of this S)
    for (let i = 0; i < N; i++) {
      const ki0 = PK[2 * i],
        ki1 = PK[2 * i + 1];
      const g0 = ki0 * s00 + ki1 * s01,
        g1 = ki0 * s01 + ki1 * s11; // (K S)_i
      for (let j = i; j < N; j++) {
        const v = P[at(i, j)] - (g0 * PK[2 * j] + g1 * PK[2 * j + 1]);
        P[at(i, j)] = v;
        P[at(j, i)] = v;
      }
    }
    // NEES = e^T P^{-1} e with an N x N Cholesky factor (forward substitution only)
    for (let j = 0; j < N; j++) {
      let d = P[at(j, j)];
      for (let m = 0; m < j; m++) d -= L[at(j, m)] * L[at(j, m)];
      const ljj = Math.sqrt(d);
      L[at(j, j)] = ljj;
      for (let i = j + 1; i < N; i++) {
        let s = P[at(i, j)];
        for (let m = 0; m < j; m++) s -= L[at(i, m)] * L[at(j, m)];
        L[at(i, j)] = s / ljj;
      }
    }
    let q = 0;
    const tr = truth[k];
    for (let i = 0; i < N; i++) {
      let s = tr[i] - x[i];
      for (let m = 0; m < i; m++) s -= L[at(i, m)] * u[m];
      u[i] = s / L[at(i, i)];
      q += u[i] * u[i];
    }
    nees[k] = q;
    se += (tr[IX] - x[IX]) ** 2 + (tr[IY] - x[IY]) ** 2;
    est[k] = Array.from(x);
    Ppos[k] = [
      [P[XX], P[XY]],
      [P[YX], P[YY]],
    ];
  }
  return { est, Ppos, nees, nis, rmse: Math.sqrt(se / (2 * T)) };
}

// Reference implementation of labFilter with the generic kfPredict/kfUpdate (slow; for tests).
export function labFilterReference(noise, truth, meas, { dt, r_f, q_f }) {
  const { F, Q, H } = cvModel(dt, q_f);
  const R = [
    [r_f, 0],
    [0, r_f],
  ];
  const e0 = matVec(cholesky(P0), noise.z0);
  let x = X0.map((v, i) => v + e0[i]),
    P = P0;
  const nees = [],
    nis = [],
    est = [];
  for (let k = 0; k < meas.length; k++) {
    if (k > 0) ({ x, P } = kfPredict(x, P, F, Q));
    const up = kfUpdate(x, P, meas[k], H, R);
    ({ x, P } = up);
    nis.push(up.nis);
    nees.push(
      mahalanobisSquared(
        truth[k].map((v, i) => v - x[i]),
        P,
      ),
    );
    est.push(x);
  }
  return { est, nees, nis };
}

// Effective number of independent samples of a correlated series: T / (1 + 2 sum_k rho_k), summing the
// sample autocorrelations rho_k until the first one <= 0 (at most maxLag lags). The NEES of one run is
// strongly correlated in time, so a band for T independent steps would be far too narrow.
export function effectiveSampleSize(a, maxLag = 100) {
  const T = a.length;
  let m = 0;
  for (const v of a) m += v;
  m /= T;
  let c0 = 0;
  for (const v of a) c0 += (v - m) * (v - m);
  if (!(c0 > 0)) return T;
  let tau = 1;
  for (let k = 1; k <= Math.min(maxLag, T - 2); k++) {
    let ck = 0;
    for (let i = k; i < T; i++) ck += (a[i] - m) * (a[i - k] - m);
    const rho = ck / c0;
    if (rho <= 0) break;
    tau += 2 * rho;
  }
  return Math.max(1, T / tau);
}

export function testState(avg, band) {
  return avg > band[1] ? "high" : avg < band[0] ? "low" : "ok";
}

// Regime badge. COMPENSATING when R_f/R_true and Q_f/Q_true are off by the same factor (within 1.5x)
// and that factor is at least 2: the gain, hence the track, is unchanged but P is rescaled. Otherwise
// the tests decide: NIS run average (and NEES when truth is shown) above its band -> OVERCONFIDENT,
// below -> UNDERCONFIDENT, inside -> HONEST.
export function regimeOf({ r_true, q_true, r_f, q_f }, nisState, neesState) {
  const lr = Math.log(r_f / r_true),
    lq = Math.log(q_f / q_true);
  if (Math.abs(lr - lq) < Math.log(1.5) && Math.abs(lr) >= Math.log(2)) return "COMPENSATING";
  const states = neesState ? [nisState, neesState] : [nisState];
  if (states.includes("high")) return "OVERCONFIDENT";
  if (states.includes("low")) return "UNDERCONFIDENT";
  return "HONEST";
}

// The whole computation behind one redraw (no DOM): used by render() and by the Node tests.
// `cache` (optional, an object) keeps the truth and the honest run while only the filter dials move.
export function labCompute(params, noise, cache = null) {
  const key = `${params.steps}/${params.dt}/${params.r_true}/${params.q_true}`;
  let world = cache && cache.noise === noise && cache.key === key ? cache.world : null;
  if (!world) {
    const { truth, meas } = labTruth(noise, params);
    const honest = labFilter(noise, truth, meas, { ...params, r_f: params.r_true, q_f: params.q_true });
    world = { truth, meas, honest };
    if (cache) Object.assign(cache, { noise, key, world });
  }
  const { truth, meas, honest } = world;
  const run = labFilter(noise, truth, meas, params);
  const T = meas.length,
    W = params.window;
  const avg = (a) => a.reduce((s, v) => s + v, 0) / a.length;
  const out = { truth, meas, ...run, rmseHonest: honest.rmse, avgNees: avg(run.nees), avgNis: avg(run.nis) };
  out.bands = {
    nees: { step: chi2Band(4, 1), window: chi2Band(4, W), run: chi2Band(4, effectiveSampleSize(run.nees)) },
    nis: { step: chi2Band(2, 1), window: chi2Band(2, W), run: chi2Band(2, T) },
  };
  out.neesEff = effectiveSampleSize(run.nees);
  out.neesWin = movingAverage(run.nees, W);
  out.nisWin = movingAverage(run.nis, W);
  out.neesState = testState(out.avgNees, out.bands.nees.run);
  out.nisState = testState(out.avgNis, out.bands.nis.run);
  out.regime = regimeOf(params, out.nisState, params.hide_truth ? null : out.neesState);
  return out;
}

const REGIME_COLOUR = {
  HONEST: PALETTE.honest,
  OVERCONFIDENT: PALETTE.overconfident,
  UNDERCONFIDENT: PALETTE.underconfident,
  COMPENSATING: PALETTE.honest,
};
const REGIME_TEXT = {
  HONEST: "assumed noise matches the world: NEES and NIS sit in their bands",
  OVERCONFIDENT: "P too small: NEES/NIS above their bands (gates too tight)",
  UNDERCONFIDENT: "P too large: NEES/NIS below their bands (over-smoothing, lag)",
  COMPENSATING: "R_f and Q_f scaled together: same gain and track, wrong P scale",
};
// the four dials (log sliders over the traits' ranges, TRAIT_RANGES.lab)
const DIALS = [
  ["r_true", "R true (m²)"],
  ["q_true", "Q true (m²/s³)"],
  ["r_f", "R filter (m²)"],
  ["q_f", "Q filter (m²/s³)"],
];
const STATE_WORD = { high: "HIGH", low: "LOW", ok: "in band", off: "hidden" };

// The NEES/NIS lanes' log axis, and the steps whose value lies beyond it (drawn as marks on its edges).
export const LANE_AXIS = [0.01, 1000];
export function offAxis(values, [lo, hi]) {
  const above = [],
    below = [];
  values.forEach((v, k) => {
    if (v > hi) above.push(k);
    else if (v < lo) below.push(k);
  });
  return { above, below };
}

function lane(W, values, win, bands, { title, T, hidden, cls }) {
  const H = 142,
    box = { left: 52, top: 18, width: W - 64, height: 84 };
  const x = scaleLinear(0, T - 1, box.left, box.left + box.width);
  const y = scaleLog(LANE_AXIS[0], LANE_AXIS[1], box.top + box.height, box.top);
  let s = `${svgOpen(W, H, title)}<g class="${cls}" data-hidden="${hidden ? "true" : "false"}">`;
  s += text(W < 480 ? 4 : box.left, 12, title, { size: 12, weight: "bold" });
  if (!hidden)
    s += rect(box.left, y(bands.window[1]), box.left + box.width, y(bands.window[0]), {
      fill: PALETTE.band,
      opacity: 0.9,
    });
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(0, T - 1, tickCount(box.width, 60)),
    yTicks: [0.01, 0.1, 1, 10, 100, 1000],
    xLabel: "step",
    yLabel: "",
    yFmt: (v) => String(v),
  });
  if (hidden) {
    s += rect(box.left + 1, box.top + 1, box.left + box.width - 1, box.top + box.height - 1, { fill: NEUTRALS.hidden });
    const lines =
      box.width < 480
        ? ["NEES hidden: it needs ground truth,", "which a deployed robot does not have"]
        : ["NEES hidden: it needs ground truth, which a deployed robot does not have"];
    lines.forEach((line, i) => {
      s += text(box.left + box.width / 2, box.top + box.height / 2 + 4 + 17 * (i - (lines.length - 1) / 2), line, {
        anchor: "middle",
        size: 13,
        fill: NEUTRALS.muted,
      });
    });
    return `${s}</g></svg>`;
  }
  for (const b of bands.step)
    s += `<line x1="${box.left}" x2="${box.left + box.width}" y1="${y(b).toFixed(1)}" y2="${y(b).toFixed(1)}" stroke="${PALETTE.ink}" stroke-dasharray="3 3" stroke-width="0.8"/>`;
  const inP = [],
    outP = [];
  const clamp = (v) => Math.min(Math.max(v, LANE_AXIS[0] * 1.1), LANE_AXIS[1] * 0.99);
  const off = offAxis(values, LANE_AXIS);
  values.forEach((v, k) => {
    if (v > LANE_AXIS[1] || v < LANE_AXIS[0]) return; // drawn as edge marks below
    (v < bands.step[0] || v > bands.step[1] ? outP : inP).push([x(k), y(v)]);
  });
  s +=
    dots(inP, { r: 1.6, fill: PALETTE.measurement, cls: `${cls}-dots` }) +
    dots(outP, { r: 2, fill: PALETTE.alarm, cls: `${cls}-dots` });
  // values beyond the axis: a triangle on the edge they leave by, and their count
  const top = box.top,
    bottom = box.top + box.height;
  let marks = "";
  for (const k of off.above) marks += `M${x(k).toFixed(1)} ${top + 5}l-3.5 0l3.5 -6l3.5 6z`;
  for (const k of off.below) marks += `M${x(k).toFixed(1)} ${bottom - 5}l-3.5 0l3.5 6l3.5 -6z`;
  if (marks) s += `<path class="${cls}-offaxis" d="${marks}" fill="${PALETTE.alarm}"/>`;
  // their counts sit on the x-axis title's line, clear of the lane's title at any width
  if (off.above.length)
    s += text(box.left + box.width, H - 6, `▲ ${off.above.length} above ${LANE_AXIS[1]}`, {
      anchor: "end",
      size: 11,
      fill: PALETTE.alarm,
      cls: `${cls}-above`,
    });
  if (off.below.length)
    s += text(box.left, H - 6, `▼ ${off.below.length} below ${LANE_AXIS[0]}`, {
      anchor: "start",
      size: 11,
      fill: PALETTE.alarm,
      cls: `${cls}-below`,
    });
  s += polyline(
    Array.from(win, (v, k) => [x(k), y(clamp(v))]),
    { stroke: PALETTE.ink, width: 1.8 },
  );
  return `${s}</g></svg>`;
}

// One track panel W CSS pixels wide (equal aspect): steps `from`..T-1 of truth, measurements, estimate.
function trackPanel(W, c, p, from, clipId, withEllipses, title) {
  const box = { left: 52, top: 22, width: W - 62, height: 0 };
  const T = p.steps,
    colour = REGIME_COLOUR[c.regime],
    k95 = Math.sqrt(5.991464547107979);
  let x0 = Infinity,
    x1 = -Infinity,
    y0 = Infinity,
    y1 = -Infinity;
  for (const pts of [c.truth, c.est])
    for (let i = from; i < T; i++) {
      const q = pts[i];
      x0 = Math.min(x0, q[IX]);
      x1 = Math.max(x1, q[IX]);
      y0 = Math.min(y0, q[IY]);
      y1 = Math.max(y1, q[IY]);
    }
  // equal aspect: as tall as the data needs at this width, within [140, 260] px
  box.height = Math.round(Math.min(260, Math.max(140, (box.width * (y1 - y0)) / Math.max(x1 - x0, 1e-9))));
  const H = box.top + box.height + 44;
  const ppm = Math.min(box.width / ((x1 - x0) * 1.15 + 1e-9), box.height / ((y1 - y0) * 1.15 + 1e-9));
  const cx = (x0 + x1) / 2,
    cy = (y0 + y1) / 2,
    hw = box.width / 2 / ppm,
    hh = box.height / 2 / ppm;
  const x = scaleLinear(cx - hw, cx + hw, box.left, box.left + box.width),
    y = scaleLinear(cy - hh, cy + hh, box.top + box.height, box.top);
  const px = (q) => [x(q[IX]), y(q[IY])];
  let g = svgOpen(W, H, title) + text(box.left, 14, title, { size: 12, weight: "bold" });
  g += axes({
    box,
    x,
    y,
    xTicks: niceTicks(cx - hw, cx + hw, tickCount(box.width, 65)),
    yTicks: niceTicks(cy - hh, cy + hh, tickCount(box.height, 45)),
    xLabel: "east (m)",
    yLabel: "north (m)",
  });
  g += `<defs><clipPath id="${clipId}"><rect x="${box.left}" y="${box.top}" width="${box.width}" height="${box.height}"/></clipPath></defs><g clip-path="url(#${clipId})">`;
  g += dots(c.meas.slice(from).map(px), { r: withEllipses ? 2.2 : 1, fill: PALETTE.measurement, opacity: 0.7 });
  if (withEllipses)
    for (let i = from; i < T; i += 2) {
      const [ex, ey] = px(c.est[i]);
      g += ellipseFromCov(ex, ey, c.Ppos[i], k95, ppm, ppm, {
        stroke: colour,
        width: 0.9,
        fill: colour,
        opacity: 0.05,
      });
    }
  if (!p.hide_truth) g += polyline(c.truth.slice(from).map(px), { stroke: PALETTE.truth, width: 2.2, cls: "lk-truth" });
  g += polyline(c.est.slice(from).map(px), { stroke: colour, width: 1.6, cls: "lk-estimate" });
  const [lx, ly] = px(c.est[T - 1]);
  g += ellipseFromCov(lx, ly, c.Ppos[T - 1], k95, ppm, ppm, {
    stroke: colour,
    width: 2,
    fill: colour,
    opacity: 0.15,
    cls: "lk-ellipse-now",
  });
  return `${g}</g></svg>`;
}

function render({ model, el }) {
  const root = makeRoot(el, "lab", "Consistency lab: break the filter, watch the tests");
  const controls = h("div", { class: "lk-controls" });
  const dials = {};
  for (const [name, label] of DIALS) {
    dials[name] = rangeControl(controls, {
      name,
      label,
      ...logRange(TRAIT_RANGES.lab[name]),
      step: 0.01,
      value: model.get(name),
      toSlider: (v) => Math.log10(v),
      fromSlider: (s) => +(10 ** s).toPrecision(3),
      format: (v) => v.toPrecision(3),
    });
  }
  const presets = model.get("presets");
  const presetSel = selectControl(controls, {
    name: "preset",
    label: "Preset",
    options: [["custom", "custom dials"], ...Object.entries(presets).map(([k, p]) => [k, p.label])],
    value: model.get("preset"),
  });
  const hide = checkboxControl(controls, { name: "hide_truth", label: "Hide truth", checked: model.get("hide_truth") });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const status = h("div", { class: "lk-readout", "aria-live": "polite" });
  const track = h("div", { class: "lk-row lk-track" });
  root.append(controls, status, track);
  let c = null,
    p = null;
  const ZOOM = () => Math.min(30, p.steps);
  const clipA = uid("lk-lab-clip"),
    clipB = uid("lk-lab-clip");
  const figs = [
    figure(track, {
      cls: "lk-track-whole",
      draw: (W) => trackPanel(W, c, p, 0, clipA, false, `whole run (${p.steps} steps)`),
    }),
    figure(track, {
      cls: "lk-track-zoom",
      draw: (W) =>
        trackPanel(W, c, p, p.steps - ZOOM(), clipB, true, `last ${ZOOM()} steps, 95% ellipse every 2nd step`),
    }),
  ];
  const trackKey = h("div", { class: "lk-key-row" });
  root.append(trackKey);
  figs.push(
    figure(root, {
      cls: "lk-lane-nees",
      draw: (W) =>
        lane(W, c.nees, c.neesWin, c.bands.nees, {
          title: `NEES (4 states, needs truth), window ${p.window}`,
          T: p.steps,
          hidden: p.hide_truth,
          cls: "lk-nees",
        }),
    }),
  );
  figs.push(
    figure(root, {
      cls: "lk-lane-nis",
      draw: (W) =>
        lane(W, c.nis, c.nisWin, c.bands.nis, {
          title: `NIS (2 measurements, deployable), window ${p.window}`,
          T: p.steps,
          hidden: false,
          cls: "lk-nis",
        }),
    }),
  );
  const key = h("div", {
    class: "lk-note",
    text: "Lanes: dots are per-step values (red outside the dashed single-step 95% band); the line is the windowed average, the shaded strip its 95% band. Log scale.",
  });
  const note = h("div", { class: "lk-note" });
  root.append(key, note);

  let noise = null,
    noiseKey = "",
    batching = false;
  const cache = {};
  function params() {
    const p = {};
    for (const k of ["steps", "dt", "window", "r_true", "q_true", "r_f", "q_f", "hide_truth"]) p[k] = model.get(k);
    return p;
  }
  function redraw() {
    if (batching) return;
    p = params();
    const key = `${model.get("seed")}/${p.steps}`;
    if (key !== noiseKey) {
      noise = labNoise(model.get("seed"), p.steps);
      noiseKey = key;
    }
    const t0 = performance.now();
    c = labCompute(p, noise, cache);
    const t1 = performance.now();
    const T = p.steps,
      colour = REGIME_COLOUR[c.regime];
    for (const f of figs) f.update();
    setHtml(
      trackKey,
      legendHtml([
        ...(p.hide_truth ? [] : [[PALETTE.truth, "truth", "line"]]),
        [PALETTE.measurement, "measurements", "dot"],
        [colour, "estimate, 95% ellipse", "line"],
      ]),
    );

    const neesState = p.hide_truth ? "off" : c.neesState;
    const bn = c.bands.nees.run,
      bs = c.bands.nis.run;
    setHtml(
      status,
      `<span class="lk-badge" data-regime="${c.regime}">${c.regime}</span>` +
        `<span class="lk-lamp" data-lamp="nees" data-state="${neesState}">NEES alarm: ${STATE_WORD[neesState]}` +
        `${p.hide_truth ? "" : ` (avg ${fmt(c.avgNees)} vs [${fmt(bn[0])}, ${fmt(bn[1])}])`}</span>` +
        `<span class="lk-lamp" data-lamp="nis" data-state="${c.nisState}">NIS alarm: ${STATE_WORD[c.nisState]} (avg ${fmt(c.avgNis)} vs [${fmt(bs[0])}, ${fmt(bs[1])}])</span>` +
        `<span class="lk-stat">${p.hide_truth ? "RMSE: needs truth (hidden)" : `RMSE ${fmt(c.rmse)} m (honest tuning ${fmt(c.rmseHonest)} m)`}</span>`,
    );
    note.textContent = p.hide_truth
      ? `${c.regime}: ${REGIME_TEXT[c.regime]}. Deployment mode: only NIS is available; its run band treats the ${T} innovations as independent (they are white when the filter is honest).`
      : `${c.regime}: ${REGIME_TEXT[c.regime]}. NIS run band: ${T} independent steps (innovations are ` +
        `white when the filter is honest); NEES run band: an effective ${Math.round(c.neesEff)} independent steps, ` +
        `because one run's NEES is correlated in time.`;
    for (const [name] of DIALS) dials[name].set(model.get(name));
    presetSel.set(model.get("preset"));
    hide.set(p.hide_truth);
    const t2 = performance.now();
    root.dataset.computeMs = (t1 - t0).toFixed(3);
    root.dataset.drawMs = (t2 - t1).toFixed(3);
    setAndSave(model, {
      nees_series: Array.from(c.nees),
      nis_series: Array.from(c.nis),
      avg_nees: c.avgNees,
      avg_nis: c.avgNis,
      regime: c.regime,
      rmse: c.rmse,
      rmse_honest: c.rmseHonest,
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
  for (const [name] of DIALS)
    dials[name].input.addEventListener("input", () => batch({ [name]: dials[name].get(), preset: "custom" }));
  presetSel.input.addEventListener("change", () => {
    const name = presetSel.get(),
      pr = presets[name];
    batch(pr ? { ...pr.dials, preset: name } : { preset: "custom" });
  });
  hide.input.addEventListener("change", () => batch({ hide_truth: hide.get() }));
  reset.addEventListener("click", () => batch(model.get("defaults")));
  const keys = ["r_true", "q_true", "r_f", "q_f", "hide_truth", "seed", "steps", "dt", "window", "preset"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    for (const f of figs) f.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
