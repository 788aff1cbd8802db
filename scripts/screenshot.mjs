// Writes the playground's pictures in docs/img/:
//   playground.png       the page as it opens (the committed TD3 actor on the
//                        training terrain), run for a few simulated seconds;
//   playground-orbit.png the orbit camera, dragged to look across the runway
//                        at its 3 m drop to the canyon floor;
//   playground-eval.png  the evaluation table of test 4 (5 runs a cell).
//   node scripts/screenshot.mjs [OUT_DIR]
import { startServer, launch, openPage } from '../tests/lib.mjs';

const dir = process.argv[2] || 'docs/img';
const server = await startServer();
const browser = await launch();
try {
  const { page, errors } = await openPage(browser, server.url, { width: 1400, height: 900 });
  await page.evaluate(() => { const p = window.playground; p.setController('td3'); p.reset(0); p.step(120); });
  await page.waitForTimeout(1500);
  await page.screenshot({ path: `${dir}/playground.png` });
  console.log(`wrote ${dir}/playground.png`);

  // Orbit: a drag turns the view to the bike's left and raises it; the wheel backs off.
  await page.evaluate(() => { const p = window.playground; p.setLayout('3d'); p.reset(0); p.step(190); });
  const box = await page.locator('#view').boundingBox();
  const [cx, cy] = [box.x + box.width / 2, box.y + box.height / 2];
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx - 160, cy + 50, { steps: 6 });
  await page.mouse.up();
  await page.mouse.wheel(0, 250);
  await page.waitForTimeout(800);
  await page.screenshot({ path: `${dir}/playground-orbit.png` });
  console.log(`wrote ${dir}/playground-orbit.png`, JSON.stringify(await page.evaluate(() => window.playground.camera())));

  // The evaluation of test 4: the table beside the view, the failures marked on the top view.
  await page.evaluate(() => { const p = window.playground; p.setLayout('split'); p.setCamera('chase'); });
  await page.selectOption('#terrain', 'test4');
  await page.waitForFunction(() => window.playground.state().terrain === 'test4');
  await page.fill('#eval-runs', '5');
  const ev = await page.evaluate(() => window.playground.evaluate({ runs: 5, seed: 0 }));
  if (ev.error) throw new Error(ev.error);
  await page.evaluate(() => { const p = window.playground; p.reset(0); p.step(150); });
  await page.locator('#evaluation').scrollIntoViewIfNeeded();
  await page.waitForTimeout(800);
  await page.screenshot({ path: `${dir}/playground-eval.png` });
  console.log(`wrote ${dir}/playground-eval.png`);
  if (errors.length) console.error(errors.join('\n'));
} finally {
  await browser.close();
  server.stop();
}
