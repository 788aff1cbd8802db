//! `sttw plot-training`: Fig. 16-style learning curves of a run: (a) the
//! average reward and (b) the average max distance of the last 30
//! episodes, against the episode; evaluation episodes as dots in (b).

use anyhow::{bail, Context, Result};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct PlotTrainingArgs {
    /// The run directory (holds episodes.csv, maybe eval.csv).
    pub run: PathBuf,
    /// Output PNG, ending in .png (default: RUN/training.png).
    #[arg(long, value_parser = crate::files::png_path)]
    pub out: Option<PathBuf>,
    /// Moving-average window, episodes, 1 to 100000 (Fig. 16: 30; a window
    /// past the longest run's episodes only repeats the overall mean).
    #[arg(long, default_value_t = 30, value_parser = window)]
    pub window: usize,
}

/// Largest `--window` (plot-training, study): more episodes than any run has.
pub const MAX_WINDOW: usize = 100_000;

/// `--window`: 1 to [`MAX_WINDOW`] episodes.
pub fn window(text: &str) -> Result<usize, String> {
    crate::files::count_in(text, 1, MAX_WINDOW as u64, "episodes").map(|n| n as usize)
}

/// Warnings said about one file before the rest are counted.
const MAX_WARNINGS: usize = 10;

/// Columns `names` of a CSV with a header, as numbers (rows that do not
/// parse are skipped, and so are exploring-start episodes: rows whose
/// `from_start` column, where there is one, says `false`). A value that
/// is NaN or infinite skips its row with a warning on standard error
/// naming the line and the column. The file is read bounded
/// ([`crate::files::MAX_CSV_BYTES`], regular files only).
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>> {
    let text = crate::files::read_text(path, crate::files::MAX_CSV_BYTES, "CSV")?;
    let (cols, warnings) = parse_columns(&text, &path.display().to_string(), names)?;
    for w in &warnings {
        eprintln!("{w}");
    }
    Ok(cols)
}

/// [`read_columns`] on `text` read from `origin`: the columns and the
/// warnings (at most [`MAX_WARNINGS`] lines and one that counts the rest).
pub fn parse_columns(text: &str, origin: &str, names: &[&str]) -> Result<(Vec<Vec<f64>>, Vec<String>)> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').map(str::trim).collect();
    let from_start = header.iter().position(|h| *h == "from_start");
    let idx: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).with_context(|| format!("{origin} has no column `{n}`")))
        .collect::<Result<_>>()?;
    let mut cols = vec![Vec::new(); names.len()];
    let (mut warnings, mut skipped) = (Vec::new(), 0usize);
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if from_start.is_some_and(|i| f.get(i) == Some(&"false")) {
            continue;
        }
        let row: Option<Vec<f64>> = idx.iter().map(|i| f.get(*i).and_then(|s| s.trim().parse().ok())).collect();
        let Some(row) = row else { continue };
        if let Some(c) = row.iter().position(|v| !v.is_finite()) {
            skipped += 1;
            if warnings.len() < MAX_WARNINGS {
                warnings.push(format!(
                    "warning: {origin}: line {}: column `{}` is {}, not a finite number; the row is skipped",
                    k + 2,
                    names[c],
                    row[c]
                ));
            }
            continue;
        }
        for (c, v) in cols.iter_mut().zip(row) {
            c.push(v);
        }
    }
    if skipped > warnings.len() {
        warnings.push(format!(
            "warning: {origin}: {} more rows with values that are not finite skipped",
            skipped - warnings.len()
        ));
    }
    Ok((cols, warnings))
}

/// Trailing moving average over up to `window` values. The running sum
/// adds each value over the window, so finite input never overflows it.
pub fn moving_average(v: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let mut sum = 0.0;
    v.iter()
        .enumerate()
        .map(|(i, x)| {
            sum += x / w as f64;
            if i >= w {
                sum -= v[i - w] / w as f64;
            }
            sum * (w as f64 / (i + 1).min(w) as f64)
        })
        .collect()
}

pub fn run(args: &PlotTrainingArgs) -> Result<()> {
    let episodes = args.run.join("episodes.csv");
    let out = args.out.clone().unwrap_or_else(|| args.run.join("training.png"));
    let eval_csv = args.run.join("eval.csv");
    crate::files::check_distinct(&[("episode log", &episodes), ("evaluation log", &eval_csv)], &[("--out", &out)])?;
    let cols = read_columns(&episodes, &["episode", "return", "max_distance_m"])?;
    let (ep, ret, dist) = (&cols[0], &cols[1], &cols[2]);
    if ep.is_empty() {
        bail!("{} has no episodes yet", episodes.display());
    }
    // An evaluation log is optional (and one of an older layout is left out).
    let eval = eval_csv.is_file().then(|| read_columns(&eval_csv, &["episode", "max_distance_m"]).ok()).flatten();
    let avg_ret = moving_average(ret, args.window);
    let avg_dist = moving_average(dist, args.window);
    crate::plot::ensure_font();
    crate::plot::write_png(&out, (1000, 800), |root| {
        draw(&root, &out, ep, [&avg_ret, &avg_dist], eval.as_deref(), args.window)
    })?;
    println!("wrote {}", out.display());
    Ok(())
}

/// The two panels on `root`, presented; errors name `out`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    out: &Path,
    ep: &[f64],
    avgs: [&[f64]; 2],
    eval: Option<&[Vec<f64>]>,
    w: usize,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("drawing {}: {e}", out.display());
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(400);
    let (_, x_last) = crate::plot::finite_extent(ep.iter().copied()).unwrap_or((0.0, 1.0));
    let x_range = crate::plot::axis_range(0.0, x_last.max(1.0), 0.0, 0.0);
    let panels: [(&DrawingArea<_, _>, String, &str, &[f64]); 2] = [
        (&top, format!("(a) average reward of the last {w} episodes"), "reward", avgs[0]),
        (&bottom, format!("(b) average max distance of the last {w} episodes"), "distance [m]", avgs[1]),
    ];
    for (i, (area, caption, unit, ys)) in panels.into_iter().enumerate() {
        let mut values: Vec<f64> = ys.to_vec();
        if i == 1 {
            if let Some(e) = eval {
                values.extend(&e[1]);
            }
            values.push(0.0);
        }
        let (lo, hi) = crate::plot::finite_extent(values).unwrap_or((0.0, 0.0));
        let y_range = crate::plot::axis_range(lo, hi, 0.05, 0.5);
        let at = |x: f64, y: f64| (crate::plot::clamp_to(x, x_range), crate::plot::clamp_to(y, y_range));
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc(unit)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        let line = ep.iter().zip(ys).filter(|(x, y)| x.is_finite() && y.is_finite()).map(|(x, y)| at(*x, *y));
        chart
            .draw_series(LineSeries::new(line, BLUE.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label("TD3 (training, with noise)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        if i == 1 {
            if let Some(e) = eval {
                chart
                    .draw_series(e[0].iter().zip(&e[1]).map(|(x, y)| Circle::new(at(*x, *y), 3, RED.filled())))
                    .map_err(|e| err(&e))?
                    .label("deterministic evaluation")
                    .legend(|(x, y)| Circle::new((x + 10, y), 3, RED.filled()));
            }
            crate::plot::draw_legend(&mut chart, Some(SeriesLabelPosition::LowerRight), 13).map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_uses_the_trailing_window() {
        assert_eq!(moving_average(&[1.0, 3.0, 5.0, 7.0], 2), vec![1.0, 2.0, 4.0, 6.0]);
        assert!(moving_average(&[1e308, 1e308, 1e308], 2).iter().all(|v| v.is_finite()));
    }

    #[test]
    fn a_value_that_is_not_finite_skips_its_row_with_a_warning_naming_line_and_column() {
        let text = "episode,return,max_distance_m\n1,2,3\n2,NaN,3\n3,4,inf\n4,5,6\n";
        let (cols, warnings) = parse_columns(text, "r/episodes.csv", &["episode", "return", "max_distance_m"]).unwrap();
        assert_eq!(cols[0], vec![1.0, 4.0]);
        assert_eq!(
            warnings,
            vec![
                "warning: r/episodes.csv: line 3: column `return` is NaN, not a finite number; the row is skipped",
                "warning: r/episodes.csv: line 4: column `max_distance_m` is inf, not a finite number; the row is skipped",
            ]
        );
        let many = "episode,return\n".to_string() + &"1,NaN\n".repeat(25);
        let (_, warnings) = parse_columns(&many, "f", &["episode", "return"]).unwrap();
        assert_eq!(warnings.len(), MAX_WARNINGS + 1);
        assert!(warnings[MAX_WARNINGS].contains("15 more rows"), "{warnings:?}");
    }

    #[test]
    fn the_window_is_bounded() {
        assert_eq!(window("30"), Ok(30));
        for bad in ["0", "100001", "-1", "18446744073709551616", "x"] {
            assert!(window(bad).unwrap_err().contains("from 1 to 100000"), "{bad}");
        }
    }
}
