//! Is the finish line reachable from the start? A flood fill over the
//! passable runway on a fine grid.
//!
//! The grid is `reach_cell_m` (0.1 m): a cell is passable when its centre is
//! on the runway and outside every obstacle, and cells connect through
//! shared edges only (4-neighbours), so a diagonal touch of two pieces never
//! counts as a connection. A gap of 0.4 m, the narrowest the paper uses,
//! holds three or more cell centres and stays open.

use super::error::TerrainError;
use super::limits::TerrainLimits;
use super::model::Terrain;
use super::parts::{clip_line, PartSet};
use glam::DVec2;
use std::collections::VecDeque;

const BLOCKED: u8 = 0;
const FREE: u8 = 1;
const REACHED: u8 = 2;

struct Raster {
    origin: DVec2,
    cell_m: f64,
    nx: usize,
    ny: usize,
    cells: Vec<u8>,
}

impl Raster {
    fn centre(&self, ix: usize, iy: usize) -> DVec2 {
        self.origin + (DVec2::new(ix as f64, iy as f64) + 0.5) * self.cell_m
    }

    /// Sets every cell whose centre lies in a part of `set` to `value`,
    /// one column (a vertical line through the centres) at a time.
    fn paint(&mut self, set: &PartSet, value: u8, tolerance_m: f64) {
        for i in 0..set.len() {
            let b = set.parts[i].bbox;
            let to_index = |v: f64, n: usize| ((v / self.cell_m - 0.5).max(0.0) as usize).min(n - 1);
            let x0 = to_index(b.min.x - self.origin.x, self.nx).saturating_sub(1);
            let x1 = (to_index(b.max.x - self.origin.x, self.nx) + 1).min(self.nx - 1);
            for ix in x0..=x1 {
                let x = self.centre(ix, 0).x;
                let Some((lo, hi)) = clip_line(set.planes(i), DVec2::new(x, 0.0), DVec2::Y, tolerance_m) else {
                    continue;
                };
                let first = ((lo - self.origin.y) / self.cell_m - 0.5).ceil().max(0.0);
                let last = ((hi - self.origin.y) / self.cell_m - 0.5).floor().min((self.ny - 1) as f64);
                if first > last {
                    continue;
                }
                for iy in first as usize..=last as usize {
                    self.cells[iy * self.nx + ix] = value;
                }
            }
        }
    }
}

/// `Ok` when passable cells connect the start to a cell reaching
/// `finish_x_m` (its far edge at or past the line).
pub fn check_finish_reachable(t: &Terrain, lim: &TerrainLimits) -> Result<(), TerrainError> {
    let b = t.runway.bounds();
    let cell_m = lim.reach_cell_m;
    let span = b.size() / cell_m + 1.0;
    let cells_f = span.x.ceil() * span.y.ceil();
    if cells_f > lim.max_reach_cells as f64 {
        return Err(TerrainError::TooLarge {
            what: format!("the runway's bounding box in {cell_m} m reachability cells"),
            size: cells_f.min(usize::MAX as f64) as usize,
            max: lim.max_reach_cells,
        });
    }
    let (nx, ny) = (span.x.ceil() as usize, span.y.ceil() as usize);
    let mut r = Raster { origin: b.min - 0.5 * cell_m, cell_m, nx, ny, cells: vec![BLOCKED; nx * ny] };
    let tol = lim.boundary_tolerance_m;
    r.paint(&t.runway, FREE, tol);
    r.paint(&t.obstacles, BLOCKED, tol);

    let start = DVec2::new(t.start().x_m, t.start().y_m);
    let finish_x_m = t.finish_x_m();
    let s = ((start - r.origin) / cell_m).floor();
    let mut queue = VecDeque::new();
    for dy in -1..=1 {
        for dx in -1..=1 {
            let (ix, iy) = (s.x as i64 + dx, s.y as i64 + dy);
            if ix >= 0 && iy >= 0 && (ix as usize) < nx && (iy as usize) < ny {
                let c = iy as usize * nx + ix as usize;
                if r.cells[c] == FREE {
                    r.cells[c] = REACHED;
                    queue.push_back(c);
                }
            }
        }
    }
    let mut reached_x_m = start.x;
    while let Some(c) = queue.pop_front() {
        let (ix, iy) = (c % nx, c / nx);
        let far_edge_x_m = r.centre(ix, iy).x + 0.5 * cell_m;
        reached_x_m = reached_x_m.max(far_edge_x_m);
        if far_edge_x_m >= finish_x_m {
            return Ok(());
        }
        // A step to a neighbour also needs the segment between the two cell
        // centres passable, sampled every cell / (samples + 1): a gap (or
        // a sliver of obstacle) narrower than a cell but wider than that
        // spacing lies across every segment that crosses it, so the fill
        // sees it (a 5 cm gap in a road ends the runway there).
        let here = r.centre(ix, iy);
        let samples = lim.reach_edge_samples;
        let (cells, origin) = (&mut r.cells, r.origin);
        let mut visit = |n: usize| {
            if cells[n] != FREE {
                return;
            }
            let there = origin + (DVec2::new((n % nx) as f64, (n / nx) as f64) + 0.5) * cell_m;
            let open = (1..=samples).all(|k| {
                let p = here.lerp(there, k as f64 / (samples + 1) as f64);
                t.is_passable(p.x, p.y)
            });
            if open {
                cells[n] = REACHED;
                queue.push_back(n);
            }
        };
        if ix > 0 {
            visit(c - 1);
        }
        if ix + 1 < nx {
            visit(c + 1);
        }
        if iy > 0 {
            visit(c - nx);
        }
        if iy + 1 < ny {
            visit(c + nx);
        }
    }
    Err(TerrainError::FinishUnreachable { finish_x_m, reached_x_m })
}
