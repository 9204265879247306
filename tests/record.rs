//! Grasp records: every trial's record replays to the same verdict, bit for
//! bit; records of failures and of placements too; bad records are refused.

use std::path::PathBuf;

use dexgrasp::experiments::{GraspOptions, PlaceOptions, TrialTask, run_trials};
use dexgrasp::record::{GraspRecord, Outcome, RecordError, replay};
use dexgrasp::scene::ObjectSpec;
use dexgrasp::validate::ValidationSettings;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dexgrasp-record-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every record in `dir`, read back, sorted by file name.
fn records_in(dir: &std::path::Path) -> Vec<(String, GraspRecord)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, GraspRecord::read(p).unwrap())
        })
        .collect()
}

/// Trials of two objects, with heavy and slippery draws among them: every
/// record replays to the same verdict with every number identical.
#[test]
fn every_trial_record_replays_identically() {
    let dir = temp_dir("trials");
    let task = TrialTask::Grasp(GraspOptions {
        validation: Some(ValidationSettings::default()),
        ..GraspOptions::default()
    });
    for spec in ["cube", "cylinder:r=0.03,h=0.12"] {
        let object = ObjectSpec::parse(spec).unwrap();
        let report = run_trials(spec, &object, 4, 3, &task, Some(&dir)).unwrap();
        assert_eq!(report.trial_list.len(), 4);
    }
    let records = records_in(&dir);
    assert_eq!(records.len(), 8, "one record per trial");
    for (name, record) in &records {
        let key = record.trial.expect("trial records carry their key");
        assert_eq!(key.seed, 3);
        assert!(
            name.ends_with(&format!("_{:04}.grasp.json", key.index)),
            "{name}"
        );
        assert_eq!(record.joints.hand.len(), record.grasp.len());
        assert_eq!(record.joints.arm.len(), record.arm.len());
        let again = replay(record).unwrap();
        assert!(
            again.agrees,
            "{name}: {:?} vs {:?}",
            again.original, again.replayed
        );
        assert!(again.identical, "{name}: the replay differs in some number");
    }
}

/// A placement's record replays as a placement.
#[test]
fn a_place_record_replays_as_a_placement() {
    let dir = temp_dir("place");
    let ball = ObjectSpec::builtin("ball").unwrap();
    let task = TrialTask::Place(PlaceOptions::default());
    run_trials("ball", &ball, 1, 0, &task, Some(&dir)).unwrap();
    let (_, record) = records_in(&dir).remove(0);
    assert!(matches!(record.outcome, Some(Outcome::Place { .. })));
    let again = replay(&record).unwrap();
    assert!(again.agrees && again.identical, "{:?}", again.replayed);
}

/// Records of another format or version, cut-off files and records without a
/// validation are refused with errors that say so.
#[test]
fn bad_records_are_refused() {
    let dir = temp_dir("bad");
    let ball = ObjectSpec::builtin("ball").unwrap();
    let unvalidated = TrialTask::Grasp(GraspOptions::default());
    run_trials("ball", &ball, 1, 0, &unvalidated, Some(&dir)).unwrap();
    let (name, record) = records_in(&dir).remove(0);
    let err = replay(&record).unwrap_err().to_string();
    assert!(err.contains("no validation"), "{err}");

    let path = dir.join(&name);
    let text = std::fs::read_to_string(&path).unwrap();
    let cases = [
        (
            "v2.json",
            text.replace("\"version\": 1", "\"version\": 2"),
            "version",
        ),
        ("cut.json", text[..text.len() / 2].to_string(), "EOF"),
        (
            "field.json",
            text.replace("\"scale\": 1.0", "\"scale\": \"big\""),
            "invalid type",
        ),
    ];
    for (file, body, needle) in cases {
        let p = dir.join(file);
        std::fs::write(&p, body).unwrap();
        let err = GraspRecord::read(&p).unwrap_err();
        assert!(matches!(err, RecordError::Malformed { .. }), "{err}");
        assert!(err.to_string().contains(needle), "{file}: {err}");
    }
    let err = GraspRecord::read(std::path::Path::new("/dev/zero")).unwrap_err();
    assert!(err.to_string().contains("larger than"), "{err}");
}

/// A record carries its hand description whole: the scene it rebuilds has
/// that hand; a description that does not match its hash is refused; a record
/// without one (written before it existed) has our Allegro.
#[test]
fn a_record_rebuilds_its_hand() {
    use dexgrasp::record::HandRecord;
    use dexgrasp::scene::{ALLEGRO_HAND, Hand};
    let dir = temp_dir("hand");
    let ball = ObjectSpec::builtin("ball").unwrap();
    run_trials(
        "ball",
        &ball,
        1,
        0,
        &TrialTask::Grasp(GraspOptions::default()),
        Some(&dir),
    )
    .unwrap();
    let (_, mut record) = records_in(&dir).remove(0);
    let allegro = Hand::allegro().unwrap();
    assert_eq!(record.hand, Some(HandRecord::of(&allegro)));
    assert_eq!(record.hand.as_ref().unwrap().description, ALLEGRO_HAND);
    let shifted =
        Hand::parse(&ALLEGRO_HAND.replace("shift = -0.04", "shift = -0.03"), "x").unwrap();
    record.hand = Some(HandRecord::of(&shifted));
    assert_eq!(record.scene().unwrap().hand().text(), shifted.text());
    record.hand.as_mut().unwrap().hash = allegro.hash();
    let err = record.scene().unwrap_err().to_string();
    assert!(err.contains("hash"), "{err}");
    record.hand = None;
    assert_eq!(record.scene().unwrap().hand(), &allegro);
}
