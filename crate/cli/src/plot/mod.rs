//! PNG plots for the CLI (native only, behind the `cli` feature).

pub mod episode;
pub mod font;
pub mod root_locus;
pub mod series;
pub mod terrain_map;

pub use font::ensure_font;

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::CoordTranslate;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::{Color, DrawingBackend, BLACK, WHITE};

/// The legend every chart here draws: a boxed, mostly opaque key at
/// `position` (plotters' default where `None`), labels at `font_px`.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: Option<SeriesLabelPosition>,
    font_px: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut legend = chart.configure_series_labels();
    if let Some(p) = position {
        legend.position(p);
    }
    legend.background_style(WHITE.mix(0.85)).border_style(BLACK).label_font(("sans-serif", font_px)).draw()
}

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
