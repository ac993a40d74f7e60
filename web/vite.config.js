// Vite: serve/bundle the app in web/ (scripts/web.sh). Relative base so dist/ works from any path.
// The physics worker (physics.worker.js) is an ES module worker: it imports the wasm module.
export default {
  base: './',
  build: { target: 'es2022', chunkSizeWarningLimit: 1500 },
  worker: { format: 'es' },
  server: { fs: { allow: ['..'] } },
};
