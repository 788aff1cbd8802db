//! Bike parameters in the benchmark format of Meijaard et al. (2007), and the
//! derived internal (Moore 2012) parameter set the equations of motion use.
//!
//! The benchmark format is what people publish and compare, so it is the
//! public face of a bike; Moore's set (offsets from the steer axis, mass
//! centres in the rear/front frame axes) makes the kinematics short, so the
//! model converts once, at construction.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A Whipple–Carvallo bike in the benchmark format (Meijaard, Papadopoulos,
/// Ruina, Schwab 2007, Table 1). Axes: x forward, z down, origin at the rear
/// contact; lengths in m, masses in kg, inertias in kg m² about each body's
/// mass centre, expressed in the benchmark axes at upright.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BikeParams {
    /// Wheelbase `w`.
    pub wheelbase_m: f64,
    /// Trail `c` (ground distance from front contact back to the steer axis).
    pub trail_m: f64,
    /// Steer axis tilt `λ` from vertical (the paper's "front fork angle").
    pub steer_axis_tilt_rad: f64,
    /// Gravity `g`.
    pub gravity_mps2: f64,
    /// Rear wheel radius `rR`.
    pub rear_radius_m: f64,
    /// Rear wheel mass `mR`.
    pub rear_wheel_mass_kg: f64,
    /// Rear wheel diametral and polar inertia (`IRxx`, `IRyy`).
    pub rear_wheel_inertia_kgm2: [f64; 2],
    /// Rear frame (with rider / robot body) mass centre (`xB`, `zB`).
    pub rear_frame_com_m: [f64; 2],
    /// Rear frame mass `mB`.
    pub rear_frame_mass_kg: f64,
    /// Rear frame inertia (`IBxx`, `IByy`, `IBzz`, `IBxz`).
    pub rear_frame_inertia_kgm2: [f64; 4],
    /// Front frame (fork + handlebar) mass centre (`xH`, `zH`).
    pub front_frame_com_m: [f64; 2],
    /// Front frame mass `mH`.
    pub front_frame_mass_kg: f64,
    /// Front frame inertia (`IHxx`, `IHyy`, `IHzz`, `IHxz`).
    pub front_frame_inertia_kgm2: [f64; 4],
    /// Front wheel radius `rF`.
    pub front_radius_m: f64,
    /// Front wheel mass `mF`.
    pub front_wheel_mass_kg: f64,
    /// Front wheel diametral and polar inertia (`IFxx`, `IFyy`).
    pub front_wheel_inertia_kgm2: [f64; 2],
}

/// Why a parameter set is not a physical bike.
#[derive(Debug, Error, PartialEq)]
pub enum BikeParamsError {
    #[error("bike parameter `{field}` is {value}, which is not a finite number")]
    NotFinite { field: &'static str, value: f64 },
    #[error("bike parameter `{field}` is {value}; it must be > 0")]
    NotPositive { field: &'static str, value: f64 },
    #[error("inertia of `{body}` is not positive definite (principal moments {moments:?} kg m²)")]
    InertiaNotPositiveDefinite { body: &'static str, moments: [f64; 3] },
    #[error("inertia of `{body}` breaks the triangle inequality (principal moments {moments:?} kg m²)")]
    InertiaTriangle { body: &'static str, moments: [f64; 3] },
    #[error("steer axis tilt {value} rad must lie in (-π/2, π/2)")]
    SteerAxisTilt { value: f64 },
    #[error("`{body}` mass centre is below the ground (z = {z_m} m; z is down, so it must be < 0)")]
    BelowGround { body: &'static str, z_m: f64 },
}

impl BikeParams {
    /// The benchmark bicycle of Meijaard et al. (2007), Table 1.
    pub fn benchmark() -> Self {
        Self {
            wheelbase_m: 1.02,
            trail_m: 0.08,
            steer_axis_tilt_rad: std::f64::consts::PI / 10.0,
            gravity_mps2: 9.81,
            rear_radius_m: 0.3,
            rear_wheel_mass_kg: 2.0,
            rear_wheel_inertia_kgm2: [0.0603, 0.12],
            rear_frame_com_m: [0.3, -0.9],
            rear_frame_mass_kg: 85.0,
            rear_frame_inertia_kgm2: [9.2, 11.0, 2.8, 2.4],
            front_frame_com_m: [0.9, -0.7],
            front_frame_mass_kg: 4.0,
            front_frame_inertia_kgm2: [0.05892, 0.06, 0.00708, -0.00756],
            front_radius_m: 0.35,
            front_wheel_mass_kg: 3.0,
            front_wheel_inertia_kgm2: [0.1405, 0.28],
        }
    }

    /// The paper's robot motorcycle (§4.3): wheelbase 1.468 m, wheel radii
    /// 0.333 m (front) / 0.33 m (rear), front fork angle 27.8°, 211 kg.
    ///
    /// The paper gives nothing else, so the rest is derived from the
    /// sport-tourer of Cossalter, *Motorcycle Dynamics* (2nd ed., Table 7.2):
    /// wheelbase 1.448 m, caster 26.8°, normal trail 0.105 m, 195 kg without
    /// rider, front assembly 34 kg with its CoM e_f = 0.025 m ahead of the
    /// steer axis and h_f = 0.600 m high, I_fzz = 0.83 kg m² about the steer
    /// axis, whole-vehicle CoM b0 = 0.722 m ahead of the rear contact and
    /// h0 = 0.482 m high, I0xx = 13.5, I0xz = 3.0, I0zz = 55.0 kg m², wheel
    /// spin inertias 0.600 (front) / 0.800 (rear) kg m². See
    /// [`RobotDerivation`] for each step; `sttw eigen --bike robot` prints the
    /// resulting stability.
    pub fn robot() -> Self {
        RobotDerivation::cossalter_sport_tourer().params()
    }

    /// Checks the set is a physical bike: finite, positive sizes and masses,
    /// positive-definite inertias obeying the triangle inequality, mass
    /// centres above the ground.
    pub fn validate(&self) -> Result<(), BikeParamsError> {
        let scalars: [(&'static str, f64); 10] = [
            ("wheelbase_m", self.wheelbase_m),
            ("gravity_mps2", self.gravity_mps2),
            ("rear_radius_m", self.rear_radius_m),
            ("front_radius_m", self.front_radius_m),
            ("rear_wheel_mass_kg", self.rear_wheel_mass_kg),
            ("rear_frame_mass_kg", self.rear_frame_mass_kg),
            ("front_frame_mass_kg", self.front_frame_mass_kg),
            ("front_wheel_mass_kg", self.front_wheel_mass_kg),
            ("rear_wheel_inertia_kgm2[1]", self.rear_wheel_inertia_kgm2[1]),
            ("front_wheel_inertia_kgm2[1]", self.front_wheel_inertia_kgm2[1]),
        ];
        for (field, value) in scalars {
            if !value.is_finite() {
                return Err(BikeParamsError::NotFinite { field, value });
            }
            if value <= 0.0 {
                return Err(BikeParamsError::NotPositive { field, value });
            }
        }
        let others: [(&'static str, f64); 7] = [
            ("trail_m", self.trail_m),
            ("steer_axis_tilt_rad", self.steer_axis_tilt_rad),
            ("rear_frame_com_m[0]", self.rear_frame_com_m[0]),
            ("rear_frame_com_m[1]", self.rear_frame_com_m[1]),
            ("front_frame_com_m[0]", self.front_frame_com_m[0]),
            ("front_frame_com_m[1]", self.front_frame_com_m[1]),
            ("rear_wheel_inertia_kgm2[0]", self.rear_wheel_inertia_kgm2[0]),
        ];
        for (field, value) in others {
            if !value.is_finite() {
                return Err(BikeParamsError::NotFinite { field, value });
            }
        }
        let tilt = self.steer_axis_tilt_rad;
        if tilt.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(BikeParamsError::SteerAxisTilt { value: tilt });
        }
        for (body, z_m) in [("rear frame", self.rear_frame_com_m[1]), ("front frame", self.front_frame_com_m[1])] {
            if z_m >= 0.0 {
                return Err(BikeParamsError::BelowGround { body, z_m });
            }
        }
        let wheel = |i: [f64; 2]| [i[0], i[1], i[0]];
        check_inertia("rear wheel", wheel(self.rear_wheel_inertia_kgm2))?;
        check_inertia("front wheel", wheel(self.front_wheel_inertia_kgm2))?;
        check_inertia("rear frame", principal_xz(self.rear_frame_inertia_kgm2))?;
        check_inertia("front frame", principal_xz(self.front_frame_inertia_kgm2))?;
        Ok(())
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.rear_wheel_mass_kg + self.rear_frame_mass_kg + self.front_frame_mass_kg + self.front_wheel_mass_kg
    }

    /// Converts to Moore's parameter set (the `benchmark_to_moore` relations
    /// of Moore 2012, App. A, with the front-frame mass centre measured from
    /// the front wheel centre).
    pub fn to_moore(&self) -> MooreParams {
        let lam = self.steer_axis_tilt_rad;
        let (sl, cl) = lam.sin_cos();
        let (w, c, rr, rf) = (self.wheelbase_m, self.trail_m, self.rear_radius_m, self.front_radius_m);
        let d1 = cl * (c + w - rr * lam.tan());
        let d3 = -cl * (c - rf * lam.tan());
        let d2 = (rr + d1 * sl - rf + d3 * sl) / cl;
        let [xb, zb] = self.rear_frame_com_m;
        let [xh, zh] = self.front_frame_com_m;
        let l1 = xb * cl - zb * sl - rr * sl;
        let l2 = xb * sl + zb * cl + rr * cl;
        let l4 = (zh + rf) * cl + (xh - w) * sl;
        let l3 = (xh - w - l4 * sl) / cl;
        // Rotate the xz inertias through λ (R I Rᵀ with R = Ry(λ)).
        let rot = |i: [f64; 4]| {
            let [ixx, iyy, izz, ixz] = i;
            let i11 = cl * cl * ixx - 2.0 * sl * cl * ixz + sl * sl * izz;
            let i33 = sl * sl * ixx + 2.0 * sl * cl * ixz + cl * cl * izz;
            let i31 = sl * cl * (ixx - izz) + (cl * cl - sl * sl) * ixz;
            [i11, iyy, i33, i31]
        };
        MooreParams {
            rf,
            rr,
            d1,
            d2,
            d3,
            l1,
            l2,
            l3,
            l4,
            mc: self.rear_frame_mass_kg,
            md: self.rear_wheel_mass_kg,
            me: self.front_frame_mass_kg,
            mf: self.front_wheel_mass_kg,
            ic: rot(self.rear_frame_inertia_kgm2),
            id: self.rear_wheel_inertia_kgm2,
            ie: rot(self.front_frame_inertia_kgm2),
            if_: self.front_wheel_inertia_kgm2,
            g: self.gravity_mps2,
        }
    }
}

/// Moore's parameters: wheel radii; d1 rear wheel centre to steer axis, d2
/// along the steer axis between the two offset feet, d3 front wheel centre
/// to steer axis; (l1, l2) rear frame CoM from the rear wheel centre in the
/// rear frame axes (x along d1, z along the steer axis); (l3, l4) front frame
/// CoM from the front wheel centre in the front frame axes; inertias as
/// `[i11, i22, i33, i31]` in those axes, wheels as `[diametral, polar]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MooreParams {
    pub rf: f64,
    pub rr: f64,
    pub d1: f64,
    pub d2: f64,
    pub d3: f64,
    pub l1: f64,
    pub l2: f64,
    pub l3: f64,
    pub l4: f64,
    pub mc: f64,
    pub md: f64,
    pub me: f64,
    pub mf: f64,
    pub ic: [f64; 4],
    pub id: [f64; 2],
    pub ie: [f64; 4],
    pub if_: [f64; 2],
    pub g: f64,
}

fn principal_xz(i: [f64; 4]) -> [f64; 3] {
    let [ixx, iyy, izz, ixz] = i;
    let mean = 0.5 * (ixx + izz);
    let rad = (0.25 * (ixx - izz).powi(2) + ixz * ixz).sqrt();
    [mean + rad, iyy, mean - rad]
}

fn check_inertia(body: &'static str, moments: [f64; 3]) -> Result<(), BikeParamsError> {
    if moments.iter().any(|m| !m.is_finite() || *m <= 0.0) {
        return Err(BikeParamsError::InertiaNotPositiveDefinite { body, moments });
    }
    let [a, b, c] = moments;
    // A small tolerance admits the thin-disc limit (polar = 2 × diametral).
    let tol = 1e-12 * (a + b + c);
    if a + b < c - tol || b + c < a - tol || a + c < b - tol {
        return Err(BikeParamsError::InertiaTriangle { body, moments });
    }
    Ok(())
}

/// The derivation of [`BikeParams::robot`] from a published motorcycle, kept
/// as data so each assumption is visible, testable, and can be changed in
/// one place.
#[derive(Debug, Clone, Copy)]
pub struct RobotDerivation {
    /// Paper §4.3: wheelbase 1.468 m.
    pub wheelbase_m: f64,
    /// Paper §4.3: "front fork angle 27.8°", read as the caster (steer axis
    /// tilt from vertical).
    pub steer_axis_tilt_rad: f64,
    /// Paper §4.3: front wheel radius 0.333 m.
    pub front_radius_m: f64,
    /// Paper §4.3: rear wheel radius 0.33 m.
    pub rear_radius_m: f64,
    /// Paper §4.3: total mass 211 kg (a robot: no rider).
    pub total_mass_kg: f64,
    /// Cossalter Table 7.2: normal trail 0.105 m (perpendicular to the steer
    /// axis); the ground trail is normal trail / cos(caster).
    pub normal_trail_m: f64,
    /// Cossalter: wheelbase 1.448 m, the length scale for positions.
    pub source_wheelbase_m: f64,
    /// Cossalter: 195 kg without rider, the mass scale.
    pub source_mass_kg: f64,
    /// Cossalter: front assembly (fork, handlebar, front wheel) 34 kg.
    pub source_front_assembly_kg: f64,
    /// Cossalter: front assembly CoM e_f ahead of the steer axis
    /// (perpendicular) and h_f above the ground.
    pub front_assembly_com_m: [f64; 2],
    /// Cossalter: front assembly inertia about the steer axis, I_fzz.
    pub front_assembly_steer_inertia_kgm2: f64,
    /// Cossalter: whole-vehicle CoM b0 ahead of the rear contact, h0 high.
    pub vehicle_com_m: [f64; 2],
    /// Cossalter: whole-vehicle inertia about its CoM (I0xx, I0xz, I0zz).
    pub vehicle_inertia_kgm2: [f64; 3],
    /// Assumed (not in Cossalter's table): I0yy = I0zz + 0.3·I0xx, a
    /// vehicle long in x and tall in z, comfortably inside the triangle
    /// inequality. Pitch is constrained, so it only enters the rear-wheel
    /// (speed) equation.
    pub vehicle_iyy_factor: f64,
    /// Cossalter: wheel spin (polar) inertias, front / rear.
    pub wheel_polar_inertia_kgm2: [f64; 2],
    /// Assumed: wheel masses (front, rear), typical of 17-inch cast wheels
    /// with tyres (about 12 and 15 kg); the paper's radii are close to
    /// Cossalter's.
    pub wheel_mass_kg: [f64; 2],
    /// Assumed: front frame modelled, for its two inertias across the steer
    /// axis, as a slender rod of this length along the steer axis (fork tubes
    /// plus handlebar).
    pub front_frame_rod_length_m: f64,
}

impl RobotDerivation {
    /// The set described on each field.
    pub fn cossalter_sport_tourer() -> Self {
        Self {
            wheelbase_m: 1.468,
            steer_axis_tilt_rad: 27.8_f64.to_radians(),
            front_radius_m: 0.333,
            rear_radius_m: 0.33,
            total_mass_kg: 211.0,
            normal_trail_m: 0.105,
            source_wheelbase_m: 1.448,
            source_mass_kg: 195.0,
            source_front_assembly_kg: 34.0,
            front_assembly_com_m: [0.025, 0.600],
            front_assembly_steer_inertia_kgm2: 0.83,
            vehicle_com_m: [0.722, 0.482],
            vehicle_inertia_kgm2: [13.5, 3.0, 55.0],
            vehicle_iyy_factor: 0.3,
            wheel_polar_inertia_kgm2: [0.600, 0.800],
            wheel_mass_kg: [12.0, 15.0],
            front_frame_rod_length_m: 0.8,
        }
    }

    /// Builds the benchmark-format set:
    /// 1. geometry from the paper, trail from Cossalter's normal trail;
    /// 2. masses scaled by 211/195, wheels as assumed, the front frame is the
    ///    scaled front assembly less the front wheel, the rear frame the rest;
    /// 3. the front assembly CoM placed e_f ahead of the steer axis at h_f
    ///    (heights unscaled: the wheels are the same size), the front frame
    ///    CoM solved so that frame + wheel reproduce it;
    /// 4. the rear frame CoM solved so the whole bike has Cossalter's CoM,
    ///    its horizontal position scaled with the wheelbase;
    /// 5. inertias: whole-vehicle inertia scaled by mass × length², the other
    ///    bodies' contributions (own inertia + parallel axis) subtracted to
    ///    leave the rear frame's; the front frame's steer-axis inertia is
    ///    I_fzz (scaled) less the front wheel's, its cross-axis inertias a
    ///    slender rod.
    pub fn params(&self) -> BikeParams {
        let lam = self.steer_axis_tilt_rad;
        let (sl, cl) = lam.sin_cos();
        let w = self.wheelbase_m;
        let trail = self.normal_trail_m / cl;
        let mass_scale = self.total_mass_kg / self.source_mass_kg;
        let length_scale = w / self.source_wheelbase_m;
        let inertia_scale = mass_scale * length_scale * length_scale;
        let [m_f, m_r] = self.wheel_mass_kg;
        let [if_polar, ir_polar] = self.wheel_polar_inertia_kgm2;
        let (rf, rr) = (self.front_radius_m, self.rear_radius_m);

        // Front assembly: CoM e_f ahead of the steer axis (perpendicular),
        // h_f high. The steer axis meets the ground at x = w + trail and
        // leans back by λ as it rises.
        let m_fa = self.source_front_assembly_kg * mass_scale;
        let [e_f, h_f] = self.front_assembly_com_m;
        let x_fa = w + trail - h_f * sl / cl + e_f / cl;
        let m_h = m_fa - m_f;
        let x_h = (m_fa * x_fa - m_f * w) / m_h;
        let z_h = (-m_fa * h_f + m_f * rf) / m_h;

        // Rear frame: whatever makes the whole bike's CoM Cossalter's.
        let m_total = self.total_mass_kg;
        let m_b = m_total - m_h - m_f - m_r;
        let b0 = self.vehicle_com_m[0] * length_scale;
        let h0 = self.vehicle_com_m[1];
        let x_b = (m_total * b0 - m_h * x_h - m_f * w) / m_b;
        let z_b = (-m_total * h0 - m_h * z_h + m_f * rf + m_r * rr) / m_b;

        // Front frame inertia in axes along / across the steer axis, then
        // rotated into the benchmark axes. The front wheel's inertia about
        // the steer axis: diametral + m d² with d its distance to the axis.
        let if_diam = 0.5 * if_polar;
        let d_wheel = -cl * (trail - rf * sl / cl); // Moore's d3: wheel centre to steer axis
        let wheel_about_axis = if_diam + m_f * d_wheel * d_wheel;
        // Distance of the front-frame CoM to the steer axis.
        let axis_point_x = w + trail; // steer axis at ground level (z = 0)
        let dx = x_h - axis_point_x;
        let dz = z_h;
        // Perpendicular distance from a line through (axis_point_x, 0) with
        // direction (-sin λ, -cos λ) (up and back, z down).
        let e_h = (dx * cl - dz * sl).abs();
        let i_axis = self.front_assembly_steer_inertia_kgm2 * inertia_scale - wheel_about_axis - m_h * e_h * e_h;
        let i_across = m_h * self.front_frame_rod_length_m.powi(2) / 12.0;
        // In steer-aligned axes (x' across, z' along the axis): diag(i_across,
        // i_across, i_axis). Rotate back through λ into benchmark axes.
        let h_xx = cl * cl * i_across + sl * sl * i_axis;
        let h_zz = sl * sl * i_across + cl * cl * i_axis;
        let h_xz = sl * cl * (i_axis - i_across);
        let front_frame_inertia = [h_xx, i_across, h_zz, h_xz];

        // Whole-vehicle inertia about its CoM (benchmark axes: z down, so
        // the product keeps Cossalter's sign convention of I_xz > 0 for a
        // principal axis pitched nose-down).
        let [i0xx, i0xz, i0zz] = self.vehicle_inertia_kgm2.map(|v| v * inertia_scale);
        let i0yy = i0zz + self.vehicle_iyy_factor * i0xx;
        let com = (b0, -h0);
        // Subtract each non-rear-frame body's inertia about the vehicle CoM.
        let mut ib = [i0xx, i0yy, i0zz, i0xz];
        let bodies: [(f64, (f64, f64), [f64; 4]); 3] = [
            (m_r, (0.0, -rr), [0.5 * ir_polar, ir_polar, 0.5 * ir_polar, 0.0]),
            (m_f, (w, -rf), [if_diam, if_polar, if_diam, 0.0]),
            (m_h, (x_h, z_h), front_frame_inertia),
        ];
        for (m, (x, z), i) in bodies {
            let (dx, dz) = (x - com.0, z - com.1);
            ib[0] -= i[0] + m * dz * dz;
            ib[1] -= i[1] + m * (dx * dx + dz * dz);
            ib[2] -= i[2] + m * dx * dx;
            ib[3] -= i[3] - m * dx * dz;
        }
        // Back from the vehicle CoM to the rear frame's own CoM.
        let (dx, dz) = (x_b - com.0, z_b - com.1);
        ib[0] -= m_b * dz * dz;
        ib[1] -= m_b * (dx * dx + dz * dz);
        ib[2] -= m_b * dx * dx;
        ib[3] += m_b * dx * dz;

        BikeParams {
            wheelbase_m: w,
            trail_m: trail,
            steer_axis_tilt_rad: lam,
            gravity_mps2: 9.81,
            rear_radius_m: rr,
            rear_wheel_mass_kg: m_r,
            rear_wheel_inertia_kgm2: [0.5 * ir_polar, ir_polar],
            rear_frame_com_m: [x_b, z_b],
            rear_frame_mass_kg: m_b,
            rear_frame_inertia_kgm2: ib,
            front_frame_com_m: [x_h, z_h],
            front_frame_mass_kg: m_h,
            front_frame_inertia_kgm2: front_frame_inertia,
            front_radius_m: rf,
            front_wheel_mass_kg: m_f,
            front_wheel_inertia_kgm2: [if_diam, if_polar],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn benchmark_converts_to_moores_published_set() {
        let m = BikeParams::benchmark().to_moore();
        let expect = [
            (m.d1, 0.9534570696121849),
            (m.d2, 0.2676445084476887),
            (m.d3, 0.03207142672761929),
            (m.l1, 0.4707271515135145),
            (m.l2, -0.47792881146460797),
            (m.l3, -0.00597083392418685),
            (m.l4, -0.3699518200282974),
            (m.ic[0], 7.178169776497895),
            (m.ic[1], 11.0),
            (m.ic[2], 4.821830223502103),
            (m.ic[3], 3.8225535938357873),
            (m.ie[0], 0.05841337700152972),
            (m.ie[2], 0.007586622998470264),
            (m.ie[3], 0.009119225261946298),
        ];
        for (i, (got, want)) in expect.iter().enumerate() {
            assert!((got - want).abs() < 1e-14, "entry {i}: {got} vs {want}");
        }
    }

    #[test]
    fn benchmark_and_robot_are_physical() {
        BikeParams::benchmark().validate().unwrap();
        let robot = BikeParams::robot();
        robot.validate().unwrap();
        assert!((robot.total_mass_kg() - 211.0).abs() < 1e-9);
    }

    #[test]
    fn robot_reproduces_its_sources() {
        let d = RobotDerivation::cossalter_sport_tourer();
        let p = d.params();
        assert!((p.wheelbase_m - 1.468).abs() < 1e-12);
        assert!((p.steer_axis_tilt_rad.to_degrees() - 27.8).abs() < 1e-12);
        // Whole-vehicle CoM height is Cossalter's h0.
        let m = p.total_mass_kg();
        let z = (p.rear_frame_mass_kg * p.rear_frame_com_m[1] + p.front_frame_mass_kg * p.front_frame_com_m[1]
            - p.rear_wheel_mass_kg * p.rear_radius_m
            - p.front_wheel_mass_kg * p.front_radius_m)
            / m;
        assert!((z + 0.482).abs() < 1e-12, "CoM z {z}");
    }

    #[test]
    fn rejects_nan_and_nonphysical_inertia() {
        let mut p = BikeParams::benchmark();
        p.trail_m = f64::NAN;
        assert!(matches!(p.validate(), Err(BikeParamsError::NotFinite { field: "trail_m", .. })));
        let mut p = BikeParams::benchmark();
        p.rear_frame_inertia_kgm2 = [1.0, 10.0, 1.0, 0.0];
        assert!(matches!(p.validate(), Err(BikeParamsError::InertiaTriangle { body: "rear frame", .. })));
        let mut p = BikeParams::benchmark();
        p.front_frame_inertia_kgm2 = [0.01, 0.06, 0.01, 0.02];
        assert!(matches!(p.validate(), Err(BikeParamsError::InertiaNotPositiveDefinite { .. })));
        let mut p = BikeParams::benchmark();
        p.rear_wheel_mass_kg = -1.0;
        assert!(matches!(p.validate(), Err(BikeParamsError::NotPositive { .. })));
    }
}
