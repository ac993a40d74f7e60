// Performance of the app in headless Chromium (not a test: prints numbers; docs/benchmarks.md,
// "Browser"). Measures this build (dist/, physics in a Web Worker) and, with --before DIR,
// an older build of the page (e.g. main's dist/, physics on the page's main thread) in the
// same run, interleaved measurement by measurement so that both see the same machine load.
//
//   node tests/web/perf.mjs [--before DIR] [--high] [--humans 1,10,100] [--quick] [--json FILE]
//                           [--only physics,app,frame,latency] [--scenario NAME]
//                           [--settle S] [--sampling BYTES] [--threads]
//
// --threads: also this build served with COOP/COEP (crossOriginIsolated: the threaded module,
// as many threads as the browser reports cores, at most 4; web/bridge.js physicsThreads).
//
// --settle S: for the per-frame measurement, play S seconds before measuring (default 1): V8
// optimises the frame code after some hundreds of frames (Sparkplug, then Maglev, TurboFan),
// and what allocates depends on the tier; --settle 25 measures the steady state.
// --sampling BYTES: the heap profiler's mean sampling interval (default 64).
//
// --scenario NAME: the worker runs that preset (e.g. stand: joints held by angle control on the
// ground) for the n humans before the settings below (worker builds only).
//
// --high: also this build with ?quality=high (the GPU look: MSAA, physically based shading,
// finer ellipsoids) for the app, frame and latency measurements; on a software renderer
// the page picks its cheaper look by itself (web/viewer.js).
//
// Per build, for 1, 10, 100 standing humans (a fresh scene each time; dt = 1 ms, ABA, joint
// limits on: the app's defaults), RK4 and Euler:
//  * physics only: sim-seconds per wall-second of sim.step in a loop (after: in the worker,
//    the `bench` message; before: on the page) after a warm-up (WARMUP_S);
//  * the app playing at speed 4 (the slider's maximum: as fast as it can while rendering)
//    and at speed 1: sim-seconds per wall-second and display frames per second.
// At 100 humans, RK4, speed 1:
//  * the page's own per-frame work: the time of each animation-frame callback minus the
//    WebGL submission (viewer.render) minus the physics it ran (before: sim.step);
//    median / 95th percentile / max, and the submission time itself (GPU time is not seen);
//    timed with no profiler attached; then the thread's CPU time per frame from a Chrome trace
//    (FireAnimationFrame's tdur: on a loaded machine the wall-time tail is mostly the OS running
//    something else); then again (for comparison: "sampled") while the heap profiler below runs,
//    which slows whatever allocates;
//  * JavaScript allocation on the page: the V8 sampling heap profiler (CDP; young and old
//    garbage included), bytes per animation frame, split by where the sample was taken:
//      frame path   under the frame callback (App.tick), except the three below: reading the
//                   frame, instances, contacts, plot samples, recording (target: 0 B)
//      HUD          App.hud, the HUD's text (at most every 150 ms)
//      charts       Plots.redraw: the live charts' redraw (every 150 ms; older builds: uPlot's)
//      draw         Viewer.render: three.js's WebGL submission
//      messages     PhysicsClient.receive and the worker port's onmessage: the frames (the
//                   browser's event and ArrayBuffer, the page's Float64Array view) and statuses
//    and, for the frame path, the functions that allocated (bytes per frame, the function the
//    sample was taken in: V8 attributes a function inlined by an optimising tier to its
//    caller); also the page's whole allocation rate (everything, e.g. uPlot's own microtasks
//    before its drawing moved into Plots.redraw). The measurement's wrappers (perf*) are left out.
//    A function an optimising tier inlines is attributed to its caller: once V8 inlines
//    App.hud or Plots.redraw into the frame callback their bytes count as the frame path's, so
//    a second profile of as many frames follows with the HUD and the redraw held off (the
//    frame path alone; tests/web/browser/alloc.test.mjs asserts 0 for it at 10 humans), and a
//    third with the redraw on again (the HUD held off): the bytes per chart redraw are the
//    difference of the two, per chart redrawn (these two count what runs in App.tickFn, the
//    closure an optimising tier inlines App.tick into, as the frame path too);
//  * input to visible response: real mouse clicks on a joint slider (CDP input events);
//    from the pointerdown's timestamp to the end of the first frame callback that drew a
//    state including the change (after: a frame whose header names the command; before:
//    the next frame, which stepped with it); again with the WebGL draw stubbed out.
import fs from 'node:fs';
import { parseArgs } from 'node:util';
import { DIST, heapSplit, start } from './browser/helpers.mjs';
import { serve } from './static-server.mjs';

const { values: opts } = parseArgs({ options: { quick: { type: 'boolean' }, humans: { type: 'string' }, before: { type: 'string' }, json: { type: 'string' }, high: { type: 'boolean' }, only: { type: 'string' }, scenario: { type: 'string' }, settle: { type: 'string' }, sampling: { type: 'string' }, threads: { type: 'boolean' } } });
const SCENARIO = opts.scenario ?? null;
const ONLY = new Set((opts.only ?? 'physics,app,frame,latency').split(','));
const QUICK = !!opts.quick;
const HUMANS = (opts.humans ?? (QUICK ? '1,10' : '1,10,100')).split(',').map(Number);
const BEFORE = opts.before ?? null;
const JSON_OUT = opts.json ?? null;
const PHYS_S = QUICK ? 0.5 : 1.5;
// V8 compiles hot wasm functions to optimised code on background threads: on a loaded
// machine that can take seconds, so the warm-up is long.
const WARMUP_S = QUICK ? 0.3 : 1.5;
const APP_SETTLE_MS = 1000, APP_MS = QUICK ? 2000 : 4000;
const FRAME_SETTLE_MS = 1000 * Number(opts.settle ?? 1);
const SAMPLING = Number(opts.sampling ?? 64);
const CLICKS = QUICK ? 4 : 10;
const LOAD = () => fs.readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');

const env = await start();
const builds = [];
if (BEFORE) {
  const server = await serve(BEFORE);
  builds.push({ name: 'before', url: server.url, server });
}
builds.push({ name: 'after', url: env.url });
if (opts.threads) {
  const server = await serve(DIST, { isolated: true });
  builds.push({ name: 'after (threads)', url: server.url, server });
}
if (opts.high) builds.push({ name: 'after (quality=high)', url: `${env.url}?quality=high`, appOnly: true });

/// A fresh page of a build (one page at a time: every open page renders continuously and
/// would compete for the CPU); its kind ('worker' or 'main': where physics runs) decides the calls.
async function open(build) {
  const page = await env.context.newPage();
  await page.goto(build.url);
  await page.waitForFunction(() => window.anthrodyn && window.anthrodyn.ready, null, { timeout: 60000 });
  const kind = await page.evaluate(() => (window.anthrodyn.bridge ? 'worker' : 'main'));
  return { page, kind };
}

/// A fresh scene of n standing humans with the app's settings and this integrator.
async function scene(p, n, integrator) {
  await p.page.evaluate(async ({ n, integrator, kind, scenario }) => {
    const a = window.anthrodyn, app = a.app;
    const hs = Array.from({ length: n }, () => ({}));
    a.play(false);
    if (kind === 'worker') {
      const b = a.bridge;
      await b.callWith({ reframe: true }, 'setHumans', hs);
      if (scenario) await b.callWith({ reframe: true }, 'runScenario', scenario);
      await b.call('setTimeStep', 0.001);
      await b.call('setIntegrator', integrator);
      await b.call('setLimitsEnabled', true);
      await a.settled();
    } else {
      const s = a.sim;
      s.setHumans(hs);
      s.setTimeStep(0.001);
      s.setIntegrator(integrator);
      s.setLimitsEnabled(true);
      app.onModelChanged(true);
      app.syncSettings();
    }
  }, { n, integrator, kind: p.kind, scenario: SCENARIO });
}

async function physicsOnly(p, n, integrator) {
  await scene(p, n, integrator);
  return p.page.evaluate(async ({ kind, seconds, WARMUP_S }) => {
    const a = window.anthrodyn;
    if (kind === 'worker') {
      await a.bridge.bench(WARMUP_S); // warm-up (V8 tiers wasm up to optimised code)
      return a.bridge.bench(seconds);
    }
    const sim = a.sim;
    for (const t0 = performance.now(); performance.now() - t0 < WARMUP_S * 1000;) sim.step(5);
    let steps = 0;
    const t0 = performance.now();
    while (performance.now() - t0 < seconds * 1000) { sim.step(5); steps += 5; }
    const wall = (performance.now() - t0) / 1000;
    sim.reset();
    return { steps, wall, simPerWall: (steps * 0.001) / wall, usPerStep: (wall * 1e6) / steps };
  }, { kind: p.kind, seconds: PHYS_S, WARMUP_S });
}

/// Play at `speed` (fresh scene); sim/wall and fps; optionally per-frame timings and heap
/// samples; draw: false stubs out three.js's WebGLRenderer.render (everything else runs), so
/// that the page's own work is seen at the display rate (with a software renderer at a few
/// frames per second V8 never optimises the frame code, and its double arithmetic allocates).
async function appRun(p, n, integrator, speed, { timings = false, heap = false, draw = true, settleMs = APP_SETTLE_MS } = {}) {
  await scene(p, n, integrator);
  await p.page.evaluate(({ speed, kind, draw, timings }) => {
    const a = window.anthrodyn, app = a.app;
    const r = app.viewer.renderer;
    if (!r.__render) r.__render = r.render;
    r.render = draw ? r.__render : () => {};
    // The timing wrappers go in before the settling time, recording only once armed: put in
    // later, they would change the objects' shapes under V8's optimised frame code, which
    // would then run deoptimised (and allocate) during the measurement.
    // (named perf*: the heap attribution leaves the wrappers' own allocations out)
    const P = (window.__perf = { on: false, mark: false, rec: { work: [], render: [], interval: [], plain: [], periodic: [] }, acc: new Float64Array(2), last: 0, restore: null });
    if (timings && !app.__perfWrapped) {
      app.__perfWrapped = true;
      const acc = P.acc; // render, step [ms] in this frame
      const v = app.viewer, render = v.render;
      v.render = function perfRender(now) { const t = performance.now(); const drew = render.call(this, now); acc[0] += performance.now() - t; return drew; };
      const sim = app.sim, step = sim && sim.step;
      if (step) sim.step = function perfStep(k) { const t = performance.now(); step.call(this, k); acc[1] += performance.now() - t; };
      const tick = app.tick;
      app.tick = function perfTick(...x) {
        const Q = window.__perf;
        if (Q.mark) { // (the traced window: mark the frames that made the HUD or redrew)
          const hud0 = this.hudAt, draw0 = this.plots.lastDraw, oldHud = this.hudAt === undefined && this.frames % 10 === 0;
          tick.apply(this, x);
          if (oldHud || this.hudAt !== hud0 || this.plots.lastDraw !== draw0) performance.mark('perfPeriodic');
          return;
        }
        if (!Q.on) return tick.apply(this, x);
        acc[0] = acc[1] = 0;
        const t0 = performance.now();
        if (Q.last) Q.rec.interval.push(t0 - Q.last);
        Q.last = t0;
        // a frame that made the HUD or redrew the charts (an older build: HUD every 10th frame)
        const hud0 = this.hudAt, draw0 = this.plots.lastDraw, oldHud = this.hudAt === undefined && this.frames % 10 === 0;
        tick.apply(this, x);
        const work = performance.now() - t0 - acc[0] - acc[1];
        Q.rec.work.push(work);
        Q.rec.render.push(acc[0]);
        (oldHud || this.hudAt !== hud0 || this.plots.lastDraw !== draw0 ? Q.rec.periodic : Q.rec.plain).push(work);
      };
    }
    app.settings.speed = speed;
    if (kind === 'worker') app.setSpeed(speed);
    a.play(true);
  }, { speed, kind: p.kind, draw, timings });
  await p.page.waitForTimeout(settleMs);
  // One measurement window of `ms`: sim/wall, fps and (timings) the per-frame times.
  const measure = (ms) => p.page.evaluate(async ({ ms, timings, kind }) => {
    const a = window.anthrodyn, P = window.__perf;
    const time = () => (kind === 'worker' ? a.time() : a.sim.time());
    const rec = (P.rec = { work: [], render: [], interval: [], plain: [], periodic: [] });
    P.last = 0;
    P.on = true;
    const s0 = time(), f0 = a.frames(), w0 = performance.now();
    await new Promise((res) => setTimeout(res, ms));
    P.on = false;
    const wall = (performance.now() - w0) / 1000;
    const out = { simPerWall: (time() - s0) / wall, fps: (a.frames() - f0) / wall, frames: a.frames() - f0 };
    if (timings) {
      const stats = (x) => {
        const s = [...x].sort((p, q) => p - q);
        return { median: s[s.length >> 1], p95: s[Math.floor(0.95 * (s.length - 1))], max: s[s.length - 1], n: s.length };
      };
      out.work = stats(rec.work);
      out.workPlain = stats(rec.plain); // frames without the HUD or the chart redraw
      out.workPeriodic = stats(rec.periodic); // ... with either
      out.render = stats(rec.render);
      out.interval = stats(rec.interval);
    }
    return out;
  }, { ms, timings, kind: p.kind });
  // The times come from a window without the heap profiler: it captures a stack per sampled
  // allocation (every SAMPLING bytes on average), which makes code that allocates slower by
  // far more than it costs without it (uPlot's redraw: 0.6 ms alone, 18 ms sampled at 64 B).
  const r = await measure(APP_MS);
  // The thread's CPU time per animation frame (a Chrome trace: FireAnimationFrame's tdur; wall
  // time minus the time the OS ran something else, which on a loaded machine is most of the
  // tail of the times above). The whole callback: the WebGL submission included.
  if (timings) {
    const cdp = await p.page.context().newCDPSession(p.page);
    const events = [];
    cdp.on('Tracing.dataCollected', (e) => { for (const x of e.value) if (x.name === 'FireAnimationFrame' || x.name === 'perfPeriodic') events.push(x); });
    const done = new Promise((res) => cdp.once('Tracing.tracingComplete', res));
    await cdp.send('Tracing.start', { traceConfig: { includedCategories: ['devtools.timeline', 'blink.user_timing'] }, transferMode: 'ReportEvents' });
    await p.page.evaluate(() => { window.__perf.mark = true; });
    await p.page.waitForTimeout(APP_MS);
    await p.page.evaluate(() => { window.__perf.mark = false; performance.clearMarks('perfPeriodic'); });
    await cdp.send('Tracing.end');
    await done;
    await cdp.detach();
    const frames = events.filter((e) => e.name === 'FireAnimationFrame' && e.ph === 'X' && e.tdur !== undefined);
    const marks = events.filter((e) => e.name === 'perfPeriodic').map((e) => e.ts);
    const periodic = (e) => marks.some((t) => t >= e.ts && t <= e.ts + e.dur);
    const stats = (x) => {
      const v = x.map((e) => e.tdur / 1000).sort((a, b) => a - b);
      return v.length ? { median: v[v.length >> 1], p95: v[Math.floor(0.95 * (v.length - 1))], max: v[v.length - 1], n: v.length } : { n: 0 };
    };
    r.cpu = { work: stats(frames), workPlain: stats(frames.filter((e) => !periodic(e))), workPeriodic: stats(frames.filter(periodic)) };
  }
  if (heap) {
    const cdp = await p.page.context().newCDPSession(p.page);
    await cdp.send('HeapProfiler.enable');
    await cdp.send('HeapProfiler.startSampling', {
      samplingInterval: SAMPLING, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true,
    });
    const h = await measure(APP_MS);
    const { profile } = await cdp.send('HeapProfiler.stopSampling');
    Object.assign(r, heapSplit(profile, Math.max(h.frames, 1)));
    r.heapBytesPerSecond = r.heapTotal / (APP_MS / 1000);
    // the frame times while sampled (what this script reported as the page work before it
    // measured them apart)
    if (timings) r.sampled = { work: h.work, workPlain: h.workPlain, workPeriodic: h.workPeriodic };
    // Again with the HUD and the charts' redraw held off: an optimising tier may inline them
    // into the frame callback, and then their bytes count as the frame path's above. (This
    // build's HUD and redraw wait on these two times; an older build's HUD cannot be held off.)
    const f0 = await p.page.evaluate(() => {
      const app = window.anthrodyn.app;
      app.hudAt = Infinity;
      app.plots.lastDraw = Infinity;
      return window.anthrodyn.frames();
    });
    await cdp.send('HeapProfiler.startSampling', {
      samplingInterval: SAMPLING, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true,
    });
    await p.page.waitForTimeout(APP_MS);
    const held = (await cdp.send('HeapProfiler.stopSampling')).profile;
    const frames = (await p.page.evaluate(() => window.anthrodyn.frames())) - f0;
    const hs = heapSplit(held, Math.max(frames, 1), { tickFn: true });
    r.heapHeldOff = { frames, framePath: hs.heapFramePath, hud: hs.heapHud, charts: hs.heapCharts, functions: hs.heapFramePathFunctions };
    // Then the charts' redraw on again (the HUD still held off): a chart redraw's bytes are this
    // window's frame callback bytes less the held-off window's, per chart redrawn (by difference:
    // V8 inlines Plots.redraw into Plots.push and App.tick into App.tickFn, and the bundle names
    // no module, so by function they are not told apart). The charts redrawn are counted from a
    // callback of our own: plots.lastDraw changes once per redraw call, which draws one chart, or
    // all of them after a gap of over 150 ms.
    const c0 = await p.page.evaluate(() => {
      const plots = window.anthrodyn.app.plots;
      plots.lastDraw = performance.now();
      window.perfRedraws = 0;
      let last = plots.lastDraw;
      const perfCount = () => {
        const v = plots.lastDraw;
        if (v !== last && v !== Infinity) window.perfRedraws += v - last > 150 ? plots.charts.length : 1;
        last = v;
        if (window.perfRedraws >= 0) requestAnimationFrame(perfCount);
      };
      requestAnimationFrame(perfCount);
      return window.anthrodyn.frames();
    });
    await cdp.send('HeapProfiler.startSampling', {
      samplingInterval: SAMPLING, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true,
    });
    await p.page.waitForTimeout(APP_MS);
    const redrawing = (await cdp.send('HeapProfiler.stopSampling')).profile;
    const c1 = await p.page.evaluate(() => {
      const n = window.perfRedraws;
      window.perfRedraws = -1; // (the counter stops)
      window.anthrodyn.app.plots.lastDraw = Infinity;
      return { frames: window.anthrodyn.frames(), redraws: n };
    });
    await cdp.detach();
    const cframes = Math.max(c1.frames - c0, 1), hc = heapSplit(redrawing, cframes, { tickFn: true });
    const on = hc.heapFramePath + hc.heapCharts + hc.heapHud, off = hs.heapFramePath + hs.heapCharts + hs.heapHud;
    r.heapRedraw = { frames: cframes, redraws: c1.redraws, perFrame: on, heldOffPerFrame: off, perRedraw: ((on - off) * cframes) / Math.max(c1.redraws, 1), functions: hc.heapFramePathFunctions };
  }
  await p.page.evaluate(() => window.anthrodyn.play(false));
  return r;
}

/// Clicks on the right knee's slider while 100 humans run at full load; latency per click
/// [ms] to the drawn frame; with the worker also to the status confirming the command (the
/// worker has applied it) and to the first frame received that includes it.
/// draw: false stubs out the WebGL draw as in appRun (the page's thread then no longer waits
/// for software rasterisation: what is left is the worker's and the page's own delay).
async function latency(p, n, { draw = true } = {}) {
  await scene(p, n, 'rk4');
  const page = p.page;
  await page.evaluate((draw) => {
    const r = window.anthrodyn.app.viewer.renderer;
    if (!r.__render) r.__render = r.render;
    r.render = draw ? r.__render : () => {};
  }, draw);
  await page.selectOption('#joint-select', { label: 'h0/r_knee' });
  const slider = page.locator('input.dof-slider[data-dof="h0/r_knee_flexion"]');
  await slider.waitFor();
  await page.evaluate(() => {
    const a = window.anthrodyn;
    window.__lat = [];
    window.__applied = [];
    window.__received = [];
    let down = 0, want = Infinity, t0 = 0, gotStatus = false, gotFrame = false;
    const b = a.bridge;
    if (b) {
      const receive = b.receive;
      b.receive = function (msg) {
        if (msg instanceof ArrayBuffer) {
          if (!gotFrame && new Float64Array(msg, 0, 3)[2] >= want) { gotFrame = true; window.__received.push(performance.now() - t0); }
        } else if (msg.type === 'status' && !gotStatus && msg.command >= want) {
          gotStatus = true;
          window.__applied.push(performance.now() - t0);
        }
        return receive.call(this, msg);
      };
    }
    document.addEventListener('pointerdown', (e) => { down = e.timeStamp; }, true);
    document.addEventListener('input', (e) => { // bubbling: after the slider's own handler
      if (!e.target.classList || !e.target.classList.contains('dof-slider')) return;
      t0 = down || e.timeStamp;
      const id = a.bridge ? a.bridge.lastId : null; // the command carrying the change
      want = id ?? Infinity;
      gotStatus = gotFrame = false;
      const check = () => {
        if (id === null || a.app.frame.command >= id) window.__lat.push(performance.now() - t0);
        else requestAnimationFrame(check);
      };
      requestAnimationFrame(check); // runs after the app's frame callback of that frame
    });
    a.play(true);
  });
  await page.waitForTimeout(APP_SETTLE_MS);
  const box = await slider.boundingBox();
  for (let i = 0; i < CLICKS; ++i) {
    const x = box.x + box.width * (0.2 + (0.6 * i) / Math.max(CLICKS - 1, 1));
    await page.mouse.click(x, box.y + box.height / 2);
    await page.waitForFunction((k) => window.__lat.length > k, i, { timeout: 120000 });
    await page.waitForTimeout(300);
  }
  const got = await page.evaluate(() => ({ drawn: window.__lat, applied: window.__applied, received: window.__received }));
  await page.evaluate(() => window.anthrodyn.play(false));
  const stats = (x) => {
    const s = [...x].sort((a, b) => a - b);
    return s.length ? { median: s[s.length >> 1], max: s[s.length - 1], all: x.map((v) => +v.toFixed(1)) } : null;
  };
  return { drawn: stats(got.drawn), applied: stats(got.applied), received: stats(got.received) };
}

const results = { load_start: LOAD(), builds: builds.map((b) => b.name), rows: [] };
console.log(`load average at start: ${results.load_start}`);
const put = (what, build, n, extra, value) => {
  const row = { what, build, humans: n, ...extra, ...value, load: LOAD() };
  results.rows.push(row);
  console.log(JSON.stringify(row));
};
/// fn(page) on a fresh page of every build (that `which` selects) in turn.
async function each(fn, which = () => true) {
  for (const b of builds.filter(which)) {
    const p = await open(b);
    try {
      await fn(b, p);
    } finally {
      await p.page.close();
    }
  }
}
if (ONLY.has('physics')) for (const n of HUMANS)
  await each(async (b, p) => {
    for (const integrator of ['rk4', 'euler']) {
      // A step can throw (semi-implicit Euler at 1 ms diverges on a limp human with the ground
      // on: docs/contact.md): report it as the row's result and go on.
      let r;
      try {
        r = await physicsOnly(p, n, integrator);
      } catch (e) {
        r = { error: String(e.message ?? e).split('\n')[0] };
      }
      put('physics', b.name, n, { integrator }, r);
    }
  }, (b) => !b.appOnly);
if (ONLY.has('app')) for (const n of HUMANS)
  for (const integrator of ['rk4', 'euler'])
    await each(async (b, p) => {
      for (const speed of [4, 1]) put('app', b.name, n, { integrator, speed }, await appRun(p, n, integrator, speed));
    });
const big = HUMANS[HUMANS.length - 1];
if (ONLY.has('frame')) for (const draw of [true, false])
  await each(async (b, p) => put('frame', b.name, big, { integrator: 'rk4', speed: 1, draw }, await appRun(p, big, 'rk4', 1, { timings: true, heap: true, draw, settleMs: FRAME_SETTLE_MS })));
if (ONLY.has('latency')) for (const draw of [true, false]) await each(async (b, p) => put('latency', b.name, big, { draw }, await latency(p, big, { draw })));
results.load_end = LOAD();
console.log(`load average at end: ${results.load_end}`);

// ---- tables ------------------------------------------------------------------------------------
const get = (what, build, f) => results.rows.find((r) => r.what === what && r.build === build && f(r));
const cell = (x) => (!x ? '–' : x.error ? 'failed (the row says why)' : `${x.simPerWall.toPrecision(3)} (${x.usPerStep.toFixed(0)} µs)`);
const phys = builds.filter((b) => !b.appOnly);
if (ONLY.has('physics')) {
  console.log('\nphysics only: sim-seconds per wall-second (µs per step), dt = 1 ms, limits on');
  console.log(`| humans | ${phys.map((b) => `${b.name} RK4 | ${b.name} Euler`).join(' | ')} |`);
  for (const n of HUMANS)
    console.log(`| ${n} | ${phys.map((b) => `${cell(get('physics', b.name, (r) => r.humans === n && r.integrator === 'rk4'))} | ${cell(get('physics', b.name, (r) => r.humans === n && r.integrator === 'euler'))}`).join(' | ')} |`);
}
if (ONLY.has('app')) {
  console.log('\nthe app while rendering: sim-seconds per wall-second at speed 4 / speed 1 (display fps)');
  console.log(`| humans | integrator | ${builds.map((b) => b.name).join(' | ')} |`);
  for (const n of HUMANS)
    for (const integrator of ['rk4', 'euler']) {
      const c = (b) => {
        const f = get('app', b, (r) => r.humans === n && r.integrator === integrator && r.speed === 4);
        const s = get('app', b, (r) => r.humans === n && r.integrator === integrator && r.speed === 1);
        return `${f.simPerWall.toPrecision(3)} (${f.fps.toFixed(1)} fps) / ${s.simPerWall.toPrecision(3)} (${s.fps.toFixed(1)} fps)`;
      };
      console.log(`| ${n} | ${integrator} | ${builds.map((b) => c(b.name)).join(' | ')} |`);
    }
}
if (ONLY.has('frame')) {
  console.log(`\nper animation frame at ${big} humans, RK4, speed 1, after ${FRAME_SETTLE_MS / 1000} s of play: page work [ms] median / p95 / max (frames) | ` +
    'WebGL submission (viewer.render) median | frame interval median | JS allocation per frame [B]: frame path | HUD | charts | draw | messages from the worker | page allocation rate');
  for (const draw of [true, false])
    for (const b of builds) {
      const r = get('frame', b.name, (x) => x.draw === draw);
      const f = (x, d = 2) => (x === undefined ? '–' : x.toFixed(d));
      console.log(`| ${b.name}${draw ? '' : ', drawing off'} | ${f(r.work.median)} / ${f(r.work.p95)} / ${f(r.work.max)} (${r.work.n}) | ${f(r.render.median)} | ${f(r.interval.median, 1)} | ` +
        `${f(r.heapFramePath, 0)} | ${f(r.heapHud, 0)} | ${f(r.heapCharts, 0)} | ${f(r.heapDraw, 0)} | ${f(r.heapMessages, 0)} | ${f(r.heapBytesPerSecond / 1024, 0)} KiB/s |`);
    }
  const w = (x) => (x && x.n ? `${x.median.toFixed(2)} / ${x.p95.toFixed(2)} / ${x.max.toFixed(2)} (${x.n})` : '–');
  // one row per build and drawing mode: the columns `pick` reads from each build's frame result
  const table = (title, pick) => {
    console.log(title);
    for (const draw of [true, false])
      for (const b of builds) {
        const cols = pick(get('frame', b.name, (x) => x.draw === draw)).map(w);
        console.log(`| ${b.name}${draw ? '' : ', drawing off'} | ${cols.join(' | ')} |`);
      }
  };
  table('\npage work [ms] median / p95 / max (frames): frames without the HUD or the chart redraw | frames with either',
    (r) => [r.workPlain, r.workPeriodic]);
  table('\nthread CPU time of the frame callback [ms] (Chrome trace; the WebGL submission included, what the OS ran instead left out): all frames | frames without the HUD or the chart redraw | frames with either',
    (r) => [r.cpu && r.cpu.work, r.cpu && r.cpu.workPlain, r.cpu && r.cpu.workPeriodic]);
  table('\nthe same while the heap profiler samples (it slows code that allocates): all frames | frames without the HUD or the chart redraw | frames with either',
    (r) => [r.sampled && r.sampled.work, r.sampled && r.sampled.workPlain, r.sampled && r.sampled.workPeriodic]);
  console.log('\nframe path: the functions that allocated [B per frame]; then the frame path with the HUD and the chart redraw held off (frames): B per frame, by function');
  for (const draw of [true, false])
    for (const b of builds) {
      const r = get('frame', b.name, (x) => x.draw === draw), h = r.heapHeldOff;
      console.log(`${b.name}${draw ? '' : ', drawing off'}: ${JSON.stringify(r.heapFramePathFunctions)}\n  held off (${h.frames}): ` +
        `${(h.framePath + h.hud + h.charts).toFixed(0)} B ${JSON.stringify(h.functions)}`);
    }
  console.log('\ncharts: B per chart redraw (the frame callback with the redraw on, HUD held off, less with both held off; ' +
    'B per frame on / off, redraws in frames), by function');
  for (const draw of [true, false])
    for (const b of builds) {
      const c = get('frame', b.name, (x) => x.draw === draw).heapRedraw;
      console.log(`| ${b.name}${draw ? '' : ', drawing off'} | ${c.perRedraw.toFixed(1)} | ${c.perFrame.toFixed(1)} / ${c.heldOffPerFrame.toFixed(1)} | ` +
        `${c.redraws} in ${c.frames} | ${JSON.stringify(c.functions)} |`);
    }
}
if (ONLY.has('latency')) {
  console.log(`\ninput (slider click) at ${big} humans, RK4, full load [ms], median / max: to the drawn frame | to the worker's confirmation | to the first frame received with it`);
  for (const draw of [true, false])
    for (const b of builds) {
      const r = get('latency', b.name, (x) => x.draw === draw);
      const f = (x) => (x ? `${x.median.toFixed(0)} / ${x.max.toFixed(0)}` : '–');
      console.log(`| ${b.name}${draw ? '' : ', drawing off'} | ${f(r.drawn)} | ${f(r.applied)} | ${f(r.received)} |`);
    }
}
if (JSON_OUT) fs.writeFileSync(JSON_OUT, JSON.stringify(results, null, 1));
for (const b of builds) if (b.server) await b.server.close();
await env.close();
