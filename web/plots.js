// The simulator's live charts: total/kinetic/potential energy, angular momentum about the CoM, the
// selected DOF's angle and torque, and the selected human's vertical ground reaction per foot and
// in all (divided by body weight). Samples go into fixed-size rolling windows; the charts redraw at
// a few Hz, not every frame, each drawn by web/live_chart.js from the windows themselves.
//
// Nothing is allocated per frame (push) nor per redraw (in optimised code): every series is a
// preallocated Float64Array window that shifts in place (copyWithin), the sample comes in as a
// Float64Array, a non-finite value stays in the window as a gap, and the chart reads the windows
// as they are (live_chart.js: its y range, ticks, cached labels, lines through decimate.js).
import { LiveChart } from './live_chart.js';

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

/// A chart; idx: the sample entries of its series (x first); series: LiveChart's.
function makeChart(el, title, idx, series, rightStroke) {
  const rows = Array.from({ length: series.length + 1 }, () => new Float64Array(WINDOW));
  const c = { idx, rows, ys: rows.slice(1), count: 0, dirty: false };
  c.chart = new LiveChart(el, { title, series, rightStroke });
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
    this.dof = makeChart(mk('plot'), 'selected DOF', DOF, [
      { label: 'angle [rad]', stroke: '#ffa94d' },
      { label: 'torque [N m]', stroke: '#e599f7', right: true }, // (its own scale, on the right)
    ], '#e599f7');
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
    this.dof.chart.setTitle(`selected DOF: ${name}`);
  }

  /// The ground chart's title and foot labels (the selected human's feet).
  setGroundLabels(human, feet) {
    const chart = this.ground.chart;
    chart.setTitle(`vertical ground reaction / body weight: human ${human}`);
    for (let k = 0; k < 2; ++k) chart.setLabel(k, feet[k] ?? '-');
  }

  /// The last ground-reaction sample (for the test hook): [foot 1, foot 2, all] / body weight.
  lastGround() {
    const c = this.ground, n = c.count;
    return n ? [c.rows[1][n - 1], c.rows[2][n - 1], c.rows[3][n - 1]] : [NaN, NaN, NaN];
  }

  clear() {
    for (const c of this.charts) {
      c.count = 0;
      c.chart.draw(c.rows[0], c.ys, 0);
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
      for (let k = 0; k < n; ++k) rows[k][i] = sample[idx[k]];
      c.dirty = true;
    }
    const since = now - this.lastDraw;
    if (since > REDRAW_MS / charts.length) {
      this.lastDraw = now;
      this.redraw(since > REDRAW_MS ? charts.length : 1);
    }
  }

  /// Redraw the next `n` charts in turn that have new samples (inside the frame callback:
  /// tests/web/perf.mjs counts what runs under this function as the charts').
  redraw(n) {
    for (let k = 0; k < n; ++k) {
      const c = this.charts[this.next];
      this.next = (this.next + 1) % this.charts.length;
      if (c.dirty) {
        c.dirty = false;
        c.chart.draw(c.rows[0], c.ys, c.count);
      }
    }
  }
}
