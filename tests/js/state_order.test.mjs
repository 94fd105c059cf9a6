// The JS core names its constant-velocity state order once and converts to lessonkit.sim's order at one
// boundary (tests/widgets/test_widgets.py checks the constants against sim.JS_STATE_ORDER).
import test from "node:test";
import assert from "node:assert/strict";
import { STATE_ORDER, POSITION_AXES, toPyOrder, cvModel, matVec } from "../../lessonkit/widgets/static/lessonkit_core.js";

test("STATE_ORDER is x, y, vx, vy and POSITION_AXES picks x and y", () => {
  assert.deepEqual(STATE_ORDER, ["x", "y", "vx", "vy"]);
  assert.deepEqual(POSITION_AXES.map((i) => STATE_ORDER[i]), ["x", "y"]);
});

test("toPyOrder maps [x, y, vx, vy] to lessonkit.sim's [x, vx, y, vy]", () => {
  assert.deepEqual(toPyOrder([1, 2, 3, 4]), [1, 3, 2, 4]);
});

test("cvModel's F moves each position by its own velocity (the order the constants name)", () => {
  const { F } = cvModel(0.5, 1);
  const x = [10, 20, 2, -4];                 // x, y, vx, vy
  assert.deepEqual(matVec(F, x), [11, 18, 2, -4]);
});
