//! `dexgrasp bench dataset`: a dataset's rate against the physics limit of
//! the machine.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::{DatasetError, DatasetSpec, Shard, merge, run_shard};
use crate::experiments::machine;
use crate::record::{GraspRecord, Outcome};
use crate::scene::{Arm, Scene};
use crate::validate::{step_clock, validate_grasp};

/// Steps timed per object for the step time (three runs, the fastest kept).
const TIMED_STEPS: usize = 500;

/// What the benchmark measured.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetBench {
    /// The machine.
    pub machine: String,
    /// What carried the hand (`sawyer`, `floating`).
    pub arm: Arm,
    /// Threads the dataset ran on.
    pub threads: usize,
    /// Grasps.
    pub grasps: u64,
    /// Valid grasps.
    pub valid: usize,
    /// Wall-clock time of the dataset \[s\].
    pub seconds: f64,
    /// Grasps per wall-clock second, all threads: r.
    pub grasps_per_second: f64,
    /// Valid grasps per wall-clock second.
    pub valid_per_second: f64,
    /// Mean MuJoCo steps per grasp, n̄ (simulated time ÷ time step).
    pub mean_steps: f64,
    /// Mean time of one `mj_step` with the hand holding the object, t_s \[µs\]:
    /// per object, the fastest of three runs of 500 steps from a validated
    /// grasp's final state, averaged over the objects.
    pub step_us: f64,
    /// The physics limit: threads ÷ (n̄ · t_s) grasps a second.
    pub physics_limit: f64,
    /// r ÷ the physics limit.
    pub fraction_of_limit: f64,
    /// Mean wall-clock time of a grasp's synthesis (pre-grasp IK and hand
    /// optimisation, every palm distance tried) \[ms\], from the rows.
    pub synthesis_ms: f64,
    /// Syntheses a second per core: 1000 ÷ `synthesis_ms`.
    pub synthesis_per_core_second: f64,
    /// Mean wall-clock time of a whole grasp (scene, synthesis, validation) \[ms\].
    pub grasp_ms: f64,
    /// The synthesis' share of a grasp's time (Σ synthesis ÷ Σ grasp time).
    pub synthesis_share: f64,
    /// Mean wall-clock time of one step of the dataset's grasps themselves
    /// (every `mj_step` of their validations, timed as they run) \[µs\]:
    /// t_d. The limit at this step time would be threads ÷ (n̄ · t_d).
    pub dataset_step_us: f64,
    /// The steps' share of the threads' time: Σ step time ÷ (threads ×
    /// wall-clock time). r ÷ limit = (t_s ÷ t_d) × this share (× the steps
    /// timed ÷ n̄ per grasp, 1 but for diverged grasps).
    pub physics_share: f64,
}

/// Runs `spec` (one shard) into `dir`, merges it, and measures the step time
/// on each object's first grasp that synthesised.
pub fn bench_dataset(spec: &DatasetSpec, dir: &Path) -> Result<DatasetBench, DatasetError> {
    let started = Instant::now();
    let shard = Shard { index: 0, count: 1 };
    let (steps0, step_seconds0) = step_clock();
    let report = run_shard(spec, dir, shard, &|_| {})?;
    let seconds = started.elapsed().as_secs_f64();
    let (steps1, step_seconds1) = step_clock();
    let (steps, step_seconds) = (steps1 - steps0, step_seconds1 - step_seconds0);
    let merged = merge(dir)?;
    let rows = super::read_parquet(&merged.path, &super::schema())?;
    let column = |name: &str| -> Result<Vec<f64>, DatasetError> {
        rows.column_by_name(name)
            .and_then(|c| c.as_any().downcast_ref::<arrow_array::Float64Array>())
            .map(|c| c.values().to_vec())
            .ok_or_else(|| DatasetError::Folder(format!("dataset.parquet lacks `{name}`")))
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let (synthesis_ms, grasp_ms) = (mean(&column("synthesis_ms")?), mean(&column("total_ms")?));
    let objects = spec.check()?;
    let mut steps_us = Vec::new();
    for (o, _) in objects.iter().enumerate() {
        if let Some(us) = step_time(spec, o)? {
            steps_us.push(us);
        }
    }
    let step_us = steps_us.iter().sum::<f64>() / steps_us.len().max(1) as f64;
    let timestep = Scene::of_robot(&objects[0], &spec.robot()?)?
        .model()
        .opt()
        .timestep;
    let mean_steps = report.mean_simulated_seconds / timestep;
    let threads = rayon::current_num_threads();
    let physics_limit = threads as f64 / (mean_steps * step_us * 1e-6);
    let rate = report.grasps_run as f64 / seconds;
    Ok(DatasetBench {
        machine: machine(),
        arm: spec.arm,
        threads,
        grasps: report.units,
        valid: report.grasps_valid,
        seconds,
        grasps_per_second: rate,
        valid_per_second: report.grasps_valid as f64 / seconds,
        mean_steps,
        step_us,
        physics_limit,
        fraction_of_limit: rate / physics_limit,
        synthesis_ms,
        synthesis_per_core_second: 1e3 / synthesis_ms.max(1e-9),
        grasp_ms,
        synthesis_share: synthesis_ms / grasp_ms.max(1e-9),
        dataset_step_us: step_seconds * 1e6 / steps.max(1) as f64,
        physics_share: step_seconds / (threads as f64 * seconds),
    })
}

/// The step time \[µs\] of object `o`'s first grasp whose validation ran: its
/// final state restored and stepped.
fn step_time(spec: &DatasetSpec, o: usize) -> Result<Option<f64>, DatasetError> {
    let (objects, robot) = (spec.check()?, spec.robot()?);
    for g in 0..spec.grasps_per_object {
        let unit = (o * spec.grasps_per_object + g) as u64;
        let record: GraspRecord = super::grasp_record(spec, (&robot, &objects), unit)?;
        let Some(Outcome::Grasp { settings, .. }) = &record.outcome else {
            continue;
        };
        let scene = record
            .scene()
            .map_err(|e| DatasetError::Bad(e.to_string()))?;
        let report = validate_grasp(&scene, &record.to_grasp(), settings)
            .map_err(|e| DatasetError::Bad(e.to_string()))?;
        let mut data = scene.start_data();
        let fastest = (0..3)
            .map(|_| {
                report.final_state.restore(&mut data)?;
                let t = Instant::now();
                for _ in 0..TIMED_STEPS {
                    data.step();
                }
                Ok(t.elapsed().as_secs_f64() * 1e6 / TIMED_STEPS as f64)
            })
            .collect::<Result<Vec<f64>, DatasetError>>()?
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        return Ok(Some(fastest));
    }
    Ok(None)
}
