//! Several named series of (x, y) points on one chart, read from a long
//! CSV (`series,x,y`): how a table of checkpoints across many runs is
//! easier to look at than to read (e.g. every fine-tune's validation
//! passes against episodes since its release).

use super::PlotError;
use plotters::prelude::*;
use std::path::Path;

/// One named line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Why a series CSV could not be read.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SeriesCsvError {
    #[error("the header must name the columns series, x and y (found `{0}`)")]
    Header(String),
    #[error("line {line}: {message}")]
    Row { line: usize, message: String },
    #[error("no data rows")]
    Empty,
}

/// The series of a CSV with the header `series,x,y` (columns in any order,
/// more columns ignored), in the order their names first appear; each
/// series' points sorted by x. Blank lines and lines starting with `#` are
/// skipped.
pub fn parse_series_csv(text: &str) -> Result<Vec<Series>, SeriesCsvError> {
    let mut rows = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = rows.next().ok_or(SeriesCsvError::Empty)?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |n: &str| cols.iter().position(|c| *c == n);
    let (Some(is), Some(ix), Some(iy)) = (find("series"), find("x"), find("y")) else {
        return Err(SeriesCsvError::Header(header.to_string()));
    };
    let mut out: Vec<Series> = Vec::new();
    for (i, line) in rows {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let row_err = |message: String| SeriesCsvError::Row { line: i + 1, message };
        let field = |k: usize, what: &str| f.get(k).copied().ok_or_else(|| row_err(format!("no {what} column")));
        let num = |k: usize, what: &str| -> Result<f64, SeriesCsvError> {
            let s = field(k, what)?;
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(row_err(format!("{what} `{s}` is not a finite number"))),
            }
        };
        let name = field(is, "series")?;
        if name.is_empty() {
            return Err(row_err("empty series name".into()));
        }
        let p = (num(ix, "x")?, num(iy, "y")?);
        match out.iter_mut().find(|s| s.name == name) {
            Some(s) => s.points.push(p),
            None => out.push(Series { name: name.to_string(), points: vec![p] }),
        }
    }
    if out.is_empty() {
        return Err(SeriesCsvError::Empty);
    }
    for s in &mut out {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Ok(out)
}

/// What to write around the lines.
#[derive(Debug, Clone, Default)]
pub struct SeriesChart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// Dashed horizontal reference lines, with their legend labels.
    pub hlines: &'a [(f64, String)],
    pub size_px: (u32, u32),
    /// Where the legend goes (pick the emptiest corner).
    pub legend: LegendCorner,
}

/// A corner of the chart for the legend.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LegendCorner {
    UpperLeft,
    UpperRight,
    LowerLeft,
    #[default]
    LowerRight,
}

impl LegendCorner {
    fn position(self) -> SeriesLabelPosition {
        match self {
            LegendCorner::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendCorner::UpperRight => SeriesLabelPosition::UpperRight,
            LegendCorner::LowerLeft => SeriesLabelPosition::LowerLeft,
            LegendCorner::LowerRight => SeriesLabelPosition::LowerRight,
        }
    }
}

/// Tick labels with as many decimals as the axis span needs (none for
/// counts over tens, so "240" and not "240.0").
fn tick_label(span: f64) -> impl Fn(&f64) -> String {
    let scientific = !(1e-3..1e7).contains(&span);
    let decimals = if span >= 20.0 {
        0
    } else if span >= 2.0 {
        1
    } else {
        2
    };
    move |v: &f64| if scientific { format!("{v:.2e}") } else { format!("{v:.decimals$}") }
}

/// Distinct colours for up to a dozen lines (then they repeat).
const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(128, 0, 0),
];

/// Draws `series` as lines with markers to the PNG `path`.
pub fn draw_series(series: &[Series], chart: &SeriesChart, path: &Path) -> Result<(), PlotError> {
    super::write_png(path, size_of(chart), |root| draw_on(&root, series, chart).map_err(|e| PlotError::draw(path, e)))
}

fn size_of(chart: &SeriesChart) -> (u32, u32) {
    if chart.size_px.0 == 0 || chart.size_px.1 == 0 {
        (1100, 650)
    } else {
        chart.size_px
    }
}

/// The chart on any plotters backend (a PNG file, or memory in the tests).
fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    series: &[Series],
    chart: &SeriesChart,
) -> Result<(), String> {
    super::ensure_font();
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let pts = || series.iter().flat_map(|s| s.points.iter().copied());
    let (Some((x0, x1)), Some((y0, y1))) = (
        super::finite_extent(pts().map(|p| p.0)),
        super::finite_extent(pts().map(|p| p.1).chain(chart.hlines.iter().map(|h| h.0))),
    ) else {
        return Err("no points to draw".into());
    };
    // Any finite data gives a finite span (±1e308 included): see axis_range.
    let xr = super::axis_range(x0, x1, 0.03, 0.5);
    let yr = super::axis_range(y0, y1, 0.05, 0.5);
    let ((x0, x1), (y0, y1)) = (xr, yr);
    let at = |p: (f64, f64)| (super::clamp_to(p.0, xr), super::clamp_to(p.1, yr));
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut c = ChartBuilder::on(root)
        .caption(chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        // Room for a signed exponent label (`-1.00e300`) where ticks need one.
        .y_label_area_size(if (1e-3..1e7).contains(&(y1 - y0)) { 55 } else { 80 })
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    let (fx, fy) = (tick_label(x1 - x0), tick_label(y1 - y0));
    c.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(&e))?;
    for (y, label) in chart.hlines {
        let y = &super::clamp_to(*y, yr);
        let ends: Vec<f64> = (0..=120).map(|k| x0 + (x1 - x0) * k as f64 / 120.0).collect();
        c.draw_series(
            ends.chunks(2)
                .filter(|d| d.len() == 2)
                .map(|d| PathElement::new(vec![(d[0], *y), (d[1], *y)], BLACK.stroke_width(2))),
        )
        .map_err(|e| err(&e))?
        .label(label.as_str())
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    }
    for (k, s) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        c.draw_series(LineSeries::new(s.points.iter().map(|p| at(*p)), colour.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        c.draw_series(s.points.iter().map(|p| Circle::new(at(*p), 3, colour.filled()))).map_err(|e| err(&e))?;
    }
    super::draw_legend(&mut c, Some(chart.legend.position()), 13).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_are_grouped_in_first_appearance_order_and_sorted_by_x() {
        let s = parse_series_csv("# a comment\nx,series,y,note\n50,b,2,-\n0,a,1,\n\n-10,b,3,\n").unwrap();
        assert_eq!(
            s,
            vec![
                Series { name: "b".into(), points: vec![(-10.0, 3.0), (50.0, 2.0)] },
                Series { name: "a".into(), points: vec![(0.0, 1.0)] },
            ]
        );
    }

    #[test]
    fn tick_labels_carry_the_decimals_the_span_needs() {
        assert_eq!(tick_label(300.0)(&240.0), "240");
        assert_eq!(tick_label(5.0)(&1.25), "1.2");
        assert_eq!(tick_label(0.5)(&0.125), "0.12");
    }

    #[test]
    fn bad_csv_is_named_not_drawn() {
        assert_eq!(parse_series_csv(""), Err(SeriesCsvError::Empty));
        assert_eq!(parse_series_csv("series,x,y\n"), Err(SeriesCsvError::Empty));
        assert!(matches!(parse_series_csv("name,x,y\na,1,2\n"), Err(SeriesCsvError::Header(_))));
        let e = parse_series_csv("series,x,y\na,1,2\na,two,3\n").unwrap_err();
        assert_eq!(e, SeriesCsvError::Row { line: 3, message: "x `two` is not a finite number".into() });
        assert!(matches!(parse_series_csv("series,x,y\na,1\n"), Err(SeriesCsvError::Row { line: 2, .. })));
        assert!(matches!(parse_series_csv("series,x,y\na,1,NaN\n"), Err(SeriesCsvError::Row { line: 2, .. })));
        assert!(matches!(parse_series_csv("series,x,y\n,1,2\n"), Err(SeriesCsvError::Row { line: 2, .. })));
    }

    #[test]
    fn every_line_is_drawn_in_its_own_colour_and_a_png_is_written() {
        let series = parse_series_csv("series,x,y\na,0,0\na,10,10\nb,0,10\nb,10,0\n").unwrap();
        let hlines = [(5.0, "reference".to_string())];
        let chart = SeriesChart {
            title: "t",
            x_label: "x",
            y_label: "y",
            hlines: &hlines,
            size_px: (400, 300),
            legend: LegendCorner::UpperLeft,
        };
        let mut rgb = vec![0u8; 400 * 300 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (400, 300)).into_drawing_area();
            draw_on(&root, &series, &chart).unwrap();
        }
        let has = |c: RGBColor| rgb.chunks(3).any(|p| p == [c.0, c.1, c.2]);
        assert!(has(PALETTE[0]) && has(PALETTE[1]), "both lines are drawn in their colours");
        assert!(!has(PALETTE[2]), "no third colour for two series");

        let dir = std::env::temp_dir().join(format!("sttw-series-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.png");
        draw_series(&series, &chart, &path).unwrap();
        assert_eq!(&std::fs::read(&path).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
        std::fs::remove_dir_all(&dir).ok();
    }
}
