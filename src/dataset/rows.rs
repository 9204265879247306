//! One row per grasp, and its Arrow schema (the Parquet columns).

use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, FixedSizeListBuilder, Float64Builder, ListBuilder, StringBuilder, UInt8Builder,
    UInt32Builder, UInt64Builder,
};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};
use nalgebra::{Quaternion, UnitQuaternion};

use crate::math::Vec3;
use crate::record::{GraspRecord, Outcome};

/// One grasp of a dataset: the fields of its grasp record, flat.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspRow {
    /// Global index: object index × grasps per object + grasp index.
    pub unit: u64,
    /// The object's place in the dataset's list.
    pub object_index: u32,
    /// The object's label.
    pub object: String,
    /// The object's spec (paths absolute).
    pub object_spec: String,
    /// The grasp's index within its object.
    pub grasp_index: u32,
    /// The dataset's seed.
    pub seed: u64,
    /// Scale of the object's shape.
    pub scale: f64,
    /// Object pose, world frame (x, y, z, qw, qx, qy, qz).
    pub object_pose: [f64; 7],
    /// Mass \[kg\].
    pub mass: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// The drawn approach's palm normal, world frame.
    pub approach_normal: [f64; 3],
    /// The drawn approach's finger direction, world frame.
    pub approach_fingers: [f64; 3],
    /// Palm site pose, world frame.
    pub palm_pose: [f64; 7],
    /// Palm site pose in the object's frame.
    pub palm_pose_object: [f64; 7],
    /// Hand root pose, world frame.
    pub hand_root_pose: [f64; 7],
    /// Arm joints \[rad\].
    pub arm: Vec<f64>,
    /// Hand pre-grasp \[rad\].
    pub pregrasp: Vec<f64>,
    /// Hand grasp \[rad\].
    pub grasp: Vec<f64>,
    /// Hand squeeze targets \[rad\].
    pub squeeze: Vec<f64>,
    /// Synthesis reached force closure with margin.
    pub synthesis_success: bool,
    /// Why not.
    pub synthesis_reason: Option<String>,
    /// Q+ of the contacts.
    pub q_plus: Option<f64>,
    /// Q− of the contacts.
    pub q_minus: Option<f64>,
    /// Ferrari–Canny ε.
    pub epsilon: Option<f64>,
    /// Palm distance of the grasp \[m\].
    pub grasp_height: f64,
    /// Synthesis succeeded and the lift held: the grasp is valid.
    pub success: bool,
    /// Why the grasp failed, one line.
    pub failure: Option<String>,
    /// Disturbance pushes passed (0–6).
    pub disturbance_passed: Option<u8>,
    /// The same under the 2 cm rule.
    pub disturbance_passed_strict: Option<u8>,
    /// Deepest hand–object penetration at the start of the lift \[m\].
    pub penetration: Option<f64>,
    /// Simulated time \[s\].
    pub simulated_seconds: f64,
    /// Synthesis time \[ms\] (wall clock: not reproducible).
    pub synthesis_ms: f64,
    /// Synthesis and validation time \[ms\] (wall clock: not reproducible).
    pub total_ms: f64,
}

impl GraspRow {
    /// The row of `record` (with its validation outcome), unit `unit`.
    pub fn of(
        unit: u64,
        object_index: u32,
        grasp_index: u32,
        seed: u64,
        record: &GraspRecord,
        total_ms: f64,
    ) -> Self {
        let object = record.object.as_ref();
        let quality = record.synthesis.quality.as_ref();
        let report = match &record.outcome {
            Some(Outcome::Grasp { report, .. }) => Some(report),
            _ => None,
        };
        let disturbance = report.and_then(|r| r.disturbance.as_ref());
        let approach = record.synthesis_settings.approaches.first();
        let vec3 = |v: Option<&Vec3>| v.map_or([f64::NAN; 3], |v| [v.x, v.y, v.z]);
        let object_pose = object.map_or([f64::NAN; 7], |o| o.pose);
        let held = report.is_some_and(|r| r.success);
        let failure = match (&record.synthesis.reason, report) {
            (Some(why), _) => Some(format!("synthesis: {why}")),
            (None, Some(r)) => r.failure.as_ref().map(|f| format!("physics: {f}")),
            (None, None) => Some("not validated: no pre-grasp".into()),
        };
        Self {
            unit,
            object_index,
            object: record.label.clone(),
            object_spec: object.map_or(String::new(), |o| o.spec.clone()),
            grasp_index,
            seed,
            scale: object.map_or(1.0, |o| o.scale),
            object_pose,
            mass: object.map_or(f64::NAN, |o| o.mass),
            friction: object.map_or(f64::NAN, |o| o.friction),
            approach_normal: vec3(approach.map(|a| &a.direction)),
            approach_fingers: vec3(approach.map(|a| &a.fingers)),
            palm_pose: record.palm_pose,
            palm_pose_object: relative_pose(&object_pose, &record.palm_pose),
            hand_root_pose: record.hand_root_pose,
            arm: record.arm.clone(),
            pregrasp: record.pregrasp.clone(),
            grasp: record.grasp.clone(),
            squeeze: record.squeeze.clone(),
            synthesis_success: record.synthesis.success,
            synthesis_reason: record.synthesis.reason.clone(),
            q_plus: quality.map(|q| q.q_plus),
            q_minus: quality.and_then(|q| q.q_minus),
            epsilon: quality.map(|q| q.epsilon),
            grasp_height: record.synthesis.grasp_height,
            success: record.synthesis.success && held,
            failure: if record.synthesis.success && held {
                None
            } else {
                failure
            },
            disturbance_passed: disturbance.map(|d| d.passed as u8),
            disturbance_passed_strict: disturbance.map(|d| d.passed_strict as u8),
            penetration: report.map(|r| r.penetration),
            simulated_seconds: report.map_or(0.0, |r| r.simulated_seconds),
            synthesis_ms: record.synthesis.synthesis_ms,
            total_ms,
        }
    }
}

impl GraspRow {
    /// The row of a grasp whose simulation diverged: the object and the
    /// draw, no joint vectors or metrics, `failure` saying so.
    #[allow(clippy::too_many_arguments)]
    pub fn unstable(
        unit: u64,
        object_index: u32,
        grasp_index: u32,
        seed: u64,
        object: &crate::scene::ObjectSpec,
        draw: &super::Draw,
        error: &str,
        total_ms: f64,
    ) -> Self {
        let a = &draw.approach;
        Self {
            unit,
            object_index,
            object: object.label.clone(),
            object_spec: object.spec.clone(),
            grasp_index,
            seed,
            scale: object.scale,
            object_pose: object.free_joint_qpos(),
            mass: object.mass,
            friction: object.friction,
            approach_normal: [a.direction.x, a.direction.y, a.direction.z],
            approach_fingers: [a.fingers.x, a.fingers.y, a.fingers.z],
            palm_pose: [f64::NAN; 7],
            palm_pose_object: [f64::NAN; 7],
            hand_root_pose: [f64::NAN; 7],
            arm: Vec::new(),
            pregrasp: Vec::new(),
            grasp: Vec::new(),
            squeeze: Vec::new(),
            synthesis_success: false,
            synthesis_reason: None,
            q_plus: None,
            q_minus: None,
            epsilon: None,
            grasp_height: f64::NAN,
            success: false,
            failure: Some(format!("physics: {error}")),
            disturbance_passed: None,
            disturbance_passed_strict: None,
            penetration: None,
            simulated_seconds: 0.0,
            synthesis_ms: 0.0,
            total_ms,
        }
    }
}

/// Pose b in the frame of pose a (both x, y, z, qw, qx, qy, qz):
/// (R_aᵀ (p_b − p_a), q_a⁻¹ q_b).
pub fn relative_pose(a: &[f64; 7], b: &[f64; 7]) -> [f64; 7] {
    let quat =
        |p: &[f64; 7]| UnitQuaternion::from_quaternion(Quaternion::new(p[3], p[4], p[5], p[6]));
    let (qa, qb) = (quat(a), quat(b));
    let p = qa.inverse() * Vec3::new(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    let q = qa.inverse() * qb;
    [p.x, p.y, p.z, q.w, q.i, q.j, q.k]
}

/// Columns whose values are wall-clock times, so differ between runs.
pub const TIMING_COLUMNS: [&str; 2] = ["synthesis_ms", "total_ms"];

fn fixed(name: &str, n: i32) -> Field {
    let item = Arc::new(Field::new("item", DataType::Float64, false));
    Field::new(name, DataType::FixedSizeList(item, n), false)
}

fn list(name: &str) -> Field {
    let item = Arc::new(Field::new("item", DataType::Float64, false));
    Field::new(name, DataType::List(item), false)
}

/// The Arrow schema of the rows, in column order.
pub fn schema() -> SchemaRef {
    use DataType::{Boolean, Float64, UInt8, UInt32, UInt64, Utf8};
    let f = |name: &str, t: DataType, null: bool| Field::new(name, t, null);
    Arc::new(Schema::new(vec![
        f("unit", UInt64, false),
        f("object_index", UInt32, false),
        f("object", Utf8, false),
        f("object_spec", Utf8, false),
        f("grasp_index", UInt32, false),
        f("seed", UInt64, false),
        f("scale", Float64, false),
        fixed("object_pose", 7),
        f("mass", Float64, false),
        f("friction", Float64, false),
        fixed("approach_normal", 3),
        fixed("approach_fingers", 3),
        fixed("palm_pose", 7),
        fixed("palm_pose_object", 7),
        fixed("hand_root_pose", 7),
        list("arm"),
        list("pregrasp"),
        list("grasp"),
        list("squeeze"),
        f("synthesis_success", Boolean, false),
        f("synthesis_reason", Utf8, true),
        f("q_plus", Float64, true),
        f("q_minus", Float64, true),
        f("epsilon", Float64, true),
        f("grasp_height", Float64, false),
        f("success", Boolean, false),
        f("failure", Utf8, true),
        f("disturbance_passed", UInt8, true),
        f("disturbance_passed_strict", UInt8, true),
        f("penetration", Float64, true),
        f("simulated_seconds", Float64, false),
        f("synthesis_ms", Float64, false),
        f("total_ms", Float64, false),
    ]))
}

/// Rows as one record batch of [`schema`].
pub fn to_batch(rows: &[GraspRow]) -> Result<RecordBatch, ArrowError> {
    let u64s = |get: fn(&GraspRow) -> u64| {
        let mut b = UInt64Builder::new();
        rows.iter().for_each(|r| b.append_value(get(r)));
        Arc::new(b.finish()) as ArrayRef
    };
    let u32s = |get: fn(&GraspRow) -> u32| {
        let mut b = UInt32Builder::new();
        rows.iter().for_each(|r| b.append_value(get(r)));
        Arc::new(b.finish()) as ArrayRef
    };
    let u8s = |get: fn(&GraspRow) -> Option<u8>| {
        let mut b = UInt8Builder::new();
        rows.iter().for_each(|r| b.append_option(get(r)));
        Arc::new(b.finish()) as ArrayRef
    };
    let f64s = |get: fn(&GraspRow) -> Option<f64>| {
        let mut b = Float64Builder::new();
        rows.iter().for_each(|r| b.append_option(get(r)));
        Arc::new(b.finish()) as ArrayRef
    };
    let bools = |get: fn(&GraspRow) -> bool| {
        let mut b = BooleanBuilder::new();
        rows.iter().for_each(|r| b.append_value(get(r)));
        Arc::new(b.finish()) as ArrayRef
    };
    let strings = |get: fn(&GraspRow) -> Option<&str>| {
        let mut b = StringBuilder::new();
        rows.iter().for_each(|r| b.append_option(get(r)));
        Arc::new(b.finish()) as ArrayRef
    };
    let fixed_lists = |n: i32, get: fn(&GraspRow) -> &[f64]| {
        let mut b = FixedSizeListBuilder::new(Float64Builder::new(), n)
            .with_field(Arc::new(Field::new("item", DataType::Float64, false)));
        for r in rows {
            b.values().append_slice(get(r));
            b.append(true);
        }
        Arc::new(b.finish()) as ArrayRef
    };
    let lists = |get: fn(&GraspRow) -> &[f64]| {
        let mut b = ListBuilder::new(Float64Builder::new()).with_field(Arc::new(Field::new(
            "item",
            DataType::Float64,
            false,
        )));
        for r in rows {
            b.values().append_slice(get(r));
            b.append(true);
        }
        Arc::new(b.finish()) as ArrayRef
    };
    let columns = vec![
        u64s(|r| r.unit),
        u32s(|r| r.object_index),
        strings(|r| Some(&r.object)),
        strings(|r| Some(&r.object_spec)),
        u32s(|r| r.grasp_index),
        u64s(|r| r.seed),
        f64s(|r| Some(r.scale)),
        fixed_lists(7, |r| &r.object_pose),
        f64s(|r| Some(r.mass)),
        f64s(|r| Some(r.friction)),
        fixed_lists(3, |r| &r.approach_normal),
        fixed_lists(3, |r| &r.approach_fingers),
        fixed_lists(7, |r| &r.palm_pose),
        fixed_lists(7, |r| &r.palm_pose_object),
        fixed_lists(7, |r| &r.hand_root_pose),
        lists(|r| &r.arm),
        lists(|r| &r.pregrasp),
        lists(|r| &r.grasp),
        lists(|r| &r.squeeze),
        bools(|r| r.synthesis_success),
        strings(|r| r.synthesis_reason.as_deref()),
        f64s(|r| r.q_plus),
        f64s(|r| r.q_minus),
        f64s(|r| r.epsilon),
        f64s(|r| Some(r.grasp_height)),
        bools(|r| r.success),
        strings(|r| r.failure.as_deref()),
        u8s(|r| r.disturbance_passed),
        u8s(|r| r.disturbance_passed_strict),
        f64s(|r| r.penetration),
        f64s(|r| Some(r.simulated_seconds)),
        f64s(|r| Some(r.synthesis_ms)),
        f64s(|r| Some(r.total_ms)),
    ];
    RecordBatch::try_new(schema(), columns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_pose_inverts_the_frame() {
        let half = 0.3f64;
        let a = [1.0, 2.0, 3.0, half.cos(), 0.0, 0.0, half.sin()];
        let b = [1.5, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0];
        let r = relative_pose(&a, &b);
        let turn = UnitQuaternion::from_scaled_axis(Vec3::z() * 0.6);
        let back = turn * Vec3::new(r[0], r[1], r[2]);
        assert!((back - Vec3::new(0.5, 0.0, 0.0)).norm() < 1e-12);
        let same = relative_pose(&a, &a);
        assert!(same[..3].iter().all(|v| v.abs() < 1e-12) && (same[3].abs() - 1.0).abs() < 1e-12);
    }
}
