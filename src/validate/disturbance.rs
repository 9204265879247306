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

/// A saved simulation state (the grasp, the released grasp): `mj_getState` with
/// `mjSTATE_INTEGRATION` (time, positions, velocities, controls, warm start, …).
pub(super) struct SavedState(Box<[f64]>);

impl SavedState {
    /// Saves `data`'s state.
    pub(super) fn save(data: &Data) -> Self {
        Self(data.state(MjtState::mjSTATE_INTEGRATION as u32))
    }
}

/// Runs the disturbance test in the scene's [`weightless`] model: gravity off and
/// the world's static geoms not colliding, so that nothing but the hand holds the
/// object, and the servos keep their grasp targets, so the hand is held still.
///
/// The grasp was squeezed against the table under gravity, so it is not in
/// equilibrium there: first the object is *released* for the release duration,
/// without any push, and the grip finds its own equilibrium (how far the object
/// went is reported). Then six pushes, each from that released state: the force
/// F = m·a (m the object body's mass) at the object's centre of mass through
/// `xfrc_applied`. A push passes when, during its whole duration, the object's
/// centre moves less than the displacement limit from where the push started and
/// the object turns less than the angle limit; a push stops early once it has
/// failed both rules.
pub(super) fn disturb(
    scene: &Scene,
    object: BodyId,
    grasped: &SavedState,
    settings: &ValidationSettings,
) -> Result<DisturbanceReport, ValidationError> {
    let mut data = MjData::new(Arc::new(weightless(scene.model())));
    restore(&mut data, grasped)?;
    let start = data.time();
    let release = push(
        &mut data,
        object,
        Vec3::zeros(),
        settings.disturbance_release_duration,
        None,
    )?;
    let released = SavedState::save(&data);
    let mut simulated_seconds = data.time() - start;
    let force = scene.model().body_mass()[object.0] * settings.disturbance_acceleration;
    let mut pushes = Vec::with_capacity(DIRECTIONS.len());
    for (direction, axis) in DIRECTIONS {
        restore(&mut data, &released)?;
        let start = data.time();
        let limits = (
            settings.disturbance_max_displacement,
            settings.disturbance_max_angle_deg.to_radians(),
        );
        let (displacement, angle) = push(
            &mut data,
            object,
            Vec3::from(axis) * force,
            settings.disturbance_duration,
            Some(limits),
        )?;
        simulated_seconds += data.time() - start;
        let turned_little = angle < limits.1;
        pushes.push(Push {
            direction,
            displacement,
            angle_deg: angle.to_degrees(),
            passed: turned_little && displacement < settings.disturbance_max_displacement,
            passed_strict: turned_little && displacement < settings.disturbance_strict_displacement,
        });
    }
    Ok(DisturbanceReport {
        force,
        release_displacement: release.0,
        release_angle_deg: release.1.to_degrees(),
        passed: pushes.iter().filter(|p| p.passed).count(),
        passed_strict: pushes.iter().filter(|p| p.passed_strict).count(),
        pushes,
        simulated_seconds,
    })
}

/// Puts `data` in the saved state and runs `mj_forward`.
fn restore(data: &mut Data, state: &SavedState) -> Result<(), ValidationError> {
    data.set_state(&state.0, MjtState::mjSTATE_INTEGRATION as u32)
        .map_err(|e| ValidationError::Internal(format!("restoring the grasp: {e}")))?;
    data.forward();
    Ok(())
}

/// Pushes `object` with `force` \[N\] for `seconds` and returns the largest
/// displacement \[m\] of its centre and rotation \[rad\] from where it started. With
/// `limits` (displacement \[m\], angle \[rad\]) it stops as soon as one is reached.
fn push(
    data: &mut Data,
    object: BodyId,
    force: Vec3,
    seconds: f64,
    limits: Option<(f64, f64)>,
) -> Result<(f64, f64), ValidationError> {
    let b = object.0;
    let p0 = Vec3::from(data.xpos()[b]);
    let r0 = object_rotation(data, object);
    data.xfrc_applied_mut()[b] = [force.x, force.y, force.z, 0.0, 0.0, 0.0];
    let (mut displacement, mut angle): (f64, f64) = (0.0, 0.0);
    let steps = steps_of(seconds, data.model_opt().timestep);
    for _ in 0..steps.div_ceil(CHECK_STEPS) {
        step_checked(data, CHECK_STEPS)?;
        displacement = displacement.max((Vec3::from(data.xpos()[b]) - p0).norm());
        angle = angle.max(r0.angle_to(&object_rotation(data, object)));
        if limits.is_some_and(|(d, a)| displacement >= d || angle >= a) {
            break;
        }
    }
    Ok((displacement, angle))
}
