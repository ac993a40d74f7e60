// uPlot charts: total/kinetic/potential energy, angular momentum about the CoM, the
// selected DOF's angle and torque, and the selected human's vertical ground reaction per
// foot and in all (divided by body weight). Samples go into fixed-size rolling arrays; the charts
// redraw at a few Hz, not every frame.
//
// Per frame (push) nothing is allocated: every series is a preallocated Float64Array window that
// shifts in place (copyWithin) and the sample comes in as a Float64Array. uPlot takes typed
// arrays; a non-finite value is a gap, which uPlot only knows as null in a plain array, so a
// series with one in its window is handed over as a plain array with nulls, made at the redraw.
// uPlot draws each line from the path builder below (decimate.js: at most four points per pixel
// column, the same pixels as a point per sample), not from a lineTo per sample.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { MAP, columnLine } from './decimate.js';

const WINDOW = 600; // samples kept per chart
const REDRAW_MS = 150;

/// The entries of a sample (Plots.push): time, energies, angular momentum about the CoM, the
/// selected DOF's angle and torque, the ground reaction per foot and in all / body weight.
export const SAMPLE = Object.freeze({
  t: 0, energy: 1, kinetic: 2, potential: 3, Lx: 4, Ly: 5, Lz: 6, angle: 7, torque: 8, foot1: 9, foot2: 10, ground: 11, length: 12,
});
// the sample entries of each chart's series (x first)
const ENERGY = Int32Array.of(SAMPLE.t, SAMPLE.energy, SAMPLE.kinetic, SAMPLE.potential);
const MOMENTUM = Int32Array.of(SAMPLE.t, SAMPLE.Lx, SAMPLE.Ly, SAMPLE.Lz);
const DOF = Int32Array.of(SAMPLE.t, SAMPLE.angle, SAMPLE.torque);
const GROUND = Int32Array.of(SAMPLE.t, SAMPLE.foot1, SAMPLE.foot2, SAMPLE.ground);

function padRange(lo, hi) {
  if (lo === null || hi === null || !Number.isFinite(lo) || !Number.isFinite(hi)) return [-1, 1];
  const mid = (lo + hi) / 2, half = Math.max((hi - lo) / 2 * 1.1, 1);
  return [mid - half, mid + half];
}

/// A chart; idx: the sample entries of its series (x first).
function makeChart(el, title, idx, series, scales) {
  const width = el.clientWidth || 320;
  // per series (x first) its window [0, count) and the sample count when it last held a gap
  const n = series.length + 1;
  const rows = Array.from({ length: n }, () => new Float64Array(WINDOW));
  const c = { idx, rows, gapAt: new Float64Array(n).fill(-Infinity), finiteAt: new Float64Array(n).fill(-Infinity), count: 0, pushed: 0, dirty: false, data: [], views: [], nulls: [] };
  // the path builder's scratch: the pixel mapping, the line's points, a result per series
  c.map = new Float64Array(MAP.length);
  c.line = new Float64Array(2 * WINDOW);
  c.paths = Array.from({ length: n }, () => ({ stroke: null, fill: null, clip: null, band: null, gaps: null, flags: 1 }));
  const paths = lineBuilder(c);
  const opts = {
    title,
    width,
    height: 92,
    legend: { show: true, live: false },
    cursor: { show: false },
    // y: at least +-1 so round-off noise in a conserved quantity is not blown up to full height
    scales: { x: { time: false }, y: { range: (u, lo, hi) => padRange(lo, hi) }, ...(scales || {}) },
    axes: [
      { stroke: '#aab', grid: { stroke: '#2a3038' }, size: 28 },
      { stroke: '#aab', grid: { stroke: '#2a3038' }, size: 60, space: 18 },
      ...(scales && scales.tau ? [{ scale: 'tau', side: 1, stroke: '#e599f7', grid: { show: false }, size: 52, space: 18 }] : []),
    ],
    series: [{ label: 't [s]' }, ...series.map((x) => ({ points: { show: false }, paths, ...x }))],
  };
  c.plot = new uPlot(opts, chartData(c), el);
  c.commit = () => c.plot.setData(chartData(c)); // (made once: a redraw needs no closure)
  return c;
}

export class Plots {
  constructor(container) {
    this.container = container;
    const mk = (cls) => {
      const d = document.createElement('div');
      d.className = cls;
      container.appendChild(d);
      (this.divs ||= []).push(d);
      return d;
    };
    this.energy = makeChart(mk('plot'), 'energy [J]', ENERGY, [
      { label: 'total', stroke: '#ffd43b', width: 1.5 },
      { label: 'kinetic', stroke: '#74c0fc' },
      { label: 'potential', stroke: '#8ce99a' },
    ]);
    this.momentum = makeChart(mk('plot'), 'angular momentum about CoM [N m s]', MOMENTUM, [
      { label: 'Lx', stroke: '#ff6b6b' },
      { label: 'Ly', stroke: '#69db7c' },
      { label: 'Lz', stroke: '#4dabf7' },
    ]);
    this.dof = makeChart(
      mk('plot'),
      'selected DOF',
      DOF,
      [
        { label: 'angle [rad]', stroke: '#ffa94d' },
        { label: 'torque [N m]', stroke: '#e599f7', scale: 'tau' },
      ],
      { tau: { range: (u, lo, hi) => padRange(lo, hi) } },
    );
    this.ground = makeChart(mk('plot'), 'vertical ground reaction / body weight', GROUND, [
      { label: 'foot 1', stroke: '#ffa94d' },
      { label: 'foot 2', stroke: '#63e6be' },
      { label: 'all ground contacts', stroke: '#ffd43b', width: 1.5 },
    ]);
    this.charts = [this.energy, this.momentum, this.dof, this.ground];
    this.lastDraw = 0;
    this.next = 0; // the chart the next redraw draws
  }

  /// Show or hide the simulator's charts (motion-capture mode shows its own).
  setVisible(on) {
    for (const d of this.divs) d.hidden = !on;
  }

  setDofTitle(name) {
    const t = this.dof.plot.root.querySelector('.u-title');
    if (t) t.textContent = `selected DOF: ${name}`;
  }

  /// The ground chart's title and foot labels (the selected human's feet).
  setGroundLabels(human, feet) {
    const root = this.ground.plot.root;
    const t = root.querySelector('.u-title');
    if (t) t.textContent = `vertical ground reaction / body weight: human ${human}`;
    const labels = root.querySelectorAll('.u-legend .u-series .u-label');
    const first = labels.length - 3; // the legend may or may not list the x series first
    for (let k = 0; k < 2 && first >= 0; ++k) labels[first + k].textContent = feet[k] ?? '-';
  }

  /// The last ground-reaction sample (for the test hook): [foot 1, foot 2, all] / body weight.
  lastGround() {
    const c = this.ground, n = c.count;
    return n ? [c.rows[1][n - 1], c.rows[2][n - 1], c.rows[3][n - 1]] : [NaN, NaN, NaN];
  }

  clear() {
    for (const c of this.charts) {
      c.count = 0;
      c.plot.setData(chartData(c));
    }
  }

  /// One sample per chart series, from `sample` (a Float64Array laid out as SAMPLE; non-finite
  /// values are gaps). The charts redraw about every REDRAW_MS (`now`: ms, e.g. the animation
  /// frame's time), one chart per frame in turn, REDRAW_MS / 4 apart, so that a frame draws a
  /// quarter of the charts' work; when frames are further apart than REDRAW_MS (a slow renderer)
  /// every chart redraws in the frame, as often as before.
  push(sample, now) {
    // (one function with its loops, no helper per chart: V8 optimises it as a whole)
    const charts = this.charts;
    for (let ci = 0; ci < charts.length; ++ci) {
      const c = charts[ci], rows = c.rows, idx = c.idx, n = rows.length;
      let i = c.count;
      if (i === WINDOW) {
        for (let k = 0; k < n; ++k) rows[k].copyWithin(0, 1); // the oldest sample out
        i = WINDOW - 1;
      } else {
        c.count = i + 1;
      }
      const pushed = ++c.pushed;
      for (let k = 0; k < n; ++k) {
        const v = sample[idx[k]];
        rows[k][i] = v;
        if (v - v === 0) c.finiteAt[k] = pushed; // (finite; Number.isFinite boxes v in V8's Maglev tier)
        else c.gapAt[k] = pushed;
      }
      c.dirty = true;
    }
    const since = now - this.lastDraw;
    if (since > REDRAW_MS / charts.length) {
      this.lastDraw = now;
      this.redraw(since > REDRAW_MS ? charts.length : 1);
    }
  }

  /// Redraw the next `n` charts in turn that have new samples (uPlot's batch: its drawing runs
  /// here, inside the frame callback, not in a microtask after it; tests/web/perf.mjs counts it
  /// as the charts').
  redraw(n) {
    for (let k = 0; k < n; ++k) {
      const c = this.charts[this.next];
      this.next = (this.next + 1) % this.charts.length;
      if (c.dirty) c.plot.batch(c.commit);
    }
  }
}

/// uPlot's path builder for a chart's series (made once per chart): the line at the resolution
/// it is drawn, at most four points per pixel column (decimate.js: the same pixels as a point per
/// sample; 600 samples over 300 columns, most of them flat at this height, come to a few dozen
/// points), from the chart's own windows (u.data's samples, but NaN rather than null at a gap). Its
/// scales are linear and horizontal (uPlot's defaults, as all here). One Path2D per series and
/// redraw; nothing else is allocated.
function lineBuilder(c) {
  return (u, si, i0, i1) => {
    const b = u.bbox, sx = u.scales[u.series[0].scale], sy = u.scales[u.series[si].scale], map = c.map, line = c.line;
    map[MAP.xMin] = sx.min;
    map[MAP.xMax] = sx.max;
    map[MAP.left] = b.left;
    map[MAP.width] = b.width;
    map[MAP.yMin] = sy.min;
    map[MAP.yMax] = sy.max;
    map[MAP.top] = b.top;
    map[MAP.height] = b.height;
    const n = columnLine(c.views[0], c.views[si], i0, i1, map, line);
    const path = new Path2D();
    let up = true; // the next point starts a stroke
    for (let k = 0; k < n; k += 2) {
      const x = line[k];
      if (x !== x) up = true; // a gap
      else if (up) { path.moveTo(x, line[k + 1]); up = false; }
      else path.lineTo(x, line[k + 1]);
    }
    const r = c.paths[si];
    r.stroke = path;
    return r;
  };
}

/// The chart's data for uPlot (at a redraw): each series' window, a view of its Float64Array
/// (made again only when the count changed: once the window is full, never); while its window
/// holds a gap a plain array with null for the gaps, made at this redraw (a window of gaps only,
/// e.g. the angle of a DOF without a coordinate: one array of nulls, kept).
function chartData(c) {
  const n = c.rows.length, count = c.count, data = c.data, views = c.views, first = c.pushed - count;
  if (c.nulls.length !== count) c.nulls = new Array(count).fill(null);
  for (let k = 0; k < n; ++k) {
    if (!views[k] || views[k].length !== count) views[k] = c.rows[k].subarray(0, count);
    if (!(c.gapAt[k] > first)) data[k] = views[k];
    else if (!(c.finiteAt[k] > first)) data[k] = c.nulls;
    else data[k] = Array.from(views[k], (v) => (Number.isFinite(v) ? v : null));
  }
  c.dirty = false;
  return data;
}
