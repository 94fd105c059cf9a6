// honest_meter (Chapter 7): robot trials as ticks and crosses, the observed success rate with its live
// 95% Wilson interval, a hidden true rate to reveal, "paper mode" (rerun 20-trial batches until one
// reaches 90% and count the honest batches thrown away: the winner's curse) and a two-robot
// comparison whose verdict lamp lights only when the two Wilson intervals do not overlap.
// Everything is a function of (seed, true rates, trial counts, paper round): trial i of a robot succeeds
// when its i-th uniform draw is below the true rate, so animation only changes how fast the counts grow.
import {
  TRAIT_RANGES,
  WIDGET_CONSTANTS,
  PALETTE,
  NEUTRALS,
  makeRng,
  wilsonInterval,
  lgamma,
  svgOpen,
  axes,
  rect,
  scaleLinear,
  text,
  makeRoot,
  h,
  figure,
  rangeControl,
  checkboxControl,
  buttonControl,
  setAndSave,
} from "./lessonkit_core.js";

// trials per paper-mode batch and the headline rate that gets published (lessonkit/widgets/honest_meter.py),
// the sliders' ranges (HonestMeter's traits), via _constants.js
export const { BATCH, PUBLISH_AT, MAX_BATCHES } = WIDGET_CONSTANTS.honest_meter; // MAX_BATCHES: paper mode gives up
const RANGES = TRAIT_RANGES.honest_meter;
export const MAX_TRIALS = RANGES.n_a.max;
export const SHOWN_TRIALS = 100; // ticks/crosses drawn (the most recent ones)

// The uniforms behind one robot's trials (robot 0 = A, 1 = B).
export function trialDraws(seed, robot, n = MAX_TRIALS) {
  const rng = makeRng((seed * 2 + robot + 1) >>> 0);
  return Float64Array.from({ length: n }, () => rng.uniform());
}
export function outcomes(draws, p, n) {
  return Array.from(draws.subarray(0, n), (u) => u < p);
}
export function successes(draws, p, n) {
  let k = 0;
  for (let i = 0; i < n; i++) if (draws[i] < p) k++;
  return k;
}

// 95% Wilson score interval as lessonkit.trials.wilson_interval: exactly 0 at k = 0 and 1 at k = n; with
// no trials yet, the whole [0, 1].
export function wilson(k, n, confidence = 0.95) {
  if (n === 0) return [0, 1];
  const [lo, hi] = wilsonInterval(k, n, confidence);
  return [k === 0 ? 0 : lo, k === n ? 1 : hi];
}

// The comparison verdict: distinguishable only when the two intervals do not overlap.
export function separated(a, b) {
  return a[0] > b[1] || b[0] > a[1];
}

// Binomial(n, p) probability mass at k (for the "what one robot produces" overlay).
export function binomPmf(k, n, p) {
  if (p <= 0) return k === 0 ? 1 : 0;
  if (p >= 1) return k === n ? 1 : 0;
  return Math.exp(lgamma(n + 1) - lgamma(k + 1) - lgamma(n - k + 1) + k * Math.log(p) + (n - k) * Math.log1p(-p));
}

// Paper mode: run 20-trial batches of a robot with true rate p until one reaches PUBLISH_AT.
// Returns { counts: successes of every batch run (the last one is published unless gaveUp),
//           discarded, published (successes of the published batch or null), gaveUp }.
export function paperMode(seed, round, p, { batch = BATCH, threshold = PUBLISH_AT, maxBatches = MAX_BATCHES } = {}) {
  const rng = makeRng((0x9e3779b9 ^ (seed * 7919 + round * 104729)) >>> 0);
  const need = Math.ceil(threshold * batch - 1e-9),
    counts = [];
  for (let b = 0; b < maxBatches; b++) {
    let k = 0;
    for (let i = 0; i < batch; i++) if (rng.uniform() < p) k++;
    counts.push(k);
    if (k >= need) return { counts, discarded: counts.length - 1, published: k, gaveUp: false };
  }
  return { counts, discarded: counts.length, published: null, gaveUp: true };
}

// "New mystery robot": a true rate drawn uniformly from [0.50, 0.95] (to the percent) for press `round`.
export function mysteryRate(seed, round) {
  const u = makeRng((seed * 7919 + round * 104729 + 17) >>> 0).uniform();
  return Math.round(100 * (0.5 + 0.45 * u)) / 100;
}

export function histogram21(counts, upto = counts.length, batch = BATCH) {
  const hist = new Array(batch + 1).fill(0);
  for (let i = 0; i < upto; i++) hist[counts[i]]++;
  return hist;
}

// ---------------------------------------------------------------- drawing
const FS = 13;
const COL = { a: PALETTE.honest, b: PALETTE.overconfident };
const pct = (v) => `${(100 * v).toFixed(0)}%`;

function trialsSvg(label, outs, colour, VW = 400) {
  const n = outs.length,
    shown = outs.slice(Math.max(0, n - SHOWN_TRIALS)),
    first = n - shown.length;
  const cols = 20,
    left = 30,
    cell = Math.max(12, Math.min(19, (VW - 2 * left) / cols)),
    rows = Math.max(1, Math.ceil(shown.length / cols)),
    top = 30;
  const H = top + rows * cell + 24;
  let s = svgOpen(VW, H, `${label}: the last ${shown.length} trials as ticks and crosses`);
  const k = outs.filter(Boolean).length;
  s += text(left, 16, `${label}: ${k}/${n} successes`, { size: FS, weight: "bold", fill: colour });
  let ticks = "",
    crosses = "";
  shown.forEach((ok, i) => {
    const cx = left + (i % cols) * cell + cell / 2,
      cy = top + Math.floor(i / cols) * cell + cell / 2;
    if (ok) ticks += `M${(cx - 5).toFixed(1)} ${cy.toFixed(1)}l3.5 4l7 -8`;
    else crosses += `M${(cx - 4.5).toFixed(1)} ${(cy - 4.5).toFixed(1)}l9 9m0 -9l-9 9`;
  });
  s += `<rect x="${left - 2}" y="${top - 2}" width="${cols * cell + 4}" height="${rows * cell + 4}" fill="${NEUTRALS.paper}" stroke="${PALETTE.band}"/>`;
  s += `<path class="lk-ticks" d="${ticks}" stroke="${PALETTE.truth}" stroke-width="2.2" fill="none" stroke-linecap="round"/>`;
  s += `<path class="lk-crosses" d="${crosses}" stroke="${PALETTE.alarm}" stroke-width="2" fill="none" stroke-linecap="round"/>`;
  s += text(
    left,
    H - 6,
    n === 0
      ? "no trials yet: press Run"
      : first > 0
        ? `latest ${shown.length} shown (trials ${first + 1}–${n})`
        : `trials 1–${n}`,
    { size: 12, fill: NEUTRALS.muted },
  );
  return `${s}</svg>`;
}

function meterSvg(rows, reveal, sep, VW = 400) {
  const H = 70 + 52 * rows.length,
    box = { left: 20, top: 30, width: VW - 40, height: 52 * rows.length };
  const x = scaleLinear(0, 1, box.left, box.left + box.width),
    y0 = box.top;
  let s = svgOpen(VW, H, "Observed success rates with their 95% Wilson intervals");
  s += text(box.left, 16, "Observed rate, 95% Wilson interval", { size: FS, weight: "bold" });
  s += axes({
    box,
    x,
    y: (v) => v,
    xTicks: [0, 0.2, 0.4, 0.6, 0.8, 1],
    xFmt: (v) => pct(v),
    xLabel: "success rate",
    grid: false,
    size: 12,
  });
  for (let g = 0.1; g < 1; g += 0.1)
    s += `<line x1="${x(g).toFixed(1)}" x2="${x(g).toFixed(1)}" y1="${box.top}" y2="${box.top + box.height}" stroke="${NEUTRALS.grid}"/>`;
  rows.forEach((r, i) => {
    const cy = y0 + 52 * i + 30,
      col = COL[r.key];
    s += text(
      box.left + 4,
      cy - 14,
      `${r.label}: ${r.n ? `${r.k}/${r.n} = ${pct(r.k / r.n)}` : "no trials"}, [${pct(r.ci[0])}, ${pct(r.ci[1])}]`,
      { size: 12, fill: col },
    );
    s +=
      `<line class="lk-ci-${r.key}" x1="${x(r.ci[0]).toFixed(1)}" x2="${x(r.ci[1]).toFixed(1)}" y1="${cy}" ` +
      `y2="${cy}" stroke="${col}" stroke-width="6" stroke-linecap="butt" stroke-opacity="0.55"/>`;
    for (const e of r.ci)
      s += `<line x1="${x(e).toFixed(1)}" x2="${x(e).toFixed(1)}" y1="${cy - 8}" y2="${cy + 8}" stroke="${col}" stroke-width="2"/>`;
    if (r.n)
      s += `<circle class="lk-rate-${r.key}" cx="${x(r.k / r.n).toFixed(1)}" cy="${cy}" r="5.5" fill="${col}" stroke="${NEUTRALS.white}" stroke-width="1.5"/>`;
    if (reveal) {
      const tx = x(r.p);
      s += `<path class="lk-true-${r.key}" d="M${tx.toFixed(1)} ${cy - 10}l6 10l-6 10l-6 -10z" fill="${PALETTE.truth}" stroke="${NEUTRALS.white}"/>`;
    }
  });
  if (rows.length > 1)
    s += text(box.left + box.width, H - 4, sep ? "intervals separate" : "intervals overlap", {
      anchor: "end",
      size: 12,
      fill: sep ? PALETTE.truth : NEUTRALS.muted,
      cls: "lk-overlap",
    });
  return `${s}</svg>`;
}

function paperSvg(res, shownBatches, p, reveal, VW = 400) {
  const H = 250,
    box = { left: 64, top: 30, width: VW - 80, height: 150 };
  const x = scaleLinear(-0.5, BATCH + 0.5, box.left, box.left + box.width);
  let s = svgOpen(VW, H, "Paper mode: success counts of every 20-trial batch run until one reached 90%");
  s += text(
    12,
    14,
    VW >= 440 ? "Paper mode: 20-trial batches until one hits 90%" : "Paper mode: rerun batches until 90%",
    { size: FS, weight: "bold" },
  );
  if (!res) {
    s += axes({
      box,
      x,
      y: (v) => v,
      xTicks: [0, 5, 10, 15, 20],
      xLabel: "successes in a 20-trial batch",
      grid: false,
      size: 12,
    });
    s += text(box.left + box.width / 2, box.top + box.height / 2, "press “Paper mode”", {
      anchor: "middle",
      size: 13,
      fill: NEUTRALS.muted,
    });
    return `${s}</svg>`;
  }
  const upto = Math.min(shownBatches, res.counts.length),
    hist = histogram21(res.counts, upto);
  const done = upto === res.counts.length;
  const peak = Math.max(1, ...hist, upto * binomPmf(Math.round(p * BATCH), BATCH, p));
  const y = scaleLinear(0, peak * 1.12, box.top + box.height, box.top);
  s += rect(x(Math.ceil(PUBLISH_AT * BATCH) - 0.5), box.top, x(BATCH + 0.5), box.top + box.height, {
    fill: NEUTRALS.alarm_tint,
  });
  const yt = [0, Math.round(peak / 2), Math.round(peak)].filter((v, i, a) => a.indexOf(v) === i);
  s += axes({
    box,
    x,
    y,
    xTicks: [0, 5, 10, 15, 18, 20],
    yTicks: yt,
    xLabel: "successes in a 20-trial batch",
    yLabel: "batches",
    size: 12,
  });
  let bars = "";
  hist.forEach((c, k) => {
    if (!c) return;
    const pub = done && !res.gaveUp && k === res.published;
    const hgt = pub ? c - 1 : c;
    if (hgt > 0) bars += rect(x(k - 0.4), y(hgt), x(k + 0.4), y(0), { fill: PALETTE.measurement, opacity: 0.85 });
    if (pub) bars += rect(x(k - 0.4), y(c), x(k + 0.4), y(c - 1), { fill: PALETTE.alarm, cls: "lk-published" });
  });
  s += `<g class="lk-paper-bars">${bars}</g>`;
  if (reveal) {
    const pts = [];
    for (let k = 0; k <= BATCH; k++) pts.push(`${x(k).toFixed(1)},${y(upto * binomPmf(k, BATCH, p)).toFixed(1)}`);
    s += `<polyline points="${pts.join(" ")}" fill="none" stroke="${PALETTE.truth}" stroke-width="1.8" stroke-dasharray="4 3"/>`;
  }
  const stamp = !done
    ? `running… batch ${upto}`
    : res.gaveUp
      ? `gave up after ${res.discarded} batches`
      : `PUBLISH! ${res.published}/${BATCH} = ${pct(res.published / BATCH)}`;
  s += text(box.left + 8, box.top + 18, stamp, {
    size: 14,
    weight: "bold",
    fill: done && !res.gaveUp ? PALETTE.alarm : PALETTE.ink,
    cls: "lk-stamp",
  });
  if (done)
    s += text(box.left + 8, box.top + 36, `${res.discarded} honest batch${res.discarded === 1 ? "" : "es"} discarded`, {
      size: 13,
      cls: "lk-discarded",
    });
  s += text(
    box.left,
    H - 8,
    reveal ? "grey: run · red: published · dashed: Binomial(20, p)" : "grey: batches run · red: the one published",
    { size: 12, fill: NEUTRALS.muted },
  );
  return `${s}</svg>`;
}

function render({ model, el }) {
  const root = makeRoot(el, "honest_meter", "Honest meter: a success rate is an interval");
  const controls = h("div", { class: "lk-controls" });
  const hiddenFmt = (v) => (model.get("reveal") ? pct(v) : "hidden");
  const pa = rangeControl(controls, {
    name: "p_a",
    label: "Robot A true rate",
    ...RANGES.p_a,
    step: 0.01,
    value: model.get("p_a"),
    format: hiddenFmt,
  });
  const na = rangeControl(controls, {
    name: "n_a",
    label: "Robot A trials",
    ...RANGES.n_a,
    step: 1,
    value: model.get("n_a"),
    format: (v) => String(v),
  });
  const cmp = checkboxControl(controls, {
    name: "compare",
    label: "Compare with robot B",
    checked: model.get("compare"),
  });
  const pb = rangeControl(controls, {
    name: "p_b",
    label: "Robot B true rate",
    ...RANGES.p_b,
    step: 0.01,
    value: model.get("p_b"),
    format: hiddenFmt,
  });
  const nb = rangeControl(controls, {
    name: "n_b",
    label: "Robot B trials",
    ...RANGES.n_b,
    step: 1,
    value: model.get("n_b"),
    format: (v) => String(v),
  });
  const rev = checkboxControl(controls, { name: "reveal", label: "Reveal true rates", checked: model.get("reveal") });
  const ani = checkboxControl(controls, { name: "animate", label: "Animate", checked: model.get("animate") });
  const mystery = buttonControl(controls, { name: "mystery", label: "New mystery robot" });
  const run1 = buttonControl(controls, { name: "run1", label: "Run 1 trial" });
  const run20 = buttonControl(controls, { name: "run20", label: "Run 20 trials" });
  const paper = buttonControl(controls, { name: "paper", label: "Paper mode" });
  const skip = buttonControl(controls, { name: "skip", label: "Skip animation" });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const status = h("div", { class: "lk-readout", "aria-live": "polite" });
  const row = h("div", { class: "lk-row" }),
    row2 = h("div", { class: "lk-row" });
  const note = h("div", { class: "lk-note" });
  root.append(controls, status, row, row2, note);
  let cur = null; // the latest state; the figures draw it at their measured width
  const figM = figure(row, {
    cls: "lk-meter",
    draw: (W) => (cur ? meterSvg(cur.compare ? [cur.A, cur.B] : [cur.A], cur.reveal, cur.sep, W) : ""),
  });
  const figP = figure(row, {
    cls: "lk-paper",
    draw: (W) => (cur ? paperSvg(cur.paperRes, cur.shownBatches, cur.A.p, cur.reveal, W) : ""),
  });
  const figA = figure(row2, {
    cls: "lk-trials-a",
    draw: (W) => (cur ? trialsSvg("Robot A", cur.A.outs, COL.a, W) : ""),
  });
  const figB = figure(row2, {
    cls: "lk-trials-b",
    draw: (W) => (cur?.compare ? trialsSvg("Robot B", cur.B.outs, COL.b, W) : ""),
  });
  const figs = [figM, figP, figA, figB];

  let draws = null,
    dkey = "",
    paperRes = null,
    pkey = "",
    shownBatches = 0,
    anim = null,
    target = null,
    batching = false,
    last = 0,
    acc = 0;
  const bRows = [pb, nb].map((c) => c.input.closest(".lk-control"));

  function redraw() {
    if (batching) return;
    const seed = model.get("seed");
    if (`${seed}` !== dkey) {
      draws = [trialDraws(seed, 0), trialDraws(seed, 1)];
      dkey = `${seed}`;
    }
    const reveal = model.get("reveal"),
      compare = model.get("compare");
    const A = { key: "a", label: "Robot A", p: model.get("p_a"), n: model.get("n_a") };
    const B = { key: "b", label: "Robot B", p: model.get("p_b"), n: model.get("n_b") };
    for (const [r, d] of [
      [A, draws[0]],
      [B, draws[1]],
    ]) {
      r.k = successes(d, r.p, r.n);
      r.ci = wilson(r.k, r.n);
      r.outs = outcomes(d, r.p, r.n);
    }
    const sep = compare && separated(A.ci, B.ci);
    const round = model.get("paper_round");
    const key = `${seed}/${round}/${A.p}`;
    if (round > 0 && key !== pkey) {
      paperRes = paperMode(seed, round, A.p);
      pkey = key;
      if (!anim) shownBatches = paperRes.counts.length;
    }
    if (round === 0) {
      paperRes = null;
      pkey = "";
    }
    cur = { A, B, compare, reveal, sep, paperRes, shownBatches };
    figB.el.style.display = compare ? "" : "none";
    for (const f of figs) f.update();
    for (const r of bRows) r.style.display = compare ? "" : "none";
    const width = (ci) => `±${(50 * (ci[1] - ci[0])).toFixed(0)} pts`;
    status.innerHTML =
      `<span class="lk-stat lk-a">Robot A: <b data-stat="rate_a">${A.n ? pct(A.k / A.n) : "–"}</b> from ` +
      `${A.n} trials, Wilson <b data-stat="interval_a">[${pct(A.ci[0])}, ${pct(A.ci[1])}]</b> (${width(A.ci)})${reveal ? `, true ${pct(A.p)}` : ""}</span>` +
      (compare
        ? `<span class="lk-stat lk-b">Robot B: <b data-stat="rate_b">${B.n ? pct(B.k / B.n) : "–"}</b> ` +
          `from ${B.n} trials, Wilson <b data-stat="interval_b">[${pct(B.ci[0])}, ${pct(B.ci[1])}]</b>${reveal ? `, true ${pct(B.p)}` : ""}</span>` +
          `<span class="lk-lamp" data-lamp="verdict" data-state="${sep ? "ok" : "off"}">${sep ? "DISTINGUISHABLE: the intervals separate" : "cannot tell them apart yet: the intervals overlap"}</span>`
        : "") +
      (paperRes && shownBatches >= paperRes.counts.length
        ? `<span class="lk-stat">paper mode: <b data-stat="discarded">${paperRes.discarded}</b> honest batches discarded${paperRes.gaveUp ? " (never reached 90%)" : ""}</span>`
        : "");
    note.textContent =
      "Each tick is a success, each cross a failure. The Wilson interval narrows only like 1/√n: four " +
      "times the trials for half the width. Paper mode reruns 20-trial batches until one looks like 90% and " +
      "publishes only that one; the discarded batches are the honest evidence." +
      (compare
        ? " Two 95% intervals that do not overlap is a conservative test: a two-proportion test can find a difference a little before the intervals separate."
        : "");
    pa.set(A.p);
    pb.set(B.p);
    na.set(A.n);
    nb.set(B.n);
    cmp.set(compare);
    rev.set(reveal);
    ani.set(model.get("animate"));
    setAndSave(model, {
      successes_a: A.k,
      successes_b: B.k,
      interval: A.ci,
      interval_b: B.ci,
      separated: sep,
      discarded: paperRes ? paperRes.discarded : null,
      published: paperRes && !paperRes.gaveUp ? paperRes.published : null,
      paper_histogram: paperRes ? histogram21(paperRes.counts) : [],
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
    }
    target = null;
  }
  function finish() {
    const t = target;
    stop();
    if (paperRes) shownBatches = paperRes.counts.length;
    if (t) batch(t);
    else redraw();
  }
  function frame(now) {
    const dt = Math.min(0.25, (now - last) / 1000);
    last = now;
    acc += model.get("speed") * dt; // speed: trials per second
    const step = Math.floor(acc);
    acc -= step;
    let busy = !!target;
    const upd = {};
    if (target) {
      busy = false;
      for (const k of ["n_a", "n_b"])
        if (target[k] !== undefined && model.get(k) < target[k]) {
          upd[k] = Math.min(target[k], model.get(k) + step);
          busy = busy || model.get(k) + step < target[k];
          if (upd[k] === model.get(k)) delete upd[k];
        }
    }
    let moved = false;
    if (paperRes && shownBatches < paperRes.counts.length) {
      shownBatches = Math.min(
        paperRes.counts.length,
        shownBatches + Math.max(1, Math.ceil(paperRes.counts.length / 60)),
      );
      busy = busy || shownBatches < paperRes.counts.length;
      moved = true;
    }
    if (Object.keys(upd).length) batch(upd);
    else if (moved) redraw();
    if (busy) anim = requestAnimationFrame(frame);
    else finish();
  }
  function start(values) {
    stop();
    const animate = model.get("animate") && model.get("speed") > 0;
    if (!animate) {
      if (paperRes) shownBatches = paperRes.counts.length;
      batch(values);
      return;
    }
    target = values;
    last = performance.now();
    acc = 1;
    anim = requestAnimationFrame(frame);
  }
  function runTrials(k) {
    const t = { n_a: Math.min(MAX_TRIALS, model.get("n_a") + k) };
    if (model.get("compare")) t.n_b = Math.min(MAX_TRIALS, model.get("n_b") + k);
    start(t);
  }
  pa.input.addEventListener("input", () => batch({ p_a: pa.get() }));
  pb.input.addEventListener("input", () => batch({ p_b: pb.get() }));
  na.input.addEventListener("input", () => {
    stop();
    batch({ n_a: Math.round(na.get()) });
  });
  nb.input.addEventListener("input", () => {
    stop();
    batch({ n_b: Math.round(nb.get()) });
  });
  cmp.input.addEventListener("change", () => batch({ compare: cmp.get() }));
  rev.input.addEventListener("change", () => batch({ reveal: rev.get() }));
  ani.input.addEventListener("change", () => {
    const on = ani.get();
    batching = true;
    try {
      setAndSave(model, { animate: on });
    } finally {
      batching = false;
    }
    if (!on) finish();
    else redraw();
  });
  mystery.addEventListener("click", () => {
    stop();
    const round = model.get("mystery_round") + 1;
    batch({ mystery_round: round, p_a: mysteryRate(model.get("seed"), round), n_a: 0, reveal: false, paper_round: 0 });
  });
  run1.addEventListener("click", () => runTrials(1));
  run20.addEventListener("click", () => runTrials(20));
  paper.addEventListener("click", () => {
    stop();
    shownBatches = 0;
    const animate = model.get("animate") && model.get("speed") > 0;
    batching = true;
    try {
      setAndSave(model, { paper_round: model.get("paper_round") + 1 });
    } finally {
      batching = false;
    }
    if (!animate) {
      redraw();
      return;
    }
    paperRes = paperMode(model.get("seed"), model.get("paper_round"), model.get("p_a"));
    pkey = `${model.get("seed")}/${model.get("paper_round")}/${model.get("p_a")}`;
    last = performance.now();
    anim = requestAnimationFrame(frame);
  });
  skip.addEventListener("click", finish);
  reset.addEventListener("click", () => {
    stop();
    batch(model.get("defaults"));
  });
  const keys = ["p_a", "p_b", "n_a", "n_b", "compare", "reveal", "animate", "seed", "paper_round", "speed"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    stop();
    for (const f of figs) f.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
