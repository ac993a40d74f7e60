// The app: init (physics worker, viewer, controls, joint panel, plots) and the render loop.
//
// Physics runs in a Web Worker (physics_host.js, docs/web.md "Physics worker"): it owns
// the Simulation, steps it in real time on a fixed dt and posts frames. The page sends the
// user's commands to it (bridge.js), keeps a mirror of its state for the controls, and at
// every display frame draws the newest frame received. A slow renderer (software GL)
// therefore no longer slows the physics down, and a busy physics worker does not delay
// the page's input handling.
import * as THREE from 'three';
import { Frame, physicsThreads, startPhysics } from './bridge.js';
import { Viewer } from './viewer.js';
import { buildControls } from './controls.js';
import { JointPanel } from './jointpanel.js';
import { Plots, SAMPLE } from './plots.js';
import { Recorder } from './csv.js';
import { MocapMode } from './mocap.js';
import { ContactView, M_PER_BODY_WEIGHT } from './contact.js';
import { poseAt } from './pose.js';
import { HEADER, MODES } from './protocol.js';

const LOCKED = MODES.indexOf('locked');
/// The worker's settings (status.settings) and the Simulation setter of each.
const SETTERS = {
  dt: 'setTimeStep',
  integrator: 'setIntegrator',
  algorithm: 'setAlgorithm',
  limits: 'setLimitsEnabled',
  tracking: 'setTrackingTimeConstant',
  solver: 'setAccelerationSolver',
};

/// The HUD's text is made again at most this often [ms] (as the charts' redraw, plots.js).
const HUD_MS = 150;

// scratch (core coordinates): nothing is allocated per frame. The frame path (tick, show and
// what they call) allocates nothing once V8 has optimised it: numbers go from the frame buffer
// into typed arrays (never as double arguments or return values of calls, which V8 boxes when it
// does not inline the call), no closures or temporaries per frame. Only the HUD (at most every
// HUD_MS) and the charts' redraw (plots.js, as often) make strings and arrays.
const bodyPosition = new THREE.Vector3();
const bodyRotation = new THREE.Quaternion();
const dragShown = { point: [0, 0, 0], force: [0, 0, 0], stretch: 0 };
const ground = new Float64Array(3); // the selected human's vertical ground force [N]: feet 1, 2, all
const plotSample = new Float64Array(SAMPLE.length);

class App {
  constructor(bridge, dom) {
    this.bridge = bridge; // the PhysicsClient: commands, mirror, frames
    this.state = bridge.state;
    this.dom = dom;
    this.playing = false; // what the page asked for (the worker confirms in its status)
    this.playRequest = 0; // id of the last play/pause request
    this.error = null;
    this.frames = 0; // animation-frame callbacks run
    this.drawn = 0; // ... of which drew (the viewer draws only what changed)
    this.frame = new Frame(); // the frame on screen
    this.hasFrame = false;
    this.tickFn = (now) => this.tick(now); // the animation-frame callback (one closure, made once)
    this.hudAt = -Infinity; // when the HUD was made last (the animation frame's time) [ms]
    this.hudText = '';
    this.reframe = true;
    this.drag = null;
    this.selectedBody = 0;
    this.followBody = 0;
    const st = this.state.settings;
    this.settings = {
      speed: this.state.speed,
      dt: st.dt,
      integrator: st.integrator,
      algorithm: st.algorithm,
      humans: this.state.model.humans,
      selectedHuman: 0,
      scenario: 'custom',
      follow: true,
      limits: st.limits,
      tracking: st.tracking,
      solver: st.solver,
    };
    this.humanParams = { ...bridge.human(0) };
    // the ground and contact settings in force (status.settings.ground / .contact), for the controls
    this.contactSettings = {
      ground: true, friction: 0.8, restitution: 0, model: '', stiffness: 1e6, dissipation: 2,
      selfCollision: false, bodyCollision: false,
    };
    this.contactModels = this.state.contactModels;
    this.populations = this.state.populations;
    this.scenarios = ['custom', ...this.state.scenarios];

    this.viewer = new Viewer(dom.viewport);
    this.contact = new ContactView(this.viewer);
    this.syncSettings(); // the ground and contact settings in force
    this.recorder = new Recorder();
    this.plots = new Plots(dom.plots);
    // The joint panel (top left) ends above the plots (bottom left), whatever their height.
    new ResizeObserver(() =>
      document.documentElement.style.setProperty('--plots-h', `${dom.plots.offsetHeight}px`)
    ).observe(dom.plots);
    this.joints = new JointPanel(dom.side, this);
    this.mocap = new MocapMode(this, dom.plots);
    this.controls = buildControls(this);
    this.installDrag();
    bridge.on('model', (options) => this.onModelChanged(options.reframe !== false));
    bridge.on('status', (msg) => this.onStatus(msg));
    bridge.on('error', (msg) => this.fail(new Error(msg)));
    this.onModelChanged(true);
    dom.error.addEventListener('click', () => this.clearError());
  }

  // ---- actions -------------------------------------------------------------------------
  /// A command's promise -> true, or false after showing its error in the banner.
  command(promise) {
    return promise.then(() => true, (e) => {
      this.fail(e);
      return false;
    });
  }

  fail(e) {
    const msg = e && e.message ? e.message : String(e);
    this.error = msg;
    if (this.playing) this.setPlaying(false);
    this.dom.error.textContent = `Error: ${msg} (click to dismiss)`;
    this.dom.error.hidden = false;
    this.controls?.refresh();
  }

  clearError() {
    this.error = null;
    this.dom.error.hidden = true;
  }

  setPlaying(on) {
    this.playing = on;
    const p = this.bridge.play(on);
    this.playRequest = this.bridge.lastId;
    this.command(p);
    this.controls?.refresh();
  }

  togglePlay() {
    if (this.mocap.active) return this.mocap.togglePlay();
    if (!this.playing && this.error) this.clearError();
    this.setPlaying(!this.playing);
  }

  singleStep() {
    if (this.mocap.active) this.mocap.exit();
    this.playing = false;
    this.command(this.bridge.step());
    this.playRequest = this.bridge.lastId; // the step pauses the worker
    this.controls.refresh();
  }

  reset() {
    if (this.mocap.active) return this.mocap.restart();
    this.command(this.bridge.call('reset'));
    this.recorder.reset(this.bridge.model);
    this.plots.clear();
    this.clearError();
  }

  apply(what, value) {
    return this.command(this.bridge.call(SETTERS[what], value)).then((ok) => {
      this.syncSettings(); // the values in force (a refused one springs back)
      this.controls.refresh();
      return ok;
    });
  }

  /// A ground field (enabled, friction, restitution, height) through Simulation.setGround.
  applyGround(field, value) {
    return this.applyContactCall('setGround', { [field]: value });
  }

  /// A contact setting (model, stiffness, dissipation, selfCollision, ...) through
  /// Simulation.setContactSettings.
  applyContact(field, value) {
    return this.applyContactCall('setContactSettings', { [field]: value });
  }

  applyContactCall(method, fields) {
    return this.command(this.bridge.call(method, fields)).then((ok) => {
      this.syncSettings(); // the values in force (a refused one springs back)
      this.controls.refresh();
      return ok;
    });
  }

  setSpeed(value) {
    this.bridge.setSpeed(value);
  }

  setControl(dof, mode, target) {
    return this.command(this.bridge.call('setControl', dof, mode, target)).then((ok) => {
      this.updateHighlights();
      return ok;
    });
  }

  setHumanCount(n) {
    return this.command(this.bridge.callWith({ reframe: true }, 'setHumanCount', n)).then(() => {
      this.settings.humans = this.bridge.model.humans;
      this.controls.refresh();
    });
  }

  selectHuman(h) {
    h = Math.max(0, Math.min(this.bridge.model.humans - 1, Math.round(h)));
    this.settings.selectedHuman = h;
    Object.assign(this.humanParams, this.bridge.human(h));
    const r = this.bridge.humanRange(h);
    this.followBody = r.firstBody;
    this.joints.setHuman(h);
    this.selectBody(r.firstBody);
    this.groundLabels();
    this.controls.refresh();
  }

  /// The ground-reaction chart names the selected human's feet.
  groundLabels() {
    const m = this.bridge.model, h = this.settings.selectedHuman;
    const feet = m.footBodies.filter((b) => m.bodyHuman[b] === h).map((b) => m.bodyNames[b].replace(/^h\d+\//, ''));
    this.plots.setGroundLabels(h, feet);
  }

  rebuildSelectedHuman() {
    const h = this.settings.selectedHuman;
    return this.command(this.bridge.callWith({ reframe: false }, 'setHuman', h, { ...this.humanParams })).then((ok) => {
      if (!ok) Object.assign(this.humanParams, this.bridge.human(h)); // show the values in force
      this.controls.refresh();
    });
  }

  /// A core preset, or 'custom': the current humans standing on the grid, gravity on.
  runScenario(name) {
    const b = this.bridge;
    const run = name === 'custom'
      ? b.callWith({ reframe: true }, 'setHumans', this.state.humans.map((h) => ({ ...h }))).then(() => b.call('setGravity', [0, 0, -9.81]))
      : b.callWith({ reframe: true }, 'runScenario', name);
    return this.command(run).then((ok) => {
      if (ok) {
        this.settings.scenario = name;
        this.setPlaying(true);
      }
      this.syncSettings();
      this.controls.refresh();
    });
  }

  /// Show the settings in force (after a change was refused, or a preset set its own).
  syncSettings() {
    for (const k of Object.keys(SETTERS)) this.settings[k] = this.state.settings[k];
    const g = this.state.settings.ground, c = this.state.settings.contact, cs = this.contactSettings;
    if (g) {
      cs.ground = g.enabled;
      cs.friction = g.friction;
      cs.restitution = g.restitution;
      this.contact.setGround(g);
    }
    if (c) {
      for (const k of ['model', 'stiffness', 'dissipation', 'selfCollision', 'bodyCollision']) cs[k] = c[k];
    }
  }

  onStatus(msg) {
    if (msg.command >= this.playRequest && !this.mocap.active && this.playing !== msg.playing) {
      this.playing = msg.playing; // the worker stopped by itself (an error) or confirms
    }
    this.syncSettings();
    if (msg.controls) this.updateHighlights();
    this.controls?.refresh();
  }

  exportCsv() {
    this.recorder.download(`anthrodyn-${this.settings.scenario.replace(/\s+/g, '_')}.csv`);
  }

  selectBody(b) {
    const m = this.bridge.model;
    // a body without DOFs (none in the human) selects its parent's joint
    while (b > 0 && !m.bodyDofs[b].length) b = m.parents[b];
    this.selectedBody = b;
    if (m.bodyHuman[b] !== this.settings.selectedHuman) {
      this.settings.selectedHuman = m.bodyHuman[b];
      Object.assign(this.humanParams, this.bridge.human(m.bodyHuman[b]));
      this.followBody = this.bridge.humanRange(m.bodyHuman[b]).firstBody;
      this.groundLabels();
    }
    this.joints.setBody(b);
    const d = m.bodyDofs[b][0];
    this.selectedDof = d;
    this.plots.setDofTitle(m.dofNames[d]);
    this.updateHighlights();
    this.controls?.refresh();
  }

  onSelectBody(b) {
    this.selectBody(b);
  }

  updateHighlights() {
    if (this.mocap.active) return;
    const m = this.bridge.model;
    const modes = this.state.modes;
    const locked = new Set();
    for (let d = 0; d < modes.length; ++d) if (modes[d] === LOCKED) locked.add(m.dofBodies[d]);
    this.viewer.setHighlights(this.selectedBody, locked);
  }

  /// A new model from the worker (rebuild, preset): meshes, panels, plots.
  onModelChanged(reframe) {
    const m = this.bridge.model;
    // DOFs of each body (a body's joint owns them), for the joint panel
    m.bodyDofs = Array.from({ length: m.nbodies }, () => []);
    m.dofBodies.forEach((b, d) => m.bodyDofs[b].push(d));
    if (this.mocap.active) this.mocap.exit(); // a new scene: back to the simulator
    this.viewer.setModel(m);
    this.contact.setModel(m, this.bridge.at);
    this.recorder.reset(m);
    this.plots.clear();
    this.drag = null;
    this.hasFrame = false; // until the first frame of this model arrives
    this.reframe = this.reframe || reframe;
    this.settings.humans = m.humans;
    const h = Math.min(this.settings.selectedHuman, m.humans - 1);
    this.settings.selectedHuman = h;
    Object.assign(this.humanParams, this.bridge.human(h));
    this.joints.setHuman(h);
    const first = this.bridge.humanRange(h).firstBody;
    this.followBody = first;
    this.selectBody(this.selectedBody < m.nbodies && m.bodyHuman[this.selectedBody] === h ? this.selectedBody : first);
    this.groundLabels();
  }

  /// The newest frame the page has (received or on screen), or null.
  latest() {
    const v = this.bridge.newest || this.bridge.shown;
    return v && v[HEADER.model] === this.state.version ? v : null;
  }

  /// A DOF's angle in the newest frame: its coordinate when it has one, else NaN.
  dofValue(d) {
    const v = this.latest();
    const qi = this.bridge.model.dofQIndex[d];
    return v && qi >= 0 ? v[this.bridge.at.q + qi] : NaN;
  }

  // ---- mouse drag: a spring force on the grabbed point (applied in the worker) ----------------
  installDrag() {
    const canvas = this.viewer.renderer.domElement;
    canvas.addEventListener('pointerdown', (e) => {
      if (e.button !== 0 || this.mocap.active || !this.hasFrame) return;
      const hit = this.viewer.pick(e.clientX, e.clientY);
      if (!hit) return;
      poseAt(this.frame.view, this.frame.at.poses, hit.body, bodyPosition, bodyRotation);
      const pBody = hit.pointCore.clone().sub(bodyPosition).applyQuaternion(bodyRotation.invert());
      this.drag = {
        body: hit.body,
        pBody: [pBody.x, pBody.y, pBody.z],
        planePoint: hit.pointWorld,
        target: [hit.pointCore.x, hit.pointCore.y, hit.pointCore.z],
        x0: e.clientX,
        y0: e.clientY,
        moved: false,
      };
      this.viewer.controls.enabled = false;
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointermove', (e) => {
      const d = this.drag;
      if (!d) return;
      if (Math.hypot(e.clientX - d.x0, e.clientY - d.y0) > 4) d.moved = true;
      const t = this.viewer.dragTarget(e.clientX, e.clientY, d.planePoint);
      if (t) d.target = [t.x, t.y, t.z];
      if (d.moved) this.bridge.drag(d.body, d.pBody, d.target);
    });
    const end = (e) => {
      if (!this.drag) return;
      if (!this.drag.moved) this.selectBody(this.drag.body);
      else this.bridge.dragEnd();
      this.drag = null;
      this.viewer.controls.enabled = true;
      this.viewer.showArrow(null);
      if (canvas.hasPointerCapture(e.pointerId)) canvas.releasePointerCapture(e.pointerId);
    };
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', end);
  }

  // ---- the loop ---------------------------------------------------------------------------
  /// The animation-frame callback; now: the frame's time (requestAnimationFrame's argument) [ms].
  tick(now) {
    this.contact.setVisible(!this.mocap.active);
    if (this.mocap.active) {
      this.tickMocap(now);
    } else {
      const f = this.bridge.takeFrame(this.frame); // (the bridge drops frames of older models)
      if (f) this.show(f, now);
      if (this.hasFrame && !(now - this.hudAt < HUD_MS)) {
        this.hudAt = now;
        this.hud(this.frame);
      }
    }
    if (this.viewer.render(now)) ++this.drawn;
    this.frames++;
    requestAnimationFrame(this.tickFn);
  }

  /// Draw a new frame: instances, camera follow, the drag arrow, plots and the recording.
  show(f, now) {
    if (!f.finite()) {
      if (!this.error) this.fail(new Error(`non-finite state at t = ${f.time.toFixed(4)} s; paused (reset to continue)`));
      return;
    }
    this.hasFrame = true;
    const P = f.at.poses;
    this.viewer.update(f.view, P);
    if (this.reframe) {
      this.viewer.frameAll(f.view, P, this.bridge.model.nbodies);
      this.reframe = false;
    }
    if (this.settings.follow) this.viewer.follow(f.view, P, this.followBody);
    this.contact.update(f.view, f.at);
    const dr = this.drag && f.drag(dragShown);
    if (dr) this.viewer.showArrow(dr.point, dr.force, dr.stretch);
    else this.viewer.showArrow(null);
    if (this.playing && this.state.playing) {
      this.recorder.record(f);
      const d = this.selectedDof;
      const m = this.bridge.model;
      const qi = d !== undefined ? m.dofQIndex[d] : -1;
      const h = this.settings.selectedHuman, v = f.view, at = f.at, s = plotSample;
      this.contact.groundReaction(v, at, m.bodyHuman, h, ground);
      const W = this.contact.humanWeight[h];
      s[SAMPLE.t] = v[at.time];
      s[SAMPLE.energy] = v[at.energy];
      s[SAMPLE.kinetic] = v[at.kinetic];
      s[SAMPLE.potential] = v[at.potential];
      s[SAMPLE.Lx] = v[at.angularMomentumCom];
      s[SAMPLE.Ly] = v[at.angularMomentumCom + 1];
      s[SAMPLE.Lz] = v[at.angularMomentumCom + 2];
      s[SAMPLE.angle] = qi >= 0 ? v[at.q + qi] : NaN;
      s[SAMPLE.torque] = d !== undefined ? v[at.tau + d] : NaN;
      s[SAMPLE.foot1] = ground[0] / W;
      s[SAMPLE.foot2] = ground[1] / W;
      s[SAMPLE.ground] = ground[2] / W;
      this.plots.push(s, now);
    }
  }

  hud(f) {
    const s = this.state.settings, m = this.bridge.model;
    let text =
      `t = ${f.time.toFixed(3)} s   RTF ${f.rtf.toFixed(2)}×   step ${f.stepUs.toFixed(0)} µs   ` +
      `DOF ${f.activeDofs}/${m.nv} (${f.prescribedDofs} prescribed)   humans ${m.humans}   ${s.algorithm}/${s.integrator}   dt ${s.dt} s` +
      (s.threads > 1 ? `   ${s.threads} threads` : '');
    const g = s.ground;
    if (g && g.enabled) {
      const cs = this.contact.state();
      text += `\ncontact ${s.contact.model}: ${cs.contacts} contacts (of ${this.bridge.at.maxContacts}), ` +
        `${cs.footArrows} loaded feet; arrows ${M_PER_BODY_WEIGHT} m per body weight`;
      if (s.integrator === 'euler' && s.dt > 2.5e-4) text += '   (semi-implicit Euler above 0.25 ms can diverge on landing: use rk4)';
    }
    const sc = this.state.scenario;
    if (sc !== 'custom') text += `\n${sc}: ${this.state.descriptions[sc] ?? ''}`;
    if (text !== this.hudText) {
      this.hudText = text;
      this.dom.hud.textContent = text;
    }
    this.joints.update(f);
  }

  /// Motion-capture mode: the clip's poses at the clip's frame rate (real time), no physics.
  tickMocap(now) {
    const wall = Math.min((now - (this.lastMocap ?? now)) / 1000, 0.1);
    this.lastMocap = now;
    const offset = this.mocap.advance(wall);
    const data = this.mocap.clip.data;
    this.viewer.update(data, offset);
    if (this.settings.follow) this.viewer.follow(data, offset, 0); // the clip's one human: its pelvis
    this.viewer.showArrow(null);
    if (!(now - this.hudAt < HUD_MS)) {
      this.hudAt = now;
      this.dom.hud.textContent = this.mocap.hud();
    }
  }

  start() {
    requestAnimationFrame(this.tickFn);
  }
}

/// A read-only view of the worker's Simulation for the tests (tests/web/browser/): the
/// getters of wasm/anthrodyn.d.ts answered from the page's mirror (as of the last message
/// received; `window.anthrodyn.settled()` waits until it reflects every command sent).
function simView(b) {
  const s = b.state;
  const dof = (d) => (typeof d === 'string' ? b.dofIndex(d) : d);
  return {
    humanCount: () => s.model.humans,
    human: (h) => ({ ...s.humans[h] }),
    humanRange: (h) => ({ ...s.ranges[h] }),
    nv: () => s.model.nv,
    nq: () => s.model.nq,
    time: () => s.time,
    scenario: () => s.scenario,
    algorithm: () => s.settings.algorithm,
    integrator: () => s.settings.integrator,
    timeStep: () => s.settings.dt,
    limitsEnabled: () => s.settings.limits,
    accelerationSolver: () => s.settings.solver,
    dofIndex: (name) => b.dofIndex(name),
    controlMode: (d) => b.controlMode(dof(d)),
    controlTarget: (d) => b.controlTarget(dof(d)),
    isLocked: (d) => b.controlMode(dof(d)) === 'locked',
    activeDofs: () => s.activeDofs,
  };
}

/// Test hook for the browser tests (tests/web/browser/): small, read-mostly, synchronous
/// (Playwright's waitForFunction needs plain values); settled() is the one promise.
function installTestHook(app) {
  const b = app.bridge;
  const velocities = new Map();
  let asking = false;
  window.anthrodyn = {
    ready: true,
    app,
    bridge: b,
    sim: simView(b),
    /// Resolves when the worker has handled every command sent so far (the mirror is current).
    settled: () => b.settled().then(() => true),
    time: () => b.state.time,
    nv: () => b.model.nv,
    activeDofs: () => b.state.activeDofs,
    humans: () => b.model.humans,
    frames: () => app.frames,
    drawn: () => app.drawn,
    /// Asked to run, or not yet confirmed stopped by the worker.
    playing: () => app.playing || b.state.playing,
    error: () => app.error,
    play: (on = true) => { if (app.playing !== on) app.togglePlay(); },
    /// Motion-capture mode: {loaded, active, playing, frame, frames, fileFrames, dof, torquePoints, residualPoints, meanFz}.
    mocap: () => app.mocap.state(),
    /// Contact view: {visible, floor, floorHeight, contacts, forceLines, footArrows, arrows,
    /// ground: the last ground-reaction sample [foot 1, foot 2, all] / body weight, settings}.
    contact: () => ({ ...app.contact.state(), ground: app.plots.lastGround(), settings: { ...app.contactSettings } }),
    dofValue: (name) => app.dofValue(b.dofIndex(name)),
    dofVelocity: (name) => { const v = app.latest(); return v ? v[b.at.v + b.dofIndex(name)] : NaN; },
    bodyIndex: (name) => b.model.bodyNames.indexOf(name),
    /// World velocity of a body's origin: the worker's last answer (each call asks again, so
    /// a polling caller sees it refreshed within one round trip).
    bodyVelocity: (body) => {
      if (!asking) {
        asking = true;
        b.call('bodyPoint', body, [0, 0, 0])
          .then((p) => velocities.set(body, Array.from(p).slice(3)))
          .catch(() => {})
          .finally(() => { asking = false; });
      }
      return velocities.get(body) ?? [0, 0, 0];
    },
    /// CSS-pixel position of a body point (its visual centre by default) on the page, as drawn.
    bodyScreenPosition: (body) => {
      const c = b.model.visuals[body].center;
      const pos = new THREE.Vector3(), rot = new THREE.Quaternion();
      poseAt(app.frame.view, app.frame.at.poses, body, pos, rot);
      pos.add(new THREE.Vector3(c[0], c[1], c[2]).applyQuaternion(rot));
      const w = app.viewer.coreToWorld(pos).project(app.viewer.camera);
      const r = app.viewer.renderer.domElement.getBoundingClientRect();
      return { x: r.left + ((w.x + 1) / 2) * r.width, y: r.top + ((1 - w.y) / 2) * r.height };
    },
  };
}

async function main() {
  const dom = {
    viewport: document.getElementById('viewport'),
    side: document.getElementById('side'),
    plots: document.getElementById('plots'),
    hud: document.getElementById('hud'),
    error: document.getElementById('error'),
  };
  const showError = (msg) => {
    dom.error.textContent = `Error: ${msg}`;
    dom.error.hidden = false;
  };
  let app = null;
  window.addEventListener('error', (e) => (app ? app.fail(e.error || e.message) : showError(e.message)));
  window.addEventListener('unhandledrejection', (e) => (app ? app.fail(e.reason) : showError(String(e.reason))));
  try {
    const threads = physicsThreads(location.search, self.crossOriginIsolated, navigator.hardwareConcurrency);
    const bridge = await startPhysics(threads).ready;
    app = new App(bridge, dom);
    app.start();
    // wait for the first frame drawn, so the hook reads a drawn scene
    await new Promise((resolve) => {
      const wait = () => (app.hasFrame ? resolve() : requestAnimationFrame(wait));
      wait();
    });
    installTestHook(app);
    const params = new URLSearchParams(location.search);
    if (params.has('humans')) await app.setHumanCount(Number(params.get('humans')));
    if (params.has('scenario')) await app.runScenario(params.get('scenario'));
    if (params.get('play') === '1' && !app.playing) app.togglePlay();
  } catch (e) {
    showError(e && e.message ? e.message : String(e));
    console.warn(e);
  }
}

main();
