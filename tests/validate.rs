//! Validation in physics: a grasp of the ball made with IK lifts it and resists
//! the disturbance test; bad grasps fail honestly; bad input is an error.
//!
//! Synthesis is not part of these tests: the grasp is built with IK. The arm puts
//! the palm 0.14 m above the ball's centre and 0.05 m behind it (−x), facing down
//! with the fingers along +x; the hand then reaches, from a thumb-opposed
//! pre-shape (th_j0 = 1.2, th_j1 = 0.3 rad), for four points 10° above the
//! ball's equator: the fingers at azimuths +35°, 0°, −35° on the far side, the
//! thumb on the near side.

use std::f64::consts::FRAC_PI_2;

use dexgrasp::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use dexgrasp::math::Vec3;
use dexgrasp::scene::{Hand, JointValues, ObjectSpec, Scene};
use dexgrasp::validate::{
    Failure, Grasp, Stage, ValidationError, ValidationReport, ValidationSettings, validate_grasp,
    validate_grasp_recorded,
};
use nalgebra::UnitQuaternion;

/// Where the ball rests by default [m].
const BALL: [f64; 3] = [1.0, -0.2, 0.95];
/// Ball radius plus fingertip capsule radius [m]: a tip site this far from the
/// centre touches the surface.
const TOUCH: f64 = 0.05 + 0.012;

fn scene_with_ball_at(position: [f64; 3]) -> Scene {
    let ball = ObjectSpec::builtin("ball")
        .unwrap()
        .with_pose(position, None)
        .unwrap();
    Scene::build(&ball).unwrap()
}

/// The IK grasp of a ball centred at `c`, palm `height` above it, and how far
/// the palm missed its target [m].
fn ik_grasp(scene: &Scene, c: Vec3, height: f64) -> (Grasp, f64) {
    let h = scene.handles();
    let mut pre_shape = scene.start().qpos.clone();
    for (name, value) in [("th_j0", 1.2), ("th_j1", 0.3)] {
        pre_shape[h.joint_by_name(name).unwrap().qpos_adr] = value;
    }
    let settings = IkSettings {
        max_restarts: 5,
        ..IkSettings::default()
    };
    let mut solver = IkSolver::new(scene, settings).unwrap();
    // (w, x, y, z) = (√½, 0, √½, 0): a quarter turn about y.
    let facing_down = UnitQuaternion::from_scaled_axis(Vec3::y() * FRAC_PI_2);
    let palm = SiteTarget::position(h.palm, "palm", c + Vec3::new(-0.05, 0.0, height))
        .with_orientation(facing_down);
    let arm = solver
        .solve(&[palm], JointSelection::Arm, &pre_shape)
        .unwrap();
    let elevation = 10f64.to_radians();
    let azimuths = [35f64, 0.0, -35.0, 180.0].map(f64::to_radians);
    let tips: Vec<SiteTarget> = scene
        .digit_sites()
        .into_iter()
        .zip(azimuths)
        .map(|((site, name), az)| {
            let d = Vec3::new(
                az.cos() * elevation.cos(),
                az.sin() * elevation.cos(),
                elevation.sin(),
            );
            SiteTarget::position(site, name, c + d * (TOUCH - 0.002))
        })
        .collect();
    let hand = solver
        .solve(&tips, JointSelection::Hand, &arm.qpos)
        .unwrap();
    let values = |qpos: &[f64], joints: &[dexgrasp::scene::RobotJoint]| -> Vec<f64> {
        joints.iter().map(|j| qpos[j.qpos_adr]).collect()
    };
    let grasp = Grasp {
        arm: values(&arm.qpos, &h.arm_joints),
        hand_closed: values(&hand.qpos, &h.hand_joints),
        hand_open: Some(values(&pre_shape, &h.hand_joints)),
        hand_squeezed: None,
    };
    (grasp, arm.max_position_error())
}

fn ball_grasp(scene: &Scene) -> Grasp {
    let (grasp, palm_error) = ik_grasp(scene, Vec3::from(BALL), 0.14);
    assert!(palm_error < 1e-4, "the pre-grasp is reachable");
    grasp
}

/// The report without its wall-clock time, which differs from run to run.
fn timeless(mut report: ValidationReport) -> ValidationReport {
    report.wall_ms = 0.0;
    report
}

#[test]
fn the_ik_grasp_lifts_the_ball_and_resists_the_pushes() {
    let scene = scene_with_ball_at(BALL);
    let grasp = ball_grasp(&scene);
    let report = validate_grasp(&scene, &grasp, &ValidationSettings::default()).unwrap();
    eprintln!(
        "ball grasp: arm {:?}\n hand {:?}\n {}",
        grasp.arm,
        grasp.hand_closed,
        serde_json::to_string(&ValidationReport {
            trajectory: Vec::new(),
            final_state: Default::default(),
            ..report.clone()
        })
        .unwrap()
    );
    assert!(report.success, "{:?}", report.failure);
    assert!(
        report.contacts >= 3,
        "{} hand–object contacts",
        report.contacts
    );
    assert!(
        report.penetration < 0.005,
        "penetration {}",
        report.penetration
    );
    let lift = report.lift.as_ref().unwrap();
    assert!(lift.ik_max_error < 1e-4, "{}", lift.ik_max_error);
    assert!(
        (lift.palm_rise - 0.20).abs() < 0.01,
        "palm rose {}",
        lift.palm_rise
    );
    assert!(lift.object_rise >= 0.15, "object rose {}", lift.object_rise);
    assert!(
        lift.hold_slip < 0.01 && lift.hold_angle_deg < 10.0,
        "{lift:?}"
    );
    // Measured: 6 of 6 under both rules (every push moved the ball < 1 cm).
    let disturbance = report.disturbance.as_ref().unwrap();
    assert!((disturbance.force - 1.0).abs() < 1e-9, "0.1 kg × 10 m/s²");
    assert!(disturbance.release_displacement < 0.01, "{disturbance:?}");
    assert_eq!(disturbance.pushes.len(), 6);
    assert!(disturbance.passed >= 5, "{disturbance:?}");
    assert!(disturbance.passed_strict >= 5, "{disturbance:?}");
    let end = report.trajectory.last().unwrap();
    assert!(end.position[2] > BALL[2] + 0.15);
    // The end state names every joint, the ball's free joint included.
    let state = JointValues::from_qpos(scene.model(), &report.final_state.qpos);
    assert!(state.0.contains_key("object") && state.0.contains_key("th_j3"));

    // Without early ends every stage runs its full duration: 4.5 s of staged
    // execution (0.5 close, 0.3 squeeze, 0.2 settle, 1.5 lift, 2 hold), then 0.5 s
    // of release and 6 × 2 s of pushes. The verdicts are the same, and the early
    // ends saved simulated time.
    let full_length = ValidationSettings {
        settled_speed: 0.0,
        ..ValidationSettings::default()
    };
    let mut frames = Vec::new();
    let full = validate_grasp_recorded(&scene, &grasp, &full_length, &mut |stage, data| {
        frames.push((stage, data.time()))
    })
    .unwrap();
    assert!((full.simulated_seconds - 17.0).abs() < 1e-6);
    assert_eq!(
        full.trajectory.len(),
        226,
        "every 20 ms from t = 0 to 4.5 s"
    );
    assert_eq!(frames.len(), 113, "every 40 ms from t = 0 to 4.48 s");
    assert!(frames.iter().any(|(s, _)| *s == Stage::Lift));
    assert_eq!(frames.last().map(|f| f.0), Some(Stage::Hold));
    let early = report.disturbance.as_ref().unwrap();
    let whole = full.disturbance.as_ref().unwrap();
    assert_eq!(full.success, report.success);
    assert_eq!(
        (whole.passed, whole.passed_strict),
        (early.passed, early.passed_strict)
    );
    assert!(
        report.simulated_seconds < 12.0,
        "early ends: {} of 17.5 s simulated",
        report.simulated_seconds
    );
}

#[test]
fn an_open_hand_does_not_lift_the_ball() {
    let scene = scene_with_ball_at(BALL);
    let mut grasp = ball_grasp(&scene);
    grasp.hand_closed = grasp.hand_open.clone().unwrap();
    let report = validate_grasp(&scene, &grasp, &ValidationSettings::default()).unwrap();
    assert!(!report.success);
    assert!(
        matches!(report.failure, Some(Failure::NotLifted { rise, .. }) if rise.abs() < 0.01),
        "{:?}",
        report.failure
    );
    assert_eq!(report.contacts, 0);
    assert_eq!(
        report.disturbance.unwrap().passed,
        0,
        "nothing holds the ball"
    );
}

#[test]
fn a_ball_out_of_reach_is_a_failed_grasp_not_a_panic() {
    // On the floor beside the table: the arm's IK cannot reach the pre-grasp,
    // and its best effort is validated as it is.
    let far = [1.0, -1.3, 0.05];
    let scene = scene_with_ball_at(far);
    let (grasp, palm_error) = ik_grasp(&scene, Vec3::from(far), 0.14);
    assert!(palm_error > 0.05, "the palm misses by {palm_error} m");
    let settings = ValidationSettings {
        disturbance: false,
        ..ValidationSettings::default()
    };
    let report = validate_grasp(&scene, &grasp, &settings).unwrap();
    assert!(!report.success);
    assert!(
        matches!(report.failure, Some(Failure::NotLifted { rise, .. }) if rise.abs() < 0.01),
        "{:?}",
        report.failure
    );
    assert_eq!(report.contacts, 0, "the hand never touched the ball");
}

#[test]
fn a_start_deeper_than_the_limit_is_rejected_before_the_lift() {
    let scene = scene_with_ball_at(BALL);
    let grasp = ball_grasp(&scene);
    // The grasp presses about 2 mm into the ball; a 0.1 mm limit rejects it.
    let settings = ValidationSettings {
        max_penetration: 1e-4,
        ..ValidationSettings::default()
    };
    let report = validate_grasp(&scene, &grasp, &settings).unwrap();
    assert!(!report.success);
    match report.failure {
        Some(Failure::Penetration { penetration, limit }) => {
            assert!(penetration > limit && penetration == report.penetration);
        }
        other => panic!("expected a penetration failure, got {other:?}"),
    }
    assert!(report.lift.is_none() && report.disturbance.is_none());
    assert!(
        (report.simulated_seconds - 1.0).abs() < 1e-6,
        "close, squeeze, settle"
    );
}

#[test]
fn a_pre_grasp_inside_the_ball_is_not_placed() {
    // The palm 3 cm above the ball's centre: the open hand overlaps the ball.
    let scene = scene_with_ball_at(BALL);
    let (grasp, _) = ik_grasp(&scene, Vec3::from(BALL), 0.03);
    let report = validate_grasp(&scene, &grasp, &ValidationSettings::default()).unwrap();
    assert!(!report.success);
    assert!(
        matches!(report.failure, Some(Failure::PreGraspCollision { penetration }) if penetration > 0.005),
        "{:?}",
        report.failure
    );
    assert_eq!(report.simulated_seconds, 0.0);
}

#[test]
fn the_same_grasp_gives_the_same_report() {
    let scene = scene_with_ball_at(BALL);
    let grasp = ball_grasp(&scene);
    let settings = ValidationSettings {
        disturbance: false,
        ..ValidationSettings::default()
    };
    let a = validate_grasp(&scene, &grasp, &settings).unwrap();
    let b = validate_grasp(&scene, &grasp, &settings).unwrap();
    assert_eq!(timeless(a), timeless(b));
}

#[test]
fn bad_input_is_an_error_with_a_reason() {
    let scene = scene_with_ball_at(BALL);
    let good = ball_grasp(&scene);
    let settings = ValidationSettings::default();
    let error = |grasp: &Grasp, settings: &ValidationSettings| -> String {
        let e: ValidationError = validate_grasp(&scene, grasp, settings).unwrap_err();
        e.to_string()
    };
    let short = Grasp {
        arm: good.arm[..6].to_vec(),
        ..good.clone()
    };
    assert_eq!(
        error(&short, &settings),
        "grasp `arm`: expected 7 joint values, got 6"
    );
    let mut nan = good.clone();
    nan.hand_closed[3] = f64::NAN;
    assert!(error(&nan, &settings).contains("`ff_j3` = NaN"));
    let mut beyond = good.clone();
    beyond.hand_open.as_mut().unwrap()[0] = 2.0;
    assert!(error(&beyond, &settings).contains("outside its range [-0.47, 0.47]"));
    let unknown = dexgrasp::scene::ALLEGRO_HAND.replace("th_j3 = 0.1", "pinky_j1 = 0.1");
    let unknown = Hand::parse(&unknown, "pinky.toml").unwrap();
    let message = Scene::build_with(&ObjectSpec::builtin("ball").unwrap(), &unknown)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("squeeze: no actuator `pinky_j1`") && message.contains("ff_j0, ff_j1"),
        "{message}"
    );
    let negative = ValidationSettings {
        lift_duration: -1.0,
        ..settings.clone()
    };
    assert!(error(&good, &negative).contains("lift_duration"));
}

#[test]
fn a_scene_without_an_object_is_an_error() {
    let dir = std::env::temp_dir().join(format!("dexgrasp-validate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("arm.xml");
    std::fs::write(
        &path,
        r#"<mujoco><worldbody><body name="l1"><joint name="a1" axis="0 0 1"/><joint name="a2" axis="0 1 0"/>
        <geom name="g" size="0.05"/><site name="palm"/><site name="a_tip"/><site name="b_tip"/>
        </body></worldbody></mujoco>"#,
    )
    .unwrap();
    let pinch = r#"name = "pinch"
palm = { site = "palm", normal = "+x", fingers = "+z" }
digit = [
  { name = "a", site = "a_tip", geoms = ["g"], joints = ["a1"] },
  { name = "b", site = "b_tip", geoms = ["g"], joints = ["a2"], opposes = true },
]
close = { drive = "position" }
"#;
    let scene = Scene::load_with(&path, &Hand::parse(pinch, "pinch.toml").unwrap()).unwrap();
    // The joints' body carries the sites, so they count as the hand's.
    let grasp = Grasp {
        arm: Vec::new(),
        hand_closed: vec![0.0, 0.0],
        hand_open: None,
        hand_squeezed: None,
    };
    let err = validate_grasp(&scene, &grasp, &ValidationSettings::default()).unwrap_err();
    assert!(matches!(err, ValidationError::NoObject), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
