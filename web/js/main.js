// The playground page: one App that wires the WASM Playground (the page's
// session: environment, controller, episode, ghost) and Renderer (wgpu) to
// the controls. No simulation rule here: the rules are the Rust core's, and
// what the page needs of them (built-in terrains, controllers, scenarios,
// editable fields, which ends are drawn as falls) it asks through the
// bindings.

import init, { Playground, create_renderer } from '../pkg/sttw.js';
import { $, showError } from './dom.js';
import { Episode } from './episode.js';
import { Plots } from './plots.js';
import { GridInset } from './grid-inset.js';
import { FrameLoop } from './frame-loop.js';
import { Editor } from './editor.js';
import { TerrainPanel } from './terrain.js';
import { Controllers } from './controllers.js';
import { Actors } from './actors.js';
import { Evaluation } from './evaluation.js';
import { Replay } from './replay.js';
import { Teach } from './teach.js';
import { bindView } from './view-input.js';
import { bindLayout } from './layout.js';
import { bindControls } from './controls.js';
import { bindDrop } from './files.js';
import { installHook } from './test-hook.js';
import { makeRenderer, showBackend } from './graphics.js';
import { shareUrl, terrainInHash } from './share.js';

const T0 = performance.now();

/** The page: the Playground, the renderer (null without a GPU) and each
 * part of the page, which reach one another through it. */
class App {
  constructor(pg) {
    this.pg = pg;
    this.renderer = null;
    this.backend = 'none';
    this.pickReachPx = Playground.pick_reach_px();
    this.episode = new Episode(this);
    this.loop = new FrameLoop(this, T0);
    this.plots = new Plots($('plots'), this.episode, () => pg.control_dt_s());
    this.gridInset = new GridInset($('grid-inset'), Playground.grid_class_colours());
    this.editor = new Editor(this, Playground.edit_fields());
    this.terrain = new TerrainPanel(this);
    this.controllers = new Controllers(this, Playground.controllers());
    this.actors = new Actors(this);
    this.evaluation = new Evaluation(this, Playground.scenarios());
    this.replay = new Replay(this);
    this.plots.onScrub = (t) => this.replay.at(t);
    this.plots.pinned = () => this.replay.active;
    this.teach = new Teach(this);
  }

  setSpeed(v) { this.episode.speed = v; $('speed').value = String(v); }
  setCamera(v) { if (this.renderer) this.renderer.set_camera(v, this.pg); }
  /** "Frame all" (f): the whole terrain in the 3D view and the top view. */
  frameAll() { if (this.renderer) { this.renderer.frame_all(this.pg); $('camera').value = 'orbit'; $('zoom').value = '1'; } }
  /** "Reset view" (v): the chase camera and the whole terrain in the top view. */
  resetView() { if (this.renderer) { this.renderer.reset_view(); $('camera').value = 'chase'; $('zoom').value = '1'; } }
  setLayout(v) { if (this.renderer) this.renderer.set_layout(v); $('top-hint').hidden = v === '3d'; }
  shareUrl() { return shareUrl(this.pg.terrain_json()); }

  /** The scenario menu: the core's scenarios, labelled. */
  populateScenarios() {
    const sel = $('scenario');
    sel.innerHTML = '';
    for (const s of this.evaluation.scenarios) sel.add(new Option(s.label, s.name));
  }

  /** A terrain the link carries: two ways it fails, said apart: its text
   * is damaged (it does not decode), or the core refuses what it decodes to. */
  async loadLinkedTerrain() {
    const linked = await terrainInHash();
    if (!linked) return;
    if (linked.damaged) {
      showError('terrain-error', 'The link is damaged (its terrain does not decode: cut short or mistyped?); the built-in terrain is shown instead.');
      return;
    }
    try { this.pg.load_terrain(linked.text); $('terrain').value = 'custom'; }
    catch (e) { showError('terrain-error', `The link's terrain was not loaded: ${e}`); }
  }

  async start() {
    this.terrain.populate(Playground.builtin_names());
    this.populateScenarios();
    bindControls(this);
    bindLayout();
    bindDrop(this);
    this.teach.bind();
    await this.loadLinkedTerrain();
    const hasActor = await this.actors.loadDefault();
    this.controllers.populate();
    this.controllers.populateGhosts();
    if (hasActor) this.controllers.set(this.controllers.actorDriven);
    try {
      const { r, notes } = await makeRenderer(create_renderer, () => this.loop.resizeCanvas());
      this.renderer = r;
      this.backend = showBackend(r, notes);
    } catch (e) {
      this.backend = 'none';
      $('backend').textContent = 'no GPU';
      $('fatal').hidden = false;
      $('fatal').textContent = `The 3D view cannot start: ${e}. The simulation, plots and controls still work.`;
    }
    bindView(this); // after makeRenderer: it replaces the canvas element
    this.plots.bind();
    this.replay.bind();
    this.editor.updateUndoButtons();
    this.terrain.showHeightSteps();
    this.episode.reset();
    this.editor.refresh();
    installHook(this);
    this.loop.start();
  }
}

async function main() {
  await init();
  await new App(new Playground()).start();
}

main().catch((e) => {
  $('fatal').hidden = false;
  $('fatal').textContent = `The playground failed to start: ${e}`;
  console.error(e);
});
