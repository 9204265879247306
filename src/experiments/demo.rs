//! `dexgrasp demo`: the main job. Builds the scene for every built-in object,
//! holds the start posture in physics, renders pictures and writes `report.md`
//! and `demo.json` into one folder.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::{ExperimentError, IkFigure, Report, progress_bar, run_ik_figures};
use crate::scene::{BUILTIN_OBJECTS, ObjectSpec, Renderer, Scene};
use crate::synthesis::{SynthesisResult, SynthesisSettings, synthesize};
use crate::validate::{HoldReport, hold_start};

/// Settings of the demo.
#[derive(Debug, Clone)]
pub struct DemoOptions {
    /// Output folder (created if missing).
    pub out: PathBuf,
    /// Picture size [px].
    pub width: u32,
    /// Picture size [px].
    pub height: u32,
    /// Simulated hold time [s].
    pub hold_seconds: f64,
}

impl Default for DemoOptions {
    fn default() -> Self {
        Self {
            out: PathBuf::from("out"),
            width: 640,
            height: 480,
            hold_seconds: 2.0,
        }
    }
}

/// One object's part of the demo.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectDemo {
    /// The object's name.
    pub object: String,
    /// The exported scene (relative to the output folder).
    pub scene_file: String,
    /// The hold of the start posture.
    pub hold: HoldReport,
    /// The synthesised grasp (kinematic).
    pub grasp: SynthesisResult,
    /// Picture files (relative to the output folder).
    pub pictures: Vec<String>,
}

/// Everything the demo measured, as written to `demo.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DemoSummary {
    /// The machine it ran on.
    pub machine: String,
    /// Per-object results.
    pub objects: Vec<ObjectDemo>,
    /// The seed's IK experiments.
    pub ik_figures: Vec<IkFigure>,
    /// Why pictures are missing, when they are.
    pub pictures_skipped: Option<String>,
    /// Wall-clock time of the whole demo [s].
    pub seconds: f64,
}

/// Runs the demo and writes `report.md`, `demo.json`, scenes and pictures into `options.out`.
pub fn run_demo(options: &DemoOptions) -> Result<DemoSummary, ExperimentError> {
    let started = Instant::now();
    std::fs::create_dir_all(&options.out).map_err(|e| ExperimentError::io(&options.out, e))?;
    let bar = progress_bar(BUILTIN_OBJECTS.len() as u64 + 1, "demo");
    let mut objects = Vec::new();
    let mut pictures_skipped = None;
    for name in BUILTIN_OBJECTS {
        bar.set_message(format!("{name}: scene, hold, pictures"));
        let scene = Scene::build(&ObjectSpec::builtin(name)?)?;
        let scene_file = format!("scene_{name}.xml");
        scene.export(&options.out.join(&scene_file))?;
        let hold = hold_start(&scene, options.hold_seconds)?;
        let grasp = synthesize(&scene, &SynthesisSettings::default())?;
        let pictures = match render_start(&scene, name, &grasp, options) {
            Ok(files) => files,
            Err(e) => {
                bar.println(format!("warning: pictures skipped: {e}"));
                pictures_skipped = Some(e.to_string());
                Vec::new()
            }
        };
        objects.push(ObjectDemo {
            object: name.to_string(),
            scene_file,
            hold,
            grasp,
            pictures,
        });
        bar.inc(1);
    }
    bar.set_message("IK figures");
    let ball = Scene::build(&ObjectSpec::builtin("ball")?)?;
    let pictures_dir = pictures_skipped.is_none().then_some(options.out.as_path());
    let ik_figures = run_ik_figures(&ball, pictures_dir)?;
    bar.inc(1);
    bar.finish_and_clear();
    let summary = DemoSummary {
        machine: machine(),
        objects,
        ik_figures,
        pictures_skipped,
        seconds: started.elapsed().as_secs_f64(),
    };
    write_outputs(&summary, &options.out)?;
    Ok(summary)
}

/// Front and side pictures of the start state, then of the synthesised grasp
/// (close-up, front, side) and its loss curve.
fn render_start(
    scene: &Scene,
    name: &str,
    grasp: &SynthesisResult,
    options: &DemoOptions,
) -> Result<Vec<String>, ExperimentError> {
    let mut renderer = Renderer::new(scene, options.width, options.height)?;
    let mut data = scene.start_data();
    let mut files = Vec::new();
    let mut shoot = |data: &mut crate::scene::Data,
                     camera: &str,
                     file: String|
     -> Result<(), ExperimentError> {
        renderer
            .render(data, camera)?
            .save_png(&options.out.join(&file))?;
        files.push(file);
        Ok(())
    };
    for camera in ["front", "side"] {
        shoot(&mut data, camera, format!("{name}_{camera}.png"))?;
    }
    scene.reset(&mut data, &grasp.qpos);
    for camera in ["closeup", "front", "side"] {
        shoot(&mut data, camera, format!("{name}_grasp_{camera}.png"))?;
    }
    let plot = format!("{name}_loss.png");
    super::loss_curve(
        &options.out.join(&plot),
        &format!("grasp synthesis loss, {name}"),
        &[("loss", &grasp.loss_history)],
    )?;
    files.push(plot);
    Ok(files)
}

fn write_outputs(summary: &DemoSummary, out: &Path) -> Result<(), ExperimentError> {
    let json = serde_json::to_string_pretty(summary).map_err(|e| ExperimentError::Io {
        path: "demo.json".into(),
        source: e.into(),
    })?;
    let json_path = out.join("demo.json");
    std::fs::write(&json_path, json).map_err(|e| ExperimentError::io(&json_path, e))?;
    report(summary).write(&out.join("report.md"))
}

fn report(summary: &DemoSummary) -> Report {
    let mut r = Report::new("dexgrasp demo");
    r.paragraph(&format!(
        "Machine: {}. Wall-clock time: {:.1} s.",
        summary.machine, summary.seconds
    ));
    r.section("Holding the start posture");
    r.paragraph(
        "The Sawyer arm with the Allegro hand at the course's start posture, position servos \
         holding it; the object rests on the table. Drift is the palm site's distance from \
         where it started.",
    );
    let rows: Vec<Vec<String>> = summary
        .objects
        .iter()
        .map(|o| {
            vec![
                o.object.clone(),
                format!("{:.1}", o.hold.seconds),
                format!("{:.3}", o.hold.palm_drift_max * 1000.0),
                format!("{:.3}", o.hold.object_displacement * 1000.0),
                format!("[{}]({})", o.scene_file, o.scene_file),
            ]
        })
        .collect();
    r.table(
        &[
            "object",
            "hold [s]",
            "max palm drift [mm]",
            "object moved [mm]",
            "scene (MJCF)",
        ],
        &rows,
    );
    grasp_section(&mut r, &summary.objects);
    ik_section(&mut r, &summary.ik_figures);
    r.section("Pictures");
    match &summary.pictures_skipped {
        Some(reason) => r.paragraph(&format!("Pictures were skipped: {reason}")),
        None => {
            for o in &summary.objects {
                let pics: Vec<(&str, &str)> = o
                    .pictures
                    .iter()
                    .map(|p| (o.object.as_str(), p.as_str()))
                    .collect();
                r.pictures(&pics);
            }
        }
    }
    r
}

fn grasp_section(r: &mut Report, objects: &[ObjectDemo]) {
    r.section("Grasp synthesis (kinematic)");
    r.paragraph(
        "Pre-grasp by the arm's IK 0.14 m above the object, then the hand's objective: exact \
         fingertip distances (mj_geomDistance), then Q+ and Q− of the fingertip contacts \
         (μ = 0.5). Physics validation of these grasps is not in this version yet.",
    );
    let rows: Vec<Vec<String>> = objects
        .iter()
        .map(|o| {
            let g = &o.grasp;
            let q = g.quality.as_ref();
            vec![
                o.object.clone(),
                if g.success { "yes".into() } else { "no".into() },
                q.map_or("-".into(), |q| format!("{:.1e}", q.q_plus)),
                q.and_then(|q| q.q_minus)
                    .map_or("N/A".into(), |v| format!("{v:.2e}")),
                q.map_or("-".into(), |q| format!("{:.2e}", q.epsilon)),
                format!("{:.2}", g.grasp_height),
                g.iterations.to_string(),
                format!("{:.1}", g.synthesis_ms),
            ]
        })
        .collect();
    r.table(
        &[
            "object",
            "force closure (Q− < 0)",
            "Q+",
            "Q−",
            "ε",
            "palm height [m]",
            "iterations",
            "ms",
        ],
        &rows,
    );
    for o in objects {
        let pics: Vec<(&str, &str)> = o
            .pictures
            .iter()
            .filter(|p| p.contains("_grasp_") || p.ends_with("_loss.png"))
            .map(|p| (o.object.as_str(), p.as_str()))
            .collect();
        r.pictures(&pics);
    }
}

fn ik_section(r: &mut Report, figures: &[IkFigure]) {
    r.section("Inverse kinematics: the seed's experiments");
    r.paragraph(
        "Levenberg–Marquardt over the stacked site errors, tolerance 1e-5 m and 1e-5 rad \
         per site, up to 20 seeded restarts. Green spheres mark the targets.",
    );
    let rows: Vec<Vec<String>> = figures
        .iter()
        .map(|f| {
            let res = &f.result;
            vec![
                f.name.clone(),
                f.description.clone(),
                f.joints.clone(),
                if res.converged {
                    "yes".into()
                } else {
                    "no".into()
                },
                format!("{:.2e}", res.max_position_error()),
                format!("{:.2e}", res.max_orientation_error()),
                res.iterations.to_string(),
                format!("{:.2}", res.solve_ms),
            ]
        })
        .collect();
    r.table(
        &[
            "run",
            "what",
            "joints",
            "converged",
            "max position error [m]",
            "max orientation error [rad]",
            "iterations",
            "ms",
        ],
        &rows,
    );
    let pics: Vec<(&str, &str)> = figures
        .iter()
        .filter_map(|f| f.picture.as_deref().map(|p| (f.name.as_str(), p)))
        .collect();
    r.pictures(&pics);
}

/// A one-line description of this machine: CPU model and core count.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".to_string());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{cpu}, {cores} cores")
}
