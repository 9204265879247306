//! The whole validation of one grasp: staged execution, lift and hold,
//! disturbance test.

use std::sync::Arc;
use std::time::Instant;

use super::disturbance::{SavedState, disturb};
use super::grasp::Grasp;
use super::lift::{lift_and_hold, plan_lift};
use super::path::PalmPath;
use super::report::{Failure, LiftReport, Stage, TrajectorySample, ValidationReport};
use super::servos::{Servos, configuration};
use super::surface::check_surface;
use super::timeline::{FrameCallback, Timeline, minimum_jerk, steps_of};
use super::{ValidationError, ValidationSettings};
use crate::scene::{
    ContactDepth, Data, Drive, GeomSet, Handles, ObjectHandles, ObjectSurface,
    ROBOT_OVERLAP_TOLERANCE, Scene, SimulationState, contact_depth,
};

/// Validates `grasp` in physics from the scene's start state; see
/// [`validate_grasp_recorded`], which this calls without a frame callback.
pub fn validate_grasp(
    scene: &Scene,
    grasp: &Grasp,
    settings: &ValidationSettings,
) -> Result<ValidationReport, ValidationError> {
    validate_grasp_recorded(scene, grasp, settings, &mut |_, _| {})
}

/// Validates `grasp` in physics, calling `on_frame(stage, data)` every
/// `frame_interval` from the start of the close to the end of the hold.
/// Stages, all through the robot's position servos (details in `docs/method.md`):
/// 0. the arm is *placed* at `grasp.arm`, hand open, only if the robot then
///    overlaps nothing (else [`Failure::PreGraspCollision`]);
/// 1. **close** to `grasp.hand_closed` along a minimum-jerk profile;
/// 2. **squeeze**: the flexion joints' targets `squeeze` rad past the grasp;
/// 3. **settle**; penetration above `max_penetration` rejects the start
///    ([`Failure::Penetration`]);
/// 4. **lift** `lift_height`, then **hold**: success when the object rose
///    `min_object_rise` and moved less than `max_slip` / `max_slip_angle_deg`;
/// 5. the **disturbance test** (when enabled): six pushes ([`super::DisturbanceReport`]).
///
/// Stages end early once the verdict cannot change ([`ValidationSettings::settled_speed`]);
/// a failed grasp is an `Ok` report, errors are bad input or an unstable simulation.
pub fn validate_grasp_recorded(
    scene: &Scene,
    grasp: &Grasp,
    settings: &ValidationSettings,
    on_frame: FrameCallback,
) -> Result<ValidationReport, ValidationError> {
    let started = Instant::now();
    let mut report = Validation::prepare(scene, grasp, settings)?.run(on_frame)?;
    report.wall_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(report)
}

/// A checked grasp with everything resolved against its scene.
pub(super) struct Validation<'a> {
    pub(super) scene: &'a Scene,
    pub(super) settings: &'a ValidationSettings,
    pub(super) object: ObjectHandles,
    pub(super) servos: Servos,
    arm: &'a [f64],
    open: Vec<f64>,
    closed: &'a [f64],
    /// What the hand's actuators are commanded open, closed and squeezed.
    pub(super) commands: HandCommands,
    /// The object's real surface, when its parts are not.
    surface: Option<Arc<ObjectSurface>>,
}

/// The hand's actuator commands (`ctrl`, in hand-joint order) open, closed
/// and squeezed: for [`Drive::Position`] the joint values themselves (the
/// open shape, the grasp, the squeeze targets); for [`Drive::Torque`] 0, each
/// motor's `close.effort`, and that plus its `[squeeze]` amount.
pub(super) struct HandCommands {
    pub(super) open: Vec<f64>,
    pub(super) closed: Vec<f64>,
    pub(super) squeezed: Vec<f64>,
}

impl HandCommands {
    fn of(h: &Handles, grasp: &Grasp) -> Self {
        match h.drive {
            Drive::Position => Self {
                open: grasp.open_shape(h),
                closed: grasp.hand_closed.clone(),
                squeezed: grasp.squeeze_targets(h),
            },
            Drive::Torque => {
                let mut closed = vec![0.0; h.hand_joints.len()];
                for &(k, effort) in &h.close_effort {
                    closed[k] = effort;
                }
                let mut squeezed = closed.clone();
                for &(k, more) in &h.squeeze {
                    squeezed[k] += more;
                }
                Self {
                    open: vec![0.0; h.hand_joints.len()],
                    closed,
                    squeezed,
                }
            }
        }
    }
}

/// How far the staged grasp got.
pub(super) enum Staged<'f> {
    /// Rejected before the lift.
    Rejected(Rejection),
    /// Lifted and held (whether or not it held on), the timeline still running.
    Lifted(Box<Lifted<'f>>),
}

/// A start rejected before the lift, and where it stopped.
pub(super) struct Rejection {
    /// Why.
    pub(super) failure: Failure,
    /// The hand–object contacts, when they were measured.
    pub(super) grip: Option<ContactDepth>,
    /// The object's trajectory so far.
    pub(super) trajectory: Vec<TrajectorySample>,
    /// The state where it stopped.
    pub(super) data: Data,
}

/// The state after the lift and hold.
pub(super) struct Lifted<'f> {
    /// The timeline, at the end of the hold.
    pub(super) timeline: Timeline<'f>,
    /// The lift's path; its end is where the arm's targets are now.
    pub(super) path: PalmPath,
    /// The hand–object contacts at the start of the lift.
    pub(super) grip: ContactDepth,
    /// The state at the start of the lift, for the disturbance test.
    pub(super) grasped: SavedState,
    /// The lift and hold.
    pub(super) lift: LiftReport,
    /// The verdict on the lift and hold ([`judge`]).
    pub(super) failure: Option<Failure>,
}

impl<'a> Validation<'a> {
    /// Checks the settings and the grasp, and resolves the object and the servos.
    pub(super) fn prepare(
        scene: &'a Scene,
        grasp: &'a Grasp,
        settings: &'a ValidationSettings,
    ) -> Result<Self, ValidationError> {
        settings.validate()?;
        let h = scene.handles();
        grasp.check(h)?;
        Ok(Self {
            scene,
            settings,
            object: h.object.clone().ok_or(ValidationError::NoObject)?,
            servos: Servos::resolve(h)?,
            arm: &grasp.arm,
            commands: HandCommands::of(h, grasp),
            open: grasp.open_shape(h),
            closed: &grasp.hand_closed,
            surface: scene.object().and_then(|o| o.surface.clone()),
        })
    }

    /// Stages 0–5 (see [`validate_grasp_recorded`]).
    fn run(&self, on_frame: FrameCallback) -> Result<ValidationReport, ValidationError> {
        let lifted = match self.grasp_and_lift(on_frame)? {
            Staged::Rejected(rejection) => return Ok(rejected(rejection)),
            Staged::Lifted(lifted) => *lifted,
        };
        let (trajectory, data) = lifted.timeline.finish();
        let disturbance = match self.settings.disturbance {
            true => Some(disturb(
                self.scene,
                &self.object,
                &lifted.grasped,
                self.settings,
            )?),
            false => None,
        };
        let simulated_seconds =
            data.time() + disturbance.as_ref().map_or(0.0, |d| d.simulated_seconds);
        Ok(ValidationReport {
            success: lifted.failure.is_none(),
            failure: lifted.failure,
            penetration: lifted.grip.penetration,
            contacts: lifted.grip.contacts,
            lift: Some(lifted.lift),
            disturbance,
            trajectory,
            final_state: SimulationState::of(&data),
            simulated_seconds,
            wall_ms: 0.0,
        })
    }

    /// Stages 0–4: pre-grasp, close, squeeze, settle, lift and hold, calling
    /// `on_frame` from the start of the close.
    pub(super) fn grasp_and_lift<'f>(
        &self,
        on_frame: FrameCallback<'f>,
    ) -> Result<Staged<'f>, ValidationError> {
        let (scene, settings) = (self.scene, self.settings);
        let data = self.pregrasp();
        let object_start_z = data.xpos()[self.object.body.0][2];
        if let Some(failure) = self.pregrasp_collision(&data) {
            return Ok(Staged::Rejected(Rejection {
                failure,
                grip: None,
                trajectory: Vec::new(),
                data,
            }));
        }
        let closed = configuration(scene, self.arm, self.closed);
        let path = plan_lift(scene, &closed, settings)?;
        let mut timeline = Timeline::new(
            data,
            self.object.body,
            settings.sample_interval,
            settings.frame_interval,
            on_frame,
        );
        self.close_and_squeeze(&mut timeline)?;
        let grip = self.grip(timeline.data());
        if grip.penetration > settings.max_penetration {
            let failure = Failure::Penetration {
                penetration: grip.penetration,
                limit: settings.max_penetration,
            };
            let (trajectory, data) = timeline.finish();
            return Ok(Staged::Rejected(Rejection {
                failure,
                grip: Some(grip),
                trajectory,
                data,
            }));
        }
        let grasped = SavedState::save(timeline.data());
        let palm_and_object = (scene.handles().palm, &self.object);
        let mut lift = lift_and_hold(
            &mut timeline,
            &path,
            &self.servos,
            palm_and_object,
            object_start_z,
            settings,
        )?;
        lift.surface = self.surface.as_ref().map(|surface| {
            let hand = GeomSet::hand(scene.model(), scene.handles());
            check_surface(timeline.data(), &hand, &self.object, surface)
        });
        Ok(Staged::Lifted(Box::new(Lifted {
            failure: judge(&lift, settings),
            timeline,
            path,
            grip,
            grasped,
            lift,
        })))
    }

    /// Stage 0: the start state with the arm at pre-grasp and the hand open, at
    /// rest, the servos' targets there, `mj_forward` run.
    fn pregrasp(&self) -> Data {
        let mut data = self.scene.start_data();
        let qpos = configuration(self.scene, self.arm, &self.open);
        self.scene.reset(&mut data, &qpos);
        self.servos.set_arm(data.ctrl_mut(), self.arm);
        self.servos.set_hand(data.ctrl_mut(), &self.commands.open);
        data.forward();
        data
    }

    /// The failure when the robot at pre-grasp overlaps anything else.
    fn pregrasp_collision(&self, data: &Data) -> Option<Failure> {
        let robot = GeomSet::robot(self.scene.model(), self.scene.handles());
        let overlap = contact_depth(data, &robot, &robot.complement());
        (overlap.penetration > ROBOT_OVERLAP_TOLERANCE).then_some(Failure::PreGraspCollision {
            penetration: overlap.penetration,
        })
    }

    /// Stages 1–3: close from the open shape to the grasp, squeeze, settle.
    fn close_and_squeeze(&self, timeline: &mut Timeline) -> Result<(), ValidationError> {
        let (settings, servos) = (self.settings, &self.servos);
        let c = &self.commands;
        let (open, closed, squeezed) = (&c.open, &c.closed, &c.squeezed);
        let dt = timeline.data().model_opt().timestep;
        timeline.run(
            Stage::Close,
            steps_of(settings.close_duration, dt),
            |s, ctrl| servos.set_hand_between(ctrl, open, closed, minimum_jerk(s)),
        )?;
        timeline.run(
            Stage::Squeeze,
            steps_of(settings.squeeze_duration, dt),
            |s, ctrl| servos.set_hand_between(ctrl, closed, squeezed, minimum_jerk(s)),
        )?;
        timeline.run(
            Stage::Settle,
            steps_of(settings.settle_duration, dt),
            |_, _| {},
        )?;
        Ok(())
    }

    /// The hand–object contacts in `data`.
    fn grip(&self, data: &Data) -> ContactDepth {
        let model = self.scene.model();
        let hand = GeomSet::hand(model, self.scene.handles());
        contact_depth(data, &hand, &GeomSet::object(model, &self.object))
    }
}

/// The verdict on the lift and hold: the palm not lifted first, then the
/// object not lifted, then slipped.
fn judge(lift: &LiftReport, settings: &ValidationSettings) -> Option<Failure> {
    if lift.object_rise < settings.min_object_rise && lift.palm_rise < settings.min_object_rise {
        return Some(Failure::PalmNotLifted {
            palm_rise: lift.palm_rise,
            required: settings.min_object_rise,
        });
    }
    if lift.object_rise < settings.min_object_rise {
        return Some(Failure::NotLifted {
            rise: lift.object_rise,
            top_rise: lift.top_rise,
            required: settings.min_object_rise,
        });
    }
    if lift.hold_slip >= settings.max_slip || lift.hold_angle_deg >= settings.max_slip_angle_deg {
        return Some(Failure::Slipped {
            slip: lift.hold_slip,
            angle_deg: lift.hold_angle_deg,
        });
    }
    let surface = lift.surface.as_ref()?;
    let farthest = surface
        .contacts
        .iter()
        .max_by(|a, b| a.distance.total_cmp(&b.distance))?;
    let off = farthest.distance.is_nan() || farthest.distance > settings.max_surface_distance;
    off.then(|| Failure::OffSurface {
        geom: farthest.geom.clone(),
        distance: farthest.distance,
        limit: settings.max_surface_distance,
    })
}

/// The report of a start that was rejected before the lift, with the
/// hand–object contacts when they were measured.
fn rejected(rejection: Rejection) -> ValidationReport {
    let Rejection {
        failure,
        grip,
        trajectory,
        data,
    } = rejection;
    ValidationReport {
        success: false,
        failure: Some(failure),
        penetration: grip.map_or(0.0, |g| g.penetration),
        contacts: grip.map_or(0, |g| g.contacts),
        lift: None,
        disturbance: None,
        trajectory,
        final_state: SimulationState::of(&data),
        simulated_seconds: data.time(),
        wall_ms: 0.0,
    }
}
