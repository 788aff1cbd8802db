// Shared helpers for the browser tests and benchmarks: the static server,
// Debian's Chromium through playwright-core, and a small PNG decoder.

import { execFileSync, spawn } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import { after, afterEach, before } from 'node:test';
import { inflateSync } from 'node:zlib';
import { chromium } from 'playwright-core';

export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

// The network is closed: keep Chromium from trying it.
const QUIET = ['--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'];
// WebGPU draws to a canvas in headless Chromium only with SwiftShader Vulkan.
export const WEBGPU_ARGS = ['--enable-unsafe-webgpu', '--use-angle=swiftshader', '--enable-features=Vulkan', '--use-vulkan=swiftshader'];

/** Starts scripts/serve.py on a free port; resolves to { url, stop }. */
export function startServer() {
  return new Promise((resolve, reject) => {
    const p = spawn('python3', ['scripts/serve.py', '--port', '0', '--quiet'], { stdio: ['ignore', 'pipe', 'inherit'] });
    let out = '';
    p.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) resolve({ url: m[0], stop: () => p.kill() });
    });
    p.on('exit', (code) => reject(new Error(`server exited (${code})`)));
  });
}

export async function launch({ webgpu = false } = {}) {
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args: [...QUIET, ...(webgpu ? WEBGPU_ARGS : [])] });
}

/** Where the browser tests write their screenshots (ignored by git). */
export const SHOTS = 'runs/screenshots';

/** The server and browser of one test file: started before its first
 * test, every page closed after each test ([`closePages`]), both stopped
 * after the last. `ctx.browser` and `ctx.url` are set once it started. */
export function useBrowser() {
  const ctx = { server: null, browser: null, url: null };
  before(async () => {
    mkdirSync(SHOTS, { recursive: true });
    ctx.server = await startServer();
    ctx.url = ctx.server.url;
    ctx.browser = await launch();
  });
  afterEach(() => closePages(ctx.browser));
  after(async () => {
    await ctx.browser?.close();
    ctx.server?.stop();
  });
  return ctx;
}

/** Picks the built-in terrain `name` in the Terrain menu, as a person
 * does, and waits until the page runs on it. */
export async function loadBuiltin(page, name) {
  await page.selectOption('#terrain', name);
  await page.waitForFunction((n) => window.playground.state().terrain === n, name);
}

/** The native CLI with `args`, its stdout: `STTW_BIN` when set (a release
 * build), else `cargo run`. */
export function sttw(args) {
  const [cmd, pre] = process.env.STTW_BIN ? [process.env.STTW_BIN, []] : ['cargo', ['run', '-q', '-p', 'sttw-cli', '--']];
  return execFileSync(cmd, [...pre, ...args], { encoding: 'utf8', maxBuffer: 1 << 26, stdio: ['ignore', 'pipe', 'pipe'] });
}

/** Drops a file on the page as a person would (a drop event carrying it). */
export async function dropFile(page, name, bytes) {
  await page.evaluate(async ({ name, b64 }) => {
    const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const dt = new DataTransfer();
    dt.items.add(new File([data], name));
    window.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, { name, b64: Buffer.from(bytes).toString('base64') });
}

/** Closes every page `browser` still has open: each test file calls it
 * after each test, so a test that fails before its own `page.close()`
 * leaves no page drawing and stepping behind it (on 2 cores a leaked page
 * slowed the next tests' loads past their timeouts). */
export async function closePages(browser) {
  for (const c of browser?.contexts() ?? []) await c.close().catch(() => {});
}

/** Opens the page; collects console errors and page errors. */
export async function openPage(browser, url, { width = 1400, height = 900 } = {}) {
  const page = await browser.newPage({ viewport: { width, height } });
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  const t = Date.now();
  await page.goto(url);
  await page.waitForFunction(() => document.body.dataset.ready === '1' && window.playground, null, { timeout: 60000 });
  return { page, errors, loadMs: Date.now() - t };
}

/** Decodes an 8-bit RGB/RGBA PNG (what Chromium's screenshots are). */
export function decodePng(buf) {
  let off = 8, width = 0, height = 0, colourType = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('ascii', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') { width = data.readUInt32BE(0); height = data.readUInt32BE(4); colourType = data[9]; if (data[8] !== 8) throw new Error('not 8-bit'); }
    else if (type === 'IDAT') idat.push(data);
    else if (type === 'IEND') break;
    off += 12 + len;
  }
  const bpp = colourType === 6 ? 4 : colourType === 2 ? 3 : (() => { throw new Error(`colour type ${colourType}`); })();
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const px = Buffer.alloc(height * stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const row = px.subarray(y * stride, (y + 1) * stride);
    const up = y ? px.subarray((y - 1) * stride, y * stride) : Buffer.alloc(stride);
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? row[i - bpp] : 0, b = up[i], c = i >= bpp ? up[i - bpp] : 0;
      let v = src[i];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) { const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c); v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      row[i] = v & 255;
    }
  }
  return { width, height, bpp, px };
}

/** Counts pixels of a PNG by a classifier returning a class name or null. */
export function countPixels(png, classify) {
  const counts = {};
  const { width, height, bpp, px } = png;
  for (let i = 0; i < width * height; i++) {
    const k = classify(px[i * bpp], px[i * bpp + 1], px[i * bpp + 2]);
    if (k) counts[k] = (counts[k] || 0) + 1;
  }
  return counts;
}
