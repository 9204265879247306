//! Replaying a record: the same scene, the same grasp, the same settings,
//! validated again.

use serde::Serialize;

use super::{GraspRecord, Outcome, RecordError};
use crate::validate::{place_object, validate_grasp};

/// The verdict of a validation, as records and replays compare it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// Lifted and held (grasp), or at rest inside the container (place).
    pub success: bool,
    /// Why not, one line.
    pub failure: Option<String>,
    /// Disturbance pushes passed (5 cm rule), for grasps that ran the test.
    pub disturbance_passed: Option<usize>,
    /// The same under the 2 cm rule.
    pub disturbance_passed_strict: Option<usize>,
}

impl Verdict {
    /// The verdict of an outcome.
    pub fn of(outcome: &Outcome) -> Self {
        match outcome {
            Outcome::Grasp { report, .. } => Self {
                success: report.success,
                failure: report.failure.as_ref().map(ToString::to_string),
                disturbance_passed: report.disturbance.as_ref().map(|d| d.passed),
                disturbance_passed_strict: report.disturbance.as_ref().map(|d| d.passed_strict),
            },
            Outcome::Place { report, .. } => Self {
                success: report.success,
                failure: report.failure.as_ref().map(ToString::to_string),
                disturbance_passed: None,
                disturbance_passed_strict: None,
            },
        }
    }
}

/// A record validated again.
#[derive(Debug, Clone, Serialize)]
pub struct Replay {
    /// The record's label.
    pub label: String,
    /// The record's verdict.
    pub original: Verdict,
    /// The verdict of the replay.
    pub replayed: Verdict,
    /// The two verdicts are the same.
    pub agrees: bool,
    /// The whole reports are equal, every number (wall-clock times aside).
    pub identical: bool,
    /// The rebuilt scene's [`Scene::model_hash`] is the record's `scene_hash`:
    /// false when a model file, the object or dexgrasp's own models changed
    /// since (then a different verdict is no surprise); `None` for a record
    /// without one.
    ///
    /// [`Scene::model_hash`]: crate::scene::Scene::model_hash
    pub same_scene: Option<bool>,
    /// The replay's outcome (trajectory left out).
    pub outcome: Outcome,
}

/// Rebuilds the record's scene and validates its grasp again with its
/// settings. A record without an outcome (validation skipped) is an error.
pub fn replay(record: &GraspRecord) -> Result<Replay, RecordError> {
    let original = record.outcome.as_ref().ok_or_else(|| {
        RecordError::Mismatch(
            "the record has no validation to replay (it was not validated)".into(),
        )
    })?;
    let scene = record.scene()?;
    let same_scene = record
        .scene_hash
        .as_ref()
        .map(|h| scene.model_hash().as_ref() == Some(h));
    let grasp = record.to_grasp();
    let outcome = match original {
        Outcome::Grasp { settings, .. } => Outcome::Grasp {
            settings: settings.clone(),
            report: validate_grasp(&scene, &grasp, settings)?,
        },
        Outcome::Place { settings, .. } => Outcome::Place {
            settings: settings.clone(),
            report: place_object(&scene, &grasp, settings)?,
        },
    }
    .without_trajectory();
    let (before, after) = (Verdict::of(original), Verdict::of(&outcome));
    Ok(Replay {
        label: record.label.clone(),
        agrees: before == after,
        identical: without_wall_time(original) == without_wall_time(&outcome),
        same_scene,
        original: before,
        replayed: after,
        outcome,
    })
}

/// The outcome with its wall-clock time zeroed, for comparison.
fn without_wall_time(outcome: &Outcome) -> Outcome {
    let mut outcome = outcome.clone();
    match &mut outcome {
        Outcome::Grasp { report, .. } => report.wall_ms = 0.0,
        Outcome::Place { report, .. } => report.wall_ms = 0.0,
    }
    outcome
}
