//! A top view of a terrain with trajectories over it, drawn into any
//! plotters area (a panel of a larger figure or a whole PNG).

use crate::terrain::Terrain;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A labelled line over the map (map frame, m).
#[derive(Debug, Clone)]
pub struct Trajectory {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Line colours for successive trajectories.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

const RUNWAY: RGBColor = RGBColor(175, 175, 175);
const OBSTACLE: RGBColor = RGBColor(150, 150, 150);
const OCCLUDER: RGBColor = RGBColor(214, 39, 40);

/// Draws `terrain` and `overlays` into `area` with `caption`.
pub fn draw_map_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    terrain: &Terrain,
    overlays: &[Trajectory],
    caption: &str,
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Debug| format!("{x:?}");
    let b = terrain.bounds();
    let (x0, x1) = (b.min.x - 1.0, b.max.x + 1.0);
    let (y0, y1) = (b.min.y - 1.0, b.max.y + 1.0);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m] (left +)")
        .label_style(("sans-serif", 13))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|x| e(&x))?;
    for (_, poly) in terrain.runway_parts() {
        let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p.x, p.y)).collect();
        chart.draw_series(std::iter::once(Polygon::new(pts, RUNWAY.filled()))).map_err(|x| e(&x))?;
    }
    for o in &terrain.spec().obstacles {
        let pts: Vec<(f64, f64)> = o.polygon_m.iter().map(|p| (p.x, p.y)).collect();
        let colour = if o.occludes { OCCLUDER } else { OBSTACLE };
        chart.draw_series(std::iter::once(Polygon::new(pts, colour.filled()))).map_err(|x| e(&x))?;
    }
    let start = terrain.spec().start;
    chart
        .draw_series(std::iter::once(Circle::new((start.x_m, start.y_m), 4, GREEN.filled())))
        .map_err(|x| e(&x))?;
    let fx = terrain.spec().finish_x_m;
    chart
        .draw_series(LineSeries::new([(fx, y0), (fx, y1)], BLACK.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("finish")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 15, y)], BLACK.stroke_width(2)));
    for (i, t) in overlays.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(t.points.iter().copied(), c.stroke_width(2)))
            .map_err(|x| e(&x))?
            .label(t.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|x| e(&x))?;
    Ok(())
}
