//! `sttw terrain show --png`: a top view of a terrain, with trajectories.
//!
//! x (along the runway) runs left to right from the start to past the
//! finish; y (left positive) runs up. A 100 m runway a few metres wide
//! would be a hairline at true aspect, so y is stretched by a whole factor
//! that the y-axis label states. Runway pieces are grey, darker where
//! higher (grades and bumps show as shading); platforms carry an outline;
//! obstacles are red when they block the line of sight (as in the paper's
//! Fig. 10) and dark grey when not, each labelled with its height; the start
//! is a green arrow along the start heading, the finish a blue line.

use super::{ensure_font, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use sttw_core::terrain::{PieceSpec, Terrain};

/// Picture width (px).
const WIDTH_PX: u32 = 1800;
/// Plot-area height range (px) the y stretch aims for.
const MIN_PLOT_HEIGHT_PX: f64 = 260.0;
const MAX_PLOT_HEIGHT_PX: f64 = 700.0;
/// Space for caption, axis labels and margins (px).
const FRAME_PX: (u32, u32) = (90, 110);
/// Margin around the terrain in map units (m).
const PAD_M: f64 = 1.0;
/// Grey levels of the lowest and highest runway surface.
const LOW_GREY: f64 = 200.0;
const HIGH_GREY: f64 = 120.0;
const PLATFORM_EDGE: RGBColor = RGBColor(70, 80, 95);
const OCCLUDER: RGBColor = RGBColor(214, 39, 40);
const OBSTACLE: RGBColor = RGBColor(90, 90, 90);
const START: RGBColor = RGBColor(0, 150, 60);
const FINISH: RGBColor = RGBColor(30, 60, 200);
/// Start arrow length (m, before the y stretch).
const ARROW_M: f64 = 2.5;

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

/// Writes a PNG top view of `terrain` with `overlay` lines (map frame, m).
pub fn draw_terrain_map(terrain: &Terrain, path: &Path, overlay: &[Trajectory]) -> Result<(), PlotError> {
    ensure_font();
    super::write_png(path, (WIDTH_PX, height_px(terrain)), |root| {
        draw(&root, terrain, overlay).map_err(|e| PlotError::draw(path, e))
    })
}

/// The y stretch that brings the plot height into range, a whole number.
fn y_stretch(x_span_m: f64, y_span_m: f64, plot_width_px: f64) -> f64 {
    let true_height_px = y_span_m * plot_width_px / x_span_m;
    if true_height_px >= MIN_PLOT_HEIGHT_PX {
        1.0
    } else {
        (MIN_PLOT_HEIGHT_PX / true_height_px).ceil().min(MAX_PLOT_HEIGHT_PX)
    }
}

/// Map extent (x0, x1, y0, y1) with the margin.
fn extent(terrain: &Terrain) -> (f64, f64, f64, f64) {
    let spec = terrain.spec();
    let b = terrain.bounds();
    let x0 = b.min.x.min(spec.start.x_m) - PAD_M;
    let x1 = b.max.x.max(spec.finish_x_m) + PAD_M;
    (x0, x1, b.min.y - PAD_M, b.max.y + PAD_M)
}

/// The picture's height for `terrain`'s map, px.
fn height_px(terrain: &Terrain) -> u32 {
    let (x0, x1, y0, y1) = extent(terrain);
    let plot_width_px = f64::from(WIDTH_PX - FRAME_PX.0);
    let stretch = y_stretch(x1 - x0, y1 - y0, plot_width_px);
    let plot_height_px =
        ((y1 - y0) * stretch * plot_width_px / (x1 - x0)).clamp(MIN_PLOT_HEIGHT_PX, MAX_PLOT_HEIGHT_PX);
    plot_height_px as u32 + FRAME_PX.1
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    terrain: &Terrain,
    overlay: &[Trajectory],
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Debug| format!("{x:?}");
    root.fill(&WHITE).map_err(|x| e(&x))?;
    draw_map_on(root, terrain, overlay, None)?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Draws the map into `root` (a whole picture or a panel of a figure),
/// `title` replacing the default caption; the y stretch follows the area's
/// shape.
pub fn draw_map_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    terrain: &Terrain,
    overlay: &[Trajectory],
    title: Option<&str>,
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Debug| format!("{x:?}");
    let spec = terrain.spec();
    let (x0, x1, y0, y1) = extent(terrain);
    let (w_px, h_px) = root.dim_in_pixel();
    let plot_width_px = f64::from(w_px.saturating_sub(FRAME_PX.0).max(1));
    let plot_height_px = f64::from(h_px.saturating_sub(FRAME_PX.1).max(1));
    let true_height_px = (y1 - y0) * plot_width_px / (x1 - x0);
    let stretch = (plot_height_px / true_height_px).floor().max(1.0);
    let z_lo = terrain
        .runway_parts()
        .flat_map(|(_, poly)| poly.iter().filter_map(|p| terrain.surface_at(p.x, p.y)).map(|s| s.z_m))
        .fold(f64::INFINITY, f64::min);
    let z_hi = terrain.max_surface_z_m();
    let caption = match title {
        Some(t) => t.to_string(),
        None => format!(
            "{}: finish x = {} m, time limit {} s; runway z {:.2}-{:.2} m (darker = higher)",
            spec.name, spec.finish_x_m, spec.time_limit_s, z_lo, z_hi
        ),
    };
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    let y_desc = if stretch > 1.0 { format!("y [m], left + (stretched ×{stretch})") } else { "y [m], left +".into() };
    chart
        .configure_mesh()
        .x_desc("x [m] (along the runway)")
        .y_desc(y_desc)
        .label_style(("sans-serif", 14))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()
        .map_err(|x| e(&x))?;

    // Runway, shaded by elevation.
    let grey = |z: f64| {
        let t = if z_hi > z_lo { ((z - z_lo) / (z_hi - z_lo)).clamp(0.0, 1.0) } else { 0.0 };
        let g = (LOW_GREY + (HIGH_GREY - LOW_GREY) * t) as u8;
        RGBColor(g, g, g)
    };
    for (_, poly) in terrain.runway_parts() {
        let centre = poly.iter().copied().sum::<glam::DVec2>() / poly.len() as f64;
        let z = terrain.surface_at(centre.x, centre.y).map_or(z_lo, |s| s.z_m);
        let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p.x, p.y)).collect();
        chart.draw_series(std::iter::once(Polygon::new(pts, grey(z).filled()))).map_err(|x| e(&x))?;
    }
    for piece in &spec.pieces {
        if let PieceSpec::Platform(p) = piece {
            let mut pts: Vec<(f64, f64)> = p.polygon_m.iter().map(|v| (v.x, v.y)).collect();
            pts.push(pts[0]);
            chart
                .draw_series(std::iter::once(PathElement::new(pts, PLATFORM_EDGE.stroke_width(2))))
                .map_err(|x| e(&x))?;
        }
    }

    // Obstacles, with their heights.
    for o in &spec.obstacles {
        let colour = if o.occludes { OCCLUDER } else { OBSTACLE };
        let pts: Vec<(f64, f64)> = o.polygon_m.iter().map(|v| (v.x, v.y)).collect();
        let mut ring = pts.clone();
        ring.push(pts[0]);
        chart.draw_series(std::iter::once(Polygon::new(pts, colour.filled()))).map_err(|x| e(&x))?;
        chart.draw_series(std::iter::once(PathElement::new(ring, BLACK.stroke_width(1)))).map_err(|x| e(&x))?;
        let top = o.polygon_m.iter().fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |(x, y), v| (x.max(v.x), y.max(v.y)));
        let left = o.polygon_m.iter().map(|v| v.x).fold(f64::INFINITY, f64::min);
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{} m", (o.height_m * 100.0).round() / 100.0),
                (0.5 * (left + top.0), top.1),
                ("sans-serif", 13).into_font().color(&colour).pos(Pos::new(HPos::Center, VPos::Bottom)),
            )))
            .map_err(|x| e(&x))?;
    }

    // Start arrow (drawn in screen-true proportions: y stretched like the map).
    let (sin, cos) = spec.start.yaw_deg.to_radians().sin_cos();
    let tip = (spec.start.x_m + ARROW_M * cos, spec.start.y_m + ARROW_M * sin / stretch);
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(spec.start.x_m, spec.start.y_m), tip],
            START.stroke_width(3),
        )))
        .map_err(|x| e(&x))?
        .label("start")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 15, y)], START.stroke_width(3)));
    chart
        .draw_series(std::iter::once(Circle::new((spec.start.x_m, spec.start.y_m), 5, START.filled())))
        .map_err(|x| e(&x))?;
    chart
        .draw_series(LineSeries::new([(spec.finish_x_m, y0), (spec.finish_x_m, y1)], FINISH.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("finish")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 15, y)], FINISH.stroke_width(2)));
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![
                (x1 - 0.6 * PAD_M, y1 - 0.6 * PAD_M),
                (x1 - 0.2 * PAD_M, y1 - 0.6 * PAD_M),
                (x1 - 0.2 * PAD_M, y1 - 0.2 * PAD_M),
            ],
            WHITE.mix(0.0).filled(),
        )))
        .map_err(|x| e(&x))?
        .label("occludes (red) / does not (grey)")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], OCCLUDER.filled()));

    for (i, t) in overlay.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                t.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()),
                c.stroke_width(2),
            ))
            .map_err(|x| e(&x))?
            .label(t.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], c.stroke_width(2)));
    }
    super::draw_legend(&mut chart, Some(SeriesLabelPosition::UpperLeft), 14).map_err(|x| e(&x))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sttw_core::terrain::{builtin, generate, BUILTIN_NAMES};

    #[test]
    fn writes_a_png_for_every_builtin_and_a_generated_terrain() {
        let dir = std::env::temp_dir().join(format!("sttw-terrain-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut terrains: Vec<Terrain> = BUILTIN_NAMES.iter().map(|n| builtin(n).unwrap()).collect();
        terrains.push(generate(7, 1.0));
        for t in &terrains {
            let path = dir.join(format!("{}.png", t.name()));
            let line = Trajectory { label: "centre".into(), points: (0..80).map(|k| (k as f64, 0.0)).collect() };
            draw_terrain_map(t, &path, &[line]).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            assert!(bytes.len() > 1000, "{}: {} bytes", t.name(), bytes.len());
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn stretch_is_one_when_the_map_is_tall_enough() {
        assert_eq!(y_stretch(20.0, 20.0, 1700.0), 1.0);
        assert!(y_stretch(100.0, 5.0, 1700.0) > 1.0);
    }
}
