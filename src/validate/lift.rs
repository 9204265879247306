//! The lift: an IK-planned straight path of the palm up, followed through the
//! arm's servos, then a hold at the top.

use nalgebra::UnitQuaternion;

use super::path::{PalmPath, follow};
use super::report::{LiftReport, Stage};
use super::rest::{RestWatch, check_runs, object_radius, verdict_settled};
use super::servos::Servos;
use super::timeline::Timeline;
use super::{ValidationError, ValidationSettings};
use crate::ik::{IkSettings, IkSolver};
use crate::math::{Vec3, rotation_from_xmat};
use crate::scene::{BodyId, Data, Kinematics, ObjectHandles, Scene, SiteId};

/// Plans the lift from the configuration `qpos` (the commanded grasp): the
/// [`PalmPath`] from the palm site's position p₀ there to p₀ + h·ẑ (h the lift
/// height), waypoints `waypoint_spacing` apart, the palm's orientation kept.
pub(super) fn plan_lift(
    scene: &Scene,
    qpos: &[f64],
    settings: &ValidationSettings,
) -> Result<PalmPath, ValidationError> {
    let mut kinematics = Kinematics::new(scene);
    kinematics.set_qpos(qpos);
    let top = kinematics.site_position(scene.handles().palm) + Vec3::z() * settings.lift_height;
    let mut solver = IkSolver::new(scene, IkSettings::tracking())?;
    Ok(PalmPath::straight(
        scene,
        &mut solver,
        qpos,
        top,
        settings.waypoint_spacing,
    )?)
}

/// The object's pose in the palm site's frame: ᴾp = R_palmᵀ (p_object − p_palm)
/// \[m\] and ᴾq = q_palm⁻¹ q_object (quaternions, whose angles stay well defined
/// where a rotation matrix's trace rounds past 3).
pub(super) fn object_in_palm(
    data: &Data,
    palm: SiteId,
    object: BodyId,
) -> (Vec3, UnitQuaternion<f64>) {
    let q_palm =
        UnitQuaternion::from_rotation_matrix(&rotation_from_xmat(&data.site_xmat()[palm.0]));
    let p_palm = Vec3::from(data.site_xpos()[palm.0]);
    let q_object = object_rotation(data, object);
    let p_object = Vec3::from(data.xpos()[object.0]);
    (
        q_palm.inverse() * (p_object - p_palm),
        q_palm.inverse() * q_object,
    )
}

/// The orientation of body `object` in the world (`xquat`, normalised).
pub(super) fn object_rotation(data: &Data, object: BodyId) -> UnitQuaternion<f64> {
    let [w, x, y, z] = data.xquat()[object.0];
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
}

/// Follows the lift `path` through the arm's servos with the minimum-jerk
/// timing u(t) = s(t / T_lift), then holds the last waypoint for the hold
/// duration, measuring the object in the palm every 10 ms (in whole steps: 12 ms
/// at 4 ms). `object_start_z` is the object's height before the grasp \[m\].
///
/// The hold ends early once the grasp has settled (see [`HoldWatch`]).
pub(super) fn lift_and_hold(
    timeline: &mut Timeline,
    path: &PalmPath,
    servos: &Servos,
    (palm, object): (SiteId, &ObjectHandles),
    object_start_z: f64,
    settings: &ValidationSettings,
) -> Result<LiftReport, ValidationError> {
    let dt = timeline.data().model_opt().timestep;
    let palm_start_z = timeline.data().site_xpos()[palm.0][2];
    let in_hand = object_in_palm(timeline.data(), palm, object.body);
    follow(
        timeline,
        path,
        servos,
        (Stage::Lift, settings.lift_duration),
        |_| {},
    )?;
    let top = object_in_palm(timeline.data(), palm, object.body);
    let top_rise = timeline.data().xpos()[object.body.0][2] - object_start_z;
    let mut watch = HoldWatch::new(timeline.data(), top, object, settings);
    for steps in check_runs(settings.hold_duration, dt) {
        timeline.run(Stage::Hold, steps, |_, _| {})?;
        let now = object_in_palm(timeline.data(), palm, object.body);
        if watch.settled(timeline.data(), now, object_start_z) {
            break;
        }
    }
    let end = timeline.data();
    Ok(LiftReport {
        waypoints: path.steps(),
        ik_max_error: path.ik_max_error(),
        palm_rise: end.site_xpos()[palm.0][2] - palm_start_z,
        object_rise: end.xpos()[object.body.0][2] - object_start_z,
        top_rise,
        lift_slip: (top.0 - in_hand.0).norm(),
        hold_slip: watch.slip,
        hold_angle_deg: watch.angle.to_degrees(),
        surface: None,
    })
}

/// The hold's running maxima of the object's slip and turn in the palm since the
/// top of the lift, and its early end.
///
/// At every check (10 ms in whole steps) the object's rate of motion is measured
/// over the time Δt since the last check: r = (‖Δᴾp‖ + ρ·∠(ᴾq_prev, ᴾq) + |Δz|) / Δt
/// \[m/s\], with ᴾp, ᴾq its pose in the palm, ρ its bounding radius and z its
/// height. Once r has stayed below the settled speed v_s for the settled
/// duration ([`ValidationSettings::settled_speed`]), the hold ends if moving on at v_s
/// for the time t left could not change its verdict: slip + v_s·t, angle +
/// (v_s/ρ)·t each below its limit or already past it, and the rise farther than
/// v_s·t from the required rise.
struct HoldWatch<'s> {
    settings: &'s ValidationSettings,
    body: BodyId,
    top: (Vec3, UnitQuaternion<f64>),
    /// The last check: position and orientation in the palm, height, time.
    previous: (Vec3, UnitQuaternion<f64>, f64, f64),
    radius: f64,
    end: f64,
    rest: RestWatch,
    slip: f64,
    angle: f64,
}

impl<'s> HoldWatch<'s> {
    /// The watch at the top of the lift, where the object is at `top` in the palm.
    fn new(
        data: &Data,
        top: (Vec3, UnitQuaternion<f64>),
        object: &ObjectHandles,
        settings: &'s ValidationSettings,
    ) -> Self {
        Self {
            settings,
            body: object.body,
            top,
            previous: (top.0, top.1, data.xpos()[object.body.0][2], data.time()),
            radius: object_radius(data, object),
            end: data.time() + settings.hold_duration,
            rest: RestWatch::new(settings.settled_speed, settings.settled_duration),
            slip: 0.0,
            angle: 0.0,
        }
    }

    /// Records the object at `now` in the palm; true when the hold has settled.
    fn settled(
        &mut self,
        data: &Data,
        (p, q): (Vec3, UnitQuaternion<f64>),
        object_start_z: f64,
    ) -> bool {
        let s = self.settings;
        self.slip = self.slip.max((p - self.top.0).norm());
        self.angle = self.angle.max(self.top.1.angle_to(&q));
        let (p0, q0, z0, t0) = self.previous;
        let (z, t) = (data.xpos()[self.body.0][2], data.time());
        let rate = ((p - p0).norm() + self.radius * q0.angle_to(&q) + (z - z0).abs()) / (t - t0);
        self.previous = (p, q, z, t);
        if !self.rest.at_rest(t, rate) {
            return false;
        }
        let reach = s.settled_speed * (self.end - t).max(0.0);
        let rise = z - object_start_z;
        verdict_settled(self.slip, reach, &[s.max_slip])
            && verdict_settled(
                self.angle,
                reach / self.radius,
                &[s.max_slip_angle_deg.to_radians()],
            )
            && (rise - s.min_object_rise).abs() > reach
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObjectSpec;

    #[test]
    fn the_lift_raises_the_palm_by_the_lift_height_in_1_cm_waypoints() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let start = scene.start().qpos.clone();
        let settings = ValidationSettings::default();
        let path = plan_lift(&scene, &start, &settings).unwrap();
        assert_eq!(path.steps(), 20);
        assert!((path.length() - 0.20).abs() < 1e-12);
        assert!(path.ik_max_error() < 1e-4, "{}", path.ik_max_error());
        let palm = scene.handles().palm;
        let mut kinematics = Kinematics::new(&scene);
        kinematics.set_qpos(&start);
        let bottom = kinematics.site_position(palm);
        kinematics.set_qpos(path.end());
        let top = kinematics.site_position(palm);
        assert!((top - bottom - Vec3::z() * 0.20).norm() < 1e-4);
    }
}
