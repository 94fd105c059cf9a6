// anatomy (Chapter 1): one run's error signal and what each scalar summary keeps of it.
// A vehicle drives a stadium circuit (two 60 m straights, two 20 m-radius turns, 10 m/s). Its position
// error e_t = truth - estimate is a small AR(1) noise (the same draws for every regime) plus one of four
// structured components in the vehicle's frame: none (steady), a lateral bump in every turn (model
// mismatch), a bias growing with time (drift), or an excursion that dies out before the end (transient).
// Summaries of ||e_t||: RMSE sqrt(mean ||e||^2), MAE mean ||e||, terminal ||e_T||, max, and the fraction of
// steps with ||e_t|| > envelope. lessonkit.metrics computes the same (tests/js/anatomy.test.mjs).
import {
  TRAIT_RANGES,
  WIDGET_CONSTANTS,
  PALETTE,
  NEUTRALS,
  makeRng,
  svgOpen,
  svgLayer,
  axes,
  polyline,
  dots,
  rect,
  scaleLinear,
  niceTicks,
  tickCount,
  legendHtml,
  fmt,
  makeRoot,
  h,
  uid,
  figure,
  rangeControl,
  selectControl,
  buttonControl,
  setAndSave,
  setHtml,
} from "./lessonkit_core.js";

// regime name -> selector label, and the circuit (m, m, m/s): lessonkit/widgets/anatomy.py via _constants.js
export const { REGIMES, TRACK } = WIDGET_CONSTANTS.anatomy;
const REGIME_TEXT = {
  steady: "Steady: the error stays small and even, so every summary tells roughly the same story.",
  turns:
    "Spikes in turns: the error jumps whenever the vehicle turns (a motion model that cannot follow the " +
    "turn) and settles on the straights. The RMSE and MAE average the spikes away; the max and the time outside " +
    "the envelope keep them.",
  drift:
    "Slow drift: the error grows steadily (an unobserved bias). Here the terminal error is the worst moment, and the RMSE understates where the run is heading.",
  transient:
    "Transient: a large excursion mid-run that dies out before the end (a loop closure or GPS fix snaps " +
    "it back). The terminal error looks excellent; the run spent a large share of its time outside the envelope.",
};

// Circuit geometry (TRACK). Arc length s -> pose on the loop, counter-clockwise from the origin.
export function stadium(s, { straight: L, radius: R } = TRACK) {
  const per = 2 * L + 2 * Math.PI * R;
  let u = ((s % per) + per) % per;
  if (u < L) return { x: u, y: 0, heading: 0, turn: 0, phase: 0 };
  u -= L;
  if (u < Math.PI * R) {
    const f = u / R;
    return { x: L + R * Math.sin(f), y: R - R * Math.cos(f), heading: f, turn: 1, phase: f / Math.PI };
  }
  u -= Math.PI * R;
  if (u < L) return { x: L - u, y: 2 * R, heading: Math.PI, turn: 0, phase: 0 };
  u -= L;
  const f = u / R;
  return { x: -R * Math.sin(f), y: R + R * Math.cos(f), heading: Math.PI + f, turn: 1, phase: f / Math.PI };
}

function smoothstep(x) {
  const c = Math.min(1, Math.max(0, x));
  return c * c * (3 - 2 * c);
}

// The regime's structured error in the vehicle frame, [along-track, left of track] (m), at normalised
// time tau in [0, 1] and pose p (p.turn, p.phase in [0, 1) through a turn). In a turn the error jumps
// outward on entry (peak 1.8 m at 12% of the turn) and decays as the filter catches up.
export function regimeError(regime, tau, p) {
  if (regime === "turns") {
    const u = p.phase / 0.12;
    return p.turn ? [0, -1.8 * u * Math.exp(1 - u)] : [0, 0];
  }
  if (regime === "drift") return [2.4 * tau, 0.6 * tau];
  if (regime === "transient") {
    const g = smoothstep((tau - 0.15) / 0.1) * (1 - smoothstep((tau - 0.5) / 0.25));
    return [2.2 * g, 0.8 * g * Math.sin(6 * Math.PI * tau)];
  }
  if (regime === "steady") return [0, 0];
  throw new Error(`regimeError: unknown regime ${regime}`);
}

// One run: truth and estimate (T x 2, m), the error e = truth - est, its norm and the turn flags.
// Noise: AR(1) per axis, n_t = rho n_{t-1} + sqrt(1 - rho^2) sigma w_t, n_0 = sigma w_0 (w from makeRng).
export function anatomyScenario({ regime = "steady", seed = 6, steps = 300, dt = 0.1, sigma = 0.22, rho = 0.9 } = {}) {
  const rng = makeRng(seed),
    T = steps,
    k = Math.sqrt(1 - rho * rho);
  const truth = new Array(T),
    est = new Array(T),
    err = new Array(T),
    norm = new Float64Array(T),
    turn = new Uint8Array(T);
  let n0 = sigma * rng.normal(),
    n1 = sigma * rng.normal();
  for (let i = 0; i < T; i++) {
    if (i > 0) {
      n0 = rho * n0 + k * sigma * rng.normal();
      n1 = rho * n1 + k * sigma * rng.normal();
    }
    const p = stadium(TRACK.speed * i * dt);
    const [bl, bt] = regimeError(regime, T > 1 ? i / (T - 1) : 0, p);
    const c = Math.cos(p.heading),
      s = Math.sin(p.heading);
    const ex = n0 + c * bl - s * bt,
      ey = n1 + s * bl + c * bt;
    truth[i] = [p.x, p.y];
    est[i] = [p.x - ex, p.y - ey];
    err[i] = [ex, ey];
    norm[i] = Math.sqrt(ex * ex + ey * ey);
    turn[i] = p.turn;
  }
  return { truth, est, err, norm, turn, dt, heading: (i) => stadium(TRACK.speed * i * dt).heading };
}

// Summaries of an error-norm series: RMSE, MAE, terminal, max (and its step), fraction of steps above
// the envelope (strictly), as lessonkit.metrics rmse / mae / terminal_error / time_outside_envelope, and
// the margin envelope - max (m): how much room the worst moment leaves (negative: by how much it breaks out).
export function errorSummary(norm, envelope) {
  const T = norm.length;
  let s1 = 0,
    s2 = 0,
    mx = -Infinity,
    imax = 0,
    out = 0;
  for (let i = 0; i < T; i++) {
    const v = norm[i];
    s1 += v;
    s2 += v * v;
    if (v > mx) {
      mx = v;
      imax = i;
    }
    if (v > envelope) out++;
  }
  return {
    rmse: Math.sqrt(s2 / T),
    mae: s1 / T,
    terminal: norm[T - 1],
    max: mx,
    argmax: imax,
    timeOutside: out / T,
    margin: envelope - mx,
  };
}

// Index ranges [i0, i1) where flag(i) is true: the turns, the stretches outside the envelope.
export function spans(T, flag) {
  const out = [];
  let start = -1;
  for (let i = 0; i <= T; i++) {
    const on = i < T && flag(i);
    if (on && start < 0) start = i;
    if (!on && start >= 0) {
      out.push([start, i]);
      start = -1;
    }
  }
  return out;
}

// One sentence that reads the numbers (not the regime's name): which summaries agree, which hide what.
export function summaryVerdict(st) {
  const parts = [];
  if (st.terminal < st.rmse / 2)
    parts.push(
      `terminal error ${fmt(st.terminal)} m is ${fmt(st.rmse / st.terminal, 1)}× smaller than the RMSE: a terminal-only report hides the excursion`,
    );
  else if (st.terminal > 1.5 * st.rmse)
    parts.push(
      `terminal error ${fmt(st.terminal)} m is ${fmt(st.terminal / st.rmse, 1)}× the RMSE: the error is still growing at the end`,
    );
  if (st.max > 2.5 * st.rmse)
    parts.push(`the worst moment (${fmt(st.max)} m) is ${fmt(st.max / st.rmse, 1)}× the RMSE`);
  if (st.timeOutside > 0) parts.push(`${(100 * st.timeOutside).toFixed(0)}% of the run is outside the envelope`);
  if (!parts.length) return "RMSE, MAE and terminal error agree, and the run never leaves the envelope.";
  const s = parts.join("; ");
  return `${s[0].toUpperCase() + s.slice(1)}.`;
}

const COL = {
  trace: PALETTE.honest,
  rmse: PALETTE.ink,
  mae: PALETTE.underconfident,
  terminal: PALETTE.overconfident,
  envelope: PALETTE.alarm,
};

function drawTrack(W, sc, env, cursor, clipId) {
  const box = { left: 44, top: 8, width: W - 52, height: 0 };
  const ppm = Math.min(box.width / 108, 260 / 52);
  box.height = Math.round(ppm * 52);
  const H = box.top + box.height + 42;
  const cx = 30,
    cy = 20,
    hw = box.width / 2 / ppm,
    hh = box.height / 2 / ppm;
  const x = scaleLinear(cx - hw, cx + hw, box.left, box.left + box.width),
    y = scaleLinear(cy - hh, cy + hh, box.top + box.height, box.top);
  const px = (q) => [x(q[0]), y(q[1])];
  let s = svgOpen(W, H, "The circuit: truth, the estimate, estimate points outside the envelope, and the vehicle");
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(cx - hw, cx + hw, tickCount(box.width, 60)),
    yTicks: niceTicks(cy - hh, cy + hh, tickCount(box.height, 40)),
    xLabel: "east (m)",
    yLabel: "north (m)",
  });
  const clip = (id) =>
    `<defs><clipPath id="${id}"><rect x="${box.left}" y="${box.top}" width="${box.width}" height="${box.height}"/></clipPath></defs><g clip-path="url(#${id})">`;
  s += clip(clipId);
  s += polyline(sc.truth.map(px), { stroke: PALETTE.truth, width: 2.4, cls: "lk-truth" });
  s += polyline(sc.est.map(px), { stroke: COL.trace, width: 1.4, cls: "lk-estimate" });
  s += "</g></svg>";
  // overlay (what the envelope and the time cursor move): points outside the envelope, the vehicle
  let o = svgLayer(W, H) + clip(`${clipId}-o`);
  const outPts = [];
  for (let i = 0; i < sc.norm.length; i++) if (sc.norm[i] > env) outPts.push(px(sc.est[i]));
  o += dots(outPts, { r: 2.2, fill: PALETTE.alarm, cls: "lk-outside" });
  // the vehicle at the cursor: a triangle at the truth, pointing along the track; its estimate as a dot
  const i = cursor,
    [vx, vy] = px(sc.truth[i]),
    hd = sc.heading(i),
    a = 11;
  const tri = [
    [a, 0],
    [-a * 0.7, a * 0.6],
    [-a * 0.7, -a * 0.6],
  ].map(([u, v]) => [vx + u * Math.cos(hd) + v * Math.sin(hd), vy - u * Math.sin(hd) + v * Math.cos(hd)]);
  const [ex, ey] = px(sc.est[i]);
  o += `<line x1="${vx.toFixed(1)}" y1="${vy.toFixed(1)}" x2="${ex.toFixed(1)}" y2="${ey.toFixed(1)}" stroke="${sc.norm[i] > env ? PALETTE.alarm : PALETTE.ink}" stroke-width="1.5"/>`;
  o += `<polygon class="lk-vehicle" points="${tri.map(([u, v]) => `${u.toFixed(1)},${v.toFixed(1)}`).join(" ")}" fill="${PALETTE.ink}" stroke="${NEUTRALS.white}" stroke-width="1.5"/>`;
  o += dots([[ex, ey]], { r: 3.5, fill: COL.trace });
  return [s, `${o}</g></svg>`];
}

function drawTrace(W, sc, st, env, cursor, turnSpans, outSpans) {
  const box = { left: 48, top: 10, width: W - 58, height: 0 };
  box.height = Math.round(Math.min(240, Math.max(170, 0.45 * box.width)));
  const H = box.top + box.height + 44,
    T = sc.norm.length,
    tEnd = (T - 1) * sc.dt;
  const ymax = Math.max(st.max, env) * 1.12;
  const x = scaleLinear(0, tEnd, box.left, box.left + box.width),
    y = scaleLinear(0, ymax, box.top + box.height, box.top);
  let s = svgOpen(
    W,
    H,
    `Error norm over time with RMSE ${fmt(st.rmse)} m, MAE ${fmt(st.mae)} m and terminal error ${fmt(st.terminal)} m, against a safety envelope`,
  );
  const bandTop = box.top,
    bandBot = box.top + box.height;
  for (const [a, b] of turnSpans)
    s += rect(x(a * sc.dt), bandTop, x(Math.min(b, T - 1) * sc.dt), bandBot, { fill: NEUTRALS.shade, cls: "lk-turn" });
  s += axes({
    box,
    x,
    y,
    xTicks: niceTicks(0, tEnd, tickCount(box.width, 55)),
    yTicks: niceTicks(0, ymax, tickCount(box.height, 38)),
    xLabel: "time (s)",
    yLabel: "error ‖e‖ (m)",
  });
  const hline = (v, col, dash, cls, width = 1.6) =>
    `<line class="${cls}" x1="${box.left}" x2="${box.left + box.width}" y1="${y(v).toFixed(1)}" y2="${y(v).toFixed(1)}" ` +
    `stroke="${col}" stroke-width="${width}"${dash ? ` stroke-dasharray="${dash}"` : ""}/>`;
  s += polyline(
    Array.from(sc.norm, (v, i) => [x(i * sc.dt), y(v)]),
    { stroke: COL.trace, width: 1.8, cls: "lk-trace" },
  );
  s +=
    hline(st.rmse, COL.rmse, "7 4", "lk-rmse") +
    hline(st.mae, COL.mae, "3 3", "lk-mae") +
    hline(st.terminal, COL.terminal, "1.5 3", "lk-terminal", 2.2);
  s += `${dots([[x(tEnd), y(st.terminal)]], { r: 4, fill: COL.terminal })}</svg>`;
  // overlay (what the envelope and the time cursor move): stretches outside, the envelope, the cursor
  let o = svgLayer(W, H);
  for (const [a, b] of outSpans)
    o += rect(x(Math.max(a - 0.5, 0) * sc.dt), bandTop, x(Math.min(b - 0.5, T - 1) * sc.dt), bandBot, {
      fill: PALETTE.alarm,
      opacity: 0.12,
      cls: "lk-outside-span",
    });
  o += hline(env, COL.envelope, "", "lk-envelope", 1.4);
  const cxp = x(cursor * sc.dt).toFixed(1);
  o += `<line class="lk-cursor" x1="${cxp}" x2="${cxp}" y1="${bandTop}" y2="${bandBot}" stroke="${PALETTE.measurement}" stroke-width="1.2"/>`;
  o += dots([[x(cursor * sc.dt), y(sc.norm[cursor])]], { r: 3.5, fill: PALETTE.ink });
  return [s, `${o}</svg>`];
}

function render({ model, el }) {
  const root = makeRoot(el, "anatomy", "Anatomy of an error signal: what each summary keeps");
  const controls = h("div", { class: "lk-controls" });
  const regimeC = selectControl(controls, {
    name: "regime",
    label: "Error regime",
    options: Object.entries(REGIMES),
    value: model.get("regime"),
  });
  const envC = rangeControl(controls, {
    name: "envelope",
    label: "Safety envelope (m)",
    ...TRAIT_RANGES.anatomy.envelope,
    step: 0.05,
    value: model.get("envelope"),
    format: (v) => `${v.toFixed(2)} m`,
  });
  const steps0 = model.get("steps"),
    dt0 = model.get("dt");
  const timeC = rangeControl(controls, {
    name: "time",
    label: "Time (s)",
    min: 0,
    max: +((steps0 - 1) * dt0).toFixed(6),
    step: dt0,
    value: (steps0 - 1) * dt0,
    format: (v) => `${v.toFixed(1)} s`,
  });
  const play = buttonControl(controls, { name: "play", label: "Play" });
  const reset = buttonControl(controls, { name: "reset", label: "Reset" });
  const row = h("div", { class: "lk-row" });
  root.append(controls, row);
  let sc = null,
    scKey = "",
    st = null,
    env = 1,
    cursor = steps0 - 1,
    turnSpans = [],
    outSpans = [];
  const clipId = uid("lk-anatomy-clip");
  const figs = [figure(row, { cls: "lk-track", draw: (W) => drawTrack(W, sc, env, cursor, clipId) })];
  // beside the circuit on a wide screen, below it on a phone: the readouts and what they say
  const side = h("div", { class: "lk-side" });
  const readout = h("div", { class: "lk-readout lk-readout-grid", "aria-live": "polite" });
  const now = h("div", { class: "lk-note lk-now" });
  const verdict = h("div", { class: "lk-note lk-verdict-text" });
  const note = h("div", { class: "lk-note" });
  side.append(readout, now, verdict, note);
  row.append(side);
  figs.push(figure(root, { cls: "lk-trace-fig", draw: (W) => drawTrace(W, sc, st, env, cursor, turnSpans, outSpans) }));
  const key = h("div", { class: "lk-key-row" });
  root.append(key);

  function drawCursor() {
    for (const f of figs) f.update();
    const v = sc.norm[cursor];
    setHtml(
      now,
      `At t = ${(cursor * sc.dt).toFixed(1)} s: ‖e‖ = <b data-stat="now">${fmt(v)} m</b>${v > env ? " (outside the envelope)" : ""}${sc.turn[cursor] ? ", in a turn" : ""}.`,
    );
    timeC.set(cursor * sc.dt);
  }
  function redraw() {
    const regime = model.get("regime"),
      seed = model.get("seed"),
      steps = model.get("steps"),
      dt = model.get("dt");
    const id = `${regime}/${seed}/${steps}/${dt}`;
    if (id !== scKey) {
      sc = anatomyScenario({ regime, seed, steps, dt });
      scKey = id;
      turnSpans = spans(steps, (i) => sc.turn[i] === 1);
      cursor = Math.min(cursor, steps - 1);
      timeC.input.max = String(+((steps - 1) * dt).toFixed(6));
      timeC.input.step = String(dt);
    }
    env = model.get("envelope");
    st = errorSummary(sc.norm, env);
    outSpans = spans(steps, (i) => sc.norm[i] > env);
    setHtml(
      key,
      legendHtml([
        [PALETTE.truth, "truth"],
        [COL.trace, "estimate and its error ‖e‖"],
        [PALETTE.alarm, "outside the envelope", "dot"],
        [COL.rmse, `RMSE ${fmt(st.rmse)} m`, "dash"],
        [COL.mae, `MAE ${fmt(st.mae)} m`, "dash"],
        [COL.terminal, `terminal ${fmt(st.terminal)} m`, "dash"],
        [COL.envelope, `envelope ${fmt(env)} m`],
        [NEUTRALS.shade, "turns", "box"],
      ]),
    );
    const pct = `${(100 * st.timeOutside).toFixed(1)}%`;
    setHtml(
      readout,
      `<span class="lk-stat">RMSE <b data-stat="rmse">${fmt(st.rmse)} m</b></span>` +
        `<span class="lk-stat">MAE <b data-stat="mae">${fmt(st.mae)} m</b></span>` +
        `<span class="lk-stat">terminal <b data-stat="terminal">${fmt(st.terminal)} m</b></span>` +
        `<span class="lk-stat">max <b data-stat="max">${fmt(st.max)} m</b> at ${(st.argmax * sc.dt).toFixed(1)} s</span>` +
        `<span class="lk-stat">time outside the envelope <b data-stat="time_outside">${pct}</b></span>` +
        `<span class="lk-stat">margin to the envelope <b data-stat="margin">${fmt(st.margin)} m</b></span>`,
    );
    verdict.textContent = summaryVerdict(st);
    note.textContent = REGIME_TEXT[regime] || "";
    regimeC.set(regime);
    envC.set(env);
    drawCursor();
    setAndSave(model, {
      rmse: st.rmse,
      mae: st.mae,
      terminal: st.terminal,
      max_error: st.max,
      time_outside: st.timeOutside,
      margin: st.margin,
      error_norm: Array.from(sc.norm),
    });
  }

  // Play: the cursor drives round the circuit (4x real time); local view state, nothing is synced.
  let raf = 0,
    last = 0;
  function stop() {
    if (raf) cancelAnimationFrame(raf);
    raf = 0;
    play.textContent = "Play";
    play.setAttribute("aria-pressed", "false");
  }
  function tick(ts) {
    if (!last) last = ts;
    const adv = Math.floor((((ts - last) / 1000) * 4) / sc.dt);
    if (adv > 0) {
      cursor = Math.min(cursor + adv, sc.norm.length - 1);
      last = ts;
      drawCursor();
    }
    if (cursor >= sc.norm.length - 1) {
      stop();
      return;
    }
    raf = requestAnimationFrame(tick);
  }
  play.setAttribute("aria-pressed", "false");
  play.addEventListener("click", () => {
    if (raf) {
      stop();
      return;
    }
    if (cursor >= sc.norm.length - 1) cursor = 0;
    last = 0;
    play.textContent = "Pause";
    play.setAttribute("aria-pressed", "true");
    raf = requestAnimationFrame(tick);
  });
  regimeC.input.addEventListener("change", () => {
    model.set("regime", regimeC.get());
    model.save_changes();
  });
  envC.input.addEventListener("input", () => {
    model.set("envelope", envC.get());
    model.save_changes();
  });
  timeC.input.addEventListener("input", () => {
    stop();
    cursor = Math.round(timeC.get() / sc.dt);
    drawCursor();
  });
  reset.addEventListener("click", () => {
    stop();
    cursor = sc.norm.length - 1;
    setAndSave(model, model.get("defaults"));
    redraw();
  });
  const keys = ["regime", "envelope", "seed", "steps", "dt"];
  for (const k of keys) model.on(`change:${k}`, redraw);
  redraw();
  return () => {
    stop();
    for (const f of figs) f.disconnect();
    for (const k of keys) model.off(`change:${k}`, redraw);
  };
}

export default { render };
