// The view's legend: only what is drawn now (a baseline's plan, a ghost,
// scenario II's force, an evaluation's failures, steps in the runway come
// and go), folded to one button on a narrow window or by a click.

import { $ } from './dom.js';

// The legend is read again this often, ms (what is drawn changes with the
// controller, the ghost, the scenario, an evaluation, an edit).
const REFRESH_MS = 300;
// At this window width and below the legend starts folded.
const NARROW_PX = 600;

/** Whether each entry of the legend (its `data-show` key) is drawn now. */
function drawn(state, marks) {
  return {
    trail: true,
    finish: true,
    plan: marks.plan_points > 0,
    ghost: !!state.ghost,
    force: state.scenario === 'force',
    fail: marks.fail > 0,
    step: marks.step > 0,
  };
}

export class Legend {
  /** `app` gives the Playground and the episode's state. */
  constructor(app) {
    this.app = app;
    this.box = $('legend');
    $('legend-toggle').onclick = () => this.fold(!this.folded);
    this.fold(window.innerWidth <= NARROW_PX);
  }

  fold(on) {
    this.folded = on;
    this.box.classList.toggle('folded', on);
    const t = $('legend-toggle');
    t.textContent = on ? 'legend ▸' : 'legend ▾';
    t.setAttribute('aria-expanded', String(!on));
    t.title = on ? 'show the legend' : 'fold the legend';
  }

  /** Shows the entries of what is drawn, hides the rest; returns their keys. */
  update() {
    const show = drawn(this.app.episode.state || {}, this.app.pg.mark_counts());
    for (const el of this.box.querySelectorAll('[data-show]')) el.hidden = !show[el.dataset.show];
    return Object.keys(show).filter((k) => show[k]);
  }

  start() {
    this.update();
    setInterval(() => this.update(), REFRESH_MS);
  }
}
