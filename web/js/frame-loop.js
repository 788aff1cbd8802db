// The frame loop. The simulation runs by wall time, however fast frames are
// drawn: each frame takes as many 40 ms control steps as the wall time
// since the last one asks (× the speed), within a compute budget. Past the
// budget it says so on the view ("can't keep up") rather than fall behind
// silently. It also keeps the statistics `frameStats()` reports and the
// HUD's rate readout.

import { $ } from './dom.js';

const SIM_BUDGET_MS = 35;        // compute a frame may spend stepping
const MAX_CATCH_UP_S = 1.0;      // wall time one frame catches up (a tab back from the background does not run minutes)
const LAG_FRAMES = 3;            // frames over budget in a row before the note shows
const MAX_STEPS_A_CALL = 16;     // steps asked of the core at a time (so the budget is checked between)
const FRAME_LOG_MAX = 100000;    // frames logged before the statistics start anew

// Frame-loop statistics since the last frameStats(true): what a 60 fps
// check needs (intervals between frames, work per frame, steps simulated).
const newFrameLog = () => ({ since: performance.now(), intervalsMs: [], workMs: [], steps: 0, simS: 0, partsMs: { simulate: 0, draw3d: 0, plots: 0 } });

export class FrameLoop {
  /** `app` gives the Playground, the renderer, the episode, the plots and
   * the grid inset; `t0` is when the page started (ms, for the first frame's time). */
  constructor(app, t0) {
    this.app = app;
    this.t0 = t0;
    this.acc = 0;                // simulated time owed, s
    this.lastFrame = 0;
    this.endedAt = null;         // wall time (ms) the view first saw the episode over
    this.lagFrames = 0;
    this.firstFrameMs = null;
    this.log = newFrameLog();
    this.rate = { since: 0, frames: 0, simS: 0 };
  }

  /** A new episode: nothing owed, no fall under way. */
  restart() {
    this.acc = 0;
    this.endedAt = null;
  }

  start() { requestAnimationFrame((now) => this.frame(now)); }

  resizeCanvas() {
    const c = $('view');
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(c.clientWidth * dpr)), h = Math.max(1, Math.round(c.clientHeight * dpr));
    if (c.width !== w || c.height !== h) { c.width = w; c.height = h; }
    if (this.app.renderer) this.app.renderer.resize(w, h);
  }

  draw() {
    const { pg, renderer, episode } = this.app;
    const t = performance.now();
    this.resizeCanvas();
    if (renderer) {
      // A fall is drawn from the moment the view first sees the episode over.
      const state = episode.state;
      const falling = state.done && state.ended_in_fall;
      if (falling && this.endedAt === null) this.endedAt = t;
      if (!state.done) this.endedAt = null;
      renderer.set_fall_s(falling ? (t - this.endedAt) / 1000 : 0);
      try { renderer.draw(pg); } catch (e) { console.warn('draw failed', e); }
    }
    const t3d = performance.now();
    this.app.plots.draw();
    this.app.gridInset.draw(() => pg.grid_classes());
    this.log.partsMs.draw3d += t3d - t;
    this.log.partsMs.plots += performance.now() - t3d;
    if (this.firstFrameMs === null) {
      this.firstFrameMs = performance.now() - this.t0;
      document.body.dataset.ready = '1';
    }
  }

  // The HUD's rate readout: frames drawn and simulated time over the last
  // second of wall time.
  updateRate(now, simulatedS) {
    const rate = this.rate;
    if (!rate.since) rate.since = now;
    rate.frames += 1;
    rate.simS += simulatedS;
    const wallS = (now - rate.since) / 1000;
    if (wallS < 1) return;
    const fps = rate.frames / wallS, rt = rate.simS / wallS;
    const { episode } = this.app;
    $('ro-rate').textContent = `${fps.toFixed(0)} fps · ${episode.playing && episode.running() ? `${rt.toFixed(rt < 10 ? 2 : 0)}× real time` : 'paused'}`;
    Object.assign(rate, { since: now, frames: 0, simS: 0 });
  }

  frame(now) {
    const { pg, episode } = this.app;
    const log = this.log;
    const work0 = performance.now();
    const dt = this.lastFrame ? Math.min(MAX_CATCH_UP_S, (now - this.lastFrame) / 1000) : 0;
    if (this.lastFrame) log.intervalsMs.push(now - this.lastFrame);
    this.lastFrame = now;
    let over = false;
    const simBefore = log.simS;
    // Replays: Play goes on from the present; a replay playing moves on.
    const replay = this.app.replay;
    if (replay?.active && episode.playing) replay.live();
    replay?.advance(dt);
    if (episode.playing && episode.running()) {
      this.acc += dt * episode.speed;
      const dtc = pg.control_dt_s();
      const ts = performance.now();
      let k = 0;
      try {
        // Chunks of steps until the wall time is caught up or the budget spent.
        while (this.acc >= dtc && performance.now() - ts < SIM_BUDGET_MS) {
          const want = Math.min(Math.floor(this.acc / dtc), MAX_STEPS_A_CALL);
          const got = pg.step(want);
          k += got;
          this.acc -= want * dtc;
          if (got < want) { this.acc = 0; break; } // the episode ended
        }
      } catch (e) { episode.failed(e); this.acc = 0; }
      over = this.acc >= dtc;
      // What the budget could not run is dropped, not owed: the simulation
      // goes on from here at the speed it can keep.
      if (over) this.acc = 0;
      log.partsMs.simulate += performance.now() - ts;
      log.steps += k;
      log.simS += k * dtc;
      if (k > 0 || over) episode.read();
    }
    this.updateRate(now, log.simS - simBefore);
    this.lagFrames = over ? this.lagFrames + 1 : 0;
    const lag = $('lag-note');
    if (lag) lag.hidden = this.lagFrames < LAG_FRAMES;
    this.draw();
    log.workMs.push(performance.now() - work0);
    if (log.workMs.length > FRAME_LOG_MAX) this.stats(true);
    requestAnimationFrame((t) => this.frame(t));
  }

  /** The frame loop's statistics since the last reset (`reset`: start anew). */
  stats(reset = false) {
    const { intervalsMs: iv, workMs: wk } = this.log;
    const sorted = [...iv].sort((a, b) => a - b);
    const pct = (q) => (sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] : null);
    const wallS = (performance.now() - this.log.since) / 1000;
    const mean = (a) => (a.length ? a.reduce((x, y) => x + y, 0) / a.length : null);
    const out = {
      frames: iv.length,
      wall_s: wallS,
      fps: iv.length / Math.max(wallS, 1e-9),
      frame_interval_ms: { mean: mean(iv), p50: pct(0.5), p95: pct(0.95), max: sorted.length ? sorted[sorted.length - 1] : null },
      frames_over_20ms: iv.filter((x) => x > 20).length,
      work_per_frame_ms: { mean: mean(wk), max: wk.reduce((x, y) => Math.max(x, y), 0) },
      // Where the work goes, ms per frame: stepping (with the readout), the
      // 3D views (mesh, buffer writes, draw calls), the 2D plots.
      work_parts_ms: Object.fromEntries(Object.entries(this.log.partsMs).map(([k, v]) => [k, v / Math.max(1, wk.length)])),
      steps: this.log.steps,
      sim_s: this.log.simS,
      sim_per_wall: this.log.simS / Math.max(wallS, 1e-9),
    };
    if (reset) this.log = newFrameLog();
    return out;
  }
}
