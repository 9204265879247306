//! Forward kinematics and site Jacobians of a scene, for solvers.

use nalgebra::Rotation3;

use super::{Data, Scene, SiteId};
use crate::math::{Vec3, rotation_from_xmat};

/// A scratch `mjData` for kinematic queries: set `qpos`, then read site poses
/// and Jacobians. No dynamics are computed.
pub struct Kinematics {
    data: Data,
}

impl Kinematics {
    /// Kinematics of `scene`, starting at its start state.
    pub fn new(scene: &Scene) -> Self {
        Self {
            data: scene.start_data(),
        }
    }

    /// Number of degrees of freedom `nv` (columns of a Jacobian).
    pub fn nv(&self) -> usize {
        self.data.model().ffi().nv as usize
    }

    /// The current `qpos`.
    pub fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }

    /// Sets `qpos` (size `nq`) and runs `mj_kinematics` and `mj_comPos`, so that
    /// site poses and Jacobians are current.
    pub fn set_qpos(&mut self, qpos: &[f64]) {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.kinematics();
        self.data.com_pos();
    }

    /// World position of a site [m].
    pub fn site_position(&self, site: SiteId) -> Vec3 {
        Vec3::from(self.data.site_xpos()[site.0])
    }

    /// World orientation of a site.
    pub fn site_rotation(&self, site: SiteId) -> Rotation3<f64> {
        rotation_from_xmat(&self.data.site_xmat()[site.0])
    }

    /// The site's translational and rotational Jacobians (`mj_jacSite`), each
    /// 3 × nv, row-major, in the world frame: ṗ = Jp q̇ [m/s], ω = Jr q̇ [rad/s].
    pub fn site_jacobian(&self, site: SiteId) -> (Vec<f64>, Vec<f64>) {
        self.data.jac_site(true, true, site.0)
    }
}
