//! The nonlinear Whipple–Carvallo bicycle: four rigid bodies, knife-edge
//! wheels rolling without slip on a plane.
//!
//! # Formulation, and why
//! Kane's method evaluated numerically at each call, in Moore's (2012)
//! coordinates, rather than sympy-generated expressions:
//! - coordinates `q` = [x, y, yaw, roll, pitch, rear wheel, steer, front
//!   wheel] (x, y: rear contact on the ground; z is down; pitch is the rear
//!   frame's rotation about its lateral axis and equals the steer axis tilt
//!   λ at upright);
//! - `q̇` is used as the speeds; the five no-slip constraints (rear contact
//!   x, y; front contact x, y, z) are linear in `q̇`, so with roll rate, rear
//!   wheel rate and steer rate independent, `q̇ = B(q)·u` with `B` from the
//!   two rear rows in closed form and one 3×3 solve for the front;
//! - pitch is never integrated: it is solved from roll and steer through
//!   the front-contact holonomic constraint (Newton, warm-started), so the
//!   configuration constraint holds to round-off at every evaluation and the
//!   velocity constraints hold by construction;
//! - every body's velocity is a Jacobian (8 columns) built by the two-point
//!   theorem along the chain rear contact → rear wheel centre → rear frame →
//!   steer axis → front wheel centre → front frame; partial velocities are
//!   those Jacobians times `B`; the velocity-product accelerations come from
//!   the same chain with `q̈ = 0` (exact, no finite differences).
//!
//! The result is short (a few hundred lines anyone can check against a
//! textbook), exact to round-off (the Basu-Mandal test vector matches to
//! 1e-12), has no generated code to regenerate when the model changes (a
//! rider lean, a tyre model), and compiles unchanged to WASM.

use super::bike_params::{BikeParams, MooreParams};
use super::error::DynamicsError;
use glam::{DMat3, DVec3};
use nalgebra::{Matrix3, Vector3};

/// Index of each coordinate in `q` (and of its rate in `q̇`).
pub mod idx {
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const YAW: usize = 2;
    pub const ROLL: usize = 3;
    pub const PITCH: usize = 4;
    pub const REAR_WHEEL: usize = 5;
    pub const STEER: usize = 6;
    pub const FRONT_WHEEL: usize = 7;
}

/// Newton iterations before the pitch solve gives up.
const PITCH_NEWTON_MAX_ITER: usize = 30;

/// Independent speeds: roll rate, rear wheel rate, steer rate.
pub const INDEPENDENT: [usize; 3] = [idx::ROLL, idx::REAR_WHEEL, idx::STEER];

/// External loads on the bike, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loads {
    /// Steering torque between rear and front frame about the steer axis;
    /// positive steers right (the benchmark's δ).
    pub steer_torque_nm: f64,
    /// Rear wheel drive (motor between rear frame and rear wheel).
    pub drive: Drive,
    /// Lean torque on the rear frame about the heading axis (used by the
    /// linearisation to read off the benchmark's roll row); positive leans
    /// right.
    pub roll_torque_nm: f64,
    /// Horizontal force at the rear-frame mass centre, perpendicular to the
    /// heading; positive pushes right (robustness scenario II).
    pub lateral_force_n: f64,
    /// Gravity in the ground frame (x, y horizontal, z down), m/s². A tilted
    /// vector models a uniform slope: see `terrain` for how runway grades
    /// and cross-slopes map to it.
    pub gravity_mps2: DVec3,
}

impl Loads {
    /// No input, level ground.
    pub fn gravity_only(g_mps2: f64) -> Self {
        Self {
            steer_torque_nm: 0.0,
            drive: Drive::Torque(0.0),
            roll_torque_nm: 0.0,
            lateral_force_n: 0.0,
            gravity_mps2: DVec3::new(0.0, 0.0, g_mps2),
        }
    }
}

/// How the rear wheel is driven.
///
/// The paper's task is fixed-speed (§3.2, 25 km/h). We hold the speed with a
/// drive torque from a proportional speed controller evaluated inside the
/// equations of motion (so it acts continuously, not once per control step)
/// rather than prescribing the wheel rate: then grades slow the bike down or
/// speed it up a little, as a real motor with limited torque would, and the
/// torque it takes is an output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// A given torque, N m, positive forward.
    Torque(f64),
    /// Torque = clamp(gain · (target − forward speed of the rear contact)).
    SpeedHold { target_mps: f64, gain_nm_per_mps: f64, max_torque_nm: f64 },
}

impl Drive {
    /// Drive torque, N m, at forward speed `v_mps`.
    pub fn torque_nm(&self, v_mps: f64) -> f64 {
        match *self {
            Drive::Torque(t) => t,
            Drive::SpeedHold { target_mps, gain_nm_per_mps, max_torque_nm } => {
                (gain_nm_per_mps * (target_mps - v_mps)).clamp(-max_torque_nm, max_torque_nm)
            }
        }
    }
}

/// Unit vectors of the chain of frames, expressed in the ground frame N.
#[derive(Debug, Clone, Copy)]
pub struct Frames {
    /// Yaw frame A.
    pub a: [DVec3; 3],
    /// Roll frame B.
    pub b: [DVec3; 3],
    /// Rear frame C (z along the steer axis, pointing down).
    pub c: [DVec3; 3],
    /// Front frame E.
    pub e: [DVec3; 3],
}

impl Frames {
    pub fn new(yaw: f64, roll: f64, pitch: f64, steer: f64) -> Self {
        let (s3, c3) = yaw.sin_cos();
        let (s4, c4) = roll.sin_cos();
        let (s5, c5) = pitch.sin_cos();
        let (s7, c7) = steer.sin_cos();
        let ax = DVec3::new(c3, s3, 0.0);
        let ay = DVec3::new(-s3, c3, 0.0);
        let az = DVec3::Z;
        let by = c4 * ay + s4 * az;
        let bz = -s4 * ay + c4 * az;
        let cx = c5 * ax - s5 * bz;
        let cz = s5 * ax + c5 * bz;
        let ex = c7 * cx + s7 * by;
        let ey = -s7 * cx + c7 * by;
        Self { a: [ax, ay, az], b: [ax, by, bz], c: [cx, by, cz], e: [ex, ey, cz] }
    }
}

/// Inertia `[i11, i22, i33, i31]` given in `frame`, applied to a ground-frame vector.
#[inline]
fn inertia_times(frame: &[DVec3; 3], i: [f64; 4], v: DVec3) -> DVec3 {
    let l = DVec3::new(frame[0].dot(v), frame[1].dot(v), frame[2].dot(v));
    let il = DVec3::new(i[0] * l.x + i[3] * l.z, i[1] * l.y, i[3] * l.x + i[2] * l.z);
    frame[0] * il.x + frame[1] * il.y + frame[2] * il.z
}

/// A wheel's inertia (`[diametral, polar]`, symmetric about `axle`) applied to `v`.
#[inline]
fn wheel_inertia_times(axle: DVec3, i: [f64; 2], v: DVec3) -> DVec3 {
    i[0] * v + (i[1] - i[0]) * axle.dot(v) * axle
}

/// Angular and mass-centre velocities of the four bodies (order: rear
/// frame C, rear wheel D, front frame E, front wheel F) for given
/// coordinate rates: the two-point theorem along the chain. Linear in the
/// rates, so the same function gives partial velocities (rates = a column
/// of `B`) and the `q̈`-proportional part of accelerations.
#[derive(Debug, Clone, Copy)]
struct BodyVelocities {
    w: [DVec3; 4],
    v: [DVec3; 4],
    /// Roll frame B's angular velocity (the rear wheel centre rides on it).
    w_roll_frame: DVec3,
}

/// Everything that depends on the configuration only.
struct Configuration {
    frames: Frames,
    /// Unit vector from front wheel centre to front contact.
    g: DVec3,
    /// |N.z − (N.z·E.y)E.y|, the length normalised into `g`.
    g_norm: f64,
    /// Offsets along the chain: rear contact → rear wheel centre (`r_do`)
    /// → rear frame CoM (`r_co`) or steer axis point (`r_ce`) → front wheel
    /// centre (`r_fo`) → front frame CoM (`r_eo`).
    r_do: DVec3,
    r_co: DVec3,
    r_ce: DVec3,
    r_fo: DVec3,
    r_eo: DVec3,
    /// Positions relative to the rear contact.
    pos_rel: BodyPositions,
}

impl Configuration {
    #[inline]
    fn velocities(&self, rates: &[f64; 8]) -> BodyVelocities {
        let [ax, _, az] = self.frames.a;
        let by = self.frames.b[1];
        let [_, cy, cz] = self.frames.c;
        let ey = self.frames.e[1];
        let w_b = rates[idx::YAW] * az + rates[idx::ROLL] * ax;
        let w_c = w_b + rates[idx::PITCH] * by;
        let w_d = w_c + rates[idx::REAR_WHEEL] * cy;
        let w_e = w_c + rates[idx::STEER] * cz;
        let w_f = w_e + rates[idx::FRONT_WHEEL] * ey;
        let v_do = DVec3::new(rates[idx::X], rates[idx::Y], 0.0) + w_b.cross(self.r_do);
        let v_co = v_do + w_c.cross(self.r_co);
        let v_fo = v_do + w_c.cross(self.r_ce) + w_e.cross(self.r_fo);
        let v_eo = v_fo + w_e.cross(self.r_eo);
        BodyVelocities { w: [w_c, w_d, w_e, w_f], v: [v_co, v_do, v_eo, v_fo], w_roll_frame: w_b }
    }

    /// Each body's inertia (about its CoM, ground axes) applied to `w`.
    #[inline]
    fn inertia_times(&self, p: &MooreParams, w: &[DVec3; 4]) -> [DVec3; 4] {
        [
            inertia_times(&self.frames.c, p.ic, w[0]),
            wheel_inertia_times(self.frames.c[1], p.id, w[1]),
            inertia_times(&self.frames.e, p.ie, w[2]),
            wheel_inertia_times(self.frames.e[1], p.if_, w[3]),
        ]
    }
}

/// Positions relative to the rear contact point, ground frame, m.
#[derive(Debug, Clone, Copy)]
pub struct BodyPositions {
    pub rear_wheel_centre: DVec3,
    pub rear_frame_com: DVec3,
    pub steer_axis_point: DVec3,
    pub front_wheel_centre: DVec3,
    pub front_frame_com: DVec3,
    pub front_contact: DVec3,
}

/// The model: parameters in both formats.
#[derive(Debug, Clone, Copy)]
pub struct Whipple {
    pub params: BikeParams,
    pub moore: MooreParams,
}

/// The result of one evaluation of the equations of motion.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation {
    /// All coordinate rates `q̇` (dependent ones from the constraints).
    pub qd: [f64; 8],
    /// All coordinate accelerations `q̈`.
    pub qdd: [f64; 8],
}

/// Kane's equations reduced to the independent speeds: `mass · u̇ = forcing`.
#[derive(Debug, Clone, Copy)]
pub struct Reduced {
    pub mass: Matrix3<f64>,
    pub forcing: Vector3<f64>,
    pub qd: [f64; 8],
    /// `q̇ = b · u` (8×3, row-major by coordinate).
    pub b: [[f64; 3]; 8],
    /// `q̈` with `u̇ = 0`.
    pub qdd_rem: [f64; 8],
}

impl Whipple {
    pub fn new(params: BikeParams) -> Self {
        Self { params, moore: params.to_moore() }
    }

    /// Residual of the front-contact holonomic constraint (front contact
    /// height above the ground, z down) and its derivative by pitch, for
    /// precomputed sines and cosines of roll (`s4`, `c4`) and steer (`s7`, `c7`).
    #[inline]
    fn contact_height(&self, (s4, c4): (f64, f64), pitch: f64, (s7, c7): (f64, f64)) -> (f64, f64) {
        let p = &self.moore;
        let (s5, c5) = pitch.sin_cos();
        let ez = s7 * s5 * c4 + c7 * s4; // E.y · N.z
        let root = (1.0 - ez * ez).max(1e-300).sqrt();
        let f = -p.rr * c4 - p.d1 * s5 * c4 + p.d2 * c5 * c4 + p.d3 * (s4 * s7 - c7 * s5 * c4) + p.rf * root;
        let dez = s7 * c5 * c4;
        let df = -p.d1 * c5 * c4 - p.d2 * s5 * c4 - p.d3 * c7 * c5 * c4 - p.rf * ez * dez / root;
        (f, df)
    }

    /// Pitch that puts the front wheel on the ground, by Newton from `guess`.
    ///
    /// Newton converges quadratically here (the constraint is smooth and
    /// its pitch derivative is ≈ −wheelbase), so once a step is below 1e-9
    /// rad the remaining error is below 1e-17: stop there.
    pub fn solve_pitch(&self, roll: f64, steer: f64, guess: f64) -> Result<f64, DynamicsError> {
        let (roll_sc, steer_sc) = (roll.sin_cos(), steer.sin_cos());
        let mut pitch = guess;
        for _ in 0..PITCH_NEWTON_MAX_ITER {
            let (f, df) = self.contact_height(roll_sc, pitch, steer_sc);
            if !(f.is_finite() && df.is_finite()) || df.abs() < 1e-12 {
                break;
            }
            let step = f / df;
            pitch -= step;
            if step.abs() < 1e-9 {
                return Ok(pitch);
            }
        }
        Err(DynamicsError::PitchSolveFailed { roll_rad: roll, steer_rad: steer })
    }

    /// Pitch at upright, zero steer (equals λ for Moore's frames).
    pub fn nominal_pitch(&self) -> f64 {
        self.solve_pitch(0.0, 0.0, self.params.steer_axis_tilt_rad).unwrap_or(self.params.steer_axis_tilt_rad)
    }

    fn configuration(&self, q: &[f64; 8]) -> Configuration {
        let p = &self.moore;
        let frames = Frames::new(q[idx::YAW], q[idx::ROLL], q[idx::PITCH], q[idx::STEER]);
        let az = frames.a[2];
        let bz = frames.b[2];
        let [cx, _, cz] = frames.c;
        let [ex, ey, ez] = frames.e;
        let pv = az - az.dot(ey) * ey;
        let g_norm = pv.length();
        let g = pv / g_norm;
        let r_do = -p.rr * bz;
        let r_co = p.l1 * cx + p.l2 * cz;
        let r_ce = p.d1 * cx + p.d2 * cz;
        let r_fo = p.d3 * ex;
        let r_eo = p.l3 * ex + p.l4 * ez;
        let pos_rel = BodyPositions {
            rear_wheel_centre: r_do,
            rear_frame_com: r_do + r_co,
            steer_axis_point: r_do + r_ce,
            front_wheel_centre: r_do + r_ce + r_fo,
            front_frame_com: r_do + r_ce + r_fo + r_eo,
            front_contact: r_do + r_ce + r_fo + p.rf * g,
        };
        Configuration { frames, g, g_norm, r_do, r_co, r_ce, r_fo, r_eo, pos_rel }
    }

    /// The front-contact no-slip rows (x, y, z) after the rear rows are
    /// eliminated: the rear contact's velocity is
    /// `(ẋ, ẏ) + rR (q̇pitch + q̇rear) A.x = 0` (Moore 2012), so ẋ, ẏ fold into
    /// the pitch and rear-wheel columns. Returns the columns of the three
    /// dependent rates [yaw, pitch, front wheel] and of the three
    /// independent ones [roll, rear wheel, steer].
    fn front_constraint(&self, cfg: &Configuration) -> (DMat3, [DVec3; 3]) {
        // Velocity of the front wheel's material point at the contact, per
        // unit rate of each coordinate: the rotation axis crossed with the
        // lever from a point on that axis.
        let rr_ax = self.moore.rr * cfg.frames.a[0];
        let pos = &cfg.pos_rel;
        let fc = pos.front_contact;
        let [ax, _, az] = cfg.frames.a;
        let by = cfg.frames.b[1];
        let cz = cfg.frames.c[2];
        let ey = cfg.frames.e[1];
        let yaw = az.cross(fc);
        let roll = ax.cross(fc);
        let pitch = by.cross(fc - pos.rear_wheel_centre);
        let steer = cz.cross(fc - pos.steer_axis_point);
        let front_wheel = ey.cross(fc - pos.front_wheel_centre);
        (DMat3::from_cols(yaw, pitch - rr_ax, front_wheel), [roll, -rr_ax, steer])
    }

    /// Kane's equations at `q` (pitch consistent) and independent speeds `u`.
    pub fn reduced(&self, q: &[f64; 8], u: &[f64; 3], loads: &Loads) -> Result<Reduced, DynamicsError> {
        let p = &self.moore;
        let cfg = self.configuration(q);
        let (dep, ind) = self.front_constraint(&cfg);
        let det = dep.determinant();
        // NaN counts as singular too.
        if det.is_nan() || det.abs() <= 1e-12 {
            return Err(DynamicsError::SingularConstraints);
        }
        let dep_inv = dep.inverse();
        let (ax, ay) = (cfg.frames.a[0], cfg.frames.a[1]);
        let mut b = [[0.0; 3]; 8];
        for (j, &k) in INDEPENDENT.iter().enumerate() {
            b[k][j] = 1.0;
            let x = -(dep_inv * ind[j]);
            b[idx::YAW][j] = x.x;
            b[idx::PITCH][j] = x.y;
            b[idx::FRONT_WHEEL][j] = x.z;
            let rolling = -p.rr * (b[idx::PITCH][j] + b[idx::REAR_WHEEL][j]);
            b[idx::X][j] = rolling * ax.x;
            b[idx::Y][j] = rolling * ax.y;
        }
        let qd: [f64; 8] = std::array::from_fn(|k| b[k][0] * u[0] + b[k][1] * u[1] + b[k][2] * u[2]);

        // Angular velocities and the velocity-product parts of the angular
        // accelerations (q̈ = 0).
        let az = cfg.frames.a[2];
        let [_, by, _] = cfg.frames.b;
        let [_, cy, cz] = cfg.frames.c;
        let [_, ey, _] = cfg.frames.e;
        let vel = cfg.velocities(&qd);
        let [w_c, w_d, w_e, w_f] = vel.w;
        let w_b = vel.w_roll_frame;
        let w_a = qd[idx::YAW] * az;
        let al_b = qd[idx::ROLL] * w_a.cross(ax);
        let al_c = al_b + qd[idx::PITCH] * w_b.cross(by);
        let al_d = al_c + qd[idx::REAR_WHEEL] * w_c.cross(cy);
        let al_e = al_c + qd[idx::STEER] * w_c.cross(cz);
        let al_f = al_e + qd[idx::FRONT_WHEEL] * w_e.cross(ey);
        let rel = |al: DVec3, w: DVec3, r: DVec3| al.cross(r) + w.cross(w.cross(r));
        let a_do = rel(al_b, w_b, cfg.r_do);
        let a_co = a_do + rel(al_c, w_c, cfg.r_co);
        let a_ce = a_do + rel(al_c, w_c, cfg.r_ce);
        let a_fo = a_ce + rel(al_e, w_e, cfg.r_fo);
        let a_eo = a_fo + rel(al_e, w_e, cfg.r_eo);
        // Constraint accelerations with the independent q̈ = 0 (the Ȧ·q̇
        // term). Rear: ẍ, ÿ follow from differentiating the rear rows.
        let rear_turn = -p.rr * (qd[idx::PITCH] + qd[idx::REAR_WHEEL]) * qd[idx::YAW] * ay;
        let ey_dot = w_e.cross(ey);
        let nz_e = az.dot(ey);
        let pv_dot = -az.dot(ey_dot) * ey - nz_e * ey_dot;
        let g_dot = (pv_dot - cfg.g * cfg.g.dot(pv_dot)) / cfg.g_norm;
        let front_c = a_fo + al_f.cross(p.rf * cfg.g) + w_f.cross(p.rf * g_dot);
        let qdd_d = -(dep_inv * (front_c + rear_turn));
        let mut qdd_rem = [0.0; 8];
        qdd_rem[idx::YAW] = qdd_d.x;
        qdd_rem[idx::PITCH] = qdd_d.y;
        qdd_rem[idx::FRONT_WHEEL] = qdd_d.z;
        qdd_rem[idx::X] = -p.rr * qdd_d.y * ax.x + rear_turn.x;
        qdd_rem[idx::Y] = -p.rr * qdd_d.y * ax.y + rear_turn.y;

        // Accelerations: velocity-product part plus the part from the
        // dependent q̈ (linear, so the velocity chain applied to q̈_rem).
        let from_qdd = cfg.velocities(&qdd_rem);
        let w = [w_c, w_d, w_e, w_f];
        let al: [DVec3; 4] = std::array::from_fn(|i| [al_c, al_d, al_e, al_f][i] + from_qdd.w[i]);
        let acc: [DVec3; 4] = std::array::from_fn(|i| [a_co, a_do, a_eo, a_fo][i] + from_qdd.v[i]);
        let masses = [p.mc, p.md, p.me, p.mf];
        let partial: [BodyVelocities; 3] = std::array::from_fn(|j| cfg.velocities(&std::array::from_fn(|k| b[k][j])));
        let i_partial_w: [[DVec3; 4]; 3] = std::array::from_fn(|j| cfg.inertia_times(p, &partial[j].w));
        let iw = cfg.inertia_times(p, &w);
        let ial = cfg.inertia_times(p, &al);
        let torque_star: [DVec3; 4] = std::array::from_fn(|i| ial[i] + w[i].cross(iw[i]));
        let force: [DVec3; 4] = std::array::from_fn(|i| masses[i] * (loads.gravity_mps2 - acc[i]));
        let mut mass = Matrix3::zeros();
        let mut forcing = Vector3::zeros();
        for j in 0..3 {
            for k in j..3 {
                let v: f64 = (0..4)
                    .map(|i| masses[i] * partial[j].v[i].dot(partial[k].v[i]) + partial[j].w[i].dot(i_partial_w[k][i]))
                    .sum();
                mass[(j, k)] = v;
                mass[(k, j)] = v;
            }
            forcing[j] = (0..4).map(|i| partial[j].v[i].dot(force[i]) - partial[j].w[i].dot(torque_star[i])).sum();
        }
        // Actuators and disturbances.
        let lateral = cfg.frames.a[1];
        let forward_speed = qd[idx::X] * ax.x + qd[idx::Y] * ax.y;
        let drive_torque_nm = loads.drive.torque_nm(forward_speed);
        for j in 0..3 {
            forcing[j] += loads.steer_torque_nm * b[idx::STEER][j];
            // The wheel turns negatively about the rear frame's y (to the
            // right) when rolling forward, so forward drive is −y.
            forcing[j] -= drive_torque_nm * b[idx::REAR_WHEEL][j];
            // Lateral force on the rear frame CoM (body 0).
            forcing[j] += loads.lateral_force_n * partial[j].v[0].dot(lateral);
            forcing[j] += loads.roll_torque_nm * partial[j].w[0].dot(ax);
        }
        Ok(Reduced { mass, forcing, qd, b, qdd_rem })
    }

    /// Solves the equations of motion at `q` (pitch consistent) and `u`.
    pub fn evaluate(&self, q: &[f64; 8], u: &[f64; 3], loads: &Loads) -> Result<Evaluation, DynamicsError> {
        let r = self.reduced(q, u, loads)?;
        let ud = r.mass.cholesky().ok_or(DynamicsError::SingularMass)?.solve(&r.forcing);
        let qdd: [f64; 8] =
            std::array::from_fn(|k| r.qdd_rem[k] + r.b[k][0] * ud[0] + r.b[k][1] * ud[1] + r.b[k][2] * ud[2]);
        let out = Evaluation { qd: r.qd, qdd };
        if out.qd.iter().chain(&out.qdd).all(|v| v.is_finite()) {
            Ok(out)
        } else {
            Err(DynamicsError::NonFinite { what: "accelerations" })
        }
    }

    /// Positions of the bodies relative to the rear contact (ground frame).
    pub fn positions(&self, q: &[f64; 8]) -> BodyPositions {
        self.configuration(q).pos_rel
    }

    /// Orientation frames at `q`.
    pub fn frames(q: &[f64; 8]) -> Frames {
        Frames::new(q[idx::YAW], q[idx::ROLL], q[idx::PITCH], q[idx::STEER])
    }

    /// Kinetic + potential energy, J (potential zero at ground level, for
    /// gravity `g` in the ground frame).
    pub fn energy_j(&self, q: &[f64; 8], qd: &[f64; 8], gravity_mps2: DVec3) -> f64 {
        let p = &self.moore;
        let cfg = self.configuration(q);
        let origin = DVec3::new(q[idx::X], q[idx::Y], 0.0);
        let pos = [
            cfg.pos_rel.rear_frame_com,
            cfg.pos_rel.rear_wheel_centre,
            cfg.pos_rel.front_frame_com,
            cfg.pos_rel.front_wheel_centre,
        ];
        let masses = [p.mc, p.md, p.me, p.mf];
        let vel = cfg.velocities(qd);
        let iw = cfg.inertia_times(p, &vel.w);
        (0..4)
            .map(|i| {
                0.5 * masses[i] * vel.v[i].length_squared() + 0.5 * vel.w[i].dot(iw[i])
                    - masses[i] * gravity_mps2.dot(origin + pos[i])
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::reference::*;

    /// Basu-Mandal, Chatterjee & Papadopoulos (2007), Table 1, in Moore's
    /// coordinates (the values of the notes).
    #[test]
    fn reproduces_basu_mandal_table_one() {
        let bike = Whipple::new(BikeParams::benchmark());
        let (q, u_all, expected) = (BASU_MANDAL_Q, BASU_MANDAL_U, BASU_MANDAL_UDOT);
        // The published pitch satisfies the holonomic constraint.
        let pitch = bike.solve_pitch(q[3], q[6], 0.3).unwrap();
        assert!((pitch - q[4]).abs() < 1e-12, "pitch {pitch} vs {}", q[4]);
        let u = [u_all[3], u_all[5], u_all[6]];
        let out = bike.evaluate(&q, &u, &Loads::gravity_only(9.81)).unwrap();
        for (k, (got, want)) in out.qd.iter().zip(u_all).enumerate() {
            assert!((got - want).abs() < 1e-10, "q̇{}: {got} vs {want}", k + 1);
        }
        for (k, (got, want)) in out.qdd.iter().zip(expected).enumerate() {
            assert!((got - want).abs() < 1e-8, "u̇{}: {got} vs {want}", k + 1);
        }
    }

    #[test]
    fn pitch_at_upright_is_the_steer_axis_tilt() {
        for params in [BikeParams::benchmark(), BikeParams::robot()] {
            let bike = Whipple::new(params);
            let pitch = bike.solve_pitch(0.0, 0.0, 0.0).unwrap();
            assert!((pitch - params.steer_axis_tilt_rad).abs() < 1e-12);
        }
    }

    #[test]
    fn front_contact_lies_one_wheelbase_ahead_at_upright() {
        let bike = Whipple::new(BikeParams::benchmark());
        let mut q = [0.0; 8];
        q[idx::PITCH] = bike.nominal_pitch();
        let pos = bike.positions(&q);
        assert!((pos.front_contact - DVec3::new(1.02, 0.0, 0.0)).length() < 1e-12, "{:?}", pos.front_contact);
        assert!((pos.rear_frame_com - DVec3::new(0.3, 0.0, -0.9)).length() < 1e-12);
        assert!((pos.front_frame_com - DVec3::new(0.9, 0.0, -0.7)).length() < 1e-12);
    }
}
