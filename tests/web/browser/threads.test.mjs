// The threaded module (wasm/CMakeLists.txt anthrodyn_wasm_mt; docs/web.md "Threads") in
// headless Chromium: a page served with COOP/COEP is crossOriginIsolated and its physics
// worker loads anthrodyn-mt with threads; a step on threads gives the single-threaded
// module's state bit for bit; a plain page asked for threads says why it cannot.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openApp, until } from './helpers.mjs';

let plain, isolated;
before(async () => {
  plain = await start();
  isolated = await start({ isolated: true });
});
after(async () => {
  await plain?.close();
  await isolated?.close();
});

/// A page that is expected not to start (no wait for the app to be ready).
async function openFailing(env, query) {
  const page = await env.context.newPage();
  await page.goto(env.url + query);
  await until(page, () => !document.getElementById('error').hidden);
  return page;
}

/// 4 humans of the stand preset (hybrid dynamics on the ground), 60 single steps in the
/// worker; returns q and the threads the worker reports.
async function standSteps(page) {
  return page.evaluate(async () => {
    const a = window.anthrodyn, b = a.bridge;
    a.play(false);
    await b.callWith({ reframe: true }, 'setHumans', [{}, {}, {}, {}]);
    await b.callWith({ reframe: true }, 'runScenario', 'stand');
    for (let k = 0; k < 60; ++k) await b.step();
    await a.settled();
    return { q: Array.from(await b.call('q')), threads: b.state.settings.threads, time: b.state.time };
  });
}

test('a COOP/COEP page runs the threaded module; its steps equal the default module\'s bit for bit', async () => {
  const one = await openApp(plain);
  const two = await openApp(isolated, '?threads=2');
  assert.equal(await one.page.evaluate(() => self.crossOriginIsolated), false);
  assert.equal(await two.page.evaluate(() => self.crossOriginIsolated), true);
  const a = await standSteps(one.page), b = await standSteps(two.page);
  assert.equal(a.threads, 1);
  assert.equal(b.threads, 2);
  assert.ok(Math.abs(a.time - 0.06) < 1e-9, `time ${a.time}`);
  assert.equal(a.q.length, b.q.length);
  for (let k = 0; k < a.q.length; ++k) assert.equal(b.q[k], a.q[k], `q[${k}]`);
  await until(two.page, () => /2 threads/.test(document.getElementById('hud').textContent));
  assert.deepEqual(one.errors, []);
  assert.deepEqual(two.errors, []);
  await one.page.close();
  await two.page.close();
});

test('back-to-back scene rebuilds on threads keep their threads (each rebuild briefly holds two pools)', async () => {
  const { page, errors } = await openApp(isolated, '?threads=2');
  const r = await page.evaluate(async () => {
    const b = window.anthrodyn.bridge;
    const sent = [];
    for (let k = 0; k < 9; ++k) // posted without waiting: the worker takes them one after another
      sent.push(b.callWith({ reframe: true }, k % 3 === 2 ? 'runScenario' : 'setHumanCount', k % 3 === 2 ? 'stand' : 2 + k)
        .then(() => 'ok', (e) => String(e.message || e)));
    const out = await Promise.all(sent);
    await window.anthrodyn.settled();
    return { out, threads: b.state.settings.threads, humans: b.model.humans };
  });
  assert.deepEqual(r.out, Array(9).fill('ok'));
  assert.equal(r.threads, 2);
  assert.equal(r.humans, 9); // (the last setHumanCount: 2 + 7)
  assert.deepEqual(errors, []);
  await page.close();
});

test('without COOP/COEP, ?threads=2 gives an error that says what is needed', async () => {
  const page = await openFailing(plain, '?threads=2');
  const text = await page.locator('#error').textContent();
  assert.match(text, /threads=2: threads need a page served with COOP\/COEP headers/);
  await page.close();
});

test('?threads=0 and ?threads=x are refused by name', async () => {
  for (const bad of ['0', 'x', '1.5']) {
    const page = await openFailing(isolated, `?threads=${bad}`);
    assert.match(await page.locator('#error').textContent(), new RegExp(`\\?threads=${bad.replace('.', '\\.')}: must be a whole number in \\[1, 64\\]`));
    await page.close();
  }
});
