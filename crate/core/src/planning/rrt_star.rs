//! RRT* (Karaman & Frazzoli 2011; the paper's [38]): a tree grown from the
//! start by random samples, each new node attached to the cheapest nearby
//! parent it can see, and nearby nodes rewired through it when that is
//! cheaper. Seeded (`ChaCha8Rng`), so a seed gives the same tree on every
//! platform; nearest and near-node queries go through an R*-tree (`rstar`).

use super::error::PlanError;
use super::free_space::FreeSpace;
use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rstar::primitives::GeomWithData;
use rstar::RTree;

/// Tunables of the tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtStarParams {
    pub seed: u64,
    /// Samples drawn (free or not) before giving up.
    pub max_iterations: usize,
    /// Longest edge, m.
    pub step_m: f64,
    /// Radius of the parent choice and the rewiring, m. Fixed rather than
    /// the shrinking γ(log n / n)^½: on a 100 m corridor a few metres wide
    /// the node density stays low, and a fixed radius keeps rewiring local.
    pub rewire_radius_m: f64,
    /// Chance a sample is the goal itself.
    pub goal_bias: f64,
    /// Iterations spent improving the path once the finish is reached.
    pub refine_iterations: usize,
}

impl Default for RrtStarParams {
    fn default() -> Self {
        Self {
            seed: 0,
            max_iterations: 60_000,
            step_m: 1.0,
            rewire_radius_m: 2.0,
            goal_bias: 0.05,
            refine_iterations: 3_000,
        }
    }
}

type Node = GeomWithData<[f64; 2], usize>;

/// Grows the tree from the free space's start until a node crosses the
/// finish line (then refines), and returns the cheapest such branch.
pub fn plan_rrt_star(free: &FreeSpace, goal: DVec2, params: &RrtStarParams) -> Result<Vec<DVec2>, PlanError> {
    let positive = [("step_m", params.step_m), ("rewire_radius_m", params.rewire_radius_m)];
    for (field, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(PlanError::BadParam { field, value, rule: "must be a positive finite number" });
        }
    }
    let start = free.start();
    if !free.contains(start) {
        return Err(PlanError::StartNotFree { x_m: start.x, y_m: start.y });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let (lo, hi) = free.bounds();
    let mut pos = vec![start];
    let mut parent = vec![usize::MAX];
    let mut cost = vec![0.0_f64];
    let mut children: Vec<Vec<usize>> = vec![Vec::new()];
    let mut tree: RTree<Node> = RTree::new();
    tree.insert(Node::new([start.x, start.y], 0));
    let mut reached_at = None;
    let mut iterations = 0;
    while iterations < params.max_iterations {
        iterations += 1;
        if reached_at.is_some_and(|k: usize| iterations > k + params.refine_iterations) {
            break;
        }
        let sample = if rng.random::<f64>() < params.goal_bias {
            goal
        } else {
            DVec2::new(rng.random_range(lo.x..=hi.x), rng.random_range(lo.y..=hi.y))
        };
        let Some(nearest) = tree.nearest_neighbor(&[sample.x, sample.y]).map(|n| n.data) else { break };
        let from = pos[nearest];
        let d = sample - from;
        let new = if d.length() > params.step_m { from + d / d.length() * params.step_m } else { sample };
        if (new - from).length() < 1e-6 || !free.segment_free(from, new) {
            continue;
        }
        // Cheapest visible parent nearby.
        let r2 = params.rewire_radius_m * params.rewire_radius_m;
        let near: Vec<usize> = tree.locate_within_distance([new.x, new.y], r2).map(|n| n.data).collect();
        let mut best = (nearest, cost[nearest] + (new - from).length());
        for &k in &near {
            let c = cost[k] + (new - pos[k]).length();
            if c < best.1 && k != nearest && free.segment_free(pos[k], new) {
                best = (k, c);
            }
        }
        let id = pos.len();
        pos.push(new);
        parent.push(best.0);
        cost.push(best.1);
        children.push(Vec::new());
        children[best.0].push(id);
        tree.insert(Node::new([new.x, new.y], id));
        // Rewire the neighbours through the new node.
        for &k in &near {
            if k == best.0 || k == 0 {
                continue;
            }
            let c = best.1 + (pos[k] - new).length();
            if c + 1e-12 < cost[k] && free.segment_free(new, pos[k]) {
                let old = parent[k];
                children[old].retain(|&ch| ch != k);
                parent[k] = id;
                children[id].push(k);
                let delta = cost[k] - c;
                lower_costs(k, delta, &mut cost, &children);
            }
        }
        if new.x >= free.finish_x_m() {
            reached_at.get_or_insert(iterations);
        }
    }
    let branch = |end: usize| {
        let mut out = vec![pos[end]];
        let mut at = end;
        while parent[at] != usize::MAX {
            at = parent[at];
            out.push(pos[at]);
        }
        out.reverse();
        out
    };
    // Refreshed at the end: rewiring may have lowered any goal node's cost.
    let goals = (0..pos.len()).filter(|&k| pos[k].x >= free.finish_x_m());
    match goals.min_by(|&a, &b| cost[a].total_cmp(&cost[b])) {
        Some(g) => Ok(branch(g)),
        None => {
            let furthest = (0..pos.len()).max_by(|&a, &b| pos[a].x.total_cmp(&pos[b].x)).unwrap_or(0);
            Err(PlanError::NotReached {
                iterations,
                nodes: pos.len(),
                best_x_m: pos[furthest].x,
                partial: branch(furthest),
            })
        }
    }
}

/// Subtracts `delta` from the cost of `root` and of all its descendants.
fn lower_costs(root: usize, delta: f64, cost: &mut [f64], children: &[Vec<usize>]) {
    let mut stack = vec![root];
    while let Some(k) = stack.pop() {
        cost[k] -= delta;
        stack.extend(children[k].iter().copied());
    }
}
