// Fig. 1 of the seed paper, reproduced: time of one dynamics step against the number of
// humans, for ABA and Lagrange, with a least-squares line and R² per method.
//
//   node native-bench/fig1.mjs BENCH.json OUT.csv OUT.svg [FIT.json]
//
// BENCH.json is Google Benchmark's --benchmark_format=json output of the cases named
// "Fig1/<method>/<K>" (K = humans; native-bench/bench_scaling.cpp). With repetitions the
// median aggregate is used, else the single run. Time = CPU time of one call (the machine
// is shared: CPU time leaves out the time other processes hold the core). Writes the CSV
// (method,humans,dof,ns_per_step,ns_per_human), the SVG, and optionally the fit as JSON;
// prints per method: slope [ns/human], intercept [ns], R², and the per-human cost at the
// largest K against the smallest (K = 1000 vs K = 1 in the full run).
import fs from 'node:fs';

const [, , benchJson, outCsv, outSvg, outFit] = process.argv;
if (!benchJson || !outCsv || !outSvg) {
  console.error('usage: node native-bench/fig1.mjs BENCH.json OUT.csv OUT.svg [FIT.json]');
  process.exit(2);
}
const bench = JSON.parse(fs.readFileSync(benchJson, 'utf8'));
const all = (bench.benchmarks ?? []).filter((b) => !b.error_occurred);
const errors = (bench.benchmarks ?? []).filter((b) => b.error_occurred);
for (const b of errors) console.error(`${b.name}: ${b.error_message}`);
const hasMedian = all.some((b) => b.run_type === 'aggregate' && b.aggregate_name === 'median');
const rows = [];
for (const b of all) {
  const m = /^Fig1\/(\w+)\/(\d+)/.exec(b.run_name ?? b.name);
  if (!m) continue;
  if (hasMedian ? !(b.run_type === 'aggregate' && b.aggregate_name === 'median') : b.run_type === 'aggregate') continue;
  const scale = { ns: 1, us: 1e3, ms: 1e6, s: 1e9 }[b.time_unit ?? 'ns'];
  rows.push({ method: m[1], humans: Number(m[2]), ns: b.cpu_time * scale });
}
if (rows.length === 0) {
  console.error(`${benchJson}: no "Fig1/<method>/<K>" benchmark entries`);
  process.exit(2);
}
if (errors.length) process.exitCode = 1;
rows.sort((a, b) => a.method.localeCompare(b.method) || a.humans - b.humans);
fs.writeFileSync(outCsv, 'method,humans,dof,ns_per_step,ns_per_human\n' +
  rows.map((r) => `${r.method},${r.humans},${39 * r.humans},${r.ns.toFixed(1)},${(r.ns / r.humans).toFixed(1)}`).join('\n') + '\n');

/** Least-squares y = a + b x and its coefficient of determination. */
function fit(points) {
  const n = points.length;
  const mx = points.reduce((s, p) => s + p.x, 0) / n;
  const my = points.reduce((s, p) => s + p.y, 0) / n;
  let sxy = 0, sxx = 0, syy = 0;
  for (const p of points) {
    sxy += (p.x - mx) * (p.y - my);
    sxx += (p.x - mx) ** 2;
    syy += (p.y - my) ** 2;
  }
  const b = sxy / sxx, a = my - b * mx;
  const ssr = points.reduce((s, p) => s + (p.y - a - b * p.x) ** 2, 0);
  return { a, b, r2: syy > 0 ? 1 - ssr / syy : 1 };
}

const methods = [...new Set(rows.map((r) => r.method))];
const colors = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd'];
const W = 640, H = 420, L = 70, R = 20, T = 30, B = 50;
const xmax = Math.max(...rows.map((r) => r.humans));
const ymax = Math.max(...rows.map((r) => r.ns / 1e3)) * 1.05;
const X = (x) => L + (x / xmax) * (W - L - R);
const Y = (y) => H - B - (y / ymax) * (H - T - B);
let svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif" font-size="12">\n`;
svg += `<rect width="${W}" height="${H}" fill="white"/>\n`;
svg += `<line x1="${L}" y1="${H - B}" x2="${W - R}" y2="${H - B}" stroke="black"/><line x1="${L}" y1="${T}" x2="${L}" y2="${H - B}" stroke="black"/>\n`;
for (let i = 0; i <= 5; ++i) {
  const xv = (xmax * i) / 5, yv = (ymax * i) / 5;
  svg += `<text x="${X(xv)}" y="${H - B + 16}" text-anchor="middle">${Math.round(xv)}</text>`;
  svg += `<text x="${L - 6}" y="${Y(yv) + 4}" text-anchor="end">${yv.toFixed(yv < 10 ? 1 : 0)}</text>\n`;
}
svg += `<text x="${(L + W - R) / 2}" y="${H - 10}" text-anchor="middle">humans (39 DOF each)</text>`;
svg += `<text x="16" y="${(T + H - B) / 2}" transform="rotate(-90 16 ${(T + H - B) / 2})" text-anchor="middle">one dynamics step [µs]</text>\n`;
const summary = [];
const fits = {};
methods.forEach((m, k) => {
  const pts = rows.filter((r) => r.method === m).map((r) => ({ x: r.humans, y: r.ns / 1e3 }));
  const f = fit(pts);
  const c = colors[k % colors.length];
  svg += `<line x1="${X(0)}" y1="${Y(f.a)}" x2="${X(xmax)}" y2="${Y(f.a + f.b * xmax)}" stroke="${c}" stroke-dasharray="4 3"/>\n`;
  for (const p of pts) svg += `<circle cx="${X(p.x)}" cy="${Y(p.y)}" r="3.5" fill="${c}"/>`;
  svg += `\n<text x="${L + 12}" y="${T + 16 + 18 * k}" fill="${c}">${m}: ${(f.b * 1e3).toFixed(0)} ns/human ${f.a < 0 ? '−' : '+'} ${Math.abs(f.a * 1e3).toFixed(0)} ns, R² = ${f.r2.toFixed(4)}</text>\n`;
  const lo = pts[0], hi = pts[pts.length - 1];
  const growth = (hi.y / hi.x) / (lo.y / lo.x);
  fits[m] = { slope_ns_per_human: f.b * 1e3, intercept_ns: f.a * 1e3, r2: f.r2, k_min: lo.x, k_max: hi.x,
    ns_per_human_k_min: (lo.y / lo.x) * 1e3, ns_per_human_k_max: (hi.y / hi.x) * 1e3, per_human_ratio: growth };
  summary.push(`${m}: slope ${(f.b * 1e3).toFixed(1)} ns/human, intercept ${(f.a * 1e3).toFixed(1)} ns, R^2 = ${f.r2.toFixed(5)}, ` +
    `per human ${(hi.y / hi.x * 1e3).toFixed(1)} ns at K=${hi.x} vs ${(lo.y / lo.x * 1e3).toFixed(1)} ns at K=${lo.x}: ${growth.toFixed(3)}x`);
});
svg += '</svg>\n';
fs.writeFileSync(outSvg, svg);
if (outFit) fs.writeFileSync(outFit, JSON.stringify(fits, null, 2) + '\n');
console.log(summary.join('\n'));
