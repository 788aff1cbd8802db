//! Artificial potential field (Khatib 1986; the paper's [37], eq. 10):
//! U = U_att + U_rep, followed down its gradient from the start.
//!
//! U_att is conic (|F_att| = `k_att`, pointing at the goal), so the pull does
//! not grow with distance over a 100 m map; U_rep = ½ η (1/d − 1/ρ₀)² for
//! each free-space boundary edge nearer than ρ₀ (d the distance to that
//! edge), the classic FIRAS term. The descent takes fixed steps along the
//! total force. It stalls where the forces balance, as APF does in front of
//! a wall whose opening lies to the side of the line to the goal: that is a
//! [`PlanError::LocalMinimum`] carrying the path so far, a result.

use super::error::PlanError;
use super::free_space::FreeSpace;
use geo::{Coord, Point};
use glam::DVec2;
use rstar::PointDistance;

/// Tunables of the field and the descent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfParams {
    /// Magnitude of the attractive force (conic potential), 1/m units of U.
    pub k_att: f64,
    /// Repulsive gain η, m.
    pub eta: f64,
    /// Influence distance ρ₀ of an edge, m: 0.5 m reaches across a 1 m road's
    /// 0.7 m free lane, so both kerbs centre the descent.
    pub influence_m: f64,
    /// Descent step, m.
    pub step_m: f64,
    /// Stall test: the descent has a local minimum if it got less than
    /// `stall_progress_m` closer to the goal over `stall_window` steps.
    pub stall_window: usize,
    pub stall_progress_m: f64,
    /// Step budget, as a multiple of the straight-line distance in steps.
    pub max_steps_factor: f64,
}

impl Default for ApfParams {
    fn default() -> Self {
        Self {
            k_att: 1.0,
            eta: 0.01,
            influence_m: 0.5,
            step_m: 0.05,
            stall_window: 100,
            stall_progress_m: 0.25,
            max_steps_factor: 4.0,
        }
    }
}

/// The total force −∇U at `p` toward `goal`.
pub fn force(free: &FreeSpace, p: DVec2, goal: DVec2, params: &ApfParams) -> DVec2 {
    let to_goal = goal - p;
    let f_att = if to_goal.length() > 1e-9 { to_goal.normalize() * params.k_att } else { DVec2::ZERO };
    let q = Point::new(p.x, p.y);
    let mut f_rep = DVec2::ZERO;
    for edge in free.boundary_within(p, params.influence_m) {
        let d = edge.distance_2(&q).sqrt().max(1e-4);
        let nearest = nearest_on(edge.start, edge.end, p);
        let away = (p - nearest) / d;
        let magnitude = params.eta * (1.0 / d - 1.0 / params.influence_m) / (d * d);
        f_rep += away * magnitude.max(0.0);
    }
    f_att + f_rep
}

fn nearest_on(a: Coord<f64>, b: Coord<f64>, p: DVec2) -> DVec2 {
    let (a, b) = (DVec2::new(a.x, a.y), DVec2::new(b.x, b.y));
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-18)).clamp(0.0, 1.0);
    a + ab * t
}

/// Descends the field from the free space's start to `goal`. Succeeds once
/// the descent crosses the finish line.
pub fn plan_apf(free: &FreeSpace, goal: DVec2, params: &ApfParams) -> Result<Vec<DVec2>, PlanError> {
    if !(params.step_m > 0.0 && params.step_m.is_finite()) {
        return Err(PlanError::BadParam {
            field: "step_m",
            value: params.step_m,
            rule: "must be a positive finite number",
        });
    }
    let start = free.start();
    if !free.contains(start) {
        return Err(PlanError::StartNotFree { x_m: start.x, y_m: start.y });
    }
    let max_steps =
        ((goal - start).length() / params.step_m * params.max_steps_factor).ceil() as usize + params.stall_window;
    let mut path = vec![start];
    let mut p = start;
    for k in 0..max_steps {
        if p.x >= free.finish_x_m() {
            return Ok(path);
        }
        let f = force(free, p, goal, params);
        if f.length() < 1e-9 {
            return Err(PlanError::LocalMinimum { at: p, partial: path });
        }
        let next = p + f.normalize() * params.step_m;
        if !free.segment_free(p, next) {
            // The repulsion could not hold the descent inside: a wall
            // straight ahead, which is a minimum of U on the free space.
            return Err(PlanError::LocalMinimum { at: p, partial: path });
        }
        p = next;
        path.push(p);
        let w = params.stall_window;
        if k >= w && (goal - path[path.len() - 1 - w]).length() - (goal - p).length() < params.stall_progress_m {
            return Err(PlanError::LocalMinimum { at: p, partial: path });
        }
    }
    Err(PlanError::LocalMinimum { at: p, partial: path })
}
