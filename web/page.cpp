#include "web/page.hpp"

namespace pma::web {

// The page reads /api/config once, then one event stream (/api/stream) for the runs table and the selected run;
// campaigns are polled. Element ids and data-* attributes are what the browser tests read (docs/web.md).
const std::string_view kIndexHtml = R"PMAPAGE(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>pma monitor</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body{font:13px system-ui,sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#263238;color:#fff;padding:6px 12px;display:flex;gap:16px;align-items:center}
header h1{font-size:15px;margin:0}header button{background:none;border:0;color:#b0bec5;font:inherit;cursor:pointer}
header button.on{color:#fff;text-decoration:underline}#conn{margin-left:auto;font-size:12px}
main{padding:8px 12px}table{border-collapse:collapse;background:#fff;margin-bottom:8px}
th,td{border:1px solid #ddd;padding:2px 6px;text-align:right}th{background:#eceff1}td:first-child,th:first-child{text-align:left}
tr.sel td{background:#e3f2fd}tbody tr{cursor:pointer}.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(420px,1fr));gap:8px}
.card{background:#fff;border:1px solid #ddd;padding:4px;height:260px;position:relative}.card canvas{width:100%!important;height:230px!important}
.card h3{margin:0;font-size:12px;font-weight:600}#markers{font-size:12px;margin:4px 0}.muted{color:#888}
fieldset{display:inline-block;border:1px solid #ccc;margin:0 8px 8px 0}input{width:70px}#ctlmsg{font-size:12px}
.hidden{display:none}
</style></head><body>
<header><h1>pma monitor</h1><button id="tab-runs" class="on">Runs</button><button id="tab-campaigns">Campaigns</button>
<span id="conn" class="muted">connecting…</span></header>
<main>
<section id="runs-view">
<table id="runs"><thead><tr><th>run</th><th>mode</th><th>scenario</th><th>status</th><th>step</th><th>ISE so far</th>
<th>faults</th><th>late</th><th>missing</th><th>period p50 µs</th><th>period p99 µs</th></tr></thead><tbody></tbody></table>
<div id="nochart" class="muted hidden">Chart.js is not installed on this machine (apt-get install libjs-chart.js): no plots.</div>
<div id="run-detail" class="hidden">
<h2 id="run-title" style="font-size:14px;margin:4px 0"></h2>
<div id="controls" class="hidden">
<fieldset><legend>token</legend><input id="token" style="width:260px" placeholder="printed at start-up"></fieldset>
<fieldset><legend>disturbance</legend><select id="d-profile"><option>step</option><option>pulse</option><option>sinusoid</option><option>noise</option></select>
window <input id="d-window" value="1.0:1.2" title="T_ALPHA:T_BETA s"> amplitude <input id="d-amplitude" value="5">
<button id="d-send">inject</button></fieldset>
<fieldset><legend>gains (all axes)</legend>kp <input id="g-kp" placeholder="kp"> ki <input id="g-ki" placeholder="ki"> k_alpha <input id="g-ka" placeholder="k_alpha"> k_beta <input id="g-kb" placeholder="k_beta">
<button id="g-send">apply</button></fieldset>
<fieldset><legend>run</legend><button id="s-send">stop</button></fieldset>
<div id="ctlmsg" class="muted"></div></div>
<ul id="markers"></ul>
<div id="plots" class="grid" data-points="0" data-updates="0" data-last-step="-1"></div>
</div>
</section>
<section id="campaigns-view" class="hidden">
<div>campaign: <select id="campaign"></select> <span id="campaign-info" class="muted"></span></div>
<div class="grid"><div class="card"><h3>best so far against evaluations</h3><canvas id="c-best"></canvas></div></div>
<h3>studies</h3><table id="studies"><thead><tr><th>study</th><th>algorithm</th><th>seed</th><th>scenario</th><th>backend</th>
<th>status</th><th>evaluations</th><th>failures</th><th>best f</th></tr></thead><tbody></tbody></table>
<h3>workers</h3><table id="workers"><thead><tr><th>worker</th><th>state</th><th>evaluations</th><th>failures</th>
<th>per minute</th></tr></thead><tbody></tbody></table>
</section>
</main>
<script src="/chart.js"></script>
<script>
'use strict';
const MAX_POINTS = 1500;  // per series in the page: every other point goes beyond it (drawing cost)
const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf'];
const S = {cfg: null, run: null, es: null, data: null, charts: [], updates: 0, campaign: null, cchart: null};
const $ = id => document.getElementById(id);
const fmt = (v, d) => v === null || v === undefined ? '—' : (typeof v === 'number' ? (d === undefined ? v : v.toPrecision(d)) : v);
const hasChart = typeof Chart !== 'undefined';

// Disturbance windows (shaded) and gains changes (dashed) on the time plots.
const markerPlugin = {id: 'pmaMarkers', beforeDatasetsDraw(chart) {
  if (!chart.options.plugins.pmaMarkers || !S.data) return;
  const {ctx, chartArea: a, scales: {x}} = chart, h = S.data.h;
  ctx.save();
  ctx.fillStyle = 'rgba(255,152,0,0.22)';
  for (const [f, l] of S.data.disturbances) {
    const x0 = Math.max(x.getPixelForValue(f * h), a.left), x1 = Math.min(x.getPixelForValue((l + 1) * h), a.right);
    if (x1 > x0) ctx.fillRect(x0, a.top, x1 - x0, a.bottom - a.top);
  }
  ctx.strokeStyle = '#6a1b9a'; ctx.setLineDash([4, 3]);
  for (const g of S.data.gains) {
    const px = x.getPixelForValue(g * h);
    if (px >= a.left && px <= a.right) { ctx.beginPath(); ctx.moveTo(px, a.top); ctx.lineTo(px, a.bottom); ctx.stroke(); }
  }
  ctx.restore();
}};
if (hasChart) Chart.register(markerPlugin); else $('nochart').classList.remove('hidden');

function lineChart(canvas, xTitle, yTitle, datasets, markers) {
  return new Chart(canvas, {type: 'line', data: {datasets},
    options: {animation: false, parsing: false, normalized: true, responsive: true, maintainAspectRatio: false,
      elements: {point: {radius: 0}, line: {borderWidth: 1.5}}, events: [],
      scales: {x: {type: 'linear', title: {display: true, text: xTitle}}, y: {title: {display: true, text: yTitle}}},
      plugins: {pmaMarkers: markers, legend: {labels: {boxWidth: 10}}, decimation: {enabled: false}}}});
}

function card(title) {
  const div = document.createElement('div'); div.className = 'card';
  div.innerHTML = '<h3></h3><canvas></canvas>'; div.firstChild.textContent = title;
  $('plots').appendChild(div); return div.lastChild;
}

function renderTable(t) {
  const body = $('runs').tBodies[0];
  body.replaceChildren();
  for (const r of t.runs) {
    const tr = body.insertRow();
    tr.dataset.run = r.id; tr.dataset.step = r.step; tr.dataset.status = r.status;
    if (r.id === S.run) tr.className = 'sel';
    const obs = r.period_observed ? '~' : '';
    for (const v of [r.id, r.mode || '—', r.scenario, r.status, `${Math.max(r.step, 0)}/${r.steps}`, fmt(r.ise, 5), r.faults,
                     fmt(r.late_commands), fmt(r.missing_commands),
                     r.period_p50_us === null ? '—' : obs + r.period_p50_us.toFixed(0),
                     r.period_p99_us === null ? '—' : obs + r.period_p99_us.toFixed(0)]) {
      tr.insertCell().textContent = v;
    }
    tr.onclick = () => select(r.id);
  }
  $('runs').dataset.rows = t.runs.length;
  if (!S.run && t.runs.length && !location.hash) select(t.runs[t.runs.length - 1].id);
}

function select(id) {
  if (S.run === id && S.data) return;
  S.run = id;
  history.replaceState(null, '', '#run=' + encodeURIComponent(id));
  resetPlots();
  $('run-detail').classList.remove('hidden'); $('run-title').textContent = 'run ' + id;
  openStream();
}

function resetPlots() {
  S.data = null;
  for (const c of S.charts) c.destroy();
  S.charts = []; $('plots').replaceChildren(); $('markers').replaceChildren();
  $('plots').dataset.points = 0; $('plots').dataset.lastStep = -1;
}

// Every other point goes (the first and last stay) while a series is longer than MAX_POINTS: one update may bring
// more points than the budget (a fast run between two stream events).
function thin(d) {
  if (d.k.length <= MAX_POINTS) return false;
  while (d.k.length > MAX_POINTS) {
    const keep = (_, i) => i % 2 === 0 || i === d.k.length - 1;
    for (const key of ['k', 't', 'ise']) d[key] = d[key].filter(keep);
    d.xi = d.xi.map(a => a.filter(keep)); d.ref = d.ref.map(a => a.filter(keep));
  }
  return true;
}

function onRun(v) {
  if (v.run.id !== S.run) return;
  if (!S.data) {
    S.data = {dim: v.dim, h: v.h, k: [], t: [], ise: [], xi: [...Array(v.dim)].map(() => []), ref: [...Array(v.dim)].map(() => []),
              disturbances: [], gains: []};
    if (hasChart) buildCharts(v.dim);
  }
  const d = S.data, before = d.k.length;
  for (let i = 0; i < v.k.length; ++i) {
    if (d.k.length && v.k[i] <= d.k[d.k.length - 1]) continue;
    d.k.push(v.k[i]); d.t.push(v.t[i]); d.ise.push(v.ise[i]);
    for (let j = 0; j < v.dim; ++j) { d.xi[j].push(v.xi[j][i]); d.ref[j].push(v.ref[j][i]); }
  }
  const thinned = thin(d);
  d.disturbances = v.disturbances; d.gains = v.gains;
  const ul = $('markers'); ul.replaceChildren();
  for (const [f, l] of d.disturbances) {
    const li = document.createElement('li'); li.className = 'disturbance'; li.dataset.first = f; li.dataset.last = l;
    li.textContent = `disturbance: steps ${f}..${l} (t = ${(f * d.h).toFixed(3)}..${(l * d.h).toFixed(3)} s)`; ul.appendChild(li);
  }
  for (const g of d.gains) {
    const li = document.createElement('li'); li.className = 'gains'; li.dataset.step = g;
    li.textContent = `gains from step ${g}`; ul.appendChild(li);
  }
  if (hasChart) updateCharts(thinned ? 0 : before);
  const p = $('plots');
  p.dataset.points = d.k.length; p.dataset.lastStep = d.k.length ? d.k[d.k.length - 1] : -1;
  p.dataset.updates = ++S.updates; p.dataset.live = v.run.live; d.finished = !v.run.live;
}

function buildCharts(dim) {
  for (let j = 0; j < dim; ++j) {
    S.charts.push(lineChart(card(`axis ${j}: ξ and ξ* against time`), 't [s]', `ξ${j}`, [
      {label: `ξ${j}`, data: [], borderColor: COLORS[0]}, {label: `ξ*${j}`, data: [], borderColor: COLORS[1], borderDash: [5, 3]}], true));
  }
  if (dim >= 2) {
    S.charts.push(lineChart(card('phase plane ξ0, ξ1'), 'ξ0', 'ξ1', [
      {label: 'ξ', data: [], borderColor: COLORS[0]}, {label: 'ξ*', data: [], borderColor: COLORS[1], borderDash: [5, 3]}], false));
  }
  S.charts.push(lineChart(card('ISE so far'), 't [s]', 'ISE', [{label: 'ISE', data: [], borderColor: COLORS[2]}], true));
  S.charts.forEach((c, i) => { c.canvas.id = 'chart-' + i; });
}

// Appends the points from index `from` on; everything again after a thinning (from = 0).
function updateCharts(from) {
  const d = S.data, xy = (xs, ys) => xs.slice(from).map((x, i) => ({x, y: ys[from + i]}));
  const put = (ds, points) => { if (from === 0) ds.data = points; else ds.data.push(...points); };
  let c = 0;
  for (let j = 0; j < d.dim; ++j, ++c) {
    put(S.charts[c].data.datasets[0], xy(d.t, d.xi[j])); put(S.charts[c].data.datasets[1], xy(d.t, d.ref[j]));
  }
  if (d.dim >= 2) {
    put(S.charts[c].data.datasets[0], xy(d.xi[0], d.xi[1])); put(S.charts[c].data.datasets[1], xy(d.ref[0], d.ref[1])); ++c;
  }
  put(S.charts[c].data.datasets[0], xy(d.t, d.ise));
  for (const chart of S.charts) { chart.update('none'); chart.canvas.dataset.points = chart.data.datasets[0].data.length; }
}

function openStream() {
  if (S.es) S.es.close();
  S.es = new EventSource('/api/stream' + (S.run ? '?run=' + encodeURIComponent(S.run) + '&after=-1' : ''));
  S.es.addEventListener('table', e => renderTable(JSON.parse(e.data)));
  S.es.addEventListener('run', e => onRun(JSON.parse(e.data)));
  S.es.onopen = () => { $('conn').textContent = 'live'; };
  // A finished run's plots stay when the server goes (a `pma run`'s monitor stops with its run); a live run's are
  // fetched again from the start once the stream is back.
  S.es.onerror = () => {
    $('conn').textContent = 'disconnected (retrying)';
    if (S.run && !(S.data && S.data.finished)) resetPlots();
  };
}

// ---- controls (only when the monitor enabled them) ----
async function control(what, body) {
  const res = await fetch(`/api/runs/${encodeURIComponent(S.run)}/${what}`, {method: 'POST',
    headers: {'Content-Type': 'application/json', 'X-PMA-Token': $('token').value.trim()}, body: JSON.stringify(body)});
  const j = await res.json().catch(() => ({error: res.statusText}));
  $('ctlmsg').textContent = `${what}: ${res.ok ? j.result : 'refused (' + res.status + '): ' + j.error}`;
}
$('d-send').onclick = () => {
  const [a, b] = $('d-window').value.split(':').map(Number);
  control('disturb', {profile: $('d-profile').value, window: [a, b], amplitude: Number($('d-amplitude').value)});
};
$('g-send').onclick = () => control('gains', {gains: ['g-kp', 'g-ki', 'g-ka', 'g-kb'].map(id => Number($(id).value))});
$('s-send').onclick = () => control('stop', {});
$('token').onchange = () => sessionStorage.setItem('pma-token', $('token').value);

// ---- campaigns ----
async function loadCampaigns() {
  const list = (await (await fetch('/api/campaigns')).json()).campaigns;
  const sel = $('campaign'), names = list.map(c => c.name);
  if ([...sel.options].map(o => o.value).join() !== names.join()) {
    sel.replaceChildren(...names.map(n => new Option(n, n)));
    if (S.campaign && names.includes(S.campaign)) sel.value = S.campaign;
  }
  if (!names.length) { $('campaign-info').textContent = 'no campaign database found'; return; }
  S.campaign = sel.value || names[0];
  const c = await (await fetch('/api/campaigns/' + encodeURIComponent(S.campaign))).json();
  if (c.error) { $('campaign-info').textContent = c.error; return; }
  $('campaign-info').textContent = c.file;
  const st = $('studies').tBodies[0]; st.replaceChildren();
  for (const s of c.studies) {
    const tr = st.insertRow(); tr.dataset.study = s.id; tr.dataset.evaluations = s.evaluations;
    for (const v of [s.id, s.algorithm, fmt(s.seed), s.scenario, s.backend, s.status, `${s.evaluations}/${fmt(s.budget)}`, s.failures, fmt(s.best_f, 6)]) tr.insertCell().textContent = v;
  }
  // The running campaign's pool when it serves the page (state, requests held); else what the database shows.
  const wt = $('workers').tBodies[0]; wt.replaceChildren();
  const stored = Object.fromEntries(c.workers.map(w => [w.name, w]));
  const rows = c.pool ? c.pool.map(p => ({name: p.name, state: p.state === 'ready' ? (p.in_flight ? `busy (${p.in_flight}/${p.capacity})` : 'idle') : p.state,
    evaluations: (stored[p.name] || {}).evaluations || 0, failures: (stored[p.name] || {}).failures || 0, per_minute: (stored[p.name] || {}).per_minute || 0}))
    : c.workers;
  for (const w of rows) {
    const tr = wt.insertRow(); tr.dataset.worker = w.name; tr.dataset.state = w.state;
    for (const v of [w.name, w.state, w.evaluations, w.failures, w.per_minute.toFixed(1)]) tr.insertCell().textContent = v;
  }
  if (!hasChart) return;
  const datasets = c.studies.map((s, i) => ({label: `${s.id} (${s.algorithm})`, data: s.best.map(([x, y]) => ({x, y})),
    borderColor: COLORS[i % COLORS.length], stepped: true}));
  if (!S.cchart) S.cchart = lineChart($('c-best'), 'evaluations', 'best f', datasets, false);
  S.cchart.data.datasets = datasets;
  // Values spanning decades (an ISE) read on a log axis, which needs them all positive.
  S.cchart.options.scales.y.type = datasets.every(ds => ds.data.every(p => p.y > 0)) ? 'logarithmic' : 'linear';
  S.cchart.update('none');
  $('c-best').dataset.series = datasets.length;
}
$('campaign').onchange = () => { S.campaign = $('campaign').value; loadCampaigns(); };
function tab(name) {
  $('tab-runs').classList.toggle('on', name === 'runs'); $('tab-campaigns').classList.toggle('on', name === 'campaigns');
  $('runs-view').classList.toggle('hidden', name !== 'runs'); $('campaigns-view').classList.toggle('hidden', name !== 'campaigns');
  if (name === 'campaigns') loadCampaigns();
}
$('tab-runs').onclick = () => tab('runs'); $('tab-campaigns').onclick = () => tab('campaigns');
setInterval(() => { if (!$('campaigns-view').classList.contains('hidden')) loadCampaigns(); }, 2000);

(async () => {
  S.cfg = await (await fetch('/api/config')).json();
  if (S.cfg.controls) { $('controls').classList.remove('hidden'); $('token').value = sessionStorage.getItem('pma-token') || ''; }
  const m = location.hash.match(/run=([^&]+)/);
  if (m) select(decodeURIComponent(m[1])); else openStream();
  if (location.hash.includes('campaigns')) tab('campaigns');
})();
</script></body></html>
)PMAPAGE";

}  // namespace pma::web
