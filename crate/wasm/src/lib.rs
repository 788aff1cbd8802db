//! The browser playground's bindings (wasm-bindgen): [`Playground`]
//! (environment + controller) and `Renderer` (sttw-render's wgpu renderer
//! into a canvas). Only bindings live here; what they call is sttw-core
//! (the terrain edits are `sttw_core::terrain::edit`, tested natively).
//! Built with `wasm-pack build --target web` (scripts/lib.sh build_wasm),
//! tested with `wasm-pack test --node` / `--headless --chrome`.

mod playground;
#[cfg(target_arch = "wasm32")]
mod renderer;

pub use playground::Playground;
#[cfg(target_arch = "wasm32")]
pub use renderer::{create_renderer, Renderer};
