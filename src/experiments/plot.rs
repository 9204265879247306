//! Plots as PNG files (plotters, bitmap backend).

use std::path::Path;

use plotters::prelude::*;

use super::ExperimentError;

/// A line plot of `series` (one value per iteration) against the iteration, log-scaled
/// in y when every value is positive; written atomically ([`crate::files::write_atomic`]).
pub fn loss_curve(
    path: &Path,
    title: &str,
    series: &[(&str, &[f64])],
) -> Result<(), ExperimentError> {
    Ok(crate::files::write_atomic_with_path(path, |tmp| {
        draw_loss_curve(tmp, title, series).map_err(std::io::Error::other)
    })?)
}

fn draw_loss_curve(
    path: &Path,
    title: &str,
    series: &[(&str, &[f64])],
) -> Result<(), ExperimentError> {
    let plot_err = |e: String| ExperimentError::Plot(format!("{}: {e}", path.display()));
    let root = BitMapBackend::new(path, (640, 400)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(e.to_string()))?;
    let n = series
        .iter()
        .map(|(_, v)| v.len())
        .max()
        .unwrap_or(0)
        .max(2);
    let values = series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if lo.is_finite() && lo > 0.0 {
        (lo * 0.8, hi * 1.25)
    } else {
        (1e-12, 1.0)
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0..n, (lo..hi).log_scale())
        .map_err(|e| plot_err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("iteration")
        .y_desc("loss")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|e| plot_err(e.to_string()))?;
    for (i, (label, values)) in series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                values
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| **v > 0.0)
                    .map(|(k, v)| (k, *v)),
                colour.stroke_width(2),
            ))
            .map_err(|e| plot_err(e.to_string()))?
            .label(*label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| plot_err(e.to_string()))?;
    root.present().map_err(|e| plot_err(e.to_string()))
}
