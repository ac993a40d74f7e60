// Summary of one scripts/bench.sh run: DIR/summary.md from DIR/bench.json (Google
// Benchmark), DIR/fig1_fit.json (native-bench/fig1.mjs), DIR/portable_*.jsonl (the
// portable harness natively and under Node) and DIR/portable_mujoco.jsonl (ours against
// MuJoCo's WebAssembly build, native-bench/portable/mujoco_wasm.mjs). Prints the Markdown; exit 1 if any case
// reported an error. Machine details come from BENCH_* environment variables set by
// scripts/bench.sh. Targets are REPORTED (met / not met), never asserted.
//
//   node native-bench/portable/summary.mjs DIR
import fs from 'node:fs';
import path from 'node:path';

const dir = process.argv[2];
if (!dir) {
  console.error('usage: node native-bench/portable/summary.mjs DIR');
  process.exit(2);
}
const env = process.env;
const read = (f) => (fs.existsSync(path.join(dir, f)) ? fs.readFileSync(path.join(dir, f), 'utf8') : null);
let errors = 0;

// ---- Google Benchmark: median (or single-run) CPU time per call, by method and K --------
const bench = JSON.parse(read('bench.json') ?? '{"benchmarks":[]}');
const gb = new Map();  // method -> Map(K -> ns)
const hasMedian = bench.benchmarks.some((b) => b.aggregate_name === 'median');
for (const b of bench.benchmarks) {
  if (b.error_occurred) {
    console.error(`error: ${b.name}: ${b.error_message}`);
    ++errors;
    continue;
  }
  const m = /^(Fig1|Scale)\/(\w+)\/(\d+)$/.exec(b.run_name ?? b.name);
  if (!m) continue;
  if (hasMedian ? b.aggregate_name !== 'median' : b.run_type === 'aggregate') continue;
  const scale = { ns: 1, us: 1e3, ms: 1e6, s: 1e9 }[b.time_unit ?? 'ns'];
  if (!gb.has(m[2])) gb.set(m[2], new Map());
  gb.get(m[2]).set(Number(m[3]), b.cpu_time * scale);
}
const Ks = [...new Set([...gb.values()].flatMap((t) => [...t.keys()]))].sort((a, b) => a - b);
const fmt = (ns) => (ns === undefined ? '–' : ns >= 1e6 ? `${(ns / 1e6).toFixed(2)} ms` : `${(ns / 1e3).toFixed(ns < 1e4 ? 2 : 1)} µs`);
const yes = (ok) => (ok ? 'met' : '**not met**');

const lines = [];
const quick = env.BENCH_QUICK === '1';
lines.push(`# anthrodyn benchmark run (${quick ? 'quick smoke run: K <= 10, min time 0.01 s — numbers are rough' : 'full'})`);
lines.push('');
lines.push(`- date: ${new Date().toISOString().replace(/\.\d+Z$/, 'Z')}, commit ${env.BENCH_COMMIT ?? '?'}`);
lines.push(`- machine: ${env.BENCH_CPU ?? '?'}, ${env.BENCH_CORES ?? '?'} cores (shared); load average (1/5/15 min) ${env.BENCH_LOAD_START ?? '?'} at start, ${env.BENCH_LOAD_END ?? '?'} at end`);
lines.push(`- native: ${env.BENCH_CXX ?? '?'}, ${env.BENCH_NATIVE_FLAGS ?? '?'}; wasm: ${env.BENCH_EMCC ?? 'none'}, -O3 -fwasm-exceptions; Node ${env.BENCH_NODE ?? '?'}`);
lines.push(`- run time (builds excluded): ${Number(env.BENCH_RUN_S ?? NaN).toFixed(1)} s`);
lines.push('');

// ---- Fig. 1 fit ----------------------------------------------------------------------------
const fit = JSON.parse(read('fig1_fit.json') ?? '{}');
lines.push('## Fig. 1: one step against the number of humans (CPU time, least squares)');
lines.push('');
lines.push('| method | slope [ns/human] | intercept [ns] | R² | ns/human at K min | ns/human at K max | K max / K min per human |');
lines.push('|---|---:|---:|---:|---:|---:|---:|');
for (const [m, f] of Object.entries(fit))
  lines.push(`| ${m} | ${f.slope_ns_per_human.toFixed(1)} | ${f.intercept_ns.toFixed(0)} | ${f.r2.toFixed(5)} | ${f.ns_per_human_k_min.toFixed(1)} (K=${f.k_min}) | ${f.ns_per_human_k_max.toFixed(1)} (K=${f.k_max}) | ${f.per_human_ratio.toFixed(3)} |`);
lines.push('');
for (const [m, f] of Object.entries(fit))
  lines.push(`- ${m}: R² ≥ 0.99 ${yes(f.r2 >= 0.99)}; per-human cost at K=${f.k_max} within 1.3× of K=${f.k_min} ${yes(f.per_human_ratio <= 1.3)}`);
lines.push('');

// ---- Google Benchmark table ------------------------------------------------------------------
if (gb.size) {
  lines.push(`## Google Benchmark: one call, CPU time (${hasMedian ? 'median of 3 repetitions' : 'single run'})`);
  lines.push('');
  lines.push(`| case | ${Ks.map((k) => `K=${k}`).join(' | ')} |`);
  lines.push(`|---|${Ks.map(() => '---:').join('|')}|`);
  for (const [m, t] of gb) lines.push(`| ${m} | ${Ks.map((k) => fmt(t.get(k))).join(' | ')} |`);
  lines.push('');
  lines.push('Per human (ns):');
  lines.push('');
  lines.push(`| case | ${Ks.map((k) => `K=${k}`).join(' | ')} |`);
  lines.push(`|---|${Ks.map(() => '---:').join('|')}|`);
  for (const [m, t] of gb) lines.push(`| ${m} | ${Ks.map((k) => (t.has(k) ? (t.get(k) / k).toFixed(0) : '–')).join(' | ')} |`);
  lines.push('');
  const aba = gb.get('ABA');
  const ratioRow = (name, target) => {
    const t = gb.get(name);
    if (!aba || !t) return;
    const r = Ks.filter((k) => t.has(k) && aba.has(k)).map((k) => t.get(k) / aba.get(k));
    lines.push(`| ${name} / ABA | ${Ks.map((k) => (t.has(k) && aba.has(k) ? (t.get(k) / aba.get(k)).toFixed(2) : '–')).join(' | ')} | ≤ ${target}: ${yes(Math.max(...r) <= target)} (max ${Math.max(...r).toFixed(2)}) |`);
  };
  lines.push('Ratios to ABA at the same K:');
  lines.push('');
  lines.push(`| ratio | ${Ks.map((k) => `K=${k}`).join(' | ')} | target |`);
  lines.push(`|---|${Ks.map(() => '---:').join('|')}|---|`);
  ratioRow('Lagrange', 2);
  ratioRow('Hybrid_m33', 1.5);
  lines.push('');
}

// ---- WASM against native ---------------------------------------------------------------------
const jsonl = (f) => (read(f) ?? '').split('\n').filter((l) => l.trim().startsWith('{')).map((l) => JSON.parse(l));
const native = jsonl('portable_native.jsonl'), wasm = jsonl('portable_wasm.jsonl'), scalar = jsonl('portable_wasm_scalar.jsonl');
for (const r of [...native, ...wasm, ...scalar])
  if (r.error) {
    console.error(`error: ${r.label} ${r.case} K=${r.K}: ${r.error}`);
    ++errors;
  }
const key = (r) => `${r.case}/${r.K}`;
const W = new Map(wasm.filter((r) => !r.error).map((r) => [key(r), r]));
const S = new Map(scalar.filter((r) => !r.error).map((r) => [key(r), r]));
lines.push('## WASM against native (portable harness: median CPU time of one call)');
lines.push('');
if (!wasm.length) {
  lines.push('WASM part skipped (emscripten not installed).');
} else {
  // wasm: the module's build (-msimd128 unless configured with ANTHRODYN_WASM_SIMD=OFF);
  // scalar: the same core without SIMD, beside it (BENCH_SCALAR=0 skips it)
  const withScalar = S.size > 0;
  lines.push(`| case | K | native | wasm | wasm/native |${withScalar ? ' wasm scalar | scalar/native |' : ''}`);
  lines.push(`|---|---:|---:|---:|---:|${withScalar ? '---:|---:|' : ''}`);
  const ratios = [], sratios = [];
  for (const n of native.filter((r) => !r.error)) {
    const w = W.get(key(n)), s = S.get(key(n));
    if (!w) continue;
    ratios.push(w.ns / n.ns);
    if (s) sratios.push(s.ns / n.ns);
    lines.push(`| ${n.case} | ${n.K} | ${fmt(n.ns)} | ${fmt(w.ns)} | ${(w.ns / n.ns).toFixed(2)} |` +
      (withScalar ? ` ${s ? fmt(s.ns) : '–'} | ${s ? (s.ns / n.ns).toFixed(2) : '–'} |` : ''));
  }
  const gmean = (a) => Math.exp(a.reduce((x, y) => x + Math.log(y), 0) / a.length);
  lines.push('');
  lines.push(`wasm/native: geometric mean ${gmean(ratios).toFixed(2)}, range ${Math.min(...ratios).toFixed(2)}–${Math.max(...ratios).toFixed(2)}; ` +
    `target ≤ 1.4 on every case ${yes(Math.max(...ratios) <= 1.4)}` +
    (quick ? ' in this quick run (3 batches of 2 ms on a shared machine: rough; a full run decides)' : '') +
    (sratios.length ? `; scalar build: geometric mean ${gmean(sratios).toFixed(2)}, range ${Math.min(...sratios).toFixed(2)}–${Math.max(...sratios).toFixed(2)}` : '') + '.');
}
lines.push('');

// ---- ours against MuJoCo's WebAssembly build ---------------------------------------------------
const mjRows = jsonl('portable_mujoco.jsonl');
for (const r of mjRows)
  if (r.error) {
    console.error(`error: ${r.label} ${r.case} K=${r.K}: ${r.error}`);
    ++errors;
  }
lines.push('## Ours against MuJoCo in WebAssembly (@mujoco/mujoco, one Node process: median CPU time of one step)');
lines.push('');
if (!mjRows.length) {
  lines.push('Skipped (no @mujoco/mujoco in node_modules, or no wasm module).');
} else {
  const per = new Map(mjRows.filter((r) => r.ns !== undefined).map((r) => [`${r.label}/${r.case}/${r.K}`, r]));
  const version = mjRows.find((r) => r.version)?.version ?? '?';
  lines.push(`MuJoCo ${version}; the same K humans (16 bodies, hinges per joint in one MJCF body, free pelvis), constraints and contacts off, dt = 1 ms; body positions, velocities and accelerations checked first.`);
  lines.push('');
  lines.push('| case | K | ours per human | MuJoCo per human | ours / MuJoCo | rel. diff: positions, velocities, accelerations |');
  lines.push('|---|---:|---:|---:|---:|---:|');
  const euler = [];
  for (const r of mjRows.filter((x) => x.ratio !== undefined)) {
    const o = per.get(`wasm_ours/${r.case}/${r.K}`), m = per.get(`wasm_mujoco/${r.case}/${r.K}`);
    if (r.case === 'Step_Euler') euler.push(r.ratio);
    const e = (x) => (x === undefined ? '–' : x.toExponential(1));
    lines.push(`| ${r.case} | ${r.K} | ${fmt(o?.ns_per_human)} | ${fmt(m?.ns_per_human)} | ${r.ratio.toFixed(2)} | ${e(r.pose_rel_diff)}, ${e(r.vel_rel_diff)}, ${e(r.accel_rel_diff)} |`);
  }
  lines.push('');
  if (euler.length) lines.push(`Euler step, ours ≤ 0.5× MuJoCo's at every K: ${yes(Math.max(...euler) <= 0.5)} (${Math.min(...euler).toFixed(2)}–${Math.max(...euler).toFixed(2)}×).`);
}
lines.push('');
const md = lines.join('\n');
fs.writeFileSync(path.join(dir, 'summary.md'), md);
console.log(md);
if (errors) {
  console.error(`${errors} case(s) failed`);
  process.exit(1);
}
