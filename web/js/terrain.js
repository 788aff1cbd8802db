// The terrain panel: built-ins (the core's list), a generated runway, a
// JSON file or text; what happens after any terrain change; the editor's
// warnings of steps in the runway.

import { $, showError } from './dom.js';
import { plainWords, capitalised } from './editor.js';

// The seeds a generated runway takes: the core's u64.
const SEED_MAX = 18446744073709551615n;

export class TerrainPanel {
  /** `app` gives the Playground, the renderer, the editor, the episode and the controller menus. */
  constructor(app) {
    this.app = app;
    /** The terrain menu's entry of the terrain driven (the menu itself
     * already shows a new choice when its change arrives). */
    this.shown = 'training';
    /** The last custom or edited terrain's JSON ("custom / edited" goes back to it). */
    this.edited = null;
  }

  /** The terrain menu: the core's built-ins, a generated one, a custom one
   * (enabled once there is one to go back to). */
  populate(builtinNames) {
    const sel = $('terrain');
    for (const name of builtinNames) sel.add(new Option(name, name));
    sel.add(new Option('generated (seed below)', 'generated'));
    const custom = new Option('custom / edited', 'custom');
    custom.disabled = true;
    sel.add(custom);
    sel.value = 'training';
  }

  /** After any change of the terrain driven: the editor, the step
   * warnings, a fresh trace and readout, the link in the address bar. */
  changed({ keepSelection = false } = {}) {
    const { pg, editor, episode, controllers } = this.app;
    $('terrain-note').textContent = '';
    this.shown = $('terrain').value;
    if (this.shown === 'custom') {
      this.edited = pg.terrain_json();
      const o = $('terrain').querySelector('option[value="custom"]');
      o.disabled = false;
      o.textContent = `custom / edited: ${pg.describe_terrain().name}`;
    }
    if (!keepSelection) editor.select(null);
    else editor.refresh();
    this.showHeightSteps();
    episode.clearTrace();
    episode.read();
    controllers.updateActorRow(); // a planner that cannot plan on the new terrain falls back to the PID
    this.app.syncLink();
  }

  /** The terrain driven and its menu entry, to undo a switch to another. */
  current() { return { text: this.app.pg.terrain_json(), menu: this.shown, switched: true }; }

  /** A terrain that is not an edit of this one (a built-in, a file): the
   * view fits it and the evaluation's marks go; the terrain before it is
   * one Undo away, and an edited one is also kept in the menu, as the
   * message beside the view says. */
  newLoaded(before) {
    const { pg, renderer, editor } = this.app;
    if (before) editor.remember(before);
    if (renderer) renderer.hold_top_view(false, pg);
    pg.set_fail_marks(new Float32Array(0));
    if (before && before.menu === 'custom') {
      editor.notice(`Your edited runway is kept: Undo (Ctrl+Z) brings it back, or pick “custom / edited” in the Terrain menu.`, 'note', { undo: true });
    }
  }

  /** Loads a terrain JSON text; the error goes beside `errId`. */
  loadText(text, errId = 'terrain-error') {
    const before = this.current();
    try {
      this.app.pg.load_terrain(text);
      showError(errId, '');
      $('terrain').value = 'custom';
      this.newLoaded(before);
      this.changed();
      return { ok: true };
    } catch (e) {
      showError(errId, `Terrain not loaded: ${plainWords(e, this.app.editor.names)}`);
      return { ok: false, error: String(e) };
    }
  }

  /** The terrain menu's choice. */
  pick(name) {
    const pg = this.app.pg;
    const before = this.current();
    try {
      if (name === 'custom') {
        if (!this.edited || this.shown === 'custom') { $('terrain').value = this.shown; return; }
        pg.load_terrain(this.edited);
        this.newLoaded(before);
        showError('terrain-error', '');
        this.changed();
        return;
      }
      if (name === 'generated') {
        // Say what was generated when the inputs were out of range, rather than clamp silently.
        const seedText = $('gen-seed').value.trim(), diff = Number($('gen-diff').value);
        const notes = [];
        let seed = 0n;
        try { seed = BigInt(seedText || '0'); } catch (_) { notes.push(`seed “${seedText}” is not a whole number: 0 used`); }
        if (seed < 0n || seed > SEED_MAX) { notes.push(`seed ${seed} is outside 0…${SEED_MAX}: 0 used`); seed = 0n; }
        const d = Number.isFinite(diff) ? Math.min(1, Math.max(0, diff)) : 0.5;
        if (d !== diff) notes.push(`difficulty ${$('gen-diff').value} is outside 0…1: ${d} used`);
        pg.load_generated(seed, d);
        showError('terrain-error', '');
        this.newLoaded(before);
        this.changed();
        $('terrain-note').textContent = notes.join('; ');
        return;
      }
      pg.load_builtin(name);
      this.newLoaded(before);
      showError('terrain-error', '');
      this.changed();
    } catch (e) { showError('terrain-error', e); $('terrain').value = this.shown; }
  }

  /** Where pieces meet with a step a wheel cannot roll over: listed in the
   * editor, next to the edit that made it (a warning: runs end there). */
  showHeightSteps() {
    const { pg, editor } = this.app;
    const steps = pg.height_steps();
    // And a runway no lane the bike fits crosses (a post leaving gaps narrower than the bike).
    this.lane = pg.narrow_lane();
    const lines = [];
    if (steps.length) lines.push(`Steps in the runway: ${steps.map((s) => s.message).join('; ')}`);
    if (this.lane) lines.push(capitalised(plainWords(this.lane.message, editor.names)));
    $('step-warnings').textContent = lines.join('\n');
    return steps;
  }
}
