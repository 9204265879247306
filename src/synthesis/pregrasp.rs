//! The pre-grasp: the arm's IK puts the palm above the object, facing it.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::Serialize;

use super::{SynthesisError, SynthesisSettings};
use crate::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use crate::math::Vec3;
use crate::scene::{PALM_SITE, Scene};

/// Where the palm comes from: its inner-face normal points along `direction`
/// (toward the object) and the fingers along `fingers` (made orthogonal to it).
#[derive(Debug, Clone, PartialEq)]
pub struct Approach {
    /// Palm normal, world frame (default (0, 0, −1): from above).
    pub direction: Vec3,
    /// Finger direction, world frame (default (1, 0, 0)).
    pub fingers: Vec3,
}

impl Default for Approach {
    fn default() -> Self {
        Self {
            direction: Vec3::new(0.0, 0.0, -1.0),
            fingers: Vec3::new(1.0, 0.0, 0.0),
        }
    }
}

impl Approach {
    /// The palm site's orientation: local x = palm normal, z = fingers, y = z × x.
    /// For the default this is the course's quaternion (0.7071, 0, 0.7071, 0).
    pub fn palm_orientation(&self) -> Result<UnitQuaternion<f64>, SynthesisError> {
        let x = self.direction.try_normalize(1e-9);
        let z = x.and_then(|x| (self.fingers - x * x.dot(&self.fingers)).try_normalize(1e-9));
        let (Some(x), Some(z)) = (x, z) else {
            return Err(SynthesisError::BadSettings(
                "approach direction and finger direction must be non-zero and not parallel".into(),
            ));
        };
        let y = z.cross(&x);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        Ok(UnitQuaternion::from_rotation_matrix(&r))
    }
}

/// The pre-grasp configuration and how well the arm reached it.
#[derive(Debug, Clone, Serialize)]
pub struct PreGrasp {
    /// The palm target position \[m\].
    pub palm_target: [f64; 3],
    /// Whether the arm's IK converged.
    pub converged: bool,
    /// Position error of the palm \[m\].
    pub position_error: f64,
    /// Orientation error of the palm \[rad\].
    pub orientation_error: f64,
    /// The configuration: arm at the pre-grasp, hand in its pre-shape (nq).
    #[serde(skip)]
    pub qpos: Vec<f64>,
}

/// The thumb-opposed pre-shape: thumb rotated under the palm (th_j0 = 1.2,
/// th_j1 = 0.3), fingers straight. Joints are found by name; others keep `qpos`.
pub fn preshape(scene: &Scene, qpos: &mut [f64]) {
    for j in &scene.handles().hand_joints {
        let v = match j.name.as_str() {
            "th_j0" => 1.2,
            "th_j1" => 0.3,
            _ => 0.0,
        };
        qpos[j.qpos_adr] = f64::clamp(v, j.range.0, j.range.1);
    }
}

/// Solves the arm for the palm pose above the object: target p = c + H·(−a) +
/// s·f, with c the object centre, a the approach direction, f the finger
/// direction and s the palm offset; orientation from [`Approach::palm_orientation`].
pub fn pregrasp(scene: &Scene, settings: &SynthesisSettings) -> Result<PreGrasp, SynthesisError> {
    let object = scene.handles().object.as_ref().ok_or_else(|| {
        SynthesisError::Scene("an object (a body `object` with a free joint)".into())
    })?;
    let qpos0 = &scene.start().qpos;
    let centre = Vec3::new(
        qpos0[object.qpos_adr],
        qpos0[object.qpos_adr + 1],
        qpos0[object.qpos_adr + 2],
    );
    let a = &settings.approach;
    let orientation = a.palm_orientation()?;
    let fingers = orientation * Vec3::z();
    let normal = orientation * Vec3::x();
    let target = centre - normal * settings.height + fingers * settings.palm_offset;
    let palm =
        SiteTarget::position(scene.handles().palm, PALM_SITE, target).with_orientation(orientation);
    let ik = IkSettings {
        max_iterations: 2000,
        max_restarts: 20,
        ..IkSettings::default()
    };
    let mut solver = IkSolver::new(scene, ik)?;
    let mut initial = qpos0.clone();
    preshape(scene, &mut initial);
    let result = solver.solve(std::slice::from_ref(&palm), JointSelection::Arm, &initial)?;
    Ok(PreGrasp {
        palm_target: target.into(),
        converged: result.converged,
        position_error: result.max_position_error(),
        orientation_error: result.max_orientation_error(),
        qpos: result.qpos,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_approach_is_the_course_quaternion() {
        let q = Approach::default().palm_orientation().unwrap();
        let course = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(1.0, 0.0, 1.0, 0.0));
        assert!(q.angle_to(&course) < 1e-4);
        let parallel = Approach {
            direction: Vec3::z(),
            fingers: Vec3::z() * 2.0,
        };
        assert!(parallel.palm_orientation().is_err());
    }
}
