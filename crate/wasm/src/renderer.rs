//! `Renderer`: the wgpu view of a [`Playground`], bound for JavaScript.

use super::playground::Playground;
use sttw_render::camera::{CameraMode, Layout};
use sttw_render::gpu::{Backend, FrameOptions, Gpu};
use sttw_render::mesh::Selection;
use glam::Vec2;
use serde_json::json;
use wasm_bindgen::prelude::*;

/// Draws a playground into a canvas.
#[wasm_bindgen]
pub struct Renderer {
    gpu: Gpu,
    opts: FrameOptions,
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
    Ok(Renderer { gpu, opts: FrameOptions::default() })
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

    /// `chase`, `side` or `bird`.
    pub fn set_camera(&mut self, name: &str) -> Result<(), JsValue> {
        self.opts.camera = CameraMode::parse(name).ok_or_else(|| JsValue::from_str("camera: chase, side or bird"))?;
        Ok(())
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

    /// Draws one frame of `pg`.
    pub fn draw(&mut self, pg: &Playground) -> Result<(), JsValue> {
        let snap = pg.snapshot();
        self.gpu.draw(pg.terrain(), pg.generation(), &snap, pg.trail(), pg.planned_path(), &self.opts).map_err(|e| JsValue::from_str(&e))
    }

    /// The map point under canvas pixel (px, py) in the top view, with the
    /// metres per pixel there: `{"x_m", "y_m", "m_per_px"}` JSON or `null`.
    pub fn top_view_point(&self, pg: &Playground, px: f32, py: f32) -> String {
        let rear = pg.env().info().rear_contact_m;
        let focus = Some(Vec2::new(rear.x as f32, rear.y as f32));
        match self.gpu.top_view(pg.terrain(), &self.opts, focus).and_then(|tv| tv.map_point(px, py).map(|p| (p, tv.m_per_px()))) {
            Some((p, m)) => json!({"x_m": p.x, "y_m": p.y, "m_per_px": m}).to_string(),
            None => "null".into(),
        }
    }
}
