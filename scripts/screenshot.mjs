// Writes docs/img/playground.png: the page as it opens (the committed TD3
// actor on the training terrain), run for a few simulated seconds.
//   node scripts/screenshot.mjs [OUT.png]
import { startServer, launch, openPage } from '../tests/lib.mjs';

const out = process.argv[2] || 'docs/img/playground.png';
const server = await startServer();
const browser = await launch();
try {
  const { page, errors } = await openPage(browser, server.url, { width: 1400, height: 900 });
  await page.evaluate(() => { const p = window.playground; p.setController('td3'); p.reset(0); p.step(120); });
  await page.waitForTimeout(1500);
  await page.screenshot({ path: out });
  if (errors.length) console.error(errors.join('\n'));
  console.log(`wrote ${out}`);
} finally {
  await browser.close();
  server.stop();
}
