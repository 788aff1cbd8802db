//! `Renderer`: the wgpu view of a [`Playground`]'s session, bound for
//! JavaScript: the GPU state and the view's options (the camera rig, the
//! top view's pan and zoom, layout, the fall's clock); what it draws comes
//! from the session, how the camera moves from `sttw_render::camera`.

use super::js::{js_err, to_js};
use super::playground::Playground;
use glam::{Vec2, Vec3};
use serde::Serialize;
use sttw_core::terrain::Terrain;
use sttw_render::camera::{
    terrain_box, viewports, CameraMode, CameraPose, CameraRig, Follow, Layout, OrbitCamera, Pivot, Viewport,
};
use sttw_render::gpu::{Backend, FrameOptions, Gpu};
use sttw_render::mesh::Selection;
use sttw_render::push;
use sttw_render::snapshot::Snapshot;
use sttw_render::top_view::TopView;
use wasm_bindgen::prelude::*;

/// Draws a playground into a canvas.
#[wasm_bindgen]
pub struct Renderer {
    gpu: Gpu,
    opts: FrameOptions,
    /// The 3D view's camera: mode, orbit, transitions, the pose shown.
    rig: CameraRig,
    /// Seconds since the episode ended in a fall (the page's wall clock):
    /// how far the bike is drawn into it.
    fall_s: f64,
}

/// The camera in use, the orbit's state and the pose shown.
#[derive(Serialize)]
struct CameraState {
    mode: &'static str,
    yaw_rad: f32,
    pitch_rad: f32,
    distance_m: f32,
    /// The pivot's offset from the bike's middle, m.
    pan_m: [f32; 3],
    /// `bike` (follows it) or `point` (picked, stays put).
    pivot: &'static str,
    pivot_m: [f32; 3],
    /// The pose last drawn.
    eye_m: [f32; 3],
    target_m: [f32; 3],
    fov_deg: f32,
    /// The orbit's own field of view, deg (what a link carries; `fov_deg`
    /// is the pose drawn, which eases).
    orbit_fov_deg: f32,
    /// A transition is still easing.
    moving: bool,
}

/// A map point under a pixel of the top view, with the metres per pixel there.
#[derive(Serialize)]
struct MapPoint {
    x_m: f32,
    y_m: f32,
    m_per_px: f32,
}

/// The top view's zoom and the map point at its centre.
#[derive(Serialize)]
struct TopState {
    zoom: f32,
    centre_m: [f32; 2],
    /// Whether the hand has moved it (else it fits the terrain or follows the bike).
    panned: bool,
}

/// Sets up drawing into `canvas` with `backend` (`webgpu` or `webgl2`).
/// A canvas that failed with one backend cannot take the other: the page
/// hands a fresh canvas for the second try.
#[wasm_bindgen]
pub async fn create_renderer(canvas: web_sys::HtmlCanvasElement, backend: String) -> Result<Renderer, JsValue> {
    let backend = match backend.as_str() {
        "webgpu" => Backend::WebGpu,
        "webgl2" | "webgl" => Backend::WebGl2,
        other => return Err(js_err(format!("unknown backend `{other}`; known: webgpu, webgl2"))),
    };
    let gpu = Gpu::new(canvas, backend).await.map_err(js_err)?;
    Ok(Renderer { gpu, opts: FrameOptions::default(), rig: CameraRig::default(), fall_s: 0.0 })
}

/// The page's clock, s (transitions ease by it).
fn now_s() -> f64 {
    js_sys::Date::now() / 1000.0
}

/// The bike as the camera follows it now: upright on the runway, with
/// the fall drawn `fall_s` into it.
fn follow(pg: &Playground, fall_s: f64) -> (Snapshot, Follow) {
    let s = pg.session();
    let snap = s.snapshot();
    let follow = Follow::of(&snap, s.fall_pose(fall_s).map(|(_, f)| f));
    (snap, follow)
}

fn arr(v: Vec3) -> [f32; 3] {
    v.to_array()
}

/// The terrain's box in 3D: the runway's map box from the canyon floor to
/// its highest surface.
fn terrain_box_3d(t: &Terrain) -> (Vec3, Vec3) {
    let (min, max) = terrain_box(t);
    (min.extend(t.ground_z_m() as f32), max.extend(t.max_surface_z_m() as f32))
}

#[wasm_bindgen]
impl Renderer {
    /// `webgpu` or `webgl2`.
    pub fn backend(&self) -> String {
        self.gpu.backend.as_str().into()
    }

    pub fn adapter_name(&self) -> String {
        self.gpu.adapter_name.clone()
    }

    /// Follows the canvas' size in pixels.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.gpu.resize(width, height);
    }

    fn main_viewport(&self) -> Option<Viewport> {
        let (w, h) = self.gpu.size();
        viewports(self.opts.layout, w as f32, h as f32).0
    }

    fn top_view_of(&self, pg: &Playground) -> Option<TopView> {
        let s = pg.session();
        let rear = s.info().rear_contact_m;
        let focus = Some(Vec2::new(rear.x as f32, rear.y as f32));
        self.gpu.top_view(s.display_terrain(), &self.opts, focus)
    }

    /// `chase`, `side`, `bird` (presets) or `orbit`; eased from what is
    /// shown. Switching to the orbit starts it from the eye shown, turning
    /// about the bike.
    pub fn set_camera(&mut self, name: &str, pg: &Playground) -> Result<(), JsValue> {
        let mode = CameraMode::parse(name).ok_or_else(|| js_err("camera: chase, side, bird or orbit"))?;
        let (_, f) = follow(pg, self.fall_s);
        self.rig.set_mode(mode, &f, now_s());
        Ok(())
    }

    /// The camera in use, the orbit's state and the pose shown: `{mode,
    /// yaw_rad, pitch_rad, distance_m, pan_m, pivot, pivot_m, eye_m,
    /// target_m, fov_deg, orbit_fov_deg, moving}` (points as `[x, y, z]`,
    /// map frame).
    pub fn camera_state(&self, pg: &Playground) -> Result<JsValue, JsValue> {
        let (_, f) = follow(pg, self.fall_s);
        let o = &self.rig.orbit;
        let shown: CameraPose = self.rig.shown(&f);
        let pivot_m = o.pivot_point(&f);
        to_js(&CameraState {
            mode: self.rig.mode.as_str(),
            yaw_rad: o.yaw_rad,
            pitch_rad: o.pitch_rad,
            distance_m: o.distance_m,
            pan_m: arr(pivot_m - f.pivot()),
            pivot: match o.pivot {
                Pivot::Bike { .. } => "bike",
                Pivot::Point(_) => "point",
            },
            pivot_m: arr(pivot_m),
            eye_m: arr(shown.eye),
            target_m: arr(shown.target),
            fov_deg: shown.fov_deg,
            orbit_fov_deg: o.fov_deg,
            moving: self.rig.moving(),
        })
    }

    /// The orbit camera at the state `camera_state()` gave (a share link's
    /// camera): about the bike (`pivot` = `bike`, (x, y, z) its `pan_m`,
    /// the offset from the bike, m) or a map point (`point`, (x, y, z) its
    /// `pivot_m`), eased there and held within the orbit's limits. Values
    /// that are not finite, or another pivot, are refused.
    #[allow(clippy::too_many_arguments)]
    pub fn set_orbit_state(
        &mut self,
        yaw_rad: f32,
        pitch_rad: f32,
        distance_m: f32,
        fov_deg: f32,
        pivot: &str,
        x_m: f32,
        y_m: f32,
        z_m: f32,
    ) -> Result<(), JsValue> {
        let at = Vec3::new(x_m, y_m, z_m);
        let pivot = match pivot {
            "bike" => Pivot::Bike { offset_m: at },
            "point" => Pivot::Point(at),
            other => return Err(js_err(format!("camera: the pivot is bike or point, not {other:?}"))),
        };
        let orbit = OrbitCamera { yaw_rad, pitch_rad, distance_m, pivot, fov_deg };
        if !self.rig.set_orbit(orbit, now_s()) {
            let all = [yaw_rad, pitch_rad, distance_m, fov_deg, x_m, y_m, z_m];
            return Err(js_err(format!("camera: every value must be a finite number, not {all:?}")));
        }
        Ok(())
    }

    /// Orbit by a drag of (dx, dy) pixels (switches to the orbit camera).
    pub fn orbit(&mut self, dx_px: f32, dy_px: f32, pg: &Playground) {
        let (_, f) = follow(pg, self.fall_s);
        self.rig.rotate(dx_px, dy_px, &f, now_s());
    }

    /// Pan by a drag from canvas pixel (x0, y0) to (x1, y1): the point
    /// grabbed stays under the pointer (switches to the orbit camera).
    pub fn pan(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, pg: &Playground) {
        let Some(vp) = self.main_viewport() else { return };
        let (_, f) = follow(pg, self.fall_s);
        self.rig.pan(vp, Vec2::new(x0, y0), Vec2::new(x1, y1), &f);
    }

    /// Zoom toward the pivot by `factor` (below 1: closer; switches to the
    /// orbit camera).
    pub fn zoom(&mut self, factor: f32, pg: &Playground) {
        let (_, f) = follow(pg, self.fall_s);
        self.rig.zoom(factor, &f, now_s());
    }

    /// "Frame all": the whole terrain in the 3D view (eased) and in the top view.
    pub fn frame_all(&mut self, pg: &Playground) {
        self.opts.top = Default::default();
        let Some(vp) = self.main_viewport() else { return };
        let (_, f) = follow(pg, self.fall_s);
        let (min, max) = terrain_box_3d(pg.session().display_terrain());
        self.rig.frame_all(min, max, vp.aspect(), &f, now_s());
    }

    /// "Reset view": the chase camera (eased) and the whole terrain in the top view.
    pub fn reset_view(&mut self) {
        self.rig.reset(now_s());
        self.opts.top = Default::default();
    }

    /// Double-click at canvas pixel (px, py) of the 3D view: on the bike
    /// the orbit turns about the bike again, elsewhere about the point of
    /// the runway's level there. Returns `bike`, `point` or `none` (no
    /// point there: above the horizon, or off the 3D view).
    pub fn set_pivot_at(&mut self, px: f32, py: f32, pg: &Playground) -> String {
        let Some(vp) = self.main_viewport().filter(|v| v.contains(px, py)) else { return "none".into() };
        let (snap, f) = follow(pg, self.fall_s);
        let at = Vec2::new(px, py);
        let pivot = if push::grabs_bike(&self.rig.shown(&f), vp, &snap, at) {
            Pivot::Bike { offset_m: Vec3::ZERO }
        } else {
            match self.rig.ground_point(vp, at, &f) {
                Some(p) => Pivot::Point(p),
                None => return "none".into(),
            }
        };
        self.rig.set_pivot(pivot, &f, now_s());
        match pivot {
            Pivot::Bike { .. } => "bike".into(),
            Pivot::Point(_) => "point".into(),
        }
    }

    /// The point of the runway's level under canvas pixel (px, py) of the
    /// 3D view as drawn: `{x_m, y_m, z_m}`, or `null`.
    pub fn ground_point(&self, px: f32, py: f32, pg: &Playground) -> Result<JsValue, JsValue> {
        #[derive(Serialize)]
        struct P {
            x_m: f32,
            y_m: f32,
            z_m: f32,
        }
        let (_, f) = follow(pg, self.fall_s);
        let p = self.main_viewport().and_then(|vp| self.rig.ground_point(vp, Vec2::new(px, py), &f)).map(|p| P {
            x_m: p.x,
            y_m: p.y,
            z_m: p.z,
        });
        to_js(&p)
    }

    /// Whether canvas pixel (px, py) is on the bike drawn in the 3D view
    /// (a press there pushes it).
    pub fn bike_at(&self, px: f32, py: f32, pg: &Playground) -> bool {
        let Some(vp) = self.main_viewport().filter(|v| v.contains(px, py)) else { return false };
        let (snap, f) = follow(pg, self.fall_s);
        push::grabs_bike(&self.rig.shown(&f), vp, &snap, Vec2::new(px, py))
    }

    /// The lateral force, N (positive to the bike's right), of a hand
    /// holding the bike at canvas pixel (px, py); 0 where there is no
    /// point to pull toward.
    pub fn push_force_n(&self, px: f32, py: f32, pg: &Playground) -> f64 {
        let Some(vp) = self.main_viewport() else { return 0.0 };
        let (snap, f) = follow(pg, self.fall_s);
        push::hand_force_n(&self.rig.shown(&f), vp, &f, &snap, Vec2::new(px, py)).map_or(0.0, f64::from)
    }

    /// Which view is under canvas pixel (px, py): `3d`, `top` or `none`.
    pub fn view_at(&self, px: f32, py: f32) -> String {
        let (w, h) = self.gpu.size();
        let (main, top) = viewports(self.opts.layout, w as f32, h as f32);
        if top.is_some_and(|v| v.contains(px, py)) {
            "top".into()
        } else if main.is_some_and(|v| v.contains(px, py)) {
            "3d".into()
        } else {
            "none".into()
        }
    }

    /// Holds the top view on the terrain's box as it is now (`true`: edits
    /// then do not move the view), or lets it fit each terrain (`false`).
    pub fn hold_top_view(&mut self, hold: bool, pg: &Playground) {
        self.opts.top_box =
            hold.then(|| self.opts.top_box.unwrap_or_else(|| terrain_box(pg.session().display_terrain())));
    }

    /// Seconds since the episode ended (0 while it runs): a fall is drawn
    /// that far along.
    pub fn set_fall_s(&mut self, seconds: f64) {
        self.fall_s = if seconds.is_finite() { seconds.max(0.0) } else { 0.0 };
    }

    /// The drawn fall now: `{lean_rad, drop_m}`, or `null` when the bike
    /// is not falling.
    pub fn fall_pose(&self, pg: &Playground) -> Result<JsValue, JsValue> {
        to_js(&pg.session().fall_pose(self.fall_s).map(|(_, f)| f))
    }

    /// `split`, `3d` or `top`.
    pub fn set_layout(&mut self, name: &str) -> Result<(), JsValue> {
        self.opts.layout = Layout::parse(name).ok_or_else(|| js_err("layout: split, 3d or top"))?;
        Ok(())
    }

    pub fn set_show_grid(&mut self, on: bool) {
        self.opts.show_grid = on;
    }

    /// Magnification of the top view (1: whole terrain), about its centre
    /// (the bike, until the view is panned).
    pub fn set_top_zoom(&mut self, zoom: f32) {
        self.opts.top.set_zoom(zoom);
    }

    /// Pans the top view by a drag from canvas pixel (x0, y0) to (x1, y1):
    /// the map point grabbed stays under the pointer.
    pub fn pan_top(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, pg: &Playground) {
        if let Some(tv) = self.top_view_of(pg) {
            self.opts.top.pan(&tv, Vec2::new(x0, y0), Vec2::new(x1, y1));
        }
    }

    /// Zooms the top view by `factor` (above 1: closer) about canvas pixel
    /// (px, py); returns the zoom now.
    pub fn zoom_top(&mut self, factor: f32, px: f32, py: f32, pg: &Playground) -> f32 {
        if let Some(tv) = self.top_view_of(pg) {
            self.opts.top.zoom_at(&tv, factor, Vec2::new(px, py));
        }
        self.opts.top.zoom
    }

    /// The top view's zoom and centre: `{zoom, centre_m: [x, y], panned}`,
    /// or `null` when it is not shown.
    pub fn top_state(&self, pg: &Playground) -> Result<JsValue, JsValue> {
        let state = self.top_view_of(pg).map(|tv| TopState {
            zoom: self.opts.top.zoom,
            centre_m: tv.centre.to_array(),
            panned: self.opts.top.centre.is_some(),
        });
        to_js(&state)
    }

    /// Highlights an item (`piece`, `obstacle`) in the views; any other kind clears.
    pub fn set_selection(&mut self, kind: &str, index: usize) {
        self.opts.selection = match kind {
            "piece" => Selection::Piece(index),
            "obstacle" => Selection::Obstacle(index),
            _ => Selection::None,
        };
    }

    /// Draws one frame of `pg` (a fall as far along as `set_fall_s` says,
    /// the ghost if one drives, a drag's preview terrain).
    pub fn draw(&mut self, pg: &Playground) -> Result<(), JsValue> {
        let s = pg.session();
        let (mut snap, f) = follow(pg, self.fall_s);
        if let Some((lean, fall)) = s.fall_pose(self.fall_s) {
            snap = snap.fallen(lean, fall);
        }
        let camera = self.rig.pose(&f, now_s());
        let ghost = s.ghost_scene();
        let ghost_ref = ghost.as_ref().map(|(g, t)| (g, *t));
        self.gpu
            .draw(
                s.display_terrain(),
                s.generation(),
                &snap,
                s.trail(),
                s.planned_path(),
                ghost_ref,
                s.fail_marks(),
                s.step_marks(),
                &camera,
                &self.opts,
            )
            .map_err(js_err)
    }

    /// The map point under canvas pixel (px, py) in the top view, with the
    /// metres per pixel there: `{x_m, y_m, m_per_px}`, or `null` off the top view.
    pub fn top_view_point(&self, pg: &Playground, px: f32, py: f32) -> Result<JsValue, JsValue> {
        let point = self
            .top_view_of(pg)
            .and_then(|tv| tv.map_point(px, py).map(|p| MapPoint { x_m: p.x, y_m: p.y, m_per_px: tv.m_per_px() }));
        to_js(&point)
    }
}
