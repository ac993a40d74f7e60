// The live charts on the page (web/live_chart.js through web/plots.js): titles and legends with
// their units, and on the canvas each line where its samples say (read back from the canvas's
// pixels), with no line over a run of non-finite samples.
import test from 'node:test';
import assert from 'node:assert/strict';
import { openApp, start } from './helpers.mjs';

let env;
test.before(async () => { env = await start(); });
test.after(async () => { await env.close(); });

test('the live charts: titles and legends with units; each line lies on its samples\' rows, a gap where they are not finite', async () => {
  const { page, errors } = await openApp(env);
  const got = await page.evaluate(async () => {
    const a = window.anthrodyn, p = a.app.plots;
    a.play(false);
    await a.settled();
    p.clear();
    // 300 samples over 6 s: energy total 5, kinetic 2 with samples 100..149 NaN, potential -3
    const s = new Float64Array(12), n = 300;
    for (let i = 0; i < n; ++i) {
      s.fill(0);
      s[0] = 0.02 * i;
      s[1] = 5;
      s[2] = i >= 100 && i < 150 ? NaN : 2;
      s[3] = -3;
      p.push(s, -Infinity); // (no redraw from push)
    }
    p.redraw(4);
    const c = p.energy.chart, cv = c.canvas, img = cv.getContext('2d').getImageData(0, 0, cv.width, cv.height);
    const root = (ch) => ch.chart.root;
    return {
      titles: p.charts.map((ch) => root(ch).querySelector('.live-title').textContent),
      legends: p.charts.map((ch) => [...root(ch).querySelectorAll('.live-label')].map((e) => e.textContent)),
      bbox: [...c.bbox], xs: [0, 0.02 * (n - 1)], n, w: cv.width, h: cv.height, data: [...img.data],
    };
  });
  assert.deepEqual(got.titles.slice(0, 2), ['energy [J]', 'angular momentum about CoM [N m s]']);
  assert.match(got.titles[2], /^selected DOF/);
  assert.match(got.titles[3], /^vertical ground reaction \/ body weight/);
  assert.deepEqual(got.legends.slice(0, 3),
    [['total', 'kinetic', 'potential'], ['Lx', 'Ly', 'Lz'], ['angle [rad]', 'torque [N m]']]);
  assert.equal(got.legends[3].length, 3);
  assert.equal(got.legends[3][2], 'all ground contacts');

  const [left, top, width, height] = got.bbox, lo = -3, hi = 5, mid = (lo + hi) / 2, half = ((hi - lo) / 2) * 1.1;
  const row = (v) => Math.round(top + height * (1 - (v - (mid - half)) / (2 * half)));
  const col = (i) => Math.round(left + width * ((0.02 * i) / (got.xs[1] - got.xs[0])));
  const rgb = (x, y) => got.data.slice(4 * (y * got.w + x), 4 * (y * got.w + x) + 4);
  // the rows per column where a pixel has a series' colour (alpha > 0: antialiased edges too)
  const rowsOf = (x, [r, g, b]) => {
    const out = [];
    for (let y = 0; y < got.h; ++y) {
      const [R, G, B, A] = rgb(x, y);
      if (A > 0 && Math.abs(R - r) + Math.abs(G - g) + Math.abs(B - b) < 40) out.push(y);
    }
    return out;
  };
  const series = [[5, [0xff, 0xd4, 0x3b]], [2, [0x74, 0xc0, 0xfc]], [-3, [0x8c, 0xe9, 0x9a]]];
  for (let x = col(0) + 1; x < col(got.n - 1); ++x)
    for (const [v, colour] of series) {
      const rows = rowsOf(x, colour), inGap = v === 2 && x > col(99) && x < col(150);
      if (inGap) assert.deepEqual(rows, [], `column ${x}: no line in the gap`);
      else {
        // (where a stroke ends at the gap it covers half its end column, blended with what is under it)
        const end = v === 2 && (x === col(99) || x === col(150));
        if (!end) assert.ok(rows.length > 0, `column ${x}: the line of ${v} is drawn`);
        assert.ok(rows.every((y) => Math.abs(y - row(v)) <= 1), `column ${x}: the line of ${v} at row ${row(v)}, at ${rows}`);
      }
    }
  assert.deepEqual(errors, []);
  await page.close();
});
