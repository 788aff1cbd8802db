//! The browser playground's bindings (wasm-bindgen): [`Playground`] (the
//! page's session: environment, controller, episode, ghost), [`Teacher`]
//! (sttw-train's fine-tune of the actor on the runway, for the teach
//! worker) and `Renderer` (sttw-render's wgpu renderer into a canvas). Only bindings live here:
//! they convert JavaScript values, call `sttw_render::page_session` and
//! sttw-core, and return typed values. Built with `wasm-pack build --target
//! web` (scripts/lib.sh build_wasm), tested with `wasm-pack test --node` /
//! `--headless --chrome`.

mod js;
mod playground;
#[cfg(target_arch = "wasm32")]
mod renderer;
mod teach;

pub use playground::Playground;
#[cfg(target_arch = "wasm32")]
pub use renderer::{create_renderer, Renderer};
pub use teach::Teacher;
