// The playground page: wires the WASM Playground (environment +
// controller) and Renderer (wgpu) to the controls. No simulation logic
// here: every rule is in the Rust core.

import init, { Playground, create_renderer } from './pkg/sttw.js';

const $ = (id) => document.getElementById(id);
const t0 = performance.now();
const SPEEDS = [0.25, 0.5, 1, 2, 4, 8];
const CAMERAS = ['chase', 'side', 'bird', 'orbit'];
const LAYOUTS = ['split', '3d', 'top'];
// The simulation runs by wall time, however fast frames are drawn: each frame
// takes as many 40 ms control steps as the wall time since the last one asks
// (× the speed), within a compute budget. Past the budget it says so on the
// view ("can't keep up") rather than fall behind silently.
const SIM_BUDGET_MS = 35;        // compute a frame may spend stepping
const MAX_CATCH_UP_S = 1.0;      // wall time one frame catches up (a tab back from the background does not run minutes)
const LAG_FRAMES = 3;            // frames over budget in a row before the note shows
// Editing: a drag moves the item in steps of SNAP_M (Alt held: free), and
// at most UNDO_MAX edits are kept to undo.
const SNAP_M = 0.1;
const UNDO_MAX = 100;
// The orbit camera: zoom per wheel notch (100 px of deltaY), and the
// plots: the narrowest a plot may be before the grid wraps to more rows,
// and the height of one row of plots.
const ZOOM_PER_100PX = 1.15;
const PLOT_MIN_W_PX = 190;
const PLOT_ROW_H_PX = 120;
// Ends the view shows as a fall (the bike tips over; off the runway it drops).
const FALL_ENDS = ['fell_off', 'capsized', 'collided', 'hit_step'];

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
let endedAt = null;     // wall time (ms) the view first saw the episode over
let undoStack = [];     // terrain JSON before each edit
let redoStack = [];
let plotCursorT = null; // the time cursor across the plots (s), null: none
let plotRects = [];     // where each plot is drawn (CSS px), for the cursor and tests
let evalMarks = [];     // failure positions of the last evaluation
// Frame-loop statistics since the last frameStats(true): what a 60 fps
// check needs (intervals between frames, work per frame, steps simulated).
const newFrameLog = () => ({ since: performance.now(), intervalsMs: [], workMs: [], steps: 0, simS: 0, partsMs: { simulate: 0, draw3d: 0, plots: 0 } });
let frameLog = newFrameLog();

// ---------- errors shown next to the control that caused them ----------
function showError(id, msg) { $(id).textContent = msg ? String(msg) : ''; }
function clearErrors() { for (const id of ['terrain-error', 'edit-error', 'controller-error']) showError(id, ''); }

// ---------- undo / redo of terrain edits ----------
function updateUndoButtons() {
  $('undo').disabled = undoStack.length === 0;
  $('redo').disabled = redoStack.length === 0;
}
function restoreTerrain(from, to) {
  if (!from.length) return false;
  const text = from.pop();
  to.push(pg.terrain_json());
  try {
    pg.load_terrain(text);
    $('terrain').value = 'custom';
    showError('edit-error', '');
    afterTerrainChange({ keepSelection: true });
  } catch (e) { showError('edit-error', `could not restore the terrain: ${e}`); }
  updateUndoButtons();
  return true;
}
const undo = () => restoreTerrain(undoStack, redoStack);
const redo = () => restoreTerrain(redoStack, undoStack);
/** A terrain that is not an edit of this one (a built-in, a file): the
 * view fits it and the undo history starts again. */
function newTerrainLoaded() {
  undoStack = []; redoStack = [];
  updateUndoButtons();
  if (renderer) renderer.hold_top_view(false, pg);
  evalMarks = [];
  if (renderer) renderer.set_marks(new Float32Array(0), pg);
}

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
  showHeightSteps();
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
    newTerrainLoaded();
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
      newTerrainLoaded();
      afterTerrainChange();
      $('terrain-note').textContent = notes.join('; ');
      return;
    }
    else if (name !== 'custom') { pg.load_builtin(name); newTerrainLoaded(); }
    showError('terrain-error', '');
    afterTerrainChange();
  } catch (e) { showError('terrain-error', e); }
}

/** Where pieces meet with a step a wheel cannot roll over: listed in the
 * editor, next to the edit that made it (a warning: runs end there). */
function showHeightSteps() {
  const steps = JSON.parse(pg.height_steps());
  const box = $('step-warnings');
  box.textContent = steps.length ? `Steps in the runway: ${steps.map((s) => s.message).join('; ')}` : '';
  return steps;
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
    actorBytes = bytes.slice();
    showError('controller-error', '');
    const record = served && served !== COMMITTED_ACTOR ? ' (kept for the record, not the committed model)' : '';
    $('controller-note').textContent = `TD3 actor: ${label}${record}`;
    markActor(served, label);
    populateControllers();
    populateGhosts();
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
  endedAt = null;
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
  // Scenario II's disturbance: its force this step, and which way it pushes.
  const forced = state.scenario === 'force';
  $('r-force-label').hidden = $('r-force').hidden = $('ro-force').hidden = !forced;
  if (forced) {
    const f = state.lateral_force_n;
    const text = `${Math.abs(f).toFixed(1)} N ${f >= 0 ? 'to the right' : 'to the left'}`;
    $('r-force').textContent = text;
    $('ro-force').textContent = `force ${text}`;
  }
  const g = state.ghost;
  $('r-ghost-label').hidden = $('r-ghost').hidden = !g;
  if (g) $('r-ghost').textContent = `${g.controller}: ${g.distance_m.toFixed(1)} m, ${g.termination || 'running'}`;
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
  $('play').textContent = playing && running() ? '❚❚ Pause' : '▶ Play';
}

/** Something still drives: the episode, or the ghost beside it. */
function running() { return !state.done || (state.ghost && !state.ghost.done); }

// ---------- plots (Fig. 8 panels, and speed, reward, the disturbance) ----------
const PLOTS = [
  { title: 'steer angle (°)', key: 'steer_rad', scale: 180 / Math.PI, colour: '#f99b1c' },
  { title: 'roll (°)', key: 'roll_rad', scale: 180 / Math.PI, colour: '#5ab0ff' },
  { title: 'yaw (°)', key: 'yaw_rad', scale: 180 / Math.PI, colour: '#3ddc84' },
  { title: 'steer torque (N·m)', key: 'torque_nm', scale: 1, colour: '#ff6b61' },
  { title: 'speed (m/s)', key: 'speed_mps', scale: 1, colour: '#c7d2e0' },
  { title: 'reward', key: 'reward', scale: 1, colour: '#e6d74a' },
  { title: 'lateral force (N)', key: 'lateral_force_n', scale: 1, colour: '#ff40ff' },
];

/** The plots' grid on a W px wide canvas: as many columns as fit at
 * PLOT_MIN_W_PX, the rest in rows below (so labels never overlap). */
function plotGrid(W) {
  const cols = Math.max(1, Math.min(PLOTS.length, Math.floor(W / PLOT_MIN_W_PX)));
  return { cols, rows: Math.ceil(PLOTS.length / cols) };
}

/** The trace sample nearest time t (s). */
function sampleAt(t) {
  if (!traceRows.length) return null;
  const dt = pg.control_dt_s();
  const i = Math.max(0, Math.min(traceRows.length - 1, Math.round(t / dt)));
  return traceRows[i];
}

function drawPlots() {
  const c = $('plots');
  const dpr = window.devicePixelRatio || 1;
  const { cols, rows } = plotGrid(c.clientWidth);
  const wantH = `${rows * PLOT_ROW_H_PX}px`;
  if (c.style.height !== wantH) c.style.height = wantH;
  const w = Math.round(c.clientWidth * dpr), h = Math.round(c.clientHeight * dpr);
  if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
  const g = c.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  const W = c.clientWidth, H = c.clientHeight;
  g.clearRect(0, 0, W, H);
  const tMax = Math.max(state.time_limit_s || 10, 1);
  const pw = W / cols, ph = H / rows;
  g.font = '11px system-ui, sans-serif';
  const cursor = plotCursorT === null ? null : sampleAt(plotCursorT);
  plotRects = [];
  PLOTS.forEach((p, k) => {
    const cx = k % cols, cy = Math.floor(k / cols);
    const x0 = cx * pw + 40, x1 = (cx + 1) * pw - 10, y0 = cy * ph + 18, y1 = (cy + 1) * ph - 20;
    plotRects.push({ key: p.key, x0, x1, y0, y1 });
    let lo = -0.05, hi = 0.05;
    for (const r of traceRows) { const v = r[p.key] * p.scale; if (v < lo) lo = v; if (v > hi) hi = v; }
    const pad = (hi - lo) * 0.1; lo -= pad; hi += pad;
    const X = (t) => x0 + (t / tMax) * (x1 - x0);
    const Y = (v) => y1 - ((v - lo) / (hi - lo)) * (y1 - y0);
    g.fillStyle = '#8b95a5'; g.fillText(p.title, x0, y0 - 6);
    g.strokeStyle = '#2a313c'; g.lineWidth = 1;
    g.strokeRect(x0, y0, x1 - x0, y1 - y0);
    g.beginPath(); g.moveTo(x0, Y(0)); g.lineTo(x1, Y(0)); g.stroke();
    g.fillText(hi.toPrecision(2), x0 - 36, y0 + 8); g.fillText(lo.toPrecision(2), x0 - 36, y1);
    g.fillText('0', x0 - 4, y1 + 13); g.fillText(`${tMax.toFixed(0)} s`, x1 - 22, y1 + 13);
    g.strokeStyle = p.colour; g.lineWidth = 1.6; g.beginPath();
    traceRows.forEach((r, i) => { const px = X(r.t_s), py = Y(r[p.key] * p.scale); if (i) g.lineTo(px, py); else g.moveTo(px, py); });
    g.stroke();
    if (cursor) {
      // The time cursor: one vertical line through every plot, with the value there.
      const px = X(cursor.t_s);
      g.strokeStyle = '#ffffff'; g.lineWidth = 1; g.setLineDash([3, 3]);
      g.beginPath(); g.moveTo(px, y0); g.lineTo(px, y1); g.stroke(); g.setLineDash([]);
      const label = `${(cursor[p.key] * p.scale).toPrecision(3)} @ ${cursor.t_s.toFixed(2)} s`;
      g.fillStyle = '#ffffff';
      g.fillText(label, Math.min(px + 4, x1 - g.measureText(label).width), y0 + 11);
    }
  });
}

/** The cursor at time t (s; null hides it): the value of every plot there. */
function setPlotCursor(t) {
  if (t !== undefined) plotCursorT = t;
  t = plotCursorT;
  drawPlots();
  const r = t === null ? null : sampleAt(t);
  return r && { t_s: r.t_s, values: Object.fromEntries(PLOTS.map((p) => [p.key, r[p.key] * p.scale])) };
}

function bindPlots() {
  const c = $('plots');
  const at = (e) => {
    const b = c.getBoundingClientRect();
    const x = e.clientX - b.left, y = e.clientY - b.top;
    const rect = plotRects.find((q) => x >= q.x0 - 40 && x <= q.x1 + 10 && y >= q.y0 - 18 && y <= q.y1 + 20);
    if (!rect) return null;
    const tMax = Math.max(state.time_limit_s || 10, 1);
    return Math.max(0, Math.min(tMax, ((x - rect.x0) / (rect.x1 - rect.x0)) * tMax));
  };
  c.addEventListener('pointermove', (e) => { plotCursorT = at(e); });
  c.addEventListener('pointerleave', () => { plotCursorT = null; });
}

// ---------- the sensor grid beside the view ----------
const INSET_COLOURS = [[38, 217, 90], [229, 51, 46], [179, 77, 255]]; // passable, blocked, hidden (the mesh's)
/** Draws the 41 × 41 grid the robot sees, one pixel block a cell, the
 * robot's forward up (row 0, nearest, at the bottom), beside the runway. */
function drawGridInset() {
  const c = $('grid-inset');
  if (c.hidden) return;
  const classes = pg.grid_classes();
  const side = Math.round(Math.sqrt(classes.length));
  if (c.width !== side || c.height !== side) { c.width = side; c.height = side; }
  const g = c.getContext('2d');
  const img = g.createImageData(side, side);
  for (let row = 0; row < side; row++) {
    for (let col = 0; col < side; col++) {
      // Row 0 nearest (drawn at the bottom); column 0 is the robot's left (+2.5 m), drawn at the left.
      const k = row * side + col, px = ((side - 1 - row) * side + col) * 4;
      const [r, gg, b] = INSET_COLOURS[classes[k]] || [0, 0, 0];
      img.data.set([r, gg, b, 255], px);
    }
  }
  g.putImageData(img, 0, 0);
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
    // A fall is drawn from the moment the view first sees the episode over.
    const falling = state.done && FALL_ENDS.includes(state.termination);
    if (falling && endedAt === null) endedAt = t;
    if (!state.done) endedAt = null;
    renderer.set_fall_s(falling ? (t - endedAt) / 1000 : 0);
    try { renderer.draw(pg); } catch (e) { console.warn('draw failed', e); }
  }
  const t3d = performance.now();
  drawPlots();
  drawGridInset();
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
  $('ro-rate').textContent = `${fps.toFixed(0)} fps · ${playing && running() ? `${rt.toFixed(rt < 10 ? 2 : 0)}× real time` : 'paused'}`;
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
  if (playing && running()) {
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

const ADD_KINDS = { add_road: 'piece', add_platform: 'piece', add_obstacle: 'obstacle' };

/** One edit, validated by the core. On success it can be undone, the top
 * view holds still, and an added item is selected; on refusal the message
 * says which rule refused it. */
function applyEdit(edit, keepSelection = false) {
  const before = pg.terrain_json();
  if (renderer) renderer.hold_top_view(true, pg);
  try {
    pg.edit_terrain(JSON.stringify(edit));
    showError('edit-error', '');
    $('terrain').value = 'custom';
    undoStack.push(before);
    if (undoStack.length > UNDO_MAX) undoStack.shift();
    redoStack = [];
    updateUndoButtons();
    const added = ADD_KINDS[edit.op];
    if (added) {
      const d = JSON.parse(pg.describe_terrain());
      const list = added === 'piece' ? d.pieces : d.obstacles;
      selection = { kind: added, index: list.length - 1 };
      if (renderer) renderer.set_selection(selection.kind, selection.index);
      keepSelection = true;
    }
    afterTerrainChange({ keepSelection });
    return { ok: true };
  } catch (e) {
    showError('edit-error', `Edit rejected: ${e}`);
    refreshEditor();
    return { ok: false, error: String(e) };
  }
}

// Pointers down on the 3D view (orbit, pan, pinch) and the drag in the top view.
const pointers = new Map();
function cameraDrag(e, prev) {
  if (!renderer) return;
  const now = [...pointers.values()];
  if (now.length >= 2) {
    // Two fingers: pinch zooms, moving both pans.
    const [a, b] = now, [pa, pb] = [prev.get(now[0].id) || a, prev.get(now[1].id) || b];
    const d0 = Math.hypot(pa.x - pb.x, pa.y - pb.y), d1 = Math.hypot(a.x - b.x, a.y - b.y);
    if (d0 > 1 && d1 > 1) renderer.zoom(d0 / d1, pg);
    renderer.pan(((a.x + b.x) - (pa.x + pb.x)) / 2, ((a.y + b.y) - (pa.y + pb.y)) / 2, pg);
  } else {
    const p = pointers.get(e.pointerId), q = prev.get(e.pointerId);
    if (!p || !q) return;
    const panning = e.shiftKey || (e.buttons & 2) !== 0 || (e.buttons & 4) !== 0;
    if (panning) renderer.pan(p.x - q.x, p.y - q.y, pg);
    else renderer.orbit(p.x - q.x, p.y - q.y, pg);
  }
  $('camera').value = 'orbit';
}

function bindCanvas() {
  const c = $('view');
  let drag = null;
  c.addEventListener('contextmenu', (e) => e.preventDefault());
  c.addEventListener('wheel', (e) => {
    if (!renderer) return;
    const [px, py] = canvasPx(e);
    if (renderer.view_at(px, py) !== '3d') return;
    e.preventDefault();
    renderer.zoom(Math.pow(ZOOM_PER_100PX, e.deltaY / 100), pg);
    $('camera').value = 'orbit';
  }, { passive: false });
  c.addEventListener('pointerdown', (e) => {
    if (!renderer) return;
    const [px, py] = canvasPx(e);
    if (renderer.view_at(px, py) === '3d') {
      pointers.set(e.pointerId, { id: e.pointerId, x: e.clientX, y: e.clientY });
      try { c.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic pointer: nothing to capture */ }
      return;
    }
    const p = mapPoint(e);
    if (!p) return;
    lastMapPoint = p;
    const hit = JSON.parse(pg.pick(p.x_m, p.y_m, Playground.pick_reach_px() * p.m_per_px));
    select(hit);
    if (hit) {
      drag = { hit, start: p, moved: false, good: null };
      try { c.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic pointer */ }
    }
  });
  c.addEventListener('pointermove', (e) => {
    if (pointers.has(e.pointerId)) {
      const prev = new Map([...pointers].map(([k, v]) => [k, { ...v }]));
      pointers.set(e.pointerId, { id: e.pointerId, x: e.clientX, y: e.clientY });
      cameraDrag(e, prev);
      return;
    }
    if (!drag) return;
    const p = mapPoint(e) || drag.last || drag.start;
    drag.last = p;
    let dx = p.x_m - drag.start.x_m, dy = p.y_m - drag.start.y_m;
    if (!e.altKey) { dx = Math.round(dx / SNAP_M) * SNAP_M; dy = Math.round(dy / SNAP_M) * SNAP_M; }
    drag.moved = drag.moved || Math.hypot(p.x_m - drag.start.x_m, p.y_m - drag.start.y_m) > 3 * p.m_per_px;
    const tip = $('drag-tip');
    tip.hidden = !drag.moved;
    if (!drag.moved) return;
    const r = c.getBoundingClientRect();
    tip.style.left = `${e.clientX - r.left + 14}px`; tip.style.top = `${e.clientY - r.top - 26}px`;
    const what = `${drag.hit.kind} #${drag.hit.index}`;
    // The item moves as it is dragged (the core validates each position);
    // where the core refuses, it stays at the last good one and the tip says why.
    try {
      pg.preview_edit(JSON.stringify({ op: 'move', kind: drag.hit.kind, index: drag.hit.index, dx_m: dx, dy_m: dy }));
      drag.good = { dx, dy };
      drag.refused = null;
      tip.className = '';
      tip.textContent = `move ${what} by Δx ${dx.toFixed(2)} m, Δy ${dy.toFixed(2)} m${e.altKey ? '' : ` (snap ${SNAP_M} m; Alt: free)`}`;
    } catch (err) {
      tip.className = 'refused';
      tip.textContent = `${what} cannot go there: ${err}`;
      drag.refused = tip.textContent;
    }
  });
  const release = (e) => {
    if (pointers.delete(e.pointerId)) return;
    if (!drag) return;
    const d = drag; drag = null;
    $('drag-tip').hidden = true;
    pg.end_preview();
    // Dropped where the core refuses: nothing moves, and the editor says why.
    if (d.moved && d.refused) showError('edit-error', `Edit rejected: ${d.refused}`);
    else if (d.moved && d.good) applyEdit({ op: 'move', kind: d.hit.kind, index: d.hit.index, dx_m: d.good.dx, dy_m: d.good.dy }, true);
  };
  c.addEventListener('pointerup', release);
  c.addEventListener('pointercancel', release);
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
function setCamera(v) { renderer && renderer.set_camera(v, pg); }
function setLayout(v) { renderer && renderer.set_layout(v); $('top-hint').hidden = v === '3d'; }
function toggleHelp(show) { $('help').hidden = show === undefined ? !$('help').hidden : !show; }

function bindControls() {
  // On a finished episode one click starts a new one and plays it.
  $('play').onclick = () => { if (!running()) { reset(); playing = true; } else { playing = !playing; } updateReadout(); };
  $('step').onclick = () => { playing = false; stepN(1); };
  $('reset').onclick = () => reset();
  $('turbo').onclick = () => turbo();
  $('speed').onchange = (e) => setSpeed(Number(e.target.value));
  $('controller').onchange = (e) => setController(e.target.value);
  $('actor').onchange = (e) => { if (e.target.value) selectActor(e.target.value); };
  $('actor-file-open').onclick = () => $('actor-file').click();
  $('actor-file').onchange = async (e) => {
    const f = e.target.files[0];
    if (f) await loadActorBytes(new Uint8Array(await f.arrayBuffer()), f.name);
    e.target.value = '';
  };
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
  $('undo').onclick = () => undo();
  $('redo').onclick = () => redo();
  $('ghost').onchange = (e) => setGhost(e.target.value);
  $('grid-beside').onchange = (e) => { $('grid-inset').hidden = !e.target.checked; };
  $('evaluate').onclick = () => evaluateTerrain();
  $('camera').onchange = (e) => setCamera(e.target.value);
  $('layout').onchange = (e) => setLayout(e.target.value);
  $('zoom').oninput = (e) => renderer && renderer.set_top_zoom(Number(e.target.value));
  $('show-grid').onchange = (e) => renderer && renderer.set_show_grid(e.target.checked);
  $('help-btn').onclick = () => toggleHelp();
  $('help-close').onclick = () => toggleHelp(false);

  window.addEventListener('keydown', (e) => {
    if (e.target.matches('input, textarea, select')) return;
    const k = e.key;
    if ((e.ctrlKey || e.metaKey) && (k === 'z' || k === 'Z' || k === 'y')) {
      e.preventDefault();
      if (k === 'y' || e.shiftKey) redo(); else undo();
      return;
    }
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

// ---------- the ghost: a second controller on the same terrain and seed ----------
function populateGhosts() {
  const sel = $('ghost');
  const keep = sel.value;
  sel.innerHTML = '';
  sel.add(new Option('none', 'none'));
  for (const c of JSON.parse(Playground.controllers())) {
    const o = new Option(c.label, c.name);
    if (c.needs_actor && !pg.has_actor()) o.disabled = true;
    sel.add(o);
  }
  sel.value = keep && [...sel.options].some((o) => o.value === keep && !o.disabled) ? keep : 'none';
}

function setGhost(name) {
  try {
    pg.set_ghost(name);
    showError('controller-error', '');
    $('ghost').value = name || 'none';
    traceRows = [];
    endedAt = null;
    readState();
    return { ok: true };
  } catch (e) {
    showError('controller-error', `ghost: ${e}`);
    $('ghost').value = 'none';
    return { ok: false, error: String(e) };
  }
}

// ---------- evaluation in a worker: does it still pass, how reliably, against the planners? ----------
const EVAL_SCENARIOS = ['none', 'actuator', 'force', 'perception'];
let actorBytes = null;  // the actor driving, for the worker
let evalWorker = null;
let evalSeq = 0;
let lastEval = null;

/** Runs `runs` seeded episodes (seeds seed … seed + runs − 1) of TD3 (when
 * an actor is loaded) and each planner under each scenario in a Web
 * Worker; fills the table and marks the failures on the top view. */
function evaluateTerrain({ runs = Number($('eval-runs').value) || 25, seed = Number($('eval-seed').value) || 0, scenarios = EVAL_SCENARIOS, controllers = null } = {}) {
  const names = controllers || JSON.parse(Playground.controllers()).filter((c) => c.plans || (c.needs_actor && pg.has_actor())).map((c) => c.name);
  const jobs = names.flatMap((controller) => scenarios.map((scenario) => ({ controller, scenario })));
  if (!evalWorker) evalWorker = new Worker(new URL('./eval-worker.js', import.meta.url), { type: 'module' });
  const id = ++evalSeq;
  $('eval-status').textContent = `running 0 / ${jobs.length}…`;
  $('evaluate').disabled = true;
  return new Promise((resolve) => {
    evalWorker.onmessage = ({ data }) => {
      if (data.id !== id) return;
      if (data.progress) { $('eval-status').textContent = `running ${data.progress} / ${data.total}…`; return; }
      $('evaluate').disabled = false;
      if (data.error) {
        $('eval-status').textContent = `evaluation failed: ${data.error}`;
        resolve({ error: data.error });
        return;
      }
      lastEval = { runs, seed, scenarios, controllers: names, results: data.results, terrain: state.terrain };
      showEvalTable(lastEval);
      resolve(lastEval);
    };
    evalWorker.postMessage({ id, terrainJson: pg.terrain_json(), actor: actorBytes, jobs, runs, seed });
  });
}

function showEvalTable(ev) {
  const t = $('eval-table');
  const label = Object.fromEntries(JSON.parse(Playground.controllers()).map((c) => [c.name, c.label]));
  // Short heads (the panel is narrow); the full names are their tooltips.
  const SHORT = { none: 'none', actuator: 'I', force: 'II', perception: 'III' };
  const LONG = { none: 'no noise', actuator: 'I: actuator noise', force: 'II: lateral force', perception: 'III: perception errors' };
  const head = `<tr><th></th>${ev.scenarios.map((s) => `<th title="${LONG[s] || s}">${SHORT[s] || s}</th>`).join('')}</tr>`;
  const marks = [];
  const rows = ev.controllers.map((c) => {
    const cells = ev.scenarios.map((s) => {
      const r = ev.results.find((x) => x.controller === c && x.scenario === s);
      if (!r || r.error) return `<td class="bad" title="${r ? r.error : ''}">–</td>`;
      const pass = r.runs.filter((x) => x.completed).length;
      const fails = r.runs.filter((x) => !x.completed);
      for (const f of fails) marks.push(f.x_m, f.y_m);
      const why = fails.map((f) => `seed ${f.seed}: ${f.termination} at ${f.distance_m.toFixed(1)} m`).join('\n');
      const cls = pass === r.runs.length ? 'ok' : pass === 0 ? 'bad' : 'some';
      return `<td class="${cls}" data-controller="${c}" data-scenario="${s}" title="${why || 'all passed'}">${pass}/${r.runs.length}</td>`;
    });
    return `<tr><th title="${label[c] || c}">${c.toUpperCase()}</th>${cells.join('')}</tr>`;
  });
  t.innerHTML = head + rows.join('');
  t.hidden = false;
  evalMarks = marks;
  if (renderer) renderer.set_marks(new Float32Array(marks), pg);
  $('eval-status').textContent = `${ev.runs} runs a cell, seeds ${ev.seed}–${ev.seed + ev.runs - 1}, on “${ev.terrain}”; × on the top view: where runs failed`;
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
  $('controller-note').textContent = 'TD3 actor not trained yet (models/td3_actor.onnx is missing): the PID drives. Drop an .onnx file (or pick one with Actor file…) to use your own.';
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
    camera: () => JSON.parse(renderer.camera_state()),
    fallPose: () => JSON.parse(renderer.fall_pose(pg)),
    heightSteps: () => showHeightSteps(),
    undo: () => undo(),
    redo: () => redo(),
    setGhost: (name) => setGhost(name),
    evaluate: (opts) => evaluateTerrain(opts),
    plotLayout: () => { drawPlots(); return plotRects.map((r) => ({ ...r })); },
    plotCursor: (t) => setPlotCursor(t),
    topViewPoint: (px, py) => JSON.parse(renderer.top_view_point(pg, px, py)),
    viewAt: (px, py) => renderer.view_at(px, py),
    selection: () => selection,
    shownTerrain: () => JSON.parse(pg.display_terrain_json()),
    gridInset: () => {
      const c = $('grid-inset');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const counts = [0, 0, 0];
      for (let i = 0; i < d.length; i += 4) {
        const k = INSET_COLOURS.findIndex(([r, g, b]) => r === d[i] && g === d[i + 1] && b === d[i + 2]);
        if (k >= 0) counts[k]++;
      }
      return { hidden: c.hidden, counts };
    },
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
  populateGhosts();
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
  bindPlots();
  updateUndoButtons();
  showHeightSteps();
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
