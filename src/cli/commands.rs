//! The subcommands: resolve arguments, call the library, print.

use anyhow::{Context, bail};
use serde_json::json;

use dexgrasp::dataset::{
    DatasetSpec, Manifest, Shard, bench_dataset, grasp_grid, merge, read_object_list, read_parquet,
    run_shard_with, schema, success_plot,
};
use dexgrasp::experiments::{DemoOptions, IkBenchOptions, IkBenchReport, run_demo, run_ik_bench};
use dexgrasp::experiments::{
    GraspOptions, resting, run_grasp, run_sweep, run_trials_with, sweep_markdown, sweep_plot,
    trials_markdown,
};
use dexgrasp::experiments::{PlaceOptions, PlaceRun, TrialTask, progress_bar, run_place};
use dexgrasp::files::{MAX_JSON_BYTES, read_text_capped, write_atomic};
use dexgrasp::ik::{IkResult, IkSettings, IkSolver, JointSelection, TargetSet};
use dexgrasp::record::{GraspRecord, Verdict, export_dexgraspbench, replay};
use dexgrasp::scene::{Arm, Hand, JointValues, Marker, ObjectSpec, Renderer, Robot, Scene};
use dexgrasp::validate::ValidationSettings;

use super::args::{
    BenchCommand, Command, DatasetCommand, ExportCommand, HandCommand, Protocol, RobotArgs,
    RunArgs, SceneArgs, SynthesisArgs,
};
use dexgrasp::synthesis::{Approach, SynthesisSettings};

pub fn dispatch(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Scene {
            scene,
            export,
            json,
        } => scene_cmd(&scene, export.as_deref(), json),
        Command::Render {
            scene,
            camera,
            out,
            qpos,
            width,
            height,
        } => render_cmd(&scene, &camera, &out, qpos.as_deref(), (width, height)),
        Command::Ik {
            scene,
            targets,
            joints,
            max_iterations,
            restarts,
            budget_ms,
            seed,
            json,
            render,
            camera,
        } => {
            if let Some(b) = budget_ms.filter(|b| !(b.is_finite() && *b > 0.0)) {
                bail!("--budget-ms must be finite and positive, got {b}");
            }
            let settings = IkSettings {
                max_iterations,
                max_restarts: restarts,
                time_budget: budget_ms.map(|b| std::time::Duration::from_secs_f64(b / 1e3)),
                seed,
                ..IkSettings::default()
            };
            settings.validate().map_err(flag_names)?;
            let selection: JointSelection = joints.parse().map_err(anyhow::Error::msg)?;
            ik_cmd(
                &scene,
                &targets,
                selection,
                settings,
                json,
                render.as_deref(),
                &camera,
            )
        }
        Command::Quality { contacts, json } => quality_cmd(&contacts, json),
        Command::Grasp {
            scene,
            synthesis,
            run,
        } => grasp_cmd(&scene, &synthesis, &run),
        Command::Place {
            scene,
            synthesis,
            out,
            json,
        } => place_cmd(&scene, &synthesis, out.as_deref(), json),
        Command::Sweep {
            scene,
            heights,
            palm_offset,
            run,
        } => sweep_cmd(&scene, &heights, palm_offset, &run),
        Command::Bench { what } => match what {
            BenchCommand::Dataset {
                object,
                grasps,
                seed,
                out,
                robot,
                json,
            } => {
                let spec = dataset_spec(&object, grasps, seed, &robot_of(&robot)?)?;
                bench_dataset_cmd(spec, out.as_deref(), json)
            }
            BenchCommand::Ik {
                n,
                seed,
                budget_ms,
                restarts,
                max_iterations,
                json,
            } => {
                let base = IkSettings::default();
                let defaults = IkSettings {
                    max_restarts: restarts.unwrap_or(base.max_restarts),
                    max_iterations: max_iterations.unwrap_or(base.max_iterations),
                    ..base
                };
                bench_ik_cmd(n, seed, budget_ms, defaults, json)
            }
            BenchCommand::Grasp {
                object,
                objects,
                trials,
                place,
                approach,
                seed,
                records,
                protocol,
                robot,
                json,
            } => {
                let robot = robot_of(&robot)?;
                let synthesis = SynthesisSettings {
                    approaches: approaches(&approach)?,
                    ..SynthesisSettings::default()
                };
                let task = if place {
                    TrialTask::Place(PlaceOptions {
                        synthesis,
                        ..PlaceOptions::default()
                    })
                } else {
                    TrialTask::Grasp(GraspOptions {
                        synthesis,
                        validation: protocol.ours().then(ValidationSettings::default),
                        dexgraspbench: protocol.dexgraspbench(),
                    })
                };
                let objects = objects.as_deref();
                let records = records.as_deref();
                bench_grasp_cmd(
                    (&object, objects),
                    &robot,
                    trials,
                    &task,
                    seed,
                    records,
                    json,
                )
            }
        },
        Command::Replay {
            record,
            protocol,
            json,
        } => replay_cmd(&record, protocol, json),
        Command::Export {
            what: ExportCommand::Dexgraspbench { records, out, json },
        } => export_dexgraspbench_cmd(&records, &out, json),
        Command::Hand {
            what: HandCommand::Describe { model, out },
        } => hand_describe_cmd(&model, out.as_deref()),
        Command::Dataset { what } => match what {
            DatasetCommand::Run {
                object,
                objects,
                grasps,
                seed,
                out,
                shard,
                records,
                chunk,
                robot,
                json,
            } => {
                let specs = match objects {
                    Some(path) => read_object_list(&path)?,
                    None => object,
                };
                let spec = dataset_spec(&specs, grasps, seed, &robot_of(&robot)?)?;
                dataset_run_cmd(spec, (&out, shard.parse()?, chunk), records, json)
            }
            DatasetCommand::Merge { dir, plots, json } => dataset_merge_cmd(&dir, plots, json),
        },
        Command::Demo { out, robot } => demo_cmd(out, robot_of(&robot)?),
    }
}

/// The object the arguments describe.
fn object_spec(args: &SceneArgs) -> anyhow::Result<ObjectSpec> {
    let mut spec = ObjectSpec::parse(&args.object)?;
    if let Some(m) = args.mass {
        spec = spec.with_mass(m)?;
    }
    if let Some(mu) = args.friction {
        spec = spec.with_friction(mu)?;
    }
    if let Some(p) = &args.pose {
        let (position, quaternion) = match p.len() {
            3 => ([p[0], p[1], p[2]], None),
            7 => ([p[0], p[1], p[2]], Some([p[3], p[4], p[5], p[6]])),
            n => bail!("--pose takes 3 numbers (x,y,z) or 7 (x,y,z,qw,qx,qy,qz), got {n}"),
        };
        spec = spec.with_pose(position, quaternion)?;
    }
    Ok(spec)
}

/// Drafts a hand description: prints it, or writes it to `out` and prints the guesses.
fn hand_describe_cmd(model: &std::path::Path, out: Option<&std::path::Path>) -> anyhow::Result<()> {
    // The description names the model relative to its own folder.
    let folder = match out.and_then(|p| p.parent()) {
        Some(f) if !f.as_os_str().is_empty() => f,
        _ => std::path::Path::new("."),
    };
    if let Some(parent) = out.and_then(|p| p.parent()) {
        dexgrasp::files::create_folder(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    let named = dexgrasp::files::relative_path(model, folder);
    let draft = dexgrasp::scene::describe_hand(model, &named.display().to_string())?;
    match out {
        None => print!("{}", draft.text),
        Some(path) => {
            dexgrasp::files::write_atomic(path, |w| w.write_all(draft.text.as_bytes()))?;
            for guess in &draft.guesses {
                println!("guess: {guess}");
            }
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// The hand of `--hand NAME|FILE.toml` ([`Hand::named`]), else our Allegro.
fn hand_of(hand: Option<&std::path::Path>) -> anyhow::Result<Hand> {
    Ok(match hand {
        Some(name_or_path) => Hand::named(name_or_path)?,
        None => Hand::allegro()?,
    })
}

/// The robot of `--hand` (else our Allegro) and `--arm` (a name or a
/// description file, [`Arm`]'s `from_str`).
fn robot_of(args: &RobotArgs) -> anyhow::Result<Robot> {
    Ok(Robot {
        hand: hand_of(args.hand.as_deref())?,
        arm: args.arm.parse::<Arm>().map_err(anyhow::Error::msg)?,
    })
}

/// The scene the arguments describe, with the robot of `--hand` and `--arm`
/// (`--arm` does not apply to a `--model` scene, which has its own).
fn scene(args: &SceneArgs) -> anyhow::Result<Scene> {
    let robot = robot_of(&args.robot)?;
    Ok(match &args.model {
        Some(_) if robot.arm != Arm::Sawyer => {
            bail!("--arm applies to our composed scene, not to a --model scene (it has its own)")
        }
        Some(path) => Scene::load_with(path, &robot.hand)?,
        None => Scene::of_robot(&object_spec(args)?, &robot)?,
    })
}

fn scene_cmd(
    args: &SceneArgs,
    export: Option<&std::path::Path>,
    as_json: bool,
) -> anyhow::Result<()> {
    let scene = scene(args)?;
    if let Some(path) = export {
        scene.export(path)?;
    }
    let m = scene.model().ffi();
    let h = scene.handles();
    let data = scene.start_data();
    let object = h.object.as_ref().map(|o| data.xpos()[o.body.0]);
    let summary = json!({
        "object": scene.object().map(|o| o.label.clone()),
        "nq": m.nq, "nv": m.nv, "nu": m.nu, "nbody": m.nbody, "ngeom": m.ngeom,
        "arm_joints": h.arm_joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
        "hand_joints": h.hand_joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
        "palm": data.site_xpos()[h.palm.0],
        "hand": scene.hand().name(),
        "arm": scene.arm().map(|a| a.name()),
        "digits": scene.hand().description().digits.iter().map(|d| &d.name).collect::<Vec<_>>(),
        "object_position": object,
        "object_parts": scene.object().map(|o| o.parts.len()),
        "decomposition": scene.object().and_then(|o| o.decomposition.clone()),
        "container": h.container.is_some(),
        "cameras": scene.camera_names(),
        "exported": export.map(|p| p.display().to_string()),
    });
    if as_json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "scene: {} joints in the arm, {} in the hand; nq {}, nu {}, {} bodies, {} geoms",
            h.arm_joints.len(),
            h.hand_joints.len(),
            m.nq,
            m.nu,
            m.nbody,
            m.ngeom
        );
        let p = data.site_xpos()[h.palm.0];
        println!("palm site at ({:.3}, {:.3}, {:.3}) m", p[0], p[1], p[2]);
        if let Some(o) = object {
            println!("object at ({:.3}, {:.3}, {:.3}) m", o[0], o[1], o[2]);
        }
        if let Some(d) = scene.object().and_then(|o| o.decomposition.as_ref()) {
            println!(
                "object decomposed into {} convex parts ({:.2} s{}; volume ÷ hull volume {})",
                d.parts,
                d.seconds,
                if d.cached { ", cached" } else { "" },
                d.convexity.map_or("unknown".into(), |c| format!("{c:.2}"))
            );
        }
        println!("cameras: {}", scene.camera_names().join(", "));
        if let Some(path) = export {
            println!("exported {}", path.display());
        }
    }
    Ok(())
}

fn render_cmd(
    args: &SceneArgs,
    camera: &str,
    out: &std::path::Path,
    qpos: Option<&std::path::Path>,
    (width, height): (u32, u32),
) -> anyhow::Result<()> {
    let scene = scene(args)?;
    let mut data = scene.start_data();
    if let Some(path) = qpos {
        let q = JointValues::read(path)?.apply(&scene, &scene.start().qpos)?;
        scene.reset(&mut data, &q);
    }
    let mut renderer = Renderer::new(&scene, width, height)?;
    renderer
        .render(&mut data, camera)?
        .save_png(out)
        .with_context(|| format!("writing {}", out.display()))?;
    println!(
        "wrote {} ({width}×{height}, camera {camera})",
        out.display()
    );
    Ok(())
}

fn demo_cmd(out: std::path::PathBuf, robot: Robot) -> anyhow::Result<()> {
    let options = DemoOptions {
        out,
        robot: Some(robot),
        ..DemoOptions::default()
    };
    let summary = run_demo(&options)?;
    for o in &summary.objects {
        println!(
            "{:>5}: held {:.1} s, max palm drift {:.3} mm, object moved {:.3} mm",
            o.object,
            o.hold.seconds,
            o.hold.palm_drift_max * 1000.0,
            o.hold.object_displacement * 1000.0
        );
    }
    println!(
        "wrote {} ({:.1} s)",
        options.out.join("report.md").display(),
        summary.seconds
    );
    Ok(())
}

fn ik_cmd(
    args: &SceneArgs,
    targets: &std::path::Path,
    selection: JointSelection,
    settings: IkSettings,
    as_json: bool,
    render: Option<&std::path::Path>,
    camera: &str,
) -> anyhow::Result<()> {
    let scene = scene(args)?;
    let text = read_text_capped(targets, MAX_JSON_BYTES, "JSON file")?;
    let (sets, is_list) = TargetSet::parse_file(&text, &scene)
        .map_err(|e| anyhow::anyhow!("{}: {e}", targets.display()))?;
    let mut solver = IkSolver::new(&scene, settings)?;
    let results = sets
        .iter()
        .map(|set| solver.solve(&set.targets, selection, &set.initial))
        .collect::<Result<Vec<IkResult>, _>>()?;
    if let Some(path) = render {
        let mut data = scene.start_data();
        scene.reset(&mut data, &results[0].qpos);
        let markers: Vec<Marker> = sets[0]
            .targets
            .iter()
            .map(|t| Marker {
                position: t.position.into(),
                radius: 0.008,
                rgba: [0.1, 0.9, 0.2, 0.6],
            })
            .collect();
        Renderer::new(&scene, 640, 480)?
            .render_with_markers(&mut data, camera, &markers)?
            .save_png(path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if as_json {
        let text = if is_list {
            serde_json::to_string_pretty(&results)?
        } else {
            serde_json::to_string_pretty(&results[0])?
        };
        println!("{text}");
    } else {
        for (i, r) in results.iter().enumerate() {
            if is_list {
                println!("target set {i}");
            }
            print_ik(r);
        }
    }
    Ok(())
}

fn print_ik(r: &IkResult) {
    println!(
        "{} after {} iterations, {} restarts, {:.3} ms (stop: {:?})",
        if r.converged {
            "converged"
        } else {
            "NOT converged"
        },
        r.iterations,
        r.restarts,
        r.solve_ms,
        r.stop
    );
    println!(
        "{:<8} {:>18} {:>24}",
        "site", "position error [m]", "orientation error [rad]"
    );
    for s in &r.sites {
        let o = s
            .orientation_error
            .map_or("-".to_string(), |e| format!("{e:.3e}"));
        println!("{:<8} {:>18.3e} {:>24}", s.site, s.position_error, o);
    }
    let joints: Vec<String> = r
        .joints
        .iter()
        .map(|(n, v)| format!("{n}={v:.4}"))
        .collect();
    println!("joints: {}", joints.join(" "));
}

/// Most samples per problem of `bench ik`.
const MAX_BENCH_N: usize = 100_000;
/// Largest budget per solve of `bench ik` \[ms\].
const MAX_BUDGET_MS: f64 = 1_000.0;
/// Most trials per object of `bench grasp`.
const MAX_TRIALS: usize = 10_000;
/// Most object specs in a `bench grasp --objects` file.
const MAX_OBJECTS: usize = 100;
/// Most heights of one `sweep`.
const MAX_SWEEP_HEIGHTS: usize = 64;

fn bench_ik_cmd(
    n: usize,
    seed: u64,
    budget_ms: f64,
    defaults: IkSettings,
    as_json: bool,
) -> anyhow::Result<()> {
    if !(1..=MAX_BENCH_N).contains(&n) {
        bail!("--n = {n} is outside [1, {MAX_BENCH_N}]");
    }
    if !(budget_ms.is_finite() && budget_ms > 0.0 && budget_ms <= MAX_BUDGET_MS) {
        bail!("--budget-ms = {budget_ms} is outside (0, {MAX_BUDGET_MS}] ms");
    }
    let options = IkBenchOptions {
        n,
        seed,
        budget: std::time::Duration::from_secs_f64(budget_ms / 1e3),
        defaults,
    };
    let report = run_ik_bench(&options)?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", ik_bench_table(&report));
    }
    Ok(())
}

fn ik_bench_table(r: &IkBenchReport) -> String {
    let mut out = format!(
        "IK benchmark: {} samples per problem, seed {}, one thread; {}\n\
         TRAC-IK's protocol (mid_range and random starts): {:.1} ms budget, restarts until it ends; \
         start_posture: the solver's defaults ({} restarts, {} iterations{})\n",
        r.n,
        r.seed,
        r.machine,
        r.budget_ms,
        r.start_posture_restarts,
        r.start_posture_max_iterations,
        r.start_posture_budget_ms
            .map_or(String::new(), |b| format!(", {b:.1} ms"))
    );
    out += "| problem | start | success | mean ms | median ms | p95 ms | p99 ms | iterations (mean / median / p95 / max) | restarts | verified | in limits |\n";
    out += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for p in r
        .problems
        .iter()
        .chain(&r.random_start_problems)
        .chain(&r.start_posture_problems)
    {
        out += &format!(
            "| {} | {} | {:.1} % | {:.3} | {:.3} | {:.3} | {:.3} | {:.1} / {:.0} / {:.0} / {} | {:.2} | {} | {} |\n",
            p.name,
            p.start,
            100.0 * p.success_rate,
            p.mean_ms,
            p.median_ms,
            p.p95_ms,
            p.p99_ms,
            p.mean_iterations,
            p.median_iterations,
            p.p95_iterations,
            p.max_iterations,
            p.mean_restarts,
            if p.verification_failures == 0 {
                "all"
            } else {
                "NO"
            },
            if p.limit_violations == 0 { "all" } else { "NO" },
        );
    }
    out
}

/// The synthesis settings of the flags, checked (so a bad flag fails before the scene is built).
fn synthesis_settings(args: &SynthesisArgs) -> anyhow::Result<SynthesisSettings> {
    let settings = SynthesisSettings {
        height: args.height,
        palm_offset: args.palm_offset,
        palm_shift: args.palm_shift,
        approaches: approaches(&args.approach)?,
        distance_search: !args.fixed_height,
        ..SynthesisSettings::default()
    };
    settings.validate().map_err(flag_names)?;
    Ok(settings)
}

/// A settings error with the setting named as its flag (`height` → `--height`).
fn flag_names(e: impl std::fmt::Display) -> anyhow::Error {
    let mut text = e.to_string();
    for name in [
        "height",
        "palm_offset",
        "palm_shift",
        "max_iterations",
        "restarts",
    ] {
        let flag = format!("--{}", name.replace('_', "-"));
        text = text.replace(&format!(": {name} ="), &format!(": {flag} ="));
    }
    anyhow::anyhow!(text)
}

/// The approaches `--approach` names: `auto` the default order, else the one given.
fn approaches(arg: &str) -> anyhow::Result<Vec<Approach>> {
    if arg == "auto" {
        return Ok(SynthesisSettings::default().approaches);
    }
    let approach = arg
        .parse()
        .map_err(|e| anyhow::anyhow!("--approach: {e}, or auto"))?;
    Ok(vec![approach])
}

fn grasp_cmd(
    args: &SceneArgs,
    synthesis: &SynthesisArgs,
    run_args: &RunArgs,
) -> anyhow::Result<()> {
    let (validate, out, as_json) = (
        !run_args.no_validate,
        run_args.out.as_deref(),
        run_args.json,
    );
    let settings = synthesis_settings(synthesis)?;
    let scene = resting(scene(args)?)?;
    let options = GraspOptions {
        synthesis: settings,
        validation: validate.then(ValidationSettings::default),
        dexgraspbench: false,
    };
    let run = run_grasp(&scene, &options, out)?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&run)?);
        return Ok(());
    }
    let s = &run.synthesis;
    println!(
        "{}: {} (synthesis {:.1} ms, {} iterations, palm height {:.2} m; total {:.0} ms)",
        run.object,
        if run.success { "SUCCESS" } else { "FAILED" },
        s.synthesis_ms,
        s.iterations,
        s.grasp_height,
        run.total_ms
    );
    if let Some(why) = &s.reason {
        println!("synthesis: {why}");
    }
    if let Some(q) = &s.quality {
        println!(
            "Q+ = {:.3e}, Q- = {}, epsilon = {:.3e}, rank {} (mu {}, torque scale {})",
            q.q_plus,
            q.q_minus.map_or("N/A".to_string(), |v| format!("{v:.3e}")),
            q.epsilon,
            q.rank,
            q.mu,
            q.torque_scale
        );
    }
    for f in &s.fingers {
        println!("{:>7}: distance {:+.4} m", f.site, f.distance);
    }
    if let Some(h) = &s.hold {
        let verdict = if h.holds {
            "the servos can hold it"
        } else {
            "the servos cannot hold it"
        };
        println!("hold: {verdict}: {}", h.describe());
    }
    if let Some(v) = &run.validation {
        println!(
            "physics: {}; penetration {:.1} mm, {} hand-object contacts",
            if v.success {
                "lifted and held"
            } else {
                "did not hold"
            },
            v.penetration * 1e3,
            v.contacts
        );
        if let Some(f) = &v.failure {
            println!("failure: {f}");
        }
        if let Some(l) = &v.lift {
            println!(
                "lift: object rose {:.3} m, slipped {:.1} mm / {:.1} deg during the hold",
                l.object_rise,
                l.hold_slip * 1e3,
                l.hold_angle_deg
            );
        }
        if let Some(d) = &v.disturbance {
            println!(
                "disturbance: {}/6 (5 cm rule), {}/6 (2 cm rule)",
                d.passed, d.passed_strict
            );
        }
    }
    for f in &run.files {
        println!(
            "wrote {}",
            out.map_or_else(|| f.clone(), |d| d.join(f).display().to_string())
        );
    }
    Ok(())
}

fn place_cmd(
    args: &SceneArgs,
    synthesis: &SynthesisArgs,
    out: Option<&std::path::Path>,
    as_json: bool,
) -> anyhow::Result<()> {
    let settings = synthesis_settings(synthesis)?;
    let scene = resting(scene(args)?)?;
    let options = PlaceOptions {
        synthesis: settings,
        ..PlaceOptions::default()
    };
    let run = run_place(&scene, &options, out)?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&run)?);
    } else {
        print_place(&run)?;
        for f in &run.files {
            println!(
                "wrote {}",
                out.map_or_else(|| f.clone(), |d| d.join(f).display().to_string())
            );
        }
    }
    Ok(())
}

fn print_place(run: &PlaceRun) -> anyhow::Result<()> {
    let s = &run.synthesis;
    println!(
        "{}: {} (synthesis {:.1} ms, {} iterations; total {:.0} ms)",
        run.object,
        if run.success { "PLACED" } else { "FAILED" },
        s.synthesis_ms,
        s.iterations,
        run.total_ms
    );
    if let Some(why) = &s.reason {
        println!("synthesis: {why}");
    }
    let Some(p) = &run.place else {
        return Ok(());
    };
    println!(
        "lift: {}; inside the container: {}; at rest: {}",
        if p.lift_success { "held" } else { "failed" },
        if p.inside_container { "yes" } else { "no" },
        if p.at_rest { "yes" } else { "no" },
    );
    if let Some(c) = &p.carry {
        println!(
            "carry: {} legs, {} IK waypoints (max error {:.1e} m), {:.2} s, {} steps touching the container, slip {:.1} mm",
            c.corners.len().saturating_sub(1),
            c.waypoints,
            c.ik_max_error,
            c.duration,
            c.container_contacts,
            c.slip * 1e3
        );
    }
    let [x, y, z] = p.object_final_position;
    println!(
        "object at ({x:.3}, {y:.3}, {z:.3}) m, moving at {:.1} mm/s, {:.2} s after the retreat",
        p.object_final_speed * 1e3,
        p.fall_seconds
    );
    if let Some(f) = &p.failure {
        println!("failure: {f}");
    }
    Ok(())
}

fn quality_cmd(path: &std::path::Path, as_json: bool) -> anyhow::Result<()> {
    let text = read_text_capped(path, MAX_JSON_BYTES, "JSON file")?;
    let input = dexgrasp::quality::GraspInput::from_json(&text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let report = dexgrasp::quality::evaluate(&input)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("Q+      = {:.6e}", report.q_plus);
    match (report.q_minus, &report.q_minus_reason) {
        (Some(v), _) => println!("Q-      = {v:.6e}"),
        (None, Some(why)) => println!("Q-      = N/A ({why})"),
        (None, None) => println!("Q-      = N/A"),
    }
    println!(
        "epsilon = {:.6e}{}",
        report.epsilon,
        report
            .epsilon_reason
            .as_ref()
            .map_or(String::new(), |r| format!(" ({r})"))
    );
    println!("rank    = {}", report.rank);
    println!(
        "force closure: {}",
        if report.force_closure { "yes" } else { "no" }
    );
    Ok(())
}

fn sweep_cmd(
    args: &SceneArgs,
    heights: &[f64],
    palm_offset: f64,
    run_args: &RunArgs,
) -> anyhow::Result<()> {
    let (validate, out, as_json) = (
        !run_args.no_validate,
        run_args.out.as_deref(),
        run_args.json,
    );
    if heights.is_empty() {
        bail!("--heights needs at least one height");
    }
    if heights.len() > MAX_SWEEP_HEIGHTS {
        bail!(
            "--heights lists {} heights; at most {MAX_SWEEP_HEIGHTS} are allowed",
            heights.len()
        );
    }
    let max = dexgrasp::synthesis::MAX_HEIGHT;
    if let Some(h) = heights
        .iter()
        .find(|h| !(h.is_finite() && **h > 0.0 && **h <= max))
    {
        bail!("--heights: {h} is outside (0, {max}] m");
    }
    let scene = resting(scene(args)?)?;
    let options = GraspOptions {
        synthesis: SynthesisSettings {
            palm_offset,
            ..SynthesisSettings::default()
        },
        validation: validate.then(ValidationSettings::default),
        dexgraspbench: false,
    };
    let rows = run_sweep(&scene, heights, &options)?;
    let table = sweep_markdown(&rows);
    if let Some(dir) = out {
        dexgrasp::files::create_folder(dir)
            .with_context(|| format!("creating {}", dir.display()))?;
        let json = serde_json::to_string_pretty(&rows)?;
        write_atomic(&dir.join("sweep.md"), |w| w.write_all(table.as_bytes()))?;
        write_atomic(&dir.join("sweep.json"), |w| w.write_all(json.as_bytes()))?;
        sweep_plot(&rows, &dir.join("sweep.png"))?;
    }
    if as_json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{table}");
    }
    Ok(())
}

fn bench_grasp_cmd(
    (object, objects): (&str, Option<&std::path::Path>),
    robot: &Robot,
    trials: usize,
    task: &TrialTask,
    seed: u64,
    records: Option<&std::path::Path>,
    as_json: bool,
) -> anyhow::Result<()> {
    if !(1..=MAX_TRIALS).contains(&trials) {
        bail!("--trials = {trials} is outside [1, {MAX_TRIALS}]");
    }
    let specs: Vec<String> = match objects {
        Some(path) => read_object_list(path)?,
        None => vec![object.to_string()],
    };
    if specs.len() > MAX_OBJECTS {
        bail!(
            "the objects file names {} objects; `bench grasp` takes at most {MAX_OBJECTS}",
            specs.len()
        );
    }
    let parsed = specs
        .iter()
        .map(|s| ObjectSpec::parse(s).map(|o| (s.clone(), o)))
        .collect::<Result<Vec<_>, _>>()?;
    let reports = parsed
        .iter()
        .map(|(name, spec)| run_trials_with(name, spec, robot, trials, seed, task, records))
        .collect::<Result<Vec<_>, _>>()?;
    if as_json {
        let text = if reports.len() == 1 {
            serde_json::to_string_pretty(&reports[0])?
        } else {
            serde_json::to_string_pretty(&reports)?
        };
        println!("{text}");
    } else {
        println!(
            "{} trials per object, seed {seed}; {}",
            trials, reports[0].machine
        );
        print!("{}", trials_markdown(&reports));
    }
    Ok(())
}

/// `dexgrasp export dexgraspbench`: the records as DexGraspBench's input.
fn export_dexgraspbench_cmd(
    records: &[std::path::PathBuf],
    out: &std::path::Path,
    as_json: bool,
) -> anyhow::Result<()> {
    let manifest = export_dexgraspbench(records, out)?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&manifest)?);
        return Ok(());
    }
    for g in &manifest.grasps {
        println!(
            "{}: {} (object {}, recorded {})",
            g.name,
            out.join(&g.file).display(),
            g.object,
            match g.success {
                Some(true) => "success",
                Some(false) => "failure",
                None => "not validated",
            }
        );
    }
    println!(
        "{} grasps, {} objects; hand {} (root body `{}`, {} joints), config {}, manifest {}",
        manifest.grasps.len(),
        manifest.objects.len(),
        out.join(&manifest.hand.model).display(),
        manifest.hand.root_body,
        manifest.hand.joints.len(),
        out.join(&manifest.hand.config).display(),
        out.join("manifest.json").display()
    );
    Ok(())
}

/// `dexgrasp replay`: the record validated again (an error when the verdicts
/// differ), and/or DexGraspBench's disturbance test run on it.
fn replay_cmd(path: &std::path::Path, protocol: Protocol, as_json: bool) -> anyhow::Result<()> {
    let record = GraspRecord::read(path)?;
    let ours = protocol.ours().then(|| replay(&record)).transpose()?;
    let theirs = protocol
        .dexgraspbench()
        .then(|| record.dexgraspbench())
        .transpose()?;
    if as_json {
        let mut value = match &ours {
            Some(replay) => serde_json::to_value(replay)?,
            None => json!({ "label": record.label }),
        };
        if let Some(report) = &theirs {
            value["dexgraspbench"] = serde_json::to_value(report)?;
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
    }
    if let (false, Some(replay)) = (as_json, &ours) {
        let verdict = |v: &Verdict| {
            let pushes = v
                .disturbance_passed
                .map_or(String::new(), |p| format!(", disturbance {p}/6"));
            match &v.failure {
                None => format!("success{pushes}"),
                Some(why) => format!("failed: {why}{pushes}"),
            }
        };
        println!("{}: recorded {}", replay.label, verdict(&replay.original));
        println!("{}: replayed {}", replay.label, verdict(&replay.replayed));
        println!(
            "{}: {}",
            replay.label,
            match (replay.agrees, replay.identical) {
                (true, true) => "same verdict, every number identical",
                (true, false) => "same verdict (some numbers differ)",
                _ => "DIFFERENT verdict",
            }
        );
        if replay.same_scene == Some(false) {
            println!(
                "{}: the rebuilt scene differs from the record's (a model file, the object or dexgrasp changed since it was written)",
                replay.label
            );
        }
    }
    if let (false, Some(report)) = (as_json, &theirs) {
        let verdict = match &report.failure {
            None => format!("passed all {} pushes", report.pushes.len()),
            Some(why) => format!("failed: {why}"),
        };
        println!(
            "{}: DexGraspBench's disturbance test {verdict}",
            record.label
        );
    }
    if ours.is_some_and(|r| !r.agrees) {
        bail!(
            "{}: the replay's verdict differs from the record's",
            path.display()
        );
    }
    Ok(())
}

/// The dataset of `grasps` grasps per object of `specs` (each parsed, its
/// paths made absolute), made by `robot` with `seed`, in one shard.
fn dataset_spec(
    specs: &[String],
    grasps: usize,
    seed: u64,
    robot: &Robot,
) -> anyhow::Result<DatasetSpec> {
    let objects = specs
        .iter()
        .enumerate()
        .map(|(i, s)| {
            ObjectSpec::parse(s)
                .map(|o| o.spec)
                .with_context(|| format!("object {} of the list (`{s}`)", i + 1))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(DatasetSpec::new(objects, grasps, seed).with_robot(robot))
}

/// `dexgrasp dataset run`: one shard of `spec` split into `shard.count`
/// shards of `chunk`-grasp chunks, with a progress bar; the report at the end.
fn dataset_run_cmd(
    spec: DatasetSpec,
    (out, shard, chunk): (&std::path::Path, Shard, usize),
    records: bool,
    as_json: bool,
) -> anyhow::Result<()> {
    let spec = DatasetSpec {
        shards: shard.count,
        chunk,
        ..spec
    };
    let bar = progress_bar(spec.shard_units(shard).count() as u64, "grasps");
    bar.set_message(format!("shard {}/{}", shard.index, shard.count));
    let report = run_shard_with(&spec, out, shard, records, &|done| bar.set_position(done))?;
    bar.finish_and_clear();
    if as_json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "shard {}/{}: {} grasps in {} chunks ({} resumed); ran {} ({} valid) in {:.1} s, {:.2} grasps/s",
            shard.index,
            shard.count,
            report.units,
            report.chunks,
            report.chunks_resumed,
            report.grasps_run,
            report.grasps_valid,
            report.seconds,
            report.grasps_per_second
        );
    }
    Ok(())
}

/// `dexgrasp dataset merge`: the joined dataset and its summary.
fn dataset_merge_cmd(dir: &std::path::Path, plots: bool, as_json: bool) -> anyhow::Result<()> {
    let report = merge(dir)?;
    if plots {
        let manifest = Manifest::read(dir)?;
        success_plot(&report.summary, &dir.join("success.png"))?;
        let rows = read_parquet(&report.path, &schema())?;
        grasp_grid(&manifest.spec, &rows, 4, &dir.join("grasps.png"))?;
    }
    if as_json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("wrote {} ({} rows)", report.path.display(), report.rows);
        print!("{}", report.summary.markdown());
    }
    Ok(())
}

/// `dexgrasp bench dataset`: the rate, the physics limit and their ratio.
fn bench_dataset_cmd(
    spec: DatasetSpec,
    out: Option<&std::path::Path>,
    as_json: bool,
) -> anyhow::Result<()> {
    let temporary =
        std::env::temp_dir().join(format!("dexgrasp-bench-dataset-{}", std::process::id()));
    let dir = out.unwrap_or(&temporary);
    if dir.join("dataset.json").exists() {
        bail!(
            "{}: already holds a dataset; bench dataset needs a fresh folder",
            dir.display()
        );
    }
    let result = bench_dataset(&spec, dir);
    if out.is_none() {
        let _ = std::fs::remove_dir_all(&temporary);
    }
    let b = result?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&b)?);
    } else {
        println!(
            "{} grasps ({} valid) in {:.1} s on {} threads: {:.2} grasps/s ({:.2} valid/s); {:.0} steps a grasp at {:.1} µs a held step: physics limit {:.2} grasps/s; {:.0} % of it; at {:.1} µs a step of the same validations run alone: limit {:.2} grasps/s, {:.0} % of it; at {:.1} µs a step of them run on all threads at once: limit {:.2} grasps/s, {:.0} % of it. A grasp takes {:.1} ms: synthesis {:.1} ms ({:.0} %, {:.0} syntheses/s a core); the dataset's own steps took {:.1} µs each, {:.0} % of the threads' time. {}",
            b.grasps,
            b.valid,
            b.seconds,
            b.threads,
            b.grasps_per_second,
            b.valid_per_second,
            b.mean_steps,
            b.step_us,
            b.physics_limit,
            100.0 * b.fraction_of_limit,
            b.validation_step_us,
            b.validation_limit,
            100.0 * b.fraction_of_validation_limit,
            b.concurrent_step_us,
            b.concurrent_limit,
            100.0 * b.fraction_of_concurrent_limit,
            b.grasp_ms,
            b.synthesis_ms,
            100.0 * b.synthesis_share,
            b.synthesis_per_core_second,
            b.dataset_step_us,
            100.0 * b.physics_share,
            b.machine
        );
    }
    Ok(())
}
