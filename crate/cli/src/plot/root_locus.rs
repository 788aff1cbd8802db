//! Eigenvalues against speed, drawn like Fig. 3 of Meijaard et al. (2007):
//! real parts as dots, imaginary parts as lighter dots, the self-stable band
//! shaded.

use super::{ensure_font, PlotError};
use plotters::prelude::*;
use std::path::Path;
use sttw_core::dynamics::Eigenvalue;

/// One speed of a sweep.
pub struct SweepPoint {
    pub speed_mps: f64,
    pub eigenvalues: [Eigenvalue; 4],
}

/// Draws `sweep` to a PNG at `path`; `stable_band` is (weave, capsize) speed.
pub fn draw_root_locus(
    sweep: &[SweepPoint],
    title: &str,
    stable_band: (Option<f64>, Option<f64>),
    path: &Path,
) -> Result<(), PlotError> {
    ensure_font();
    super::write_png(path, (900, 600), |root| {
        let err = |e: &dyn std::fmt::Display| PlotError::draw(path, e);
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let v_max = sweep.last().map(|p| p.speed_mps).unwrap_or(10.0);
        let v_min = sweep.first().map(|p| p.speed_mps).unwrap_or(0.0);
        let y_lim = 10.0;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(v_min..v_max, -y_lim..y_lim)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("speed v [m/s]")
            .y_desc("eigenvalue [1/s]")
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(&e))?;
        if let (Some(w), Some(c)) = stable_band {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(w, -y_lim), (c, y_lim)],
                    RGBColor(220, 240, 220).filled(),
                )))
                .map_err(|e| err(&e))?
                .label(format!("self-stable {w:.3}–{c:.3} m/s"))
                .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], RGBColor(220, 240, 220).filled()));
        }
        chart.draw_series(LineSeries::new([(v_min, 0.0), (v_max, 0.0)], BLACK.stroke_width(1))).map_err(|e| err(&e))?;
        let clip = |v: f64| v.clamp(-y_lim, y_lim);
        chart
            .draw_series(sweep.iter().flat_map(|p| {
                p.eigenvalues.iter().map(move |e| Circle::new((p.speed_mps, clip(e.re)), 2, BLUE.filled()))
            }))
            .map_err(|e| err(&e))?
            .label("real part")
            .legend(|(x, y)| Circle::new((x + 7, y), 3, BLUE.filled()));
        chart
            .draw_series(sweep.iter().flat_map(|p| {
                p.eigenvalues
                    .iter()
                    .filter(|e| e.im.abs() > 1e-9)
                    .map(move |e| Circle::new((p.speed_mps, clip(e.im.abs())), 1, RGBColor(120, 120, 120).filled()))
            }))
            .map_err(|e| err(&e))?
            .label("|imaginary part|")
            .legend(|(x, y)| Circle::new((x + 7, y), 2, RGBColor(120, 120, 120).filled()));
        super::draw_legend(&mut chart, None, 15).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
        Ok(())
    })
}
