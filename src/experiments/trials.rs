//! `dexgrasp bench grasp`: randomised grasp trials with confidence intervals.
//!
//! Trial i draws, from its own generator seeded by (seed, i): the object's
//! position on the table ±2 cm in x and y, its yaw in [−π, π), its mass in
//! [0.05, 0.5] kg and its friction in [0.5, 1.5]; then synthesises and validates
//! a grasp. Trials run in parallel (rayon) and, being seeded one by one, give the
//! same table for the same seed on any number of threads.

use std::path::Path;
use std::time::Instant;

use nalgebra::UnitQuaternion;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::{
    ExperimentError, GraspOptions, PlaceOptions, machine, percentile, progress_bar, run_grasp,
    run_place,
};
use crate::math::{Vec3, wxyz};
use crate::record::TrialKey;
use crate::scene::{ObjectSpec, Scene};
use crate::synthesis::SynthesisResult;

/// What each trial does.
#[derive(Debug, Clone)]
pub enum TrialTask {
    /// Synthesise and validate a grasp (lift, hold, disturbance test).
    Grasp(GraspOptions),
    /// Synthesise a grasp, then pick and place it into the container.
    Place(PlaceOptions),
}

/// One trial's draw and outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Trial {
    /// Index.
    pub index: usize,
    /// Object centre \[m\].
    pub position: [f64; 3],
    /// Yaw \[rad\].
    pub yaw: f64,
    /// Mass \[kg\].
    pub mass: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Lifted and held.
    pub success: bool,
    /// With `--place`: the object came to rest inside the container.
    pub inside_container: Option<bool>,
    /// Disturbance directions passed (5 cm rule), when validated.
    pub disturbance_passed: Option<usize>,
    /// The same, 2 cm rule.
    pub disturbance_passed_strict: Option<usize>,
    /// Hand–object penetration at the start of the lift \[m\].
    pub penetration: Option<f64>,
    /// Synthesis time \[ms\].
    pub synthesis_ms: f64,
    /// Synthesis and validation \[ms\].
    pub total_ms: f64,
    /// Simulated time of the validation or placement \[s\] (0 when nothing was
    /// simulated): what the physics cost, independent of the machine.
    pub simulated_seconds: f64,
    /// Why the trial failed (synthesis or physics), one line; `None` on success.
    pub failure: Option<String>,
}

/// A rate with its 95 % Wilson score interval.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Rate {
    /// k / n.
    pub rate: f64,
    /// Lower end of the 95 % interval.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Rate {
    /// The Wilson score interval at z = 1.96: centre (p̂ + z²/2n)/(1 + z²/n),
    /// half-width z·√(p̂(1−p̂)/n + z²/4n²)/(1 + z²/n).
    pub fn wilson(k: usize, n: usize) -> Self {
        if n == 0 {
            return Self {
                rate: 0.0,
                low: 0.0,
                high: 1.0,
            };
        }
        let (k, n, z) = (k as f64, n as f64, 1.96f64);
        let p = k / n;
        let d = 1.0 + z * z / n;
        let centre = (p + z * z / (2.0 * n)) / d;
        let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
        Self {
            rate: p,
            low: (centre - half).max(0.0),
            high: (centre + half).min(1.0),
        }
    }
}

/// The statistics of one object's trials, as `--json` prints them.
#[derive(Debug, Clone, Serialize)]
pub struct TrialReport {
    /// The object spec.
    pub object: String,
    /// Trials.
    pub trials: usize,
    /// Seed.
    pub seed: u64,
    /// Lift-and-hold success.
    pub success_rate: f64,
    /// Its 95 % interval.
    pub success_ci: Rate,
    /// With `--place`: of the trials that lifted, the fraction placed inside the container.
    pub place_rate: Option<f64>,
    /// Its 95 % interval.
    pub place_ci: Option<Rate>,
    /// Trials passing all 6 disturbance directions (5 cm rule).
    pub full_disturbance_rate: f64,
    /// Its 95 % interval.
    pub full_disturbance_ci: Rate,
    /// How many trials passed 0, 1, …, 6 directions.
    pub disturbance_histogram: [usize; 7],
    /// Median penetration \[m\].
    pub median_penetration: f64,
    /// Largest penetration \[m\].
    pub max_penetration: f64,
    /// Median synthesis time \[ms\].
    pub median_synthesis_ms: f64,
    /// 95th percentile synthesis time \[ms\].
    pub p95_synthesis_ms: f64,
    /// Median time of a validated grasp \[ms\].
    pub median_total_ms: f64,
    /// 95th percentile \[ms\].
    pub p95_total_ms: f64,
    /// Mean simulated time per trial \[s\].
    pub mean_simulated_seconds: f64,
    /// Validated grasps per wall-clock second, all threads.
    pub grasps_per_second: f64,
    /// The machine.
    pub machine: String,
    /// Every trial.
    pub trial_list: Vec<Trial>,
}

/// One trial's generator: independent of the thread that runs it.
fn trial_rng(seed: u64, index: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Runs trial `index`; with `records`, writes its grasp record there as
/// `{label}_{index:04}.grasp.json`.
fn run_trial(
    base: &ObjectSpec,
    task: &TrialTask,
    seed: u64,
    index: usize,
    records: Option<&Path>,
) -> Result<Trial, ExperimentError> {
    let mut rng = trial_rng(seed, index);
    let p0 = base.world_position();
    let position = [
        p0[0] + rng.random_range(-0.02..=0.02),
        p0[1] + rng.random_range(-0.02..=0.02),
        p0[2],
    ];
    let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let mass = rng.random_range(0.05..=0.5);
    let friction = rng.random_range(0.5..=1.5);
    let turn = UnitQuaternion::from_scaled_axis(Vec3::z() * yaw);
    let object = base
        .clone()
        .with_pose(position, Some(wxyz(&turn)))?
        .with_mass(mass)?
        .with_friction(friction)?;
    let scene = Scene::build(&object)?;
    let trial = Trial {
        index,
        position,
        yaw,
        mass,
        friction,
        success: false,
        inside_container: None,
        disturbance_passed: None,
        disturbance_passed_strict: None,
        penetration: None,
        synthesis_ms: 0.0,
        total_ms: 0.0,
        simulated_seconds: 0.0,
        failure: None,
    };
    let (trial, mut record) = match task {
        TrialTask::Grasp(options) => {
            let run = run_grasp(&scene, options, None)?;
            let trial = Trial {
                success: run.success,
                disturbance_passed: run.disturbance_passed,
                disturbance_passed_strict: run.disturbance_passed_strict,
                penetration: run.validation.as_ref().map(|v| v.penetration),
                synthesis_ms: run.synthesis_ms,
                total_ms: run.total_ms,
                simulated_seconds: run.validation.as_ref().map_or(0.0, |v| v.simulated_seconds),
                failure: failure_of(
                    &run.synthesis,
                    run.validation.as_ref().and_then(|v| v.failure.as_ref()),
                ),
                ..trial
            };
            (trial, run.record)
        }
        TrialTask::Place(options) => {
            let run = run_place(&scene, options, None)?;
            let trial = Trial {
                success: run.lift_success && run.synthesis.success,
                inside_container: Some(run.success),
                penetration: run.place.as_ref().map(|p| p.penetration),
                synthesis_ms: run.synthesis_ms,
                total_ms: run.total_ms,
                simulated_seconds: run.place.as_ref().map_or(0.0, |p| p.simulated_seconds),
                failure: failure_of(
                    &run.synthesis,
                    run.place.as_ref().and_then(|p| p.failure.as_ref()),
                ),
                ..trial
            };
            (trial, run.record)
        }
    };
    if let Some(dir) = records {
        record.trial = Some(TrialKey { seed, index });
        record.write(&dir.join(format!("{}_{index:04}.grasp.json", object.label)))?;
    }
    Ok(trial)
}

/// The first thing that went wrong: the synthesis's reason, else the physics'.
fn failure_of(
    synthesis: &SynthesisResult,
    physics: Option<&impl std::fmt::Display>,
) -> Option<String> {
    match &synthesis.reason {
        Some(why) => Some(format!("synthesis: {why}")),
        None => physics.map(|f| format!("physics: {f}")),
    }
}

/// Runs `trials` randomised trials of `object` (the label `name` in the
/// report); with `records`, writes every trial's grasp record into that folder
/// (created if needed) as `{label}_{index:04}.grasp.json`.
pub fn run_trials(
    name: &str,
    object: &ObjectSpec,
    trials: usize,
    seed: u64,
    task: &TrialTask,
    records: Option<&Path>,
) -> Result<TrialReport, ExperimentError> {
    if let Some(dir) = records {
        std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    }
    let started = Instant::now();
    let bar = progress_bar(trials as u64, "trials");
    bar.set_message(name.to_string());
    let list = (0..trials)
        .into_par_iter()
        .map(|i| {
            let t = run_trial(object, task, seed, i, records);
            bar.inc(1);
            t
        })
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    Ok(summarise(name, seed, list, wall))
}

fn summarise(name: &str, seed: u64, list: Vec<Trial>, wall: f64) -> TrialReport {
    let n = list.len();
    let successes = list.iter().filter(|t| t.success).count();
    let full = list
        .iter()
        .filter(|t| t.disturbance_passed == Some(6))
        .count();
    let mut histogram = [0; 7];
    for d in list.iter().filter_map(|t| t.disturbance_passed) {
        histogram[d.min(6)] += 1;
    }
    let sorted = |f: &dyn Fn(&Trial) -> Option<f64>| {
        let mut v: Vec<f64> = list.iter().filter_map(f).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let pen = sorted(&|t| t.penetration);
    let synth = sorted(&|t| Some(t.synthesis_ms));
    let total = sorted(&|t| Some(t.total_ms));
    let success_ci = Rate::wilson(successes, n);
    let placed = list
        .iter()
        .filter(|t| t.success && t.inside_container == Some(true))
        .count();
    let place_ci = list
        .iter()
        .any(|t| t.inside_container.is_some())
        .then(|| Rate::wilson(placed, successes));
    let full_disturbance_ci = Rate::wilson(full, n);
    TrialReport {
        object: name.to_string(),
        trials: n,
        seed,
        success_rate: success_ci.rate,
        success_ci,
        place_rate: place_ci.map(|r| r.rate),
        place_ci,
        full_disturbance_rate: full_disturbance_ci.rate,
        full_disturbance_ci,
        disturbance_histogram: histogram,
        median_penetration: percentile(&pen, 0.5),
        max_penetration: pen.last().copied().unwrap_or(0.0),
        median_synthesis_ms: percentile(&synth, 0.5),
        p95_synthesis_ms: percentile(&synth, 0.95),
        median_total_ms: percentile(&total, 0.5),
        p95_total_ms: percentile(&total, 0.95),
        mean_simulated_seconds: list.iter().map(|t| t.simulated_seconds).sum::<f64>()
            / n.max(1) as f64,
        grasps_per_second: if wall > 0.0 { n as f64 / wall } else { 0.0 },
        machine: machine(),
        trial_list: list,
    }
}

/// The reports as one Markdown table.
pub fn trials_markdown(reports: &[TrialReport]) -> String {
    let mut out = String::from(
        "| object | trials | lift & hold [95 % CI] | placed inside, of lifted [95 % CI] | 6/6 disturbance [95 % CI] | disturbance 0…6 | median penetration [mm] | synthesis ms (median / p95) | validated ms (median / p95) | simulated s (mean) | per second |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let pct = |r: &Rate| {
        format!(
            "{:.1} % [{:.1}, {:.1}]",
            100.0 * r.rate,
            100.0 * r.low,
            100.0 * r.high
        )
    };
    for r in reports {
        let placing = r.place_ci.is_some();
        let (disturbance, histogram) = if placing {
            ("-".to_string(), "-".to_string())
        } else {
            (
                pct(&r.full_disturbance_ci),
                format!("{:?}", r.disturbance_histogram),
            )
        };
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {:.2} | {:.0} / {:.0} | {:.0} / {:.0} | {:.1} | {:.1} |\n",
            r.object,
            r.trials,
            pct(&r.success_ci),
            r.place_ci.as_ref().map_or("-".to_string(), pct),
            disturbance,
            histogram,
            r.median_penetration * 1e3,
            r.median_synthesis_ms,
            r.p95_synthesis_ms,
            r.median_total_ms,
            r.p95_total_ms,
            r.mean_simulated_seconds,
            r.grasps_per_second
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_known_values() {
        // 95 of 100: p̂ = 0.95, Wilson 95 % interval ≈ [0.888, 0.978].
        let r = Rate::wilson(95, 100);
        assert!(
            (r.low - 0.8882).abs() < 1e-3 && (r.high - 0.9785).abs() < 1e-3,
            "{r:?}"
        );
        let all = Rate::wilson(10, 10);
        assert_eq!(all.high, 1.0);
        assert!(all.low > 0.69 && all.low < 0.73);
        assert_eq!(Rate::wilson(0, 0).high, 1.0);
    }

    #[test]
    fn same_seed_same_draws_on_any_thread() {
        let a: Vec<f64> = (0..4)
            .map(|i| trial_rng(3, i).random_range(0.0..1.0))
            .collect();
        let b: Vec<f64> = (0..4)
            .rev()
            .map(|i| trial_rng(3, i).random_range(0.0..1.0))
            .collect();
        let b: Vec<f64> = b.into_iter().rev().collect();
        assert_eq!(a, b);
        assert_ne!(a[0], a[1]);
    }
}
