// "Evaluate this terrain": N seeded runs of the TD3 actor (when one is
// loaded) and each planner under each scenario, in a Web Worker
// (../eval-worker.js) so the page keeps drawing; a table of passes, and
// the failures marked on the top view.

import { $ } from './dom.js';

export class Evaluation {
  /** `scenarios` is `Playground.scenarios()`; `app` gives the Playground,
   * the episode, the controller menus and the actor's bytes. */
  constructor(app, scenarios) {
    this.app = app;
    this.scenarios = scenarios;
    this.worker = null;
    this.seq = 0;
    this.last = null;
  }

  /** Runs `runs` seeded episodes (seeds seed … seed + runs − 1) of each of
   * `controllers` (by default the actor's, when loaded, and every planner)
   * under each of `scenarios`; resolves to the results shown. */
  run({ runs = Number($('eval-runs').value) || 25, seed = Number($('eval-seed').value) || 0, scenarios = this.scenarios.map((s) => s.name), controllers = null } = {}) {
    const { pg, actors } = this.app;
    const names = controllers || this.app.controllers.registry.filter((c) => c.plans || (c.needs_actor && pg.has_actor())).map((c) => c.name);
    const jobs = names.flatMap((controller) => scenarios.map((scenario) => ({ controller, scenario })));
    if (!this.worker) this.worker = new Worker(new URL('../eval-worker.js', import.meta.url), { type: 'module' });
    const id = ++this.seq;
    $('eval-status').textContent = `running 0 / ${jobs.length}…`;
    $('evaluate').disabled = true;
    return new Promise((resolve) => {
      this.worker.onmessage = ({ data }) => {
        if (data.id !== id) return;
        if (data.progress) { $('eval-status').textContent = `running ${data.progress} / ${data.total}…`; return; }
        $('evaluate').disabled = false;
        if (data.error) {
          $('eval-status').textContent = `evaluation failed: ${data.error}`;
          resolve({ error: data.error });
          return;
        }
        this.last = { runs, seed, scenarios, controllers: names, results: data.results, terrain: this.app.episode.state.terrain };
        this.show(this.last);
        resolve(this.last);
      };
      this.worker.postMessage({ id, terrainJson: pg.terrain_json(), actor: actors.bytes, jobs, runs, seed });
    });
  }

  /** The table (passes per cell; a cell's tooltip lists its failures) and
   * the failures' marks on the top view. */
  show(ev) {
    const t = $('eval-table');
    const { controllers, pg } = this.app;
    const scenario = Object.fromEntries(this.scenarios.map((s) => [s.name, s]));
    // Short heads (the panel is narrow); the full names are their tooltips.
    const head = `<tr><th></th>${ev.scenarios.map((s) => `<th title="${scenario[s]?.title || s}">${scenario[s]?.short || s}</th>`).join('')}</tr>`;
    const marks = [];
    const rows = ev.controllers.map((c) => {
      const cells = ev.scenarios.map((s) => {
        const r = ev.results.find((x) => x.controller === c && x.scenario === s);
        if (!r || r.error) return `<td class="bad" title="${r ? r.error : ''}">–</td>`;
        const pass = r.runs.filter((x) => x.completed).length;
        const fails = r.runs.filter((x) => !x.completed);
        for (const f of fails) marks.push(f.x_m, f.y_m);
        const why = fails.map((f) => `seed ${f.seed}: ${f.termination} at ${f.distance_m.toFixed(1)} m`).join('\n');
        const cls = pass === r.runs.length ? 'ok' : pass === 0 ? 'bad' : 'some';
        return `<td class="${cls}" data-controller="${c}" data-scenario="${s}" title="${why || 'all passed'}">${pass}/${r.runs.length}</td>`;
      });
      return `<tr><th title="${controllers.label(c)}">${c.toUpperCase()}</th>${cells.join('')}</tr>`;
    });
    t.innerHTML = head + rows.join('');
    t.hidden = false;
    pg.set_fail_marks(new Float32Array(marks));
    $('eval-status').textContent = `${ev.runs} runs a cell, seeds ${ev.seed}–${ev.seed + ev.runs - 1}, on “${ev.terrain}”; × on the top view: where runs failed`;
  }
}
