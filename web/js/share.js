// Share links: the terrain travels in the URL's hash as `#t=` + its JSON
// text, deflate-raw compressed and base64url encoded.

async function compress(text) {
  const stream = new Blob([text]).stream().pipeThrough(new CompressionStream('deflate-raw'));
  const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
  let bin = '';
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

async function decompress(b64) {
  const bin = atob(b64.replace(/-/g, '+').replace(/_/g, '/'));
  const bytes = Uint8Array.from(bin, (c) => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate-raw'));
  return await new Response(stream).text();
}

/** The page's address with `terrainJson` in its hash. */
export async function shareUrl(terrainJson) {
  return `${location.origin}${location.pathname}#t=${await compress(terrainJson)}`;
}

/** Puts `terrainJson` in the address bar's hash (no history entry). */
export async function syncHash(terrainJson) {
  try { history.replaceState(null, '', `#t=${await compress(terrainJson)}`); } catch (_) { /* no hash: fine */ }
}

/** The terrain a link carries: `null` without one, `{ text }` when it
 * decodes, `{ damaged: true }` when it does not (cut short, mistyped). */
export async function terrainInHash() {
  const m = location.hash.match(/^#t=(.+)$/);
  if (!m) return null;
  try { return { text: await decompress(m[1]) }; } catch (_) { return { damaged: true }; }
}
