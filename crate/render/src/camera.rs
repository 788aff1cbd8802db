//! Cameras: the 3D views that follow the bike, and the top view of the
//! whole terrain (which the page also uses to turn clicks into map points).

use super::snapshot::Snapshot;
use glam::{Mat4, Vec2, Vec3};
use sttw_core::terrain::Terrain;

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
    /// wheel or pinch to zoom) around a point that follows the bike.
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

/// Bounds and rates of the orbit camera, in one place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitParams {
    /// Turn per pixel dragged, rad.
    pub rad_per_px: f32,
    /// Pitch range: from just above the horizon to straight down, rad.
    pub min_pitch_rad: f32,
    pub max_pitch_rad: f32,
    /// Distance range from the target, m: close enough to see the wheels,
    /// far enough to see a whole 100 m runway.
    pub min_distance_m: f32,
    pub max_distance_m: f32,
    /// Pan per pixel, as a share of the distance (so a drag moves the view
    /// as far at any zoom).
    pub pan_per_px: f32,
    /// Farthest the target may be panned from the bike, m.
    pub max_pan_m: f32,
    pub fov_deg: f32,
}

pub const ORBIT: OrbitParams = OrbitParams {
    rad_per_px: 0.008,
    min_pitch_rad: 0.03,
    max_pitch_rad: 1.55,
    min_distance_m: 1.5,
    max_distance_m: 250.0,
    pan_per_px: 0.0015,
    max_pan_m: 500.0,
    fov_deg: 50.0,
};

/// Where the orbit camera is: angles and distance about a target that is
/// the bike's rear contact plus `pan_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// Direction from the target to the eye, counter-clockwise from map +x, rad.
    pub yaw_rad: f32,
    /// Elevation of the eye above the target's horizon, rad.
    pub pitch_rad: f32,
    pub distance_m: f32,
    pub pan_m: Vec3,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self { yaw_rad: std::f32::consts::PI, pitch_rad: 0.4, distance_m: 7.0, pan_m: Vec3::ZERO }
    }
}

impl OrbitCamera {
    /// The orbit that sees what preset `mode` sees now (so switching to
    /// the orbit by dragging does not jump).
    pub fn from_view(mode: CameraMode, snap: &Snapshot) -> Self {
        let (eye, target, _) = preset_eye_target(mode, snap);
        let d = eye - target;
        let distance_m = d.length().clamp(ORBIT.min_distance_m, ORBIT.max_distance_m);
        let pitch_rad = (d.z / d.length().max(1e-6)).asin().clamp(ORBIT.min_pitch_rad, ORBIT.max_pitch_rad);
        Self { yaw_rad: d.y.atan2(d.x), pitch_rad, distance_m, pan_m: target - snap.bike.rear_contact }
    }

    /// Drag by (dx, dy) pixels: right turns the view about the target,
    /// down raises the eye.
    pub fn rotate(&mut self, dx_px: f32, dy_px: f32) {
        if !(dx_px.is_finite() && dy_px.is_finite()) {
            return;
        }
        self.yaw_rad = (self.yaw_rad - dx_px * ORBIT.rad_per_px).rem_euclid(std::f32::consts::TAU);
        self.pitch_rad = (self.pitch_rad + dy_px * ORBIT.rad_per_px).clamp(ORBIT.min_pitch_rad, ORBIT.max_pitch_rad);
    }

    /// Moves the target by (dx, dy) pixels in the view's plane.
    pub fn pan(&mut self, dx_px: f32, dy_px: f32) {
        if !(dx_px.is_finite() && dy_px.is_finite()) {
            return;
        }
        let (s, c) = self.yaw_rad.sin_cos();
        // The eye looks along −(c, s); screen right is (s, −c) on the ground.
        let right = Vec3::new(s, -c, 0.0);
        let away = Vec3::new(-c, -s, 0.0);
        let k = self.distance_m * ORBIT.pan_per_px;
        self.pan_m += (-right * dx_px + away * dy_px) * k;
        if self.pan_m.length() > ORBIT.max_pan_m {
            self.pan_m = self.pan_m.normalize() * ORBIT.max_pan_m;
        }
    }

    /// Zooms: a factor below 1 comes closer.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance_m = (self.distance_m * factor).clamp(ORBIT.min_distance_m, ORBIT.max_distance_m);
        }
    }

    pub fn eye_target(&self, snap: &Snapshot) -> (Vec3, Vec3) {
        let target = snap.bike.rear_contact + self.pan_m;
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        (target + Vec3::new(cy * cp, sy * cp, sp) * self.distance_m, target)
    }
}

/// Eye, target and field of view (deg) of a preset camera.
fn preset_eye_target(mode: CameraMode, snap: &Snapshot) -> (Vec3, Vec3, f32) {
    let h = snap.heading_rad;
    let fwd = Vec3::new(h.cos(), h.sin(), 0.0);
    let left = Vec3::new(-h.sin(), h.cos(), 0.0);
    let base = snap.bike.rear_contact;
    match mode {
        CameraMode::Chase | CameraMode::Orbit => {
            (base - fwd * 5.5 + Vec3::Z * 2.4, base + fwd * 5.0 + Vec3::Z * 0.4, 55f32)
        }
        CameraMode::Side => (base + fwd * 0.7 + left * 5.0 + Vec3::Z * 1.2, base + fwd * 0.7 + Vec3::Z * 0.6, 45f32),
        CameraMode::Bird => (base - fwd * 3.0 + Vec3::Z * 11.0, base + fwd * 7.0, 55f32),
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
}

/// The two viewports of a layout on a `width` × `height` canvas; either may
/// be absent.
pub fn viewports(layout: Layout, width: f32, height: f32) -> (Option<Viewport>, Option<Viewport>) {
    let full = Viewport { x: 0.0, y: 0.0, w: width, h: height };
    match layout {
        Layout::ThreeD => (Some(full), None),
        Layout::Top => (None, Some(full)),
        Layout::Split => {
            let top_h = (height * 0.32).round();
            (
                Some(Viewport { x: 0.0, y: 0.0, w: width, h: height - top_h }),
                Some(Viewport { x: 0.0, y: height - top_h, w: width, h: top_h }),
            )
        }
    }
}

/// View-projection of the 3D view: a preset, or the orbit camera `orbit`.
pub fn chase_view_proj(mode: CameraMode, orbit: &OrbitCamera, snap: &Snapshot, aspect: f32) -> Mat4 {
    let (eye, target, fov) = match mode {
        CameraMode::Orbit => {
            let (eye, target) = orbit.eye_target(snap);
            (eye, target, ORBIT.fov_deg)
        }
        preset => preset_eye_target(preset, snap),
    };
    let proj = Mat4::perspective_rh(fov.to_radians(), aspect.max(0.1), 0.1, 800.0);
    proj * Mat4::look_at_rh(eye, target, Vec3::Z)
}

/// The map box of a terrain's runway and obstacles, (min, max).
pub fn terrain_box(terrain: &Terrain) -> (Vec2, Vec2) {
    let b = terrain.bounds();
    (Vec2::new(b.min.x as f32, b.min.y as f32), Vec2::new(b.max.x as f32, b.max.y as f32))
}

/// The top view: the whole terrain, map x to the right, map y (left) up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopView {
    /// Map point at the viewport's centre.
    pub centre: Vec2,
    /// Half extents shown (m).
    pub half: Vec2,
    pub viewport: Viewport,
    /// Height the camera looks down from (m).
    pub eye_z: f32,
}

impl TopView {
    /// Fits `terrain` into `viewport` keeping the aspect; `zoom` ≥ 1
    /// magnifies about `focus` (a map point) when given.
    pub fn fit(terrain: &Terrain, viewport: Viewport, zoom: f32, focus: Option<Vec2>) -> Self {
        let (min, max) = terrain_box(terrain);
        Self::fit_box(min, max, terrain.max_surface_z_m() as f32, viewport, zoom, focus)
    }

    /// [`TopView::fit`] for a given map box (`min`, `max`): the page holds
    /// the box of the terrain as it was before an edit, so adding an item
    /// does not move the view.
    pub fn fit_box(
        min: Vec2,
        max: Vec2,
        max_surface_z_m: f32,
        viewport: Viewport,
        zoom: f32,
        focus: Option<Vec2>,
    ) -> Self {
        let mut centre = (min + max) * 0.5;
        let mut half = (max - min) * 0.5 + Vec2::splat(1.5);
        let aspect = viewport.w / viewport.h.max(1.0);
        if half.x / half.y > aspect {
            half.y = half.x / aspect;
        } else {
            half.x = half.y * aspect;
        }
        let zoom = zoom.max(1.0);
        if zoom > 1.0 {
            half /= zoom;
            if let Some(f) = focus {
                centre = f;
            }
        }
        Self { centre, half, viewport, eye_z: max_surface_z_m + 50.0 }
    }

    pub fn view_proj(&self) -> Mat4 {
        let eye = Vec3::new(self.centre.x, self.centre.y, self.eye_z);
        let proj = Mat4::orthographic_rh(-self.half.x, self.half.x, -self.half.y, self.half.y, 1.0, self.eye_z + 200.0);
        proj * Mat4::look_at_rh(eye, Vec3::new(self.centre.x, self.centre.y, 0.0), Vec3::Y)
    }

    /// The map point under canvas pixel (px, py), if inside the view.
    pub fn map_point(&self, px: f32, py: f32) -> Option<Vec2> {
        let vp = self.viewport;
        if !vp.contains(px, py) {
            return None;
        }
        let u = (px - vp.x) / vp.w * 2.0 - 1.0;
        let v = 1.0 - (py - vp.y) / vp.h * 2.0;
        Some(self.centre + Vec2::new(u * self.half.x, v * self.half.y))
    }

    /// Metres per canvas pixel.
    pub fn m_per_px(&self) -> f32 {
        2.0 * self.half.x / self.viewport.w.max(1.0)
    }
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

    #[test]
    fn the_orbit_starts_where_the_preset_looked_and_moves_as_dragged() {
        let snap = snapshot();
        let mut orbit = OrbitCamera::from_view(CameraMode::Chase, &snap);
        let chase = chase_view_proj(CameraMode::Chase, &orbit, &snap, 1.5);
        let same = chase_view_proj(CameraMode::Orbit, &orbit, &snap, 1.5);
        // The same eye and target (the field of view differs: compare the
        // projection of the target, the view's centre).
        let (eye, target) = orbit.eye_target(&snap);
        let (pe, pt, _) = preset_eye_target(CameraMode::Chase, &snap);
        assert!((eye - pe).length() < 1e-3 && (target - pt).length() < 1e-3, "{eye} {pe}");
        for m in [chase, same] {
            let c = m * target.extend(1.0);
            assert!((c.x / c.w).abs() < 1e-4 && (c.y / c.w).abs() < 1e-4);
        }
        let yaw0 = orbit.yaw_rad;
        orbit.rotate(100.0, 0.0);
        assert!(((yaw0 - orbit.yaw_rad).rem_euclid(std::f32::consts::TAU) - 0.8).abs() < 1e-4);
        orbit.rotate(0.0, 1e6);
        assert_eq!(orbit.pitch_rad, ORBIT.max_pitch_rad);
        let d0 = orbit.distance_m;
        orbit.zoom(0.5);
        assert!((orbit.distance_m - 0.5 * d0).abs() < 1e-4);
        orbit.zoom(1e-9);
        assert_eq!(orbit.distance_m, ORBIT.min_distance_m);
        orbit.zoom(f32::NAN);
        orbit.rotate(f32::INFINITY, 0.0);
        assert!(orbit.yaw_rad.is_finite() && orbit.distance_m == ORBIT.min_distance_m);
        // A pan moves the target, not the bike.
        let before = orbit.eye_target(&snap).1;
        orbit.pan(50.0, 0.0);
        assert!((orbit.eye_target(&snap).1 - before).length() > 0.0);
    }

    #[test]
    fn top_view_maps_the_viewport_centre_to_the_terrain_centre() {
        let t = builtin("training").unwrap();
        let vp = Viewport { x: 0.0, y: 100.0, w: 800.0, h: 200.0 };
        let top = TopView::fit(&t, vp, 1.0, None);
        let c = top.map_point(400.0, 200.0).unwrap();
        assert!((c - top.centre).length() < 1e-4);
        // Up on screen is map +y (left).
        assert!(top.map_point(400.0, 110.0).unwrap().y > c.y);
        assert!(top.map_point(400.0, 50.0).is_none());
        // The projection agrees with the inverse.
        let p = top.map_point(600.0, 150.0).unwrap();
        let clip = top.view_proj() * glam::Vec4::new(p.x, p.y, 3.0, 1.0);
        assert!((clip.x / clip.w - 0.5).abs() < 1e-4 && (clip.y / clip.w - 0.5).abs() < 1e-4);
    }
}
