//! `dexgrasp bench ik`: TRAC-IK's protocol on three problems of our robot, and
//! the same targets from the scene's start posture with the solver's defaults.
//!
//! For each problem: draw N configurations uniformly within the joint limits,
//! take the targets from forward kinematics (so every target is reachable), and
//! solve
//!
//! - TRAC-IK's protocol: from the mid-range configuration (and, separately,
//!   from random starts) with tolerance 1e-5 m and 1e-5 rad per site, as many
//!   restarts as fit in a wall-clock budget (5 ms), one thread;
//! - as a user meets the solver: from the scene's start posture (the targets
//!   are held out: none is the start's own pose) with [`IkSettings::default()`]
//!   (or the overrides in [`IkBenchOptions::defaults`]).
//!
//! Every answer is checked again by an independent forward-kinematics pass and
//! against the joint limits.

use std::time::Duration;

use nalgebra::UnitQuaternion;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::{ExperimentError, machine, progress_bar};
use crate::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use crate::scene::{Kinematics, ObjectSpec, RobotJoint, Scene, SiteId};

/// Settings of the benchmark.
#[derive(Debug, Clone)]
pub struct IkBenchOptions {
    /// Samples per problem.
    pub n: usize,
    /// Seed of the sample (and restart) generators.
    pub seed: u64,
    /// Wall-clock budget per solve of TRAC-IK's protocol.
    pub budget: Duration,
    /// The settings of the solves from the start posture; default
    /// [`IkSettings::default()`] (its `seed` is replaced by [`IkBenchOptions::seed`]).
    pub defaults: IkSettings,
}

impl Default for IkBenchOptions {
    fn default() -> Self {
        Self {
            n: 1000,
            seed: 0,
            budget: Duration::from_millis(5),
            defaults: IkSettings::default(),
        }
    }
}

/// The statistics of one problem and start mode.
#[derive(Debug, Clone, Serialize)]
pub struct ProblemStats {
    /// `arm_palm_pose`, `full_five_sites` or `hand_fingertip_positions`.
    pub name: String,
    /// `mid_range`, `random` or `start_posture`.
    pub start: String,
    /// Samples.
    pub n: usize,
    /// Fraction solved to tolerance (0–1).
    pub success_rate: f64,
    /// Mean solve time, failures included \[ms\].
    pub mean_ms: f64,
    /// Median solve time \[ms\].
    pub median_ms: f64,
    /// 95th percentile \[ms\].
    pub p95_ms: f64,
    /// 99th percentile \[ms\].
    pub p99_ms: f64,
    /// Mean iterations.
    pub mean_iterations: f64,
    /// Median iterations.
    pub median_iterations: f64,
    /// 95th percentile of the iterations.
    pub p95_iterations: f64,
    /// Most iterations of one solve.
    pub max_iterations: usize,
    /// Mean random restarts.
    pub mean_restarts: f64,
    /// Answers claimed converged that the independent check found out of tolerance.
    pub verification_failures: usize,
    /// Answers with a joint outside its limits.
    pub limit_violations: usize,
}

/// The whole benchmark, as `--json` prints it.
#[derive(Debug, Clone, Serialize)]
pub struct IkBenchReport {
    /// The machine.
    pub machine: String,
    /// Samples per problem.
    pub n: usize,
    /// Seed.
    pub seed: u64,
    /// Budget per solve \[ms\].
    pub budget_ms: f64,
    /// Solves from the mid-range configuration.
    pub problems: Vec<ProblemStats>,
    /// Solves from random configurations.
    pub random_start_problems: Vec<ProblemStats>,
    /// Solves from the scene's start posture with the settings below.
    pub start_posture_problems: Vec<ProblemStats>,
    /// Restarts allowed in the solves from the start posture.
    pub start_posture_restarts: usize,
    /// Iteration budget of the solves from the start posture.
    pub start_posture_max_iterations: usize,
    /// Wall-clock budget of the solves from the start posture \[ms\] (`None`: none).
    pub start_posture_budget_ms: Option<f64>,
}

/// Where each solve starts.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Initial {
    /// Every selected joint at the middle of its range.
    MidRange,
    /// Every selected joint drawn within its limits.
    Random,
    /// The scene's start posture.
    StartPosture,
}

impl Initial {
    fn name(self) -> &'static str {
        match self {
            Initial::MidRange => "mid_range",
            Initial::Random => "random",
            Initial::StartPosture => "start_posture",
        }
    }
}

/// One benchmark problem: which joints move, which sites have targets, and
/// whether orientations count.
struct Problem {
    name: &'static str,
    selection: JointSelection,
    sites: Vec<(SiteId, String)>,
    orientation: bool,
}

fn problems(scene: &Scene) -> Vec<Problem> {
    let h = scene.handles();
    let tips: Vec<(SiteId, String)> = scene
        .digit_sites()
        .into_iter()
        .map(|(s, n)| (s, n.to_string()))
        .collect();
    let palm = (h.palm, scene.hand().palm_site().to_string());
    vec![
        Problem {
            name: "arm_palm_pose",
            selection: JointSelection::Arm,
            sites: vec![palm.clone()],
            orientation: true,
        },
        Problem {
            name: "full_five_sites",
            selection: JointSelection::All,
            sites: std::iter::once(palm).chain(tips.clone()).collect(),
            orientation: true,
        },
        Problem {
            name: "hand_fingertip_positions",
            selection: JointSelection::Hand,
            sites: tips,
            orientation: false,
        },
    ]
}

/// Runs the benchmark on the ball scene.
pub fn run_ik_bench(options: &IkBenchOptions) -> Result<IkBenchReport, ExperimentError> {
    let scene = Scene::build(&ObjectSpec::builtin("ball")?)?;
    let protocol = IkSettings {
        time_budget: Some(options.budget),
        max_iterations: usize::MAX,
        max_restarts: usize::MAX,
        seed: options.seed,
        ..IkSettings::default()
    };
    let defaults = IkSettings {
        seed: options.seed,
        ..options.defaults.clone()
    };
    let mut protocol_solver = IkSolver::new(&scene, protocol).map_err(ExperimentError::Ik)?;
    let mut default_solver =
        IkSolver::new(&scene, defaults.clone()).map_err(ExperimentError::Ik)?;
    let problems = problems(&scene);
    let bar = progress_bar((problems.len() * 3 * options.n) as u64, "bench ik");
    let (mut mid, mut random, mut start) = (Vec::new(), Vec::new(), Vec::new());
    for problem in &problems {
        for mode in [Initial::MidRange, Initial::Random, Initial::StartPosture] {
            bar.set_message(format!("{} from {}", problem.name, mode.name()));
            let solver = if mode == Initial::StartPosture {
                &mut default_solver
            } else {
                &mut protocol_solver
            };
            let stats = run_problem(&scene, solver, problem, mode, options, &bar)?;
            match mode {
                Initial::MidRange => mid.push(stats),
                Initial::Random => random.push(stats),
                Initial::StartPosture => start.push(stats),
            }
        }
    }
    bar.finish_and_clear();
    Ok(IkBenchReport {
        machine: machine(),
        n: options.n,
        seed: options.seed,
        budget_ms: options.budget.as_secs_f64() * 1e3,
        problems: mid,
        random_start_problems: random,
        start_posture_problems: start,
        start_posture_restarts: defaults.max_restarts,
        start_posture_max_iterations: defaults.max_iterations,
        start_posture_budget_ms: defaults.time_budget.map(|b| b.as_secs_f64() * 1e3),
    })
}

fn uniform(rng: &mut ChaCha8Rng, joints: &[RobotJoint], qpos: &mut [f64]) {
    for j in joints {
        qpos[j.qpos_adr] = rng.random_range(j.range.0..=j.range.1);
    }
}

fn run_problem(
    scene: &Scene,
    solver: &mut IkSolver,
    problem: &Problem,
    start: Initial,
    options: &IkBenchOptions,
    bar: &indicatif::ProgressBar,
) -> Result<ProblemStats, ExperimentError> {
    let joints = problem.selection.joints(scene.handles());
    let mut samples = ChaCha8Rng::seed_from_u64(options.seed);
    let mut starts = ChaCha8Rng::seed_from_u64(options.seed ^ 0x5eed);
    let mut kinematics = Kinematics::new(scene);
    let mut check = Kinematics::new(scene);
    let tolerance = (
        solver.settings().position_tolerance,
        solver.settings().orientation_tolerance,
    );
    let (mut times, mut solved, mut iterations, mut restarts) = (Vec::new(), 0, Vec::new(), 0);
    let (mut verification_failures, mut limit_violations) = (0, 0);
    for _ in 0..options.n {
        let mut truth = scene.start().qpos.clone();
        uniform(&mut samples, &joints, &mut truth);
        kinematics.set_qpos(&truth);
        let targets: Vec<SiteTarget> = problem
            .sites
            .iter()
            .map(|(site, name)| {
                let t = SiteTarget::position(*site, name, kinematics.site_position(*site));
                if problem.orientation {
                    t.with_orientation(UnitQuaternion::from_rotation_matrix(
                        &kinematics.site_rotation(*site),
                    ))
                } else {
                    t
                }
            })
            .collect();
        let mut initial = scene.start().qpos.clone();
        match start {
            Initial::Random => uniform(&mut starts, &joints, &mut initial),
            Initial::MidRange => {
                for j in &joints {
                    initial[j.qpos_adr] = 0.5 * (j.range.0 + j.range.1);
                }
            }
            Initial::StartPosture => {}
        }
        let result = solver
            .solve(&targets, problem.selection, &initial)
            .map_err(ExperimentError::Ik)?;
        times.push(result.solve_ms);
        iterations.push(result.iterations as f64);
        restarts += result.restarts;
        if scene
            .handles()
            .robot_joints()
            .any(|j| !(j.range.0..=j.range.1).contains(&result.qpos[j.qpos_adr]))
        {
            limit_violations += 1;
        }
        check.set_qpos(&result.qpos);
        let within = targets.iter().all(|t| {
            let e = t.error(&check);
            e.position.norm() <= tolerance.0 && e.orientation.norm() <= tolerance.1
        });
        if result.converged && !within {
            verification_failures += 1;
        }
        if result.converged && within {
            solved += 1;
        }
        bar.inc(1);
    }
    let n = options.n.max(1) as f64;
    times.sort_by(f64::total_cmp);
    iterations.sort_by(f64::total_cmp);
    Ok(ProblemStats {
        name: problem.name.to_string(),
        start: start.name().to_string(),
        n: options.n,
        success_rate: solved as f64 / n,
        mean_ms: times.iter().sum::<f64>() / n,
        median_ms: percentile(&times, 0.5),
        p95_ms: percentile(&times, 0.95),
        p99_ms: percentile(&times, 0.99),
        mean_iterations: iterations.iter().sum::<f64>() / n,
        median_iterations: percentile(&iterations, 0.5),
        p95_iterations: percentile(&iterations, 0.95),
        max_iterations: iterations.last().map_or(0, |&i| i as usize),
        mean_restarts: restarts as f64 / n,
        verification_failures,
        limit_violations,
    })
}

/// The p-quantile of sorted values (nearest rank); 0 for no values.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = (p * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.5), 50.0);
        assert_eq!(percentile(&v, 0.95), 95.0);
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&[], 0.5), 0.0);
    }

    #[test]
    fn small_bench_solves_and_verifies() {
        let report = run_ik_bench(&IkBenchOptions {
            n: 10,
            seed: 1,
            budget: Duration::from_millis(50),
            ..IkBenchOptions::default()
        })
        .unwrap();
        assert_eq!(report.problems.len(), 3);
        assert_eq!(report.start_posture_problems.len(), 3);
        for p in report
            .problems
            .iter()
            .chain(&report.random_start_problems)
            .chain(&report.start_posture_problems)
        {
            assert_eq!(p.limit_violations, 0, "{}", p.name);
            assert_eq!(p.verification_failures, 0, "{}", p.name);
            assert!(
                p.success_rate >= 0.9,
                "{} {}: {}",
                p.name,
                p.start,
                p.success_rate
            );
        }
    }
}
