//! The hand's objective: distance residuals with analytic Jacobians, penalties,
//! and the force-closure metrics of the digits' contacts (one per digit, any
//! number of digits).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::motion::{GeomReach, PairSlack};
use super::variables::Variables;
use super::{SynthesisError, SynthesisSettings};
use crate::math::Vec3;
use crate::quality::{
    Contact, DirectionSet, FrictionCone, GraspMatrix, evaluate_matrix, min_norm_point_from,
    q_minus, q_plus,
};
use crate::scene::{
    BodyId, GeomDistance, GeomId, GeomPair, Kinematics, ObjectSurface, PairKind, Scene,
};

/// One digit's distance to the object at the answer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FingerContact {
    /// The digit's contact site's name.
    pub site: String,
    /// Signed distance from the digit's nearest contact geom to the object \[m\].
    pub distance: f64,
    /// max(0, −distance) \[m\].
    pub penetration: f64,
    /// Distance of the fingertip's nearest point on the object's parts to the
    /// object's real surface \[m\]; `None` when the parts are the surface.
    #[serde(default)]
    pub surface_distance: Option<f64>,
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

/// Q+ and Q− of the digits' contacts: what the search decides and ranks
/// its attempts by (see [`GraspQuality`] for the fields).
#[derive(Debug, Clone)]
pub(crate) struct Verdict {
    pub q_plus: f64,
    pub q_minus: Option<f64>,
    pub q_minus_reason: Option<String>,
}

/// A hand pair that overlaps at the answer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PairPenetration {
    /// What the pair joins.
    pub kind: PairKind,
    /// The two geoms' names, the hand geom first.
    pub geoms: [String; 2],
    /// Their bodies' names, in the same order.
    pub bodies: [String; 2],
    /// Penetration depth −d > 0 \[m\], d the signed distance (`mj_geomDistance`).
    pub depth: f64,
}

/// The stacked residuals of [`HandGeometry::residuals`] at one configuration.
pub(crate) struct Residuals {
    /// r: one row per digit, then one per penalised pair.
    pub r: DVector<f64>,
    /// ∂r/∂x over the optimiser's variables (rows × [`Variables::len`]).
    pub jac: DMatrix<f64>,
    /// The deepest pair overlap max(0, −d) among the pairs queried \[m\]:
    /// exact whenever it exceeds the penetration allowance (no pair that deep
    /// is skipped by the broad phase).
    pub deepest: f64,
}

/// One digit's contact at a configuration: its nearest contact geom, the
/// signed distance from it to the object's nearest part, and that part.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tip {
    geom: GeomId,
    distance: GeomDistance,
    part: GeomId,
}

/// Every digit's [`Tip`], in digit order; empty when a digit has no contact
/// geom.
#[derive(Debug, Clone)]
pub(crate) struct Tips(Vec<Tip>);

/// Search radius of the penalty distance queries \[m\]: beyond it a pair is clear.
const PENALTY_RANGE: f64 = 0.02;
/// Search radius of the fingertip distance queries \[m\].
const TIP_RANGE: f64 = 1.0;
/// Weight of the penalty residuals, relative to β.
const PENALTY_WEIGHT: f64 = 10.0;

/// Everything the objective needs about the scene, resolved once.
pub(crate) struct HandGeometry {
    /// The optimiser's variables: the hand joints that follow no other.
    pub variables: Variables,
    /// Each digit's contact geoms, and its site's name.
    digits: Vec<(Vec<GeomId>, String)>,
    /// Hand geoms on links that may not touch the object.
    untouchable: Vec<GeomId>,
    /// The object's parts.
    object: Vec<GeomId>,
    pub object_body: crate::scene::BodyId,
    /// The object's real surface, when its parts are not.
    surface: Option<std::sync::Arc<ObjectSurface>>,
    /// The hand's collision pairs ([`Handles::hand_pairs`](crate::scene::Handles)).
    pairs: Vec<GeomPair>,
    /// How far each geom can move with the joints ([`GeomReach`]), by geom id.
    reach: Vec<GeomReach>,
}

impl HandGeometry {
    pub fn new(scene: &Scene) -> Result<Self, SynthesisError> {
        let h = scene.handles();
        let model = scene.model();
        let digits = h
            .digits
            .iter()
            .zip(scene.digit_sites())
            .map(|(d, (_, site))| (d.geoms.clone(), site.to_string()))
            .collect();
        let may_touch = |g: &GeomId| {
            let body = BodyId(model.geom_bodyid()[g.0] as usize);
            h.touch.as_ref().is_none_or(|bodies| bodies.contains(&body))
        };
        let untouchable = h
            .hand_geoms
            .iter()
            .copied()
            .filter(|g| !may_touch(g))
            .collect();
        let object = h.object.as_ref().ok_or_else(|| {
            SynthesisError::Scene("an object (a body `object` with a free joint)".into())
        })?;
        Ok(Self {
            variables: Variables::new(h),
            digits,
            untouchable,
            object: object.geoms.clone(),
            object_body: object.body,
            surface: scene.object().and_then(|o| o.surface.clone()),
            pairs: h.hand_pairs.clone(),
            reach: GeomReach::of_model(model),
        })
    }

    /// The number of digits (the first rows of the residuals).
    pub fn digit_count(&self) -> usize {
        self.digits.len()
    }

    /// Every digit's contact at the kinematics' configuration.
    pub fn tips(&self, kin: &mut Kinematics) -> Tips {
        Tips(
            (0..self.digits.len())
                .map(|digit| self.tip(kin, digit))
                .collect::<Option<_>>()
                .unwrap_or_default(),
        )
    }

    /// Recomputes the contacts of `digits` only, at the kinematics'
    /// configuration, keeping the others': exact when no other digit's
    /// geoms moved since `tips` was computed ([`HandGeometry::digits_moved`]).
    pub fn retip(&self, kin: &mut Kinematics, tips: &mut Tips, digits: &[usize]) {
        for &digit in digits {
            if let (Some(slot), Some(tip)) = (tips.0.get_mut(digit), self.tip(kin, digit)) {
                *slot = tip;
            }
        }
    }

    /// Digit `digit`'s nearest contact geom, its distance to the object's
    /// nearest part and that part; `None` when the digit has no contact geom.
    fn tip(&self, kin: &mut Kinematics, digit: usize) -> Option<Tip> {
        self.digits[digit]
            .0
            .iter()
            .map(|&geom| {
                let (distance, part) = self.nearest_part(kin, geom);
                Tip {
                    geom,
                    distance,
                    part,
                }
            })
            .min_by(|a, b| a.distance.distance.total_cmp(&b.distance.distance))
    }

    /// For each variable (in [`Variables`]' order), the digits whose contact
    /// geoms it moves (through its own joint or a follower's).
    pub fn digits_moved(&self, kin: &Kinematics) -> Vec<Vec<usize>> {
        (0..self.variables.len())
            .map(|c| {
                (0..self.digits.len())
                    .filter(|&d| {
                        self.digits[d].0.iter().any(|&g| {
                            self.variables
                                .written(c)
                                .any(|j| kin.joint_moves_body(j.id, kin.geom_body(g)))
                        })
                    })
                    .collect()
            })
            .collect()
    }

    /// The distance from `geom` to the object's nearest part, the part with
    /// the lowest index on a tie. The parts are queried in the order of their
    /// bounding spheres' gaps ([`Kinematics::sphere_gap`]); a part whose
    /// bounding volumes are farther than the best distance so far
    /// ([`Kinematics::apart`]) cannot be nearer and is skipped, and once a
    /// sphere is, so are the rest.
    fn nearest_part(&self, kin: &mut Kinematics, geom: GeomId) -> (GeomDistance, GeomId) {
        let mut order: Vec<(f64, usize)> = self
            .object
            .iter()
            .enumerate()
            .map(|(i, &part)| (kin.sphere_gap(geom, part), i))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut best: Option<(GeomDistance, usize)> = None;
        for (gap, i) in order {
            let part = self.object[i];
            if let Some((nearest, _)) = &best {
                if gap > nearest.distance {
                    break;
                }
                if kin.apart(geom, part, nearest.distance.next_up()) {
                    continue;
                }
            }
            let d = kin.geom_distance(geom, part, TIP_RANGE);
            let nearer = best.as_ref().is_none_or(|(nearest, j)| {
                d.distance < nearest.distance || (d.distance == nearest.distance && i < *j)
            });
            if nearer {
                best = Some((d, i));
            }
        }
        let (d, i) = best.expect("an object has at least one part");
        (d, self.object[i])
    }

    /// Stacked residuals r and Jacobian ∂r/∂x (the [`Variables`]) at the
    /// kinematics' configuration, whose digits' contacts are `tips`: √β (dᵢ − g) for
    /// the digits (dᵢ from each digit's nearest contact geom), then one row
    /// √(10β)·min(0, d − t) per hand pair whose distance d is below its
    /// threshold t: t = −allowance for hand–hand and hand–object pairs, t =
    /// table clearance for hand–table pairs and for hand–object pairs of links
    /// that may not touch (the description's `touch`). Pairs whose
    /// bounding volumes are at least t apart ([`Kinematics::apart`]: spheres,
    /// then oriented boxes) are skipped unqueried. Each row's
    /// gradient is analytic, ∂d/∂q = sᵀ(J_a(p_a) − J_b(p_b))
    /// ([`Kinematics::distance_gradient`]).
    pub fn residuals(
        &self,
        kin: &mut Kinematics,
        settings: &SynthesisSettings,
        tips: &Tips,
        slack: &mut PairSlack,
    ) -> Residuals {
        let wt = settings.beta.sqrt();
        let wp = (PENALTY_WEIGHT * settings.beta).sqrt();
        let mut rows: Vec<(f64, f64, GeomDistance, GeomId, GeomId)> = Vec::new();
        let mut deepest = 0.0_f64;
        for t in &tips.0 {
            let d = t.distance;
            rows.push((wt * (d.distance - settings.gap), wt, d, t.geom, t.part));
        }
        slack.advance(&self.reach, kin.qpos(), self.pairs.len());
        for (k, p) in self.pairs.iter().enumerate() {
            let threshold = match p.kind {
                PairKind::HandTable => settings.table_clearance,
                PairKind::LinkObject if self.untouchable.contains(&p.hand) => {
                    settings.table_clearance
                }
                _ => -settings.penetration_allowance,
            };
            // Clear of the floor: no residual, and no overlap for `deepest`.
            let floor = threshold.max(0.0);
            if slack.clear(k, p.hand.0, p.other.0) {
                continue;
            }
            if let Some(gap) = kin.separation(p.hand, p.other, threshold) {
                slack.set(k, gap - floor);
                continue;
            }
            let d = kin.geom_distance(p.hand, p.other, PENALTY_RANGE);
            slack.set(k, d.distance - floor);
            deepest = deepest.max(-d.distance);
            if d.distance < threshold {
                rows.push((wp * (d.distance - threshold), wp, d, p.hand, p.other));
            }
        }
        let mut r = DVector::zeros(rows.len());
        let mut jac = DMatrix::zeros(rows.len(), self.variables.len());
        for (i, (value, weight, d, a, b)) in rows.iter().enumerate() {
            r[i] = *value;
            if let Some(grad) = kin.distance_gradient(d, *a, *b) {
                for c in 0..self.variables.len() {
                    jac[(i, c)] = weight * self.variables.column(&grad, c);
                }
            }
        }
        Residuals { r, jac, deepest }
    }

    /// Every hand pair that overlaps (d < 0) at the kinematics' configuration,
    /// deepest first.
    pub fn penetrations(&self, kin: &mut Kinematics, scene: &Scene) -> Vec<PairPenetration> {
        let mut found: Vec<PairPenetration> = self
            .pairs
            .iter()
            .filter_map(|p| {
                if kin.apart(p.hand, p.other, 0.0) {
                    return None;
                }
                let d = kin.geom_distance(p.hand, p.other, PENALTY_RANGE).distance;
                (d < 0.0).then(|| {
                    let (geoms, bodies) = p.names(scene.model());
                    PairPenetration {
                        kind: p.kind,
                        geoms,
                        bodies,
                        depth: -d,
                    }
                })
            })
            .collect();
        found.sort_by(|a, b| b.depth.total_cmp(&a.depth));
        found
    }

    /// The digits' contacts `tips` as the quality module sees them: position
    /// on the object's surface, normal pointing into the object.
    pub fn contacts(&self, tips: &Tips) -> Option<Vec<Contact>> {
        tips.0.iter().map(contact).collect()
    }

    /// [`Self::contacts`] at the kinematics' configuration, each with the body
    /// of the digit geom that makes it.
    pub fn contacts_on(&self, kin: &mut Kinematics) -> Option<Vec<(Contact, BodyId)>> {
        let tips = self.tips(kin);
        tips.0
            .iter()
            .map(|t| Some((contact(t)?, kin.geom_body(t.geom))))
            .collect()
    }

    /// Q+ of the fingertip contacts `tips` (torques about the object's centre,
    /// scale 1).
    pub fn q_plus(
        &self,
        kin: &Kinematics,
        settings: &SynthesisSettings,
        tips: &Tips,
    ) -> Option<f64> {
        let g = self.grasp_matrix(kin, settings, tips)?;
        Some(q_plus(&g))
    }

    /// Q+ of `base`, G of some contacts ([`HandGeometry::grasp_matrix`]),
    /// with the contacts of `digits` replaced by theirs in `tips`
    /// ([`GraspMatrix::replace_contact`]): [`HandGeometry::q_plus`] of `tips`
    /// (up to rounding) when the other digits' contacts are `base`'s, its
    /// min-norm point started from `start`, the active set of `base`'s
    /// ([`min_norm_point_from`]). `None` when a replaced contact is undefined.
    pub fn q_plus_replacing(
        &self,
        kin: &Kinematics,
        settings: &SynthesisSettings,
        (base, start): (&GraspMatrix, &[(usize, f64)]),
        tips: &Tips,
        digits: &[usize],
    ) -> Option<f64> {
        let cone = FrictionCone::new(settings.mu, settings.cone_edges).ok()?;
        let centre = kin.body_position(self.object_body);
        let mut g = base.clone();
        for &digit in digits {
            let c = contact(tips.0.get(digit)?)?;
            g.replace_contact(digit, &c, &cone, &centre).ok()?;
        }
        Some(min_norm_point_from(&g, start).distance())
    }

    /// G of the contacts `tips` (μ and m of `settings`), torques about the
    /// object's centre with scale 1; `None` when a contact is undefined.
    pub fn grasp_matrix(
        &self,
        kin: &Kinematics,
        settings: &SynthesisSettings,
        tips: &Tips,
    ) -> Option<GraspMatrix> {
        let contacts = self.contacts(tips)?;
        let cone = FrictionCone::new(settings.mu, settings.cone_edges).ok()?;
        let centre = kin.body_position(self.object_body);
        GraspMatrix::new(&contacts, &cone, &centre, 1.0).ok()
    }

    /// Q+ and Q− (μ, m and K of `settings`) of the fingertip contacts `tips`;
    /// `None` when a contact is undefined, an error when Q−'s LPs fail.
    pub fn verdict(
        &self,
        kin: &Kinematics,
        settings: &SynthesisSettings,
        tips: &Tips,
    ) -> Result<Option<Verdict>, SynthesisError> {
        let Some(g) = self.grasp_matrix(kin, settings, tips) else {
            return Ok(None);
        };
        let directions = DirectionSet::new(settings.q_minus_directions)?;
        let q_minus = q_minus(&g, &directions)?;
        Ok(Some(Verdict {
            q_plus: q_plus(&g),
            q_minus: q_minus.value(),
            q_minus_reason: q_minus.reason().map(str::to_owned),
        }))
    }

    /// All metrics of the fingertip contacts `tips`; `None` when a fingertip's
    /// contact normal is undefined (it is farther than 1 m away, or on the
    /// surface exactly).
    pub fn quality(
        &self,
        kin: &Kinematics,
        settings: &SynthesisSettings,
        tips: &Tips,
    ) -> Result<Option<GraspQuality>, SynthesisError> {
        let Some(g) = self.grasp_matrix(kin, settings, tips) else {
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
    /// the table at the kinematics' configuration (searched up to 2 cm; a pair
    /// whose bounds are 2 cm apart, [`Kinematics::apart`], is not queried).
    pub fn clearance(&self, kin: &mut Kinematics) -> f64 {
        let mut least = PENALTY_RANGE;
        for p in &self.pairs {
            let near = matches!(p.kind, PairKind::LinkObject | PairKind::HandTable)
                && !kin.apart(p.hand, p.other, PENALTY_RANGE);
            if near {
                least = least.min(kin.geom_distance(p.hand, p.other, PENALTY_RANGE).distance);
            }
        }
        least
    }

    /// Per-digit distances of the contacts `tips`, for the report.
    pub fn fingers(&self, kin: &Kinematics, tips: &Tips) -> Vec<FingerContact> {
        let (x, q) = kin.body_pose(self.object_body);
        let into_object = crate::math::unit_quaternion(q)
            .unwrap_or_default()
            .inverse();
        let to_object = |p: &Vec3| (into_object * (p - Vec3::from(x))).into();
        tips.0
            .iter()
            .map(|t| &t.distance)
            .zip(&self.digits)
            .map(|(d, (_, site))| FingerContact {
                site: site.clone(),
                distance: d.distance,
                penetration: (-d.distance).max(0.0),
                surface_distance: self
                    .surface
                    .as_ref()
                    .map(|s| s.distance(to_object(&d.on_second))),
            })
            .collect()
    }
}

/// A digit's contact as the quality module sees it: the nearest point on
/// the object, the normal pointing into the object; `None` when the
/// points coincide (no normal).
fn contact(t: &Tip) -> Option<Contact> {
    let inward = -t.distance.separating_direction()?;
    Contact::new(t.distance.on_second, inward, None).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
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
        let h = scene.handles();
        for digit in &h.digits {
            for id in &digit.joints[1..3] {
                q[joint(&scene, *id).qpos_adr] = 0.4;
            }
        }
        let mut kin = Kinematics::new(&scene);
        let digits = geometry.digit_count();
        assert_jacobian_matches_differences(&geometry, &mut kin, &q, &settings, Some(digits));
    }

    /// Each column of the residuals' Jacobian at `q` against central
    /// differences (h = 1e-6 rad) of r: rows `0..rows`, or every row (whose
    /// count must then not change with the step) when `rows` is `None`.
    fn assert_jacobian_matches_differences(
        geometry: &HandGeometry,
        kin: &mut Kinematics,
        q: &[f64],
        settings: &SynthesisSettings,
        rows: Option<usize>,
    ) {
        let residuals = |kin: &mut Kinematics, q: &[f64]| {
            kin.set_qpos(q);
            let tips = geometry.tips(kin);
            geometry.residuals(kin, settings, &tips, &mut PairSlack::default())
        };
        let at = residuals(kin, q);
        let h = 1e-6;
        let vars = &geometry.variables;
        let x = vars.read(q);
        for (c, j) in vars.joints().enumerate() {
            let (mut plus, mut minus) = (q.to_vec(), q.to_vec());
            let mut step = x.clone();
            step[c] += h;
            vars.write(&step, &mut plus);
            step[c] -= 2.0 * h;
            vars.write(&step, &mut minus);
            let rp = residuals(kin, &plus).r;
            let rm = residuals(kin, &minus).r;
            if rows.is_none() {
                assert_eq!((rp.len(), rm.len()), (at.r.len(), at.r.len()));
            }
            for i in 0..rows.unwrap_or(at.r.len()) {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                assert!(
                    (fd - at.jac[(i, c)]).abs() < 1e-5 + 1e-3 * fd.abs(),
                    "row {i}, joint {}: analytic {} vs finite differences {fd}",
                    j.name,
                    at.jac[(i, c)]
                );
            }
        }
    }

    /// The hand joint `id`.
    fn joint(scene: &Scene, id: crate::scene::JointId) -> &crate::scene::RobotJoint {
        let joints = &scene.handles().hand_joints;
        joints.iter().find(|j| j.id == id).unwrap()
    }

    /// The start posture with the first two digits flexed (second joint 1.2)
    /// and turned into each other (first joints −0.3 and 0.3).
    fn fingers_pushed_together(scene: &Scene) -> Vec<f64> {
        let mut q = scene.start().qpos.clone();
        let digits = &scene.handles().digits;
        for (digit, turn) in digits.iter().zip([-0.3, 0.3]) {
            q[joint(scene, digit.joints[0]).qpos_adr] = turn;
            q[joint(scene, digit.joints[1]).qpos_adr] = 1.2;
        }
        q
    }

    /// The distance between two capsules, each its segment's end points and
    /// radius: the closest points of the segments (Ericson, *Real-Time
    /// Collision Detection*, 5.1.9) less both radii.
    fn capsule_distance(p1: Vec3, q1: Vec3, r1: f64, p2: Vec3, q2: Vec3, r2: f64) -> f64 {
        let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
        let (a, e, f, c, b) = (
            d1.dot(&d1),
            d2.dot(&d2),
            d2.dot(&r),
            d1.dot(&r),
            d1.dot(&d2),
        );
        let mut s = ((b * f - c * e) / (a * e - b * b)).clamp(0.0, 1.0);
        let mut t = (b * s + f) / e;
        if t < 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else if t > 1.0 {
            t = 1.0;
            s = ((b - c) / a).clamp(0.0, 1.0);
        }
        ((p1 + d1 * s) - (p2 + d2 * t)).norm() - r1 - r2
    }

    /// Two fingertips pushed into each other are reported as a finger_finger
    /// pair, as deep as the closed-form capsule–capsule distance says.
    #[test]
    fn fingers_pushed_together_report_their_overlap() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let geometry = HandGeometry::new(&scene).unwrap();
        let q = fingers_pushed_together(&scene);
        let mut kin = Kinematics::new(&scene);
        kin.set_qpos(&q);
        let found = geometry.penetrations(&mut kin, &scene);
        let tips = found
            .iter()
            .find(|p| p.geoms == ["ff_tip_geom", "mf_tip_geom"])
            .expect("the fingertips overlap");
        assert_eq!(tips.kind, PairKind::FingerFinger);
        assert_eq!(tips.bodies, ["ff_distal", "mf_distal"]);
        let mut data = scene.start_data();
        scene.reset(&mut data, &q);
        let [ff, mf] = [0, 1].map(|i| scene.handles().digits[i].geoms[0].0);
        let segment = |g: usize| {
            let (c, m) = (Vec3::from(data.geom_xpos()[g]), data.geom_xmat()[g]);
            let axis = Vec3::new(m[2], m[5], m[8]) * scene.model().geom_size()[g][1];
            (c - axis, c + axis, scene.model().geom_size()[g][0])
        };
        let ((p1, q1, r1), (p2, q2, r2)) = (segment(ff), segment(mf));
        let expected = -capsule_distance(p1, q1, r1, p2, q2, r2);
        assert!(
            expected > 0.01,
            "the test's fingers must overlap: {expected}"
        );
        assert!(
            (tips.depth - expected).abs() < 1e-6,
            "{} ≠ {expected}",
            tips.depth
        );
        assert!(found.windows(2).all(|w| w[0].depth >= w[1].depth));
        assert!(found.iter().all(|p| p.depth > 0.0));
        // Open, the same hand overlaps nothing by as much as 1 mm.
        kin.set_qpos(&scene.start().qpos);
        let open = geometry.penetrations(&mut kin, &scene);
        assert!(open.iter().all(|p| p.depth < 1e-3), "{open:?}");
    }

    /// ∂r/∂q of every row, the hand–hand penalty rows included, against
    /// central differences of r, with the index and middle fingers overlapping.
    #[test]
    fn pair_jacobian_matches_finite_differences() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let settings = SynthesisSettings::default();
        let geometry = HandGeometry::new(&scene).unwrap();
        let q = fingers_pushed_together(&scene);
        let mut kin = Kinematics::new(&scene);
        kin.set_qpos(&q);
        let tips = geometry.tips(&mut kin);
        let at = geometry.residuals(&mut kin, &settings, &tips, &mut PairSlack::default());
        assert!(at.r.len() > 10, "{} rows", at.r.len());
        assert!(at.deepest > 0.01);
        assert_jacobian_matches_differences(&geometry, &mut kin, &q, &settings, None);
    }
}
