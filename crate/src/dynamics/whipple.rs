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
//!   wheel rate and steer rate independent, `q̇ = B(q)·u` with `B` from one
//!   5×5 solve;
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
use glam::DVec3;
use nalgebra::{Matrix3, Matrix5, Matrix5x3, Vector3, Vector5};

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

/// Coordinate rates that the constraints determine.
const DEPENDENT: [usize; 5] = [idx::X, idx::Y, idx::YAW, idx::PITCH, idx::FRONT_WHEEL];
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

type Jac = [DVec3; 8];

fn cross_cols(j: &Jac, r: DVec3) -> Jac {
    j.map(|c| c.cross(r))
}

fn add(a: &Jac, b: &Jac) -> Jac {
    std::array::from_fn(|k| a[k] + b[k])
}

fn apply(j: &Jac, qd: &[f64; 8]) -> DVec3 {
    j.iter().zip(qd).fold(DVec3::ZERO, |s, (c, v)| s + *c * *v)
}

/// Inertia `[i11, i22, i33, i31]` given in `frame`, applied to a ground-frame vector.
fn inertia_times(frame: &[DVec3; 3], i: [f64; 4], v: DVec3) -> DVec3 {
    let l = DVec3::new(frame[0].dot(v), frame[1].dot(v), frame[2].dot(v));
    let il = DVec3::new(i[0] * l.x + i[3] * l.z, i[1] * l.y, i[3] * l.x + i[2] * l.z);
    frame[0] * il.x + frame[1] * il.y + frame[2] * il.z
}

/// A wheel's inertia (`[diametral, polar]`, symmetric about `axle`) applied to `v`.
fn wheel_inertia_times(axle: DVec3, i: [f64; 2], v: DVec3) -> DVec3 {
    i[0] * v + (i[1] - i[0]) * axle.dot(v) * axle
}

/// One rigid body's velocity Jacobians and what its inertia is.
struct Body {
    mass_kg: f64,
    jv: Jac,
    jw: Jac,
    inertia: BodyInertia,
}

#[derive(Clone, Copy)]
enum BodyInertia {
    Frame([DVec3; 3], [f64; 4]),
    Wheel(DVec3, [f64; 2]),
}

impl BodyInertia {
    fn times(&self, v: DVec3) -> DVec3 {
        match *self {
            BodyInertia::Frame(f, i) => inertia_times(&f, i, v),
            BodyInertia::Wheel(a, i) => wheel_inertia_times(a, i, v),
        }
    }
}

/// Everything that depends on the configuration only.
struct Configuration {
    frames: Frames,
    /// Unit vector from front wheel centre to front contact.
    g: DVec3,
    /// |N.z − (N.z·E.y)E.y|, the length normalised into `g`.
    g_norm: f64,
    /// Offsets along the chain (see module docs).
    r_do: DVec3,
    r_co: DVec3,
    r_ce: DVec3,
    r_fo: DVec3,
    r_eo: DVec3,
    /// Bodies: rear frame C (first: the lateral force acts on it), rear
    /// wheel D, front frame E, front wheel F.
    bodies: [Body; 4],
    jw_c: Jac,
    /// Material points at the contacts.
    jv_rear_contact: Jac,
    jv_front_contact: Jac,
    /// Position of the rear frame CoM etc. relative to the rear contact.
    pos_rel: BodyPositions,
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
    /// height above the ground, z down) and its derivative by pitch.
    fn contact_height(&self, roll: f64, pitch: f64, steer: f64) -> (f64, f64) {
        let p = &self.moore;
        let (s4, c4) = roll.sin_cos();
        let (s5, c5) = pitch.sin_cos();
        let (s7, c7) = steer.sin_cos();
        let ez = s7 * s5 * c4 + c7 * s4; // E.y · N.z
        let root = (1.0 - ez * ez).max(1e-300).sqrt();
        let f = -p.rr * c4 - p.d1 * s5 * c4 + p.d2 * c5 * c4 + p.d3 * (s4 * s7 - c7 * s5 * c4) + p.rf * root;
        let dez = s7 * c5 * c4;
        let df = -p.d1 * c5 * c4 - p.d2 * s5 * c4 - p.d3 * c7 * c5 * c4 - p.rf * ez * dez / root;
        (f, df)
    }

    /// Pitch that puts the front wheel on the ground, by Newton from `guess`.
    pub fn solve_pitch(&self, roll: f64, steer: f64, guess: f64) -> Result<f64, DynamicsError> {
        let mut pitch = guess;
        for _ in 0..30 {
            let (f, df) = self.contact_height(roll, pitch, steer);
            if !(f.is_finite() && df.is_finite()) || df.abs() < 1e-12 {
                break;
            }
            let step = f / df;
            pitch -= step;
            if step.abs() < 1e-15 * (1.0 + pitch.abs()) {
                // One more step polishes to round-off.
                let (f, df) = self.contact_height(roll, pitch, steer);
                return Ok(pitch - f / df);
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
        let [ax, _, az] = frames.a;
        let [_, by, bz] = frames.b;
        let [cx, cy, cz] = frames.c;
        let [ex, ey, ez] = frames.e;
        let pv = az - az.dot(ey) * ey;
        let g_norm = pv.length();
        let g = pv / g_norm;

        let z = DVec3::ZERO;
        let mut jw_b = [z; 8];
        jw_b[idx::YAW] = az;
        jw_b[idx::ROLL] = ax;
        let mut jw_c = jw_b;
        jw_c[idx::PITCH] = by;
        let mut jw_d = jw_c;
        jw_d[idx::REAR_WHEEL] = cy;
        let mut jw_e = jw_c;
        jw_e[idx::STEER] = cz;
        let mut jw_f = jw_e;
        jw_f[idx::FRONT_WHEEL] = ey;

        let mut jv_dn = [z; 8];
        jv_dn[idx::X] = DVec3::X;
        jv_dn[idx::Y] = DVec3::Y;

        let r_do = -p.rr * bz;
        let r_co = p.l1 * cx + p.l2 * cz;
        let r_ce = p.d1 * cx + p.d2 * cz;
        let r_fo = p.d3 * ex;
        let r_eo = p.l3 * ex + p.l4 * ez;
        let jv_do = add(&jv_dn, &cross_cols(&jw_b, r_do));
        let jv_co = add(&jv_do, &cross_cols(&jw_c, r_co));
        let jv_ce = add(&jv_do, &cross_cols(&jw_c, r_ce));
        let jv_fo = add(&jv_ce, &cross_cols(&jw_e, r_fo));
        let jv_eo = add(&jv_fo, &cross_cols(&jw_e, r_eo));
        let jv_rear_contact = add(&jv_do, &cross_cols(&jw_d, p.rr * bz));
        let jv_front_contact = add(&jv_fo, &cross_cols(&jw_f, p.rf * g));

        let pos_rel = BodyPositions {
            rear_wheel_centre: r_do,
            rear_frame_com: r_do + r_co,
            steer_axis_point: r_do + r_ce,
            front_wheel_centre: r_do + r_ce + r_fo,
            front_frame_com: r_do + r_ce + r_fo + r_eo,
            front_contact: r_do + r_ce + r_fo + p.rf * g,
        };
        let bodies = [
            Body { mass_kg: p.mc, jv: jv_co, jw: jw_c, inertia: BodyInertia::Frame(frames.c, p.ic) },
            Body { mass_kg: p.md, jv: jv_do, jw: jw_d, inertia: BodyInertia::Wheel(cy, p.id) },
            Body { mass_kg: p.me, jv: jv_eo, jw: jw_e, inertia: BodyInertia::Frame(frames.e, p.ie) },
            Body { mass_kg: p.mf, jv: jv_fo, jw: jw_f, inertia: BodyInertia::Wheel(ey, p.if_) },
        ];
        Configuration {
            frames,
            g,
            g_norm,
            r_do,
            r_co,
            r_ce,
            r_fo,
            r_eo,
            bodies,
            jw_c,
            jv_rear_contact,
            jv_front_contact,
            pos_rel,
        }
    }

    /// Constraint rows (rear x, y; front x, y, z), split into dependent and
    /// independent columns.
    fn constraint_blocks(cfg: &Configuration) -> (Matrix5<f64>, Matrix5x3<f64>) {
        let row = |r: usize, k: usize| -> f64 {
            match r {
                0 => cfg.jv_rear_contact[k].x,
                1 => cfg.jv_rear_contact[k].y,
                2 => cfg.jv_front_contact[k].x,
                3 => cfg.jv_front_contact[k].y,
                _ => cfg.jv_front_contact[k].z,
            }
        };
        let ad = Matrix5::from_fn(|r, c| row(r, DEPENDENT[c]));
        let ai = Matrix5x3::from_fn(|r, c| row(r, INDEPENDENT[c]));
        (ad, ai)
    }

    /// Kane's equations at `q` (pitch consistent) and independent speeds `u`.
    pub fn reduced(&self, q: &[f64; 8], u: &[f64; 3], loads: &Loads) -> Result<Reduced, DynamicsError> {
        let p = &self.moore;
        let cfg = self.configuration(q);
        let (ad, ai) = Self::constraint_blocks(&cfg);
        let lu = ad.lu();
        let x = lu.solve(&(-ai)).ok_or(DynamicsError::SingularConstraints)?;
        let mut b = [[0.0; 3]; 8];
        for (j, &k) in INDEPENDENT.iter().enumerate() {
            b[k][j] = 1.0;
        }
        for (i, &k) in DEPENDENT.iter().enumerate() {
            for j in 0..3 {
                b[k][j] = x[(i, j)];
            }
        }
        let qd: [f64; 8] = std::array::from_fn(|k| b[k][0] * u[0] + b[k][1] * u[1] + b[k][2] * u[2]);

        // Angular velocities and the velocity-product parts of the angular
        // accelerations (q̈ = 0).
        let [ax, _, az] = cfg.frames.a;
        let [_, by, bz] = cfg.frames.b;
        let [_, cy, cz] = cfg.frames.c;
        let [_, ey, _] = cfg.frames.e;
        let w_a = qd[idx::YAW] * az;
        let w_b = w_a + qd[idx::ROLL] * ax;
        let w_c = w_b + qd[idx::PITCH] * by;
        let w_d = w_c + qd[idx::REAR_WHEEL] * cy;
        let w_e = w_c + qd[idx::STEER] * cz;
        let w_f = w_e + qd[idx::FRONT_WHEEL] * ey;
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
        // Constraint accelerations with q̈ = 0 (the Ȧ·q̇ term).
        let rear_c = a_do + al_d.cross(p.rr * bz) + w_d.cross(p.rr * w_b.cross(bz));
        let ey_dot = w_e.cross(ey);
        let nz_e = az.dot(ey);
        let pv_dot = -az.dot(ey_dot) * ey - nz_e * ey_dot;
        let g_dot = (pv_dot - cfg.g * cfg.g.dot(pv_dot)) / cfg.g_norm;
        let front_c = a_fo + al_f.cross(p.rf * cfg.g) + w_f.cross(p.rf * g_dot);
        let rhs = -Vector5::new(rear_c.x, rear_c.y, front_c.x, front_c.y, front_c.z);
        let qdd_d = lu.solve(&rhs).ok_or(DynamicsError::SingularConstraints)?;
        let mut qdd_rem = [0.0; 8];
        for (i, &k) in DEPENDENT.iter().enumerate() {
            qdd_rem[k] = qdd_d[i];
        }

        let body_state = [(w_c, al_c, a_co), (w_d, al_d, a_do), (w_e, al_e, a_eo), (w_f, al_f, a_fo)];
        let mut mass = Matrix3::zeros();
        let mut forcing = Vector3::zeros();
        let mut partial_v_rear_frame = [DVec3::ZERO; 3];
        for (i_body, (body, &(w, al0, a0))) in cfg.bodies.iter().zip(&body_state).enumerate() {
            let a = a0 + apply(&body.jv, &qdd_rem);
            let al = al0 + apply(&body.jw, &qdd_rem);
            let cols: [[f64; 8]; 3] = std::array::from_fn(|j| std::array::from_fn(|k| b[k][j]));
            let pv: [DVec3; 3] = std::array::from_fn(|j| apply(&body.jv, &cols[j]));
            let pw: [DVec3; 3] = std::array::from_fn(|j| apply(&body.jw, &cols[j]));
            let ipw: [DVec3; 3] = std::array::from_fn(|j| body.inertia.times(pw[j]));
            let iw = body.inertia.times(w);
            let torque_star = body.inertia.times(al) + w.cross(iw);
            let force = body.mass_kg * (loads.gravity_mps2 - a);
            for j in 0..3 {
                for k in j..3 {
                    let v = body.mass_kg * pv[j].dot(pv[k]) + pw[j].dot(ipw[k]);
                    mass[(j, k)] += v;
                    if k != j {
                        mass[(k, j)] += v;
                    }
                }
                forcing[j] += pv[j].dot(force) - pw[j].dot(torque_star);
            }
            if i_body == 0 {
                partial_v_rear_frame = pv;
            }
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
            forcing[j] += loads.lateral_force_n * partial_v_rear_frame[j].dot(lateral);
            forcing[j] += loads.roll_torque_nm * apply(&cfg.jw_c, &std::array::from_fn(|k| b[k][j])).dot(ax);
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
        let cfg = self.configuration(q);
        let origin = DVec3::new(q[idx::X], q[idx::Y], 0.0);
        let pos = [
            cfg.pos_rel.rear_frame_com,
            cfg.pos_rel.rear_wheel_centre,
            cfg.pos_rel.front_frame_com,
            cfg.pos_rel.front_wheel_centre,
        ];
        cfg.bodies
            .iter()
            .zip(pos)
            .map(|(body, r)| {
                let v = apply(&body.jv, qd);
                let w = apply(&body.jw, qd);
                0.5 * body.mass_kg * v.length_squared() + 0.5 * w.dot(body.inertia.times(w))
                    - body.mass_kg * gravity_mps2.dot(origin + r)
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Basu-Mandal, Chatterjee & Papadopoulos (2007), Table 1, in Moore's
    /// coordinates (the values of the notes).
    #[test]
    fn reproduces_basu_mandal_table_one() {
        let bike = Whipple::new(BikeParams::benchmark());
        let q = [0.0, -0.17447337661787718, 0.0, 0.6206670416476966, 0.3300446174593725, 0.0, -0.2311385135743, 0.0];
        let u_all = [
            2.6703213326046784,
            -2.453592884421596e-14,
            -0.7830033527065,
            -0.6068425835418,
            0.0119185528069,
            -8.912989661489,
            -0.4859824687093,
            -8.0133620584155,
        ];
        let expected = [
            0.5903429412631302,
            -2.090870556233152,
            -0.8353281706376822,
            7.855528112824374,
            -0.12055438978863461,
            -1.8472554144218631,
            4.6198904039391895,
            -2.4548072904552343,
        ];
        // The published pitch satisfies the holonomic constraint.
        let pitch = bike.solve_pitch(q[3], q[6], 0.3).unwrap();
        assert!((pitch - q[4]).abs() < 1e-12, "pitch {pitch} vs {}", q[4]);
        let u = [u_all[3], u_all[5], u_all[6]];
        let out = bike.evaluate(&q, &u, &Loads::gravity_only(9.81)).unwrap();
        for k in 0..8 {
            assert!((out.qd[k] - u_all[k]).abs() < 1e-10, "q̇{}: {} vs {}", k + 1, out.qd[k], u_all[k]);
        }
        for k in 0..8 {
            assert!((out.qdd[k] - expected[k]).abs() < 1e-8, "u̇{}: {} vs {}", k + 1, out.qdd[k], expected[k]);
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
