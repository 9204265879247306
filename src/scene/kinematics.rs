//! Forward kinematics and site Jacobians of a scene, for solvers.

use nalgebra::Rotation3;

use super::{BodyId, Data, GeomId, JointId, RobotJoint, Scene, SiteId};
use crate::math::{Vec3, rotation_from_xmat};

/// The signed distance between two geoms and the nearest points on each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeomDistance {
    /// Signed distance \[m\]: positive apart, negative in penetration.
    pub distance: f64,
    /// Nearest point on the first geom, world frame \[m\].
    pub on_first: Vec3,
    /// Nearest point on the second geom, world frame \[m\].
    pub on_second: Vec3,
}

impl GeomDistance {
    /// Unit vector from the second geom's point to the first's, signed so that
    /// moving the first geom along it increases the distance: the gradient
    /// direction ∂d/∂p₁. `None` when the points coincide.
    pub fn separating_direction(&self) -> Option<Vec3> {
        let v = (self.on_first - self.on_second) * self.distance.signum();
        let n = v.norm();
        (n > 1e-9).then(|| v / n)
    }
}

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
        self.set_qpos_frames(qpos);
        self.data.com_pos();
    }

    /// Sets `qpos` (size `nq`) and runs `mj_kinematics` only: site poses and
    /// joint frames (so [`Kinematics::joint_motion`]) are current, the Jacobians
    /// of `mj_jac` are not.
    pub fn set_qpos_frames(&mut self, qpos: &[f64]) {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.kinematics();
    }

    /// The motion of a point \[m\] fixed to a body that `joint` moves, per unit
    /// joint speed, world frame: (ṗ, ω). For a hinge with axis a through anchor
    /// c, ṗ = a × (p − c) [m/rad] and ω = a; for a slide, ṗ = a and ω = 0. These
    /// are the joint's columns of the point's Jacobian.
    pub fn joint_motion(&self, joint: &RobotJoint, point: &Vec3) -> (Vec3, Vec3) {
        let axis = Vec3::from(self.data.xaxis()[joint.id.0]);
        if joint.hinge {
            let anchor = Vec3::from(self.data.xanchor()[joint.id.0]);
            (axis.cross(&(point - anchor)), axis)
        } else {
            (axis, Vec3::zeros())
        }
    }

    /// World position of a site \[m\].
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

impl Kinematics {
    /// Signed distance between geoms `a` and `b` (`mj_geomDistance`), searched up
    /// to `max` \[m\]; beyond `max` the distance reported is `max`. Exact for
    /// convex primitives and meshes (MuJoCo's convex collision).
    pub fn geom_distance(&mut self, a: GeomId, b: GeomId, max: f64) -> GeomDistance {
        let mut fromto = [0.0; 6];
        let distance = self.data.geom_distance(a.0, b.0, max, Some(&mut fromto));
        GeomDistance {
            distance,
            on_first: Vec3::new(fromto[0], fromto[1], fromto[2]),
            on_second: Vec3::new(fromto[3], fromto[4], fromto[5]),
        }
    }

    /// Whether `joint` moves `site`: the joint's body is the site's body or one
    /// of its ancestors.
    pub fn joint_moves_site(&self, joint: JointId, site: SiteId) -> bool {
        let model = self.data.model();
        let body = model.jnt_bodyid()[joint.0];
        let parent = model.body_parentid();
        let mut b = model.site_bodyid()[site.0];
        loop {
            if b == body {
                return true;
            }
            if b == 0 {
                return false;
            }
            b = parent[b as usize];
        }
    }

    /// World position of a body's frame \[m\].
    pub fn body_position(&self, body: BodyId) -> Vec3 {
        Vec3::from(self.data.xpos()[body.0])
    }

    /// The body a geom is fixed to.
    pub fn geom_body(&self, geom: GeomId) -> BodyId {
        BodyId(self.data.model().geom_bodyid()[geom.0] as usize)
    }

    /// Translational Jacobian (3 × nv, row-major, world frame) of a point \[m\]
    /// fixed to `body` (`mj_jac`): ṗ = J q̇.
    pub fn point_jacobian(&self, point: &Vec3, body: BodyId) -> Vec<f64> {
        self.data
            .jac(true, false, &[point.x, point.y, point.z], body.0)
            .0
    }
}
