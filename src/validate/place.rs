//! Pick and place: the staged grasp, lift and hold of a validation, then a carry
//! over the container along an IK-planned palm path that clears its walls, the
//! hand opening, and a check that the object comes to rest inside.

use std::time::Instant;

use super::lift::object_in_palm;
use super::path::{PalmPath, follow};
use super::report::{CarryReport, PlaceFailure, PlaceReport, Stage, TrajectorySample};
use super::rest::{RestWatch, check_runs, object_speed};
use super::timeline::{FrameCallback, Timeline, minimum_jerk, steps_of};
use super::validation::{Lifted, Rejection, Staged, Validation};
use super::{Grasp, PlaceSettings, ValidationError};
use crate::ik::{IkSettings, IkSolver};
use crate::math::Vec3;
use crate::scene::{
    ContactDepth, ContainerSpec, Data, GeomSet, Kinematics, Scene, SimulationState, contact_depth,
};

/// Legs of the carry shorter than this \[m\] are left out.
const MIN_LEG: f64 = 1e-3;

/// Peak of the minimum-jerk profile's velocity, max s′(τ) = 15/8 at τ = ½.
const MINIMUM_JERK_PEAK_SPEED: f64 = 1.875;

/// Peak of its acceleration, max |s″(τ)| = 10/√3 at τ = ½ ± √3/6.
const MINIMUM_JERK_PEAK_ACCELERATION: f64 = 5.773_502_691_896_258;

/// Places the grasped object into the scene's container; see
/// [`place_object_recorded`], which this calls without a frame callback.
pub fn place_object(
    scene: &Scene,
    grasp: &Grasp,
    settings: &PlaceSettings,
) -> Result<PlaceReport, ValidationError> {
    place_object_recorded(scene, grasp, settings, &mut |_, _| {})
}

/// Grasps, lifts, carries the object over the scene's container and lets it go,
/// calling `on_frame(stage, data)` every `frame_interval` of simulated time from
/// the start of the close to the end.
///
/// The stages (docs/method.md, "Pick and place"): grasp, lift and hold as
/// [`super::validate_grasp_recorded`] without the disturbance test (else
/// [`PlaceFailure::Grasp`]); carry along an IK-planned palm path of straight
/// legs until the object hangs over the container, `release_clearance` above the
/// rim ([`GeomSet::lowest_z`]; a plan off by more than `max_carry_ik_error` is
/// [`PlaceFailure::Unreachable`]); open; retreat; fall until at rest.
///
/// Success: the object's centre ends inside the container
/// ([`ContainerSpec::contains`]) and at rest. A failed placement is an `Ok`
/// report with `success = false`; errors are for bad input (a scene without a
/// container among them) and for an unstable simulation.
pub fn place_object_recorded(
    scene: &Scene,
    grasp: &Grasp,
    settings: &PlaceSettings,
    on_frame: FrameCallback,
) -> Result<PlaceReport, ValidationError> {
    let started = Instant::now();
    settings.validate()?;
    let container = scene.container().ok_or(ValidationError::NoContainer)?;
    let container_body = scene
        .handles()
        .container
        .ok_or(ValidationError::NoContainer)?;
    let validation = Validation::prepare(scene, grasp, &settings.grasp)?;
    let model = scene.model();
    let placement = Placement {
        hand_and_object: GeomSet::hand(model, scene.handles())
            .union(&GeomSet::object(model, &validation.object)),
        robot_and_object: GeomSet::robot(model, scene.handles())
            .union(&GeomSet::object(model, &validation.object)),
        container_geoms: GeomSet::subtree(model, container_body),
        validation,
        container,
        settings,
    };
    let mut report = placement.run(on_frame)?;
    report.wall_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(report)
}

/// A checked placement with everything resolved against its scene.
struct Placement<'a> {
    validation: Validation<'a>,
    container: &'a ContainerSpec,
    settings: &'a PlaceSettings,
    hand_and_object: GeomSet,
    robot_and_object: GeomSet,
    container_geoms: GeomSet,
}

/// The carry's plan: the palm's corners and one path per leg between them,
/// and the retreat from the last corner.
struct CarryPlan {
    corners: Vec<Vec3>,
    legs: Vec<PalmPath>,
    retreat: PalmPath,
}

impl CarryPlan {
    /// Largest palm position error over every leg's waypoints and the retreat's \[m\].
    fn ik_max_error(&self) -> f64 {
        self.legs
            .iter()
            .chain([&self.retreat])
            .map(PalmPath::ik_max_error)
            .fold(0.0, f64::max)
    }
}

/// How the fall ended.
struct Fall {
    /// From the end of the retreat \[s\].
    seconds: f64,
    /// The object stayed slower than the rest speed for the rest duration.
    at_rest: bool,
}

/// Where a placement stopped, and what it found on the way.
struct Outcome {
    failure: Option<PlaceFailure>,
    grip: Option<ContactDepth>,
    lift: Option<super::LiftReport>,
    carry: Option<CarryReport>,
    fall: Option<Fall>,
    trajectory: Vec<TrajectorySample>,
    data: Data,
}

impl Placement<'_> {
    /// Steps 1–5 (see [`place_object_recorded`]).
    fn run(&self, on_frame: FrameCallback) -> Result<PlaceReport, ValidationError> {
        let lifted = match self.validation.grasp_and_lift(on_frame)? {
            Staged::Rejected(rejection) => return Ok(self.report(rejected(rejection))),
            Staged::Lifted(lifted) => *lifted,
        };
        if let Some(failure) = lifted.failure.clone() {
            return Ok(self.report(not_carried(lifted, PlaceFailure::Grasp { failure })));
        }
        let plan = self.plan_carry(&lifted)?;
        let limit = self.settings.max_carry_ik_error;
        if plan.ik_max_error() > limit {
            let failure = PlaceFailure::Unreachable {
                ik_max_error: plan.ik_max_error(),
                limit,
            };
            return Ok(self.report(not_carried(lifted, failure)));
        }
        let Lifted {
            mut timeline,
            grip,
            lift,
            ..
        } = lifted;
        let carry = self.carry(&mut timeline, &plan)?;
        self.release(&mut timeline, &plan.retreat)?;
        let fall = self.fall(&mut timeline)?;
        let (trajectory, data) = timeline.finish();
        Ok(self.report(Outcome {
            failure: None,
            grip: Some(grip),
            lift: Some(lift),
            carry: Some(carry),
            fall: Some(fall),
            trajectory,
            data,
        }))
    }

    /// The carry's corners and legs, planned from the commanded top of the lift
    /// with the measured state at the end of the hold (see step 2 of
    /// [`place_object_recorded`]).
    fn plan_carry(&self, lifted: &Lifted) -> Result<CarryPlan, ValidationError> {
        let scene = self.validation.scene;
        let (h, model) = (scene.handles(), scene.model());
        let data = lifted.timeline.data();
        let palm = Vec3::from(data.site_xpos()[h.palm.0]);
        let object = Vec3::from(data.xpos()[self.validation.object.body.0]);
        let lowest = self
            .hand_and_object
            .lowest_z(model, data)
            .ok_or_else(|| ValidationError::Internal("the hand has no geoms".into()))?;
        let drop = palm.z - lowest;
        let start = lifted.path.end();
        let mut kinematics = Kinematics::new(scene);
        kinematics.set_qpos(start);
        let top = kinematics.site_position(h.palm);
        let (rim, s) = (self.container.rim_z(), self.settings);
        let carry_z = top.z.max(rim + s.carry_clearance + drop);
        let [cx, cy] = self.container.center_xy;
        let over = (cx - (object.x - palm.x), cy - (object.y - palm.y));
        let mut corners = vec![top];
        for corner in [
            Vec3::new(top.x, top.y, carry_z),
            Vec3::new(over.0, over.1, carry_z),
            Vec3::new(over.0, over.1, rim + s.release_clearance + drop),
        ] {
            if corners
                .last()
                .is_some_and(|c| (corner - c).norm() >= MIN_LEG)
            {
                corners.push(corner);
            }
        }
        let mut solver = IkSolver::new(scene, IkSettings::tracking())?;
        let spacing = s.grasp.waypoint_spacing;
        let mut legs: Vec<PalmPath> = Vec::with_capacity(corners.len() - 1);
        for corner in &corners[1..] {
            let from = legs.last().map_or(start, PalmPath::end);
            legs.push(PalmPath::straight(
                scene,
                &mut solver,
                from,
                *corner,
                spacing,
            )?);
        }
        let release = legs.last().map_or(start, PalmPath::end);
        let above = corners[corners.len() - 1] + Vec3::z() * s.retreat_height;
        let retreat = PalmPath::straight(scene, &mut solver, release, above, spacing)?;
        Ok(CarryPlan {
            corners,
            legs,
            retreat,
        })
    }

    /// Duration T \[s\] of a leg of length L \[m\]: max(1.875 L / v_max, √(5.774 L / a_max)).
    fn leg_duration(&self, length: f64) -> f64 {
        let s = self.settings;
        (MINIMUM_JERK_PEAK_SPEED * length / s.carry_speed)
            .max((MINIMUM_JERK_PEAK_ACCELERATION * length / s.carry_acceleration).sqrt())
    }

    /// Step 2: follows the legs one after the other, counting the steps with a
    /// robot–container or object–container contact.
    fn carry(
        &self,
        timeline: &mut Timeline,
        plan: &CarryPlan,
    ) -> Result<CarryReport, ValidationError> {
        let (palm, object) = (
            self.validation.scene.handles().palm,
            self.validation.object.body,
        );
        let start_time = timeline.data().time();
        let (in_hand, _) = object_in_palm(timeline.data(), palm, object);
        let mut container_contacts = 0;
        for leg in &plan.legs {
            let duration = self.leg_duration(leg.length());
            follow(
                timeline,
                leg,
                &self.validation.servos,
                (Stage::Carry, duration),
                |data| {
                    let touch = contact_depth(data, &self.robot_and_object, &self.container_geoms);
                    container_contacts += usize::from(touch.contacts > 0);
                },
            )?;
        }
        let (carried, _) = object_in_palm(timeline.data(), palm, object);
        Ok(CarryReport {
            corners: plan.corners.iter().map(|c| [c.x, c.y, c.z]).collect(),
            waypoints: plan.legs.iter().map(PalmPath::steps).sum(),
            ik_max_error: plan.ik_max_error(),
            duration: timeline.data().time() - start_time,
            container_contacts,
            slip: (carried - in_hand).norm(),
        })
    }

    /// Steps 3 and 4: the hand opens to its pre-shape along the minimum-jerk
    /// profile, the arm held, then the palm rises along `retreat`.
    fn release(&self, timeline: &mut Timeline, retreat: &PalmPath) -> Result<(), ValidationError> {
        let v = &self.validation;
        let dt = timeline.data().model_opt().timestep;
        timeline.run(
            Stage::Open,
            steps_of(self.settings.open_duration, dt),
            |s, ctrl| {
                v.servos.set_hand_between(
                    ctrl,
                    &v.commands.squeezed,
                    &v.commands.open,
                    minimum_jerk(s),
                )
            },
        )?;
        let duration = self.leg_duration(retreat.length());
        follow(
            timeline,
            retreat,
            &v.servos,
            (Stage::Retreat, duration),
            |_| {},
        )?;
        Ok(())
    }

    /// Step 5: runs until the object has stayed slower than the rest speed for
    /// the rest duration, or for the fall duration.
    fn fall(&self, timeline: &mut Timeline) -> Result<Fall, ValidationError> {
        let s = self.settings;
        let dt = timeline.data().model_opt().timestep;
        let start = timeline.data().time();
        let mut watch = RestWatch::new(s.rest_speed, s.rest_duration);
        for steps in check_runs(s.fall_duration, dt) {
            timeline.run(Stage::Fall, steps, |_, _| {})?;
            let data = timeline.data();
            let speed = object_speed(data, &self.validation.object);
            if watch.at_rest(data.time(), speed) {
                return Ok(Fall {
                    seconds: data.time() - start,
                    at_rest: true,
                });
            }
        }
        Ok(Fall {
            seconds: timeline.data().time() - start,
            at_rest: false,
        })
    }

    /// The report: the object's final position and speed judged against the
    /// container, unless an earlier failure stands.
    fn report(&self, outcome: Outcome) -> PlaceReport {
        let Outcome {
            failure,
            grip,
            lift,
            carry,
            fall,
            trajectory,
            data,
        } = outcome;
        let position = data.xpos()[self.validation.object.body.0];
        let speed = object_speed(&data, &self.validation.object);
        let inside_container = self.container.contains(position);
        let at_rest = fall.as_ref().is_some_and(|f| f.at_rest);
        let verdict = match (inside_container, at_rest) {
            (false, _) => Some(PlaceFailure::Outside { position }),
            (true, false) => Some(PlaceFailure::Moving {
                speed,
                limit: self.settings.rest_speed,
                duration: self.settings.rest_duration,
            }),
            (true, true) => None,
        };
        let failure = failure.or(verdict);
        PlaceReport {
            success: failure.is_none(),
            lift_success: !matches!(failure, Some(PlaceFailure::Grasp { .. })),
            inside_container,
            at_rest,
            failure,
            penetration: grip.map_or(0.0, |g| g.penetration),
            contacts: grip.map_or(0, |g| g.contacts),
            lift,
            carry,
            object_final_position: position,
            object_final_speed: speed,
            fall_seconds: fall.map_or(0.0, |f| f.seconds),
            trajectory,
            final_state: SimulationState::of(&data),
            simulated_seconds: data.time(),
            wall_ms: 0.0,
        }
    }
}

/// The outcome of a start rejected before the lift.
fn rejected(rejection: Rejection) -> Outcome {
    Outcome {
        failure: Some(PlaceFailure::Grasp {
            failure: rejection.failure,
        }),
        grip: rejection.grip,
        lift: None,
        carry: None,
        fall: None,
        trajectory: rejection.trajectory,
        data: rejection.data,
    }
}

/// The outcome of a lift that is not carried on, for `failure`.
fn not_carried(lifted: Lifted, failure: PlaceFailure) -> Outcome {
    let (trajectory, data) = lifted.timeline.finish();
    Outcome {
        failure: Some(failure),
        grip: Some(lifted.grip),
        lift: Some(lifted.lift),
        carry: None,
        fall: None,
        trajectory,
        data,
    }
}
