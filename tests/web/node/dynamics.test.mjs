// The wasm build computes the same dynamics as the native build: forward dynamics (ABA and
// CRBA) and one Simulator step (Euler, RK4) on the same scenes and states, to 1e-12.
//
// The reference (ANTHRODYN_NATIVE_REFERENCE, by default build-webnative/native_reference.json)
// is written by tests/web/native_reference.cpp, built by scripts/web.sh test against the core
// of a native tree (scripts/test.sh: build/, x86-64-v3 where the machine runs it; else the
// portable build-webnative/). C++ is compiled in ISO mode, so neither build contracts a*b+c
// into an FMA. Tolerance: |wasm - native| <= 1e-12 * (1 + max|native|) per vector. Both builds
// run the same source; differences come only from compiler choices (operation order, SIMD
// width, libm), a few ulps amplified by the conditioning of the mass matrix (docs/web.md).
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { loadModule, ROOT } from './load.mjs';

const REF = process.env.ANTHRODYN_NATIVE_REFERENCE || path.join(ROOT, 'build-webnative', 'native_reference.json');
const TOL = 1e-12;

let M, ref;
before(async () => {
  M = await loadModule();
  if (!fs.existsSync(REF)) throw new Error(`no native reference ${REF}: run scripts/web.sh test (it builds it)`);
  ref = JSON.parse(fs.readFileSync(REF, 'utf8'));
});

function assertClose(actual, expected, what) {
  assert.equal(actual.length, expected.length, `${what}: length`);
  let scale = 0, err = 0, at = -1;
  for (let i = 0; i < expected.length; ++i) scale = Math.max(scale, Math.abs(expected[i]));
  for (let i = 0; i < expected.length; ++i) {
    const e = Math.abs(actual[i] - expected[i]);
    if (!(e <= err)) { err = e; at = i; }
  }
  assert.ok(err <= TOL * (1 + scale), `${what}: max error ${err} at [${at}] (scale ${scale}, tol ${TOL * (1 + scale)})`);
  return err / (1 + scale);
}

test('native reference present with scenes and cases', () => {
  assert.ok(ref.scenes.length >= 3);
  for (const s of ref.scenes) assert.ok(s.cases.length >= 1);
});

test('forward dynamics (ABA, CRBA) match the native build to 1e-12', () => {
  const sim = new M.Simulation();
  let worst = 0;
  for (const scene of ref.scenes) {
    sim.setHumans(scene.humans);
    assert.equal(sim.nv(), scene.nv);
    assert.deepEqual(sim.dofNames(), scene.dof_names);
    for (const [k, c] of scene.cases.entries()) {
      const a = sim.forwardDynamics(c.q, c.v, c.tau, 'aba');
      worst = Math.max(worst, assertClose(a, c.qdd_aba, `scene ${scene.humans.length} humans case ${k} ABA`));
      const b = sim.forwardDynamics(c.q, c.v, c.tau, 'crba');
      worst = Math.max(worst, assertClose(b, c.qdd_crba, `scene ${scene.humans.length} humans case ${k} CRBA`));
    }
  }
  console.log(`# worst relative difference wasm vs native (forward dynamics): ${worst.toExponential(2)}`);
  sim.delete();
});

test('one Simulator step (Euler, RK4) matches the native build to 1e-12', () => {
  const sim = new M.Simulation();
  const L = sim.frameLayout();
  let worst = 0;
  for (const scene of ref.scenes) {
    sim.setHumans(scene.humans);
    sim.setLimitsEnabled(false);
    sim.setGroundEnabled(false); // the reference is a bare native Simulator: no ground
    sim.setTimeStep(0.001);
    for (const [k, c] of scene.cases.entries()) {
      for (const integ of ['euler', 'rk4']) {
        const r = c[`sim_${integ}`];
        sim.setIntegrator(integ);
        sim.setState(c.q, c.v);
        sim.step(1);
        const ptr = sim.frame();
        const f = new Float64Array(M.HEAPF64.buffer, ptr, sim.frameLayout().length);
        const lay = sim.frameLayout();
        const what = `scene ${scene.humans.length} humans case ${k} ${integ}`;
        worst = Math.max(worst, assertClose(f.subarray(lay.qdd, lay.qdd + scene.nv), r.qdd, `${what} qdd`));
        worst = Math.max(worst, assertClose(f.subarray(lay.q, lay.q + scene.nq), r.q, `${what} q`));
        worst = Math.max(worst, assertClose(f.subarray(lay.v, lay.v + scene.nv), r.v, `${what} v`));
        assertClose([f[lay.kinetic], f[lay.potential]], [r.kinetic, r.potential], `${what} energy`);
      }
    }
  }
  void L;
  console.log(`# worst relative difference wasm vs native (simulator step): ${worst.toExponential(2)}`);
  sim.delete();
});
