//! `Renderer`: the wgpu view of a [`Playground`]'s session, bound for
//! JavaScript: the GPU state and the view's options (camera, layout, the
//! fall's clock); what it draws comes from the session.

use super::js::{js_err, to_js};
use super::playground::Playground;
use glam::{Vec2, Vec3};
use serde::Serialize;
use sttw_render::camera::{terrain_box, viewports, CameraMode, Layout, OrbitCamera, ORBIT};
use sttw_render::gpu::{Backend, FrameOptions, Gpu};
use sttw_render::mesh::Selection;
use wasm_bindgen::prelude::*;

/// Draws a playground into a canvas.
#[wasm_bindgen]
pub struct Renderer {
    gpu: Gpu,
    opts: FrameOptions,
    /// Seconds since the episode ended in a fall (the page's wall clock):
    /// how far the bike is drawn into it.
    fall_s: f64,
}

/// The camera in use and the orbit's state.
#[derive(Serialize)]
struct CameraState {
    mode: &'static str,
    yaw_rad: f32,
    pitch_rad: f32,
    distance_m: f32,
    pan_m: [f32; 3],
}

/// A map point under a pixel of the top view, with the metres per pixel there.
#[derive(Serialize)]
struct MapPoint {
    x_m: f32,
    y_m: f32,
    m_per_px: f32,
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
    Ok(Renderer { gpu, opts: FrameOptions::default(), fall_s: 0.0 })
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

    /// `chase`, `side`, `bird` (presets) or `orbit`. Switching to the
    /// orbit starts it where the current preset looks from.
    pub fn set_camera(&mut self, name: &str, pg: &Playground) -> Result<(), JsValue> {
        let mode = CameraMode::parse(name).ok_or_else(|| js_err("camera: chase, side, bird or orbit"))?;
        if mode == CameraMode::Orbit && self.opts.camera != CameraMode::Orbit {
            self.opts.orbit = OrbitCamera::from_view(self.opts.camera, &pg.session().snapshot());
        }
        self.opts.camera = mode;
        Ok(())
    }

    /// The camera in use and the orbit's state: `{mode, yaw_rad,
    /// pitch_rad, distance_m, pan_m: [x, y, z]}`.
    pub fn camera_state(&self) -> Result<JsValue, JsValue> {
        let o = &self.opts.orbit;
        to_js(&CameraState {
            mode: self.opts.camera.as_str(),
            yaw_rad: o.yaw_rad,
            pitch_rad: o.pitch_rad,
            distance_m: o.distance_m,
            pan_m: o.pan_m.to_array(),
        })
    }

    /// The orbit camera at the state `camera_state()` gave (a share link's
    /// camera), within the orbit's limits; values that are not finite are
    /// refused.
    pub fn set_orbit_state(
        &mut self,
        yaw_rad: f32,
        pitch_rad: f32,
        distance_m: f32,
        pan_x_m: f32,
        pan_y_m: f32,
        pan_z_m: f32,
    ) -> Result<(), JsValue> {
        let all = [yaw_rad, pitch_rad, distance_m, pan_x_m, pan_y_m, pan_z_m];
        if !all.iter().all(|v| v.is_finite()) {
            return Err(js_err(format!("camera: every value must be a finite number, not {all:?}")));
        }
        let pan_m = Vec3::new(pan_x_m, pan_y_m, pan_z_m);
        self.opts.orbit = OrbitCamera {
            yaw_rad: yaw_rad.rem_euclid(std::f32::consts::TAU),
            pitch_rad: pitch_rad.clamp(ORBIT.min_pitch_rad, ORBIT.max_pitch_rad),
            distance_m: distance_m.clamp(ORBIT.min_distance_m, ORBIT.max_distance_m),
            pan_m: if pan_m.length() > ORBIT.max_pan_m { pan_m.normalize() * ORBIT.max_pan_m } else { pan_m },
        };
        self.opts.camera = CameraMode::Orbit;
        Ok(())
    }

    /// Orbit by a drag of (dx, dy) pixels (switches to the orbit camera).
    pub fn orbit(&mut self, dx_px: f32, dy_px: f32, pg: &Playground) {
        self.enter_orbit(pg);
        self.opts.orbit.rotate(dx_px, dy_px);
    }

    /// Pan by (dx, dy) pixels (switches to the orbit camera).
    pub fn pan(&mut self, dx_px: f32, dy_px: f32, pg: &Playground) {
        self.enter_orbit(pg);
        self.opts.orbit.pan(dx_px, dy_px);
    }

    /// Zoom by `factor` (below 1: closer; switches to the orbit camera).
    pub fn zoom(&mut self, factor: f32, pg: &Playground) {
        self.enter_orbit(pg);
        self.opts.orbit.zoom(factor);
    }

    fn enter_orbit(&mut self, pg: &Playground) {
        if self.opts.camera != CameraMode::Orbit {
            self.opts.orbit = OrbitCamera::from_view(self.opts.camera, &pg.session().snapshot());
            self.opts.camera = CameraMode::Orbit;
        }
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

    /// Magnification of the top view about the bike (1: whole terrain).
    pub fn set_top_zoom(&mut self, zoom: f32) {
        self.opts.top_zoom = zoom.clamp(1.0, 50.0);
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
        let mut snap = s.snapshot();
        if let Some((lean, fall)) = s.fall_pose(self.fall_s) {
            snap = snap.fallen(lean, fall);
        }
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
                &self.opts,
            )
            .map_err(js_err)
    }

    /// The map point under canvas pixel (px, py) in the top view, with the
    /// metres per pixel there: `{x_m, y_m, m_per_px}`, or `null` off the top view.
    pub fn top_view_point(&self, pg: &Playground, px: f32, py: f32) -> Result<JsValue, JsValue> {
        let s = pg.session();
        let rear = s.info().rear_contact_m;
        let focus = Some(Vec2::new(rear.x as f32, rear.y as f32));
        let point = self
            .gpu
            .top_view(s.display_terrain(), &self.opts, focus)
            .and_then(|tv| tv.map_point(px, py).map(|p| MapPoint { x_m: p.x, y_m: p.y, m_per_px: tv.m_per_px() }));
        to_js(&point)
    }
}
