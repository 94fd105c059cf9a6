// distribution (Chapter 1): N runs' per-run RMSE as a box plot and an ECDF, and which summary one
// failed run moves. Runs beyond the upper fence Q3 + 1.5 IQR of all runs count as failed; the toggle
// removes them. Mean and median with and without them (the lesson's ten runs: mean 0.692 -> 0.313 m,
// median 0.315 -> 0.310 m). Quartiles are numpy's linear ones (fiveNumberSummary in the core).
import {
  TRAIT_RANGES,
  PALETTE,
  NEUTRALS,
  mean,
  fiveNumberSummary,
  ecdf,
  svgOpen,
  axes,
  polyline,
  dots,
  rect,
  text,
  scaleLinear,
  niceTicks,
  tickCount,
  legendHtml,
  fmt,
  makeRoot,
  h,
  figure,
  rangeControl,
  checkboxControl,
  buttonControl,
  setAndSave,
  setHtml,
} from "./lessonkit_core.js";

// Everything the widget shows, from the runs and the two controls (no DOM).
// worst: value given to the largest run (null keeps the data); dropFailed: remove runs beyond the fence.
export function distributionState(runs, { worst = null, dropFailed = false } = {}) {
  if (!(runs.length >= 3)) throw new Error("distributionState: need at least 3 runs");
  const data = Array.from(runs, Number);
  let iWorst = 0;
  for (let i = 1; i < data.length; i++) if (data[i] > data[iWorst]) iWorst = i;
  if (worst !== null && worst !== undefined) data[iWorst] = worst;
  const all = fiveNumberSummary(data);
  const failed = data.map((v) => v > all.upperFence);
  const passing = data.filter((_, i) => !failed[i]);
  const kept = dropFailed ? passing : data;
  const shown = fiveNumberSummary(kept);
  const medianOf = (a) => fiveNumberSummary(a).median;
  return {
    data,
    iWorst,
    all,
    failed,
    kept,
    shown,
    nFailed: failed.filter(Boolean).length,
    mean: mean(kept),
    median: shown.median,
    meanAll: mean(data),
    medianAll: all.median,
    meanPassing: mean(passing),
    medianPassing: medianOf(passing),
  };
}

// Which summary the failed runs move, in words computed from the numbers.
export function shiftVerdict(st) {
  if (!st.nFailed)
    return "No run lies beyond the fence, so there is no failed run to remove; move the worst run's RMSE up to make one.";
  const rm = Math.abs(st.meanAll - st.meanPassing) / st.meanAll,
    rmed = Math.abs(st.medianAll - st.medianPassing) / st.medianAll;
  const which = rm > rmed ? "mean" : "median";
  const runs = st.nFailed === 1 ? "the failed run" : `the ${st.nFailed} failed runs`;
  const pct = (from, to, d) => {
    const r = (to - from) / from;
    return `${r < 0 ? "−" : "+"}${Math.abs(100 * r).toFixed(d)}%`;
  };
  return (
    `Removing ${runs} (of ${st.data.length}) takes the mean from ${fmt(st.meanAll, 3)} to ${fmt(st.meanPassing, 3)} ` +
    `m (${pct(st.meanAll, st.meanPassing, 0)}) and the median from ${fmt(st.medianAll, 3)} to ${fmt(st.medianPassing, 3)} ` +
    `m (${pct(st.medianAll, st.medianPassing, 1)}): the ${which} is the summary the outlier moves. Report ` +
    `the median, the mean, the max and the failure count together.`
  );
}

const COL = {
  run: PALETTE.truth,
  median: PALETTE.honest,
  mean: PALETTE.overconfident,
  failed: PALETTE.alarm,
  fence: PALETTE.measurement,
};

// Horizontal box plot on a scale fitted to the bulk of ALL runs (so the toggle does not rescale it);
// values above that scale (the failed run, and the mean it drags) are pinned in a zone at the right
// after an axis break, each labelled with its true value.
function drawBox(W, st) {
  const all = st.all,
    span0 = Math.max(all.upperFence, all.whiskerHigh) - all.min || Math.abs(all.min) || 1;
  const lo = all.min - 0.12 * span0,
    hi = Math.max(all.upperFence, all.whiskerHigh) + 0.12 * span0;
  const offVals = [...st.data.filter((v) => v > hi), st.mean].filter((v) => v > hi);
  const zone = offVals.length ? 74 : 0;
  const box = { left: 14, top: 34, width: W - 28 - zone, height: 74 };
  const x = scaleLinear(lo, hi, box.left, box.left + box.width);
  const topV = Math.max(...st.data, st.mean);
  const zx = (v) => box.left + box.width + 22 + (zone - 34) * (topV > hi ? Math.log(v / hi) / Math.log(topV / hi) : 0);
  const px = (v) => (v > hi ? zx(v) : x(v));
  const H = box.top + box.height + 42,
    s5 = st.shown,
    yMid = box.top + 30,
    bh = 26;
  let s = svgOpen(
    W,
    H,
    `Box plot of ${st.kept.length} runs: median ${fmt(s5.median, 3)} m, quartiles ${fmt(s5.q1, 3)} and ${fmt(s5.q3, 3)} m`,
  );
  s += axes({
    box,
    x,
    y: (v) => v,
    xTicks: niceTicks(lo, hi, tickCount(box.width, 60)),
    xLabel: "per-run RMSE (m)",
    grid: false,
    xFmt: (v) => String(+v.toFixed(3)),
  });
  if (zone) {
    const bx = box.left + box.width;
    s += `<path d="M${bx + 4} ${box.top + box.height + 6} l6 -12 M${bx + 10} ${box.top + box.height + 6} l6 -12" stroke="${PALETTE.ink}" stroke-width="1.2"/>`;
    s += rect(bx + 12, box.top, W - 4, box.top + box.height, { fill: NEUTRALS.panel, stroke: PALETTE.band });
    s += text(bx + 12 + (W - 16 - bx) / 2, box.top + box.height + 16, "off scale", {
      anchor: "middle",
      size: 11,
      fill: NEUTRALS.muted,
    });
  }
  // fence of all runs
  const fx = x(all.upperFence);
  s += `<line class="lk-fence" x1="${fx.toFixed(1)}" x2="${fx.toFixed(1)}" y1="${box.top}" y2="${box.top + box.height}" stroke="${COL.fence}" stroke-dasharray="4 3" stroke-width="1.3"/>`;
  s += text(fx, box.top - 6, `fence ${fmt(all.upperFence, 3)}`, {
    anchor: fx > box.left + box.width - 60 ? "end" : "middle",
    size: 11,
    fill: NEUTRALS.muted,
  });
  // whiskers, box, median
  const wl = x(s5.whiskerLow),
    wh = px(s5.whiskerHigh),
    b1 = x(s5.q1),
    b3 = px(s5.q3),
    m = px(s5.median);
  s +=
    `<g class="lk-box"><line x1="${wl.toFixed(1)}" x2="${b1.toFixed(1)}" y1="${yMid}" y2="${yMid}" ` +
    `stroke="${PALETTE.ink}"/><line x1="${b3.toFixed(1)}" x2="${wh.toFixed(1)}" y1="${yMid}" y2="${yMid}" ` +
    `stroke="${PALETTE.ink}"/>`;
  for (const w of [wl, wh])
    s += `<line x1="${w.toFixed(1)}" x2="${w.toFixed(1)}" y1="${yMid - 8}" y2="${yMid + 8}" stroke="${PALETTE.ink}"/>`;
  s += rect(b1, yMid - bh / 2, b3, yMid + bh / 2, { fill: PALETTE.honest, opacity: 0.25, stroke: PALETTE.ink });
  s += `<line class="lk-median" x1="${m.toFixed(1)}" x2="${m.toFixed(1)}" y1="${yMid - bh / 2}" y2="${yMid + bh / 2}" stroke="${COL.median}" stroke-width="3.5"/></g>`;
  // the runs as a strip of dots under the box; failed ones red; removed ones hollow
  const strip = box.top + box.height - 12;
  const kept = [],
    failedPts = [];
  st.data.forEach((v, i) => {
    if (!st.failed[i]) kept.push([px(v), strip]);
  });
  s += dots(kept, { r: 3.2, fill: COL.run, opacity: 0.75, cls: "lk-runs" });
  st.data.forEach((v, i) => {
    if (st.failed[i]) failedPts.push([px(v), v]);
  });
  const removed = st.kept.length < st.data.length;
  for (const [p, v] of failedPts) {
    s += removed
      ? `<circle class="lk-removed" cx="${p.toFixed(1)}" cy="${strip}" r="4" fill="${NEUTRALS.white}" stroke="${COL.failed}" stroke-width="1.5"/>`
      : dots([[p, strip]], { r: 4.5, fill: COL.failed, cls: "lk-outlier" });
    // one failed run: its true value beside it; several: one count label (the readout lists the values)
    if (failedPts.length === 1)
      s += text(p, strip - 9, `${fmt(v)} m${removed ? " (removed)" : ""}`, {
        anchor: p > W - 60 ? "end" : "middle",
        size: 11,
        fill: COL.failed,
      });
  }
  if (failedPts.length > 1)
    s += text(W - 6, strip - 10, `${failedPts.length} failed${removed ? ", removed" : ""}`, {
      anchor: "end",
      size: 11,
      fill: COL.failed,
    });
  // the mean as a diamond above the box
  const mx = px(st.mean),
    my = box.top + 8;
  s += `<path class="lk-mean" d="M${mx.toFixed(1)} ${my - 6} l6 6 l-6 6 l-6 -6 z" fill="${COL.mean}"/>`;
  s += text(mx + (mx > W - 70 ? -9 : 9), my + 4, `mean ${fmt(st.mean, 3)}`, {
    anchor: mx > W - 70 ? "end" : "start",
    size: 11,
    fill: COL.mean,
  });
  return `${s}</svg>`;
}

// ECDF of the runs shown (solid) on the range of all runs; with the failed run removed, the ECDF of all
// runs stays as a dashed ghost. Median and mean as vertical lines; the widest gap between runs labelled.
function drawEcdf(W, st) {
  const box = { left: 48, top: 12, width: W - 60, height: 0 };
  box.height = Math.round(Math.min(230, Math.max(170, 0.42 * box.width)));
  const H = box.top + box.height + 44,
    xmax = Math.max(...st.data) * 1.05;
  const x = scaleLinear(0, xmax, box.left, box.left + box.width),
    y = scaleLinear(0, 1, box.top + box.height, box.top);
  let s = svgOpen(W, H, `Empirical CDF of ${st.kept.length} runs' RMSE`);
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(0, xmax, tickCount(box.width, 55)),
    yTicks: [0, 0.25, 0.5, 0.75, 1],
    xLabel: "per-run RMSE (m)",
    yLabel: "fraction of runs ≤ x",
    yFmt: (v) => `${Math.round(100 * v)}%`,
  });
  const steps = (vals) => {
    const { x: xs, F } = ecdf(vals),
      pts = [[x(0), y(0)]];
    xs.forEach((v, i) => {
      pts.push([x(v), y(i ? F[i - 1] : 0)], [x(v), y(F[i])]);
    });
    pts.push([x(xmax), y(1)]);
    return { xs, F, pts };
  };
  if (st.kept.length < st.data.length)
    s += polyline(steps(st.data).pts, { stroke: PALETTE.measurement, width: 1.4, dash: "4 3", cls: "lk-ecdf-all" });
  const e = steps(st.kept);
  s += polyline(e.pts, { stroke: COL.run, width: 2, cls: "lk-ecdf" });
  const ok = [],
    bad = [];
  e.xs.forEach((v, i) => {
    (v > st.all.upperFence ? bad : ok).push([x(v), y(e.F[i])]);
  });
  s += dots(ok, { r: 3, fill: COL.run }) + dots(bad, { r: 4.5, fill: COL.failed, cls: "lk-ecdf-failed" });
  // the widest gap between consecutive runs: the plateau that is the tail
  let g0 = 0,
    g1 = 0;
  for (let i = 1; i < e.xs.length; i++)
    if (e.xs[i] - e.xs[i - 1] > g1 - g0) {
      g0 = e.xs[i - 1];
      g1 = e.xs[i];
    }
  if (g1 - g0 > 0.3 * xmax) {
    const Fk = e.F[e.xs.lastIndexOf(g0)];
    const label = `flat: no run between ${fmt(g0)} and ${fmt(g1)} m`,
      tw = 6.2 * label.length,
      right = box.left + box.width;
    const [lx, anchor] =
      x(g0) + 8 + tw <= right
        ? [x(g0) + 8, "start"]
        : x(g1) - 8 - tw >= box.left
          ? [x(g1) - 8, "end"]
          : [right - 4, "end"];
    s += text(lx, y(Fk) + 16, label, { anchor, size: 11, fill: NEUTRALS.muted });
  }
  const vline = (v, col, dash, cls) =>
    `<line class="${cls}" x1="${x(v).toFixed(1)}" x2="${x(v).toFixed(1)}" y1="${box.top}" y2="${box.top + box.height}" ` +
    `stroke="${col}" stroke-width="1.6"${dash ? ` stroke-dasharray="${dash}"` : ""}/>`;
  s += vline(st.median, COL.median, "", "lk-ecdf-median") + vline(st.mean, COL.mean, "6 4", "lk-ecdf-mean");
  return `${s}</svg>`;
}

function render({ model, el }) {
  const root = makeRoot(el, "distribution", `${model.get("runs").length} runs' RMSE: box plot, ECDF, mean and median`);
  const controls = h("div", { class: "lk-controls" });
  const drop = checkboxControl(controls, {
    name: "drop_failed",
    label: "Remove the failed run",
    checked: model.get("drop_failed"),
  });
  const worstOf = () => {
    const w = model.get("worst_rmse");
    return w === null || w === undefined ? Math.max(...model.get("runs")) : w;
  };
  const worstC = rangeControl(controls, {
    name: "worst_rmse",
    label: "Worst run's RMSE (m)",
    ...TRAIT_RANGES.distribution.worst_rmse,
    step: 0.01,
    value: worstOf(),
    format: (v) => `${v.toFixed(2)} m`,
  });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const readout = h("div", { class: "lk-readout", "aria-live": "polite" });
  root.append(controls, readout);
  let st = null;
  const figs = [
    figure(root, { cls: "lk-boxplot", draw: (W) => drawBox(W, st) }),
    figure(root, { cls: "lk-ecdf-fig", draw: (W) => drawEcdf(W, st) }),
  ];
  const key = h("div", { class: "lk-key-row" });
  const verdict = h("div", { class: "lk-note lk-verdict-text" });
  const note = h("div", { class: "lk-note" });
  root.append(key, verdict, note);

  function redraw() {
    const w = model.get("worst_rmse");
    st = distributionState(model.get("runs"), { worst: w, dropFailed: model.get("drop_failed") });
    for (const f of figs) f.update();
    const s5 = st.shown,
      n = st.data.length;
    setHtml(
      key,
      legendHtml([
        [COL.run, "one run", "dot"],
        [COL.failed, "failed run (beyond the fence)", "dot"],
        [COL.median, "median"],
        [COL.mean, "mean", "dash"],
        [COL.fence, "fence Q3 + 1.5 IQR (all runs)", "dash"],
      ]),
    );
    setHtml(
      readout,
      `<span class="lk-stat lk-b">mean <b data-stat="mean">${fmt(st.mean, 3)} m</b> <small>(all ${fmt(st.meanAll, 3)}, without failed ${fmt(st.meanPassing, 3)})</small></span>` +
        `<span class="lk-stat lk-a">median <b data-stat="median">${fmt(st.median, 3)} m</b> <small>(all ${fmt(st.medianAll, 3)}, without failed ${fmt(st.medianPassing, 3)})</small></span>` +
        `<span class="lk-stat">Q1 <b data-stat="q1">${fmt(s5.q1, 4)}</b>, Q3 <b data-stat="q3">${fmt(s5.q3, 4)}</b>, IQR <b data-stat="iqr">${fmt(s5.iqr, 4)}</b> m</span>` +
        `<span class="lk-stat">min <b data-stat="min">${fmt(s5.min)}</b>, max <b data-stat="max">${fmt(s5.max)}</b> m</span>` +
        `<span class="lk-stat">failed <b data-stat="failures">${st.nFailed}/${n}</b>${
          st.nFailed
            ? `: ${st.data
                .filter((_, i) => st.failed[i])
                .sort((a, b) => a - b)
                .map((v) => fmt(v))
                .join(", ")} m`
            : ""
        }${st.kept.length < n ? " (removed)" : ""}</span>`,
    );
    verdict.textContent = shiftVerdict(st);
    note.textContent =
      `Box: Q1 to Q3 (numpy's linear quartiles) with the median; whiskers reach the ` +
      `last runs inside the fences; the fence is Q3 + 1.5 IQR of all ${n} runs. ECDF: the fraction of runs ` +
      `at or below each RMSE.`;
    drop.set(model.get("drop_failed"));
    worstC.set(st.data[st.iWorst]);
    setAndSave(model, {
      mean: st.mean,
      median: st.median,
      q1: s5.q1,
      q3: s5.q3,
      iqr: s5.iqr,
      fence: s5.upperFence,
      outliers: s5.outliers,
      n_shown: st.kept.length,
      failed_runs: st.data.filter((_, i) => st.failed[i]),
      mean_all: st.meanAll,
      median_all: st.medianAll,
      mean_passing: st.meanPassing,
      median_passing: st.medianPassing,
    });
  }

  drop.input.addEventListener("change", () => {
    model.set("drop_failed", drop.get());
    model.save_changes();
  });
  worstC.input.addEventListener("input", () => {
    model.set("worst_rmse", worstC.get());
    model.save_changes();
  });
  reset.addEventListener("click", () => {
    setAndSave(model, model.get("defaults"));
    redraw();
  });
  const keys = ["runs", "worst_rmse", "drop_failed"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    for (const f of figs) f.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
