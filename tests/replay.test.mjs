// Browser tests of issue 39's evaluation table and replays (node --test,
// playwright-core, Debian's Chromium): a deterministic cell ran once and
// says so, the table names the controllers as the paper does and has the
// PID, an evaluation can be cancelled, its failure marks go when the
// controller or the terrain changes; every run of the page can be scrubbed
// (dragging the plots' cursor moves the bike to that instant, the state
// the live run had there), and a cell's run replays to where the
// evaluation said it ended. Driven through the page's controls.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage, useBrowser, loadBuiltin } from './lib.mjs';

const ctx = useBrowser();

const state = (page) => page.evaluate(() => window.playground.state());
const replay = (page) => page.evaluate(() => window.playground.replay());
const failMarks = (page) => page.evaluate(() => window.playground.failMarks());

/** Fills the evaluation's boxes and clicks Evaluate; waits for the table. */
async function evaluate(page, runs, seed) {
  await page.fill('#eval-runs', String(runs));
  await page.fill('#eval-seed', String(seed));
  await page.click('#evaluate');
  await page.waitForFunction(() => !document.getElementById('evaluate').disabled, null, { timeout: 240000 });
  assert.ok(await page.isVisible('#eval-table'));
  return page.evaluate(() => window.playground.lastEvaluation());
}

/** Drags on the first plot from time `t0` to `t1` (s of its axis). */
async function dragPlot(page, t0, t1) {
  const box = await page.locator('#plots').boundingBox();
  const [r] = await page.evaluate(() => window.playground.plotLayout());
  const tMax = (await state(page)).time_limit_s;
  const x = (t) => box.x + r.x0 + (t / tMax) * (r.x1 - r.x0);
  const y = box.y + (r.y0 + r.y1) / 2;
  await page.mouse.move(x(t0), y);
  await page.mouse.down();
  await page.mouse.move((x(t0) + x(t1)) / 2, y);
  await page.mouse.move(x(t1), y);
  await page.mouse.up();
}

test('the evaluation table: a deterministic cell ran once, Ryou and RRT* by name, the PID in it, Cancel, and marks that go with the controller or terrain', async () => {
  const { page, errors } = await openPage(ctx.browser, ctx.url);
  await loadBuiltin(page, 'test4');
  const ev = await evaluate(page, 3, 7);
  const heads = await page.$$eval('#eval-table tr th:first-child', (ths) => ths.map((t) => t.textContent));
  assert.deepEqual(heads, ['', 'PID', 'TD3', 'APF', 'Ryou', 'RRT*']);
  const cell = (c, s) => page.textContent(`#eval-table td[data-controller="${c}"][data-scenario="${s}"]`);
  for (const c of ['pid', 'td3', 'apf', 'ryou']) assert.match(await cell(c, 'none'), /^[01]\/1 1 run \(deterministic\)$/, c);
  assert.match(await cell('rrt', 'none'), /^\d\/3$/, 'RRT* plans from the seed');
  for (const s of ['actuator', 'force']) assert.match(await cell('pid', s), /^\d\/3$/, `the PID under ${s}`);
  // Perception errors reach only a controller that reads the grid: the actor.
  assert.match(await cell('pid', 'perception'), /^[01]\/1 1 run \(deterministic\)$/);
  assert.match(await cell('td3', 'perception'), /^\d\/3$/);
  // Failure marks: one per failed run of the evaluation.
  const failed = ev.results.flatMap((r) => r.runs || []).filter((r) => !r.completed).length;
  assert.ok(failed > 0, 'test 4 makes some controller fail');
  assert.equal(await failMarks(page), failed);
  // Another controller: the marks go.
  await page.selectOption('#controller', 'pid');
  assert.equal(await failMarks(page), 0, 'another controller: the marks go');
  // The one run stands for every seed: the page's own runs with seeds 7 and 9 end where it did.
  const pidNone = ev.results.find((r) => r.controller === 'pid' && r.scenario === 'none');
  assert.equal(pidNone.runs.length, 1);
  for (const seed of ['7', '9']) {
    await page.fill('#seed', seed);
    await page.dispatchEvent('#seed', 'change');
    await page.click('#turbo');
    const s = await state(page);
    assert.deepEqual([s.termination, s.distance_m], [pidNone.runs[0].termination, pidNone.runs[0].distance_m], `seed ${seed}`);
  }
  // A cell opened marks its own failures; another terrain clears them.
  const failing = ev.results.find((r) => r.runs && r.runs.some((x) => !x.completed));
  await page.click(`#eval-table td[data-controller="${failing.controller}"][data-scenario="${failing.scenario}"]`);
  assert.equal(await failMarks(page), failing.runs.filter((x) => !x.completed).length);
  await loadBuiltin(page, 'training');
  assert.equal(await failMarks(page), 0, 'another terrain: the marks go');

  // Cancel: a long evaluation stops, the page can evaluate again.
  await page.fill('#eval-runs', '400');
  await page.click('#evaluate');
  await page.waitForSelector('#eval-cancel', { state: 'visible' });
  await page.waitForFunction(() => /running/.test(document.getElementById('eval-status').textContent));
  await page.click('#eval-cancel');
  assert.match(await page.textContent('#eval-status'), /cancelled after \d+ of 20 cells/);
  assert.equal(await page.isDisabled('#evaluate'), false);
  assert.equal(await page.isVisible('#eval-cancel'), false);
  const again = await evaluate(page, 2, 0);
  assert.equal(again.runs, 2);
  assert.equal(again.terrain, 'training');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a run of the page is scrubbed: dragging the plots moves the bike to the state the live run had there', async () => {
  const { page, errors } = await openPage(ctx.browser, ctx.url);
  await page.selectOption('#controller', 'pid');
  await page.selectOption('#scenario', 'force');
  await page.fill('#seed', '3');
  await page.dispatchEvent('#seed', 'change');
  // The live run, step by step: where the bike was at each step.
  const live = await page.evaluate(() => {
    const p = window.playground;
    p.play(false);
    p.reset(3);
    const out = [p.state()];
    while (!p.state().done) { p.step(1); out.push(p.state()); }
    return out.map((s) => ({ t_s: s.t_s, x_m: s.x_m, y_m: s.y_m, distance_m: s.distance_m, termination: s.termination }));
  });
  assert.ok(live.length > 60, `${live.length} steps`);
  // The same run again by the page's Reset and Turbo: then scrub it.
  await page.click('#reset');
  await page.click('#turbo');
  assert.equal(await replay(page), null, 'the views show the present');
  await dragPlot(page, 0.5, 1.6);
  const at = await replay(page);
  assert.ok(at && Math.abs(at.t_s - 1.6) < 0.1, JSON.stringify(at));
  const want = live[at.step];
  assert.deepEqual([at.t_s, at.x_m, at.y_m, at.distance_m], [want.t_s, want.x_m, want.y_m, want.distance_m], `step ${at.step}`);
  assert.equal(at.recorded, live.length);
  assert.ok(await page.evaluate(() => document.body.classList.contains('replaying')));
  assert.equal(await page.textContent('#ro-time'), at.t_s.toFixed(2), 'the HUD says the instant shown');
  // The plots' cursor stays on the instant after the pointer leaves.
  await page.mouse.move(5, 5);
  assert.equal((await page.evaluate(() => window.playground.plotCursor())).t_s, at.t_s);
  // Dragging back moves it back; the live run stays where it ended.
  await dragPlot(page, 1.6, 0.8);
  const back = await replay(page);
  assert.ok(back.step < at.step && back.x_m === live[back.step].x_m, JSON.stringify(back));
  assert.equal((await state(page)).t_s, live[live.length - 1].t_s);
  // Replay plays it through to its end, as the live run ended.
  await page.selectOption('#speed', '8');
  await page.click('#replay');
  await page.waitForFunction(() => { const r = window.playground.replay(); return r && r.step === r.recorded - 1; }, null, { timeout: 30000 });
  const end = await replay(page);
  assert.equal(end.termination, live[live.length - 1].termination);
  assert.equal(end.x_m, live[live.length - 1].x_m);
  // Live: the present again.
  await page.click('#replay-live');
  assert.equal(await replay(page), null);
  assert.equal(await page.evaluate(() => document.body.classList.contains('replaying')), false);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a cell opens to one row per seed, and a row replays to where the evaluation said the run ended', async () => {
  const { page, errors } = await openPage(ctx.browser, ctx.url);
  await loadBuiltin(page, 'test4');
  const ev = await evaluate(page, 3, 7);
  // A deterministic cell lists one run.
  await page.click('#eval-table td[data-controller="apf"][data-scenario="none"]');
  assert.equal(await page.locator('#eval-seeds tr[data-seed]').count(), 1);
  assert.match(await page.textContent('#eval-cell-title'), /one run stands for every seed/);
  // A failed run under the force: its row replays it.
  const cellOf = ev.results.find((r) => r.scenario === 'force' && r.runs.some((x) => !x.completed));
  assert.ok(cellOf, 'some controller fails under the force on test 4');
  await page.click(`#eval-table td[data-controller="${cellOf.controller}"][data-scenario="force"]`);
  assert.equal(await page.locator('#eval-seeds tr[data-seed]').count(), 3);
  const run = cellOf.runs.find((x) => !x.completed);
  await page.selectOption('#speed', '8');
  await page.click(`#eval-seeds tr[data-seed="${run.seed}"]`);
  const s = await state(page);
  assert.deepEqual([s.controller, s.scenario, s.seed], [cellOf.controller, 'force', run.seed], 'the page drives that run');
  assert.equal(await failMarks(page), 1, 'its end is marked');
  await page.waitForFunction(() => { const r = window.playground.replay(); return r && r.step === r.recorded - 1; }, null, { timeout: 60000 });
  const end = await replay(page);
  assert.deepEqual([end.termination, end.distance_m, end.front_x_m, end.front_y_m], [run.termination, run.distance_m, run.x_m, run.y_m]);
  // Editing the terrain makes the evaluation stale: its rows no longer replay.
  await page.evaluate(() => window.playground.edit({ op: 'add_obstacle', x_m: 30, y_m: 0, occludes: false }));
  await page.click(`#eval-seeds tr[data-seed="${run.seed}"]`);
  assert.match(await page.textContent('#eval-cell-title'), /terrain changed since this evaluation/);
  assert.deepEqual(errors, []);
  await page.close();
});
