//! The robot's position servos, and the configurations validation drives them to.

use super::ValidationError;
use crate::scene::{Handles, RobotJoint, Scene};

/// Where each robot joint's servo target sits in `ctrl`. A hand joint that
/// follows another ([`crate::scene::Coupling`]) has none: the model's
/// equality moves it with its leader's servo.
pub(super) struct Servos {
    arm: Vec<usize>,
    hand: Vec<Option<usize>>,
}

fn ctrl_index(j: &RobotJoint) -> Result<usize, ValidationError> {
    j.actuator
        .map(|a| a.0)
        .ok_or_else(|| ValidationError::NoServo {
            joint: j.name.clone(),
        })
}

impl Servos {
    /// The servos of every arm joint and of every hand joint that follows no
    /// other; such a joint without one is an error.
    pub(super) fn resolve(handles: &Handles) -> Result<Self, ValidationError> {
        let arm = handles
            .arm_joints
            .iter()
            .map(ctrl_index)
            .collect::<Result<_, _>>()?;
        let hand = handles
            .hand_joints
            .iter()
            .enumerate()
            .map(|(k, j)| match handles.coupling_of(k) {
                Some(_) => Ok(j.actuator.map(|a| a.0)),
                None => ctrl_index(j).map(Some),
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { arm, hand })
    }

    /// Sets the arm's targets to `q` \[rad\] (arm-joint order).
    pub(super) fn set_arm(&self, ctrl: &mut [f64], q: &[f64]) {
        for (&i, &v) in self.arm.iter().zip(q) {
            ctrl[i] = v;
        }
    }

    /// Sets the hand's targets to `q` \[rad\] (hand-joint order).
    pub(super) fn set_hand(&self, ctrl: &mut [f64], q: &[f64]) {
        self.set_hand_between(ctrl, q, q, 0.0);
    }

    /// Sets the hand's targets to a + w (b − a) \[rad\], the blend of `a` and `b`
    /// (hand-joint order) with weight w; joints without a servo are skipped.
    pub(super) fn set_hand_between(&self, ctrl: &mut [f64], a: &[f64], b: &[f64], w: f64) {
        for ((i, &a), &b) in self.hand.iter().zip(a).zip(b) {
            if let Some(i) = *i {
                ctrl[i] = a + w * (b - a);
            }
        }
    }
}

/// The scene's start `qpos` with the arm at `arm` and the hand at `hand` \[rad\].
pub(super) fn configuration(scene: &Scene, arm: &[f64], hand: &[f64]) -> Vec<f64> {
    let h = scene.handles();
    let mut qpos = scene.start().qpos.clone();
    for (j, &v) in h.arm_joints.iter().zip(arm) {
        qpos[j.qpos_adr] = v;
    }
    for (j, &v) in h.hand_joints.iter().zip(hand) {
        qpos[j.qpos_adr] = v;
    }
    qpos
}

/// The squeeze targets: `closed` with each of the hand's squeezed servos
/// ([`Handles::squeeze`]) pressed on by its amount, clamped to its joint's
/// range; each joint that follows another ([`Handles::couplings`]) at its
/// leader's target through the coupling (it has no servo: the value records
/// where the equality takes it).
pub(super) fn squeezed(handles: &Handles, closed: &[f64]) -> Vec<f64> {
    let mut target = closed.to_vec();
    for &(k, delta) in &handles.squeeze {
        let (lo, hi) = handles.hand_joints[k].range;
        target[k] = (closed[k] + delta).clamp(lo, hi);
    }
    handles.couple(&mut target);
    target
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObjectSpec;

    #[test]
    fn the_squeeze_presses_only_the_hands_squeezed_joints_within_their_ranges() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let h = scene.handles();
        assert_eq!(h.squeeze.len(), 11);
        let mut closed = vec![0.5; h.hand_joints.len()];
        let (near_limit, _) = h.squeeze[2];
        closed[near_limit] = h.hand_joints[near_limit].range.1 - 0.01;
        let target = squeezed(h, &closed);
        for (k, j) in h.hand_joints.iter().enumerate() {
            let pressed = h.squeeze.iter().find(|(i, _)| *i == k).map(|(_, d)| *d);
            let expected = match (pressed, k == near_limit) {
                (Some(_), true) => j.range.1,
                (Some(d), false) => 0.5 + d,
                (None, _) => 0.5,
            };
            assert!((target[k] - expected).abs() < 1e-12, "{}", j.name);
        }
    }
}
