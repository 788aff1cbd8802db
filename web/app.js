// The playground page: wires the WASM Playground (environment +
// controller) and Renderer (wgpu) to the controls. No simulation logic
// here: every rule is in the Rust core.

import init, { Playground, create_renderer } from './pkg/sttw.js';

const $ = (id) => document.getElementById(id);
const t0 = performance.now();
const SPEEDS = [0.25, 0.5, 1, 2, 4, 8];
const CAMERAS = ['chase', 'side', 'bird'];
const LAYOUTS = ['split', '3d', 'top'];
// The simulation runs by wall time, however fast frames are drawn: each frame
// takes as many 40 ms control steps as the wall time since the last one asks
// (× the speed), within a compute budget. Past the budget it says so on the
// view ("can't keep up") rather than fall behind silently.
const SIM_BUDGET_MS = 35;        // compute a frame may spend stepping
const MAX_CATCH_UP_S = 1.0;      // wall time one frame catches up (a tab back from the background does not run minutes)
const LAG_FRAMES = 3;            // frames over budget in a row before the note shows

let pg = null;          // Playground
let renderer = null;    // Renderer
let backend = 'none';
let playing = true;
let speed = 1;
let acc = 0;
let lastFrame = 0;
let state = {};
let traceRows = [];     // TraceSample objects (crate/wasm: t_s, steer_rad, roll_rad, yaw_rad, torque_nm)
let selection = null;   // {kind, index}
let lastMapPoint = null;
let firstFrameMs = null;
let lastTurbo = null;
// Frame-loop statistics since the last frameStats(true): what a 60 fps
// check needs (intervals between frames, work per frame, steps simulated).
const newFrameLog = () => ({ since: performance.now(), intervalsMs: [], workMs: [], steps: 0, simS: 0, partsMs: { simulate: 0, draw3d: 0, plots: 0 } });
let frameLog = newFrameLog();

// ---------- errors shown next to the control that caused them ----------
function showError(id, msg) { $(id).textContent = msg ? String(msg) : ''; }
function clearErrors() { for (const id of ['terrain-error', 'edit-error', 'controller-error']) showError(id, ''); }

// ---------- terrain in the URL hash (deflate-raw + base64url) ----------
async function compress(text) {
  const stream = new Blob([text]).stream().pipeThrough(new CompressionStream('deflate-raw'));
  const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
  let bin = '';
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}
async function decompress(b64) {
  const bin = atob(b64.replace(/-/g, '+').replace(/_/g, '/'));
  const bytes = Uint8Array.from(bin, (c) => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate-raw'));
  return await new Response(stream).text();
}
async function shareUrl() {
  const z = await compress(pg.terrain_json());
  return `${location.origin}${location.pathname}#t=${z}`;
}
async function syncHash() {
  try { history.replaceState(null, '', `#t=${await compress(pg.terrain_json())}`); } catch (_) { /* no hash: fine */ }
}

// ---------- terrain ----------
function afterTerrainChange({ keepSelection = false } = {}) {
  $('terrain-note').textContent = '';
  if (!keepSelection) select(null);
  else refreshEditor();
  traceRows = [];
  readState();
  updateActorRow(); // a planner that cannot plan on the new terrain falls back to the PID
  syncHash();
}

function loadTerrainText(text, errId = 'terrain-error') {
  try {
    pg.load_terrain(text);
    showError(errId, '');
    $('terrain').value = 'custom';
    afterTerrainChange();
    return { ok: true };
  } catch (e) {
    showError(errId, `Terrain not loaded: ${e}`);
    return { ok: false, error: String(e) };
  }
}

function populateTerrains() {
  const sel = $('terrain');
  for (const name of JSON.parse(Playground.builtin_names())) sel.add(new Option(name, name));
  sel.add(new Option('generated (seed below)', 'generated'));
  sel.add(new Option('custom / edited', 'custom'));
  sel.value = 'training';
}

function pickTerrain(name) {
  try {
    if (name === 'generated') {
      // Say what was generated when the inputs were out of range, rather than clamp silently.
      const seedText = $('gen-seed').value.trim(), diff = Number($('gen-diff').value);
      const notes = [];
      let seed = 0n;
      try { seed = BigInt(seedText || '0'); } catch (_) { notes.push(`seed “${seedText}” is not a whole number: 0 used`); }
      if (seed < 0n || seed > 18446744073709551615n) { notes.push(`seed ${seed} is outside 0…18446744073709551615: 0 used`); seed = 0n; }
      const d = Number.isFinite(diff) ? Math.min(1, Math.max(0, diff)) : 0.5;
      if (d !== diff) notes.push(`difficulty ${$('gen-diff').value} is outside 0…1: ${d} used`);
      pg.load_generated(seed, d);
      showError('terrain-error', '');
      afterTerrainChange();
      $('terrain-note').textContent = notes.join('; ');
      return;
    }
    else if (name !== 'custom') pg.load_builtin(name);
    showError('terrain-error', '');
    afterTerrainChange();
  } catch (e) { showError('terrain-error', e); }
}

// ---------- controllers ----------
// The core's registry (sttw_core::controllers): names, labels, which needs an actor.
function populateControllers() {
  const sel = $('controller');
  sel.innerHTML = '';
  for (const c of JSON.parse(Playground.controllers())) {
    const o = new Option(c.label, c.name);
    if (c.needs_actor && !pg.has_actor()) o.disabled = true;
    sel.add(o);
  }
  sel.value = JSON.parse(pg.state()).controller;
}

function setController(name) {
  try {
    pg.set_controller(name);
    showError('controller-error', '');
    $('controller').value = name;
    traceRows = [];
    readState();
    updateActorRow();
    return { ok: true };
  } catch (e) {
    showError('controller-error', e);
    $('controller').value = JSON.parse(pg.state()).controller;
    return { ok: false, error: String(e) };
  }
}

/** `served`: the path under models/ when the bytes are one of the served
 * actors; otherwise (a dropped file) the menu says so. */
async function loadActorBytes(bytes, label, served = null) {
  try {
    pg.load_actor(bytes);
    showError('controller-error', '');
    const record = served && served !== COMMITTED_ACTOR ? ' (kept for the record, not the committed model)' : '';
    $('controller-note').textContent = `TD3 actor: ${label}${record}`;
    markActor(served, label);
    populateControllers();
    $('controller').value = 'td3';
    traceRows = [];
    readState();
    updateActorRow();
    return true;
  } catch (e) {
    showError('controller-error', `${label} is not a usable actor: ${e}`);
    return false;
  }
}

/** Shows in the actor menu which actor drives: a served one, or a file. */
function markActor(served, label) {
  const sel = $('actor');
  for (const o of [...sel.options]) if (o.value === '') o.remove();
  if (served) {
    sel.value = served;
  } else {
    sel.add(new Option(`file: ${label}`, ''));
    sel.value = '';
  }
  updateActorRow();
}

/** The actor menu shows only while the TD3 actor drives (and there is a choice). */
function updateActorRow() {
  $('actor-row').hidden = $('actor').options.length < 2 || state?.controller !== 'td3';
}

// ---------- episode ----------
function seed() { return BigInt(Math.max(0, Math.floor(Number($('seed').value) || 0))); }

function reset() {
  pg.reset(seed());
  traceRows = [];
  acc = 0;
  readState();
}

function pullTrace() {
  for (const r of JSON.parse(pg.trace_since(traceRows.length))) traceRows.push(r);
}

function readState() {
  state = JSON.parse(pg.state());
  state.backend = backend;
  pullTrace();
  updateReadout();
  return state;
}

// A step the core refuses (an environment error) stops the run and says
// why, instead of being dropped.
function stepFailed(e) {
  playing = false;
  showError('controller-error', `the simulation stopped: ${e}`);
}

function stepN(n) {
  let k = 0;
  try { k = pg.step(n); } catch (e) { stepFailed(e); }
  readState();
  return k;
}

function turbo() {
  const t = performance.now();
  let steps = 0;
  try { steps = pg.run(); } catch (e) { stepFailed(e); }
  const wall = (performance.now() - t) / 1000;
  readState();
  // A finished episode has nothing left to run: say so, not "Infinity×".
  lastTurbo = { steps, wall_s: wall, sim_s: state.t_s, realtime_factor: steps > 0 && wall > 0 ? (steps * pg.control_dt_s()) / wall : null };
  $('controller-note').textContent = steps === 0
    ? 'turbo: the episode is over; Reset (or Play) starts a new one'
    : `turbo: ${steps} steps in ${(wall * 1000).toFixed(1)} ms — ${lastTurbo.realtime_factor === null ? 'too fast to time' : `${lastTurbo.realtime_factor.toFixed(0)}× real time`}`;
  return lastTurbo;
}

const deg = (r) => (r * 180 / Math.PI).toFixed(1) + '°';
function updateReadout() {
  $('r-dist').textContent = `${state.distance_m.toFixed(2)} m (max ${state.max_distance_m.toFixed(2)})`;
  $('r-time').textContent = `${state.t_s.toFixed(2)} / ${state.time_limit_s.toFixed(0)} s`;
  const term = state.termination || 'running';
  $('r-term').textContent = term;
  $('r-reward').textContent = state.reward.toFixed(3);
  $('r-return').textContent = state.episode_return.toFixed(2);
  $('r-speed').textContent = `${state.speed_mps.toFixed(2)} m/s`;
  $('r-lean').textContent = deg(state.lean_rad);
  $('r-steer').textContent = deg(state.steer_rad);
  // A baseline's plan: its gain, and the planner's message when it found no path.
  const planned = state.k_rid_deg_per_m !== null && state.k_rid_deg_per_m !== undefined;
  $('r-plan-label').hidden = $('r-plan').hidden = !planned;
  if (planned) {
    $('r-plan').textContent = state.plan_error || `path found; K_rid ${state.k_rid_deg_per_m}°/m`;
    $('r-plan').className = state.plan_error ? 'plan-error' : '';
  }
  $('ro-dist').textContent = state.distance_m.toFixed(1);
  $('ro-time').textContent = state.t_s.toFixed(2);
  const el = $('ro-term');
  el.textContent = term.replace('_', ' ');
  el.className = 'term' + (term === 'finished' ? ' finished' : term === 'running' ? '' : ' bad');
  $('play').textContent = playing && !state.done ? '❚❚ Pause' : '▶ Play';
}

// ---------- plots (Fig. 8 panels) ----------
const PLOTS = [
  { title: 'steer angle (°)', key: 'steer_rad', scale: 180 / Math.PI, colour: '#f99b1c' },
  { title: 'roll (°)', key: 'roll_rad', scale: 180 / Math.PI, colour: '#5ab0ff' },
  { title: 'yaw (°)', key: 'yaw_rad', scale: 180 / Math.PI, colour: '#3ddc84' },
  { title: 'steer torque (N·m)', key: 'torque_nm', scale: 1, colour: '#ff6b61' },
];
function drawPlots() {
  const c = $('plots');
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(c.clientWidth * dpr), h = Math.round(c.clientHeight * dpr);
  if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
  const g = c.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  const W = c.clientWidth, H = c.clientHeight;
  g.clearRect(0, 0, W, H);
  const tMax = Math.max(state.time_limit_s || 10, 1);
  const pw = W / PLOTS.length;
  g.font = '11px system-ui, sans-serif';
  PLOTS.forEach((p, k) => {
    const x0 = k * pw + 38, x1 = (k + 1) * pw - 10, y0 = 18, y1 = H - 20;
    let lo = -0.05, hi = 0.05;
    for (const r of traceRows) { const v = r[p.key] * p.scale; if (v < lo) lo = v; if (v > hi) hi = v; }
    const pad = (hi - lo) * 0.1; lo -= pad; hi += pad;
    const X = (t) => x0 + (t / tMax) * (x1 - x0);
    const Y = (v) => y1 - ((v - lo) / (hi - lo)) * (y1 - y0);
    g.fillStyle = '#8b95a5'; g.fillText(p.title, x0, 12);
    g.strokeStyle = '#2a313c'; g.lineWidth = 1;
    g.strokeRect(x0, y0, x1 - x0, y1 - y0);
    g.beginPath(); g.moveTo(x0, Y(0)); g.lineTo(x1, Y(0)); g.stroke();
    g.fillText(hi.toPrecision(2), x0 - 34, y0 + 8); g.fillText(lo.toPrecision(2), x0 - 34, y1);
    g.fillText('0', x0 - 4, y1 + 13); g.fillText(`${tMax.toFixed(0)} s`, x1 - 22, y1 + 13);
    g.strokeStyle = p.colour; g.lineWidth = 1.6; g.beginPath();
    traceRows.forEach((r, i) => { const px = X(r.t_s), py = Y(r[p.key] * p.scale); if (i) g.lineTo(px, py); else g.moveTo(px, py); });
    g.stroke();
  });
}

// ---------- the frame loop ----------
function resizeCanvas() {
  const c = $('view');
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(c.clientWidth * dpr)), h = Math.max(1, Math.round(c.clientHeight * dpr));
  if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
  if (renderer) renderer.resize(w, h);
}

function draw() {
  const t = performance.now();
  resizeCanvas();
  if (renderer) {
    try { renderer.draw(pg); } catch (e) { console.warn('draw failed', e); }
  }
  const t3d = performance.now();
  drawPlots();
  frameLog.partsMs.draw3d += t3d - t;
  frameLog.partsMs.plots += performance.now() - t3d;
  if (firstFrameMs === null) {
    firstFrameMs = performance.now() - t0;
    document.body.dataset.ready = '1';
  }
}

// The HUD's rate readout: frames drawn and simulated time over the last
// second of wall time.
const rate = { since: 0, frames: 0, simS: 0 };
function updateRate(now, simulatedS) {
  if (!rate.since) rate.since = now;
  rate.frames += 1;
  rate.simS += simulatedS;
  const wallS = (now - rate.since) / 1000;
  if (wallS < 1) return;
  const fps = rate.frames / wallS, rt = rate.simS / wallS;
  $('ro-rate').textContent = `${fps.toFixed(0)} fps · ${playing && !state.done ? `${rt.toFixed(rt < 10 ? 2 : 0)}× real time` : 'paused'}`;
  Object.assign(rate, { since: now, frames: 0, simS: 0 });
}

let lagFrames = 0;
function frame(now) {
  const work0 = performance.now();
  const dt = lastFrame ? Math.min(MAX_CATCH_UP_S, (now - lastFrame) / 1000) : 0;
  if (lastFrame) frameLog.intervalsMs.push(now - lastFrame);
  lastFrame = now;
  let over = false;
  const simBefore = frameLog.simS;
  if (playing && !state.done) {
    acc += dt * speed;
    const dtc = pg.control_dt_s();
    const ts = performance.now();
    let k = 0;
    try {
      // Chunks of steps until the wall time is caught up or the budget spent.
      while (acc >= dtc && performance.now() - ts < SIM_BUDGET_MS) {
        const want = Math.min(Math.floor(acc / dtc), 16);
        const got = pg.step(want);
        k += got;
        acc -= want * dtc;
        if (got < want) { acc = 0; break; } // the episode ended
      }
    } catch (e) { stepFailed(e); acc = 0; }
    over = acc >= dtc;
    // What the budget could not run is dropped, not owed: the simulation
    // goes on from here at the speed it can keep.
    if (over) acc = 0;
    frameLog.partsMs.simulate += performance.now() - ts;
    frameLog.steps += k;
    frameLog.simS += k * dtc;
    if (k > 0 || over) readState();
  }
  updateRate(now, frameLog.simS - simBefore);
  lagFrames = over ? lagFrames + 1 : 0;
  const lag = $('lag-note');
  if (lag) lag.hidden = lagFrames < LAG_FRAMES;
  draw();
  frameLog.workMs.push(performance.now() - work0);
  if (frameLog.workMs.length > 100000) frameStats(true);
  requestAnimationFrame(frame);
}

/** The frame loop's statistics since the last reset (`reset`: start anew). */
function frameStats(reset = false) {
  const { intervalsMs: iv, workMs: wk } = frameLog;
  const sorted = [...iv].sort((a, b) => a - b);
  const pct = (q) => (sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] : null);
  const wallS = (performance.now() - frameLog.since) / 1000;
  const mean = (a) => (a.length ? a.reduce((x, y) => x + y, 0) / a.length : null);
  const out = {
    frames: iv.length,
    wall_s: wallS,
    fps: iv.length / Math.max(wallS, 1e-9),
    frame_interval_ms: { mean: mean(iv), p50: pct(0.5), p95: pct(0.95), max: sorted.length ? sorted[sorted.length - 1] : null },
    frames_over_20ms: iv.filter((x) => x > 20).length,
    work_per_frame_ms: { mean: mean(wk), max: wk.reduce((x, y) => Math.max(x, y), 0) },
    // Where the work goes, ms per frame: stepping (with the readout), the
    // 3D views (mesh, buffer writes, draw calls), the 2D plots.
    work_parts_ms: Object.fromEntries(Object.entries(frameLog.partsMs).map(([k, v]) => [k, v / Math.max(1, wk.length)])),
    steps: frameLog.steps,
    sim_s: frameLog.simS,
    sim_per_wall: frameLog.simS / Math.max(wallS, 1e-9),
  };
  if (reset) frameLog = newFrameLog();
  return out;
}

// ---------- the top view: pick, drag, edit ----------
function canvasPx(e) {
  const c = $('view');
  const r = c.getBoundingClientRect();
  return [(e.clientX - r.left) * (c.width / r.width), (e.clientY - r.top) * (c.height / r.height)];
}
function mapPoint(e) {
  if (!renderer) return null;
  const [px, py] = canvasPx(e);
  return JSON.parse(renderer.top_view_point(pg, px, py));
}

function select(sel) {
  selection = sel;
  if (renderer) renderer.set_selection(sel ? sel.kind : 'none', sel ? sel.index : 0);
  refreshEditor();
}

// Labels and units of the editable fields: the core's table (terrain::edit::EDIT_FIELDS).
let FIELD_LABELS = null;
function fieldLabel(field) {
  if (!FIELD_LABELS) FIELD_LABELS = Object.fromEntries(JSON.parse(Playground.edit_fields()).map((f) => [f.name, `${f.label} (${f.unit})`]));
  return FIELD_LABELS[field] || field;
}
function refreshEditor() {
  const d = JSON.parse(pg.describe_terrain());
  const box = $('fields');
  box.innerHTML = '';
  let item, kind, title;
  if (selection && selection.kind === 'piece') { item = d.pieces[selection.index]; kind = 'piece'; }
  else if (selection && selection.kind === 'obstacle') { item = d.obstacles[selection.index]; kind = 'obstacle'; }
  if (item) title = `${item.kind} #${item.index}`;
  else { item = { fields: d.terrain, index: 0 }; kind = 'terrain'; title = `terrain “${d.name}” (click an item in the top view)`; }
  $('sel-title').textContent = title;
  $('delete').disabled = kind === 'terrain';
  for (const [field, value] of Object.entries(item.fields)) {
    const row = document.createElement('label');
    row.className = 'row';
    row.innerHTML = `<span>${fieldLabel(field)}</span>`;
    const input = document.createElement('input');
    input.type = 'number'; input.step = 'any'; input.value = value; input.dataset.field = field;
    input.addEventListener('change', () => applyEdit({ op: 'set', kind, index: item.index, field, value: Number(input.value) }, true));
    row.appendChild(input);
    box.appendChild(row);
  }
}

function applyEdit(edit, keepSelection = false) {
  try {
    pg.edit_terrain(JSON.stringify(edit));
    showError('edit-error', '');
    $('terrain').value = 'custom';
    afterTerrainChange({ keepSelection });
    return { ok: true };
  } catch (e) {
    showError('edit-error', `Edit rejected: ${e}`);
    refreshEditor();
    return { ok: false, error: String(e) };
  }
}

function bindCanvas() {
  const c = $('view');
  let drag = null;
  c.addEventListener('pointerdown', (e) => {
    const p = mapPoint(e);
    if (!p) return;
    lastMapPoint = p;
    const hit = JSON.parse(pg.pick(p.x_m, p.y_m));
    select(hit);
    if (hit) { drag = { hit, start: p, moved: false }; c.setPointerCapture(e.pointerId); }
  });
  c.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const p = mapPoint(e) || drag.last || drag.start;
    drag.last = p;
    const dx = p.x_m - drag.start.x_m, dy = p.y_m - drag.start.y_m;
    drag.moved = Math.hypot(dx, dy) > 3 * p.m_per_px;
    const tip = $('drag-tip');
    tip.hidden = !drag.moved;
    const r = c.getBoundingClientRect();
    tip.style.left = `${e.clientX - r.left + 12}px`; tip.style.top = `${e.clientY - r.top - 24}px`;
    tip.textContent = `move ${drag.hit.kind} #${drag.hit.index} by Δx ${dx.toFixed(2)} m, Δy ${dy.toFixed(2)} m`;
  });
  c.addEventListener('pointerup', () => {
    if (!drag) return;
    const d = drag; drag = null;
    $('drag-tip').hidden = true;
    if (d.moved && d.last) {
      applyEdit({ op: 'move', kind: d.hit.kind, index: d.hit.index, dx_m: d.last.x_m - d.start.x_m, dy_m: d.last.y_m - d.start.y_m }, true);
    }
  });
}

function pointForAdd() {
  if (lastMapPoint) return lastMapPoint;
  const h = state.heading_rad || 0;
  return { x_m: state.x_m + 12 * Math.cos(h), y_m: state.y_m + 12 * Math.sin(h) };
}

// ---------- files: import, export, drop ----------
function download(name, text) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

async function handleFile(file) {
  if (/\.onnx$/i.test(file.name)) {
    await loadActorBytes(new Uint8Array(await file.arrayBuffer()), file.name);
  } else if (/\.json$/i.test(file.name) || file.type.includes('json')) {
    loadTerrainText(await file.text());
  } else {
    // Unknown extension: try it as an actor, which gives the clearest message.
    await loadActorBytes(new Uint8Array(await file.arrayBuffer()), file.name);
  }
}

function bindDrop() {
  const zone = $('drop-zone');
  let depth = 0;
  window.addEventListener('dragenter', (e) => { e.preventDefault(); depth++; zone.hidden = false; });
  window.addEventListener('dragleave', () => { if (--depth <= 0) { depth = 0; zone.hidden = true; } });
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', async (e) => {
    e.preventDefault(); depth = 0; zone.hidden = true;
    for (const f of e.dataTransfer.files) await handleFile(f);
  });
}

// ---------- controls and keys ----------
function setSpeed(v) { speed = v; $('speed').value = String(v); }
function cycle(selId, list, fn) {
  const i = (list.indexOf($(selId).value) + 1) % list.length;
  $(selId).value = list[i];
  fn(list[i]);
}
function setCamera(v) { renderer && renderer.set_camera(v); }
function setLayout(v) { renderer && renderer.set_layout(v); $('top-hint').hidden = v === '3d'; }
function toggleHelp(show) { $('help').hidden = show === undefined ? !$('help').hidden : !show; }

function bindControls() {
  // On a finished episode one click starts a new one and plays it.
  $('play').onclick = () => { if (state.done) { reset(); playing = true; } else { playing = !playing; } updateReadout(); };
  $('step').onclick = () => { playing = false; stepN(1); };
  $('reset').onclick = () => reset();
  $('turbo').onclick = () => turbo();
  $('speed').onchange = (e) => setSpeed(Number(e.target.value));
  $('controller').onchange = (e) => setController(e.target.value);
  $('actor').onchange = (e) => { if (e.target.value) selectActor(e.target.value); };
  $('scenario').onchange = (e) => {
    try { pg.set_scenario(e.target.value); pg.reset(seed()); traceRows = []; readState(); showError('controller-error', ''); }
    catch (err) { showError('controller-error', err); }
  };
  $('seed').onchange = () => reset();
  $('terrain').onchange = (e) => pickTerrain(e.target.value);
  $('generate').onclick = () => { $('terrain').value = 'generated'; pickTerrain('generated'); };
  $('import').onclick = () => $('import-file').click();
  $('import-file').onchange = async (e) => { const f = e.target.files[0]; if (f) loadTerrainText(await f.text()); e.target.value = ''; };
  $('export').onclick = () => download(`${JSON.parse(pg.describe_terrain()).name || 'terrain'}.json`, pg.terrain_json());
  $('share').onclick = async () => {
    const url = await shareUrl();
    history.replaceState(null, '', url);
    try { await navigator.clipboard.writeText(url); $('share').textContent = 'Copied ✓'; }
    catch (_) { $('share').textContent = 'Link in address bar'; }
    setTimeout(() => { $('share').textContent = 'Copy link'; }, 1800);
  };
  $('load-text').onclick = () => loadTerrainText($('terrain-text').value);
  $('add-road').onclick = () => applyEdit({ op: 'add_road' });
  $('add-platform').onclick = () => { const p = pointForAdd(); applyEdit({ op: 'add_platform', x_m: p.x_m, y_m: p.y_m }); };
  $('add-occluder').onclick = () => { const p = pointForAdd(); applyEdit({ op: 'add_obstacle', x_m: p.x_m, y_m: p.y_m, occludes: true }); };
  $('add-obstacle').onclick = () => { const p = pointForAdd(); applyEdit({ op: 'add_obstacle', x_m: p.x_m, y_m: p.y_m, occludes: false }); };
  $('delete').onclick = () => { if (selection) applyEdit({ op: 'delete', kind: selection.kind, index: selection.index }); };
  $('camera').onchange = (e) => setCamera(e.target.value);
  $('layout').onchange = (e) => setLayout(e.target.value);
  $('zoom').oninput = (e) => renderer && renderer.set_top_zoom(Number(e.target.value));
  $('show-grid').onchange = (e) => renderer && renderer.set_show_grid(e.target.checked);
  $('help-btn').onclick = () => toggleHelp();
  $('help-close').onclick = () => toggleHelp(false);

  window.addEventListener('keydown', (e) => {
    if (e.target.matches('input, textarea, select')) return;
    const k = e.key;
    if (k === ' ') { e.preventDefault(); $('play').click(); }
    else if (k === '.') $('step').click();
    else if (k === 'r') reset();
    else if (k === 'n') { $('seed').value = Number($('seed').value) + 1; reset(); }
    else if (k === 't') turbo();
    else if (k === '+' || k === '=') setSpeed(SPEEDS[Math.min(SPEEDS.length - 1, SPEEDS.indexOf(speed) + 1)]);
    else if (k === '-') setSpeed(SPEEDS[Math.max(0, SPEEDS.indexOf(speed) - 1)]);
    else if (k === 'c') cycle('camera', CAMERAS, setCamera);
    else if (k === 'l') cycle('layout', LAYOUTS, setLayout);
    else if (k === 'g') { $('show-grid').checked = !$('show-grid').checked; $('show-grid').onchange({ target: $('show-grid') }); }
    else if (k === 'p') { const opts = [...$('controller').options].filter((o) => !o.disabled).map((o) => o.value); cycle('controller', opts, setController); }
    else if (k === 'Delete' || k === 'Backspace') $('delete').click();
    else if (k === 'Escape') { toggleHelp(false); select(null); }
    else if (k === '?') toggleHelp();
  });
}

// ---------- start-up ----------
async function makeRenderer() {
  const forced = new URLSearchParams(location.search).get('backend');
  const order = forced ? [forced] : (navigator.gpu ? ['webgpu', 'webgl2'] : ['webgl2']);
  const notes = [];
  for (const b of order) {
    // A canvas keeps the first context type it was asked for: a fresh one per try.
    const old = $('view');
    const fresh = old.cloneNode(false);
    old.replaceWith(fresh);
    try {
      if (b === 'webgpu') {
        const a = navigator.gpu && await navigator.gpu.requestAdapter();
        if (!a) throw new Error('the browser has navigator.gpu but no adapter');
      }
      resizeCanvas();
      const r = await create_renderer(fresh, b);
      return { r, notes };
    } catch (e) {
      notes.push(`${b}: ${e}`);
    }
  }
  throw new Error(`no graphics backend works here (${notes.join('; ')})`);
}

// ---------- the served actors: the committed one and those kept for the record ----------
const COMMITTED_ACTOR = 'td3_actor.onnx';
let servedActors = [];

function actorLabel(path) {
  return path === COMMITTED_ACTOR ? 'committed model' : `record: ${path.split('/').pop().replace(/\.onnx$/, '')}`;
}

/** Fills the actor menu (shown when there is more than one), with each
 * record's own JSON note as its tooltip. */
function populateActors(list) {
  servedActors = list.filter((p) => p.endsWith('.onnx'));
  const sel = $('actor');
  sel.innerHTML = '';
  for (const path of servedActors) {
    const o = new Option(actorLabel(path), path);
    // Tooltips arrive in the background: the committed actor does not wait for them.
    if (path !== COMMITTED_ACTOR) {
      fetch(`models/${path.replace(/\.onnx$/, '.json')}`).then((r) => (r.ok ? r.json() : null)).then(
        (meta) => { if (meta && meta.record_only) o.title = meta.record_only; },
        () => {},
      );
    }
    sel.add(o);
  }
  updateActorRow();
}

/** Fetches one of the served actors (a path under models/) and loads it. */
async function loadServedActor(path) {
  const res = await fetch(`models/${path}`);
  if (!res.ok) throw new Error(`HTTP ${res.status}`);
  return loadActorBytes(new Uint8Array(await res.arrayBuffer()), `models/${path}`, path);
}

/** The actor menu's choice: loads it and drives with it from the start. */
async function selectActor(path) {
  if (!servedActors.includes(path)) {
    showError('controller-error', `no served actor ${path}`);
    return false;
  }
  try {
    const ok = await loadServedActor(path);
    if (ok) { setController('td3'); reset(); }
    return ok;
  } catch (e) {
    showError('controller-error', `models/${path} could not be fetched: ${e}`);
    return false;
  }
}

async function loadDefaultActor() {
  try {
    const list = await fetch('models/index.json').then((r) => (r.ok ? r.json() : []), () => []);
    if (!list.includes(COMMITTED_ACTOR)) throw new Error('not trained yet');
    populateActors(list);
    if (await loadServedActor(COMMITTED_ACTOR)) return true;
  } catch (_) { /* not trained yet */ }
  $('controller-note').textContent = 'TD3 actor not trained yet (models/td3_actor.onnx is missing): the PID drives. Drop an .onnx file to use your own.';
  return false;
}

function installHook() {
  window.playground = {
    loadTerrain: (json) => loadTerrainText(typeof json === 'string' ? json : JSON.stringify(json)),
    setController: (name) => setController(name),
    reset: (s = 0) => { $('seed').value = s; reset(); return readState(); },
    step: (n = 1) => { playing = false; updateReadout(); return stepN(n); },
    run: () => { playing = false; return turbo(); },
    state: () => readState(),
    play: (on = true) => { playing = on; updateReadout(); },
    setSpeed: (v) => setSpeed(v),
    frameStats: (reset = false) => frameStats(reset),
    grid: () => Array.from(pg.grid()),
    gridClasses: () => Array.from(pg.grid_classes()),
    edit: (e) => applyEdit(e, true),
    describe: () => JSON.parse(pg.describe_terrain()),
    terrainJson: () => pg.terrain_json(),
    loadActor: (bytes, label = 'actor.onnx') => loadActorBytes(bytes, label),
    actors: () => [...servedActors],
    selectActor: (path) => selectActor(path),
    actorInferUs: (n = 200) => pg.actor_infer_us(n),
    select: (kind, index) => select(kind ? { kind, index } : null),
    setLayout: (v) => { $('layout').value = v; setLayout(v); },
    setCamera: (v) => { $('camera').value = v; setCamera(v); },
    shareUrl: () => shareUrl(),
    timing: () => ({ firstFrameMs, lastTurbo }),
    backend: () => backend,
  };
}

async function main() {
  await init();
  pg = new Playground();
  populateTerrains();
  bindControls();
  bindDrop();
  const m = location.hash.match(/^#t=(.+)$/);
  if (m) {
    // Two ways a link fails: its text is damaged (cut short, mistyped: it
    // does not decode), or it decodes to a terrain the core refuses.
    let text = null;
    try { text = await decompress(m[1]); } catch (_) {
      showError('terrain-error', 'The link is damaged (its terrain does not decode: cut short or mistyped?); the built-in terrain is shown instead.');
    }
    if (text !== null) {
      try { pg.load_terrain(text); $('terrain').value = 'custom'; }
      catch (e) { showError('terrain-error', `The link's terrain was not loaded: ${e}`); }
    }
  }
  const hasActor = await loadDefaultActor();
  populateControllers();
  if (hasActor) setController('td3');
  try {
    const { r, notes } = await makeRenderer();
    renderer = r;
    backend = r.backend();
    const badge = $('backend');
    badge.textContent = backend === 'webgpu' ? 'WebGPU' : 'WebGL2';
    badge.className = `badge ${backend}`;
    const adapter = r.adapter_name().trim();
    badge.title = `drawing with ${badge.textContent}${adapter ? ` on “${adapter}”` : ' (the browser names no adapter)'}${notes.length ? ` (${notes.join('; ')})` : ''}`;
  } catch (e) {
    backend = 'none';
    $('backend').textContent = 'no GPU';
    $('fatal').hidden = false;
    $('fatal').textContent = `The 3D view cannot start: ${e}. The simulation, plots and controls still work.`;
  }
  bindCanvas(); // after makeRenderer: it replaces the canvas element
  reset();
  refreshEditor();
  installHook();
  requestAnimationFrame(frame);
}

main().catch((e) => {
  $('fatal').hidden = false;
  $('fatal').textContent = `The playground failed to start: ${e}`;
  console.error(e);
});
