//! A grasp as synthesis hands it to validation: joint values for the arm and
//! the hand.

use serde::{Deserialize, Serialize};

use super::ValidationError;
use super::servos::squeezed;
use crate::scene::{Handles, RobotJoint};

/// A grasp: where the arm puts the hand, and how the hand closes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grasp {
    /// The arm at pre-grasp \[rad\], in the order of `Handles::arm_joints`.
    pub arm: Vec<f64>,
    /// The hand closed on the object \[rad\], in the order of `Handles::hand_joints`.
    pub hand_closed: Vec<f64>,
    /// The hand's open pre-shape \[rad\], same order; `None` opens every hand joint
    /// to 0 (clamped to its range), as in the scene's start state.
    pub hand_open: Option<Vec<f64>>,
    /// The hand's servo targets during the squeeze \[rad\], same order; `None`
    /// presses the hand's squeezed servos on past [`Self::hand_closed`] by
    /// their amounts ([`Handles::squeeze`]).
    #[serde(default)]
    pub hand_squeezed: Option<Vec<f64>>,
}

impl Grasp {
    /// Checks the sizes, finiteness and joint limits of every value against
    /// `handles` (a tolerance of 10⁻⁹ rad on the limits).
    pub fn check(&self, handles: &Handles) -> Result<(), ValidationError> {
        check_values("arm", &self.arm, &handles.arm_joints)?;
        check_values("hand_closed", &self.hand_closed, &handles.hand_joints)?;
        if let Some(open) = &self.hand_open {
            check_values("hand_open", open, &handles.hand_joints)?;
        }
        if let Some(squeezed) = &self.hand_squeezed {
            check_values("hand_squeezed", squeezed, &handles.hand_joints)?;
        }
        Ok(())
    }

    /// The squeeze's servo targets \[rad\]: [`Self::hand_squeezed`], or the
    /// hand's squeeze applied to [`Self::hand_closed`] (each squeezed servo
    /// pressed on by its amount, clamped to its joint's range).
    pub fn squeeze_targets(&self, handles: &Handles) -> Vec<f64> {
        match &self.hand_squeezed {
            Some(targets) => targets.clone(),
            None => squeezed(handles, &self.hand_closed),
        }
    }

    /// The open pre-shape \[rad\]: [`Self::hand_open`] or every joint at 0 within its range.
    pub fn open_shape(&self, handles: &Handles) -> Vec<f64> {
        match &self.hand_open {
            Some(open) => open.clone(),
            None => handles
                .hand_joints
                .iter()
                .map(|j| 0.0f64.clamp(j.range.0, j.range.1))
                .collect(),
        }
    }
}

fn check_values(
    what: &'static str,
    values: &[f64],
    joints: &[RobotJoint],
) -> Result<(), ValidationError> {
    if values.len() != joints.len() {
        return Err(ValidationError::GraspSize {
            what,
            expected: joints.len(),
            found: values.len(),
        });
    }
    for (joint, &value) in joints.iter().zip(values) {
        let (lo, hi) = joint.range;
        if !(value.is_finite() && (lo - 1e-9..=hi + 1e-9).contains(&value)) {
            return Err(ValidationError::GraspValue {
                what,
                joint: joint.name.clone(),
                value,
                range: (lo, hi),
            });
        }
    }
    Ok(())
}
