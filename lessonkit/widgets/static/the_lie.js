// the_lie (Chapter 0): two filters with identical errors, one honest and one overconfident.
// Filter A claims sigma_a per axis (0.5 m, honest); filter B has errors of the same size but claims
// sigma_b (0.05 m by default). The containment counters give the fraction of steps whose truth lies
// inside each filter's 95% ellipse {e : |e|^2 / sigma^2 <= chi2.ppf(0.95, 2)}.
import {
  TRAIT_RANGES,
  PALETTE,
  NEUTRALS,
  makeRng,
  chi2Quantile,
  svgOpen,
  svgLayer,
  axes,
  polyline,
  dots,
  ellipseFromCov,
  legendHtml,
  scaleLinear,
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
  buttonControl,
  setAndSave,
  setHtml,
} from "./lessonkit_core.js";

// Figure-eight drone path (metres) and two error sequences rescaled so that both filters have a
// per-axis RMSE of exactly sigmaTrue: RMSE = sqrt(mean over steps and axes of e^2).
export function simulateLie({ seed = 7, steps = 200, sigmaTrue = 0.5 } = {}) {
  const rng = makeRng(seed);
  const truth = [],
    eA = [],
    eB = [];
  for (let i = 0; i < steps; i++) {
    const s = (2 * Math.PI * i) / steps;
    truth.push([20 * Math.sin(s), 8 * Math.sin(2 * s)]);
  }
  for (const e of [eA, eB]) {
    let ss = 0;
    for (let i = 0; i < steps; i++) {
      const v = [rng.normal(), rng.normal()];
      ss += v[0] ** 2 + v[1] ** 2;
      e.push(v);
    }
    const k = sigmaTrue / Math.sqrt(ss / (2 * steps));
    for (const v of e) {
      v[0] *= k;
      v[1] *= k;
    }
  }
  const rmse = (e) => Math.sqrt(e.reduce((s, v) => s + v[0] ** 2 + v[1] ** 2, 0) / (2 * e.length));
  const est = (e) => truth.map((p, i) => [p[0] + e[i][0], p[1] + e[i][1]]);
  return { truth, eA, eB, estA: est(eA), estB: est(eB), rmseA: rmse(eA), rmseB: rmse(eB) };
}

// Fraction of steps whose truth lies inside the claimed 95% ellipse (covariance sigma^2 I).
export function containment(errors, sigma, level = 0.95) {
  const k2 = chi2Quantile(level, 2);
  let inside = 0;
  for (const [ex, ey] of errors) if ((ex * ex + ey * ey) / (sigma * sigma) <= k2) inside++;
  return inside / errors.length;
}

// Magnified view (+-1.5 m) around one step: the truth, both estimates and their 95% circles.
function zoomInset(sim, i, sa, sb, k, cx, cy, px, clipId, size = 110) {
  const half = 1.5,
    ppm = size / (2 * half);
  const t = sim.truth[i],
    left = cx - size / 2,
    top = cy - size / 2;
  const zx = (v) => left + size / 2 + (v - t[0]) * ppm,
    zy = (v) => top + size / 2 - (v - t[1]) * ppm;
  const [mx, my] = px(t);
  let g = `<g class="lk-zoom"><rect x="${(mx - 5).toFixed(1)}" y="${(my - 5).toFixed(1)}" width="10" height="10" fill="none" stroke="${PALETTE.ink}"/>`;
  const [lx, ly] = top > my ? [left + size / 2, top] : [left, top + size / 2]; // leader to the inset's near side
  g += `<line x1="${mx.toFixed(1)}" y1="${my.toFixed(1)}" x2="${lx.toFixed(1)}" y2="${ly.toFixed(1)}" stroke="${PALETTE.ink}" stroke-width="0.8" stroke-dasharray="2 2"/>`;
  g += `<rect x="${left.toFixed(1)}" y="${top.toFixed(1)}" width="${size}" height="${size}" fill="${NEUTRALS.white}" stroke="${PALETTE.ink}"/>`;
  g += `<clipPath id="${clipId}"><rect x="${left.toFixed(1)}" y="${top.toFixed(1)}" width="${size}" height="${size}"/></clipPath><g clip-path="url(#${clipId})">`;
  for (const [est, sig, col] of [
    [sim.estA[i], sa, PALETTE.honest],
    [sim.estB[i], sb, PALETTE.overconfident],
  ]) {
    g += ellipseFromCov(
      zx(est[0]),
      zy(est[1]),
      [
        [sig * sig, 0],
        [0, sig * sig],
      ],
      k,
      ppm,
      ppm,
      { stroke: col, width: 1.4, fill: col, opacity: 0.12 },
    );
    g += dots([[zx(est[0]), zy(est[1])]], { r: 3, fill: col });
  }
  g += `${dots([[zx(t[0]), zy(t[1])]], { r: 3.5, fill: PALETTE.truth })}</g>`;
  g += text(left + 4, top + size - 5, `step ${i}, ±${half} m`, { size: 11, fill: NEUTRALS.muted });
  return `${g}</g>`;
}

const CONTROLS = ["sigma_b", "show_ellipses"];

// The track plot for a figure W CSS pixels wide: equal aspect, 48 m of east across the axes box.
function drawTrack(W, sim, { sa, sb, showE, k, clipId }) {
  const box = { left: 52, top: 8, width: W - 62, height: 0 };
  const ppm = box.width / 48; // pixels per metre, same on both axes
  box.height = Math.round(Math.min(330, Math.max(170, ppm * 22)));
  // on a narrow screen the magnified inset would hide the left lobe: it goes below the axes instead
  const insetBelow = showE && box.width < 420,
    insetSize = insetBelow ? 120 : Math.round(Math.min(110, 0.6 * box.height, 0.38 * box.width));
  const plotH = box.top + box.height + 44,
    H = plotH + (insetBelow ? insetSize + 12 : 0);
  const x = scaleLinear(-24, 24, box.left, box.left + box.width);
  const y = scaleLinear(0, 1, box.top + box.height / 2, box.top + box.height / 2 - ppm);
  const yl = -(box.height / 2) / ppm;
  let s = svgOpen(W, H, "Truth trajectory and two filter tracks with identical RMSE");
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(-24, 24, tickCount(box.width, 55)),
    yTicks: niceTicks(yl, -yl, tickCount(box.height, 40)),
    xLabel: "east (m)",
    yLabel: "north (m)",
  });
  const clip = (id) =>
    `<defs><clipPath id="${id}"><rect x="${box.left}" y="${box.top}" width="${box.width}" height="${box.height}"/></clipPath></defs><g clip-path="url(#${id})">`;
  s += clip(clipId);
  const px = (p) => [x(p[0]), y(p[1])];
  const ellipses = (est, sig, col, width, opacity) => {
    let g = "";
    for (let i = 0; i < sim.truth.length; i += 4) {
      const [ex, ey] = px(est[i]);
      g += ellipseFromCov(
        ex,
        ey,
        [
          [sig * sig, 0],
          [0, sig * sig],
        ],
        k,
        ppm,
        ppm,
        { stroke: col, width, fill: col, opacity },
      );
    }
    return g;
  };
  if (showE) s += `<g class="lk-ellipses-a">${ellipses(sim.estA, sa, PALETTE.honest, 0.8, 0.06)}</g>`;
  s += polyline(sim.estA.map(px), { stroke: PALETTE.honest, width: 1.3, opacity: 0.9, cls: "lk-track-a" });
  s += polyline(sim.estB.map(px), { stroke: PALETTE.overconfident, width: 1.3, opacity: 0.9, cls: "lk-track-b" });
  s += polyline(sim.truth.map(px), { stroke: PALETTE.truth, width: 2.4, cls: "lk-truth" });
  if (showE) s += dots(sim.truth.filter((_, i) => i % 4 === 0).map(px), { r: 1.8, fill: PALETTE.truth });
  s += `</g></svg>`;
  // overlay: what filter B's slider moves (its ellipses) and the magnifier; the base above stays put
  let o = svgLayer(W, H);
  if (showE) {
    o += `${clip(`${clipId}-b`)}<g class="lk-ellipses-b">${ellipses(sim.estB, sb, PALETTE.overconfident, 0.9, 0.1)}</g></g>`;
    const [cx, cy] = insetBelow ? [box.left + box.width / 2, plotH + 6 + insetSize / 2] : [x(-10.5), y(0)];
    o += zoomInset(sim, Math.round(sim.truth.length * 0.75), sa, sb, k, cx, cy, px, `${clipId}-zoom`, insetSize);
  }
  return [s, `${o}</svg>`];
}

function render({ model, el }) {
  const root = makeRoot(el, "the_lie", "The lie: same RMSE, different claims");
  const controls = h("div", { class: "lk-controls" });
  const sig = rangeControl(controls, {
    name: "sigma_b",
    label: "Filter B claimed σ (m)",
    ...TRAIT_RANGES.the_lie.sigma_b,
    step: 0.01,
    value: model.get("sigma_b"),
    format: (v) => `${v.toFixed(2)} m`,
  });
  const show = checkboxControl(controls, {
    name: "show_ellipses",
    label: "Show 95% ellipses",
    checked: model.get("show_ellipses"),
  });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  root.append(controls);
  let sim = null,
    simKey = "",
    view = null;
  const clipId = uid("lk-lie-clip");
  const fig = figure(root, { cls: "lk-track", draw: (W) => drawTrack(W, sim, view) });
  const key = h("div", { class: "lk-key-row" });
  const readout = h("div", { class: "lk-readout", "aria-live": "polite" });
  const note = h("div", { class: "lk-note" });
  root.append(key, readout, note);

  function redraw() {
    const seed = model.get("seed"),
      steps = model.get("steps"),
      sigmaTrue = model.get("sigma_true");
    const simId = `${seed}/${steps}/${sigmaTrue}`;
    if (simId !== simKey) {
      sim = simulateLie({ seed, steps, sigmaTrue });
      simKey = simId;
    }
    const sa = model.get("sigma_a"),
      sb = model.get("sigma_b"),
      showE = model.get("show_ellipses");
    const ca = containment(sim.eA, sa),
      cb = containment(sim.eB, sb);
    view = { sa, sb, showE, k: Math.sqrt(chi2Quantile(0.95, 2)), clipId };
    fig.update();
    setHtml(
      key,
      legendHtml([
        [PALETTE.truth, "truth"],
        [PALETTE.honest, `filter A (claims σ = ${sa.toFixed(2)} m)`],
        [PALETTE.overconfident, `filter B (claims σ = ${sb.toFixed(2)} m)`],
      ]),
    );

    const pct = (v) => `${(100 * v).toFixed(0)}%`;
    setHtml(
      readout,
      `<span class="lk-stat lk-a">Filter A: RMSE <b data-stat="rmse_a">${fmt(sim.rmseA)} m</b>, truth inside 95% ellipse <b data-stat="contain_a">${pct(ca)}</b></span>` +
        `<span class="lk-stat lk-b">Filter B: RMSE <b data-stat="rmse_b">${fmt(sim.rmseB)} m</b>, truth inside 95% ellipse <b data-stat="contain_b">${pct(cb)}</b></span>`,
    );
    note.textContent =
      `RMSE per axis over ${sim.truth.length} steps. An honest filter's 95% ellipse holds the truth about 95% of the time; B's errors are ${(sim.rmseB / sb).toFixed(1)}× its claimed σ. ` +
      (showE
        ? "Ellipses are drawn every 4th step (the counters use every step); the inset magnifies one step."
        : "Tick “Show 95% ellipses” to see each filter's claim.");
    sig.set(sb);
    show.set(showE);
    setAndSave(model, { contain_a: ca, contain_b: cb, rmse_a: sim.rmseA, rmse_b: sim.rmseB });
  }

  sig.input.addEventListener("input", () => {
    model.set("sigma_b", sig.get());
    model.save_changes();
  });
  show.input.addEventListener("change", () => {
    model.set("show_ellipses", show.get());
    model.save_changes();
  });
  reset.addEventListener("click", () => {
    setAndSave(model, model.get("defaults"));
    redraw();
  });
  const keys = [...CONTROLS, "sigma_a", "seed", "steps", "sigma_true"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    fig.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
