// nees_prober (Chapter 2): break a 2-state filter's covariance claim both ways and watch NEES react.
// True errors e = L z with L L^T = Sigma(rho) (the claimed variances, true correlation rho); the filter
// claims P = scale * P0. NEES_i = e_i^T P^{-1} e_i (Cholesky solve); the run average is tested against
// [chi2.ppf(0.025, 2N)/N, chi2.ppf(0.975, 2N)/N] ([1.48, 2.59] for N = 50 runs).
import {
  TRAIT_RANGES,
  logRange,
  PALETTE,
  NEUTRALS,
  makeRng,
  cholesky,
  matVec,
  mahalanobisSquared,
  chi2Band,
  chi2Pdf,
  histogram,
  svgOpen,
  axes,
  dots,
  ellipseFromCov,
  legendHtml,
  rect,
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
  buttonControl,
  setAndSave,
  setHtml,
} from "./lessonkit_core.js";

export function proberDraws(seed, runs) {
  const rng = makeRng(seed);
  return Array.from({ length: runs }, () => [rng.normal(), rng.normal()]);
}

// Everything the prober shows, from standard-normal draws z (runs x 2) and the two sliders.
export function proberState(z, { claimedP0, pScale, rho }) {
  const sx = Math.sqrt(claimedP0[0][0]),
    sy = Math.sqrt(claimedP0[1][1]);
  const Sigma = [
    [sx * sx, rho * sx * sy],
    [rho * sx * sy, sy * sy],
  ];
  const L = cholesky(Sigma);
  const P = claimedP0.map((row) => row.map((v) => v * pScale));
  const errors = z.map((zi) => matVec(L, zi));
  const nees = errors.map((e) => mahalanobisSquared(e, P));
  const avg = nees.reduce((s, v) => s + v, 0) / nees.length;
  const band1 = chi2Band(2, 1),
    bandN = chi2Band(2, nees.length);
  const verdict = avg > bandN[1] ? "overconfident" : avg < bandN[0] ? "underconfident" : "consistent";
  const outside3 = nees.filter((v) => v > 9).length;
  return { Sigma, P, errors, nees, avg, band1, bandN, verdict, outside3 };
}

const VERDICT_TEXT = {
  overconfident: "OVERCONFIDENT: the claimed P is too small (or has the wrong tilt)",
  underconfident: "UNDERCONFIDENT: the claimed P is too large",
  consistent: "CONSISTENT: errors match the claimed P",
};

// Panel box for a figure W CSS pixels wide: room for tick labels and axis titles, near-square.
function panelBox(W) {
  const width = W - 62;
  return { left: 54, top: 10, width, height: Math.round(Math.min(300, Math.max(200, 0.9 * width))) };
}

// Left: error dots against the claimed 1/2/3-sigma ellipses (equal aspect, +-1.2 m across).
function drawDots(W, st, clipId) {
  const box = panelBox(W),
    H = box.top + box.height + 46;
  const lim = 1.2,
    ppm = box.width / (2 * lim);
  const x = scaleLinear(-lim, lim, box.left, box.left + box.width);
  const ylim = box.height / 2 / ppm;
  const y = scaleLinear(-ylim, ylim, box.top + box.height, box.top);
  let s = svgOpen(W, H, "Cross-run errors against the claimed 1, 2 and 3 sigma ellipses");
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(-lim, lim, tickCount(box.width, 50)),
    yTicks: niceTicks(-ylim, ylim, tickCount(box.height, 40)),
    xLabel: "x error (m)",
    yLabel: "y error (m)",
    size: 12,
  });
  s += `<defs><clipPath id="${clipId}"><rect x="${box.left}" y="${box.top}" width="${box.width}" height="${box.height}"/></clipPath></defs><g clip-path="url(#${clipId})">`;
  for (const k of [1, 2, 3])
    s += ellipseFromCov(x(0), y(0), st.P, k, ppm, ppm, {
      stroke: PALETTE.honest,
      width: k === 2 ? 1.6 : 1.1,
      dash: k === 3 ? "5 3" : "",
    });
  const inPts = [],
    outPts = [];
  st.errors.forEach((e, i) => {
    (st.nees[i] > 9 ? outPts : inPts).push([x(e[0]), y(e[1])]);
  });
  s += dots(inPts, { r: 3, fill: PALETTE.truth, opacity: 0.85, cls: "lk-dots-in" });
  s += dots(outPts, { r: 4, fill: PALETTE.alarm, cls: "lk-dots-out" });
  return `${s}</g></svg>`;
}

// Right: NEES histogram over the chi-square(2) density, the single-run 95% band shaded.
function drawHist(W, st) {
  const hb = panelBox(W),
    H = hb.top + hb.height + 46,
    hi = 16,
    bins = 16;
  const hist = histogram(st.nees, 0, hi, bins);
  const n = st.nees.length;
  const peak = Math.max(...hist.counts, hist.over, 0.5 * n * hist.width, 1);
  const hx = scaleLinear(0, hi + 2, hb.left, hb.left + hb.width);
  const hy = scaleLinear(0, peak * 1.1, hb.top + hb.height, hb.top);
  let r = svgOpen(W, H, "Histogram of NEES values over the chi-square(2) density");
  r += rect(hx(st.band1[0]), hb.top, hx(st.band1[1]), hb.top + hb.height, { fill: PALETTE.band, opacity: 0.7 });
  r += axes({
    box: hb,
    x: hx,
    y: hy,
    xTicks: hb.width < 240 ? [0, 8, 16] : [0, 4, 8, 12, 16],
    yTicks: niceTicks(0, peak * 1.1, tickCount(hb.height, 40)),
    xLabel: "NEES (2 states)",
    yLabel: "runs",
    xFmt: (v) => (v === 16 ? "16+" : String(v)),
    size: 12,
  });
  let bars = "";
  hist.counts.forEach((c, i) => {
    if (c)
      bars += rect(hx(hist.edges[i]) + 0.5, hy(c), hx(hist.edges[i + 1]) - 0.5, hy(0), {
        fill: PALETTE.overconfident,
        opacity: 0.55,
      });
  });
  if (hist.over)
    bars += rect(hx(hi) + 0.5, hy(hist.over), hx(hi + 2) - 0.5, hy(0), { fill: PALETTE.alarm, opacity: 0.8 });
  r += `<g class="lk-hist-bars">${bars}</g>`;
  const curve = [];
  for (let v = 0.05; v <= hi; v += 0.1) curve.push([hx(v), hy(chi2Pdf(v, 2) * n * hist.width)]);
  r += `<polyline points="${curve.map(([a, b]) => `${a.toFixed(1)},${b.toFixed(1)}`).join(" ")}" fill="none" stroke="${PALETTE.ink}" stroke-width="1.8"/>`;
  return `${r}</svg>`;
}

// Needle: the N-run average against its band, on a 0..8 scale.
function drawNeedle(W, st) {
  const nb = { left: 14, top: 14, width: W - 28, height: 24 },
    NH = 82,
    nmax = 8,
    n = st.nees.length;
  const nx = scaleLinear(0, nmax, nb.left, nb.left + nb.width);
  const avgC = Math.min(st.avg, nmax);
  const vcol =
    st.verdict === "consistent"
      ? PALETTE.truth
      : st.verdict === "overconfident"
        ? PALETTE.overconfident
        : PALETTE.underconfident;
  let q = svgOpen(W, NH, `Average NEES ${fmt(st.avg)} against its ${n}-run band`);
  q += rect(nx(0), nb.top, nx(nmax), nb.top + nb.height, { fill: NEUTRALS.panel, stroke: PALETTE.ink });
  q += rect(nx(st.bandN[0]), nb.top, nx(st.bandN[1]), nb.top + nb.height, { fill: PALETTE.band });
  q += axes({ box: nb, x: nx, y: (v) => v, xTicks: [0, 1, 2, 3, 4, 5, 6, 7, 8], xLabel: "", grid: false, size: 12 });
  q += `<line class="lk-needle-line" x1="${nx(avgC).toFixed(1)}" x2="${nx(avgC).toFixed(1)}" y1="${nb.top - 6}" y2="${nb.top + nb.height + 6}" stroke="${vcol}" stroke-width="4"/>`;
  q += text(
    nb.left + nb.width,
    NH - 4,
    `${n}-run average ${fmt(st.avg)}${st.avg > nmax ? " (off scale)" : ""}; band [${fmt(st.bandN[0])}, ${fmt(st.bandN[1])}]`,
    { anchor: "end", size: 12 },
  );
  return `${q}</svg>`;
}

function render({ model, el }) {
  const root = makeRoot(el, "nees_prober", "NEES prober: is the claimed covariance honest?");
  const controls = h("div", { class: "lk-controls" });
  const scale = rangeControl(controls, {
    name: "p_scale",
    label: "Claimed P scale",
    ...logRange(TRAIT_RANGES.nees_prober.p_scale),
    step: 0.01,
    value: model.get("p_scale"),
    toSlider: (v) => Math.log10(v),
    fromSlider: (s) => +(10 ** s).toPrecision(3),
    format: (v) => `×${v.toPrecision(3)}`,
  });
  const rhoC = rangeControl(controls, {
    name: "rho",
    label: "True error correlation ρ",
    ...TRAIT_RANGES.nees_prober.rho,
    step: 0.01,
    value: model.get("rho"),
    format: (v) => v.toFixed(2),
  });
  const redraw_ = buttonControl(controls, { name: "new_runs", label: "Draw new runs" });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const row = h("div", { class: "lk-row" });
  root.append(controls, row);
  let st = null;
  const clipId = uid("lk-prober-clip");
  const figs = [
    figure(row, { cls: "lk-dots", draw: (W) => drawDots(W, st, clipId) }),
    figure(row, { cls: "lk-hist", draw: (W) => drawHist(W, st) }),
  ];
  const key = h("div", { class: "lk-key-row" });
  root.append(key);
  figs.push(figure(root, { cls: "lk-needle", draw: (W) => drawNeedle(W, st) }));
  const verdictEl = h("div", { class: "lk-readout", "aria-live": "polite" });
  root.append(verdictEl);

  let z = null,
    zKey = "";
  function redraw() {
    const seed = model.get("seed"),
      runs = model.get("runs");
    if (`${seed}/${runs}` !== zKey) {
      z = proberDraws(seed, runs);
      zKey = `${seed}/${runs}`;
    }
    st = proberState(z, { claimedP0: model.get("claimed_p0"), pScale: model.get("p_scale"), rho: model.get("rho") });
    for (const f of figs) f.update();
    const n = st.nees.length;
    setHtml(
      key,
      legendHtml([
        [PALETTE.honest, "claimed 1σ / 2σ / 3σ ellipses"],
        [PALETTE.truth, "error of one run", "dot"],
        [PALETTE.alarm, `outside 3σ: ${st.outside3}`, "dot"],
        [PALETTE.overconfident, "NEES of the runs", "box"],
        [PALETTE.ink, "χ²(2) density × runs"],
        [PALETTE.band, `single-run 95% band [${fmt(st.band1[0], 3)}, ${fmt(st.band1[1])}]`, "box"],
      ]),
    );
    setHtml(
      verdictEl,
      `<span class="lk-verdict" data-verdict="${st.verdict}">${VERDICT_TEXT[st.verdict]}</span>` +
        `<span class="lk-stat">average NEES <b data-stat="avg_nees">${fmt(st.avg)}</b> (expected 2)</span>` +
        `<span class="lk-stat">runs outside 3σ: <b data-stat="outside3">${st.outside3}</b> of ${n}</span>`,
    );
    scale.set(model.get("p_scale"));
    rhoC.set(model.get("rho"));
    setAndSave(model, { avg_nees: st.avg, verdict: st.verdict, nees_values: st.nees, outside_3sigma: st.outside3 });
  }

  scale.input.addEventListener("input", () => {
    model.set("p_scale", scale.get());
    model.save_changes();
  });
  rhoC.input.addEventListener("input", () => {
    model.set("rho", rhoC.get());
    model.save_changes();
  });
  redraw_.addEventListener("click", () => {
    model.set("seed", (model.get("seed") + 1) >>> 0);
    model.save_changes();
  });
  reset.addEventListener("click", () => {
    setAndSave(model, model.get("defaults"));
    redraw();
  });
  const keys = ["p_scale", "rho", "seed", "runs", "claimed_p0"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    for (const f of figs) f.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
