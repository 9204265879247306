//! Synthesis and validation together, the height sweep, and the trial statistics.

mod common;

use common::{recorded_trials, validated};
use dexgrasp::experiments::{TrialTask, run_grasp, run_sweep, run_trials};
use dexgrasp::scene::{GeomSet, ObjectSpec, Scene, contact_depth};
use dexgrasp::synthesis::{SynthesisSettings, synthesize};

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

/// At the synthesised joint values, MuJoCo's own collision finds no contact
/// of a hand geom (with another hand geom, the object, the table or anything
/// else) deeper than 1 mm, and the synthesis reports the same deepest depth.
#[test]
fn synthesised_grasps_overlap_nothing_by_more_than_a_millimetre() {
    for spec in ["ball", "cube", "box:hx=0.035,hy=0.03,hz=0.045"] {
        for yaw in [0.0_f64, 1.0, 2.0] {
            let object = ObjectSpec::parse(spec).unwrap();
            let centre = object.world_position();
            let turn = [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()];
            let scene = Scene::build(&object.with_pose(centre, Some(turn)).unwrap()).unwrap();
            let r = synthesize(&scene, &SynthesisSettings::default()).unwrap();
            assert!(r.success, "{spec} at yaw {yaw}: {:?}", r.reason);
            let mut data = scene.start_data();
            scene.reset(&mut data, &r.qpos);
            let hand = GeomSet::hand(scene.model(), scene.handles());
            let everything = hand.union(&hand.complement());
            let deepest = contact_depth(&data, &hand, &everything).penetration;
            assert!(
                deepest <= 0.001,
                "{spec} at yaw {yaw}: {:.2} mm, {:?}",
                deepest * 1e3,
                r.penetrating_pairs
            );
            // Box–box contacts come from MuJoCo's box collider, the synthesis's
            // distances from mj_geomDistance: they agree to some µm.
            assert!(
                (deepest - r.max_pair_penetration).abs() < 2e-5,
                "{spec} at yaw {yaw}: MuJoCo {deepest}, synthesis {}",
                r.max_pair_penetration
            );
        }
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

/// Our three-digit hand on the arm, from its description: randomised balls
/// are lifted and held, and every record names the hand and replays the same.
#[test]
fn the_three_digit_hand_grasps_randomised_balls() {
    use dexgrasp::scene::{Arm, Hand};
    let record = recorded_trials(Hand::builtin("tri3").unwrap(), Arm::Sawyer, &["ball"], 4);
    assert_eq!(record.hand.as_ref().unwrap().name, "tri3");
    assert_eq!(record.joints.hand.len(), 8);
}

/// Our Allegro floating (no arm, the palm on six servoed virtual joints):
/// randomised balls and cubes are lifted and held, and a record rebuilds the
/// floating scene and replays the same.
#[test]
fn a_floating_hand_grasps_randomised_balls_and_cubes() {
    use dexgrasp::scene::{Arm, FLOAT_JOINTS, Hand};
    let record = recorded_trials(
        Hand::allegro().unwrap(),
        Arm::Floating,
        &["ball", "cube"],
        4,
    );
    assert_eq!(record.joints.arm, FLOAT_JOINTS);
}

/// Our five-digit hand with coupled distal joints, from its description:
/// randomised balls are lifted and held, every record stores all 22 hand
/// joints with each finger's j1 equal to its j2 (the model's equality), and
/// replays the same.
#[test]
fn the_five_digit_hand_with_coupled_joints_grasps_randomised_balls() {
    use dexgrasp::scene::{Arm, Hand};
    let record = recorded_trials(Hand::builtin("penta5").unwrap(), Arm::Sawyer, &["ball"], 3);
    assert_eq!(record.hand.as_ref().unwrap().name, "penta5");
    let names = &record.joints.hand;
    assert_eq!(names.len(), 22);
    let value = |name: &str| record.grasp[names.iter().position(|n| n == name).unwrap()];
    for finger in ["ff", "mf", "rf", "lf"] {
        let (j1, j2) = (
            value(&format!("{finger}_j1")),
            value(&format!("{finger}_j2")),
        );
        assert!((j1 - j2).abs() < 1e-12, "{finger}: j1 {j1}, j2 {j2}");
        assert!(j2 > 0.0, "{finger} curls");
    }
}
