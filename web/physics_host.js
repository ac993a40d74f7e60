// The physics side of the app (docs/web.md, "Physics worker"): owns the module's
// Simulation, steps it in real time on a fixed dt (clock.js), and posts frames to the page
// in a pool of transferred buffers (protocol.js). Runs in a Web Worker (physics.worker.js);
// it only needs a `post(message, transfer)` function, so the Node tests run it directly.
//
// The loop: a slice takes the steps due (in calls of ~CHUNK_MS of compute, the mouse spring
// re-applied before each), for at most SLICE_MS, then posts a frame if a buffer is free and
// FRAME_MIN_MS have passed (or a command changed the state), then yields to the event loop
// so that messages are handled between slices. When no step is due it sleeps until one is.
import { dragForce, dragStretch } from './drag.js';
import { FRAME_POOL, HEADER, MODES } from './protocol.js';
import { StepClock } from './clock.js';

const SLICE_MS = 8; // compute per slice at most (a message waits at most this long, plus one chunk)
const CHUNK_MS = 2; // compute per sim.step(k) call
const FRAME_MIN_MS = 8; // frames at most every 8 ms (125 Hz) while running
const RTF_WINDOW_MS = 500;

/// Simulation methods the page may call, by what they change.
const MODEL_EDITS = new Set(['setHumans', 'addHuman', 'removeHuman', 'setHuman', 'setHumanCount', 'runScenario']);
const CONTROL_EDITS = new Set(['setControl', 'lock', 'unlock']);
const STATE_EDITS = new Set([
  'setState', 'reset', 'setAlgorithm', 'setIntegrator', 'setTimeStep', 'setGravity', 'setLimitsEnabled',
  'setTrackingTimeConstant', 'setAccelerationSolver', 'setExternalForce', 'clearExternalForces',
  'setGroundEnabled', 'setGround', 'setContactSettings',
]);
const QUERIES = new Set([
  'humanCount', 'human', 'humanRange', 'humanOfBody', 'scenario', 'nq', 'nv', 'nbodies', 'dofNames', 'bodyNames',
  'jointNames', 'bodyParents', 'dofBodies', 'dofLower', 'dofUpper', 'dofQIndex', 'bodyQIndex', 'bodyNq', 'bodyMasses',
  'visuals', 'dofIndex', 'time', 'q', 'v', 'algorithm', 'integrator', 'timeStep', 'limitsEnabled',
  'trackingTimeConstant', 'accelerationSolver', 'controlMode', 'controlTarget', 'controlModes', 'controlTargets',
  'isLocked', 'activeDofs', 'prescribedDofs', 'activeBodies', 'bodyPoint', 'frameLayout', 'forwardDynamics',
  'modelJson', 'groundEnabled', 'ground', 'contactSettings', 'contactCount', 'maxContacts', 'contactOverflow',
  'footBodies', 'contacts', 'footLoads',
]);

const MODE_CODE = Object.fromEntries(MODES.map((m, i) => [m, i]));

/// A reply value whose buffers are transferred, not copied.
class Transferred {
  constructor(value, transfer) {
    this.value = value;
    this.transfer = transfer;
  }
}

function message(e) {
  return e && e.message ? e.message : String(e);
}

export class PhysicsHost {
  /// module: the anthrodyn module (createAnthrodyn()); post(msg, transfer): to the page.
  /// threads: of the step (Simulation.setThreads; more than 1 needs the threaded module).
  constructor(module, post, { now = () => performance.now(), wallClock = () => performance.timeOrigin + performance.now(), threads = 1 } = {}) {
    this.M = module;
    this.post = post;
    this.now = now;
    this.wallClock = wallClock;
    this.sim = new module.Simulation();
    if (threads !== 1) this.sim.setThreads(threads);
    this.clock = new StepClock();
    this.playing = false;
    this.speed = 1;
    this.command = 0; // id of the last message handled
    this.seq = 0;
    this.modelVersion = 0;
    this.pool = []; // free frame buffers of the current size
    this.live = 0; // frame buffers made for the current size (pool + at the page), at most FRAME_POOL
    this.liveBytes = 0;
    this.buffersMade = 0; // frame buffers allocated so far (the tests check the pool recycles)
    this.frameDue = true;
    this.lastPost = -Infinity;
    this.drag = null;
    this.dragOut = { active: 0, point: [0, 0, 0], force: [0, 0, 0], stretch: 0 };
    this.stepUs = 0;
    this.rtf = 0;
    this.rtfWindow = { wall: 0, sim: 0 };
    this.scheduled = false;
    this.timer = null;
    // The next slice at once, as a new task (so that messages are handled in between) and
    // without timer clamping (nested setTimeout(0) waits >= 4 ms): a MessageChannel message.
    this.channel = new MessageChannel();
    this.channel.port1.onmessage = () => this.run();

    this.post({
      type: 'ready',
      populations: module.populationNames(),
      scenarios: module.scenarioNames(),
      contactModels: module.contactModelNames(),
      descriptions: Object.fromEntries(module.scenarioNames().map((n) => [n, module.scenarioDescription(n)])),
    });
    this.modelChanged(0);
    this.postStatus(true);
    this.maybeFrame(true);
  }

  // ---- messages from the page --------------------------------------------------------------
  handle(msg) {
    if (this.disposed) return;
    if (msg instanceof ArrayBuffer) return this.recycle(msg);
    if (msg.id !== undefined) this.command = msg.id;
    let value;
    try {
      value = this.dispatch(msg);
    } catch (e) {
      // A refused command leaves the state as it was. Like the page on any error, stop
      // running (queries only answer with the error).
      if (!(msg.type === 'call' && QUERIES.has(msg.method))) {
        this.pause();
        this.postStatus(false);
        this.maybeFrame(true);
      }
      if (msg.id !== undefined) this.reply(msg.id, false, message(e));
      else this.post({ type: 'error', message: message(e) });
      return;
    }
    if (msg.id === undefined) return;
    if (value instanceof Transferred) this.reply(msg.id, true, value.value, value.transfer);
    else this.reply(msg.id, true, value);
  }

  dispatch(msg) {
    switch (msg.type) {
      case 'call': return this.call(msg);
      case 'play':
        if (msg.on) this.resume();
        else this.pause();
        this.postStatus(false);
        this.maybeFrame(true);
        return this.playing;
      case 'speed':
        if (!(msg.value > 0 && msg.value <= 4)) throw new Error(`speed = ${msg.value}: must be in (0, 4]`);
        this.speed = msg.value;
        this.postStatus(false);
        return this.speed;
      case 'step':
        this.pause();
        this.applyDrag();
        this.sim.step(1);
        this.postStatus(false);
        this.maybeFrame(true);
        return this.sim.time();
      case 'drag': {
        this.sim.bodyPoint(msg.body, msg.pBody); // checks the body index and the point
        const t = msg.target;
        if (!Array.isArray(t) || t.length !== 3 || !t.every(Number.isFinite))
          throw new Error(`drag target = ${JSON.stringify(t)}: must be 3 finite numbers`);
        this.drag = { body: msg.body, pBody: msg.pBody, target: t, mass: this.model.masses[msg.body] };
        if (!this.playing) this.maybeFrame(true);
        return undefined;
      }
      case 'dragEnd':
        this.drag = null;
        this.dragOut.active = 0;
        this.sim.clearExternalForces();
        this.maybeFrame(true);
        return undefined;
      case 'mocap': return this.mocap(msg);
      case 'bench': return this.bench(msg.seconds);
      case 'ping': return undefined;
      default: throw new Error(`physics worker: unknown message type "${msg.type}"`);
    }
  }

  call({ method, args = [] }) {
    const m = String(method);
    if (!MODEL_EDITS.has(m) && !CONTROL_EDITS.has(m) && !STATE_EDITS.has(m) && !QUERIES.has(m))
      throw new Error(`physics worker: "${m}" is not a Simulation method the page may call`);
    const value = this.sim[m](...args);
    if (MODEL_EDITS.has(m)) {
      this.drag = null; // the grabbed body may be gone
      this.modelChanged(this.command);
      this.postStatus(true);
      this.maybeFrame(true);
    } else if (CONTROL_EDITS.has(m) || m === 'setState' || m === 'reset') {
      this.postStatus(true);
      this.maybeFrame(true);
    } else if (STATE_EDITS.has(m)) {
      this.postStatus(false);
      this.maybeFrame(true);
    }
    return value;
  }

  reply(id, ok, value, transfer = []) {
    this.post(ok ? { type: 'reply', id, ok, value } : { type: 'reply', id, ok, error: value }, transfer);
  }

  // ---- model and status ----------------------------------------------------------------------
  /// Describe the (new) model to the page; frames of the old size are dropped as they return.
  modelChanged(cause) {
    const s = this.sim;
    const model = {
      nq: s.nq(),
      nv: s.nv(),
      nbodies: s.nbodies(),
      dofNames: s.dofNames(),
      bodyNames: s.bodyNames(),
      jointNames: s.jointNames(),
      parents: s.bodyParents(),
      dofBodies: s.dofBodies(),
      dofQIndex: s.dofQIndex(),
      bodyQIndex: s.bodyQIndex(),
      bodyNq: s.bodyNq(),
      lower: Array.from(s.dofLower()),
      upper: Array.from(s.dofUpper()),
      masses: s.bodyMasses(),
      visuals: s.visuals(),
      humans: s.humanCount(),
      footBodies: s.footBodies(), // the feet of the frame's foot-load block, in order
    };
    model.bodyHuman = Array.from({ length: model.nbodies }, (_, b) => s.humanOfBody(b));
    const humans = Array.from({ length: model.humans }, (_, h) => s.human(h));
    const ranges = Array.from({ length: model.humans }, (_, h) => s.humanRange(h));
    this.model = model;
    this.layout = s.frameLayout();
    this.frameLength = HEADER.length + this.layout.length;
    this.heapFrame = null;
    if (this.pool.length && this.pool[0].byteLength !== 8 * this.frameLength) this.pool = [];
    if (this.liveBytes !== 8 * this.frameLength) {
      this.liveBytes = 8 * this.frameLength; // a new size: the old buffers are dropped as they return
      this.live = 0;
    }
    ++this.modelVersion;
    this.post({ type: 'model', version: this.modelVersion, model, humans, ranges, layout: this.layout, cause });
  }

  postStatus(withControls) {
    const s = this.sim;
    const msg = {
      type: 'status',
      command: this.command,
      at: this.wallClock(), // [ms since the epoch], as the frames' filledAt
      playing: this.playing,
      speed: this.speed,
      time: s.time(),
      activeDofs: s.activeDofs(),
      settings: {
        dt: s.timeStep(),
        integrator: s.integrator(),
        algorithm: s.algorithm(),
        limits: s.limitsEnabled(),
        tracking: s.trackingTimeConstant(),
        solver: s.accelerationSolver(),
        threads: s.threads(),
        ground: s.ground(), // {enabled, height, normal, friction, restitution}
        contact: s.contactSettings(), // {model, stiffness, exponent, dissipation, ...}
      },
      scenario: s.scenario(),
    };
    const transfer = [];
    if (withControls) {
      const names = s.controlModes();
      const modes = new Uint8Array(names.length);
      for (let d = 0; d < names.length; ++d) modes[d] = MODE_CODE[names[d]];
      const targets = s.controlTargets();
      msg.controls = { modes, targets };
      transfer.push(modes.buffer, targets.buffer);
    }
    this.post(msg, transfer);
  }

  // ---- running ---------------------------------------------------------------------------------
  resume() {
    if (this.playing) return;
    this.playing = true;
    this.clock.start(this.now());
    this.rtfWindow = { wall: this.now(), sim: this.sim.time() };
    this.schedule(0);
  }

  pause() {
    this.playing = false;
    this.rtf = 0;
    if (this.timer !== null) {
      clearTimeout(this.timer);
      this.timer = null;
      this.scheduled = false;
    }
  }

  schedule(waitMs) {
    if (this.scheduled || !this.playing) return;
    this.scheduled = true;
    if (waitMs <= 0) {
      this.channel.port2.postMessage(null);
    } else {
      this.timer = setTimeout(() => {
        this.timer = null;
        this.run();
      }, waitMs);
    }
  }

  /// One slice: the steps due (within SLICE_MS of compute), a frame, then the next slice.
  run() {
    this.scheduled = false;
    if (!this.playing || this.disposed) return;
    const dt = this.sim.timeStep();
    const t0 = this.now();
    const due = this.clock.due(t0, this.speed, dt);
    let n = 0;
    try {
      while (n < due) {
        const k = Math.min(due - n, this.stepUs > 0 ? Math.max(1, Math.floor((CHUNK_MS * 1000) / this.stepUs)) : 1);
        this.applyDrag();
        const a = this.now();
        this.sim.step(k);
        const b = this.now();
        n += k;
        // (timers are coarse, down to 0.1 ms: a floor keeps a zero reading from making k huge)
        const us = Math.max(((b - a) * 1000) / k, 0.5);
        this.stepUs = this.stepUs ? 0.9 * this.stepUs + 0.1 * us : us;
        if (b - t0 >= SLICE_MS) break;
      }
    } catch (e) {
      this.pause();
      this.post({ type: 'error', message: message(e) });
      this.postStatus(false);
      this.maybeFrame(true);
      return;
    }
    this.clock.took(n, dt, this.speed);
    const t1 = this.now();
    if (t1 - this.rtfWindow.wall >= RTF_WINDOW_MS) {
      const sim = this.sim.time();
      this.rtf = ((sim - this.rtfWindow.sim) * 1000) / (t1 - this.rtfWindow.wall);
      this.rtfWindow = { wall: t1, sim };
    }
    this.maybeFrame(false);
    this.schedule(this.clock.wait(this.speed, dt));
  }

  /// The mouse spring (drag.js) for the coming steps, from the grabbed point's state now.
  applyDrag() {
    const d = this.drag;
    if (!d) return;
    const xp = this.sim.bodyPoint(d.body, d.pBody);
    const o = this.dragOut;
    dragForce(d.mass, d.target, xp, o.force);
    this.sim.clearExternalForces();
    this.sim.setExternalForce(d.body, d.pBody, o.force);
    for (let i = 0; i < 3; ++i) o.point[i] = xp[i];
    o.stretch = dragStretch(d.target, xp);
    o.active = 1;
  }

  /// Physics only, for tests/web/perf.mjs: sim.step in a loop for `seconds` of wall time.
  bench(seconds) {
    this.pause();
    const dt = this.sim.timeStep();
    const t0 = this.now();
    let steps = 0, k = 1;
    for (;;) {
      const a = this.now();
      this.sim.step(k);
      steps += k;
      const b = this.now();
      if (b - t0 >= seconds * 1000) break;
      if (b - a < CHUNK_MS) k *= 2; // calls of a few ms: the timer's resolution does not matter
    }
    const wall = (this.now() - t0) / 1000;
    this.postStatus(false);
    this.maybeFrame(true);
    return { steps, wall, simPerWall: (steps * dt) / wall, usPerStep: (wall * 1e6) / steps };
  }

  // ---- frames ------------------------------------------------------------------------------------
  recycle(buffer) {
    if (buffer.byteLength === this.liveBytes && this.pool.length < FRAME_POOL) this.pool.push(buffer);
    if (this.frameDue) this.maybeFrame(false);
  }

  /// Post a frame if one is wanted and a buffer is free. force: the state changed (a
  /// command): post at once, even with the last free buffer; running frames leave one free
  /// buffer in reserve for that, so a command's effect is never held up by frames still at
  /// the page (whose thread may be busy drawing).
  maybeFrame(force) {
    if (force) this.frameDue = true;
    const now = this.now();
    if (!this.frameDue && now - this.lastPost < FRAME_MIN_MS) return;
    const free = this.pool.length + (FRAME_POOL - this.live);
    if (!this.frameDue && free < 2) return;
    let buf = this.pool.pop();
    if (!buf && this.live < FRAME_POOL) {
      buf = new ArrayBuffer(8 * this.frameLength); // the pool of this size, made once
      ++this.live;
      ++this.buffersMade;
    }
    if (!buf) {
      this.frameDue = true; // posted when the page hands a buffer back
      return;
    }
    this.fill(new Float64Array(buf));
    this.frameDue = false;
    this.lastPost = now;
    this.post(buf, [buf]);
  }

  fill(f) {
    const ptr = this.sim.frame();
    const heap = this.M.HEAPF64.buffer;
    if (!this.heapFrame || this.heapFrame.buffer !== heap || this.heapFrame.byteOffset !== ptr)
      this.heapFrame = new Float64Array(heap, ptr, this.layout.length); // after memory growth or a rebuild
    f.set(this.heapFrame, HEADER.length);
    const o = this.dragOut;
    f[HEADER.seq] = ++this.seq;
    f[HEADER.model] = this.modelVersion;
    f[HEADER.command] = this.command;
    f[HEADER.playing] = this.playing ? 1 : 0;
    f[HEADER.rtf] = this.rtf;
    f[HEADER.stepUs] = this.stepUs;
    f[HEADER.filledAt] = this.wallClock();
    f[HEADER.dragActive] = this.drag ? o.active : 0;
    for (let i = 0; i < 3; ++i) {
      f[HEADER.dragPoint + i] = o.point[i];
      f[HEADER.dragForce + i] = o.force[i];
    }
    f[HEADER.dragStretch] = o.stretch;
    f[HEADER.speed] = this.speed;
  }

  /// Stop and free the Simulation (the Node tests; a worker just ends).
  dispose() {
    if (this.disposed) return;
    this.disposed = true;
    this.pause();
    this.channel.port1.close();
    this.channel.port2.close();
    this.sim.delete();
  }

  // ---- motion capture ------------------------------------------------------------------------------
  /// The Mocap pipeline once; the clip (one bulk copy of its buffer, transferred) as the reply value.
  mocap({ text, human, unit = 'auto', name = 'BVH' }) {
    const mc = new this.M.Mocap(text, human, unit, name);
    try {
      const clip = {
        name,
        N: mc.frameCount(),
        fileFrames: mc.fileFrameCount(),
        firstFrame: mc.firstFrame(),
        dt: mc.frameTime(),
        nq: mc.nq(),
        nv: mc.nv(),
        nb: mc.nbodies(),
        unit: mc.unit(),
        unitInferred: mc.unitInferred(),
        scale: mc.scale(),
        weight: mc.bodyWeight(),
        mass: mc.mass(),
        floor: mc.floorHeight(),
        mapSummary: mc.mapSummary(),
        interior: [mc.interiorBegin(), mc.interiorEnd()],
        layout: mc.layout(),
        data: mc.data().slice(), // one copy out of the heap
        dofNames: mc.dofNames(),
        visuals: mc.visuals(),
      };
      return new Transferred(clip, [clip.data.buffer]);
    } finally {
      mc.delete();
    }
  }
}
