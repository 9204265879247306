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
    /// Mean time of one step of the grasps' own validations run again alone,
    /// on one thread after the dataset, t_v \[µs\]: per object, every step of
    /// its first [`VALIDATIONS_TIMED`] validated grasps, averaged over the
    /// objects. What the dataset's steps cost without another thread beside them.
    pub validation_step_us: f64,
    /// The physics limit at that step time: threads ÷ (n̄ · t_v) grasps a second.
    pub validation_limit: f64,
    /// r ÷ `validation_limit`.
    pub fraction_of_validation_limit: f64,
}

/// Validated grasps per object whose validations are run again alone for t_v.
pub const VALIDATIONS_TIMED: usize = 5;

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
    let (mut steps_us, mut validation_us) = (Vec::new(), Vec::new());
    for (o, _) in objects.iter().enumerate() {
        if let Some((held, validation)) = step_times(spec, o)? {
            steps_us.push(held);
            validation_us.push(validation);
        }
    }
    let step_us = mean(&steps_us);
    let validation_step_us = mean(&validation_us);
    let timestep = Scene::of_robot(&objects[0], &spec.robot()?)?
        .model()
        .opt()
        .timestep;
    let mean_steps = report.mean_simulated_seconds / timestep;
    let threads = rayon::current_num_threads();
    let physics_limit = threads as f64 / (mean_steps * step_us * 1e-6);
    let validation_limit = threads as f64 / (mean_steps * validation_step_us * 1e-6);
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
        validation_step_us,
        validation_limit,
        fraction_of_validation_limit: rate / validation_limit,
    })
}

/// Object `o`'s step times \[µs\]: the held step t_s of its first validated
/// grasp (its final state restored and stepped, the fastest of three runs of
/// [`TIMED_STEPS`]), and t_v, every step of its first [`VALIDATIONS_TIMED`]
/// validated grasps' validations run again on this thread alone. `None` when
/// none of its grasps was validated.
fn step_times(spec: &DatasetSpec, o: usize) -> Result<Option<(f64, f64)>, DatasetError> {
    let (objects, robot) = (spec.check()?, spec.robot()?);
    let mut held = None;
    let (mut steps, mut seconds, mut timed) = (0, 0.0, 0);
    for g in 0..spec.grasps_per_object {
        if timed == VALIDATIONS_TIMED {
            break;
        }
        let unit = (o * spec.grasps_per_object + g) as u64;
        let record: GraspRecord = super::grasp_record(spec, (&robot, &objects), unit)?;
        let Some(Outcome::Grasp { settings, .. }) = &record.outcome else {
            continue;
        };
        let scene = record
            .scene()
            .map_err(|e| DatasetError::Bad(e.to_string()))?;
        let (steps0, seconds0) = step_clock();
        let report = validate_grasp(&scene, &record.to_grasp(), settings)
            .map_err(|e| DatasetError::Bad(e.to_string()))?;
        let (steps1, seconds1) = step_clock();
        (steps, seconds, timed) = (
            steps + steps1 - steps0,
            seconds + seconds1 - seconds0,
            timed + 1,
        );
        if held.is_none() {
            held = Some(held_step_us(&scene, &report.final_state)?);
        }
    }
    Ok(held.map(|h| (h, seconds * 1e6 / steps.max(1) as f64)))
}

/// One held step's time \[µs\] from `state`: the fastest of three runs of
/// [`TIMED_STEPS`].
fn held_step_us(scene: &Scene, state: &crate::scene::SimulationState) -> Result<f64, DatasetError> {
    let mut data = scene.start_data();
    let runs = (0..3)
        .map(|_| {
            state.restore(&mut data)?;
            let t = Instant::now();
            for _ in 0..TIMED_STEPS {
                data.step();
            }
            Ok(t.elapsed().as_secs_f64() * 1e6 / TIMED_STEPS as f64)
        })
        .collect::<Result<Vec<f64>, DatasetError>>()?;
    Ok(runs.into_iter().fold(f64::INFINITY, f64::min))
}
