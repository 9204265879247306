//! One grasp end to end: synthesis, validation in physics, and (optionally) the
//! files a person looks at: pictures, the loss curve, a video of the lift, the
//! exported scene and the final state.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::ExperimentError;
use super::files::OutputDir;
use crate::record::{GraspRecord, Outcome};
use crate::scene::{Data, Scene};
use crate::synthesis::{SynthesisResult, SynthesisSettings, synthesize};
use crate::validate::{
    DexGraspBenchReport, Grasp, Stage, TrajectorySample, ValidationReport, ValidationSettings,
    settled_object, validate_grasp_recorded,
};

/// The cameras of the grasp's pictures.
pub(super) const GRASP_CAMERAS: [&str; 3] = ["front", "side", "closeup"];

/// The outcome of one grasp, as `dexgrasp grasp --json` prints it.
#[derive(Debug, Clone, Serialize)]
pub struct GraspRun {
    /// The object's label.
    pub object: String,
    /// Synthesis found force closure and (when validated) the lift held.
    pub success: bool,
    /// Q+ of the synthesised contacts.
    pub q_plus: Option<f64>,
    /// Q− (`None` when not available).
    pub q_minus: Option<f64>,
    /// Ferrari–Canny ε.
    pub epsilon: Option<f64>,
    /// Disturbance directions passed (0–6, 5 cm / 15° rule), when validated.
    pub disturbance_passed: Option<usize>,
    /// The same with the strict 2 cm rule.
    pub disturbance_passed_strict: Option<usize>,
    /// Deepest overlap of any hand pair at the synthesised grasp \[m\]
    /// (the pairs are in `synthesis.penetrating_pairs`).
    pub max_pair_penetration: f64,
    /// Synthesis time \[ms\].
    pub synthesis_ms: f64,
    /// Synthesis and validation time \[ms\], DexGraspBench's test included when
    /// it ran (files not included).
    pub total_ms: f64,
    /// The synthesis.
    pub synthesis: SynthesisResult,
    /// The loss after each synthesis iteration.
    pub loss_history: Vec<f64>,
    /// The validation in physics, unless skipped.
    pub validation: Option<ValidationReport>,
    /// DexGraspBench's disturbance test in its floating-hand scene, when asked
    /// for ([`GraspOptions::dexgraspbench`]) and the pre-grasp converged.
    pub dexgraspbench: Option<DexGraspBenchReport>,
    /// The object's trajectory during validation (time, stage, position, quaternion).
    pub object_trajectory: Vec<TrajectorySample>,
    /// Files written (relative to the output folder).
    pub files: Vec<String>,
    /// The grasp record (written as `{object}.grasp.json` with the files).
    #[serde(skip)]
    pub record: GraspRecord,
}

/// What to run and where to write.
#[derive(Debug, Clone, Default)]
pub struct GraspOptions {
    /// Synthesis settings.
    pub synthesis: SynthesisSettings,
    /// Validation settings; `None` skips validation.
    pub validation: Option<ValidationSettings>,
    /// Also run DexGraspBench's disturbance test on the grasp, in its
    /// floating-hand scene ([`GraspRecord::dexgraspbench`]); default `false`.
    pub dexgraspbench: bool,
}

/// The synthesised grasp as validation takes it: arm at the pre-grasp, hand
/// closed at the synthesis's answer, opened to the thumb-opposed pre-shape.
pub fn grasp_of(synthesis: &SynthesisResult) -> Grasp {
    Grasp {
        arm: synthesis.arm.clone(),
        hand_closed: synthesis.hand.clone(),
        hand_open: Some(synthesis.hand_open.clone()),
        hand_squeezed: None,
    }
}

/// Synthesises and validates a grasp of the scene's object; with `out`, writes
/// the pictures, plot, video, scene and final state there.
pub fn run_grasp(
    scene: &Scene,
    options: &GraspOptions,
    out: Option<&Path>,
) -> Result<GraspRun, ExperimentError> {
    let started = Instant::now();
    let synthesis = synthesize(scene, &options.synthesis)?;
    let grasp = grasp_of(&synthesis);
    let mut frames: Vec<Vec<f64>> = Vec::new();
    let validation = match &options.validation {
        Some(settings) if synthesis.pregrasp.converged => {
            let mut record = |stage: Stage, data: &Data| {
                if out.is_some() && matches!(stage, Stage::Lift | Stage::Hold) {
                    frames.push(data.qpos().to_vec());
                }
            };
            Some(validate_grasp_recorded(
                scene,
                &grasp,
                settings,
                &mut record,
            )?)
        }
        _ => None,
    };
    let outcome = options
        .validation
        .as_ref()
        .zip(validation.as_ref())
        .map(|(settings, report)| Outcome::Grasp {
            settings: settings.clone(),
            report: report.clone(),
        });
    let record = GraspRecord::new(scene, &options.synthesis, &synthesis, &grasp, outcome)?;
    let dexgraspbench = (options.dexgraspbench && synthesis.pregrasp.converged)
        .then(|| record.dexgraspbench())
        .transpose()?;
    let total_ms = started.elapsed().as_secs_f64() * 1e3;
    let quality = synthesis.quality.as_ref();
    let held = validation.as_ref().is_none_or(|v| v.success);
    let validated_ok = options.validation.is_none() || validation.is_some();
    let mut run = GraspRun {
        object: scene.object().map_or("object".into(), |o| o.label.clone()),
        success: synthesis.success && held && validated_ok,
        q_plus: quality.map(|q| q.q_plus),
        q_minus: quality.and_then(|q| q.q_minus),
        epsilon: quality.map(|q| q.epsilon),
        disturbance_passed: validation
            .as_ref()
            .and_then(|v| v.disturbance.as_ref())
            .map(|d| d.passed),
        disturbance_passed_strict: validation
            .as_ref()
            .and_then(|v| v.disturbance.as_ref())
            .map(|d| d.passed_strict),
        max_pair_penetration: synthesis.max_pair_penetration,
        synthesis_ms: synthesis.synthesis_ms,
        total_ms,
        loss_history: synthesis.loss_history.clone(),
        object_trajectory: validation
            .as_ref()
            .map_or_else(Vec::new, |v| v.trajectory.clone()),
        synthesis,
        validation,
        dexgraspbench,
        files: Vec::new(),
        record,
    };
    if let Some(dir) = out {
        run.files = write_files(scene, &run, &frames, dir)?;
    }
    Ok(run)
}

/// Scene, loss curve, final state, pictures (front, side and close-up of the
/// grasp; the lift's last frame) and the GIF of the lift.
fn write_files(
    scene: &Scene,
    run: &GraspRun,
    frames: &[Vec<f64>],
    dir: &Path,
) -> Result<Vec<String>, ExperimentError> {
    let mut out = OutputDir::create(dir, scene, &run.object)?;
    out.record(&run.record)?;
    out.scene()?;
    out.loss_curve(&run.loss_history)?;
    if let Some(v) = &run.validation {
        out.final_state(&v.final_state)?;
    }
    out.pictures(&run.synthesis.qpos, "grasp", &GRASP_CAMERAS)?;
    if let Some(last) = frames.last() {
        out.pictures(last, "lift", &["front"])?;
        out.gif(frames, "lift", "closeup")?;
    }
    Ok(out.files())
}

/// The scene with its object where it comes to rest ([`settled_object`]):
/// composed again at the resting pose when the object tips or slides more than
/// 0.5 mm from where it was placed; otherwise (and for a loaded `--model`
/// scene) the scene itself.
pub fn resting(scene: Scene) -> Result<Scene, ExperimentError> {
    let Some(arm) = scene.arm() else {
        return Ok(scene);
    };
    match settled_object(&scene)? {
        Some(object) => Ok(Scene::build_on(&object, scene.hand(), arm)?),
        None => Ok(scene),
    }
}
