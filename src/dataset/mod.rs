//! Grasp datasets: many diverse grasps per object, each synthesised and
//! validated, kept with its verdicts whether it passed or not, stored as
//! Apache Parquet, split into shards that resume after a kill.
//!
//! The work is a list of units u = o·G + g (object o of the list, grasp g of
//! G per object). Unit u belongs to shard u mod N; a shard runs its units in
//! order, in chunks of K, and writes each chunk as one Parquet file with a
//! temporary name and a rename, so a killed shard started again skips the
//! chunks it has and finishes with no duplicate and no missing row. Every
//! grasp's draw ([`Draw`]) is a function of (seed, object spec, g) alone, so
//! the rows are the same on any machine, thread count and shard count.
//! [`merge`] checks that every unit is there exactly once and writes
//! `dataset.parquet` ordered by unit, with `summary.md` and `summary.json`.

mod bench;
mod draw;
mod plots;
mod rows;
mod store;
mod summary;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use bench::{DatasetBench, bench_dataset};
pub use draw::{DATASET, Draw, DrawSettings, object_key};
pub use plots::{grasp_grid, success_plot};
pub use rows::{GraspRow, TIMING_COLUMNS, relative_pose, schema, to_batch};
pub use store::{DATASET_FORMAT, DATASET_VERSION, Manifest, chunk_path, read_parquet, units};
pub use summary::{DISTINCT_ANGLE_DEG, DISTINCT_JOINTS, DISTINCT_POSITION, ObjectSummary, Summary};

use crate::experiments::{ExperimentError, GraspOptions, run_grasp};
use crate::record::{HandRecord, JointNames};
use crate::scene::{Arm, Hand, ObjectSpec, Robot, Scene};
use crate::synthesis::SynthesisSettings;
use crate::validate::{ValidationSettings, settled_object};

/// Most objects in one dataset.
pub const MAX_OBJECTS: usize = 100_000;
/// Most grasps per object.
pub const MAX_GRASPS: usize = 1_000_000;
/// Most shards.
pub const MAX_SHARDS: usize = 100_000;
/// Default units per chunk file.
pub const DEFAULT_CHUNK: usize = 32;

/// What goes wrong with a dataset.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// A bad request: an unknown object, a bad shard, a bad setting.
    #[error("{0}")]
    Bad(String),
    /// The output folder does not fit the request, or is damaged.
    #[error("{0}")]
    Folder(String),
    /// Shards are incomplete (merge).
    #[error("{0}")]
    Incomplete(String),
    /// A file could not be read or written.
    #[error(transparent)]
    File(#[from] crate::files::FileError),
    /// An object could not be built.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// A grasp could not run at all.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

impl DatasetError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }

    pub(crate) fn json(e: serde_json::Error) -> Self {
        Self::Folder(e.to_string())
    }
}

/// Shard `index` of `count` (0-based), written `I/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 0 ≤ index < count.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = DatasetError;
    /// `I/N` with 0 ≤ I < N ≤ [`MAX_SHARDS`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |why: &str| DatasetError::Bad(format!("shard `{s}`: {why}"));
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, as in 0/4"))?;
        let (index, count) = (i.trim().parse::<usize>(), n.trim().parse::<usize>());
        let (Ok(index), Ok(count)) = (index, count) else {
            return Err(bad("expected two whole numbers I/N, as in 0/4"));
        };
        if count == 0 || count > MAX_SHARDS {
            return Err(bad(&format!("N must be in [1, {MAX_SHARDS}]")));
        }
        if index >= count {
            return Err(bad(&format!("I must be in [0, {}] (0-based)", count - 1)));
        }
        Ok(Self { index, count })
    }
}

/// Everything that defines a dataset's rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetSpec {
    /// Object specs, in order (paths absolute).
    pub objects: Vec<String>,
    /// Grasps per object, G.
    pub grasps_per_object: usize,
    /// The seed.
    pub seed: u64,
    /// How many shards the folder is split into, N.
    pub shards: usize,
    /// Units per chunk file, K; default [`DEFAULT_CHUNK`].
    pub chunk: usize,
    /// The draws.
    pub draw: DrawSettings,
    /// Synthesis settings (their `approaches` are replaced by each grasp's draw).
    pub synthesis: SynthesisSettings,
    /// Validation settings.
    pub validation: ValidationSettings,
    /// What carries the hand; default (and in manifests written before it
    /// existed) the Sawyer.
    #[serde(default)]
    pub arm: Arm,
    /// The hand's description; `None` (the default, and in manifests written
    /// before it existed) is our Allegro's.
    #[serde(default)]
    pub hand: Option<HandRecord>,
}

impl DatasetSpec {
    /// A dataset of `grasps` grasps per object of `objects` (specs), default
    /// draws and settings, one shard.
    pub fn new(objects: Vec<String>, grasps: usize, seed: u64) -> Self {
        Self {
            objects,
            grasps_per_object: grasps,
            seed,
            shards: 1,
            chunk: DEFAULT_CHUNK,
            draw: DrawSettings::default(),
            synthesis: SynthesisSettings::default(),
            validation: ValidationSettings::default(),
            arm: Arm::Sawyer,
            hand: None,
        }
    }

    /// This dataset made by `robot`, with the draws for its arm
    /// ([`DrawSettings::for_arm`]).
    pub fn with_robot(self, robot: &Robot) -> Self {
        Self {
            arm: robot.arm,
            hand: Some(HandRecord::of(&robot.hand)),
            draw: DrawSettings::for_arm(robot.arm),
            ..self
        }
    }

    /// The robot that makes the grasps: the hand (its text checked against
    /// its hash) on the arm.
    pub fn robot(&self) -> Result<Robot, DatasetError> {
        let hand = match &self.hand {
            Some(record) => record
                .hand()
                .map_err(|e| DatasetError::Bad(e.to_string()))?,
            None => Hand::allegro()?,
        };
        Ok(Robot {
            hand,
            arm: self.arm,
        })
    }

    /// Checks the sizes and settings, and parses every object (an unknown or
    /// bad object is an error naming it and its line); returns the objects.
    pub fn check(&self) -> Result<Vec<ObjectSpec>, DatasetError> {
        let bad = |s: String| Err(DatasetError::Bad(s));
        if self.objects.is_empty() || self.objects.len() > MAX_OBJECTS {
            return bad(format!(
                "a dataset takes 1 to {MAX_OBJECTS} objects, got {}",
                self.objects.len()
            ));
        }
        if !(1..=MAX_GRASPS).contains(&self.grasps_per_object) {
            return bad(format!(
                "--grasps = {} is outside [1, {MAX_GRASPS}]",
                self.grasps_per_object
            ));
        }
        if !(1..=MAX_SHARDS).contains(&self.shards) || !(1..=100_000).contains(&self.chunk) {
            return bad(format!(
                "shards ({}) and chunk ({}) must be at least 1",
                self.shards, self.chunk
            ));
        }
        self.draw.validate().map_err(DatasetError::Bad)?;
        self.synthesis
            .validate()
            .map_err(|e| DatasetError::Bad(e.to_string()))?;
        self.validation
            .validate()
            .map_err(|e| DatasetError::Bad(e.to_string()))?;
        self.objects
            .iter()
            .enumerate()
            .map(|(i, s)| {
                ObjectSpec::parse(s).map_err(|e| {
                    DatasetError::Bad(format!("object {} of the list (`{s}`): {e}", i + 1))
                })
            })
            .collect()
    }

    /// Total units, objects × grasps per object.
    pub fn units(&self) -> u64 {
        self.objects.len() as u64 * self.grasps_per_object as u64
    }

    /// The units of `shard`, in order: u ≡ index (mod count).
    pub fn shard_units(&self, shard: Shard) -> impl Iterator<Item = u64> {
        (shard.index as u64..self.units()).step_by(shard.count)
    }
}

/// The object specs of a list: a folder (every `.obj` and `.stl` file in
/// it, sorted by name, as `mesh:PATH`) or a file of specs, one a line (blank
/// lines and `#` comments skipped; a relative `mesh:` or `mjcf:` path is taken
/// from the list file's folder), at most [`MAX_OBJECTS`].
pub fn read_object_list(path: &Path) -> Result<Vec<String>, DatasetError> {
    let specs: Vec<String> = if path.is_dir() {
        let mut meshes: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|e| DatasetError::io(path, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| e.eq_ignore_ascii_case("obj") || e.eq_ignore_ascii_case("stl"))
            })
            .collect();
        meshes.sort();
        meshes
            .iter()
            .map(|p| format!("mesh:{}", p.display()))
            .collect()
    } else {
        crate::files::read_text_capped(path, crate::files::MAX_LIST_BYTES, "list file")?
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(|spec| beside(path, spec))
            .collect()
    };
    if specs.is_empty() || specs.len() > MAX_OBJECTS {
        return Err(DatasetError::Bad(format!(
            "{}: names {} objects; a list takes 1 to {MAX_OBJECTS}",
            path.display(),
            specs.len()
        )));
    }
    Ok(specs)
}

/// `spec` with a relative `mesh:` or `mjcf:` path made relative to the folder
/// of the list file `list` instead of the working directory.
fn beside(list: &Path, spec: &str) -> String {
    let folder = list.parent().unwrap_or(Path::new(""));
    match spec.split_once(':') {
        Some((kind @ ("mesh" | "mjcf"), path)) if Path::new(path).is_relative() => {
            format!("{kind}:{}", folder.join(path).display())
        }
        _ => spec.to_string(),
    }
}

/// What a shard run did.
#[derive(Debug, Clone, Serialize)]
pub struct ShardReport {
    /// The shard.
    pub shard: Shard,
    /// Its units.
    pub units: u64,
    /// Chunks it has now.
    pub chunks: usize,
    /// Chunks found already written (a resumed run).
    pub chunks_resumed: usize,
    /// Grasps run now.
    pub grasps_run: usize,
    /// Of those, valid (synthesised and held).
    pub grasps_valid: usize,
    /// Wall-clock time \[s\].
    pub seconds: f64,
    /// Grasps run per wall-clock second, all threads.
    pub grasps_per_second: f64,
    /// Mean simulated time per grasp run now \[s\].
    pub mean_simulated_seconds: f64,
}

/// Runs shard `shard` of `spec` into `dir`: writes or checks the manifest,
/// skips the chunks already there, runs the rest (their grasps in order, one
/// per free thread, with no wait at a chunk's end) and writes each chunk
/// atomically once its last grasp is done. `progress` is called with the
/// number of grasps done after each grasp.
pub fn run_shard(
    spec: &DatasetSpec,
    dir: &Path,
    shard: Shard,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ShardReport, DatasetError> {
    run_shard_with(spec, dir, shard, false, progress)
}

/// [`run_shard`], also writing each valid grasp's record into `DIR/records/`
/// as `{label}_{unit:08}.grasp.json` when `records` (for `dexgrasp replay`
/// and `dexgrasp export dexgraspbench DIR/records`); a resumed chunk's records
/// are written again, the same.
pub fn run_shard_with(
    spec: &DatasetSpec,
    dir: &Path,
    shard: Shard,
    records: bool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ShardReport, DatasetError> {
    let started = Instant::now();
    if shard.count != spec.shards {
        return Err(DatasetError::Bad(format!(
            "shard {}/{} of a dataset split into {}",
            shard.index,
            shard.count,
            crate::files::counted(spec.shards, "shard", "shards")
        )));
    }
    let objects = spec.check()?;
    let robot = spec.robot()?;
    let first = Scene::of_robot(&objects[0], &robot)?;
    let manifest = Manifest {
        format: DATASET_FORMAT.into(),
        version: DATASET_VERSION,
        created_by: format!("dexgrasp {}", env!("CARGO_PKG_VERSION")),
        spec: spec.clone(),
        joints: JointNames::of(first.handles()),
    };
    manifest.create_or_check(dir)?;
    let units: Vec<u64> = spec.shard_units(shard).collect();
    let meta = metadata(&manifest)?;
    let chunks: Vec<&[u64]> = units.chunks(spec.chunk).collect();
    let done = AtomicU64::new(0);
    // The chunks still to run, each with a slot per unit and a count of the
    // units left; the units go to the threads in order, one at a time, and
    // the thread that finishes a chunk's last unit writes the chunk.
    let mut pending = Vec::new();
    for (c, chunk) in chunks.iter().enumerate() {
        let path = chunk_path(dir, shard, c);
        if path.exists() {
            manifest.check_chunk(&path)?;
            progress(done.fetch_add(chunk.len() as u64, Ordering::Relaxed) + chunk.len() as u64);
        } else {
            pending.push(Pending {
                chunk: c,
                rows: Mutex::new(vec![None; chunk.len()]),
                left: AtomicUsize::new(chunk.len()),
                totals: Mutex::new(None),
            });
        }
    }
    let resumed = chunks.len() - pending.len();
    pending
        .iter()
        .flat_map(|p| {
            chunks[p.chunk]
                .iter()
                .enumerate()
                .map(move |(k, &u)| (p, k, u))
        })
        .par_bridge()
        .try_for_each(|(p, k, u)| -> Result<(), DatasetError> {
            let row = grasp_unit(spec, (&robot, &objects), u, records.then_some(dir))?;
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            lock(&p.rows)[k] = Some(row);
            if p.left.fetch_sub(1, Ordering::AcqRel) == 1 {
                let rows: Vec<GraspRow> = lock(&p.rows).drain(..).flatten().collect();
                let batch = to_batch(&rows).map_err(|e| DatasetError::Folder(e.to_string()))?;
                store::write_parquet(&chunk_path(dir, shard, p.chunk), &batch, &meta)?;
                *lock(&p.totals) = Some((
                    rows.len(),
                    rows.iter().filter(|r| r.success).count(),
                    rows.iter().map(|r| r.simulated_seconds).sum::<f64>(),
                ));
            }
            Ok(())
        })?;
    let (mut run, mut valid, mut simulated) = (0, 0, 0.0);
    for p in &pending {
        let (r, v, t) = lock(&p.totals).unwrap_or_default();
        (run, valid, simulated) = (run + r, valid + v, simulated + t);
    }
    let seconds = started.elapsed().as_secs_f64();
    Ok(ShardReport {
        shard,
        units: units.len() as u64,
        chunks: chunks.len(),
        chunks_resumed: resumed,
        grasps_run: run,
        grasps_valid: valid,
        seconds,
        grasps_per_second: if seconds > 0.0 {
            run as f64 / seconds
        } else {
            0.0
        },
        mean_simulated_seconds: simulated / run.max(1) as f64,
    })
}

/// A chunk being run: its rows as they come, the units left, and once
/// written its grasps, valid grasps and simulated seconds.
struct Pending {
    chunk: usize,
    rows: Mutex<Vec<Option<GraspRow>>>,
    left: AtomicUsize,
    totals: Mutex<Option<(usize, usize, f64)>>,
}

/// The value behind a mutex, even if a thread panicked holding it.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Unit `u`'s row: its grasp record ([`grasp_record`]) flattened. A
/// simulation that diverges is a failed row saying so (with the object and
/// the draw, and no joint vectors), not an error.
fn grasp_unit(
    spec: &DatasetSpec,
    (robot, objects): (&Robot, &[ObjectSpec]),
    u: u64,
    records: Option<&Path>,
) -> Result<GraspRow, DatasetError> {
    let g = spec.grasps_per_object as u64;
    let (o, i) = ((u / g) as u32, (u % g) as u32);
    let started = Instant::now();
    let result = grasp_record(spec, (robot, objects), u);
    let total_ms = started.elapsed().as_secs_f64() * 1e3;
    match result {
        Ok(record) => {
            let row = GraspRow::of(u, o, i, spec.seed, &record, total_ms);
            if let (Some(dir), true) = (records, row.success) {
                let folder = dir.join("records");
                crate::files::create_folder(&folder).map_err(|e| DatasetError::io(&folder, e))?;
                record
                    .write(&folder.join(format!("{}_{u:08}.grasp.json", record.label)))
                    .map_err(|e| DatasetError::Folder(e.to_string()))?;
            }
            Ok(row)
        }
        Err(DatasetError::Experiment(
            ExperimentError::Simulation(e)
            | ExperimentError::Validation(crate::validate::ValidationError::Simulation(e)),
        )) => {
            let (object, draw) = drawn_object(spec, &objects[o as usize], i as usize)?;
            Ok(GraspRow::unstable(
                u,
                o,
                i,
                spec.seed,
                &object,
                &draw,
                &e.to_string(),
                total_ms,
            ))
        }
        Err(e) => Err(e),
    }
}

/// Grasp `i`'s draw, and object `base` as it draws it: scaled, offset on the
/// table, turned.
fn drawn_object(
    spec: &DatasetSpec,
    base: &ObjectSpec,
    i: usize,
) -> Result<(ObjectSpec, Draw), DatasetError> {
    let draw = Draw::new(spec.seed, object_key(&base.spec), i, &spec.draw);
    let scaled = base.clone().with_scale(draw.scale)?;
    let p0 = scaled.world_position();
    let half = draw.yaw / 2.0;
    let object = scaled.with_pose(
        [p0[0] + draw.offset[0], p0[1] + draw.offset[1], p0[2]],
        Some([half.cos(), 0.0, 0.0, half.sin()]),
    )?;
    Ok((object, draw))
}

/// Unit `u`: its object and draw, the grasp synthesised and validated by
/// `robot` (the spec's, [`DatasetSpec::robot`]) as a grasp record (which
/// `dexgrasp replay` runs again).
pub fn grasp_record(
    spec: &DatasetSpec,
    (robot, objects): (&Robot, &[ObjectSpec]),
    u: u64,
) -> Result<crate::record::GraspRecord, DatasetError> {
    let g = spec.grasps_per_object as u64;
    let (o, i) = ((u / g) as usize, (u % g) as usize);
    let (object, draw) = drawn_object(spec, &objects[o], i)?;
    let scene = rested(drawn_scene(&object, robot)?, robot)?;
    let options = GraspOptions {
        synthesis: SynthesisSettings {
            approaches: vec![draw.approach.clone()],
            ..spec.synthesis.clone()
        },
        validation: Some(spec.validation.clone()),
        dexgraspbench: false,
    };
    Ok(run_grasp(&scene, &options, None)?.record)
}

/// `scene` with its object where it comes to rest, as
/// [`crate::experiments::resting`] makes it, but redrawn ([`drawn_scene`])
/// rather than composed again when the object moved.
fn rested(scene: Scene, robot: &Robot) -> Result<Scene, DatasetError> {
    match settled_object(&scene).map_err(ExperimentError::from)? {
        Some(object) => drawn_scene(&object, robot),
        None => Ok(scene),
    }
}

thread_local! {
    /// This thread's last composed scene of each primitive shape kind, which
    /// [`drawn_scene`] redraws for the next grasp of that kind.
    static SCENES: std::cell::RefCell<Vec<Scene>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The scene of a drawn object made by `robot`: [`Scene::of_robot`]'s, made
/// by redrawing this thread's last scene of the same robot and shape kind
/// ([`Scene::redrawn`]: the same model, byte for byte) when there is one, else
/// composed and kept.
fn drawn_scene(object: &ObjectSpec, robot: &Robot) -> Result<Scene, DatasetError> {
    SCENES.with_borrow_mut(|scenes| {
        let same_robot =
            |t: &Scene| t.arm() == Some(robot.arm) && t.hand().hash() == robot.hand.hash();
        for template in scenes.iter().filter(|t| same_robot(t)) {
            if let Some(scene) = template.redrawn(object)? {
                return Ok(scene);
            }
        }
        let scene = Scene::of_robot(object, robot)?;
        let kind = |s: &Scene| s.object().and_then(ObjectSpec::primitive_kind);
        if object.primitive_kind().is_some() {
            scenes.retain(|t| !same_robot(t) || kind(t) != kind(&scene));
            scenes.push(scene.clone());
        }
        Ok(scene)
    })
}

/// The Parquet key–value metadata: the manifest (with the joint names).
fn metadata(manifest: &Manifest) -> Result<Vec<(String, String)>, DatasetError> {
    Ok(vec![
        (
            "dexgrasp.dataset".into(),
            serde_json::to_string(manifest).map_err(DatasetError::json)?,
        ),
        ("dexgrasp.joints.arm".into(), manifest.joints.arm.join(",")),
        (
            "dexgrasp.joints.hand".into(),
            manifest.joints.hand.join(","),
        ),
    ])
}

/// What [`merge`] found and wrote.
#[derive(Debug, Clone, Serialize)]
pub struct MergeReport {
    /// `DIR/dataset.parquet`.
    pub path: PathBuf,
    /// Rows written.
    pub rows: u64,
    /// The per-object summary.
    pub summary: Summary,
}

/// Checks that every shard of the folder is complete (every chunk file there,
/// every unit exactly once) and writes `dataset.parquet` ordered by unit,
/// `summary.json` and `summary.md`. Missing chunks are an error listing them.
pub fn merge(dir: &Path) -> Result<MergeReport, DatasetError> {
    let manifest = Manifest::read(dir)?;
    let spec = &manifest.spec;
    let schema = schema();
    let mut missing = Vec::new();
    let mut batches = Vec::new();
    for index in 0..spec.shards {
        let shard = Shard {
            index,
            count: spec.shards,
        };
        let units: Vec<u64> = spec.shard_units(shard).collect();
        for (c, chunk) in units.chunks(spec.chunk).enumerate() {
            let path = chunk_path(dir, shard, c);
            if !path.exists() {
                missing.push(format!("shard {index}/{} chunk {c}", spec.shards));
                continue;
            }
            let file = manifest.check_chunk(&path)?;
            let batch = store::read_rows(file, &path, &schema)?;
            if store::units(&batch)? != chunk {
                return Err(DatasetError::Folder(format!(
                    "{}: its rows are not the units of that chunk",
                    path.display()
                )));
            }
            batches.push(batch);
        }
    }
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(10).map(String::as_str).collect();
        return Err(DatasetError::Incomplete(format!(
            "{} of the dataset's chunks {} missing ({}{}): run those shards again",
            missing.len(),
            if missing.len() == 1 { "is" } else { "are" },
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        )));
    }
    let merged = store::sorted_by_unit(&schema, &batches)?;
    let got = store::units(&merged)?;
    if got.len() as u64 != spec.units() || got.iter().enumerate().any(|(i, &u)| u != i as u64) {
        return Err(DatasetError::Folder(
            "the shards' rows do not cover every unit exactly once".into(),
        ));
    }
    let path = dir.join("dataset.parquet");
    store::write_parquet(&path, &merged, &metadata(&manifest)?)?;
    let summary = Summary::of(&merged, spec)?;
    let json = serde_json::to_string_pretty(&summary).map_err(DatasetError::json)?;
    crate::files::write_atomic(&dir.join("summary.json"), |w| w.write_all(json.as_bytes()))?;
    let markdown = summary.markdown();
    crate::files::write_atomic(&dir.join("summary.md"), |w| {
        w.write_all(markdown.as_bytes())
    })?;
    Ok(MergeReport {
        path,
        rows: got.len() as u64,
        summary,
    })
}

/// Whether two row batches are equal, column by column, leaving out the
/// wall-clock [`TIMING_COLUMNS`].
pub fn same_rows(a: &arrow_array::RecordBatch, b: &arrow_array::RecordBatch) -> bool {
    let keep = |batch: &arrow_array::RecordBatch| -> Vec<arrow_array::ArrayRef> {
        batch
            .schema()
            .fields()
            .iter()
            .zip(batch.columns())
            .filter(|(f, _)| !TIMING_COLUMNS.contains(&f.name().as_str()))
            .map(|(_, c)| c.clone())
            .collect()
    };
    a.schema().fields() == b.schema().fields() && keep(a) == keep(b)
}
