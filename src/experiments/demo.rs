//! `dexgrasp demo`: the main job. Builds the scene for every built-in object,
//! holds the start posture in physics, renders pictures and writes `report.md`
//! and `demo.json` into one folder.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::{
    ExperimentError, IkFigure, PlaceOptions, PlaceRun, Report, TrialTask, progress_bar,
    run_ik_figures, run_place,
};
use super::{
    GraspOptions, GraspRun, SweepRow, TrialReport, run_grasp, run_sweep, run_trials_with,
    sweep_markdown, sweep_plot, trials_markdown,
};
use crate::scene::{Image, ObjectSpec, Renderer, Robot, Scene};
use crate::validate::ValidationSettings;
use crate::validate::{HoldReport, hold_start};

/// Trials per object in the demo's small trial table.
const DEMO_TRIALS: usize = 10;

/// A convex pebble (an ellipsoid with semi-axes 4.5, 3.5 and 3 cm sampled on 8
/// meridians and 5 parallels, plus the poles) as OBJ text: the demo's mesh object.
fn pebble_obj() -> String {
    let (a, b, c) = (0.045, 0.035, 0.03);
    let mut text = String::from("# dexgrasp demo pebble (convex)\n");
    let rings = 5;
    let meridians = 8;
    text += &format!("v 0 0 {}\n", -c);
    for i in 1..=rings {
        let lat =
            -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / (rings + 1) as f64;
        for k in 0..meridians {
            let lon = 2.0 * std::f64::consts::PI * k as f64 / meridians as f64;
            text += &format!(
                "v {:.5} {:.5} {:.5}\n",
                a * lat.cos() * lon.cos(),
                b * lat.cos() * lon.sin(),
                c * lat.sin()
            );
        }
    }
    text += &format!("v 0 0 {c}\n");
    let ring = |i: usize, k: usize| 2 + (i - 1) * meridians + k % meridians; // 1-based OBJ index
    let top = 2 + rings * meridians;
    for k in 0..meridians {
        text += &format!("f 1 {} {}\n", ring(1, k + 1), ring(1, k));
        text += &format!("f {top} {} {}\n", ring(rings, k), ring(rings, k + 1));
        for i in 1..rings {
            text += &format!(
                "f {} {} {}\n",
                ring(i, k),
                ring(i, k + 1),
                ring(i + 1, k + 1)
            );
            text += &format!(
                "f {} {} {}\n",
                ring(i, k),
                ring(i + 1, k + 1),
                ring(i + 1, k)
            );
        }
    }
    text
}

/// The seed's Table I heights, and the wider range 0.10–0.20 m.
const DEMO_HEIGHTS: [f64; 7] = [0.10, 0.12, 0.13, 0.14, 0.16, 0.18, 0.20];

/// Settings of the demo.
#[derive(Debug, Clone)]
pub struct DemoOptions {
    /// Output folder (created if missing).
    pub out: PathBuf,
    /// Picture size \[px\].
    pub width: u32,
    /// Picture size \[px\].
    pub height: u32,
    /// Simulated hold time \[s\].
    pub hold_seconds: f64,
    /// The robot; `None` (the default): our Allegro on our Sawyer.
    pub robot: Option<Robot>,
}

impl Default for DemoOptions {
    fn default() -> Self {
        Self {
            out: PathBuf::from("out"),
            width: 640,
            height: 480,
            hold_seconds: 2.0,
            robot: None,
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
    /// The grasp: synthesis and validation in physics.
    pub grasp: GraspRun,
    /// Picture files (relative to the output folder).
    pub pictures: Vec<String>,
}

/// Everything the demo measured, as written to `demo.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DemoSummary {
    /// The machine it ran on.
    pub machine: String,
    /// The hand's name.
    pub hand: String,
    /// What carried it (`sawyer`, `floating`).
    pub arm: String,
    /// Per-object results.
    pub objects: Vec<ObjectDemo>,
    /// The seed's IK experiments.
    pub ik_figures: Vec<IkFigure>,
    /// The starting-height table (ball).
    pub height_table: Vec<SweepRow>,
    /// A small randomised-trial table (ball, cube).
    pub trials: Vec<TrialReport>,
    /// Ball and cube picked and placed into the container (files in `place/`).
    pub placements: Vec<PlaceRun>,
    /// Why pictures are missing, when they are.
    pub pictures_skipped: Option<String>,
    /// Wall-clock time of the whole demo \[s\].
    pub seconds: f64,
}

/// Runs the demo and writes `report.md`, `demo.json`, scenes and pictures into `options.out`.
pub fn run_demo(options: &DemoOptions) -> Result<DemoSummary, ExperimentError> {
    let started = Instant::now();
    let robot = match &options.robot {
        Some(robot) => robot.clone(),
        None => Robot::allegro()?,
    };
    crate::files::create_folder(&options.out).map_err(|e| ExperimentError::io(&options.out, e))?;
    let pebble = options.out.join("pebble.obj");
    crate::files::write_atomic(&pebble, |w| w.write_all(pebble_obj().as_bytes()))?;
    let specs = [
        "ball".to_string(),
        "cube".to_string(),
        "cylinder:r=0.03,h=0.12".to_string(),
        format!("mesh:{}", pebble.display()),
        "mug".to_string(),
        "slab".to_string(),
    ];
    let bar = progress_bar(specs.len() as u64 + 5, "demo");
    let grasp_options = GraspOptions {
        validation: Some(ValidationSettings::default()),
        ..GraspOptions::default()
    };
    let mut objects = Vec::new();
    let mut pictures_skipped = None;
    for spec in &specs {
        let object = ObjectSpec::parse(spec)?;
        let name = object.label.clone();
        let name = name.as_str();
        bar.set_message(format!("{name}: scene, hold, grasp, pictures"));
        let scene = Scene::of_robot(&object, &robot)?;
        let scene_file = format!("scene_{name}.xml");
        scene.export(&options.out.join(&scene_file))?;
        let hold = hold_start(&scene, options.hold_seconds)?;
        let start_pictures = match render_start(&scene, name, options) {
            Ok(pictures) => pictures,
            Err(e) => {
                bar.println(format!("warning: pictures skipped: {e}"));
                pictures_skipped = Some(e.to_string());
                Vec::new()
            }
        };
        let grasp_dir = pictures_skipped.is_none().then_some(options.out.as_path());
        // The grasp run clears the label's files of an earlier run, so the start pictures
        // are saved after it.
        let grasp = run_grasp(&scene, &grasp_options, grasp_dir)?;
        let mut pictures = Vec::new();
        for (file, image) in start_pictures {
            image.save_png(&options.out.join(&file))?;
            pictures.push(file);
        }
        objects.push(ObjectDemo {
            object: name.to_string(),
            scene_file,
            hold,
            grasp,
            pictures,
        });
        bar.inc(1);
    }
    let place_dir = options.out.join("place");
    let mut placements = Vec::new();
    for name in ["ball", "cube"] {
        bar.set_message(format!("{name} into the container"));
        let scene = Scene::of_robot(&ObjectSpec::builtin(name)?, &robot)?;
        let dir = pictures_skipped.is_none().then_some(place_dir.as_path());
        placements.push(run_place(&scene, &PlaceOptions::default(), dir)?);
        bar.inc(1);
    }
    bar.set_message("IK figures");
    let ball = Scene::of_robot(&ObjectSpec::builtin("ball")?, &robot)?;
    let pictures_dir = pictures_skipped.is_none().then_some(options.out.as_path());
    let ik_figures = run_ik_figures(&ball, pictures_dir)?;
    bar.inc(1);
    bar.set_message("starting-height table");
    let height_table = run_sweep(&ball, &DEMO_HEIGHTS, &grasp_options)?;
    sweep_plot(&height_table, &options.out.join("sweep.png"))?;
    bar.inc(1);
    bar.set_message("randomised trials");
    let trials = ["ball", "cube"]
        .iter()
        .map(|n| {
            run_trials_with(
                n,
                &ObjectSpec::builtin(n)?,
                &robot,
                DEMO_TRIALS,
                0,
                &TrialTask::Grasp(grasp_options.clone()),
                None,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    bar.inc(1);
    bar.finish_and_clear();
    let summary = DemoSummary {
        machine: machine(),
        hand: robot.hand.name().to_string(),
        arm: robot.arm.name().to_string(),
        objects,
        ik_figures,
        height_table,
        trials,
        placements,
        pictures_skipped,
        seconds: started.elapsed().as_secs_f64(),
    };
    write_outputs(&summary, &options.out)?;
    Ok(summary)
}

/// Front and side pictures of the start state, with the file names to save them under.
fn render_start(
    scene: &Scene,
    name: &str,
    options: &DemoOptions,
) -> Result<Vec<(String, Image)>, ExperimentError> {
    let mut renderer = Renderer::new(scene, options.width, options.height)?;
    let mut data = scene.start_data();
    let mut pictures = Vec::new();
    for camera in ["front", "side"] {
        let image = renderer.render(&mut data, camera)?;
        pictures.push((format!("{name}_{camera}.png"), image));
    }
    Ok(pictures)
}

fn write_outputs(summary: &DemoSummary, out: &Path) -> Result<(), ExperimentError> {
    let json = serde_json::to_string_pretty(summary).map_err(|e| ExperimentError::Io {
        path: "demo.json".into(),
        source: e.into(),
    })?;
    crate::files::write_atomic(&out.join("demo.json"), |w| w.write_all(json.as_bytes()))?;
    report(summary).write(&out.join("report.md"))
}

fn report(summary: &DemoSummary) -> Report {
    let mut r = Report::new("dexgrasp demo");
    r.paragraph(&format!(
        "Machine: {}. Wall-clock time: {:.1} s.",
        summary.machine, summary.seconds
    ));
    r.section("Holding the start posture");
    r.paragraph(&format!(
        "The hand `{}` on the arm `{}` at its start posture, position servos holding it; \
         the object rests on the table. Drift is the palm site's distance from where it \
         started.",
        summary.hand, summary.arm
    ));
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
    grasp_section(&mut r, &summary.objects, &summary.height_table);
    place_section(&mut r, &summary.placements);
    r.section("Randomised trials");
    r.paragraph(&format!(
        "{DEMO_TRIALS} trials per object, seed 0: position ±2 cm, yaw, mass 0.05–0.5 kg, friction \
         0.5–1.5 (`dexgrasp bench grasp` runs more)."
    ));
    r.paragraph(&trials_markdown(&summary.trials));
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

fn grasp_section(r: &mut Report, objects: &[ObjectDemo], heights: &[SweepRow]) {
    r.section("Grasp synthesis and validation in physics");
    r.paragraph(
        "Pre-grasp by the arm's IK, the palm 0.09 m from the object centre (6 cm back toward \
         the wrist; from above also 4 cm across, away from the thumb, and tried turned to pinch \
         the object across its narrowest width) from the side and from above, farther in 1 cm \
         steps up to 0.14 m; the first grasp that closes wins, so the palm nearest the centre, \
         the side on a tie. At each, the hand's objective: exact fingertip distances \
         (mj_geomDistance), then Q+ and Q− of the fingertip contacts (μ = 0.5), closure when \
         Q− ≤ −1e-3. Validation in MuJoCo at DexGraspBench's 4 ms time step: close, squeeze \
         0.1 rad, lift 0.20 m in 1.5 s along an IK-planned path, hold 2 s; then \
         our disturbance test after DexGraspBench's (gravity off, a push of m·10 m/s² along \
         ±x, ±y, ±z, 2 s each); every stage ends early once the object has \
         settled and its verdict cannot change.",
    );
    let rows: Vec<Vec<String>> = objects
        .iter()
        .map(|o| {
            let g = &o.grasp;
            let v = g.validation.as_ref();
            vec![
                o.object.clone(),
                if g.success { "yes".into() } else { "no".into() },
                g.q_plus.map_or("-".into(), |q| format!("{q:.1e}")),
                g.q_minus.map_or("N/A".into(), |q| format!("{q:.2e}")),
                g.epsilon.map_or("-".into(), |e| format!("{e:.2e}")),
                g.disturbance_passed
                    .map_or("-".into(), |d| format!("{d}/6")),
                g.disturbance_passed_strict
                    .map_or("-".into(), |d| format!("{d}/6")),
                v.map_or("-".into(), |v| format!("{:.1}", v.penetration * 1e3)),
                format!("{:.0}", g.synthesis_ms),
                format!("{:.0}", g.total_ms),
            ]
        })
        .collect();
    r.table(
        &[
            "object",
            "lifted and held",
            "Q+",
            "Q−",
            "ε",
            "disturbance (5 cm)",
            "disturbance (2 cm)",
            "penetration [mm]",
            "synthesis ms",
            "total ms",
        ],
        &rows,
    );
    for o in objects {
        let pics: Vec<(&str, &str)> = o
            .grasp
            .files
            .iter()
            .filter(|f| f.ends_with(".png") || f.ends_with(".gif"))
            .map(|f| (o.object.as_str(), f.as_str()))
            .collect();
        r.pictures(&pics);
    }
    r.section("Starting height (the seed's Table I, ball)");
    r.paragraph(
        "In the course report this project grew from, synthesis at exactly the starting \
         height succeeded at 0.13–0.16 m and failed at 0.12 and 0.18 m (its Table I). Here, \
         per starting height, ours (palm distances searched from \
         that height down to 0.09 m, the nearest that closes wins) beside the seed's method \
         (synthesis at exactly that height, no search), both validated in physics; lift is \
         how far the object rose. ○ ours, △ fixed height in the plot.",
    );
    r.paragraph(&sweep_markdown(heights));
    r.pictures(&[("height table", "sweep.png")]);
}

fn place_section(r: &mut Report, placements: &[PlaceRun]) {
    r.section("Pick and place into the container");
    r.paragraph(
        "Grasp, lift and hold as above, then carry over the container along an IK-planned \
         palm path that clears its walls, open the hand, and wait until the object rests.",
    );
    let rows: Vec<Vec<String>> = placements
        .iter()
        .map(|p| {
            vec![
                p.object.clone(),
                if p.lift_success {
                    "yes".into()
                } else {
                    "no".into()
                },
                if p.inside_container {
                    "yes".into()
                } else {
                    "no".into()
                },
                p.object_final_position.map_or("-".into(), |q| {
                    format!("({:.3}, {:.3}, {:.3})", q[0], q[1], q[2])
                }),
                format!("{:.0}", p.total_ms),
            ]
        })
        .collect();
    r.table(
        &[
            "object",
            "lifted",
            "inside the container",
            "final position [m]",
            "ms",
        ],
        &rows,
    );
    for p in placements {
        let pics: Vec<String> = p
            .files
            .iter()
            .filter(|f| f.ends_with(".png") || f.ends_with(".gif"))
            .map(|f| format!("place/{f}"))
            .collect();
        let pics: Vec<(&str, &str)> = pics
            .iter()
            .map(|f| (p.object.as_str(), f.as_str()))
            .collect();
        r.pictures(&pics);
    }
}

fn ik_section(r: &mut Report, figures: &[IkFigure]) {
    r.section("Inverse kinematics: the seed's experiments");
    let ik = crate::ik::IkSettings::default();
    r.paragraph(&format!(
        "Levenberg–Marquardt over the stacked site errors, tolerance 1e-5 m and 1e-5 rad \
         per site, the solver's defaults: up to {} seeded restarts within {} iterations. \
         Green spheres mark the targets.",
        ik.max_restarts, ik.max_iterations
    ));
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
