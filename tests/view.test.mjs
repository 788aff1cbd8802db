// Browser tests of the playground's views (issue 39): a camera that follows
// the hand, a top view that pans and zooms anywhere along the runway,
// pushing the bike by hand, a layout that leaves the view room, and the
// small things (help card, drop overlay, scenario II's arrow and HUD).
// node --test, playwright-core, Debian's Chromium; the page from web/ with
// the wasm built into web/pkg (scripts/test.sh builds it first).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage, decodePng, useBrowser, loadBuiltin, SHOTS } from './lib.mjs';

const ctx = useBrowser();

const fresh = (size = { width: 1280, height: 800 }) => openPage(ctx.browser, ctx.url, size);

/** The PID `steps` steps into seed 0, paused: on the built-in `terrain`
 * when one is named, else on the terrain the page holds (it opens on
 * training). */
async function pidPaused(page, steps, terrain = null) {
  if (terrain) await loadBuiltin(page, terrain);
  await page.evaluate((n) => { const p = window.playground; p.setController('pid'); p.reset(0); p.step(n); }, steps);
}

/** The canvas' pixel (device px) of a client point, and back. */
async function toCanvas(page, x, y) {
  return page.evaluate(([x, y]) => {
    const c = document.getElementById('view'), r = c.getBoundingClientRect();
    return [(x - r.left) * (c.width / r.width), (y - r.top) * (c.height / r.height)];
  }, [x, y]);
}

/** Waits until no camera transition is easing. */
async function settled(page) {
  await page.waitForFunction(() => !window.playground.camera().moving, null, { timeout: 5000 });
  await page.waitForTimeout(50);
}

/** The rows (CSS px from the view's top) of the 3D view: in the split
 * layout the top view below it draws the bike's marker in the bike's
 * orange too, and must not count as the 3D bike. */
async function rows3d(page) {
  return page.evaluate(() => {
    const c = document.getElementById('view'), k = c.height / c.getBoundingClientRect().height;
    const p = window.playground;
    let y0 = null, y1 = null;
    for (let y = 0; y < c.height; y++) {
      if (p.viewAt(1, y) !== '3d') continue;
      if (y0 === null) y0 = y;
      y1 = y;
    }
    return y0 === null ? [0, -1] : [y0 / k, (y1 + 1) / k];
  });
}

/** The 3D view's pixels (overlays hidden) that `classify` names, with the
 * box they cover: `{ n, x0, x1, y0, y1, cx, cy }` by class (CSS px in the view). */
async function drawn(page, classify) {
  const [top, bottom] = await rows3d(page);
  const ids = ['legend', 'hud', 'grid-inset', 'top-hint'];
  await page.evaluate((ids) => { for (const id of ids) document.getElementById(id).style.visibility = 'hidden'; }, ids);
  await page.waitForTimeout(150);
  const png = decodePng(await page.locator('#view').screenshot());
  await page.evaluate((ids) => { for (const id of ids) document.getElementById(id).style.visibility = ''; }, ids);
  const out = {};
  const { width, height, bpp, px } = png;
  for (let y = Math.max(0, Math.ceil(top)); y < Math.min(height, Math.floor(bottom)); y++) {
    for (let x = 0; x < width; x++) {
      const i = (y * width + x) * bpp;
      const k = classify(px[i], px[i + 1], px[i + 2]);
      if (!k) continue;
      const o = out[k] || (out[k] = { n: 0, x0: x, x1: x, y0: y, y1: y, sx: 0, sy: 0 });
      o.n++; o.sx += x; o.sy += y;
      o.x0 = Math.min(o.x0, x); o.x1 = Math.max(o.x1, x); o.y0 = Math.min(o.y0, y); o.y1 = Math.max(o.y1, y);
    }
  }
  for (const o of Object.values(out)) { o.cx = o.sx / o.n; o.cy = o.sy / o.n; }
  return out;
}

const bikeOrange = (r, g, b) => (r > 170 && g > 60 && g < 170 && b < 70 && r - g > 60 ? 'bike' : null);
const magenta = (r, g, b) => (r > 200 && g < 70 && b > 200 ? 'force' : null);

test('the 3D view pans under the cursor, turns about the bike, zooms to it without clipping, picks a pivot, frames all and resets', async () => {
  const { page, errors } = await fresh();
  await pidPaused(page, 30);
  const box = await page.locator('#view').boundingBox();
  await page.waitForTimeout(200);
  const chase = await page.evaluate(() => window.playground.camera());
  assert.equal(chase.mode, 'chase');
  const far = await drawn(page, bikeOrange);

  // Right-drag from a point on the runway ahead: that point stays under the pointer (not mirrored, 1:1).
  const a = { x: box.x + box.width * 0.55, y: box.y + box.height * 0.5 };
  const b = { x: a.x + 140, y: a.y - 40 };
  const grabbed = await page.evaluate(([x, y]) => window.playground.groundPoint(x, y), await toCanvas(page, a.x, a.y));
  assert.ok(grabbed, 'the pointer is on the runway level');
  await page.mouse.move(a.x, a.y);
  await page.mouse.down({ button: 'right' });
  await page.mouse.move((a.x + b.x) / 2, (a.y + b.y) / 2, { steps: 4 });
  await page.mouse.move(b.x, b.y, { steps: 4 });
  await page.mouse.up({ button: 'right' });
  await settled(page);
  const under = await page.evaluate(([x, y]) => window.playground.groundPoint(x, y), await toCanvas(page, b.x, b.y));
  const slip = Math.hypot(under.x_m - grabbed.x_m, under.y_m - grabbed.y_m);
  assert.ok(slip < 0.05, `the grabbed point ${JSON.stringify(grabbed)} is ${slip.toFixed(3)} m from the pointer's ${JSON.stringify(under)}`);
  assert.equal(await page.inputValue('#camera'), 'orbit');

  // Reset view (v): the chase camera again, where it was.
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('v');
  await settled(page);
  const back = await page.evaluate(() => window.playground.camera());
  assert.equal(back.mode, 'chase');
  assert.equal(await page.inputValue('#camera'), 'chase');
  for (let k = 0; k < 3; k++) assert.ok(Math.abs(back.eye_m[k] - chase.eye_m[k]) < 1e-3, `eye ${back.eye_m} vs ${chase.eye_m}`);

  // A drag orbits about the bike, and the wheel zooms to it: all the way in, the bike fills the view, whole.
  const s = await page.evaluate(() => window.playground.state());
  await page.mouse.move(box.x + box.width * 0.2, box.y + box.height * 0.15);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.2 + 120, box.y + box.height * 0.15, { steps: 4 });
  await page.mouse.up();
  for (let k = 0; k < 15; k++) await page.mouse.wheel(0, -300);
  await settled(page);
  const close = await page.evaluate(() => window.playground.camera());
  assert.equal(close.pivot, 'bike');
  assert.ok(Math.hypot(close.pivot_m[0] - s.x_m, close.pivot_m[1] - s.y_m) < 1.5, `pivot ${close.pivot_m} at the bike (${s.x_m}, ${s.y_m})`);
  const near = await drawn(page, bikeOrange);
  await page.screenshot({ path: `${SHOTS}/view-zoomed-in.png` });
  // Zoomed in, the bike's orange body covers several times what the chase
  // camera showed (only its lit faces count as orange: 850 px at 1400 x 900).
  assert.ok(far.bike && near.bike && near.bike.n > 3 * far.bike.n, `bike pixels zoomed in: ${JSON.stringify(near.bike)}, in the chase view ${JSON.stringify(far.bike)}`);
  const view3d = { w: box.width, h: (await rows3d(page))[1] };
  assert.ok(near.bike.x0 > 2 && near.bike.x1 < view3d.w - 3 && near.bike.y0 > 2 && near.bike.y1 < view3d.h - 3, `the bike is whole in view: ${JSON.stringify(near.bike)}`);

  // A double-click on the runway ahead: the view turns about that point, which stays as the bike drives on.
  // Whole client pixels: a dblclick's MouseEvent reports them rounded, and
  // one pixel this far ahead is about 0.1 m.
  const ahead = { x: Math.round(box.x + box.width * 0.5), y: Math.round(box.y + box.height * 0.3) };
  await page.keyboard.press('v');
  await settled(page);
  const spot = await page.evaluate(([x, y]) => window.playground.groundPoint(x, y), await toCanvas(page, ahead.x, ahead.y));
  await page.mouse.dblclick(ahead.x, ahead.y);
  await settled(page);
  const picked = await page.evaluate(() => window.playground.camera());
  assert.equal(picked.pivot, 'point');
  assert.ok(Math.hypot(picked.pivot_m[0] - spot.x_m, picked.pivot_m[1] - spot.y_m) < 0.05, `pivot ${picked.pivot_m} vs ${JSON.stringify(spot)}`);
  await page.evaluate(() => window.playground.step(10));
  const later = await page.evaluate(() => window.playground.camera());
  assert.deepEqual(later.pivot_m, picked.pivot_m, 'the picked pivot does not follow the bike');

  // Frame all (f): the whole terrain in view, about its middle.
  await page.keyboard.press('f');
  await settled(page);
  const all = await page.evaluate(() => window.playground.camera());
  const finish = (await page.evaluate(() => window.playground.state())).finish_x_m;
  assert.equal(all.pivot, 'point');
  assert.ok(Math.abs(all.pivot_m[0] - finish / 2) < finish * 0.2 && all.distance_m > finish / 2, JSON.stringify(all));
  await page.screenshot({ path: `${SHOTS}/view-frame-all.png` });
  // The help card's keyboard rows, key and what it does.
  const keys = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#help tr')].map((tr) => [...tr.cells].map((td) => td.textContent.trim()))));
  assert.match(keys.f ?? '', /^frame all/);
  assert.match(keys.v ?? '', /^reset view/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a change of camera preset, and leaving a preset by hand, ease over frames instead of jumping', async () => {
  const { page, errors } = await fresh();
  await pidPaused(page, 30);
  await page.waitForTimeout(200);
  /** Eye positions over `frames` animation frames after `act` (run in the page). */
  const track = (act, frames = 20) => page.evaluate(async ([act, frames]) => {
    const p = window.playground;
    const eyes = [p.camera().eye_m];
    eval(act); // eslint-disable-line no-eval
    for (let k = 0; k < frames; k++) {
      await new Promise((r) => requestAnimationFrame(r));
      eyes.push(p.camera().eye_m);
    }
    return eyes;
  }, [act, frames]);
  const steps = (eyes) => eyes.slice(1).map((e, i) => Math.hypot(e[0] - eyes[i][0], e[1] - eyes[i][1], e[2] - eyes[i][2]));
  const total = (eyes) => { const [a, b] = [eyes[0], eyes[eyes.length - 1]]; return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); };

  const toSide = await track("document.getElementById('camera').value = 'side'; document.getElementById('camera').dispatchEvent(new Event('change'))");
  assert.ok(total(toSide) > 4, `chase to side moves the eye ${total(toSide)} m`);
  assert.ok(Math.max(...steps(toSide)) < 0.35 * total(toSide), `largest step of one frame ${Math.max(...steps(toSide)).toFixed(2)} m of ${total(toSide).toFixed(2)} m`);
  await settled(page);
  // A drag in the side view: the orbit takes over from where the side view looked.
  const box = await page.locator('#view').boundingBox();
  const at = { x: box.x + box.width * 0.15, y: box.y + box.height * 0.1 };
  const side = await page.evaluate(() => window.playground.camera());
  const before = side.target_m;
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  await page.mouse.move(at.x + 2, at.y);
  // Two frames later (what a person sees next), the view has barely turned.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const next = await page.evaluate(() => window.playground.camera());
  const first = next.target_m;
  await page.mouse.up();
  assert.equal(next.mode, 'orbit');
  assert.ok(Math.abs(next.fov_deg - side.fov_deg) < 0.3 * Math.abs(50 - side.fov_deg), `the field of view eases from the side view's ${side.fov_deg}°: ${next.fov_deg}°`);
  assert.ok(Math.hypot(first[0] - before[0], first[1] - before[1], first[2] - before[2]) < 0.2, `the view did not jump on leaving the preset: ${before} → ${first}`);
  assert.deepEqual(errors, []);
  await page.close();
});

// The runway hid a bike lying at its foot from an eye above the road: in a
// fall the presets' eye moves, at its height, to the side the bike falls to.
test('after a fall the chase camera stays above the runway and shows the fallen bike', async () => {
  const { page, errors } = await fresh();
  const end = await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.run(); return p.state(); });
  assert.equal(end.termination, 'fell_off');
  // The eye's height frame by frame while the bike drops 3 m into the canyon.
  const eyeZ = await page.evaluate(async () => {
    const p = window.playground, t0 = performance.now(), zs = [];
    await new Promise((r) => requestAnimationFrame(r));
    while (performance.now() - t0 < 1500) {
      await new Promise((r) => requestAnimationFrame(r));
      zs.push(p.camera().eye_m[2]);
    }
    return zs;
  });
  const fall = await page.evaluate(() => window.playground.fallPose());
  assert.ok(fall.drop_m > 2.5, JSON.stringify(fall));
  const range = Math.max(...eyeZ) - Math.min(...eyeZ);
  assert.ok(range < 0.05, `the eye's height moved ${range.toFixed(2)} m over ${eyeZ.length} frames of the fall`);
  const after = await page.evaluate(() => window.playground.camera());
  assert.ok(after.target_m[2] < after.eye_m[2] - 4, 'it looks down at the bike');
  const px = await drawn(page, bikeOrange);
  await page.screenshot({ path: `${SHOTS}/view-after-fall.png` });
  assert.ok(px.bike && px.bike.n > 30, `the fallen bike is in view: ${JSON.stringify(px.bike)}`);
  assert.deepEqual(errors, []);
  await page.close();
});

/** Client point of map point (x, y) in the top view (the page's own
 * pixel-to-map mapping is linear: three samples fix it). */
async function clientOf(page, x_m, y_m) {
  return page.evaluate(([x, y]) => {
    const c = document.getElementById('view'), r = c.getBoundingClientRect(), p = window.playground;
    const px0 = c.width * 0.25, px1 = c.width * 0.75, py0 = c.height * 0.85, py1 = py0 - 20;
    const a = p.topViewPoint(px0, py0), b = p.topViewPoint(px1, py0), d = p.topViewPoint(px0, py1);
    const sx = (b.x_m - a.x_m) / (px1 - px0), sy = (d.y_m - a.y_m) / (py1 - py0);
    const px = px0 + (x - a.x_m) / sx, py = py0 + (y - a.y_m) / sy;
    return { x: r.left + (px * r.width) / c.width, y: r.top + (py * r.height) / c.height };
  }, [x_m, y_m]);
}

/** The map point under a client point of the top view. */
async function mapAt(page, pt) {
  return page.evaluate(([x, y]) => window.playground.topViewPoint(x, y), await toCanvas(page, pt.x, pt.y));
}

test('the top view zooms about the pointer far from the bike, pans by a drag on empty space, pinches, and a drag on an item still moves it', async () => {
  const { page, errors } = await fresh();
  await loadBuiltin(page, 'straight');
  const t = JSON.parse(await page.evaluate(() => window.playground.terrainJson()));
  t.obstacles = [{ polygon_m: [[80, 0.1], [80.4, 0.1], [80.4, 0.4], [80, 0.4]], height_m: 0.5, occludes: false }];
  assert.equal((await page.evaluate((j) => window.playground.loadTerrain(j), JSON.stringify(t))).ok, true);
  await pidPaused(page, 5);

  // The wheel over x = 78 m (the bike is at x ≈ 3 m): ten notches in, about that point.
  // On whole client pixels: a WheelEvent reports its pointer on them, and
  // the page zooms about the point it reports.
  const near78 = await clientOf(page, 78, 1.0);
  const at = { x: Math.round(near78.x), y: Math.round(near78.y) };
  const p0 = await mapAt(page, at);
  await page.mouse.move(at.x, at.y);
  for (let k = 0; k < 10; k++) await page.mouse.wheel(0, -100);
  const zoomed = await page.evaluate(() => window.playground.topState());
  assert.ok(Math.abs(zoomed.zoom - Math.pow(1.15, 10)) < 0.05, JSON.stringify(zoomed));
  assert.equal(Number(await page.inputValue('#zoom')).toFixed(2), zoomed.zoom.toFixed(2), 'the zoom control follows');
  const p1 = await mapAt(page, at);
  assert.ok(Math.hypot(p1.x_m - p0.x_m, p1.y_m - p0.y_m) < 0.05, `the point under the wheel stays: ${JSON.stringify(p0)} → ${JSON.stringify(p1)}`);
  assert.ok(p1.m_per_px < p0.m_per_px / 3.9);

  // A drag on empty space (beside the road) pans: the point grabbed follows the pointer.
  const from = await clientOf(page, 76, 1.5);
  assert.equal(await page.evaluate(([x, y]) => window.playground.viewAt(x, y), await toCanvas(page, from.x, from.y)), 'top');
  const grabbed = await mapAt(page, from);
  const to = { x: from.x - 150, y: from.y + 10 };
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  await page.mouse.move(from.x - 75, from.y + 5, { steps: 4 });
  await page.mouse.move(to.x, to.y, { steps: 4 });
  await page.mouse.up();
  const after = await mapAt(page, to);
  assert.ok(Math.hypot(after.x_m - grabbed.x_m, after.y_m - grabbed.y_m) < 0.05, `grabbed ${JSON.stringify(grabbed)}, under the pointer now ${JSON.stringify(after)}`);
  assert.equal(await page.evaluate(() => window.playground.selection()), null, 'nothing was picked');
  assert.equal((await page.evaluate(() => window.playground.describe())).obstacles.length, 1);

  // A drag on the obstacle moves it 1 m (the view holds still).
  const o0 = await clientOf(page, 80.2, 0.25), o1 = await clientOf(page, 81.22, 0.25);
  const probe = await mapAt(page, to);
  await page.mouse.move(o0.x, o0.y);
  await page.mouse.down();
  await page.mouse.move(o1.x, o1.y, { steps: 6 });
  await page.mouse.up();
  const moved = JSON.parse(await page.evaluate(() => window.playground.terrainJson())).obstacles[0].polygon_m[0][0];
  assert.ok(Math.abs(moved - 81) < 1e-6, `the obstacle went to x ${moved}`);
  assert.deepEqual(await mapAt(page, to), probe, 'the view did not pan under the item drag');

  // Two fingers apart in the top view: a pinch zooms in 2× about their middle.
  const mid = await clientOf(page, 79, 1.2);
  const pm = await mapAt(page, mid);
  const z0 = (await page.evaluate(() => window.playground.topState())).zoom;
  await page.evaluate(([x, y]) => {
    const c = document.getElementById('view');
    const ev = (type, id, px) => c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', clientX: px, clientY: y, bubbles: true, isPrimary: id === 31, button: 0, buttons: type === 'pointerup' ? 0 : 1 }));
    ev('pointerdown', 31, x - 20); ev('pointerdown', 32, x + 20);
    for (let k = 1; k <= 4; k++) { ev('pointermove', 31, x - 20 - 5 * k); ev('pointermove', 32, x + 20 + 5 * k); }
    ev('pointerup', 31, x - 40); ev('pointerup', 32, x + 40);
  }, [mid.x, mid.y]);
  const pinched = await page.evaluate(() => window.playground.topState());
  assert.ok(Math.abs(pinched.zoom / z0 - 2) < 0.02, `pinch from 40 to 80 px: zoom ${z0} → ${pinched.zoom}`);
  const pm1 = await mapAt(page, mid);
  assert.ok(Math.hypot(pm1.x_m - pm.x_m, pm1.y_m - pm.y_m) < 0.05, 'the pinch zooms about its middle');
  await page.screenshot({ path: `${SHOTS}/view-top-zoomed.png` });

  // Reset view (v): the whole terrain in the top view again.
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('v');
  assert.deepEqual(await page.evaluate(() => { const s = window.playground.topState(); return [s.zoom, s.panned]; }), [1, false]);
  assert.deepEqual(errors, []);
  await page.close();
});

test('dragging the bike pushes it sideways: the force is the arrow, the readout and the plot, and it ends on release', async () => {
  const { page, errors } = await fresh();
  await pidPaused(page, 10, 'straight');
  assert.equal((await page.evaluate(() => window.playground.state())).scenario, 'none');
  const box = await page.locator('#view').boundingBox();
  const bike = (await drawn(page, bikeOrange)).bike;
  assert.ok(bike && bike.n > 100, JSON.stringify(bike));
  assert.equal((await drawn(page, magenta)).force, undefined, 'no arrow before the push');
  // Press on the bike, hold it 80 px to its right (the chase camera looks along the road).
  const on = { x: box.x + bike.cx, y: box.y + bike.cy };
  const cam0 = await page.evaluate(() => window.playground.camera());
  await page.mouse.move(on.x, on.y);
  await page.mouse.down();
  await page.mouse.move(on.x + 80, on.y, { steps: 4 });
  const f = await page.evaluate(() => window.playground.pushForce());
  assert.ok(f > 5, `a push to the right: ${f} N`);
  const cam1 = await page.evaluate(() => window.playground.camera());
  assert.equal(cam1.mode, 'chase', 'a press on the bike pushes it; the camera stays');
  assert.deepEqual(cam1.eye_m, cam0.eye_m);
  // Held over ten steps: each step's lateral force is the push, in the state and in the plot.
  const held = await page.evaluate(() => { const p = window.playground; p.step(10); return { s: p.state(), at: p.plotCursor(p.state().t_s) }; });
  assert.ok(Math.abs(held.s.lateral_force_n - f) < 1e-9, JSON.stringify(held.s));
  assert.ok(Math.abs(held.at.values.lateral_force_n - f) < 1e-9, JSON.stringify(held.at));
  assert.ok(await page.isVisible('#ro-force'), 'the HUD shows the force');
  assert.match(await page.textContent('#r-force'), /N to the right$/);
  const arrow = (await drawn(page, magenta)).force;
  assert.ok(arrow && arrow.n > 150, `the arrow is drawn: ${JSON.stringify(arrow)}`);
  await page.screenshot({ path: `${SHOTS}/view-push.png` });
  // Pulled to the left, the force turns; released, it ends.
  await page.mouse.move(on.x - 80, on.y, { steps: 4 });
  assert.ok((await page.evaluate(() => window.playground.pushForce())) < -5);
  await page.mouse.up();
  assert.equal(await page.evaluate(() => window.playground.pushForce()), 0);
  const free = await page.evaluate(() => { const p = window.playground; p.step(1); return p.state(); });
  assert.equal(free.lateral_force_n, 0);
  // A person testing balance by hand: the same run, pushed hard for a second, ends otherwise than unpushed.
  const runs = await page.evaluate(() => {
    const p = window.playground;
    p.reset(0); p.run(); const alone = p.state();
    return { alone };
  });
  await page.evaluate(() => { window.playground.reset(0); window.playground.step(10); });
  await page.mouse.move(on.x, on.y);
  await page.mouse.down();
  await page.mouse.move(on.x + 200, on.y, { steps: 4 });
  const pushed = await page.evaluate(() => { const p = window.playground; p.step(25); return p.state(); });
  await page.mouse.up();
  const rest = await page.evaluate(() => { const p = window.playground; p.run(); return p.state(); });
  assert.ok(Math.abs(pushed.lateral_force_n) > 20, JSON.stringify(pushed));
  assert.notEqual(`${rest.termination} ${rest.distance_m}`, `${runs.alone.termination} ${runs.alone.distance_m}`, 'the push changed the run');
  assert.deepEqual(errors, []);
  await page.close();
});

test('at 1000 × 650 the view keeps half the window, with the plots and panel folding; Play is in the first screen at 600 px and 390 px', async () => {
  const { page, errors } = await fresh({ width: 1000, height: 650 });
  const area = async () => page.evaluate(() => { const r = document.getElementById('view').getBoundingClientRect(); return r.width * r.height; });
  const a0 = await area();
  assert.ok(a0 >= 0.5 * 1000 * 650, `the view is ${a0} px², ${(a0 / 6500).toFixed(0)} % of the window`);
  // The plots open and fold again by their bar; the panel folds to its buttons.
  assert.equal(await page.isVisible('#plots'), false);
  await page.click('#plots-btn');
  assert.equal(await page.isVisible('#plots'), true);
  await page.click('#plots-btn');
  assert.equal(await page.isVisible('#plots'), false);
  await page.click('#panel-btn');
  assert.ok((await area()) > a0 * 1.2, 'a folded panel gives the view its width');
  assert.ok(await page.isVisible('#play'), 'Play stays');
  assert.equal(await page.isVisible('#controller'), false);
  await page.click('#panel-btn');
  // A section folds by its heading.
  await page.click('#evaluation legend');
  assert.equal(await page.isVisible('#evaluate'), false);
  await page.click('#evaluation legend');
  assert.equal(await page.isVisible('#evaluate'), true);
  await page.screenshot({ path: `${SHOTS}/view-1000x650.png` });
  await page.close();

  for (const size of [{ width: 600, height: 900 }, { width: 390, height: 844 }]) {
    const o = await openPage(ctx.browser, ctx.url, size);
    const play = await o.page.locator('#play').boundingBox();
    assert.ok(play.y >= 0 && play.y + play.height <= size.height, `${size.width} px: Play at ${play.y}–${play.y + play.height} px of ${size.height}`);
    const view = await o.page.locator('#view').boundingBox();
    assert.ok(view.height >= 0.4 * size.height, `${size.width} px: the view is ${view.height} px tall`);
    assert.ok(await o.page.evaluate((w) => document.documentElement.scrollWidth <= w, size.width), 'no sideways scroll');
    await o.page.screenshot({ path: `${SHOTS}/view-${size.width}.png` });
    assert.deepEqual(o.errors, []);
    await o.page.close();
  }
  assert.deepEqual(errors, []);
});

test('the help card fits an 800 px window, the drop overlay keeps its spaces, scenario II\'s arrow reads and its HUD holds still', async () => {
  const { page, errors } = await fresh();
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('?');
  const card = await page.locator('#help .card').boundingBox();
  assert.ok(card.y >= 0 && card.y + card.height <= 800, `the card spans ${card.y}–${card.y + card.height} px`);
  assert.ok(await page.evaluate(() => { const c = document.querySelector('#help .card'); return c.scrollHeight <= c.clientHeight + 1; }), 'all of it shows without scrolling');
  await page.click('#help-close');
  assert.equal(await page.isVisible('#help'), false);

  await page.evaluate(() => window.dispatchEvent(new DragEvent('dragenter', { bubbles: true, cancelable: true, dataTransfer: new DataTransfer() })));
  assert.ok(await page.isVisible('#drop-zone'));
  assert.equal(await page.innerText('#drop-zone'), 'drop an .onnx actor to drive with it, or a terrain .json');
  await page.evaluate(() => window.dispatchEvent(new DragEvent('drop', { bubbles: true, cancelable: true, dataTransfer: new DataTransfer() })));

  // Scenario II: a step with a force of 8 N or more draws an arrow some 40 px long.
  await page.selectOption('#scenario', 'force');
  const s = await page.evaluate(() => {
    const p = window.playground;
    p.setController('pid'); p.reset(3);
    for (let k = 0; k < 100 && Math.abs(p.state().lateral_force_n) < 8; k++) p.step(1);
    return p.state();
  });
  assert.ok(Math.abs(s.lateral_force_n) >= 8, JSON.stringify(s));
  const arrow = (await drawn(page, magenta)).force;
  assert.ok(arrow && arrow.x1 - arrow.x0 >= 40, `the arrow spans ${arrow ? arrow.x1 - arrow.x0 : 0} px`);
  // Step by step the force flips side; the HUD and its readout keep their place and size.
  const seen = await page.evaluate(() => {
    const p = window.playground, out = [];
    for (let k = 0; k < 20; k++) {
      p.step(1);
      // The readout's size, and where its parts sit in it.
      const el = document.getElementById('ro-force'), r = el.getBoundingClientRect();
      const parts = [...el.querySelectorAll('span')].map((e) => { const b = e.getBoundingClientRect(); return [b.x - r.x, b.width]; });
      out.push({ f: p.state().lateral_force_n, w: r.width, h: r.height, parts: JSON.stringify(parts.map((q) => q.map((v) => Math.round(v)))) });
    }
    return out;
  });
  assert.ok(seen.some((o) => o.f > 0) && seen.some((o) => o.f < 0), 'both sides seen');
  for (const o of seen) {
    assert.ok(Math.abs(o.w - seen[0].w) < 0.5 && o.h === seen[0].h && o.parts === seen[0].parts, `the force readout changed shape: ${JSON.stringify(o)} vs ${JSON.stringify(seen[0])}`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('the plot cursor\'s label sits beside its line, at the end of the run too', async () => {
  const { page, errors } = await fresh();
  // The PID on the straight: it finishes at about 14.4 s of the 15 s limit,
  // so the cursor at the end is near the plots' right edges.
  await loadBuiltin(page, 'straight');
  const end = await page.evaluate(() => { const p = window.playground; p.setController('pid'); p.reset(0); p.run(); return p.state(); });
  assert.equal(end.termination, 'finished');
  if (!(await page.isVisible('#plots'))) await page.click('#plots-btn');
  for (const t of [0.2, end.t_s]) {
    const at = await page.evaluate((t) => window.playground.plotCursor(t), t);
    const rects = await page.evaluate(() => window.playground.plotLayout());
    assert.equal(rects.length, 7);
    // The plots' pixels: in each plot's label band (the 13 px under its
    // top edge) the columns 2 to 4 px either side of the cursor's line are
    // dark unless the label's glyphs run across the line.
    const png = decodePng(await page.locator('#plots').screenshot());
    const k = png.width / (await page.locator('#plots').boundingBox()).width;
    const lit = (x, y) => { const i = (Math.round(y * k) * png.width + Math.round(x * k)) * png.bpp; return png.px[i] > 200 && png.px[i + 1] > 200 && png.px[i + 2] > 200; };
    for (const r of rects) {
      const x = r.x0 + (at.t_s / end.time_limit_s) * (r.x1 - r.x0);
      let across = 0;
      for (let y = r.y0 + 1; y <= r.y0 + 13; y++) for (const dx of [-4, -3, -2, 2, 3, 4]) across += lit(x + dx, y);
      assert.equal(across, 0, `${r.key} at ${at.t_s.toFixed(2)} s: the label runs across the cursor's line at ${x.toFixed(1)} px (${across} lit pixels beside it)`);
      if (r.cursor) assert.ok(r.cursor.label_x0 >= r.x0 - 40 && r.cursor.label_x1 <= r.x1 + 0.5, `${r.key}: the label leaves its plot`);
    }
  }
  await page.screenshot({ path: `${SHOTS}/view-plot-cursor-end.png` });
  assert.deepEqual(errors, []);
  await page.close();
});
