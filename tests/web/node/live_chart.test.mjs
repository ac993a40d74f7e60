// The live charts (web/live_chart.js) draw what they should, on a recording 2D context in plain
// Node: each y scale's range holds every finite sample (padded as the uPlot charts padded it),
// the ticks are "nice" (uPlot's rule: the finest increment of 1, 2, 2.5, 5 x 10^k at least the
// axis spacing apart, its multiples inside the range), a non-finite sample is a gap in its line,
// the lines are decimate.js's, and the cached tick labels are the strings a fresh format gives,
// a new string made only for a tick value not shown before.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { INCRS, IO, LAYOUT, LABELS_PER_AXIS, LiveChart, formatNumber, niceTicks } from '../../../web/live_chart.js';
import { MAP, columnLine } from '../../../web/decimate.js';

/// A 2D context that records every call and property set: ops [name, ...args].
function recorder() {
  const ops = [], ctx = { ops };
  for (const m of ['setTransform', 'clearRect', 'beginPath', 'moveTo', 'lineTo', 'stroke', 'fillText'])
    ctx[m] = (...a) => ops.push([m, ...a]);
  for (const p of ['lineWidth', 'strokeStyle', 'fillStyle', 'font', 'textAlign', 'textBaseline']) {
    let v;
    Object.defineProperty(ctx, p, { get: () => v, set: (x) => { v = x; ops.push(['set', p, x]); } });
  }
  return ctx;
}

/// The strokes of the last draw: {style, width, dx, points: [[x, y], ...] per subpath}.
function strokes(ops) {
  const out = [], st = {};
  let cur = null, dx = 0;
  for (const [m, ...a] of ops) {
    if (m === 'set') st[a[0]] = a[1];
    else if (m === 'setTransform') dx = a[4];
    else if (m === 'beginPath') cur = { style: st.strokeStyle, width: st.lineWidth, dx, paths: [] };
    else if (m === 'moveTo') cur.paths.push([[a[0], a[1]]]);
    else if (m === 'lineTo') cur.paths[cur.paths.length - 1].push([a[0], a[1]]);
    else if (m === 'stroke') out.push(cur);
  }
  return out;
}

const SERIES = [
  { label: 'a', stroke: '#ffd43b', width: 1.5 },
  { label: 'b', stroke: '#74c0fc' },
  { label: 'c', stroke: '#e599f7', right: true },
];

function chart(series = SERIES) {
  const c = new LiveChart(null, { title: 't', series }), ctx = recorder();
  c.attach(ctx, 360, 1);
  return { c, ctx };
}

/// Seeded uniform numbers in [0, 1).
function rng(seed) {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32);
}

test('live chart: each y scale holds every finite sample of its series, padded 10 % (at least +-1)', () => {
  const r = rng(1), n = 600, xs = Float64Array.from({ length: n }, (_, i) => 0.01 * i);
  for (let trial = 0; trial < 20; ++trial) {
    const scale = 10 ** (6 * r() - 3), off = (r() - 0.5) * 100 * scale;
    const ys = SERIES.map(() => Float64Array.from({ length: n }, () => off + scale * (r() - 0.5)));
    ys[0][n - 1] = off + 5 * scale; // (the extremes at the ends of the windows)
    ys[1][0] = off - 5 * scale;
    ys[2][n - 2] = off + 5 * scale;
    ys[0][17] = NaN;
    ys[1][300] = Infinity;
    ys[2][599] = -Infinity;
    const { c } = chart();
    c.draw(xs, ys, n);
    for (const [axis, members] of [[1, [0, 1]], [2, [2]]]) {
      const fin = members.flatMap((k) => [...ys[k]].filter(Number.isFinite));
      const lo = Math.min(...fin), hi = Math.max(...fin), io = c.axes[axis].io;
      const half = Math.max(((hi - lo) / 2) * 1.1, 1), mid = (lo + hi) / 2;
      assert.ok(io[IO.lo] <= lo && io[IO.hi] >= hi, `trial ${trial} axis ${axis}`);
      assert.ok(Math.abs(io[IO.lo] - (mid - half)) <= 1e-12 * Math.max(1, Math.abs(mid) + half));
      assert.ok(Math.abs(io[IO.hi] - (mid + half)) <= 1e-12 * Math.max(1, Math.abs(mid) + half));
    }
    assert.deepEqual([c.axes[0].io[IO.lo], c.axes[0].io[IO.hi]], [xs[0], xs[n - 1]]);
  }
  // no finite sample at all: [-1, 1]
  const { c } = chart();
  c.draw(xs, SERIES.map(() => new Float64Array(n).fill(NaN)), n);
  assert.deepEqual([c.axes[1].io[IO.lo], c.axes[1].io[IO.hi]], [-1, 1]);
});

test('live chart: the ticks are the finest nice increment at least the spacing apart, its multiples inside the range', () => {
  // (v / m a power of ten for m = 1, 2, 2.5 or 5)
  const r = rng(2), pow10 = (q) => Math.abs(q / 10 ** Math.round(Math.log10(q)) - 1) < 1e-9;
  const nice = (v) => [1, 2, 2.5, 5].some((m) => pow10(v / m));
  for (let trial = 0; trial < 2000; ++trial) {
    const scale = 10 ** (8 * r() - 4), lo = (r() - 0.5) * 10 * scale, hi = lo + scale * (0.01 + r());
    const dim = 30 + 300 * r(), space = r() < 0.5 ? 18 : 50;
    const { ticks, incr } = niceTicks(lo, hi, dim, space);
    const msg = JSON.stringify({ lo, hi, dim, space, ticks, incr });
    assert.ok(nice(incr), msg);
    assert.ok((dim * incr) / (hi - lo) >= space, msg); // at least `space` px apart
    const k = INCRS.indexOf(incr);
    assert.ok(k > 0 && (dim * INCRS[k - 1]) / (hi - lo) < space, msg); // the finest such
    for (let i = 0; i < ticks.length; ++i) {
      assert.ok(ticks[i] >= lo && ticks[i] <= hi, msg);
      assert.ok(Math.abs(ticks[i] / incr - Math.round(ticks[i] / incr)) < 1e-6, msg);
      if (i) assert.ok(Math.abs(ticks[i] - ticks[i - 1] - incr) <= 1e-9 * incr, msg);
    }
    // no multiple left out at either end
    const first = ticks.length ? ticks[0] : Math.ceil(lo / incr) * incr;
    assert.ok(first - incr < lo - 1e-9 * incr || ticks.length === 0, msg);
    if (ticks.length) assert.ok(ticks[ticks.length - 1] + incr > hi + 1e-9 * incr, msg);
  }
  // uPlot's ticks on the page before (main, 2026-12-24: x over 275 px, y over 47 px)
  assert.deepEqual(niceTicks(0.003, 11.828, 275, 50), { ticks: [2.5, 5, 7.5, 10], incr: 2.5 });
  assert.deepEqual(niceTicks(-36.629, 769.212, 47, 18), { ticks: [0, 500], incr: 500 });
  assert.deepEqual(niceTicks(-19.408, 11.478, 47, 18), { ticks: [0], incr: 20 });
  assert.deepEqual(niceTicks(-1, 1, 47, 18), { ticks: [-1, 0, 1], incr: 1 });
  assert.deepEqual(niceTicks(-0.1925, 4.0418, 47, 18), { ticks: [0, 2, 4], incr: 2 });
  // (no -0, no 0.30000000000000004)
  assert.deepEqual(niceTicks(-0.3, 0.3, 47, 18), { ticks: [-0.25, 0, 0.25], incr: 0.25 });
  assert.deepEqual(niceTicks(1, 1, 47, 18), { ticks: [], incr: 0 });
});

test('live chart: the lines are decimate.js\'s, each on its own scale, in its colour and width; a non-finite sample is a gap', () => {
  const n = 120, xs = Float64Array.from({ length: n }, (_, i) => 0.05 * i);
  const ys = [
    Float64Array.from(xs, (x) => Math.sin(x)),
    Float64Array.from(xs, (x) => 3 * Math.cos(x)),
    Float64Array.from(xs, (x) => 100 * x),
  ];
  ys[0][40] = NaN;
  ys[1][80] = Infinity;
  ys[1][81] = NaN;
  const { c, ctx } = chart();
  c.draw(xs, ys, n);
  const lines = strokes(ctx.ops).slice(-3); // (after the grid's stroke)
  const b = c.bbox;
  for (let k = 0; k < 3; ++k) {
    const io = c.axes[k === 2 ? 2 : 1].io, map = new Float64Array(MAP.length), out = new Float64Array(2 * n);
    [map[MAP.xMin], map[MAP.xMax], map[MAP.left], map[MAP.width]] = [xs[0], xs[n - 1], b[0], b[2]];
    [map[MAP.yMin], map[MAP.yMax], map[MAP.top], map[MAP.height]] = [io[IO.lo], io[IO.hi], b[1], b[3]];
    const m = columnLine(xs, ys[k], 0, n - 1, map, out), want = [[]];
    for (let j = 0; j < m; j += 2) {
      if (Number.isNaN(out[j])) want.push([]);
      else want[want.length - 1].push([out[j], out[j + 1]]);
    }
    assert.deepEqual(lines[k].paths, want, `series ${k}`);
    assert.equal(lines[k].style, SERIES[k].stroke);
    assert.equal(lines[k].width, SERIES[k].width ?? 1);
    assert.equal(lines[k].dx, ((SERIES[k].width ?? 1) % 2) / 2);
  }
  // the gaps: two strokes each, and no segment over the gap's column
  const px = (x) => Math.round(b[0] + b[2] * ((x - xs[0]) / (xs[n - 1] - xs[0])));
  for (const [k, gap] of [[0, [40]], [1, [80, 81]]]) {
    assert.equal(lines[k].paths.length, 2, `series ${k}`);
    const before = px(xs[gap[0] - 1]), after = px(xs[gap[gap.length - 1] + 1]);
    const [one, two] = lines[k].paths;
    assert.ok(one.every(([x]) => x <= before) && two.every(([x]) => x >= after), `series ${k}`);
  }
  assert.equal(lines[2].paths.length, 1);
});

test('live chart: the cached tick labels are freshly formatted strings, a string made only for a tick value not shown before', () => {
  const n = 600, dt = 1 / 60, xs = new Float64Array(n), ys = [new Float64Array(n), new Float64Array(n)];
  const { c, ctx } = chart(SERIES.slice(0, 2));
  const seen = [new Set(), new Set()];
  for (let step = 0; step < 3000; step += 7) { // the window slides over 50 s: x ticks come and go
    for (let i = 0; i < n; ++i) {
      xs[i] = (step + i) * dt;
      ys[0][i] = 40 * Math.sin(xs[i] / 3) + step * 0.05;
      ys[1][i] = -ys[0][i];
    }
    ctx.ops.length = 0;
    c.draw(xs, ys, n);
    const texts = ctx.ops.filter((o) => o[0] === 'fillText').map((o) => o[1]);
    const want = [0, 1].flatMap((a) => {
      const io = c.axes[a].io, space = a === 0 ? LAYOUT.xSpace : LAYOUT.ySpace;
      const t = niceTicks(io[IO.lo], io[IO.hi], io[IO.dim], space).ticks;
      for (const v of t) seen[a].add(v);
      return t.map((v) => new Intl.NumberFormat('en-US').format(v));
    });
    assert.deepEqual(texts, want, `step ${step}`);
    assert.deepEqual(texts, want.map((_, i) => formatNumber(Number(want[i].replace(/,/g, '')))));
  }
  // x: each tick value comes once (time goes one way), so exactly one string per value, though the
  // cache evicted; y (a few values, all kept): one per value
  assert.ok(seen[0].size > LABELS_PER_AXIS, `the x axis's cache had to evict (${seen[0].size} values)`);
  assert.ok(seen[1].size <= LABELS_PER_AXIS, `y: ${seen[1].size} values`);
  for (const a of [0, 1]) {
    const cache = c.axes[a].labels;
    assert.equal(cache.formatted, seen[a].size, `axis ${a}: one string per new tick value`);
    assert.equal(cache.strings.length, LABELS_PER_AXIS);
  }
  // drawn again: nothing new formatted
  const before = c.axes[0].labels.formatted;
  c.draw(xs, ys, n);
  assert.equal(c.axes[0].labels.formatted, before);
});
