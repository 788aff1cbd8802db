// Replays: the episode the page ran, shown again at any instant in the 3D
// and top views. The core records a frame every step (the page session's
// replay record, crate/render/src/page_session.rs); this shows one of them
// (`Playground.set_replay_step`), keeps the plots' time cursor on it, plays
// the record through at the episode's speed, and goes back to the present.
// Dragging the plots' cursor (js/plots.js) scrubs through it.

import { $ } from './dom.js';

export class Replay {
  /** `app` gives the Playground, the episode and the plots. */
  constructor(app) {
    this.app = app;
    /** The core's `replay_state()` while a recorded step is shown, else null. */
    this.state = null;
    /** Playing the record through (the frame loop advances it). */
    this.playing = false;
    /** Where the playing replay is, s (between steps: the frame loop's time). */
    this.tS = 0;
  }

  get active() { return this.state !== null; }

  dtS() { return this.app.pg.control_dt_s(); }

  /** The last recorded instant, s. */
  endS() { return Math.max(0, this.app.pg.recorded_steps() - 1) * this.dtS(); }

  bind() {
    $('replay').onclick = () => (this.playing ? this.pause() : this.play(!this.active || this.tS >= this.endS()));
    $('replay-live').onclick = () => this.live();
    this.show();
  }

  /** Shows the recorded instant nearest `tS` (s) in the views; the live
   * episode pauses. Returns what is shown (null: nothing recorded). */
  at(tS) {
    const { pg, episode, plots } = this.app;
    if (pg.recorded_steps() === 0) return null;
    if (episode.playing) { episode.playing = false; episode.updateReadout(); }
    pg.set_replay_step(Math.max(0, Math.round(tS / this.dtS())));
    this.state = pg.replay_state();
    this.tS = Math.max(0, Math.min(tS, this.endS()));
    plots.cursorT = this.state.t_s;
    this.show();
    return this.state;
  }

  /** Plays the record through, from its start or from the instant shown. */
  play(fromStart = true) {
    if (!this.at(fromStart ? 0 : this.tS)) return;
    this.playing = true;
    this.show();
  }

  pause() { this.playing = false; this.show(); }

  /** The frame loop's hook, each frame: `dtS` of wall time went by. */
  advance(dtS) {
    if (!this.playing) return;
    const end = this.endS();
    this.at(Math.min(end, this.tS + dtS * this.app.episode.speed));
    if (this.tS >= end) this.pause();
  }

  /** The views show the present again. */
  live() {
    const { pg, episode, plots } = this.app;
    pg.set_replay_step(undefined);
    this.state = null;
    this.playing = false;
    plots.cursorT = null;
    episode.updateReadout();
    this.show();
  }

  /** After the core's episode changed (a reset, a step, another
   * controller): it ends a replay there; follow it here. */
  sync() {
    if (!this.active) return;
    if (this.app.pg.replay_step() === undefined) {
      this.state = null;
      this.playing = false;
      this.app.plots.cursorT = null;
    }
    this.show();
  }

  /** The replay row, and the HUD while a recorded step is shown. */
  show() {
    const s = this.state;
    $('replay').textContent = this.playing ? '❚❚ Pause replay' : '⟲ Replay';
    $('replay-live').hidden = !s;
    document.body.classList.toggle('replaying', !!s);
    if (!s) {
      $('replay-note').textContent = 'drag the plots to see any instant of the run again';
      return;
    }
    const end = s.termination ? ` · ${s.termination.replace('_', ' ')}` : '';
    $('replay-note').textContent = `replay: ${s.t_s.toFixed(2)} of ${this.endS().toFixed(2)} s (step ${s.step} of ${s.recorded - 1})${end}`;
    $('ro-time').textContent = s.t_s.toFixed(2);
    $('ro-dist').textContent = s.distance_m.toFixed(1);
    const term = $('ro-term');
    term.textContent = s.termination ? `replay · ${s.termination.replace('_', ' ')}` : 'replay';
    term.className = 'term replay';
  }
}
