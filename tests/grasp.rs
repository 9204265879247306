//! Synthesis and validation together, the height sweep, and the trial statistics.

use dexgrasp::experiments::{GraspOptions, TrialTask, run_grasp, run_sweep, run_trials};
use dexgrasp::scene::{ObjectSpec, Scene};
use dexgrasp::validate::ValidationSettings;

fn validated() -> GraspOptions {
    GraspOptions {
        validation: Some(ValidationSettings::default()),
        ..GraspOptions::default()
    }
}

#[test]
fn ball_and_cube_hold_and_pass_the_disturbance_test() {
    for name in ["ball", "cube"] {
        let scene = Scene::build(&ObjectSpec::builtin(name).unwrap()).unwrap();
        let run = run_grasp(&scene, &validated(), None).unwrap();
        assert!(run.success, "{name}: {:?}", run.synthesis.reason);
        let v = run.validation.as_ref().unwrap();
        assert!(
            v.penetration < 0.001,
            "{name}: penetration {} m",
            v.penetration
        );
        assert_eq!(run.disturbance_passed, Some(6), "{name}");
        let lift = v.lift.as_ref().unwrap();
        assert!(
            lift.object_rise >= 0.15 && lift.hold_slip < 0.02,
            "{name}: {lift:?}"
        );
    }
}

#[test]
fn a_narrow_upright_cylinder_is_grasped_from_the_side_and_lifted() {
    let spec = ObjectSpec::parse("cylinder:r=0.03,h=0.12").unwrap();
    let scene = Scene::build(&spec).unwrap();
    let run = run_grasp(&scene, &validated(), None).unwrap();
    assert!(run.success, "{:?}", run.synthesis.reason);
    let normal = run.synthesis.pregrasp.palm_normal;
    assert!((normal[0] - 1.0).abs() < 1e-9, "from the side: {normal:?}");
    assert_eq!(run.disturbance_passed, Some(6));
}

#[test]
fn sweep_is_deterministic_and_puts_the_seeds_method_beside_ours() {
    let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
    let heights = [0.12, 0.18];
    let a = run_sweep(&scene, &heights, &validated()).unwrap();
    let b = run_sweep(&scene, &heights, &validated()).unwrap();
    assert_eq!(a.len(), 2);
    for (x, y) in a.iter().zip(&b) {
        for (p, q) in [(&x.ours, &y.ours), (&x.fixed_height, &y.fixed_height)] {
            assert_eq!(
                (p.success, p.grasp_height, p.q_minus, p.disturbance_passed),
                (q.success, q.grasp_height, q.q_minus, q.disturbance_passed)
            );
        }
        assert!(
            x.ours.success,
            "height {}: the seed failed here, we must not",
            x.height
        );
        assert!(x.ours.grasp_height <= x.height + 1e-9);
        assert_eq!(x.fixed_height.grasp_height, x.height, "no distance search");
        assert_eq!(x.ours.lifted, Some(x.ours.success));
    }
}

#[test]
fn trials_with_the_same_seed_give_the_same_table() {
    let ball = ObjectSpec::builtin("ball").unwrap();
    let task = TrialTask::Grasp(validated());
    let a = run_trials("ball", &ball, 3, 5, &task, None).unwrap();
    let b = run_trials("ball", &ball, 3, 5, &task, None).unwrap();
    let key = |r: &dexgrasp::experiments::TrialReport| {
        r.trial_list
            .iter()
            .map(|t| (t.mass, t.friction, t.yaw, t.success, t.disturbance_passed))
            .collect::<Vec<_>>()
    };
    assert_eq!(key(&a), key(&b));
    assert_eq!(a.success_rate, b.success_rate);
    assert_eq!(a.disturbance_histogram, b.disturbance_histogram);
    assert!(a.success_ci.low <= a.success_rate && a.success_rate <= a.success_ci.high);
    for t in &a.trial_list {
        assert_eq!(
            t.success,
            t.failure.is_none(),
            "a failure has its reason: {t:?}"
        );
    }
}
