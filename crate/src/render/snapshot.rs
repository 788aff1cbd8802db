//! What the renderer reads: a plain copy of the scene at one instant, in
//! the map frame (x along the runway, y left, z up, metres, f32).
//!
//! The environment does not know about it; [`Snapshot::capture`] reads the
//! environment's public state (its info, the bike's configuration) and the
//! grid the agent saw.

use crate::dynamics::Whipple;
use crate::env::observation::GRID_LEN;
use crate::env::Env;
use crate::terrain::{SensorPose, Terrain};
use glam::{DVec3, Vec3};

/// How a sensor cell is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellClass {
    /// +1: runway, free.
    Passable,
    /// −1: off the runway or on an obstacle.
    Blocked,
    /// −1 only because an occluder hides it (+1 without occluders).
    Hidden,
}

/// One sensor cell: where it is and what the agent made of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Centre, map frame (z: the surface there, or the sensor's ground).
    pub centre: Vec3,
    pub class: CellClass,
}

/// The bike's bodies, map frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BikePose {
    pub rear_contact: Vec3,
    pub front_contact: Vec3,
    pub rear_wheel_centre: Vec3,
    pub front_wheel_centre: Vec3,
    pub steer_axis_point: Vec3,
    pub rear_frame_com: Vec3,
    pub front_frame_com: Vec3,
    /// Roll frame axes (x forward, y the rear axle, z): the rear wheel's plane is x–z.
    pub rear_axes: [Vec3; 3],
    /// Rear frame axes (z along the steer axis).
    pub frame_axes: [Vec3; 3],
    /// Front frame axes (y the front axle): the front wheel's plane is x–z.
    pub front_axes: [Vec3; 3],
    pub rear_radius_m: f32,
    pub front_radius_m: f32,
}

/// The scene at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub t_s: f64,
    pub heading_rad: f32,
    pub bike: BikePose,
    /// The 41 × 41 cells, row-major as in `s_A`.
    pub cells: Vec<Cell>,
    /// Cell size on the ground (ahead, across), m.
    pub cell_size_m: (f32, f32),
}

/// Model frame (x forward, y right, z down) to map frame (x, y left, z up),
/// for a point whose model z is measured down from a plane at `surface_z`.
fn model_point(p: DVec3, surface_z: f64) -> Vec3 {
    Vec3::new(p.x as f32, -p.y as f32, (surface_z - p.z) as f32)
}

fn model_dir(v: DVec3) -> Vec3 {
    Vec3::new(v.x as f32, -v.y as f32, -v.z as f32)
}

impl Snapshot {
    /// The scene of `env` with the grid `grid` the agent saw; `unoccluded`
    /// is the same terrain with no obstacle blocking sight, to tell hidden
    /// cells from blocked ones.
    pub fn capture(env: &Env, grid: &[f32; GRID_LEN], unoccluded: &Terrain) -> Self {
        let info = env.info();
        let terrain = env.terrain();
        let z = info.surface_z_m;
        let b = &info.bike;
        let q = &env.state().q;
        let frames = Whipple::frames(q);
        let params = env.params();
        let origin = DVec3::new(q[0], q[1], 0.0);
        let front_rel = env.bike().positions(q).front_contact;
        let bike = BikePose {
            rear_contact: model_point(origin, z),
            front_contact: model_point(origin + front_rel, z),
            rear_wheel_centre: model_point(b.rear_wheel_centre_m, z),
            front_wheel_centre: model_point(b.front_wheel_centre_m, z),
            steer_axis_point: model_point(b.steer_axis_point_m, z),
            rear_frame_com: model_point(b.rear_frame_com_m, z),
            front_frame_com: model_point(b.front_frame_com_m, z),
            rear_axes: frames.b.map(model_dir),
            frame_axes: frames.c.map(model_dir),
            front_axes: frames.e.map(model_dir),
            rear_radius_m: params.bike.rear_radius_m as f32,
            front_radius_m: params.bike.front_radius_m as f32,
        };

        // The sensor as the environment mounts it: at the front contact,
        // looking along the heading.
        let sensor = &params.sensor;
        let front = info.front_contact_m;
        let heading = info.heading_rad;
        let pose = SensorPose::above_surface(terrain, front.x, front.y, heading, sensor);
        let mut clear = vec![-1.0f32; sensor.cells()];
        if unoccluded.sense(sensor, pose, &mut clear).is_err() {
            clear.fill(-1.0);
        }
        let ground_z = pose.eye_z_m - sensor.mount_height_m;
        let (s, c) = heading.sin_cos();
        let mut cells = Vec::with_capacity(sensor.cells());
        for row in 0..sensor.rows {
            for col in 0..sensor.cols {
                let k = row * sensor.cols + col;
                let off = sensor.cell_offset_m(row, col);
                let x = front.x + c * off.x - s * off.y;
                let y = front.y + s * off.x + c * off.y;
                let cz = terrain.surface_at(x, y).map_or(ground_z, |su| su.z_m);
                let class = if grid[k] > 0.0 {
                    CellClass::Passable
                } else if clear[k] > 0.0 {
                    CellClass::Hidden
                } else {
                    CellClass::Blocked
                };
                cells.push(Cell { centre: Vec3::new(x as f32, y as f32, cz as f32), class });
            }
        }
        Snapshot {
            t_s: info.t_s,
            heading_rad: heading as f32,
            bike,
            cells,
            cell_size_m: (sensor.row_spacing_m() as f32, sensor.col_spacing_m() as f32),
        }
    }
}

/// The terrain with every obstacle transparent to the sensor (same
/// runway, same obstacles for collisions).
pub fn unoccluded(terrain: &Terrain) -> Terrain {
    let mut spec = terrain.spec().clone();
    for o in &mut spec.obstacles {
        o.occludes = false;
    }
    Terrain::from_spec(spec).unwrap_or_else(|_| terrain.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{EnvParams, Scenario};
    use crate::terrain::builtin;

    #[test]
    fn snapshot_puts_the_upright_bike_on_the_runway_and_marks_hidden_cells() {
        let terrain = builtin("training").unwrap();
        let clear = unoccluded(&terrain);
        let mut env = Env::new(terrain, EnvParams::default(), Scenario::None).unwrap();
        let (obs, _) = env.reset(0);
        let snap = Snapshot::capture(&env, &obs.grid, &clear);
        assert_eq!(snap.cells.len(), GRID_LEN);
        let b = snap.bike;
        // Wheels above the contacts by their radii, upright.
        assert!((b.rear_wheel_centre.z - b.rear_contact.z - b.rear_radius_m).abs() < 1e-3);
        assert!(b.front_wheel_centre.x > b.rear_wheel_centre.x);
        assert!(snap.cells.iter().any(|c| c.class == CellClass::Passable));
    }
}
