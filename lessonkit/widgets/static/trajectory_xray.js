// trajectory_xray (Chapter 6): a ground-truth loop, an odometry estimate that morphs (zigzag jitter,
// accumulating drift, or both), the ATE and RPE gauges that disagree, and an Align button that
// animates the Umeyama fit. Points are [x, y] rows in metres.
//   ATE = sqrt(mean_i |gt_i - (s R est_i + t)|^2) after alignment: none (the estimate starts at the first
//         true pose, as odometry does), SE (best rotation + translation) or Sim (also scale);
//   RPE = sqrt(mean_i |(est_{i+D} - est_i) - (gt_{i+D} - gt_i)|^2) (D frames, no alignment);
//   drift = |est_N - gt_N| / (distance travelled) * 100 %.
import {
  TRAIT_RANGES,
  WIDGET_CONSTANTS,
  PALETTE,
  NEUTRALS,
  umeyama2d,
  svgOpen,
  axes,
  polyline,
  dots,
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
  selectControl,
  buttonControl,
  setAndSave,
} from "./lessonkit_core.js";

// the loop, the lesson's error sizes and the selectors' values: lessonkit/widgets/trajectory_xray.py via _constants.js
export const { LOOP, ZIGZAG_M, DRIFT_PER_M, MODES, PATHS, ALIGNMENTS } = WIDGET_CONSTANTS.trajectory_xray;

// The loop: straights joined by anticlockwise quarter circles, from the middle of the southern straight.
export function loopSegments() {
  const hx = LOOP.straight_x / 2,
    ly = LOOP.straight_y,
    r = LOOP.radius,
    q = (Math.PI * r) / 2;
  return [
    ["line", [0, 0], 0, hx],
    ["arc", [hx, r], -Math.PI / 2, q],
    ["line", [hx + r, r], Math.PI / 2, ly],
    ["arc", [hx, r + ly], 0, q],
    ["line", [hx, 2 * r + ly], Math.PI, 2 * hx],
    ["arc", [-hx, r + ly], Math.PI / 2, q],
    ["line", [-hx - r, r + ly], (3 * Math.PI) / 2, ly],
    ["arc", [-hx, r], Math.PI, q],
    ["line", [-hx, 0], 0, hx],
  ];
}
export function loopPose(s) {
  const r = LOOP.radius,
    segs = loopSegments();
  for (let i = 0; i < segs.length; i++) {
    const [kind, a, b, len] = segs[i];
    if (s <= len || i === segs.length - 1) {
      if (kind === "line") return [[a[0] + s * Math.cos(b), a[1] + s * Math.sin(b)], b];
      const phi = b + s / r;
      return [[a[0] + r * Math.cos(phi), a[1] + r * Math.sin(phi)], phi + Math.PI / 2];
    }
    s -= len;
  }
  throw new Error("unreachable");
}
// Ground truth: positions, headings (rad) and distance travelled at each pose.
export function groundTruth(path = "loop") {
  if (path === "straight") return { gt: [0, 1, 2, 3, 4].map((k) => [k, 0]), psi: [0, 0, 0, 0, 0], s: [0, 1, 2, 3, 4] };
  if (path !== "loop") throw new Error(`path: expected loop or straight, got ${path}`);
  const L = loopSegments().reduce((acc, seg) => acc + seg[3], 0),
    n = LOOP.intervals;
  const gt = [],
    psi = [],
    s = [];
  for (let k = 0; k <= n; k++) {
    const sk = (L * k) / n,
      [p, hd] = loopPose(sk);
    gt.push(p);
    psi.push(hd);
    s.push(sk);
  }
  return { gt, psi, s };
}
// est_k = gt_k + z_k n_k + d_k (0, 1): zigzag z_k = 0.2 a_z (-1)^(k+1) (z_0 = 0) along the left normal,
// drift d_k = 0.1 a_d s_k north (10 % of distance at a_d = 1). On the straight path: the lesson's Z and D.
export function xrayPaths(path, mode, amount) {
  const { gt, psi, s } = groundTruth(path);
  const az = mode === "zigzag" || mode === "mixed" ? amount : 0,
    ad = mode === "drift" || mode === "mixed" ? amount : 0;
  const est = gt.map((g, k) => {
    const z = k === 0 ? 0 : ZIGZAG_M * az * (k % 2 === 1 ? 1 : -1);
    return [g[0] - z * Math.sin(psi[k]), g[1] + z * Math.cos(psi[k]) + DRIFT_PER_M * ad * s[k]];
  });
  return { gt, est, s };
}

// lessonkit.trajectory.ate_details for 2-D points: the transform, the aligned estimate, per-pose errors.
export function ateDetails(gt, est, align = "se") {
  let R = [
      [1, 0],
      [0, 1],
    ],
    t = [0, 0],
    s = 1,
    theta = 0;
  if (align === "se" || align === "sim") ({ R, t, s, theta } = umeyama2d(est, gt, align === "sim"));
  else if (align !== "none") throw new Error(`align: expected none, se or sim, got ${align}`);
  const aligned = est.map(([x, y]) => [s * (R[0][0] * x + R[0][1] * y) + t[0], s * (R[1][0] * x + R[1][1] * y) + t[1]]);
  const errors = aligned.map((p, i) => Math.hypot(p[0] - gt[i][0], p[1] - gt[i][1]));
  const rmse = Math.sqrt(errors.reduce((acc, e) => acc + e * e, 0) / errors.length);
  return { rmse, errors, aligned, R, t, s, theta, align };
}
// lessonkit.trajectory.rpe(gt, est, delta) for points, all pairs (i, i + delta).
export function rpeDetails(gt, est, delta = 1) {
  const errors = [];
  for (let i = 0; i + delta < gt.length; i++) {
    const j = i + delta;
    errors.push(
      Math.hypot(est[j][0] - est[i][0] - (gt[j][0] - gt[i][0]), est[j][1] - est[i][1] - (gt[j][1] - gt[i][1])),
    );
  }
  return { rmse: Math.sqrt(errors.reduce((acc, e) => acc + e * e, 0) / errors.length), errors };
}
export function pathLength(p) {
  let L = 0;
  for (let i = 1; i < p.length; i++) L += Math.hypot(p[i][0] - p[i - 1][0], p[i][1] - p[i - 1][1]);
  return L;
}
// lessonkit.trajectory.drift_rate: terminal error over distance travelled, percent.
export function driftPercent(gt, est) {
  const n = gt.length - 1;
  return (Math.hypot(est[n][0] - gt[n][0], est[n][1] - gt[n][1]) / pathLength(gt)) * 100;
}

// The RPE step actually used: at most N - 1 frames (the straight path has five poses).
export function effectiveDelta(delta, n) {
  return Math.max(1, Math.min(Math.round(delta), n - 1));
}

export function xrayCompute({ path, mode, amount, align, rpe_delta = 1 }) {
  const { gt, est, s } = xrayPaths(path, mode, amount);
  const delta = effectiveDelta(rpe_delta, gt.length);
  const by = {};
  for (const a of ALIGNMENTS) by[a] = ateDetails(gt, est, a);
  const rp = rpeDetails(gt, est, delta),
    cur = by[align];
  const none = by.none.rmse;
  return {
    gt,
    est,
    s,
    by,
    cur,
    delta,
    ate: cur.rmse,
    rpe: rp.rmse,
    rpeErrors: rp.errors,
    drift: driftPercent(gt, est),
    length: pathLength(gt),
    forgiven: none > 0 ? 1 - cur.rmse / none : 0,
  };
}

// A transform as (theta, s, c): p -> s R(theta) (p - mu) + c, mu the estimate's centroid (c = its image).
export function transformOf(det, est) {
  const n = est.length;
  let mx = 0,
    my = 0;
  for (const [x, y] of est) {
    mx += x;
    my += y;
  }
  mx /= n;
  my /= n;
  const R = det.R,
    s = det.s;
  return {
    theta: Math.atan2(R[1][0], R[0][0]),
    s,
    c: [s * (R[0][0] * mx + R[0][1] * my) + det.t[0], s * (R[1][0] * mx + R[1][1] * my) + det.t[1]],
    mu: [mx, my],
  };
}
// The estimate moved by the transform a fraction f of the way from A to B (angle, scale and centroid
// interpolated linearly): the frames of the Align animation. f = 1 gives B's aligned estimate exactly.
export function tweenPoints(est, A, B, f) {
  const th = A.theta + f * (B.theta - A.theta),
    s = A.s + f * (B.s - A.s);
  const c = [A.c[0] + f * (B.c[0] - A.c[0]), A.c[1] + f * (B.c[1] - A.c[1])],
    mu = B.mu;
  const co = Math.cos(th),
    si = Math.sin(th);
  return est.map(([x, y]) => {
    const dx = x - mu[0],
      dy = y - mu[1];
    return [s * (co * dx - si * dy) + c[0], s * (si * dx + co * dy) + c[1]];
  });
}

// ---------------------------------------------------------------- drawing
const FS = 13;
const ALIGN_SHORT = { none: "no", se: "SE", sim: "Sim" };
const ALIGN_LABEL = { none: "none (first pose)", se: "SE: rotation + translation", sim: "Sim: + scale" };

function bounds(lists) {
  let x0 = Infinity,
    x1 = -Infinity,
    y0 = Infinity,
    y1 = -Infinity;
  for (const pts of lists)
    for (const [x, y] of pts) {
      x0 = Math.min(x0, x);
      x1 = Math.max(x1, x);
      y0 = Math.min(y0, y);
      y1 = Math.max(y1, y);
    }
  return { x0, x1, y0, y1 };
}
function mapPlot(c, shown, frame, clipId, align, W = 400) {
  const H = 372,
    box = { left: 64, top: 30, width: W - 78, height: 280 };
  const b = frame;
  const cx = (b.x0 + b.x1) / 2,
    cy = (b.y0 + b.y1) / 2;
  const ppm = Math.min(box.width / Math.max((b.x1 - b.x0) * 1.12, 2), box.height / Math.max((b.y1 - b.y0) * 1.25, 1.5));
  const hw = box.width / 2 / ppm,
    hh = box.height / 2 / ppm;
  const x = scaleLinear(cx - hw, cx + hw, box.left, box.left + box.width),
    y = scaleLinear(cy - hh, cy + hh, box.top + box.height, box.top);
  const px = (p) => [x(p[0]), y(p[1])];
  let s = svgOpen(
    W,
    H,
    `Map: ground truth and the ${align === "none" ? "unaligned" : `${ALIGN_SHORT[align]}-aligned`} estimate`,
  );
  s += text(
    8,
    18,
    align === "none" ? "map: estimate as odometry reports it" : `map: estimate after ${ALIGN_SHORT[align]} alignment`,
    { size: FS + 1, weight: "bold" },
  );
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(cx - hw, cx + hw, 5),
    yTicks: niceTicks(cy - hh, cy + hh, 4),
    xLabel: "east (m)",
    yLabel: "north (m)",
    size: FS - 1,
  });
  s += `<defs><clipPath id="${clipId}"><rect x="${box.left}" y="${box.top}" width="${box.width}" height="${box.height}"/></clipPath></defs><g clip-path="url(#${clipId})">`;
  let springs = "";
  shown.forEach((p, i) => {
    const [a, bb] = px(p),
      [g0, g1] = px(c.gt[i]);
    springs += `M${a.toFixed(1)} ${bb.toFixed(1)}L${g0.toFixed(1)} ${g1.toFixed(1)}`;
  });
  s += `<path class="lk-springs" d="${springs}" stroke="${PALETTE.measurement}" stroke-width="0.9" fill="none"/>`;
  s +=
    polyline(c.gt.map(px), { stroke: PALETTE.truth, width: 2.6, cls: "lk-truth" }) +
    dots(c.gt.map(px), { r: 2.2, fill: PALETTE.truth });
  s +=
    polyline(shown.map(px), { stroke: PALETTE.honest, width: 1.8, cls: "lk-estimate" }) +
    dots(shown.map(px), { r: 2.2, fill: PALETTE.honest });
  const [sx, sy] = px(c.gt[0]);
  s += `<circle cx="${sx.toFixed(1)}" cy="${sy.toFixed(1)}" r="5" fill="none" stroke="${PALETTE.ink}" stroke-width="1.5"/>`;
  s += "</g>";
  s += legend(box.left, H - 12, [[PALETTE.truth, "truth"]], FS - 1);
  s += legend(box.left + 80, H - 12, [[PALETTE.honest, "estimate"]], FS - 1);
  s += legend(box.left + 185, H - 12, [[PALETTE.measurement, "pose errors"]], FS - 1);
  return `${s}</svg>`;
}
function alongPlot(c, W = 400) {
  const H = 262,
    box = { left: 62, top: 30, width: W - 78, height: 150 };
  const errs = c.cur.errors,
    re = c.rpeErrors,
    s = c.s,
    L = s[s.length - 1];
  let ymax = 0.05;
  for (const v of errs) ymax = Math.max(ymax, v);
  for (const v of re) ymax = Math.max(ymax, v);
  ymax *= 1.1;
  const x = scaleLinear(0, L, box.left, box.left + box.width),
    y = scaleLinear(0, ymax, box.top + box.height, box.top);
  let g = svgOpen(W, H, "Per-pose ATE errors and per-step RPE errors along the run");
  g += text(8, 18, "errors along the run", { size: FS + 1, weight: "bold" });
  g += axes({
    box,
    x,
    y,
    xTicks: niceTicks(0, L, 5),
    yTicks: niceTicks(0, ymax, 4),
    xLabel: "distance travelled (m)",
    yLabel: "error (m)",
    size: FS - 1,
  });
  g += polyline(
    errs.map((v, i) => [x(s[i]), y(v)]),
    { stroke: PALETTE.honest, width: 2, cls: "lk-ate-line" },
  );
  g += polyline(
    re.map((v, i) => [x(s[i + c.delta]), y(v)]),
    { stroke: PALETTE.overconfident, width: 2, dash: "5 3", cls: "lk-rpe-line" },
  );
  g += legend(
    box.left,
    H - 26,
    [
      [PALETTE.honest, "per-pose error (ATE terms)"],
      [PALETTE.overconfident, `error over ${c.delta === 1 ? "each step" : `${c.delta} steps`} (RPE terms), dashed`],
    ],
    FS - 1,
  );
  return `${g}</svg>`;
}
function gaugePlot(c, align, W = 400) {
  const H = 178,
    left = 70,
    width = W - 150;
  const none = c.by.none.rmse,
    vmax = Math.max(none, c.rpe, 1e-3) * 1.12;
  const x = scaleLinear(0, vmax, left, left + width);
  let g = svgOpen(
    W,
    H,
    `Gauges: ATE ${fmt(c.ate, 3)} m, RPE ${fmt(c.rpe, 3)} m, drift ${fmt(c.drift, 1)} % of distance`,
  );
  g += text(8, 18, "the two gauges", { size: FS + 1, weight: "bold" });
  const bar = (yy, v, colour, label, cls) =>
    `<g class="${cls}">` +
    text(16, yy + 12, label, { size: FS, weight: "bold" }) +
    `<rect x="${left}" y="${yy}" width="${Math.max(0, x(v) - left).toFixed(1)}" height="18" fill="${colour}"/>` +
    text(x(v) + 6, yy + 14, `${fmt(v, 3)} m`, { size: FS }) +
    "</g>";
  if (align !== "none") {
    g += `<rect class="lk-gauge-forgiven" x="${left}" y="38" width="${(x(none) - left).toFixed(1)}" height="18" fill="none" stroke="${PALETTE.measurement}" stroke-dasharray="4 3"/>`;
  }
  g += bar(38, c.ate, PALETTE.honest, "ATE", "lk-gauge-ate");
  g += text(
    16,
    74,
    align === "none"
      ? "global, no alignment (first pose)"
      : `global, ${ALIGN_SHORT[align]}-aligned: ${fmt(100 * c.forgiven, 0)} % of ${fmt(none, 3)} m forgiven`,
    { size: FS - 1, fill: NEUTRALS.muted },
  );
  g += bar(90, c.rpe, PALETTE.overconfident, "RPE", "lk-gauge-rpe");
  g += text(16, 126, `local, over ${c.delta === 1 ? "one step" : `${c.delta} steps`}; needs no alignment`, {
    size: FS - 1,
    fill: NEUTRALS.muted,
  });
  g += text(16, 156, `drift: ${fmt(c.drift, 1)} % of the ${fmt(c.length, 1)} m travelled`, {
    size: FS,
    weight: "bold",
    cls: "lk-drift",
  });
  return `${g}</svg>`;
}

// What alignment can and cannot forgive, for the current morph and ground truth.
function forgivenText({ path, mode }) {
  if (mode === "zigzag")
    return "Zigzag jitter has zero mean and no global shape: no single transform removes it, so alignment barely moves the ATE. ";
  if (path === "straight")
    return "On a straight path, a drift at the wrong heading is (nearly) a rotation of the truth: SE alignment forgives almost all of it, Sim the rest. ";
  return "On the loop, a steady bias cannot be rotated away: SE alignment only removes its mean and best rotation. ";
}

function render({ model, el }) {
  const root = makeRoot(el, "trajectory_xray", "Trajectory X-ray: ATE and RPE disagree");
  const controls = h("div", { class: "lk-controls" });
  const modeC = selectControl(controls, {
    name: "mode",
    label: "Estimate",
    options: [
      ["zigzag", "zigzag (jitter)"],
      ["drift", "drift (bias)"],
      ["mixed", "mixed"],
    ],
    value: model.get("mode"),
  });
  const pathC = selectControl(controls, {
    name: "path",
    label: "Ground truth",
    options: [
      ["loop", "warehouse loop"],
      ["straight", "lesson's 5 poses"],
    ],
    value: model.get("path"),
  });
  const amountC = rangeControl(controls, {
    name: "amount",
    label: "Error size (× lesson)",
    ...TRAIT_RANGES.trajectory_xray.amount,
    step: 0.02,
    value: model.get("amount"),
    format: (v) => `×${v.toFixed(2)}`,
  });
  const deltaC = rangeControl(controls, {
    name: "rpe_delta",
    label: "RPE step Δ (frames)",
    ...TRAIT_RANGES.trajectory_xray.rpe_delta,
    step: 1,
    value: model.get("rpe_delta"),
    format: (v) => String(v),
    fromSlider: (v) => Math.round(v),
  });
  const alignC = selectControl(controls, {
    name: "align",
    label: "Alignment",
    options: ALIGNMENTS.map((a) => [a, ALIGN_LABEL[a]]),
    value: model.get("align"),
  });
  const alignB = buttonControl(controls, { name: "align_now", label: "Align (Umeyama)" });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const status = h("div", { class: "lk-readout", "aria-live": "polite" });
  const row = h("div", { class: "lk-row" });
  // two columns on a desktop page (map | gauges over the errors along the run), one on a phone; each
  // plot drawn at its container's measured width (core figure())
  let view = null; // { c, align, shown, frame } of the last drawing, read by the figures' draw functions
  const clipId = uid("lk-xray-clip");
  const mapFig = figure(row, {
    cls: "lk-map",
    fallbackWidth: 400,
    draw: (W) => (view ? mapPlot(view.c, view.shown, view.frame, clipId, view.align, W) : ""),
  });
  const right = h("div", { class: "lk-side lk-readings" });
  row.append(right);
  const gaugeFig = figure(right, {
    cls: "lk-gauges",
    fallbackWidth: 400,
    draw: (W) => (view ? gaugePlot(view.c, view.align, W) : ""),
  });
  const alongFig = figure(right, {
    cls: "lk-along",
    fallbackWidth: 400,
    draw: (W) => (view ? alongPlot(view.c, W) : ""),
  });
  const note = h("div", { class: "lk-note" });
  root.append(controls, status, row, note);

  let c = null,
    shownT = null,
    anim = 0,
    batching = false;
  const identity = (est) => transformOf(ateDetails(est, est, "none"), est);
  function drawMap(points, frame) {
    view = { c, align: model.get("align"), shown: points, frame };
    mapFig.update();
  }
  function redraw({ animate = false } = {}) {
    if (batching) return;
    const t0 = performance.now();
    const p = {
      path: model.get("path"),
      mode: model.get("mode"),
      amount: model.get("amount"),
      align: model.get("align"),
      rpe_delta: model.get("rpe_delta"),
    };
    const prevT = shownT;
    c = xrayCompute(p);
    const target = transformOf(c.cur, c.est);
    const frame = bounds([c.gt, c.est, c.cur.aligned]);
    const t1 = performance.now();
    if (anim) {
      cancelAnimationFrame(anim);
      anim = 0;
    }
    const from = animate
      ? prevT && prevT.mu[0] === target.mu[0] && prevT.mu[1] === target.mu[1]
        ? prevT
        : identity(c.est)
      : null;
    if (from && typeof requestAnimationFrame === "function") {
      const start = performance.now(),
        dur = 700;
      root.dataset.animating = "true";
      const stepFrame = (now) => {
        const f = Math.min(1, (now - start) / dur),
          e = f < 0.5 ? 2 * f * f : 1 - 2 * (1 - f) * (1 - f);
        drawMap(f < 1 ? tweenPoints(c.est, from, target, e) : c.cur.aligned, frame);
        if (f < 1) anim = requestAnimationFrame(stepFrame);
        else {
          anim = 0;
          root.dataset.animating = "false";
        }
      };
      drawMap(tweenPoints(c.est, from, target, 0), frame);
      anim = requestAnimationFrame(stepFrame);
    } else {
      drawMap(c.cur.aligned, frame);
      root.dataset.animating = "false";
    }
    shownT = target;
    alongFig.update();
    gaugeFig.update();
    const order =
      c.rpe > c.ate ? "RPE > ATE: local jitter that cancels globally" : "ATE > RPE: small steps that accumulate";
    status.innerHTML =
      `<span class="lk-stat lk-a">ATE <b data-stat="ate">${fmt(c.ate, 3)}</b> m (${ALIGN_LABEL[p.align]})</span>` +
      `<span class="lk-stat lk-b">RPE <b data-stat="rpe">${fmt(c.rpe, 3)}</b> m over ${c.delta === 1 ? "one step" : `${c.delta} steps`}</span>` +
      `<span class="lk-stat">drift <b data-stat="drift">${fmt(c.drift, 1)}</b> % of distance</span>` +
      `<span class="lk-stat" data-stat="order">${order}</span>`;
    const by = c.by;
    note.textContent =
      `ATE without alignment ${fmt(by.none.rmse, 3)} m, after SE ${fmt(by.se.rmse, 3)} m, after Sim ${fmt(by.sim.rmse, 3)} m. ` +
      forgivenText(p) +
      `RPE compares the estimate's motion over Δ = ${c.delta} ${c.delta === 1 ? "step" : "steps"} with ` +
      `the true motion, so a global offset cancels and no alignment is needed: per-step RPE grades jitter, ` +
      `a longer Δ lets drift accumulate into it. Report both numbers, with the alignment and Δ you used.`;
    modeC.set(p.mode);
    pathC.set(p.path);
    amountC.set(p.amount);
    alignC.set(p.align);
    deltaC.set(p.rpe_delta);
    const t2 = performance.now();
    root.dataset.computeMs = (t1 - t0).toFixed(3);
    root.dataset.drawMs = (t2 - t1).toFixed(3);
    const cur = c.cur;
    setAndSave(model, {
      ate: c.ate,
      rpe: c.rpe,
      drift_percent: c.drift,
      path_length: c.length,
      forgiven: c.forgiven,
      ate_by_alignment: { none: by.none.rmse, se: by.se.rmse, sim: by.sim.rmse },
      alignment: { method: p.align, rotation_deg: (cur.theta * 180) / Math.PI, translation: cur.t, scale: cur.s },
    });
  }
  function batch(values, opts) {
    batching = true;
    try {
      setAndSave(model, values);
    } finally {
      batching = false;
    }
    redraw(opts);
  }
  modeC.input.addEventListener("change", () => batch({ mode: modeC.get() }));
  pathC.input.addEventListener("change", () => batch({ path: pathC.get() }));
  amountC.input.addEventListener("input", () => batch({ amount: amountC.get() }));
  deltaC.input.addEventListener("input", () => batch({ rpe_delta: deltaC.get() }));
  alignC.input.addEventListener("change", () => batch({ align: alignC.get() }, { animate: true }));
  alignB.addEventListener("click", () => {
    if (model.get("align") === "none") batch({ align: "se" }, { animate: true });
    else {
      shownT = null;
      redraw({ animate: true });
    } // replay: from the raw estimate to the fit
  });
  reset.addEventListener("click", () => batch(model.get("defaults")));
  const onAlign = () => redraw({ animate: true }),
    onOther = () => redraw(),
    OTHER = ["mode", "path", "amount", "rpe_delta"];
  model.on("change:align", onAlign);
  for (const k of OTHER) model.on(`change:${k}`, onOther);
  redraw();
  return () => {
    if (anim) cancelAnimationFrame(anim);
    for (const f of [mapFig, gaugeFig, alongFig]) f.disconnect();
    model.off("change:align", onAlign);
    for (const k of OTHER) model.off(`change:${k}`, onOther);
  };
}

export default { render };
