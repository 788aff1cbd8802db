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
    #[error("cannot write the plot {path}: {reason}")]
    Write { path: String, reason: String },
}

/// The bitmap backend that every chart draws into, after checking that
/// `path` can be written: plotters reports an unwritable file only at the
/// end, as Rust debug text (`Io(Os { code: 2, … })`); this names the file
/// and the reason in words first.
pub fn bitmap<'a>(
    path: &'a std::path::Path,
    size: (u32, u32),
) -> Result<plotters::prelude::BitMapBackend<'a>, PlotError> {
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(path)
        .map_err(|e| PlotError::Write { path: path.display().to_string(), reason: e.to_string() })?;
    Ok(plotters::prelude::BitMapBackend::new(path, size))
}

impl PlotError {
    pub fn draw(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        PlotError::Draw { path: path.display().to_string(), message: e.to_string() }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_unwritable_plot_is_named_in_words_not_debug_text() {
        let e = super::bitmap(std::path::Path::new("/nonexistent-dir/x.png"), (10, 10)).err().unwrap().to_string();
        assert!(e.starts_with("cannot write the plot /nonexistent-dir/x.png: ") && !e.contains("Os {"), "{e}");
    }
}
