//! How far a geom can have moved between two configurations, and the hand
//! pairs' slack built on it: a pair whose distance was last found at least s
//! beyond its floor keeps that slack, less both geoms' motion since, and is
//! not queried again while any is left. The answers are the same as querying
//! every pair every time: a skipped pair is one whose distance is above both
//! its threshold and 0, which neither adds a residual nor deepens the deepest
//! overlap.
//!
//! The bound: a point of geom g moves at most Σⱼ Rⱼ|Δqⱼ| over the hinges j on
//! its chain to the world, Rⱼ a bound on the point's distance from joint j's
//! anchor in any configuration (from the model's body, joint and geom offsets
//! and the geom's bounding radius), plus |Δq| for each slide; any change of a
//! free or ball joint, or a mocap body on the chain, counts as unbounded.

use mujoco_rs::prelude::{MjModel, MjtJoint};

use crate::math::Vec3;

/// One joint's share of a geom's motion.
#[derive(Debug, Clone, PartialEq)]
enum Term {
    /// A hinge at qpos address `adr`: motion ≤ `reach` · |Δq|.
    Hinge { adr: usize, reach: f64 },
    /// A slide at `adr`: motion ≤ |Δq|.
    Slide { adr: usize },
    /// A free or ball joint's `width` coordinates at `adr`: any change is unbounded.
    Any { adr: usize, width: usize },
}

/// The joints that move a geom, with how far each can move it.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct GeomReach {
    terms: Vec<Term>,
    /// A mocap body on the chain: its pose is not in qpos.
    unbounded: bool,
}

impl GeomReach {
    /// The reach of every geom of `model`, by geom id.
    pub fn of_model(model: &MjModel) -> Vec<Self> {
        (0..model.ffi().ngeom as usize)
            .map(|g| Self::of_geom(model, g))
            .collect()
    }

    fn of_geom(model: &MjModel, geom: usize) -> Self {
        let mut reach = Self::default();
        let mut far = Vec3::from(model.geom_pos()[geom]).norm() + model.geom_rbound()[geom];
        let mut body = model.geom_bodyid()[geom] as usize;
        while body != 0 {
            reach.unbounded |= model.body_mocapid()[body] >= 0;
            let joints = body_joints(model, body);
            // How far the body's own joints can move its origin from where its parent puts it.
            let give: f64 = joints
                .iter()
                .map(|&j| match model.jnt_type()[j] {
                    MjtJoint::mjJNT_HINGE => 2.0 * Vec3::from(model.jnt_pos()[j]).norm(),
                    MjtJoint::mjJNT_SLIDE => {
                        let [lo, hi] = model.jnt_range()[j];
                        if model.jnt_limited()[j] {
                            lo.abs().max(hi.abs())
                        } else {
                            f64::INFINITY
                        }
                    }
                    _ => 0.0,
                })
                .sum();
            for &j in &joints {
                let adr = model.jnt_qposadr()[j] as usize;
                reach.terms.push(match model.jnt_type()[j] {
                    MjtJoint::mjJNT_HINGE => Term::Hinge {
                        adr,
                        reach: far + give,
                    },
                    MjtJoint::mjJNT_SLIDE => Term::Slide { adr },
                    MjtJoint::mjJNT_BALL => Term::Any { adr, width: 4 },
                    MjtJoint::mjJNT_FREE => Term::Any { adr, width: 7 },
                });
            }
            far += give + Vec3::from(model.body_pos()[body]).norm();
            body = model.body_parentid()[body] as usize;
        }
        reach
    }

    /// A bound on how far any point of the geom moved from configuration
    /// `from` to `to` \[m\]; +∞ when it cannot be bounded.
    pub fn motion(&self, from: &[f64], to: &[f64]) -> f64 {
        if self.unbounded {
            return f64::INFINITY;
        }
        self.terms
            .iter()
            .map(|t| match *t {
                Term::Hinge { adr, reach } => reach * (to[adr] - from[adr]).abs(),
                Term::Slide { adr } => (to[adr] - from[adr]).abs(),
                Term::Any { adr, width } => {
                    if from[adr..adr + width] == to[adr..adr + width] {
                        0.0
                    } else {
                        f64::INFINITY
                    }
                }
            })
            .sum()
    }
}

fn body_joints(model: &MjModel, body: usize) -> Vec<usize> {
    let (first, count) = (model.body_jntadr()[body], model.body_jntnum()[body]);
    (0..count.max(0) as usize)
        .map(|k| first as usize + k)
        .collect()
}

/// Each hand pair's slack \[m\]: how far beyond its floor its distance was
/// last known to be, less the motion since; and the configuration of the
/// last update.
#[derive(Debug, Clone, Default)]
pub(crate) struct PairSlack {
    last: Option<Vec<f64>>,
    slack: Vec<f64>,
    moved: Vec<f64>,
}

impl PairSlack {
    /// Takes in the configuration `qpos`: every geom's motion since the last
    /// one (+∞ at the first), subtracted from the pairs' slack as they are
    /// asked for ([`PairSlack::clear`]).
    pub fn advance(&mut self, reach: &[GeomReach], qpos: &[f64], pairs: usize) {
        self.moved.clear();
        match &self.last {
            Some(last) => self
                .moved
                .extend(reach.iter().map(|r| r.motion(last, qpos))),
            None => self.moved.resize(reach.len(), f64::INFINITY),
        }
        self.slack.resize(pairs, f64::NEG_INFINITY);
        let last = self.last.get_or_insert_with(Vec::new);
        last.clear();
        last.extend_from_slice(qpos);
    }

    /// Whether pair `k` of geoms `a`, `b` is still clear of its floor after
    /// their motion since the last configuration (its slack reduced by it).
    pub fn clear(&mut self, k: usize, a: usize, b: usize) -> bool {
        self.slack[k] -= self.moved[a] + self.moved[b];
        self.slack[k] > 0.0
    }

    /// Pair `k`'s distance is known to be at least `floor + slack`.
    pub fn set(&mut self, k: usize, slack: f64) {
        self.slack[k] = slack;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Arm, GeomId, Hand, Kinematics, ObjectSpec, Scene};
    use rand::{RngExt, SeedableRng};

    /// From random hand configurations to nearby ones, no point of any hand
    /// geom's bounding box moves farther than the bound.
    #[test]
    fn no_geom_moves_farther_than_its_bound() {
        let ball = ObjectSpec::builtin("ball").unwrap();
        for (hand, arm) in [("allegro_right", Arm::Sawyer), ("penta5", Arm::Floating)] {
            let scene = Scene::build_on(&ball, &Hand::builtin(hand).unwrap(), arm).unwrap();
            let model = scene.model();
            let reach = GeomReach::of_model(model);
            let h = scene.handles();
            let mut rng = rand::rngs::StdRng::seed_from_u64(3);
            let mut kin = Kinematics::new(&scene);
            let mut checked = 0;
            for _ in 0..200 {
                let mut q = scene.start().qpos.clone();
                let step: f64 = rng.random_range(0.001..0.3);
                for j in &h.hand_joints {
                    q[j.qpos_adr] = rng.random_range(-0.5..1.0);
                }
                let from = q.clone();
                for j in h.hand_joints.iter().chain(&h.arm_joints) {
                    q[j.qpos_adr] += rng.random_range(-step..step);
                }
                // Points on the geom's bounding sphere, in its frame.
                let points = |kin: &mut Kinematics, q: &[f64], g: GeomId| {
                    kin.set_qpos_frames(q);
                    let r = model.geom_rbound()[g.0];
                    let units = [
                        Vec3::x(),
                        Vec3::y(),
                        Vec3::z(),
                        Vec3::new(1.0, 1.0, 1.0).normalize(),
                    ];
                    units
                        .iter()
                        .flat_map(|u| [u * r, -u * r])
                        .map(|p| kin.geom_point(g, &p))
                        .collect::<Vec<_>>()
                };
                for &g in &h.hand_geoms {
                    let (a, b) = (points(&mut kin, &from, g), points(&mut kin, &q, g));
                    let moved = a
                        .iter()
                        .zip(&b)
                        .map(|(p, r)| (p - r).norm())
                        .fold(0.0, f64::max);
                    let bound = reach[g.0].motion(&from, &q);
                    assert!(
                        moved <= bound + 1e-12,
                        "{hand} geom {}: {moved} > {bound}",
                        g.0
                    );
                    checked += 1;
                }
            }
            assert!(checked > 1000);
        }
    }
}
