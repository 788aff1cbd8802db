// Playground benchmarks (a report, not a test): `node tests/bench.mjs`
// after the wasm is built (npm start or scripts/test.sh build it).
// Prints JSON: time to first frame, turbo env_realtime_factor, actor
// inference µs (when models/td3_actor.onnx exists), .wasm size raw and brotli.

import { existsSync, readFileSync, statSync } from 'node:fs';
import { brotliCompressSync, constants } from 'node:zlib';
import { startServer, launch, openPage } from './lib.mjs';

const server = await startServer();
const out = {};
try {
  for (const webgpu of [false, true]) {
    const browser = await launch({ webgpu });
    try {
      const { page, loadMs } = await openPage(browser, server.url);
      const r = await page.evaluate(() => {
        const p = window.playground;
        const timing = p.timing();
        const rows = [];
        for (const [terrain, ctrl] of [['straight', 'pid'], ['training', 'pid']]) {
          const sel = document.getElementById('terrain');
          sel.value = terrain; sel.dispatchEvent(new Event('change'));
          p.setController(ctrl);
          let steps = 0, wall = 0;
          for (let i = 0; i < 5; i++) { p.reset(i); const t = p.run(); steps += t.steps; wall += t.wall_s; }
          rows.push({ terrain, controller: ctrl, steps, wall_s: wall, env_realtime_factor: (steps * 0.04) / wall });
        }
        return { backend: p.backend(), first_frame_ms: timing.firstFrameMs, turbo: rows };
      });
      r.page_load_to_ready_ms = loadMs;
      if (existsSync('models/td3_actor.onnx')) {
        r.actor_infer_us = await page.evaluate(() => window.playground.actorInferUs(500));
      } else {
        r.actor_infer_us = 'models/td3_actor.onnx missing: not measured';
      }
      out[r.backend] = r;
    } finally {
      await browser.close();
    }
  }
} finally {
  server.stop();
}
const wasm = 'web/pkg/sttw_bg.wasm';
const bytes = readFileSync(wasm);
out.wasm_bytes = statSync(wasm).size;
out.wasm_brotli_bytes = brotliCompressSync(bytes, { params: { [constants.BROTLI_PARAM_QUALITY]: 11 } }).length;
console.log(JSON.stringify(out, null, 2));
