//! `Renderer`: the wgpu view of a [`Playground`], bound for JavaScript.

use super::playground::Playground;
use glam::Vec2;
use serde_json::json;
use sttw_render::camera::{terrain_box, viewports, CameraMode, Layout, OrbitCamera};
use sttw_render::gpu::{Backend, FrameOptions, Gpu};
use sttw_render::mesh::Selection;
use wasm_bindgen::prelude::*;

/// Most failure marks drawn (an evaluation of 4 controllers × 4 scenarios ×
/// 25 runs fails at most 400 times).
const MAX_MARKS: usize = 2000;

/// Draws a playground into a canvas.
#[wasm_bindgen]
pub struct Renderer {
    gpu: Gpu,
    opts: FrameOptions,
    /// Seconds since the episode ended in a fall (the page's wall clock):
    /// how far the bike is drawn into it.
    fall_s: f64,
    /// Where the last evaluation's runs failed (map frame, on the surface).
    marks: Vec<glam::Vec3>,
    /// Where pieces meet with a step a wheel cannot roll over, and which
    /// terrain generation they were found on.
    step_marks: (u64, Vec<glam::Vec3>),
}

/// Sets up drawing into `canvas` with `backend` (`webgpu` or `webgl2`).
/// A canvas that failed with one backend cannot take the other: the page
/// hands a fresh canvas for the second try.
#[wasm_bindgen]
pub async fn create_renderer(canvas: web_sys::HtmlCanvasElement, backend: String) -> Result<Renderer, JsValue> {
    let backend = match backend.as_str() {
        "webgpu" => Backend::WebGpu,
        "webgl2" | "webgl" => Backend::WebGl2,
        other => return Err(JsValue::from_str(&format!("unknown backend `{other}`; known: webgpu, webgl2"))),
    };
    let gpu = Gpu::new(canvas, backend).await.map_err(|e| JsValue::from_str(&e))?;
    Ok(Renderer {
        gpu,
        opts: FrameOptions::default(),
        fall_s: 0.0,
        marks: Vec::new(),
        step_marks: (u64::MAX, Vec::new()),
    })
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
        let mode = CameraMode::parse(name).ok_or_else(|| JsValue::from_str("camera: chase, side, bird or orbit"))?;
        if mode == CameraMode::Orbit && self.opts.camera != CameraMode::Orbit {
            self.opts.orbit = OrbitCamera::from_view(self.opts.camera, &pg.snapshot());
        }
        self.opts.camera = mode;
        Ok(())
    }

    /// The camera in use and the orbit's state (JSON).
    pub fn camera_state(&self) -> String {
        let o = &self.opts.orbit;
        json!({"mode": self.opts.camera.as_str(), "yaw_rad": o.yaw_rad, "pitch_rad": o.pitch_rad, "distance_m": o.distance_m,
               "pan_m": [o.pan_m.x, o.pan_m.y, o.pan_m.z]})
        .to_string()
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
            self.opts.orbit = OrbitCamera::from_view(self.opts.camera, &pg.snapshot());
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
        self.opts.top_box = hold.then(|| self.opts.top_box.unwrap_or_else(|| terrain_box(pg.display_terrain())));
    }

    /// Marks where runs failed: `xy` holds x, y pairs (map frame, m); each is
    /// drawn on the surface there (the floor off the runway). At most
    /// [`MAX_MARKS`] are kept.
    pub fn set_marks(&mut self, xy: &[f32], pg: &Playground) {
        let t = pg.terrain();
        self.marks = xy
            .chunks_exact(2)
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .take(MAX_MARKS)
            .map(|p| {
                let z = t.surface_at(p[0] as f64, p[1] as f64).map_or(t.ground_z_m(), |s| s.z_m);
                glam::Vec3::new(p[0], p[1], z as f32)
            })
            .collect();
    }

    /// Seconds since the episode ended (0 while it runs): a fall is drawn
    /// that far along.
    pub fn set_fall_s(&mut self, seconds: f64) {
        self.fall_s = if seconds.is_finite() { seconds.max(0.0) } else { 0.0 };
    }

    /// The drawn fall now: `{"lean_rad", "drop_m"}` JSON, or `null` when
    /// the bike is not falling.
    pub fn fall_pose(&self, pg: &Playground) -> String {
        match pg.fall_pose(self.fall_s) {
            Some((_, f)) => serde_json::to_string(&f).unwrap_or_else(|_| "null".into()),
            None => "null".into(),
        }
    }

    /// `split`, `3d` or `top`.
    pub fn set_layout(&mut self, name: &str) -> Result<(), JsValue> {
        self.opts.layout = Layout::parse(name).ok_or_else(|| JsValue::from_str("layout: split, 3d or top"))?;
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
        let mut snap = pg.snapshot();
        if let Some((lean, fall)) = pg.fall_pose(self.fall_s) {
            snap = snap.fallen(lean, fall);
        }
        if self.step_marks.0 != pg.generation() {
            // Found again whenever the terrain changes (a drag's preview included).
            let t = pg.display_terrain();
            let steps = t.height_steps(pg.env().params().max_step_m);
            let points = steps
                .iter()
                .take(MAX_MARKS)
                .map(|s| {
                    glam::Vec3::new(
                        s.x_m as f32,
                        s.y_m as f32,
                        t.surface_at(s.x_m, s.y_m).map_or(t.ground_z_m(), |x| x.z_m) as f32,
                    )
                })
                .collect();
            self.step_marks = (pg.generation(), points);
        }
        let ghost = pg.ghost_scene();
        let ghost_ref = ghost.as_ref().map(|(s, t)| (s, *t));
        self.gpu
            .draw(
                pg.display_terrain(),
                pg.generation(),
                &snap,
                pg.trail(),
                pg.planned_path(),
                ghost_ref,
                &self.marks,
                &self.step_marks.1,
                &self.opts,
            )
            .map_err(|e| JsValue::from_str(&e))
    }

    /// The map point under canvas pixel (px, py) in the top view, with the
    /// metres per pixel there: `{"x_m", "y_m", "m_per_px"}` JSON or `null`.
    pub fn top_view_point(&self, pg: &Playground, px: f32, py: f32) -> String {
        let rear = pg.env().info().rear_contact_m;
        let focus = Some(Vec2::new(rear.x as f32, rear.y as f32));
        match self
            .gpu
            .top_view(pg.display_terrain(), &self.opts, focus)
            .and_then(|tv| tv.map_point(px, py).map(|p| (p, tv.m_per_px())))
        {
            Some((p, m)) => json!({"x_m": p.x, "y_m": p.y, "m_per_px": m}).to_string(),
            None => "null".into(),
        }
    }
}
