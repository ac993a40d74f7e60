// The module's motion-capture binding (Mocap): BVH text in, per-frame q, torques, foot ground
// reactions and the residual left at the pelvis out through one buffer; malformed text throws
// an Error naming the line.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { loadModule, ROOT } from './load.mjs';

let M;
let walk;
before(async () => {
  M = await loadModule();
  walk = fs.readFileSync(path.join(ROOT, 'data', 'mocap', 'cmu_02_01_walk.bvh'), 'utf8');
});

function throwsWith(fn, pattern) {
  assert.throws(fn, (e) => {
    assert.ok(e instanceof Error, `expected an Error, got ${e}`);
    assert.match(e.message, pattern);
    return true;
  });
}

test('CMU walk: 344 file frames at 120 Hz, the leading reference frame trimmed', () => {
  const mc = new M.Mocap(walk, { sex: 'male', age: 30, height: 1.75, mass: 75 });
  assert.equal(mc.fileFrameCount(), 344);
  assert.equal(mc.firstFrame(), 1);
  assert.equal(mc.frameCount(), 344 - mc.firstFrame());
  assert.ok(Math.abs(mc.frameTime() - 1 / 120) < 1e-6);
  assert.equal(mc.nq(), 40);
  assert.equal(mc.nv(), 39);
  assert.equal(mc.nbodies(), 16);
  assert.equal(mc.unit(), 'cmu');
  assert.ok(mc.unitInferred());
  assert.ok(Math.abs(mc.bodyWeight() - 75 * 9.81) < 1e-9);
  assert.ok(mc.dofNames().includes('r_knee_flexion'));
  assert.ok(mc.interiorBegin() > 0 && mc.interiorEnd() < mc.frameCount() && mc.interiorBegin() < mc.interiorEnd());
  mc.delete();
});

test('one buffer: blocks as the layout says, all finite (but unloaded feet\'s CoP); view and pointer agree', () => {
  const mc = new M.Mocap(walk, {}, 'auto');
  const N = mc.frameCount(), nq = mc.nq(), nv = mc.nv(), nb = mc.nbodies();
  const L = mc.layout();
  assert.equal(L.qStride, nq);
  assert.equal(L.tauStride, nv);
  assert.equal(L.posesStride, 7 * nb);
  assert.equal(L.length, mc.dataLength());
  assert.equal(L.length, L.poses + N * 7 * nb);
  const d = mc.data();
  assert.equal(d.length, L.length);
  const viaHeap = new Float64Array(M.HEAPF64.buffer, mc.dataPointer(), mc.dataLength());
  assert.equal(viaHeap[L.tau + 5 * nv + 20], d[L.tau + 5 * nv + 20]);
  // all finite but the centres of pressure of unloaded feet (NaN by design: checked below)
  const copEnd = L.footCop + N * L.footCopStride;
  assert.ok(d.every((x, i) => Number.isFinite(x) || (i >= L.footCop && i < copEnd && Number.isNaN(x))),
    'non-finite value in the results');
  // joint torques are not all zero, and the peak is of human size
  let peak = 0;
  for (let k = mc.interiorBegin(); k < mc.interiorEnd(); ++k)
    for (let j = 6; j < nv; ++j) peak = Math.max(peak, Math.abs(d[L.tau + k * nv + j]));
  assert.ok(peak > 10 && peak < 1000, `peak joint torque ${peak} N m`);
  // root quaternion of every frame is unit; the pelvis pose is the root's q (its position
  // shifted by the free joint's fixed offset in z, the same for every frame)
  const dz = d[L.poses + 2] - d[L.q + 2];
  assert.ok(dz > 0.5 && dz < 1.5, `pelvis offset ${dz} m`);
  for (let k = 0; k < N; ++k) {
    const o = L.q + k * nq, p = L.poses + k * 7 * nb;
    assert.ok(Math.abs(Math.hypot(d[o + 3], d[o + 4], d[o + 5], d[o + 6]) - 1) < 1e-9);
    assert.ok(Math.abs(d[p] - d[o]) < 1e-12 && Math.abs(d[p + 1] - d[o + 1]) < 1e-12);
    assert.ok(Math.abs(d[p + 2] - d[o + 2] - dz) < 1e-12);
    for (let c = 3; c < 7; ++c) assert.ok(Math.abs(d[p + c] - d[o + c]) < 1e-9);
  }
  // the clip moves: the pelvis travels more than a metre (a walk)
  const dx = d[L.q + (N - 1) * nq] - d[L.q], dy = d[L.q + (N - 1) * nq + 1] - d[L.q + 1];
  assert.ok(Math.hypot(dx, dy) > 1, `pelvis travels ${Math.hypot(dx, dy)} m`);
  mc.delete();
});

test('walking: mean vertical external force within 20% of body weight over interior frames', () => {
  const mc = new M.Mocap(walk, { mass: 60, height: 1.65, sex: 'female' });
  const d = mc.data();
  const L = mc.layout();
  let sum = 0, n = 0, sumX = 0;
  for (let k = mc.interiorBegin(); k < mc.interiorEnd(); ++k) {
    sum += d[L.externalForce + 3 * k + 2];
    sumX += Math.abs(d[L.externalForce + 3 * k]);
    ++n;
  }
  const ratio = sum / n / mc.bodyWeight();
  assert.ok(Math.abs(ratio - 1) < 0.2, `mean Fz / body weight = ${ratio}`);
  assert.ok(sumX / n < 0.5 * mc.bodyWeight(), 'horizontal residual is a fraction of body weight');
  assert.equal(mc.human().mass, 60);
  mc.delete();
});

test('feet carry the walk: contact flags, foot forces summing with the pelvis residual to the external force', () => {
  const mc = new M.Mocap(walk, { sex: 'male', height: 1.75, mass: 70 });
  const d = mc.data(), L = mc.layout(), W = mc.bodyWeight();
  assert.equal(L.footForceStride, 6);
  assert.equal(L.footCopStride, 6);
  assert.equal(L.footContactStride, 2);
  assert.equal(L.footFreeMomentStride, 2);
  assert.equal(L.externalForceStride, 3);
  assert.ok(Number.isFinite(mc.floorHeight()) && Math.abs(mc.floorHeight()) < 0.1, `floor ${mc.floorHeight()}`);
  assert.match(mc.mapSummary(), /^from the skeleton: pelvis Hips/);
  let res2 = 0, n = 0, none = 0, both = 0;
  for (let k = mc.interiorBegin(); k < mc.interiorEnd(); ++k, ++n) {
    let c = 0;
    for (let f = 0; f < 2; ++f) {
      const contact = d[L.footContact + 2 * k + f];
      assert.ok(contact === 0 || contact === 1);
      c += contact;
      const fz = d[L.footForce + 6 * k + 3 * f + 2];
      if (!contact) assert.equal(fz, 0);
      else assert.ok(fz >= 0);
      const cop = d[L.footCop + 6 * k + 3 * f];
      assert.equal(Number.isNaN(cop), !(fz > 1e-9), `frame ${k}: CoP ${cop} with Fz ${fz}`);
    }
    none += c === 0;
    both += c === 2;
    // external = feet + what is left at the pelvis, component by component
    for (let a = 0; a < 3; ++a) {
      const feet = d[L.footForce + 6 * k + a] + d[L.footForce + 6 * k + 3 + a];
      assert.ok(Math.abs(d[L.externalForce + 3 * k + a] - feet - d[L.rootForce + 3 * k + a]) < 1e-6 * W);
    }
    res2 += d[L.rootForce + 3 * k] ** 2 + d[L.rootForce + 3 * k + 1] ** 2 + d[L.rootForce + 3 * k + 2] ** 2;
  }
  assert.equal(none, 0, 'a walk has a foot down in every frame');
  assert.ok(both > 0.1 * n && both < 0.5 * n, `double support in ${both} of ${n} frames`);
  const rms = Math.sqrt(res2 / n) / W;
  assert.ok(rms < 0.05, `residual at the pelvis RMS ${rms} W`);
  // torques per kg: the ankle's plantarflexion peak is of human size
  const ankle = mc.dofNames().indexOf('r_ankle_dorsiflexion');
  let peak = 0;
  for (let k = mc.interiorBegin(); k < mc.interiorEnd(); ++k) peak = Math.max(peak, -d[L.tau + k * L.tauStride + ankle] / mc.mass());
  assert.ok(peak > 1 && peak < 2.5, `ankle plantarflexion peak ${peak} N m/kg`);
  mc.delete();
});

test('malformed BVH throws an Error naming the line; bad unit and bad human are Errors too', () => {
  const bad = 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 x\n  CHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n';
  throwsWith(() => new M.Mocap(bad, {}), /line 4/);
  // a frame with too few values: the line of that frame
  const lines = walk.split('\n');
  const motion = lines.findIndex((l) => l.trim() === 'MOTION');
  lines[motion + 5] = '1 2 3';
  throwsWith(() => new M.Mocap(lines.join('\n'), {}, 'auto', 'walk.bvh'), new RegExp(`walk\\.bvh: line ${motion + 6}:.*values`));
  throwsWith(() => new M.Mocap('', {}), /line/);
  throwsWith(() => new M.Mocap(walk, {}, 'furlong'), /unit "furlong"/);
  throwsWith(() => new M.Mocap(walk, { height: NaN }), /height/);
});
