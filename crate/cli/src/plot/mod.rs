//! PNG plots for the CLI (native only, behind the `cli` feature).

pub mod episode;
pub mod font;
pub mod root_locus;
pub mod series;
pub mod terrain_map;

pub use font::ensure_font;

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::CoordTranslate;
use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::{BitMapBackend, Color, DrawingArea, DrawingBackend, IntoDrawingArea, BLACK, WHITE};
use std::path::Path;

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

/// The drawing area every chart draws into: a bitmap of `size` on a
/// temporary file beside `path` ([`crate::files::TempFile`]), renamed over
/// `path` only once `draw` has drawn and presented it, so a failed plot
/// leaves whatever `path` held. A path not ending in `.png` is refused by
/// name first, and an unwritable one in words (plotters reports it only at
/// the end, as Rust debug text: `Io(Os { code: 2, … })`).
pub fn write_png<E: From<PlotError>>(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), E>,
) -> Result<(), E> {
    let write_error = |reason: String| PlotError::Write { path: path.display().to_string(), reason };
    crate::files::check_png(path).map_err(|r| E::from(write_error(r)))?;
    let tmp = crate::files::png_target(path)
        .and_then(|t| crate::files::TempFile::beside(&t))
        .map_err(|e| E::from(write_error(e.to_string())))?;
    draw(BitMapBackend::new(tmp.path(), size).into_drawing_area())?;
    tmp.commit().map_err(|e| E::from(write_error(e.to_string())))
}

/// Symmetric bound of every plotted axis: values beyond it are drawn at
/// the chart's edge. Any span within ±1e300 is a finite number, so the
/// tick search (which loops forever on an infinite span) always ends.
pub const AXIS_LIMIT: f64 = 1e300;

/// The axis range `(lo, hi)` for finite data from `lo` to `hi`, with a
/// margin of `pad_frac` of the span (at least `min_pad`, and at least a
/// millionth of the magnitude, so a flat line far from 0 still has a span
/// the tick search can divide), clamped to ±[`AXIS_LIMIT`]. Non-finite or
/// inverted input (no data) gives (−1, 1).
pub fn axis_range(lo: f64, hi: f64, pad_frac: f64, min_pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return (-1.0, 1.0);
    }
    let (lo, hi) = (lo.clamp(-AXIS_LIMIT, AXIS_LIMIT), hi.clamp(-AXIS_LIMIT, AXIS_LIMIT));
    let pad = ((hi - lo) * pad_frac).max(min_pad).max(lo.abs().max(hi.abs()) * 1e-6);
    ((lo - pad).max(-AXIS_LIMIT), (hi + pad).min(AXIS_LIMIT))
}

/// `v` within `range` (a point beyond the axis sits on its edge).
pub fn clamp_to(v: f64, range: (f64, f64)) -> f64 {
    v.clamp(range.0, range.1)
}

/// The smallest and largest finite values of `v`, or `None`.
pub fn finite_extent(v: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    v.into_iter().filter(|x| x.is_finite()).fold(None, |acc, x| match acc {
        None => Some((x, x)),
        Some((a, b)) => Some((a.min(x), b.max(x))),
    })
}

impl PlotError {
    pub fn draw(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        PlotError::Draw { path: path.display().to_string(), message: e.to_string() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank(path: &Path) -> Result<(), PlotError> {
        write_png(path, (10, 10), |root| {
            root.fill(&WHITE).map_err(|e| PlotError::draw(path, e))?;
            root.present().map_err(|e| PlotError::draw(path, e))
        })
    }

    #[test]
    fn an_unwritable_plot_is_named_in_words_not_debug_text() {
        let e = blank(Path::new("/nonexistent-dir/x.png")).unwrap_err().to_string();
        assert!(e.starts_with("cannot write the plot /nonexistent-dir/x.png: ") && !e.contains("Os {"), "{e}");
    }

    #[test]
    fn a_plot_is_renamed_into_place_and_a_failed_one_leaves_the_file_as_it_was() {
        let dir = crate::scratch("write-png");
        std::fs::create_dir_all(&dir).unwrap();
        let keep = dir.join("keep.csv");
        std::fs::write(&keep, "a,b\n").unwrap();
        let e = blank(&keep).unwrap_err().to_string();
        assert!(e.contains("keep.csv") && e.contains("does not end in .png"), "{e}");
        assert_eq!(std::fs::read_to_string(&keep).unwrap(), "a,b\n");
        let png = dir.join("p.png");
        std::fs::write(&png, "old").unwrap();
        let failed: Result<(), PlotError> = write_png(&png, (10, 10), |_| Err(PlotError::draw(&png, "no")));
        assert!(failed.is_err());
        assert_eq!(std::fs::read_to_string(&png).unwrap(), "old");
        blank(&png).unwrap();
        assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 2, "no temporary file is left: {names:?}");
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn any_finite_range_gives_a_finite_axis_with_a_span() {
        for (lo, hi) in [(-1e308, 1e308), (1e308, 1e308), (-f64::MAX, f64::MAX), (5.0, 5.0), (1e17, 1e17 + 16.0)] {
            let (a, b) = axis_range(lo, hi, 0.05, 0.5);
            assert!(
                a.is_finite() && b.is_finite() && (b - a).is_finite() && b - a > b.abs().max(a.abs()) * 1e-7,
                "{lo} {hi}: {a} {b}"
            );
        }
        assert_eq!(axis_range(f64::INFINITY, f64::NEG_INFINITY, 0.05, 0.5), (-1.0, 1.0));
        assert_eq!(finite_extent([f64::NAN, 3.0, f64::INFINITY, -2.0]), Some((-2.0, 3.0)));
        assert_eq!(finite_extent([f64::NAN]), None);
    }
}
