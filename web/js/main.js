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
import { Legend } from './legend.js';
import { bindView } from './view-input.js';
import { bindLayout } from './layout.js';
import { bindControls } from './controls.js';
import { bindDrop } from './files.js';
import { installHook } from './test-hook.js';
import { makeRenderer, showBackend } from './graphics.js';
import { encodeLink, linkUrl, readLink, replaceHash } from './share.js';

const T0 = performance.now();

/** The page: the Playground, the renderer (null without a GPU) and each
 * part of the page, which reach one another through it. */
class App {
  constructor(pg) {
    this.pg = pg;
    this.renderer = null;
    this.backend = 'none';
    /** The address bar follows the page only once the link it was opened with is read. */
    this.linkReady = false;
    this.openingLink = false;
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
    this.legend = new Legend(this);
  }

  setSpeed(v) { this.episode.speed = v; $('speed').value = String(v); this.syncLink(); }
  setCamera(v) { if (this.renderer) this.renderer.set_camera(v, this.pg); this.syncLink(); }
  /** "Frame all" (f): the whole terrain in the 3D view and the top view. */
  frameAll() { if (this.renderer) { this.renderer.frame_all(this.pg); $('camera').value = 'orbit'; $('zoom').value = '1'; this.syncLink(); } }
  /** "Reset view" (v): the chase camera and the whole terrain in the top view. */
  resetView() { if (this.renderer) { this.renderer.reset_view(); $('camera').value = 'chase'; $('zoom').value = '1'; this.syncLink(); } }
  setLayout(v) { if (this.renderer) this.renderer.set_layout(v); $('top-hint').hidden = v === '3d'; }

  // ---------- links that carry everything (share.js) ----------

  /** What a link carries now: the terrain, controller, actor, scenario,
   * seed, speed and camera. */
  linkState() {
    const s = this.pg.state();
    const camera = this.renderer ? this.renderer.camera_state(this.pg) : { mode: $('camera').value };
    return {
      controller: s.controller,
      actor: this.actors.linkName(),
      scenario: s.scenario,
      seed: this.episode.seed().toString(),
      speed: this.episode.speed,
      camera,
      terrainJson: this.pg.terrain_json(),
    };
  }

  async shareUrl() { return linkUrl(await encodeLink(this.linkState())); }

  /** Keeps the address bar's link in step with the page (the last call wins). */
  syncLink() {
    if (!this.linkReady || this.openingLink) return;
    const seq = (this.linkSeq = (this.linkSeq || 0) + 1);
    encodeLink(this.linkState()).then((h) => { if (seq === this.linkSeq) { this.lastHash = h; replaceHash(h); } }, () => {});
  }

  /** Opens what the address bar's link carries (at start, and on
   * `hashchange`: a link pasted into an open tab), then starts its episode. */
  async openLink() {
    const hash = location.hash.replace(/^#/, '');
    if (hash === this.lastHash) return false; // the page's own link
    const link = await readLink(hash);
    if (!link) return false;
    this.openingLink = true;
    const notes = [...link.problems];
    try { await this.applyLink(link, notes); } finally { this.openingLink = false; }
    showError('controller-error', notes.length ? `From the link: ${notes.join('; ')}.` : '');
    this.episode.reset();
    this.syncLink();
    return true;
  }

  /** Each part of `link` in turn; what cannot be used is said in `notes`. */
  async applyLink(link, notes) {
    const { pg, terrain, actors, controllers } = this;
    if (link.terrain?.damaged) {
      showError('terrain-error', 'The link is damaged (its terrain does not decode: cut short or mistyped?); the terrain shown is not the link\'s.');
    } else if (link.terrain) {
      const before = terrain.current();
      try {
        pg.load_terrain(link.terrain.text);
        const name = pg.describe_terrain().name;
        $('terrain').value = Playground.builtin_names().includes(name) ? name : 'custom';
        showError('terrain-error', '');
        terrain.newLoaded(before);
        terrain.changed();
      } catch (e) { showError('terrain-error', `The link's terrain was not loaded: ${e}`); }
    }
    if (link.actor) {
      const r = await actors.openLinked(link.actor);
      if (r.note) notes.push(r.note);
      // Not another actor in its place: the PID drives until the actor is there.
      if (!r.ok && link.controller === controllers.actorDriven) { link.controller = 'pid'; notes.push('the PID drives until then'); }
    }
    if (link.controller && link.controller !== pg.state().controller) {
      const r = controllers.set(link.controller);
      if (!r.ok) notes.push(`controller ${link.controller}: ${r.error}`);
    }
    if (link.scenario) {
      try { pg.set_scenario(link.scenario); $('scenario').value = link.scenario; }
      catch (e) { notes.push(`scenario ${link.scenario}: ${e}`); }
    }
    if (link.seed !== undefined) $('seed').value = link.seed;
    if (link.speed !== undefined) {
      if ([...$('speed').options].some((o) => Number(o.value) === link.speed)) this.setSpeed(link.speed);
      else notes.push(`speed ${link.speed}× is not one of the Speed menu's`);
    }
    if (link.camera) this.openCamera(link.camera, notes);
  }

  openCamera(c, notes) {
    if (!this.renderer) return;
    try {
      if (c.mode === 'orbit') this.renderer.set_orbit_state(c.yaw_rad, c.pitch_rad, c.distance_m, c.fov_deg, c.pivot, ...c.at_m);
      else this.renderer.set_camera(c.mode, this.pg);
      $('camera').value = c.mode;
    } catch (e) { notes.push(`camera ${c.mode}: ${e}`); }
  }

  /** The scenario menu: the core's scenarios, labelled. */
  populateScenarios() {
    const sel = $('scenario');
    sel.innerHTML = '';
    for (const s of this.evaluation.scenarios) sel.add(new Option(s.label, s.name));
  }

  async start() {
    this.terrain.populate(Playground.builtin_names());
    this.populateScenarios();
    bindControls(this);
    bindLayout();
    bindDrop(this);
    this.teach.bind();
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
    // A camera moved by hand goes into the link when the hand lets go.
    for (const ev of ['pointerup', 'wheel']) $('view').addEventListener(ev, () => this.syncLink(), { passive: true });
    this.plots.bind();
    this.replay.bind();
    this.editor.updateUndoButtons();
    this.terrain.showHeightSteps();
    this.episode.reset();
    this.editor.refresh();
    await this.openLink();
    this.linkReady = true;
    this.syncLink();
    window.addEventListener('hashchange', () => this.openLink());
    this.legend.start();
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
