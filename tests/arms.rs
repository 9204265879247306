//! Arms from descriptions: our fr7, a user's arm from its own MJCF file, and
//! one clear line for each kind of bad arm.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::recorded_trials;
use dexgrasp::scene::{ARM_MODELS, Arm, Hand, ObjectSpec, Scene, SceneSource};

/// Our Allegro on our fr7: randomised balls are lifted and held, and a record
/// names the arm (its description whole) and replays the same.
#[test]
fn the_allegro_on_our_fr7_grasps_randomised_balls() {
    let arm: Arm = "fr7".parse().unwrap();
    let record = recorded_trials(Hand::allegro().unwrap(), arm, &["ball"], 4);
    let names: Vec<String> = (1..=7).map(|k| format!("fr7_j{k}")).collect();
    assert_eq!(record.joints.arm, names);
    let SceneSource::Composed { arm: recorded, .. } = &record.scene else {
        panic!("a composed scene: {:?}", record.scene);
    };
    assert_eq!(*recorded, arm);
    let json = serde_json::to_value(&record).unwrap();
    assert_eq!(json["scene"]["arm"]["name"], "fr7");
}

/// A folder with a user's arm: our fr7's MJCF as the user's own file, its
/// servos in an `<include>`d file, a keyframe of its own and a pose of its
/// root, described with the hand mounted on a body and the joints listed.
fn user_arm(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-arms-{name}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    let (_, mjcf) = ARM_MODELS[0];
    let (a, b) = (
        mjcf.find("  <actuator>").unwrap(),
        mjcf.find("</actuator>").unwrap() + "</actuator>".len(),
    );
    let servos = format!("<mujoco>\n{}\n</mujoco>\n", &mjcf[a..b]);
    std::fs::write(dir.join("parts/servos.xml"), servos).unwrap();
    let arm = format!(
        "{}  <include file=\"parts/servos.xml\"/>\n  <keyframe><key name=\"home\" qpos=\"0 -0.8 0 -2.4 0 1.6 0.8\"/></keyframe>{}",
        &mjcf[..a],
        &mjcf[b..]
    )
    .replace("<body name=\"fr7_link0\"", "<body name=\"fr7_link0\" pos=\"1 2 3\"");
    std::fs::write(dir.join("my_arm.xml"), arm).unwrap();
    let joints: Vec<String> = (1..=7).map(|k| format!("\"fr7_j{k}\"")).collect();
    let description = format!(
        r#"name = "my_arm"
model = "my_arm.xml"
joints = [{}]
[base]
pos = [0.45, -0.2, 0.91]
[mount]
body = "fr7_link7"
pos = [0.05, 0.0, 0.142]
quat = [0.0, 0.7071068, 0.0, 0.7071068]
"#,
        joints.join(", ")
    );
    std::fs::write(dir.join("my_arm.toml"), description).unwrap();
    dir
}

/// A user's arm from its own file (includes, a body mount, its keyframe and
/// root pose dropped) carries our three-digit hand: randomised balls are
/// lifted and held, and a record, which keeps the description and the file,
/// replays the same.
#[test]
fn a_users_arm_from_its_file_grasps_and_replays() {
    let dir = user_arm("file");
    let arm: Arm = dir
        .join("my_arm.toml")
        .display()
        .to_string()
        .parse()
        .unwrap();
    let ball = ObjectSpec::builtin("ball").unwrap();
    let scene = Scene::build_on(&ball, &Hand::allegro().unwrap(), arm).unwrap();
    assert_eq!(scene.arm(), Some(arm));
    assert_eq!(scene.handles().arm_joints.len(), 7);
    let record = recorded_trials(Hand::builtin("tri3").unwrap(), arm, &["ball"], 2);
    let json = serde_json::to_value(&record).unwrap();
    let file = std::fs::canonicalize(dir.join("my_arm.xml")).unwrap();
    assert_eq!(
        json["scene"]["arm"]["model_file"],
        file.display().to_string()
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn dexgrasp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `scene --arm FILE` with the user's description edited by `edit` fails
/// with exit code 1 and one `error:` line containing `needle`.
fn refused(dir: &Path, edit: impl Fn(String) -> String, needle: &str) {
    let text = std::fs::read_to_string(dir.join("my_arm.toml")).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, edit(text)).unwrap();
    common::assert_one_line_error(
        &dexgrasp(&["scene", "--arm", bad.to_str().unwrap()]),
        needle,
    );
}

/// Each kind of bad arm is one line, exit 1: an unknown name (listing the
/// valid ones), a mount site, body or joint the model does not have, the hand
/// mounted inside the arm, an arm without servos, a start our IK cannot reach.
#[test]
fn bad_arms_are_one_clear_line_each() {
    let out = dexgrasp(&["scene", "--arm", "franka"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim(),
        "error: unknown arm `franka` (valid: sawyer, floating, fr7, or an arm description FILE.toml)"
    );
    let dir = user_arm("bad");
    let cases: [(&dyn Fn(String) -> String, &str); 6] = [
        (
            &|t| t.replace("body = \"fr7_link7\"", "site = \"flange\""),
            "mount.site: no site `flange` in the model (valid: fr7_flange)",
        ),
        (
            &|t| t.replace("body = \"fr7_link7\"", "body = \"link7\""),
            "mount.body: no body `link7` in the model",
        ),
        (
            &|t| t.replace("\"fr7_j7\"]", "\"fr7_j8\"]"),
            "joints: no joint `fr7_j8` in the model (valid: fr7_j1,",
        ),
        (
            &|t| t.replace("pos = [0.05, 0.0, 0.142]", "pos = [0.0, 0.0, 0.0]"),
            "at its mount the hand is inside the arm",
        ),
        (
            &|t| t.replace("pos = [0.45, -0.2, 0.91]", "pos = [3.0, 3.0, 0.91]"),
            "our IK cannot reach the start",
        ),
        (
            &|t| t.replace("my_arm.xml", "no_servos.xml"),
            "no position servo on arm joint(s) fr7_j1, fr7_j2, fr7_j3, fr7_j4, fr7_j5, fr7_j6, fr7_j7",
        ),
    ];
    let arm = std::fs::read_to_string(dir.join("my_arm.xml")).unwrap();
    let without = arm.replace("<include file=\"parts/servos.xml\"/>", "");
    std::fs::write(dir.join("no_servos.xml"), without).unwrap();
    for (edit, needle) in cases {
        refused(&dir, edit, needle);
    }
    std::fs::remove_dir_all(&dir).ok();
}
