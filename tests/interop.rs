//! Interoperability with stock MuJoCo: an exported scene and its final state
//! file continue in MuJoCo's own Python bindings exactly as in dexgrasp.

use std::path::{Path, PathBuf};
use std::process::Command;

use dexgrasp::scene::{ObjectSpec, Scene, StateFile};

/// Stock MuJoCo's Python, installed into `.venv` by `scripts/setup.sh`.
fn python() -> PathBuf {
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    assert!(
        python.exists(),
        "{} is missing: run `bash scripts/setup.sh` first",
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
