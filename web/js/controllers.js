// The controller and ghost menus, from the core's registry
// (`sttw_core::controllers`: names, labels, which needs an actor, which plans).

import { $, showError } from './dom.js';

export class Controllers {
  /** `registry` is `Playground.controllers()`; `app` gives the Playground and the episode. */
  constructor(app, registry) {
    this.app = app;
    this.registry = registry;
  }

  /** The controller that drives with the loaded ONNX actor. */
  get actorDriven() { return this.registry.find((c) => c.needs_actor)?.name; }

  /** Controller `name`'s label (the name itself when it has none). */
  label(name) { return this.registry.find((c) => c.name === name)?.label || name; }

  /** The registry's entries as options of `sel` (one needing an actor
   * disabled while none is loaded). */
  fill(sel) {
    for (const c of this.registry) {
      const o = new Option(c.label, c.name);
      if (c.needs_actor && !this.app.pg.has_actor()) o.disabled = true;
      sel.add(o);
    }
  }

  populate() {
    const sel = $('controller');
    sel.innerHTML = '';
    this.fill(sel);
    sel.value = this.app.pg.state().controller;
  }

  set(name) {
    const { pg, episode } = this.app;
    try {
      pg.set_controller(name);
      showError('controller-error', '');
      $('controller').value = name;
      episode.clearTrace();
      episode.read();
      this.updateActorRow();
      this.app.syncLink();
      return { ok: true };
    } catch (e) {
      showError('controller-error', e);
      $('controller').value = pg.state().controller;
      return { ok: false, error: String(e) };
    }
  }

  /** The next enabled controller in the menu (the `p` key). */
  enabledNames() { return [...$('controller').options].filter((o) => !o.disabled).map((o) => o.value); }

  /** The actor menu shows only while the actor drives (and there is a
   * choice); so does the line saying which actor it is. */
  updateActorRow() {
    const driving = this.registry.find((c) => c.name === this.app.episode.state?.controller);
    $('actor-row').hidden = $('actor').options.length < 2 || !driving?.needs_actor;
    const note = this.app.actors.note;
    const shown = $('controller-note').textContent;
    if (driving?.needs_actor && note) $('controller-note').textContent = note;
    else if (shown === note || (!driving?.needs_actor && /^TD3 actor: /.test(shown))) $('controller-note').textContent = '';
  }

  // ---------- the ghost: a second controller on the same terrain and seed ----------

  populateGhosts() {
    const sel = $('ghost');
    const keep = sel.value;
    sel.innerHTML = '';
    sel.add(new Option('none', 'none'));
    this.fill(sel);
    sel.value = keep && [...sel.options].some((o) => o.value === keep && !o.disabled) ? keep : 'none';
  }

  setGhost(name) {
    const { pg, episode, loop } = this.app;
    try {
      pg.set_ghost(name);
      showError('controller-error', '');
      $('ghost').value = name || 'none';
      episode.clearTrace();
      loop.restart();
      episode.read();
      return { ok: true };
    } catch (e) {
      showError('controller-error', `ghost: ${e}`);
      $('ghost').value = 'none';
      return { ok: false, error: String(e) };
    }
  }
}
