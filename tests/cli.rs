//! The command line as a new user meets it: outputs, and one-line errors for bad input.

mod common;
use common::assert_one_line_error;

use std::path::PathBuf;
use std::process::{Command, Output};

fn dexgrasp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs `dexgrasp args…`, which must succeed, and parses its JSON output.
fn json_of(args: &[&str]) -> serde_json::Value {
    let out = dexgrasp(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn scene_exports_and_the_export_loads_again() {
    let dir = temp_dir("export");
    let xml = dir.join("scene.xml");
    let summary = json_of(&[
        "scene",
        "--object",
        "cube",
        "--export",
        xml.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(summary["arm_joints"].as_array().unwrap().len(), 7);
    assert_eq!(summary["hand_joints"].as_array().unwrap().len(), 16);
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(
        text.contains(r#"<key name="start""#),
        "keyframe in the export"
    );
    let reloaded = json_of(&["scene", "--model", xml.to_str().unwrap(), "--json"]);
    assert_eq!(summary["nq"], reloaded["nq"]);
    for i in 0..3 {
        let (a, b) = (
            summary["palm"][i].as_f64().unwrap(),
            reloaded["palm"][i].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-6, "palm moved on reload: {a} vs {b}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_gives_one_line_errors() {
    let dir = temp_dir("bad");
    assert_one_line_error(
        &dexgrasp(&["scene", "--object", "teapot"]),
        "unknown object `teapot`",
    );
    assert_one_line_error(
        &dexgrasp(&["scene", "--mass", "-1"]),
        "kg is outside (0, 100] kg",
    );
    assert_one_line_error(&dexgrasp(&["scene", "--friction", "NaN"]), "friction");
    assert_one_line_error(
        &dexgrasp(&["scene", "--pose", "1,2"]),
        "--pose takes 3 numbers",
    );
    // A cube put 14 cm into the table, which MuJoCo would shoot out.
    assert_one_line_error(
        &dexgrasp(&["grasp", "--object", "cube", "--pose", "1.0,-0.2,0.8"]),
        "the object as placed overlaps `table` by 140.0 mm",
    );
    let usage = dexgrasp(&["scene", "--no-such-flag"]);
    assert_eq!(usage.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&usage.stderr)
            .trim()
            .lines()
            .count(),
        1
    );
    let broken = dir.join("broken.xml");
    std::fs::write(&broken, "<mujoco><worldbody>").unwrap();
    assert_one_line_error(
        &dexgrasp(&["scene", "--model", broken.to_str().unwrap()]),
        "broken.xml",
    );
    let nosites = dir.join("nosites.xml");
    std::fs::write(
        &nosites,
        r#"<mujoco><worldbody><site name="palm"/></worldbody></mujoco>"#,
    )
    .unwrap();
    assert_one_line_error(
        &dexgrasp(&["scene", "--model", nosites.to_str().unwrap()]),
        "ff_tip",
    );
    assert_one_line_error(
        &dexgrasp(&["scene", "--model", "/nonexistent/x.xml"]),
        "/nonexistent/x.xml",
    );
    assert_one_line_error(
        &dexgrasp(&["scene", "--export", "/nonexistent/dir/s.xml"]),
        "/nonexistent/dir/s.xml",
    );
    let qpos = dir.join("q.json");
    std::fs::write(&qpos, r#"{"right_j0": "a lot"}"#).unwrap();
    let png = dir.join("x.png");
    let png = png.to_str().unwrap();
    assert_one_line_error(
        &dexgrasp(&["render", "--out", png, "--qpos", qpos.to_str().unwrap()]),
        "joint values",
    );
    std::fs::write(&qpos, r#"{"wrist": 0.1}"#).unwrap();
    assert_one_line_error(
        &dexgrasp(&["render", "--out", png, "--qpos", qpos.to_str().unwrap()]),
        "unknown joint `wrist`",
    );
    assert_one_line_error(
        &dexgrasp(&["render", "--out", png, "--camera", "drone"]),
        "unknown camera `drone`",
    );
    assert_one_line_error(
        &dexgrasp(&["render", "--out", "/nonexistent/dir/x.png"]),
        "/nonexistent/dir/x.png",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_writes_a_picture_with_joint_values() {
    let dir = temp_dir("render");
    let qpos = dir.join("q.json");
    std::fs::write(
        &qpos,
        r#"{"ff_j1": 0.8, "mf_j1": 0.8, "object": [1.0, -0.1, 0.95, 1, 0, 0, 0]}"#,
    )
    .unwrap();
    let png = dir.join("side.png");
    let out = dexgrasp(&[
        "render",
        "--object",
        "ball",
        "--camera",
        "side",
        "--out",
        png.to_str().unwrap(),
        "--qpos",
        qpos.to_str().unwrap(),
        "--width",
        "320",
        "--height",
        "240",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // Width and height from the IHDR chunk.
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 320);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 240);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn demo_writes_the_report() {
    let dir = temp_dir("demo");
    let out = dexgrasp(&["demo", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("| ball |") && report.contains("| cube |"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("demo.json")).unwrap()).unwrap();
    for o in summary["objects"].as_array().unwrap() {
        assert!(o["hold"]["palm_drift_max"].as_f64().unwrap() < 0.005);
        for p in o["pictures"].as_array().unwrap() {
            assert!(dir.join(p.as_str().unwrap()).exists());
        }
    }
    assert!(dir.join("scene_ball.xml").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ik_solves_lists_and_rejects_bad_targets() {
    let dir = temp_dir("ik");
    let file = dir.join("t.json");
    let path = file.to_str().unwrap();
    let one = r#"{"sites": [{"name": "palm", "position": [1.0, -0.2, 1.09], "quaternion": [0.7071, 0, 0.7071, 0]}]}"#;
    std::fs::write(&file, one).unwrap();
    let out = dexgrasp(&["ik", "--targets", path, "--joints", "arm", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["converged"], true);
    assert!(r["solve_ms"].as_f64().unwrap() > 0.0);
    assert!(r["sites"][0]["position_error"].as_f64().unwrap() < 1e-5);
    assert!(r["joints"]["right_j0"].is_number());
    std::fs::write(&file, format!("[{one}, {one}]")).unwrap();
    let out = dexgrasp(&["ik", "--targets", path, "--joints", "arm", "--json"]);
    let list: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(list.as_array().unwrap().len(), 2);

    let cases = [
        (
            r#"{"sites": [{"name": "nose", "position": [1, 0, 1]}]}"#,
            "unknown site `nose`",
        ),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, 1], "quaternion": [1, 1, 0, 0]}]}"#,
            "not a unit quaternion",
        ),
        (r#"{"sites": []}"#, "no targets"),
        ("[]", "no targets"),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, NaN]}]}"#,
            "expected",
        ),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, 1e999]}]}"#,
            "number out of range",
        ),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0]}]}"#,
            "expected",
        ),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, 1], "position_weight": -1}]}"#,
            "weights must be",
        ),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, 1]}], "initial": {"elbow": 1}}"#,
            "unknown joint `elbow`",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(&file, text).unwrap();
        assert_one_line_error(&dexgrasp(&["ik", "--targets", path]), needle);
    }
    assert_one_line_error(
        &dexgrasp(&["ik", "--targets", path, "--joints", "legs"]),
        "unknown joint selection",
    );
    assert_one_line_error(
        &dexgrasp(&["ik", "--targets", "/nonexistent.json"]),
        "/nonexistent.json",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn quality_reports_metrics_and_rejects_bad_contacts() {
    let dir = temp_dir("quality");
    let file = dir.join("c.json");
    let path = file.to_str().unwrap();
    // Three frictional contacts 120° apart on a sphere's equator.
    std::fs::write(
        &file,
        r#"{"mu": 0.5, "contacts": [
        {"position": [0.05, 0, 0], "normal": [-1, 0, 0]},
        {"position": [-0.025, 0.0433, 0], "normal": [0.5, -0.866, 0]},
        {"position": [-0.025, -0.0433, 0], "normal": [0.5, 0.866, 0]}]}"#,
    )
    .unwrap();
    let r = json_of(&["quality", "--contacts", path, "--json"]);
    assert_eq!(r["rank"], 6);
    assert_eq!(r["force_closure"], true);
    assert!(r["q_minus"].as_f64().unwrap() < 0.0 && r["epsilon"].as_f64().unwrap() > 0.0);
    let cases = [
        (r#"{"contacts": []}"#, "no contacts"),
        (
            r#"{"contacts": [{"position": [0,0,0], "normal": [0,0,0]}]}"#,
            "normal",
        ),
        (
            r#"{"mu": -1, "contacts": [{"position": [0,0,0], "normal": [1,0,0]}]}"#,
            "-1",
        ),
        (
            r#"{"mu": 0.5, "cone_edges": 2, "contacts": [{"position": [0,0,0], "normal": [1,0,0]}]}"#,
            "edges",
        ),
        (
            r#"{"contacts": [{"position": [0,0], "normal": [1,0,0]}]}"#,
            "c.json",
        ),
        ("not json", "c.json"),
    ];
    for (text, needle) in cases {
        std::fs::write(&file, text).unwrap();
        assert_one_line_error(&dexgrasp(&["quality", "--contacts", path]), needle);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn grasp_synthesises_validates_and_writes_its_files() {
    let dir = temp_dir("grasp");
    let r = json_of(&[
        "grasp",
        "--object",
        "ball",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(r["success"], true, "{}", r["synthesis"]["reason"]);
    assert!(r["q_minus"].as_f64().unwrap() < 0.0);
    assert!(r["q_plus"].as_f64().unwrap() < 1e-5 && r["epsilon"].as_f64().unwrap() > 0.0);
    assert_eq!(r["disturbance_passed"], 6);
    assert!(r["synthesis_ms"].as_f64().unwrap() > 0.0);
    assert!(r["total_ms"].as_f64().unwrap() >= r["synthesis_ms"].as_f64().unwrap());
    assert!(!r["loss_history"].as_array().unwrap().is_empty());
    assert!(r["object_trajectory"].as_array().unwrap().len() > 10);
    for f in r["files"].as_array().unwrap() {
        assert!(dir.join(f.as_str().unwrap()).exists(), "{f}");
    }
    for f in [
        "ball_scene.xml",
        "ball_final_state.json",
        "ball_lift.gif",
        "ball_loss.png",
        "ball_grasp_front.png",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ball_final_state.json")).unwrap())
            .unwrap();
    assert_eq!(state["format"], "dexgrasp-state");
    let z = state["qpos"]["object"][2].as_f64().unwrap();
    let object_speed = state["qvel"]["object"].as_array().unwrap();
    assert_eq!(object_speed.len(), 6, "a free joint's 6 velocities");
    assert_eq!(
        state["arrays"]["ctrl"].as_array().unwrap().len(),
        state["ctrl"].as_object().unwrap().len()
    );
    assert!(z > 0.95 + 0.15, "the object ends lifted, z = {z}");
    // The final state loads back into the exported scene.
    let png = dir.join("end.png");
    let again = dexgrasp(&[
        "render",
        "--model",
        dir.join("ball_scene.xml").to_str().unwrap(),
        "--qpos",
        dir.join("ball_final_state.json").to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn grasp_failures_are_honest_and_bad_input_is_rejected() {
    let out = dexgrasp(&[
        "grasp",
        "--object",
        "sphere:r=0.3",
        "--json",
        "--no-validate",
    ]);
    assert!(out.status.success());
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["success"], false);
    assert!(r["synthesis"]["reason"].as_str().unwrap().len() > 10);
    assert!(r["validation"].is_null());
    assert_one_line_error(&dexgrasp(&["grasp", "--height", "NaN"]), "height");
    assert_one_line_error(&dexgrasp(&["grasp", "--height", "-0.1"]), "height");
    assert_one_line_error(
        &dexgrasp(&["grasp", "--object", "teapot"]),
        "unknown object",
    );
    assert_one_line_error(&dexgrasp(&["grasp", "--object", "sphere:r=-1"]), "positive");
    assert_one_line_error(&dexgrasp(&["grasp", "--out", "/proc/nope"]), "/proc/nope");
    for bad in [
        "up",
        "1,0,0",
        "0,0,0,1,0,0",
        "1,0,0,-2,0,0",
        "1,0,0,0,NaN,0",
    ] {
        assert_one_line_error(&dexgrasp(&["grasp", "--approach", bad]), "--approach");
    }
    assert_one_line_error(
        &dexgrasp(&["bench", "grasp", "--trials", "1", "--approach", "sideways"]),
        "--approach",
    );
}

#[test]
fn grasp_takes_the_approach_it_is_given() {
    for (approach, normal) in [
        ("top", [0.0, 0.0, -1.0]),
        ("0,-1,0,1,0,0", [0.0, -1.0, 0.0]),
    ] {
        let r = json_of(&[
            "grasp",
            "--object",
            "cylinder:r=0.03,h=0.12",
            "--approach",
            approach,
            "--no-validate",
            "--json",
        ]);
        let got: Vec<f64> = r["synthesis"]["pregrasp"]["palm_normal"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        for (g, n) in got.iter().zip(normal) {
            assert!((g - n).abs() < 1e-9, "{approach}: palm normal {got:?}");
        }
    }
}

#[test]
fn mjcf_objects_compose_export_and_reload() {
    let dir = temp_dir("mjcf");
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/hex_prism.xml");
    let xml = dir.join("scene.xml");
    let summary = json_of(&[
        "scene",
        "--object",
        &format!("mjcf:{example}"),
        "--export",
        xml.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(summary["object"], "hex_prism");
    let z = summary["object_position"][2].as_f64().unwrap();
    assert!(
        (z - 0.945).abs() < 1e-6,
        "the prism stands on the table: {z}"
    );
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(
        text.contains("vertex="),
        "the mesh is inlined in the export"
    );
    // The export is self-contained: it loads from another folder.
    let moved = dir.join("elsewhere");
    std::fs::create_dir_all(&moved).unwrap();
    std::fs::copy(&xml, moved.join("scene.xml")).unwrap();
    let reloaded = json_of(&[
        "scene",
        "--model",
        moved.join("scene.xml").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(summary["nq"], reloaded["nq"]);
    assert_eq!(summary["ngeom"], reloaded["ngeom"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_mjcf_objects_give_one_line_errors() {
    let dir = temp_dir("mjcf-bad");
    let write = |name: &str, worldbody: &str| {
        let path = dir.join(name);
        std::fs::write(
            &path,
            format!("<mujoco><worldbody>{worldbody}</worldbody></mujoco>"),
        )
        .unwrap();
        format!("mjcf:{}", path.display())
    };
    let hinged = write(
        "hinged.xml",
        r#"<body><geom size="0.04"/><body name="lid"><joint type="hinge"/><geom size="0.02"/></body></body>"#,
    );
    assert_one_line_error(
        &dexgrasp(&["scene", "--object", &hinged]),
        "body `lid` has 1 joint(s) (hinge)",
    );
    let broken = dir.join("broken.xml");
    std::fs::write(&broken, "<mujoco><worldbody><body>").unwrap();
    let broken = format!("mjcf:{}", broken.display());
    assert_one_line_error(&dexgrasp(&["scene", "--object", &broken]), "broken.xml");
    assert_one_line_error(
        &dexgrasp(&["grasp", "--object", "mjcf:/nonexistent/object.xml"]),
        "/nonexistent/object.xml",
    );
    let big = write(
        "big.xml",
        r#"<body><geom type="box" size="2 0.1 0.1"/></body>"#,
    );
    assert_one_line_error(&dexgrasp(&["scene", "--object", &big]), "more than 1 m");
    let ok = write("ok.xml", r#"<body><geom size="0.04"/></body>"#);
    assert_one_line_error(
        &dexgrasp(&["scene", "--object", &ok, "--mass", "0"]),
        "kg is outside (0, 100] kg",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn grasp_synthesises_a_ball_read_from_mjcf() {
    let dir = temp_dir("mjcf-grasp");
    let path = dir.join("pebble.xml");
    std::fs::write(
        &path,
        r#"<mujoco><worldbody><body name="pebble"><freejoint/>
           <geom type="sphere" size="0.05" mass="0.1" friction="1"/></body></worldbody></mujoco>"#,
    )
    .unwrap();
    let r = json_of(&[
        "grasp",
        "--object",
        &format!("mjcf:{}", path.display()),
        "--no-validate",
        "--json",
    ]);
    assert_eq!(r["success"], true, "{}", r["synthesis"]["reason"]);
    std::fs::remove_dir_all(&dir).ok();
}

/// A pose with negative coordinates is one comma-separated value, so a flag after it
/// stays a flag.
#[test]
fn a_negative_pose_is_followed_by_more_flags() {
    let summary = json_of(&["scene", "--pose", "1.0,-0.25,0.95", "--json"]);
    assert_eq!(summary["object_position"][1].as_f64(), Some(-0.25));
}

#[test]
fn bench_ik_solves_from_the_start_posture_with_the_solvers_defaults() {
    let r = json_of(&["bench", "ik", "--n", "5", "--seed", "2", "--json"]);
    let problems = r["start_posture_problems"].as_array().unwrap();
    assert_eq!(problems.len(), 3);
    for p in problems {
        assert_eq!(p["start"], "start_posture");
        assert_eq!(p["verification_failures"], 0);
        assert_eq!(p["limit_violations"], 0);
    }
    assert_eq!(r["start_posture_restarts"], 50, "the solver's default");
    let once = json_of(&["bench", "ik", "--n", "5", "--restarts", "0", "--json"]);
    assert_eq!(once["start_posture_restarts"], 0);
    for p in once["start_posture_problems"].as_array().unwrap() {
        assert_eq!(p["mean_restarts"], 0.0);
    }
    let dir = temp_dir("ik-budget");
    let file = dir.join("t.json");
    std::fs::write(
        &file,
        r#"{"sites": [{"name": "palm", "position": [1.0, -0.2, 1.09]}]}"#,
    )
    .unwrap();
    let path = file.to_str().unwrap();
    assert_one_line_error(
        &dexgrasp(&["ik", "--targets", path, "--budget-ms", "0"]),
        "--budget-ms must be finite and positive",
    );
    let r = json_of(&["ik", "--targets", path, "--budget-ms", "50", "--json"]);
    assert_eq!(r["converged"], true);
}

/// Runs `dexgrasp args…`, which must fail within `seconds` with one `error:` line holding
/// `needle`.
fn assert_quick_error(args: &[&str], needle: &str, seconds: u64) {
    let start = std::time::Instant::now();
    let out = dexgrasp(args);
    assert!(
        start.elapsed().as_secs() < seconds,
        "{args:?} took {:?}",
        start.elapsed()
    );
    assert_one_line_error(&out, needle);
}

#[test]
#[cfg(unix)]
fn endless_inputs_are_capped() {
    let zero = "/dev/zero";
    let cases: [(&[&str], &str); 6] = [
        (
            &["ik", "--targets", zero],
            "/dev/zero: larger than the 16 MiB allowed for a JSON file",
        ),
        (
            &["render", "--out", "/tmp/never.png", "--qpos", zero],
            "larger than the 16 MiB allowed for a JSON file",
        ),
        (
            &["scene", "--model", zero],
            "/dev/zero: is not a regular file",
        ),
        (
            &["scene", "--object", "mesh:/dev/zero"],
            "larger than the 64 MiB allowed for a mesh file",
        ),
        (
            &["quality", "--contacts", zero],
            "larger than the 16 MiB allowed for a JSON file",
        ),
        (
            &["scene", "--object", "mjcf:/dev/zero"],
            "/dev/zero: is not a regular file",
        ),
    ];
    for (args, needle) in cases {
        assert_quick_error(args, needle, 20);
    }
    assert_quick_error(&["quality", "--contacts", "/tmp"], "is a folder", 20);
}

#[test]
fn numeric_flags_are_bounded() {
    let cases: [(&[&str], &str); 10] = [
        (
            &["grasp", "--height", "1e9"],
            "--height = 1000000000 is outside [0, 1]",
        ),
        (&["grasp", "--height", "nan"], "height must be finite"),
        (
            &["place", "--palm-shift", "inf"],
            "--palm-shift = inf is outside",
        ),
        (
            &["scene", "--pose", "nan,0,1"],
            "object position x = NaN is outside",
        ),
        (
            &["scene", "--pose", "1,0,1,inf,0,0,0"],
            "object quaternion must be finite",
        ),
        (
            &["scene", "--mass", "1e9"],
            "mass = 1000000000 kg is outside (0, 100] kg",
        ),
        (
            &["scene", "--friction", "nan"],
            "friction = NaN is outside [0, 10]",
        ),
        (
            &["sweep", "--heights", "0.12,inf"],
            "--heights: inf is outside (0, 1] m",
        ),
        (
            &["bench", "ik", "--n", "100000000"],
            "--n = 100000000 is outside [1, 100000]",
        ),
        (
            &["bench", "grasp", "--trials", "10000000"],
            "--trials = 10000000 is outside [1, 10000]",
        ),
    ];
    for (args, needle) in cases {
        assert_quick_error(args, needle, 20);
    }
}

#[test]
fn a_model_with_a_bad_timestep_is_rejected_at_load() {
    let dir = temp_dir("timestep");
    let scene = dir.join("scene.xml");
    json_of(&["scene", "--export", scene.to_str().unwrap(), "--json"]);
    let text = std::fs::read_to_string(&scene).unwrap();
    // (A NaN is refused too, after a MuJoCo warning line about the NaN in the XML.)
    for bad in ["0", "-0.002", "1e-9", "1e9"] {
        let file = dir.join(format!("ts_{bad}.xml"));
        let changed = regex_free_timestep(&text, bad);
        assert_ne!(changed, text);
        std::fs::write(&file, changed).unwrap();
        let path = file.to_str().unwrap();
        assert_quick_error(
            &["grasp", "--model", path, "--no-validate"],
            "s is outside [0.0001, 0.05] s",
            20,
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `text` with its `<option timestep="…"` set to `value`.
fn regex_free_timestep(text: &str, value: &str) -> String {
    let key = "timestep=\"";
    let start = text.find(key).expect("the export names its timestep") + key.len();
    let end = start + text[start..].find('"').unwrap();
    format!("{}{value}{}", &text[..start], &text[end..])
}

#[test]
fn hostile_contacts_end_quickly_with_the_right_answer_or_an_error() {
    let dir = temp_dir("hostile-quality");
    let run = |name: &str, json: &str| {
        let file = dir.join(name);
        std::fs::write(&file, json).unwrap();
        dexgrasp(&["quality", "--contacts", file.to_str().unwrap(), "--json"])
    };
    // Normals of length 1e308 are directions like any other: four opposing contacts.
    let square = |s: &str| {
        format!(
            r#"{{"mu": 0.5, "contacts": [
            {{"position": [0.05, 0, 0], "normal": [-{s}, 0, 0]}},
            {{"position": [-0.05, 0, 0], "normal": [{s}, 0, 0]}},
            {{"position": [0, 0.05, 0], "normal": [0, -{s}, 0]}},
            {{"position": [0, -0.05, 0], "normal": [0, {s}, 0]}}]}}"#
        )
    };
    for s in ["1", "1e308"] {
        let out = run("square.json", &square(s));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(r["rank"], 6, "normals of length {s}");
        assert_eq!(r["force_closure"], true, "normals of length {s}");
    }
    let error = |name: &str, json: &str, needle: &str| {
        let start = std::time::Instant::now();
        let out = run(name, json);
        assert!(start.elapsed().as_secs() < 20, "{name}");
        assert_one_line_error(&out, needle);
    };
    error(
        "mu.json",
        r#"{"mu": 1e9, "contacts": [{"position": [0.05, 0, 0], "normal": [-1, 0, 0]}]}"#,
        "mu = 1000000000 is too large; it must be at most 10",
    );
    error(
        "overflow.json",
        r#"{"contacts": [{"position": [1e308, 0, 0], "normal": [-1, 0, 0]},
            {"position": [-1e308, 0, 0], "normal": [1, 0, 0]}]}"#,
        "contacts[0].position = 1e308 is outside [-1e6, 1e6]",
    );
    error(
        "short.json",
        r#"{"contacts": [{"position": [0, 0], "normal": [-1, 0, 0]}]}"#,
        "contacts[0].position: expected 3 numbers, found 2",
    );
    error(
        "string.json",
        r#"{"contacts": [{"position": [0, 0, 0], "normal": [-1, 0, 0]},
            {"position": [0, 0, 0], "normal": [-1, 0, "x"]}]}"#,
        "contacts[1].normal[2]: expected a number, found a string",
    );
    error(
        "inf.json",
        r#"{"contacts": [{"position": [0, 0, 0], "normal": [1e999, 0, 0]}]}"#,
        "number out of range",
    );
    // 200 contacts ran for minutes in ε; now the count is capped.
    let many: Vec<String> = (0..200)
        .map(|i| {
            let a = i as f64 * 0.1;
            format!(
                r#"{{"position": [{}, {}, 0], "normal": [{}, {}, 0]}}"#,
                0.05 * a.cos(),
                0.05 * a.sin(),
                -a.cos(),
                -a.sin()
            )
        })
        .collect();
    error(
        "many.json",
        &format!(r#"{{"contacts": [{}]}}"#, many.join(",")),
        "200 contacts are too many; at most 64 are allowed",
    );
    error(
        "wrenches.json",
        &format!(r#"{{"contacts": [{}]}}"#, many[..40].join(",")),
        "320 wrenches (contacts x cone_edges) are too many; at most 256 are allowed",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn grasp_at_a_fixed_height_does_not_search_nearer_palms() {
    let args = [
        "grasp",
        "--object",
        "ball",
        "--height",
        "0.16",
        "--no-validate",
    ];
    let searched = json_of(&[&args[..], &["--json"]].concat());
    let fixed = json_of(&[&args[..], &["--fixed-height", "--json"]].concat());
    assert!(searched["synthesis"]["grasp_height"].as_f64().unwrap() < 0.16 - 1e-9);
    assert_eq!(fixed["synthesis"]["grasp_height"], 0.16);
    assert_eq!(fixed["synthesis"]["starting_height"], 0.16);
}

#[test]
fn ik_target_errors_name_the_field() {
    let dir = temp_dir("ik-fields");
    let cases = [
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, 1], "quaternion": [1, 0, 0]}]}"#,
            "sites[0].quaternion: expected 4 numbers, found 3",
        ),
        (
            r#"[{"sites": [{"name": "palm", "position": [1, 0, 1]}]},
                {"sites": [{"name": "palm", "position": [1, "a", 1]}]}]"#,
            "[1].sites[0].position[1]: expected a number, found a string",
        ),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, 1]}], "initial": {"ff_j1": "a"}}"#,
            "initial.ff_j1: expected a number or a list of numbers",
        ),
        (
            r#"{"sites": [{"position": [1, 0, 1]}]}"#,
            "sites[0].name: missing",
        ),
        (
            r#"{"sites": [{"name": "palm", "position": [1, 0, 1], "turn": 1}]}"#,
            "sites[0].turn: unknown field",
        ),
    ];
    for (i, (json, needle)) in cases.iter().enumerate() {
        let file = dir.join(format!("t{i}.json"));
        std::fs::write(&file, json).unwrap();
        let out = dexgrasp(&["ik", "--targets", file.to_str().unwrap()]);
        assert_one_line_error(&out, needle);
        assert!(!String::from_utf8_lossy(&out.stderr).contains("untagged"));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_rerun_into_the_same_folder_clears_the_labels_old_files() {
    let dir = temp_dir("rerun");
    let out = dir.to_str().unwrap();
    // Files a previous run of the ball left, one of them cut off; another label's file stays.
    for stale in ["ball_lift.gif", "ball_grasp_closeup.png", "ball_old.json"] {
        std::fs::write(dir.join(stale), "cut off").unwrap();
    }
    std::fs::write(dir.join("cube_scene.xml"), "<mujoco/>").unwrap();
    let r = json_of(&[
        "grasp",
        "--object",
        "ball",
        "--no-validate",
        "--out",
        out,
        "--json",
    ]);
    let written: Vec<String> = r["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    let mut present: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("ball_") || n.starts_with("ball."))
        .collect();
    present.sort();
    let mut expected = written.clone();
    expected.sort();
    assert_eq!(present, expected, "only this run's ball files");
    assert!(dir.join("cube_scene.xml").exists());
    assert!(
        !std::fs::read_dir(&dir).unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains(".tmp")),
        "no temporary file is left"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Bad hand descriptions and hands that their actuators cannot close: one
/// line each, naming the valid choices, exit 1, from `scene --hand`.
#[test]
fn bad_hands_give_one_line_errors_naming_the_choices() {
    let dir = temp_dir("hands");
    let penta5 = include_str!("../assets/hands/penta5.toml");
    let ff_joints = r#"joints = ["ff_j4", "ff_j3", "ff_j2", "ff_j1"]"#;
    let first_digit = penta5.find("[[digit]]").unwrap();
    let thumb = penta5.find("# The thumb").unwrap();
    let one_digit = format!("{}{}", &penta5[..first_digit], &penta5[thumb..]);
    let cases = [
        (
            penta5.replace(r#"geoms = ["ff_tip_geom"]"#, r#"geoms = ["ff_nail"]"#),
            "no geom `ff_nail` in the model (valid: p5_palm_geom, ff_knuckle_geom",
        ),
        (
            penta5.replace(ff_joints, r#"joints = ["ff_j9"]"#),
            "`ff_j9` is not a hinge or slide joint of the hand (valid: ff_j4, ff_j3",
        ),
        (
            penta5.replacen("ff_j3 = 0.", "ff_j1 = 0.", 1),
            "`ff_j1` follows `ff_j2` and has no servo: squeeze `ff_j2`'s",
        ),
        (
            penta5.replace("[open]\n", "[open]\nmf_j1 = 0.2\n"),
            "open: `mf_j1` follows `mf_j2` (the model's joint equality or tendon): set `mf_j2` instead",
        ),
        (
            penta5.replace(ff_joints, "joints = []"),
            "digit `ff` needs at least one joint",
        ),
        (one_digit, "1 digits: a hand has 2 to 5 `[[digit]]` tables"),
    ];
    for (k, (text, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = dexgrasp(&["scene", "--hand", path.to_str().unwrap()]);
        assert_one_line_error(&out, expected);
    }
    // tri3's scene with one servo removed, or turned into a motor, or
    // limited to pulling one way: the actuators cannot close the hand.
    let scene = dir.join("tri3.xml");
    let export = dexgrasp(&[
        "scene",
        "--hand",
        "tri3",
        "--export",
        scene.to_str().unwrap(),
    ]);
    assert!(export.status.success());
    let mjcf = std::fs::read_to_string(&scene).unwrap();
    let servo = r#"<general name="a_flex2" class="tri""#;
    assert!(mjcf.contains(servo), "the export names tri3's servos");
    let keyframe = mjcf.find("<keyframe>").unwrap()..mjcf.find("</keyframe>").unwrap() + 11;
    let mut without = mjcf.clone();
    without.replace_range(keyframe, "");
    let line = without
        .lines()
        .find(|l| l.contains(servo))
        .unwrap()
        .to_string()
        + "\n";
    let cases = [
        (
            without.replace(&line, ""),
            "joint `a_flex2` has no actuator",
        ),
        (
            mjcf.replace(servo, &format!(r#"{servo} gainprm="0" biasprm="0 0 0""#)),
            "which is not a position servo",
        ),
        (
            mjcf.replace(servo, &format!(r#"{servo} forcerange="-1 0""#)),
            "which cannot push both ways (forcerange -1 0)",
        ),
    ];
    for (k, (text, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("tri3_{k}.xml"));
        std::fs::write(&path, text).unwrap();
        let out = dexgrasp(&["scene", "--model", path.to_str().unwrap(), "--hand", "tri3"]);
        assert_one_line_error(&out, expected);
        let out = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(
            out.contains("the actuators cannot close the hand")
                && out.contains("(joints with an actuator: a_spread, a_flex1"),
            "{out}"
        );
    }
    // With no actuator at all it is a kinematic model: the scene builds,
    // validation refuses it.
    let actuators = without.find("<actuator>").unwrap()..without.find("</actuator>").unwrap() + 11;
    let mut kinematic = without.clone();
    kinematic.replace_range(actuators, "");
    let path = dir.join("tri3_kinematic.xml");
    std::fs::write(&path, kinematic).unwrap();
    let tri3 = include_str!("../assets/hands/tri3.toml");
    let unsqueezed = dir.join("tri3_kinematic.toml");
    std::fs::write(&unsqueezed, &tri3[..tri3.find("[squeeze]").unwrap()]).unwrap();
    let (path, hand) = (path.to_str().unwrap(), unsqueezed.to_str().unwrap());
    let scene = dexgrasp(&["scene", "--model", path, "--hand", hand]);
    assert!(
        scene.status.success(),
        "{}",
        String::from_utf8_lossy(&scene.stderr)
    );
    assert_one_line_error(
        &dexgrasp(&["grasp", "--model", path, "--hand", hand]),
        "has no actuator (validation drives every robot joint through its servo",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A hand that motors drive: tri3's scene with its servos turned into
/// motors (gain 1, no bias), closed by torques from its description
/// (`drive = "torque"`, `[close] effort`), lifts and holds the ball; the
/// position description of the same hand is refused on it, and DexGraspBench's
/// test, which drives position servos, is not offered.
#[test]
fn a_torque_driven_hand_closes_from_its_description() {
    let dir = temp_dir("torque");
    let scene = dir.join("tri3.xml");
    let export = dexgrasp(&[
        "scene",
        "--hand",
        "tri3",
        "--export",
        scene.to_str().unwrap(),
    ]);
    assert!(export.status.success());
    let servo = r#"biastype="affine" gainprm="6" biasprm="0 -6 -0.25""#;
    let mjcf = std::fs::read_to_string(&scene).unwrap();
    assert!(mjcf.contains(servo), "tri3's servo class");
    let mut motors = mjcf.replace(servo, r#"biastype="none" gainprm="1" biasprm="0 0 0""#);
    for (joint, range) in [
        ("a_spread", "-0.35 0.35"),
        ("a_flex1", "-0.1 1.6"),
        ("a_flex2", "-0.1 1.6"),
        ("b_spread", "-0.35 0.35"),
        ("b_flex1", "-0.1 1.6"),
        ("b_flex2", "-0.1 1.6"),
        ("t_flex1", "-0.3 1.8"),
        ("t_flex2", "-0.1 1.6"),
    ] {
        let from = format!(r#"joint="{joint}" ctrlrange="{range}""#);
        assert!(motors.contains(&from), "{from}");
        motors = motors.replace(&from, &format!(r#"joint="{joint}" ctrlrange="-1 1""#));
    }
    let model = dir.join("tri3_motors.xml");
    std::fs::write(&model, &motors).unwrap();
    let torque = include_str!("../assets/hands/tri3.toml").replace(
        "drive = \"position\"\n",
        "drive = \"torque\"\n\n[close.effort]\na_flex1 = 0.4\na_flex2 = 0.3\nb_flex1 = 0.4\nb_flex2 = 0.3\nt_flex1 = 0.4\nt_flex2 = 0.3\n",
    );
    let hand = dir.join("tri3_torque.toml");
    std::fs::write(&hand, torque).unwrap();
    let (model, hand) = (model.to_str().unwrap(), hand.to_str().unwrap());
    let r = json_of(&["grasp", "--model", model, "--hand", hand, "--json"]);
    assert_eq!(r["success"], true, "{r}");
    assert_eq!(r["disturbance_passed"], 6, "{r}");
    assert_one_line_error(
        &dexgrasp(&["scene", "--model", model, "--hand", "tri3"]),
        "which is not a position servo (gain kp > 0 fixed, bias affine −kp·q; it has kp = 1",
    );
    assert_one_line_error(
        &dexgrasp(&["scene", "--model", scene.to_str().unwrap(), "--hand", hand]),
        "which is not a motor (a fixed gain > 0, no bias; it has gain 6",
    );
    std::fs::remove_dir_all(&dir).ok();
}
