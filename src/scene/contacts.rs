//! Sets of geoms and the contacts between them: which geoms belong to the hand
//! or the robot, and how deep two sets interpenetrate.

use mujoco_rs::prelude::{MjModel, MjtObjBase};

use super::{BodyId, Data, GeomId, Handles};

/// A set of geoms of one model (membership by geom id).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GeomSet {
    member: Vec<bool>,
}

impl GeomSet {
    /// Every geom on `root` or on a body below it in the kinematic tree.
    pub fn subtree(model: &MjModel, root: BodyId) -> Self {
        let parent = model.body_parentid();
        let below = |mut b: usize| loop {
            if b == root.0 {
                break true;
            }
            if b == 0 {
                break false;
            }
            b = parent[b] as usize;
        };
        Self {
            member: model
                .geom_bodyid()
                .iter()
                .map(|&b| below(b as usize))
                .collect(),
        }
    }

    /// The hand: the geoms in the subtree of the palm site's body.
    pub fn hand(model: &MjModel, handles: &Handles) -> Self {
        Self::subtree(model, BodyId(model.site_bodyid()[handles.palm.0] as usize))
    }

    /// The robot: the geoms in the subtree of the body of the arm's first joint
    /// (the hand when the model has no arm joints).
    pub fn robot(model: &MjModel, handles: &Handles) -> Self {
        match handles.arm_joints.first() {
            Some(j) => Self::subtree(model, BodyId(model.jnt_bodyid()[j.id.0] as usize)),
            None => Self::hand(model, handles),
        }
    }

    /// The object's geoms (its parts).
    pub fn object(model: &MjModel, object: &super::ObjectHandles) -> Self {
        Self::subtree(model, object.body)
    }

    /// The one geom `geom`.
    pub fn single(model: &MjModel, geom: GeomId) -> Self {
        let n = model.ffi().ngeom as usize;
        Self {
            member: (0..n).map(|g| g == geom.0).collect(),
        }
    }

    /// Every geom that is not in this set.
    pub fn complement(&self) -> Self {
        Self {
            member: self.member.iter().map(|m| !m).collect(),
        }
    }

    /// Whether `geom` is in the set.
    pub fn contains(&self, geom: GeomId) -> bool {
        self.member.get(geom.0).copied().unwrap_or(false)
    }

    /// The geoms in this set and not in `other`.
    pub fn difference(&self, other: &Self) -> Self {
        Self {
            member: self
                .member
                .iter()
                .zip(&other.member)
                .map(|(a, b)| *a && !*b)
                .collect(),
        }
    }

    /// The geoms in this set or in `other`.
    pub fn union(&self, other: &Self) -> Self {
        Self {
            member: self
                .member
                .iter()
                .zip(&other.member)
                .map(|(a, b)| *a || *b)
                .collect(),
        }
    }

    /// The world height \[m\] of the set's lowest point in `data` (as of its last
    /// `mj_forward` or `mj_step`), bounded by each geom's box `geom_aabb` (centre
    /// c and half-sizes h in the geom's frame): for a geom at x with orientation
    /// R, its lowest z is (x + R c)_z − Σⱼ |R_zj| hⱼ. Exact for boxes, and never
    /// above the true lowest point for any shape. `None` for an empty set.
    pub fn lowest_z(&self, model: &MjModel, data: &Data) -> Option<f64> {
        let (aabb, xpos, xmat) = (model.geom_aabb(), data.geom_xpos(), data.geom_xmat());
        (0..self.member.len())
            .filter(|&g| self.member[g])
            .map(|g| {
                let [cx, cy, cz, hx, hy, hz] = aabb[g];
                let rz = [xmat[g][6], xmat[g][7], xmat[g][8]];
                let centre = xpos[g][2] + rz[0] * cx + rz[1] * cy + rz[2] * cz;
                centre - (rz[0].abs() * hx + rz[1].abs() * hy + rz[2].abs() * hz)
            })
            .reduce(f64::min)
    }
}

/// A geom's name in `model`, or `geom {id}` when it has none.
pub fn geom_name(model: &MjModel, geom: GeomId) -> String {
    model
        .id_to_name(MjtObjBase::mjOBJ_GEOM, geom.0)
        .map_or_else(|| format!("geom {}", geom.0), str::to_string)
}

/// The contacts between two geom sets in the current state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDepth {
    /// Number of contacts with one geom in each set.
    pub contacts: usize,
    /// Deepest penetration max(0, −dist) over those contacts \[m\], where `dist` is
    /// MuJoCo's signed contact distance (negative when the geoms overlap); 0
    /// without contacts.
    pub penetration: f64,
    /// The two geoms of the deepest of those contacts, `a`'s first.
    pub deepest: Option<[GeomId; 2]>,
}

/// Deepest overlap of the robot with the world \[m\] that a start may have: the
/// robot at the pre-grasp (arm placed, hand open) overlapping anything else
/// by more fails in synthesis and in validation.
pub const ROBOT_OVERLAP_TOLERANCE: f64 = 1e-4;

/// The contacts in `data` (as of its last `mj_forward` or `mj_step`) with one
/// geom in `a` and the other in `b`.
pub fn contact_depth(data: &Data, a: &GeomSet, b: &GeomSet) -> ContactDepth {
    let across = |g1: GeomId, g2: GeomId| {
        (a.contains(g1) && b.contains(g2)) || (a.contains(g2) && b.contains(g1))
    };
    data.contact()
        .iter()
        .filter(|c| c.geom1 >= 0 && c.geom2 >= 0)
        .map(|c| (GeomId(c.geom1 as usize), GeomId(c.geom2 as usize), -c.dist))
        .filter(|&(g1, g2, _)| across(g1, g2))
        .fold(
            ContactDepth {
                contacts: 0,
                penetration: 0.0,
                deepest: None,
            },
            |acc, (g1, g2, depth)| {
                let pair = if a.contains(g1) { [g1, g2] } else { [g2, g1] };
                let deeper = acc.deepest.is_none() || depth > acc.penetration;
                ContactDepth {
                    contacts: acc.contacts + 1,
                    penetration: acc.penetration.max(depth),
                    deepest: if deeper { Some(pair) } else { acc.deepest },
                }
            },
        )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectSpec, Scene};

    #[test]
    fn hand_is_inside_the_robot_and_excludes_the_object() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let (model, h) = (scene.model(), scene.handles());
        let hand = GeomSet::hand(model, h);
        let robot = GeomSet::robot(model, h);
        assert!(
            h.digits
                .iter()
                .flat_map(|d| &d.geoms)
                .all(|&g| hand.contains(g))
        );
        let all: Vec<GeomId> = (0..model.ffi().ngeom as usize).map(GeomId).collect();
        let count = |set: &GeomSet| all.iter().filter(|&&g| set.contains(g)).count();
        assert!(all.iter().all(|&g| !hand.contains(g) || robot.contains(g)));
        assert!(count(&robot) > count(&hand) && count(&hand) > 20);
        let object = h.object.as_ref().unwrap().geoms[0];
        assert!(!robot.contains(object));
        assert!(robot.complement().contains(object));
        let single = GeomSet::single(model, object);
        assert_eq!(count(&single), 1);
        assert!(single.contains(object));
    }

    #[test]
    fn overlap_is_measured_from_the_contact_distance() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let (model, h) = (scene.model(), scene.handles());
        let o = h.object.as_ref().unwrap();
        let object = GeomSet::object(model, o);
        let rest = object.complement();
        let mut data = scene.start_data();
        // Resting on the table: touching, no overlap to speak of.
        let resting = contact_depth(&data, &object, &rest);
        assert!(resting.penetration < 1e-6, "{resting:?}");
        // Sunk 3 mm into the table top.
        let mut qpos = scene.start().qpos.clone();
        qpos[o.qpos_adr + 2] -= 0.003;
        scene.reset(&mut data, &qpos);
        let sunk = contact_depth(&data, &object, &rest);
        assert!(sunk.contacts >= 1);
        assert!((sunk.penetration - 0.003).abs() < 1e-6, "{sunk:?}");
        // Nothing between the hand and the ball at the start.
        let hand = GeomSet::hand(model, h);
        assert_eq!(contact_depth(&data, &hand, &object).contacts, 0);
    }

    #[test]
    fn the_lowest_point_is_the_bottom_of_the_resting_object() {
        let scene = Scene::build(&ObjectSpec::builtin("cube").unwrap()).unwrap();
        let (model, h) = (scene.model(), scene.handles());
        let mut data = scene.start_data();
        let object = GeomSet::object(model, h.object.as_ref().unwrap());
        let bottom = object.lowest_z(model, &data).unwrap();
        assert!(
            (bottom - crate::scene::TABLE_TOP_Z).abs() < 1e-9,
            "{bottom}"
        );
        // Turned 45° about x, the cube's half-width 0.04 m reaches 0.04·√2 down.
        let o = h.object.as_ref().unwrap();
        let mut qpos = scene.start().qpos.clone();
        let half = std::f64::consts::FRAC_PI_8;
        qpos[o.qpos_adr + 3..o.qpos_adr + 7].copy_from_slice(&[half.cos(), half.sin(), 0.0, 0.0]);
        scene.reset(&mut data, &qpos);
        let turned = object.lowest_z(model, &data).unwrap();
        let centre = data.xpos()[o.body.0][2];
        assert!(
            (centre - turned - 0.04 * 2f64.sqrt()).abs() < 1e-9,
            "{turned}"
        );
        let hand = GeomSet::hand(model, h);
        let both = hand.union(&object).lowest_z(model, &data).unwrap();
        assert!((both - turned.min(hand.lowest_z(model, &data).unwrap())).abs() < 1e-12);
    }
}
