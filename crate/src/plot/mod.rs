//! PNG plots for the CLI (native only, behind the `cli` feature).

pub mod episode;
pub mod font;
pub mod root_locus;
pub mod series;
pub mod terrain_map;

pub use font::ensure_font;

/// Why a plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("could not draw {path}: {message}")]
    Draw { path: String, message: String },
}

impl PlotError {
    pub fn draw(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        PlotError::Draw { path: path.display().to_string(), message: e.to_string() }
    }
}
