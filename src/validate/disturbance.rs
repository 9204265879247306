//! The disturbance test of DexGraspBench: with gravity off and the hand held
//! still, push the object with a force the size of its weight along ±x, ±y, ±z.

use std::sync::Arc;

use mujoco_rs::prelude::{MjData, MjtState};

use super::lift::object_rotation;
use super::report::{DisturbanceReport, Push};
use super::simulate::step_checked;
use super::timeline::steps_of;
use super::{ValidationError, ValidationSettings};
use crate::math::Vec3;
use crate::scene::{BodyId, Data, Scene, weightless};

/// The six push directions (world frame) and their labels.
const DIRECTIONS: [(&str, [f64; 3]); 6] = [
    ("+x", [1.0, 0.0, 0.0]),
    ("-x", [-1.0, 0.0, 0.0]),
    ("+y", [0.0, 1.0, 0.0]),
    ("-y", [0.0, -1.0, 0.0]),
    ("+z", [0.0, 0.0, 1.0]),
    ("-z", [0.0, 0.0, -1.0]),
];

/// Steps between two measurements of the object during a push (10 ms).
const CHECK_STEPS: usize = 5;

/// The state that every push starts from: `mj_getState` with
/// `mjSTATE_INTEGRATION` (time, positions, velocities, controls, warm start, …).
pub(super) struct GraspedState(Box<[f64]>);

impl GraspedState {
    /// Saves `data`'s state.
    pub(super) fn save(data: &Data) -> Self {
        Self(data.state(MjtState::mjSTATE_INTEGRATION as u32))
    }
}

/// Runs the six pushes, each from `grasped`, in the scene's [`weightless`] model
/// (gravity off, the world's static geoms not colliding, so that nothing but the
/// hand holds the object; the servos keep their grasp targets, so the hand is
/// held still). The force F = m·a (m the object body's mass) is applied at the
/// object's centre of mass through `xfrc_applied`. A push passes when, during
/// its whole duration, the object's centre moves less than the displacement
/// limit from where it started and the object turns less than the angle limit;
/// a push stops early once it has failed both rules.
pub(super) fn disturb(
    scene: &Scene,
    object: BodyId,
    grasped: &GraspedState,
    settings: &ValidationSettings,
) -> Result<DisturbanceReport, ValidationError> {
    let model = Arc::new(weightless(scene.model()));
    let mut data = MjData::new(model);
    let force = scene.model().body_mass()[object.0] * settings.disturbance_acceleration;
    let mut pushes = Vec::with_capacity(DIRECTIONS.len());
    let mut simulated_seconds = 0.0;
    for (direction, axis) in DIRECTIONS {
        data.set_state(&grasped.0, MjtState::mjSTATE_INTEGRATION as u32)
            .map_err(|e| ValidationError::Internal(format!("restoring the grasp: {e}")))?;
        data.forward();
        let start = data.time();
        pushes.push(push(
            &mut data,
            object,
            direction,
            Vec3::from(axis) * force,
            settings,
        )?);
        simulated_seconds += data.time() - start;
    }
    Ok(DisturbanceReport {
        force,
        passed: pushes.iter().filter(|p| p.passed).count(),
        passed_strict: pushes.iter().filter(|p| p.passed_strict).count(),
        pushes,
        simulated_seconds,
    })
}

/// One push of `force` [N] on `object`.
fn push(
    data: &mut Data,
    object: BodyId,
    direction: &'static str,
    force: Vec3,
    settings: &ValidationSettings,
) -> Result<Push, ValidationError> {
    let b = object.0;
    let p0 = Vec3::from(data.xpos()[b]);
    let r0 = object_rotation(data, object);
    data.xfrc_applied_mut()[b] = [force.x, force.y, force.z, 0.0, 0.0, 0.0];
    let max_angle = settings.disturbance_max_angle_deg.to_radians();
    let (mut displacement, mut angle): (f64, f64) = (0.0, 0.0);
    let steps = steps_of(settings.disturbance_duration, data.model_opt().timestep);
    for _ in 0..steps.div_ceil(CHECK_STEPS) {
        step_checked(data, CHECK_STEPS)?;
        displacement = displacement.max((Vec3::from(data.xpos()[b]) - p0).norm());
        angle = angle.max(r0.angle_to(&object_rotation(data, object)));
        if displacement >= settings.disturbance_max_displacement || angle >= max_angle {
            break;
        }
    }
    let turned_little = angle < max_angle;
    Ok(Push {
        direction,
        displacement,
        angle_deg: angle.to_degrees(),
        passed: turned_little && displacement < settings.disturbance_max_displacement,
        passed_strict: turned_little && displacement < settings.disturbance_strict_displacement,
    })
}
