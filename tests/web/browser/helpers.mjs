// Shared set-up of the browser tests: serve dist/ (scripts/web.sh builds it) and drive
// Debian's Chromium, headless, through playwright-core (no downloaded browser).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { serve } from '../static-server.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
export const ROOT = path.resolve(here, '../../..');
export const DIST = path.join(ROOT, 'dist');
export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

/// Start the server and the browser; returns {browser, url, close()}. args: more Chromium flags.
/// isolated: serve with COOP/COEP (the threaded module; static-server.mjs).
export async function start({ args = [], isolated = false } = {}) {
  if (!fs.existsSync(path.join(DIST, 'index.html')))
    throw new Error(`no ${DIST}/index.html: run scripts/web.sh build first`);
  const server = await serve(DIST, { isolated });
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'anthrodyn-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 800 },
    acceptDownloads: true,
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--no-first-run',
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
      ...args,
    ],
  });
  return {
    context,
    url: server.url,
    async close() {
      await context.close();
      await server.close();
      fs.rmSync(userDataDir, { recursive: true, force: true });
    },
  };
}

/// Open the app; collects console errors and page errors into `errors`.
export async function openApp(env, query = '') {
  const page = await env.context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(env.url + query);
  await page.waitForFunction(() => window.anthrodyn && window.anthrodyn.ready, null, { timeout: 30000 });
  return { page, errors };
}

/// Wait until fn (run in the page) returns true.
export function until(page, fn, arg, timeout = 30000) {
  return page.waitForFunction(fn, arg, { timeout, polling: 50 });
}

/// A V8 sampling heap profile (CDP HeapProfiler.stopSampling's `profile`) split into bytes per
/// animation frame by part of the page (tests/web/perf.mjs's header says which), and the
/// functions that allocated on the frame path. A sample is attributed to the nearest function
/// with a script (a builtin or API call counts as its caller's, named after it: "caller > builtin").
/// The frame path is what runs under App.tick; with `tickFn`, also what runs in App.tickFn, the
/// closure that calls it (requestAnimationFrame's callback): an optimising tier may inline tick
/// into it, and then no frame of the stack is named tick and the frame path's bytes count as other.
const PARTS = { hud: 'hud', redraw: 'charts', render: 'draw' };
export function heapSplit(profile, frames, { tickFn = false } = {}) {
  const bytes = { frame: 0, hud: 0, charts: 0, draw: 0, messages: 0, other: 0, measurement: 0 };
  const fns = new Map();
  let total = 0;
  const walk = (node, part, owner) => {
    const cf = node.callFrame, f = cf.functionName;
    if (cf.url) owner = `${f || '(anonymous)'} ${cf.url.split('/').pop()}:${cf.lineNumber + 1}:${cf.columnNumber + 1}`;
    if ((f === 'tick' || (tickFn && /(^|\.)tickFn$/.test(f))) && part === 'other') part = 'frame';
    else if (part === 'frame' && PARTS[f]) part = PARTS[f];
    else if (part === 'other' && (f === 'receive' || f === 'receiveFrame' || /onmessage/.test(f))) part = 'messages';
    const own = cf.url && f.startsWith('perf') ? 'measurement' : owner && owner.startsWith('perf') ? 'measurement' : part;
    if (node.selfSize) {
      total += node.selfSize;
      bytes[own] += node.selfSize;
      if (own === 'frame') { const key = cf.url ? owner : `${owner} > ${f || '(native)'}`; fns.set(key, (fns.get(key) || 0) + node.selfSize); }
    }
    for (const c of node.children) walk(c, part, owner);
  };
  walk(profile.head, 'other', null);
  const per = (x) => x / frames;
  return {
    heapTotal: total,
    heapBytesPerFrame: per(bytes.frame + bytes.hud + bytes.charts + bytes.draw),
    heapFramePath: per(bytes.frame), heapHud: per(bytes.hud), heapCharts: per(bytes.charts), heapDraw: per(bytes.draw),
    heapMessages: per(bytes.messages), heapOther: per(bytes.other), heapMeasurement: per(bytes.measurement),
    heapFramePathFunctions: Object.fromEntries([...fns].sort((x, y) => y[1] - x[1]).slice(0, 8).map(([k, v]) => [k, +per(v).toFixed(1)])),
  };
}
