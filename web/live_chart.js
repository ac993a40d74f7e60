// The simulator's live charts (plots.js): a small canvas 2D chart that redraws without allocating.
// What it draws is what the uPlot charts drew before it (same sizes, colours, scales, ticks and
// number format): a title and a legend (DOM, made once; changed only by setTitle/setLabel), and on
// the canvas the grid, the axes' tick marks and tick labels (x at the bottom, y on the left, an
// optional second y scale on the right) and each series' line at pixel-column resolution
// (decimate.js), a non-finite sample being a gap.
//
// A redraw allocates nothing once V8's optimising tiers run it (tests/web/browser/alloc.test.mjs):
//  - the y ranges come from one pass over the series windows (Float64Arrays the caller keeps);
//  - the ticks are computed into preallocated Float64Arrays (no arrays of splits or labels);
//  - a tick label is a string formatted once per value and kept in a small cache per axis (the x
//    ticks move with time: a new value formats one new string, the least recently used entry
//    goes): a redraw whose tick values were all seen before makes no string;
//  - each line goes from decimate.js's points straight into ctx.moveTo/lineTo (no Path2D);
//  - every double that crosses a call V8 may not inline (the canvas setters, a helper) is either
//    a whole number (a pixel: V8 passes it as a small integer, not a boxed double) or read from a
//    plain array that holds it boxed once (`style`: the line widths and their half-pixel offsets),
//    and helpers take indices into typed arrays rather than doubles.
// The canvas is sized on construction and again on resize() (ResizeObserver, device pixel ratio).
import { MAP, columnLine } from './decimate.js';

/// uPlot's default axis font and the layout its options gave these charts [CSS px]: the x axis 28
/// high at the bottom, the y axis 60 wide on the left (a right axis 52), the plot area's top and
/// right padding (uPlot's automatic padding where no axis is), tick marks 10 long and the labels
/// 5 beyond them, the least spacing of ticks (x 50, y 18).
const FONT_PX = 12;
const FONT = 'system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, "Noto Sans", sans-serif';
export const LAYOUT = Object.freeze({
  height: 92, xAxis: 28, yAxis: 60, rightAxis: 52, padTop: 17, padRight: 25, tick: 10, gap: 5, xSpace: 50, ySpace: 18,
});
const AXIS_TEXT = '#aab';
const GRID = '#2a3038';
const GRID_WIDTH = 2; // (uPlot's default, as its grid and tick marks were drawn here)

/// Tick increments: 1, 2, 2.5, 5 times a power of ten from 1e-16 to 5e15 (uPlot's numeric
/// increments over the range a chart here can need) and the decimals each one's multiples take.
export const INCRS = new Float64Array(4 * 32);
const DECS = new Int32Array(INCRS.length);
for (let e = -16, k = 0; e < 16; ++e)
  for (const m of [1, 2, 2.5, 5]) {
    INCRS[k] = Number(`${m}e${e}`); // (the decimal's nearest double, as uPlot's)
    DECS[k++] = Math.max(0, -e) + (m === 2.5 && e < 1 ? 1 : 0);
  }
const POW10 = Float64Array.from({ length: 40 }, (_, k) => 10 ** k);
const MAX_TICKS = 64;
export const LABELS_PER_AXIS = 16; // label cache entries per axis (an axis shows at most 7 here)


/// The range a y scale takes for data in [lo, hi] = [out[at], out[at + 1]] (in place): centred, 10 %
/// wider, at least +-1 so that round-off noise in a conserved quantity is not blown up to full
/// height; [-1, 1] without data (lo > hi). (plots.js's padRange for uPlot, before.)
export function padRange(out, at) {
  const lo = out[at], hi = out[at + 1];
  if (!(hi - lo >= 0)) { out[at] = -1; out[at + 1] = 1; return; }
  const mid = (lo + hi) / 2, h = ((hi - lo) / 2) * 1.1, half = h > 1 ? h : 1;
  out[at] = mid - half;
  out[at + 1] = mid + half;
}

/// Rounds half away from zero to `dec` decimals (uPlot's roundDec), ticks[i] in place.
function roundDecAt(ticks, i, dec) {
  const v = ticks[i];
  if (v % 1 === 0) return;
  const p = POW10[dec];
  ticks[i] = Math.round(v * p * (1 + Number.EPSILON)) / p;
}

/// Tick label strings, formatted once per value: `size` entries, the least recently used one
/// replaced by a new value. format: (value) => string (the charts: Intl.NumberFormat's, as
/// uPlot's axes). A label depends only on the value (not on the step), so the value is the key.
export class LabelCache {
  constructor(format, size = LABELS_PER_AXIS) {
    this.format = format;
    this.keys = new Float64Array(size).fill(NaN); // (NaN equals nothing: an empty entry)
    this.used = new Float64Array(size); // when each entry was last used (a lookup counter)
    this.strings = new Array(size).fill('');
    this.clock = 0;
    this.formatted = 0; // strings made (for the tests)
  }

  /// The label of ticks[i] (an index, not the value: a double argument would be boxed).
  label(ticks, i) {
    const v = ticks[i], keys = this.keys, used = this.used, t = ++this.clock;
    let oldest = 0;
    for (let k = 0; k < keys.length; ++k) {
      if (keys[k] === v) { used[k] = t; return this.strings[k]; }
      if (used[k] < used[oldest]) oldest = k;
    }
    keys[oldest] = v;
    used[oldest] = t;
    ++this.formatted;
    return (this.strings[oldest] = this.format(v));
  }
}

/// Intl.NumberFormat of the page's language (uPlot's fmtNum: grouping, at most 3 decimals).
let numberFormat = null;
export function formatNumber(v) {
  numberFormat ||= new Intl.NumberFormat(typeof navigator !== 'undefined' ? navigator.language : 'en-US');
  return numberFormat.format(v);
}

/// An axis: `io` holds its scale's range [lo, hi], `dim` (the plot's width or height, CSS px),
/// `space` (the least spacing of its ticks, CSS px) and, out, the ticks' increment; `ticks` the
/// tick values, `n` of them; `labels` their strings.
export const IO = Object.freeze({ lo: 0, hi: 1, dim: 2, space: 3, incr: 4, length: 5 });
function makeAxis(space) {
  const io = new Float64Array(IO.length);
  io[IO.space] = space;
  return { io, ticks: new Float64Array(MAX_TICKS), n: 0, labels: new LabelCache(formatNumber) };
}

/// The axis's ticks: the smallest increment of INCRS that keeps them `space` apart over `dim`
/// (uPlot's findIncr), its multiples inside [lo, hi] (uPlot's numAxisSplits, -0 as 0). Sets
/// axis.n (0: no range, or no increment fits).
function axisTicks(axis) {
  const io = axis.io, ticks = axis.ticks, lo = io[IO.lo], hi = io[IO.hi], dim = io[IO.dim], space = io[IO.space];
  const delta = hi - lo;
  axis.n = 0;
  io[IO.incr] = 0;
  if (!(delta > 0) || !(dim > 0)) return;
  const want = (space / dim) * delta;
  let k = 0;
  while (k < INCRS.length && INCRS[k] < want) ++k; // (the first increment that can keep the spacing)
  for (; k < INCRS.length; ++k) if ((dim * INCRS[k]) / delta >= space) break;
  if (k === INCRS.length) return;
  const incr = INCRS[k], dec = DECS[k];
  io[IO.incr] = incr;
  // the first multiple of incr at or above lo (a quotient within 1e-9 of a whole number is one:
  // 0.30000000000000004 / 0.1 is 3, as uPlot's fixFloat makes it)
  let q = lo / incr;
  const r = Math.round(q);
  if (Math.abs(q - r) <= 1e-9 * (Math.abs(q) > 1 ? Math.abs(q) : 1)) q = r;
  ticks[0] = Math.ceil(q) * incr;
  roundDecAt(ticks, 0, dec);
  let n = 0;
  while (ticks[n] <= hi) {
    if (ticks[n] === 0) ticks[n] = 0; // (-0)
    if (++n === MAX_TICKS) break;
    ticks[n] = ticks[n - 1] + incr;
    roundDecAt(ticks, n, dec);
  }
  axis.n = n;
}

/// The ticks over [lo, hi] shown over `dim` CSS px at least `space` px apart: {ticks, incr}
/// (for the tests; a chart keeps its own in typed arrays).
export function niceTicks(lo, hi, dim, space) {
  const axis = makeAxis(space);
  axis.io[IO.lo] = lo;
  axis.io[IO.hi] = hi;
  axis.io[IO.dim] = dim;
  axisTicks(axis);
  return { ticks: Array.from(axis.ticks.subarray(0, axis.n)), incr: axis.io[IO.incr] };
}

/// A live chart. opts: {title, series: [{label, stroke, width = 1, right = false}], rightStroke}
/// (right: on the second y scale, its axis on the right, its labels in rightStroke). el: the
/// element it is made in (null: no DOM; attach() a 2D context, as the Node tests do).
export class LiveChart {
  constructor(el, opts) {
    const series = opts.series;
    this.nseries = series.length;
    this.right = series.some((s) => s.right);
    this.rightStroke = opts.rightStroke ?? AXIS_TEXT;
    this.scaleOf = Int32Array.from(series, (s) => (s.right ? 1 : 0));
    // per series its stroke, width and pixel-grid offset (width % 2 / 2, uPlot's): a plain array
    // of strings and numbers, so that its numbers stay boxed once and go to the canvas as they are
    this.style = [];
    for (const s of series) this.style.push(s.stroke, s.width ?? 1, ((s.width ?? 1) % 2) / 2);
    this.axes = [makeAxis(LAYOUT.xSpace), makeAxis(LAYOUT.ySpace), makeAxis(LAYOUT.ySpace)]; // x, y, right y
    this.map = new Float64Array(MAP.length); // decimate.js's mapping
    this.line = new Float64Array(0); // decimate.js's points (grown to 2 per sample)
    this.bbox = new Int32Array(4); // the plot area [device px]: left, top, width, height
    this.ctx = null;
    this.last = { xs: null, ys: null, count: 0 }; // what was drawn last (drawn again on resize)
    this.titleEl = null;
    this.labelEls = [];
    if (el) this.makeDom(el, opts);
  }

  makeDom(el, opts) {
    const doc = el.ownerDocument;
    this.root = el;
    el.classList.add('live-chart');
    this.titleEl = doc.createElement('div');
    this.titleEl.className = 'live-title';
    this.titleEl.textContent = opts.title;
    this.canvas = doc.createElement('canvas');
    const legend = doc.createElement('div');
    legend.className = 'live-legend';
    for (const s of opts.series) {
      const item = doc.createElement('span'), marker = doc.createElement('span'), label = doc.createElement('span');
      item.className = 'live-series';
      marker.className = 'live-marker';
      marker.style.borderColor = s.stroke;
      label.className = 'live-label';
      label.textContent = s.label;
      item.append(marker, label);
      legend.appendChild(item);
      this.labelEls.push(label);
    }
    el.append(this.titleEl, this.canvas, legend);
    this.resize();
    // sized again for a new width or device pixel ratio (not per frame)
    new ResizeObserver(() => this.resize()).observe(el);
  }

  /// Size the canvas to its element's width and the device pixel ratio; redraw.
  resize() {
    const dpr = window.devicePixelRatio || 1, w = this.root.clientWidth || 360; // (0 while hidden)
    if (w === this.cssWidth && dpr === this.dpr) return;
    // (the ratio changes with the page's zoom or another screen: one listener per ratio)
    if (dpr !== this.dpr)
      matchMedia(`(resolution: ${dpr}dppx)`).addEventListener('change', () => this.resize(), { once: true });
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${LAYOUT.height}px`;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(LAYOUT.height * dpr);
    this.attach(this.canvas.getContext('2d'), w, dpr);
    if (this.last.count) this.draw(this.last.xs, this.last.ys, this.last.count);
  }

  /// Draw on `ctx`: a canvas of `cssWidth` x LAYOUT.height CSS px at `dpr` device px per CSS px.
  attach(ctx, cssWidth, dpr) {
    this.ctx = ctx;
    this.cssWidth = cssWidth;
    this.dpr = dpr;
    this.width = Math.round(cssWidth * dpr);
    this.height = Math.round(LAYOUT.height * dpr);
    const L = LAYOUT, ch = L.height - L.padTop - L.xAxis;
    const cw = cssWidth - L.yAxis - (this.right ? L.rightAxis : L.padRight);
    this.axes[0].io[IO.dim] = cw;
    this.axes[1].io[IO.dim] = this.axes[2].io[IO.dim] = ch;
    const b = this.bbox;
    b[0] = Math.round(L.yAxis * dpr);
    b[1] = Math.round(L.padTop * dpr);
    b[2] = Math.round(cw * dpr);
    b[3] = Math.round(ch * dpr);
    // (whole numbers: V8 hands them to the canvas unboxed)
    this.tickPx = Math.round(L.tick * dpr);
    this.labelPx = Math.round((L.tick + L.gap) * dpr);
    this.gridWidth = Math.round(GRID_WIDTH * dpr);
    this.font = `${Math.round(FONT_PX * dpr)}px ${FONT}`;
  }

  setTitle(text) {
    if (this.titleEl) this.titleEl.textContent = text;
  }

  /// The legend's label of series k.
  setLabel(k, text) {
    if (this.labelEls[k]) this.labelEls[k].textContent = text;
  }

  /// Draw samples [0, count) of xs (ascending) and of each series' ys[k] (Float64Arrays; a
  /// non-finite value is a gap). Allocates nothing in optimised code (see the file's header).
  draw(xs, ys, count) {
    const last = this.last, ctx = this.ctx, axes = this.axes, b = this.bbox;
    last.xs = xs;
    last.ys = ys;
    last.count = count;
    if (!ctx) return;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, this.width, this.height);
    if (count === 0) return; // (no data: no axes, as uPlot drew it)
    // the x scale: the samples' first and last time; each y scale: its series' finite samples'
    // min and max (one pass over the windows), padded
    axes[0].io[IO.lo] = xs[0];
    axes[0].io[IO.hi] = xs[count - 1];
    for (let a = 1; a < (this.right ? 3 : 2); ++a) {
      let lo = Infinity, hi = -Infinity;
      for (let k = 0; k < this.nseries; ++k) {
        if (this.scaleOf[k] !== a - 1) continue;
        const y = ys[k];
        for (let i = 0; i < count; ++i) {
          const v = y[i];
          if (v - v !== 0) continue; // (a gap: NaN or ±Infinity)
          if (v < lo) lo = v;
          if (v > hi) hi = v;
        }
      }
      const io = axes[a].io;
      io[IO.lo] = lo;
      io[IO.hi] = hi;
      padRange(io, IO.lo);
    }
    for (let a = 0; a < (this.right ? 3 : 2); ++a) axisTicks(axes[a]);
    // the grid and tick marks (under the lines, as uPlot's), then the tick labels
    ctx.lineWidth = this.gridWidth;
    ctx.strokeStyle = GRID;
    ctx.beginPath();
    this.axisLines(0);
    this.axisLines(1);
    if (this.right) this.axisLines(2);
    ctx.stroke();
    ctx.fillStyle = AXIS_TEXT;
    ctx.font = this.font;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    this.axisLabels(0);
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    this.axisLabels(1);
    if (this.right) {
      ctx.textAlign = 'left';
      ctx.fillStyle = this.rightStroke;
      this.axisLabels(2);
    }
    // the lines, each at pixel-column resolution (decimate.js)
    if (this.line.length < 2 * count) this.line = new Float64Array(2 * xs.length); // (once per window size)
    const map = this.map, line = this.line, style = this.style, x0 = axes[0].io;
    map[MAP.xMin] = x0[IO.lo];
    map[MAP.xMax] = x0[IO.hi];
    map[MAP.left] = b[0];
    map[MAP.width] = b[2];
    map[MAP.top] = b[1];
    map[MAP.height] = b[3];
    for (let k = 0; k < this.nseries; ++k) {
      const y0 = axes[1 + this.scaleOf[k]].io;
      map[MAP.yMin] = y0[IO.lo];
      map[MAP.yMax] = y0[IO.hi];
      const n = columnLine(xs, ys[k], 0, count - 1, map, line);
      ctx.strokeStyle = style[3 * k];
      ctx.lineWidth = style[3 * k + 1];
      ctx.setTransform(1, 0, 0, 1, style[3 * k + 2], style[3 * k + 2]); // (uPlot's pixel alignment)
      ctx.beginPath();
      let up = true; // the next point starts a stroke
      for (let j = 0; j < n; j += 2) {
        const x = line[j];
        if (x !== x) up = true; // a gap
        else if (up) { ctx.moveTo(x, line[j + 1]); up = false; }
        else ctx.lineTo(x, line[j + 1]);
      }
      ctx.stroke();
    }
    ctx.setTransform(1, 0, 0, 1, 0, 0);
  }

  /// The pixel of tick i of axis a (a whole device pixel, as uPlot's pxRound).
  tickPixel(a, i) {
    const b = this.bbox, axis = this.axes[a], io = axis.io, t = (axis.ticks[i] - io[IO.lo]) / (io[IO.hi] - io[IO.lo]);
    return a === 0 ? Math.round(b[0] + b[2] * t) : Math.round(b[1] + b[3] * (1 - t));
  }

  /// Axis a's grid lines (x and the left y) or tick marks only (the right y), into the path.
  axisLines(a) {
    const ctx = this.ctx, b = this.bbox, n = this.axes[a].n, t = this.tickPx, bottom = b[1] + b[3], right = b[0] + b[2];
    for (let i = 0; i < n; ++i) {
      const p = this.tickPixel(a, i);
      if (a === 0) {
        ctx.moveTo(p, b[1]);
        ctx.lineTo(p, bottom + t);
      } else if (a === 1) {
        ctx.moveTo(b[0] - t, p);
        ctx.lineTo(right, p);
      } else {
        ctx.moveTo(right, p);
        ctx.lineTo(right + t, p);
      }
    }
  }

  /// Axis a's tick labels (the caller set the alignment).
  axisLabels(a) {
    const ctx = this.ctx, b = this.bbox, axis = this.axes[a], d = this.labelPx;
    for (let i = 0; i < axis.n; ++i) {
      const p = this.tickPixel(a, i), text = axis.labels.label(axis.ticks, i);
      if (a === 0) ctx.fillText(text, p, b[1] + b[3] + d);
      else if (a === 1) ctx.fillText(text, b[0] - d, p);
      else ctx.fillText(text, b[0] + b[2] + d, p);
    }
  }
}
