// Files in and out: a terrain's JSON downloaded, and files dropped on the
// page or picked (an .onnx actor, a terrain .json).

import { $, showError } from './dom.js';

/** Offers `text` as a download named `name`. */
export function download(name, text) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// How many leading bytes decide whether a file is text.
const SNIFF_BYTES = 4096;

/** Whether `bytes` read as text: valid UTF-8 with no control characters
 * but tabs and line ends (an ONNX file is binary Protobuf). */
function looksLikeText(bytes) {
  const head = bytes.subarray(0, SNIFF_BYTES);
  try { new TextDecoder('utf-8', { fatal: true }).decode(head, { stream: head.length < bytes.length }); } catch (_) { return false; }
  return !head.some((b) => b < 0x20 && b !== 0x09 && b !== 0x0a && b !== 0x0d);
}

/** A file the person gave: an actor or a terrain, by its name, else by
 * what it holds: a text file that is JSON goes as a terrain, other text is
 * said to be neither, and anything else is tried as an actor. */
export async function handleFile(app, file) {
  if (/\.onnx$/i.test(file.name)) {
    await app.actors.load(new Uint8Array(await file.arrayBuffer()), file.name);
    return;
  }
  if (/\.json$/i.test(file.name) || file.type.includes('json')) {
    app.terrain.loadText(await file.text());
    return;
  }
  const bytes = new Uint8Array(await file.arrayBuffer());
  if (looksLikeText(bytes)) {
    const text = new TextDecoder().decode(bytes);
    if (/^\s*\{/.test(text)) { app.terrain.loadText(text); return; }
    showError('controller-error', `${file.name} is a text file, not something the page can use: drop a TD3 actor (an .onnx file, from sttw export or sttw.sb3.export_actor_onnx) or a terrain (a .json file, as Export writes).`);
    return;
  }
  await app.actors.load(bytes, file.name);
}

/** Files dropped anywhere on the page go to `handleFile`. */
export function bindDrop(app) {
  const zone = $('drop-zone');
  let depth = 0;
  window.addEventListener('dragenter', (e) => { e.preventDefault(); depth++; zone.hidden = false; });
  window.addEventListener('dragleave', () => { if (--depth <= 0) { depth = 0; zone.hidden = true; } });
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', async (e) => {
    e.preventDefault(); depth = 0; zone.hidden = true;
    for (const f of e.dataTransfer.files) await handleFile(app, f);
  });
}
