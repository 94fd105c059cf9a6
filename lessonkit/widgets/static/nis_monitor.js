// nis_monitor (Chapter 3): a deployed NIS health monitor on a streaming measurement channel.
// One vehicle coordinate p (m) with velocity v (m/s), constant-velocity model (dt, white acceleration
// of intensity q), measured every step by two sensors: z = [p + n_A, p + n_B] (A "GPS", B "lidar map
// match"; H = [[1, 0], [1, 0]], R = diag(rA, rB)), so m = 2 and NIS ~ chi2(2) while the filter is honest.
// The redundancy is what makes a GPS fault visible: the two readings start to disagree by more than
// their claimed noise. A fault hits sensor A from step `fault_step` on (bias, noise-scale jump,
// jamming = noise ramping up, dropout = fixes lost) or the vehicle itself (manoeuvre = an unmodelled
// weave). The monitor mirrors lessonkit.consistency.NISMonitor: a ring buffer of the last K NIS values,
// alarm only once the buffer is full and its mean leaves chi2_band(2, K).
import {
  WIDGET_CONSTANTS,
  TRAIT_RANGES,
  PALETTE,
  NEUTRALS,
  makeRng,
  chi2Band,
  normPpf,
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
  uid,
  figure,
  legendHtml,
  rangeControl,
  selectControl,
  buttonControl,
  setAndSave,
} from "./lessonkit_core.js";

// The channel's model, the jamming ramp (steps), the weave's period (s) and the faults (selector label, the
// trait that sizes each and its slider step): lessonkit/widgets/nis_monitor.py via _constants.js. The
// sizes' slider ranges are the traits' (TRAIT_RANGES.nis_monitor).
export const { MODEL, JAM_RAMP, WEAVE_PERIOD } = WIDGET_CONSTANTS.nis_monitor;
const FAULT_FORMAT = {
  bias: (v) => `${v.toFixed(1)} m`,
  noise: (v) => `σ ×${v.toFixed(1)}`,
  jamming: (v) => `σ → ×${v.toFixed(1)} over ${JAM_RAMP} steps`,
  dropout: (v) => `${Math.round(100 * v)}% lost`,
  manoeuvre: (v) => `weave ${v.toFixed(2)} m/s²`,
};
export const FAULTS = Object.fromEntries(
  Object.entries(WIDGET_CONSTANTS.nis_monitor.FAULTS).map(([name, spec]) => [
    name,
    spec.trait
      ? { ...spec, ...TRAIT_RANGES.nis_monitor[spec.trait], fmt: FAULT_FORMAT[name] || ((v) => String(v)) }
      : spec,
  ]),
);
export const TRADE_WINDOWS = [5, 10, 20, 30, 50, 75, 100, 150, 200];
export const HONEST_STEPS = 20000; // length of the honest reference stream behind the false-alarm rate

// Standard-normal and uniform draws for one seed: initial error (2), process (steps x 2), sensors
// (steps x 2), dropout uniforms (steps).
export function monitorNoise(seed, steps) {
  const rng = makeRng(seed);
  const z0 = [rng.normal(), rng.normal()];
  const w = Array.from({ length: steps }, () => [rng.normal(), rng.normal()]);
  const v = Array.from({ length: steps }, () => [rng.normal(), rng.normal()]);
  const u = Array.from({ length: steps }, () => rng.uniform());
  return { z0, w, v, u };
}

// Noise-scale multiplier of sensor A at step k (1 before the fault).
export function noiseScaleAt(k, f) {
  if (k < f.fault_step) return 1;
  if (f.fault === "noise") return f.noise_factor;
  if (f.fault === "jamming") return 1 + (f.jam_factor - 1) * Math.min(1, (k - f.fault_step + 1) / JAM_RAMP);
  return 1;
}

// Truth and the two sensors' readings (null where the fix is lost), with the fault applied.
export function monitorStream(noise, f, model = MODEL) {
  const { dt, q, rA, rB } = model,
    steps = noise.w.length;
  // Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]] and its Cholesky factor
  const qa = (q * dt ** 3) / 3,
    qb = (q * dt ** 2) / 2,
    qc = q * dt;
  const l00 = Math.sqrt(qa),
    l10 = qb / l00,
    l11 = Math.sqrt(Math.max(qc - l10 * l10, 0));
  const truth = [],
    meas = [];
  let p = 0,
    v = model.v0;
  for (let k = 0; k < steps; k++) {
    if (k > 0) {
      const a =
        f.fault === "manoeuvre" && k > f.fault_step
          ? f.weave_accel * Math.sin((2 * Math.PI * (k - f.fault_step)) / WEAVE_PERIOD)
          : 0;
      const [w0, w1] = noise.w[k];
      p += v * dt + 0.5 * a * dt * dt + l00 * w0;
      v += a * dt + l10 * w0 + l11 * w1;
    }
    truth.push([p, v]);
    const lost = f.fault === "dropout" && k >= f.fault_step && noise.u[k] < f.dropout_fraction;
    if (lost) {
      meas.push(null);
      continue;
    }
    const bias = f.fault === "bias" && k >= f.fault_step ? f.bias_m : 0;
    meas.push([p + bias + noiseScaleAt(k, f) * Math.sqrt(rA) * noise.v[k][0], p + Math.sqrt(rB) * noise.v[k][1]]);
  }
  return { truth, meas };
}

// The filter, in lessonkit.sim.run_filter's order (update, log, predict), closed-form for this model:
// S = [[a + rA, a], [a, a + rB]] with P = [[a, b], [b, c]]; K = P H^T S^-1; P <- P - P H^T S^-1 H P.
// Returns per step: innovation [yA, yB] (null when lost), S (2x2), nis (null when lost), estimate.
export function monitorFilter(meas, x0, model = MODEL) {
  const { dt, q, rA, rB, P0 } = model;
  const qa = (q * dt ** 3) / 3,
    qb = (q * dt ** 2) / 2,
    qc = q * dt;
  let p = x0[0],
    v = x0[1],
    a = P0[0][0],
    b = P0[0][1],
    c = P0[1][1];
  const T = meas.length,
    innov = new Array(T),
    S = new Array(T),
    nis = new Array(T),
    est = new Array(T);
  for (let k = 0; k < T; k++) {
    const s00 = a + rA,
      s11 = a + rB,
      det = s00 * s11 - a * a;
    S[k] = [
      [s00, a],
      [a, s11],
    ];
    const z = meas[k];
    if (z) {
      const y0 = z[0] - p,
        y1 = z[1] - p;
      innov[k] = [y0, y1];
      nis[k] = (s11 * y0 * y0 - 2 * a * y0 * y1 + s00 * y1 * y1) / det;
      const gy = (rB * y0 + rA * y1) / det,
        sig = (rA + rB) / det; // sum of the rows of S^-1 (times y)
      p += a * gy;
      v += b * gy;
      const a2 = a - sig * a * a,
        b2 = b - sig * a * b,
        c2 = c - sig * b * b;
      a = a2;
      b = b2;
      c = c2;
    } else {
      innov[k] = null;
      nis[k] = null;
    }
    est[k] = [p, v];
    // predict with F = [[1, dt], [0, 1]]
    p += dt * v;
    const a3 = a + 2 * dt * b + dt * dt * c + qa,
      b3 = b + dt * c + qb,
      c3 = c + qc;
    a = a3;
    b = b3;
    c = c3;
  }
  return { innov, S, nis, est };
}

// lessonkit.consistency.NISMonitor over a NIS sequence (null = no measurement: the monitor is not
// updated and its outputs hold). Per step: windowed mean, count, full, alarm (full and outside [lo, hi]).
export function runMonitor(nis, window, m = 2, confidence = 0.95) {
  const [lo, hi] = chi2Band(m, window, confidence);
  const buf = new Float64Array(window),
    T = nis.length;
  const windowed = new Float64Array(T).fill(NaN),
    alarm = new Uint8Array(T),
    full = new Uint8Array(T),
    count = new Int32Array(T);
  let n = 0,
    steps = 0,
    sum = 0,
    lastW = NaN,
    lastA = 0,
    lastF = 0;
  for (let k = 0; k < T; k++) {
    const val = nis[k];
    if (val !== null && val !== undefined) {
      const slot = steps % window;
      if (n === window) sum -= buf[slot];
      buf[slot] = val;
      sum += val;
      steps++;
      n = Math.min(n + 1, window);
      if (slot === window - 1) {
        sum = 0;
        for (let i = 0; i < n; i++) sum += buf[i];
      } // no drift: exact once per lap
      lastW = sum / n;
      lastF = n === window ? 1 : 0;
      lastA = lastF && !(lo <= lastW && lastW <= hi) ? 1 : 0;
    }
    windowed[k] = lastW;
    alarm[k] = lastA;
    full[k] = lastF;
    count[k] = n;
  }
  return { windowed, alarm, full, count, lo, hi };
}

// Alarm onsets (steps where the alarm switches on) in [from, to).
export function alarmOnsets(alarm, from = 0, to = alarm.length) {
  const out = [];
  for (let k = from; k < to; k++) if (alarm[k] && !(k > 0 && alarm[k - 1])) out.push(k);
  return out;
}

// Detection: first alarm at or after the fault (latency in steps), and false alarms before it.
export function detection(alarm, faultStep, hasFault = true) {
  let alarmStep = null;
  if (hasFault)
    for (let k = faultStep; k < alarm.length; k++)
      if (alarm[k]) {
        alarmStep = k;
        break;
      }
  const before = hasFault ? faultStep : alarm.length;
  return {
    alarmStep,
    latency: alarmStep === null ? null : alarmStep - faultStep,
    falseAlarms: alarmOnsets(alarm, 0, before).length,
  };
}

// Alarm onsets of runMonitor(nis, window) counted without storing the per-step series (the honest
// reference stream is long; this runs for every new window length).
export function countAlarmOnsets(nis, window, m = 2, confidence = 0.95) {
  const [lo, hi] = chi2Band(m, window, confidence),
    buf = new Float64Array(window);
  let n = 0,
    steps = 0,
    sum = 0,
    prev = 0,
    onsets = 0;
  for (let k = 0; k < nis.length; k++) {
    const val = nis[k];
    if (val === null || val === undefined) continue;
    const slot = steps % window;
    if (n === window) sum -= buf[slot];
    buf[slot] = val;
    sum += val;
    steps++;
    if (n < window) n++;
    if (slot === window - 1) {
      sum = 0;
      for (let i = 0; i < n; i++) sum += buf[i];
    }
    const w = sum / n,
      a = n === window && !(lo <= w && w <= hi) ? 1 : 0;
    if (a && !prev) onsets++;
    prev = a;
  }
  return onsets;
}

// False alarms per 1000 steps of an honest stream, for one window length.
export function falseAlarmRate(nisHonest, window) {
  return (1000 * countAlarmOnsets(nisHonest, window)) / nisHonest.length;
}

// Sample autocorrelation (the biased estimator of statsmodels' acf / lessonkit's
// innovation_autocorrelation) at lags 1..maxLag, and the white-noise bound z_{1-a/2} / sqrt(n).
export function autocorrelation(x, maxLag, confidence = 0.95) {
  const n = x.length;
  let m = 0;
  for (const v of x) m += v;
  m /= n;
  let c0 = 0;
  for (const v of x) c0 += (v - m) * (v - m);
  const acf = [];
  for (let k = 1; k <= maxLag; k++) {
    let ck = 0;
    for (let i = 0; i + k < n; i++) ck += (x[i] - m) * (x[i + k] - m);
    acf.push(c0 > 0 ? ck / c0 : 0);
  }
  return { acf, bound: normPpf(0.5 + confidence / 2) / Math.sqrt(n) };
}

// Standardised GPS innovations (yA / sqrt(S_AA)) of the last `window` updates before step `cursor`.
export function recentStandardised(run, cursor, window) {
  const out = [];
  for (let k = cursor - 1; k >= 0 && out.length < window; k--)
    if (run.innov[k]) out.push(run.innov[k][0] / Math.sqrt(run.S[k][0][0]));
  return out.reverse();
}

// Everything a redraw needs except the drawing. `cache` keeps the stream and the honest reference.
export function monitorCompute(params, cache = {}) {
  const { seed, steps, window } = params;
  const f = {
    fault: params.fault,
    fault_step: params.fault_step,
    bias_m: params.bias_m,
    noise_factor: params.noise_factor,
    jam_factor: params.jam_factor,
    dropout_fraction: params.dropout_fraction,
    weave_accel: params.weave_accel,
  };
  const nkey = `${seed}/${steps}`;
  if (cache.nkey !== nkey) {
    cache.nkey = nkey;
    cache.noise = monitorNoise(seed, steps);
    cache.skey = null;
    const hn = monitorNoise(seed + 1000003, HONEST_STEPS);
    const hs = monitorStream(hn, { fault: "none", fault_step: HONEST_STEPS });
    cache.honestNis = Float64Array.from(monitorFilter(hs.meas, x0From(hs.truth[0], hn.z0)).nis); // no lost fixes
    cache.rates = new Map();
  }
  const skey = JSON.stringify(f);
  if (cache.skey !== skey) {
    cache.skey = skey;
    const st = monitorStream(cache.noise, f);
    cache.stream = st;
    cache.run = monitorFilter(st.meas, x0From(st.truth[0], cache.noise.z0));
    cache.lat = new Map();
  }
  const hasFault = f.fault !== "none";
  const mon = runMonitor(cache.run.nis, window);
  const det = detection(mon.alarm, f.fault_step, hasFault);
  const rate = (w) => {
    if (!cache.rates.has(w)) cache.rates.set(w, falseAlarmRate(cache.honestNis, w));
    return cache.rates.get(w);
  };
  const lat = (w) => {
    if (!cache.lat.has(w))
      cache.lat.set(
        w,
        w === window ? det.latency : detection(runMonitor(cache.run.nis, w).alarm, f.fault_step, hasFault).latency,
      );
    return cache.lat.get(w);
  };
  const trade = TRADE_WINDOWS.map((w) => ({ window: w, rate: rate(w), latency: hasFault ? lat(w) : null }));
  const cursor = Math.max(1, Math.min(params.cursor, steps));
  const recent = recentStandardised(cache.run, cursor, window);
  const white = recent.length >= 4 ? autocorrelation(recent, Math.min(15, recent.length - 2)) : { acf: [], bound: NaN };
  const lost = cache.stream.meas.reduce((s, z) => s + (z ? 0 : 1), 0);
  return {
    ...cache.stream,
    run: cache.run,
    mon,
    det,
    falseAlarmRate: rate(window),
    trade,
    white,
    whiteN: recent.length,
    cursor,
    lost,
    hasFault,
  };
}

export function x0From(truth0, z0, P0 = MODEL.P0) {
  // initial estimate = truth + L z0 with L L^T = P0 (diagonal P0 here, but keep it general for 2x2)
  const l00 = Math.sqrt(P0[0][0]),
    l10 = P0[1][0] / l00,
    l11 = Math.sqrt(P0[1][1] - l10 * l10);
  return [truth0[0] + l00 * z0[0], truth0[1] + l10 * z0[0] + l11 * z0[1]];
}

// ---------------------------------------------------------------- drawing (each plot its own small SVG)
const FS = 13; // plot text size (user units); the SVGs are 400 wide, so >= 11 px at a 340 px phone column
const VH = 218;
// plot box for a figure VW user units wide (400 by default; the layout adapts to any width >= 300)
function boxFor(VW) {
  return { left: 52, top: 30, width: VW - 66, height: 140 };
}

function faultShade(x, st, box) {
  if (!st.hasFault) return "";
  const x0 = x(st.faultStep),
    x1 = box.left + box.width;
  return (
    rect(x0, box.top, x1, box.top + box.height, { fill: NEUTRALS.alarm_tint, cls: "lk-fault-span" }) +
    `<line x1="${x0.toFixed(1)}" x2="${x0.toFixed(1)}" y1="${box.top}" y2="${box.top + box.height}" stroke="${PALETTE.alarm}" stroke-width="1.5" stroke-dasharray="4 3"/>`
  );
}

function channelSvg(c, clip, VW = 400) {
  const BOX = boxFor(VW);
  const T = c.meas.length,
    x = scaleLinear(0, T, BOX.left, BOX.left + BOX.width);
  const lim = 8,
    y = scaleLinear(-lim, lim, BOX.top + BOX.height, BOX.top);
  const clamp = (v) => Math.max(-lim, Math.min(lim, v));
  let s = svgOpen(VW, VH, "Measurement channel: each sensor's innovation over time with its predicted 95% band");
  s += text(4, 14, "Measurement channel: innovations (m)", { size: FS, weight: "bold" });
  s += faultShade(x, c, BOX);
  // the filter's own 95% band for the GPS innovation, +-1.96 sqrt(S_AA) (a thin strip: S settles fast)
  const band = [];
  for (let k = 0; k < c.cursor; k += 4) band.push([x(k), y(1.96 * Math.sqrt(c.run.S[k][0][0]))]);
  const lower = band.map(([px, py]) => [px, 2 * y(0) - py]).reverse();
  if (band.length > 1)
    s += `<polygon points="${[...band, ...lower].map(([a, b]) => `${a.toFixed(1)},${b.toFixed(1)}`).join(" ")}" fill="${PALETTE.band}" fill-opacity="0.7"/>`;
  s += axes({
    box: BOX,
    x,
    y,
    xTicks: niceTicks(0, T, tickCount(BOX.width, 60)),
    yTicks: [-8, -4, 0, 4, 8],
    xLabel: "step",
    yLabel: "",
    size: 12,
  });
  const A = [],
    B = [],
    gaps = [];
  for (let k = 0; k < c.cursor; k++) {
    const yk = c.run.innov[k];
    if (!yk) {
      gaps.push(k);
      continue;
    }
    A.push([x(k), y(clamp(yk[0]))]);
    B.push([x(k), y(clamp(yk[1]))]);
  }
  s += `<g clip-path="url(#${clip})"><defs><clipPath id="${clip}"><rect x="${BOX.left}" y="${BOX.top}" width="${BOX.width}" height="${BOX.height}"/></clipPath></defs>`;
  s +=
    dots(B, { r: 1.6, fill: PALETTE.measurement, opacity: 0.8, cls: "lk-innov-b" }) +
    dots(A, { r: 1.8, fill: PALETTE.honest, cls: "lk-innov-a" });
  if (gaps.length)
    s += dots(
      gaps.map((k) => [x(k), BOX.top + BOX.height - 4]),
      { r: 1.5, fill: PALETTE.alarm, cls: "lk-lost" },
    );
  s += "</g>";
  return `${s}</svg>${legendHtml([
    [PALETTE.honest, "GPS", "dot"],
    [PALETTE.measurement, "lidar", "dot"],
    [PALETTE.band, "GPS 95% (±1.96√S)", "box"],
  ])}`;
}

function nisSvg(c, VW = 400) {
  const BOX = boxFor(VW);
  const T = c.meas.length,
    x = scaleLinear(0, T, BOX.left, BOX.left + BOX.width);
  const y = scaleLog(0.01, 100, BOX.top + BOX.height, BOX.top);
  const [lo1, hi1] = chi2Band(2, 1);
  let s = svgOpen(VW, VH, "NIS of each step against the single-step 95% band of chi-square(2)");
  s += text(4, 14, "NIS per step (2 dof), log scale", { size: FS, weight: "bold" });
  s += faultShade(x, c, BOX);
  s += rect(BOX.left, y(hi1), BOX.left + BOX.width, y(lo1), { fill: PALETTE.band, opacity: 0.7 });
  s += axes({
    box: BOX,
    x,
    y,
    xTicks: niceTicks(0, T, tickCount(BOX.width, 60)),
    yTicks: [0.01, 0.1, 1, 10, 100],
    xLabel: "step",
    yFmt: (v) => String(v),
    size: 12,
  });
  const inP = [],
    outP = [];
  for (let k = 0; k < c.cursor; k++) {
    const v = c.run.nis[k];
    if (v === null) continue;
    (v > hi1 || v < lo1 ? outP : inP).push([x(k), y(Math.min(Math.max(v, 0.011), 95))]);
  }
  s +=
    dots(inP, { r: 1.7, fill: PALETTE.measurement, cls: "lk-nis-dots" }) +
    dots(outP, { r: 2.1, fill: PALETTE.alarm, cls: "lk-nis-dots" });
  return `${s}</svg>${legendHtml([
    [PALETTE.band, `single-step band [${fmt(lo1, 3)}, ${fmt(hi1)}]`, "box"],
    [PALETTE.alarm, "outside", "dot"],
  ])}`;
}

function windowSvg(c, W, VW = 400) {
  const BOX = boxFor(VW);
  const T = c.meas.length,
    x = scaleLinear(0, T, BOX.left, BOX.left + BOX.width);
  const top = Math.max(
    6,
    Math.min(40, 1.15 * Math.max(...Array.from(c.mon.windowed.slice(0, c.cursor)).filter(Number.isFinite), 0)),
  );
  const y = scaleLinear(0, top, BOX.top + BOX.height, BOX.top);
  let s = svgOpen(VW, VH, `Windowed NIS over the last ${W} measurements against its band`);
  s += text(4, 14, `Windowed NIS: mean of the last K = ${W}`, { size: FS, weight: "bold" });
  s += faultShade(x, c, BOX);
  s += rect(BOX.left, y(c.mon.hi), BOX.left + BOX.width, y(c.mon.lo), { fill: PALETTE.band, opacity: 0.9 });
  s += axes({
    box: BOX,
    x,
    y,
    xTicks: niceTicks(0, T, tickCount(BOX.width, 60)),
    yTicks: niceTicks(0, top, 4),
    xLabel: "step",
    size: 12,
  });
  const warm = [],
    ok = [];
  for (let k = 0; k < c.cursor; k++) {
    const v = c.mon.windowed[k];
    if (!Number.isFinite(v)) continue;
    (c.mon.full[k] ? ok : warm).push([x(k), y(Math.min(v, top))]);
  }
  if (warm.length > 1) s += polyline(warm, { stroke: PALETTE.measurement, width: 1.6, dash: "3 3", cls: "lk-warmup" });
  if (ok.length > 1) s += polyline(ok, { stroke: PALETTE.ink, width: 1.8, cls: "lk-windowed" });
  const al = c.det.alarmStep;
  const onsets = alarmOnsets(c.mon.alarm, 0, c.cursor);
  for (const k of onsets)
    s += `<line class="lk-alarm-tick" x1="${x(k).toFixed(1)}" x2="${x(k).toFixed(1)}" y1="${BOX.top}" y2="${BOX.top + BOX.height}" stroke="${PALETTE.alarm}" stroke-width="${k === al ? 2.5 : 1}"/>`;
  return `${s}</svg>${legendHtml([
    [PALETTE.ink, "mean of last K", "line"],
    [PALETTE.band, `band [${fmt(c.mon.lo)}, ${fmt(c.mon.hi)}]`, "box"],
    [PALETTE.measurement, "filling", "line"],
    [PALETTE.alarm, "alarm", "line"],
  ])}`;
}

function whiteSvg(c, VW = 400) {
  const BOX = boxFor(VW);
  const acf = c.white.acf,
    L = Math.max(acf.length, 1),
    b = c.white.bound;
  const x = scaleLinear(0.3, L + 0.7, BOX.left, BOX.left + BOX.width),
    y = scaleLinear(-1, 1, BOX.top + BOX.height, BOX.top);
  let s = svgOpen(VW, VH, "Whiteness: autocorrelation of the recent GPS innovations with the white-noise bounds");
  s += text(4, 14, "Whiteness: GPS innovation autocorrelation", { size: FS, weight: "bold" });
  if (Number.isFinite(b)) s += rect(BOX.left, y(b), BOX.left + BOX.width, y(-b), { fill: PALETTE.band, opacity: 0.8 });
  s += axes({
    box: BOX,
    x,
    y,
    xTicks: niceTicks(1, L, 5).filter((v) => v >= 1 && Number.isInteger(v)),
    yTicks: [-1, -0.5, 0, 0.5, 1],
    xLabel: "lag (steps)",
    size: 12,
  });
  let out = 0,
    bars = "";
  acf.forEach((r, i) => {
    const o = Math.abs(r) > b;
    if (o) out++;
    bars += `<line x1="${x(i + 1).toFixed(1)}" x2="${x(i + 1).toFixed(1)}" y1="${y(0).toFixed(1)}" y2="${y(r).toFixed(1)}" stroke="${o ? PALETTE.alarm : PALETTE.underconfident}" stroke-width="5"/>`;
  });
  s += `<g class="lk-acf">${bars}</g>`;
  return `${s}</svg>${legendHtml([
    [PALETTE.band, `±1.96/√K, K = ${c.whiteN}: ±${fmt(b, 3)}`, "box"],
    [PALETTE.alarm, `outside: ${out}`, "line"],
  ])}`;
}

function tradeSvg(c, W, VW = 400) {
  const H2 = 266,
    box = { left: 52, top: 44, width: VW - 100, height: 70 },
    box2 = { left: 52, top: 146, width: VW - 100, height: 70 };
  const x = scaleLog(4, 250, box.left, box.left + box.width);
  const lats = c.trade.map((t) => t.latency).filter((v) => v !== null);
  const lmax = Math.max(10, ...lats) * 1.15,
    rmax = Math.max(1, ...c.trade.map((t) => t.rate)) * 1.15;
  const y1 = scaleLinear(0, lmax, box.top + box.height, box.top),
    y2 = scaleLinear(0, rmax, box2.top + box2.height, box2.top);
  let s = svgOpen(VW, H2, "The window-length trade: detection latency and false-alarm rate against window length");
  s += text(4, 14, "The trade: window length K", { size: FS, weight: "bold" });
  s += text(box.left, box.top - 4, c.hasFault ? "detection latency (steps)" : "detection latency: inject a fault", {
    size: 12,
  });
  s += axes({ box, x, y: y1, xTicks: [], yTicks: niceTicks(0, lmax, 3), size: 12 });
  s += text(box2.left, box2.top - 4, "false alarms per 1000 honest steps", { size: 12 });
  s += axes({
    box: box2,
    x,
    y: y2,
    xTicks: [5, 10, 20, 50, 100, 200],
    yTicks: niceTicks(0, rmax, 3),
    xLabel: "K (log scale)",
    size: 12,
  });
  const pts1 = c.trade.filter((t) => t.latency !== null).map((t) => [x(t.window), y1(t.latency)]);
  const miss = c.hasFault ? c.trade.filter((t) => t.latency === null).map((t) => [x(t.window), box.top + 6]) : [];
  const pts2 = c.trade.map((t) => [x(t.window), y2(t.rate)]);
  if (pts1.length > 1) s += polyline(pts1, { stroke: PALETTE.honest, width: 1.8 });
  s += dots(pts1, { r: 3, fill: PALETTE.honest, cls: "lk-trade-latency" });
  if (miss.length) s += dots(miss, { r: 3, fill: PALETTE.alarm, cls: "lk-trade-missed" });
  s +=
    polyline(pts2, { stroke: PALETTE.underconfident, width: 1.8 }) +
    dots(pts2, { r: 3, fill: PALETTE.underconfident, cls: "lk-trade-rate" });
  const xw = x(W).toFixed(1);
  s += `<line class="lk-trade-now" x1="${xw}" x2="${xw}" y1="${box.top}" y2="${box2.top + box2.height}" stroke="${PALETTE.ink}" stroke-dasharray="4 3"/>`;
  if (miss.length)
    s += text(box.left + box.width, box.top + 12, "red: never detected", {
      anchor: "end",
      size: 12,
      fill: PALETTE.alarm,
    });
  return `${s}</svg>`;
}

const NOTES = {
  none:
    "Honest stream: any alarm here is a false alarm. With a 95% band the windowed mean sits outside " +
    "it about 5% of the time at every K; a short window splits that time into many more separate alarms.",
  bias: "A bias on one sensor makes the two readings disagree for as long as it lasts, so the windowed NIS settles above its band.",
  noise: "A noisier GPS than the filter claims: the innovations scatter wider than S predicts, so NIS jumps at once.",
  jamming:
    "Jamming degrades the fix gradually; single steps look plausible for a while, the windowed mean catches the drift.",
  dropout:
    "Lost fixes produce no innovations, so NIS has nothing to judge and stays quiet (the filter's P grows honestly). Detect dropout with a freshness check, not with NIS.",
  manoeuvre:
    "An unmodelled weave: the filter's constant-velocity model lags the vehicle, the innovations become correlated in time (see the whiteness view) and NIS rises.",
};

function render({ model, el }) {
  const root = makeRoot(el, "nis_monitor", "NIS monitor: inject a fault, watch the windowed NIS catch it");
  const controls = h("div", { class: "lk-controls" });
  const faultSel = selectControl(controls, {
    name: "fault",
    label: "Fault",
    options: Object.entries(FAULTS).map(([k, v]) => [k, v.label]),
    value: model.get("fault"),
  });
  const steps0 = model.get("steps");
  const at = rangeControl(controls, {
    name: "fault_step",
    label: "Inject at step",
    min: 0,
    max: steps0 - 1,
    step: 1,
    value: model.get("fault_step"),
    format: (v) => String(v),
  });
  const size = rangeControl(controls, {
    name: "fault_size",
    label: "Fault size",
    min: 0,
    max: 1,
    step: 0.01,
    value: 0,
  });
  const win = rangeControl(controls, {
    name: "window",
    label: "Window length K",
    ...TRAIT_RANGES.nis_monitor.window,
    step: 1,
    value: model.get("window"),
    format: (v) => `${v} steps`,
  });
  const cur = rangeControl(controls, {
    name: "cursor",
    label: "Time shown (step)",
    min: 1,
    max: steps0,
    step: 1,
    value: model.get("cursor"),
    format: (v) => String(v),
  });
  const play = buttonControl(controls, { name: "play", label: "Play stream" });
  const skip = buttonControl(controls, { name: "skip", label: "Skip to end" });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const status = h("div", { class: "lk-readout", "aria-live": "polite" });
  const rows = [0, 1, 2].map(() => h("div", { class: "lk-row" }));
  const note = h("div", { class: "lk-note" });
  root.append(controls, status, ...rows, note);
  let view = null; // the latest computation; the figures draw it at their measured width
  const clip = uid("lk-nism-clip");
  const figs = [
    figure(rows[0], { cls: "lk-channel", draw: (W) => (view ? channelSvg(view, clip, W) : "") }),
    figure(rows[0], { cls: "lk-nis", draw: (W) => (view ? nisSvg(view, W) : "") }),
    figure(rows[1], { cls: "lk-window", draw: (W) => (view ? windowSvg(view, view.window, W) : "") }),
    figure(rows[1], { cls: "lk-white", draw: (W) => (view ? whiteSvg(view, W) : "") }),
    figure(rows[2], { cls: "lk-trade", draw: (W) => (view ? tradeSvg(view, view.window, W) : "") }),
  ];

  const cache = {};
  let batching = false,
    anim = null;

  function syncSize() {
    const spec = FAULTS[model.get("fault")];
    if (!spec.trait) {
      size.input.disabled = true;
      size.input.min = "0";
      size.input.max = "1";
      size.set(0);
      size.input.nextSibling.textContent = "no fault";
      return;
    }
    size.input.disabled = false;
    size.input.min = String(spec.min);
    size.input.max = String(spec.max);
    size.input.step = String(spec.step);
    const v = model.get(spec.trait);
    size.input.value = String(v);
    size.input.nextSibling.textContent = spec.fmt(v);
    size.input.setAttribute("aria-valuetext", spec.fmt(v));
  }

  function redraw() {
    if (batching) return;
    const p = {};
    for (const k of [
      "seed",
      "steps",
      "window",
      "fault",
      "fault_step",
      "bias_m",
      "noise_factor",
      "jam_factor",
      "dropout_fraction",
      "weave_accel",
      "cursor",
    ])
      p[k] = model.get(k);
    const c = monitorCompute(p, cache);
    c.faultStep = p.fault_step;
    c.window = p.window;
    view = c;
    // redraw only the plots whose inputs changed (the window slider leaves the stream plots alone)
    const streamKey = `${cache.skey}/${cache.nkey}/${c.cursor}`,
      winKey = `${streamKey}/${p.window}`;
    const keys = [streamKey, streamKey, winKey, winKey, `${cache.skey}/${cache.nkey}/${p.window}`];
    figs.forEach((f, i) => {
      if (f.key !== keys[i]) {
        f.update();
        f.key = keys[i];
      }
    });
    const shown = alarmOnsets(c.mon.alarm, 0, c.cursor);
    const latched = shown.length > 0,
      first = latched ? shown[0] : null;
    const det = c.det,
      seen = det.alarmStep !== null && det.alarmStep < c.cursor;
    let lampText = "no alarm";
    if (latched)
      lampText =
        first < p.fault_step || !c.hasFault
          ? `ALARM latched at step ${first} (false alarm)`
          : `ALARM latched at step ${first}`;
    let latText = "no fault injected";
    if (c.hasFault)
      latText =
        c.cursor <= p.fault_step
          ? "fault not yet started"
          : seen
            ? `detected after <b data-stat="latency">${det.latency}</b> steps`
            : det.alarmStep === null
              ? `<b data-stat="latency">not detected</b>`
              : `fault active for ${c.cursor - p.fault_step} steps, not yet detected`;
    status.innerHTML =
      `<span class="lk-lamp" data-lamp="alarm" data-state="${latched ? "high" : "ok"}">${lampText}</span>` +
      `<span class="lk-stat">latency: ${latText}</span>` +
      `<span class="lk-stat">false alarms before the fault: <b data-stat="false_alarms">${det.falseAlarms}</b></span>` +
      `<span class="lk-stat">false-alarm rate at K = ${p.window}: <b data-stat="false_alarm_rate">${fmt(c.falseAlarmRate, 1)}</b> per 1000 steps</span>` +
      (p.fault === "dropout" ? `<span class="lk-stat">fixes lost: <b data-stat="lost">${c.lost}</b></span>` : "");
    note.textContent = `${NOTES[p.fault]} The alarm waits for a full window (${p.window} measurements), exactly like lessonkit's NISMonitor; a latched alarm stays on until Reset.`;
    faultSel.set(p.fault);
    at.set(p.fault_step);
    win.set(p.window);
    cur.set(c.cursor);
    syncSize();
    setAndSave(model, {
      nis_series: c.run.nis.map((v) => (v === null ? null : v)),
      windowed_series: Array.from(c.mon.windowed, (v) => (Number.isFinite(v) ? v : null)),
      alarm_step: det.alarmStep,
      latency: det.latency,
      false_alarms: det.falseAlarms,
      false_alarm_rate: c.falseAlarmRate,
      acf: c.white.acf,
      acf_bound: Number.isFinite(c.white.bound) ? c.white.bound : null,
      trade: c.trade.map((t) => [t.window, t.latency, t.rate]),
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
      play.textContent = "Play stream";
    }
  }
  function tick() {
    const speed = model.get("speed"),
      T = model.get("steps"),
      c = model.get("cursor");
    if (speed <= 0 || c >= T) {
      stop();
      batch({ cursor: T });
      return;
    }
    batch({ cursor: Math.min(T, c + speed) });
    anim = requestAnimationFrame(tick);
  }
  faultSel.input.addEventListener("change", () => batch({ fault: faultSel.get() }));
  at.input.addEventListener("input", () => batch({ fault_step: Math.round(at.get()) }));
  size.input.addEventListener("input", () => {
    const spec = FAULTS[model.get("fault")];
    if (spec.trait) batch({ [spec.trait]: parseFloat(size.input.value) });
  });
  win.input.addEventListener("input", () => batch({ window: Math.round(win.get()) }));
  cur.input.addEventListener("input", () => {
    stop();
    batch({ cursor: Math.round(cur.get()) });
  });
  play.addEventListener("click", () => {
    if (anim) {
      stop();
      return;
    }
    if (model.get("speed") <= 0) {
      batch({ cursor: model.get("steps") });
      return;
    }
    if (model.get("cursor") >= model.get("steps")) batch({ cursor: 1 });
    play.textContent = "Pause";
    anim = requestAnimationFrame(tick);
  });
  skip.addEventListener("click", () => {
    stop();
    batch({ cursor: model.get("steps") });
  });
  reset.addEventListener("click", () => {
    stop();
    batch(model.get("defaults"));
  });
  const keys = [
    "seed",
    "steps",
    "window",
    "fault",
    "fault_step",
    "bias_m",
    "noise_factor",
    "jam_factor",
    "dropout_fraction",
    "weave_accel",
    "cursor",
  ];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    stop();
    for (const f of figs) f.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
