// Pointers on the view's canvas.
// The 3D view: a press on the bike pushes it (held, it is pulled sideways
// toward the pointer, as scenario II's force pushes it); elsewhere a drag
// orbits about the pivot, a right-drag, middle-drag or Shift-drag pans (the
// point grabbed stays under the pointer), the wheel and a pinch zoom toward
// the pivot, two fingers pan, and a double-click picks the pivot (on the
// bike: the bike again).
// The top view: a press on an item picks it and a drag moves it (the
// editor's); a drag on empty space pans the view, and the wheel and a pinch
// zoom about the pointer.

import { $ } from './dom.js';

// Zoom per wheel notch (100 px of deltaY), the 3D view's and the top view's.
const ZOOM_PER_100PX = 1.15;

/** Canvas pixels (device px) of a pointer event. */
function canvasPx(c, e) {
  const r = c.getBoundingClientRect();
  return [(e.clientX - r.left) * (c.width / r.width), (e.clientY - r.top) * (c.height / r.height)];
}

/** Binds the canvas `$('view')` (call after the renderer replaced it) to
 * `app`'s renderer (the camera, the top view), the Playground (a push)
 * and the editor (items in the top view). */
export function bindView(app) {
  const c = $('view');
  // Pointers down on the view: {id, x, y (client px), px, py (canvas px), view}.
  const pointers = new Map();
  let pushing = null; // the pointer holding the bike
  const mapPoint = (e) => {
    if (!app.renderer) return null;
    const [px, py] = canvasPx(c, e);
    return app.renderer.top_view_point(app.pg, px, py);
  };
  const capture = (e) => { try { c.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic pointer: nothing to capture */ } };
  const record = (e, view) => {
    const [px, py] = canvasPx(c, e);
    return { id: e.pointerId, x: e.clientX, y: e.clientY, px, py, view };
  };
  const inView = (view) => [...pointers.values()].filter((p) => p.view === view);
  const showOrbit = () => { $('camera').value = 'orbit'; };
  const showTopZoom = (z) => { $('zoom').value = String(z); };

  const push = (p) => {
    const { renderer, pg } = app;
    pg.set_push_force_n(renderer.push_force_n(p.px, p.py, pg));
  };

  /** Two pointers in one view moved from `prev` (a copy of the map
   * before): a pinch zooms, moving both pans. */
  const twoFingers = (view, prev) => {
    const { renderer, pg } = app;
    const [a, b] = inView(view);
    const [pa, pb] = [prev.get(a.id) || a, prev.get(b.id) || b];
    const d0 = Math.hypot(pa.x - pb.x, pa.y - pb.y), d1 = Math.hypot(a.x - b.x, a.y - b.y);
    const mid = [(a.px + b.px) / 2, (a.py + b.py) / 2], mid0 = [(pa.px + pb.px) / 2, (pa.py + pb.py) / 2];
    if (view === '3d') {
      if (d0 > 1 && d1 > 1) renderer.zoom(d0 / d1, pg);
      renderer.pan(mid0[0], mid0[1], mid[0], mid[1], pg);
      showOrbit();
    } else {
      if (d0 > 1 && d1 > 1) showTopZoom(renderer.zoom_top(d1 / d0, mid0[0], mid0[1], pg));
      renderer.pan_top(mid0[0], mid0[1], mid[0], mid[1], pg);
    }
  };

  const move3d = (e, p, q, prev) => {
    const { renderer, pg } = app;
    if (pushing === e.pointerId) { push(p); return; }
    if (inView('3d').length >= 2) { twoFingers('3d', prev); return; }
    const panning = e.shiftKey || (e.buttons & 2) !== 0 || (e.buttons & 4) !== 0;
    if (panning) renderer.pan(q.px, q.py, p.px, p.py, pg);
    else renderer.orbit(p.x - q.x, p.y - q.y, pg);
    showOrbit();
  };

  const moveTop = (e, p, q, prev) => {
    if (app.editor.dragging()) {
      const r = c.getBoundingClientRect();
      app.editor.move(mapPoint(e), e.clientX - r.left, e.clientY - r.top, e.altKey);
      return;
    }
    if (inView('top').length >= 2) { twoFingers('top', prev); return; }
    app.renderer.pan_top(q.px, q.py, p.px, p.py, app.pg);
  };

  c.addEventListener('contextmenu', (e) => e.preventDefault());
  c.addEventListener('wheel', (e) => {
    const { renderer, pg } = app;
    if (!renderer) return;
    const [px, py] = canvasPx(c, e);
    const view = renderer.view_at(px, py);
    if (view === 'none') return;
    e.preventDefault();
    const factor = Math.pow(ZOOM_PER_100PX, e.deltaY / 100);
    if (view === '3d') { renderer.zoom(factor, pg); showOrbit(); }
    else showTopZoom(renderer.zoom_top(1 / factor, px, py, pg));
  }, { passive: false });
  c.addEventListener('dblclick', (e) => {
    const { renderer, pg } = app;
    if (!renderer) return;
    const [px, py] = canvasPx(c, e);
    if (renderer.view_at(px, py) !== '3d') return;
    if (renderer.set_pivot_at(px, py, pg) !== 'none') showOrbit();
  });
  c.addEventListener('pointerdown', (e) => {
    const { renderer, pg } = app;
    if (!renderer) return;
    const [px, py] = canvasPx(c, e);
    const view = renderer.view_at(px, py);
    if (view === '3d') {
      pointers.set(e.pointerId, record(e, '3d'));
      capture(e);
      const plain = e.button === 0 && !e.shiftKey && inView('3d').length === 1;
      if (plain && renderer.bike_at(px, py, pg)) { pushing = e.pointerId; push(pointers.get(e.pointerId)); }
      return;
    }
    if (view !== 'top') return;
    if (inView('top').length === 0) {
      const p = mapPoint(e);
      if (p && app.editor.press(p)) { capture(e); return; } // an item: the editor drags it
    }
    pointers.set(e.pointerId, record(e, 'top'));
    capture(e);
  });
  c.addEventListener('pointermove', (e) => {
    const q = pointers.get(e.pointerId);
    if (!q) {
      if (app.editor.dragging()) moveTop(e, null, null, null);
      return;
    }
    if (!app.renderer) return;
    const prev = new Map([...pointers].map(([k, v]) => [k, { ...v }]));
    const p = record(e, q.view);
    pointers.set(e.pointerId, p);
    if (q.view === '3d') move3d(e, p, q, prev);
    else moveTop(e, p, q, prev);
  });
  const release = (e) => {
    if (pushing === e.pointerId) { pushing = null; app.pg.set_push_force_n(0); }
    if (pointers.delete(e.pointerId)) return;
    app.editor.release();
  };
  c.addEventListener('pointerup', release);
  c.addEventListener('pointercancel', release);
}
