// "Teach it this runway": the current TD3 actor fine-tuned on the runway
// as it is now (edits included), in a Web Worker (../teach-worker.js:
// sttw-train's fine-tune, the loop of `sttw train`), starting from the
// committed model's critics (models/td3_critics.bin, made by
// `sttw critics`). A learning curve of each episode's noise-free distance
// (and the noisy training run's), pause, an ETA from the episodes timed so
// far, and at the end "Drive it" (the page drives with the taught actor)
// and "Download ONNX" (a file `sttw eval --policy` loads).

import { $, showError } from './dom.js';

/** The committed model's critics under models/ (see models/README.md). */
export const CRITICS = 'td3_critics.bin';

/** Episodes of critic-only warm-up when no critics file is served: fresh
 * critics first learn the actor's Q before the actor follows them. */
const FRESH_CRITIC_WARMUP_EPISODES = 3;

/** Episodes the ETA averages over (the recent ones: the replay, and so an
 * update's cost, is steady after the first). */
const ETA_WINDOW = 5;

const fmtTime = (s) => (s >= 90 ? `${Math.floor(s / 60)} min ${Math.round(s % 60)} s` : `${Math.round(s)} s`);

export class Teach {
  /** `app` gives the Playground, the actors, the controllers and the episode. */
  constructor(app) {
    this.app = app;
    this.worker = null;
    /** {before, episodes: [FineTuneEpisode], params, terrain} of the current or last fine-tune. */
    this.run = null;
    /** The taught actor's ONNX bytes, once a fine-tune has ended. */
    this.onnx = null;
    this.paused = false;
    this.critics = undefined;
    this.listeners = [];
  }

  bind() {
    $('teach-start').addEventListener('click', () => this.start());
    $('teach-pause').addEventListener('click', () => this.togglePause());
    $('teach-stop').addEventListener('click', () => this.stop());
    $('teach-drive').addEventListener('click', () => this.drive());
    $('teach-download').addEventListener('click', () => this.download());
  }

  /** The committed model's critics, fetched once (null when not served). */
  async loadCritics() {
    if (this.critics !== undefined) return this.critics;
    try {
      const r = await fetch(`models/${CRITICS}`);
      this.critics = r.ok ? new Uint8Array(await r.arrayBuffer()) : null;
    } catch (_) { this.critics = null; }
    return this.critics;
  }

  setRunning(running) {
    $('teach-start').disabled = running;
    $('teach-pause').disabled = !running;
    $('teach-stop').disabled = !running;
    $('teach-episodes').disabled = running;
    $('teach-drive').disabled = running || !this.onnx;
    $('teach-download').disabled = running || !this.onnx;
  }

  /** Starts a fine-tune of the actor driving now on the runway shown now. */
  async start() {
    const { pg, actors } = this.app;
    showError('teach-error', '');
    if (!actors.bytes) { showError('teach-error', 'no TD3 actor is loaded: load one (the committed model, or a file) to teach'); return; }
    const episodes = Math.floor(Number($('teach-episodes').value));
    if (!(episodes >= 1 && episodes <= 1000)) { showError('teach-error', `episodes: ${$('teach-episodes').value} is not a whole number from 1 to 1000`); return; }
    const critics = await this.loadCritics();
    const params = { episodes, actor_frozen_episodes: critics ? 0 : Math.min(FRESH_CRITIC_WARMUP_EPISODES, episodes) };
    const terrain = this.app.episode.state.terrain || 'this runway';
    this.run = { before: null, episodes: [], params, terrain, startedMs: performance.now(), critics: !!critics };
    this.onnx = null;
    this.paused = false;
    $('teach-pause').textContent = '❚❚ Pause';
    $('teach-critics').textContent = critics
      ? `critics: the committed model's (models/${CRITICS})`
      : `critics: fresh (models/${CRITICS} is not served): the first ${params.actor_frozen_episodes} episodes train them alone`;
    if (!this.worker) this.worker = new Worker(new URL('../teach-worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = ({ data }) => this.onMessage(data);
    this.setRunning(true);
    $('teach-status').textContent = 'starting…';
    this.draw();
    this.worker.postMessage({ cmd: 'start', terrainJson: pg.terrain_json(), actor: actors.bytes, critics, params });
  }

  onMessage(data) {
    const run = this.run;
    if (data.error) {
      showError('teach-error', `teaching stopped: ${data.error}`);
      this.setRunning(false);
      $('teach-status').textContent = '';
    } else if (data.started) {
      run.params = data.started;
      run.before = data.before;
      run.firstMs = performance.now();
      $('teach-status').textContent = `episode 1 / ${run.params.episodes} running (the ETA comes after it)…`;
    } else if (data.episode) {
      run.episodes.push(data.episode);
      run.lastMs = performance.now();
      $('teach-status').textContent = this.progressText();
    } else if (data.paused) {
      $('teach-status').textContent = `${this.progressText()} — pausing after this episode`;
    } else if (data.resumed) {
      $('teach-status').textContent = this.progressText();
    } else if (data.done) {
      this.onnx = data.onnx;
      this.setRunning(false);
      const last = run.episodes[run.episodes.length - 1];
      $('teach-status').textContent = last
        ? `done: ${data.episodes} episodes, ${last.updates} updates in ${fmtTime(last.wall_time_s)}; the actor moved ${(100 * last.actor_change).toFixed(3)} % (‖Δθ‖/‖θ‖). Noise-free: ${run.before.distance_m.toFixed(1)} m (${run.before.termination}) before, ${last.eval_distance_m.toFixed(1)} m (${last.eval_termination}) now.`
        : 'stopped before the first episode ended: the actor is unchanged';
    }
    this.draw();
    for (const f of this.listeners) f(data);
  }

  /** "episode k / N, … updates/s, ≈ … left". */
  progressText() {
    const run = this.run;
    const eps = run.episodes;
    if (!eps.length) return `episode 1 / ${run.params.episodes} running…`;
    const last = eps[eps.length - 1];
    const k = Math.max(0, eps.length - ETA_WINDOW);
    const span = eps.slice(k);
    const t0 = k === 0 ? 0 : eps[k - 1].wall_time_s;
    const u0 = k === 0 ? 0 : eps[k - 1].updates;
    const perEpisodeS = (last.wall_time_s - t0) / span.length;
    const upd = last.update_wall_s > 0 ? (last.updates - u0) / (last.wall_time_s - t0) : 0;
    const left = run.params.episodes - eps.length;
    const frozen = last.actor_frozen ? ' (critics only)' : '';
    return `episode ${eps.length} / ${run.params.episodes}${frozen}: ${upd.toFixed(1)} updates/s, ≈ ${fmtTime(left * perEpisodeS)} left; noise-free ${last.eval_distance_m.toFixed(1)} m`;
  }

  togglePause() {
    if (!this.worker || !this.run) return;
    this.paused = !this.paused;
    this.worker.postMessage({ cmd: this.paused ? 'pause' : 'resume' });
    $('teach-pause').textContent = this.paused ? '▶ Resume' : '❚❚ Pause';
  }

  /** Ends the fine-tune after the running episode, keeping what it learnt. */
  stop() {
    if (!this.worker || !this.run) return;
    this.worker.postMessage({ cmd: 'stop' });
    $('teach-status').textContent = `${this.progressText()} — stopping after this episode`;
  }

  label() {
    return `taught on “${this.run.terrain}” (${this.run.episodes.length} episodes)`;
  }

  /** The page drives with the taught actor, from the start. */
  async drive() {
    if (!this.onnx) return false;
    const { actors, controllers, episode } = this.app;
    const ok = await actors.load(this.onnx, this.label());
    if (ok) { controllers.set(controllers.actorDriven); episode.reset(); }
    return ok;
  }

  /** The taught actor as a file (`sttw eval --policy FILE` loads it). */
  download() {
    if (!this.onnx) return;
    const url = URL.createObjectURL(new Blob([this.onnx], { type: 'application/octet-stream' }));
    const a = document.createElement('a');
    a.href = url;
    a.download = `td3_actor-taught-${String(this.run.terrain).replace(/[^A-Za-z0-9_-]+/g, '_')}.onnx`;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 0);
  }

  /** The learning curve: each episode's noise-free distance (solid) and
   * its training run with exploration noise (dots), the untaught actor's
   * noise-free distance as episode 0. */
  draw() {
    const c = $('teach-curve');
    const ctx = c.getContext('2d');
    const w = c.width, h = c.height;
    const css = getComputedStyle(document.body);
    ctx.clearRect(0, 0, w, h);
    const run = this.run;
    const pad = { l: 34, r: 6, t: 8, b: 18 };
    const eps = run ? run.episodes : [];
    const n = run ? run.params.episodes : 1;
    const evalPts = run && run.before ? [[0, run.before.distance_m], ...eps.map((e) => [e.episode, e.eval_distance_m])] : [];
    const trainPts = eps.map((e) => [e.episode, e.train_distance_m]);
    const ymax = Math.max(10, ...evalPts.map((p) => p[1]), ...trainPts.map((p) => p[1])) * 1.05;
    const X = (e) => pad.l + (w - pad.l - pad.r) * (e / Math.max(1, n));
    const Y = (d) => h - pad.b - (h - pad.t - pad.b) * (d / ymax);
    ctx.strokeStyle = css.getPropertyValue('--line') || '#444';
    ctx.fillStyle = css.getPropertyValue('--muted') || '#999';
    ctx.font = '10px sans-serif';
    ctx.beginPath(); ctx.moveTo(pad.l, pad.t); ctx.lineTo(pad.l, h - pad.b); ctx.lineTo(w - pad.r, h - pad.b); ctx.stroke();
    ctx.fillText(`${ymax.toFixed(0)} m`, 2, pad.t + 8);
    ctx.fillText('0', pad.l - 10, h - pad.b);
    ctx.fillText('episode', w - pad.r - 40, h - 4);
    ctx.fillText(String(n), X(n) - 12, h - pad.b + 11);
    ctx.fillStyle = '#7aa7ff';
    for (const [e, d] of trainPts) ctx.fillRect(X(e) - 1.5, Y(d) - 1.5, 3, 3);
    ctx.strokeStyle = '#6bd68a';
    ctx.lineWidth = 2;
    ctx.beginPath();
    evalPts.forEach(([e, d], i) => (i ? ctx.lineTo(X(e), Y(d)) : ctx.moveTo(X(e), Y(d))));
    ctx.stroke();
    ctx.lineWidth = 1;
  }
}
