// Motion-capture mode in the app: load a BVH through the file input, play it on the human
// over the floor with the feet's ground reactions as arrows, plot a chosen DOF's torque per kg
// and the feet's vertical forces; leave the mode back to the simulator.
// No timing assertions: every wait is for a state.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { start, openApp, until, ROOT } from './helpers.mjs';

const WALK = path.join(ROOT, 'data', 'mocap', 'cmu_02_01_walk.bvh');
const SHOT_DIR = path.join(ROOT, 'build-webtest');
let env;
before(async () => { env = await start(); fs.mkdirSync(SHOT_DIR, { recursive: true }); });
after(async () => { await env?.close(); });

const mocap = (page) => page.evaluate(() => window.anthrodyn.mocap());

test('load the CMU walk: it plays (frame index advances), torque and residual plots have the clip', async () => {
  const { page, errors } = await openApp(env);
  assert.equal((await mocap(page)).loaded, false);
  await page.setInputFiles('#bvh-file', WALK);
  await until(page, () => window.anthrodyn.mocap().active && window.anthrodyn.mocap().playing);
  const s0 = await mocap(page);
  assert.equal(s0.fileFrames, 344);
  assert.equal(s0.frames, 343); // the leading reference frame is trimmed by the core
  assert.equal(s0.torquePoints, s0.frames);
  assert.equal(s0.footPoints, s0.frames);
  assert.equal(s0.residualPoints, s0.frames);
  assert.ok(Math.abs(s0.meanFz - 1) < 0.2, `mean Fz/W ${s0.meanFz}`);
  assert.ok(s0.residualRms < 0.05, `residual at the pelvis RMS ${s0.residualRms} W`);
  assert.equal(s0.overlay, true); // the floor and the arrows are shown
  // a walk always has a foot down: at least one arrow, in every frame we look at
  await until(page, () => window.anthrodyn.mocap().arrows >= 1);
  assert.match(await page.locator('#mocap-plots .u-title').first().textContent(), /N m\/kg/);
  assert.match(await page.locator('#mocap-plots .u-title').nth(1).textContent(), /vertical ground reaction/);
  // the frame index moves on, twice (looping playback, so "changes" rather than "grows")
  const f0 = s0.frame;
  await until(page, (f) => window.anthrodyn.mocap().frame !== f, f0);
  const f1 = (await mocap(page)).frame;
  await until(page, (f) => window.anthrodyn.mocap().frame !== f, f1);
  await until(page, () => /mocap cmu_02_01_walk\.bvh: frame \d+\/344/.test(document.getElementById('hud').textContent));
  // the simulator did not run meanwhile
  assert.equal(await page.evaluate(() => window.anthrodyn.time()), 0);

  // choose another DOF for the torque plot
  const dof = page.locator('.lil-gui .controller').filter({ hasText: 'torque of DOF' }).locator('select');
  await dof.selectOption('l_hip_flexion');
  const s1 = await mocap(page);
  assert.equal(s1.dof, 'l_hip_flexion');
  assert.equal(s1.torquePoints, s1.frames);
  assert.match(await page.locator('#mocap-plots .u-title').first().textContent(), /l_hip_flexion/);
  fs.writeFileSync(path.join(SHOT_DIR, 'mocap.png'), await page.screenshot());

  // Space pauses the clip: the frame index stays
  await page.locator('canvas').first().hover({ position: { x: 5, y: 5 } });
  await page.keyboard.press('Space');
  await until(page, () => !window.anthrodyn.mocap().playing);
  const held = (await mocap(page)).frame;
  await page.waitForTimeout(300);
  assert.equal((await mocap(page)).frame, held);

  // leaving mocap mode returns to the simulator: Space runs the simulation again
  await page.locator('.lil-gui .controller').filter({ hasText: 'mocap mode' }).locator('input').uncheck();
  await until(page, () => !window.anthrodyn.mocap().active);
  assert.equal(await page.locator('#mocap-plots').isHidden(), true);
  assert.equal((await mocap(page)).overlay, false);
  await page.keyboard.press('Space');
  await until(page, () => window.anthrodyn.time() > 0.05);
  await until(page, () => /DOF 39\/39/.test(document.getElementById('hud').textContent));
  assert.deepEqual(errors, []);
  await page.close();
});

test('a malformed BVH shows the error banner naming the line; the app stays in the simulator', async () => {
  const { page } = await openApp(env);
  const bad = 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n}\nMOTION\nFrames: 0\nFrame Time: 0.01\n';
  await page.setInputFiles('#bvh-file', { name: 'bad.bvh', mimeType: 'text/plain', buffer: Buffer.from(bad) });
  await page.locator('#error').waitFor({ state: 'visible' });
  assert.match(await page.locator('#error').textContent(), /bad\.bvh: line 4/);
  const s = await mocap(page);
  assert.equal(s.loaded, false);
  assert.equal(s.active, false);
  await page.close();
});
