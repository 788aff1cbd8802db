// The plots under the view: the Fig. 8 panels (steer, roll, yaw, torque)
// and speed, reward and scenario II's force, with a time cursor across all
// of them. They wrap into rows on a narrow canvas.

// The narrowest a plot may be before the grid wraps to more rows, and the
// height of one row of plots (CSS px).
const PLOT_MIN_W_PX = 190;
const PLOT_ROW_H_PX = 120;

const PLOTS = [
  { title: 'steer angle (°)', key: 'steer_rad', scale: 180 / Math.PI, colour: '#f99b1c' },
  { title: 'roll (°)', key: 'roll_rad', scale: 180 / Math.PI, colour: '#5ab0ff' },
  { title: 'yaw (°)', key: 'yaw_rad', scale: 180 / Math.PI, colour: '#3ddc84' },
  { title: 'steer torque (N·m)', key: 'torque_nm', scale: 1, colour: '#ff6b61' },
  { title: 'speed (m/s)', key: 'speed_mps', scale: 1, colour: '#c7d2e0' },
  { title: 'reward', key: 'reward', scale: 1, colour: '#e6d74a' },
  { title: 'lateral force (N)', key: 'lateral_force_n', scale: 1, colour: '#ff40ff' },
];

/** The plots' grid on a W px wide canvas: as many columns as fit at
 * PLOT_MIN_W_PX, the rest in rows below (so labels never overlap). */
function plotGrid(W) {
  const cols = Math.max(1, Math.min(PLOTS.length, Math.floor(W / PLOT_MIN_W_PX)));
  return { cols, rows: Math.ceil(PLOTS.length / cols) };
}

// Space between the time cursor's line and its label, CSS px.
const CURSOR_LABEL_GAP_PX = 6;

export class Plots {
  /** Draws `episode`'s trace (its `trace` and `state.time_limit_s`) into
   * `canvas`; `dtS()` is the control period. */
  constructor(canvas, episode, dtS) {
    this.canvas = canvas;
    this.episode = episode;
    this.dtS = dtS;
    /** The time cursor across the plots (s), null: none. */
    this.cursorT = null;
    /** Where each plot is drawn (CSS px), for the cursor and tests. */
    this.rects = [];
    /** Called with the time (s) a press or drag on the plots puts the
     * cursor at: the page replays that instant (js/replay.js). */
    this.onScrub = null;
    /** Whether the cursor is held where a replay shows (hovering leaves it there). */
    this.pinned = () => false;
    /** The plot a drag started on (its time axis is the drag's), null: no drag. */
    this.dragRect = null;
  }

  timeLimitS() { return Math.max(this.episode.state.time_limit_s || 10, 1); }

  /** The trace sample nearest time t (s). */
  sampleAt(t) {
    const trace = this.episode.trace;
    if (!trace.length) return null;
    const i = Math.max(0, Math.min(trace.length - 1, Math.round(t / this.dtS())));
    return trace[i];
  }

  draw() {
    const c = this.canvas;
    const trace = this.episode.trace;
    const dpr = window.devicePixelRatio || 1;
    const { cols, rows } = plotGrid(c.clientWidth);
    const wantH = `${rows * PLOT_ROW_H_PX}px`;
    if (c.style.height !== wantH) c.style.height = wantH;
    const w = Math.round(c.clientWidth * dpr), h = Math.round(c.clientHeight * dpr);
    if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
    const g = c.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    const W = c.clientWidth, H = c.clientHeight;
    g.clearRect(0, 0, W, H);
    const tMax = this.timeLimitS();
    const pw = W / cols, ph = H / rows;
    g.font = '11px system-ui, sans-serif';
    const cursor = this.cursorT === null ? null : this.sampleAt(this.cursorT);
    this.rects = [];
    PLOTS.forEach((p, k) => {
      const cx = k % cols, cy = Math.floor(k / cols);
      const x0 = cx * pw + 40, x1 = (cx + 1) * pw - 10, y0 = cy * ph + 18, y1 = (cy + 1) * ph - 20;
      this.rects.push({ key: p.key, x0, x1, y0, y1 });
      let lo = -0.05, hi = 0.05;
      for (const r of trace) { const v = r[p.key] * p.scale; if (v < lo) lo = v; if (v > hi) hi = v; }
      const pad = (hi - lo) * 0.1; lo -= pad; hi += pad;
      const X = (t) => x0 + (t / tMax) * (x1 - x0);
      const Y = (v) => y1 - ((v - lo) / (hi - lo)) * (y1 - y0);
      g.fillStyle = '#8b95a5'; g.fillText(p.title, x0, y0 - 6);
      g.strokeStyle = '#2a313c'; g.lineWidth = 1;
      g.strokeRect(x0, y0, x1 - x0, y1 - y0);
      g.beginPath(); g.moveTo(x0, Y(0)); g.lineTo(x1, Y(0)); g.stroke();
      g.fillText(hi.toPrecision(2), x0 - 36, y0 + 8); g.fillText(lo.toPrecision(2), x0 - 36, y1);
      g.fillText('0', x0 - 4, y1 + 13); g.fillText(`${tMax.toFixed(0)} s`, x1 - 22, y1 + 13);
      g.strokeStyle = p.colour; g.lineWidth = 1.6; g.beginPath();
      trace.forEach((r, i) => { const px = X(r.t_s), py = Y(r[p.key] * p.scale); if (i) g.lineTo(px, py); else g.moveTo(px, py); });
      g.stroke();
      if (cursor) {
        // The time cursor: one vertical line through every plot, with the value there.
        const px = X(cursor.t_s);
        g.strokeStyle = '#ffffff'; g.lineWidth = 1; g.setLineDash([3, 3]);
        g.beginPath(); g.moveTo(px, y0); g.lineTo(px, y1); g.stroke(); g.setLineDash([]);
        const label = `${(cursor[p.key] * p.scale).toPrecision(3)} @ ${cursor.t_s.toFixed(2)} s`;
        // Beside the line, never across it: to its right where the label
        // fits, else to its left (near the end of the run).
        const lw = g.measureText(label).width;
        const lx = px + CURSOR_LABEL_GAP_PX + lw <= x1 ? px + CURSOR_LABEL_GAP_PX : px - CURSOR_LABEL_GAP_PX - lw;
        g.fillStyle = '#ffffff';
        g.fillText(label, lx, y0 + 11);
        this.rects[k].cursor = { x: px, label_x0: lx, label_x1: lx + lw };
      }
    });
  }

  /** The cursor at time t (s; null hides it, undefined keeps it): the
   * value of every plot there. */
  cursor(t) {
    if (t !== undefined) this.cursorT = t;
    t = this.cursorT;
    this.draw();
    const r = t === null ? null : this.sampleAt(t);
    return r && { t_s: r.t_s, values: Object.fromEntries(PLOTS.map((p) => [p.key, r[p.key] * p.scale])) };
  }

  /** Where each plot is drawn now (CSS px), drawn afresh. */
  layout() {
    this.draw();
    return this.rects.map((r) => ({ ...r }));
  }

  /** Hovering a plot moves the cursor to the time under the pointer;
   * pressing or dragging on one scrubs: `onScrub` gets the time, kept
   * within the recorded run, and the cursor stays there. */
  bind() {
    const c = this.canvas;
    const local = (e) => { const b = c.getBoundingClientRect(); return { x: e.clientX - b.left, y: e.clientY - b.top }; };
    const rectAt = ({ x, y }) => this.rects.find((q) => x >= q.x0 - 40 && x <= q.x1 + 10 && y >= q.y0 - 18 && y <= q.y1 + 20);
    const timeIn = (rect, { x }) => {
      const tMax = this.timeLimitS();
      return Math.max(0, Math.min(tMax, ((x - rect.x0) / (rect.x1 - rect.x0)) * tMax));
    };
    const recordedS = () => { const tr = this.episode.trace; return tr.length ? tr[tr.length - 1].t_s : 0; };
    const scrub = (e) => this.onScrub?.(Math.min(timeIn(this.dragRect, local(e)), recordedS()));
    c.addEventListener('pointerdown', (e) => {
      const rect = rectAt(local(e));
      if (!rect || !this.onScrub || e.button !== 0) return;
      this.dragRect = rect;
      c.setPointerCapture?.(e.pointerId);
      scrub(e);
    });
    c.addEventListener('pointermove', (e) => {
      if (this.dragRect) { scrub(e); return; }
      if (this.pinned()) return;
      const p = local(e), rect = rectAt(p);
      this.cursorT = rect ? timeIn(rect, p) : null;
    });
    const release = () => { this.dragRect = null; };
    c.addEventListener('pointerup', release);
    c.addEventListener('pointercancel', release);
    c.addEventListener('pointerleave', () => { if (!this.dragRect && !this.pinned()) this.cursorT = null; });
  }
}
