// The terrain panel: built-ins (the core's list), a generated runway, a
// JSON file or text; what happens after any terrain change; the editor's
// warnings of steps in the runway.

import { $, showError } from './dom.js';
import { syncHash } from './share.js';

// The seeds a generated runway takes: the core's u64.
const SEED_MAX = 18446744073709551615n;

export class TerrainPanel {
  /** `app` gives the Playground, the renderer, the editor, the episode and the controller menus. */
  constructor(app) {
    this.app = app;
  }

  /** The terrain menu: the core's built-ins, a generated one, a custom one. */
  populate(builtinNames) {
    const sel = $('terrain');
    for (const name of builtinNames) sel.add(new Option(name, name));
    sel.add(new Option('generated (seed below)', 'generated'));
    sel.add(new Option('custom / edited', 'custom'));
    sel.value = 'training';
  }

  /** After any change of the terrain driven: the editor, the step
   * warnings, a fresh trace and readout, the link in the address bar. */
  changed({ keepSelection = false } = {}) {
    const { pg, editor, episode, controllers } = this.app;
    $('terrain-note').textContent = '';
    if (!keepSelection) editor.select(null);
    else editor.refresh();
    this.showHeightSteps();
    episode.clearTrace();
    episode.read();
    controllers.updateActorRow(); // a planner that cannot plan on the new terrain falls back to the PID
    syncHash(pg.terrain_json());
  }

  /** A terrain that is not an edit of this one (a built-in, a file): the
   * view fits it, the undo history and the evaluation's marks start again. */
  newLoaded() {
    const { pg, renderer, editor } = this.app;
    editor.forgetHistory();
    if (renderer) renderer.hold_top_view(false, pg);
    pg.set_fail_marks(new Float32Array(0));
  }

  /** Loads a terrain JSON text; the error goes beside `errId`. */
  loadText(text, errId = 'terrain-error') {
    try {
      this.app.pg.load_terrain(text);
      showError(errId, '');
      $('terrain').value = 'custom';
      this.newLoaded();
      this.changed();
      return { ok: true };
    } catch (e) {
      showError(errId, `Terrain not loaded: ${e}`);
      return { ok: false, error: String(e) };
    }
  }

  /** The terrain menu's choice. */
  pick(name) {
    const pg = this.app.pg;
    try {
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
        this.newLoaded();
        this.changed();
        $('terrain-note').textContent = notes.join('; ');
        return;
      }
      else if (name !== 'custom') { pg.load_builtin(name); this.newLoaded(); }
      showError('terrain-error', '');
      this.changed();
    } catch (e) { showError('terrain-error', e); }
  }

  /** Where pieces meet with a step a wheel cannot roll over: listed in the
   * editor, next to the edit that made it (a warning: runs end there). */
  showHeightSteps() {
    const steps = this.app.pg.height_steps();
    $('step-warnings').textContent = steps.length ? `Steps in the runway: ${steps.map((s) => s.message).join('; ')}` : '';
    return steps;
  }
}
