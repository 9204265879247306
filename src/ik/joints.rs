//! Which joints the solver may move.

use std::fmt;
use std::str::FromStr;

use crate::scene::{Handles, RobotJoint};

/// The unknowns of an IK problem: the arm's joints, the hand's, or both. The
/// object's free joint never moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JointSelection {
    /// The arm's joints (7 for the Sawyer).
    Arm,
    /// The hand's joints (16 for the Allegro).
    Hand,
    /// Arm and hand.
    #[default]
    All,
}

impl JointSelection {
    /// The selected joints, arm first.
    pub fn joints(self, handles: &Handles) -> Vec<RobotJoint> {
        match self {
            Self::Arm => handles.arm_joints.clone(),
            Self::Hand => handles.hand_joints.clone(),
            Self::All => handles.robot_joints().cloned().collect(),
        }
    }
}

impl fmt::Display for JointSelection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Arm => "arm",
            Self::Hand => "hand",
            Self::All => "all",
        })
    }
}

impl FromStr for JointSelection {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "arm" => Ok(Self::Arm),
            "hand" => Ok(Self::Hand),
            "all" => Ok(Self::All),
            other => Err(format!(
                "unknown joint selection `{other}` (valid: arm, hand, all)"
            )),
        }
    }
}
