// STATE_ORDER means lessonkit.sim.STATE_ORDER in both languages (both come from the generated _constants.js);
// the JS core lays the constant-velocity state out as JS_STATE_ORDER, indexes it only by the names
// IX, IY, IVX, IVY, and converts to Python's order at one boundary (toPyOrder).
import test from "node:test";
import assert from "node:assert/strict";
import {
  STATE_ORDER,
  JS_STATE_ORDER,
  IX,
  IY,
  IVX,
  IVY,
  POSITION_AXES,
  VELOCITY_AXES,
  toPyOrder,
  cvModel,
  matVec,
} from "../../lessonkit/widgets/static/lessonkit_core.js";

test("STATE_ORDER is Python's [x, vx, y, vy]; the core's layout is JS_STATE_ORDER", () => {
  assert.deepEqual(STATE_ORDER, ["x", "vx", "y", "vy"]);
  assert.deepEqual([...JS_STATE_ORDER].sort(), [...STATE_ORDER].sort());
  assert.deepEqual(
    [IX, IY, IVX, IVY].map((i) => JS_STATE_ORDER[i]),
    ["x", "y", "vx", "vy"],
  );
  assert.deepEqual(
    POSITION_AXES.map((i) => JS_STATE_ORDER[i]),
    ["x", "y"],
  );
  assert.deepEqual(
    VELOCITY_AXES.map((i) => JS_STATE_ORDER[i]),
    ["vx", "vy"],
  );
});

test("toPyOrder maps a state in JS_STATE_ORDER to STATE_ORDER by name", () => {
  const byName = { x: 1, y: 2, vx: 3, vy: 4 };
  const js = JS_STATE_ORDER.map((n) => byName[n]);
  assert.deepEqual(
    toPyOrder(js),
    STATE_ORDER.map((n) => byName[n]),
  );
});

test("cvModel's F moves each position by its own velocity", () => {
  const { F, H } = cvModel(0.5, 1);
  const x = [];
  x[IX] = 10;
  x[IY] = 20;
  x[IVX] = 2;
  x[IVY] = -4;
  const next = matVec(F, x);
  assert.deepEqual([next[IX], next[IY], next[IVX], next[IVY]], [11, 18, 2, -4]);
  assert.deepEqual(matVec(H, x), [10, 20]);
});
