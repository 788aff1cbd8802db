// The panel's controls and the keyboard shortcuts, each a call on the app.

import { $, showError, cycle } from './dom.js';
import { download } from './files.js';

/** The speeds of the Speed menu, slowest first. */
const speeds = () => [...$('speed').options].map((o) => Number(o.value));

export function bindControls(app) {
  const { episode, editor, controllers, actors } = app;
  // On a finished episode one click starts a new one and plays it.
  $('play').onclick = () => { if (!episode.running()) { episode.reset(); episode.playing = true; } else { episode.playing = !episode.playing; } episode.updateReadout(); };
  $('step').onclick = () => { episode.playing = false; episode.step(1); };
  $('reset').onclick = () => episode.reset();
  $('turbo').onclick = () => episode.turbo();
  $('speed').onchange = (e) => app.setSpeed(Number(e.target.value));
  $('controller').onchange = (e) => controllers.set(e.target.value);
  $('actor').onchange = (e) => { if (e.target.value) actors.select(e.target.value); };
  $('actor-file-open').onclick = () => $('actor-file').click();
  $('actor-file').onchange = async (e) => {
    const f = e.target.files[0];
    if (f) await actors.load(new Uint8Array(await f.arrayBuffer()), f.name);
    e.target.value = '';
  };
  $('scenario').onchange = (e) => {
    try { app.pg.set_scenario(e.target.value); app.pg.reset(episode.seed()); episode.clearTrace(); episode.read(); showError('controller-error', ''); app.syncLink(); }
    catch (err) { showError('controller-error', err); }
  };
  $('seed').onchange = () => { episode.reset(); app.syncLink(); };
  $('terrain').onchange = (e) => app.terrain.pick(e.target.value);
  $('generate').onclick = () => { $('terrain').value = 'generated'; app.terrain.pick('generated'); };
  $('import').onclick = () => $('import-file').click();
  $('import-file').onchange = async (e) => { const f = e.target.files[0]; if (f) app.terrain.loadText(await f.text()); e.target.value = ''; };
  $('export').onclick = () => download(`${app.pg.describe_terrain().name || 'terrain'}.json`, app.pg.terrain_json());
  $('share').onclick = async () => {
    const url = await app.shareUrl();
    history.replaceState(null, '', url);
    try { await navigator.clipboard.writeText(url); $('share').textContent = 'Copied ✓'; }
    catch (_) { $('share').textContent = 'Link in address bar'; }
    setTimeout(() => { $('share').textContent = 'Copy link'; }, 1800);
  };
  $('load-text').onclick = () => app.terrain.loadText($('terrain-text').value);
  $('add-road').onclick = () => editor.apply({ op: 'add_road' });
  $('add-platform').onclick = () => { const p = editor.pointForAdd(); editor.apply({ op: 'add_platform', x_m: p.x_m, y_m: p.y_m }); };
  $('add-occluder').onclick = () => { const p = editor.pointForAdd(); editor.apply({ op: 'add_obstacle', x_m: p.x_m, y_m: p.y_m, occludes: true }); };
  $('add-obstacle').onclick = () => { const p = editor.pointForAdd(); editor.apply({ op: 'add_obstacle', x_m: p.x_m, y_m: p.y_m, occludes: false }); };
  $('delete').onclick = () => editor.deleteSelected();
  $('undo').onclick = () => editor.undo();
  $('view-notice-undo').onclick = () => editor.undo();
  $('view-notice-close').onclick = () => editor.notice('');
  $('redo').onclick = () => editor.redo();
  $('ghost').onchange = (e) => controllers.setGhost(e.target.value);
  $('grid-beside').onchange = (e) => { app.gridInset.hidden = !e.target.checked; };
  $('evaluate').onclick = () => app.evaluation.run();
  $('camera').onchange = (e) => app.setCamera(e.target.value);
  $('layout').onchange = (e) => app.setLayout(e.target.value);
  $('frame-all').onclick = () => app.frameAll();
  $('reset-view').onclick = () => app.resetView();
  $('zoom').oninput = (e) => app.renderer && app.renderer.set_top_zoom(Number(e.target.value));
  $('show-grid').onchange = (e) => app.renderer && app.renderer.set_show_grid(e.target.checked);
  $('help-btn').onclick = () => toggleHelp();
  $('help-close').onclick = () => toggleHelp(false);

  window.addEventListener('keydown', (e) => {
    const k = e.key;
    // In a field that takes text the keys type; Escape (or Enter in a
    // one-line field) hands them back to the page. On a menu, button or
    // checkbox left focused after a click the shortcut wins, and the
    // control does not also act on the key (a menu would jump to the
    // entry of the letter, a button or checkbox would be pressed again).
    if (takesText(e.target)) {
      if (k === 'Escape' || (k === 'Enter' && e.target.tagName === 'INPUT')) e.target.blur();
      return;
    }
    if (NAVIGATION_KEYS.has(k) && e.target.matches?.('select, input')) return; // arrows still work a menu or slider
    if (k === 'Enter' || k === 'Tab' || e.altKey) return;
    if (e.target !== document.body && e.target.matches?.('select, button, input') && isShortcut(k, e)) e.preventDefault();
    if ((e.ctrlKey || e.metaKey) && (k === 'z' || k === 'Z' || k === 'y')) {
      e.preventDefault();
      if (k === 'y' || e.shiftKey) editor.redo(); else editor.undo();
      return;
    }
    const s = speeds();
    if (k === ' ') { e.preventDefault(); $('play').click(); }
    else if (k === '.') $('step').click();
    else if (k === 'r') episode.reset();
    else if (k === 'n') { $('seed').value = Number($('seed').value) + 1; episode.reset(); app.syncLink(); }
    else if (k === 't') episode.turbo();
    else if (k === '+' || k === '=') app.setSpeed(s[Math.min(s.length - 1, s.indexOf(episode.speed) + 1)]);
    else if (k === '-') app.setSpeed(s[Math.max(0, s.indexOf(episode.speed) - 1)]);
    else if (k === 'c') cycle('camera', (v) => app.setCamera(v));
    else if (k === 'l') cycle('layout', (v) => app.setLayout(v));
    else if (k === 'f') app.frameAll();
    else if (k === 'v') app.resetView();
    else if (k === 'g') { $('show-grid').checked = !$('show-grid').checked; $('show-grid').onchange({ target: $('show-grid') }); }
    else if (k === 'p') cycle('controller', (v) => controllers.set(v), controllers.enabledNames());
    else if (k === 'Delete' || k === 'Backspace') $('delete').click();
    else if (k === 'Escape') { toggleHelp(false); editor.select(null); }
    else if (k === '?') toggleHelp();
  });
}

/** Keys that move within a menu or a slider: left to the control. */
const NAVIGATION_KEYS = new Set(['ArrowUp', 'ArrowDown', 'ArrowLeft', 'ArrowRight', 'Home', 'End', 'PageUp', 'PageDown']);

/** The keys `bindControls` acts on (the help card's list). */
const SHORTCUT_KEYS = new Set([' ', '.', 'r', 'n', 't', '+', '=', '-', 'c', 'l', 'g', 'p', 'Delete', 'Backspace', 'Escape', '?']);

function isShortcut(k, e) {
  return SHORTCUT_KEYS.has(k) || ((e.ctrlKey || e.metaKey) && (k === 'z' || k === 'Z' || k === 'y'));
}

/** Whether `el` is a field a person types text or numbers into. */
function takesText(el) {
  if (!el || !el.matches) return false;
  if (el.matches('textarea, [contenteditable=""], [contenteditable="true"]')) return true;
  return el.matches('input') && !['checkbox', 'radio', 'range', 'button', 'submit', 'reset', 'file', 'color'].includes(el.type);
}

/** Shows or hides the keyboard help (`show` undefined: toggles). */
function toggleHelp(show) { $('help').hidden = show === undefined ? !$('help').hidden : !show; }
