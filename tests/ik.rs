//! Inverse kinematics: analytic cases, reachable and unreachable targets, limits.

use std::path::PathBuf;

use dexgrasp::ik::{IkSettings, IkSolver, JointSelection, SiteTarget, StopReason};
use dexgrasp::math::Vec3;
use dexgrasp::scene::{Kinematics, ObjectSpec, Scene};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn write_model(name: &str, xml: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-ik-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model.xml");
    std::fs::write(&path, xml).unwrap();
    path
}

/// A planar two-link arm (links 0.5 m, hinges about z) whose "hand" is a
/// body at the end carrying the palm site and two one-joint digits.
const PLANAR: &str = r#"<mujoco><compiler angle="radian"/><worldbody>
  <body name="l1"><joint name="a1" axis="0 0 1" range="-3 3"/><geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.02"/>
    <body name="l2" pos="0.5 0 0"><joint name="a2" axis="0 0 1" range="-3 3"/><geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.02"/>
      <body name="hand" pos="0.5 0 0"><geom size="0.01"/><site name="palm"/>
        <body name="fa" pos="0.02 0.02 0"><joint name="a" axis="0 0 1" range="0 1"/><geom name="a_tip" size="0.005"/><site name="a_tip"/></body>
        <body name="fb" pos="0.02 -0.02 0"><joint name="b" axis="0 0 1" range="-1 0"/><geom name="b_tip" size="0.005"/><site name="b_tip"/></body>
      </body></body></body></worldbody></mujoco>"#;

/// The description of [`PLANAR`]'s two-digit hand.
const PINCH: &str = r#"name = "pinch"
[palm]
site = "palm"
normal = "+x"
fingers = "+y"
[[digit]]
name = "a"
site = "a_tip"
geoms = ["a_tip"]
joints = ["a"]
[[digit]]
name = "b"
site = "b_tip"
geoms = ["b_tip"]
joints = ["b"]
opposes = true
[close]
drive = "position"
"#;

fn planar(name: &str) -> Scene {
    let hand = dexgrasp::scene::Hand::parse(PINCH, "pinch.toml").unwrap();
    Scene::load_with(&write_model(name, PLANAR), &hand).unwrap()
}

#[test]
fn planar_chain_matches_the_analytic_answer() {
    let scene = planar("planar");
    assert_eq!(scene.handles().arm_joints.len(), 2);
    let palm = scene.site("palm").unwrap();
    let (x, y) = (0.6, 0.4);
    let target = SiteTarget::position(palm, "palm", Vec3::new(x, y, 0.0));
    let mut solver = IkSolver::new(&scene, IkSettings::default()).unwrap();
    let mut initial = scene.start().qpos.clone();
    initial[1] = 0.3; // start bent so that the elbow-up/down choice is made
    let r = solver
        .solve(&[target], JointSelection::Arm, &initial)
        .unwrap();
    assert!(r.converged, "{r:?}");
    // Law of cosines: cos q2 = (x² + y² − L1² − L2²) / (2 L1 L2).
    let q2 = ((x * x + y * y - 0.5) / 0.5f64).acos();
    let (a1, a2) = (r.joints["a1"], r.joints["a2"]);
    assert!((a2.abs() - q2).abs() < 1e-4, "a2 = {a2}, expected ±{q2}");
    let q1 = y.atan2(x) - (0.5 * a2.sin()).atan2(0.5 + 0.5 * a2.cos());
    assert!((a1 - q1).abs() < 1e-4, "a1 = {a1}, expected {q1}");
}

#[test]
fn unreachable_target_ends_quickly_with_the_best_residual() {
    let scene = planar("far");
    let palm = scene.site("palm").unwrap();
    let target = SiteTarget::position(palm, "palm", Vec3::new(3.0, 0.0, 0.0));
    let mut solver = IkSolver::new(&scene, IkSettings::default()).unwrap();
    let r = solver
        .solve(&[target], JointSelection::Arm, &scene.start().qpos)
        .unwrap();
    assert!(!r.converged);
    assert_ne!(r.stop, StopReason::Converged);
    // The arm reaches 1 m: the best residual is 2 m, straight out.
    assert!(
        (r.max_position_error() - 2.0).abs() < 1e-3,
        "{}",
        r.max_position_error()
    );
    assert!(r.iterations <= IkSettings::default().max_iterations);
}

fn ball_scene() -> Scene {
    Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap()
}

/// Random arm configurations within limits; targets from forward kinematics,
/// solved from the scene's start posture with the defaults (which restart), and
/// with one descent only ([`IkSettings::tracking`]), which stalls on some.
#[test]
fn reachable_palm_poses_are_solved_from_the_start_posture_with_the_defaults() {
    let scene = ball_scene();
    let h = scene.handles();
    let mut kin = Kinematics::new(&scene);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut solver = IkSolver::new(&scene, IkSettings::default()).unwrap();
    let mut one_descent = IkSolver::new(&scene, IkSettings::tracking()).unwrap();
    let (mut solved, mut solved_without_restarts) = (0, 0);
    let n = 40;
    for _ in 0..n {
        let mut q = scene.start().qpos.clone();
        for j in &h.arm_joints {
            q[j.qpos_adr] = rng.random_range(j.range.0..=j.range.1);
        }
        kin.set_qpos(&q);
        let rotation = UnitQuaternion::from_rotation_matrix(&kin.site_rotation(h.palm));
        let target = SiteTarget::position(h.palm, "palm", kin.site_position(h.palm))
            .with_orientation(rotation);
        let targets = std::slice::from_ref(&target);
        let r = solver
            .solve(targets, JointSelection::Arm, &scene.start().qpos)
            .unwrap();
        for j in scene.handles().robot_joints() {
            let v = r.qpos[j.qpos_adr];
            assert!(
                v >= j.range.0 && v <= j.range.1,
                "{} = {v} outside its limits",
                j.name
            );
        }
        // Independent check of the answer by forward kinematics.
        kin.set_qpos(&r.qpos);
        let err = (kin.site_position(h.palm) - target.position).norm();
        if r.converged {
            assert!(err <= 1e-5, "claimed convergence with error {err}");
            solved += 1;
        }
        let once = one_descent
            .solve(targets, JointSelection::Arm, &scene.start().qpos)
            .unwrap();
        solved_without_restarts += usize::from(once.converged);
        assert_eq!(once.restarts, 0);
    }
    assert_eq!(solved, n, "solved {solved} of {n}");
    assert!(
        solved_without_restarts < n,
        "one descent solved all {n}: the test no longer shows what restarts are for"
    );
}

#[test]
fn orientation_near_a_half_turn_is_solved() {
    let scene = ball_scene();
    let h = scene.handles();
    let kin = Kinematics::new(&scene);
    let current = UnitQuaternion::from_rotation_matrix(&kin.site_rotation(h.palm));
    // 179.5° about the palm normal: the naive quaternion-vector error would be tiny
    // in the wrong places; the rotation vector is not.
    let turn =
        UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 1.0) * 179.5f64.to_radians());
    let target = SiteTarget::position(h.palm, "palm", kin.site_position(h.palm))
        .with_orientation(turn * current);
    let settings = IkSettings {
        max_restarts: 10,
        max_iterations: 2000,
        ..IkSettings::default()
    };
    let mut solver = IkSolver::new(&scene, settings).unwrap();
    let r = solver
        .solve(&[target], JointSelection::Arm, &scene.start().qpos)
        .unwrap();
    assert!(r.converged, "{:?}", r.sites);
    assert!(r.max_orientation_error() < 1e-5);
}

#[test]
fn same_seed_same_answer() {
    let scene = ball_scene();
    let h = scene.handles();
    let target = SiteTarget::position(h.palm, "palm", Vec3::new(1.0, -0.2, 1.09)).with_orientation(
        UnitQuaternion::from_scaled_axis(Vector3::y() * std::f64::consts::FRAC_PI_2),
    );
    let settings = IkSettings {
        max_restarts: 3,
        seed: 11,
        ..IkSettings::default()
    };
    let run = || {
        let mut solver = IkSolver::new(&scene, settings.clone()).unwrap();
        solver
            .solve(
                std::slice::from_ref(&target),
                JointSelection::All,
                &scene.start().qpos,
            )
            .unwrap()
    };
    let (a, b) = (run(), run());
    assert_eq!(a.qpos, b.qpos);
    assert_eq!(a.iterations, b.iterations);
}

/// The solver's Jacobian columns (joint axes and anchors) equal `mj_jacSite`.
#[test]
fn joint_motion_matches_mj_jac_site() {
    let scene = ball_scene();
    let h = scene.handles();
    let mut kin = Kinematics::new(&scene);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let nv = kin.nv();
    for _ in 0..5 {
        let mut q = scene.start().qpos.clone();
        for j in h.robot_joints() {
            q[j.qpos_adr] = rng.random_range(j.range.0..=j.range.1);
        }
        kin.set_qpos(&q);
        for site in std::iter::once(h.palm).chain(h.digits.iter().map(|d| d.site)) {
            let (jp, jr) = kin.site_jacobian(site);
            let p = kin.site_position(site);
            for j in h.robot_joints() {
                let column = |block: &[f64]| {
                    Vec3::new(
                        block[j.dof_adr],
                        block[nv + j.dof_adr],
                        block[2 * nv + j.dof_adr],
                    )
                };
                let (dp, dw) = kin.joint_motion(j, &p);
                if kin.joint_moves_site(j.id, site) {
                    assert!((dp - column(&jp)).norm() < 1e-12, "{}", j.name);
                    assert!((dw - column(&jr)).norm() < 1e-12, "{}", j.name);
                } else {
                    assert!(column(&jp).norm() == 0.0 && column(&jr).norm() == 0.0);
                }
            }
        }
    }
}

/// Palm and fingertip poses of random configurations, the bench's hardest
/// problem, solved from the mid-range configuration without a time budget.
#[test]
fn five_site_poses_are_solved_within_limits() {
    let scene = ball_scene();
    let h = scene.handles();
    let mut kin = Kinematics::new(&scene);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let settings = IkSettings {
        max_restarts: 200,
        max_iterations: 20_000,
        ..IkSettings::default()
    };
    let mut solver = IkSolver::new(&scene, settings).unwrap();
    let mut initial = scene.start().qpos.clone();
    for j in h.robot_joints() {
        initial[j.qpos_adr] = 0.5 * (j.range.0 + j.range.1);
    }
    for _ in 0..30 {
        let mut q = scene.start().qpos.clone();
        for j in h.robot_joints() {
            q[j.qpos_adr] = rng.random_range(j.range.0..=j.range.1);
        }
        kin.set_qpos(&q);
        let targets: Vec<SiteTarget> = std::iter::once(h.palm)
            .chain(h.digits.iter().map(|d| d.site))
            .map(|s| {
                SiteTarget::position(s, "site", kin.site_position(s))
                    .with_orientation(UnitQuaternion::from_rotation_matrix(&kin.site_rotation(s)))
            })
            .collect();
        let r = solver
            .solve(&targets, JointSelection::All, &initial)
            .unwrap();
        assert!(r.converged, "{:?}", r.sites);
        kin.set_qpos(&r.qpos);
        for t in &targets {
            let e = t.error(&kin);
            assert!(e.position.norm() <= 1e-5 && e.orientation.norm() <= 1e-5);
        }
        for j in h.robot_joints() {
            let v = r.qpos[j.qpos_adr];
            assert!(v >= j.range.0 && v <= j.range.1, "{} = {v}", j.name);
        }
    }
}
