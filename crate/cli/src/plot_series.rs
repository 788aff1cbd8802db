//! `sttw plot-series`: named (x, y) series from a long CSV (`series,x,y`)
//! as lines on one PNG, e.g. every fine-tune's validation passes against
//! episodes since its release (`models/td3-training/releases.csv`).

use crate::plot::series::{draw_series, parse_series_csv, LegendCorner, SeriesChart};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct PlotSeriesArgs {
    /// The CSV: a header naming the columns `series`, `x` and `y`, one row per point.
    pub csv: PathBuf,
    /// Output PNG, ending in .png (default: the CSV's path with `.png`).
    #[arg(long, value_parser = crate::files::png_path)]
    pub out: Option<PathBuf>,
    #[arg(long, default_value = "")]
    pub title: String,
    #[arg(long, default_value = "x")]
    pub x_label: String,
    #[arg(long, default_value = "y")]
    pub y_label: String,
    /// A dashed horizontal reference line, `VALUE:LABEL` (repeatable).
    #[arg(long, value_name = "VALUE:LABEL")]
    pub hline: Vec<String>,
    /// The chart corner for the legend.
    #[arg(long, value_enum, default_value = "lower-right")]
    pub legend: LegendCorner,
}

/// `VALUE:LABEL` as a number and its label.
fn parse_hline(s: &str) -> Result<(f64, String)> {
    let (v, label) = s.split_once(':').with_context(|| format!("--hline `{s}`: expected VALUE:LABEL"))?;
    match v.trim().parse::<f64>() {
        Ok(y) if y.is_finite() => Ok((y, label.to_string())),
        _ => bail!("--hline `{s}`: `{v}` is not a finite number"),
    }
}

pub fn run(args: &PlotSeriesArgs) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| args.csv.with_extension("png"));
    crate::files::check_distinct(&[("CSV", &args.csv)], &[("--out", &out)])?;
    // Bounded, regular files only: never /dev/zero or a FIFO.
    let text = crate::files::read_text(&args.csv, crate::files::MAX_CSV_BYTES, "CSV")?;
    let series = parse_series_csv(&text).with_context(|| format!("{}", args.csv.display()))?;
    let hlines = args.hline.iter().map(|h| parse_hline(h)).collect::<Result<Vec<_>>>()?;
    let limit = crate::plot::AXIS_LIMIT;
    let beyond = series.iter().flat_map(|s| &s.points).filter(|p| p.0.abs() > limit || p.1.abs() > limit).count();
    if beyond > 0 {
        eprintln!("warning: {}: {beyond} points beyond ±{limit:e} are drawn on the chart's edge", args.csv.display());
    }
    let chart = SeriesChart {
        title: &args.title,
        x_label: &args.x_label,
        y_label: &args.y_label,
        hlines: &hlines,
        size_px: (0, 0),
        legend: args.legend,
    };
    draw_series(&series, &chart, &out)?;
    println!("wrote {} ({} series)", out.display(), series.len());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_lines_parse_or_say_why_not() {
        assert_eq!(parse_hline("233:the committed model").unwrap(), (233.0, "the committed model".to_string()));
        assert_eq!(parse_hline("1.5:a:b").unwrap(), (1.5, "a:b".to_string()));
        assert!(parse_hline("233").unwrap_err().to_string().contains("VALUE:LABEL"));
        assert!(parse_hline("inf:x").unwrap_err().to_string().contains("not a finite number"));
    }

    #[test]
    fn a_missing_or_malformed_csv_is_an_error_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("sttw-plot-series-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let args = |csv: PathBuf| PlotSeriesArgs {
            csv,
            out: Some(dir.join("o.png")),
            title: String::new(),
            x_label: "x".into(),
            y_label: "y".into(),
            hline: vec![],
            legend: LegendCorner::LowerRight,
        };
        assert!(run(&args(dir.join("none.csv"))).unwrap_err().to_string().contains("none.csv"));
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, "series,x,y\na,1,oops\n").unwrap();
        let e = format!("{:#}", run(&args(bad)).unwrap_err());
        assert!(e.contains("bad.csv") && e.contains("line 2"), "{e}");
        let good = dir.join("good.csv");
        std::fs::write(&good, "series,x,y\na,1,2\na,2,3\n").unwrap();
        run(&args(good)).unwrap();
        assert!(dir.join("o.png").is_file());
        std::fs::remove_dir_all(&dir).ok();
    }
}
