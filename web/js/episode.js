// The episode in the page: whether it plays and how fast, its readout
// (the core's state, read after every change), the trace the plots draw,
// stepping and turbo.

import { $, showError } from './dom.js';

const deg = (r) => (r * 180 / Math.PI).toFixed(1) + '°';

// The HUD's force gauge: full scale, N (the hand's strongest push; scenario
// II's σ is 10 N).
const GAUGE_FULL_N = 60;

/** The HUD's gauge: a bar from the middle toward the side the force pushes
 * (the bike's right to the right), and its size in a fixed-width slot. */
function showForceGauge(f) {
  const share = Math.min(1, Math.abs(f) / GAUGE_FULL_N) * 50;
  const bar = $('ro-force-bar');
  bar.style.left = `${f >= 0 ? 50 : 50 - share}%`;
  bar.style.width = `${share}%`;
  // Figure spaces pad the number to one width (the HUD's digits are tabular).
  $('ro-force-n').textContent = `${f >= 0 ? '→' : '←'} ${Math.abs(f).toFixed(1).padStart(4, '\u2007')} N`;
  $('ro-force').title = `the lateral force on the bike this step: ${Math.abs(f).toFixed(1)} N to the ${f >= 0 ? 'right' : 'left'} (the magenta arrow)`;
}

export class Episode {
  /** `app` gives the Playground (`app.pg`), the backend's name and the frame loop. */
  constructor(app) {
    this.app = app;
    this.playing = true;
    this.speed = 1;
    /** The last `Playground.state()` (with `backend` added). */
    this.state = {};
    /** Trace samples since the episode started (`Playground.trace_since`). */
    this.trace = [];
    /** The last turbo run: steps, wall and simulated time, real-time factor. */
    this.lastTurbo = null;
  }

  /** The seed box's value as the core's u64. */
  seed() { return BigInt(Math.max(0, Math.floor(Number($('seed').value) || 0))); }

  /** Forget the trace (the core starts a new one with the next episode). */
  clearTrace() { this.trace = []; }

  /** A new episode with the seed box's seed. */
  reset() {
    this.app.pg.reset(this.seed());
    this.trace = [];
    this.app.loop.restart();
    this.read();
  }

  /** Reads the core's state and the new trace samples; updates the readout. */
  read() {
    this.state = this.app.pg.state();
    this.state.backend = this.app.backend;
    for (const r of this.app.pg.trace_since(this.trace.length)) this.trace.push(r);
    this.updateReadout();
    // A reset or a step ends a replay in the core; a replay still shown keeps the HUD.
    this.app.replay?.sync();
    return this.state;
  }

  /** Something still drives: the episode, or the ghost beside it. */
  running() { return !this.state.done || (this.state.ghost && !this.state.ghost.done); }

  /** A step the core refuses (an environment error) stops the run and says
   * why, instead of being dropped. */
  failed(e) {
    this.playing = false;
    showError('controller-error', `the simulation stopped: ${e}`);
  }

  /** Up to `n` steps now; returns the steps taken. */
  step(n) {
    let k = 0;
    try { k = this.app.pg.step(n); } catch (e) { this.failed(e); }
    this.read();
    return k;
  }

  /** Runs to the end without drawing, timed. */
  turbo() {
    const pg = this.app.pg;
    const t = performance.now();
    let steps = 0;
    try { steps = pg.run(); } catch (e) { this.failed(e); }
    const wall = (performance.now() - t) / 1000;
    this.read();
    // A finished episode has nothing left to run: say so, not "Infinity×".
    this.lastTurbo = { steps, wall_s: wall, sim_s: this.state.t_s, realtime_factor: steps > 0 && wall > 0 ? (steps * pg.control_dt_s()) / wall : null };
    $('controller-note').textContent = steps === 0
      ? 'turbo: the episode is over; Reset (or Play) starts a new one'
      : `turbo: ${steps} steps in ${(wall * 1000).toFixed(1)} ms — ${this.lastTurbo.realtime_factor === null ? 'too fast to time' : `${this.lastTurbo.realtime_factor.toFixed(0)}× real time`}`;
    return this.lastTurbo;
  }

  /** The panel's readout and the view's HUD from the last state. */
  updateReadout() {
    const state = this.state;
    $('r-dist').textContent = `${state.distance_m.toFixed(2)} m (max ${state.max_distance_m.toFixed(2)})`;
    $('r-time').textContent = `${state.t_s.toFixed(2)} / ${state.time_limit_s.toFixed(0)} s`;
    const term = state.termination || 'running';
    $('r-term').textContent = term;
    $('r-reward').textContent = state.reward.toFixed(3);
    $('r-return').textContent = state.episode_return.toFixed(2);
    $('r-speed').textContent = `${state.speed_mps.toFixed(2)} m/s`;
    $('r-lean').textContent = deg(state.lean_rad);
    $('r-steer').textContent = deg(state.steer_rad);
    // The lateral force this step (scenario II's, a hand's push), and
    // which way it pushes; the HUD's gauge keeps its place as it flips.
    const f = state.lateral_force_n;
    const forced = state.scenario === 'force' || f !== 0;
    $('r-force-label').hidden = $('r-force').hidden = $('ro-force').hidden = !forced;
    if (forced) {
      $('r-force').textContent = `${Math.abs(f).toFixed(1)} N ${f >= 0 ? 'to the right' : 'to the left'}`;
      showForceGauge(f);
    }
    const g = state.ghost;
    $('r-ghost-label').hidden = $('r-ghost').hidden = !g;
    if (g) $('r-ghost').textContent = `${g.controller}: ${g.distance_m.toFixed(1)} m, ${g.termination || 'running'}`;
    // A baseline's plan: its gain, and the planner's message when it found no path.
    const planned = state.k_rid_deg_per_m !== null && state.k_rid_deg_per_m !== undefined;
    $('r-plan-label').hidden = $('r-plan').hidden = !planned;
    if (planned) {
      $('r-plan').textContent = state.plan_error || `path found; K_rid ${state.k_rid_deg_per_m}°/m`;
      $('r-plan').className = state.plan_error ? 'plan-error' : '';
    }
    $('ro-dist').textContent = state.distance_m.toFixed(1);
    $('ro-time').textContent = state.t_s.toFixed(2);
    const el = $('ro-term');
    el.textContent = term.replace('_', ' ');
    el.className = 'term' + (state.completed ? ' finished' : term === 'running' ? '' : ' bad');
    $('play').textContent = this.playing && this.running() ? '❚❚ Pause' : '▶ Play';
  }
}
