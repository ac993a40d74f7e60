// WebAssembly features the module needs beyond the MVP (docs/web.md): 128-bit SIMD, which
// the default build uses (wasm/CMakeLists.txt, ANTHRODYN_WASM_SIMD). A browser without it
// cannot compile the module; loadError() then says so instead of the engine's compile error.

/// The smallest module with a SIMD instruction: (func (result v128) (i8x16.splat (i32.const 0))).
const SIMD_PROBE = new Uint8Array([
  0x00, 0x61, 0x73, 0x6d, 0x01, 0x00, 0x00, 0x00, // magic, version 1
  0x01, 0x05, 0x01, 0x60, 0x00, 0x01, 0x7b, //       type section: () -> v128
  0x03, 0x02, 0x01, 0x00, //                         function section: one function of type 0
  0x0a, 0x08, 0x01, 0x06, 0x00, 0x41, 0x00, 0xfd, 0x0f, 0x0b, // code: i32.const 0, i8x16.splat, end
]);

/// True if this engine compiles WebAssembly SIMD.
export function hasWasmSimd(wasm = globalThis.WebAssembly) {
  return !!wasm && typeof wasm.validate === 'function' && wasm.validate(SIMD_PROBE);
}

/// The message for a module that failed to load: the engine's own, and, when the engine
/// lacks SIMD, what to do about it.
export function loadError(e, simd = hasWasmSimd()) {
  const what = e && e.message ? e.message : String(e);
  if (simd) return `physics worker: ${what}`;
  return 'physics worker: this browser does not support WebAssembly SIMD, which the module is built with ' +
    '(Chrome/Edge 91+, Firefox 89+, Safari 16.4+); use a newer browser, or build the scalar module with ' +
    `-DANTHRODYN_WASM_SIMD=OFF (${what})`;
}
