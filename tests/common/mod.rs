//! Helpers that several integration tests share (each test binary uses
//! some of them, hence `dead_code` allowed).
#![allow(dead_code)]

use dexgrasp::experiments::{GraspOptions, TrialTask};
use dexgrasp::scene::ObjectSpec;
use dexgrasp::validate::ValidationSettings;

/// Grasps validated with the default settings.
pub fn validated() -> GraspOptions {
    GraspOptions {
        validation: Some(ValidationSettings::default()),
        ..GraspOptions::default()
    }
}

/// `trials` randomised trials of each of `objects` by `hand` on `arm`, every
/// one lifted and held; the record of the last object's first trial, which
/// replays to the same verdict with every number identical.
pub fn recorded_trials(
    hand: dexgrasp::scene::Hand,
    arm: dexgrasp::scene::Arm,
    objects: &[&str],
    trials: usize,
) -> dexgrasp::record::GraspRecord {
    use dexgrasp::experiments::run_trials_with;
    let robot = dexgrasp::scene::Robot { hand, arm };
    let tag = format!("{}-{arm}", robot.hand.name());
    let dir = std::env::temp_dir().join(format!("dexgrasp-{tag}-{}", std::process::id()));
    let task = TrialTask::Grasp(validated());
    for name in objects {
        let object = ObjectSpec::builtin(name).unwrap();
        let report = run_trials_with(name, &object, &robot, trials, 0, &task, Some(&dir)).unwrap();
        assert_eq!(
            report.success_rate, 1.0,
            "{tag} {name}: {:?}",
            report.trial_list
        );
    }
    let last = objects.last().unwrap();
    let record =
        dexgrasp::record::GraspRecord::read(&dir.join(format!("{last}_0000.grasp.json"))).unwrap();
    let again = dexgrasp::record::replay(&record).unwrap();
    assert!(
        again.agrees && again.identical,
        "{tag}: {:?}",
        again.replayed
    );
    std::fs::remove_dir_all(&dir).ok();
    record
}

/// Fails unless the command failed with exit code 1 and exactly one
/// `error:` line, holding `needle`, and no panic.
pub fn assert_one_line_error(out: &std::process::Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line expected, got: {stderr}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains(needle),
        "{needle}: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}
