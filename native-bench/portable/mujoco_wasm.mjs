// Ours against MuJoCo's own WebAssembly build (npm @mujoco/mujoco, single-threaded) in one
// Node process (issue 17; docs/benchmarks.md, "Side by side with MuJoCo in WebAssembly").
//
//   node native-bench/portable/mujoco_wasm.mjs [--quick] [--humans 1,10,100] [--wasm-dir DIR]
//
// The problem: K default humans (16 bodies, 39 DOF each, core/human/human.hpp buildScene),
// exported by the module's modelJson() (the core's exact JSON model file) and written as
// MJCF here: one MJCF body per body with its placement (pos, quat), its inertial
// (pos = CoM, mass, fullinertia about the CoM), and the joint as several hinge joints in
// that one body, in the joint's axis order — exactly our universal/Euler joint
// R = R(a0, q0) R(a1, q1) R(a2, q2) (core/multibody/joint.hpp; MuJoCo applies the hinges of
// a body in order, each about its axis in the frame the previous ones produced) — and a
// free joint at each pelvis. Constraints, contacts, limits, passive forces, actuation off;
// gravity (0, 0, -9.81); dt = 1 ms, semi-implicit Euler in both (and RK4, for information).
// Ours: Simulation with joint limits off, ABA, the joint torques as torque controls.
//
// State (seeded): joint angles U(-0.5, 0.5) rad, rates U(-0.5, 0.5) rad/s, torques U(-10, 10) N m;
// each pelvis displaced by U(-0.5, 0.5) m with a uniformly random orientation and a body
// twist U(-1, 1). Conventions mapped (as native-bench/peers/peer_mujoco.cpp): MuJoCo's free
// joint has qpos = [p; quat (w, x, y, z)] of the body in the world and qvel = [v of the
// body origin, WORLD frame; w, BODY frame]; ours [w; v] both in the body frame: qvel_lin =
// R v_b, and back dv_b/dt = R^T qacc_lin - w x v_b, dw_b/dt = qacc_ang. DOFs by name.
//
// Check before racing: the world positions and velocities of every body origin, and the
// accelerations of the first step (ours: the Simulator's qdd; MuJoCo: qacc after
// mj_forward) must agree to 1e-9 relative, else the case is not timed (an "error" line,
// exit status 1). (Accelerations alone would not see a wrong free-joint linear velocity:
// a uniform translation does not change them.)
//
// Timed: one step per call from JavaScript for both (sim.step(1); mj_step(m, d)) from the
// checked state with the torques set to zero (see setUp), both reset to it every 1000 steps. Batches alternate between the engines (so both see
// the same machine load); each batch lasts >= 20 ms after a 0.2 s warm-up (an engine's first
// case: 0.3 s, below); 15 batches each;
// ns = median CPU time per step (process.cpuUsage), wall_ns = median wall time.
// Output: one JSON line per engine, integrator and K, then one ratio line (ours / MuJoCo).
import fs from 'node:fs';
import { parseArgs } from 'node:util';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import loadMujoco from '@mujoco/mujoco';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const { values: opts } = parseArgs({ options: { quick: { type: 'boolean' }, humans: { type: 'string' }, 'wasm-dir': { type: 'string' } } });
const QUICK = !!opts.quick;
const HUMANS = (opts.humans ?? (QUICK ? '1,10' : '1,10,100')).split(',').map(Number);
const WASM_DIR = path.resolve(opts['wasm-dir'] ?? process.env.ANTHRODYN_WASM_DIR ?? path.join(ROOT, 'build-wasm', 'wasm'));
const BATCH_S = QUICK ? 0.002 : 0.02;
const WARMUP_S = QUICK ? 0.02 : 0.2;
const BATCHES = QUICK ? 3 : 15;
const RESET_EVERY = 1000;
const AGREE = 1e-9;
const DT = 0.001;
const G = [0, 0, -9.81];

// ---- small linear algebra ------------------------------------------------------------------
const num = (x) => (Object.is(x, -0) ? '0' : String(x)); // shortest round-trip form
const vec = (a) => a.map(num).join(' ');
/// Unit quaternion (w, x, y, z) of a rotation matrix (rows).
function quatOfMatrix(R) {
  const [[a, b, c], [d, e, f], [g, h, i]] = R;
  const t = a + e + i;
  let w, x, y, z;
  if (t > 0) {
    const s = 2 * Math.sqrt(1 + t);
    w = s / 4; x = (h - f) / s; y = (c - g) / s; z = (d - b) / s;
  } else if (a > e && a > i) {
    const s = 2 * Math.sqrt(1 + a - e - i);
    w = (h - f) / s; x = s / 4; y = (b + d) / s; z = (c + g) / s;
  } else if (e > i) {
    const s = 2 * Math.sqrt(1 + e - a - i);
    w = (c - g) / s; x = (b + d) / s; y = s / 4; z = (f + h) / s;
  } else {
    const s = 2 * Math.sqrt(1 + i - a - e);
    w = (d - b) / s; x = (c + g) / s; y = (f + h) / s; z = s / 4;
  }
  const n = Math.hypot(w, x, y, z);
  return [w / n, x / n, y / n, z / n];
}
/// Rotation matrix (rows) of a unit quaternion (x, y, z, w).
function matrixOfQuat([x, y, z, w]) {
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
}
const mul = (R, v) => R.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]);
const mulT = (R, v) => [0, 1, 2].map((k) => R[0][k] * v[0] + R[1][k] * v[1] + R[2][k] * v[2]);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const AXES = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] };

// ---- the MJCF of our model ------------------------------------------------------------------
/// MJCF text of a model file (core JSON, docs/model-format.md).
export function mjcfOf(model) {
  const kids = new Map();
  for (const b of model.bodies) {
    const p = b.parent ?? '';
    if (!kids.has(p)) kids.set(p, []);
    kids.get(p).push(b);
  }
  const lines = [];
  const body = (b, indent) => {
    const pad = ' '.repeat(indent);
    const pl = b.placement ?? { rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0, 0, 0] };
    lines.push(`${pad}<body name="${b.name}" pos="${vec(pl.translation)}" quat="${vec(quatOfMatrix(pl.rotation))}">`);
    const c = b.com, I = b.inertia;
    lines.push(`${pad}  <inertial pos="${vec(c)}" mass="${num(b.mass)}" fullinertia="${vec([I[0][0], I[1][1], I[2][2], I[0][1], I[0][2], I[1][2]])}"/>`);
    const j = b.joint;
    const names = (j.dofs ?? []).map((d) => (typeof d === 'string' ? d : d.name));
    if (j.type === 'free') {
      lines.push(`${pad}  <freejoint name="${j.name}"/>`);
    } else if (j.type === 'revolute' || j.type === 'prismatic') {
      lines.push(`${pad}  <joint name="${names[0] ?? j.name}" type="${j.type === 'revolute' ? 'hinge' : 'slide'}" axis="${vec(j.axis)}" limited="false"/>`);
    } else if (j.type === 'universal' || j.type === 'euler') {
      const axes = j.axes ?? [...j.sequence].map((ch) => AXES[ch]);
      axes.forEach((a, k) => lines.push(`${pad}  <joint name="${names[k] ?? `${j.name}_${k}`}" type="hinge" axis="${vec(a)}" limited="false"/>`));
    } else if (j.type !== 'fixed') {
      throw new Error(`MJCF: joint type ${j.type} of ${b.name} not mapped`);
    }
    for (const k of kids.get(b.name) ?? []) body(k, indent + 2);
    lines.push(`${pad}</body>`);
  };
  for (const r of kids.get('') ?? []) body(r, 4);
  return `<mujoco model="anthrodyn">
  <compiler angle="radian" inertiafromgeom="false" balanceinertia="false" boundmass="0" boundinertia="0"/>
  <option timestep="${num(DT)}" integrator="Euler" gravity="${vec(model.gravity ?? G)}"/>
  <worldbody>
${lines.join('\n')}
  </worldbody>
</mujoco>
`;
}

// ---- seeded state -----------------------------------------------------------------------------
function rng(seed) {
  let a = seed >>> 0;
  return () => { // mulberry32
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/// The two engines on K humans in the same state; throws if they disagree.
function setUp(ours, mj, K, integrator) {
  const sim = new ours.Simulation();
  sim.setHumanCount(K);
  sim.setIntegrator(integrator);
  sim.setTimeStep(DT);
  sim.setAlgorithm('aba');
  sim.setLimitsEnabled(false);
  sim.setGroundEnabled(false); // contacts off in both engines (a new scene stands on the ground)
  sim.setGravity(G);
  const model = JSON.parse(sim.modelJson());
  const nq = sim.nq(), nv = sim.nv(), nb = sim.nbodies();
  const dofNames = sim.dofNames(), qIndex = sim.dofQIndex(), bodyQ = sim.bodyQIndex(), bodyNq = sim.bodyNq();
  const U = rng(42);
  const u = (lo, hi) => lo + (hi - lo) * U();
  const q = sim.q(), v = new Float64Array(nv), tau = new Float64Array(nv);
  const roots = [];
  for (let b = 0; b < nb; ++b) {
    if (bodyNq[b] !== 7) continue;
    const i = bodyQ[b];
    roots.push(b);
    for (let k = 0; k < 3; ++k) q[i + k] += u(-0.5, 0.5);
    const g = [0, 0, 0, 0].map(() => { // uniform orientation: normalised Gaussian 4-vector
      const r = Math.sqrt(-2 * Math.log(1 - U())), th = 2 * Math.PI * U();
      return r * Math.cos(th);
    });
    const n = Math.hypot(...g);
    for (let k = 0; k < 4; ++k) q[i + 3 + k] = g[k] / n;
  }
  const rootDof = new Set();
  for (let d = 0; d < nv; ++d) {
    // joint rates within +-0.5 rad/s: from angles within +-0.5 rad no Euler joint's middle angle
    // reaches its gimbal lock (+-pi/2) before the reset at 1 s (at +-1 rad/s one of 100 humans
    // did, at t = 0.81 s, and our step stops at the non-finite state it gives)
    v[d] = qIndex[d] >= 0 ? u(-0.5, 0.5) : u(-1, 1);
    if (qIndex[d] >= 0) {
      q[qIndex[d]] = u(-0.5, 0.5);
      tau[d] = u(-10, 10);
    } else {
      rootDof.add(d);
    }
  }
  sim.setState(q, v);
  for (let d = 0; d < nv; ++d) if (!rootDof.has(d)) sim.setControl(d, 'torque', tau[d]);

  // our world poses (7 per body) at the start state
  const L = sim.frameLayout();
  const frame = () => new Float64Array(ours.HEAPF64.buffer, sim.frame(), L.length).slice();
  const f0 = frame();
  const pose = (b) => f0.subarray(L.poses + 7 * b, L.poses + 7 * b + 7);

  // MuJoCo
  const m = mj.MjModel.from_xml_string(mjcfOf(model));
  const D = mj.mjtDisableBit;
  m.opt.disableflags = D.mjDSBL_CONSTRAINT.value | D.mjDSBL_CONTACT.value | D.mjDSBL_LIMIT.value | D.mjDSBL_EQUALITY.value |
    D.mjDSBL_FRICTIONLOSS.value | D.mjDSBL_SPRING.value | D.mjDSBL_DAMPER.value | D.mjDSBL_ACTUATION.value;
  m.opt.integrator = integrator === 'rk4' ? mj.mjtIntegrator.mjINT_RK4.value : mj.mjtIntegrator.mjINT_EULER.value;
  m.opt.timestep = DT;
  const d = new mj.MjData(m);
  if (m.nv !== nv) throw new Error(`MuJoCo nv = ${m.nv}, ours ${nv}`);
  const JOINT = mj.mjtObj.mjOBJ_JOINT.value, BODY = mj.mjtObj.mjOBJ_BODY.value, XBODY = mj.mjtObj.mjOBJ_XBODY.value;
  const qposadr = m.jnt_qposadr, dofadr = m.jnt_dofadr;
  const qpos = d.qpos, qvel = d.qvel, qfrc = d.qfrc_applied;
  const vmap = []; // [our dof, MuJoCo dof] of scalar DOFs
  for (let k = 0; k < nv; ++k) {
    if (rootDof.has(k)) continue;
    const id = mj.mj_name2id(m, JOINT, dofNames[k]);
    if (id < 0) throw new Error(`MuJoCo: no joint ${dofNames[k]}`);
    qpos[qposadr[id]] = q[qIndex[k]];
    qvel[dofadr[id]] = v[k];
    qfrc[dofadr[id]] = tau[k];
    vmap.push([k, dofadr[id]]);
  }
  const rootMap = roots.map((b, h) => {
    const id = mj.mj_name2id(m, JOINT, model.bodies[b].joint.name);
    if (id < 0) throw new Error(`MuJoCo: no free joint ${model.bodies[b].joint.name}`);
    const p = pose(b), R = matrixOfQuat(p.subarray(3, 7));
    const qa = qposadr[id], va = dofadr[id];
    for (let k = 0; k < 3; ++k) qpos[qa + k] = p[k];
    qpos[qa + 3] = p[6]; // w
    for (let k = 0; k < 3; ++k) qpos[qa + 4 + k] = p[3 + k];
    const vd = sim.humanRange(h).firstDof; // the root's DOFs come first in each human
    if (sim.humanRange(h).firstBody !== b) throw new Error(`human ${h}: root body ${b} is not its first body`);
    const w = [v[vd], v[vd + 1], v[vd + 2]], vb = [v[vd + 3], v[vd + 4], v[vd + 5]];
    const vw = mul(R, vb);
    for (let k = 0; k < 3; ++k) {
      qvel[va + k] = vw[k];
      qvel[va + 3 + k] = w[k];
      qfrc[va + k] = qfrc[va + 3 + k] = 0;
    }
    return { b, vd, va, R, w, vb };
  });
  const qpos0 = Float64Array.from(qpos), qvel0 = Float64Array.from(qvel);

  // check: kinematics and the first step's accelerations
  mj.mj_forward(m, d);
  let e2 = 0, n2 = 0;
  const xpos = d.xpos;
  for (let b = 0; b < nb; ++b) {
    const id = mj.mj_name2id(m, BODY, model.bodies[b].name);
    const p = pose(b);
    for (let k = 0; k < 3; ++k) {
      e2 += (xpos[3 * id + k] - p[k]) ** 2;
      n2 += p[k] ** 2;
    }
  }
  const poseDiff = Math.sqrt(e2 / n2);
  // velocities of every body origin (world): the joint rates and the free-joint velocity map
  let ev = 0, nvel = 0;
  const res = new mj.DoubleBuffer(6); // (its README shows new DoubleBuffer([...]) and getView(): the API has a size and GetView())
  for (let b = 0; b < nb; ++b) {
    const id = mj.mj_name2id(m, BODY, model.bodies[b].name);
    mj.mj_objectVelocity(m, d, XBODY, id, res, 0); // [w; v] of the body frame's origin (XBODY; BODY: the CoM), world
    const vm = res.GetView(), vo = sim.bodyPoint(b, [0, 0, 0]);
    for (let k = 0; k < 3; ++k) {
      ev += (vm[3 + k] - vo[3 + k]) ** 2;
      nvel += vo[3 + k] ** 2;
    }
  }
  res.delete();
  const velDiff = Math.sqrt(ev / nvel);
  const qacc = d.qacc;
  const aMj = new Float64Array(nv);
  for (const [k, a] of vmap) aMj[k] = qacc[a];
  for (const r of rootMap) {
    const pdd = [qacc[r.va], qacc[r.va + 1], qacc[r.va + 2]];
    const wd = [qacc[r.va + 3], qacc[r.va + 4], qacc[r.va + 5]];
    const vbd = mulT(r.R, pdd).map((x, k) => x - cross(r.w, r.vb)[k]);
    for (let k = 0; k < 3; ++k) {
      aMj[r.vd + k] = wd[k];
      aMj[r.vd + 3 + k] = vbd[k];
    }
  }
  sim.step(1);
  const f1 = frame();
  const aOurs = f1.subarray(L.qdd, L.qdd + nv);
  let ea = 0, na = 0;
  for (let k = 0; k < nv; ++k) {
    ea += (aOurs[k] - aMj[k]) ** 2;
    na += aOurs[k] ** 2;
  }
  const accelDiff = Math.sqrt(ea / na);
  sim.reset();
  if (!(poseDiff <= AGREE && velDiff <= AGREE && accelDiff <= AGREE))
    throw new Error(`ours and MuJoCo disagree: body positions ${poseDiff.toExponential(2)}, velocities ${velDiff.toExponential(2)}, ` +
      `accelerations ${accelDiff.toExponential(2)} (relative; limit ${AGREE})`);

  // Timed from the same state with the torques set to zero (still torque controls in ours,
  // still qfrc_applied in MuJoCo): constant torques of 10 N m on a hand spin it up to a
  // gimbal lock within 0.1 s, and the cost of a step does not depend on the torque values.
  for (let k = 0; k < nv; ++k) if (!rootDof.has(k)) sim.setControl(k, 'torque', 0);
  for (const [, a] of vmap) d.qfrc_applied[a] = 0;
  let ns = 0, nm = 0;
  const resetMj = () => {
    d.qpos.set(qpos0);
    d.qvel.set(qvel0);
    d.time = 0;
  };
  resetMj();
  return {
    nv, poseDiff, velDiff, accelDiff,
    ours: () => {
      sim.step(1);
      if (++ns === RESET_EVERY) { sim.reset(); ns = 0; }
    },
    mujoco: () => {
      mj.mj_step(m, d);
      if (++nm === RESET_EVERY) { resetMj(); nm = 0; }
    },
    free: () => { sim.delete(); d.delete(); m.delete(); },
  };
}

// ---- timing ------------------------------------------------------------------------------------
const cpu = () => { const u = process.cpuUsage(); return (u.user + u.system) * 1e-6; };
function batch(run, calls) {
  const w0 = performance.now(), c0 = cpu();
  for (let i = 0; i < calls; ++i) run();
  return { cpu: cpu() - c0, wall: (performance.now() - w0) / 1000 };
}
// An engine's first case warms up longer: until V8 has optimised the module's code it runs
// baseline (Liftoff) code and compiles on background threads, whose CPU time process.cpuUsage()
// counts; with --quick's 20 ms one CI run timed our first case at 9x its steady cost.
const FIRST_WARMUP_S = 0.3;
const warmed = new Set();
function calibrate(run, engine) {
  const warmup = warmed.has(engine) ? WARMUP_S : Math.max(WARMUP_S, FIRST_WARMUP_S);
  warmed.add(engine);
  for (const w0 = performance.now(); performance.now() - w0 < warmup * 1000;) run();
  let calls = 1;
  for (;;) {
    const t = batch(run, calls).cpu;
    if (t >= BATCH_S || calls >= 1 << 26) return calls;
    calls = t <= 0 ? calls * 16 : Math.max(calls * 2, Math.ceil((calls * 1.2 * BATCH_S) / t));
  }
}
const median = (a) => [...a].sort((x, y) => x - y)[a.length >> 1];

const ours = await import(pathToFileURL(path.join(WASM_DIR, 'anthrodyn.mjs')).href).then((mod) =>
  mod.default({ wasmBinary: fs.readFileSync(path.join(WASM_DIR, 'anthrodyn.wasm')) }));
const mj = await loadMujoco();
const mjVersion = mj.mj_versionString();
let failures = 0;
for (const integrator of ['euler', 'rk4']) {
  for (const K of HUMANS) {
    const name = integrator === 'euler' ? 'Step_Euler' : 'Step_RK4';
    let c;
    try {
      c = setUp(ours, mj, K, integrator);
    } catch (e) {
      console.log(JSON.stringify({ label: 'mujoco_wasm', case: name, K, error: String(e.message || e) }));
      ++failures;
      continue;
    }
    const calls = { ours: calibrate(c.ours, 'ours'), mujoco: calibrate(c.mujoco, 'mujoco') };
    const t = { ours: [], mujoco: [] };
    for (let k = 0; k < BATCHES; ++k) {
      for (const e of ['ours', 'mujoco']) {
        const r = batch(c[e], calls[e]);
        t[e].push({ ns: (r.cpu * 1e9) / calls[e], wall: (r.wall * 1e9) / calls[e] });
      }
    }
    const out = {};
    for (const e of ['ours', 'mujoco']) {
      const ns = t[e].map((x) => x.ns), wall = t[e].map((x) => x.wall);
      out[e] = { ns: median(ns), min: Math.min(...ns), wall: median(wall) };
      console.log(JSON.stringify({
        label: e === 'ours' ? 'wasm_ours' : 'wasm_mujoco', case: name, K, dof: c.nv,
        ns: +out[e].ns.toFixed(1), min_ns: +out[e].min.toFixed(1), wall_ns: +out[e].wall.toFixed(1),
        ns_per_human: +(out[e].ns / K).toFixed(1), batches: BATCHES, calls: calls[e],
        ...(e === 'mujoco' ? { version: mjVersion } : {}),
      }));
    }
    console.log(JSON.stringify({
      label: 'mujoco_wasm', case: name, K, dof: c.nv, ratio: +(out.ours.ns / out.mujoco.ns).toFixed(3),
      wall_ratio: +(out.ours.wall / out.mujoco.wall).toFixed(3),
      pose_rel_diff: +c.poseDiff.toExponential(2), vel_rel_diff: +c.velDiff.toExponential(2),
      accel_rel_diff: +c.accelDiff.toExponential(2),
    }));
    c.free();
  }
}
process.exit(failures ? 1 : 0);
