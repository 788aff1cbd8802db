// Playground benchmarks (a report, not a test): `node tests/bench.mjs`
// after the wasm is built (npm start or scripts/test.sh build it).
// Prints JSON, per backend (WebGL2, then WebGPU on SwiftShader Vulkan):
// time to first frame, turbo env_realtime_factor (PID, and the actor),
// actor inference µs, and the frame rate while simulating in real time (1×)
// with the ONNX actor in the loop; then the .wasm size raw and brotli.
//
// The actor is models/td3_actor.onnx when it exists, else the test fixture
// crate/wasm/tests/fixtures/actor_fixture.onnx (same network, partly trained:
// the cost per inference is the same). It goes in through the page's own
// loader (what a dropped file goes through). Headless Chromium draws in
// software (SwiftShader): its frame rate is a lower bound for a real GPU.
//
// BENCH_REALTIME_S (default 8) sets how long the 1× run is measured.

import { existsSync, readFileSync, statSync } from 'node:fs';
import { brotliCompressSync, constants } from 'node:zlib';
import { startServer, launch, openPage } from './lib.mjs';

const ACTOR = existsSync('models/td3_actor.onnx') ? 'models/td3_actor.onnx' : 'crate/wasm/tests/fixtures/actor_fixture.onnx';
const REALTIME_MS = 1000 * Number(process.env.BENCH_REALTIME_S || 8);

/** Loads the actor through the page's own loader (the drop's code path). */
async function loadActor(page) {
  const b64 = readFileSync(ACTOR).toString('base64');
  const ok = await page.evaluate((s) => window.playground.loadActor(Uint8Array.from(atob(s), (c) => c.charCodeAt(0)), 'bench actor'), b64);
  if (!ok) throw new Error(`${ACTOR} did not load in the page`);
}

/** Real time (1×) on the training terrain with the actor driving and the
 *  page drawing, for `ms`; the episode restarts whenever it ends, so the
 *  actor runs throughout. */
function realtimeWithActor(page, ms) {
  return page.evaluate(async (ms) => {
    const p = window.playground;
    const sel = document.getElementById('terrain');
    sel.value = 'training'; sel.dispatchEvent(new Event('change'));
    p.setController('td3');
    p.setSpeed(1);
    p.reset(0);
    await new Promise((res) => setTimeout(res, 500)); // settle after the terrain change
    p.frameStats(true);
    p.play(true);
    let restarts = 0;
    const until = performance.now() + ms;
    while (performance.now() < until) {
      await new Promise((res) => setTimeout(res, 50));
      if (p.state().done) { p.reset(++restarts); p.play(true); }
    }
    p.play(false);
    const c = document.getElementById('view');
    return { ...p.frameStats(true), restarts, canvas_px: [c.width, c.height] };
  }, ms);
}

const server = await startServer();
const out = { actor: ACTOR };
try {
  for (const webgpu of [false, true]) {
    const browser = await launch({ webgpu });
    try {
      const { page, loadMs } = await openPage(browser, server.url);
      const r = await page.evaluate(() => {
        const p = window.playground;
        const timing = p.timing();
        return { backend: p.backend(), first_frame_ms: timing.firstFrameMs };
      });
      r.page_load_to_ready_ms = loadMs;

      await loadActor(page);
      // Mean of 2000 runs after 3000 untimed ones: V8 runs the first ~2000
      // in its baseline tier, at about 3× the time (reported as cold).
      r.actor_infer_us_cold = await page.evaluate(() => window.playground.actorInferUs(2000));
      r.actor_infer_us = await page.evaluate(() => { window.playground.actorInferUs(1000); return window.playground.actorInferUs(2000); });

      r.turbo = await page.evaluate(() => {
        const p = window.playground;
        const rows = [];
        for (const [terrain, ctrl] of [['straight', 'pid'], ['training', 'pid'], ['straight', 'td3'], ['training', 'td3']]) {
          const sel = document.getElementById('terrain');
          sel.value = terrain; sel.dispatchEvent(new Event('change'));
          p.setController(ctrl);
          p.reset(99); p.run(); // warm-up: the JIT's optimising tier, the allocator
          let steps = 0, wall = 0;
          for (let i = 0; i < 5; i++) { p.reset(i); const t = p.run(); steps += t.steps; wall += t.wall_s; }
          rows.push({ terrain, controller: ctrl, steps, wall_s: wall, env_realtime_factor: (steps * 0.04) / wall });
        }
        return rows;
      });

      r.realtime_actor = await realtimeWithActor(page, REALTIME_MS);
      await page.close();
      // The same in a small window: how much of the frame time is the
      // software rasteriser's (it scales with the pixels drawn).
      const small = await openPage(browser, server.url, { width: 700, height: 450 });
      await loadActor(small.page);
      r.realtime_actor_small_window = await realtimeWithActor(small.page, REALTIME_MS);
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
out.wasm_brotli_bytes = brotliCompressSync(bytes, { params: { [constants.BROTLI_PARAM_QUALITY]: 11, [constants.BROTLI_PARAM_LGWIN]: 24 } }).length;
console.log(JSON.stringify(out, null, 2));
