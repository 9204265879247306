//! A dataset's summary per object: how many grasps are valid, how diverse the
//! valid ones are, and what they cost.

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt32Type};
use arrow_array::{Array, RecordBatch};
use nalgebra::{Quaternion, UnitQuaternion};
use serde::Serialize;

use super::{DatasetError, DatasetSpec};
use crate::experiments::{Rate, percentile};
use crate::math::Vec3;

/// Two valid grasps are the same grasp when their palm positions in the
/// object's frame are closer than this \[m\]…
pub const DISTINCT_POSITION: f64 = 0.01;
/// …their palm orientations in the object's frame differ by less than this
/// \[deg\]…
pub const DISTINCT_ANGLE_DEG: f64 = 15.0;
/// …and no hand joint differs by more than this \[rad\].
pub const DISTINCT_JOINTS: f64 = 0.2;

/// One object's grasps.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectSummary {
    /// The object's label.
    pub object: String,
    /// Its spec.
    pub spec: String,
    /// Grasps attempted.
    pub grasps: usize,
    /// Valid grasps: synthesised with closure and held in the lift.
    pub valid: usize,
    /// valid / grasps with its 95 % Wilson interval.
    pub valid_rate: Rate,
    /// Valid grasps passing all six pushes.
    pub full_disturbance: usize,
    /// Valid grasps unlike every earlier one (in unit order): palm position
    /// ≥ [`DISTINCT_POSITION`] away, or palm orientation ≥
    /// [`DISTINCT_ANGLE_DEG`] off, or a hand joint ≥ [`DISTINCT_JOINTS`] off.
    pub distinct: usize,
    /// RMS distance of the valid grasps' palm positions (object frame) from
    /// their mean \[m\].
    pub palm_position_spread: f64,
    /// Mean angle between the valid grasps' palm orientations (object frame),
    /// over pairs \[deg\].
    pub palm_angle_spread_deg: f64,
    /// Mean over hand joints of the valid grasps' standard deviation \[rad\].
    pub joint_spread: f64,
    /// Median synthesis time \[ms\].
    pub median_synthesis_ms: f64,
    /// Mean simulated time per grasp \[s\].
    pub mean_simulated_seconds: f64,
}

/// The summary of a whole dataset.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The seed.
    pub seed: u64,
    /// Grasps per object.
    pub grasps_per_object: usize,
    /// Rows.
    pub grasps: usize,
    /// Valid rows.
    pub valid: usize,
    /// Per object, in the list's order.
    pub objects: Vec<ObjectSummary>,
}

/// One valid grasp's palm pose in the object's frame and its hand joints.
struct Kept {
    position: Vec3,
    turn: UnitQuaternion<f64>,
    joints: Vec<f64>,
}

impl Kept {
    fn same_as(&self, other: &Kept) -> bool {
        (self.position - other.position).norm() < DISTINCT_POSITION
            && self.turn.angle_to(&other.turn).to_degrees() < DISTINCT_ANGLE_DEG
            && self
                .joints
                .iter()
                .zip(&other.joints)
                .all(|(a, b)| (a - b).abs() < DISTINCT_JOINTS)
    }
}

impl Summary {
    /// The summary of the merged rows of `spec`.
    pub fn of(batch: &RecordBatch, spec: &DatasetSpec) -> Result<Self, DatasetError> {
        let column = |name: &str| {
            batch
                .column_by_name(name)
                .ok_or_else(|| DatasetError::Folder(format!("the rows have no `{name}` column")))
        };
        let object_index = column("object_index")?.as_primitive::<UInt32Type>().clone();
        let success = column("success")?.as_boolean().clone();
        let pushes = column("disturbance_passed")?
            .as_primitive::<arrow_array::types::UInt8Type>()
            .clone();
        let labels = column("object")?.as_string::<i32>().clone();
        let palm = column("palm_pose_object")?.as_fixed_size_list().clone();
        let grasp = column("grasp")?.as_list::<i32>().clone();
        let synthesis_ms = column("synthesis_ms")?
            .as_primitive::<Float64Type>()
            .clone();
        let simulated = column("simulated_seconds")?
            .as_primitive::<Float64Type>()
            .clone();
        let floats = |a: &dyn Array| a.as_primitive::<Float64Type>().values().to_vec();
        let mut objects = Vec::new();
        for (o, spec_text) in spec.objects.iter().enumerate() {
            let rows: Vec<usize> = (0..batch.num_rows())
                .filter(|&r| object_index.value(r) as usize == o)
                .collect();
            let valid: Vec<usize> = rows.iter().copied().filter(|&r| success.value(r)).collect();
            let kept: Vec<Kept> = valid
                .iter()
                .map(|&r| {
                    let p = floats(palm.value(r).as_ref());
                    Kept {
                        position: Vec3::new(p[0], p[1], p[2]),
                        turn: UnitQuaternion::from_quaternion(Quaternion::new(
                            p[3], p[4], p[5], p[6],
                        )),
                        joints: floats(grasp.value(r).as_ref()),
                    }
                })
                .collect();
            let mut distinct: Vec<&Kept> = Vec::new();
            for k in &kept {
                if !distinct.iter().any(|d| d.same_as(k)) {
                    distinct.push(k);
                }
            }
            let mut times: Vec<f64> = rows.iter().map(|&r| synthesis_ms.value(r)).collect();
            times.sort_by(f64::total_cmp);
            objects.push(ObjectSummary {
                object: rows
                    .first()
                    .map_or(String::new(), |&r| labels.value(r).to_string()),
                spec: spec_text.clone(),
                grasps: rows.len(),
                valid: valid.len(),
                valid_rate: Rate::wilson(valid.len(), rows.len()),
                full_disturbance: valid
                    .iter()
                    .filter(|&&r| pushes.is_valid(r) && pushes.value(r) == 6)
                    .count(),
                distinct: distinct.len(),
                palm_position_spread: position_spread(&kept),
                palm_angle_spread_deg: angle_spread(&kept),
                joint_spread: joint_spread(&kept),
                median_synthesis_ms: percentile(&times, 0.5),
                mean_simulated_seconds: rows.iter().map(|&r| simulated.value(r)).sum::<f64>()
                    / rows.len().max(1) as f64,
            });
        }
        Ok(Self {
            seed: spec.seed,
            grasps_per_object: spec.grasps_per_object,
            grasps: batch.num_rows(),
            valid: success.true_count(),
            objects,
        })
    }

    /// The summary as a Markdown table.
    pub fn markdown(&self) -> String {
        let mut out = format!(
            "{} grasps ({} per object, seed {}), {} valid.\n\n| object | grasps | valid [95 % CI] | 6/6 pushes | distinct | palm spread [mm] | palm angle spread [deg] | joint spread [rad] | synthesis ms (median) | simulated s (mean) |\n|---|---|---|---|---|---|---|---|---|---|\n",
            self.grasps, self.grasps_per_object, self.seed, self.valid
        );
        for o in &self.objects {
            out += &format!(
                "| {} | {} | {:.1} % [{:.1}, {:.1}] | {} | {} | {:.1} | {:.1} | {:.3} | {:.0} | {:.2} |\n",
                o.object,
                o.grasps,
                100.0 * o.valid_rate.rate,
                100.0 * o.valid_rate.low,
                100.0 * o.valid_rate.high,
                o.full_disturbance,
                o.distinct,
                o.palm_position_spread * 1e3,
                o.palm_angle_spread_deg,
                o.joint_spread,
                o.median_synthesis_ms,
                o.mean_simulated_seconds
            );
        }
        out
    }
}

fn position_spread(kept: &[Kept]) -> f64 {
    if kept.is_empty() {
        return 0.0;
    }
    let n = kept.len() as f64;
    let mean = kept.iter().map(|k| k.position).sum::<Vec3>() / n;
    (kept
        .iter()
        .map(|k| (k.position - mean).norm_squared())
        .sum::<f64>()
        / n)
        .sqrt()
}

/// Mean pairwise angle over the first 500 grasps (the rest add little).
fn angle_spread(kept: &[Kept]) -> f64 {
    let kept = &kept[..kept.len().min(500)];
    let (mut sum, mut pairs) = (0.0, 0usize);
    for (i, a) in kept.iter().enumerate() {
        for b in &kept[i + 1..] {
            sum += a.turn.angle_to(&b.turn).to_degrees();
            pairs += 1;
        }
    }
    if pairs == 0 { 0.0 } else { sum / pairs as f64 }
}

fn joint_spread(kept: &[Kept]) -> f64 {
    let Some(first) = kept.first() else {
        return 0.0;
    };
    let (n, dims) = (kept.len() as f64, first.joints.len());
    let std_of = |j: usize| {
        let mean = kept.iter().map(|k| k.joints[j]).sum::<f64>() / n;
        (kept
            .iter()
            .map(|k| (k.joints[j] - mean).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    };
    (0..dims).map(std_of).sum::<f64>() / dims.max(1) as f64
}
