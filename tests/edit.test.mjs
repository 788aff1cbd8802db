// Browser tests of issue 39's editing and links (node --test,
// playwright-core, Debian's Chromium): keys after a menu or field, edit
// errors beside the top view in plain words, the terrain menu and undo,
// fields and checkboxes for every item, a folding legend, links that carry
// everything, and the smaller notes. Each drives the page's controls as a
// person would; web/pkg must hold the wasm build (scripts/test.sh).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { openPage, useBrowser, loadBuiltin, sttw, dropFile } from './lib.mjs';

const ctx = useBrowser();

const fresh = (opts) => openPage(ctx.browser, ctx.url, opts);

test('keyboard shortcuts work after a menu, a button or a checkbox was used; a text field still types', async () => {
  const { page, errors } = await fresh();
  await page.evaluate(() => window.playground.play(false));
  // A menu used (focus stays on it): `n` goes to the next seed, not to the menu's "n…" entry.
  await page.focus('#speed');
  await page.selectOption('#speed', '2');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'speed', 'the menu keeps the focus');
  await page.keyboard.press('n');
  assert.equal(await page.inputValue('#seed'), '1', 'n after the Speed menu: next seed');
  assert.equal(await page.inputValue('#speed'), '2', 'the menu did not change with the key');
  // Space on the controller menu plays, rather than opening the menu.
  await page.focus('#controller');
  await page.keyboard.press(' ');
  assert.equal(await page.evaluate(() => window.playground.state() && document.getElementById('play').textContent), '❚❚ Pause');
  await page.keyboard.press(' ');
  assert.equal(await page.textContent('#play'), '▶ Play');
  // A checkbox clicked: `c` changes the camera, space does not tick the box again.
  await page.click('#grid-beside');
  assert.equal(await page.isChecked('#grid-beside'), true);
  const cam = await page.inputValue('#camera');
  await page.keyboard.press('c');
  assert.notEqual(await page.inputValue('#camera'), cam, 'c after the checkbox: next camera');
  await page.keyboard.press(' ');
  assert.equal(await page.isChecked('#grid-beside'), true, 'space played, it did not untick the box');
  assert.equal(await page.textContent('#play'), '❚❚ Pause');
  // A button clicked: `.` steps (paused) rather than nothing.
  await page.click('#play');
  await page.click('#reset');
  const t0 = await page.evaluate(() => window.playground.state().t_s);
  await page.keyboard.press('.');
  assert.ok((await page.evaluate(() => window.playground.state().t_s)) > t0, '. after the Reset button: one step');
  // A text field types: keys go into it, not to the shortcuts; Escape hands them back.
  await page.click('#terrain-text');
  const layout = await page.inputValue('#layout');
  await page.keyboard.type('l c r');
  assert.equal(await page.inputValue('#terrain-text'), 'l c r');
  assert.equal(await page.inputValue('#layout'), layout, 'typing l in the text box is no shortcut');
  await page.keyboard.press('Escape');
  await page.keyboard.press('l');
  assert.notEqual(await page.inputValue('#layout'), layout, 'after Escape, l is the layout key again');
  // The seed field types digits; Enter commits it and gives the keys back.
  await page.click('#seed');
  await page.keyboard.press('Control+a');
  await page.keyboard.type('7');
  await page.keyboard.press('Enter');
  assert.equal(await page.inputValue('#seed'), '7');
  await page.keyboard.press('n');
  assert.equal(await page.inputValue('#seed'), '8', 'after Enter, n is the next-seed key');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a refused edit is said beside the top view in plain words, and the field keeps what was typed, marked', async () => {
  const { page, errors } = await fresh({ width: 1280, height: 800 });
  await loadBuiltin(page, 'straight');
  await page.evaluate(() => window.playground.play(false));
  // The terrain's own fields (nothing selected): a finish line past the road's end (103 m).
  await page.evaluate(() => window.playground.select(null));
  const finish = page.locator('#fields input[data-field="finish_x_m"]');
  await finish.fill('500');
  await finish.press('Enter');
  const notice = page.locator('#view-notice');
  await notice.waitFor({ state: 'visible' });
  const text = await page.textContent('#view-notice-text');
  assert.match(text, /finish line x/, text);
  assert.doesNotMatch(text, /`|[a-z]_m\b|0\.1 m grid|obstacles removed/, `no internal names: ${text}`);
  // Beside the top view: on the view, in the first screen (not below the fold).
  const box = await notice.boundingBox();
  const view = await page.locator('#canvas-wrap').boundingBox();
  assert.ok(box.y >= view.y && box.y + box.height <= view.y + view.height, JSON.stringify({ box, view }));
  assert.ok(box.y + box.height <= 800, 'in the first screen');
  // The field shows the error: it keeps what was typed, marked, with the
  // reason under it and what the runway still has.
  assert.equal(await finish.inputValue(), '500');
  assert.equal(await finish.getAttribute('aria-invalid'), 'true');
  assert.match(await page.textContent('#fields .field-error'), /keeps 100\b/);
  assert.equal(await page.evaluate(() => window.playground.describe().terrain.finish_x_m), 100);
  // A good value clears both.
  await finish.fill('90');
  await finish.press('Enter');
  await notice.waitFor({ state: 'hidden' });
  assert.equal(await page.evaluate(() => window.playground.describe().terrain.finish_x_m), 90);
  assert.equal(await page.locator('#fields .field-error').count(), 0);
  // A width of a piece out of range, in words too.
  await page.evaluate(() => window.playground.select('piece', 0));
  const width = page.locator('#fields input[data-field="width_m"]');
  await width.fill('-1');
  await width.press('Enter');
  await notice.waitFor({ state: 'visible' });
  const w = await page.textContent('#view-notice-text');
  assert.match(w, /width/, w);
  assert.doesNotMatch(w, /`|[a-z]_m\b/, w);
  assert.equal(await width.inputValue(), '-1');
  assert.deepEqual(errors, []);
  await page.close();
});

/** Whether two terrain JSON texts hold the same terrain (numbers within
 * 1e-12: the core's JSON reprints some floats in their last digit). */
function sameTerrain(a, b) {
  const eq = (x, y) => (typeof x === 'number' && typeof y === 'number' ? Math.abs(x - y) <= 1e-12 * Math.max(1, Math.abs(x))
    : x && y && typeof x === 'object' ? Object.keys(x).length === Object.keys(y).length && Object.keys(x).every((k) => eq(x[k], y[k]))
      : x === y);
  return eq(JSON.parse(a), JSON.parse(b));
}

test('switching the terrain menu keeps the edits: Undo brings them back, and so does “custom / edited”', async () => {
  const { page, errors } = await fresh();
  await page.evaluate(() => window.playground.play(false));
  assert.equal(await page.isDisabled('#terrain option[value="custom"]'), true, 'nothing to go back to yet');
  await page.click('#add-obstacle');
  const edited = await page.evaluate(() => window.playground.terrainJson());
  assert.equal(await page.inputValue('#terrain'), 'custom');
  await page.focus('#terrain');
  await page.selectOption('#terrain', 'test3');
  await page.waitForFunction(() => window.playground.state().terrain === 'test3');
  // The page says the edits are kept, and how to get them back.
  await page.locator('#view-notice').waitFor({ state: 'visible' });
  assert.match(await page.textContent('#view-notice-text'), /kept.*Undo.*custom \/ edited/);
  assert.equal(await page.isVisible('#view-notice-undo'), true);
  // Undo survives the switch: Ctrl+Z (the menu still has the focus) is the edited runway again.
  await page.keyboard.press('Control+z');
  assert.ok(sameTerrain(await page.evaluate(() => window.playground.terrainJson()), edited));
  assert.equal(await page.inputValue('#terrain'), 'custom');
  // Undo once more: the edit itself goes, the built-in is back under its name; redo brings the edit.
  await page.click('#undo');
  assert.equal(await page.evaluate(() => window.playground.state().terrain), 'training');
  assert.equal(await page.inputValue('#terrain'), 'training');
  await page.click('#redo');
  assert.ok(sameTerrain(await page.evaluate(() => window.playground.terrainJson()), edited));
  // Another built-in: the Undo beside the view goes back to the edited runway.
  await loadBuiltin(page, 'straight');
  await page.click('#view-notice-undo');
  assert.ok(sameTerrain(await page.evaluate(() => window.playground.terrainJson()), edited));
  assert.equal(await page.inputValue('#terrain'), 'custom');
  // And once more, with “custom / edited” in the menu.
  await loadBuiltin(page, 'straight');
  await page.selectOption('#terrain', 'custom');
  await page.waitForFunction(() => window.playground.describe().name === 'training-edited');
  assert.ok(sameTerrain(await page.evaluate(() => window.playground.terrainJson()), edited));
  assert.match(await page.textContent('#terrain option[value="custom"]'), /training-edited/);
  assert.deepEqual(errors, []);
  await page.close();
});

/** The legend entries shown now (their `data-show` keys). */
const legendShown = (page) => page.evaluate(() => [...document.querySelectorAll('#legend [data-show]')].filter((e) => e.offsetParent !== null).map((e) => e.dataset.show));

test('every item has x, y, width and height fields, yes/no is a checkbox, and the legend lists only what is drawn and folds', async () => {
  const { page, errors } = await fresh({ width: 1280, height: 800 });
  await loadBuiltin(page, 'straight');
  await page.evaluate(() => { window.playground.play(false); window.playground.reset(0); });
  await page.click('#add-occluder');
  const k = await page.evaluate(() => window.playground.describe().obstacles.length - 1);
  assert.deepEqual(await page.evaluate(() => window.playground.selection()), { kind: 'obstacle', index: k });
  for (const f of ['x_m', 'y_m', 'length_m', 'width_m', 'height_m']) {
    assert.equal(await page.locator(`#fields input[data-field="${f}"][type="number"]`).count(), 1, `obstacle field ${f}`);
  }
  // x and y place it; blocks sight is a checkbox.
  const x = page.locator('#fields input[data-field="x_m"]');
  await x.fill('30');
  await x.press('Enter');
  const y = page.locator('#fields input[data-field="y_m"]');
  await y.fill('0.3');
  await y.press('Enter');
  const o = await page.evaluate((i) => window.playground.describe().obstacles[i].fields, k);
  assert.deepEqual([o.x_m, o.y_m], [30, 0.3]);
  const sight = page.locator('#fields input[data-field="occludes"]');
  assert.equal(await sight.getAttribute('type'), 'checkbox');
  assert.equal(await sight.isChecked(), true);
  assert.doesNotMatch(await page.textContent('#fields'), /1\/0/);
  await sight.uncheck();
  await page.waitForFunction((i) => window.playground.describe().obstacles[i].fields.occludes === false, k);
  // A road's fields: x, y, width, length and height.
  await page.evaluate(() => window.playground.select('piece', 0));
  for (const f of ['x_m', 'y_m', 'width_m', 'length_m', 'z_m']) {
    assert.equal(await page.locator(`#fields input[data-field="${f}"]`).count(), 1, `road field ${f}`);
  }
  // The legend: only what is drawn.
  await page.selectOption('#controller', 'pid');
  await page.waitForFunction(() => document.querySelector('#legend [data-show="ghost"]').hidden);
  assert.deepEqual((await legendShown(page)).sort(), ['finish', 'trail']);
  await page.selectOption('#ghost', 'pid');
  await page.selectOption('#scenario', 'force');
  await page.selectOption('#controller', 'ryou');
  await page.waitForFunction(() => !document.querySelector('#legend [data-show="plan"]').hidden);
  assert.deepEqual((await legendShown(page)).sort(), ['finish', 'force', 'ghost', 'plan', 'trail']);
  // It folds to one button, and opens again.
  await page.click('#legend-toggle');
  assert.deepEqual(await legendShown(page), []);
  await page.click('#legend-toggle');
  assert.equal((await legendShown(page)).length, 5);
  assert.deepEqual(errors, []);
  await page.close();
  // At 390 px it starts folded and covers little of the view.
  const phone = await fresh({ width: 390, height: 844 });
  const legend = await phone.page.locator('#legend').boundingBox();
  const view = await phone.page.locator('#canvas-wrap').boundingBox();
  assert.deepEqual(await legendShown(phone.page), []);
  assert.ok(legend.width * legend.height < 0.05 * view.width * view.height, `legend ${JSON.stringify(legend)} over view ${JSON.stringify(view)}`);
  assert.deepEqual(phone.errors, []);
  await phone.page.close();
});

/** Waits until the page drives `controller` under `scenario` with seed box `seed`. */
async function settled(page, { controller, scenario, seed }) {
  await page.waitForFunction(({ controller, scenario, seed }) => {
    const s = window.playground.state();
    return s.controller === controller && s.scenario === scenario && document.getElementById('seed').value === seed;
  }, { controller, scenario, seed }, { timeout: 20000 });
}

test('a link carries terrain, controller, actor, scenario, seed, speed and camera, in a fresh page and an open tab, and drives as `sttw run`', async () => {
  const record = 'td3-training/record/ft-k2-3300.onnx';
  const { page, errors } = await fresh();
  await loadBuiltin(page, 'test3');
  await page.evaluate(() => window.playground.play(false));
  // Test 3 (the page opens on training), a record actor, scenario II,
  // seed 3, 2×, the orbit camera.
  await page.selectOption('#actor', record);
  await page.waitForFunction(() => /ft-k2-3300/.test(document.querySelector('#controller-note').textContent));
  await page.selectOption('#scenario', 'force');
  await page.fill('#seed', '3');
  await page.press('#seed', 'Enter');
  await page.selectOption('#speed', '2');
  await page.selectOption('#camera', 'orbit');
  const camera = await page.evaluate(() => window.playground.camera());
  const url = await page.evaluate(() => window.playground.shareUrl());
  await page.waitForFunction((u) => location.href === u, url);
  const terrainJson = await page.evaluate(() => window.playground.terrainJson());
  await page.close();

  const dir = mkdtempSync(join(tmpdir(), 'sttw-link-'));
  const file = join(dir, 'linked.json');
  writeFileSync(file, terrainJson);
  const cli = JSON.parse(sttw(['run', '--terrain', file, '--controller', 'td3', '--policy', `models/${record}`, '--scenario', 'force', '--seed', '3', '--json']));
  const want = { controller: 'td3', scenario: 'force', seed: '3' };
  const check = async (p, where) => {
    await settled(p, want);
    assert.ok(sameTerrain(await p.evaluate(() => window.playground.terrainJson()), terrainJson), `${where}: the terrain`);
    assert.equal(await p.inputValue('#actor'), record, `${where}: the actor`);
    assert.equal(await p.inputValue('#speed'), '2', `${where}: the speed`);
    const c = await p.evaluate(() => window.playground.camera());
    assert.equal(c.mode, 'orbit', where);
    for (const k of ['yaw_rad', 'pitch_rad', 'distance_m', 'orbit_fov_deg']) assert.ok(Math.abs(c[k] - camera[k]) < 1e-3, `${where}: camera ${k} ${c[k]} vs ${camera[k]}`);
    assert.equal(c.pivot, 'bike', `${where}: the orbit turns about the bike`);
    for (let k = 0; k < 3; k++) assert.ok(Math.abs(c.pan_m[k] - camera.pan_m[k]) < 1e-3, `${where}: the pivot's offset ${c.pan_m} vs ${camera.pan_m}`);
    const end = await p.evaluate(() => { window.playground.run(); return window.playground.state(); });
    assert.equal(end.termination, cli.termination, `${where}: page ${JSON.stringify(end)}, sttw run ${JSON.stringify(cli)}`);
    assert.ok(Math.abs(end.distance_m - cli.distance_m) < 1e-6, `${where}: page ${end.distance_m} m, sttw run ${cli.distance_m} m`);
  };
  // A fresh page opened on the link.
  const p2 = await openPage(ctx.browser, url);
  await check(p2.page, 'fresh page');
  assert.deepEqual(p2.errors, []);
  await p2.page.close();
  // The link pasted into a tab already open on the page (a hashchange, no reload).
  const p3 = await fresh();
  await p3.page.evaluate(() => { window.tabMark = 'same document'; });
  await p3.page.evaluate((u) => { location.href = u; }, url);
  await check(p3.page, 'open tab');
  assert.equal(await p3.page.evaluate(() => window.tabMark), 'same document', 'no reload');
  // A dropped actor travels by name, with a note that it must be dropped again.
  const fixture = readFileSync('crate/wasm/tests/fixtures/actor_fixture.onnx');
  await dropFile(p3.page, 'actor_fixture.onnx', fixture);
  await p3.page.waitForFunction(() => /actor_fixture\.onnx/.test(document.querySelector('#controller-note').textContent));
  const fileUrl = await p3.page.evaluate(() => window.playground.shareUrl());
  assert.match(decodeURIComponent(fileUrl), /actor=file:actor_fixture\.onnx/);
  assert.deepEqual(p3.errors, []);
  await p3.page.close();
  const p4 = await openPage(ctx.browser, fileUrl);
  await p4.page.waitForFunction(() => /actor_fixture\.onnx/.test(document.getElementById('controller-error').textContent));
  assert.match(await p4.page.textContent('#controller-error'), /drop actor_fixture\.onnx on the page again/);
  assert.notEqual(await p4.page.evaluate(() => window.playground.state().controller), 'td3', 'not the committed model in its place');
  await dropFile(p4.page, 'actor_fixture.onnx', fixture);
  await p4.page.waitForFunction(() => window.playground.state().controller === 'td3');
  assert.deepEqual(p4.errors, []);
  await p4.page.close();
  // "Frame all" turns the orbit about a map point: the link carries the point.
  const p5 = await fresh();
  await p5.page.locator('body').click({ position: { x: 5, y: 5 } });
  await p5.page.keyboard.press('f');
  const framed = await p5.page.evaluate(() => window.playground.camera());
  assert.equal(framed.pivot, 'point');
  const pointUrl = await p5.page.evaluate(() => window.playground.shareUrl());
  assert.match(pointUrl, /camera=orbit-point:/);
  await p5.page.close();
  const p6 = await openPage(ctx.browser, pointUrl);
  await p6.page.waitForFunction(() => window.playground.camera().pivot === 'point');
  const c6 = await p6.page.evaluate(() => window.playground.camera());
  for (let k = 0; k < 3; k++) assert.ok(Math.abs(c6.pivot_m[k] - framed.pivot_m[k]) < 1e-3, `the linked pivot ${c6.pivot_m} vs ${framed.pivot_m}`);
  assert.ok(Math.abs(c6.distance_m - framed.distance_m) < 1e-3, `distance ${c6.distance_m} vs ${framed.distance_m}`);
  assert.deepEqual(p6.errors, []);
  await p6.page.close();
  assert.deepEqual(errors, []);
});

test('a dropped .txt says what it is; a post leaving gaps narrower than the bike is warned of; the TD3 line goes while a planner drives', async () => {
  const { page, errors } = await fresh({ width: 1280, height: 800 });
  await dropFile(page, 'notes.txt', Buffer.from('my notes about the runway\n'));
  await page.waitForFunction(() => /notes\.txt/.test(document.getElementById('controller-error').textContent));
  const said = await page.textContent('#controller-error');
  assert.match(said, /notes\.txt is a text file/, said);
  assert.match(said, /\.onnx.*\.json/, 'and what is expected');
  assert.doesNotMatch(said, /protobuf/i, said);
  // A 0.4 m post centred on straight's 1 m road: 0.3 m either side.
  await loadBuiltin(page, 'straight');
  await page.evaluate(() => { window.playground.play(false); window.playground.reset(0); });
  assert.equal(await page.textContent('#step-warnings'), '');
  await page.click('#add-obstacle');
  for (const [f, v] of [['x_m', '40'], ['y_m', '0']]) {
    const input = page.locator(`#fields input[data-field="${f}"]`);
    await input.fill(v);
    await input.press('Enter');
  }
  const post = await page.evaluate(() => window.playground.describe().obstacles.at(-1).fields);
  assert.deepEqual([post.x_m, post.y_m, post.width_m, post.length_m], [40, 0, 0.4, 0.4]);
  await page.locator('#view-notice.warn').waitFor({ state: 'visible' });
  assert.match(await page.textContent('#view-notice-text'), /too narrow for the bike/);
  assert.match(await page.textContent('#step-warnings'), /too narrow for the bike: past x = 39\.\d m/i);
  // Moved to the road's edge (0.1 m wide, 0.85 m left free): no warning.
  await page.fill('#fields input[data-field="width_m"]', '0.1');
  await page.press('#fields input[data-field="width_m"]', 'Enter');
  await page.fill('#fields input[data-field="y_m"]', '0.45');
  await page.press('#fields input[data-field="y_m"]', 'Enter');
  await page.waitForFunction(() => document.getElementById('step-warnings').textContent === '');
  // The TD3 actor's line shows only while the actor drives.
  await page.selectOption('#controller', 'td3');
  assert.match(await page.textContent('#controller-note'), /TD3 actor: /);
  await page.selectOption('#controller', 'ryou');
  assert.doesNotMatch(await page.textContent('#controller-note'), /TD3 actor/);
  await page.selectOption('#controller', 'td3');
  assert.match(await page.textContent('#controller-note'), /TD3 actor: /);
  assert.deepEqual(errors, []);
  await page.close();
});
