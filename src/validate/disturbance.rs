//! Our disturbance test, after DexGraspBench's (its own is [`super::dexgraspbench_test`]):
//! with gravity off and the hand held still, push the object with a force the size of its weight along ±x, ±y, ±z.

use std::sync::Arc;

use mujoco_rs::prelude::{MjData, MjtState};

use super::lift::object_rotation;
use super::report::{DisturbanceReport, Push};
use super::rest::{RestWatch, check_runs, object_radius, object_speed, verdict_settled};
use super::simulate::step_checked;
use super::{ValidationError, ValidationSettings};
use crate::math::Vec3;
use crate::scene::{Data, ObjectHandles, Scene, weightless};

/// The six push directions (world frame) and their labels.
const DIRECTIONS: [(&str, [f64; 3]); 6] = [
    ("+x", [1.0, 0.0, 0.0]),
    ("-x", [-1.0, 0.0, 0.0]),
    ("+y", [0.0, 1.0, 0.0]),
    ("-y", [0.0, -1.0, 0.0]),
    ("+z", [0.0, 0.0, 1.0]),
    ("-z", [0.0, 0.0, -1.0]),
];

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
/// or until it is at rest ([`ValidationSettings::settled_speed`]), without any
/// push, and the grip finds its own equilibrium (how far the object went is
/// reported). Then six pushes, each from that released state: the force
/// F = m·a (m the object body's mass) at the object's centre of mass through
/// `xfrc_applied`. A push passes when, during its whole duration, the object's
/// centre moves less than the displacement limit from where the push started and
/// the object turns less than the angle limit. A push stops early once it has
/// failed both rules, or once the object has settled so that its verdict cannot
/// change (see [`ValidationSettings::settled_speed`]).
pub(super) fn disturb(
    scene: &Scene,
    object: &ObjectHandles,
    grasped: &SavedState,
    settings: &ValidationSettings,
) -> Result<DisturbanceReport, ValidationError> {
    let mut data = MjData::new(Arc::new(weightless(scene.model())));
    restore(&mut data, grasped)?;
    let start = data.time();
    let rule = PushRule::new(settings, object_radius(&data, object));
    let release = push(
        &mut data,
        object,
        (Vec3::zeros(), settings.disturbance_release_duration),
        &rule,
        |_, resting, _| resting,
    )?;
    let released = SavedState::save(&data);
    let mut simulated_seconds = data.time() - start;
    let force = scene.model().body_mass()[object.body.0] * settings.disturbance_acceleration;
    let mut pushes = Vec::with_capacity(DIRECTIONS.len());
    for (direction, axis) in DIRECTIONS {
        restore(&mut data, &released)?;
        let start = data.time();
        let (displacement, angle) = push(
            &mut data,
            object,
            (Vec3::from(axis) * force, settings.disturbance_duration),
            &rule,
            |moved, resting, left| rule.failed(moved) || (resting && rule.settled(moved, left)),
        )?;
        simulated_seconds += data.time() - start;
        let turned_little = angle < rule.angle;
        pushes.push(Push {
            direction: direction.to_string(),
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

/// The limits a push is judged by, and when it may end early.
struct PushRule {
    /// The displacement limits, strict and loose \[m\].
    displacements: [f64; 2],
    /// The angle limit \[rad\].
    angle: f64,
    /// The settled speed v_s \[m/s\].
    settled_speed: f64,
    /// How long the object must stay under v_s \[s\].
    settled_duration: f64,
    /// The object's bounding radius ρ \[m\].
    radius: f64,
}

impl PushRule {
    /// The rule of `settings` for an object of bounding radius `radius` \[m\].
    fn new(settings: &ValidationSettings, radius: f64) -> Self {
        Self {
            displacements: [
                settings.disturbance_strict_displacement,
                settings.disturbance_max_displacement,
            ],
            angle: settings.disturbance_max_angle_deg.to_radians(),
            settled_speed: settings.settled_speed,
            settled_duration: settings.settled_duration,
            radius,
        }
    }

    /// Failed both rules: moved past the loose limit or turned past the angle.
    fn failed(&self, (displacement, angle): (f64, f64)) -> bool {
        displacement >= self.displacements[1] || angle >= self.angle
    }

    /// Neither the displacement nor the angle verdict can change in the `left`
    /// seconds \[s\] still to go if the object's points stay slower than v_s: the
    /// centre moves at most v_s·left, the object turns at most (v_s/ρ)·left.
    fn settled(&self, (displacement, angle): (f64, f64), left: f64) -> bool {
        let reach = self.settled_speed * left.max(0.0);
        verdict_settled(displacement, reach, &self.displacements)
            && verdict_settled(angle, reach / self.radius, &[self.angle])
    }
}

/// Puts `data` in the saved state and computes its poses (`mj_kinematics`):
/// all a push reads before its first step, which computes everything else
/// from the state again (the warm start is part of the state).
fn restore(data: &mut Data, state: &SavedState) -> Result<(), ValidationError> {
    data.set_state(&state.0, MjtState::mjSTATE_INTEGRATION as u32)
        .map_err(|e| ValidationError::Internal(format!("restoring the grasp: {e}")))?;
    data.kinematics();
    Ok(())
}

/// Pushes `object` with `force` \[N\] for `seconds` and returns the largest
/// displacement \[m\] of its centre and rotation \[rad\] from where it started.
/// Every 10 ms (in whole steps: 12 ms at 4 ms) it asks `stop(moved, resting,
/// left)`: `moved` those maxima so far, `resting` whether the object has stayed
/// slower than the rule's settled speed for its settled duration, `left` the
/// time to go \[s\].
fn push(
    data: &mut Data,
    object: &ObjectHandles,
    (force, seconds): (Vec3, f64),
    rule: &PushRule,
    stop: impl Fn((f64, f64), bool, f64) -> bool,
) -> Result<(f64, f64), ValidationError> {
    let b = object.body.0;
    let p0 = Vec3::from(data.xpos()[b]);
    let r0 = object_rotation(data, object.body);
    data.xfrc_applied_mut()[b] = [force.x, force.y, force.z, 0.0, 0.0, 0.0];
    let end = data.time() + seconds;
    let mut watch = RestWatch::new(rule.settled_speed, rule.settled_duration);
    let (mut displacement, mut angle): (f64, f64) = (0.0, 0.0);
    for steps in check_runs(seconds, data.model_opt().timestep) {
        step_checked(data, steps)?;
        displacement = displacement.max((Vec3::from(data.xpos()[b]) - p0).norm());
        angle = angle.max(r0.angle_to(&object_rotation(data, object.body)));
        let resting = watch.at_rest(data.time(), object_speed(data, object));
        if stop((displacement, angle), resting, end - data.time()) {
            break;
        }
    }
    Ok((displacement, angle))
}
