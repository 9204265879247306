//! One pick and place end to end: synthesis, placement into the container in
//! physics, and (optionally) the files: pictures of the grasp and of the object
//! at rest in the container, a video from the lift to the rest, the exported
//! scene and the final state.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::files::OutputDir;
use super::grasp_run::GRASP_CAMERAS;
use super::{ExperimentError, grasp_of};
use crate::record::{GraspRecord, Outcome};
use crate::scene::{Data, Scene};
use crate::synthesis::{SynthesisResult, SynthesisSettings, synthesize};
use crate::validate::{PlaceReport, PlaceSettings, Stage, place_object_recorded};

/// What to run.
#[derive(Debug, Clone, Default)]
pub struct PlaceOptions {
    /// Synthesis settings.
    pub synthesis: SynthesisSettings,
    /// Placement settings.
    pub place: PlaceSettings,
}

/// The outcome of one pick and place, as `dexgrasp place --json` prints it.
#[derive(Debug, Clone, Serialize)]
pub struct PlaceRun {
    /// The object's label.
    pub object: String,
    /// Synthesis found force closure, and the object came to rest inside the container.
    pub success: bool,
    /// The lift and hold succeeded (false when synthesis found no pre-grasp).
    pub lift_success: bool,
    /// The object ended inside the container (false when not placed).
    pub inside_container: bool,
    /// The object's centre at the end, world frame \[m\] (`None` when not placed).
    pub object_final_position: Option<[f64; 3]>,
    /// Synthesis time \[ms\].
    pub synthesis_ms: f64,
    /// Synthesis and placement time \[ms\] (files not included).
    pub total_ms: f64,
    /// The synthesis.
    pub synthesis: SynthesisResult,
    /// The placement in physics; `None` when synthesis found no pre-grasp.
    pub place: Option<PlaceReport>,
    /// Files written (relative to the output folder).
    pub files: Vec<String>,
    /// The grasp record (written as `{object}.grasp.json` with the files).
    #[serde(skip)]
    pub record: GraspRecord,
}

/// The stages shown in the video: from the lift to the rest in the container.
fn in_video(stage: Stage) -> bool {
    !matches!(stage, Stage::Close | Stage::Squeeze | Stage::Settle)
}

/// Synthesises a grasp of the scene's object and places it into the scene's
/// container; with `out`, writes the pictures, plot, video, scene and final
/// state there. A scene without a container is an error before synthesis runs.
pub fn run_place(
    scene: &Scene,
    options: &PlaceOptions,
    out: Option<&Path>,
) -> Result<PlaceRun, ExperimentError> {
    let started = Instant::now();
    options.place.validate()?;
    if scene.container().is_none() {
        return Err(crate::validate::ValidationError::NoContainer.into());
    }
    let synthesis = synthesize(scene, &options.synthesis)?;
    let grasp = grasp_of(&synthesis);
    let mut frames: Vec<Vec<f64>> = Vec::new();
    let place = match synthesis.pregrasp.converged {
        true => {
            let mut record = |stage: Stage, data: &Data| {
                if out.is_some() && in_video(stage) {
                    frames.push(data.qpos().to_vec());
                }
            };
            Some(place_object_recorded(
                scene,
                &grasp,
                &options.place,
                &mut record,
            )?)
        }
        false => None,
    };
    let total_ms = started.elapsed().as_secs_f64() * 1e3;
    let outcome = place.as_ref().map(|report| Outcome::Place {
        settings: options.place.clone(),
        report: report.clone(),
    });
    let record = GraspRecord::new(scene, &options.synthesis, &synthesis, &grasp, outcome)?;
    let mut run = PlaceRun {
        object: scene.object().map_or("object".into(), |o| o.label.clone()),
        success: synthesis.success && place.as_ref().is_some_and(|p| p.success),
        lift_success: place.as_ref().is_some_and(|p| p.lift_success),
        inside_container: place.as_ref().is_some_and(|p| p.inside_container),
        object_final_position: place.as_ref().map(|p| p.object_final_position),
        synthesis_ms: synthesis.synthesis_ms,
        total_ms,
        synthesis,
        place,
        files: Vec::new(),
        record,
    };
    if let Some(dir) = out {
        run.files = write_files(scene, &run, &frames, dir)?;
    }
    Ok(run)
}

/// Scene, loss curve, final state (at rest in the container), pictures
/// (front, side and close-up of the grasp; front, close-up and top at the end)
/// and the GIF from the lift to the end.
fn write_files(
    scene: &Scene,
    run: &PlaceRun,
    frames: &[Vec<f64>],
    dir: &Path,
) -> Result<Vec<String>, ExperimentError> {
    let mut out = OutputDir::create(dir, scene, &run.object)?;
    out.record(&run.record)?;
    out.scene()?;
    out.loss_curve(&run.synthesis.loss_history)?;
    if let Some(p) = &run.place {
        out.final_state(&p.final_state)?;
    }
    out.pictures(&run.synthesis.qpos, "grasp", &GRASP_CAMERAS)?;
    if let Some(p) = &run.place {
        out.pictures(&p.final_state.qpos, "placed", &["front", "closeup", "top"])?;
    }
    if !frames.is_empty() {
        out.gif(frames, "place", "closeup")?;
    }
    Ok(out.files())
}
