// "Teach it this runway" (docs/playground.md, "Teach"): the page fine-tunes
// the committed TD3 actor on an edited runway in its teach worker, through
// the panel's controls, for two episodes with a pause between them; the
// actor must have changed, and the downloaded ONNX must load in the native
// `sttw eval`, which drives it as the page's "Drive it" does.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { openPage, useBrowser, sttw, SHOTS } from './lib.mjs';

const ctx = useBrowser();

/** The teach panel's record of the current fine-tune. */
const run = (page) => page.evaluate(() => window.playground.teachRun());

test('teaching the committed actor an edited runway for two episodes changes it, and `sttw eval` loads the download', { timeout: 900_000 }, async () => {
  for (const f of ['models/td3_actor.onnx', 'models/td3_critics.bin']) assert.ok(existsSync(f), `${f} is missing`);
  const { page, errors } = await openPage(ctx.browser, ctx.url);
  assert.match(await page.textContent('#controller-note'), /committed model/);

  // The runway: the built-in straight road, edited in the editor (narrowed).
  await page.selectOption('#terrain', 'straight');
  await page.waitForFunction(() => window.playground.state().terrain === 'straight');
  await page.evaluate(() => window.playground.select('piece', 0));
  const width = page.locator('#fields input[data-field="width_m"]');
  await width.fill('0.8');
  await width.dispatchEvent('change');
  assert.equal(await page.textContent('#edit-error'), '');
  assert.equal(await page.evaluate(() => window.playground.describe().pieces[0].fields.width_m), 0.8);
  const terrainJson = await page.evaluate(() => window.playground.terrainJson());

  // The panel, as a person opens it: two episodes, Teach, then Pause while
  // the first runs.
  await page.click('#teach-panel > summary');
  await page.fill('#teach-episodes', '2');
  const t0 = Date.now();
  await page.click('#teach-start');
  await page.waitForFunction(() => window.playground.teachRun()?.before);
  assert.match(await page.textContent('#teach-critics'), /committed model's \(models\/td3_critics\.bin\)/);
  await page.click('#teach-pause');
  await page.waitForFunction(() => window.playground.teachRun().episodes.length === 1, null, { timeout: 600_000 });
  const first = (await run(page)).episodes[0];
  const firstS = (Date.now() - t0) / 1000;
  assert.match(await page.textContent('#teach-status'), /episode 1 \/ 2: [\d.]+ updates\/s, ≈ \d+ s left/);
  // Paused: no second episode starts.
  await page.waitForTimeout(3000);
  assert.equal((await run(page)).episodes.length, 1, 'an episode ran while paused');
  assert.equal(await page.textContent('#teach-pause'), '▶ Resume');
  assert.ok(await page.isDisabled('#teach-download'));
  await page.click('#teach-pause');
  await page.waitForFunction(() => !document.querySelector('#teach-download').disabled, null, { timeout: 600_000 });
  const r = await run(page);
  assert.equal(r.episodes.length, 2);
  const last = r.episodes[1];
  assert.ok(last.updates > 0 && last.actor_loss !== null, `the actor was updated: ${JSON.stringify(last)}`);
  assert.ok(last.actor_change > 0, `the actor changed: ${JSON.stringify(last)}`);
  assert.match(await page.textContent('#teach-status'), /^done: 2 episodes/);
  // The curve was drawn (the noise-free line's green).
  const curve = await page.evaluate(() => {
    const c = document.getElementById('teach-curve');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let green = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 1] > 150 && d[i] < 150 && d[i + 3] > 0) green++;
    return green;
  });
  assert.ok(curve > 20, `the learning curve has ${curve} green pixels`);

  // Download ONNX: a file other than the committed model (an untaught
  // export is the committed file byte for byte: crate/train's
  // an_untaught_actor_exports_as_the_committed_file_byte_for_byte).
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#teach-download')]);
  const file = `${SHOTS}/teach-actor.onnx`;
  await download.saveAs(file);
  const bytes = readFileSync(file);
  assert.ok(bytes.length > 100_000, `${bytes.length} bytes`);
  assert.ok(!bytes.equals(readFileSync('models/td3_actor.onnx')), 'the download is the committed model');

  // Natively: `sttw eval` loads it and drives the edited runway as the
  // worker's noise-free run after episode 2 did, and as "Drive it" does.
  const terrainFile = `${SHOTS}/teach-terrain.json`;
  writeFileSync(terrainFile, terrainJson);
  const native = JSON.parse(sttw(['eval', '--policy', file, '--terrain', terrainFile, '--json'])).runs[0];
  await page.click('#teach-drive');
  await page.waitForFunction(() => /taught on/.test(document.querySelector('#controller-note').textContent));
  const driven = await page.evaluate(() => { const p = window.playground; p.reset(0); p.run(); return p.state(); });
  assert.equal(driven.termination, native.termination, JSON.stringify([driven, native]));
  assert.ok(Math.abs(driven.distance_m - native.distance_m) < 1e-4, JSON.stringify([driven, native]));
  // The worker's run used the learner's own forward pass, not tract's:
  // the same end, a distance within float rounding's drift.
  assert.equal(last.eval_termination, native.termination, JSON.stringify([last, native]));
  assert.ok(Math.abs(last.eval_distance_m - native.distance_m) < 0.05, JSON.stringify([last, native]));

  const updatesPerS = last.updates / last.update_wall_s;
  console.log(`teach: first episode ${firstS.toFixed(1)} s wall (${first.updates} updates, ${first.total_steps} steps); two episodes: ${last.updates} updates, ${last.total_steps} steps, ${last.wall_time_s.toFixed(1)} s in the worker, ${updatesPerS.toFixed(1)} updates/s in updates alone; actor change ${last.actor_change.toExponential(2)}; noise-free ${r.before.distance_m.toFixed(2)} m before, ${last.eval_distance_m.toFixed(2)} m after (native ${native.distance_m.toFixed(2)} m)`);
  await page.screenshot({ path: `${SHOTS}/teach.png` });
  assert.deepEqual(errors, []);
  await page.close();
});
