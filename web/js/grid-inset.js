// The sensor grid beside the view: the 41 × 41 grid the robot sees, one
// pixel a cell, in the colours the views draw it with (the renderer's, from
// `Playground.grid_class_colours()`).

export class GridInset {
  /** `colours[k]`: the RGB of grid class k (passable, blocked, hidden). */
  constructor(canvas, colours) {
    this.canvas = canvas;
    this.colours = colours;
  }

  get hidden() { return this.canvas.hidden; }
  set hidden(on) { this.canvas.hidden = on; }

  /** Draws the grid `classesNow()` gives (row-major, `Playground.grid_classes()`;
   * asked only while the inset shows): the robot's forward up (row 0,
   * nearest, at the bottom), its left at the left. */
  draw(classesNow) {
    const c = this.canvas;
    if (c.hidden) return;
    const classes = classesNow();
    const side = Math.round(Math.sqrt(classes.length));
    if (c.width !== side || c.height !== side) { c.width = side; c.height = side; }
    const g = c.getContext('2d');
    const img = g.createImageData(side, side);
    for (let row = 0; row < side; row++) {
      for (let col = 0; col < side; col++) {
        // Row 0 nearest (drawn at the bottom); column 0 is the robot's left (+2.5 m), drawn at the left.
        const k = row * side + col, px = ((side - 1 - row) * side + col) * 4;
        const [r, gg, b] = this.colours[classes[k]] || [0, 0, 0];
        img.data.set([r, gg, b, 255], px);
      }
    }
    g.putImageData(img, 0, 0);
  }

  /** What is drawn: whether it is hidden, and the pixels of each class. */
  counts() {
    const c = this.canvas;
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const counts = this.colours.map(() => 0);
    for (let i = 0; i < d.length; i += 4) {
      const k = this.colours.findIndex(([r, g, b]) => r === d[i] && g === d[i + 1] && b === d[i + 2]);
      if (k >= 0) counts[k]++;
    }
    return { hidden: c.hidden, counts };
  }
}
