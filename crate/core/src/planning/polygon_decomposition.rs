//! "Ryou's method" (the paper's [46]): the free space decomposed into convex
//! polygons, the sequence of polygons from the start's to the goal's found
//! on the face graph, and a path through that sequence.
//!
//! The decomposition is a constrained Delaunay triangulation (`spade`) of
//! the free space's boundary, keeping the triangles inside it: convex cells
//! that meet along whole edges (the portals). The polygon sequence is a
//! Dijkstra search on the face graph (cells adjacent across a portal, cost
//! the distance between portal midpoints). The path runs through the
//! portals' midpoints; [`super::smooth_path`] then pulls it taut.

use super::error::PlanError;
use super::free_space::FreeSpace;
use glam::DVec2;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A portal between two cells: the shared edge's ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Portal {
    pub to: usize,
    pub a: DVec2,
    pub b: DVec2,
}

impl Portal {
    pub fn midpoint(&self) -> DVec2 {
        0.5 * (self.a + self.b)
    }
}

/// The free space as convex cells (triangles) and their face graph.
#[derive(Debug, Clone)]
pub struct Decomposition {
    /// Cells, counter-clockwise.
    pub cells: Vec<[DVec2; 3]>,
    /// Portals out of each cell.
    pub adjacency: Vec<Vec<Portal>>,
}

impl Decomposition {
    /// Triangulates `free` with its boundary as constraints.
    pub fn of(free: &FreeSpace) -> Result<Self, PlanError> {
        let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> = ConstrainedDelaunayTriangulation::new();
        for poly in &free.region().0 {
            for ring in std::iter::once(poly.exterior()).chain(poly.interiors()) {
                let mut handles = Vec::with_capacity(ring.0.len());
                for c in &ring.0 {
                    let h =
                        cdt.insert(Point2::new(c.x, c.y)).map_err(|_| PlanError::NoFreeSpace { margin_m: f64::NAN })?;
                    handles.push(h);
                }
                for w in handles.windows(2) {
                    if w[0] != w[1] && cdt.can_add_constraint(w[0], w[1]) {
                        cdt.add_constraint(w[0], w[1]);
                    }
                }
            }
        }
        let mut index = vec![usize::MAX; cdt.num_all_faces()];
        let mut cells = Vec::new();
        for face in cdt.inner_faces() {
            let [a, b, c] = face.positions().map(|p| DVec2::new(p.x, p.y));
            if free.contains((a + b + c) / 3.0) {
                index[face.fix().index()] = cells.len();
                cells.push([a, b, c]);
            }
        }
        let mut adjacency = vec![Vec::new(); cells.len()];
        for face in cdt.inner_faces() {
            let from = index[face.fix().index()];
            if from == usize::MAX {
                continue;
            }
            for edge in face.adjacent_edges() {
                if edge.is_constraint_edge() {
                    continue;
                }
                let to = match edge.rev().face().as_inner() {
                    Some(f) => index[f.fix().index()],
                    None => continue,
                };
                if to == usize::MAX {
                    continue;
                }
                let [p, q] = edge.positions().map(|p| DVec2::new(p.x, p.y));
                adjacency[from].push(Portal { to, a: p, b: q });
            }
        }
        Ok(Self { cells, adjacency })
    }

    /// The cell containing `p` (boundary included), if any.
    pub fn cell_at(&self, p: DVec2) -> Option<usize> {
        self.cells.iter().position(|t| in_triangle(t, p))
    }

    /// The cheapest cell sequence from the cell of `start` to that of
    /// `goal`, with the portals crossed (one fewer than cells).
    pub fn polygon_sequence(&self, start: DVec2, goal: DVec2) -> Result<(Vec<usize>, Vec<Portal>), PlanError> {
        let s = self.cell_at(start).ok_or(PlanError::StartNotFree { x_m: start.x, y_m: start.y })?;
        let g = self.cell_at(goal).ok_or(PlanError::Disconnected)?;
        // Dijkstra on cells; a cell's position is where the path enters it.
        let n = self.cells.len();
        let mut cost = vec![f64::INFINITY; n];
        let mut entry = vec![start; n];
        let mut came: Vec<Option<(usize, Portal)>> = vec![None; n];
        let mut heap = BinaryHeap::new();
        cost[s] = 0.0;
        heap.push(Item { cost: 0.0, cell: s });
        while let Some(Item { cost: c, cell }) = heap.pop() {
            if c > cost[cell] {
                continue;
            }
            if cell == g {
                break;
            }
            for portal in &self.adjacency[cell] {
                let m = portal.midpoint();
                let nc = c + (m - entry[cell]).length();
                if nc < cost[portal.to] {
                    cost[portal.to] = nc;
                    entry[portal.to] = m;
                    came[portal.to] = Some((cell, *portal));
                    heap.push(Item { cost: nc, cell: portal.to });
                }
            }
        }
        if !cost[g].is_finite() {
            return Err(PlanError::Disconnected);
        }
        let (mut cells, mut portals) = (vec![g], Vec::new());
        let mut at = g;
        while let Some((prev, portal)) = came[at] {
            cells.push(prev);
            portals.push(portal);
            at = prev;
        }
        cells.reverse();
        portals.reverse();
        Ok((cells, portals))
    }
}

/// Plans start → `goal` through the portal midpoints of the cheapest
/// polygon sequence.
pub fn plan_polygon_decomposition(free: &FreeSpace, goal: DVec2) -> Result<Vec<DVec2>, PlanError> {
    let start = free.start();
    if !free.contains(start) {
        return Err(PlanError::StartNotFree { x_m: start.x, y_m: start.y });
    }
    let dec = Decomposition::of(free)?;
    let (_, portals) = dec.polygon_sequence(start, goal)?;
    let mut path = vec![start];
    path.extend(portals.iter().map(Portal::midpoint));
    path.push(goal);
    Ok(path)
}

fn in_triangle(t: &[DVec2; 3], p: DVec2) -> bool {
    let cross = |a: DVec2, b: DVec2| (b - a).perp_dot(p - a);
    let (d0, d1, d2) = (cross(t[0], t[1]), cross(t[1], t[2]), cross(t[2], t[0]));
    let tol = -1e-12;
    (d0 >= tol && d1 >= tol && d2 >= tol) || (d0 <= -tol && d1 <= -tol && d2 <= -tol)
}

#[derive(PartialEq)]
struct Item {
    cost: f64,
    cell: usize,
}

impl Eq for Item {}

impl Ord for Item {
    fn cmp(&self, other: &Self) -> Ordering {
        other.cost.total_cmp(&self.cost).then_with(|| other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
