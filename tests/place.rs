//! Pick and place: synthesised grasps of the ball and the cube end at rest in
//! the container, along a carry that never touches its walls; the same grasp
//! gives the same report; a grasp that does not hold is an honest failure; a
//! scene without a container and bad input are errors.

mod common;
use common::assert_one_line_error;

use std::path::PathBuf;
use std::process::{Command, Output};

use dexgrasp::experiments::{PlaceOptions, grasp_of, run_place};
use dexgrasp::scene::{ObjectSpec, Scene, TABLE_TOP_Z};
use dexgrasp::synthesis::{SynthesisSettings, synthesize};
use dexgrasp::validate::{
    Failure, Grasp, PlaceFailure, PlaceReport, PlaceSettings, Stage, ValidationError, place_object,
};

fn scene_of(object: &str) -> Scene {
    Scene::build(&ObjectSpec::parse(object).unwrap()).unwrap()
}

/// The synthesised grasp of the scene's object.
fn synthesised_grasp(scene: &Scene) -> Grasp {
    let synthesis = synthesize(scene, &SynthesisSettings::default()).unwrap();
    assert!(synthesis.success, "{:?}", synthesis.reason);
    grasp_of(&synthesis)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-place-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The report without its wall-clock time, which differs from run to run.
fn timeless(mut report: PlaceReport) -> PlaceReport {
    report.wall_ms = 0.0;
    report
}

/// Checks a successful placement of an object whose lowest point lies `below`
/// its centre when it rests on its side [m].
fn assert_placed(scene: &Scene, report: &PlaceReport, below: f64) {
    assert!(report.success, "{:?}", report.failure);
    assert!(report.lift_success && report.inside_container && report.at_rest);
    let container = scene.container().unwrap();
    let [x, y, z] = report.object_final_position;
    let floor = TABLE_TOP_Z + container.wall;
    assert!(
        (z - below - floor).abs() < 2e-3,
        "rests on the floor: z = {z}"
    );
    let [cx, cy] = container.center_xy;
    let room = container.inner_half - below;
    assert!(
        (x - cx).abs() <= room && (y - cy).abs() <= room,
        "({x}, {y})"
    );
    assert!(report.object_final_speed < 0.02);
    let carry = report.carry.as_ref().unwrap();
    assert_eq!(carry.container_contacts, 0, "the carry cleared the walls");
    assert!(carry.ik_max_error < 1e-4, "{}", carry.ik_max_error);
    assert!(
        carry.slip < 0.01,
        "the object stayed in the hand: {}",
        carry.slip
    );
    // While the object is over the walls (within its reach of them) during
    // the carry, its lowest point stays above the rim.
    let outer = container.inner_half + container.wall;
    for s in report.trajectory.iter().filter(|s| s.stage == Stage::Carry) {
        let [px, py, pz] = s.position;
        let over = (px - cx).abs() < outer + below && (py - cy).abs() < outer + below;
        assert!(!over || pz - below > container.rim_z(), "{s:?}");
    }
    let stages: Vec<Stage> = report.trajectory.iter().map(|s| s.stage).collect();
    for stage in [
        Stage::Hold,
        Stage::Carry,
        Stage::Open,
        Stage::Retreat,
        Stage::Fall,
    ] {
        assert!(stages.contains(&stage), "{stage:?}");
    }
    assert_eq!(
        report.final_state.qpos.len(),
        scene.model().ffi().nq as usize
    );
}

#[test]
fn the_ball_and_the_cube_come_to_rest_in_the_container() {
    for (object, below) in [("ball", 0.05), ("cube", 0.04)] {
        let scene = scene_of(object);
        let run = run_place(&scene, &PlaceOptions::default(), None).unwrap();
        eprintln!(
            "{object}: placed {}, final position {:?}, {:.0} ms",
            run.success, run.object_final_position, run.total_ms
        );
        assert!(run.success && run.lift_success && run.inside_container);
        assert_placed(&scene, run.place.as_ref().unwrap(), below);
    }
}

#[test]
fn the_same_grasp_gives_the_same_placement() {
    let scene = scene_of("cube");
    let grasp = synthesised_grasp(&scene);
    let settings = PlaceSettings::default();
    let a = place_object(&scene, &grasp, &settings).unwrap();
    let b = place_object(&scene, &grasp, &settings).unwrap();
    assert!(a.success);
    assert_eq!(timeless(a), timeless(b));
}

#[test]
fn an_open_hand_lifts_nothing_and_carries_nothing() {
    let scene = scene_of("ball");
    let mut grasp = synthesised_grasp(&scene);
    grasp.hand_closed = grasp.hand_open.clone().unwrap();
    let report = place_object(&scene, &grasp, &PlaceSettings::default()).unwrap();
    assert!(!report.success && !report.lift_success && !report.inside_container);
    assert!(
        matches!(
            report.failure,
            Some(PlaceFailure::Grasp {
                failure: Failure::NotLifted { .. }
            })
        ),
        "{:?}",
        report.failure
    );
    assert!(report.carry.is_none() && !report.at_rest);
}

#[test]
fn an_exported_scene_places_and_without_its_container_is_an_error() {
    let dir = temp_dir("export");
    let scene = scene_of("ball");
    let exported = dir.join("scene.xml");
    scene.export(&exported).unwrap();
    let loaded = Scene::load(&exported).unwrap();
    assert_eq!(loaded.container().map(|c| c.height), Some(0.10));
    let grasp = synthesised_grasp(&scene);
    let settings = PlaceSettings::default();
    assert!(place_object(&loaded, &grasp, &settings).unwrap().success);

    let text = std::fs::read_to_string(&exported).unwrap();
    let start = text.find(r#"<body name="container""#).unwrap();
    let end = start + text[start..].find("</body>").unwrap() + "</body>".len();
    let bare = dir.join("bare.xml");
    std::fs::write(&bare, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let bare_scene = Scene::load(&bare).unwrap();
    assert!(bare_scene.container().is_none());
    let err = place_object(&bare_scene, &grasp, &settings).unwrap_err();
    assert!(matches!(err, ValidationError::NoContainer), "{err}");
    let err = run_place(&bare_scene, &PlaceOptions::default(), None).unwrap_err();
    assert!(err.to_string().contains("no container"), "{err}");
    let out = dexgrasp(&["place", "--model", bare.to_str().unwrap()]);
    assert_one_line_error(&out, "no container to place into");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_container_out_of_reach_is_an_honest_failure() {
    let dir = temp_dir("far");
    let scene = scene_of("cube");
    let exported = dir.join("scene.xml");
    scene.export(&exported).unwrap();
    let text = std::fs::read_to_string(&exported).unwrap();
    let far = text.replace(
        r#"<body name="container" pos="0.85 0.22 0.9">"#,
        r#"<body name="container" pos="0.85 1.8 0.9">"#,
    );
    assert_ne!(far, text);
    let moved = dir.join("far.xml");
    std::fs::write(&moved, far).unwrap();
    let far_scene = Scene::load(&moved).unwrap();
    let grasp = synthesised_grasp(&scene);
    let report = place_object(&far_scene, &grasp, &PlaceSettings::default()).unwrap();
    assert!(report.lift_success && !report.success && !report.inside_container);
    assert!(
        matches!(report.failure, Some(PlaceFailure::Unreachable { ik_max_error, limit }) if ik_max_error > limit),
        "{:?}",
        report.failure
    );
    assert!(report.carry.is_none(), "nothing was carried");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_an_error_with_a_reason() {
    let scene = scene_of("ball");
    let good = synthesised_grasp(&scene);
    let settings = PlaceSettings::default();
    let error = |grasp: &Grasp, settings: &PlaceSettings| -> String {
        place_object(&scene, grasp, settings)
            .unwrap_err()
            .to_string()
    };
    let short = Grasp {
        hand_closed: good.hand_closed[..15].to_vec(),
        ..good.clone()
    };
    assert_eq!(
        error(&short, &settings),
        "grasp `hand_closed`: expected 16 joint values, got 15"
    );
    let mut nan = good.clone();
    nan.arm[2] = f64::NAN;
    assert!(error(&nan, &settings).contains("`right_j2` = NaN"));
    let higher_release = PlaceSettings {
        release_clearance: 0.2,
        ..settings.clone()
    };
    assert!(error(&good, &higher_release).contains("release_clearance ≤ carry_clearance"));
    let mut bad_grasp_settings = settings.clone();
    bad_grasp_settings.grasp.hold_duration = f64::INFINITY;
    assert!(error(&good, &bad_grasp_settings).contains("hold_duration"));
    for args in [
        &["place", "--object", "sphere:r=-0.05"][..],
        &["place", "--object", "teapot"][..],
    ] {
        let out = dexgrasp(args);
        assert_one_line_error(&out, "object");
    }
}

#[test]
fn the_place_command_reports_the_placement_as_json() {
    let out = dexgrasp(&["place", "--object", "cube", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(run["object"], "cube");
    assert_eq!(run["lift_success"], true);
    assert_eq!(run["inside_container"], true);
    assert_eq!(run["success"], true);
    assert_eq!(run["place"]["carry"]["container_contacts"], 0);
    assert_eq!(run["object_final_position"].as_array().unwrap().len(), 3);
}

fn dexgrasp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(args)
        .output()
        .expect("the binary runs")
}
