// Vite: serve/bundle the app in web/ (scripts/web.sh). Relative base so dist/ works from any path.
// The physics worker (physics.worker.js) is an ES module worker: it imports the wasm module.
// ANTHRODYN_ISOLATED=1 (scripts/web.sh serve --threads): COOP/COEP on every response, so the
// page is crossOriginIsolated and runs the threaded module (docs/web.md "Threads"). The
// default page has no such headers and the single-threaded module.
const isolation = process.env.ANTHRODYN_ISOLATED === '1'
  ? { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' }
  : {};
export default {
  base: './',
  build: { target: 'es2022', chunkSizeWarningLimit: 1500 },
  worker: { format: 'es' },
  server: { fs: { allow: ['..'] }, headers: isolation },
  preview: { headers: isolation },
};
