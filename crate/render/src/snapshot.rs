//! What the renderer reads: a plain copy of the scene at one instant, in
//! the map frame (x along the runway, y left, z up, metres, f32).
//!
//! The environment does not know about it; [`Snapshot::capture`] reads the
//! environment's public state (its info, the bike's configuration) and the
//! grid the agent saw.

use glam::{DVec3, Vec3};
use sttw_core::dynamics::Whipple;
use sttw_core::env::observation::GRID_LEN;
use sttw_core::env::{surface_plane_axes, Env, StepInfo};
use sttw_core::terrain::{SensorPose, Terrain};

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
    /// Scenario II's lateral force this step, N, positive to the bike's
    /// right (the model's +y): drawn as an arrow at the body.
    pub lateral_force_n: f32,
    /// The canyon floor, m (where a bike that fell off lands).
    pub ground_z_m: f32,
}

/// How a fall is drawn once an episode has ended in one: the bike tips
/// over about the line through its contacts and, off the runway, drops to
/// the canyon floor. Drawing only: the simulation ends at the event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FallParams {
    /// Time to tip from its last lean to lying on its side, s (a 1 m tall
    /// bike falls over in about a second).
    pub tip_time_s: f32,
    /// Gravity of the drop, m/s².
    pub gravity_mps2: f32,
    /// Lean at the end of the tip, rad: on its side, a tyre's width short
    /// of flat.
    pub lying_lean_rad: f32,
}

pub const FALL: FallParams = FallParams { tip_time_s: 0.8, gravity_mps2: 9.81, lying_lean_rad: 1.45 };

/// How far the drawn bike has fallen: its lean from the vertical (rad,
/// positive right) and how far it has dropped (m).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct FallPose {
    pub lean_rad: f32,
    pub drop_m: f32,
}

impl FallPose {
    /// `t_s` after an end that started from lean `lean0_rad` (positive
    /// right; the side it falls to, right when upright), with `drop_max_m`
    /// of height below it (0 where it stays on the runway).
    pub fn at(t_s: f32, lean0_rad: f32, drop_max_m: f32) -> Self {
        let t = t_s.max(0.0);
        let side = if lean0_rad < 0.0 { -1.0 } else { 1.0 };
        let share = (t / FALL.tip_time_s).min(1.0).powi(2);
        let lean = lean0_rad.abs() + (FALL.lying_lean_rad - lean0_rad.abs()).max(0.0) * share;
        let drop_m = (0.5 * FALL.gravity_mps2 * t * t).min(drop_max_m.max(0.0));
        Self { lean_rad: side * lean, drop_m }
    }
}

impl BikePose {
    /// The pose turned by `angle_rad` about the axis `axis` (unit) through
    /// `pivot`, then moved by `shift`.
    fn moved(&self, pivot: Vec3, axis: Vec3, angle_rad: f32, shift: Vec3) -> Self {
        let rot = glam::Quat::from_axis_angle(axis, angle_rad);
        let p = |v: Vec3| pivot + rot * (v - pivot) + shift;
        let d = |v: Vec3| rot * v;
        Self {
            rear_contact: p(self.rear_contact),
            front_contact: p(self.front_contact),
            rear_wheel_centre: p(self.rear_wheel_centre),
            front_wheel_centre: p(self.front_wheel_centre),
            steer_axis_point: p(self.steer_axis_point),
            rear_frame_com: p(self.rear_frame_com),
            front_frame_com: p(self.front_frame_com),
            rear_axes: self.rear_axes.map(d),
            frame_axes: self.frame_axes.map(d),
            front_axes: self.front_axes.map(d),
            ..*self
        }
    }
}

impl Snapshot {
    /// The bike drawn `fall` into a fall: tipped about its contact line
    /// from the lean it has (`lean_now_rad`, from the vertical, positive
    /// right) to `fall.lean_rad`, and dropped by `fall.drop_m`.
    pub fn fallen(&self, lean_now_rad: f32, fall: FallPose) -> Snapshot {
        let b = &self.bike;
        let axis = (b.front_contact - b.rear_contact).normalize_or_zero();
        let axis =
            if axis == Vec3::ZERO { Vec3::new(self.heading_rad.cos(), self.heading_rad.sin(), 0.0) } else { axis };
        // A turn about the forward axis by a positive angle takes up to
        // the right (map −y): the bike's positive roll.
        let bike = b.moved(b.rear_contact, axis, fall.lean_rad - lean_now_rad, -Vec3::Z * fall.drop_m);
        Snapshot { bike, ..self.clone() }
    }
}

/// The bike model's frame (x forward, y right, z down from the plane it
/// rolls on) placed in the map frame (x, y left, z up): the plane is the
/// road surface under the rear contact, tilted by its grade and bank, and
/// passes through that contact. On level ground this is (x, −y, z − model z).
struct ModelToMap {
    contact_model: DVec3,
    contact_map: DVec3,
    axes: [DVec3; 3],
}

impl ModelToMap {
    fn dir(&self, v: DVec3) -> DVec3 {
        let [x, left, n] = self.axes;
        x * v.x - left * v.y - n * v.z
    }

    fn point(&self, p: DVec3) -> Vec3 {
        (self.contact_map + self.dir(p - self.contact_model)).as_vec3()
    }
}

/// 64-bit words that hold one bit per sensor cell.
const GRID_WORDS: usize = GRID_LEN.div_ceil(64);

/// The grid the agent saw, one bit a cell (set: +1, passable). The grid
/// holds only ±1 (scenario III overwrites lines with ±1 too), so the bits
/// keep all of it at a 32nd of its size: what lets a replay record every step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PackedGrid([u64; GRID_WORDS]);

impl PackedGrid {
    pub fn pack(grid: &[f32; GRID_LEN]) -> Self {
        let mut words = [0u64; GRID_WORDS];
        for (k, v) in grid.iter().enumerate() {
            if *v > 0.0 {
                words[k / 64] |= 1 << (k % 64);
            }
        }
        Self(words)
    }

    /// Whether cell `k` (row-major) was seen passable (+1).
    pub fn passable(&self, k: usize) -> bool {
        self.0.get(k / 64).is_some_and(|w| w >> (k % 64) & 1 == 1)
    }

    /// The grid as the agent saw it (±1).
    pub fn unpack(&self) -> [f32; GRID_LEN] {
        std::array::from_fn(|k| if self.passable(k) { 1.0 } else { -1.0 })
    }
}

/// What one control step leaves behind to draw it again later: the step's
/// info, the bike's configuration and the grid seen. With the environment's
/// parameters, bike and terrain (which an episode does not change) it gives
/// the same [`Snapshot`] as capturing the environment at that step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub info: StepInfo,
    /// The bike's generalised coordinates (`BikeState::q`).
    pub q: [f64; 8],
    pub grid: PackedGrid,
}

impl Frame {
    /// The frame of `env` now, with the grid `grid` the agent saw.
    pub fn of(env: &Env, grid: &[f32; GRID_LEN]) -> Self {
        Self { info: *env.info(), q: env.state().q, grid: PackedGrid::pack(grid) }
    }
}

impl Snapshot {
    /// The scene of `env` with the grid `grid` the agent saw; `unoccluded`
    /// is the same terrain with no obstacle blocking sight, to tell hidden
    /// cells from blocked ones.
    pub fn capture(env: &Env, grid: &[f32; GRID_LEN], unoccluded: &Terrain) -> Self {
        Self::of_frame(env, &Frame::of(env, grid), unoccluded)
    }

    /// The scene of a recorded `frame` of an episode in `env` (whose
    /// parameters, bike and terrain it reads; its present state it does not).
    pub fn of_frame(env: &Env, frame: &Frame, unoccluded: &Terrain) -> Self {
        let info = &frame.info;
        let terrain = env.terrain();
        let z = info.surface_z_m;
        let b = &info.bike;
        let q = &frame.q;
        let frames = Whipple::frames(q);
        let params = env.params();
        let origin = DVec3::new(q[0], q[1], 0.0);
        let (grade, bank) = terrain.surface_at(q[0], -q[1]).map_or((0.0, 0.0), |s| (s.grade_rad, s.bank_rad));
        let to_map = ModelToMap {
            contact_model: origin,
            contact_map: DVec3::new(q[0], -q[1], z),
            axes: surface_plane_axes(grade, bank),
        };
        let model_dir = |v: DVec3| to_map.dir(v).as_vec3();
        let front_rel = env.bike().positions(q).front_contact;
        let bike = BikePose {
            rear_contact: to_map.point(origin),
            front_contact: to_map.point(origin + front_rel),
            rear_wheel_centre: to_map.point(b.rear_wheel_centre_m),
            front_wheel_centre: to_map.point(b.front_wheel_centre_m),
            steer_axis_point: to_map.point(b.steer_axis_point_m),
            rear_frame_com: to_map.point(b.rear_frame_com_m),
            front_frame_com: to_map.point(b.front_frame_com_m),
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
                let class = if frame.grid.passable(k) {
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
            lateral_force_n: info.lateral_force_n as f32,
            ground_z_m: terrain.ground_z_m() as f32,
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
    use sttw_core::env::{EnvParams, Scenario};
    use sttw_core::terrain::builtin;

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

    #[test]
    fn a_fall_tips_the_bike_onto_its_side_and_drops_it_to_the_floor() {
        let terrain = builtin("straight").unwrap();
        let clear = unoccluded(&terrain);
        let mut env = Env::new(terrain, EnvParams::default(), Scenario::None).unwrap();
        let (obs, _) = env.reset(0);
        let snap = Snapshot::capture(&env, &obs.grid, &clear);
        assert_eq!(FallPose::at(0.0, 0.1, 3.0), FallPose { lean_rad: 0.1, drop_m: 0.0 });
        let late = FallPose::at(2.0, 0.1, 3.0);
        assert_eq!(late, FallPose { lean_rad: FALL.lying_lean_rad, drop_m: 3.0 });
        assert!(FallPose::at(2.0, -0.1, 0.0).lean_rad < -1.4, "falls to the side it leant to");
        let fallen = snap.fallen(0.0, late);
        let up = fallen.bike.rear_wheel_centre - fallen.bike.rear_contact;
        let lean = (-up.y).atan2(up.z);
        assert!((lean - FALL.lying_lean_rad).abs() < 1e-3, "drawn at {lean} rad");
        assert!((fallen.bike.rear_contact.z - (snap.bike.rear_contact.z - 3.0)).abs() < 1e-4);
    }

    #[test]
    fn on_a_bank_the_bike_is_drawn_on_the_tilted_road_and_upright_from_the_vertical() {
        let spec = r#"{"version": 1, "name": "bank", "pieces": [
            {"kind": "road", "centerline_m": [[-3, 0, 3], [103, 0, 3]], "width_m": 2.0, "bank_deg": 6.0}],
          "obstacles": [], "start": {"x_m": 0, "y_m": 0}, "finish_x_m": 100, "time_limit_s": 20}"#;
        let terrain = Terrain::from_json(spec).unwrap();
        let clear = unoccluded(&terrain);
        let mut env = Env::new(terrain, EnvParams::default(), Scenario::None).unwrap();
        let (obs, _) = env.reset(0);
        // Started upright on the surface: its wheel centre sits on the
        // surface normal, 6° right of the vertical (map −y).
        let b = Snapshot::capture(&env, &obs.grid, &clear).bike;
        let up = b.rear_wheel_centre - b.rear_contact;
        let lean_deg = (-up.y).atan2(up.z).to_degrees();
        assert!((lean_deg - 6.0).abs() < 0.01, "drawn {lean_deg}° from the vertical");
        // Leaning 6° uphill off the surface (upright from the vertical, as
        // the roll it measures says), it is drawn vertical.
        let mut s = *env.state();
        s = s.with_lean_steer(env.bike(), -6f64.to_radians(), 0.0, 0.0, 0.0).unwrap();
        env.reset_to(0, s);
        assert!(env.info().roll_from_vertical_rad.abs() < 1e-9);
        let b = Snapshot::capture(&env, &obs.grid, &clear).bike;
        let up = b.rear_wheel_centre - b.rear_contact;
        assert!(up.y.abs() < 1e-4 * up.z, "drawn leaning: {up:?}");
    }

    #[test]
    fn a_packed_grid_keeps_every_cell_and_a_frame_draws_as_the_live_scene() {
        let terrain = builtin("test4").unwrap();
        let clear = unoccluded(&terrain);
        let mut env = Env::new(terrain, EnvParams::default(), Scenario::Perception).unwrap();
        let (mut obs, _) = env.reset(3);
        for _ in 0..60 {
            let packed = PackedGrid::pack(&obs.grid);
            assert_eq!(packed.unpack(), *obs.grid, "±1 survives the bits");
            let frame = Frame::of(&env, &obs.grid);
            assert_eq!(Snapshot::of_frame(&env, &frame, &clear), Snapshot::capture(&env, &obs.grid, &clear));
            let step = env.step(0.0).unwrap();
            obs = step.obs;
            if step.terminated || step.truncated {
                break;
            }
        }
        assert!(!PackedGrid::pack(&[-1.0; GRID_LEN]).passable(GRID_LEN + 64), "past the end: blocked, no panic");
    }
}
