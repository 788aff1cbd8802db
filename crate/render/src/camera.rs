//! Cameras: the 3D views that follow the bike, and the top view of the
//! whole terrain (which the page also uses to turn clicks into map points).

use super::snapshot::Snapshot;
use sttw_core::terrain::Terrain;
use glam::{Mat4, Vec2, Vec3};

/// How the 3D view follows the bike.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraMode {
    /// Behind and above the bike, looking down the road.
    Chase,
    /// Beside the bike (on its left), to watch it lean and steer.
    Side,
    /// High above and behind, looking ahead at the sensor grid.
    Bird,
}

impl CameraMode {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "chase" => Some(Self::Chase),
            "side" => Some(Self::Side),
            "bird" => Some(Self::Bird),
            _ => None,
        }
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

/// View-projection of the 3D view.
pub fn chase_view_proj(mode: CameraMode, snap: &Snapshot, aspect: f32) -> Mat4 {
    let h = snap.heading_rad;
    let fwd = Vec3::new(h.cos(), h.sin(), 0.0);
    let left = Vec3::new(-h.sin(), h.cos(), 0.0);
    let base = snap.bike.rear_contact;
    let (eye, target, fov) = match mode {
        CameraMode::Chase => (base - fwd * 5.5 + Vec3::Z * 2.4, base + fwd * 5.0 + Vec3::Z * 0.4, 55f32),
        CameraMode::Side => (base + fwd * 0.7 + left * 5.0 + Vec3::Z * 1.2, base + fwd * 0.7 + Vec3::Z * 0.6, 45f32),
        CameraMode::Bird => (base - fwd * 3.0 + Vec3::Z * 11.0, base + fwd * 7.0, 55f32),
    };
    let proj = Mat4::perspective_rh(fov.to_radians(), aspect.max(0.1), 0.1, 800.0);
    proj * Mat4::look_at_rh(eye, target, Vec3::Z)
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
        let b = terrain.bounds();
        let (min, max) = (Vec2::new(b.min.x as f32, b.min.y as f32), Vec2::new(b.max.x as f32, b.max.y as f32));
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
        Self { centre, half, viewport, eye_z: terrain.max_surface_z_m() as f32 + 50.0 }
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
    use sttw_core::terrain::builtin;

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
