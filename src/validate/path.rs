//! IK-planned straight paths of the palm, and following them through the arm's
//! servos. The lift is one such path; the carry of a placement is several.

use nalgebra::UnitQuaternion;

use super::report::Stage;
use super::servos::Servos;
use super::simulate::SimulationError;
use super::timeline::{Timeline, minimum_jerk, steps_of};
use crate::ik::{IkError, IkSolver, JointSelection, SiteTarget};
use crate::math::Vec3;
use crate::scene::{Data, Kinematics, Scene};

/// A straight path of the palm site from p_a to p_b at a fixed orientation R:
/// the arm's joint values \[rad\] at the waypoints p_a + (k/N)(p_b − p_a),
/// k = 0 … N, N = ⌈‖p_b − p_a‖ / spacing⌉ (at least 1), each with the palm
/// turned as R where the arm reaches it so; where it does not (a palm
/// position error above [`TURN_TOLERANCE`]), the palm may turn: the
/// orientation's weight drops to [`TURN_WEIGHT`], and the solution that
/// reaches nearer is kept.
pub(super) struct PalmPath {
    waypoints: Vec<Vec<f64>>,
    end: Vec<f64>,
    length: f64,
    ik_max_error: f64,
}

/// Palm position error \[m\] above which a waypoint is solved again with the
/// palm free to turn ([`PalmPath`]).
const TURN_TOLERANCE: f64 = 0.001;
/// Weight w_o [1/rad] of the palm's orientation in such a waypoint (w_p = 1
/// [1/m]): 1 rad of turn costs as much as 1 cm of position error (measured
/// on the Shadow's lifts: `docs/benchmarks.md`, "A third-party hand").
const TURN_WEIGHT: f64 = 0.01;

impl PalmPath {
    /// Plans from the configuration `start` (size nq): p_a and R are the palm
    /// site's pose there, and waypoint k is solved by IK over the arm's joints,
    /// warm-started from waypoint k − 1, so that consecutive waypoints stay close
    /// in joint space (so `solver` should not restart: [`IkSettings::tracking`]).
    /// Waypoint 0 is `start`'s arm itself. The hand's joints and the object keep
    /// their values from `start`.
    ///
    /// [`IkSettings::tracking`]: crate::ik::IkSettings::tracking
    pub(super) fn straight(
        scene: &Scene,
        solver: &mut IkSolver,
        start: &[f64],
        to: Vec3,
        spacing: f64,
    ) -> Result<Self, IkError> {
        let h = scene.handles();
        let mut kinematics = Kinematics::new(scene);
        kinematics.set_qpos(start);
        let from = kinematics.site_position(h.palm);
        let turn = UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(h.palm));
        let length = (to - from).norm();
        let n = (length / spacing).ceil().max(1.0) as usize;
        let arm_of =
            |q: &[f64]| -> Vec<f64> { h.arm_joints.iter().map(|j| q[j.qpos_adr]).collect() };
        let mut waypoints = vec![arm_of(start)];
        let mut previous = start.to_vec();
        let mut ik_max_error: f64 = 0.0;
        for k in 1..=n {
            let p = from + (to - from) * (k as f64 / n as f64);
            let target = SiteTarget::position(h.palm, "palm", p).with_orientation(turn);
            let mut result = solver.solve(
                std::slice::from_ref(&target),
                JointSelection::Arm,
                &previous,
            )?;
            if result.max_position_error() > TURN_TOLERANCE {
                let turning = SiteTarget {
                    orientation_weight: TURN_WEIGHT,
                    ..target
                };
                let turned = solver.solve(&[turning], JointSelection::Arm, &previous)?;
                if turned.max_position_error() < result.max_position_error() {
                    result = turned;
                }
            }
            ik_max_error = ik_max_error.max(result.max_position_error());
            waypoints.push(arm_of(&result.qpos));
            previous = result.qpos;
        }
        Ok(Self {
            waypoints,
            end: previous,
            length,
            ik_max_error,
        })
    }

    /// Number N of steps between waypoints.
    pub(super) fn steps(&self) -> usize {
        self.waypoints.len() - 1
    }

    /// The configuration (size nq) at the last waypoint, where a following path starts.
    pub(super) fn end(&self) -> &[f64] {
        &self.end
    }

    /// ‖p_b − p_a‖ \[m\].
    pub(super) fn length(&self) -> f64 {
        self.length
    }

    /// Largest palm position error of the IK solutions over the waypoints \[m\].
    pub(super) fn ik_max_error(&self) -> f64 {
        self.ik_max_error
    }

    /// The arm's joint values at path parameter u ∈ [0, 1], linear in joint space
    /// between neighbouring waypoints.
    pub(super) fn at(&self, u: f64, out: &mut Vec<f64>) {
        let n = self.steps();
        let x = u.clamp(0.0, 1.0) * n as f64;
        let k = (x.floor() as usize).min(n.saturating_sub(1));
        let t = x - k as f64;
        let (a, b) = (&self.waypoints[k], &self.waypoints[(k + 1).min(n)]);
        out.clear();
        out.extend(a.iter().zip(b).map(|(a, b)| a + t * (b - a)));
    }
}

/// Follows `path` through the arm's servos in `duration` T \[s\] with the
/// minimum-jerk timing u(t) = s(t / T), running `stage` on the timeline and
/// calling `observe` with the state after every step.
pub(super) fn follow(
    timeline: &mut Timeline,
    path: &PalmPath,
    servos: &Servos,
    (stage, duration): (Stage, f64),
    observe: impl FnMut(&Data),
) -> Result<(), SimulationError> {
    let dt = timeline.data().model_opt().timestep;
    let mut arm = Vec::new();
    timeline.run_observed(
        stage,
        steps_of(duration, dt),
        |s, ctrl| {
            path.at(minimum_jerk(s), &mut arm);
            servos.set_arm(ctrl, &arm);
        },
        observe,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::IkSettings;
    use crate::scene::ObjectSpec;

    #[test]
    fn a_path_moves_the_palm_along_the_segment_without_turning_it() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let h = scene.handles();
        let start = scene.start().qpos.clone();
        let mut kinematics = Kinematics::new(&scene);
        let mut pose_of = |arm: &[f64]| {
            let mut q = start.clone();
            for (j, v) in h.arm_joints.iter().zip(arm) {
                q[j.qpos_adr] = *v;
            }
            kinematics.set_qpos(&q);
            (
                kinematics.site_position(h.palm),
                UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(h.palm)),
            )
        };
        let (p0, r0) = pose_of(
            &h.arm_joints
                .iter()
                .map(|j| start[j.qpos_adr])
                .collect::<Vec<_>>(),
        );
        let delta = Vec3::new(-0.1, 0.15, 0.05);
        let mut solver = IkSolver::new(&scene, IkSettings::tracking()).unwrap();
        let path = PalmPath::straight(&scene, &mut solver, &start, p0 + delta, 0.01).unwrap();
        assert_eq!(path.steps(), 19);
        assert!((path.length() - delta.norm()).abs() < 1e-12);
        assert!(path.ik_max_error() < 1e-4, "{}", path.ik_max_error());
        let mut arm = Vec::new();
        for k in 0..=40 {
            let u = k as f64 / 40.0;
            path.at(u, &mut arm);
            let (p, r) = pose_of(&arm);
            // Between waypoints 1 cm apart the joint-space blend bows by < 1 mm.
            let off = (p - (p0 + delta * u)).norm();
            assert!(off < 1e-3, "u = {u}: off by {off}");
            assert!(r0.angle_to(&r) < 1e-2, "u = {u}");
        }
        path.at(1.0, &mut arm);
        let end: Vec<f64> = h
            .arm_joints
            .iter()
            .map(|j| path.end()[j.qpos_adr])
            .collect();
        assert_eq!(arm, end);
    }

    /// Where the arm cannot reach a waypoint with the palm turned as at the
    /// start, the palm turns and the waypoint is reached.
    #[test]
    fn a_path_beyond_the_arms_reach_at_a_fixed_orientation_turns_the_palm() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let h = scene.handles();
        let start = scene.start().qpos.clone();
        let mut kinematics = Kinematics::new(&scene);
        kinematics.set_qpos(&start);
        let p0 = kinematics.site_position(h.palm);
        let r0 = UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(h.palm));
        let mut solver = IkSolver::new(&scene, IkSettings::tracking()).unwrap();
        // 0.9 m above the start: the palm, held facing down, stops 2.3 cm short.
        let to = p0 + Vec3::new(0.0, 0.0, 0.9);
        let held = SiteTarget::position(h.palm, "palm", to).with_orientation(r0);
        let fixed = solver.solve(&[held], JointSelection::Arm, &start).unwrap();
        assert!(
            fixed.max_position_error() > 0.01,
            "{}",
            fixed.max_position_error()
        );
        let path = PalmPath::straight(&scene, &mut solver, &start, to, 0.01).unwrap();
        assert!(path.ik_max_error() < 1e-3, "{}", path.ik_max_error());
        kinematics.set_qpos(path.end());
        let r = UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(h.palm));
        assert!(r0.angle_to(&r) > 0.05, "{}", r0.angle_to(&r));
    }
}
