// Pointers on the view's canvas: in the 3D view the mouse and fingers move
// the camera (drag orbits, right-drag or Shift pans, the wheel and a pinch
// zoom); in the top view a press picks an item and a drag moves it (the
// editor's).

import { $ } from './dom.js';

// The orbit camera's zoom per wheel notch (100 px of deltaY).
const ZOOM_PER_100PX = 1.15;

/** Canvas pixels (device px) of a pointer event. */
function canvasPx(c, e) {
  const r = c.getBoundingClientRect();
  return [(e.clientX - r.left) * (c.width / r.width), (e.clientY - r.top) * (c.height / r.height)];
}

/** Binds the canvas `$('view')` (call after the renderer replaced it) to
 * `app`'s renderer (the camera) and editor (the top view). */
export function bindView(app) {
  const c = $('view');
  const pointers = new Map(); // pointers down on the 3D view
  const mapPoint = (e) => {
    if (!app.renderer) return null;
    const [px, py] = canvasPx(c, e);
    return app.renderer.top_view_point(app.pg, px, py);
  };

  const cameraDrag = (e, prev) => {
    const { renderer, pg } = app;
    if (!renderer) return;
    const now = [...pointers.values()];
    if (now.length >= 2) {
      // Two fingers: pinch zooms, moving both pans.
      const [a, b] = now, [pa, pb] = [prev.get(now[0].id) || a, prev.get(now[1].id) || b];
      const d0 = Math.hypot(pa.x - pb.x, pa.y - pb.y), d1 = Math.hypot(a.x - b.x, a.y - b.y);
      if (d0 > 1 && d1 > 1) renderer.zoom(d0 / d1, pg);
      renderer.pan(((a.x + b.x) - (pa.x + pb.x)) / 2, ((a.y + b.y) - (pa.y + pb.y)) / 2, pg);
    } else {
      const p = pointers.get(e.pointerId), q = prev.get(e.pointerId);
      if (!p || !q) return;
      const panning = e.shiftKey || (e.buttons & 2) !== 0 || (e.buttons & 4) !== 0;
      if (panning) renderer.pan(p.x - q.x, p.y - q.y, pg);
      else renderer.orbit(p.x - q.x, p.y - q.y, pg);
    }
    $('camera').value = 'orbit';
  };

  c.addEventListener('contextmenu', (e) => e.preventDefault());
  c.addEventListener('wheel', (e) => {
    const { renderer, pg } = app;
    if (!renderer) return;
    const [px, py] = canvasPx(c, e);
    if (renderer.view_at(px, py) !== '3d') return;
    e.preventDefault();
    renderer.zoom(Math.pow(ZOOM_PER_100PX, e.deltaY / 100), pg);
    $('camera').value = 'orbit';
  }, { passive: false });
  c.addEventListener('pointerdown', (e) => {
    if (!app.renderer) return;
    const [px, py] = canvasPx(c, e);
    if (app.renderer.view_at(px, py) === '3d') {
      pointers.set(e.pointerId, { id: e.pointerId, x: e.clientX, y: e.clientY });
      try { c.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic pointer: nothing to capture */ }
      return;
    }
    const p = mapPoint(e);
    if (!p) return;
    if (app.editor.press(p)) {
      try { c.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic pointer */ }
    }
  });
  c.addEventListener('pointermove', (e) => {
    if (pointers.has(e.pointerId)) {
      const prev = new Map([...pointers].map(([k, v]) => [k, { ...v }]));
      pointers.set(e.pointerId, { id: e.pointerId, x: e.clientX, y: e.clientY });
      cameraDrag(e, prev);
      return;
    }
    if (!app.editor.dragging()) return;
    const r = c.getBoundingClientRect();
    app.editor.move(mapPoint(e), e.clientX - r.left, e.clientY - r.top, e.altKey);
  });
  const release = (e) => {
    if (pointers.delete(e.pointerId)) return;
    app.editor.release();
  };
  c.addEventListener('pointerup', release);
  c.addEventListener('pointercancel', release);
}
