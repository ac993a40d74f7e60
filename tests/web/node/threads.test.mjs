// Threads (docs/web.md "Threads"): web/bridge.js physicsThreads, how many threads the page
// gives the physics step (from ?threads=, whether the page is crossOriginIsolated, the cores);
// and the default module, which has none and says so.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { MAX_THREADS, physicsThreads } from '../../../web/bridge.js';
import { loadModule } from './load.mjs';

test('the default module has no threads: setThreads(1) only, anything else refused by name', async () => {
  const M = await loadModule();
  assert.equal(M.Simulation.threadsAvailable(), false);
  const s = new M.Simulation();
  assert.equal(s.threads(), 1);
  s.setThreads(1);
  assert.throws(() => s.setThreads(2), /this build has no threads \(WebAssembly without -pthread\): threads must be 1, got 2/);
  for (const bad of [0, 65, 1.5, NaN, 'x', null])
    assert.throws(() => s.setThreads(bad), /threads/, `setThreads(${bad})`);
  assert.equal(s.threads(), 1);
  s.step(3); // still runs
  assert.ok(Math.abs(s.time() - 0.003) < 1e-12);
  s.delete();
});

test('a plain page runs one thread; an isolated one the cores, at most MAX_THREADS', () => {
  assert.equal(physicsThreads('', false, 8), 1);
  assert.equal(physicsThreads('', true, 2), 2);
  assert.equal(physicsThreads('', true, 16), MAX_THREADS);
  assert.equal(physicsThreads('', true, undefined), 1);
  assert.equal(physicsThreads('?scenario=stand', true, 3), 3);
});

test('?threads=N asks for N; 1 is always allowed', () => {
  assert.equal(physicsThreads('?threads=1', false, 8), 1);
  assert.equal(physicsThreads('?threads=3', true, 2), 3);
  assert.equal(physicsThreads('?threads=1', true, 8), 1);
});

test('bad ?threads values are refused by name', () => {
  for (const bad of ['0', '65', '-2', '1.5', 'x', ''])
    assert.throws(() => physicsThreads(`?threads=${bad}`, true, 4), new RegExp(`\\?threads=${bad.replace('.', '\\.')}: must be a whole number in \\[1, 64\\]`));
  assert.throws(() => physicsThreads('?threads=2', false, 4), /threads need a page served with COOP\/COEP headers/);
});
