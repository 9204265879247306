//! `dexgrasp sweep`: the seed's starting-height table (its Table I), in parallel.

use std::path::Path;

use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

use super::{ExperimentError, GraspOptions, progress_bar, run_grasp};
use crate::scene::Scene;
use crate::synthesis::SynthesisSettings;

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// Starting height H \[m\].
    pub height: f64,
    /// The palm height the grasp was synthesised from \[m\].
    pub grasp_height: f64,
    /// Q+.
    pub q_plus: Option<f64>,
    /// Q− (`None`: not available).
    pub q_minus: Option<f64>,
    /// ε.
    pub epsilon: Option<f64>,
    /// Closure (and, when validated, lift and hold) succeeded.
    pub success: bool,
    /// Disturbance directions passed (0–6), when validated.
    pub disturbance_passed: Option<usize>,
    /// Synthesis time \[ms\].
    pub synthesis_ms: f64,
    /// Synthesis and validation time \[ms\].
    pub total_ms: f64,
}

/// Runs one grasp per starting height, in parallel (rayon), with a progress bar.
pub fn run_sweep(
    scene: &Scene,
    heights: &[f64],
    options: &GraspOptions,
) -> Result<Vec<SweepRow>, ExperimentError> {
    let bar = progress_bar(heights.len() as u64, "sweep");
    let rows = heights
        .par_iter()
        .map(|&height| {
            let opts = GraspOptions {
                synthesis: SynthesisSettings {
                    height,
                    ..options.synthesis.clone()
                },
                validation: options.validation.clone(),
            };
            let run = run_grasp(scene, &opts, None)?;
            bar.inc(1);
            Ok(SweepRow {
                height,
                grasp_height: run.synthesis.grasp_height,
                q_plus: run.q_plus,
                q_minus: run.q_minus,
                epsilon: run.epsilon,
                success: run.success,
                disturbance_passed: run.disturbance_passed,
                synthesis_ms: run.synthesis_ms,
                total_ms: run.total_ms,
            })
        })
        .collect::<Result<Vec<_>, ExperimentError>>();
    bar.finish_and_clear();
    rows
}

fn fmt_opt(v: Option<f64>, precision: usize) -> String {
    v.map_or("N/A".to_string(), |v| format!("{v:.precision$e}"))
}

/// The table in Markdown.
pub fn sweep_markdown(rows: &[SweepRow]) -> String {
    let mut out = String::from(
        "| starting height [m] | grasp height [m] | Q+ | Q− | ε | success | disturbance (of 6) | synthesis ms | total ms |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        out += &format!(
            "| {:.2} | {:.2} | {} | {} | {} | {} | {} | {:.0} | {:.0} |\n",
            r.height,
            r.grasp_height,
            fmt_opt(r.q_plus, 1),
            fmt_opt(r.q_minus, 2),
            fmt_opt(r.epsilon, 2),
            if r.success { "yes" } else { "no" },
            r.disturbance_passed.map_or("-".into(), |d| d.to_string()),
            r.synthesis_ms,
            r.total_ms
        );
    }
    out
}

/// A plot of −Q− against the starting height; successes green, failures red; written
/// atomically ([`crate::files::write_atomic`]).
pub fn sweep_plot(rows: &[SweepRow], path: &Path) -> Result<(), ExperimentError> {
    Ok(crate::files::write_atomic_with_path(path, |tmp| {
        draw_sweep_plot(rows, tmp).map_err(std::io::Error::other)
    })?)
}

fn draw_sweep_plot(rows: &[SweepRow], path: &Path) -> Result<(), ExperimentError> {
    let err = |e: String| ExperimentError::Plot(format!("{}: {e}", path.display()));
    let root = BitMapBackend::new(path, (640, 400)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let (lo, hi) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.height), b.max(r.height))
        });
    let top = rows
        .iter()
        .filter_map(|r| r.q_minus)
        .map(|q| -q)
        .fold(1e-3, f64::max)
        * 1.2;
    let mut chart = ChartBuilder::on(&root)
        .caption("starting height vs. closure margin −Q−", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d((lo - 0.01)..(hi + 0.01), 0.0..top)
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("starting height [m]")
        .y_desc("−Q−")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(rows.iter().map(|r| {
            let colour = if r.success { GREEN } else { RED };
            Circle::new(
                (r.height, r.q_minus.map_or(0.0, |q| -q)),
                6,
                colour.filled(),
            )
        }))
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))
}
