// Emscripten's SSE2 header with one intrinsic replaced, for Eigen's SSE2 packets in the
// WebAssembly build (wasm/CMakeLists.txt, docs/benchmarks.md "Eigen's SSE2 packets in
// WebAssembly"). Only on the include path of the -msse2 (SIMD) build.
//
// _mm_set1_pd(x) is wasm_f64x2_splat(x). When x was just loaded from memory, LLVM 14's
// WebAssembly back end (Debian's clang 14 under Emscripten 3.1.6) folds the load into one
// v128.load64_splat and loses its order against the stores around it: in
//   Vector3d t = R * v; v = t;
// the store of t[2] into v[2] is emitted before v[2] is loaded for the packet of t[0..1], which
// then reads the new value (the 3 x 3 product with Eigen's Packet2d: x and y wrong, z right).
// Eigen broadcasts every scalar operand of its packet products with pset1 = _mm_set1_pd, so
// the error reached the mocap ground reactions (the levelled sole points, sole = Rt sole).
// The empty asm statement makes the splat's operand a value the back end cannot see as a load,
// so it emits f64.load + f64x2.splat in program order (one instruction more, the same loads).
#pragma once

#define _mm_set1_pd anthrodyn_emscripten_mm_set1_pd
#include_next <emmintrin.h>
#undef _mm_set1_pd

static __inline__ __m128d __attribute__((__always_inline__, __nodebug__)) _mm_set1_pd(double __w) {
  asm("" : "+r"(__w));  // the keyword asm: the build defines __asm__(...) away for Eigen (CMakeLists.txt)
  return (__m128d)wasm_f64x2_splat(__w);
}
