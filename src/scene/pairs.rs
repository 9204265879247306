//! The hand's collision pairs: the geom pairs with a hand geom that MuJoCo's
//! collision would test, each with its kind, resolved once per model.

use mujoco_rs::prelude::{MjModel, MjtDisableBit, MjtObjBase};
use serde::{Deserialize, Serialize};

use super::{BodyId, GeomId, Handles};

/// What a hand pair joins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PairKind {
    /// Two finger or thumb geoms (different bodies, neither the palm).
    FingerFinger,
    /// A finger or thumb geom and a geom of the hand's root body (the palm).
    FingerPalm,
    /// A hand geom (fingertips included) and the object's geom.
    LinkObject,
    /// A hand geom and the table's geom.
    HandTable,
    /// A hand geom and any other geom MuJoCo collides it with: the arm's
    /// links, the pedestal, the container, the floor.
    HandOther,
}

impl PairKind {
    /// Its name in JSON: `finger_finger`, `finger_palm`, `link_object`,
    /// `hand_table`, `hand_other`.
    pub fn label(self) -> &'static str {
        match self {
            Self::FingerFinger => "finger_finger",
            Self::FingerPalm => "finger_palm",
            Self::LinkObject => "link_object",
            Self::HandTable => "hand_table",
            Self::HandOther => "hand_other",
        }
    }
}

/// A geom pair with a hand geom: `hand` is always on the hand; `other` is a
/// second hand geom or any other geom of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GeomPair {
    /// The hand geom.
    pub hand: GeomId,
    /// The other geom.
    pub other: GeomId,
    /// What it joins.
    pub kind: PairKind,
}

/// Whether MuJoCo's collision tests geoms `a` and `b` (the filter of
/// `mj_collision`): on different weld bodies; not a weld body and its weld
/// parent unless filterparent is disabled or one is the world; their bodies'
/// pair not `<exclude>`d; and (contype_a & conaffinity_b) | (contype_b &
/// conaffinity_a) ≠ 0. Explicit `<pair>`s are not considered.
pub fn collides(model: &MjModel, a: GeomId, b: GeomId) -> bool {
    let (contype, conaffinity) = (model.geom_contype(), model.geom_conaffinity());
    if contype[a.0] & conaffinity[b.0] == 0 && contype[b.0] & conaffinity[a.0] == 0 {
        return false;
    }
    let body = |g: GeomId| model.geom_bodyid()[g.0] as usize;
    let weld = |b: usize| model.body_weldid()[b] as usize;
    let parent = |w: usize| weld(model.body_parentid()[w] as usize);
    let (b1, b2) = (body(a), body(b));
    let (w1, w2) = (weld(b1), weld(b2));
    if w1 == w2 {
        return false;
    }
    let filter_parent = model.opt().disableflags & MjtDisableBit::mjDSBL_FILTERPARENT as i32 == 0;
    if filter_parent && w1 != 0 && w2 != 0 && (w1 == parent(w2) || w2 == parent(w1)) {
        return false;
    }
    let signature = ((b1.min(b2) << 16) + b1.max(b2)) as i32;
    !model.exclude_signature().contains(&signature)
}

/// Every pair of a [`Handles::hand_geoms`] geom with another geom that
/// [`collides`] passes, each once: hand–hand pairs first (the lower geom id
/// first in each), then each hand geom with every other geom of the model in
/// geom order (the object's, the table's and the rest).
pub fn hand_pairs(model: &MjModel, handles: &Handles) -> Vec<GeomPair> {
    let hand = &handles.hand_geoms;
    let on_palm = |g: GeomId| BodyId(model.geom_bodyid()[g.0] as usize) == handles.hand_root;
    let mut pairs = Vec::new();
    for (i, &a) in hand.iter().enumerate() {
        for &b in &hand[i + 1..] {
            let kind = if on_palm(a) || on_palm(b) {
                PairKind::FingerPalm
            } else {
                PairKind::FingerFinger
            };
            pairs.push(GeomPair {
                hand: a,
                other: b,
                kind,
            });
        }
    }
    let object: &[GeomId] = handles.object.as_ref().map_or(&[], |o| &o.geoms);
    let others = (0..model.ffi().ngeom as usize)
        .map(GeomId)
        .filter(|g| !hand.contains(g));
    for other in others {
        let kind = if object.contains(&other) {
            PairKind::LinkObject
        } else if Some(other) == handles.table {
            PairKind::HandTable
        } else {
            PairKind::HandOther
        };
        pairs.extend(hand.iter().map(|&hand| GeomPair { hand, other, kind }));
    }
    pairs.retain(|p| collides(model, p.hand, p.other));
    pairs
}

impl GeomPair {
    /// The names of the two geoms and of their bodies, `[hand, other]` each
    /// (`geom {id}`, `body {id}` for unnamed ones).
    pub fn names(&self, model: &MjModel) -> ([String; 2], [String; 2]) {
        let name = |kind: MjtObjBase, id: usize, what: &str| {
            model
                .id_to_name(kind, id)
                .map_or_else(|| format!("{what} {id}"), str::to_string)
        };
        let geom = |g: GeomId| super::geom_name(model, g);
        let body = |g: GeomId| {
            name(
                MjtObjBase::mjOBJ_BODY,
                model.geom_bodyid()[g.0] as usize,
                "body",
            )
        };
        (
            [geom(self.hand), geom(self.other)],
            [body(self.hand), body(self.other)],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectSpec, Scene};

    fn geom(model: &MjModel, name: &str) -> GeomId {
        GeomId(model.name_to_id(MjtObjBase::mjOBJ_GEOM, name).unwrap())
    }

    #[test]
    fn pairs_follow_mujocos_filter() {
        let scene = Scene::build(&ObjectSpec::builtin("cube").unwrap()).unwrap();
        let (model, h) = (scene.model(), scene.handles());
        let pairs = hand_pairs(model, h);
        let has = |a: &str, b: &str| {
            let (a, b) = (geom(model, a), geom(model, b));
            pairs
                .iter()
                .find(|p| (p.hand, p.other) == (a, b) || (p.hand, p.other) == (b, a))
                .map(|p| p.kind)
        };
        // Neighbouring fingers collide; a body and its parent do not.
        assert_eq!(
            has("ff_tip_geom", "mf_tip_geom"),
            Some(PairKind::FingerFinger)
        );
        assert_eq!(
            has("ff_medial_geom", "mf_proximal_geom"),
            Some(PairKind::FingerFinger)
        );
        assert_eq!(has("ff_medial_geom", "ff_proximal_geom"), None);
        // The palm with the proximal links (grandchildren), not with the bases
        // (<exclude>d) nor the thumb's base and proximal link.
        assert_eq!(
            has("palm_geom", "ff_proximal_geom"),
            Some(PairKind::FingerPalm)
        );
        for excluded in ["ff_base_geom", "th_base_geom", "th_proximal_geom"] {
            assert_eq!(has("palm_geom", excluded), None, "{excluded}");
        }
        // The same finger's tip and distal link share a body.
        assert_eq!(has("ff_tip_geom", "ff_distal_geom"), None);
        // The thumb can reach the arm's last link; the floor is a plane.
        assert_eq!(
            has("th_proximal_geom", "right_l6_collision"),
            Some(PairKind::HandOther)
        );
        assert_eq!(has("ff_tip_geom", "floor"), Some(PairKind::HandOther));
        let object = h.object.as_ref().unwrap().geoms[0];
        let table = h.table.unwrap();
        for (other, kind) in [(object, PairKind::LinkObject), (table, PairKind::HandTable)] {
            let n = pairs.iter().filter(|p| p.other == other).count();
            assert_eq!(n, h.hand_geoms.len());
            assert!(
                pairs
                    .iter()
                    .filter(|p| p.other == other)
                    .all(|p| p.kind == kind)
            );
        }
        // Every listed pair is one MuJoCo collides, and none is listed twice.
        assert!(pairs.iter().all(|p| collides(model, p.hand, p.other)));
        let mut keys: Vec<_> = pairs.iter().map(|p| (p.hand, p.other)).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), pairs.len());
    }

    /// At many hand configurations, MuJoCo's own contacts with a hand geom
    /// (depth over 0.1 mm) are all between listed pairs, and every listed
    /// pair that `mj_geomDistance` finds overlapping has a contact.
    #[test]
    fn pairs_are_the_pairs_mujoco_collides() {
        let scene = Scene::build(&ObjectSpec::builtin("cube").unwrap()).unwrap();
        let (model, h) = (scene.model(), scene.handles());
        let pairs = hand_pairs(model, h);
        let listed = |a: usize, b: usize| {
            pairs
                .iter()
                .any(|p| (p.hand.0, p.other.0) == (a, b) || (p.hand.0, p.other.0) == (b, a))
        };
        let hand: Vec<usize> = h.hand_geoms.iter().map(|g| g.0).collect();
        let mut data = scene.start_data();
        let mut kin = crate::scene::Kinematics::new(&scene);
        let (mut seen, mut overlapping) = (0, 0);
        for k in 0..300 {
            let mut q = scene.start().qpos.clone();
            for (j, joint) in h.hand_joints.iter().enumerate() {
                let u = (0.618_034 * k as f64 + 0.377 * j as f64 + 0.1).fract();
                q[joint.qpos_adr] = joint.range.0 + u * (joint.range.1 - joint.range.0);
            }
            scene.reset(&mut data, &q);
            let mut contacts = Vec::new();
            for c in data.contact().iter().filter(|c| c.dist < -1e-4) {
                let (a, b) = (c.geom1 as usize, c.geom2 as usize);
                if hand.contains(&a) || hand.contains(&b) {
                    assert!(listed(a, b), "MuJoCo collides unlisted geoms {a}, {b}");
                    contacts.push((a.min(b), a.max(b)));
                    seen += 1;
                }
            }
            kin.set_qpos(&q);
            for p in &pairs {
                let d = kin.geom_distance(p.hand, p.other, 0.01).distance;
                if d < 0.01 {
                    assert!(
                        kin.bounding_gap(p.hand, p.other) <= d + 1e-12,
                        "broad phase"
                    );
                }
                if d < -1e-3 {
                    let key = (p.hand.0.min(p.other.0), p.hand.0.max(p.other.0));
                    assert!(
                        contacts.contains(&key),
                        "no contact for {:?}",
                        p.names(model)
                    );
                    overlapping += 1;
                }
            }
        }
        assert!(
            seen > 50 && overlapping > 50,
            "{seen} contacts, {overlapping} overlaps"
        );
    }
}
