//! The hand's objective: distance residuals with analytic Jacobians, penalties,
//! and the force-closure metrics of the fingertip contacts.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::{SynthesisError, SynthesisSettings};
use crate::math::Vec3;
use crate::quality::{Contact, DirectionSet, FrictionCone, GraspMatrix, evaluate_matrix, q_plus};
use crate::scene::{FINGERTIP_SITES, GeomDistance, GeomId, Kinematics, RobotJoint, Scene};

/// One fingertip's distance to the object at the answer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FingerContact {
    /// The fingertip site's name.
    pub site: String,
    /// Signed distance from the fingertip geom to the object \[m\].
    pub distance: f64,
    /// max(0, −distance) \[m\].
    pub penetration: f64,
}

/// The force-closure metrics of the fingertip contacts (see [`crate::quality`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GraspQuality {
    /// Q+ (0 when the origin is inside the hull of the contact wrenches).
    pub q_plus: f64,
    /// Q− (< 0 is force closure), `None` when an LP had no solution.
    pub q_minus: Option<f64>,
    /// Why Q− is `None`.
    pub q_minus_reason: Option<String>,
    /// Ferrari–Canny ε.
    pub epsilon: f64,
    /// rank(G).
    pub rank: usize,
    /// rank 6 and ε > 0.
    pub force_closure: bool,
    /// μ of the cones.
    pub mu: f64,
    /// Torque scale of G [1/m].
    pub torque_scale: f64,
}

/// Search radius of the penalty distance queries \[m\]: beyond it a pair is clear.
const PENALTY_RANGE: f64 = 0.02;
/// Search radius of the fingertip distance queries \[m\].
const TIP_RANGE: f64 = 1.0;
/// Weight of the penalty residuals, relative to β.
const PENALTY_WEIGHT: f64 = 10.0;

/// Everything the objective needs about the scene, resolved once.
pub(crate) struct HandGeometry {
    pub joints: Vec<RobotJoint>,
    tips: [GeomId; 4],
    object: GeomId,
    pub object_body: crate::scene::BodyId,
    table: Option<GeomId>,
    /// Collidable hand geoms other than the fingertips.
    links: Vec<GeomId>,
    /// Every collidable hand geom.
    all: Vec<GeomId>,
}

impl HandGeometry {
    pub fn new(scene: &Scene) -> Result<Self, SynthesisError> {
        let h = scene.handles();
        let tips = h.fingertip_geoms.ok_or_else(|| {
            SynthesisError::Scene(
                "fingertip geoms `ff_tip_geom`, `mf_tip_geom`, `rf_tip_geom`, `th_tip_geom`".into(),
            )
        })?;
        let object = h.object.as_ref().ok_or_else(|| {
            SynthesisError::Scene("an object (a body `object` with a free joint)".into())
        })?;
        Ok(Self {
            joints: h.hand_joints.clone(),
            tips,
            object: object.geom,
            object_body: object.body,
            table: h.table,
            links: h
                .hand_geoms
                .iter()
                .copied()
                .filter(|g| !tips.contains(g))
                .collect(),
            all: h.hand_geoms.clone(),
        })
    }

    /// The four fingertip–object distances at the kinematics' configuration.
    pub fn tip_distances(&self, kin: &mut Kinematics) -> [GeomDistance; 4] {
        self.tips
            .map(|t| kin.geom_distance(t, self.object, TIP_RANGE))
    }

    /// Stacked residuals r and Jacobian ∂r/∂q (hand joints):
    /// √β (dᵢ − g) for the fingertips, then √(10β)·min(0, d + allowance) for the
    /// other hand geoms against the object and √(10β)·min(0, d − clearance) for
    /// every hand geom against the table. Each row's gradient is sᵀ J(p) with s
    /// the separating direction and J the Jacobian of the hand geom's nearest point p.
    pub fn residuals(
        &self,
        kin: &mut Kinematics,
        settings: &SynthesisSettings,
    ) -> (DVector<f64>, DMatrix<f64>) {
        let wt = settings.beta.sqrt();
        let wp = (PENALTY_WEIGHT * settings.beta).sqrt();
        let mut rows: Vec<(f64, Option<GeomDistance>, GeomId)> = Vec::new();
        for (tip, d) in self.tips.iter().zip(self.tip_distances(kin)) {
            rows.push((wt * (d.distance - settings.gap), Some(d), *tip));
        }
        for &g in &self.links {
            let d = kin.geom_distance(g, self.object, PENALTY_RANGE);
            let r = (d.distance + settings.penetration_allowance).min(0.0);
            if r < 0.0 {
                rows.push((wp * r, Some(d), g));
            }
        }
        if let Some(table) = self.table {
            for &g in &self.all {
                let d = kin.geom_distance(g, table, PENALTY_RANGE);
                let r = (d.distance - settings.table_clearance).min(0.0);
                if r < 0.0 {
                    rows.push((wp * r, Some(d), g));
                }
            }
        }
        let n = self.joints.len();
        let mut r = DVector::zeros(rows.len());
        let mut jac = DMatrix::zeros(rows.len(), n);
        let nv = kin.nv();
        for (i, (value, d, geom)) in rows.iter().enumerate() {
            r[i] = *value;
            let weight = if i < 4 { wt } else { wp };
            if let Some(s) = d.and_then(|d| d.separating_direction()) {
                let point = d.map_or(Vec3::zeros(), |d| d.on_first);
                let jp = kin.point_jacobian(&point, kin.geom_body(*geom));
                for (c, j) in self.joints.iter().enumerate() {
                    let col = Vec3::new(jp[j.dof_adr], jp[nv + j.dof_adr], jp[2 * nv + j.dof_adr]);
                    jac[(i, c)] = weight * s.dot(&col);
                }
            }
        }
        (r, jac)
    }

    /// The fingertip contacts as the quality module sees them: position on the
    /// object's surface, normal pointing into the object.
    pub fn contacts(&self, kin: &mut Kinematics) -> Option<Vec<Contact>> {
        self.tip_distances(kin)
            .iter()
            .map(|d| {
                let inward = -d.separating_direction()?;
                Contact::new(d.on_second, inward, None).ok()
            })
            .collect()
    }

    /// Q+ of the fingertip contacts (torques about the object's centre, scale 1).
    pub fn q_plus(&self, kin: &mut Kinematics, settings: &SynthesisSettings) -> Option<f64> {
        let g = self.grasp_matrix(kin, settings)?;
        Some(q_plus(&g))
    }

    fn grasp_matrix(
        &self,
        kin: &mut Kinematics,
        settings: &SynthesisSettings,
    ) -> Option<GraspMatrix> {
        let contacts = self.contacts(kin)?;
        let cone = FrictionCone::new(settings.mu, settings.cone_edges).ok()?;
        let centre = kin.body_position(self.object_body);
        GraspMatrix::new(&contacts, &cone, &centre, 1.0).ok()
    }

    /// All metrics of the fingertip contacts; `None` when a fingertip's contact
    /// normal is undefined (it is farther than 1 m away, or on the surface exactly).
    pub fn quality(
        &self,
        kin: &mut Kinematics,
        settings: &SynthesisSettings,
    ) -> Result<Option<GraspQuality>, SynthesisError> {
        let Some(g) = self.grasp_matrix(kin, settings) else {
            return Ok(None);
        };
        let directions = DirectionSet::new(settings.q_minus_directions)?;
        let report = evaluate_matrix(&g, &directions)?;
        Ok(Some(GraspQuality {
            q_plus: report.q_plus,
            q_minus: report.q_minus,
            q_minus_reason: report.q_minus_reason,
            epsilon: report.epsilon,
            rank: report.rank,
            force_closure: report.force_closure,
            mu: settings.mu,
            torque_scale: report.torque_scale_used,
        }))
    }

    /// The smallest signed distance \[m\] between any hand geom and the object or
    /// the table at the kinematics' configuration (searched up to 1 cm).
    pub fn clearance(&self, kin: &mut Kinematics) -> f64 {
        let obstacles: Vec<GeomId> = std::iter::once(self.object).chain(self.table).collect();
        let mut least = PENALTY_RANGE;
        for &g in &self.all {
            for &o in &obstacles {
                least = least.min(kin.geom_distance(g, o, PENALTY_RANGE).distance);
            }
        }
        least
    }

    /// Per-finger distances, for the report.
    pub fn fingers(&self, kin: &mut Kinematics) -> Vec<FingerContact> {
        self.tip_distances(kin)
            .iter()
            .zip(FINGERTIP_SITES)
            .map(|(d, site)| FingerContact {
                site: site.to_string(),
                distance: d.distance,
                penetration: (-d.distance).max(0.0),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObjectSpec;
    use crate::synthesis::pregrasp::{Approach, pregrasp, preshape};

    /// ∂r/∂q of the fingertip rows against central differences of r.
    #[test]
    fn distance_jacobian_matches_finite_differences() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let settings = SynthesisSettings::default();
        let geometry = HandGeometry::new(&scene).unwrap();
        let mut q = pregrasp(&scene, &Approach::top(), &settings).unwrap().qpos;
        preshape(&scene, &mut q);
        for j in &geometry.joints {
            if j.name.ends_with("_j1") || j.name.ends_with("_j2") {
                q[j.qpos_adr] = 0.4;
            }
        }
        let mut kin = Kinematics::new(&scene);
        kin.set_qpos(&q);
        let (_, jac) = geometry.residuals(&mut kin, &settings);
        let h = 1e-6;
        for (c, j) in geometry.joints.iter().enumerate() {
            let mut plus = q.clone();
            plus[j.qpos_adr] += h;
            let mut minus = q.clone();
            minus[j.qpos_adr] -= h;
            kin.set_qpos(&plus);
            let rp = geometry.residuals(&mut kin, &settings).0;
            kin.set_qpos(&minus);
            let rm = geometry.residuals(&mut kin, &settings).0;
            for i in 0..4 {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                assert!(
                    (fd - jac[(i, c)]).abs() < 1e-5 + 1e-3 * fd.abs(),
                    "row {i}, joint {}: analytic {} vs finite differences {fd}",
                    j.name,
                    jac[(i, c)]
                );
            }
        }
    }
}
