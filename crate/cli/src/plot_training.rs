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
    /// Output PNG (default: RUN/training.png).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Moving-average window, episodes (Fig. 16: 30).
    #[arg(long, default_value_t = 30)]
    pub window: usize,
}

/// Columns `names` of a CSV with a header, as numbers (rows that do not
/// parse are skipped, and so are exploring-start episodes: rows whose
/// `from_start` column, where there is one, says `false`).
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let from_start = header.iter().position(|h| *h == "from_start");
    let idx: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).with_context(|| format!("{} has no column `{n}`", path.display())))
        .collect::<Result<_>>()?;
    let mut cols = vec![Vec::new(); names.len()];
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if from_start.is_some_and(|i| f.get(i) == Some(&"false")) {
            continue;
        }
        let row: Option<Vec<f64>> = idx.iter().map(|i| f.get(*i).and_then(|s| s.parse().ok())).collect();
        if let Some(row) = row {
            for (c, v) in cols.iter_mut().zip(row) {
                c.push(v);
            }
        }
    }
    Ok(cols)
}

/// Trailing moving average over up to `window` values.
pub fn moving_average(v: &[f64], window: usize) -> Vec<f64> {
    let w = window.max(1);
    let mut sum = 0.0;
    v.iter()
        .enumerate()
        .map(|(i, x)| {
            sum += x;
            if i >= w {
                sum -= v[i - w];
            }
            sum / (i + 1).min(w) as f64
        })
        .collect()
}

pub fn run(args: &PlotTrainingArgs) -> Result<()> {
    let cols = read_columns(&args.run.join("episodes.csv"), &["episode", "return", "max_distance_m"])?;
    let (ep, ret, dist) = (&cols[0], &cols[1], &cols[2]);
    if ep.is_empty() {
        bail!("{} has no episodes yet", args.run.join("episodes.csv").display());
    }
    let eval = read_columns(&args.run.join("eval.csv"), &["episode", "max_distance_m"]).ok();
    let avg_ret = moving_average(ret, args.window);
    let avg_dist = moving_average(dist, args.window);
    let out = args.out.clone().unwrap_or_else(|| args.run.join("training.png"));
    crate::plot::ensure_font();
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("drawing {}: {e}", out.display());
    let root = crate::plot::bitmap(&out, (1000, 800))?.into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(400);
    let x_max = ep.last().copied().unwrap_or(1.0).max(1.0);
    let w = args.window;
    let panels: [(&DrawingArea<_, _>, String, &str, &[f64]); 2] = [
        (&top, format!("(a) average reward of the last {w} episodes"), "reward", &avg_ret),
        (&bottom, format!("(b) average max distance of the last {w} episodes"), "distance [m]", &avg_dist),
    ];
    for (i, (area, caption, unit, ys)) in panels.into_iter().enumerate() {
        let mut lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
        let mut hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if i == 1 {
            if let Some(e) = &eval {
                hi = e[1].iter().copied().fold(hi, f64::max);
            }
            lo = lo.min(0.0);
        }
        let pad = ((hi - lo) * 0.05).max(0.5);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..x_max, (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc(unit)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(ep.iter().copied().zip(ys.iter().copied()), BLUE.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label("TD3 (training, with noise)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        if i == 1 {
            if let Some(e) = &eval {
                chart
                    .draw_series(e[0].iter().zip(&e[1]).map(|(x, y)| Circle::new((*x, *y), 3, RED.filled())))
                    .map_err(|e| err(&e))?
                    .label("deterministic evaluation")
                    .legend(|(x, y)| Circle::new((x + 10, y), 3, RED.filled()));
            }
            crate::plot::draw_legend(&mut chart, Some(SeriesLabelPosition::LowerRight), 13).map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    println!("wrote {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_uses_the_trailing_window() {
        assert_eq!(moving_average(&[1.0, 3.0, 5.0, 7.0], 2), vec![1.0, 2.0, 4.0, 6.0]);
    }
}
