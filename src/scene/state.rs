//! Joint values by name: how states are read from and written to JSON files.
//!
//! The format is a JSON object from joint name to value: a number for a hinge or
//! slide joint [rad or m], a list of 7 numbers `(x, y, z, qw, qx, qy, qz)` for a
//! free joint, 4 for a ball joint. It is what `--qpos FILE.json` reads (or the
//! `qpos` of a state file, [`super::StateFile`], such as `final_state.json`);
//! joints that a file does not name keep their start values.

use std::collections::BTreeMap;
use std::path::Path;

use mujoco_rs::prelude::{MjModel, MjtJoint, MjtObjBase};
use serde::{Deserialize, Serialize};

use super::{Scene, SceneError, StateFile};

/// One joint's coordinates: a scalar for 1-dof joints, a list otherwise.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum JointValue {
    /// A hinge angle \[rad\] or slide position \[m\].
    Scalar(f64),
    /// Free (7) or ball (4) joint coordinates.
    List(Vec<f64>),
}

impl<'de> Deserialize<'de> for JointValue {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let value = serde_json::Value::deserialize(deserializer)?;
        Self::from_json(&value).map_err(serde::de::Error::custom)
    }
}

impl JointValue {
    /// A number, or a list of numbers; otherwise says what was found.
    fn from_json(value: &serde_json::Value) -> Result<Self, String> {
        let expected = "expected a number or a list of numbers";
        match value {
            serde_json::Value::Number(n) => n
                .as_f64()
                .map(JointValue::Scalar)
                .ok_or_else(|| expected.to_string()),
            serde_json::Value::Array(items) => items
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    v.as_f64()
                        .ok_or_else(|| format!("{expected}, found {v} at position {k}"))
                })
                .collect::<Result<Vec<f64>, _>>()
                .map(JointValue::List),
            other => Err(format!("{expected}, found {other}")),
        }
    }

    fn as_slice(&self) -> &[f64] {
        match self {
            JointValue::Scalar(v) => std::slice::from_ref(v),
            JointValue::List(v) => v,
        }
    }
}

/// Joint coordinates by joint name (sorted, so files are stable).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct JointValues(pub BTreeMap<String, JointValue>);

/// Number of `qpos` coordinates of a joint type.
fn qpos_width(kind: MjtJoint) -> usize {
    match kind {
        MjtJoint::mjJNT_FREE => 7,
        MjtJoint::mjJNT_BALL => 4,
        _ => 1,
    }
}

impl JointValues {
    /// Reads a JSON file of joint values, of at most
    /// [`MAX_JSON_BYTES`](crate::files::MAX_JSON_BYTES) (16 MiB).
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = crate::files::read_text_capped(path, crate::files::MAX_JSON_BYTES, "JSON file")?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| SceneError::JointValues(format!("{}: {e}", path.display())))?;
        Self::from_json_or_state(&value)
            .map_err(|e| SceneError::JointValues(format!("{}: {e}", path.display())))
    }

    /// Joint values from a parsed JSON object from joint name to value, or
    /// from a state file (`"format": "dexgrasp-state"`), whose `qpos` it takes.
    pub fn from_json_or_state(value: &serde_json::Value) -> Result<Self, String> {
        if value.get("format").is_none() {
            return Self::from_json(value, "");
        }
        let state: StateFile =
            serde_json::from_value(value.clone()).map_err(|e| format!("state file: {e}"))?;
        state.check().map_err(|e| e.to_string())?;
        Ok(state.qpos)
    }

    /// Joint values from a parsed JSON object; errors name the field, `{prefix}{joint}`
    /// (e.g. `initial.ff_j1: expected a number or a list of numbers, found "a"`).
    pub fn from_json(value: &serde_json::Value, prefix: &str) -> Result<Self, String> {
        let map = value.as_object().ok_or_else(|| {
            let at = prefix.trim_end_matches('.');
            let at = if at.is_empty() { "the file" } else { at };
            format!("{at}: expected a JSON object from joint name to number or list, found {value}")
        })?;
        map.iter()
            .map(|(name, v)| {
                JointValue::from_json(v)
                    .map(|j| (name.clone(), j))
                    .map_err(|e| format!("{prefix}{name}: {e}"))
            })
            .collect::<Result<BTreeMap<_, _>, _>>()
            .map(Self)
    }

    /// Every named joint of the model, read from `qpos`.
    pub fn from_qpos(model: &MjModel, qpos: &[f64]) -> Self {
        let mut map = BTreeMap::new();
        for j in 0..model.ffi().njnt as usize {
            let Some(name) = model.id_to_name(MjtObjBase::mjOBJ_JOINT, j) else {
                continue;
            };
            let adr = model.jnt_qposadr()[j] as usize;
            let width = qpos_width(model.jnt_type()[j]);
            let value = match width {
                1 => JointValue::Scalar(qpos[adr]),
                _ => JointValue::List(qpos[adr..adr + width].to_vec()),
            };
            map.insert(name.to_string(), value);
        }
        Self(map)
    }

    /// `base` with the named joints overwritten. Unknown names, wrong lengths and
    /// non-finite values are errors; hinge values outside the joint's limits are
    /// errors too (a state the robot cannot be in).
    pub fn apply(&self, scene: &Scene, base: &[f64]) -> Result<Vec<f64>, SceneError> {
        let model = scene.model();
        let mut qpos = base.to_vec();
        for (name, value) in &self.0 {
            let j = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, name)
                .ok_or_else(|| SceneError::JointValues(unknown_joint(model, name)))?;
            let values = value.as_slice();
            let width = qpos_width(model.jnt_type()[j]);
            if values.len() != width {
                return Err(SceneError::JointValues(format!(
                    "joint `{name}` takes {width} value(s), got {}",
                    values.len()
                )));
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(SceneError::JointValues(format!(
                    "joint `{name}` has a non-finite value"
                )));
            }
            if let Some(joint) = scene.handles().joint_by_name(name) {
                let (lo, hi) = joint.range;
                if !(lo - 1e-9..=hi + 1e-9).contains(&values[0]) {
                    return Err(SceneError::JointValues(format!(
                        "joint `{name}` = {} is outside its range [{lo}, {hi}]",
                        values[0]
                    )));
                }
            }
            let adr = model.jnt_qposadr()[j] as usize;
            qpos[adr..adr + width].copy_from_slice(values);
        }
        Ok(qpos)
    }
}

fn unknown_joint(model: &MjModel, name: &str) -> String {
    let names: Vec<&str> = (0..model.ffi().njnt as usize)
        .filter_map(|j| model.id_to_name(MjtObjBase::mjOBJ_JOINT, j))
        .collect();
    format!(
        "unknown joint `{name}` (the model has: {})",
        names.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObjectSpec;

    fn scene() -> Scene {
        Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap()
    }

    fn parse(json: &str) -> JointValues {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn round_trip_through_json() {
        let scene = scene();
        let values = JointValues::from_qpos(scene.model(), &scene.start().qpos);
        let text = serde_json::to_string(&values).unwrap();
        let again: JointValues = serde_json::from_str(&text).unwrap();
        let qpos = again
            .apply(&scene, &vec![0.0; scene.start().qpos.len()])
            .unwrap();
        assert_eq!(qpos, scene.start().qpos);
    }

    #[test]
    fn parse_errors_name_the_joint() {
        let v: serde_json::Value = serde_json::from_str(r#"{"ff_j1": "a"}"#).unwrap();
        let e = JointValues::from_json(&v, "initial.").unwrap_err();
        assert!(
            e.starts_with("initial.ff_j1: expected a number or a list"),
            "{e}"
        );
        let v: serde_json::Value = serde_json::from_str(r#"{"object": [1, null]}"#).unwrap();
        assert!(
            JointValues::from_json(&v, "")
                .unwrap_err()
                .starts_with("object: ")
        );
        let e = serde_json::from_str::<JointValues>(r#"{"ff_j1": true}"#).unwrap_err();
        assert!(!e.to_string().contains("untagged"), "{e}");
    }

    #[test]
    fn bad_values_are_rejected_with_reasons() {
        let scene = scene();
        let base = scene.start().qpos.clone();
        let err = parse(r#"{"elbow": 1.0}"#).apply(&scene, &base).unwrap_err();
        assert!(err.to_string().contains("unknown joint `elbow`"));
        let err = parse(r#"{"object": [1, 2]}"#)
            .apply(&scene, &base)
            .unwrap_err();
        assert!(err.to_string().contains("takes 7"));
        let err = parse(r#"{"right_j0": 100.0}"#)
            .apply(&scene, &base)
            .unwrap_err();
        assert!(err.to_string().contains("outside its range"));
        let moved = parse(r#"{"right_j0": 0.5}"#).apply(&scene, &base).unwrap();
        let j0 = scene.handles().arm_joints[0].qpos_adr;
        assert_eq!(moved[j0], 0.5);
    }
}
