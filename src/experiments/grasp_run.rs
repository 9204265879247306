//! One grasp end to end: synthesis, validation in physics, and (optionally) the
//! files a person looks at: pictures, the loss curve, a video of the lift, the
//! exported scene and the final state.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::{ExperimentError, loss_curve};
use crate::scene::{Data, JointValues, Renderer, Scene};
use crate::synthesis::{SynthesisResult, SynthesisSettings, preshape, synthesize};
use crate::validate::{
    Grasp, Stage, TrajectorySample, ValidationReport, ValidationSettings, validate_grasp_recorded,
};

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
    /// Synthesis time [ms].
    pub synthesis_ms: f64,
    /// Synthesis and validation time [ms] (files not included).
    pub total_ms: f64,
    /// The synthesis.
    pub synthesis: SynthesisResult,
    /// The loss after each synthesis iteration.
    pub loss_history: Vec<f64>,
    /// The validation in physics, unless skipped.
    pub validation: Option<ValidationReport>,
    /// The object's trajectory during validation (time, stage, position, quaternion).
    pub object_trajectory: Vec<TrajectorySample>,
    /// Files written (relative to the output folder).
    pub files: Vec<String>,
}

/// What to run and where to write.
#[derive(Debug, Clone, Default)]
pub struct GraspOptions {
    /// Synthesis settings.
    pub synthesis: SynthesisSettings,
    /// Validation settings; `None` skips validation.
    pub validation: Option<ValidationSettings>,
}

/// The synthesised grasp as validation takes it: arm at the pre-grasp, hand
/// closed at the synthesis's answer, opened to the thumb-opposed pre-shape.
pub fn grasp_of(scene: &Scene, synthesis: &SynthesisResult) -> Grasp {
    let mut open = scene.start().qpos.clone();
    preshape(scene, &mut open);
    Grasp {
        arm: synthesis.arm.clone(),
        hand_closed: synthesis.hand.clone(),
        hand_open: Some(
            scene
                .handles()
                .hand_joints
                .iter()
                .map(|j| open[j.qpos_adr])
                .collect(),
        ),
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
    let mut frames: Vec<Vec<f64>> = Vec::new();
    let validation = match &options.validation {
        Some(settings) if synthesis.pregrasp.converged => {
            let grasp = grasp_of(scene, &synthesis);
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
        synthesis_ms: synthesis.synthesis_ms,
        total_ms,
        loss_history: synthesis.loss_history.clone(),
        object_trajectory: validation
            .as_ref()
            .map_or_else(Vec::new, |v| v.trajectory.clone()),
        synthesis,
        validation,
        files: Vec::new(),
    };
    if let Some(dir) = out {
        run.files = write_files(scene, &run, &frames, dir)?;
    }
    Ok(run)
}

/// Pictures (front, side of the grasp; the lift's last frame), loss curve, GIF,
/// scene and final state.
fn write_files(
    scene: &Scene,
    run: &GraspRun,
    frames: &[Vec<f64>],
    dir: &Path,
) -> Result<Vec<String>, ExperimentError> {
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    let mut files = Vec::new();
    let name = &run.object;
    let scene_file = format!("{name}_scene.xml");
    scene.export(&dir.join(&scene_file))?;
    files.push(scene_file);
    let plot = format!("{name}_loss.png");
    loss_curve(
        &dir.join(&plot),
        &format!("grasp synthesis loss, {name}"),
        &[("loss", &run.loss_history)],
    )?;
    files.push(plot);
    if let Some(v) = &run.validation {
        let state = format!("{name}_final_state.json");
        let values = JointValues::from_qpos(scene.model(), &v.final_qpos);
        let text = serde_json::to_string_pretty(&values)
            .map_err(|e| ExperimentError::Plot(e.to_string()))?;
        std::fs::write(dir.join(&state), text)
            .map_err(|e| ExperimentError::io(&dir.join(&state), e))?;
        files.push(state);
    }
    let mut renderer = Renderer::new(scene, 640, 480)?;
    let mut data = scene.start_data();
    scene.reset(&mut data, &run.synthesis.qpos);
    for camera in ["front", "side", "closeup"] {
        let file = format!("{name}_grasp_{camera}.png");
        renderer
            .render(&mut data, camera)?
            .save_png(&dir.join(&file))?;
        files.push(file);
    }
    if let Some(last) = frames.last() {
        scene.reset(&mut data, last);
        let file = format!("{name}_lift_front.png");
        renderer
            .render(&mut data, "front")?
            .save_png(&dir.join(&file))?;
        files.push(file);
        let video = format!("{name}_lift.gif");
        write_gif(scene, frames, &dir.join(&video))?;
        files.push(video);
    }
    Ok(files)
}

/// The recorded frames as an animated GIF (320 × 240, close-up camera).
fn write_gif(scene: &Scene, frames: &[Vec<f64>], path: &Path) -> Result<(), ExperimentError> {
    let (w, h) = (320u16, 240u16);
    let mut renderer = Renderer::new(scene, u32::from(w), u32::from(h))?;
    let file = std::fs::File::create(path).map_err(|e| ExperimentError::io(path, e))?;
    let gif_err = |e: gif::EncodingError| ExperimentError::Plot(format!("{}: {e}", path.display()));
    let mut encoder =
        gif::Encoder::new(std::io::BufWriter::new(file), w, h, &[]).map_err(gif_err)?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
    let mut data = scene.start_data();
    // Every second recorded frame: 0.08 s apart, played at that speed.
    for qpos in frames.iter().step_by(2) {
        scene.reset(&mut data, qpos);
        let image = renderer.render(&mut data, "closeup")?;
        let mut frame = gif::Frame::from_rgb_speed(w, h, &image.rgb, 10);
        frame.delay = 8;
        encoder.write_frame(&frame).map_err(gif_err)?;
    }
    Ok(())
}
