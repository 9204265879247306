//! `dexgrasp sweep`: the seed's starting-height table (its Table I), in parallel.

use std::path::Path;

use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

use super::{ExperimentError, GraspOptions, GraspRun, progress_bar, run_grasp};
use crate::scene::Scene;
use crate::synthesis::SynthesisSettings;

/// One method's grasp at one starting height.
#[derive(Debug, Clone, Serialize)]
pub struct SweepCell {
    /// Closure (and, when validated, lift and hold) succeeded.
    pub success: bool,
    /// The palm distance the grasp was synthesised from \[m\].
    pub grasp_height: f64,
    /// Q+.
    pub q_plus: Option<f64>,
    /// Q− (`None`: not available).
    pub q_minus: Option<f64>,
    /// ε.
    pub epsilon: Option<f64>,
    /// Lifted and held, when validated.
    pub lifted: Option<bool>,
    /// How far the object rose in the lift \[m\], when it got that far.
    pub object_rise: Option<f64>,
    /// Disturbance directions passed (0–6), when validated.
    pub disturbance_passed: Option<usize>,
    /// Why it failed (synthesis or physics), one line; `None` on success.
    pub failure: Option<String>,
    /// Synthesis time \[ms\].
    pub synthesis_ms: f64,
    /// Synthesis and validation time \[ms\].
    pub total_ms: f64,
}

/// One row of the table: both methods from one starting height.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// Starting height H \[m\].
    pub height: f64,
    /// Ours: palm distances searched from H down to 0.09 m, the nearest that
    /// closes wins ([`SynthesisSettings::distance_search`]).
    pub ours: SweepCell,
    /// The seed's method: synthesis at exactly H.
    pub fixed_height: SweepCell,
}

/// Runs, per starting height, our synthesis and the seed's fixed-height one
/// (each validated when `options` says so), all in parallel (rayon), with a
/// progress bar. `options.synthesis.distance_search` is ignored: both are run.
pub fn run_sweep(
    scene: &Scene,
    heights: &[f64],
    options: &GraspOptions,
) -> Result<Vec<SweepRow>, ExperimentError> {
    let bar = progress_bar(2 * heights.len() as u64, "sweep");
    let jobs: Vec<(f64, bool)> = heights
        .iter()
        .flat_map(|&h| [(h, true), (h, false)])
        .collect();
    let cells = jobs
        .par_iter()
        .map(|&(height, distance_search)| {
            let opts = GraspOptions {
                synthesis: SynthesisSettings {
                    height,
                    distance_search,
                    ..options.synthesis.clone()
                },
                validation: options.validation.clone(),
                dexgraspbench: options.dexgraspbench,
            };
            let run = run_grasp(scene, &opts, None)?;
            bar.inc(1);
            Ok(cell_of(&run))
        })
        .collect::<Result<Vec<_>, ExperimentError>>();
    bar.finish_and_clear();
    let mut cells = cells?.into_iter();
    Ok(heights
        .iter()
        .map(|&height| SweepRow {
            height,
            ours: cells.next().expect("two cells per height"),
            fixed_height: cells.next().expect("two cells per height"),
        })
        .collect())
}

fn cell_of(run: &GraspRun) -> SweepCell {
    let validation = run.validation.as_ref();
    let failure = match (
        &run.synthesis.reason,
        validation.and_then(|v| v.failure.as_ref()),
    ) {
        (Some(why), _) => Some(format!("synthesis: {why}")),
        (None, Some(f)) => Some(format!("physics: {f}")),
        (None, None) => None,
    };
    SweepCell {
        success: run.success,
        grasp_height: run.synthesis.grasp_height,
        q_plus: run.q_plus,
        q_minus: run.q_minus,
        epsilon: run.epsilon,
        lifted: validation.map(|v| v.success),
        object_rise: validation
            .and_then(|v| v.lift.as_ref())
            .map(|l| l.object_rise),
        disturbance_passed: run.disturbance_passed,
        failure,
        synthesis_ms: run.synthesis_ms,
        total_ms: run.total_ms,
    }
}

fn fmt_opt(v: Option<f64>, precision: usize) -> String {
    v.map_or("N/A".to_string(), |v| format!("{v:.precision$e}"))
}

/// One method's columns: success, grasp height, Q−, lift (held, and the
/// object's rise in metres), disturbance.
fn cell_columns(c: &SweepCell) -> String {
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    let lift = match (c.lifted, c.object_rise) {
        // A rise within ±0.5 mm is the object settling, not a lift: print 0.
        (Some(held), Some(r)) => format!(
            "{} ({:.3})",
            yes_no(held),
            if r.abs() < 5e-4 { 0.0 } else { r }
        ),
        (Some(held), None) => yes_no(held).to_string(),
        (None, _) => "-".into(),
    };
    format!(
        "{} | {:.2} | {} | {lift} | {}",
        yes_no(c.success),
        c.grasp_height,
        fmt_opt(c.q_minus, 2),
        c.disturbance_passed.map_or("-".into(), |d| d.to_string()),
    )
}

/// The table in Markdown: per starting height, ours beside the seed's
/// fixed-height method (success = closure and lift and hold; grasp height; Q−;
/// lift: held, and how far the object rose \[m\]; disturbance directions
/// passed), then both synthesis times.
pub fn sweep_markdown(rows: &[SweepRow]) -> String {
    let mut out = String::from(
        "| starting height [m] | ours: success | grasp height [m] | Q− | lift (rise [m]) | disturbance (of 6) \
         | fixed height: success | grasp height [m] | Q− | lift (rise [m]) | disturbance (of 6) \
         | synthesis ms (ours / fixed) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        out += &format!(
            "| {:.2} | {} | {} | {:.0} / {:.0} |\n",
            r.height,
            cell_columns(&r.ours),
            cell_columns(&r.fixed_height),
            r.ours.synthesis_ms,
            r.fixed_height.synthesis_ms,
        );
    }
    out
}

/// A plot of −Q− against the starting height: ours as circles, the seed's
/// fixed-height method as triangles; successes green, failures red; written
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
        .flat_map(|r| [r.ours.q_minus, r.fixed_height.q_minus])
        .flatten()
        .map(|q| -q)
        .fold(1e-3, f64::max)
        * 1.2;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "starting height vs. closure margin −Q− (○ ours, △ fixed height)",
            ("sans-serif", 18),
        )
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
    let point = |r: &SweepRow, c: &SweepCell| {
        let colour = if c.success { GREEN } else { RED };
        ((r.height, c.q_minus.map_or(0.0, |q| -q).max(0.0)), colour)
    };
    chart
        .draw_series(rows.iter().map(|r| {
            let (at, colour) = point(r, &r.ours);
            Circle::new(at, 6, colour.filled())
        }))
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(rows.iter().map(|r| {
            let (at, colour) = point(r, &r.fixed_height);
            TriangleMarker::new(at, 7, colour.stroke_width(2))
        }))
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(success: bool, grasp_height: f64, q_minus: Option<f64>) -> SweepCell {
        SweepCell {
            success,
            grasp_height,
            q_plus: Some(0.0),
            q_minus,
            epsilon: None,
            lifted: Some(success),
            object_rise: success.then_some(0.2),
            disturbance_passed: Some(6),
            failure: (!success).then(|| "synthesis: no force closure".into()),
            synthesis_ms: 3.0,
            total_ms: 100.0,
        }
    }

    #[test]
    fn the_table_puts_both_methods_side_by_side() {
        let rows = [SweepRow {
            height: 0.18,
            ours: cell(true, 0.09, Some(-6.25e-3)),
            fixed_height: cell(false, 0.18, None),
        }];
        let table = sweep_markdown(&rows);
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(lines.len(), 3);
        let columns = |l: &str| l.matches('|').count() - 1;
        assert_eq!(columns(lines[0]), columns(lines[1]));
        assert_eq!(columns(lines[0]), columns(lines[2]));
        assert_eq!(
            lines[2],
            "| 0.18 | yes | 0.09 | -6.25e-3 | yes (0.200) | 6 | no | 0.18 | N/A | no | 6 | 3 / 3 |"
        );
        let json = serde_json::to_value(&rows[0]).unwrap();
        assert_eq!(json["fixed_height"]["grasp_height"], 0.18);
        assert_eq!(json["ours"]["lifted"], true);
    }
}
