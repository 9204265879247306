//! The examples in `examples/` run and print what their comments promise.
//!
//! `cargo test` builds the examples before it runs any test, so their binaries
//! sit in `target/<profile>/examples/`, beside the `dexgrasp` binary's folder.
//! Run on its own, build them first: `cargo build --release --examples`.

use std::path::PathBuf;
use std::process::Command;

/// Runs `examples/<name>.rs`'s binary, which must succeed, and returns its stdout.
fn run_example(name: &str) -> String {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_dexgrasp"));
    let path = bin
        .parent()
        .expect("the binary has a folder")
        .join("examples")
        .join(name);
    assert!(
        path.exists(),
        "{} is missing: `cargo test` builds the examples; run on its own, \
         build them first with `cargo build --release --examples`",
        path.display()
    );
    let out = Command::new(&path).output().expect("the example runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "example {name} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The number after `key` in `text`, up to the next space or comma.
fn number_after(text: &str, key: &str) -> f64 {
    let start = text
        .find(key)
        .unwrap_or_else(|| panic!("no {key:?} in:\n{text}"))
        + key.len();
    let rest = &text[start..];
    let end = rest.find([' ', ',']).unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|e| panic!("{key:?} followed by {:?}: {e}", &rest[..end]))
}

#[test]
fn quality_example_scores_both_contact_sets() {
    let out = run_example("quality");
    let cube = out
        .lines()
        .find(|l| l.starts_with("cube faces:"))
        .expect(&out);
    assert!(cube.ends_with("force closure: true"), "{cube}");
    assert!(number_after(cube, "Q- = ") < 0.0, "{cube}");
    assert!(number_after(cube, "epsilon = ") > 0.0, "{cube}");
    let push = out
        .lines()
        .find(|l| l.starts_with("one-sided push:"))
        .expect(&out);
    assert!(
        push.contains("Q- = null") && push.ends_with("force closure: false"),
        "{push}"
    );
    assert!(number_after(push, "Q+ = ") > 0.0, "{push}");
}

#[test]
fn ik_example_reaches_both_targets() {
    let out = run_example("ik");
    assert!(out.starts_with("converged: true"), "{out}");
    for site in ["palm", "ff_tip"] {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{site}:")))
            .expect(&out);
        assert!(number_after(line, "position error ") <= 1e-5, "{line}");
    }
}

#[test]
fn scene_example_composes_and_exports() {
    let out = run_example("scene");
    assert!(out.contains("scene: 7 arm joints, 16 hand joints"), "{out}");
    assert!(out.contains("container: true"), "{out}");
    let path = out
        .lines()
        .find_map(|l| l.strip_prefix("exported "))
        .expect(&out);
    let xml = std::fs::read_to_string(path).expect("the export exists");
    assert!(xml.contains(r#"<key name="start""#), "no start keyframe");
}

#[test]
fn grasp_and_trials_examples_run() {
    let grasp = run_example("grasp");
    assert!(grasp.starts_with("synthesis: closed "), "{grasp}");
    let trials = run_example("trials");
    assert!(trials.contains("| capsule | 4 |"), "{trials}");
}

#[test]
fn objects_example_grasps_the_mug_on_its_real_surface() {
    let out = run_example("objects");
    assert!(out.starts_with("mug: "), "{out}");
    assert!(number_after(&out, "mug: ") >= 2.0, "{out}");
    let held = out
        .lines()
        .find(|l| l.starts_with("lifted and held: "))
        .expect(&out);
    assert!(held.starts_with("lifted and held: true"), "{held}");
    assert!(
        number_after(held, "farthest off the surface: ") <= 2.0,
        "{held}"
    );
}
