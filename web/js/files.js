// Files in and out: a terrain's JSON downloaded, and files dropped on the
// page or picked (an .onnx actor, a terrain .json).

import { $ } from './dom.js';

/** Offers `text` as a download named `name`. */
export function download(name, text) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

/** A file the person gave: an actor or a terrain, by its name. */
export async function handleFile(app, file) {
  if (/\.onnx$/i.test(file.name)) {
    await app.actors.load(new Uint8Array(await file.arrayBuffer()), file.name);
  } else if (/\.json$/i.test(file.name) || file.type.includes('json')) {
    app.terrain.loadText(await file.text());
  } else {
    // Unknown extension: try it as an actor, which gives the clearest message.
    await app.actors.load(new Uint8Array(await file.arrayBuffer()), file.name);
  }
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
