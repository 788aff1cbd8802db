// Share links: everything that decides what the page runs and shows travels
// in the URL's hash, as `key=value` pairs (URLSearchParams):
//
//   controller=NAME       the controller driving (the core's registry)
//   actor=PATH            the TD3 actor: a path under models/ (the committed
//                         model or a record), or file:NAME for a file that was
//                         dropped on the page (a link cannot carry the file)
//   scenario=NAME, seed=N, speed=X
//   camera=PRESET         chase, side or bird; or orbit:YAW,PITCH,DIST,FOV,X,Y,Z
//                         turning about the bike ((X, Y, Z) the pivot's offset
//                         from the bike, m), or orbit-point:YAW,PITCH,DIST,FOV,X,Y,Z
//                         about a map point (X, Y, Z), picked by a double-click
//                         or "frame all" (rad, rad, m, deg, m)
//   t=…                   the terrain: its JSON text, deflate-raw compressed
//                         and base64url encoded (last, so a link cut short
//                         loses the terrain and says so, never a setting)
//
// A link of the old form (`#t=…` alone) reads as before.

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

// Decimals an orbit camera's numbers keep in a link (0.1 mm, 0.0001 rad).
const CAMERA_DECIMALS = 4;

/** The hash (without `#`) for `s`: `{terrainJson, controller, actor,
 * scenario, seed, speed, camera}`; fields left out are not written. */
export async function encodeLink(s) {
  const q = new URLSearchParams();
  for (const k of ['controller', 'actor', 'scenario', 'seed', 'speed']) if (s[k] !== undefined && s[k] !== null) q.set(k, String(s[k]));
  if (s.camera) {
    const c = s.camera;
    if (c.mode === 'orbit') {
      const point = c.pivot === 'point';
      const n = [c.yaw_rad, c.pitch_rad, c.distance_m, c.orbit_fov_deg, ...(point ? c.pivot_m : c.pan_m)];
      q.set('camera', `${point ? 'orbit-point' : 'orbit'}:${n.map((v) => Number(v.toFixed(CAMERA_DECIMALS))).join(',')}`);
    } else q.set('camera', c.mode);
  }
  if (s.terrainJson) q.set('t', await compress(s.terrainJson));
  // URLSearchParams writes `:` and `,` as %3A and %2C; they are safe in a hash.
  return q.toString().replace(/%3A/g, ':').replace(/%2C/g, ',');
}

/** The page's address with `hash` (from `encodeLink`). */
export function linkUrl(hash) {
  return `${location.origin}${location.pathname}#${hash}`;
}

/** Puts `hash` in the address bar (no history entry, no `hashchange`). */
export function replaceHash(hash) {
  try { history.replaceState(null, '', `#${hash}`); } catch (_) { /* no hash: fine */ }
}

/** What a link's hash says (`null` without one): `{terrain, controller,
 * actor, scenario, seed, speed, camera, problems}`. `terrain` is `{text}`
 * or `{damaged: true}` (the text does not decode: cut short, mistyped);
 * `camera` is `{mode}` or an orbit's `{mode: 'orbit', pivot: 'bike' |
 * 'point', yaw_rad, pitch_rad, distance_m, fov_deg, at_m}` (`at_m`: the
 * pivot's offset from the bike, or the point); `problems` lists what could
 * not be read, in words. */
export async function readLink(hash = location.hash) {
  const h = hash.replace(/^#/, '');
  if (!h) return null;
  const q = new URLSearchParams(h);
  const out = { problems: [] };
  if (q.has('t')) {
    try { out.terrain = { text: await decompress(q.get('t')) }; } catch (_) { out.terrain = { damaged: true }; }
  }
  for (const k of ['controller', 'actor', 'scenario']) if (q.has(k)) out[k] = q.get(k);
  if (q.has('seed')) {
    const v = q.get('seed');
    if (/^\d+$/.test(v)) out.seed = v; else out.problems.push(`seed “${v}” is not a whole number ≥ 0`);
  }
  if (q.has('speed')) {
    const v = Number(q.get('speed'));
    if (Number.isFinite(v) && v > 0) out.speed = v; else out.problems.push(`speed “${q.get('speed')}” is not a positive number`);
  }
  if (q.has('camera')) {
    const v = q.get('camera');
    const m = v.match(/^(orbit|orbit-point):(.*)$/);
    if (m) {
      const n = m[2].split(',').map((x) => (x.trim() === '' ? NaN : Number(x)));
      if (n.length === 7 && n.every(Number.isFinite)) {
        out.camera = { mode: 'orbit', pivot: m[1] === 'orbit' ? 'bike' : 'point', yaw_rad: n[0], pitch_rad: n[1], distance_m: n[2], fov_deg: n[3], at_m: n.slice(4) };
      } else out.problems.push(`camera “${v}” is not seven numbers (yaw, pitch, distance, field of view, x, y, z)`);
    } else out.camera = { mode: v };
  }
  return out;
}
