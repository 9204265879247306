//! DexGraspBench's disturbance test in its floating-hand scene: a synthesised
//! grasp of the ball passes all six pushes in DexGraspBench's order; the same
//! grasp with the hand left open fails the first push and stops there; a
//! pre-grasp inside the object fails before any push; the test refuses our
//! arm scene.

use dexgrasp::experiments::{GraspOptions, run_grasp};
use dexgrasp::record::GraspRecord;
use dexgrasp::scene::{ObjectSpec, Scene};
use dexgrasp::validate::{
    DEXGRASPBENCH_MAX_ANGLE, DEXGRASPBENCH_MAX_DISPLACEMENT, DEXGRASPBENCH_PUSH_SECONDS,
    DexGraspBenchFailure, ValidationError, dexgraspbench_test,
};

/// The record of a synthesised (not validated) grasp of the ball.
fn ball_record() -> GraspRecord {
    let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
    let options = GraspOptions {
        validation: None,
        ..GraspOptions::default()
    };
    let run = run_grasp(&scene, &options, None).unwrap();
    assert!(run.synthesis.success, "{:?}", run.synthesis.reason);
    run.record
}

#[test]
fn a_synthesised_ball_grasp_passes_every_push_in_order() {
    let report = ball_record().dexgraspbench().unwrap();
    println!("{report:#?}");
    assert!(report.success, "{:?}", report.failure);
    assert!(report.failure.is_none());
    let order: Vec<&str> = report.pushes.iter().map(|p| p.direction.as_str()).collect();
    assert_eq!(order, ["-x", "+x", "-y", "+y", "-z", "+z"]);
    assert!((report.force - 1.0).abs() < 1e-9, "10 N/kg · 0.1 kg");
    for push in &report.pushes {
        assert!(push.passed && push.displacement < DEXGRASPBENCH_MAX_DISPLACEMENT);
        assert!((push.seconds - DEXGRASPBENCH_PUSH_SECONDS).abs() < 1e-9);
    }
    // Six resets, each 0.4 s close + 0.4 s squeeze + 2 s push.
    assert!((report.simulated_seconds - 6.0 * 2.8).abs() < 1e-6);
}

#[test]
fn an_open_hand_fails_the_first_push_and_stops_there() {
    let mut record = ball_record();
    record.grasp = record.pregrasp.clone();
    record.squeeze = record.pregrasp.clone();
    let report = record.dexgraspbench().unwrap();
    assert!(!report.success);
    assert_eq!(report.pushes.len(), 1, "stops at the first failure");
    let push = &report.pushes[0];
    assert_eq!(push.direction, "-x");
    let past = push.displacement >= DEXGRASPBENCH_MAX_DISPLACEMENT
        || push.angle >= DEXGRASPBENCH_MAX_ANGLE;
    assert!(!push.passed && past, "{push:?}");
    assert!(push.seconds < DEXGRASPBENCH_PUSH_SECONDS, "{push:?}");
    match &report.failure {
        Some(DexGraspBenchFailure::Pushed { direction, .. }) => assert_eq!(direction, "-x"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_pre_grasp_inside_the_object_fails_before_any_push() {
    let mut record = ball_record();
    let object = record.object.as_mut().unwrap();
    object.pose[..3].copy_from_slice(&record.palm_pose[..3]);
    let report = record.dexgraspbench().unwrap();
    assert!(!report.success && report.pushes.is_empty());
    assert!(report.hand_object_penetration > 0.01);
    assert!(matches!(
        report.failure,
        Some(DexGraspBenchFailure::Penetration { .. })
    ));
}

#[test]
fn the_test_runs_only_in_the_floating_scene() {
    let record = ball_record();
    let arm_scene = record.scene().unwrap();
    let err = dexgraspbench_test(&arm_scene, &record.to_hand_grasp()).unwrap_err();
    assert!(matches!(err, ValidationError::NotFloating), "{err}");
}
