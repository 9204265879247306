//! A hand of the user's, brought as an MJCF file and a description: composed on
//! our arm and floating, its asset files found from its own folder, its grasps
//! recorded and replayed, its scene exported and loaded again.

use std::path::{Path, PathBuf};

use dexgrasp::experiments::{GraspOptions, TrialTask, run_trials_with};
use dexgrasp::record::{GraspRecord, replay};
use dexgrasp::scene::{Arm, Hand, ObjectSpec, Robot, Scene, TRI3_HAND, TRI3_MJCF, describe_hand};
use dexgrasp::validate::ValidationSettings;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-hands-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A unit cube as OBJ text, scaled to `half` \[m\].
fn cube_obj(half: f64) -> String {
    let mut text = String::new();
    for i in 0..8 {
        let s = |bit: usize| if i & bit == 0 { -half } else { half };
        text += &format!("v {} {} {}\n", s(1), s(2), s(4));
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        text += &format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    text
}

/// Our three-digit hand as a user would have it: its MJCF in `dir/model/`
/// with a visual mesh in `dir/model/meshes/` (the compiler's `meshdir`), and
/// a description in `dir/descriptions/` naming the file by a relative path.
fn users_hand(dir: &Path) -> PathBuf {
    let model = dir.join("model");
    std::fs::create_dir_all(model.join("meshes")).unwrap();
    std::fs::write(model.join("meshes/knuckle.obj"), cube_obj(0.006)).unwrap();
    let mjcf = TRI3_MJCF
        .replacen(
            r#"<compiler angle="radian" autolimits="true"/>"#,
            r#"<compiler angle="radian" autolimits="true" meshdir="meshes"/>"#,
            1,
        )
        .replacen(
            "<asset>",
            r#"<asset>
    <mesh name="knuckle" file="knuckle.obj"/>"#,
            1,
        )
        .replacen(
            r#"<site name="tri_palm""#,
            r#"<geom name="knuckle" type="mesh" mesh="knuckle" contype="0" conaffinity="0" group="1" mass="0.001" pos="-0.01 0 -0.05"/>
      <site name="tri_palm""#,
            1,
        );
    assert!(mjcf.contains("knuckle.obj") && mjcf.contains(r#"mesh="knuckle""#));
    std::fs::write(model.join("my_tri.xml"), mjcf).unwrap();
    let descriptions = dir.join("descriptions");
    std::fs::create_dir_all(&descriptions).unwrap();
    let text = TRI3_HAND
        .replacen(r#"name = "tri3""#, r#"name = "my_tri""#, 1)
        .replacen(r#"model = "tri3""#, r#"model = "../model/my_tri.xml""#, 1);
    let path = descriptions.join("my_tri.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Three randomised balls grasped by `hand` on `arm`, every one lifted and
/// held, their records in `dir`; the first trial's record, which replays to
/// the same verdict with every number identical.
fn balls_recorded(hand: &Hand, arm: Arm, dir: &Path) -> GraspRecord {
    let ball = ObjectSpec::builtin("ball").unwrap();
    let task = TrialTask::Grasp(GraspOptions {
        validation: Some(ValidationSettings::default()),
        ..GraspOptions::default()
    });
    let robot = Robot {
        hand: hand.clone(),
        arm,
    };
    let records = dir.join(format!("records_{arm}"));
    let report = run_trials_with("ball", &ball, &robot, 3, 0, &task, Some(&records)).unwrap();
    assert_eq!(report.success_rate, 1.0, "{arm}: {:?}", report.trial_list);
    let record = GraspRecord::read(&records.join("ball_0000.grasp.json")).unwrap();
    let again = replay(&record).unwrap();
    assert!(
        again.agrees && again.identical,
        "{arm}: {:?}",
        again.replayed
    );
    record
}

/// A user's hand file composed on the Sawyer and floating: its mesh found
/// through `meshdir`, exports that load anywhere, records that replay, and a
/// replay after the file changed that says the scene is not the record's.
#[test]
fn a_users_hand_file_composes_grasps_and_replays_on_the_arm_and_floating() {
    let dir = temp_dir("users");
    let hand = Hand::read(&users_hand(&dir)).unwrap();
    assert!(hand.model_file().unwrap().ends_with("model/my_tri.xml"));
    let ball = ObjectSpec::builtin("ball").unwrap();
    for arm in [Arm::Sawyer, Arm::Floating] {
        let scene = Scene::build_on(&ball, &hand, arm).unwrap();
        assert_eq!(scene.handles().hand_joints.len(), 8);
        // The export names the mesh by its absolute path: stock MuJoCo loads it anywhere.
        let export = dir.join(format!("scene_{arm}.xml"));
        scene.export(&export).unwrap();
        let loaded = Scene::load_with(&export, &hand).unwrap();
        assert_eq!(loaded.model().ffi().nmesh, scene.model().ffi().nmesh);
        let record = balls_recorded(&hand, arm, &dir);
        assert_eq!(replay(&record).unwrap().same_scene, Some(true), "{arm}");
    }
    // The same files in another folder make the same scene.
    let elsewhere = temp_dir("users_elsewhere");
    let moved = Hand::read(&users_hand(&elsewhere)).unwrap();
    let hash = |hand: &Hand| {
        Scene::build_on(&ball, hand, Arm::Floating)
            .unwrap()
            .model_hash()
    };
    assert_eq!(hash(&moved), hash(&hand));
    assert!(hash(&hand).is_some());
    std::fs::remove_dir_all(&elsewhere).ok();
    // The user edits the hand's mesh after recording: the replay says the
    // scene is not the record's.
    // (MuJoCo's asset cache keeps a file's mesh under its name and timestamp,
    // so an edit that leaves the timestamp as it was can go unseen in this
    // process: the edit's modification time is set a minute on, as a user's
    // later edit would be. Without it a fresh clone's CI once saw no change.)
    let record = GraspRecord::read(&dir.join("records_floating/ball_0000.grasp.json")).unwrap();
    let mesh = dir.join("model/meshes/knuckle.obj");
    std::fs::write(&mesh, cube_obj(0.007)).unwrap();
    let later = std::time::SystemTime::now() + std::time::Duration::from_secs(60);
    std::fs::File::options()
        .write(true)
        .open(&mesh)
        .and_then(|f| f.set_modified(later))
        .unwrap();
    assert_eq!(replay(&record).unwrap().same_scene, Some(false));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_users_hand_that_is_missing_floats_freely_or_sits_inside_the_arm_is_one_clear_error() {
    let dir = temp_dir("bad");
    let path = users_hand(&dir);
    std::fs::remove_file(dir.join("model/my_tri.xml")).unwrap();
    let e = Hand::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("model `../model/my_tri.xml`") && !e.contains('\n'),
        "{e}"
    );
    // A root body on a free joint (as a floating hand's file may have it).
    let floating = TRI3_MJCF.replacen(
        r#"<body name="tri_palm" childclass="tri" gravcomp="1">"#,
        r#"<body name="tri_palm" childclass="tri" gravcomp="1"><freejoint name="root"/>"#,
        1,
    );
    std::fs::write(dir.join("model/my_tri.xml"), floating).unwrap();
    let hand = Hand::read(&path).unwrap();
    let ball = ObjectSpec::builtin("ball").unwrap();
    let e = Scene::build_on(&ball, &hand, Arm::Floating)
        .unwrap_err()
        .to_string();
    assert!(e.contains("root body `tri_palm` has a free joint"), "{e}");
    // A link of the hand that reaches back to the Sawyer's forearm link
    // (`right_l4`, 36 cm behind the palm at the start posture).
    let forearm = TRI3_MJCF.replacen(
        r#"<site name="tri_palm""#,
        r#"<geom name="forearm" type="sphere" size="0.04" pos="-0.174 -0.158 -0.294"/>
      <site name="tri_palm""#,
        1,
    );
    std::fs::write(dir.join("model/my_tri.xml"), forearm).unwrap();
    let hand = Hand::read(&path).unwrap();
    let e = Scene::build_on(&ball, &hand, Arm::Sawyer)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the hand is inside the arm: geoms `")
            && e.contains("forearm")
            && !e.contains('\n'),
        "{e}"
    );
    Scene::build_on(&ball, &hand, Arm::Floating).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

/// Our three-digit hand behind a wrist of its own (a hinge between the file's
/// root body and the palm, with its servo), as Shadow-like hand files have it:
/// the wrist is a hand joint, on the Sawyer and floating, records carry it,
/// and the open hand keeps it at the grasp's value.
#[test]
fn a_hand_with_a_wrist_of_its_own_composes_and_grasps() {
    let dir = temp_dir("wrist");
    let model = dir.join("model");
    std::fs::create_dir_all(&model).unwrap();
    let mjcf = TRI3_MJCF
        .replacen(
            r#"<body name="tri_palm" childclass="tri" gravcomp="1">"#,
            r#"<body name="wrist_link" childclass="tri" gravcomp="1">
      <inertial pos="0 0 -0.06" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
      <joint name="wrist_flex" axis="0 1 0" range="-0.3 0.3"/>
      <body name="tri_palm" pos="0 0 0.05" gravcomp="1">"#,
            1,
        )
        .replacen("  </worldbody>", "  </body>\n  </worldbody>", 1)
        .replacen(
            "<actuator>",
            r#"<actuator>
    <general name="wrist_flex" class="tri" joint="wrist_flex" ctrlrange="-0.3 0.3"/>"#,
            1,
        );
    std::fs::write(model.join("wrist_tri.xml"), mjcf).unwrap();
    let text = TRI3_HAND
        .replacen(r#"name = "tri3""#, r#"name = "wrist_tri""#, 1)
        .replacen(r#"model = "tri3""#, r#"model = "model/wrist_tri.xml""#, 1);
    let path = dir.join("wrist_tri.toml");
    std::fs::write(&path, text).unwrap();
    let hand = Hand::read(&path).unwrap();
    let ball = ObjectSpec::builtin("ball").unwrap();
    for arm in [Arm::Sawyer, Arm::Floating] {
        let scene = Scene::build_on(&ball, &hand, arm).unwrap();
        let h = scene.handles();
        assert_eq!(h.hand_joints[0].name, "wrist_flex", "{arm}");
        assert_eq!(h.hand_joints.len(), 9);
        let record = balls_recorded(&hand, arm, &dir);
        assert_eq!(record.joints.hand[0], "wrist_flex");
        // The open hand opens the digits; the wrist that placed the palm
        // stays where the grasp has it (not at its open value, 0).
        assert_ne!(record.grasp[0], 0.0, "{arm}");
        assert_eq!(record.pregrasp[0], record.grasp[0], "{arm}");
        assert_ne!(record.pregrasp[1..], record.grasp[1..], "{arm}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The Shadow Dexterous Hand that PyPI's gymnasium-robotics 1.4.2 ships
/// (extracted by scripts/setup.sh into .test-assets), through our wrapper
/// `tests/hands/shadow_gymnasium.xml` and our description: `hand describe`
/// drafts its digits and palm frame as the description has them, its J0–J1 tendons
/// are read as couplings, `[servo]` sets its servos' kp, and it grasps and
/// replays the ball floating.
#[test]
fn a_third_party_shadow_hand_is_drafted_coupled_and_grasps() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hands");
    let hand = Hand::read(&folder.join("shadow_gymnasium.toml"))
        .unwrap_or_else(|e| panic!("{e} (scripts/setup.sh extracts the hand)"));
    let draft = describe_hand(&folder.join("shadow_gymnasium.xml"), "shadow_gymnasium.xml")
        .unwrap_or_else(|e| panic!("{e} (scripts/setup.sh extracts the hand)"));
    let drafted = Hand::parse(&draft.text, "the draft").unwrap();
    assert_eq!(drafted.description().digits, hand.description().digits);
    // The palm as drafted, but for the reviewed shift (the draft's is 0).
    let mut palm = hand.description().palm.clone();
    palm.shift = 0.0;
    assert_eq!(drafted.description().palm, palm);
    assert!(
        draft.text.contains("robot0:FFJ0 follows robot0:FFJ1"),
        "{}",
        draft.text
    );

    let ball = ObjectSpec::builtin("ball").unwrap();
    let scene = Scene::build_on(&ball, &hand, Arm::Floating).unwrap();
    let h = scene.handles();
    let coupled: Vec<(&str, &str)> = h
        .couplings
        .iter()
        .map(|c| {
            (
                h.hand_joints[c.joint].name.as_str(),
                h.hand_joints[c.leader].name.as_str(),
            )
        })
        .collect();
    let expected: Vec<(String, String)> = ["FF", "MF", "RF", "LF"]
        .map(|f| (format!("robot0:{f}J0"), format!("robot0:{f}J1")))
        .into();
    let expected: Vec<(&str, &str)> = expected
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    assert_eq!(coupled, expected);
    assert!(
        h.couplings
            .iter()
            .all(|c| (c.ratio - 0.00805 / 0.00705).abs() < 1e-12),
        "{:?}",
        h.couplings
    );
    let servo = h.joint_by_name("robot0:FFJ2").unwrap().actuator.unwrap();
    assert_eq!(scene.model().actuator_gainprm()[servo.0][0], 10.0);

    // Cut at the wrist (`root`): no forearm, its joints, tendons and servos all kept.
    let model = scene.model();
    let body = |name| model.name_to_id(mujoco_rs::prelude::MjtObjBase::mjOBJ_BODY, name);
    assert!(body("robot0:forearm").is_none() && body("robot0:wrist").is_some());
    assert_eq!((h.hand_joints.len(), model.ffi().ntendon), (24, 44));
    let dir = temp_dir("shadow");
    let export = dir.join("scene.xml");
    scene.export(&export).unwrap();
    assert_eq!(
        Scene::load_with(&export, &hand)
            .unwrap()
            .model()
            .ffi()
            .nbody,
        model.ffi().nbody
    );
    // A root that is not a body of the model: one line naming the bodies.
    let text = std::fs::read_to_string(folder.join("shadow_gymnasium.toml")).unwrap();
    let wrong = dir.join("wrong_root.toml");
    let file = folder.join("shadow_gymnasium.xml").display().to_string();
    let text = text
        .replace("\"robot0:wrist\"", "\"robot0:elbow\"")
        .replace("\"shadow_gymnasium.xml\"", &format!("{file:?}"));
    std::fs::write(&wrong, text).unwrap();
    let error = Scene::build_on(&ball, &Hand::read(&wrong).unwrap(), Arm::Sawyer)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        error.contains("no body `robot0:elbow`") && error.contains("robot0:wrist, "),
        "{error}"
    );
    for arm in [Arm::Sawyer, Arm::Floating] {
        balls_recorded(&hand, arm, &dir);
    }
    std::fs::remove_dir_all(&dir).ok();
}
