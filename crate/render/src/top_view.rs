//! The top view: the terrain seen from above, map x to the right, map y
//! (left) up. It fits the whole terrain, and the hand moves it: a drag on
//! empty space pans it, the wheel or a pinch zooms about the pointer, at any
//! place along the runway. The page also turns clicks into map points with
//! it ([`TopView::map_point`]).

use super::camera::Viewport;
use glam::{Mat4, Vec2, Vec3};
use sttw_core::terrain::Terrain;

/// The top view's bounds, in one place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopParams {
    /// Share of the canvas' height the top view takes in the split layout.
    pub split_share: f32,
    /// Margin around the terrain's box when it is fitted, m.
    pub margin_m: f32,
    /// Magnification range (1: the whole terrain fits).
    pub min_zoom: f32,
    pub max_zoom: f32,
    /// Height of the eye above the highest surface, m.
    pub eye_above_m: f32,
    /// A pan stops where the terrain's box still covers this share of the
    /// view's width (or height).
    pub keep_share: f32,
}

pub const TOP: TopParams =
    TopParams { split_share: 0.32, margin_m: 1.5, min_zoom: 1.0, max_zoom: 50.0, eye_above_m: 50.0, keep_share: 0.1 };

/// The map box of a terrain's runway and obstacles, (min, max).
pub fn terrain_box(terrain: &Terrain) -> (Vec2, Vec2) {
    let b = terrain.bounds();
    (Vec2::new(b.min.x as f32, b.min.y as f32), Vec2::new(b.max.x as f32, b.max.y as f32))
}

/// Where the hand has put the top view: its magnification and, once it
/// has been panned or zoomed about a point, the map point at its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopPan {
    /// 1: the whole terrain fits.
    pub zoom: f32,
    /// The map point at the view's centre; `None`: the terrain's middle at
    /// zoom 1, the bike when magnified by the zoom control alone.
    pub centre: Option<Vec2>,
}

impl Default for TopPan {
    fn default() -> Self {
        Self { zoom: TOP.min_zoom, centre: None }
    }
}

impl TopPan {
    /// Sets the magnification (the zoom control), about the view's centre.
    pub fn set_zoom(&mut self, zoom: f32) {
        if zoom.is_finite() {
            self.zoom = zoom.clamp(TOP.min_zoom, TOP.max_zoom);
        }
    }

    /// A drag from canvas pixel `from` to `to` in `view` (the view as
    /// drawn): the map point grabbed stays under the pointer.
    pub fn pan(&mut self, view: &TopView, from: Vec2, to: Vec2) {
        let by = view.map_point_anywhere(from.x, from.y) - view.map_point_anywhere(to.x, to.y);
        if by.is_finite() {
            self.centre = Some(view.centre + by);
        }
    }

    /// Zooms by `factor` (above 1: closer) about canvas pixel `at` of
    /// `view`: the map point there stays under it. Zoomed out to 1 the
    /// whole terrain fits again.
    pub fn zoom_at(&mut self, view: &TopView, factor: f32, at: Vec2) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let zoom = (self.zoom * factor).clamp(TOP.min_zoom, TOP.max_zoom);
        if zoom <= TOP.min_zoom {
            *self = Self::default();
            return;
        }
        let p = view.map_point_anywhere(at.x, at.y);
        let shrink = self.zoom / zoom;
        self.centre = Some(p + (view.centre - p) * shrink);
        self.zoom = zoom;
    }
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
        let mut half = (max - min) * 0.5 + Vec2::splat(TOP.margin_m);
        let aspect = viewport.aspect();
        if half.x / half.y > aspect {
            half.y = half.x / aspect;
        } else {
            half.x = half.y * aspect;
        }
        let zoom = if zoom.is_finite() { zoom.clamp(TOP.min_zoom, TOP.max_zoom) } else { TOP.min_zoom };
        if zoom > TOP.min_zoom {
            half /= zoom;
            if let Some(f) = focus {
                centre = f;
            }
        }
        Self { centre, half, viewport, eye_z: max_surface_z_m + TOP.eye_above_m }
    }

    /// The view the hand has set (`pan`) of the box `min`–`max`: about the
    /// centre it was panned to (kept so that the box fills at least
    /// [`TOP`]'s share of the view: the runway cannot be lost), else as
    /// [`TopView::fit_box`] with `bike` as the focus.
    pub fn of_pan(
        min: Vec2,
        max: Vec2,
        max_surface_z_m: f32,
        viewport: Viewport,
        pan: &TopPan,
        bike: Option<Vec2>,
    ) -> Self {
        let mut view = Self::fit_box(min, max, max_surface_z_m, viewport, pan.zoom, bike);
        if let Some(c) = pan.centre.filter(|c| c.is_finite()) {
            let reach = view.half * (1.0 - 2.0 * TOP.keep_share);
            view.centre = c.clamp(min - reach, max + reach);
        }
        view
    }

    pub fn view_proj(&self) -> Mat4 {
        let eye = Vec3::new(self.centre.x, self.centre.y, self.eye_z);
        let proj = Mat4::orthographic_rh(-self.half.x, self.half.x, -self.half.y, self.half.y, 1.0, self.eye_z + 200.0);
        proj * Mat4::look_at_rh(eye, Vec3::new(self.centre.x, self.centre.y, 0.0), Vec3::Y)
    }

    /// The map point under canvas pixel (px, py), if inside the view.
    pub fn map_point(&self, px: f32, py: f32) -> Option<Vec2> {
        self.viewport.contains(px, py).then(|| self.map_point_anywhere(px, py))
    }

    /// The map point under canvas pixel (px, py), inside the view or not
    /// (a drag may leave it).
    pub fn map_point_anywhere(&self, px: f32, py: f32) -> Vec2 {
        let (u, v) = self.viewport.ndc(px, py);
        self.centre + Vec2::new(u * self.half.x, v * self.half.y)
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

    const VP: Viewport = Viewport { x: 0.0, y: 100.0, w: 800.0, h: 200.0 };

    #[test]
    fn top_view_maps_the_viewport_centre_to_the_terrain_centre() {
        let t = builtin("training").unwrap();
        let top = TopView::fit(&t, VP, 1.0, None);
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

    fn view(t: &Terrain, pan: &TopPan) -> TopView {
        let (min, max) = terrain_box(t);
        TopView::of_pan(min, max, t.max_surface_z_m() as f32, VP, pan, Some(Vec2::ZERO))
    }

    #[test]
    fn the_wheel_zooms_about_the_pointer_and_a_drag_keeps_the_grabbed_point_under_it() {
        let t = builtin("training").unwrap();
        let mut pan = TopPan::default();
        // Zoom 8× about a point 3/4 along the runway (not the bike at x 0).
        let at = Vec2::new(650.0, 180.0);
        let p = view(&t, &pan).map_point(at.x, at.y).unwrap();
        for _ in 0..3 {
            let v = view(&t, &pan);
            pan.zoom_at(&v, 2.0, at);
        }
        let zoomed = view(&t, &pan);
        assert_eq!(pan.zoom, 8.0);
        assert!((zoomed.map_point(at.x, at.y).unwrap() - p).length() < 1e-3, "the point under the wheel stays");
        assert!(zoomed.m_per_px() < view(&t, &TopPan::default()).m_per_px() / 7.9);
        // Drag 200 px to the left: what was under the pointer moves with it.
        let grabbed = zoomed.map_point(600.0, 200.0).unwrap();
        pan.pan(&zoomed, Vec2::new(600.0, 200.0), Vec2::new(400.0, 210.0));
        let moved = view(&t, &pan);
        assert!((moved.map_point(400.0, 210.0).unwrap() - grabbed).length() < 1e-3);
        // The bike's place does not pull the view back.
        let (min, max) = terrain_box(&t);
        let elsewhere = TopView::of_pan(min, max, 0.0, VP, &pan, Some(Vec2::new(5.0, 0.0)));
        assert_eq!(elsewhere.centre, moved.centre);
        // Panned far off, a tenth of the view still shows the terrain.
        pan.pan(&moved, Vec2::new(0.0, 200.0), Vec2::new(1e6, 200.0));
        let off = view(&t, &pan);
        let overlap_m = off.centre.x + off.half.x - min.x;
        assert!((overlap_m - TOP.keep_share * 2.0 * off.half.x).abs() < 1e-3, "{off:?}");
        // Zoomed back out, the whole terrain fits again.
        for _ in 0..10 {
            let v = view(&t, &pan);
            pan.zoom_at(&v, 0.5, at);
        }
        assert_eq!(pan, TopPan::default());
        // Bad input changes nothing.
        pan.zoom_at(&view(&t, &pan), f32::NAN, at);
        pan.set_zoom(f32::INFINITY);
        assert_eq!(pan, TopPan::default());
    }
}
