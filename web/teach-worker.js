// "Teach it this runway", off the page's thread: sttw-train's fine-tune
// (the loop of `sttw train`, through the wasm Teacher) of the current TD3
// actor on the page's runway, one episode at a time. Between episodes it
// yields to its message queue, so "pause" takes effect when the running
// episode ends (an episode is one synchronous call). js/teach.js drives it.
//
// Messages in:  {cmd: 'start', terrainJson, actor, critics, params}
//               {cmd: 'pause'} | {cmd: 'resume'} | {cmd: 'stop'}
// Messages out: {started: params, before: the untaught actor's noise-free run}
//               {episode: FineTuneEpisode}
//               {paused} | {resumed} | {done: true, onnx, episodes}
//               {error}

import init, { Teacher } from './pkg/sttw.js';

let ready = null;
let teacher = null;
let paused = false;
let stopped = false;
let wake = null;

/** Resolves once the message queue has been looked at (and, while
 * paused, once resumed or stopped). */
async function breathe() {
  // Two turns of the event loop: a message that arrived during the
  // episode is handled before the next one starts (timers and messages
  // are separate task queues).
  for (let i = 0; i < 2; i++) await new Promise((r) => setTimeout(r, 0));
  if (paused && !stopped) await new Promise((r) => { wake = r; });
}

function finish() {
  const onnx = teacher.actor_onnx();
  self.postMessage({ done: true, onnx, episodes: Number(teacher.episodes()) }, [onnx.buffer]);
}

async function train() {
  while (!teacher.finished() && !stopped) {
    await breathe();
    if (stopped) break;
    const episode = teacher.episode();
    self.postMessage({ episode });
  }
  finish();
}

self.onmessage = async ({ data }) => {
  try {
    if (data.cmd === 'start') {
      ready = ready || init();
      await ready;
      teacher?.free();
      paused = false;
      stopped = false;
      teacher = new Teacher(data.terrainJson, data.actor, data.critics || new Uint8Array(), data.params);
      self.postMessage({ started: teacher.params(), before: teacher.evaluate() });
      await train();
    } else if (data.cmd === 'pause') {
      paused = true;
      self.postMessage({ paused: true });
    } else if (data.cmd === 'resume' || data.cmd === 'stop') {
      paused = false;
      stopped = data.cmd === 'stop';
      if (wake) { const w = wake; wake = null; w(); }
      if (!stopped) self.postMessage({ resumed: true });
    }
  } catch (e) {
    self.postMessage({ error: String(e) });
  }
};
