// Motion-capture mode: a BVH clip (file input) run once through the module's Mocap binding
// in the physics worker (physics_host.js; retarget onto one human with the selected human's
// parameters, smoothing, ground reactions
// under the feet, inverse dynamics), then played back on one human at the clip's frame rate,
// looping: the floor the feet stand on, each foot's ground reaction as an arrow from its
// centre of pressure, and plots over the whole clip with a playhead of the chosen DOF's
// torque per kg of body mass and of the feet's vertical forces (with what is left at the
// pelvis). The simulator is paused, untouched, while this mode is on; leaving it shows the
// simulation again.
import * as THREE from 'three';
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { floorMesh, makeForceArrow, setForceArrow } from './contact.js';

const REDRAW_MS = 100; // playhead redraw interval
const ARROW_M_PER_BW = 0.8; // foot force arrows: metres per body weight
const FOOT_COLORS = [0xffa94d, 0x63e6be]; // right, left

/// A chart of the whole clip with a vertical playhead at `getTime()`.
function clipChart(el, title, series, getTime) {
  const playhead = {
    hooks: {
      draw: [(u) => {
        const t = getTime();
        if (!Number.isFinite(t)) return;
        const x = u.valToPos(t, 'x', true);
        const ctx = u.ctx;
        ctx.save();
        ctx.strokeStyle = '#ffffffaa';
        ctx.lineWidth = 1;
        ctx.beginPath();
        ctx.moveTo(x, u.bbox.top);
        ctx.lineTo(x, u.bbox.top + u.bbox.height);
        ctx.stroke();
        ctx.restore();
      }],
    },
  };
  const opts = {
    title,
    width: el.clientWidth || 360,
    height: 110,
    legend: { show: true, live: false },
    cursor: { show: false },
    scales: { x: { time: false } },
    axes: [
      { stroke: '#aab', grid: { stroke: '#2a3038' }, size: 28 },
      { stroke: '#aab', grid: { stroke: '#2a3038' }, size: 52, space: 18 },
    ],
    series: [{ label: 't [s]' }, ...series.map((x) => ({ points: { show: false }, ...x }))],
    plugins: [playhead],
  };
  const data = [[], ...series.map(() => [])];
  return { plot: new uPlot(opts, data, el), data };
}

export class MocapMode {
  /// app: the App of main.js; container: the #plots element (shared with the simulator's plots).
  constructor(app, container) {
    this.app = app;
    this.container = container;
    this.clip = null; // {name, N, dt, nq, nv, nb, layout, data (a copy), dofNames, ...}
    this.active = false;
    this.playing = false;
    this.t = 0; // playback time [s] from the first used frame
    this.frame = 0;
    this.lastDraw = 0;
    // DOF names without the scene's h<k>/ prefix (every human has the same DOFs)
    const names = app.bridge.model.dofNames;
    const r = app.bridge.humanRange(0);
    this.dofChoices = names.slice(r.firstDof, r.firstDof + r.dofCount).map((n) => n.replace(/^h\d+\//, ''));
    this.settings = { active: false, dof: this.dofChoices.includes('r_knee_flexion') ? 'r_knee_flexion' : this.dofChoices[6] };

    this.input = document.createElement('input');
    this.input.type = 'file';
    this.input.id = 'bvh-file';
    this.input.accept = '.bvh,text/plain';
    this.input.hidden = true;
    document.body.appendChild(this.input);
    this.input.addEventListener('change', () => {
      const file = this.input.files && this.input.files[0];
      if (!file) return;
      file.text().then((text) => this.load(text, file.name)).catch((e) => app.fail(e));
      this.input.value = ''; // the same file can be loaded again
    });

    this.box = document.createElement('div');
    this.box.id = 'mocap-plots';
    this.box.hidden = true;
    container.appendChild(this.box);
    this.charts = null;

    // The floor and the foot force arrows, in the viewer's z-up core frame, shown in this mode only.
    this.overlay = new THREE.Group();
    this.overlay.visible = false;
    this.floor = floorMesh();
    this.overlay.add(this.floor);
    this.arrows = FOOT_COLORS.map((c) => {
      const a = makeForceArrow(c);
      this.overlay.add(a);
      return a;
    });
    this.arrowScale = { mPerN: 0, minForce: 0 }; // of the clip's human (setForceArrow)
    app.viewer.core.add(this.overlay);
  }

  chooseFile() {
    this.input.click();
  }

  /// Run the pipeline (in the worker) on BVH text for the selected human; enters mocap
  /// mode and plays. Resolves true, or false after showing the error.
  load(text, name = 'BVH') {
    const human = this.app.bridge.human(this.app.settings.selectedHuman);
    return this.app.bridge.mocap(text, human, name).then((clip) => {
      clip.model = {
        nbodies: clip.nb,
        visuals: clip.visuals,
        humans: 1,
        bodyHuman: new Array(clip.nb).fill(0),
      };
      this.clip = clip;
      this.arrowScale.mPerN = ARROW_M_PER_BW / clip.weight;
      this.arrowScale.minForce = 1e-3 * clip.weight;
      this.t = 0;
      this.frame = 0;
      this.enter();
      this.fillPlots();
      this.playing = true;
      this.app.controls.refresh();
      return true;
    }, (e) => {
      this.app.fail(e);
      return false;
    });
  }

  enter() {
    if (!this.clip) {
      this.app.fail(new Error('motion capture: load a BVH file first'));
      this.settings.active = false;
      return false;
    }
    if (!this.active) {
      if (this.app.playing) this.app.setPlaying(false); // the simulation waits
      this.app.drag = null;
      this.active = true;
      this.app.viewer.setModel(this.clip.model);
      this.app.viewer.setHighlights(-1, new Set());
      this.app.viewer.frameAll(this.clip.data, this.posesOffset(this.frame), this.clip.nb);
    }
    this.floor.position.set(0, 0, this.clip.floor);
    this.overlay.visible = true;
    this.updateArrows();
    this.settings.active = true;
    this.ensureCharts();
    this.box.hidden = false;
    this.app.plots.setVisible(false);
    this.app.controls.refresh();
    return true;
  }

  /// Back to the simulator (its state is as it was).
  exit() {
    if (!this.active) return;
    this.active = false;
    this.playing = false;
    this.settings.active = false;
    this.box.hidden = true;
    this.overlay.visible = false;
    this.app.plots.setVisible(true);
    this.app.viewer.setModel(this.app.bridge.model);
    this.app.updateHighlights();
    const f = this.app.frame;
    if (this.app.hasFrame) {
      this.app.viewer.update(f.view, f.at.poses);
      this.app.viewer.frameAll(f.view, f.at.poses, this.app.bridge.model.nbodies);
    }
    this.app.controls.refresh();
  }

  togglePlay() {
    if (!this.active) return;
    this.playing = !this.playing;
    this.app.controls.refresh();
  }

  restart() {
    this.t = 0;
    this.frame = 0;
  }

  /// Offset in the clip's data of row k's poses (7 per body).
  posesOffset(k) {
    return this.clip.layout.poses + k * this.clip.layout.posesStride;
  }

  dofIndex() {
    return this.clip ? this.clip.dofNames.indexOf(this.settings.dof) : -1;
  }

  setDof(name) {
    this.settings.dof = name;
    if (this.clip) this.fillPlots();
  }

  /// Advance playback by `wall` seconds (looping); returns the offset of the poses to show
  /// in the clip's data.
  advance(wall) {
    const c = this.clip;
    if (this.playing) {
      const T = c.N * c.dt;
      this.t = (this.t + wall) % T;
      this.frame = Math.min(c.N - 1, Math.floor(this.t / c.dt));
    }
    this.updateArrows();
    const now = performance.now();
    if (this.charts && now - this.lastDraw > REDRAW_MS) {
      this.lastDraw = now;
      this.charts.torque.plot.redraw(false, false);
      this.charts.feet.plot.redraw(false, false);
    }
    return this.posesOffset(this.frame);
  }

  /// Foot f's ground reaction at row k: {contact, force [3], cop [3]} (views into the clip).
  foot(k, f) {
    const c = this.clip, L = c.layout, d = c.data;
    return {
      contact: d[L.footContact + 2 * k + f] > 0.5,
      force: d.subarray(L.footForce + 6 * k + 3 * f, L.footForce + 6 * k + 3 * f + 3),
      cop: d.subarray(L.footCop + 6 * k + 3 * f, L.footCop + 6 * k + 3 * f + 3),
    };
  }

  /// The arrows of the current frame: from each loaded foot's centre of pressure along its
  /// force, ARROW_M_PER_BW metres per body weight.
  updateArrows() {
    const c = this.clip;
    if (!c) return;
    const L = c.layout, d = c.data, k = this.frame;
    for (let f = 0; f < 2; ++f) {
      const a = this.arrows[f];
      const ok = d[L.footContact + 2 * k + f] > 0.5 &&
        setForceArrow(a, d, L.footCop + 6 * k + 3 * f, d, L.footForce + 6 * k + 3 * f, this.arrowScale);
      if (!ok) a.visible = false;
    }
  }

  ensureCharts() {
    if (this.charts) return;
    const mk = () => {
      const d = document.createElement('div');
      d.className = 'plot';
      this.box.appendChild(d);
      return d;
    };
    const now = () => (this.clip ? (this.clip.firstFrame + this.frame) * this.clip.dt : NaN);
    this.charts = {
      torque: clipChart(mk(), 'torque', [{ label: 'torque [N m/kg]', stroke: '#e599f7', width: 1.5 }], now),
      feet: clipChart(mk(), 'vertical ground reaction / body weight', [
        { label: 'r foot', stroke: '#ffa94d', width: 1.5 },
        { label: 'l foot', stroke: '#63e6be', width: 1.5 },
        { label: '|residual| at pelvis', stroke: '#ff6b6b' },
      ], now),
    };
  }

  /// Whole-clip series: time of each used frame (file frame × frame time).
  fillPlots() {
    this.ensureCharts();
    const c = this.clip, L = c.layout;
    const d = this.dofIndex();
    const t = [], tau = [], fr = [], fl = [], res = [];
    for (let k = 0; k < c.N; ++k) {
      t.push((c.firstFrame + k) * c.dt);
      tau.push(d >= 0 ? c.data[L.tau + k * L.tauStride + d] / c.mass : null);
      fr.push(c.data[L.footForce + 6 * k + 2] / c.weight);
      fl.push(c.data[L.footForce + 6 * k + 5] / c.weight);
      const o = L.rootForce + 3 * k;
      res.push(Math.hypot(c.data[o], c.data[o + 1], c.data[o + 2]) / c.weight);
    }
    const T = this.charts.torque, F = this.charts.feet;
    T.data = [t, tau];
    F.data = [t, fr, fl, res];
    T.plot.setData(T.data);
    F.plot.setData(F.data);
    const title = T.plot.root.querySelector('.u-title');
    if (title) title.textContent = `torque: ${this.settings.dof} [N m/kg]`;
  }

  /// Mean over the interior rows (centred smoothing windows) of a per-row value.
  interiorMean(f) {
    const c = this.clip;
    if (!c) return NaN;
    let s = 0, n = 0;
    for (let k = c.interior[0]; k < c.interior[1]; ++k, ++n) s += f(k);
    return n ? s / n : NaN;
  }

  /// Mean vertical external force / body weight (the whole body; ~1 on a walk).
  meanVerticalForce() {
    return this.interiorMean((k) => this.clip.data[this.clip.layout.externalForce + 3 * k + 2]) / this.clip.weight;
  }

  /// RMS of the residual force left at the pelvis / body weight.
  residualRms() {
    const c = this.clip;
    return Math.sqrt(this.interiorMean((k) => {
      const o = c.layout.rootForce + 3 * k;
      return c.data[o] ** 2 + c.data[o + 1] ** 2 + c.data[o + 2] ** 2;
    })) / c.weight;
  }

  hud() {
    const c = this.clip;
    const feet = [0, 1].map((f) => {
      const g = this.foot(this.frame, f);
      return `${f ? 'l' : 'r'} ${g.contact ? (g.force[2] / c.weight).toFixed(2) + ' W' : 'off'}`;
    }).join(', ');
    return `mocap ${c.name}: frame ${c.firstFrame + this.frame + 1}/${c.fileFrames} (${c.N} used)   ` +
      `t = ${((c.firstFrame + this.frame) * c.dt).toFixed(3)} s   ${(1 / c.dt).toFixed(0)} Hz   ${this.playing ? 'playing' : 'paused'}\n` +
      `unit ${c.unit}${c.unitInferred ? ' (inferred)' : ''}, scale ${c.scale.toFixed(3)}; body weight ${c.weight.toFixed(0)} N; ` +
      `feet: ${feet} (arrows ${ARROW_M_PER_BW} m per body weight); residual at the pelvis RMS ` +
      `${this.residualRms().toFixed(3)} W (interior frames)`;
  }

  /// State for the test hook.
  state() {
    const finite = (a) => (a ? a.filter((x) => x !== null && Number.isFinite(x)).length : 0);
    return {
      loaded: !!this.clip,
      active: this.active,
      playing: this.playing,
      frame: this.frame,
      frames: this.clip ? this.clip.N : 0,
      fileFrames: this.clip ? this.clip.fileFrames : 0,
      dof: this.settings.dof,
      torquePoints: this.charts ? finite(this.charts.torque.plot.data[1]) : 0,
      footPoints: this.charts ? finite(this.charts.feet.plot.data[1]) : 0,
      residualPoints: this.charts ? finite(this.charts.feet.plot.data[3]) : 0,
      meanFz: this.clip ? this.meanVerticalForce() : NaN,
      residualRms: this.clip ? this.residualRms() : NaN,
      arrows: this.arrows.filter((a) => a.visible).length,
      overlay: this.overlay.visible,
      floor: this.clip ? this.clip.floor : NaN,
    };
  }
}
