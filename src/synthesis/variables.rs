//! The hand optimisation's variables: the hand joints that follow no other
//! ([`Handles::independent_joints`]). A joint that follows another through the
//! model's joint equality or a narrow fixed tendon ([`Coupling`]) is derived
//! from it, q = offset + ratio · q_leader, so every configuration the
//! optimiser visits is one the constrained hand can take, and the Jacobian's
//! column of a leader is, by the chain rule, ∂r/∂q_leader + Σ ratio ·
//! ∂r/∂q_follower.

use nalgebra::DVector;

use crate::scene::{Coupling, Handles, RobotJoint};

/// The optimiser's coordinates over the hand joints.
pub(crate) struct Variables {
    /// Every hand joint (`Handles::hand_joints`).
    joints: Vec<RobotJoint>,
    /// The variables: indices into `joints` of those that follow no other.
    free: Vec<usize>,
    /// Each variable's range, narrowed so that its followers stay within theirs.
    ranges: Vec<(f64, f64)>,
    couplings: Vec<Coupling>,
}

impl Variables {
    /// The hand's variables in `handles`.
    pub fn new(handles: &Handles) -> Self {
        let free = handles.independent_joints();
        Self {
            joints: handles.hand_joints.clone(),
            ranges: free.iter().map(|&k| handles.free_range(k)).collect(),
            free,
            couplings: handles.couplings.clone(),
        }
    }

    /// The number of variables.
    pub fn len(&self) -> usize {
        self.free.len()
    }

    /// The variables' joints, in order.
    pub fn joints(&self) -> impl Iterator<Item = &RobotJoint> {
        self.free.iter().map(|&k| &self.joints[k])
    }

    /// The joints variable `c` sets: its own and its followers'.
    pub fn written(&self, c: usize) -> impl Iterator<Item = &RobotJoint> {
        let k = self.free[c];
        std::iter::once(&self.joints[k]).chain(
            self.couplings
                .iter()
                .filter(move |cp| cp.leader == k)
                .map(|cp| &self.joints[cp.joint]),
        )
    }

    /// Whether each variable moves a digit: its joint, or one that follows it,
    /// is one of the `handles`' digits' joints (false for a wrist).
    pub fn in_digits(&self, handles: &Handles) -> Vec<bool> {
        let digit_joints: Vec<_> = handles
            .digits
            .iter()
            .flat_map(|d| d.joints.iter().copied())
            .collect();
        (0..self.len())
            .map(|c| self.written(c).any(|j| digit_joints.contains(&j.id)))
            .collect()
    }

    /// The variables read from a configuration `qpos` (nq).
    pub fn read(&self, qpos: &[f64]) -> DVector<f64> {
        DVector::from_iterator(self.len(), self.joints().map(|j| qpos[j.qpos_adr]))
    }

    /// Every hand joint's value at `x` (`hand_joints` order), followers derived.
    pub fn hand(&self, x: &DVector<f64>) -> Vec<f64> {
        let mut hand = vec![0.0; self.joints.len()];
        for (&k, &v) in self.free.iter().zip(x.iter()) {
            hand[k] = v;
        }
        for c in &self.couplings {
            hand[c.joint] = c.follow(hand[c.leader]);
        }
        hand
    }

    /// Writes every hand joint at `x` into `qpos` (nq).
    pub fn write(&self, x: &DVector<f64>, qpos: &mut [f64]) {
        for (j, v) in self.joints.iter().zip(self.hand(x)) {
            qpos[j.qpos_adr] = v;
        }
    }

    /// `x` clamped to the variables' (narrowed) ranges.
    pub fn clamp(&self, x: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            x.len(),
            x.iter()
                .zip(&self.ranges)
                .map(|(v, (lo, hi))| v.clamp(*lo, *hi)),
        )
    }

    /// ∂f/∂x_c from the gradient of f over the model's dofs (`grad`, nv):
    /// the variable's own dof plus ratio times each follower's.
    pub fn column(&self, grad: &[f64], c: usize) -> f64 {
        let k = self.free[c];
        let own = grad[self.joints[k].dof_adr];
        self.couplings
            .iter()
            .filter(|cp| cp.leader == k)
            .fold(own, |sum, cp| {
                sum + cp.ratio * grad[self.joints[cp.joint].dof_adr]
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Hand, ObjectSpec, Scene};

    fn penta5() -> Scene {
        let hand = Hand::builtin("penta5").unwrap();
        Scene::build_with(&ObjectSpec::builtin("ball").unwrap(), &hand).unwrap()
    }

    #[test]
    fn followers_are_derived_and_leaders_carry_their_columns() {
        let scene = penta5();
        let h = scene.handles();
        let v = Variables::new(h);
        assert_eq!(
            (h.hand_joints.len(), v.len(), h.couplings.len()),
            (22, 18, 4)
        );
        let x = DVector::from_fn(v.len(), |i, _| 0.01 * i as f64);
        let hand = v.hand(&x);
        for c in &h.couplings {
            assert_eq!(hand[c.joint], c.follow(hand[c.leader]));
            assert!(h.hand_joints[c.joint].name.ends_with("_j1"));
            assert!(h.hand_joints[c.leader].name.ends_with("_j2"));
        }
        let mut qpos = scene.start().qpos.clone();
        v.write(&x, &mut qpos);
        assert_eq!(v.read(&qpos), x);
        // The column of ff_j2 sums its own dof and ff_j1's (ratio 1).
        let c = v.joints().position(|j| j.name == "ff_j2").unwrap();
        let (own, follower) = (
            h.joint_by_name("ff_j2").unwrap(),
            h.joint_by_name("ff_j1").unwrap(),
        );
        let mut grad = vec![0.0; scene.model().ffi().nv as usize];
        grad[own.dof_adr] = 2.0;
        grad[follower.dof_adr] = 3.0;
        assert_eq!(v.column(&grad, c), 5.0);
        let far = DVector::from_element(v.len(), 10.0);
        let clamped = v.hand(&v.clamp(&far));
        assert!(
            h.hand_joints
                .iter()
                .zip(&clamped)
                .all(|(j, q)| *q <= j.range.1)
        );
    }

    #[test]
    fn a_hand_without_couplings_has_every_joint_free() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let v = Variables::new(scene.handles());
        assert_eq!(v.len(), 16);
        let x = DVector::from_element(16, 0.3);
        assert_eq!(v.hand(&x), vec![0.3; 16]);
    }
}
