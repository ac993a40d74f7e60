// A chart line at the resolution it is drawn: at most a few points per pixel column, whatever the
// number of samples (the live charts' lines, live_chart.js; no DOM, so tests/web/node/decimate.test.mjs
// runs it in Node).
//
// Samples are mapped to canvas pixels as uPlot maps them (linear scales, the same arithmetic,
// Math.round as its pxAlign: 1) and, per pixel column, reduced to the line's way through the column: the first
// sample's pixel row (where the line from the previous column arrives), the column's lowest and
// highest rows, the last sample's row (where the line leaves). That is the same set of pixels the
// full polyline covers, so a spike of one sample survives; min and max per column are exact.
// Points that add nothing are left out: one equal to the point before it, and the middle one of
// three on a horizontal line (a flat stretch is one segment, not a point per column).
// A non-finite sample is a gap: the line stops before it and starts again after it.

/// Indices into columnLine's `map` (a Float64Array of MAP.length): the x and y scales' ranges
/// and the plot area in canvas pixels (uPlot's u.scales[key].min/max and u.bbox).
export const MAP = Object.freeze({ xMin: 0, xMax: 1, left: 2, width: 3, yMin: 4, yMax: 5, top: 6, height: 7, length: 8 });

/// The line of samples (xs[i], ys[i]), i in [i0, i1] (xs ascending), in canvas pixels, into
/// `out` as (x, y) pairs, a (NaN, NaN) pair where the line breaks at a gap. Returns the number of
/// entries written (twice the points and breaks): at most 2 (i1 - i0 + 1), and at most 8 per
/// pixel column plus 2 per gap. xs, ys: Float64Arrays, ys non-finite at gaps (not null: with
/// a comparison against null here V8 boxed each sample, 5 kB per redraw frame at 600 samples).
/// Allocates nothing (measured on the page: tests/web/perf.mjs, "charts").
export function columnLine(xs, ys, i0, i1, map, out) {
  const xMin = map[MAP.xMin], left = map[MAP.left], width = map[MAP.width];
  const yMin = map[MAP.yMin], top = map[MAP.top], height = map[MAP.height];
  // (a zero range: everything in the first column / the bottom row)
  const dx = map[MAP.xMax] - xMin > 0 ? map[MAP.xMax] - xMin : Infinity, dy = map[MAP.yMax] - yMin > 0 ? map[MAP.yMax] - yMin : Infinity;
  let n = 0; // entries written
  let open = false, col = 0, first = 0, lo = 0, hi = 0, last = 0; // the column being reduced
  for (let i = i0; i <= i1; ++i) {
    const y = ys[i];
    if (y - y !== 0) { // a gap (y - y: NaN for ±Infinity and NaN)
      if (open) n = column(out, n, col, first, lo, hi, last);
      open = false;
      if (n > 0 && out[n - 2] === out[n - 2]) { out[n++] = NaN; out[n++] = NaN; } // (once, after a point)
      continue;
    }
    // (uPlot's valToPos, operation for operation: the same rounding at a half pixel)
    const cx = Math.round(left + width * ((xs[i] - xMin) / dx));
    const py = Math.round(top + height * (1 - (y - yMin) / dy));
    if (open && cx === col) {
      if (py < lo) lo = py;
      else if (py > hi) hi = py;
      last = py;
    } else {
      if (open) n = column(out, n, col, first, lo, hi, last);
      open = true;
      col = cx;
      first = lo = hi = last = py;
    }
  }
  if (open) n = column(out, n, col, first, lo, hi, last);
  if (n > 0 && out[n - 2] !== out[n - 2]) n -= 2; // no break at the end
  return n;
}

/// One column's points: in at `first`, over [lo, hi], out at `last`.
function column(out, n, x, first, lo, hi, last) {
  n = point(out, n, x, first);
  if (last === lo) {
    n = point(out, n, x, hi);
    return point(out, n, x, lo);
  }
  n = point(out, n, x, lo);
  n = point(out, n, x, hi);
  return point(out, n, x, last);
}

function point(out, n, x, y) {
  if (n >= 2 && out[n - 1] === y) {
    if (out[n - 2] === x) return n; // the same point
    if (n >= 4 && out[n - 3] === y) { // a third point on a horizontal line: extend it
      out[n - 2] = x;
      return n;
    }
  }
  out[n] = x;
  out[n + 1] = y;
  return n + 2;
}
