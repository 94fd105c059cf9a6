// Node tests of the crlb_race widget's numerics against numpy / scipy / lessonkit.information
// (tests/js/make_crlb_race_fixtures.py): the estimators, the one-pass variance table, the log-likelihood
// and its curvature -N/sigma^2, the bound, and the Monte Carlo efficiencies against the exact ones.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as cr from "../../lessonkit/widgets/static/crlb_race.js";

const fx = JSON.parse(readFileSync(new URL("./crlb_race_fixtures.json", import.meta.url), "utf8"));

function close(a, b, rel, what) {
  assert.ok(Math.abs(a - b) <= rel * Math.max(1e-300, Math.abs(b)), `${what}: got ${a}, expected ${b}`);
}

test("mean, first-10 mean and median of each data set equal numpy's", () => {
  for (const n of fx.n_values) {
    const ref = fx.estimates[String(n)];
    fx.draws.forEach((row, j) => {
      const e = cr.estimates(row, n, new Float64Array(n));
      for (const k of cr.ESTIMATORS) close(e[k], ref[k][j], 1e-12, `${k} n=${n} row ${j}`);
    });
  }
});

test("raceVariances and the one-pass raceTable (running median) give numpy's variances", () => {
  const M = fx.draws.length,
    nMax = fx.draws[0].length;
  const flat = Float64Array.from(fx.draws.flat()),
    table = cr.raceTable(flat, M, nMax);
  for (const n of fx.n_values) {
    const ref = fx.estimates[String(n)].var,
      direct = cr.raceVariances(flat, M, nMax, n);
    for (const k of cr.ESTIMATORS) {
      close(direct[k], ref[k], 1e-12, `direct ${k} n=${n}`);
      close(table[k][n], ref[k], 1e-9, `table ${k} n=${n}`);
    }
  }
});

test("running median equals the median of everything pushed so far", () => {
  const rm = cr.runningMedian(50),
    seen = [];
  for (const v of fx.draws[3].slice(0, 40)) {
    rm.push(v);
    seen.push(v);
    assert.equal(rm.median(), cr.median(seen));
  }
});

test("log-likelihood equals scipy's sum of norm.logpdf; its curvature is -N/sigma^2 (lessonkit)", () => {
  for (const { a, sigma, n, value } of fx.loglik)
    close(cr.logLikelihood(a, fx.z.slice(0, n), sigma), value, 1e-12, `l(${a}) n=${n} s=${sigma}`);
  for (const { n, sigma, crlb, information } of fx.bounds) {
    close(cr.crlb(n, sigma), crlb, 1e-15, "crlb");
    close(cr.fisherInformation(n, sigma), information, 1e-15, "information");
    const z = Array.from({ length: n }, (_, i) => fx.z[i % fx.z.length]);
    close(-cr.curvature(2.5, z, sigma), information, 1e-5, `curvature n=${n} s=${sigma}`);
  }
});

test("Monte Carlo efficiencies: mean ~ 1, first-10 ~ 10/N, median ~ lessonkit's exact value -> 2/pi", () => {
  const M = 4000,
    race = cr.makeRace(0, M, 200),
    tol = 4 * Math.sqrt(2 / M); // 4 standard errors
  for (const n of [10, 25, 51, 101, 199]) {
    const v = race.at(n);
    close(1 / (n * v.mean), 1, tol, `mean n=${n}`);
    close(1 / (n * v.first10), Math.min(n, 10) / n, tol, `first10 n=${n}`);
    const exact = fx.median_efficiency[String(n)];
    if (exact !== undefined) close(1 / (n * v.median), exact, tol, `median n=${n}`);
  }
  // the asymptote: at N = 199 the exact efficiency is within 0.3% of 2/pi, and a larger campaign sees it
  close(fx.median_efficiency["199"], cr.ASYMPTOTE_MEDIAN, 0.003, "exact vs 2/pi");
  const big = cr.makeRace(9, 20000, 199);
  close(1 / (199 * big.at(199).median), cr.ASYMPTOTE_MEDIAN, 4 * Math.sqrt(2 / 20000), "median efficiency at N = 199");
  close(cr.ASYMPTOTE_MEDIAN, fx.asymptote, 1e-15, "2/pi");
});

test("variances scale as sigma^2 while efficiencies do not depend on sigma", () => {
  const race = cr.makeRace(1, 500, 50),
    n = 30,
    v = race.at(n);
  for (const s of [0.5, 3])
    for (const k of cr.ESTIMATORS) close(cr.efficiency(cr.crlb(n, s), s * s * v[k]), 1 / (n * v[k]), 1e-12, k);
});
