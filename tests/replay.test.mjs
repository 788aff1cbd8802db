// Browser tests of issue 39's evaluation table (node --test,
// playwright-core, Debian's Chromium): a deterministic cell ran once and
// says so, the table names the controllers as the paper does and has the
// PID, an evaluation can be cancelled, its failure marks go when the
// controller or the terrain changes. Driven through the page's controls.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launch, openPage } from './lib.mjs';

let server, browser;

before(async () => {
  server = await startServer();
  browser = await launch();
});
after(async () => {
  await browser?.close();
  server?.stop();
});

const state = (page) => page.evaluate(() => window.playground.state());
const failMarks = (page) => page.evaluate(() => window.playground.failMarks());

async function loadBuiltin(page, name) {
  await page.selectOption('#terrain', name);
  await page.waitForFunction((n) => window.playground.state().terrain === n, name);
}

/** Fills the evaluation's boxes and clicks Evaluate; waits for the table. */
async function evaluate(page, runs, seed) {
  await page.fill('#eval-runs', String(runs));
  await page.fill('#eval-seed', String(seed));
  await page.click('#evaluate');
  await page.waitForFunction(() => !document.getElementById('evaluate').disabled, null, { timeout: 240000 });
  assert.ok(await page.isVisible('#eval-table'));
  return page.evaluate(() => window.playground.lastEvaluation());
}

test('the evaluation table: a deterministic cell ran once, Ryou and RRT* by name, the PID in it, Cancel, and marks that go with the controller or terrain', async () => {
  const { page, errors } = await openPage(browser, server.url);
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
  // Another terrain clears them.
  await evaluate(page, 3, 7);
  assert.equal(await failMarks(page), failed);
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
