// Small helpers for the page's elements.

/** The element with id `id`. */
export const $ = (id) => document.getElementById(id);

/** An error shown next to the control that caused it (`msg` empty: cleared). */
export function showError(id, msg) {
  $(id).textContent = msg ? String(msg) : '';
}

/** Sets a select to the entry after its current one (wrapping) among
 * `values` (by default every entry it has) and calls `fn` with it. */
export function cycle(selId, fn, values = [...$(selId).options].map((o) => o.value)) {
  const i = (values.indexOf($(selId).value) + 1) % values.length;
  $(selId).value = values[i];
  fn(values[i]);
}
