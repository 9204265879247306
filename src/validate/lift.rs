//! The lift: an IK-planned straight path of the palm up, followed through the
//! arm's servos, then a hold at the top.

use nalgebra::UnitQuaternion;

use super::report::{LiftReport, Stage};
use super::servos::Servos;
use super::timeline::{Timeline, minimum_jerk, steps_of};
use super::{ValidationError, ValidationSettings};
use crate::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use crate::math::{Vec3, rotation_from_xmat};
use crate::scene::{BodyId, Data, Kinematics, Scene, SiteId};

/// Steps between two measurements of the object in the palm during the hold (10 ms).
const HOLD_CHECK_STEPS: usize = 5;

/// The arm's path: joint values [rad] at palm waypoints p₀ + (k/N)·h·ẑ,
/// k = 0 … N, with the palm's orientation kept at R₀.
pub(super) struct LiftPlan {
    waypoints: Vec<Vec<f64>>,
    ik_max_error: f64,
}

impl LiftPlan {
    /// Plans from the configuration `qpos` (the commanded grasp): p₀ and R₀ are
    /// the palm site's pose there, N = ⌈h / spacing⌉, and waypoint k is solved by
    /// IK over the arm's joints warm-started from waypoint k − 1, so consecutive
    /// waypoints stay close in joint space. Waypoint 0 is the grasp's arm itself.
    pub(super) fn plan(
        scene: &Scene,
        qpos: &[f64],
        settings: &ValidationSettings,
    ) -> Result<Self, ValidationError> {
        let h = scene.handles();
        let mut kinematics = Kinematics::new(scene);
        kinematics.set_qpos(qpos);
        let p0 = kinematics.site_position(h.palm);
        let r0 = UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(h.palm));
        let n = (settings.lift_height / settings.waypoint_spacing)
            .ceil()
            .max(1.0) as usize;
        let arm_of =
            |q: &[f64]| -> Vec<f64> { h.arm_joints.iter().map(|j| q[j.qpos_adr]).collect() };
        let mut solver = IkSolver::new(scene, IkSettings::default())?;
        let mut waypoints = vec![arm_of(qpos)];
        let mut previous = qpos.to_vec();
        let mut ik_max_error: f64 = 0.0;
        for k in 1..=n {
            let rise = settings.lift_height * k as f64 / n as f64;
            let target =
                SiteTarget::position(h.palm, "palm", p0 + Vec3::z() * rise).with_orientation(r0);
            let result = solver.solve(&[target], JointSelection::Arm, &previous)?;
            ik_max_error = ik_max_error.max(result.max_position_error());
            waypoints.push(arm_of(&result.qpos));
            previous = result.qpos;
        }
        Ok(Self {
            waypoints,
            ik_max_error,
        })
    }

    /// The arm's joint values at path parameter u ∈ [0, 1], linear in joint space
    /// between neighbouring waypoints.
    fn at(&self, u: f64, out: &mut Vec<f64>) {
        let n = self.waypoints.len() - 1;
        let x = u.clamp(0.0, 1.0) * n as f64;
        let k = (x.floor() as usize).min(n.saturating_sub(1));
        let t = x - k as f64;
        let (a, b) = (&self.waypoints[k], &self.waypoints[(k + 1).min(n)]);
        out.clear();
        out.extend(a.iter().zip(b).map(|(a, b)| a + t * (b - a)));
    }
}

/// The object's pose in the palm site's frame: ᴾp = R_palmᵀ (p_object − p_palm)
/// [m] and ᴾq = q_palm⁻¹ q_object (quaternions, whose angles stay well defined
/// where a rotation matrix's trace rounds past 3).
fn object_in_palm(data: &Data, palm: SiteId, object: BodyId) -> (Vec3, UnitQuaternion<f64>) {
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

/// Follows `plan` through the arm's servos with the minimum-jerk timing
/// u(t) = s(t / T_lift), then holds the last waypoint for the hold duration,
/// measuring the object in the palm every 10 ms. `object_start_z` is the
/// object's height before the grasp [m].
pub(super) fn lift_and_hold(
    timeline: &mut Timeline,
    plan: &LiftPlan,
    servos: &Servos,
    (palm, object): (SiteId, BodyId),
    object_start_z: f64,
    settings: &ValidationSettings,
) -> Result<LiftReport, ValidationError> {
    let dt = timeline.data().model_opt().timestep;
    let palm_start_z = timeline.data().site_xpos()[palm.0][2];
    let in_hand = object_in_palm(timeline.data(), palm, object);
    let mut arm = Vec::new();
    timeline.run(
        Stage::Lift,
        steps_of(settings.lift_duration, dt),
        |s, ctrl| {
            plan.at(minimum_jerk(s), &mut arm);
            servos.set_arm(ctrl, &arm);
        },
    )?;
    let (p_top, r_top) = object_in_palm(timeline.data(), palm, object);
    let (mut hold_slip, mut hold_angle): (f64, f64) = (0.0, 0.0);
    let checks = steps_of(settings.hold_duration, dt).div_ceil(HOLD_CHECK_STEPS);
    for _ in 0..checks {
        timeline.run(Stage::Hold, HOLD_CHECK_STEPS, |_, _| {})?;
        let (p, r) = object_in_palm(timeline.data(), palm, object);
        hold_slip = hold_slip.max((p - p_top).norm());
        hold_angle = hold_angle.max(r_top.angle_to(&r));
    }
    let end = timeline.data();
    Ok(LiftReport {
        waypoints: plan.waypoints.len() - 1,
        ik_max_error: plan.ik_max_error,
        palm_rise: end.site_xpos()[palm.0][2] - palm_start_z,
        object_rise: end.xpos()[object.0][2] - object_start_z,
        lift_slip: (p_top - in_hand.0).norm(),
        hold_slip,
        hold_angle_deg: hold_angle.to_degrees(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObjectSpec;

    #[test]
    fn the_plan_raises_the_palm_straight_up_without_turning_it() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let h = scene.handles();
        let start = scene.start().qpos.clone();
        let settings = ValidationSettings::default();
        let plan = LiftPlan::plan(&scene, &start, &settings).unwrap();
        assert_eq!(plan.waypoints.len(), 21);
        assert!(plan.ik_max_error < 1e-4, "{}", plan.ik_max_error);
        let mut kinematics = Kinematics::new(&scene);
        let mut pose_at = |u: f64| {
            let mut arm = Vec::new();
            plan.at(u, &mut arm);
            let mut q = start.clone();
            for (j, v) in h.arm_joints.iter().zip(&arm) {
                q[j.qpos_adr] = *v;
            }
            kinematics.set_qpos(&q);
            (
                kinematics.site_position(h.palm),
                UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(h.palm)),
            )
        };
        let (p0, r0) = pose_at(0.0);
        for k in 0..=40 {
            let u = k as f64 / 40.0;
            let (p, r) = pose_at(u);
            let expected = p0 + Vec3::z() * (0.20 * u);
            // Between waypoints 1 cm apart the joint-space blend bows by < 1 mm.
            assert!(
                (p - expected).norm() < 1e-3,
                "u = {u}: off by {}",
                (p - expected).norm()
            );
            assert!(r0.angle_to(&r) < 1e-2, "u = {u}");
        }
    }
}
