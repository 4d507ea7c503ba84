// formation_console page: plain JavaScript, no build step, no library.
// The server holds the state (every browser sees the same); this page draws
// it, edits a draft mission and sends commands. Validation and paths come from
// the server (the coordinator's own Rust code), never from here.
'use strict';

// ---------- instrumentation: any JS error or failed request is recorded ----------
window.__consoleErrors = [];
window.addEventListener('error', (e) => window.__consoleErrors.push('error: ' + e.message));
window.addEventListener('unhandledrejection', (e) => window.__consoleErrors.push('rejection: ' + e.reason));
// Frame statistics (Performance API), read by the benchmark.
window.__consoleStats = { frames: 0, renderMs: 0, renderMsMax: 0, updates: 0, wsBytes: 0, rafGaps: [] };

const TOKEN = new URLSearchParams(location.search).get('token');
const $ = (id) => document.getElementById(id);
const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
const fmt = (x, d = 1) => (x === null || x === undefined || !isFinite(x)) ? '-' : Number(x).toFixed(d);

async function api(path, body) {
  const headers = { 'Content-Type': 'application/json' };
  if (TOKEN) headers.Authorization = 'Bearer ' + TOKEN;
  let r;
  try {
    r = await fetch(path, body === undefined ? { headers } : { method: 'POST', headers, body: JSON.stringify(body) });
  } catch (e) {
    window.__consoleErrors.push('request ' + path + ': ' + e);
    throw e;
  }
  if (!r.ok) {
    window.__consoleErrors.push('request ' + path + ': HTTP ' + r.status);
    throw new Error(path + ': HTTP ' + r.status);
  }
  return r.json();
}

// ---------- shared state ----------
const S = {
  snap: null,            // last snapshot from the server
  config: { tile_url: null, push_ms: 200 },
  trails: {},            // vehicle -> [[e, n], ...]
  series: {},            // slave -> [[t, err, eps], ...]
  events: [],            // event log
  lastMission: null,     // the mission last loaded through a console
  loadedPreview: null,   // preview of lastMission (paths drawn in Execute)
  draft: null,           // the mission being edited
  preview: null,         // server preview of the draft
  localErrors: {},       // field -> message (numbers that do not parse)
  view: 'plan',
  teamTouched: false,
};

// ---------- projection (the server's factors) ----------
function toLocal(lat, lon) {
  const o = S.snap ? S.snap.origin : null;
  if (!o) return [0, 0];
  return [(lon - o.lon0) * o.m_per_deg_lon, (lat - o.lat0) * o.m_per_deg_lat];
}
function toGeo(e, n) {
  const o = S.snap.origin;
  return [o.lat0 + n / o.m_per_deg_lat, o.lon0 + e / o.m_per_deg_lon];
}

// ---------- map (SVG, local metres) ----------
class MapView {
  constructor(svg, interactive) {
    this.svg = svg; this.interactive = interactive;
    this.cx = 0; this.cy = 20; this.scale = 2.0; // px per metre
    this.drag = null; this.dirty = true; this.fitted = false;
    svg.addEventListener('wheel', (ev) => { ev.preventDefault(); this.zoomAt(ev, ev.deltaY < 0 ? 1.25 : 0.8); }, { passive: false });
    svg.addEventListener('pointerdown', (ev) => this.down(ev));
    svg.addEventListener('pointermove', (ev) => this.move(ev));
    svg.addEventListener('pointerup', (ev) => this.up(ev));
    svg.addEventListener('contextmenu', (ev) => { ev.preventDefault(); if (this.interactive) this.remove(ev); });
  }
  size() { const r = this.svg.getBoundingClientRect(); return [r.width || 600, r.height || 400]; }
  px(p) { const [w, h] = this.size(); return [w / 2 + (p[0] - this.cx) * this.scale, h / 2 - (p[1] - this.cy) * this.scale]; }
  world(x, y) { const [w, h] = this.size(); return [this.cx + (x - w / 2) / this.scale, this.cy - (y - h / 2) / this.scale]; }
  evXY(ev) { const r = this.svg.getBoundingClientRect(); return [ev.clientX - r.left, ev.clientY - r.top]; }
  zoomAt(ev, f) {
    const [x, y] = this.evXY(ev); const before = this.world(x, y);
    this.scale = Math.min(200, Math.max(0.02, this.scale * f));
    const after = this.world(x, y); this.cx += before[0] - after[0]; this.cy += before[1] - after[1];
    this.dirty = true; schedule();
  }
  fit(points) {
    if (!points.length) return;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const p of points) { x0 = Math.min(x0, p[0]); x1 = Math.max(x1, p[0]); y0 = Math.min(y0, p[1]); y1 = Math.max(y1, p[1]); }
    const [w, h] = this.size();
    this.cx = (x0 + x1) / 2; this.cy = (y0 + y1) / 2;
    this.scale = Math.min(20, Math.max(0.05, 0.8 * Math.min(w / Math.max(x1 - x0, 150), h / Math.max(y1 - y0, 150))));
    this.fitted = true; this.dirty = true;
  }
  hitWaypoint(x, y) {
    if (!S.draft) return -1;
    let best = -1, bd = 10;
    S.draft.waypoints.forEach((w, i) => { const p = this.px(toLocal(w.lat, w.lon)); const d = Math.hypot(p[0] - x, p[1] - y); if (d < bd) { bd = d; best = i; } });
    return best;
  }
  down(ev) {
    if (ev.button !== 0) return;
    const [x, y] = this.evXY(ev);
    const wp = this.interactive ? this.hitWaypoint(x, y) : -1;
    this.drag = { x, y, wp, moved: false, cx: this.cx, cy: this.cy };
    this.svg.setPointerCapture(ev.pointerId);
  }
  move(ev) {
    if (!this.drag) return;
    const [x, y] = this.evXY(ev);
    if (Math.hypot(x - this.drag.x, y - this.drag.y) > 4) this.drag.moved = true;
    if (!this.drag.moved) return;
    if (this.drag.wp >= 0) {
      const [lat, lon] = toGeo(...this.world(x, y));
      S.draft.waypoints[this.drag.wp] = { lat: round7(lat), lon: round7(lon) };
      renderWaypointTable(); draftChanged(false);
    } else {
      this.cx = this.drag.cx - (x - this.drag.x) / this.scale; this.cy = this.drag.cy + (y - this.drag.y) / this.scale;
    }
    this.dirty = true; schedule();
  }
  up(ev) {
    if (!this.drag) return;
    const d = this.drag; this.drag = null;
    if (d.moved) { if (d.wp >= 0) draftChanged(true); return; }
    if (this.interactive && d.wp < 0 && S.snap) {
      const [lat, lon] = toGeo(...this.world(d.x, d.y));
      S.draft.waypoints.push({ lat: round7(lat), lon: round7(lon) });
      renderWaypointTable(); draftChanged(true);
    }
  }
  remove(ev) {
    const [x, y] = this.evXY(ev); const i = this.hitWaypoint(x, y);
    if (i >= 0) { S.draft.waypoints.splice(i, 1); renderWaypointTable(); draftChanged(true); }
  }
  // ---- drawing helpers (SVG strings) ----
  poly(points, cls) { return points.length < 2 ? '' : `<polyline class="${cls}" points="${points.map((p) => this.px(p).map((v) => v.toFixed(1)).join(',')).join(' ')}"/>`; }
  circle(p, r, cls, extra = '') { const q = this.px(p); return `<circle class="${cls}" cx="${q[0].toFixed(1)}" cy="${q[1].toFixed(1)}" r="${Math.max(0, r).toFixed(1)}" ${extra}/>`; }
  text(p, s, cls, dx = 8, dy = -6) { const q = this.px(p); return `<text class="${cls}" x="${(q[0] + dx).toFixed(1)}" y="${(q[1] + dy).toFixed(1)}">${esc(s)}</text>`; }
  background() {
    const [w, h] = this.size(); let out = '';
    if (S.config.tile_url && S.snap) out += this.tiles(w, h);
    // Grid: 1-2-5 steps, about 80 px apart.
    const raw = 80 / this.scale; const k = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * k).find((s) => s >= raw);
    const [x0, y1] = this.world(0, 0), [x1, y0] = this.world(w, h);
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) { const p = this.px([x, 0])[0]; out += `<line class="grid" x1="${p}" y1="0" x2="${p}" y2="${h}"/>`; }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) { const p = this.px([0, y])[1]; out += `<line class="grid" x1="0" y1="${p}" x2="${w}" y2="${p}"/>`; }
    // Scale bar (one grid step) and north arrow.
    const bar = step * this.scale;
    out += `<g class="scalebar"><line x1="12" y1="${h - 14}" x2="${12 + bar}" y2="${h - 14}"/><text x="12" y="${h - 20}">${step >= 1000 ? step / 1000 + ' km' : step + ' m'}</text></g>`;
    out += `<g class="north" transform="translate(${w - 24},30)"><path d="M0,-16 L7,8 L0,3 L-7,8 Z"/><text x="-4" y="22">N</text></g>`;
    return out;
  }
  tiles(w, h) {
    // Web Mercator tiles from the configured template (off by default).
    const o = S.snap.origin; const lat = o.lat0 * Math.PI / 180;
    const z = Math.max(0, Math.min(19, Math.round(Math.log2(156543.03 * Math.cos(lat) * this.scale))));
    const n = Math.pow(2, z);
    const tx = (lon) => (lon + 180) / 360 * n;
    const ty = (la) => { const r = la * Math.PI / 180; return (1 - Math.log(Math.tan(r) + 1 / Math.cos(r)) / Math.PI) / 2 * n; };
    const lon2 = (x) => x / n * 360 - 180;
    const lat2 = (y) => { const m = Math.PI - 2 * Math.PI * y / n; return 180 / Math.PI * Math.atan(0.5 * (Math.exp(m) - Math.exp(-m))); };
    const g0 = toGeo(...this.world(0, 0)), g1 = toGeo(...this.world(w, h));
    let out = '';
    for (let x = Math.floor(tx(g0[1])); x <= Math.floor(tx(g1[1])) && x - Math.floor(tx(g0[1])) < 12; x++) {
      for (let y = Math.floor(ty(g0[0])); y <= Math.floor(ty(g1[0])) && y - Math.floor(ty(g0[0])) < 12; y++) {
        const a = this.px(toLocal(lat2(y), lon2(x))), b = this.px(toLocal(lat2(y + 1), lon2(x + 1)));
        const url = S.config.tile_url.replace('{z}', z).replace('{x}', x).replace('{y}', y);
        out += `<image href="${esc(url)}" x="${a[0]}" y="${a[1]}" width="${b[0] - a[0]}" height="${b[1] - a[1]}" preserveAspectRatio="none"/>`;
      }
    }
    return out;
  }
  vehicles(drawTrails) {
    let out = '';
    if (!S.snap) return out;
    for (const v of S.snap.vehicles) {
      if (drawTrails && S.trails[v.name]) out += this.poly(S.trails[v.name], 'trail');
      if (!v.pos) continue;
      const q = this.px(v.pos);
      out += `<g class="vehicle ${v.light}" transform="translate(${q[0].toFixed(1)},${q[1].toFixed(1)}) rotate(${v.heading_deg.toFixed(0)})"><path d="M0,-9 L6,7 L0,3 L-6,7 Z"/></g>`;
      out += this.text(v.pos, v.name, 'vlabel');
    }
    return out;
  }
}

function round7(x) { return Math.round(x * 1e7) / 1e7; }

const planMap = new MapView($('plan-map'), true);
const execMap = new MapView($('exec-map'), false);

// ---------- draft mission ----------
const MORE = [
  // [field path, label, kind]
  ['speed_limits.min', 'speed limit min m/s', 'num'], ['speed_limits.max', 'speed limit max m/s', 'num'],
  ['constraints.master_wait_max', 'master wait max s', 'num'], ['constraints.master_waits_per_slave', 'master waits per slave', 'int'],
  ['constraints.resume_fraction', 'resume fraction', 'num'], ['constraints.infeasible_violations', 'infeasible after violations', 'int'],
  ['constraints.infeasible_duration', 'infeasible after s', 'num'], ['constraints.link_timeout', 'link timeout s', 'num'],
  ['method.progress_source', 'progress source', ['continuous', 'geometric', 'vehicle']], ['method.wait_behaviour', 'wait behaviour', ['station_keeping', 'stop']],
  ['method.tc1_check', 'TC1 check', ['position_error', 'distance_band']], ['method.path_model', 'path model', ['spherical', 'ellipsoidal']],
  ['method.prediction_horizon', 'TC2 prediction horizon s', 'num'], ['method.retreat_factor', 'retreat factor (x d_min)', 'num'],
  ['method.lead_in', 'lead-in m', 'num'], ['method.station_keeping_radius', 'station keeping radius m', 'num'],
  ['method.goto_tolerance', 'goto tolerance m', 'num'], ['method.speed_sync.gain', 'speed_sync gain', 'num'],
  ['method.speed_sync.speed_threshold', 'speed_sync threshold m/s', 'num'], ['method.speed_sync.min_interval', 'speed_sync min interval s', 'num'],
];

function defaultDraft(names) {
  const team = names.map((n, i) => ({ name: n, role: i === 0 ? 'master' : 'slave', east: 0, north: 0 }));
  const d = {
    name: 'console_mission', team, waypoints: [], speed: 1.0, depth: 0.0,
    speed_limits: { min: 0.5, max: 2.0 },
    constraints: { epsilon: { percent: 20 }, d_min: 5.0, master_wait_max: 30, master_waits_per_slave: 1, resume_fraction: 0.5, infeasible_violations: 5, infeasible_duration: 60, link_timeout: 10 },
    method: { kind: 'stop_and_wait', progress_source: 'continuous', wait_behaviour: 'station_keeping', tc1_check: 'position_error', prediction_horizon: 0, retreat_factor: 1.5, path_model: 'spherical', lead_in: 20, station_keeping_radius: 10, goto_tolerance: 5, speed_sync: { gain: 20, speed_threshold: 0.05, min_interval: 3 } },
  };
  applyPreset(d, 'line_abreast', 30);
  return d;
}

function getPath(o, path) { return path.split('.').reduce((a, k) => (a == null ? undefined : a[k]), o); }
function setPath(o, path, v) { const ks = path.split('.'); const last = ks.pop(); ks.reduce((a, k) => a[k], o)[last] = v; }

// Presets: offsets of the slaves in order, `s` metres apart.
function presetOffsets(kind, count, s) {
  const out = [];
  for (let i = 1; i <= count; i++) {
    const k = Math.ceil(i / 2), sign = i % 2 ? 1 : -1;
    if (kind === 'line_abreast') out.push([sign * k * s, 0]);
    else if (kind === 'column') out.push([0, -i * s]);
    else if (kind === 'echelon') out.push([i * s, -i * s]);
    else if (kind === 'triangle') out.push([sign * k * s, -k * s]);
  }
  return out;
}
function applyPreset(d, kind, s) {
  const slaves = d.team.filter((m) => m.role === 'slave');
  const offs = presetOffsets(kind, slaves.length, s);
  slaves.forEach((m, i) => { m.east = offs[i][0]; m.north = offs[i][1]; });
  d.team.filter((m) => m.role === 'master').forEach((m) => { m.east = 0; m.north = 0; });
}

// The JSON the server takes (a Mission). Epsilon is { percent: x } or { metres: x }.
function missionJson() { return JSON.parse(JSON.stringify(S.draft)); }

function parseNum(el, kind) {
  const t = el.value.trim();
  const v = kind === 'int' ? Number(t) : parseFloat(t);
  if (t === '' || !isFinite(v) || (kind === 'int' && (!Number.isInteger(v) || v < 0))) return null;
  return v;
}

function bindField(el, path, kind) {
  el.dataset.field = path;
  const setLocal = (msg) => { if (msg) S.localErrors[path] = msg; else delete S.localErrors[path]; };
  el.addEventListener('input', () => {
    if (kind === 'text') { setPath(S.draft, path, el.value); setLocal(null); }
    else if (Array.isArray(kind) || kind === 'select') { setPath(S.draft, path, el.value); setLocal(null); }
    else { const v = parseNum(el, kind); if (v === null) setLocal(kind === 'int' ? 'not a whole number' : 'not a number'); else { setPath(S.draft, path, v); setLocal(null); } }
    draftChanged(true);
  });
}

function buildMoreOptions() {
  const box = $('more-options'); let html = '';
  MORE.forEach(([f, label, kind], i) => {
    const input = Array.isArray(kind) ? `<select id="mo-${i}">${kind.map((o) => `<option>${o}</option>`).join('')}</select>` : `<input id="mo-${i}" type="number" step="any">`;
    html += `<div><label>${esc(label)} ${input}</label><div class="err" data-err-for="${f}"></div></div>`;
  });
  box.innerHTML = html;
  MORE.forEach(([f, , kind], i) => bindField($('mo-' + i), f, kind));
}

function fillFields() {
  const d = S.draft;
  $('f-name').value = d.name;
  const eps = d.constraints.epsilon; const unit = 'percent' in eps ? 'percent' : 'metres';
  $('f-eps').value = eps[unit]; $('f-eps-unit').value = unit;
  $('f-dmin').value = d.constraints.d_min; $('f-speed').value = d.speed; $('f-depth').value = d.depth;
  $('f-method').value = d.method.kind;
  MORE.forEach(([f], i) => { $('mo-' + i).value = getPath(d, f); });
  renderWaypointTable(); renderTeamEditor();
}

function renderWaypointTable() {
  const tb = $('wp-table').tBodies[0];
  tb.innerHTML = S.draft.waypoints.map((w, i) => `<tr><td>${i === 0 ? 'A' : i + 1}</td>
    <td><input type="number" step="any" data-wp="${i}" data-k="lat" value="${w.lat}"><div class="err" data-err-for="waypoints[${i}].lat"></div></td>
    <td><input type="number" step="any" data-wp="${i}" data-k="lon" value="${w.lon}"><div class="err" data-err-for="waypoints[${i}].lon"></div></td>
    <td><button data-del-wp="${i}" title="delete">&times;</button><div class="err" data-err-for="waypoints[${i}]"></div></td></tr>`).join('');
  tb.querySelectorAll('input').forEach((el) => el.addEventListener('input', () => {
    const i = +el.dataset.wp, k = el.dataset.k, v = parseFloat(el.value), f = `waypoints[${i}].${k}`;
    if (!isFinite(v)) S.localErrors[f] = 'not a number'; else { delete S.localErrors[f]; S.draft.waypoints[i][k] = v; }
    draftChanged(true);
  }));
  tb.querySelectorAll('[data-del-wp]').forEach((b) => b.addEventListener('click', () => {
    S.draft.waypoints.splice(+b.dataset.delWp, 1); renderWaypointTable(); draftChanged(true);
  }));
  showErrors();
}

function renderTeamEditor() {
  const names = S.snap ? S.snap.vehicles.map((v) => v.name) : [];
  const tb = $('team-edit').tBodies[0];
  tb.innerHTML = S.draft.team.map((m, i) => {
    const opts = Array.from(new Set([m.name, ...names])).map((n) => `<option ${n === m.name ? 'selected' : ''}>${esc(n)}</option>`).join('');
    return `<tr><td><select data-tm="${i}" data-k="name">${opts}</select><div class="err" data-err-for="team[${i}].name"></div><div class="err" data-err-for="team[${i}]"></div></td>
      <td><select data-tm="${i}" data-k="role"><option ${m.role === 'master' ? 'selected' : ''}>master</option><option ${m.role === 'slave' ? 'selected' : ''}>slave</option></select></td>
      <td><input type="number" step="any" data-tm="${i}" data-k="east" value="${m.east}" ${m.role === 'master' ? 'disabled' : ''}><div class="err" data-err-for="team[${i}].east"></div></td>
      <td><input type="number" step="any" data-tm="${i}" data-k="north" value="${m.north}" ${m.role === 'master' ? 'disabled' : ''}><div class="err" data-err-for="team[${i}].north"></div></td>
      <td><button data-del-tm="${i}" title="remove">&times;</button></td></tr>`;
  }).join('');
  tb.querySelectorAll('[data-tm]').forEach((el) => el.addEventListener(el.tagName === 'SELECT' ? 'change' : 'input', () => {
    const i = +el.dataset.tm, k = el.dataset.k, m = S.draft.team[i], f = `team[${i}].${k}`;
    S.teamTouched = true;
    if (k === 'name' || k === 'role') { m[k] = el.value; if (k === 'role' && el.value === 'master') { m.east = 0; m.north = 0; } renderTeamEditor(); }
    else { const v = parseFloat(el.value); if (!isFinite(v)) S.localErrors[f] = 'not a number'; else { delete S.localErrors[f]; m[k] = v; } }
    draftChanged(true);
  }));
  tb.querySelectorAll('[data-del-tm]').forEach((b) => b.addEventListener('click', () => {
    S.teamTouched = true; S.draft.team.splice(+b.dataset.delTm, 1); renderTeamEditor(); draftChanged(true);
  }));
  showErrors();
}

// ---------- preview (server: the coordinator's checks) ----------
let previewSeq = 0, previewTimer = null;
function draftChanged(now) {
  planMap.dirty = true; schedule();
  clearTimeout(previewTimer);
  previewTimer = setTimeout(requestPreview, now ? 0 : 120);
}
async function requestPreview() {
  const seq = ++previewSeq;
  if (Object.keys(S.localErrors).length) { S.preview = null; showErrors(); updateButtons(); return; }
  try {
    const p = await api('/api/preview', { mission: missionJson() });
    if (seq !== previewSeq) return; // a newer edit is on its way
    S.preview = p; showErrors(); updateButtons(); planMap.dirty = true; schedule();
  } catch (e) { /* recorded by api() */ }
}

function errorSlot(field) {
  let f = field;
  for (;;) {
    const el = document.querySelector(`[data-err-for="${CSS.escape(f)}"]`);
    if (el) return el;
    const cut = Math.max(f.lastIndexOf('.'), f.lastIndexOf('['));
    if (cut <= 0) return document.querySelector('[data-err-for="mission"]');
    f = f.slice(0, cut);
  }
}

function showErrors() {
  document.querySelectorAll('[data-err-for]').forEach((el) => { el.textContent = ''; });
  document.querySelectorAll('input.bad, select.bad').forEach((el) => el.classList.remove('bad'));
  const all = Object.entries(S.localErrors).map(([field, message]) => ({ field, message }));
  if (S.preview) all.push(...S.preview.errors);
  for (const e of all) {
    const slot = errorSlot(e.field);
    if (slot) slot.textContent += (slot.textContent ? ' ' : '') + e.message;
    const inp = document.querySelector(`[data-field="${CSS.escape(e.field)}"]`) || (e.field.startsWith('constraints.epsilon') ? $('f-eps') : null);
    if (inp) inp.classList.add('bad');
  }
  const v = $('validation');
  if (Object.keys(S.localErrors).length) { v.className = 'validation bad'; v.textContent = 'fix the fields marked in red'; }
  else if (!S.preview) { v.className = 'validation'; v.textContent = 'checking...'; }
  else if (S.preview.valid) {
    v.className = 'validation ok';
    v.textContent = `valid: ${S.preview.members.length} paths, collision check passed, estimated ${fmt(S.preview.estimated_duration, 0)} s`;
  } else { v.className = 'validation bad'; v.textContent = `${S.preview.errors.length} problem(s): nothing can be loaded`; }
  v.dataset.valid = S.preview && S.preview.valid && !Object.keys(S.localErrors).length ? 'true' : 'false';
}

// ---------- plan map layers ----------
function drawPlan() {
  const m = planMap; let out = m.background();
  const p = S.preview;
  if (p) {
    for (const mem of p.members) {
      out += m.poly([mem.lead_in, mem.path[0]], 'leadleg');
      out += m.poly(mem.path, 'path ' + mem.role);
      out += m.circle(mem.lead_in, 5, 'leadin', `data-member="${esc(mem.name)}"`);
      out += m.text(mem.lead_in, 'X ' + mem.name, 'small', 7, 12);
    }
  }
  S.draft.waypoints.forEach((w, i) => {
    const q = toLocal(w.lat, w.lon);
    out += m.circle(q, 7, 'waypoint', `data-wp="${i}"`) + m.text(q, i === 0 ? 'A' : String(i + 1), 'wplabel', -4, 4);
  });
  out += m.vehicles(false);
  m.svg.innerHTML = out;
}

// ---------- execute map layers ----------
function drawExec() {
  const m = execMap; let out = m.background();
  const lp = S.loadedPreview;
  if (lp) for (const mem of lp.members) { out += m.poly(mem.path, 'path faint ' + mem.role); out += m.circle(mem.lead_in, 4, 'leadin faint'); }
  out += m.vehicles(true);
  const st = S.snap && S.snap.status; const mission = S.lastMission;
  if (st && mission && S.snap) {
    const pos = {}; S.snap.vehicles.forEach((v) => { if (v.pos) pos[v.name] = v.pos; });
    const master = mission.team.find((t) => t.role === 'master');
    const mp = master && pos[master.name];
    const dmin = mission.constraints.d_min;
    for (const mem of st.members) {
      const p = pos[mem.name]; if (!p) continue;
      out += m.circle(p, dmin * m.scale, 'dmin');
      const spec = mission.team.find((t) => t.name === mem.name);
      if (mp && spec && spec.role === 'slave') {
        const target = [mp[0] + spec.east, mp[1] + spec.north];
        out += m.circle(target, 4, 'target', `data-member="${esc(mem.name)}"`);
        out += m.circle(target, mem.epsilon * m.scale, 'eps' + (mem.error > mem.epsilon ? ' violated' : ''));
      }
    }
  }
  m.svg.innerHTML = out;
}

// ---------- chart: each slave's error against epsilon ----------
const COLORS = ['#1e66c8', '#d9822b', '#7b3fb5', '#1f9d55', '#c0392b', '#0097a7', '#8d6e63'];
function drawChart() {
  const svg = $('chart'); const r = svg.getBoundingClientRect(); const w = r.width || 400, h = r.height || 160;
  const names = Object.keys(S.series); if (!names.length) { svg.innerHTML = `<text x="8" y="20" class="small">no slave data yet</text>`; return; }
  const tEnd = Math.max(...names.map((n) => { const s = S.series[n]; return s.length ? s[s.length - 1][0] : 0; }));
  const t0 = tEnd - 120;
  let yMax = 1; names.forEach((n) => S.series[n].forEach((q) => { if (q[0] >= t0) yMax = Math.max(yMax, q[1] * 1.1, q[2] * 1.2); }));
  const X = (t) => 30 + (t - t0) / 120 * (w - 40), Y = (v) => h - 18 - v / yMax * (h - 28);
  let out = `<line class="axis" x1="30" y1="${h - 18}" x2="${w - 10}" y2="${h - 18}"/><line class="axis" x1="30" y1="8" x2="30" y2="${h - 18}"/>`;
  out += `<text x="2" y="14" class="small">${fmt(yMax, 0)} m</text><text x="${w - 230}" y="${h - 4}" class="small">solid: error, dashed: epsilon; last 120 s</text>`;
  names.forEach((n, i) => {
    const s = S.series[n].filter((q) => q[0] >= t0); const c = COLORS[i % COLORS.length];
    if (s.length > 1) {
      out += `<polyline fill="none" stroke="${c}" stroke-width="1.5" points="${s.map((q) => X(q[0]).toFixed(1) + ',' + Y(q[1]).toFixed(1)).join(' ')}"/>`;
      out += `<polyline fill="none" stroke="${c}" stroke-dasharray="4 3" points="${s.map((q) => X(q[0]).toFixed(1) + ',' + Y(q[2]).toFixed(1)).join(' ')}"/>`;
    }
    out += `<text x="${40 + i * 70}" y="16" fill="${c}" class="small">${esc(n)}</text>`;
  });
  svg.innerHTML = out;
}

// ---------- tables and header ----------
function renderTeamTable() {
  const tb = $('team-table').tBodies[0]; const snap = S.snap;
  const members = snap.status ? snap.status.members.filter((m) => m.role === 'slave').map((m) => m.name) : [];
  tb.innerHTML = snap.vehicles.map((v) => {
    const inTeam = members.includes(v.name);
    const btn = !inTeam ? '' : v.detached ? `<button data-attach="${esc(v.name)}">Attach</button>` : `<button data-detach="${esc(v.name)}">Detach</button>`;
    return `<tr data-vehicle="${esc(v.name)}"><td><span class="light ${v.light}" data-light="${v.light}"></span></td><td>${esc(v.name)}</td>
      <td>${v.imc_id === null ? '?' : '0x' + v.imc_id.toString(16).padStart(4, '0') + ' (' + v.imc_id + ')'}</td><td>${esc(v.imc_name)}</td><td>${esc(v.url)}</td>
      <td>${esc(v.op_mode || '?')}</td><td>${esc(v.plan_state || '?')}</td><td>${esc(v.plan_id)}</td><td>${v.telemetry_age === null ? 'never' : fmt(v.telemetry_age, 1) + ' s'}</td>
      <td>${v.detached ? 'detached ' : ''}${btn}</td></tr>`;
  }).join('') || '<tr><td colspan="10">no vehicles found yet (is imc_bridge running on this ROS domain?)</td></tr>';
  const a = snap.actions;
  tb.querySelectorAll('[data-detach]').forEach((b) => { b.disabled = !a.detach.enabled; b.title = a.detach.reason; b.onclick = () => command('detach', { vehicle: b.dataset.detach }); });
  tb.querySelectorAll('[data-attach]').forEach((b) => { b.disabled = !a.attach.enabled; b.title = a.attach.reason; b.onclick = () => command('attach', { vehicle: b.dataset.attach }); });
}

function renderMembers() {
  const st = S.snap.status; const tb = $('member-table').tBodies[0];
  if (!st) { tb.innerHTML = ''; return; }
  tb.innerHTML = st.members.map((m) => `<tr data-member="${esc(m.name)}"><td>${esc(m.name)}</td><td>${m.role}</td><td>${m.behaviour}</td>
    <td>${m.progress < 0 ? '-' : fmt(m.progress, 1) + ' %'}</td><td>${m.role === 'master' ? '-' : fmt(m.distance_to_master, 1) + ' m'}</td>
    <td class="${m.error > m.epsilon && m.role === 'slave' ? 'err' : ''}">${m.role === 'master' ? '-' : fmt(m.error, 1) + ' / ' + fmt(m.epsilon, 1) + ' m'}</td>
    <td><span class="light ${m.link_ok ? 'green' : 'grey'}"></span></td></tr>`).join('');
  const p = st.team_progress;
  $('team-progress').textContent = 'team progress: ' + (p < 0 ? '-' : fmt(p, 1) + ' %');
  $('team-progress').dataset.value = p;
  $('team-progress-bar').style.width = (p < 0 ? 0 : Math.min(100, p)) + '%';
  $('team-eta').textContent = 'ETA: ' + (st.team_eta < 0 ? '-' : fmt(st.team_eta, 0) + ' s') + '   mission: ' + (st.mission_id || '-');
}

function renderEvents() {
  const box = $('events');
  box.innerHTML = S.events.slice(-300).reverse().map((e) => {
    const t = new Date(e.t * 1000).toISOString().slice(11, 19);
    return `<div class="k-${esc(e.kind)}">${t} <b>${esc(e.kind)}</b> ${esc(e.vehicles.join(','))} ${esc(e.text)}</div>`;
  }).join('');
}

function renderHeader() {
  const snap = S.snap;
  const c = $('coord'); c.textContent = snap.coordinator_present ? 'coordinator: present' : 'coordinator: not heard';
  c.className = 'pill ' + (snap.coordinator_present ? 'ok' : 'bad');
  $('phase').textContent = 'phase: ' + (snap.status ? snap.status.phase : '?');
  $('phase').dataset.phase = snap.status ? snap.status.phase : '';
  const b = $('banner');
  b.hidden = snap.banner.length === 0; b.textContent = snap.banner.join('  |  ');
}

// Load and Replan also need a valid draft whose members' links are up.
function draftGate() {
  if (Object.keys(S.localErrors).length) return 'fix the fields marked in red';
  if (!S.preview) return 'checking the mission...';
  if (!S.preview.valid) return `the mission has ${S.preview.errors.length} problem(s) (see the Plan view)`;
  const lights = {}; (S.snap ? S.snap.vehicles : []).forEach((v) => { lights[v.name] = v.light; });
  const down = S.draft.team.map((m) => m.name).filter((n) => lights[n] !== 'green');
  if (down.length) return 'link not up: ' + down.join(', ');
  return '';
}

function updateButtons() {
  if (!S.snap) return;
  const a = S.snap.actions;
  for (const name of ['load', 'prepare', 'start', 'abort', 'replan']) {
    let reason = a[name].enabled ? '' : a[name].reason;
    if (!reason && (name === 'load' || name === 'replan')) reason = draftGate();
    const btn = $('btn-' + name);
    btn.disabled = !!reason || busy; btn.title = reason; $('reason-' + name).textContent = reason;
  }
}

let busy = false;
async function command(action, extra = {}) {
  const res = $('cmd-result');
  busy = true; updateButtons(); res.className = ''; res.textContent = action + '...';
  try {
    const r = await api('/api/command', Object.assign({ action }, extra));
    res.className = r.ok ? 'ok' : 'bad'; res.textContent = action + ': ' + r.message;
    if (r.errors && r.errors.length && S.preview) { S.preview.errors = r.errors; S.preview.valid = false; showErrors(); }
  } catch (e) { res.className = 'bad'; res.textContent = action + ': ' + e.message; }
  busy = false; updateButtons();
}

// ---------- live state ----------
function onSnapshot(snap) {
  const first = !S.snap; S.snap = snap;
  // Trails grow from the live positions between full histories.
  for (const v of snap.vehicles) {
    if (!v.pos) continue;
    const t = S.trails[v.name] || (S.trails[v.name] = []);
    const last = t[t.length - 1];
    if (!last || Math.hypot(last[0] - v.pos[0], last[1] - v.pos[1]) >= 1) { t.push(v.pos); if (t.length > 900) t.shift(); }
  }
  if (snap.status) for (const m of snap.status.members) {
    if (m.role !== 'slave') continue;
    const s = S.series[m.name] || (S.series[m.name] = []);
    if (!s.length || snap.t - s[s.length - 1][0] >= 0.5) { s.push([snap.t, m.error, m.epsilon]); if (s.length > 600) s.shift(); }
  }
  if (first) { S.draft = defaultDraft(teamNames()); fillFields(); draftChanged(true); }
  else if (!S.teamTouched && sameTeamChanged()) {
    // Vehicles found after the page opened: the untouched team follows the graph.
    S.draft.team = defaultDraft(teamNames()).team; renderTeamEditor(); draftChanged(true);
  }
  const pts = snap.vehicles.filter((v) => v.pos).map((v) => v.pos);
  if (!planMap.fitted && pts.length) { planMap.fit(pts); execMap.fit(pts); }
  renderHeader(); updateButtons(); renderTeamTable(); renderMembers();
  planMap.dirty = execMap.dirty = true; schedule();
}
function teamNames() { const n = S.snap ? S.snap.vehicles.map((v) => v.name) : []; return n.length ? n : ['lauv_1', 'lauv_2', 'lauv_3']; }
function sameTeamChanged() { const a = teamNames().join(','), b = S.draft.team.map((m) => m.name).join(','); return a !== b; }

async function setLastMission(m) {
  S.lastMission = m; S.loadedPreview = null;
  if (m) { try { S.loadedPreview = await api('/api/preview', { mission: m }); } catch (e) { /* recorded */ } }
  $('btn-edit-last').disabled = !m;
  execMap.dirty = true; schedule();
}

let ws = null, reconnectDelay = 500;
function connect() {
  const url = (location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws' + (TOKEN ? '?token=' + encodeURIComponent(TOKEN) : '');
  ws = new WebSocket(url);
  ws.onopen = () => { $('conn').textContent = 'live'; $('conn').className = 'pill ok'; reconnectDelay = 500; };
  ws.onmessage = (ev) => {
    window.__consoleStats.wsBytes += ev.data.length; window.__consoleStats.updates++;
    const msg = JSON.parse(ev.data);
    if (msg.type === 'hello') {
      S.config = msg.config; S.trails = msg.history.trails; S.series = {};
      Object.entries(msg.history.series).forEach(([k, v]) => { S.series[k] = v; });
      S.events = msg.history.events; setLastMission(msg.history.last_mission);
      onSnapshot(msg.snapshot); renderEvents();
    } else if (msg.type === 'update') {
      if (msg.events.length) {
        S.events.push(...msg.events); if (S.events.length > 500) S.events.splice(0, S.events.length - 500); renderEvents();
        if (msg.events.some((e) => e.kind === 'COMMAND')) api('/api/history').then((h) => { if (JSON.stringify(h.last_mission) !== JSON.stringify(S.lastMission)) setLastMission(h.last_mission); }).catch(() => {});
      }
      onSnapshot(msg.snapshot);
    }
  };
  ws.onclose = () => { $('conn').textContent = 'disconnected: retrying'; $('conn').className = 'pill bad'; setTimeout(connect, reconnectDelay); reconnectDelay = Math.min(5000, reconnectDelay * 2); };
}

// ---------- rendering loop (one frame per change) ----------
let scheduled = false, lastFrame = 0;
function schedule() { if (!scheduled) { scheduled = true; requestAnimationFrame(frame); } }
function frame(ts) {
  scheduled = false;
  const t0 = performance.now();
  if (lastFrame) { const g = window.__consoleStats.rafGaps; g.push(ts - lastFrame); if (g.length > 600) g.shift(); }
  lastFrame = ts;
  if (S.view === 'plan' && planMap.dirty && S.draft) { drawPlan(); planMap.dirty = false; }
  if (S.view === 'execute' && execMap.dirty) { drawExec(); drawChart(); execMap.dirty = false; }
  const dt = performance.now() - t0; const st = window.__consoleStats;
  st.frames++; st.renderMs += dt; st.renderMsMax = Math.max(st.renderMsMax, dt);
}

// ---------- wiring ----------
function show(view) {
  S.view = view;
  document.querySelectorAll('.view').forEach((v) => v.classList.toggle('active', v.id === 'view-' + view));
  document.querySelectorAll('.tab').forEach((t) => t.classList.toggle('active', t.dataset.view === view));
  planMap.dirty = execMap.dirty = true; schedule();
}
document.querySelectorAll('.tab').forEach((t) => t.addEventListener('click', () => show(t.dataset.view)));
window.addEventListener('resize', () => { planMap.dirty = execMap.dirty = true; schedule(); });

buildMoreOptions();
bindField($('f-name'), 'name', 'text');
bindField($('f-dmin'), 'constraints.d_min', 'num');
bindField($('f-speed'), 'speed', 'num');
bindField($('f-depth'), 'depth', 'num');
bindField($('f-method'), 'method.kind', 'select');
const epsChanged = () => {
  const v = parseFloat($('f-eps').value); const unit = $('f-eps-unit').value;
  if (!isFinite(v)) S.localErrors['constraints.epsilon'] = 'not a number';
  else { delete S.localErrors['constraints.epsilon']; S.draft.constraints.epsilon = { [unit]: v }; }
  draftChanged(true);
};
$('f-eps').addEventListener('input', epsChanged); $('f-eps-unit').addEventListener('change', epsChanged);
$('preset').addEventListener('change', () => {
  const kind = $('preset').value; const s = parseFloat($('preset-spacing').value);
  if (!kind || !isFinite(s)) return;
  applyPreset(S.draft, kind, s); S.teamTouched = true; renderTeamEditor(); draftChanged(true);
});
$('btn-add-member').addEventListener('click', () => {
  const used = S.draft.team.map((m) => m.name); const free = teamNames().find((n) => !used.includes(n)) || 'vehicle_' + (used.length + 1);
  S.draft.team.push({ name: free, role: 'slave', east: 10, north: -10 }); S.teamTouched = true; renderTeamEditor(); draftChanged(true);
});
$('btn-clear-wps').addEventListener('click', () => { S.draft.waypoints = []; renderWaypointTable(); draftChanged(true); });
$('btn-export').addEventListener('click', async () => {
  const p = S.preview && S.preview.yaml ? S.preview : await api('/api/preview', { mission: missionJson() });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([p.yaml], { type: 'text/yaml' })); a.download = (S.draft.name || 'mission') + '.yaml'; a.click();
});
$('btn-import').addEventListener('click', () => $('import-file').click());
$('import-file').addEventListener('change', async () => {
  const f = $('import-file').files[0]; if (!f) return;
  const r = await api('/api/import', { yaml: await f.text() });
  const res = $('cmd-result');
  if (r.mission) { S.draft = r.mission; S.teamTouched = true; S.localErrors = {}; fillFields(); draftChanged(true); res.className = 'ok'; res.textContent = 'imported ' + f.name + (r.notes.length ? ' (' + r.notes.join('; ') + ')' : ''); }
  else { res.className = 'bad'; res.textContent = 'import: ' + r.errors.map((e) => e.message).join('; '); }
  $('import-file').value = '';
});
$('btn-load').addEventListener('click', () => command('load', { mission: missionJson() }));
$('btn-replan').addEventListener('click', () => command('replan', { mission: missionJson() }));
$('btn-prepare').addEventListener('click', () => command('prepare'));
$('btn-start').addEventListener('click', () => command('start'));
$('btn-abort').addEventListener('click', () => command('abort'));
// Replan edits the last mission: this puts it into the Plan view's editor.
$('btn-edit-last').addEventListener('click', () => {
  if (!S.lastMission) return;
  S.draft = JSON.parse(JSON.stringify(S.lastMission)); S.teamTouched = true; S.localErrors = {}; fillFields(); draftChanged(true); show('plan');
});
document.addEventListener('keydown', (ev) => { if (ev.key === 'Escape') $('cmd-result').textContent = ''; });

show(location.hash === '#execute' ? 'execute' : location.hash === '#team' ? 'team' : 'plan');
connect();
