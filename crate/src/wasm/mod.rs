//! The browser playground's bindings (wasm-bindgen): [`Playground`]
//! (environment + controller) and [`Renderer`] (wgpu into a canvas). Only
//! bindings live here; `edit` applies the page's terrain edits to a spec
//! and is plain Rust (tested natively).

pub mod edit;
#[cfg(all(feature = "wasm", target_arch = "wasm32"))]
mod playground;
#[cfg(all(feature = "wasm", target_arch = "wasm32"))]
mod renderer;

#[cfg(all(feature = "wasm", target_arch = "wasm32"))]
pub use playground::Playground;
#[cfg(all(feature = "wasm", target_arch = "wasm32"))]
pub use renderer::{create_renderer, Renderer};
