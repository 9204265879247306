//! `dexgrasp bench grasp`: randomised grasp trials with confidence intervals.
//!
//! Trial i draws, from its own generator ([`crate::random::seeded_rng`] on
//! the stream (trials, i)): the object's
//! position on the table ±2 cm in x and y, its yaw in [−π, π), its mass in
//! [0.05, 0.5] kg and its friction in [0.5, 1.5]; then synthesises and validates
//! a grasp. Trials run in parallel (rayon) and, being seeded one by one, give the
//! same table for the same seed on any number of threads.

use std::path::Path;
use std::time::Instant;

use nalgebra::UnitQuaternion;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::{
    ExperimentError, GraspOptions, PlaceOptions, machine, percentile, progress_bar, run_grasp,
    run_place,
};
use crate::math::{Vec3, wxyz};
use crate::random::{self, seeded_rng};
use crate::record::TrialKey;
use crate::scene::{ObjectSpec, Robot, Scene};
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
    /// DexGraspBench's disturbance test passed, when it ran.
    pub dexgraspbench_success: Option<bool>,
    /// Its first failure, one line.
    pub dexgraspbench_failure: Option<String>,
    /// Deepest overlap of any hand pair at the synthesised grasp
    /// (`SynthesisResult::max_pair_penetration`) \[m\].
    pub max_pair_penetration: f64,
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
    /// The hand's name.
    pub hand: String,
    /// What carried it (`sawyer`, `floating`).
    pub arm: String,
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
    /// Trials passing DexGraspBench's disturbance test, of all trials, when it ran.
    pub dexgraspbench_rate: Option<f64>,
    /// Its 95 % interval.
    pub dexgraspbench_ci: Option<Rate>,
    /// The trials that both tests judged and whose verdicts differ (ours: all 6
    /// pushes passed), by index; `None` unless both ran.
    pub protocol_disagreements: Option<Vec<usize>>,
    /// Median penetration \[m\].
    pub median_penetration: f64,
    /// Largest penetration \[m\].
    pub max_penetration: f64,
    /// Deepest overlap of any hand pair at any trial's synthesised grasp \[m\].
    pub max_pair_penetration: f64,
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

/// Trial `index`'s generator for `seed`: [`seeded_rng`] on the stream
/// ([`random::TRIALS`], index), independent of the thread that runs it.
fn trial_rng(seed: u64, index: usize) -> ChaCha8Rng {
    seeded_rng(seed, &[random::TRIALS, index as u64])
}

/// What one trial draws, in this order: the offsets \[m\] of the object's
/// position in x and y, each in [−0.02, 0.02], its yaw \[rad\] in [−π, π), its
/// mass \[kg\] in [0.05, 0.5] and its friction coefficient in [0.5, 1.5].
#[derive(Debug, Clone, Copy, PartialEq)]
struct TrialDraw {
    offset: [f64; 2],
    yaw: f64,
    mass: f64,
    friction: f64,
}

impl TrialDraw {
    /// Trial `index`'s draw for `seed`.
    fn new(seed: u64, index: usize) -> Self {
        let mut rng = trial_rng(seed, index);
        Self {
            offset: [
                rng.random_range(-0.02..=0.02),
                rng.random_range(-0.02..=0.02),
            ],
            yaw: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            mass: rng.random_range(0.05..=0.5),
            friction: rng.random_range(0.5..=1.5),
        }
    }
}

/// Runs trial `index`; with `records`, writes its grasp record there as
/// `{label}_{index:04}.grasp.json`.
fn run_trial(
    base: &ObjectSpec,
    robot: &Robot,
    task: &TrialTask,
    seed: u64,
    index: usize,
    records: Option<&Path>,
) -> Result<Trial, ExperimentError> {
    let TrialDraw {
        offset,
        yaw,
        mass,
        friction,
    } = TrialDraw::new(seed, index);
    let p0 = base.world_position();
    let position = [p0[0] + offset[0], p0[1] + offset[1], p0[2]];
    let turn = UnitQuaternion::from_scaled_axis(Vec3::z() * yaw);
    let object = base
        .clone()
        .with_pose(position, Some(wxyz(&turn)))?
        .with_mass(mass)?
        .with_friction(friction)?;
    let scene = super::resting(Scene::of_robot(&object, robot)?)?;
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
        dexgraspbench_success: None,
        dexgraspbench_failure: None,
        max_pair_penetration: 0.0,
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
                dexgraspbench_success: run.dexgraspbench.as_ref().map(|d| d.success),
                dexgraspbench_failure: run
                    .dexgraspbench
                    .as_ref()
                    .and_then(|d| d.failure.as_ref())
                    .map(ToString::to_string),
                max_pair_penetration: run.synthesis.max_pair_penetration,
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
                max_pair_penetration: run.synthesis.max_pair_penetration,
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

/// The first thing that went wrong: the synthesis's reason, else the
/// physics', followed by the hold check's account when it says the servos
/// cannot hold the object ([`crate::synthesis::HoldCheck`]).
fn failure_of(
    synthesis: &SynthesisResult,
    physics: Option<&impl std::fmt::Display>,
) -> Option<String> {
    let weak = synthesis
        .hold
        .as_ref()
        .filter(|h| !h.holds)
        .map(|h| format!("; the servos cannot hold it: {}", h.describe()))
        .unwrap_or_default();
    match &synthesis.reason {
        Some(why) => Some(format!("synthesis: {why}")),
        None => physics.map(|f| format!("physics: {f}{weak}")),
    }
}

/// Runs `trials` randomised trials of `object` (the label `name` in the
/// report) with our Allegro ([`run_trials_with`]).
pub fn run_trials(
    name: &str,
    object: &ObjectSpec,
    trials: usize,
    seed: u64,
    task: &TrialTask,
    records: Option<&Path>,
) -> Result<TrialReport, ExperimentError> {
    run_trials_with(
        name,
        object,
        &Robot::allegro()?,
        trials,
        seed,
        task,
        records,
    )
}

/// Runs `trials` randomised trials of `object` (the label `name` in the
/// report) with `robot` (a hand and its arm); with `records`, writes every trial's grasp
/// record into that folder (created if needed) as `{label}_{index:04}.grasp.json`.
pub fn run_trials_with(
    name: &str,
    object: &ObjectSpec,
    robot: &Robot,
    trials: usize,
    seed: u64,
    task: &TrialTask,
    records: Option<&Path>,
) -> Result<TrialReport, ExperimentError> {
    if let Some(dir) = records {
        crate::files::create_folder(dir).map_err(|e| ExperimentError::io(dir, e))?;
    }
    let started = Instant::now();
    let bar = progress_bar(trials as u64, "trials");
    bar.set_message(name.to_string());
    let list = (0..trials)
        .into_par_iter()
        .map(|i| {
            let t = run_trial(object, robot, task, seed, i, records);
            bar.inc(1);
            t
        })
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    Ok(summarise(name, robot, seed, list, wall))
}

fn summarise(name: &str, robot: &Robot, seed: u64, list: Vec<Trial>, wall: f64) -> TrialReport {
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
    let dexgraspbench_ci = list
        .iter()
        .any(|t| t.dexgraspbench_success.is_some())
        .then(|| {
            let passed = list
                .iter()
                .filter(|t| t.dexgraspbench_success == Some(true));
            Rate::wilson(passed.count(), n)
        });
    let both_ran = list
        .iter()
        .any(|t| t.dexgraspbench_success.is_some() && t.disturbance_passed.is_some());
    let protocol_disagreements = both_ran.then(|| {
        list.iter()
            .filter(|t| t.penetration.is_some())
            .filter(|t| {
                t.dexgraspbench_success
                    .is_some_and(|theirs| theirs != (t.disturbance_passed == Some(6)))
            })
            .map(|t| t.index)
            .collect()
    });
    TrialReport {
        object: name.to_string(),
        hand: robot.hand.name().to_string(),
        arm: robot.arm.name().to_string(),
        trials: n,
        seed,
        success_rate: success_ci.rate,
        success_ci,
        place_rate: place_ci.map(|r| r.rate),
        place_ci,
        full_disturbance_rate: full_disturbance_ci.rate,
        full_disturbance_ci,
        disturbance_histogram: histogram,
        dexgraspbench_rate: dexgraspbench_ci.map(|r| r.rate),
        dexgraspbench_ci,
        protocol_disagreements,
        median_penetration: percentile(&pen, 0.5),
        max_penetration: pen.last().copied().unwrap_or(0.0),
        max_pair_penetration: list
            .iter()
            .map(|t| t.max_pair_penetration)
            .fold(0.0, f64::max),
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
        "| object | trials | lift & hold [95 % CI] | placed inside, of lifted [95 % CI] | ours: 6/6 disturbance [95 % CI] | ours: disturbance 0…6 | DexGraspBench's disturbance [95 % CI] | verdicts differ (trials) | median penetration [mm] | deepest hand pair [mm] | synthesis ms (median / p95) | validated ms (median / p95) | simulated s (mean) | per second |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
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
        let ours_ran = r.trial_list.iter().any(|t| t.disturbance_passed.is_some());
        let (disturbance, histogram) = if r.place_ci.is_some() || !ours_ran {
            ("-".to_string(), "-".to_string())
        } else {
            (
                pct(&r.full_disturbance_ci),
                format!("{:?}", r.disturbance_histogram),
            )
        };
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.0} / {:.0} | {:.0} / {:.0} | {:.1} | {:.1} |\n",
            r.object,
            r.trials,
            pct(&r.success_ci),
            r.place_ci.as_ref().map_or("-".to_string(), pct),
            disturbance,
            histogram,
            r.dexgraspbench_ci.as_ref().map_or("-".to_string(), pct),
            r.protocol_disagreements
                .as_ref()
                .map_or("-".to_string(), |d| format!("{} {d:?}", d.len())),
            r.median_penetration * 1e3,
            r.max_pair_penetration * 1e3,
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

    /// Kolmogorov–Smirnov statistic D = sup |F_n(x) − F(x)| of `values`
    /// against the uniform distribution on [lo, hi].
    fn ks_uniform(values: &[f64], lo: f64, hi: f64) -> f64 {
        let mut u: Vec<f64> = values.iter().map(|v| (v - lo) / (hi - lo)).collect();
        u.sort_by(f64::total_cmp);
        let n = u.len() as f64;
        u.iter()
            .enumerate()
            .map(|(i, &x)| f64::max((i + 1) as f64 / n - x, x - i as f64 / n))
            .fold(0.0, f64::max)
    }

    /// Pearson's χ² of pairs (a, b), each in [lo, hi], over an 8 × 8 grid
    /// (63 degrees of freedom under independence and uniformity).
    fn chi_square_pairs(pairs: &[(f64, f64)], lo: f64, hi: f64) -> f64 {
        let bin = |v: f64| (((v - lo) / (hi - lo) * 8.0) as usize).min(7);
        let mut counts = [[0usize; 8]; 8];
        for &(a, b) in pairs {
            counts[bin(a)][bin(b)] += 1;
        }
        let expected = pairs.len() as f64 / 64.0;
        counts
            .iter()
            .flatten()
            .map(|&c| (c as f64 - expected).powi(2) / expected)
            .sum()
    }

    /// √n·D above which a sample is rejected as not uniform at p ≈ 0.001.
    const KS_LIMIT: f64 = 1.95;
    /// χ² with 63 degrees of freedom above which p < 0.001.
    const CHI2_LIMIT: f64 = 103.4;

    /// Each drawn quantity over many (seed, trial) pairs, seeds 0…999 and the
    /// first ten trials of each (the draws a small table sees), is uniform on
    /// its range (Kolmogorov–Smirnov); consecutive trials of one seed and the
    /// same trial of consecutive seeds are independent (χ² over pairs of
    /// yaws). The same statistics reject a generator with seed 5's defect
    /// (every yaw with 1.79 ≤ |yaw| ≤ 2.97).
    #[test]
    fn trial_draws_are_uniform_and_independent() {
        let (seeds, per_seed) = (1000u64, 10usize);
        let draws: Vec<Vec<TrialDraw>> = (0..seeds)
            .map(|s| (0..per_seed).map(|i| TrialDraw::new(s, i)).collect())
            .collect();
        let all = || draws.iter().flatten();
        let pi = std::f64::consts::PI;
        let quantities: [(&str, Vec<f64>, f64, f64); 5] = [
            (
                "x offset",
                all().map(|d| d.offset[0]).collect(),
                -0.02,
                0.02,
            ),
            (
                "y offset",
                all().map(|d| d.offset[1]).collect(),
                -0.02,
                0.02,
            ),
            ("yaw", all().map(|d| d.yaw).collect(), -pi, pi),
            ("mass", all().map(|d| d.mass).collect(), 0.05, 0.5),
            ("friction", all().map(|d| d.friction).collect(), 0.5, 1.5),
        ];
        for (name, values, lo, hi) in &quantities {
            let k = ks_uniform(values, *lo, *hi) * (values.len() as f64).sqrt();
            println!("{name}: sqrt(n) D = {k:.3} over n = {}", values.len());
            assert!(k < KS_LIMIT, "{name}: sqrt(n) D = {k}");
        }
        let along_trials: Vec<(f64, f64)> = draws
            .iter()
            .flat_map(|d| d.windows(2).map(|w| (w[0].yaw, w[1].yaw)))
            .collect();
        let across_seeds: Vec<(f64, f64)> = draws
            .windows(2)
            .flat_map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (a.yaw, b.yaw)))
            .collect();
        for (name, pairs) in [
            ("trial i, i+1", along_trials),
            ("seed s, s+1", across_seeds),
        ] {
            let chi2 = chi_square_pairs(&pairs, -pi, pi);
            println!(
                "yaw pairs ({name}): chi2 = {chi2:.1} over {} pairs",
                pairs.len()
            );
            assert!(chi2 < CHI2_LIMIT, "yaw pairs ({name}): chi2 = {chi2}");
        }
        // Per seed, the first ten yaws' D (n = 10): the share of seeds beyond
        // the 5 % critical value 0.409 stays near 5 % (binomial sd 0.7 %).
        let beyond = draws
            .iter()
            .filter(|d| ks_uniform(&d.iter().map(|t| t.yaw).collect::<Vec<_>>(), -pi, pi) > 0.409)
            .count();
        println!("seeds whose first ten yaws fail KS at 5 %: {beyond} of {seeds}");
        assert!(beyond < 75, "{beyond} of {seeds}");
        let seed5: Vec<f64> = draws[5].iter().map(|t| t.yaw).collect();
        println!(
            "seed 5, first ten yaws: {seed5:.2?}; D = {:.3}",
            ks_uniform(&seed5, -pi, pi)
        );
        // The test's power: yaws confined to seed 5's band fail it.
        let defect: Vec<f64> = all()
            .map(|d| {
                let t = (d.yaw + pi) / (2.0 * pi);
                let band = 1.79 + (2.97 - 1.79) * (2.0 * t % 1.0);
                if t < 0.5 { -band } else { band }
            })
            .collect();
        let k = ks_uniform(&defect, -pi, pi) * (defect.len() as f64).sqrt();
        println!("a generator with seed 5's defect: sqrt(n) D = {k:.1}");
        assert!(k > KS_LIMIT);
    }

    /// DexGraspBench's rate counts its passes over all trials; a disagreement is
    /// a trial both judged whose verdicts differ (ours: all six pushes).
    #[test]
    fn both_protocols_give_a_rate_and_the_trials_that_disagree() {
        let trial = |index, ours: Option<usize>, theirs: Option<bool>| Trial {
            index,
            position: [0.0; 3],
            yaw: 0.0,
            mass: 0.1,
            friction: 1.0,
            success: ours.is_some(),
            inside_container: None,
            disturbance_passed: ours,
            disturbance_passed_strict: ours,
            penetration: ours.map(|_| 0.0),
            dexgraspbench_success: theirs,
            dexgraspbench_failure: None,
            max_pair_penetration: 0.0,
            synthesis_ms: 1.0,
            total_ms: 1.0,
            simulated_seconds: 1.0,
            failure: None,
        };
        let list = vec![
            trial(0, Some(6), Some(true)),
            trial(1, Some(6), Some(false)),
            trial(2, Some(5), Some(true)),
            trial(3, Some(4), Some(false)),
            trial(4, None, None),
        ];
        let robot = Robot::allegro().unwrap();
        let report = summarise("cube", &robot, 0, list, 1.0);
        assert_eq!(report.dexgraspbench_rate, Some(0.4));
        assert_eq!(report.protocol_disagreements, Some(vec![1, 2]));
        let table = trials_markdown(&[report]);
        assert!(
            table.contains("| 40.0 % [") && table.contains("| 2 [1, 2] |"),
            "{table}"
        );
        let ours_only = summarise("cube", &robot, 0, vec![trial(0, Some(6), None)], 1.0);
        assert_eq!(ours_only.dexgraspbench_ci.map(|r| r.rate), None);
        assert_eq!(ours_only.protocol_disagreements, None);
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
