//! A uniform grid over the terrain listing, per cell, the convex parts that
//! overlap it: a point query reads one short list instead of every part.

use super::geometry::{convex_overlap, Aabb};
use super::limits::TerrainLimits;
use super::parts::PartSet;
use glam::DVec2;

/// Cells of `cell_m` over `bounds`, each with the parts overlapping it, in
/// compressed rows (`starts[c]..starts[c + 1]` indexes `items`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GridIndex {
    origin: DVec2,
    cell_m: f64,
    nx: usize,
    ny: usize,
    starts: Vec<u32>,
    items: Vec<u32>,
}

/// An inclusive range of grid cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellRange {
    pub x0: usize,
    pub x1: usize,
    pub y0: usize,
    pub y1: usize,
}

impl GridIndex {
    /// Indexes `parts` over `bounds` (which must contain them).
    pub fn build(bounds: Aabb, parts: &PartSet, lim: &TerrainLimits) -> Self {
        if bounds.is_empty() {
            return Self::default();
        }
        // A margin so points on the outermost outlines fall inside a cell.
        let pad = DVec2::splat(lim.min_edge_m);
        let bounds = Aabb { min: bounds.min - pad, max: bounds.max + pad };
        let size = bounds.size().max(DVec2::splat(lim.index_cell_m));
        let area_cells = (size.x / lim.index_cell_m) * (size.y / lim.index_cell_m);
        let grow = (area_cells / lim.max_index_cells as f64).sqrt().max(1.0);
        let cell_m = lim.index_cell_m * grow;
        let nx = ((size.x / cell_m).ceil() as usize).max(1);
        let ny = ((size.y / cell_m).ceil() as usize).max(1);
        let mut grid = Self { origin: bounds.min, cell_m, nx, ny, starts: vec![0; nx * ny + 1], items: Vec::new() };
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for (i, part) in parts.parts.iter().enumerate() {
            let Some(r) = grid.cells_overlapping(&part.bbox) else { continue };
            for cy in r.y0..=r.y1 {
                for cx in r.x0..=r.x1 {
                    // Grown by the boundary tolerance: a point that counts as on
                    // a part must find it in its cell.
                    let tol = DVec2::splat(lim.boundary_tolerance_m);
                    let lo = grid.origin + DVec2::new(cx as f64, cy as f64) * cell_m - tol;
                    let hi = lo + DVec2::splat(cell_m) + 2.0 * tol;
                    let cell = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
                    if convex_overlap(parts.vertices(i), &cell) {
                        pairs.push(((cy * nx + cx) as u32, i as u32));
                    }
                }
            }
        }
        pairs.sort_unstable();
        for &(c, _) in &pairs {
            grid.starts[c as usize + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.starts[c + 1] += grid.starts[c];
        }
        grid.items = pairs.into_iter().map(|(_, i)| i).collect();
        grid
    }

    /// The parts that may contain `p` (empty outside the grid).
    #[inline]
    pub fn at(&self, p: DVec2) -> &[u32] {
        let q = (p - self.origin) / self.cell_m;
        if !(q.x >= 0.0 && q.y >= 0.0) {
            return &[];
        }
        let (cx, cy) = (q.x as usize, q.y as usize);
        if cx >= self.nx || cy >= self.ny {
            return &[];
        }
        self.cell(cx, cy)
    }

    #[inline]
    pub fn cell(&self, cx: usize, cy: usize) -> &[u32] {
        let c = cy * self.nx + cx;
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// The cells a box touches, clamped to the grid; `None` if it misses.
    pub fn cells_overlapping(&self, b: &Aabb) -> Option<CellRange> {
        if self.nx == 0 || b.is_empty() {
            return None;
        }
        let lo = (b.min - self.origin) / self.cell_m;
        let hi = (b.max - self.origin) / self.cell_m;
        let (nx, ny) = (self.nx as f64, self.ny as f64);
        if !(hi.x >= 0.0 && hi.y >= 0.0 && lo.x < nx && lo.y < ny) {
            return None;
        }
        let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
        Some(CellRange {
            x0: clamp(lo.x, self.nx),
            x1: clamp(hi.x, self.nx),
            y0: clamp(lo.y, self.ny),
            y1: clamp(hi.y, self.ny),
        })
    }
}
