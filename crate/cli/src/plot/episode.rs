//! The Fig. 8 panels of one episode: the trajectory over the terrain, then
//! steer angle, roll, yaw and steering torque against time.

use super::terrain_map::{draw_map_on, Trajectory};
use super::{ensure_font, PlotError};
use plotters::prelude::*;
use std::path::Path;
use sttw_core::env::TraceRow;
use sttw_core::terrain::Terrain;

/// One panel of the episode plot: title, y-axis label, the quantity of a trace row.
type Panel = (&'static str, &'static str, fn(&TraceRow) -> f64);

/// Draws the episode `trace` on `terrain` to a PNG at `path`.
pub fn draw_episode(terrain: &Terrain, trace: &[TraceRow], title: &str, path: &Path) -> Result<(), PlotError> {
    ensure_font();
    super::write_png(path, (1200, 1100), |root| draw_on(&root, terrain, trace, title, path))
}

/// The panels on `root`, presented; errors name `path`.
fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    terrain: &Terrain,
    trace: &[TraceRow],
    title: &str,
    path: &Path,
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError::draw(path, e);
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(380);
    let overlay =
        Trajectory { label: "front wheel".into(), points: trace.iter().map(|r| (r.front_x_m, r.front_y_m)).collect() };
    draw_map_on(&top, terrain, &[overlay], Some(&format!("{title} — (a) front wheel trajectory")))
        .map_err(|e| err(&e))?;
    let panels = bottom.split_evenly((2, 2));
    let series: [Panel; 4] = [
        ("(b) steering angle", "steer [deg]", |r| r.steer_rad.to_degrees()),
        ("(c) roll angle", "roll [deg]", |r| r.roll_rad.to_degrees()),
        ("(d) yaw angle", "yaw [deg]", |r| r.yaw_rad.to_degrees()),
        ("(e) steering torque", "torque [N m]", |r| r.steer_torque_nm),
    ];
    let t_max = trace.last().map(|r| r.t_s).filter(|t| t.is_finite()).unwrap_or(1.0).clamp(0.04, super::AXIS_LIMIT);
    for (area, (caption, unit, f)) in panels.iter().zip(series) {
        // A value that is not finite (a diverged run) is left out; the
        // axis holds any finite one.
        let (lo, hi) = super::finite_extent(trace.iter().map(f)).unwrap_or((0.0, 0.0));
        let range = super::axis_range(lo, hi, 0.1, 0.5);
        let values: Vec<(f64, f64)> = trace
            .iter()
            .map(|r| (r.t_s, f(r)))
            .filter(|(t, v)| t.is_finite() && v.is_finite())
            .map(|(t, v)| (t, super::clamp_to(v, range)))
            .collect();
        let (lo, hi) = range;
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..t_max, lo..hi)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(unit)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(&e))?;
        chart.draw_series(LineSeries::new(values, BLUE.stroke_width(2))).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
