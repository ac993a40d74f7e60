// The charts' line at pixel-column resolution (web/decimate.js, plots.js's path builder): it must
// cover, column by column, exactly the pixels the full polyline of every sample covers (so a
// spike of one sample stays visible and min/max per column are exact), break at gaps, and draw
// a bounded number of points per column. The reference here is the full polyline, mapped to
// pixels as uPlot maps it (linear scales, rounded to whole pixels).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { MAP, columnLine } from '../../../web/decimate.js';

const LEFT = 60, WIDTH = 300, TOP = 17, HEIGHT = 58;

function mapOf(xs, ys) {
  const fin = [...ys].filter((y) => Number.isFinite(y));
  const m = new Float64Array(MAP.length);
  m[MAP.xMin] = xs[0];
  m[MAP.xMax] = xs[xs.length - 1];
  m[MAP.left] = LEFT;
  m[MAP.width] = WIDTH;
  m[MAP.yMin] = Math.min(...fin) - 0.5;
  m[MAP.yMax] = Math.max(...fin) + 0.5;
  m[MAP.top] = TOP;
  m[MAP.height] = HEIGHT;
  return m;
}

/// uPlot's valToPos for x and y, rounded to whole pixels (its pxAlign: 1).
function pixels(map) {
  return {
    px: (x) => Math.round(map[MAP.left] + map[MAP.width] * ((x - map[MAP.xMin]) / (map[MAP.xMax] - map[MAP.xMin]))),
    py: (y) => Math.round(map[MAP.top] + map[MAP.height] * (1 - (y - map[MAP.yMin]) / (map[MAP.yMax] - map[MAP.yMin]))),
  };
}

/// columnLine's output as strokes: arrays of [x, y] points, split at the breaks.
function strokes(out, n) {
  const s = [[]];
  for (let k = 0; k < n; k += 2) {
    if (Number.isNaN(out[k])) s.push([]);
    else s[s.length - 1].push([out[k], out[k + 1]]);
  }
  return s.filter((x) => x.length);
}

/// The full polyline of every sample in pixels (as uPlot draws it without decimation: its
/// valToPos, rounded), as strokes.
function fullStrokes(xs, ys, map) {
  const { px, py } = pixels(map);
  const s = [[]];
  for (let i = 0; i < xs.length; ++i) {
    const y = ys[i];
    if (!Number.isFinite(y)) { s.push([]); continue; }
    s[s.length - 1].push([px(xs[i]), py(y)]);
  }
  return s.filter((x) => x.length);
}

/// Per stroke, per pixel column x the [min, max] of y the stroke's segments cover at x.
function coverage(ss) {
  return ss.map((pts) => {
    const cov = new Map();
    const put = (x, y) => {
      const c = cov.get(x);
      if (!c) cov.set(x, [y, y]);
      else { c[0] = Math.min(c[0], y); c[1] = Math.max(c[1], y); }
    };
    put(...pts[0]);
    for (let k = 1; k < pts.length; ++k) {
      const [xa, ya] = pts[k - 1], [xb, yb] = pts[k];
      assert.ok(xb >= xa, 'x never goes back');
      if (xa === xb) { put(xa, ya); put(xa, yb); continue; }
      for (let x = xa; x <= xb; ++x) put(x, ya + ((yb - ya) * (x - xa)) / (xb - xa));
    }
    return [...cov].sort((p, q) => p[0] - q[0]);
  });
}

function run(xs, ys) {
  const map = mapOf(xs, ys), out = new Float64Array(2 * xs.length);
  const n = columnLine(xs, ys, 0, xs.length - 1, map, out);
  return { map, out, n, got: strokes(out, n), full: fullStrokes(xs, ys, map) };
}

const times = (count) => Float64Array.from({ length: count }, (_, i) => i * 0.001);

test('a spike of one sample survives decimation', () => {
  for (const at of [0, 1, 2999, 3000, 5998, 5999]) {
    const xs = times(6000), ys = new Float64Array(6000);
    ys[at] = 1; // one sample of 6000 in 300 columns (20 per column)
    const { map, got } = run(xs, ys);
    const { px, py } = pixels(map), col = px(xs[at]), top = py(1);
    assert.equal(got.length, 1);
    assert.ok(got[0].some(([x, y]) => x === col && y === top), `the spike at sample ${at} is drawn at (${col}, ${top})`);
    assert.ok(got[0].length <= 6, `${got[0].length} points: a flat line and one spike`);
  }
});

test('min and max per pixel column are exact: the same pixels as the full polyline', () => {
  let seed = 7;
  const rand = () => ((seed = (seed * 16807) % 2147483647) / 2147483647);
  for (const count of [2, 3, 150, 299, 300, 301, 600, 601, 1000, 6000]) {
    const xs = times(count);
    const shapes = [
      xs.map(() => rand() * 10 - 5), // noise
      xs.map((t) => Math.sin(40 * t) + 0.01 * rand()), // smooth
      xs.map((t) => (Math.round(t * 1000) % 97 === 0 ? 50 : 0) + t), // sparse spikes on a ramp
      xs.map(() => 3), // flat
    ];
    for (const ys of shapes) {
      const { got, full, n } = run(xs, ys);
      assert.deepEqual(coverage(got), coverage(full), `${count} samples`);
      assert.ok(n <= 2 * count, 'at most a point per sample');
      assert.ok(n <= 8 * (WIDTH + 1), 'at most four points per pixel column');
    }
  }
});

test('a flat line is one segment; a rounded-flat one too', () => {
  const xs = times(600);
  assert.equal(run(xs, xs.map(() => 2)).n, 4);
  assert.equal(run(xs, xs.map((t, i) => 2 + (i % 2) * 1e-9)).n, 4, 'noise below a pixel is not a point per column');
});

test('gaps (NaN, ±Infinity) break the line; nothing crosses a gap', () => {
  const xs = times(600);
  const ys = Float64Array.from(xs, (t) => Math.cos(10 * t));
  ys[0] = NaN; // leading gap: no break before the first point
  ys[100] = NaN;
  ys[101] = Infinity; // two gaps in a row: one break
  ys[300] = Infinity;
  ys[599] = -Infinity; // trailing gap: no break after the last point
  const { got, full, out, n } = run(xs, ys);
  assert.equal(got.length, 3);
  assert.deepEqual(coverage(got), coverage(full));
  assert.ok(!Number.isNaN(out[0]) && !Number.isNaN(out[n - 2]), 'no break at either end');
  for (let k = 2; k < n; k += 2) assert.ok(!(Number.isNaN(out[k]) && Number.isNaN(out[k - 2])), 'no two breaks in a row');
  assert.equal(run(xs, new Float64Array(600).fill(NaN)).n, 0, 'all gaps: nothing drawn');
});

test('a zero range (one sample, a constant with yMin = yMax) draws in one column / row', () => {
  const map = new Float64Array(MAP.length);
  map[MAP.xMin] = map[MAP.xMax] = 1;
  map[MAP.yMin] = map[MAP.yMax] = 2;
  map[MAP.left] = LEFT; map[MAP.width] = WIDTH; map[MAP.top] = TOP; map[MAP.height] = HEIGHT;
  const out = new Float64Array(4);
  assert.equal(columnLine(Float64Array.of(1), Float64Array.of(2), 0, 0, map, out), 2);
  assert.deepEqual([...out.subarray(0, 2)], [LEFT, TOP + HEIGHT]);
});
