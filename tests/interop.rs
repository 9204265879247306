//! Interoperability with stock MuJoCo and DexGraspBench: an exported scene and its
//! final state continue in MuJoCo's own Python bindings exactly as in dexgrasp;
//! records exported by `dexgrasp export dexgraspbench` load in stock NumPy as its
//! loader reads them, and the hand model with a free joint at its root puts the palm
//! and the fingertips where the records' synthesis put them (checked in stock MuJoCo
//! by `tests/interop/check_dexgraspbench_export.py`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dexgrasp::scene::{ObjectSpec, Scene, StateFile};

fn dexgrasp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(args)
        .output()
        .expect("the dexgrasp binary runs")
}

fn ok(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The project's Python with stock MuJoCo and NumPy (made by `scripts/setup.sh`).
fn python() -> PathBuf {
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    assert!(
        python.exists(),
        "{} is missing: run `bash scripts/setup.sh` (it installs stock MuJoCo's Python package, with NumPy, into .venv)",
        python.display()
    );
    python
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-interop-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn exported_records_load_in_numpy_and_place_the_hand_as_synthesised() {
    let python = python();
    let dir = temp_dir("dexgraspbench");
    let grasps = dir.join("grasp");
    let g = grasps.to_str().unwrap();
    for object in ["ball", "cube"] {
        ok(
            &dexgrasp(&["grasp", "--object", object, "--out", g]),
            &format!("grasp {object}"),
        );
    }
    let out = dir.join("dgb");
    let export = dexgrasp(&["export", "dexgraspbench", g, "--out", out.to_str().unwrap()]);
    ok(&export, "export");
    let text = String::from_utf8_lossy(&export.stdout);
    assert!(text.contains("2 grasps, 2 objects"), "{text}");
    for file in [
        "ball.npy",
        "cube.npy",
        "manifest.json",
        "hand/allegro_right.xml",
        "hand/dexgrasp_allegro_right.yaml",
        "objects/ball/urdf/meshes/convex_piece_000.obj",
        "objects/cube/info/simplified.json",
    ] {
        assert!(out.join(file).is_file(), "{file} not written");
    }
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_dexgraspbench_export.py");
    let check = Command::new(&python)
        .arg(&script)
        .arg(&out)
        .output()
        .expect("python runs");
    ok(&check, "check_dexgraspbench_export.py");
    let text = String::from_utf8_lossy(&check.stdout);
    assert_eq!(
        text.matches("floating hand and whole scene checked")
            .count(),
        2,
        "{text}"
    );

    // Files as arguments, and --json: the same manifest.
    let again = dir.join("again");
    let ball = grasps.join("ball.grasp.json");
    let json = dexgrasp(&[
        "export",
        "dexgraspbench",
        ball.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--json",
    ]);
    ok(&json, "export --json");
    let manifest: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(manifest["hand"]["root_body"], "palm");
    assert_eq!(manifest["hand"]["joints"].as_array().unwrap().len(), 16);
    assert_eq!(manifest["grasps"][0]["name"], "ball");

    // A record of a loaded MJCF scene names no object of ours: refused, naming it.
    let mut record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ball).unwrap()).unwrap();
    record["scene"] = serde_json::json!({"kind": "mjcf", "path": "/elsewhere/scene.xml"});
    let loaded = dir.join("loaded.grasp.json");
    std::fs::write(&loaded, record.to_string()).unwrap();
    let o = dexgrasp(&[
        "export",
        "dexgraspbench",
        loaded.to_str().unwrap(),
        "--out",
        dir.join("refused").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("loaded.grasp.json") && err.contains("composed scenes"),
        "{err}"
    );
    assert!(
        !dir.join("refused/manifest.json").exists(),
        "nothing written"
    );
}

/// Our three-digit hand floating and our five-digit hand (coupled joints) on
/// the Sawyer: each hand's records export with its own model and config, which
/// the same check passes; records of two hands in one export are refused.
#[test]
fn every_hand_of_ours_exports_and_one_hand_at_a_time() {
    let python = python();
    let dir = temp_dir("hands");
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_dexgraspbench_export.py");
    for (hand, arm, joints) in [("tri3", "floating", 8), ("penta5", "sawyer", 22)] {
        let grasps = dir.join(format!("grasp-{hand}"));
        let g = grasps.to_str().unwrap();
        let run = dexgrasp(&[
            "grasp", "--object", "ball", "--hand", hand, "--arm", arm, "--out", g,
        ]);
        ok(&run, &format!("grasp {hand}"));
        let out = dir.join(format!("dgb-{hand}"));
        let export = dexgrasp(&[
            "export",
            "dexgraspbench",
            g,
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]);
        ok(&export, &format!("export {hand}"));
        let manifest: serde_json::Value = serde_json::from_slice(&export.stdout).unwrap();
        assert_eq!(manifest["hand"]["model"], format!("hand/{hand}.xml"));
        assert_eq!(
            manifest["hand"]["config"],
            format!("hand/dexgrasp_{hand}.yaml")
        );
        assert_eq!(manifest["hand"]["joints"].as_array().unwrap().len(), joints);
        let check = Command::new(&python)
            .arg(&script)
            .arg(&out)
            .output()
            .expect("python runs");
        ok(&check, &format!("check_dexgraspbench_export.py {hand}"));
        assert!(
            String::from_utf8_lossy(&check.stdout).contains("floating hand"),
            "{hand}"
        );
    }
    let (tri3, penta5) = (
        dir.join("grasp-tri3/ball.grasp.json"),
        dir.join("grasp-penta5/ball.grasp.json"),
    );
    let out = dir.join("mixed");
    let o = dexgrasp(&[
        "export",
        "dexgraspbench",
        tri3.to_str().unwrap(),
        penta5.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("export one hand at a time") && err.lines().count() == 1,
        "{err}"
    );
    assert!(!out.join("manifest.json").exists(), "nothing written");
}

#[test]
fn records_that_cannot_be_exported_are_refused_naming_the_file() {
    let dir = temp_dir("refused");
    let out = dir.join("dgb");
    let missing = dir.join("nothing.grasp.json");
    let o = dexgrasp(&[
        "export",
        "dexgraspbench",
        missing.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("nothing.grasp.json"), "{err}");

    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = dexgrasp(&[
        "export",
        "dexgraspbench",
        empty.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("without grasp records"), "{err}");

    let o = dexgrasp(&["export", "dexgraspbench", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "no record is a usage error");
}

/// `qpos` after `steps` steps from `state` in `scene`.
fn continued(scene: &Scene, state: &StateFile, steps: usize) -> Vec<f64> {
    let mut data = scene.start_data();
    state.arrays.restore(&mut data).unwrap();
    for _ in 0..steps {
        data.step();
    }
    data.qpos().to_vec()
}

#[test]
fn a_final_state_continues_in_stock_mujoco() {
    let dir = temp_dir("continue");
    let out = Command::new(env!("CARGO_BIN_EXE_dexgrasp"))
        .args(["grasp", "--object", "cube", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (scene_xml, state_json) = (
        dir.join("cube_scene.xml"),
        dir.join("cube_final_state.json"),
    );
    let state: StateFile =
        serde_json::from_str(&std::fs::read_to_string(&state_json).unwrap()).unwrap();
    state.check().unwrap();

    let steps = 250; // 1 s at the 4 ms step
    let result = dir.join("continued.json");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/continue_state.py");
    let run = Command::new(python())
        .arg(&script)
        .args([&scene_xml, &state_json])
        .arg(steps.to_string())
        .arg(&result)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stock: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    let stock_qpos: Vec<f64> = stock["qpos"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();

    // The same exported file in dexgrasp: the same library, the same numbers.
    let exported = Scene::load(&scene_xml).unwrap();
    let ours = continued(&exported, &state, steps);
    let largest = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert_eq!(ours.len(), stock_qpos.len());
    assert_eq!(ours, stock_qpos, "bit for bit");
    assert!((stock["time"].as_f64().unwrap() - (state.time + steps as f64 * 0.004)).abs() < 1e-9);

    // The composed scene the state came from agrees with its export to the
    // export's printed digits (measured: 1.2e-8 m after 1 s).
    let composed = Scene::build(&ObjectSpec::builtin("cube").unwrap()).unwrap();
    let original = continued(&composed, &state, steps);
    assert!(
        largest(&original, &stock_qpos) <= 1e-6,
        "{}",
        largest(&original, &stock_qpos)
    );

    // The hand holds the object on: it stays up, where the hold left it.
    let object = composed.handles().object.clone().unwrap().qpos_adr;
    let (before, after) = (state.arrays.qpos[object + 2], stock_qpos[object + 2]);
    assert!(after > 0.94 + 0.15, "the cube fell to z = {after}");
    assert!((after - before).abs() < 0.005, "moved {} m", after - before);
}
