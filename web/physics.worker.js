// The physics worker (docs/web.md, "Physics worker"): loads the wasm module and runs a
// PhysicsHost (physics_host.js) on it; messages as in protocol.js. Started by bridge.js as
// a module worker. Messages that arrive while the module loads are handled in order once
// it is ready.
import createAnthrodyn from './wasm/anthrodyn.mjs';
import { PhysicsHost } from './physics_host.js';
import { loadError } from './wasm_features.js';

const early = [];
let host = null;
self.onmessage = (e) => (host ? host.handle(e.data) : early.push(e.data));
createAnthrodyn()
  .then((M) => {
    host = new PhysicsHost(M, (msg, transfer) => self.postMessage(msg, transfer || []));
    for (const m of early.splice(0)) host.handle(m);
  })
  .catch((e) => self.postMessage({ type: 'error', message: loadError(e) }));
