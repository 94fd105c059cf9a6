// Node tests of the anatomy widget's numerics against lessonkit (tests/js/make_chapter1_fixtures.py):
// the seeded RNG equals its Python mirror, the circuit and the error runs equal the Python scenario,
// the readouts equal lessonkit.metrics (rmse, mae, terminal_error, time_outside_envelope), and each
// regime tells the story the lesson tells.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { makeRng } from "../../lessonkit/widgets/static/lessonkit_core.js";
import * as an from "../../lessonkit/widgets/static/anatomy.js";

const fx = JSON.parse(readFileSync(new URL("./chapter1_fixtures.json", import.meta.url), "utf8"));
const close = (a, b, rel = 1e-12, abs = 1e-12, what = "") =>
  assert.ok(Math.abs(a - b) <= abs + rel * Math.abs(b), `${what}: got ${a}, expected ${b}`);

test("makeRng gives the same uniforms and normals as lessonkit.widgets._jsrng.JsRng", () => {
  for (const { seed, uniform, normal } of fx.rng) {
    const u = makeRng(seed),
      n = makeRng(seed);
    uniform.forEach((v, i) => {
      assert.equal(u.uniform(), v, `seed ${seed} uniform ${i}`);
    }); // integer arithmetic: exact
    normal.forEach((v, i) => {
      close(n.normal(), v, 1e-13, 1e-15, `seed ${seed} normal ${i}`);
    }); // libm may differ in the last bit
  }
});

test("each regime's run equals the Python scenario, step by step", () => {
  const a = fx.anatomy;
  for (const [regime, ref] of Object.entries(a.runs)) {
    const sc = an.anatomyScenario({ regime, seed: a.seed, steps: a.steps, dt: a.dt });
    assert.equal(sc.norm.length, ref.norm.length);
    ref.norm.forEach((v, i) => {
      close(sc.norm[i], v, 1e-9, 1e-12, `${regime} ||e|| step ${i}`);
    });
    ref.truth.forEach((p, j) => {
      close(sc.truth[25 * j][0], p[0], 1e-12, 1e-9, "x");
      close(sc.truth[25 * j][1], p[1], 1e-12, 1e-9, "y");
    });
    assert.deepEqual(Array.from(sc.turn), ref.in_turn, `${regime}: turn flags`);
  }
});

test("readouts equal lessonkit.metrics: RMSE, MAE, terminal, max, time outside the envelope", () => {
  const a = fx.anatomy;
  const cases = [
    ["generic", a.generic.norm, a.generic.summary],
    ...Object.entries(a.runs).map(([r, v]) => [r, v.norm, v.summary]),
  ];
  for (const [name, norm, byEnv] of cases) {
    for (const [env, ref] of Object.entries(byEnv)) {
      const s = an.errorSummary(norm, Number(env));
      close(s.rmse, ref.rmse, 1e-12, 0, `${name} rmse`);
      close(s.mae, ref.mae, 1e-12, 0, `${name} mae`);
      close(s.terminal, ref.terminal, 1e-12, 0, `${name} terminal`);
      close(s.max, ref.max, 1e-12, 0, `${name} max`);
      assert.equal(s.timeOutside, ref.time_outside, `${name} time outside ${env} m`);
      close(s.margin, ref.margin, 1e-12, 1e-15, `${name} margin`);
    }
  }
  // an error exactly on the envelope is inside it (strict inequality, as lessonkit)
  assert.equal(a.generic.norm[5], 1);
});

test("the regimes tell the lesson's stories (the widget's default run)", () => {
  const at = (regime) => {
    const sc = an.anatomyScenario({ regime });
    return { sc, s: an.errorSummary(sc.norm, 1.0) };
  };
  const steady = at("steady").s,
    turns = at("turns"),
    drift = at("drift").s,
    tr = at("transient").s;
  // steady: small, even error; never outside a 1 m envelope; RMSE and MAE close
  assert.equal(steady.timeOutside, 0);
  assert.ok(steady.rmse < 0.4 && steady.rmse / steady.mae < 1.2, JSON.stringify(steady));
  // turns: the worst moments are in turns; the max is far above the RMSE
  const { sc } = turns;
  assert.equal(sc.turn[turns.s.argmax], 1, "the largest error happens in a turn");
  assert.ok(turns.s.max > 3 * turns.s.rmse, JSON.stringify(turns.s));
  let inTurn = 0,
    outside = 0;
  sc.norm.forEach((v, i) => {
    if (v > 1) {
      outside++;
      if (sc.turn[i]) inTurn++;
    }
  });
  assert.ok(outside > 0 && inTurn / outside > 0.9, `${inTurn}/${outside} of the excursions in turns`);
  // drift: the error grows; the terminal error is the largest summary
  assert.ok(drift.terminal > 1.5 * drift.rmse && drift.timeOutside > 0.5, JSON.stringify(drift));
  // transient: terminal error hides it - far below RMSE - while the run spends ~40% outside the envelope
  assert.ok(tr.terminal < tr.rmse / 4, JSON.stringify(tr));
  assert.ok(tr.timeOutside > 0.35 && tr.timeOutside < 0.5, JSON.stringify(tr));
  assert.match(an.summaryVerdict(tr), /terminal-only report hides/);
  assert.match(an.summaryVerdict(steady), /agree/);
});

test("the regimes share one noise draw: steady is the noise alone", () => {
  const noise = an.anatomyScenario({ regime: "steady" });
  const tr = an.anatomyScenario({ regime: "transient" });
  // before the transient starts (tau < 0.15) the two runs are identical
  for (let i = 0; i < 40; i++) assert.equal(tr.norm[i], noise.norm[i], `step ${i}`);
  assert.throws(() => an.regimeError("sideways", 0, { turn: 0, phase: 0 }), /unknown regime/);
});

test("stadium: a closed loop of two straights and two half turns, heading tangent to the path", () => {
  const { straight: L, radius: R } = an.TRACK,
    per = 2 * L + 2 * Math.PI * R;
  const a = an.stadium(0),
    b = an.stadium(per);
  assert.ok(Math.abs(a.x - b.x) < 1e-9 && Math.abs(a.y - b.y) < 1e-9);
  for (const s of [5, L + 10, L + Math.PI * R + 10, 2 * L + Math.PI * R + 30]) {
    const p = an.stadium(s),
      q = an.stadium(s + 1e-4);
    close(
      Math.atan2(q.y - p.y, q.x - p.x),
      Math.atan2(Math.sin(p.heading), Math.cos(p.heading)),
      0,
      1e-3,
      `heading at ${s}`,
    );
  }
  assert.equal(an.stadium(L + 1).turn, 1);
  assert.equal(an.stadium(L - 1).turn, 0);
  assert.deepEqual(
    an.spans(6, (i) => [0, 1, 1, 0, 1, 1][i] === 1),
    [
      [1, 3],
      [4, 6],
    ],
  );
});
