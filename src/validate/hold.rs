//! Holding the start posture: do the servos keep the arm still, and does the
//! object stay where it was put?

use serde::Serialize;

use super::simulate::{SimulationError, step_checked};
use crate::scene::Scene;

/// What happened while the servos held the start posture.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoldReport {
    /// Simulated time \[s\].
    pub seconds: f64,
    /// Largest distance of the palm site from its start position during the hold \[m\].
    pub palm_drift_max: f64,
    /// Palm-site distance from its start position at the end \[m\].
    pub palm_drift_final: f64,
    /// Distance the object's centre moved \[m\] (0 when the scene has no object).
    pub object_displacement: f64,
    /// Height of the object's centre above the table top at the end \[m\].
    pub object_height_above_table: Option<f64>,
}

/// Steps the scene from its start state for `seconds`, servos holding the
/// start targets, and measures palm drift ‖p(t) − p(0)‖ and object displacement.
pub fn hold_start(scene: &Scene, seconds: f64) -> Result<HoldReport, SimulationError> {
    let mut data = scene.start_data();
    let h = scene.handles();
    let palm = h.palm.0;
    let p0 = data.site_xpos()[palm];
    let object_start = h.object.as_ref().map(|o| data.xpos()[o.body.0]);
    let dt = scene.model().opt().timestep;
    let steps = (seconds / dt).round() as usize;
    let mut drift_max: f64 = 0.0;
    let chunk = 10;
    for _ in 0..steps.div_ceil(chunk) {
        step_checked(&mut data, chunk)?;
        drift_max = drift_max.max(distance(&data.site_xpos()[palm], &p0));
    }
    let object_end = h.object.as_ref().map(|o| data.xpos()[o.body.0]);
    Ok(HoldReport {
        seconds: data.time(),
        palm_drift_max: drift_max,
        palm_drift_final: distance(&data.site_xpos()[palm], &p0),
        object_displacement: match (object_start, object_end) {
            (Some(a), Some(b)) => distance(&a, &b),
            _ => 0.0,
        },
        object_height_above_table: object_end.map(|p| p[2] - crate::scene::TABLE_TOP_Z),
    })
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}
