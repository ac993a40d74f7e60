// The wasm module's API: scene building, controls, the frame buffer, and that bad calls
// throw JavaScript Errors carrying the C++ message (never a crash or a silent read).
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { loadModule } from './load.mjs';

let M;
before(async () => { M = await loadModule(); });

function throwsWith(fn, pattern) {
  assert.throws(fn, (e) => {
    assert.ok(e instanceof Error, `expected an Error, got ${e}`);
    assert.match(e.message, pattern);
    return true;
  });
}

test('one default human: 16 bodies, 39 DOF, named h0/...', () => {
  const s = new M.Simulation();
  assert.equal(s.humanCount(), 1);
  assert.equal(s.nbodies(), 16);
  assert.equal(s.nv(), 39);
  assert.equal(s.nq(), 40);
  assert.ok(s.dofNames().includes('h0/r_knee_flexion'));
  assert.deepEqual(s.human(0), { sex: 'male', age: 30, height: 1.75, mass: 75, population: 'default' });
  const masses = s.bodyMasses();
  assert.ok(Math.abs(masses.reduce((a, b) => a + b, 0) - 75) < 1e-9);
  assert.equal(s.visuals().filter((v) => v.present).length, 16);
  s.delete();
});

test('frame buffer: one call fills time, energy, poses, q, v; views over HEAPF64', () => {
  const s = new M.Simulation();
  const L = s.frameLayout();
  assert.equal(L.length, L.jointForces + 6 * s.nbodies());
  s.step(10);
  const ptr = s.frame();
  assert.equal(ptr % 8, 0);
  const f = new Float64Array(M.HEAPF64.buffer, ptr, L.length);
  assert.ok(Math.abs(f[L.time] - 0.01) < 1e-12);
  assert.ok(Math.abs(f[L.energy] - (f[L.kinetic] + f[L.potential])) < 1e-9);
  assert.deepEqual(Array.from(f.subarray(L.q, L.q + s.nq())), Array.from(s.q()));
  assert.deepEqual(Array.from(f.subarray(L.v, L.v + s.nv())), Array.from(s.v()));
  // poses: unit quaternions; the view from frameView() is the same memory
  for (let b = 0; b < s.nbodies(); ++b) {
    const o = L.poses + 7 * b;
    assert.ok(Math.abs(Math.hypot(f[o + 3], f[o + 4], f[o + 5], f[o + 6]) - 1) < 1e-9);
  }
  const view = s.frameView();
  assert.equal(view.byteOffset, ptr);
  assert.equal(view[L.time], f[L.time]);
  s.delete();
});

test('frame views are re-taken after memory growth; 100 humans give 3900 DOF', () => {
  const s = new M.Simulation();
  s.frame();
  const old = s.frameView();
  const oldBuffer = M.HEAPF64.buffer;
  s.setHumanCount(100); // grows the heap: the old ArrayBuffer is detached
  assert.equal(s.nv(), 3900);
  assert.equal(s.nbodies(), 1600);
  s.step(1);
  const ptr = s.frame();
  const L = s.frameLayout();
  if (M.HEAPF64.buffer !== oldBuffer) assert.equal(old.length, 0, 'a view from before growth is detached');
  const f = new Float64Array(M.HEAPF64.buffer, ptr, L.length);
  assert.ok(Math.abs(f[L.time] - 0.001) < 1e-15);
  assert.equal(s.frameView()[L.time], f[L.time]);
  s.delete();
});

test('free fall: the centre of mass falls g t^2 / 2 and energy is conserved', () => {
  const s = new M.Simulation();
  assert.equal(s.groundEnabled(), true); // a new scene stands on the ground ...
  s.setGroundEnabled(false); // ... which would stop the fall
  assert.equal(s.groundEnabled(), false);
  const L = s.frameLayout();
  let f = s.frameView();
  s.frame();
  f = s.frameView();
  const z0 = f[L.com + 2], e0 = f[L.energy];
  s.step(500);
  s.frame();
  f = s.frameView();
  const t = f[L.time];
  assert.ok(Math.abs(f[L.com + 2] - (z0 - 0.5 * 9.81 * t * t)) < 1e-6, `com z ${f[L.com + 2]}`);
  assert.ok(Math.abs(f[L.energy] - e0) < 1e-6 * Math.abs(e0) + 1e-6);
  s.delete();
});

test('ground: a limp human collapses onto the floor, not through it', () => {
  const s = new M.Simulation();
  const L = s.frameLayout();
  s.frame();
  const z0 = s.frameView()[L.com + 2];
  s.step(1000); // 1 s: without the ground the CoM would be 4.9 m lower
  s.frame();
  const z = s.frameView()[L.com + 2];
  assert.ok(z > 0.05 && z <= z0 + 1e-9, `com z ${z} (start ${z0})`);
  s.delete();
});

test('humans: add, remove, rebuild keep the other humans\' state and controls', () => {
  const s = new M.Simulation();
  s.setHumanCount(3);
  assert.equal(s.nv(), 117);
  const knee = 'h2/r_knee_flexion';
  s.setControl('h1/l_elbow_flexion', 'torque', 2.5);
  const q = s.q(), v = s.v();
  const r2 = s.humanRange(2);
  v[r2.firstDof + 2] = 0.7; // spin human 2 about z
  q[r2.firstQ + s.dofQIndex()[s.dofIndex(knee)] - r2.firstQ] = 0.4;
  s.setState(q, v);
  s.removeHuman(0);
  assert.equal(s.humanCount(), 2);
  // old human 1 is now human 0, old human 2 is human 1
  assert.equal(s.controlMode('h0/l_elbow_flexion'), 'torque');
  assert.equal(s.controlTarget('h0/l_elbow_flexion'), 2.5);
  const r1 = s.humanRange(1);
  assert.equal(s.v()[r1.firstDof + 2], 0.7);
  assert.equal(s.q()[s.dofQIndex()[s.dofIndex('h1/r_knee_flexion')]], 0.4);
  s.setHuman(1, { sex: 'female', height: 1.6, mass: 55 });
  assert.equal(s.human(1).sex, 'female');
  assert.equal(s.v()[s.humanRange(1).firstDof + 2], 0.7, 'rebuilt human keeps its joint state');
  const idx = s.addHuman({ age: 10, height: 1.4, mass: 32, population: 'children' });
  assert.equal(idx, 2);
  assert.equal(s.nv(), 117);
  assert.equal(s.controlMode('h0/l_elbow_flexion'), 'torque');
  s.setHumanCount(10);
  assert.equal(s.nv(), 390);
  s.delete();
});

test('controls: modes, targets, lock and unlock change the active DOF count', () => {
  const s = new M.Simulation();
  s.setControl('h0/r_knee_flexion', 'torque', 3);
  assert.equal(s.controlMode('h0/r_knee_flexion'), 'torque');
  assert.equal(s.controlTarget(s.dofIndex('h0/r_knee_flexion')), 3);
  s.step(5);
  assert.ok(s.v()[s.dofIndex('h0/r_knee_flexion')] !== 0);
  for (const m of ['free', 'torque', 'velocity', 'acceleration', 'angle']) {
    s.setControl('h0/l_knee_flexion', m, 0.1);
    assert.equal(s.controlMode('h0/l_knee_flexion'), m);
  }
  s.lock('h0/r_elbow_flexion');
  assert.ok(s.isLocked('h0/r_elbow_flexion'));
  assert.equal(s.activeDofs(), 38);
  s.unlock('h0/r_elbow_flexion');
  assert.equal(s.activeDofs(), 39);
  assert.equal(s.controlModes().length, 39);
  s.delete();
});

test('settings: algorithm, integrator, dt round-trip; bad values throw with the message', () => {
  const s = new M.Simulation();
  s.setIntegrator('euler');
  assert.equal(s.integrator(), 'euler');
  s.setTimeStep(0.002);
  assert.equal(s.timeStep(), 0.002);
  s.setAlgorithm('aba');
  assert.equal(s.algorithm(), 'aba');
  throwsWith(() => s.setIntegrator('verlet'), /verlet/);
  throwsWith(() => s.setAlgorithm('magic'), /magic/);
  throwsWith(() => s.setTimeStep(-1), /dt|time step|-1/i);
  throwsWith(() => s.setTimeStep(NaN), /dt/);
  s.delete();
});

test('external force at a body point changes that body\'s velocity', () => {
  const s = new M.Simulation();
  const hand = s.bodyNames().indexOf('h0/r_hand');
  assert.ok(hand > 0);
  s.setExternalForce(hand, [0, 0, -0.05], [0, 50, 0]);
  s.step(20);
  const p = s.bodyPoint(hand, [0, 0, 0]);
  assert.ok(p[4] > 0.01, `hand vy = ${p[4]}`);
  s.clearExternalForces();
  s.delete();
});

test('bad calls throw Errors naming the problem', () => {
  const s = new M.Simulation();
  throwsWith(() => s.human(5), /human index = 5: must be an integer index in \[0, 1\)/);
  throwsWith(() => s.removeHuman(1), /human index = 1/);
  throwsWith(() => s.removeHuman(0), /last human/);
  throwsWith(() => s.humanRange(-1), /human index = -1/);
  throwsWith(() => s.setHuman(0, { height: NaN }), /height/);
  throwsWith(() => s.setHumans([{ height: NaN }]), /height/);
  throwsWith(() => s.setHuman(0, { height: 'tall' }), /height = "tall": must be a number/);
  throwsWith(() => s.setHuman(0, { sex: 'robot' }), /robot/);
  throwsWith(() => s.setHumanCount(101), /\[1, 100\]/);
  throwsWith(() => s.setHumanCount(0), /\[1, 100\]/);
  throwsWith(() => s.setControl('h0/no_such_dof', 'free', 0), /no_such_dof/);
  throwsWith(() => s.controlMode('nope'), /nope/);
  throwsWith(() => s.setControl(39, 'free', 0), /DOF index = 39: must be an integer index in \[0, 39\)/);
  throwsWith(() => s.setControl(1.5, 'free', 0), /DOF index = 1.5/);
  throwsWith(() => s.setControl(0, 'spin', 0), /spin/);
  throwsWith(() => s.setControl('h0/r_knee_flexion', 'torque', NaN), /target/);
  throwsWith(() => s.lock('h0/pelvis_wx'), /free joint|locked/);
  throwsWith(() => s.dofIndex('h9/r_knee_flexion'), /h9\/r_knee_flexion/);
  throwsWith(() => s.setExternalForce(16, [0, 0, 0], [1, 0, 0]), /body index = 16/);
  throwsWith(() => s.setExternalForce(0, [0, 0], [1, 0, 0]), /point.*3/);
  throwsWith(() => s.bodyPoint(-2, [0, 0, 0]), /body index = -2/);
  throwsWith(() => s.humanOfBody(99), /body index = 99/);
  throwsWith(() => s.setState([1, 2, 3], s.v()), /q has 3 entries: expected 40/);
  const q = s.q();
  q[5] = NaN;
  throwsWith(() => s.setState(q, s.v()), /q/);
  throwsWith(() => s.step(-1), /step count/);
  throwsWith(() => s.runScenario('moonwalk'), /moonwalk/);
  throwsWith(() => s.forwardDynamics(s.q(), s.v(), s.v(), 'magic'), /magic/);
  // the simulation is still usable after all of that
  s.step(3);
  assert.ok(Math.abs(s.time() - 0.003) < 1e-12);
  s.delete();
});

test('forwardDynamics: the three core methods agree on a moving, driven human', () => {
  const s = new M.Simulation();
  const q = s.q(), v = s.v(), tau = new Float64Array(s.nv());
  const qi = s.dofQIndex();
  for (let d = 0; d < s.nv(); ++d) {
    v[d] = 0.3 * Math.sin(1.7 * d + 0.2);
    tau[d] = d < 6 ? 0 : 5 * Math.cos(0.9 * d);
    if (qi[d] >= 0) q[qi[d]] = 0.2 * Math.sin(0.7 * d);
  }
  const a = s.forwardDynamics(q, v, tau, 'aba');
  const norm = (x) => Math.hypot(...x);
  assert.ok(norm(a) > 1, `|qdd| = ${norm(a)}: the case is not trivial`);
  for (const method of ['crba', 'lagrange']) {
    const b = s.forwardDynamics(q, v, tau, method);
    const diff = norm(a.map((x, i) => x - b[i])) / Math.max(1, norm(a), norm(b));
    assert.ok(diff < 1e-9, `${method} vs aba: relative difference ${diff}`);
  }
  throwsWith(() => s.forwardDynamics(q, v, tau, 'featherstone'), /featherstone/);
  s.delete();
});

test('scenario presets: the five core presets run for the current number of humans', () => {
  const names = M.scenarioNames();
  for (const n of ['free', 'freefall', 'astronaut', 'somersault', 'twist']) assert.ok(names.includes(n), n);
  const s = new M.Simulation();
  s.setHumanCount(2);
  for (const n of names) {
    s.runScenario(n);
    assert.equal(s.scenario(), n);
    assert.equal(s.nv(), 78);
    assert.ok(M.scenarioDescription(n).length > 10);
    s.step(20);
    assert.ok(Number.isFinite(s.frameView()[s.frameLayout().energy]));
  }
  // astronaut: weightless with zero angular momentum; arms driven, the rest locked
  s.runScenario('astronaut');
  assert.ok(s.activeDofs() < 78);
  s.step(200);
  s.frame();
  const f = s.frameView(), L = s.frameLayout();
  assert.ok(Math.hypot(f[L.momentum], f[L.momentum + 1], f[L.momentum + 2]) < 1e-6);
  // a rebuild after a preset keeps running
  s.setHuman(1, { height: 1.6, mass: 60 });
  assert.equal(s.scenario(), 'custom');
  s.step(5);
  throwsWith(() => s.runScenario('moonwalk'), /moonwalk/);
  throwsWith(() => M.scenarioDescription('moonwalk'), /moonwalk/);
  s.delete();
});

test('controlTargets: every DOF\'s controlTarget in one array (locked DOFs: the locked value)', () => {
  const s = new M.Simulation();
  s.setControl('h0/r_knee_flexion', 'torque', 3.5);
  s.setControl('h0/l_knee_flexion', 'angle', 0.4);
  const q = s.q();
  q[s.dofQIndex()[s.dofIndex('h0/r_elbow_flexion')]] = 0.7;
  s.setState(q, s.v());
  s.lock('h0/r_elbow_flexion');
  const t = s.controlTargets();
  assert.ok(t instanceof Float64Array);
  assert.equal(t.length, 39);
  for (let d = 0; d < 39; ++d) assert.equal(t[d], s.controlTarget(d), `DOF ${d}`);
  assert.equal(t[s.dofIndex('h0/r_knee_flexion')], 3.5);
  assert.equal(t[s.dofIndex('h0/r_elbow_flexion')], 0.7);
  s.delete();
});

test('modelJson: the scene model as the core\'s JSON model file', () => {
  const s = new M.Simulation();
  s.setHumanCount(2);
  const j = JSON.parse(s.modelJson());
  assert.equal(j.format, 'anthrodyn-model');
  assert.equal(j.bodies.length, 32);
  assert.deepEqual(j.bodies.map((b) => b.name), s.bodyNames());
  assert.equal(j.bodies[0].joint.type, 'free');
  assert.equal(j.bodies[0].parent, null);
  assert.equal(j.bodies[16].parent, null, 'human 1 is its own tree');
  const masses = s.bodyMasses();
  j.bodies.forEach((b, i) => assert.equal(b.mass, masses[i], b.name));
  assert.deepEqual(j.gravity, [0, 0, -9.81]);
  s.delete();
});
