// The renderer: WebGPU where the browser has it, WebGL2 otherwise
// (`?backend=webgl2` or `webgpu` forces one), and the badge that says which.

import { $ } from './dom.js';

/** A renderer on a fresh `$('view')` canvas for the first backend that
 * works; `beforeTry()` sizes the canvas. Resolves to `{ r, notes }` (why
 * the others failed), or rejects when none works. */
export async function makeRenderer(createRenderer, beforeTry) {
  const forced = new URLSearchParams(location.search).get('backend');
  const order = forced ? [forced] : (navigator.gpu ? ['webgpu', 'webgl2'] : ['webgl2']);
  const notes = [];
  for (const b of order) {
    // A canvas keeps the first context type it was asked for: a fresh one per try.
    const old = $('view');
    const fresh = old.cloneNode(false);
    old.replaceWith(fresh);
    try {
      if (b === 'webgpu') {
        const a = navigator.gpu && await navigator.gpu.requestAdapter();
        if (!a) throw new Error('the browser has navigator.gpu but no adapter');
      }
      beforeTry();
      const r = await createRenderer(fresh, b);
      return { r, notes };
    } catch (e) {
      notes.push(`${b}: ${e}`);
    }
  }
  throw new Error(`no graphics backend works here (${notes.join('; ')})`);
}

/** The header's badge: which API draws, on what adapter, and why another did not. */
export function showBackend(r, notes) {
  const backend = r.backend();
  const badge = $('backend');
  badge.textContent = backend === 'webgpu' ? 'WebGPU' : 'WebGL2';
  badge.className = `badge ${backend}`;
  const adapter = r.adapter_name().trim();
  badge.title = `drawing with ${badge.textContent}${adapter ? ` on “${adapter}”` : ' (the browser names no adapter)'}${notes.length ? ` (${notes.join('; ')})` : ''}`;
  return backend;
}
