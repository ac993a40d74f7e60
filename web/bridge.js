// The page side of the physics worker (docs/web.md, "Physics worker"; messages in
// protocol.js): starts the worker, keeps a mirror of its state (model description,
// settings, controls, time) for the page to read synchronously, sends commands (promises
// that settle with the worker's reply), and receives frames.
//
// Frames: the worker transfers a buffer per frame. The client keeps the newest one it has
// received (`takeFrame()` hands it to the renderer) and the one on screen; every other
// buffer goes straight back to the worker, so a pool of a few buffers circulates and
// nothing is allocated per frame beyond what the transfer itself makes: the browser's message
// event and ArrayBuffer object, and the one typed-array view the page needs to read it.
import { HEADER, MODES } from './protocol.js';

/// What the mirror takes from every status message (protocol.js).
const STATUS_FIELDS = ['command', 'playing', 'speed', 'time', 'activeDofs', 'settings', 'scenario'];

/// Most threads the physics step is given by default: the step's serial part bounds the gain
/// at about 2.3x on 4 cores (docs/benchmarks.md "Threads"); ?threads=N asks for more.
export const MAX_THREADS = 4;

/// Threads for the physics step on this page: 1 (the default module) unless the page is
/// crossOriginIsolated (served with COOP/COEP: the threaded module can share its memory),
/// then the cores the browser reports, at most MAX_THREADS; `?threads=N` asks for N (1: the
/// default module), an N that is not a whole number in [1, 64] gives an error naming it.
export function physicsThreads(search, isolated, cores) {
  const asked = new URLSearchParams(search).get('threads');
  if (asked !== null) {
    const n = Number(asked);
    if (!Number.isInteger(n) || n < 1 || n > 64) throw new Error(`?threads=${asked}: must be a whole number in [1, 64]`);
    if (n > 1 && !isolated)
      throw new Error(`?threads=${n}: threads need a page served with COOP/COEP headers (crossOriginIsolated); ` +
        'use scripts/web.sh serve --threads');
    return n;
  }
  return isolated ? Math.max(1, Math.min(cores || 1, MAX_THREADS)) : 1;
}

/// Start the physics worker (a module worker next to this file). threads > 1: it loads the
/// threaded module (public/wasm-mt/, copied as is next to the page) instead of the default one.
export function startPhysics(threads = 1) {
  const worker = new Worker(new URL('./physics.worker.js', import.meta.url), { type: 'module' });
  const url = threads > 1 ? new URL('wasm-mt/anthrodyn-mt.mjs', document.baseURI).href : null;
  worker.postMessage({ type: 'module', threads, url });
  return new PhysicsClient(worker);
}

/// Offsets of every block of a frame buffer (worker header + the module's frame layout).
function frameOffsets(L) {
  const o = HEADER.length;
  return {
    time: o + L.time, kinetic: o + L.kinetic, potential: o + L.potential, energy: o + L.energy,
    momentum: o + L.momentum, angularMomentumCom: o + L.angularMomentumCom, com: o + L.com,
    activeDofs: o + L.activeDofs, prescribedDofs: o + L.prescribedDofs,
    poses: o + L.poses, q: o + L.q, v: o + L.v, qdd: o + L.qdd, tau: o + L.tau, jointForces: o + L.jointForces,
    contactCount: o + L.contactCount, contactOverflow: o + L.contactOverflow, feet: o + L.feet, contacts: o + L.contacts,
    // sizes, not offsets: feet and contact blocks (wasm/anthrodyn.d.ts, FrameLayout)
    footCount: L.footCount, footStride: L.footStride, maxContacts: L.maxContacts, contactStride: L.contactStride,
    length: o + L.length,
  };
}

/// Read access to one frame buffer: `view` (the whole Float64Array), `at` (offsets of every
/// block in it), scalar getters. Re-pointed at each new frame; allocates nothing itself.
export class Frame {
  constructor() {
    this.view = null;
    this.at = null;
    this.version = 0; // model version
  }
  attach(view, at) {
    this.view = view;
    this.at = at;
    this.version = view[HEADER.model];
  }
  get seq() { return this.view[HEADER.seq]; }
  get command() { return this.view[HEADER.command]; }
  get rtf() { return this.view[HEADER.rtf]; }
  get stepUs() { return this.view[HEADER.stepUs]; }
  get filledAt() { return this.view[HEADER.filledAt]; }
  get time() { return this.view[this.at.time]; }
  get kinetic() { return this.view[this.at.kinetic]; }
  get potential() { return this.view[this.at.potential]; }
  get energy() { return this.view[this.at.energy]; }
  get activeDofs() { return this.view[this.at.activeDofs]; }
  get prescribedDofs() { return this.view[this.at.prescribedDofs]; }
  /// Contacts of the last step in the contact block (at most at.maxContacts).
  get contactCount() { return this.view[this.at.contactCount]; }
  /// Entry i of angular momentum about the CoM (world).
  angularMomentumCom(i) { return this.view[this.at.angularMomentumCom + i]; }
  q(i) { return this.view[this.at.q + i]; }
  v(d) { return this.view[this.at.v + d]; }
  tau(d) { return this.view[this.at.tau + d]; }
  jointForce(b, k) { return this.view[this.at.jointForces + 6 * b + k]; }
  /// The mouse spring in this frame: null, or writes point and force (world) into out.
  drag(out) {
    const f = this.view;
    if (!f[HEADER.dragActive]) return null;
    for (let i = 0; i < 3; ++i) {
      out.point[i] = f[HEADER.dragPoint + i];
      out.force[i] = f[HEADER.dragForce + i];
    }
    out.stretch = f[HEADER.dragStretch];
    return out;
  }
  /// Every entry is finite where the dynamics live (energy and poses). (x - x is 0 for a finite
  /// x, NaN otherwise: Number.isFinite would box every x when V8's Maglev tier inlines this.)
  finite() {
    const f = this.view, end = this.at.q;
    const e = f[this.at.energy];
    if (e - e !== 0) return false;
    for (let i = this.at.poses; i < end; ++i) {
      const x = f[i];
      if (x - x !== 0) return false;
    }
    return true;
  }
}

export class PhysicsClient {
  /// port: the worker (anything with postMessage and onmessage/onerror).
  constructor(port) {
    this.port = port;
    this.nextId = 1;
    this.lastId = 0; // id of the last command sent
    this.pending = new Map(); // id -> {resolve, reject, options}
    this.listeners = { model: [], status: [], error: [] };
    this.state = {
      populations: [], scenarios: [], contactModels: [], descriptions: {},
      model: null, humans: [], ranges: [], layout: null, version: 0,
      command: 0, playing: false, speed: 1, time: 0, activeDofs: 0, settings: {}, scenario: 'custom',
      modes: new Uint8Array(0), targets: new Float64Array(0),
    };
    this.at = null;
    this.newest = null; // Float64Array of the newest frame received and not yet taken
    this.shown = null; // Float64Array of the frame taken last (on screen)
    this.received = 0; // frames received
    this.transferList = [null];
    let resolveReady, rejectReady;
    this.ready = new Promise((res, rej) => { resolveReady = res; rejectReady = rej; });
    this.resolveReady = resolveReady;
    this.rejectReady = rejectReady;
    port.onmessage = (e) => this.receive(e.data);
    port.onerror = (e) => {
      const msg = `physics worker: ${e.message || 'failed to start'}`;
      e.preventDefault?.();
      this.rejectReady(new Error(msg));
      this.emit('error', msg);
    };
  }

  on(event, fn) {
    this.listeners[event].push(fn);
  }

  emit(event, ...args) {
    for (const fn of this.listeners[event]) fn(...args);
  }

  // ---- commands -----------------------------------------------------------------------------
  /// Send a message that the worker answers; resolves with the reply's value, rejects with
  /// an Error carrying the worker's message. options ride along to the model/status events.
  request(msg, options = {}) {
    const id = this.nextId++;
    this.lastId = id;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, options });
      this.port.postMessage({ ...msg, id });
    });
  }

  /// A Simulation method in the worker (physics_host.js lists the allowed ones).
  call(method, ...args) {
    return this.request({ type: 'call', method, args });
  }
  callWith(options, method, ...args) {
    return this.request({ type: 'call', method, args }, options);
  }
  play(on) { return this.request({ type: 'play', on }); }
  step() { return this.request({ type: 'step' }); }
  setSpeed(value) { this.port.postMessage({ type: 'speed', value }); }
  drag(body, pBody, target) { this.port.postMessage({ type: 'drag', body, pBody, target }); }
  dragEnd() { this.port.postMessage({ type: 'dragEnd' }); }
  mocap(text, human, name) { return this.request({ type: 'mocap', text, human, unit: 'auto', name }); }
  bench(seconds) { return this.request({ type: 'bench', seconds }); }
  /// Resolves once the worker has handled everything sent before and the page has its answers.
  settled() { return this.request({ type: 'ping' }); }

  // ---- mirror reads (the state as of the last message received) ---------------------------------
  get model() { return this.state.model; }
  controlMode(d) { return MODES[this.state.modes[d]]; }
  controlTarget(d) { return this.state.targets[d]; }
  human(h) { return this.state.humans[h]; }
  humanRange(h) { return this.state.ranges[h]; }
  dofIndex(name) {
    const d = this.state.model.dofNames.indexOf(name);
    if (d < 0) throw new Error(`DOF "${name}": no such DOF in the model`);
    return d;
  }

  // ---- frames -----------------------------------------------------------------------------------
  /// The newest frame received since the last call, attached to `frame` (a Frame), or null.
  /// The previously taken buffer goes back to the worker.
  takeFrame(frame) {
    if (!this.newest) return null;
    if (this.shown) this.giveBack(this.shown);
    this.shown = this.newest;
    this.newest = null;
    frame.attach(this.shown, this.at);
    return frame;
  }

  giveBack(view) {
    const t = this.transferList; // (one array for every hand-back: postMessage only reads it)
    t[0] = view.buffer;
    this.port.postMessage(t[0], t);
    t[0] = null;
  }

  // ---- messages from the worker -------------------------------------------------------------------
  receive(msg) {
    if (msg instanceof ArrayBuffer) return this.receiveFrame(msg);
    const s = this.state;
    switch (msg.type) {
      case 'ready':
        s.populations = msg.populations;
        s.scenarios = msg.scenarios;
        s.contactModels = msg.contactModels;
        s.descriptions = msg.descriptions;
        break;
      case 'model': {
        s.model = msg.model;
        s.humans = msg.humans;
        s.ranges = msg.ranges;
        s.layout = msg.layout;
        s.version = msg.version;
        this.at = frameOffsets(msg.layout);
        if (this.newest) this.giveBack(this.newest); // of the old model
        this.newest = null;
        const cause = this.pending.get(msg.cause);
        this.emit('model', cause ? cause.options : {});
        break;
      }
      case 'status':
        for (const k of STATUS_FIELDS) s[k] = msg[k];
        if (msg.controls) {
          s.modes = msg.controls.modes;
          s.targets = msg.controls.targets;
        }
        this.emit('status', msg);
        break;
      case 'reply': {
        const p = this.pending.get(msg.id);
        this.pending.delete(msg.id);
        if (p) {
          if (msg.ok) p.resolve(msg.value);
          else p.reject(new Error(msg.error));
        }
        break;
      }
      case 'error':
        this.emit('error', msg.message);
        this.rejectReady(new Error(msg.message));
        break;
      default:
        break;
    }
  }

  receiveFrame(buffer) {
    const view = new Float64Array(buffer); // the one object a transferred buffer needs
    if (view[HEADER.model] !== this.state.version) {
      this.giveBack(view); // of a model the page has left
      return;
    }
    if (this.newest) this.giveBack(this.newest); // never shown: a newer one is here
    this.newest = view;
    ++this.received;
    this.state.time = view[this.at.time];
    this.state.activeDofs = view[this.at.activeDofs];
    if (this.received === 1) this.resolveReady(this);
  }
}
