// Editing the terrain: the item selected, its fields (labels and units
// from the core's table, `terrain::edit::EDIT_FIELDS`), edits validated by
// the core, a drag in the top view, and undo / redo.

import { $, showError } from './dom.js';

// Words for the terrain file's own names that are no editor field (the
// editor's fields are named by the core's table, `EDIT_FIELDS`).
const SPEC_WORDS = { centerline_m: 'centre line', polygon_m: 'outline', ground_z_m: 'canyon floor height', yaw_deg: 'heading', z: 'height' };

/** A core message in a person's words: the terrain file's field paths
 * (`pieces[3].width_m`, `` `finish_x_m` ``) become what the editor calls
 * them ("the width of piece #3", "the finish line x"). `labels` maps a
 * field's name to its label (`EDIT_FIELDS`). */
export function plainWords(msg, labels) {
  const word = (name) => labels[name] || SPEC_WORDS[name] || name.replace(/_(m|deg|s|pct)$/, '').replace(/_/g, ' ');
  const path = (p) => {
    const flat = p.replace(/^start\.(x_m|y_m|yaw_deg)$/, 'start_$1');
    const m = flat.match(/^(pieces|obstacles)\[(\d+)\](?:\.([a-z_]+))?(?:\[(\d+)\])?(?:\.([a-z_]+))?$/);
    if (!m) return `the ${word(flat)}`;
    const item = `${m[1] === 'pieces' ? 'piece' : 'obstacle'} #${m[2]}`;
    if (!m[3]) return item;
    const point = m[4] !== undefined ? `${m[5] ? `the ${word(m[5])} of ` : ''}point ${m[4]} of ` : '';
    return `${point}the ${word(m[3])} of ${item}`;
  };
  return String(msg).replace(/`([^`]+)`/g, (_, p) => path(p));
}

/** `s` with its first letter a capital (a sentence of its own). */
export const capitalised = (s) => s.charAt(0).toUpperCase() + s.slice(1);

// A drag moves the item in steps of SNAP_M (Alt held: free), and at most
// UNDO_MAX edits are kept to undo.
const SNAP_M = 0.1;
const UNDO_MAX = 100;
// A drag counts once the pointer has moved this many top-view pixels.
const DRAG_START_PX = 3;
// Where "+ platform" and the obstacles go without a click in the top view:
// this far ahead of the bike, m.
const ADD_AHEAD_M = 12;

export class Editor {
  /** `app` gives the Playground, the renderer and the episode's state;
   * `fields` is `Playground.edit_fields()`. */
  constructor(app, fields) {
    this.app = app;
    /** A field's label as the core names it, and with its unit (a yes/no field has none). */
    this.names = Object.fromEntries(fields.map((f) => [f.name, f.label]));
    this.labels = Object.fromEntries(fields.map((f) => [f.name, f.unit ? `${f.label} (${f.unit})` : f.label]));
    /** `{text, menu, switched}` before each edit or terrain switch: the
     * terrain's JSON, the terrain menu's entry then, and whether it was a
     * switch to another terrain (the top view refits). */
    this.undoStack = [];
    this.redoStack = [];
    /** `{kind, index}` of the item selected, null: the terrain. */
    this.selection = null;
    /** The map point last clicked in the top view (`{x_m, y_m, m_per_px}`). */
    this.lastMapPoint = null;
    this.drag = null;
  }

  updateUndoButtons() {
    $('undo').disabled = this.undoStack.length === 0;
    $('redo').disabled = this.redoStack.length === 0;
  }

  restore(from, to) {
    if (!from.length) return false;
    const { pg, renderer, terrain } = this.app;
    const entry = from.pop();
    to.push({ text: pg.terrain_json(), menu: terrain.shown, switched: entry.switched });
    try {
      pg.load_terrain(entry.text);
      $('terrain').value = entry.menu;
      showError('edit-error', '');
      this.notice('');
      if (entry.switched && renderer) renderer.hold_top_view(false, pg);
      terrain.changed({ keepSelection: !entry.switched });
    } catch (e) { showError('edit-error', `could not restore the terrain: ${e}`); }
    this.updateUndoButtons();
    return true;
  }

  undo() { return this.restore(this.undoStack, this.redoStack); }
  redo() { return this.restore(this.redoStack, this.undoStack); }

  /** Keeps `entry` (`{text, menu, switched}`, the terrain before a change)
   * to undo; a new change drops what could be redone. */
  remember(entry) {
    this.undoStack.push(entry);
    if (this.undoStack.length > UNDO_MAX) this.undoStack.shift();
    this.redoStack = [];
    this.updateUndoButtons();
  }

  select(sel) {
    this.selection = sel;
    const r = this.app.renderer;
    if (r) r.set_selection(sel ? sel.kind : 'none', sel ? sel.index : 0);
    this.refresh();
  }

  /** The editor's fields for the item selected (or the terrain's own). */
  refresh() {
    const d = this.app.pg.describe_terrain();
    const box = $('fields');
    box.innerHTML = '';
    const sel = this.selection;
    let item, kind, title;
    if (sel && sel.kind === 'piece') { item = d.pieces[sel.index]; kind = 'piece'; }
    else if (sel && sel.kind === 'obstacle') { item = d.obstacles[sel.index]; kind = 'obstacle'; }
    if (item) title = `${item.kind} #${item.index}`;
    else { item = { fields: d.terrain, index: 0 }; kind = 'terrain'; title = `terrain “${d.name}” (click an item in the top view)`; }
    $('sel-title').textContent = title;
    $('delete').disabled = kind === 'terrain';
    for (const [field, value] of Object.entries(item.fields)) {
      const row = document.createElement('label');
      row.className = typeof value === 'boolean' ? 'row check' : 'row';
      row.innerHTML = `<span>${this.labels[field] || field}</span>`;
      const input = document.createElement('input');
      input.dataset.field = field;
      if (typeof value === 'boolean') {
        // A yes/no field is a checkbox; the core takes it as 1 or 0.
        input.type = 'checkbox'; input.checked = value;
        input.addEventListener('change', () => this.setField(input, { op: 'set', kind, index: item.index, field, value: input.checked ? 1 : 0 }, value));
      } else {
        input.type = 'number'; input.step = 'any'; input.value = value;
        input.addEventListener('change', () => {
          const v = input.value.trim() === '' ? NaN : Number(input.value);
          this.setField(input, { op: 'set', kind, index: item.index, field, value: v }, value);
        });
      }
      row.appendChild(input);
      box.appendChild(row);
    }
  }

  /** A field's edit: on refusal the field keeps what was typed, marked, with
   * the reason under it (and beside the view) and what the runway still
   * has; the next good edit clears it. */
  setField(input, edit, was) {
    const r = this.apply(edit, true, { refreshOnError: false });
    if (r.ok) return r;
    input.classList.add('invalid');
    input.setAttribute('aria-invalid', 'true');
    const kept = typeof was === 'boolean' ? (was ? 'ticked' : 'not ticked') : String(was);
    const why = `${r.message} The runway keeps ${kept}.`;
    input.title = why;
    const row = input.closest('.row');
    let note = row.nextElementSibling;
    if (!note || !note.classList.contains('field-error')) {
      note = document.createElement('div');
      note.className = 'field-error';
      note.setAttribute('role', 'alert');
      row.after(note);
    }
    note.textContent = why;
    return r;
  }

  /** A message beside the top view (`kind` 'error', 'warn' or 'note';
   * empty: hides it), with an Undo button when `undo`. */
  notice(msg, kind = 'error', { undo = false } = {}) {
    const box = $('view-notice');
    $('view-notice-text').textContent = msg || '';
    $('view-notice-undo').hidden = !undo;
    box.className = kind;
    box.hidden = !msg;
  }

  /** One edit, validated by the core. On success it can be undone, the top
   * view holds still, and an added item (the core says which) is selected;
   * on refusal the message says which rule refused it. */
  apply(edit, keepSelection = false, { refreshOnError = true } = {}) {
    const { pg, renderer } = this.app;
    const before = { text: pg.terrain_json(), menu: this.app.terrain.shown, switched: false };
    if (renderer) renderer.hold_top_view(true, pg);
    try {
      const added = pg.edit_terrain(edit);
      showError('edit-error', '');
      this.notice('');
      $('terrain').value = 'custom';
      this.remember(before);
      if (added) {
        this.selection = added;
        if (renderer) renderer.set_selection(added.kind, added.index);
        keepSelection = true;
      }
      this.app.terrain.changed({ keepSelection });
      // The edit is made, but no lane the bike fits is left: said beside the view.
      const lane = this.app.terrain.lane;
      if (lane) this.notice(`Made, but ${plainWords(lane.message, this.names)}.`, 'warn');
      return { ok: true };
    } catch (e) {
      const message = this.refused(e);
      if (refreshOnError) this.refresh();
      return { ok: false, error: String(e), message };
    }
  }

  /** Says beside the view and in the editor why an edit was refused, in
   * plain words; returns the sentence. */
  refused(e) {
    const message = `Not changed: ${plainWords(e, this.names)}.`.replace(/\.\.$/, '.');
    showError('edit-error', message);
    this.notice(message, 'error');
    return message;
  }

  deleteSelected() {
    if (this.selection) this.apply({ op: 'delete', kind: this.selection.kind, index: this.selection.index });
  }

  /** Where an added platform or obstacle goes: the last click in the top
   * view, else ahead of the bike. */
  pointForAdd() {
    if (this.lastMapPoint) return this.lastMapPoint;
    const state = this.app.episode.state;
    const h = state.heading_rad || 0;
    return { x_m: state.x_m + ADD_AHEAD_M * Math.cos(h), y_m: state.y_m + ADD_AHEAD_M * Math.sin(h) };
  }

  // ---------- a drag in the top view ----------

  /** A press at map point `p`: picks what is there (an obstacle near the
   * click before the road under it); returns whether a drag starts. */
  press(p) {
    const pg = this.app.pg;
    this.lastMapPoint = p;
    const hit = pg.pick(p.x_m, p.y_m, this.app.pickReachPx * p.m_per_px);
    this.select(hit);
    this.drag = hit ? { hit, start: p, moved: false, good: null } : null;
    return !!hit;
  }

  dragging() { return this.drag !== null; }

  /** The pointer at map point `p` (null: off the top view), at client
   * position (x, y) in the canvas' box: the item moves there (the core
   * validates each position); where the core refuses, it stays at the
   * last good one and the tip beside it says why. */
  move(p, x, y, free) {
    const drag = this.drag;
    if (!drag) return;
    p = p || drag.last || drag.start;
    drag.last = p;
    let dx = p.x_m - drag.start.x_m, dy = p.y_m - drag.start.y_m;
    if (!free) { dx = Math.round(dx / SNAP_M) * SNAP_M; dy = Math.round(dy / SNAP_M) * SNAP_M; }
    drag.moved = drag.moved || Math.hypot(p.x_m - drag.start.x_m, p.y_m - drag.start.y_m) > DRAG_START_PX * p.m_per_px;
    const tip = $('drag-tip');
    tip.hidden = !drag.moved;
    if (!drag.moved) return;
    tip.style.left = `${x + 14}px`; tip.style.top = `${y - 26}px`;
    const what = `${drag.hit.kind} #${drag.hit.index}`;
    try {
      this.app.pg.preview_edit({ op: 'move', kind: drag.hit.kind, index: drag.hit.index, dx_m: dx, dy_m: dy });
      drag.good = { dx, dy };
      drag.refused = null;
      tip.className = '';
      tip.textContent = `move ${what} by Δx ${dx.toFixed(2)} m, Δy ${dy.toFixed(2)} m${free ? '' : ` (snap ${SNAP_M} m; Alt: free)`}`;
    } catch (err) {
      tip.className = 'refused';
      tip.textContent = `${what} cannot go there: ${plainWords(err, this.names)}`;
      drag.refused = tip.textContent;
      drag.refusedWhy = `${what} cannot go there: ${err}`;
    }
  }

  /** The drop: the last good position becomes an edit; dropped where the
   * core refuses, nothing moves and the editor says why. */
  release() {
    const d = this.drag;
    if (!d) return;
    this.drag = null;
    $('drag-tip').hidden = true;
    this.app.pg.end_preview();
    if (d.moved && d.refused) this.refused(d.refusedWhy);
    else if (d.moved && d.good) this.apply({ op: 'move', kind: d.hit.kind, index: d.hit.index, dx_m: d.good.dx, dy_m: d.good.dy }, true);
  }
}
