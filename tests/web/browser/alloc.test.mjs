// The page's frame path allocates (next to) nothing (issue 17: no per-frame allocation by the
// page's own code). 10 humans standing (the stand preset: contacts, foot arrows, plots, recording all
// busy), the WebGL draw stubbed out (not the page's code; and at the display rate V8 optimises
// the frame code sooner). The V8 sampling heap profiler (CDP, a small interval: about every
// allocation is seen) over a number of animation frames; the bytes under the frame callback
// (tests/web/perf.mjs, "frame path"), with the HUD's text and the charts' redraw (both at most
// every 150 ms, by design) held off, must stay within a bound: the page before this work made
// 9.9 kB per frame here; an array per frame, or more than a few small objects, exceeds it.
//
// What JavaScript allocates depends on V8's tier: unoptimised code boxes every double it
// computes, and the optimising tiers (Maglev, then TurboFan) box the doubles that cross a call
// they do not inline. So the test measures the frame code once it runs in Maglev code and once it
// runs in TurboFan code, waiting for each state (%GetOptimizationStatus, with V8's tier-up
// counts lowered so that it comes after hundreds of frames, not thousands), not for a time.
//
// Maglev code is measured in a browser whose V8 stops at Maglev (--max-opt=2), so that the window
// holds Maglev code in its steady state. In a browser that goes on to TurboFan, the window after the
// Maglev tier-up is also the window of the TurboFan tier-up, and V8's main-thread work for it (a
// TurboFan job's preparation and its code's installation: deoptimisation data, code dependencies
// registered on maps; measured: a few dozen objects of 48-108 B and a few of 0.7-7.4 kB, some 5-30 kB
// per window, none of a HeapNumber's size) is attributed by the profiler to whichever JavaScript frame
// the compiler's interrupt lands in, usually App.tickFn: that window measured 0 B in some runs and
// 25-145 B "per frame" in others, all in tickFn, while Maglev-capped code measured 0 B in every
// window (22 of 22). (A HeapNumber is 12 B with pointer compression; sampled every 16 B the profile
// counts about 13 B per boxed double on average.)
//
// The second test lets the charts redraw (one chart about every 37.5 ms, web/plots.js) and holds
// a chart redraw to CHART_ALLOWED bytes, the same four boxed numbers: in steady state a redraw
// makes nothing (web/live_chart.js), but a tick value the x axis has not shown before formats one
// new label string (once every few seconds per chart: tens of bytes over some 16 redraws of that
// chart); main's uPlot charts made 5.5 kB per redraw here (the scales' scan, the axes' tick
// arrays and label strings, setData's arrays).
import test from 'node:test';
import assert from 'node:assert/strict';
import { heapSplit, openApp, start, until } from './helpers.mjs';

const FRAMES = 200; // frames measured per window
// bytes per frame on the frame path in TurboFan code: four boxed numbers (in 2 of 10 runs and a CI
// rehearsal the frame path once boxed one or two: 13.6 B per frame in a loop-carried sum, since
// fixed, and 29 B under App.tick, most likely the tier-up's compile work described above)
const ALLOWED = 64;
const MAGLEV_ALLOWED = 16; // ... in Maglev code (V8 capped at Maglev): at most one boxed number
const CHART_FRAMES = 400; // frames measured per window with the charts redrawing (some 170 redraws)
const CHART_ALLOWED = 64; // bytes per chart redraw (see above)
const FLAGS = '--js-flags=--allow-natives-syntax --invocation-count-for-maglev=100 --invocation-count-for-turbofan=300';
const MAGLEV_FLAGS = `${FLAGS} --max-opt=2`; // (V8's tiers: 2 is Maglev, TurboFan is 3)

/// The tier of each function of the frame path (run in the page): 'I'nterpreted, 'B'aseline
/// (Sparkplug), 'M'aglev, 'T'urboFan (V8's OptimizationStatus bits, src/runtime/runtime.h).
const TIERS = `(() => {
  const a = window.anthrodyn.app, fns = { tickFn: a.tickFn, tick: a.tick, show: a.show, takeFrame: a.bridge.takeFrame, viewerUpdate: a.viewer.update,
    follow: a.viewer.follow, contactUpdate: a.contact.update, groundReaction: a.contact.groundReaction, record: a.recorder.record, push: a.plots.push };
  const o = {};
  for (const k in fns) { const s = %GetOptimizationStatus(fns[k]); o[k] = s & 32 ? 'T' : s & 16 ? 'M' : s & 16384 ? 'B' : 'I'; }
  return o;
})()`;

let env;
test.before(async () => { env = await start({ args: [FLAGS] }); });
test.after(async () => { await env.close(); });

/// Wait until the app has run `n` animation frames since the page loaded.
const untilFrames = (page, n) => until(page, (k) => window.anthrodyn.frames() >= k, n, 120000);
const untilTiers = (page, ok, timeout = 180000) => until(page, `(${ok.toString()})(${TIERS})`, undefined, timeout);

/// Open the app with 10 standing humans playing, the WebGL draw stubbed out and the HUD's text
/// and the charts' redraw held off (at most every 150 ms, by design; the HUD makes strings, the
/// redraw is the second test's), so that every measured frame is the frame path alone: an
/// optimising tier may inline them into it, and then the profile cannot tell them apart. Waits
/// until the charts' windows are full (600 samples, one per frame recorded: their first shift is
/// new code, one deoptimisation, once).
async function openStanding(env) {
  const { page, errors } = await openApp(env);
  await page.evaluate(async () => {
    const a = window.anthrodyn, b = a.bridge;
    a.play(false);
    await b.callWith({ reframe: true }, 'setHumans', Array.from({ length: 10 }, () => ({})));
    await b.callWith({ reframe: true }, 'runScenario', 'stand');
    await a.settled();
    a.app.viewer.renderer.render = () => {}; // no WebGL draw (three.js's, not the page's)
    a.app.hudAt = Infinity;
    a.app.plots.lastDraw = Infinity;
    a.play(true);
  });
  await until(page, () => window.anthrodyn.app.recorder.count > 650, undefined, 180000);
  return { page, errors };
}

/// The frame path's bytes per frame over FRAMES frames (V8's sampling heap profiler), asserted
/// at most `allowed`. They include what runs in App.tickFn (heapSplit's tickFn): once an
/// optimising tier inlines tick into that closure no stack frame is named tick, and without it
/// this test saw 0 B whatever the frame path allocated.
async function measureFramePath(page, label, allowed) {
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('HeapProfiler.enable');
  const state = () => page.evaluate(() => ({ frames: window.anthrodyn.frames(), received: window.anthrodyn.bridge.received, t: window.anthrodyn.time() }));
  const before = await state();
  await cdp.send('HeapProfiler.startSampling', { samplingInterval: 16, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true });
  await untilFrames(page, before.frames + FRAMES);
  const { profile } = await cdp.send('HeapProfiler.stopSampling');
  const after = await state();
  await cdp.detach();
  const frames = after.frames - before.frames, h = heapSplit(profile, frames, { tickFn: true });
  // the measured frames drew new physics frames (the frame path ran: not a paused app)
  assert.ok(after.received - before.received > frames / 4 && after.t > before.t, `${label}: ${JSON.stringify({ before, after })}`);
  assert.equal(await page.evaluate(() => window.anthrodyn.error()), null);
  const what = `${label}: ${h.heapFramePath.toFixed(1)} B per frame on the frame path (at most ${allowed}), by function: ${JSON.stringify(h.heapFramePathFunctions)}`;
  console.log(`measured: ${what}`);
  assert.ok(h.heapFramePath <= allowed, what);
}

test('the frame path allocates at most a few boxed numbers per frame in TurboFan code (10 standing humans)', async () => {
  const { page, errors } = await openStanding(env);
  // every function of the frame path optimised, the frame callback's own in TurboFan code (its
  // tier-up's compile work, see above, before the window)
  await untilTiers(page, (t) => Object.values(t).every((x) => x === 'M' || x === 'T') && t.tickFn === 'T' && t.tick === 'T' && t.show === 'T');
  await measureFramePath(page, `in TurboFan code (${JSON.stringify(await page.evaluate(TIERS))})`, ALLOWED);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the frame path allocates nothing per frame in Maglev code (V8 capped at Maglev; 10 standing humans)', async () => {
  const maglev = await start({ args: [MAGLEV_FLAGS] });
  try {
    const { page, errors } = await openStanding(maglev);
    await untilTiers(page, (t) => t.tickFn === 'M' && t.tick === 'M' && t.show === 'M');
    // the rest of the frame path in Maglev code too, but a function that Maglev inlines into its
    // caller (nearly) every time is not run often enough to get code of its own: 20 s at most
    await untilTiers(page, (t) => Object.values(t).every((x) => x === 'M'), 20000).catch((e) => {
      if (e.name !== 'TimeoutError') throw e;
    });
    await measureFramePath(page, `in Maglev code (${JSON.stringify(await page.evaluate(TIERS))})`, MAGLEV_ALLOWED);
    assert.deepEqual(errors, []);
    await page.close();
  } finally {
    await maglev.close();
  }
});

/// The tiers of the charts' functions (those reachable from the page; a build without them,
/// e.g. main's uPlot charts, has fewer). Not Plots.redraw: V8 inlines it into Plots.push, and an
/// inlined function's own code is never optimised.
const CHART_TIERS = `(() => {
  const a = window.anthrodyn.app, p = a.plots, c = p.charts[0].chart, fns = { tickFn: a.tickFn, tick: a.tick, push: p.push };
  if (c) Object.assign(fns, { draw: c.draw, axisLines: c.axisLines, axisLabels: c.axisLabels, tickPixel: c.tickPixel, label: c.axes[0].labels.label });
  const o = {};
  for (const k in fns) { const s = %GetOptimizationStatus(fns[k]); o[k] = s & 32 ? 'T' : s & 16 ? 'M' : s & 16384 ? 'B' : 'I'; }
  return o;
})()`;

test('a chart redraw allocates at most a few boxed numbers, after the Maglev and after the TurboFan tier-up (10 standing humans)', async (t) => {
  const { page, errors } = await openApp(env);
  await page.evaluate(async () => {
    const a = window.anthrodyn, b = a.bridge, plots = a.app.plots;
    a.play(false);
    await b.callWith({ reframe: true }, 'setHumans', Array.from({ length: 10 }, () => ({})));
    await b.callWith({ reframe: true }, 'runScenario', 'stand');
    await a.settled();
    a.app.viewer.renderer.render = () => {};
    a.app.hudAt = Infinity; // (the HUD's strings held off; the charts redraw)
    // the charts redrawn, counted from outside (plots.lastDraw changes once per redraw call, which
    // draws one chart, or all four after a gap of over 150 ms)
    window.perfRedraws = 0;
    let last = plots.lastDraw;
    const perfCount = () => {
      const v = plots.lastDraw; // (Infinity: held off by the test)
      if (v !== last && v !== Infinity) window.perfRedraws += v - last > 150 ? plots.charts.length : 1;
      last = v;
      requestAnimationFrame(perfCount);
    };
    requestAnimationFrame(perfCount);
    a.play(true);
  });
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('HeapProfiler.enable');
  const state = () => page.evaluate(() => ({ frames: window.anthrodyn.frames(), redraws: window.perfRedraws, t: window.anthrodyn.time() }));
  /// The frame callback's bytes (the frame path and the charts, wherever V8 inlined what) per
  /// frame over CHART_FRAMES frames, the redraw on or held off; and the redraws.
  const sample = async (label, on) => {
    await page.evaluate((on) => { window.anthrodyn.app.plots.lastDraw = on ? performance.now() : Infinity; }, on);
    const before = await state();
    await cdp.send('HeapProfiler.startSampling', { samplingInterval: 16, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true });
    await untilFrames(page, before.frames + CHART_FRAMES);
    const { profile } = await cdp.send('HeapProfiler.stopSampling');
    const after = await state();
    const frames = after.frames - before.frames, redraws = after.redraws - before.redraws, h = heapSplit(profile, frames, { tickFn: true });
    assert.ok(after.t > before.t && (on ? redraws > frames / 6 : redraws === 0), `${label}: ${JSON.stringify({ on, before, after })}`);
    assert.equal(await page.evaluate(() => window.anthrodyn.error()), null);
    return { frames, redraws, bytes: h.heapFramePath + h.heapCharts, functions: h.heapFramePathFunctions };
  };
  // A chart redraw's bytes: the frame callback's bytes per frame with the redraw on less those
  // with it held off, times frames per redraw. (Under an optimising tier Plots.redraw and what it
  // calls may be inlined into the frame callback, and the bundle's one file names no module: so
  // by difference, not by function.)
  const measure = async (label, strict) => {
    const off = await sample(label, false), on = await sample(label, true);
    const perRedraw = ((on.bytes - off.bytes) * on.frames) / on.redraws;
    t.diagnostic(`${label}: ${perRedraw.toFixed(1)} B per chart redraw (${on.redraws} redraws in ${on.frames} frames; ` +
      `${on.bytes.toFixed(1)} B per frame with the redraw, ${off.bytes.toFixed(1)} without)`);
    assert.ok(perRedraw <= CHART_ALLOWED,
      `${label}: ${perRedraw.toFixed(1)} B per chart redraw (at most ${CHART_ALLOWED}; ${on.redraws} redraws in ${on.frames} frames), ` +
      `by function (B per frame): ${JSON.stringify(on.functions)}`);
  };
  const untilTiers = (ok) => until(page, `(${ok.toString()})(${CHART_TIERS})`, undefined, 180000);
  await until(page, () => window.anthrodyn.app.recorder.count > 650, undefined, 180000);
  await untilTiers((t) => Object.values(t).every((x) => x === 'M' || x === 'T'));
  await measure(`in optimised code (${JSON.stringify(await page.evaluate(CHART_TIERS))})`);
  await untilTiers((t) => Object.values(t).every((x) => x === 'T'));
  await measure(`in TurboFan code (${JSON.stringify(await page.evaluate(CHART_TIERS))})`);
  assert.deepEqual(errors, []);
  await page.close();
});
