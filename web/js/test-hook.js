// `window.playground`: the hook the browser tests (tests/playground.test.mjs)
// and the benchmark (tests/bench.mjs) drive the page through. Each entry
// does what a control of the page does, or reads what the page shows.

import { $ } from './dom.js';

export function installHook(app) {
  const { episode, editor, controllers, actors, plots, loop } = app;
  const pg = () => app.pg;
  window.playground = {
    loadTerrain: (json) => app.terrain.loadText(typeof json === 'string' ? json : JSON.stringify(json)),
    setController: (name) => controllers.set(name),
    reset: (s = 0) => { $('seed').value = s; episode.reset(); return episode.read(); },
    step: (n = 1) => { episode.playing = false; episode.updateReadout(); return episode.step(n); },
    run: () => { episode.playing = false; return episode.turbo(); },
    state: () => episode.read(),
    play: (on = true) => { episode.playing = on; episode.updateReadout(); },
    setSpeed: (v) => app.setSpeed(v),
    frameStats: (reset = false) => loop.stats(reset),
    grid: () => Array.from(pg().grid()),
    gridClasses: () => Array.from(pg().grid_classes()),
    edit: (e) => editor.apply(e, true),
    describe: () => pg().describe_terrain(),
    terrainJson: () => pg().terrain_json(),
    loadActor: (bytes, label = 'actor.onnx') => actors.load(bytes, label),
    actors: () => [...actors.served],
    selectActor: (path) => actors.select(path),
    actorInferUs: (n = 200) => pg().actor_infer_us(n),
    select: (kind, index) => editor.select(kind ? { kind, index } : null),
    setLayout: (v) => { $('layout').value = v; app.setLayout(v); },
    setCamera: (v) => { $('camera').value = v; app.setCamera(v); },
    camera: () => app.renderer.camera_state(pg()),
    groundPoint: (px, py) => app.renderer.ground_point(px, py, pg()),
    topState: () => app.renderer.top_state(pg()),
    pushForce: () => pg().push_force_n(),
    fallPose: () => app.renderer.fall_pose(pg()),
    heightSteps: () => app.terrain.showHeightSteps(),
    undo: () => editor.undo(),
    redo: () => editor.redo(),
    setGhost: (name) => controllers.setGhost(name),
    evaluate: (opts) => app.evaluation.run(opts),
    lastEvaluation: () => app.evaluation.last,
    plotLayout: () => plots.layout(),
    plotCursor: (t) => plots.cursor(t),
    replay: () => pg().replay_state(),
    recordedSteps: () => pg().recorded_steps(),
    failMarks: () => pg().fail_mark_count(),
    topViewPoint: (px, py) => app.renderer.top_view_point(pg(), px, py),
    viewAt: (px, py) => app.renderer.view_at(px, py),
    selection: () => editor.selection,
    shownTerrain: () => pg().display_terrain(),
    gridInset: () => app.gridInset.counts(),
    shareUrl: () => app.shareUrl(),
    timing: () => ({ firstFrameMs: loop.firstFrameMs, lastTurbo: episode.lastTurbo }),
    backend: () => app.backend,
    teachRun: () => app.teach.run,
  };
}
