//! `dexgrasp bench dataset`: a dataset's rate against the physics limit of
//! the machine.

use std::path::Path;
use std::sync::Barrier;
use std::time::Instant;

use serde::Serialize;

use super::{DatasetError, DatasetSpec, Shard, merge, run_shard};
use crate::experiments::machine;
use crate::record::{GraspRecord, Outcome};
use crate::scene::{Arm, Scene};
use crate::validate::{ValidationReport, step_clock, thread_step_clock, validate_grasp};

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
    /// every grasp it validated, averaged over the objects. What the
    /// dataset's steps cost without another thread beside them.
    pub validation_step_us: f64,
    /// The physics limit at that step time: threads ÷ (n̄ · t_v) grasps a second.
    pub validation_limit: f64,
    /// r ÷ `validation_limit`.
    pub fraction_of_validation_limit: f64,
    /// Mean time of one step of the same validations run again on all
    /// `threads` threads at once, each thread running all of them, t_c \[µs\]
    /// (per object, averaged over the objects): what a step costs when every
    /// core steps, as in the dataset, without the dataset's other work.
    pub concurrent_step_us: f64,
    /// The physics limit at that step time: threads ÷ (n̄ · t_c) grasps a second.
    pub concurrent_limit: f64,
    /// r ÷ `concurrent_limit`.
    pub fraction_of_concurrent_limit: f64,
}

/// Runs `spec` (one shard) into `dir`, merges it, and measures the step times
/// of each object's validated grasps made again: held (t_s), their
/// validations alone on one thread (t_v) and on all threads at once (t_c).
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
    let records = (0..objects.len())
        .map(|o| timed_records(spec, o))
        .collect::<Result<Vec<_>, _>>()?;
    let (mut steps_us, mut validation_us) = (Vec::new(), Vec::new());
    for object_records in &records {
        if let Some((held, validation)) = alone_step_times(object_records)? {
            steps_us.push(held);
            validation_us.push(validation);
        }
    }
    let step_us = mean(&steps_us);
    let validation_step_us = mean(&validation_us);
    let threads = rayon::current_num_threads();
    let concurrent_step_us = concurrent_step_us(&records, threads)?.unwrap_or(0.0);
    let timestep = Scene::of_robot(&objects[0], &spec.robot()?)?
        .model()
        .opt()
        .timestep;
    let mean_steps = report.mean_simulated_seconds / timestep;
    let physics_limit = threads as f64 / (mean_steps * step_us * 1e-6);
    let validation_limit = threads as f64 / (mean_steps * validation_step_us * 1e-6);
    let concurrent_limit = threads as f64 / (mean_steps * concurrent_step_us * 1e-6);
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
        concurrent_step_us,
        concurrent_limit,
        fraction_of_concurrent_limit: rate / concurrent_limit,
    })
}

/// The records of every grasp of object `o` that was validated in physics,
/// made again as the dataset made them (none when none was): all of them, so
/// that the step times are those of the dataset's steps, not of a sample.
fn timed_records(spec: &DatasetSpec, o: usize) -> Result<Vec<GraspRecord>, DatasetError> {
    let (objects, robot) = (spec.check()?, spec.robot()?);
    let mut records = Vec::new();
    for g in 0..spec.grasps_per_object {
        let unit = (o * spec.grasps_per_object + g) as u64;
        let record = super::grasp_record(spec, (&robot, &objects), unit)?;
        if matches!(record.outcome, Some(Outcome::Grasp { .. })) {
            records.push(record);
        }
    }
    Ok(records)
}

/// `record`'s validation run again in `scene` (the record's) on this thread:
/// its report, the steps it took and their time \[s\] by this thread's
/// step clock ([`thread_step_clock`]).
fn revalidate(
    record: &GraspRecord,
    scene: &Scene,
) -> Result<(ValidationReport, u64, f64), DatasetError> {
    let Some(Outcome::Grasp { settings, .. }) = &record.outcome else {
        return Err(DatasetError::Bad("a timed grasp was not validated".into()));
    };
    let (steps0, seconds0) = thread_step_clock();
    let report = validate_grasp(scene, &record.to_grasp(), settings)
        .map_err(|e| DatasetError::Bad(e.to_string()))?;
    let (steps1, seconds1) = thread_step_clock();
    Ok((report, steps1 - steps0, seconds1 - seconds0))
}

/// The record's scene, or the error as a dataset error.
fn scene_of(record: &GraspRecord) -> Result<Scene, DatasetError> {
    record.scene().map_err(|e| DatasetError::Bad(e.to_string()))
}

/// One object's step times alone on this thread \[µs\]: the held step t_s
/// of its first record (its final state restored and stepped, the fastest of
/// three runs of [`TIMED_STEPS`]) and t_v, every step of all its records'
/// validations run again. `None` without records.
fn alone_step_times(records: &[GraspRecord]) -> Result<Option<(f64, f64)>, DatasetError> {
    let (mut held, mut steps, mut seconds) = (None, 0, 0.0);
    for record in records {
        let scene = scene_of(record)?;
        let (report, n, t) = revalidate(record, &scene)?;
        (steps, seconds) = (steps + n, seconds + t);
        if held.is_none() {
            held = Some(held_step_us(&scene, &report.final_state)?);
        }
    }
    Ok(held.map(|h| (h, seconds * 1e6 / steps.max(1) as f64)))
}

/// t_c \[µs\]: every object's records' validations run on each of `threads`
/// threads at once ([`run_in_turn`]: thread k starts k grasps into the list,
/// so the threads run neighbouring grasps at any time, as the dataset's do).
/// Per object, its steps' time on all threads ÷ their number, averaged over
/// the objects with records; `None` when no object has any.
fn concurrent_step_us(
    records: &[Vec<GraspRecord>],
    threads: usize,
) -> Result<Option<f64>, DatasetError> {
    let list: Vec<(usize, &GraspRecord)> = (records.iter().enumerate())
        .flat_map(|(o, rs)| rs.iter().map(move |r| (o, r)))
        .collect();
    if list.is_empty() {
        return Ok(None);
    }
    let start = Barrier::new(threads);
    let per_thread: Vec<Vec<(u64, f64)>> = std::thread::scope(|s| {
        let (list, start) = (&list, &start);
        let handles: Vec<_> = (0..threads)
            .map(|k| s.spawn(move || run_in_turn(list, k, start, records.len())))
            .collect();
        (handles.into_iter())
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect::<Result<_, _>>()
    })?;
    let per_object = (0..records.len()).filter_map(|o| {
        let (steps, seconds) =
            (per_thread.iter()).fold((0, 0.0), |(n, t), sums| (n + sums[o].0, t + sums[o].1));
        (steps > 0).then(|| seconds * 1e6 / steps as f64)
    });
    let us: Vec<f64> = per_object.collect();
    Ok(Some(us.iter().sum::<f64>() / us.len() as f64))
}

/// One thread's part of [`concurrent_step_us`]: the scenes of `list` (object
/// index, record) made, then, once every thread at `start` has made its own,
/// the validations run in turn from the `k`-th; per object of `objects`, the
/// steps taken and their time \[s\].
fn run_in_turn(
    list: &[(usize, &GraspRecord)],
    k: usize,
    start: &Barrier,
    objects: usize,
) -> Result<Vec<(u64, f64)>, DatasetError> {
    let n = list.len();
    let scenes: Result<Vec<_>, DatasetError> = (0..n)
        .map(|i| list[(i + k) % n])
        .map(|(o, r)| Ok((o, r, scene_of(r)?)))
        .collect();
    start.wait();
    let mut sums = vec![(0, 0.0); objects];
    for (o, record, scene) in scenes? {
        let (_, steps, seconds) = revalidate(record, &scene)?;
        sums[o] = (sums[o].0 + steps, sums[o].1 + seconds);
    }
    Ok(sums)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validations_run_alone_and_on_every_thread_at_once_are_timed() {
        let spec = DatasetSpec::new(vec!["ball".into()], 1, 0);
        let records = vec![timed_records(&spec, 0).unwrap(), Vec::new()];
        assert_eq!(records[0].len(), 1, "the ball's first grasp validates");
        let (held, alone) = alone_step_times(&records[0]).unwrap().unwrap();
        let together = concurrent_step_us(&records, 2).unwrap().unwrap();
        assert!(held > 0.0 && alone > 0.0 && together > 0.0);
        assert!(alone_step_times(&records[1]).unwrap().is_none());
        assert!(concurrent_step_us(&records[1..], 2).unwrap().is_none());
    }
}
