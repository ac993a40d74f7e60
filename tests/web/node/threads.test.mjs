// web/bridge.js physicsThreads: how many threads the page gives the physics step (docs/web.md
// "Threads"), from ?threads=, whether the page is crossOriginIsolated and the cores.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { MAX_THREADS, physicsThreads } from '../../../web/bridge.js';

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
