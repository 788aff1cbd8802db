// The terrain's question, asked off the page's thread: N seeded runs of
// each controller under each scenario, as `sttw eval` runs them (one
// environment, run_episode per seed: the core's Playground.evaluate; once
// where no seed changes the run). The page stays responsive while it runs
// (js/evaluation.js posts the jobs, and ends this worker to cancel).

import init, { Playground } from './pkg/sttw.js';

let ready = null;

self.onmessage = async ({ data }) => {
  const { id, terrainJson, actor, jobs, runs, seed } = data;
  try {
    ready = ready || init();
    await ready;
    const pg = new Playground();
    pg.load_terrain(terrainJson);
    if (actor) pg.load_actor(actor);
    const results = [];
    for (const { controller, scenario } of jobs) {
      const t = performance.now();
      let out;
      try {
        // {deterministic, runs}: a cell no seed changes holds its one run.
        out = pg.evaluate(controller, scenario, BigInt(runs), BigInt(seed));
      } catch (e) {
        out = { error: String(e) };
      }
      results.push({ controller, scenario, ...out, wall_ms: performance.now() - t });
      self.postMessage({ id, progress: results.length, total: jobs.length });
    }
    self.postMessage({ id, done: true, results });
  } catch (e) {
    self.postMessage({ id, error: String(e) });
  }
};
