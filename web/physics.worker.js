// The physics worker (docs/web.md, "Physics worker"): loads the wasm module and runs a
// PhysicsHost (physics_host.js) on it; messages as in protocol.js. Started by bridge.js as
// a module worker. Messages that arrive while the module loads are handled in order once
// it is ready.
import createAnthrodyn from './wasm/anthrodyn.mjs';
import { PhysicsHost } from './physics_host.js';
import { loadError } from './wasm_features.js';

// The first message says which module (bridge.js startPhysics): {type: 'module', threads, url};
// threads > 1 loads the threaded one from url with 2 (threads - 1) preloaded pthread workers
// (a scene rebuild briefly holds two simulations' threads; wasm/CMakeLists.txt).
const early = [];
let host = null;
let loading = null;
self.onmessage = (e) => {
  if (host) return host.handle(e.data);
  if (!loading) {
    const m = e.data && e.data.type === 'module' ? e.data : { threads: 1 };
    if (m !== e.data) early.push(e.data);
    loading = load(m.threads || 1, m.url);
  } else early.push(e.data);
};

async function load(threads, url) {
  try {
    const M = threads > 1
      ? await (await import(/* @vite-ignore */ url)).default({ threadPool: 2 * (threads - 1) })
      : await createAnthrodyn();
    host = new PhysicsHost(M, (msg, transfer) => self.postMessage(msg, transfer || []), { threads });
    for (const m of early.splice(0)) host.handle(m);
  } catch (e) {
    self.postMessage({ type: 'error', message: loadError(e) });
  }
}
