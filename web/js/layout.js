// The page's folds: each panel section folds by its heading, the whole
// panel folds to its Play / Step / Reset / Turbo buttons (the header's ☰),
// and the plots fold under their bar. A short window (a 1000 × 650 laptop
// screen) starts with the plots folded, so the view keeps at least half of
// it; a person's own fold wins from then on.

import { $ } from './dom.js';

// Windows this short (CSS px) start with the plots folded: with them open
// the view would get less than half the window.
const SHORT_WINDOW_PX = 760;

/** Folds (`fold` true) or opens an element with a toggle button `btn`. */
function setFolded(el, btn, fold) {
  el.classList.toggle('folded', fold);
  if (btn) btn.setAttribute('aria-expanded', String(!fold));
}

export function bindLayout() {
  // Each section of the panel folds by its heading.
  for (const fs of document.querySelectorAll('#panel fieldset')) {
    const legend = fs.querySelector('legend');
    if (!legend) continue;
    legend.tabIndex = 0;
    legend.setAttribute('role', 'button');
    legend.setAttribute('aria-expanded', 'true');
    legend.title = 'fold / unfold this section';
    const toggle = () => setFolded(fs, legend, !fs.classList.contains('folded'));
    legend.addEventListener('click', toggle);
    legend.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); toggle(); } });
  }
  // The whole panel: down to the episode's buttons.
  const panel = $('panel'), panelBtn = $('panel-btn');
  panelBtn.onclick = () => { setFolded(panel, panelBtn, !panel.classList.contains('folded')); };
  // The plots.
  const plots = $('plots-box'), plotsBtn = $('plots-btn');
  plotsBtn.onclick = () => { setFolded(plots, plotsBtn, !plots.classList.contains('folded')); };
  if (window.innerHeight < SHORT_WINDOW_PX) setFolded(plots, plotsBtn, true);
}
