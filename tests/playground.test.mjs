// Browser tests of the playground page (node --test, playwright-core,
// Debian's Chromium). The page is served by scripts/serve.py from web/
// with the wasm built into web/pkg (scripts/test.sh builds it first).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { launch, openPage, decodePng, countPixels, useBrowser, loadBuiltin, sttw, SHOTS, dropFile } from './lib.mjs';

const ctx = useBrowser();

async function fresh() {
  return openPage(ctx.browser, ctx.url);
}

test('the page loads with no console error and says which backend draws', async () => {
  const { page, errors } = await fresh();
  const s = await page.evaluate(() => window.playground.state());
  for (const k of ['t_s', 'distance_m', 'termination', 'lean_rad', 'steer_rad', 'backend']) assert.ok(k in s, `state() has ${k}`);
  assert.equal(s.backend, 'webgl2', 'headless Chromium without flags has no WebGPU adapter: WebGL2');
  assert.match(await page.textContent('#backend'), /WebGL2/);
  await page.waitForTimeout(1500);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the PID finishes the straight terrain', async () => {
  const { page, errors } = await fresh();
  await loadBuiltin(page, 'straight');
  const s = await page.evaluate(() => {
    const p = window.playground;
    // Picked mid-episode (TD3 drives first when a model exists), the PID
    // keeps the lane of the start pose, not of wherever the bike is.
    p.step(50);
    p.setController('pid');
    p.reset(0);
    p.run();
    return p.state();
  });
  assert.equal(s.termination, 'finished', JSON.stringify(s));
  assert.ok(s.distance_m >= 100);
  assert.deepEqual(errors, []);
  await page.close();
});

test('narrowing the road and adding an occluder in the page change the sensor grid and the result', async () => {
  const { page, errors } = await fresh();
  await loadBuiltin(page, 'straight');
  const base = await page.evaluate(() => {
    const p = window.playground;
    p.setController('pid');
    p.reset(0);
    const passable = p.grid().filter((v) => v > 0).length;
    p.run();
    return { passable, end: p.state().termination, d: p.state().distance_m };
  });
  assert.equal(base.end, 'finished');

  // Narrow the road through the editor: select it, type a width.
  await page.evaluate(() => window.playground.select('piece', 0));
  const width = page.locator('#fields input[data-field="width_m"]');
  await width.fill('0.6');
  await width.dispatchEvent('change');
  assert.equal(await page.textContent('#edit-error'), '');
  const narrowed = await page.evaluate(() => {
    const p = window.playground;
    p.reset(0);
    return { passable: p.grid().filter((v) => v > 0).length, width: p.describe().pieces[0].fields.width_m };
  });
  assert.equal(narrowed.width, 0.6);
  assert.ok(narrowed.passable < base.passable, `narrower road, fewer passable cells (${narrowed.passable} < ${base.passable})`);

  // An occluder 12 m ahead of the bike (the "+ occluder" button).
  await page.evaluate(() => window.playground.select(null));
  await page.click('#add-occluder');
  assert.equal(await page.textContent('#edit-error'), '');
  const blocked = await page.evaluate(() => {
    const p = window.playground;
    p.reset(0);
    p.step(12); // the occluder comes into the sensor's 10 m reach
    const hidden = p.gridClasses().filter((c) => c === 2).length;
    p.reset(0);
    p.run();
    return { hidden, obstacles: p.describe().obstacles.length, end: p.state().termination, d: p.state().distance_m };
  });
  assert.ok(blocked.obstacles >= 1);
  assert.ok(blocked.hidden > 0, 'cells behind the occluder are drawn as hidden');
  assert.notEqual(blocked.end, 'finished', `the occluder on the road ends the run (${JSON.stringify(blocked)})`);
  assert.ok(blocked.d < base.d);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a screenshot shows the runway, the bike and the sensor grid', async () => {
  const { page, errors } = await fresh();
  await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.step(40); });
  await page.waitForTimeout(300);
  const file = `${SHOTS}/playground-webgl2.png`;
  await page.screenshot({ path: file });
  const png = decodePng(await page.locator('#view').screenshot());
  const counts = countPixels(png, (r, g, b) => {
    if (r > 170 && g > 60 && g < 170 && b < 70 && r - g > 60) return 'bike';      // orange frame
    if (r > 95 && r - b > 8 && r - b < 70 && Math.abs(r - g) < 25 && g > b) return 'runway'; // concrete top
    if (g > 120 && g - r > 50 && g - b > 40) return 'grid';                       // passable cells
    if (b > r + 20 && b > 120) return 'sky';
    return null;
  });
  const n = png.width * png.height;
  assert.ok(counts.runway > n * 0.02, `runway pixels ${JSON.stringify(counts)}`);
  assert.ok(counts.bike > 150, `bike pixels ${JSON.stringify(counts)}`);
  assert.ok(counts.grid > 200, `grid pixels ${JSON.stringify(counts)}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an invalid terrain import shows the error and the page keeps working', async () => {
  const { page, errors } = await fresh();
  const bad = JSON.parse(await page.evaluate(() => window.playground.terrainJson()));
  bad.pieces[0].width_m = -2;
  await page.setInputFiles('#import-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
  await page.waitForFunction(() => document.getElementById('terrain-error').textContent.length > 0);
  const msg = await page.textContent('#terrain-error');
  assert.match(msg, /width/i, msg);
  await page.setInputFiles('#import-file', { name: 'garbage.json', mimeType: 'application/json', buffer: Buffer.from('{ not json') });
  await page.waitForFunction((m) => document.getElementById('terrain-error').textContent !== m, msg);
  const s = await page.evaluate(() => { const p = window.playground; p.reset(0); p.step(25); return p.state(); });
  assert.equal(s.terrain, 'training', 'the terrain before the bad import stays');
  assert.ok(Math.abs(s.t_s - 1.0) < 1e-9 && s.distance_m > 5, JSON.stringify(s));
  // A wrong ONNX file gives a clear message too.
  const ok = await page.evaluate(() => window.playground.loadActor(new Uint8Array([1, 2, 3, 4, 5]), 'garbage.onnx'));
  assert.equal(ok, false);
  assert.match(await page.textContent('#controller-error'), /garbage\.onnx is not a usable actor/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('bad files dropped on the page and a damaged link each give a readable error, and the controller keeps driving', async () => {
  const { page, errors } = await fresh();
  const drive = () => page.evaluate(() => { const p = window.playground; p.reset(0); p.step(25); return p.state(); });
  const before = await drive();
  // Random bytes: refused as an actor, by name.
  let seed = 7;
  const noise = Buffer.alloc(4096, 0).map(() => { seed = (seed * 1103515245 + 12345) & 0x7fffffff; return seed & 0xff; });
  await dropFile(page, 'noise.bin', noise);
  await page.waitForFunction(() => /noise\.bin is not a usable actor/.test(document.getElementById('controller-error').textContent));
  // The model whose ConstantOfShape asks for 1e13 floats: refused before tract allocates (it used to stop the page).
  const t0 = Date.now();
  await dropFile(page, 'huge_shape.onnx', readFileSync('crate/wasm/tests/fixtures/huge_shape.onnx'));
  await page.waitForFunction(() => /huge_shape\.onnx is not a usable actor/.test(document.getElementById('controller-error').textContent), null, { timeout: 10000 });
  assert.match(await page.textContent('#controller-error'), /ConstantOfShape|the shape \[100000, 100000, 1000\]/);
  assert.ok(Date.now() - t0 < 10000);
  // Issue 38's models: an op outside the contract's allow-list (Pad with pads
  // of 4e6) and a Concat of 9000 inputs (it used to hang), each refused by name.
  await dropFile(page, 'hostile_pad.onnx', readFileSync('crate/wasm/tests/fixtures/hostile_pad.onnx'));
  await page.waitForFunction(() => /hostile_pad\.onnx is not a usable actor/.test(document.getElementById('controller-error').textContent), null, { timeout: 10000 });
  assert.match(await page.textContent('#controller-error'), /`Pad`, which is not in the actor contract's list/);
  await dropFile(page, 'hostile_concat.onnx', readFileSync('crate/wasm/tests/fixtures/hostile_concat.onnx'));
  await page.waitForFunction(() => /hostile_concat\.onnx is not a usable actor/.test(document.getElementById('controller-error').textContent), null, { timeout: 10000 });
  assert.match(await page.textContent('#controller-error'), /9000; an actor's is at most 64/);
  // A malformed terrain JSON.
  await dropFile(page, 'broken.json', Buffer.from('{"version": 1, "name": "x", "pieces": [ '));
  await page.waitForFunction(() => /does not parse/.test(document.getElementById('terrain-error').textContent));
  // The page still runs the controller it had, on the terrain it had.
  const after = await drive();
  assert.equal(after.controller, before.controller);
  assert.equal(after.terrain, before.terrain);
  assert.equal(after.distance_m, before.distance_m, 'the same episode as before the bad input');
  assert.deepEqual(errors, []);
  // A damaged share link says so (it used to say "TypeError: Failed to fetch").
  const url = await page.evaluate(() => window.playground.shareUrl());
  await page.close();
  const p2 = await ctx.browser.newPage();
  const errs2 = [];
  p2.on('pageerror', (e) => errs2.push(e.message));
  await p2.goto(url.slice(0, url.length - 25) + '~~~');
  await p2.waitForFunction(() => document.body.dataset.ready === '1');
  assert.match(await p2.textContent('#terrain-error'), /The link is damaged/);
  const s = await p2.evaluate(() => { const p = window.playground; p.reset(0); p.step(25); return p.state(); });
  assert.ok(s.distance_m > 5, JSON.stringify(s));
  assert.deepEqual(errs2, []);
  await p2.close();
});

test('a finished episode restarts with one click on Play, Turbo on it says it is over, and the actor menu shows only for the actor', async () => {
  const { page, errors } = await fresh();
  const done = await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.run(); return p.state(); });
  assert.equal(done.done, true, JSON.stringify(done));
  // Turbo again: nothing to run, and no "Infinity× real time".
  const t = await page.evaluate(() => window.playground.run());
  assert.equal(t.steps, 0);
  assert.equal(t.realtime_factor, null);
  const note = await page.textContent('#controller-note');
  assert.match(note, /the episode is over/);
  assert.doesNotMatch(note, /Infinity/);
  // One click on Play starts a new episode, playing.
  await page.click('#play');
  await page.waitForFunction(() => !window.playground.state().done && /Pause/.test(document.getElementById('play').textContent));
  // The TD3 actor menu: hidden while a planner drives, shown for the actor.
  await page.selectOption('#controller', 'ryou');
  await page.waitForFunction(() => document.getElementById('actor-row').hidden);
  await page.selectOption('#controller', 'td3');
  await page.waitForFunction(() => !document.getElementById('actor-row').hidden);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an edited built-in exports under its own name, and Generate says what it used for out-of-range inputs', async () => {
  const { page, errors } = await fresh();
  assert.equal((await page.evaluate(() => window.playground.edit({ op: 'add_obstacle', x_m: 40, y_m: 0, occludes: false }))).ok, true);
  assert.equal(await page.evaluate(() => window.playground.describe().name), 'training-edited');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export')]);
  assert.equal(download.suggestedFilename(), 'training-edited.json');
  await page.fill('#gen-seed', '123456789012345678901234');
  await page.fill('#gen-diff', '5');
  await page.click('#generate');
  await page.waitForFunction(() => document.getElementById('terrain-note').textContent.length > 0);
  const note = await page.textContent('#terrain-note');
  assert.match(note, /seed 123456789012345678901234 is outside/);
  assert.match(note, /difficulty 5 is outside 0…1: 1 used/);
  assert.match(await page.evaluate(() => window.playground.state().terrain), /^generated-0-1\.00$/);
  assert.doesNotMatch(await page.getAttribute('#backend', 'title'), /“”/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the simulation keeps to wall time when frames are slow, or says it cannot', async () => {
  // Frames at 8 per second (the issue measured 7.8 fps on a busy machine):
  // every animation frame is delivered 125 ms after it is asked for.
  const page = await ctx.browser.newPage({ viewport: { width: 1400, height: 900 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.addInitScript(() => {
    window.requestAnimationFrame = (cb) => setTimeout(() => cb(performance.now()), 125);
  });
  await page.goto(ctx.url);
  await page.waitForFunction(() => document.body.dataset.ready === '1' && window.playground, null, { timeout: 60000 });
  await loadBuiltin(page, 'straight');
  await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.frameStats(true); p.play(true); });
  const t0 = Date.now();
  const s0 = await page.evaluate(() => window.playground.state().t_s);
  await page.waitForTimeout(4000);
  const s1 = await page.evaluate(() => window.playground.state().t_s);
  const wall = (Date.now() - t0) / 1000;
  const stats = await page.evaluate(() => window.playground.frameStats());
  const lagging = await page.evaluate(() => !document.getElementById('lag-note').hidden);
  const ratio = (s1 - s0) / wall;
  // The HUD says the frame rate and the real-time factor it measures.
  const readout = await page.textContent('#ro-rate');
  const m = readout.match(/^(\d+) fps · ([\d.]+)× real time$/);
  assert.ok(m, readout);
  assert.ok(Number(m[1]) >= 6 && Number(m[1]) <= 10, `${readout} at 8 frames per second`);
  assert.ok(Math.abs(Number(m[2]) - 1) < 0.15 || lagging, readout);
  // A frame's step used to be capped at 0.1 s: at 8 fps the simulation ran at 0.8× real time, silently.
  assert.ok((ratio > 0.9 && ratio < 1.1) || lagging, `simulated ${(s1 - s0).toFixed(2)} s in ${wall.toFixed(2)} s of wall time (ratio ${ratio.toFixed(2)}; ${stats.frames} frames), and no "can't keep up" note`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the terrain travels in the URL', async () => {
  const { page } = await fresh();
  await page.evaluate(() => window.playground.edit({ op: 'add_obstacle', x_m: 30, y_m: 0, occludes: true }));
  const url = await page.evaluate(() => window.playground.shareUrl());
  const n = await page.evaluate(() => window.playground.describe().obstacles.length);
  await page.close();
  const p2 = await ctx.browser.newPage();
  await p2.goto(url);
  await p2.waitForFunction(() => document.body.dataset.ready === '1');
  assert.equal(await p2.evaluate(() => window.playground.describe().obstacles.length), n);
  await p2.close();
});

test('the planners drive as in `sttw table2`, re-plan on an edit and say why a plan failed', async () => {
  const { page, errors } = await fresh();
  const drive = (name) => page.evaluate((n) => {
    const p = window.playground;
    const r = p.setController(n);
    p.reset(0);
    p.run();
    return { ...p.state(), set: r };
  }, name);

  // Table 2: Ryou passes the training terrain, APF test 2 (K_rid 9).
  const ryou = await drive('ryou');
  assert.equal(ryou.set.ok, true, JSON.stringify(ryou.set));
  assert.equal(ryou.controller, 'ryou');
  assert.equal(ryou.k_rid_deg_per_m, 9);
  assert.equal(ryou.plan_error, null);
  assert.equal(ryou.termination, 'finished', JSON.stringify(ryou));
  assert.match(await page.textContent('#r-plan'), /path found; K_rid 9/);

  // APF stalls in a local minimum on training: it says so and drives its partial path.
  const apf = await drive('apf');
  assert.match(apf.plan_error || '', /apf: no path \(the potential field has a local minimum/, JSON.stringify(apf));
  assert.ok(apf.distance_m > 10, `the partial path is driven (${apf.distance_m} m)`);
  assert.match(await page.textContent('#r-plan'), /local minimum/);
  assert.equal(await page.getAttribute('#r-plan', 'class'), 'plan-error');

  await loadBuiltin(page, 'test2');
  const apf2 = await drive('apf');
  assert.equal(apf2.terrain, 'test2');
  assert.equal(apf2.plan_error, null);
  assert.equal(apf2.termination, 'finished', JSON.stringify(apf2));

  // An obstacle across the straight road: Ryou plans again and finds no way through.
  await loadBuiltin(page, 'straight');
  const clear = await drive('ryou');
  assert.equal(clear.termination, 'finished', JSON.stringify(clear));
  assert.equal((await page.evaluate(() => window.playground.edit({ op: 'add_obstacle', x_m: 40, y_m: 0, occludes: false }))).ok, true);
  const blocked = await page.evaluate(() => { const p = window.playground; p.reset(0); p.run(); return p.state(); });
  assert.equal(blocked.controller, 'ryou', 'the controller choice survives the edit');
  assert.match(blocked.plan_error || '', /ryou: no path/, JSON.stringify(blocked));
  assert.notEqual(blocked.termination, 'finished');
  assert.match(await page.textContent('#r-plan'), /ryou: no path/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an ONNX actor loaded through the page drives with the native torques', async () => {
  const { page, errors } = await fresh();
  // The fixture actor and its native torque on the training terrain's first
  // observation (crate/wasm/tests/fixtures/actor_parity.json, seed 0).
  const b64 = readFileSync('crate/wasm/tests/fixtures/actor_fixture.onnx').toString('base64');
  const native = JSON.parse(readFileSync('crate/wasm/tests/fixtures/actor_parity.json', 'utf8')).find((c) => c.source === 'training pid step 0');
  const ok = await page.evaluate((s) => window.playground.loadActor(Uint8Array.from(atob(s), (c) => c.charCodeAt(0)), 'actor_fixture.onnx'), b64);
  assert.equal(ok, true);
  assert.match(await page.textContent('#controller-note'), /actor_fixture\.onnx/);
  const s = await page.evaluate(() => { const p = window.playground; p.reset(0); p.step(1); return p.state(); });
  assert.equal(s.controller, 'td3');
  assert.ok(Math.abs(s.torque_nm - native.torque_nm) <= 1e-5, `page ${s.torque_nm} vs native ${native.torque_nm} N m`);
  assert.equal(await page.inputValue('#controller'), 'td3');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the TD3 actor completes the training terrain', async () => {
  // The committed model is part of the product: missing, the test fails.
  assert.ok(existsSync('models/td3_actor.onnx'), 'models/td3_actor.onnx is missing');
  const { page, errors } = await fresh();
  const s = await page.evaluate(() => { const p = window.playground; p.setController('td3'); p.reset(0); p.run(); return p.state(); });
  assert.equal(s.controller, 'td3');
  assert.equal(s.termination, 'finished', JSON.stringify(s));
  assert.deepEqual(errors, []);
  await page.close();
});

test('an actor kept for the record is picked in the page and falls on test 3, where the committed model finishes, as natively', async () => {
  const record = 'td3-training/record/ft-k2-3300.onnx';
  for (const f of ['models/td3_actor.onnx', `models/${record}`]) assert.ok(existsSync(f), `${f} is missing`);
  const { page, errors } = await fresh();
  assert.ok(await page.isVisible('#actor'), 'the actor menu shows when records are served');
  const actors = await page.evaluate(() => window.playground.actors());
  assert.equal(actors[0], 'td3_actor.onnx');
  assert.ok(actors.includes(record), JSON.stringify(actors));
  assert.equal(await page.inputValue('#actor'), 'td3_actor.onnx');
  await loadBuiltin(page, 'test3');
  const run = () => page.evaluate(() => { const p = window.playground; p.setController('td3'); p.reset(0); p.run(); return p.state(); });
  // As natively (sttw eval, no noise): the committed model finishes; the
  // record ft-k2 3300 falls off at 56.57 m.
  const native = (policy) => JSON.parse(sttw(['eval', '--policy', policy, '--terrain', 'test3', '--json'])).runs[0];
  const committedNative = native('models/td3_actor.onnx');
  assert.equal(committedNative.termination, 'finished', JSON.stringify(committedNative));
  const committed = await run();
  assert.equal(committed.termination, 'finished', JSON.stringify(committed));
  assert.ok(Math.abs(committed.distance_m - committedNative.distance_m) < 1e-6, JSON.stringify([committed, committedNative]));
  await page.selectOption('#actor', record);
  await page.waitForFunction(() => /ft-k2-3300/.test(document.querySelector('#controller-note').textContent));
  assert.match(await page.textContent('#controller-note'), /kept for the record/);
  assert.match(await page.getAttribute(`#actor option[value="${record}"]`, 'title'), /Not the committed model/);
  const kept = await run();
  const keptNative = native(`models/${record}`);
  assert.equal(kept.termination, 'fell_off', JSON.stringify(kept));
  assert.equal(keptNative.termination, 'fell_off', JSON.stringify(keptNative));
  assert.ok(Math.abs(kept.distance_m - keptNative.distance_m) < 1e-6, JSON.stringify([kept, keptNative]));
  // A dropped file shows in the menu as a file, and the committed model is one pick away.
  const b64 = readFileSync('crate/wasm/tests/fixtures/actor_fixture.onnx').toString('base64');
  await page.evaluate((s) => window.playground.loadActor(Uint8Array.from(atob(s), (c) => c.charCodeAt(0)), 'actor_fixture.onnx'), b64);
  assert.equal(await page.inputValue('#actor'), '');
  assert.match(await page.textContent('#actor option[value=""]'), /file: actor_fixture\.onnx/);
  await page.selectOption('#actor', 'td3_actor.onnx');
  await page.waitForFunction(() => /models\/td3_actor\.onnx$/.test(document.querySelector('#controller-note').textContent));
  assert.equal((await run()).termination, 'finished');
  assert.equal(await page.locator('#actor option[value=""]').count(), 0, 'the file entry goes once a served actor drives');
  assert.deepEqual(errors, []);
  await page.close();
});

test('WebGPU draws when Chromium offers it (SwiftShader Vulkan)', async () => {
  const gpuBrowser = await launch({ webgpu: true });
  try {
    const { page, errors } = await openPage(gpuBrowser, ctx.url);
    const s = await page.evaluate(() => { const p = window.playground; p.reset(0); p.step(40); return p.state(); });
    await page.waitForTimeout(500);
    await page.screenshot({ path: `${SHOTS}/playground-${s.backend}.png` });
    assert.equal(s.backend, 'webgpu');
    const png = decodePng(await page.locator('#view').screenshot());
    const counts = countPixels(png, (r, g, b) => (r > 170 && g > 60 && g < 170 && b < 70 && r - g > 60 ? 'bike' : null));
    assert.ok(counts.bike > 150, JSON.stringify(counts));
    assert.deepEqual(errors, []);
  } finally {
    await gpuBrowser.close();
  }
});

// ---------- issue 31: steps, falls, the force, the camera, editing, plots, evaluation ----------

/** Client (CSS px) coordinates of map point (x, y) in the top view, from
 * the page's own pixel-to-map mapping (linear: two samples fix it). */
async function clientOf(page, x_m, y_m) {
  return page.evaluate(([x, y]) => {
    const c = document.getElementById('view');
    const r = c.getBoundingClientRect();
    const p = window.playground;
    const px0 = c.width * 0.25, px1 = c.width * 0.75, py0 = c.height * 0.85, py1 = py0 - 20;
    const a = p.topViewPoint(px0, py0), b = p.topViewPoint(px1, py0), d = p.topViewPoint(px0, py1);
    const sx = (b.x_m - a.x_m) / (px1 - px0), sy = (d.y_m - a.y_m) / (py1 - py0);
    const px = px0 + (x - a.x_m) / sx, py = py0 + (y - a.y_m) / sy;
    return { x: r.left + (px * r.width) / c.width, y: r.top + (py * r.height) / c.height, m_per_px: Math.abs(sx) * (c.width / r.width) };
  }, [x_m, y_m]);
}

/** Counts pure-magenta pixels (the force arrow) in the 3D view, with the
 * overlays (legend, HUD) hidden so only what the renderer drew counts. */
async function magentaPixels(page) {
  return drawnPixels(page, (r, g, b) => r > 200 && g < 70 && b > 200);
}

/** Pixels of the view that `match`, counting only what the renderer drew
 * (the HTML overlays on the canvas are hidden for the screenshot). */
async function drawnPixels(page, match) {
  await page.evaluate(() => { for (const id of ['legend', 'hud', 'grid-inset', 'top-hint']) document.getElementById(id).style.visibility = 'hidden'; });
  await page.waitForTimeout(150);
  const png = decodePng(await page.locator('#view').screenshot());
  await page.evaluate(() => { for (const id of ['legend', 'hud', 'grid-inset', 'top-hint']) document.getElementById(id).style.visibility = ''; });
  return countPixels(png, (r, g, b) => (match(r, g, b) ? 'hit' : null)).hit || 0;
}

/** Pure-cyan pixels (the step marks) drawn in the view (overlays hidden). */
async function stepMarkPixels(page) {
  return drawnPixels(page, (r, g, b) => r < 40 && g > 230 && b > 230);
}

test('a raised piece warns in the editor, and the run ends where a wheel meets its face as hit_step', async () => {
  const { page, errors } = await fresh();
  await loadBuiltin(page, 'straight');
  assert.equal(await page.textContent('#step-warnings'), '');
  await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.edit({ op: 'add_platform', x_m: 30, y_m: 0 }); });
  const index = (await page.evaluate(() => window.playground.describe().pieces.length)) - 1;
  // Raised half a metre through the editor's height field: the edit is
  // accepted (a warning, not a refusal), and the warning says where.
  await page.evaluate((i) => window.playground.select('piece', i), index);
  const z = page.locator('#fields input[data-field="z_m"]');
  await z.fill('3.5');
  await z.dispatchEvent('change');
  assert.equal(await page.textContent('#edit-error'), '');
  assert.match(await page.textContent('#step-warnings'), new RegExp(`piece #${index} rises 0\\.50 m above piece #0 .*hit_step`));
  // …and the top view marks where (a cyan cross).
  await page.waitForTimeout(200);
  assert.ok((await stepMarkPixels(page)) > 20, 'the step is marked on the top view');
  const s = await page.evaluate(() => { const p = window.playground; p.reset(0); p.run(); return p.state(); });
  assert.equal(s.termination, 'hit_step', JSON.stringify(s));
  assert.ok(s.distance_m > 20 && s.distance_m < 30, `stopped at ${s.distance_m} m, before the platform`);
  assert.equal(await page.textContent('#ro-term'), 'hit step');
  // Lowered back, the warning goes and the PID finishes.
  await page.evaluate((i) => window.playground.edit({ op: 'set', kind: 'piece', index: i, field: 'z_m', value: 3 }), index);
  assert.equal(await page.textContent('#step-warnings'), '');
  await page.waitForTimeout(200);
  assert.equal(await stepMarkPixels(page), 0, 'no step, no mark');
  assert.equal((await page.evaluate(() => { const p = window.playground; p.reset(0); p.run(); return p.state(); })).termination, 'finished');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a fall is drawn: the bike tips onto its side and drops off the runway; scenario II shows its force', async () => {
  const { page, errors } = await fresh();
  const end = await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.run(); return p.state(); });
  assert.equal(end.termination, 'fell_off', JSON.stringify(end));
  await page.waitForTimeout(1500);
  const fall = await page.evaluate(() => window.playground.fallPose());
  assert.ok(fall && Math.abs(fall.lean_rad) > 1.4, `drawn lean ${JSON.stringify(fall)}: it stays upright at the edge`);
  assert.ok(fall.drop_m > 2.5, `dropped ${fall.drop_m} m toward the 3 m floor`);
  assert.equal(await page.evaluate(() => { window.playground.reset(0); return window.playground.fallPose(); }), null, 'upright again after a reset');

  // Scenario II: the readout and the HUD give the force, the view draws it.
  assert.equal(await magentaPixels(page), 0, 'no force arrow without scenario II');
  assert.equal(await page.isVisible('#r-force'), false);
  await page.selectOption('#scenario', 'force');
  const s = await page.evaluate(() => { const p = window.playground; p.reset(3); p.step(12); return p.state(); });
  assert.ok(Math.abs(s.lateral_force_n) > 1, JSON.stringify(s));
  assert.match(await page.textContent('#r-force'), new RegExp(`^${Math.abs(s.lateral_force_n).toFixed(1)} N to the (right|left)$`));
  assert.ok(await page.isVisible('#ro-force'));
  assert.ok((await magentaPixels(page)) > 40, 'the force arrow is drawn');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the 3D view orbits, pans and zooms with the mouse and with two fingers; the presets stay', async () => {
  const { page, errors } = await fresh();
  await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.step(30); });
  const box = await page.locator('#view').boundingBox();
  const cx = box.x + box.width / 2, cy = box.y + box.height * 0.3; // in the 3D view (the top 68 %)
  assert.equal(await page.evaluate(([x, y]) => window.playground.viewAt(x, y), [box.width / 2, box.height * 0.3]), '3d');
  await page.waitForTimeout(200);
  const before = await page.locator('#view').screenshot();
  const chase = await page.evaluate(() => window.playground.camera());
  assert.equal(chase.mode, 'chase');
  // Drag right by 100 px: the orbit starts where the chase camera was and turns 0.8 rad.
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 50, cy, { steps: 3 });
  await page.mouse.move(cx + 100, cy, { steps: 3 });
  await page.mouse.up();
  const orbit = await page.evaluate(() => window.playground.camera());
  assert.equal(orbit.mode, 'orbit');
  assert.equal(await page.inputValue('#camera'), 'orbit');
  const turned = (((orbit.yaw_rad - Math.PI) % (2 * Math.PI)) + 2 * Math.PI) % (2 * Math.PI);
  assert.ok(Math.abs(turned - (2 * Math.PI - 0.8)) < 0.02, `yaw ${orbit.yaw_rad} (chase looks from behind: π)`);
  await page.waitForTimeout(200);
  const after = await page.locator('#view').screenshot();
  assert.notDeepEqual(after, before, 'the view moved');
  // The wheel zooms: two notches out, 1.15² farther.
  await page.mouse.move(cx, cy);
  await page.mouse.wheel(0, 200);
  await page.waitForFunction((d) => Math.abs(window.playground.camera().distance_m / d - 1.3225) < 0.01, orbit.distance_m);
  // Right-drag pans.
  await page.mouse.down({ button: 'right' });
  await page.mouse.move(cx + 60, cy + 20, { steps: 3 });
  await page.mouse.up({ button: 'right' });
  const panned = await page.evaluate(() => window.playground.camera());
  assert.ok(Math.hypot(...panned.pan_m) > 0.1, JSON.stringify(panned));
  // Two fingers apart: a pinch zooms in.
  const d0 = panned.distance_m;
  await page.evaluate(([x, y]) => {
    const c = document.getElementById('view');
    const ev = (type, id, px) => c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', clientX: px, clientY: y, bubbles: true, isPrimary: id === 11, buttons: type === 'pointerup' ? 0 : 1 }));
    ev('pointerdown', 11, x - 40); ev('pointerdown', 12, x + 40);
    for (let k = 1; k <= 4; k++) { ev('pointermove', 11, x - 40 - 10 * k); ev('pointermove', 12, x + 40 + 10 * k); }
    ev('pointerup', 11, x - 80); ev('pointerup', 12, x + 80);
  }, [cx, cy]);
  const pinched = await page.evaluate(() => window.playground.camera());
  assert.ok(Math.abs(pinched.distance_m / d0 - 0.5) < 0.02, `pinch from 80 to 160 px halves the distance: ${d0} -> ${pinched.distance_m}`);
  // One finger orbits: 50 px to the left turns the view back by 0.4 rad.
  await page.evaluate(([x, y]) => {
    const c = document.getElementById('view');
    const ev = (type, px) => c.dispatchEvent(new PointerEvent(type, { pointerId: 21, pointerType: 'touch', clientX: px, clientY: y, bubbles: true, isPrimary: true, buttons: type === 'pointerup' ? 0 : 1 }));
    ev('pointerdown', x); ev('pointermove', x - 25); ev('pointermove', x - 50); ev('pointerup', x - 50);
  }, [cx, cy]);
  const touched = await page.evaluate(() => window.playground.camera());
  const back = (((touched.yaw_rad - pinched.yaw_rad) % (2 * Math.PI)) + 2 * Math.PI) % (2 * Math.PI);
  assert.ok(Math.abs(back - 0.4) < 0.01, `one finger turned the view by ${back} rad`);
  // A preset is one pick away, and the camera key cycles through all four.
  await page.selectOption('#camera', 'chase');
  assert.equal((await page.evaluate(() => window.playground.camera())).mode, 'chase');
  await page.screenshot({ path: `${SHOTS}/orbit.png` });
  assert.deepEqual(errors, []);
  await page.close();
});

test('editing: the item moves as it is dragged, with snap; a refusal is said beside it; added items are selected; the view holds; small obstacles are easy to hit; undo and redo', async () => {
  const { page, errors } = await fresh();
  const terrain = JSON.parse(await page.evaluate(() => window.playground.terrainJson()));
  // straight, with a 0.6 m block at x 30 and a 10 cm post at x 50
  await loadBuiltin(page, 'straight');
  const t = JSON.parse(await page.evaluate(() => window.playground.terrainJson()));
  t.obstacles = [
    { polygon_m: [[30, 0.1], [30.6, 0.1], [30.6, 0.5], [30, 0.5]], height_m: 0.5, occludes: false },
    { polygon_m: [[50, 0.2], [50.1, 0.2], [50.1, 0.3], [50, 0.3]], height_m: 0.5, occludes: false },
  ];
  assert.ok(terrain.pieces.length > 0);
  assert.equal((await page.evaluate((j) => window.playground.loadTerrain(j), JSON.stringify(t))).ok, true);
  await page.evaluate(() => window.playground.setController('pid'));

  // Drag the block 2 m along x: mid-drag it is drawn moved, the terrain driven is not yet.
  const a = await clientOf(page, 30.3, 0.3);
  const b = await clientOf(page, 32.33, 0.3);
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  await page.mouse.move((a.x + b.x) / 2, a.y, { steps: 4 });
  await page.mouse.move(b.x, b.y, { steps: 4 });
  const mid = await page.evaluate(() => ({ shown: window.playground.shownTerrain().obstacles[0].polygon_m[0][0], driven: window.playground.describe().obstacles[0] }));
  assert.ok(Math.abs(mid.shown - 32.0) < 1e-6, `snapped to 0.1 m: shown at ${mid.shown}`);
  assert.match(await page.textContent('#drag-tip'), /move obstacle #0 by Δx 2\.00 m/);
  await page.mouse.up();
  const moved = JSON.parse(await page.evaluate(() => window.playground.terrainJson())).obstacles[0].polygon_m[0][0];
  assert.ok(Math.abs(moved - 32.0) < 1e-6, `dropped at ${moved}`);
  assert.equal(await page.isDisabled('#undo'), false);

  // Onto the start pose: refused, and the tip beside the item says which rule.
  const s0 = await clientOf(page, 32.3, 0.3);
  const s1 = await clientOf(page, 0.3, 0.0);
  await page.mouse.move(s0.x, s0.y);
  await page.mouse.down();
  await page.mouse.move(s1.x, s1.y, { steps: 8 });
  assert.equal(await page.getAttribute('#drag-tip', 'class'), 'refused');
  assert.match(await page.textContent('#drag-tip'), /obstacle #0 cannot go there: .*start/i);
  const tip = await page.locator('#drag-tip').boundingBox();
  assert.ok(Math.hypot(tip.x - s1.x, tip.y - s1.y) < 80, 'the message is next to the item');
  await page.mouse.up();
  assert.match(await page.textContent('#edit-error'), /start/i);

  // A 10 cm post, clicked 5 px beside it, is picked (not the road under the click).
  const post = await clientOf(page, 50.05, 0.25);
  await page.mouse.click(post.x, post.y - 5);
  assert.deepEqual(await page.evaluate(() => window.playground.selection()), { kind: 'obstacle', index: 1 });

  // Adding a road past the end: it is selected, and the top view does not move.
  const probe = await page.evaluate(() => { const c = document.getElementById('view'); return window.playground.topViewPoint(c.width * 0.3, c.height * 0.85); });
  const pieces = await page.evaluate(() => window.playground.describe().pieces.length);
  await page.click('#add-road');
  assert.deepEqual(await page.evaluate(() => window.playground.selection()), { kind: 'piece', index: pieces });
  assert.match(await page.textContent('#sel-title'), new RegExp(`#${pieces}$`));
  const again = await page.evaluate(() => { const c = document.getElementById('view'); return window.playground.topViewPoint(c.width * 0.3, c.height * 0.85); });
  assert.deepEqual(again, probe, 'the view did not jump');

  // Undo (Ctrl+Z) takes the road away, then the move; redo (Ctrl+Shift+Z) brings the move back.
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('Control+z');
  assert.equal(await page.evaluate(() => window.playground.describe().pieces.length), pieces);
  await page.click('#undo');
  assert.equal(JSON.parse(await page.evaluate(() => window.playground.terrainJson())).obstacles[0].polygon_m[0][0], 30);
  await page.keyboard.press('Control+Shift+z');
  assert.ok(Math.abs(JSON.parse(await page.evaluate(() => window.playground.terrainJson())).obstacles[0].polygon_m[0][0] - 32) < 1e-6);
  await page.click('#redo');
  assert.equal(await page.evaluate(() => window.playground.describe().pieces.length), pieces + 1);
  assert.equal(await page.isDisabled('#redo'), true);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a legend, a time cursor across seven plots (speed, reward and the force too), the grid beside the view, and a 600 px layout', async () => {
  const { page, errors } = await fresh();
  for (const what of ['trail', 'plan', 'finish']) assert.match(await page.textContent('#legend'), new RegExp(what));
  assert.ok(await page.isVisible('#legend'));
  await page.selectOption('#scenario', 'force');
  await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(1); p.step(50); });
  const at = await page.evaluate(() => window.playground.plotCursor(1.0));
  assert.equal(at.t_s.toFixed(2), '1.00');
  assert.deepEqual(Object.keys(at.values), ['steer_rad', 'roll_rad', 'yaw_rad', 'torque_nm', 'speed_mps', 'reward', 'lateral_force_n']);
  assert.ok(Math.abs(at.values.speed_mps - 25 / 3.6) < 0.2, JSON.stringify(at));
  assert.ok(at.values.lateral_force_n !== 0, JSON.stringify(at));
  // Hovering the plots moves the cursor.
  const plots = await page.locator('#plots').boundingBox();
  const rects = await page.evaluate(() => window.playground.plotLayout());
  const r0 = rects[0];
  await page.mouse.move(plots.x + (r0.x0 + r0.x1) / 2, plots.y + (r0.y0 + r0.y1) / 2);
  const hovered = await page.evaluate(() => window.playground.plotCursor());
  const tMax = (await page.evaluate(() => window.playground.state())).time_limit_s;
  // The middle of a plot is half the time limit; the trace so far ends at 2 s (50 steps).
  assert.ok(hovered && Math.abs(hovered.t_s - Math.min(tMax / 2, 2.0)) < 0.05, JSON.stringify(hovered));
  await page.mouse.move(plots.x - 20, plots.y - 20);

  // The grid beside the view shows what the robot sees, cell for cell.
  assert.equal((await page.evaluate(() => window.playground.gridInset())).hidden, true);
  await page.check('#grid-beside');
  await page.waitForTimeout(200);
  const inset = await page.evaluate(() => window.playground.gridInset());
  const classes = await page.evaluate(() => window.playground.gridClasses());
  const want = [0, 1, 2].map((k) => classes.filter((c) => c === k).length);
  assert.deepEqual(inset, { hidden: false, counts: want });
  await page.close();

  // 600 px wide: the plots wrap so none is narrower than its labels, nothing scrolls sideways.
  const narrow = await openPage(ctx.browser, ctx.url, { width: 600, height: 900 });
  const layout = await narrow.page.evaluate(() => window.playground.plotLayout());
  assert.equal(layout.length, 7);
  for (const r of layout) assert.ok(r.x1 - r.x0 >= 140, `plot ${r.key} is ${r.x1 - r.x0} px wide`);
  for (let i = 0; i < layout.length; i++) {
    for (let j = i + 1; j < layout.length; j++) {
      const [p, q] = [layout[i], layout[j]];
      const apart = p.x1 + 40 <= q.x0 || q.x1 + 40 <= p.x0 || p.y1 + 18 <= q.y0 || q.y1 + 18 <= p.y0;
      assert.ok(apart, `plots ${p.key} and ${q.key} overlap (labels included)`);
    }
  }
  assert.ok(await narrow.page.evaluate(() => document.documentElement.scrollWidth <= 600), 'no sideways scroll');
  await narrow.page.screenshot({ path: `${SHOTS}/narrow-600.png`, fullPage: true });
  assert.deepEqual(errors, []);
  assert.deepEqual(narrow.errors, []);
  await narrow.page.close();
});

/** The CLI: `STTW_BIN` when set (a release build), else `cargo run` (the
 * debug build `npm test` makes for `sttw validate` anyway). */

test('the terrain evaluation runs in a worker and gives the numbers of `sttw eval` and `sttw run`; a ghost drives beside', async () => {
  assert.ok(existsSync('models/td3_actor.onnx'), 'models/td3_actor.onnx is missing');
  const { page, errors } = await fresh();
  await loadBuiltin(page, 'test4');
  const RUNS = 3, SEED = 7, SCENARIOS = ['none', 'actuator', 'force', 'perception'];
  const framesBefore = await page.evaluate(() => window.playground.frameStats(true).frames);
  assert.ok(framesBefore >= 0);
  const ev = await page.evaluate(([runs, seed, scenarios]) => window.playground.evaluate({ runs, seed, scenarios, controllers: ['td3', 'apf', 'ryou', 'rrt'] }), [RUNS, SEED, SCENARIOS]);
  assert.ok(!ev.error, JSON.stringify(ev));
  // The page kept drawing while the worker ran.
  assert.ok((await page.evaluate(() => window.playground.frameStats().frames)) > 5, 'frames were drawn during the evaluation');
  assert.equal(await page.locator('#eval-table td').count(), 4 * 4);
  const file = 'runs/screenshots/eval-test4.json';
  writeFileSync(file, await page.evaluate(() => window.playground.terrainJson()));
  const near = (a, b) => Math.abs(a - b) < 1e-6;
  for (const scenario of SCENARIOS) {
    const cli = JSON.parse(sttw(['eval', '--policy', 'models/td3_actor.onnx', '--terrain', file, '--scenario', scenario, '--runs', String(RUNS), '--seed', String(SEED), '--json'])).runs;
    const result = ev.results.find((r) => r.controller === 'td3' && r.scenario === scenario);
    const page_ = result.runs;
    // Without noise the actor drives one run whatever the seed: the page runs it once.
    assert.equal(result.deterministic, scenario === 'none');
    if (result.deterministic) for (const r of cli) assert.deepEqual([r.termination, r.distance_m], [cli[0].termination, cli[0].distance_m]);
    const want = result.deterministic ? cli.slice(0, 1) : cli;
    assert.deepEqual(page_.map((r) => [r.seed, r.termination, r.completed]), want.map((r) => [r.seed, r.termination, r.completed]), `td3 ${scenario}`);
    page_.forEach((r, i) => assert.ok(near(r.distance_m, cli[i].distance_m), `td3 ${scenario} seed ${r.seed}: page ${r.distance_m} m, sttw eval ${cli[i].distance_m} m`));
    const cell = await page.textContent(`#eval-table td[data-controller="td3"][data-scenario="${scenario}"]`);
    const passed = want.filter((r) => r.completed).length;
    assert.equal(cell, result.deterministic ? `${passed}/1 1 run (deterministic)` : `${passed}/${RUNS}`);
  }
  // The planners as `sttw run` drives them, at the page's K_rid; RRT* seeded
  // with each run's seed, as `sttw run --seed S` seeds it.
  for (const controller of ['apf', 'ryou', 'rrt']) {
    const k = await page.evaluate((c) => { window.playground.setController(c); return window.playground.state().k_rid_deg_per_m; }, controller);
    for (const scenario of ['none', 'force']) {
      const page_ = ev.results.find((r) => r.controller === controller && r.scenario === scenario).runs;
      for (const r of page_) {
        const cli = JSON.parse(sttw(['run', '--terrain', file, '--controller', controller, '--k-rid', String(k), '--scenario', scenario, '--seed', String(r.seed), '--json']));
        assert.equal(r.termination, cli.termination, `${controller} ${scenario} seed ${r.seed}`);
        assert.ok(near(r.distance_m, cli.distance_m), `${controller} ${scenario} seed ${r.seed}: page ${r.distance_m}, sttw run ${cli.distance_m}`);
      }
    }
  }
  // The page's own RRT* run with a seed typed in the seed box plans from that seed too.
  const rrt8 = JSON.parse(sttw(['run', '--terrain', file, '--controller', 'rrt', '--k-rid', String(await page.evaluate(() => window.playground.state().k_rid_deg_per_m)), '--seed', '8', '--json']));
  await page.fill('#seed', '8');
  await page.dispatchEvent('#seed', 'change');
  const own = await page.evaluate(() => { const p = window.playground; p.run(); return p.state(); });
  assert.equal(own.seed, 8);
  assert.equal(own.termination, rrt8.termination);
  assert.ok(near(own.distance_m, rrt8.distance_m), `the page's RRT* run, seed 8: ${own.distance_m} m, sttw run ${rrt8.distance_m} m`);
  await page.fill('#seed', '0');
  await page.dispatchEvent('#seed', 'change');
  await page.screenshot({ path: `${SHOTS}/evaluation.png` });

  // A ghost: the PID beside the TD3 actor on training; each drives as it would alone.
  await loadBuiltin(page, 'training');
  const alone = await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.run(); return p.state(); });
  const both = await page.evaluate(() => { const p = window.playground; p.setController('td3'); p.setGhost('pid'); p.reset(0); p.run(); return p.state(); });
  assert.equal(both.termination, 'finished', JSON.stringify(both));
  assert.equal(both.ghost.controller, 'pid');
  assert.equal(both.ghost.termination, alone.termination);
  assert.equal(both.ghost.distance_m, alone.distance_m);
  assert.match(await page.textContent('#r-ghost'), /^pid: .* fell_off$/);
  assert.equal((await page.evaluate(() => window.playground.setGhost('none'))).ok, true);
  assert.equal((await page.evaluate(() => window.playground.state())).ghost, null);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an actor exported by the Python package loads through the Actor file control and drives', async () => {
  // tests/fixtures/sb3_actor.onnx: SB3 TD3 with PaperTD3Policy, 300 steps,
  // written by sttw.sb3.export_actor_onnx (tests/fixtures/README.md).
  const fixture = 'tests/fixtures/sb3_actor.onnx';
  const { page, errors } = await fresh();
  // As a user: the button opens the file chooser, the file is picked.
  const [chooser] = await Promise.all([page.waitForEvent('filechooser'), page.click('#actor-file-open')]);
  await chooser.setFiles(fixture);
  await page.waitForFunction(() => /sb3_actor\.onnx/.test(document.getElementById('controller-note').textContent), null, { timeout: 20000 });
  assert.equal(await page.textContent('#controller-error'), '');
  assert.equal(await page.inputValue('#controller'), 'td3');
  // The actor row shows and names the file.
  assert.ok(await page.isVisible('#actor-row'), 'the actor row shows');
  assert.equal(await page.inputValue('#actor'), '');
  assert.equal(await page.textContent('#actor option[value=""]'), 'file: sb3_actor.onnx');
  // It drives in real time (Reset, then Play if paused, as a user would): the clock advances and the bike moves.
  // (Its run lasts 1.24 s: without the reset, the checks above could take the clock past 0.84 s on a busy machine.)
  await page.click('#reset');
  if (/Play/.test(await page.textContent('#play'))) await page.click('#play');
  const t0 = await page.evaluate(() => window.playground.state().t_s);
  await page.waitForFunction((t) => window.playground.state().t_s > t + 0.4, t0, { timeout: 20000 });
  const s = await page.evaluate(() => window.playground.state());
  assert.equal(s.controller, 'td3');
  assert.ok(s.distance_m > 2, JSON.stringify(s));
  assert.equal(await page.textContent('#controller-error'), '');
  // And as `sttw run` drives it (natively: fell_off at 8.5 m after 1.24 s).
  const cli = JSON.parse(sttw(['run', '--controller', 'td3', '--policy', fixture, '--seed', '0', '--json']));
  const end = await page.evaluate(() => { const p = window.playground; p.reset(0); p.run(); return p.state(); });
  assert.equal(end.termination, cli.termination);
  assert.ok(Math.abs(end.distance_m - cli.distance_m) < 1e-6, `page ${end.distance_m} m, sttw run ${cli.distance_m} m`);
  assert.deepEqual(errors, []);
  await page.close();
});
