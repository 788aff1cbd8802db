// Editing the terrain: the item selected, its fields (labels and units
// from the core's table, `terrain::edit::EDIT_FIELDS`), edits validated by
// the core, a drag in the top view, and undo / redo.

import { $, showError } from './dom.js';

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
    this.labels = Object.fromEntries(fields.map((f) => [f.name, `${f.label} (${f.unit})`]));
    this.undoStack = [];   // terrain JSON before each edit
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
    const pg = this.app.pg;
    const text = from.pop();
    to.push(pg.terrain_json());
    try {
      pg.load_terrain(text);
      $('terrain').value = 'custom';
      showError('edit-error', '');
      this.app.terrain.changed({ keepSelection: true });
    } catch (e) { showError('edit-error', `could not restore the terrain: ${e}`); }
    this.updateUndoButtons();
    return true;
  }

  undo() { return this.restore(this.undoStack, this.redoStack); }
  redo() { return this.restore(this.redoStack, this.undoStack); }

  /** A terrain that is not an edit of this one: the undo history starts again. */
  forgetHistory() {
    this.undoStack = []; this.redoStack = [];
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
      row.className = 'row';
      row.innerHTML = `<span>${this.labels[field] || field}</span>`;
      const input = document.createElement('input');
      input.type = 'number'; input.step = 'any'; input.value = value; input.dataset.field = field;
      input.addEventListener('change', () => this.apply({ op: 'set', kind, index: item.index, field, value: Number(input.value) }, true));
      row.appendChild(input);
      box.appendChild(row);
    }
  }

  /** One edit, validated by the core. On success it can be undone, the top
   * view holds still, and an added item (the core says which) is selected;
   * on refusal the message says which rule refused it. */
  apply(edit, keepSelection = false) {
    const { pg, renderer } = this.app;
    const before = pg.terrain_json();
    if (renderer) renderer.hold_top_view(true, pg);
    try {
      const added = pg.edit_terrain(edit);
      showError('edit-error', '');
      $('terrain').value = 'custom';
      this.undoStack.push(before);
      if (this.undoStack.length > UNDO_MAX) this.undoStack.shift();
      this.redoStack = [];
      this.updateUndoButtons();
      if (added) {
        this.selection = added;
        if (renderer) renderer.set_selection(added.kind, added.index);
        keepSelection = true;
      }
      this.app.terrain.changed({ keepSelection });
      return { ok: true };
    } catch (e) {
      showError('edit-error', `Edit rejected: ${e}`);
      this.refresh();
      return { ok: false, error: String(e) };
    }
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
      tip.textContent = `${what} cannot go there: ${err}`;
      drag.refused = tip.textContent;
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
    if (d.moved && d.refused) showError('edit-error', `Edit rejected: ${d.refused}`);
    else if (d.moved && d.good) this.apply({ op: 'move', kind: d.hit.kind, index: d.hit.index, dx_m: d.good.dx, dy_m: d.good.dy }, true);
  }
}
