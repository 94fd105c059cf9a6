// Node tests of the nis_monitor widget's numerics against lessonkit (tests/js/make_nis_monitor_fixtures.py):
// the closed-form two-sensor filter vs lessonkit.sim.run_filter (filterpy), the ring-buffer monitor vs
// lessonkit.consistency.NISMonitor (alarm only once the window is full), detection latency and false
// alarms, the autocorrelation vs lessonkit.consistency.innovation_autocorrelation; then properties.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as nm from "../../lessonkit/widgets/static/nis_monitor.js";
import { chi2Band } from "../../lessonkit/widgets/static/lessonkit_core.js";

const fx = JSON.parse(readFileSync(new URL("./nis_monitor_fixtures.json", import.meta.url), "utf8"));

function close(a, b, rel = 1e-9, what = "") {
  assert.ok(Math.abs(a - b) <= rel * Math.max(1, Math.abs(b)), `${what}: got ${a}, expected ${b}`);
}

test("the JS model is the Python widget's model", () => {
  for (const k of ["dt", "q", "rA", "rB", "v0"]) assert.equal(nm.MODEL[k], fx.model[k], k);
  assert.deepEqual(nm.MODEL.P0, fx.model.P0);
});

test("closed-form filter equals lessonkit.sim.run_filter (filterpy) on every faulted stream", () => {
  for (const [name, sc] of Object.entries(fx.scenarios)) {
    const run = nm.monitorFilter(
      sc.z.map((r) => (r === null ? null : r)),
      sc.x0,
    );
    sc.nis.forEach((v, k) => {
      if (v === null) {
        assert.equal(run.nis[k], null, `${name} step ${k} should be lost`);
        return;
      }
      close(run.nis[k], v, 1e-9, `${name} NIS ${k}`);
      run.innov[k].forEach((y, i) => {
        close(y, sc.innovations[k][i], 1e-9, `${name} innovation ${k}/${i}`);
      });
      run.S[k].flat().forEach((s, i) => {
        close(s, sc.S[k].flat()[i], 1e-9, `${name} S ${k}/${i}`);
      });
    });
  }
});

test("runMonitor mirrors NISMonitor step by step: windowed mean, count, full, alarm", () => {
  for (const [name, sc] of Object.entries(fx.scenarios)) {
    for (const K of fx.windows) {
      const ref = sc.monitors[String(K)],
        mon = nm.runMonitor(sc.nis, K);
      assert.deepEqual(
        [mon.lo, mon.hi].map((v) => +v.toPrecision(12)),
        ref.band.map((v) => +v.toPrecision(12)),
        `${name} K=${K} band`,
      );
      for (let k = 0; k < sc.nis.length; k++) {
        if (ref.windowed[k] === null) assert.ok(Number.isNaN(mon.windowed[k]));
        else close(mon.windowed[k], ref.windowed[k], 1e-12, `${name} K=${K} windowed ${k}`);
        assert.equal(mon.count[k], ref.count[k], `${name} K=${K} count ${k}`);
        assert.equal(!!mon.full[k], ref.full[k], `${name} K=${K} full ${k}`);
        assert.equal(!!mon.alarm[k], ref.alarm[k], `${name} K=${K} alarm ${k}`);
      }
      // no alarm can be raised before the buffer is full
      const firstFull = ref.full.indexOf(true);
      for (let k = 0; k < (firstFull < 0 ? sc.nis.length : firstFull); k++) assert.equal(mon.alarm[k], 0);
      const det = nm.detection(mon.alarm, fx.fault_step);
      assert.equal(det.alarmStep, ref.alarm_step, `${name} K=${K} alarm step`);
      assert.equal(det.latency, ref.alarm_step === null ? null : ref.alarm_step - fx.fault_step);
      assert.equal(det.falseAlarms, ref.false_alarms, `${name} K=${K} false alarms`);
    }
  }
});

test("autocorrelation equals lessonkit's innovation_autocorrelation (white and coloured)", () => {
  for (const [name, c] of Object.entries(fx.acf)) {
    const r = nm.autocorrelation(c.x, c.acf.length);
    r.acf.forEach((v, i) => {
      close(v, c.acf[i], 1e-12, `${name} lag ${i + 1}`);
    });
    close(r.bound, c.bound, 1e-12, `${name} bound`);
    assert.equal(r.acf.filter((v) => Math.abs(v) > r.bound).length, c.outside);
  }
  assert.ok(fx.acf.coloured.outside > fx.acf.white.outside);
});

const BASE = {
  seed: 5,
  steps: 600,
  window: 100,
  fault: "bias",
  fault_step: 300,
  bias_m: 2,
  noise_factor: 3,
  jam_factor: 4,
  dropout_fraction: 0.6,
  weave_accel: 0.3,
  cursor: 600,
};

test("honest stream: the windowed NIS spends about 5% of the time outside its 95% band, at every window", () => {
  const noise = nm.monitorNoise(77, 20000);
  const st = nm.monitorStream(noise, { fault: "none", fault_step: 20000 });
  const { nis } = nm.monitorFilter(st.meas, nm.x0From(st.truth[0], noise.z0));
  for (const K of [10, 50, 100]) {
    const { alarm, full } = nm.runMonitor(nis, K);
    let on = 0,
      n = 0;
    for (let k = 0; k < nis.length; k++)
      if (full[k]) {
        n++;
        on += alarm[k];
      }
    assert.ok(Math.abs(on / n - 0.05) < 0.02, `K=${K}: time in alarm ${on / n}`);
  }
  // and a shorter window splits that time into many more separate alarms
  assert.ok(nm.falseAlarmRate(nis, 10) > 2 * nm.falseAlarmRate(nis, 100));
  // the allocation-free counter agrees with the full monitor, also across lost fixes
  const gappy = nis.slice(0, 3000).map((v, k) => (k % 7 === 3 ? null : v));
  for (const K of [5, 37, 100, 200]) {
    assert.equal(nm.countAlarmOnsets(nis, K), nm.alarmOnsets(nm.runMonitor(nis, K).alarm).length, `K=${K}`);
    assert.equal(nm.countAlarmOnsets(gappy, K), nm.alarmOnsets(nm.runMonitor(gappy, K).alarm).length, `gappy K=${K}`);
  }
});

test("a GPS bias is detected, and the latency grows with the window", () => {
  const cache = {};
  const lat = [10, 20, 50, 100, 200].map((w) => nm.monitorCompute({ ...BASE, window: w }, cache).det.latency);
  assert.ok(
    lat.every((v) => v !== null && v >= 0),
    String(lat),
  );
  assert.ok(lat[0] < lat[3] && lat[3] < lat[4], `latencies ${lat}`);
  // the same holds on other seeds, on average
  let short = 0,
    long = 0;
  for (let seed = 0; seed < 10; seed++) {
    const c = {};
    short += nm.monitorCompute({ ...BASE, seed, window: 20 }, c).det.latency;
    long += nm.monitorCompute({ ...BASE, seed, window: 150 }, c).det.latency;
  }
  assert.ok(long > 2 * short, `mean latency ${short / 10} (K=20) vs ${long / 10} (K=150)`);
});

test("each fault does what it says: noise jump fast, jamming slower, dropout invisible to NIS", () => {
  const cache = {};
  const at = (fault) => nm.monitorCompute({ ...BASE, fault }, cache);
  assert.equal(at("none").det.alarmStep, null);
  const noise = at("noise").det.latency,
    jam = at("jamming").det.latency;
  assert.ok(noise !== null && jam !== null && noise < jam, `noise ${noise}, jamming ${jam}`);
  const drop = at("dropout");
  assert.ok(drop.lost > 100, `lost ${drop.lost}`);
  assert.equal(drop.det.alarmStep, null, "NIS cannot see missing fixes");
  assert.ok(at("manoeuvre").det.latency !== null);
  // jamming ramps: sensor A's noise scale goes 1 -> jam_factor over JAM_RAMP steps
  const f = { fault: "jamming", fault_step: 10, jam_factor: 5 };
  assert.equal(nm.noiseScaleAt(9, f), 1);
  close(nm.noiseScaleAt(10 + nm.JAM_RAMP - 1, f), 5, 1e-12);
  close(nm.noiseScaleAt(10 + nm.JAM_RAMP / 2 - 1, f), 3, 1e-12);
});

test("a manoeuvre colours the innovations (whiteness view), an honest stream stays white", () => {
  const cache = {};
  const w = nm.monitorCompute({ ...BASE, fault: "manoeuvre", weave_accel: 0.6, window: 150 }, cache).white;
  const honest = nm.monitorCompute({ ...BASE, fault: "none", window: 150 }, cache).white;
  const out = (r) => r.acf.filter((v) => Math.abs(v) > r.bound).length;
  assert.ok(out(w) >= 3 && out(w) > out(honest), `manoeuvre ${out(w)} vs honest ${out(honest)} lags outside`);
  close(honest.bound, 1.959963984540054 / Math.sqrt(150), 1e-9, "bound");
});

test("the band is chi2_band(2, K) and the monitor only alarms on a full window", () => {
  const { lo, hi } = nm.runMonitor([100, 100, 100], 4);
  assert.deepEqual([lo, hi], chi2Band(2, 4));
  const mon = nm.runMonitor([100, 100, 100, 100, 100], 4);
  assert.deepEqual(Array.from(mon.alarm), [0, 0, 0, 1, 1]);
  const gap = nm.runMonitor([1, null, 2], 2);
  assert.deepEqual(Array.from(gap.count), [1, 1, 2]);
  close(gap.windowed[1], 1, 0, "held while no measurement");
});
