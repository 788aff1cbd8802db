// "Evaluate this terrain": N seeded runs of every controller that can
// drive (the TD3 actor's when one is loaded) under each scenario, in a Web
// Worker (../eval-worker.js) so the page keeps drawing; it can be
// cancelled. A table of passes (a cell no seed changes ran once and says
// so), the failures marked on the top view; a cell opens to one row per
// seed, and a row replays that run in the page (js/replay.js).

import { $, showError } from './dom.js';

/** Text for a page element's attribute or content. */
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

export class Evaluation {
  /** `scenarios` is `Playground.scenarios()`; `app` gives the Playground,
   * the episode, the controller menus, the actor's bytes and the replay. */
  constructor(app, scenarios) {
    this.app = app;
    this.scenarios = scenarios;
    this.worker = null;
    this.seq = 0;
    /** The evaluation shown in the table (with the terrain it ran on). */
    this.last = null;
    /** The evaluation under way: {id, done, total, resolve}. */
    this.pending = null;
    /** The cell opened: {controller, scenario}. */
    this.opened = null;
    $('eval-cancel').onclick = () => this.cancel();
    $('eval-table').addEventListener('click', (e) => {
      const td = e.target.closest('td[data-controller]');
      if (td) this.openCell(td.dataset.controller, td.dataset.scenario);
    });
    $('eval-seeds').addEventListener('click', (e) => {
      const tr = e.target.closest('tr[data-seed]');
      if (tr && this.opened) this.replayRun(this.opened.controller, this.opened.scenario, tr.dataset.seed);
    });
  }

  /** Every controller of the core's registry that can drive now: the
   * actor's only while one is loaded. */
  defaultControllers() {
    const { pg, controllers } = this.app;
    return controllers.registry.filter((c) => !c.needs_actor || pg.has_actor()).map((c) => c.name);
  }

  /** Runs `runs` seeded episodes (seeds seed … seed + runs − 1) of each of
   * `controllers` (by default `defaultControllers()`) under each of
   * `scenarios`; resolves to the results shown, or `{cancelled}`. */
  run({ runs = Number($('eval-runs').value) || 25, seed = Number($('eval-seed').value) || 0, scenarios = this.scenarios.map((s) => s.name), controllers = null } = {}) {
    const { pg, actors } = this.app;
    if (this.pending) this.cancel();
    const names = controllers || this.defaultControllers();
    const jobs = names.flatMap((controller) => scenarios.map((scenario) => ({ controller, scenario })));
    if (!this.worker) this.worker = new Worker(new URL('../eval-worker.js', import.meta.url), { type: 'module' });
    const id = ++this.seq;
    const terrainJson = pg.terrain_json();
    $('eval-status').textContent = `running 0 / ${jobs.length}…`;
    $('evaluate').disabled = true;
    $('eval-cancel').hidden = false;
    return new Promise((resolve) => {
      this.pending = { id, done: 0, total: jobs.length, resolve };
      const finish = (out) => {
        this.pending = null;
        $('evaluate').disabled = false;
        $('eval-cancel').hidden = true;
        resolve(out);
      };
      this.worker.onmessage = ({ data }) => {
        if (data.id !== id || !this.pending) return;
        if (data.progress) { this.pending.done = data.progress; $('eval-status').textContent = `running ${data.progress} / ${data.total}…`; return; }
        if (data.error) {
          $('eval-status').textContent = `evaluation failed: ${data.error}`;
          finish({ error: data.error });
          return;
        }
        this.last = { runs, seed, scenarios, controllers: names, results: data.results, terrain: this.app.episode.state.terrain, terrainJson };
        this.opened = null;
        this.show(this.last);
        finish(this.last);
      };
      this.worker.postMessage({ id, terrainJson, actor: actors.bytes, jobs, runs, seed });
    });
  }

  /** Stops the evaluation under way (the worker is ended mid-run; the
   * next one starts a new worker); the table shown before stays. */
  cancel() {
    const p = this.pending;
    if (!p) return;
    this.worker.terminate();
    this.worker = null;
    this.pending = null;
    $('evaluate').disabled = false;
    $('eval-cancel').hidden = true;
    $('eval-status').textContent = `evaluation cancelled after ${p.done} of ${p.total} cells`;
    p.resolve({ cancelled: true, done: p.done, total: p.total });
  }

  result(controller, scenario) {
    return this.last?.results.find((x) => x.controller === controller && x.scenario === scenario);
  }

  scenarioInfo(name) { return this.scenarios.find((s) => s.name === name) || { name, short: name, label: name, title: name }; }

  /** The controller's short name, as the paper writes it (Ryou, RRT*). */
  short(name) { return this.app.controllers.registry.find((c) => c.name === name)?.short || name; }

  /** The table (passes per cell; a cell's tooltip lists its failures) and
   * every failure's mark on the top view. */
  show(ev) {
    const { controllers, pg } = this.app;
    // Short heads (the panel is narrow); the full names are their tooltips.
    const head = `<tr><th></th>${ev.scenarios.map((s) => `<th title="${esc(this.scenarioInfo(s).title)}">${esc(this.scenarioInfo(s).short)}</th>`).join('')}</tr>`;
    const marks = [];
    const rows = ev.controllers.map((c) => {
      const cells = ev.scenarios.map((s) => {
        const r = this.result(c, s);
        if (!r || r.error) return `<td class="bad" title="${esc(r ? r.error : '')}">–</td>`;
        const pass = r.runs.filter((x) => x.completed).length;
        const fails = r.runs.filter((x) => !x.completed);
        for (const f of fails) marks.push(f.x_m, f.y_m);
        const why = fails.map((f) => `seed ${f.seed}: ${f.termination} at ${f.distance_m.toFixed(1)} m`).join('\n') || 'all passed';
        const cls = pass === r.runs.length ? 'ok' : pass === 0 ? 'bad' : 'some';
        // No seed changes this run (no noise; the controller draws nothing from the seed): it ran once.
        const text = r.deterministic ? `${pass}/1 <small>1 run (deterministic)</small>` : `${pass}/${r.runs.length}`;
        const title = r.deterministic ? `every seed drives this same run, so it ran once — ${why}` : why;
        return `<td class="${cls}" data-controller="${esc(c)}" data-scenario="${esc(s)}" title="${esc(title)}\nclick: its runs, to replay">${text}</td>`;
      });
      return `<tr><th title="${esc(controllers.label(c))}">${esc(this.short(c))}</th>${cells.join('')}</tr>`;
    });
    $('eval-table').innerHTML = head + rows.join('');
    $('eval-table').hidden = false;
    $('eval-cell').hidden = true;
    pg.set_fail_marks(new Float32Array(marks));
    $('eval-status').textContent = `${ev.runs} runs a cell (seeds ${ev.seed}–${ev.seed + ev.runs - 1}; a deterministic cell ran once), on “${ev.terrain}”; × on the top view: where runs failed. Click a cell for its runs.`;
  }

  /** Whether the terrain is still the one the evaluation ran on. */
  current() { return this.last && this.app.pg.terrain_json() === this.last.terrainJson; }

  /** Opens a cell: one row per seed (click one to replay it) and only its
   * failures marked. */
  openCell(controller, scenario) {
    const r = this.result(controller, scenario);
    if (!r || r.error) return;
    this.opened = { controller, scenario };
    for (const td of $('eval-table').querySelectorAll('td.open')) td.classList.remove('open');
    $('eval-table').querySelector(`td[data-controller="${CSS.escape(controller)}"][data-scenario="${CSS.escape(scenario)}"]`)?.classList.add('open');
    const fmt = (x) => `<tr data-seed="${x.seed}" class="${x.completed ? 'ok' : 'bad'}" title="replay seed ${x.seed}"><td>${x.seed}</td><td>${esc(x.termination.replace('_', ' '))}</td><td>${x.distance_m.toFixed(1)} m</td><td>${x.sim_time_s.toFixed(1)} s</td></tr>`;
    $('eval-seeds').innerHTML = `<tr><th>seed</th><th>end</th><th>d</th><th>time</th></tr>${r.runs.map(fmt).join('')}`;
    const runs = r.deterministic ? 'one run stands for every seed (no noise reaches this controller, and it draws nothing from the seed)' : `${r.runs.length} runs, one a seed`;
    $('eval-cell-title').textContent = `${this.short(controller)} under ${this.scenarioInfo(scenario).label}: ${runs}. Click a row to replay it.`;
    $('eval-cell').hidden = false;
    if (this.current()) this.app.pg.set_fail_marks(new Float32Array(r.runs.filter((x) => !x.completed).flatMap((x) => [x.x_m, x.y_m])));
  }

  /** Replays run `seed` of a cell: the page drives it (controller,
   * scenario, seed, as the evaluation did), records it, and plays the
   * record from its start. Resolves to the core's replay state, or
   * `{error}` (the terrain changed since, or the controller cannot drive). */
  replayRun(controller, scenario, seed) {
    const { pg, episode, controllers, replay } = this.app;
    const run = this.result(controller, scenario)?.runs.find((x) => String(x.seed) === String(seed));
    if (!run) return { error: `no run with seed ${seed}` };
    if (!this.current()) {
      const error = 'the terrain changed since this evaluation: Evaluate again to replay its runs';
      $('eval-cell-title').textContent = error;
      return { error };
    }
    const picked = controllers.set(controller);
    if (!picked.ok) return picked;
    try {
      pg.set_scenario(scenario);
      $('scenario').value = scenario;
      $('seed').value = String(run.seed);
      episode.reset();
      pg.run();
    } catch (e) {
      showError('controller-error', e);
      return { error: String(e) };
    }
    episode.read();
    pg.set_fail_marks(new Float32Array(run.completed ? [] : [run.x_m, run.y_m]));
    replay.play(true);
    for (const tr of $('eval-seeds').querySelectorAll('tr.open')) tr.classList.remove('open');
    $('eval-seeds').querySelector(`tr[data-seed="${run.seed}"]`)?.classList.add('open');
    $('eval-cell-title').textContent = `replaying ${this.short(controller)} under ${this.scenarioInfo(scenario).label}, seed ${run.seed}: the evaluation says ${run.termination.replace('_', ' ')} at ${run.distance_m.toFixed(1)} m. Drag the plots to scrub.`;
    return pg.replay_state();
  }
}
