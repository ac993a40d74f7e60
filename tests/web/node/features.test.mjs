// web/wasm_features.js: the SIMD probe and the message a browser without SIMD gets.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { hasWasmSimd, loadError } from '../../../web/wasm_features.js';

test('the SIMD probe validates where SIMD exists (Node >= 16) and is a real module', () => {
  assert.equal(hasWasmSimd(), true);
  // the same engine, told the probe is invalid, and an engine without WebAssembly at all
  assert.equal(hasWasmSimd({ validate: () => false }), false);
  assert.equal(hasWasmSimd(null), false);
  // the probe is checked by the engine, not accepted blindly: a validator that compiles it
  // sees a v128 function
  let seen = null;
  hasWasmSimd({ validate: (bytes) => { seen = new WebAssembly.Module(bytes); return true; } });
  assert.deepEqual(WebAssembly.Module.exports(seen), []);
});

test('a load failure without SIMD names the feature, the browsers and the scalar build', () => {
  const e = new WebAssembly.CompileError('invalid opcode 0xfd');
  const m = loadError(e, false);
  assert.match(m, /does not support WebAssembly SIMD/);
  assert.match(m, /Safari 16\.4\+/);
  assert.match(m, /-DANTHRODYN_WASM_SIMD=OFF/);
  assert.match(m, /invalid opcode 0xfd/);
  // with SIMD the engine's own message is passed on unchanged
  assert.equal(loadError(e, true), 'physics worker: invalid opcode 0xfd');
  assert.equal(loadError('out of memory', true), 'physics worker: out of memory');
});
