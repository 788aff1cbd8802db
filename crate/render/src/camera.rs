//! The 3D view's camera: presets that follow the bike, an orbit camera
//! moved by the hand (orbit about the bike or a picked point, pan under the
//! cursor, zoom toward the pivot), "frame all" and "reset view", and smooth
//! transitions between them; and the viewports the 3D and top views share
//! the canvas by. The top view itself is [`crate::top_view`].

use super::snapshot::{FallPose, Snapshot};
use glam::{Mat4, Vec2, Vec3, Vec4};

pub use super::top_view::{terrain_box, TopPan, TopView, TOP};

/// How the 3D view follows the bike.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraMode {
    /// Behind and above the bike, looking down the road.
    Chase,
    /// Beside the bike (on its left), to watch it lean and steer.
    Side,
    /// High above and behind, looking ahead at the sensor grid.
    Bird,
    /// Moved by the user (drag to orbit, right-drag or two fingers to pan,
    /// wheel or pinch to zoom) about the bike or a picked point.
    Orbit,
}

impl CameraMode {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "chase" => Some(Self::Chase),
            "side" => Some(Self::Side),
            "bird" => Some(Self::Bird),
            "orbit" => Some(Self::Orbit),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Chase => "chase",
            Self::Side => "side",
            Self::Bird => "bird",
            Self::Orbit => "orbit",
        }
    }
}

/// Bounds and rates of the 3D camera, in one place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitParams {
    /// Turn per pixel dragged, rad.
    pub rad_per_px: f32,
    /// Pitch range: from just above the horizon to straight down, rad.
    pub min_pitch_rad: f32,
    pub max_pitch_rad: f32,
    /// Distance range from the pivot, m: the nearest keeps the whole bike
    /// (2.1 m long, 1.1 m tall) in a 50° view from any side; the farthest
    /// sees a whole 100 m runway.
    pub min_distance_m: f32,
    pub max_distance_m: f32,
    /// Farthest the pivot may be panned from the bike, m.
    pub max_pan_m: f32,
    pub fov_deg: f32,
    /// Fields of view an orbit may have (a share link's is held within), deg.
    pub min_fov_deg: f32,
    pub max_fov_deg: f32,
    /// The bike's pivot above the middle of its contacts, m: about its
    /// frame's middle, so the bike stays centred as the view turns and zooms.
    pub pivot_height_m: f32,
    /// During a fall the eye stays at least this high above the runway the
    /// bike left, m (no dive into the canyon).
    pub min_eye_above_runway_m: f32,
    /// "Frame all": the terrain's bounding sphere fills this share of the
    /// narrower field of view's half angle (1: touching the edges).
    pub frame_fill: f32,
    /// "Frame all" looks down at least this steeply, rad.
    pub frame_min_pitch_rad: f32,
    /// A change of preset (or pivot) eases over this long, s, counting at
    /// most `transition_frame_s` a frame: a slow machine still sees it
    /// over several frames, not as a jump.
    pub transition_s: f32,
    pub transition_frame_s: f32,
    /// Depth range of the projection, m.
    pub near_m: f32,
    pub far_m: f32,
    /// The drop, m, over which a preset's aim turns from the road ahead to
    /// the falling bike: a bike that falls off the runway would otherwise
    /// leave the frame below its lower edge while the eye stays up.
    pub fall_aim_drop_m: f32,
    /// In a fall off the runway a preset's eye moves this far toward the
    /// side the bike falls to, m (the Side preset crosses to that side):
    /// from above the road the runway itself hid a bike lying at its foot.
    pub fall_eye_side_m: f32,
}

pub const ORBIT: OrbitParams = OrbitParams {
    rad_per_px: 0.008,
    min_pitch_rad: 0.03,
    max_pitch_rad: 1.55,
    min_distance_m: 3.2,
    max_distance_m: 250.0,
    max_pan_m: 500.0,
    fov_deg: 50.0,
    min_fov_deg: 10.0,
    max_fov_deg: 100.0,
    pivot_height_m: 0.5,
    min_eye_above_runway_m: 0.5,
    frame_fill: 0.9,
    frame_min_pitch_rad: 0.6,
    transition_s: 0.45,
    transition_frame_s: 0.05,
    near_m: 0.05,
    far_m: 1000.0,
    fall_aim_drop_m: 1.5,
    fall_eye_side_m: 3.0,
};

/// What the camera follows this frame: the bike where it is on the runway
/// and, during a drawn fall, how far it has dropped below it (the eye stays
/// up there and looks down; it does not follow the bike into the canyon).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Follow {
    /// The rear contact on the runway (before any drawn drop), map frame.
    pub base: Vec3,
    /// The middle of the two contacts, on the runway.
    pub centre: Vec3,
    pub heading_rad: f32,
    /// How far the drawn bike has dropped, m (0 unless it fell off).
    pub drop_m: f32,
    /// The side the drawn bike falls to: 1 right, −1 left, 0 no fall.
    pub fall_side: f32,
}

impl Follow {
    /// The bike of `snap` (the upright scene, before a fall is drawn into
    /// it) with the drawn fall `fall`.
    pub fn of(snap: &Snapshot, fall: Option<FallPose>) -> Self {
        let b = &snap.bike;
        let drop_m = fall.map_or(0.0, |f| f.drop_m.max(0.0));
        // FallPose's rule: an upright bike falls to the right.
        let fall_side = fall.map_or(0.0, |f| if f.lean_rad < 0.0 { -1.0 } else { 1.0 });
        Self {
            base: b.rear_contact,
            centre: (b.rear_contact + b.front_contact) * 0.5,
            heading_rad: snap.heading_rad,
            drop_m,
            fall_side,
        }
    }

    /// The point the orbit turns about when it follows the bike: the
    /// bike's middle, as drawn (dropped with it in a fall).
    pub fn pivot(&self) -> Vec3 {
        self.centre + Vec3::Z * (ORBIT.pivot_height_m - self.drop_m)
    }

    fn forward(&self) -> Vec3 {
        Vec3::new(self.heading_rad.cos(), self.heading_rad.sin(), 0.0)
    }

    /// The bike's right on the ground, map frame (the model's +y: where a
    /// positive lateral force pushes).
    pub fn right(&self) -> Vec3 {
        Vec3::new(self.heading_rad.sin(), -self.heading_rad.cos(), 0.0)
    }
}

/// A camera: its eye, the point it looks at and its vertical field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_deg: f32,
}

impl CameraPose {
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let proj = Mat4::perspective_rh(self.fov_deg.to_radians(), aspect.max(0.1), ORBIT.near_m, ORBIT.far_m);
        // Straight down the up vector would be degenerate: lean it forward.
        let dir = (self.target - self.eye).normalize_or_zero();
        let up = if dir.cross(Vec3::Z).length_squared() < 1e-8 { Vec3::Y } else { Vec3::Z };
        proj * Mat4::look_at_rh(self.eye, self.target, up)
    }

    fn lerp(&self, to: &CameraPose, k: f32) -> CameraPose {
        CameraPose {
            eye: self.eye.lerp(to.eye, k),
            target: self.target.lerp(to.target, k),
            fov_deg: self.fov_deg + (to.fov_deg - self.fov_deg) * k,
        }
    }

    fn shifted(&self, by: Vec3) -> CameraPose {
        CameraPose { eye: self.eye + by, target: self.target + by, ..*self }
    }

    /// The ray through canvas pixel (px, py) of `vp`: origin and unit direction.
    pub fn ray(&self, vp: Viewport, px: f32, py: f32) -> Option<(Vec3, Vec3)> {
        let inv = self.view_proj(vp.aspect()).inverse();
        let (x, y) = vp.ndc(px, py);
        let near = inv * Vec4::new(x, y, 0.0, 1.0);
        let far = inv * Vec4::new(x, y, 1.0, 1.0);
        if near.w.abs() < 1e-12 || far.w.abs() < 1e-12 {
            return None;
        }
        let (n, f) = (near.truncate() / near.w, far.truncate() / far.w);
        let dir = (f - n).normalize_or_zero();
        (dir != Vec3::ZERO && n.is_finite()).then_some((n, dir))
    }

    /// Where the ray through pixel (px, py) meets the level plane at
    /// height `z_m` (in front of the eye), if it does.
    pub fn hit_level(&self, vp: Viewport, px: f32, py: f32, z_m: f32) -> Option<Vec3> {
        let (o, d) = self.ray(vp, px, py)?;
        if d.z.abs() < 1e-6 {
            return None;
        }
        let t = (z_m - o.z) / d.z;
        (t > 0.0 && t.is_finite()).then(|| o + d * t)
    }

    /// The canvas pixel of map point `p` in `vp`, if it is in front of the eye.
    pub fn project(&self, vp: Viewport, p: Vec3) -> Option<Vec2> {
        let c = self.view_proj(vp.aspect()) * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let (x, y) = (c.x / c.w, c.y / c.w);
        Some(Vec2::new(vp.x + (x + 1.0) * 0.5 * vp.w, vp.y + (1.0 - y) * 0.5 * vp.h))
    }
}

/// What the orbit camera turns about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pivot {
    /// The bike's middle ([`Follow::pivot`]) moved by a pan, m: it follows the bike.
    Bike { offset_m: Vec3 },
    /// A point of the map picked by a double-click (or "frame all"): it stays put.
    Point(Vec3),
}

/// Where the orbit camera is: angles and distance about its pivot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// Direction from the pivot to the eye, counter-clockwise from map +x, rad.
    pub yaw_rad: f32,
    /// Elevation of the eye above the pivot's horizon, rad.
    pub pitch_rad: f32,
    pub distance_m: f32,
    pub pivot: Pivot,
    /// Vertical field of view, deg: a pan keeps the preset's it left.
    pub fov_deg: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            yaw_rad: std::f32::consts::PI,
            pitch_rad: 0.4,
            distance_m: 7.0,
            pivot: Pivot::Bike { offset_m: Vec3::ZERO },
            fov_deg: ORBIT.fov_deg,
        }
    }
}

impl OrbitCamera {
    /// The orbit about `pivot` whose eye is at `eye` (clamped to the orbit's
    /// bounds): the eye stays, the view turns to the pivot.
    pub fn looking_from(eye: Vec3, pivot: Pivot, follow: &Follow) -> Self {
        let mut o = Self { pivot, ..Self::default() };
        let d = eye - o.pivot_point(follow);
        let len = d.length();
        if len > 1e-6 && len.is_finite() {
            o.distance_m = len.clamp(ORBIT.min_distance_m, ORBIT.max_distance_m);
            o.pitch_rad = (d.z / len).asin().clamp(ORBIT.min_pitch_rad, ORBIT.max_pitch_rad);
            o.yaw_rad = d.y.atan2(d.x).rem_euclid(std::f32::consts::TAU);
        }
        o
    }

    /// The point turned about now.
    pub fn pivot_point(&self, follow: &Follow) -> Vec3 {
        match self.pivot {
            Pivot::Bike { offset_m } => follow.pivot() + offset_m,
            Pivot::Point(p) => p,
        }
    }

    /// Drag by (dx, dy) pixels: right turns the view about the pivot,
    /// down raises the eye.
    pub fn rotate(&mut self, dx_px: f32, dy_px: f32) {
        if !(dx_px.is_finite() && dy_px.is_finite()) {
            return;
        }
        self.yaw_rad = (self.yaw_rad - dx_px * ORBIT.rad_per_px).rem_euclid(std::f32::consts::TAU);
        self.pitch_rad = (self.pitch_rad + dy_px * ORBIT.rad_per_px).clamp(ORBIT.min_pitch_rad, ORBIT.max_pitch_rad);
    }

    /// Moves the pivot by `by` (map frame, m), within [`ORBIT`]'s reach of
    /// the bike when it follows the bike.
    pub fn shift(&mut self, by: Vec3) {
        if !by.is_finite() {
            return;
        }
        match &mut self.pivot {
            Pivot::Bike { offset_m } => *offset_m = (*offset_m + by).clamp_length_max(ORBIT.max_pan_m),
            Pivot::Point(p) => *p += by,
        }
    }

    /// Zooms toward the pivot: a factor below 1 comes closer.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance_m = (self.distance_m * factor).clamp(ORBIT.min_distance_m, ORBIT.max_distance_m);
        }
    }

    pub fn pose(&self, follow: &Follow) -> CameraPose {
        let target = self.pivot_point(follow);
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        let mut eye = target + Vec3::new(cy * cp, sy * cp, sp) * self.distance_m;
        if follow.drop_m > 0.0 && matches!(self.pivot, Pivot::Bike { .. }) {
            // Following a bike into the canyon: the eye stays above the runway.
            eye.z = eye.z.max(follow.base.z + ORBIT.min_eye_above_runway_m);
        }
        CameraPose { eye, target, fov_deg: self.fov_deg }
    }
}

/// Eye, target and field of view of a preset; the eye is placed from the
/// runway the bike is on and the target drops with a falling bike, so the
/// camera looks down at a fall instead of diving after it.
pub fn preset_pose(mode: CameraMode, follow: &Follow) -> CameraPose {
    let fwd = follow.forward();
    let left = -follow.right();
    let base = follow.base;
    let down = Vec3::Z * follow.drop_m;
    // In a fall the aim follows the drawn bike down (dropped 3 m or more,
    // the road 5 m ahead lowered by the drop is above the bike's image),
    // and the eye moves, at its height, to the side the bike falls to.
    let aim = (follow.drop_m / ORBIT.fall_aim_drop_m).clamp(0.0, 1.0);
    let fall_dir = follow.right() * follow.fall_side;
    let aside = fall_dir * ORBIT.fall_eye_side_m * aim;
    let (eye, target, fov_deg) = match mode {
        CameraMode::Chase | CameraMode::Orbit => {
            (base - fwd * 5.5 + Vec3::Z * 2.4 + aside, base + fwd * 5.0 + Vec3::Z * 0.4, 55.0)
        }
        CameraMode::Side => {
            // No fall: no drop, so `aim` is 0 and the eye stays on the left.
            let from = left.lerp(fall_dir, aim);
            (base + fwd * 0.7 + from * 5.0 + Vec3::Z * 1.2, base + fwd * 0.7 + Vec3::Z * 0.6, 45.0)
        }
        CameraMode::Bird => (base - fwd * 3.0 + Vec3::Z * 11.0 + aside, base + fwd * 7.0, 55.0),
    };
    CameraPose { eye, target: (target - down).lerp(follow.pivot(), aim), fov_deg }
}

/// A transition under way: the pose it started from (relative to the
/// bike's base then, so it moves with the bike), how far along it is and
/// the clock at the last frame.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Transition {
    from_rel: CameraPose,
    done_s: f32,
    last_s: f64,
}

/// The 3D camera as the page drives it: the mode, the orbit's state, a
/// transition under way and the pose last shown (what a hand on the view
/// grabs). Times are the page's clock, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraRig {
    pub mode: CameraMode,
    pub orbit: OrbitCamera,
    transition: Option<Transition>,
    /// The pose last drawn, with the follow point it was drawn for.
    shown: Option<(CameraPose, Follow)>,
}

impl Default for CameraRig {
    fn default() -> Self {
        Self { mode: CameraMode::Chase, orbit: OrbitCamera::default(), transition: None, shown: None }
    }
}

/// 0 → 1 with zero slope at both ends.
fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

impl CameraRig {
    /// The pose the mode asks for, without a transition.
    pub fn settled(&self, follow: &Follow) -> CameraPose {
        match self.mode {
            CameraMode::Orbit => self.orbit.pose(follow),
            preset => preset_pose(preset, follow),
        }
    }

    /// The pose to draw at `now_s` (easing out of the last change), kept as
    /// the pose shown.
    pub fn pose(&mut self, follow: &Follow, now_s: f64) -> CameraPose {
        let to = self.settled(follow);
        let pose = match self.transition.as_mut() {
            Some(t) => {
                let frame_s = ((now_s - t.last_s) as f32).clamp(0.0, ORBIT.transition_frame_s);
                t.done_s += if frame_s.is_finite() { frame_s } else { ORBIT.transition_frame_s };
                t.last_s = now_s;
                let k = t.done_s / ORBIT.transition_s;
                let eased = t.from_rel.shifted(follow.base).lerp(&to, smoothstep(k));
                if k >= 1.0 {
                    self.transition = None;
                }
                eased
            }
            None => to,
        };
        self.shown = Some((pose, *follow));
        pose
    }

    /// The pose last drawn (the settled one before any frame).
    pub fn shown(&self, follow: &Follow) -> CameraPose {
        self.shown.map_or_else(|| self.settled(follow), |(p, _)| p)
    }

    /// Whether a transition is still easing.
    pub fn moving(&self) -> bool {
        self.transition.is_some()
    }

    /// Starts easing from the pose shown now to whatever the rig is set to next.
    fn ease_from_shown(&mut self, now_s: f64) {
        if let Some((pose, f)) = self.shown {
            self.transition = Some(Transition { from_rel: pose.shifted(-f.base), done_s: 0.0, last_s: now_s });
        }
    }

    /// A preset, or the orbit (which then starts from the eye shown, turning
    /// about the bike); eased from the pose shown.
    pub fn set_mode(&mut self, mode: CameraMode, follow: &Follow, now_s: f64) {
        if mode == self.mode {
            return;
        }
        self.ease_from_shown(now_s);
        if mode == CameraMode::Orbit {
            self.orbit =
                OrbitCamera::looking_from(self.shown(follow).eye, Pivot::Bike { offset_m: Vec3::ZERO }, follow);
        }
        self.mode = mode;
    }

    /// A hand on a preset takes over: the orbit starts from the eye shown,
    /// turning about the bike (eased there).
    fn enter_orbit(&mut self, follow: &Follow, now_s: f64) {
        self.set_mode(CameraMode::Orbit, follow, now_s);
    }

    /// A pan on a preset takes over exactly as shown (its eye, target and
    /// field of view; the pivot where it looked, following the bike), so
    /// the point grabbed stays under the pointer from the first move.
    fn enter_orbit_as_shown(&mut self, follow: &Follow) {
        if self.mode == CameraMode::Orbit {
            return;
        }
        let shown = self.shown(follow);
        self.orbit =
            OrbitCamera::looking_from(shown.eye, Pivot::Bike { offset_m: shown.target - follow.pivot() }, follow);
        self.orbit.fov_deg = shown.fov_deg;
        self.transition = None;
        self.mode = CameraMode::Orbit;
    }

    /// Orbit by a drag of (dx, dy) pixels.
    pub fn rotate(&mut self, dx_px: f32, dy_px: f32, follow: &Follow, now_s: f64) {
        self.enter_orbit(follow, now_s);
        self.orbit.rotate(dx_px, dy_px);
    }

    /// Zoom toward the pivot by `factor` (below 1: closer).
    pub fn zoom(&mut self, factor: f32, follow: &Follow, now_s: f64) {
        self.enter_orbit(follow, now_s);
        self.orbit.zoom(factor);
    }

    /// Pans by a drag from pixel `from` to pixel `to` of `vp`: the point
    /// of the runway's level grabbed stays under the pointer (where the
    /// pointer is above the horizon, a plane through the pivot facing the
    /// view stands in for it).
    pub fn pan(&mut self, vp: Viewport, from: Vec2, to: Vec2, follow: &Follow) {
        self.enter_orbit_as_shown(follow);
        let shown = self.shown(follow);
        let level = follow.base.z - follow.drop_m;
        let by = match (shown.hit_level(vp, from.x, from.y, level), shown.hit_level(vp, to.x, to.y, level)) {
            (Some(a), Some(b)) if (a - shown.eye).length() < ORBIT.far_m => a - b,
            _ => match (self.facing_hit(&shown, vp, from), self.facing_hit(&shown, vp, to)) {
                (Some(a), Some(b)) => a - b,
                _ => return,
            },
        };
        self.orbit.shift(by);
        // A transition under way moves with the hand too, so what is
        // shown follows the pointer exactly.
        if let Some(t) = self.transition.as_mut() {
            t.from_rel = t.from_rel.shifted(by);
        }
        if let Some((pose, _)) = self.shown.as_mut() {
            *pose = pose.shifted(by);
        }
    }

    /// Where the ray through `px` meets the plane through the pose's
    /// target that faces the eye.
    fn facing_hit(&self, pose: &CameraPose, vp: Viewport, px: Vec2) -> Option<Vec3> {
        let (o, d) = pose.ray(vp, px.x, px.y)?;
        let n = (pose.target - pose.eye).normalize_or_zero();
        let denom = d.dot(n);
        if denom.abs() < 1e-6 {
            return None;
        }
        let t = (pose.target - o).dot(n) / denom;
        (t > 0.0 && t.is_finite()).then(|| o + d * t)
    }

    /// The point of the runway's level under pixel `px` as shown.
    pub fn ground_point(&self, vp: Viewport, px: Vec2, follow: &Follow) -> Option<Vec3> {
        self.shown(follow).hit_level(vp, px.x, px.y, follow.base.z - follow.drop_m)
    }

    /// Double-click: the orbit turns about `pivot` from the eye shown now
    /// (eased).
    pub fn set_pivot(&mut self, pivot: Pivot, follow: &Follow, now_s: f64) {
        let eye = self.shown(follow).eye;
        self.ease_from_shown(now_s);
        self.mode = CameraMode::Orbit;
        self.orbit = OrbitCamera::looking_from(eye, pivot, follow);
    }

    /// "Frame all": the orbit about the middle of `min`–`max` (a map box),
    /// far enough that all of it is in view at `aspect`, from the side
    /// it is seen from now and at least [`ORBIT`]'s frame pitch; eased.
    pub fn frame_all(&mut self, min: Vec3, max: Vec3, aspect: f32, follow: &Follow, now_s: f64) {
        let shown = self.shown(follow);
        let d = shown.eye - shown.target;
        let yaw = if d.truncate().length() > 1e-4 { d.y.atan2(d.x) } else { self.orbit.yaw_rad };
        let pitch = (d.z / d.length().max(1e-6)).asin().clamp(ORBIT.frame_min_pitch_rad, ORBIT.max_pitch_rad);
        let radius = ((max - min) * 0.5).length().max(1.0);
        let half_v = (ORBIT.fov_deg.to_radians() * 0.5).tan();
        let half = half_v.min(half_v * aspect.max(0.1)).atan() * ORBIT.frame_fill;
        self.ease_from_shown(now_s);
        self.mode = CameraMode::Orbit;
        self.orbit = OrbitCamera {
            yaw_rad: yaw.rem_euclid(std::f32::consts::TAU),
            pitch_rad: pitch,
            distance_m: (radius / half.sin()).clamp(ORBIT.min_distance_m, ORBIT.max_distance_m),
            pivot: Pivot::Point((min + max) * 0.5),
            fov_deg: ORBIT.fov_deg,
        };
    }

    /// The orbit `o` as a share link gave it (eased from the pose shown),
    /// held within [`ORBIT`]'s bounds: distance, pitch, field of view and,
    /// for a pivot on the bike, its offset. `false`, and nothing changes,
    /// when a value is not finite.
    pub fn set_orbit(&mut self, o: OrbitCamera, now_s: f64) -> bool {
        let pivot_ok = match o.pivot {
            Pivot::Bike { offset_m } => offset_m.is_finite(),
            Pivot::Point(p) => p.is_finite(),
        };
        if !(pivot_ok
            && o.yaw_rad.is_finite()
            && o.pitch_rad.is_finite()
            && o.distance_m.is_finite()
            && o.fov_deg.is_finite())
        {
            return false;
        }
        self.ease_from_shown(now_s);
        self.mode = CameraMode::Orbit;
        self.orbit = OrbitCamera {
            yaw_rad: o.yaw_rad.rem_euclid(std::f32::consts::TAU),
            pitch_rad: o.pitch_rad.clamp(ORBIT.min_pitch_rad, ORBIT.max_pitch_rad),
            distance_m: o.distance_m.clamp(ORBIT.min_distance_m, ORBIT.max_distance_m),
            pivot: match o.pivot {
                Pivot::Bike { offset_m } => Pivot::Bike { offset_m: offset_m.clamp_length_max(ORBIT.max_pan_m) },
                point => point,
            },
            fov_deg: o.fov_deg.clamp(ORBIT.min_fov_deg, ORBIT.max_fov_deg),
        };
        true
    }

    /// "Reset view": back to the chase camera and a fresh orbit; eased.
    pub fn reset(&mut self, now_s: f64) {
        self.ease_from_shown(now_s);
        self.mode = CameraMode::Chase;
        self.orbit = OrbitCamera::default();
    }
}

/// Which views share the canvas.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// 3D view above, top view below.
    Split,
    /// Only the 3D view.
    ThreeD,
    /// Only the top view.
    Top,
}

impl Layout {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "split" => Some(Self::Split),
            "3d" => Some(Self::ThreeD),
            "top" => Some(Self::Top),
            _ => None,
        }
    }
}

/// A rectangle of the canvas, pixels from the top left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    pub x: f32,
    pub y: f32,
    pub w: f32,
    pub h: f32,
}

impl Viewport {
    pub fn contains(&self, px: f32, py: f32) -> bool {
        px >= self.x && px < self.x + self.w && py >= self.y && py < self.y + self.h
    }

    pub fn aspect(&self) -> f32 {
        self.w / self.h.max(1.0)
    }

    /// Normalised device coordinates of canvas pixel (px, py): x right, y up, ±1 at the edges.
    pub fn ndc(&self, px: f32, py: f32) -> (f32, f32) {
        ((px - self.x) / self.w.max(1.0) * 2.0 - 1.0, 1.0 - (py - self.y) / self.h.max(1.0) * 2.0)
    }
}

/// The two viewports of a layout on a `width` × `height` canvas; either may
/// be absent.
pub fn viewports(layout: Layout, width: f32, height: f32) -> (Option<Viewport>, Option<Viewport>) {
    let full = Viewport { x: 0.0, y: 0.0, w: width, h: height };
    match layout {
        Layout::ThreeD => (Some(full), None),
        Layout::Top => (None, Some(full)),
        Layout::Split => {
            let top_h = (height * TOP.split_share).round();
            (
                Some(Viewport { x: 0.0, y: 0.0, w: width, h: height - top_h }),
                Some(Viewport { x: 0.0, y: height - top_h, w: width, h: top_h }),
            )
        }
    }
}

/// Whether canvas pixel `px` is on the bike drawn with `pose` in `vp`:
/// within `reach_px` of the outline through its wheel centres and frame.
pub fn bike_under(pose: &CameraPose, vp: Viewport, snap: &Snapshot, px: Vec2, reach_px: f32) -> bool {
    let bike = &snap.bike;
    let points = [
        bike.rear_wheel_centre,
        bike.front_wheel_centre,
        bike.rear_frame_com,
        bike.steer_axis_point,
        bike.front_frame_com,
    ];
    let on_screen: Vec<Vec2> = points.iter().filter_map(|&p| pose.project(vp, p)).collect();
    // Near any segment between two of the drawn points (the bike's outline).
    on_screen.iter().enumerate().any(|(i, &a)| {
        on_screen[i + 1..].iter().any(|&b| {
            let ab = b - a;
            let t = ((px - a).dot(ab) / ab.length_squared().max(1e-6)).clamp(0.0, 1.0);
            (a + ab * t - px).length() <= reach_px
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::env::{Env, EnvParams, Scenario};
    use sttw_core::terrain::builtin;

    fn snapshot() -> Snapshot {
        let terrain = builtin("training").unwrap();
        let clear = crate::snapshot::unoccluded(&terrain);
        let mut env = Env::new(terrain, EnvParams::default(), Scenario::None).unwrap();
        let (obs, _) = env.reset(0);
        Snapshot::capture(&env, &obs.grid, &clear)
    }

    const VP: Viewport = Viewport { x: 0.0, y: 0.0, w: 1200.0, h: 500.0 };

    fn inside(pose: &CameraPose, p: Vec3) -> bool {
        let c = pose.view_proj(VP.aspect()) * p.extend(1.0);
        c.w > ORBIT.near_m && (c.x / c.w).abs() <= 1.0 && (c.y / c.w).abs() <= 1.0 && (0.0..=1.0).contains(&(c.z / c.w))
    }

    /// Draws frames 1/60 s apart from `t_s` until no transition eases;
    /// the pose then.
    fn settle(rig: &mut CameraRig, f: &Follow, t_s: f64) -> CameraPose {
        for k in 0..600 {
            let pose = rig.pose(f, t_s + k as f64 / 60.0);
            if !rig.moving() {
                return pose;
            }
        }
        panic!("still easing after 10 s");
    }

    fn bike_points(snap: &Snapshot) -> Vec<Vec3> {
        let b = &snap.bike;
        let r = b.rear_radius_m;
        vec![
            b.rear_contact,
            b.front_contact,
            b.rear_wheel_centre + Vec3::Z * r,
            b.front_wheel_centre + Vec3::Z * r,
            b.rear_wheel_centre - b.rear_axes[0] * r,
            b.front_wheel_centre + b.front_axes[0] * r,
            b.rear_frame_com,
            b.steer_axis_point,
        ]
    }

    #[test]
    fn leaving_a_preset_eases_from_where_it_looked_and_the_orbit_turns_about_the_bike() {
        let snap = snapshot();
        let f = Follow::of(&snap, None);
        let mut rig = CameraRig::default();
        let chase = rig.pose(&f, 0.0);
        assert_eq!(chase, preset_pose(CameraMode::Chase, &f));
        rig.rotate(100.0, 0.0, &f, 1.0);
        // The first frame after the hand takes over shows what the chase showed.
        let first = rig.pose(&f, 1.0);
        assert!((first.eye - chase.eye).length() < 1e-4 && (first.target - chase.target).length() < 1e-4);
        // At 60 frames a second it eases over the transition's time, no
        // frame moving the view more than a fifth of the way.
        let end = rig.orbit.pose(&f);
        let mut last = first;
        let mut frames = 0;
        while rig.moving() {
            frames += 1;
            let now = rig.pose(&f, 1.0 + frames as f64 / 60.0);
            assert!((now.target - last.target).length() < 0.2 * (end.target - chase.target).length());
            last = now;
        }
        let want = (ORBIT.transition_s * 60.0).round() as usize;
        assert!((want - 1..=want + 1).contains(&frames), "{frames} frames");
        assert_eq!(last, end);
        // At 2 frames a second each frame still goes at most
        // `transition_frame_s` along: some 9 frames, not one jump.
        rig.set_mode(CameraMode::Side, &f, 10.0);
        let slow = (ORBIT.transition_s / ORBIT.transition_frame_s).round() as usize;
        for k in 1..slow {
            rig.pose(&f, 10.0 + k as f64 * 0.5);
            assert!(rig.moving(), "after {k} slow frames");
        }
        rig.pose(&f, 10.0 + slow as f64 * 0.5);
        rig.pose(&f, 10.0 + (slow + 1) as f64 * 0.5);
        assert!(!rig.moving(), "{slow} slow frames");
        rig.set_mode(CameraMode::Orbit, &f, 20.0);
        rig.orbit = OrbitCamera::looking_from(chase.eye, Pivot::Bike { offset_m: Vec3::ZERO }, &f);
        rig.rotate(100.0, 0.0, &f, 20.0);
        let end = rig.orbit.pose(&f);
        // It turns about the bike's middle, 0.8 rad for 100 px.
        assert!((end.target - f.pivot()).length() < 1e-5);
        let yaw0 = (chase.eye - f.pivot()).truncate();
        let turned = yaw0.y.atan2(yaw0.x) - rig.orbit.yaw_rad;
        assert!((turned.rem_euclid(std::f32::consts::TAU) - 0.8).abs() < 1e-3, "{turned}");
        // Bad input changes nothing.
        let o = rig.orbit;
        rig.rotate(f32::NAN, 0.0, &f, 2.0);
        rig.zoom(f32::INFINITY, &f, 2.0);
        rig.zoom(-1.0, &f, 2.0);
        assert_eq!(rig.orbit, o);
    }

    #[test]
    fn a_linked_orbit_comes_back_as_it_was_read_and_is_held_in_bounds() {
        let snap = snapshot();
        let f = Follow::of(&snap, None);
        let mut rig = CameraRig::default();
        rig.pose(&f, 0.0);
        rig.rotate(80.0, -30.0, &f, 0.0);
        rig.pan(VP, Vec2::new(700.0, 380.0), Vec2::new(640.0, 360.0), &f);
        let read = rig.orbit;
        // What a link carries, set on a fresh rig: the same orbit, the same pose once eased.
        let mut other = CameraRig::default();
        other.pose(&f, 0.0);
        assert!(other.set_orbit(read, 0.0));
        assert_eq!(other.mode, CameraMode::Orbit);
        assert_eq!(other.orbit, read);
        let settled = settle(&mut other, &f, 0.0);
        assert!((settled.eye - read.pose(&f).eye).length() < 1e-4);
        // Out of bounds: held within them; not finite: refused, nothing changes.
        let wild = OrbitCamera {
            yaw_rad: -1.0,
            pitch_rad: 9.0,
            distance_m: 1e9,
            pivot: Pivot::Bike { offset_m: Vec3::X * 1e6 },
            fov_deg: 500.0,
        };
        assert!(other.set_orbit(wild, 20.0));
        let held = other.orbit;
        assert!((0.0..std::f32::consts::TAU).contains(&held.yaw_rad));
        assert_eq!(
            (held.pitch_rad, held.distance_m, held.fov_deg),
            (ORBIT.max_pitch_rad, ORBIT.max_distance_m, ORBIT.max_fov_deg)
        );
        assert!(matches!(held.pivot, Pivot::Bike { offset_m } if (offset_m.length() - ORBIT.max_pan_m).abs() < 1e-2));
        for bad in [
            OrbitCamera { distance_m: f32::NAN, ..read },
            OrbitCamera { pivot: Pivot::Point(Vec3::new(0.0, f32::INFINITY, 0.0)), ..read },
        ] {
            assert!(!other.set_orbit(bad, 21.0));
            assert_eq!(other.orbit, held);
        }
    }

    #[test]
    fn zoomed_all_the_way_in_the_whole_bike_is_in_view_from_every_side() {
        let snap = snapshot();
        let f = Follow::of(&snap, None);
        let mut rig = CameraRig::default();
        rig.zoom(1e-6, &f, 0.0);
        assert_eq!(rig.orbit.distance_m, ORBIT.min_distance_m);
        for k in 0..24 {
            for pitch in [ORBIT.min_pitch_rad, 0.4, 1.0, ORBIT.max_pitch_rad] {
                rig.orbit.yaw_rad = k as f32 * std::f32::consts::TAU / 24.0;
                rig.orbit.pitch_rad = pitch;
                let pose = rig.orbit.pose(&f);
                for p in bike_points(&snap) {
                    assert!(inside(&pose, p), "yaw {} pitch {pitch}: {p} clipped", rig.orbit.yaw_rad);
                }
            }
        }
    }

    #[test]
    fn a_pan_keeps_the_grabbed_point_under_the_pointer() {
        let snap = snapshot();
        let f = Follow::of(&snap, None);
        for mode in [CameraMode::Orbit, CameraMode::Chase] {
            let mut rig = CameraRig { mode, ..CameraRig::default() };
            rig.pose(&f, 0.0);
            let from = Vec2::new(700.0, 380.0);
            let grabbed = rig.ground_point(VP, from, &f).unwrap();
            // A drag right and up, in steps, as pointer moves come.
            let mut at = from;
            for step in [Vec2::new(40.0, -10.0), Vec2::new(60.0, -15.0), Vec2::new(-20.0, 5.0)] {
                rig.pan(VP, at, at + step, &f);
                at += step;
            }
            let shown = rig.shown(&f);
            let under = shown.project(VP, grabbed).unwrap();
            assert!((under - at).length() < 0.5, "{mode:?}: grabbed point drawn at {under}, pointer at {at}");
            // And drawn on later frames it is still there.
            let drawn = settle(&mut rig, &f, 0.2);
            assert!((drawn.project(VP, grabbed).unwrap() - at).length() < 0.5, "{mode:?}");
        }
    }

    #[test]
    fn a_picked_pivot_stays_put_and_frame_all_shows_the_whole_box() {
        let snap = snapshot();
        let f = Follow::of(&snap, None);
        let mut rig = CameraRig::default();
        rig.pose(&f, 0.0);
        let p = rig.ground_point(VP, Vec2::new(800.0, 300.0), &f).unwrap();
        let eye = rig.shown(&f).eye;
        rig.set_pivot(Pivot::Point(p), &f, 0.0);
        let settled = settle(&mut rig, &f, 5.0);
        assert!(
            (settled.target - p).length() < 1e-4 && (settled.eye - eye).length() < 1e-3,
            "the eye stays, the view turns"
        );
        // The bike drives on: the pivot does not follow it.
        let ahead = Follow { base: f.base + Vec3::X * 10.0, centre: f.centre + Vec3::X * 10.0, ..f };
        assert!((rig.pose(&ahead, 6.0).target - p).length() < 1e-4);
        let (min, max) = (Vec3::new(-2.0, -3.0, 0.0), Vec3::new(100.0, 3.0, 3.0));
        rig.frame_all(min, max, VP.aspect(), &f, 6.0);
        let all = settle(&mut rig, &f, 9.0);
        for x in [min.x, max.x] {
            for y in [min.y, max.y] {
                for z in [min.z, max.z] {
                    assert!(inside(&all, Vec3::new(x, y, z)), "corner ({x}, {y}, {z}) out of view");
                }
            }
        }
        rig.reset(9.0);
        assert_eq!(settle(&mut rig, &f, 20.0), preset_pose(CameraMode::Chase, &f));
    }

    #[test]
    fn after_a_fall_the_camera_stays_above_the_runway_and_looks_down_at_the_bike() {
        let snap = snapshot();
        // A fall drops the drawn bike to the canyon floor: at 8 m the chase
        // preset's old aim (the road ahead, lowered) left it below the frame.
        for (fall, mode) in [3.0, 8.0].into_iter().flat_map(|drop_m| {
            [CameraMode::Chase, CameraMode::Side, CameraMode::Bird, CameraMode::Orbit]
                .map(|mode| (FallPose { lean_rad: 1.45, drop_m }, mode))
        }) {
            // The bike left the 1 m road over its right edge: its contacts
            // 0.6 m right of the road's middle, where it lies 3 or 8 m down.
            let over = Follow::of(&snap, None).right() * 0.6;
            let fallen = snap.fallen(0.0, fall);
            let up = Follow::of(&snap, None);
            let down = Follow::of(&snap, Some(fall));
            let (up, down) = (
                Follow { base: up.base + over, centre: up.centre + over, ..up },
                Follow { base: down.base + over, centre: down.centre + over, ..down },
            );
            let com = fallen.bike.rear_frame_com + over;
            let rig = CameraRig { mode, ..CameraRig::default() };
            let (before, after) = (rig.settled(&up), rig.settled(&down));
            assert!(
                after.eye.z >= up.base.z + ORBIT.min_eye_above_runway_m - 1e-4,
                "{mode:?}: the eye went down to {}",
                after.eye.z
            );
            if mode != CameraMode::Orbit {
                assert!((after.eye.z - before.eye.z).abs() < 1e-4, "{mode:?}: the preset's eye keeps its height");
                let moved = (after.eye - before.eye).dot(up.right());
                assert!(moved >= 0.0, "{mode:?}: the eye moves toward the fall's side, not away ({moved} m)");
            }
            assert!(inside(&after, com), "{mode:?}: the fallen bike is in view");
            // The runway (1 m wide, its top at the road's height, solid to the
            // floor) does not hide it: no point of the sight line is inside it.
            if mode != CameraMode::Orbit {
                let road = |p: Vec3| (p - (up.base - over)).dot(up.right()).abs() < 0.5 && p.z < up.base.z;
                let hidden = (1..100).map(|k| after.eye.lerp(com, k as f32 / 100.0)).find(|&p| road(p));
                assert!(hidden.is_none(), "{mode:?}: the runway hides the bike from the eye at {hidden:?}");
            }
        }
    }

    #[test]
    fn a_press_on_the_drawn_bike_grabs_it_and_one_beside_it_does_not() {
        let snap = snapshot();
        let f = Follow::of(&snap, None);
        let pose = preset_pose(CameraMode::Chase, &f);
        let com = pose.project(VP, snap.bike.rear_frame_com).unwrap();
        assert!(bike_under(&pose, VP, &snap, com, 12.0));
        assert!(!bike_under(&pose, VP, &snap, com + Vec2::new(300.0, 0.0), 12.0));
    }
}
