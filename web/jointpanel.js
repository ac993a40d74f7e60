// The joint panel: pick a joint (from the list, or by clicking its segment in the viewer),
// then per DOF a control mode and a slider for the mode's target. In angle mode the slider
// spans the joint's range-of-motion limits. Moving the slider of a free or locked DOF
// switches it to angle mode (torque mode for DOFs without an angle: the free root).
//
// Modes and targets come from the page's mirror of the physics worker (bridge.js); a change
// shows at once and springs back if the worker refuses it.
import { MODES } from './protocol.js';

const RANGES = {
  torque: [-150, 150],
  velocity: [-8, 8],
  acceleration: [-60, 60],
};

export class JointPanel {
  /// app: { bridge, setControl(dof, mode, target) -> Promise<ok>, dofValue(dof), onSelectBody(body) }
  constructor(container, app) {
    this.app = app;
    this.el = document.createElement('div');
    this.el.id = 'joint-panel';
    this.el.innerHTML = `<h3>Joint</h3>
      <select id="joint-select" title="joint of the selected human"></select>
      <div id="dof-rows"></div>
      <div id="joint-force" title="spatial force the joint transmits from parent to child (body frame)"></div>`;
    container.appendChild(this.el);
    this.select = this.el.querySelector('#joint-select');
    this.rows = this.el.querySelector('#dof-rows');
    this.force = this.el.querySelector('#joint-force');
    this.select.addEventListener('change', () => this.app.onSelectBody(Number(this.select.value)));
    this.body = -1;
    this.human = -1;
    this.rowEls = [];
  }

  /// Fill the joint list with the joints of human h.
  setHuman(h) {
    const m = this.app.bridge.model;
    this.human = h;
    this.select.innerHTML = '';
    for (let b = 0; b < m.nbodies; ++b) {
      if (m.bodyHuman[b] !== h || !m.bodyDofs[b].length) continue;
      const o = document.createElement('option');
      o.value = String(b);
      o.textContent = m.jointNames[b];
      this.select.appendChild(o);
    }
  }

  /// Show the DOFs of the joint of body b.
  setBody(b) {
    const m = this.app.bridge.model;
    const mirror = this.app.bridge;
    if (m.bodyHuman[b] !== this.human) this.setHuman(m.bodyHuman[b]);
    this.body = b;
    this.select.value = String(b);
    this.rows.innerHTML = '';
    this.rowEls = [];
    for (const d of m.bodyDofs[b]) {
      const name = m.dofNames[d];
      const row = document.createElement('div');
      row.className = 'dof-row';
      row.dataset.dofName = name;
      const hasAngle = m.dofQIndex[d] >= 0;
      row.innerHTML = `<div class="dof-name">${name}</div>
        <select class="dof-mode" data-dof="${name}">${MODES.map(
          (k) => `<option value="${k}" ${!hasAngle && (k === 'angle' || k === 'locked') ? 'disabled' : ''}>${k}</option>`,
        ).join('')}</select>
        <input type="range" class="dof-slider" data-dof="${name}">
        <span class="dof-target"></span><span class="dof-value"></span>`;
      const mode = row.querySelector('.dof-mode');
      const slider = row.querySelector('.dof-slider');
      mode.value = mirror.controlMode(d);
      mode.addEventListener('change', () => {
        const k = mode.value;
        const target = k === 'angle' ? this.app.dofValue(d) : 0;
        this.app.setControl(d, k, target).then(() => this.syncRow(d, row)); // refused: back to the mode in force
      });
      slider.addEventListener('input', () => {
        let k = mode.value; // (the mode shown: a change still on its way counts)
        if (k === 'free' || k === 'locked') {
          k = hasAngle ? 'angle' : 'torque';
          this.configureSlider(d, slider, k);
        }
        const target = Number(slider.value);
        mode.value = k;
        row.querySelector('.dof-target').textContent = `→ ${target.toFixed(2)}`;
        this.app.setControl(d, k, target).then((ok) => { if (!ok) this.syncRow(d, row); });
      });
      this.rows.appendChild(row);
      this.rowEls.push({ d, row, value: row.querySelector('.dof-value') });
      this.syncRow(d, row);
    }
  }

  configureSlider(d, slider, mode) {
    const m = this.app.bridge.model;
    let lo, hi;
    if (mode === 'angle' || mode === 'free' || mode === 'locked') {
      lo = Number.isFinite(m.lower[d]) ? m.lower[d] : -Math.PI;
      hi = Number.isFinite(m.upper[d]) ? m.upper[d] : Math.PI;
      if (m.dofQIndex[d] < 0) [lo, hi] = RANGES.torque;
    } else {
      [lo, hi] = RANGES[mode];
    }
    slider.min = String(lo);
    slider.max = String(hi);
    slider.step = String((hi - lo) / 500);
  }

  syncRow(d, row) {
    const mirror = this.app.bridge;
    const mode = mirror.controlMode(d);
    const slider = row.querySelector('.dof-slider');
    this.configureSlider(d, slider, mode);
    const value = this.app.dofValue(d);
    slider.value = String(mode === 'free' || mode === 'locked' ? (Number.isFinite(value) ? value : 0) : mirror.controlTarget(d));
    row.classList.toggle('locked', mode === 'locked');
    row.querySelector('.dof-mode').value = mode;
    row.querySelector('.dof-target').textContent = mode === 'free' || mode === 'locked' ? '' : `→ ${mirror.controlTarget(d).toFixed(2)}`;
  }

  /// Refresh the displayed values from a frame (a Frame of bridge.js; a few times per second).
  update(frame) {
    if (this.body >= 0) {
      const v = frame.view, o = frame.at.jointForces + 6 * this.body; // (n, f) of the body's joint
      const n = Math.hypot(v[o], v[o + 1], v[o + 2]), f = Math.hypot(v[o + 3], v[o + 4], v[o + 5]);
      this.force.textContent = `joint load: |f| = ${f.toFixed(1)} N, |n| = ${n.toFixed(2)} N m`;
    }
    const qIndex = this.app.bridge.model.dofQIndex;
    for (let i = 0; i < this.rowEls.length; ++i) {
      const { d, value } = this.rowEls[i], qi = qIndex[d];
      value.textContent = qi >= 0 ? `q = ${frame.q(qi).toFixed(3)}` : `v = ${frame.v(d).toFixed(3)}`;
    }
  }

  refresh() {
    for (const { d, row } of this.rowEls) this.syncRow(d, row);
  }
}
