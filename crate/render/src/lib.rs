//! The playground's renderer: a plain [`Snapshot`] of the simulation
//! (built from the environment, never the other way round), the meshes made
//! from it, the cameras, and — in the browser — the wgpu state that draws
//! them into a canvas (WebGPU, else WebGL2).
//!
//! Everything but `gpu` is plain Rust, built and tested natively too.

pub mod camera;
#[cfg(all(feature = "gpu", target_arch = "wasm32"))]
pub mod gpu;
pub mod mesh;
pub mod page_session;
pub mod push;
pub mod snapshot;
pub mod top_view;

pub use camera::{CameraMode, Layout, TopView, Viewport};
pub use mesh::{MeshBuilder, Vertex};
pub use snapshot::{CellClass, Snapshot};
