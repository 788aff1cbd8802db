// The TD3 actors: the committed model and those kept for the record (served
// under models/, listed in models/index.json), or a file the person drops
// or picks.

import { $, showError } from './dom.js';

/** The committed model's path under models/. */
export const COMMITTED_ACTOR = 'td3_actor.onnx';

function actorLabel(path) {
  return path === COMMITTED_ACTOR ? 'committed model' : `record: ${path.split('/').pop().replace(/\.onnx$/, '')}`;
}

export class Actors {
  /** `app` gives the Playground, the episode and the controller menus. */
  constructor(app) {
    this.app = app;
    /** The actor driving, as bytes (the evaluation's worker loads it too). */
    this.bytes = null;
    /** The served actors' paths under models/. */
    this.served = [];
    /** Where the actor driving came from: `{served: path}` or `{file: name}`. */
    this.source = null;
    /** The line that says which actor drives (shown while it drives). */
    this.note = '';
  }

  /** The actor as a link names it: its path under models/, or `file:NAME`. */
  linkName() {
    if (!this.source) return undefined;
    return this.source.served || `file:${this.source.file}`;
  }

  /** The actor a link names (`linkName`): a served one is loaded; a file
   * cannot travel in a link, so the note asks for it to be dropped again.
   * Resolves to `{ok, note}`. */
  async openLinked(name) {
    const file = name.match(/^file:(.+)$/);
    if (file) {
      if (this.source?.file === file[1]) return { ok: true };
      return { ok: false, note: `the TD3 actor was the file “${file[1]}”, dropped on the page; a link cannot carry a file: drop ${file[1]} on the page again to drive with it` };
    }
    if (this.source?.served === name) return { ok: true };
    if (!this.served.includes(name)) return { ok: false, note: `the TD3 actor models/${name} is not served here` };
    try {
      return { ok: await this.loadServed(name) };
    } catch (e) {
      return { ok: false, note: `models/${name} could not be fetched: ${e}` };
    }
  }

  /** Loads `bytes` and drives with them. `served`: the path under models/
   * when they are one of the served actors; otherwise (a dropped file) the
   * menu says so. */
  async load(bytes, label, served = null) {
    const { pg, episode, controllers } = this.app;
    try {
      pg.load_actor(bytes);
      this.bytes = bytes.slice();
      showError('controller-error', '');
      const role = !served ? '' : served === COMMITTED_ACTOR ? 'the committed model, ' : '';
      const record = served && served !== COMMITTED_ACTOR ? ' (kept for the record, not the committed model)' : '';
      this.note = `TD3 actor: ${role}${label}${record}`;
      this.source = served ? { served } : { file: label };
      this.mark(served, label);
      controllers.populate();
      controllers.populateGhosts();
      $('controller').value = controllers.actorDriven;
      episode.clearTrace();
      episode.read();
      controllers.updateActorRow();
      this.app.syncLink();
      return true;
    } catch (e) {
      showError('controller-error', `${label} is not a usable actor: ${e}`);
      return false;
    }
  }

  /** Shows in the actor menu which actor drives: a served one, or a file. */
  mark(served, label) {
    const sel = $('actor');
    for (const o of [...sel.options]) if (o.value === '') o.remove();
    if (served) {
      sel.value = served;
    } else {
      sel.add(new Option(`file: ${label}`, ''));
      sel.value = '';
    }
    this.app.controllers.updateActorRow();
  }

  /** Fills the actor menu (shown when there is more than one), with each
   * record's own JSON note as its tooltip. */
  populate(list) {
    this.served = list.filter((p) => p.endsWith('.onnx'));
    const sel = $('actor');
    sel.innerHTML = '';
    for (const path of this.served) {
      const o = new Option(actorLabel(path), path);
      // Tooltips arrive in the background: the committed actor does not wait for them.
      if (path !== COMMITTED_ACTOR) {
        fetch(`models/${path.replace(/\.onnx$/, '.json')}`).then((r) => (r.ok ? r.json() : null)).then(
          (meta) => { if (meta && meta.record_only) o.title = meta.record_only; },
          () => {},
        );
      }
      sel.add(o);
    }
    this.app.controllers.updateActorRow();
  }

  /** Fetches one of the served actors (a path under models/) and loads it. */
  async loadServed(path) {
    const res = await fetch(`models/${path}`);
    if (!res.ok) throw new Error(`HTTP ${res.status}`);
    return this.load(new Uint8Array(await res.arrayBuffer()), `models/${path}`, path);
  }

  /** The actor menu's choice: loads it and drives with it from the start. */
  async select(path) {
    if (!this.served.includes(path)) {
      showError('controller-error', `no served actor ${path}`);
      return false;
    }
    try {
      const ok = await this.loadServed(path);
      if (ok) { this.app.controllers.set(this.app.controllers.actorDriven); this.app.episode.reset(); }
      return ok;
    } catch (e) {
      showError('controller-error', `models/${path} could not be fetched: ${e}`);
      return false;
    }
  }

  /** The committed model when it is served; says so when it is not. */
  async loadDefault() {
    try {
      const list = await fetch('models/index.json').then((r) => (r.ok ? r.json() : []), () => []);
      if (!list.includes(COMMITTED_ACTOR)) throw new Error('not trained yet');
      this.populate(list);
      if (await this.loadServed(COMMITTED_ACTOR)) return true;
    } catch (_) { /* not trained yet */ }
    $('controller-note').textContent = 'TD3 actor not trained yet (models/td3_actor.onnx is missing): the PID drives. Drop an .onnx file (or pick one with Actor file…) to use your own.';
    return false;
  }
}
