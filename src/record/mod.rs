//! Grasp records: every grasp as a file that others can replay and judge.
//!
//! A [`GraspRecord`] (format `dexgrasp-grasp`, version [`RECORD_VERSION`]) holds
//! what it takes to rebuild the scene and run the grasp again: the object
//! (spec, pose, mass, friction), the robot model, its hand description and its
//! joint names in order,
//! the palm and hand-root poses, the arm's joints and the hand's pre-grasp,
//! grasp and squeeze vectors, the synthesis settings and result, and the
//! validation's settings and verdict. [`replay`] validates a record again and
//! compares the verdicts; [`GraspRecord::dexgraspbench`] runs DexGraspBench's
//! disturbance test on it in the floating-hand scene; the schema is documented
//! in `docs/formats.md`. [`export_dexgraspbench`] writes records as
//! DexGraspBench's input (`.npy` files written by [`npy`]), with the hand
//! model and the objects.

mod dexgraspbench;
pub mod npy;
mod replay;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use dexgraspbench::{
    ExportError, FRAME_OFFSET, GraspEntry, HandEntry, MANIFEST_FORMAT, MANIFEST_VERSION, Manifest,
    ObjectEntry, export_dexgraspbench, export_records, hand_config_file, hand_model_file,
};
pub use replay::{Replay, Verdict, replay};

use crate::math::wxyz;
use crate::scene::{Hand, Kinematics, ObjectSpec, Scene, SceneError, SceneSource};
use crate::synthesis::{SynthesisResult, SynthesisSettings};
use crate::validate::{
    DexGraspBenchReport, Grasp, PlaceReport, PlaceSettings, ValidationError, ValidationReport,
    ValidationSettings, dexgraspbench_test,
};

/// The hand description a record was made with, whole, so that the record
/// rebuilds the same hand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandRecord {
    /// The hand's name.
    pub name: String,
    /// [`Hand::hash`] of the description.
    pub hash: String,
    /// The description's TOML text.
    pub description: String,
    /// The hand's MJCF file (absolute) when its `model` names one; absent for
    /// our hand models.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_file: Option<String>,
}

impl HandRecord {
    /// The record of `hand`.
    pub fn of(hand: &Hand) -> Self {
        Self {
            name: hand.name().to_string(),
            hash: hand.hash(),
            description: hand.text().to_string(),
            model_file: hand.model_file().map(|p| p.display().to_string()),
        }
    }

    /// The hand again, its text checked against the hash.
    pub fn hand(&self) -> Result<Hand, RecordError> {
        let hand = Hand::parse(
            &self.description,
            &format!("the record's hand `{}`", self.name),
        )?;
        if hand.hash() != self.hash {
            return Err(RecordError::Mismatch(format!(
                "the hand description's hash is {}, the record says {}",
                hand.hash(),
                self.hash
            )));
        }
        Ok(match &self.model_file {
            Some(file) => hand.with_model_file(file.into()),
            None => hand,
        })
    }
}

/// The `format` field of a grasp record.
pub const RECORD_FORMAT: &str = "dexgrasp-grasp";
/// The record version this build writes and reads.
pub const RECORD_VERSION: u32 = 1;
/// Largest record file read \[bytes\] (16 MiB; a record is a few tens of kB).
pub const MAX_RECORD_BYTES: u64 = 16 << 20;

/// What can go wrong with a record.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Reading or writing the file failed (or it is too large).
    #[error(transparent)]
    File(#[from] crate::files::FileError),
    /// The file is not a record this build reads.
    #[error("{path}: {reason}")]
    Malformed {
        /// The file.
        path: String,
        /// What is wrong, naming the field.
        reason: String,
    },
    /// The record does not fit the scene it names.
    #[error("record: {0}")]
    Mismatch(String),
    /// Rebuilding the scene failed.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Validation could not run.
    #[error(transparent)]
    Validation(#[from] ValidationError),
}

/// The object of a composed scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectRecord {
    /// The spec [`ObjectSpec::parse`] rebuilds the shape from (paths absolute).
    pub spec: String,
    /// The label of files and reports.
    pub label: String,
    /// The mesh or MJCF file, when the shape comes from one (absolute path).
    pub file: Option<String>,
    /// Scale applied to the spec's shape, or the file's coordinates (1: as written).
    pub scale: f64,
    /// Initial pose, world frame: `(x, y, z, qw, qx, qy, qz)` \[m\].
    pub pose: [f64; 7],
    /// Mass \[kg\].
    pub mass: f64,
    /// Sliding friction coefficient μ.
    pub friction: f64,
}

impl ObjectRecord {
    /// The record of `object`.
    pub fn of(object: &ObjectSpec) -> Self {
        let file = ["mesh:", "mjcf:"]
            .iter()
            .find_map(|prefix| object.spec.strip_prefix(prefix))
            .map(str::to_string);
        Self {
            spec: object.spec.clone(),
            label: object.label.clone(),
            file,
            scale: object.scale,
            pose: object.free_joint_qpos(),
            mass: object.mass,
            friction: object.friction,
        }
    }

    /// The object again: parsed from its spec, with its mass, friction and the
    /// exact recorded pose.
    pub fn object(&self) -> Result<ObjectSpec, SceneError> {
        let p = [self.pose[0], self.pose[1], self.pose[2]];
        let q = [self.pose[3], self.pose[4], self.pose[5], self.pose[6]];
        let mut object = ObjectSpec::parse(&self.spec)?
            .with_scale(self.scale)?
            .with_mass(self.mass)?
            .with_friction(self.friction)?
            .with_pose(p, Some(q))?;
        // The recorded quaternion is already unit; keep its exact digits.
        object.quaternion = q;
        Ok(object)
    }
}

/// The robot's joints, in the order of the record's vectors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointNames {
    /// Arm joints, from the base to the wrist (empty for a floating hand).
    pub arm: Vec<String>,
    /// Hand joints, in the model's order.
    pub hand: Vec<String>,
}

impl JointNames {
    /// The arm and hand joint names of `handles`, in their order.
    pub fn of(handles: &crate::scene::Handles) -> Self {
        let names =
            |joints: &[crate::scene::RobotJoint]| joints.iter().map(|j| j.name.clone()).collect();
        Self {
            arm: names(&handles.arm_joints),
            hand: names(&handles.hand_joints),
        }
    }
}

/// How the grasp was validated, and what the validation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "task", rename_all = "snake_case")]
pub enum Outcome {
    /// `dexgrasp grasp`: lift, hold and the disturbance test.
    Grasp {
        /// The settings used.
        settings: ValidationSettings,
        /// The report (the object's trajectory left out).
        report: ValidationReport,
    },
    /// `dexgrasp place`: lift, hold, carry into the container, release.
    Place {
        /// The settings used.
        settings: PlaceSettings,
        /// The report (the object's trajectory left out).
        report: PlaceReport,
    },
}

/// One randomised trial's key: the draw is a function of these alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrialKey {
    /// The run's seed.
    pub seed: u64,
    /// The trial's index.
    pub index: usize,
}

/// One grasp, everything needed to run it again; see the module docs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GraspRecord {
    /// Always [`RECORD_FORMAT`].
    pub format: String,
    /// [`RECORD_VERSION`].
    pub version: u32,
    /// The program that wrote it (`dexgrasp 0.1.0`).
    pub created_by: String,
    /// The object's label.
    pub label: String,
    /// The randomised trial it came from, if any.
    pub trial: Option<TrialKey>,
    /// The scene's model.
    pub scene: SceneSource,
    /// [`Scene::model_hash`] of the scene it was made in; absent in records
    /// written before it existed. Replay compares it with the rebuilt scene's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene_hash: Option<String>,
    /// The object, for composed scenes (a loaded scene holds its own).
    pub object: Option<ObjectRecord>,
    /// The hand description; `None` in records written before it existed
    /// (our Allegro's).
    #[serde(default)]
    pub hand: Option<HandRecord>,
    /// Joint names of the vectors below.
    pub joints: JointNames,
    /// The palm site's pose at the grasp, world frame: `(x, y, z, qw, qx, qy, qz)`.
    pub palm_pose: [f64; 7],
    /// The hand root body's pose at the grasp, world frame, likewise.
    pub hand_root_pose: [f64; 7],
    /// The arm's joints during the close \[rad\] (`joints.arm` order).
    pub arm: Vec<f64>,
    /// The hand's open pre-grasp shape \[rad\] (`joints.hand` order).
    pub pregrasp: Vec<f64>,
    /// The hand's grasp, where the synthesis closed it \[rad\].
    pub grasp: Vec<f64>,
    /// The hand's servo targets during the squeeze, as applied \[rad\].
    pub squeeze: Vec<f64>,
    /// The synthesis settings.
    pub synthesis_settings: SynthesisSettings,
    /// The synthesis's result and metrics.
    pub synthesis: SynthesisResult,
    /// The validation, when it ran.
    pub outcome: Option<Outcome>,
}

impl GraspRecord {
    /// The record of `grasp`, synthesised by `synthesis` in `scene`, with the
    /// squeeze that validation applies.
    pub fn new(
        scene: &Scene,
        settings: &SynthesisSettings,
        synthesis: &SynthesisResult,
        grasp: &Grasp,
        outcome: Option<Outcome>,
    ) -> Result<Self, RecordError> {
        let h = scene.handles();
        let squeeze = grasp.squeeze_targets(h);
        let mut kinematics = Kinematics::new(scene);
        kinematics.set_qpos_frames(&synthesis.qpos);
        let palm = kinematics.site_position(h.palm);
        let turn =
            nalgebra::UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(h.palm));
        let (root, root_turn) = kinematics.body_pose(h.hand_root);
        Ok(Self {
            format: RECORD_FORMAT.into(),
            version: RECORD_VERSION,
            created_by: format!("dexgrasp {}", env!("CARGO_PKG_VERSION")),
            label: scene.object().map_or("object".into(), |o| o.label.clone()),
            trial: None,
            scene: scene.source().clone(),
            scene_hash: scene.model_hash(),
            object: scene.object().map(ObjectRecord::of),
            hand: Some(HandRecord::of(scene.hand())),
            joints: JointNames::of(h),
            palm_pose: pose7(palm.into(), wxyz(&turn)),
            hand_root_pose: pose7(root, root_turn),
            arm: grasp.arm.clone(),
            pregrasp: grasp.open_shape(h),
            grasp: grasp.hand_closed.clone(),
            squeeze,
            synthesis_settings: settings.clone(),
            synthesis: synthesis.clone(),
            outcome: outcome.map(Outcome::without_trajectory),
        })
    }

    /// The grasp as validation takes it: every vector explicit.
    pub fn to_grasp(&self) -> Grasp {
        Grasp {
            arm: self.arm.clone(),
            hand_closed: self.grasp.clone(),
            hand_open: Some(self.pregrasp.clone()),
            hand_squeezed: Some(self.squeeze.clone()),
        }
    }

    /// The scene the record was made in, built again (composed with the
    /// recorded object, or loaded from the recorded file); its joints must be
    /// the record's.
    pub fn scene(&self) -> Result<Scene, RecordError> {
        let hand = self.hand()?;
        let scene = match (&self.scene, &self.object) {
            (SceneSource::Composed { arm, .. }, Some(object)) => {
                Scene::build_on(&object.object()?, &hand, *arm)?
            }
            (SceneSource::Composed { .. }, None) => {
                return Err(RecordError::Mismatch(
                    "a composed scene needs its `object`".into(),
                ));
            }
            (SceneSource::Mjcf { path }, _) => Scene::load_with(Path::new(path), &hand)?,
            (SceneSource::Floating { .. }, _) => {
                return Err(RecordError::Mismatch(
                    "a floating-hand scene has no arm to validate a grasp on".into(),
                ));
            }
        };
        let h = scene.handles();
        check_joints("arm", &self.joints.arm, &h.arm_joints)?;
        check_joints("hand", &self.joints.hand, &h.hand_joints)?;
        Ok(scene)
    }

    /// DexGraspBench's floating-hand scene for this record ([`Scene::floating`]):
    /// our hand alone with its root at [`Self::hand_root_pose`], and the
    /// recorded object at its pose (its mass 0.1 kg there). Only records of our
    /// composed scene have both the object and our hand; the hand joints must
    /// be the record's.
    pub fn floating_scene(&self) -> Result<Scene, RecordError> {
        let object = match (&self.scene, &self.object) {
            (SceneSource::Composed { .. }, Some(object)) => object.object()?,
            _ => {
                return Err(RecordError::Mismatch(
                    "DexGraspBench's test needs a record of our composed scene (its hand and object)"
                        .into(),
                ));
            }
        };
        let scene = Scene::floating_with(&object, &self.hand_root_pose, &self.hand()?)?;
        check_joints("hand", &self.joints.hand, &scene.handles().hand_joints)?;
        Ok(scene)
    }

    /// The record's hand: its description, or our Allegro's when it has none.
    pub fn hand(&self) -> Result<Hand, RecordError> {
        match &self.hand {
            Some(record) => record.hand(),
            None => Ok(Hand::allegro()?),
        }
    }

    /// The grasp as DexGraspBench's test takes it: no arm, the hand's
    /// pre-grasp, grasp and squeeze vectors.
    pub fn to_hand_grasp(&self) -> Grasp {
        Grasp {
            arm: Vec::new(),
            ..self.to_grasp()
        }
    }

    /// Runs DexGraspBench's disturbance test ([`dexgraspbench_test`]) on the
    /// record's grasp in its [`Self::floating_scene`].
    pub fn dexgraspbench(&self) -> Result<DexGraspBenchReport, RecordError> {
        let scene = self.floating_scene()?;
        Ok(dexgraspbench_test(&scene, &self.to_hand_grasp())?)
    }

    /// Writes the record as pretty JSON to `path`, atomically (a temporary
    /// file in the same folder, then a rename).
    pub fn write(&self, path: &Path) -> Result<(), RecordError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| RecordError::Malformed {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Ok(crate::files::write_atomic(path, |w| {
            w.write_all(text.as_bytes())
        })?)
    }

    /// Reads a record (at most [`MAX_RECORD_BYTES`]); a wrong format or
    /// version, or a field that does not parse, is an error naming it.
    pub fn read(path: &Path) -> Result<Self, RecordError> {
        let malformed = |reason: String| RecordError::Malformed {
            path: path.display().to_string(),
            reason,
        };
        let text = crate::files::read_text_capped(path, MAX_RECORD_BYTES, "grasp record")?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| malformed(e.to_string()))?;
        let format = value.get("format").and_then(|f| f.as_str());
        let version = value.get("version").and_then(|v| v.as_u64());
        if format != Some(RECORD_FORMAT) || version != Some(u64::from(RECORD_VERSION)) {
            let shown = |v: Option<String>| v.unwrap_or_else(|| "none".into());
            return Err(malformed(format!(
                "format {}, version {}: this build reads `{RECORD_FORMAT}` version {RECORD_VERSION}",
                shown(format.map(|f| format!("`{f}`"))),
                shown(version.map(|v| v.to_string()))
            )));
        }
        let record: Self = serde_json::from_str(&text).map_err(|e| {
            let field = field_at(&text, e.line(), e.column())
                .map_or(String::new(), |f| format!(" (field `{f}`)"));
            malformed(format!("{e}{field}"))
        })?;
        if let Some(hash) = record
            .scene_hash
            .as_ref()
            .filter(|h| h.len() != 16 || !h.bytes().all(|b| b.is_ascii_hexdigit()))
        {
            return Err(malformed(format!(
                "`scene_hash` {hash:?} is not 16 hex digits"
            )));
        }
        Ok(record)
    }
}

/// The key of the JSON field whose value holds the 1-based `line` and
/// `column` of `text`: the last `"key":` on that line before the column (each
/// field of a pretty-printed record has its own line).
fn field_at(text: &str, line: usize, column: usize) -> Option<String> {
    let line = text.lines().nth(line.checked_sub(1)?)?;
    let before = line.get(..column.min(line.len()))?;
    let colon = before.rfind("\":")?;
    let start = before[..colon].rfind('"')?;
    Some(before[start + 1..colon].to_string())
}

impl Outcome {
    /// The outcome with the object's trajectory dropped (it is in the run's
    /// JSON, not in the record).
    fn without_trajectory(self) -> Self {
        match self {
            Outcome::Grasp {
                settings,
                mut report,
            } => {
                report.trajectory.clear();
                Outcome::Grasp { settings, report }
            }
            Outcome::Place {
                settings,
                mut report,
            } => {
                report.trajectory.clear();
                Outcome::Place { settings, report }
            }
        }
    }
}

/// The recorded joint names of `what` must be the model's `joints`.
fn check_joints(
    what: &str,
    recorded: &[String],
    joints: &[crate::scene::RobotJoint],
) -> Result<(), RecordError> {
    let model: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
    if recorded != model.as_slice() {
        return Err(RecordError::Mismatch(format!(
            "the record's {what} joints [{}] are not the model's [{}]",
            recorded.join(", "),
            model.join(", ")
        )));
    }
    Ok(())
}

fn pose7(p: [f64; 3], q: [f64; 4]) -> [f64; 7] {
    [p[0], p[1], p[2], q[0], q[1], q[2], q[3]]
}
