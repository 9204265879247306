//! A hand on its own, as a floating hand: its model compiled without the arm,
//! for tools that place a hand by its root pose and fill in its joints (the
//! DexGraspBench export).
//!
//! The model's world holds one body, the hand's root body of
//! [`Handles::hand_root`] (the nearest common ancestor of the palm site and the
//! digits' sites), at the origin with the identity orientation (our models are
//! written so; a model file's root has its own pose dropped, as when it is
//! mounted). A free joint added above it (as DexGraspBench adds one to the
//! attached world body) therefore places the root body exactly at the free
//! joint's pose, which is what
//! [`GraspRecord::hand_root_pose`](crate::record::GraspRecord::hand_root_pose) records.

use mujoco_rs::prelude::MjtObjBase;

use super::compose::{compile, hand_spec, our_hand_model, save_mjcf};
use super::{Hand, Handles, SceneError};

/// The hand model's facts a floating-hand tool needs.
#[derive(Debug, Clone, PartialEq)]
pub struct FloatingHand {
    /// The model's name: our model's (`allegro_right`, …) or the model file's stem.
    pub model: String,
    /// The MJCF text: our model as embedded in the binary, or a model file as
    /// MuJoCo saves it (asset paths absolute).
    pub mjcf: String,
    /// The root body's name (`palm`).
    pub root_body: String,
    /// The hand's joints, in the model's order: the order of its `qpos` after a
    /// free joint at the root, and of the records' `joints.hand`.
    pub joints: Vec<String>,
    /// The palm site's name.
    pub palm_site: String,
    /// The digits' contact sites, in the description's order.
    pub fingertip_sites: Vec<String>,
    /// The bodies that carry the digits' contact sites, in the order of the sites.
    pub fingertip_bodies: Vec<String>,
    /// Every body of the hand with a collision geom, in model order.
    pub collision_bodies: Vec<String>,
}

impl FloatingHand {
    /// Our right Allegro hand ([`FloatingHand::of`]).
    pub fn allegro() -> Result<Self, SceneError> {
        Self::of(&Hand::allegro()?)
    }

    /// The hand that `hand` describes, its model compiled alone, its
    /// root body checked to hang on the world at the origin with the identity
    /// orientation.
    pub fn of(hand: &Hand) -> Result<Self, SceneError> {
        let (mut spec, root_name, _) = hand_spec(hand)?;
        let model = compile(&mut spec)?;
        let (name, mjcf) = match hand.model_file() {
            Some(file) => (
                file.file_stem()
                    .map_or("hand".into(), |s| s.to_string_lossy().to_string()),
                save_mjcf(&spec)?,
            ),
            None => {
                let (name, text) = our_hand_model(hand)?;
                (name.to_string(), text.to_string())
            }
        };
        let handles = Handles::resolve_rooted(&model, hand, Some(&root_name))?;
        let root = handles.hand_root.0;
        let body_name = |b: usize| {
            model
                .id_to_name(MjtObjBase::mjOBJ_BODY, b)
                .unwrap_or_default()
                .to_string()
        };
        let (pos, quat) = (model.body_pos()[root], model.body_quat()[root]);
        if model.body_parentid()[root] != 0 || pos != [0.0; 3] || quat != [1.0, 0.0, 0.0, 0.0] {
            return Err(SceneError::Model(format!(
                "{name}: the root body `{}` must be a child of the world at the origin, identity orientation (is at {pos:?}, {quat:?})",
                body_name(root)
            )));
        }
        let mut collision_bodies: Vec<String> = Vec::new();
        for g in &handles.hand_geoms {
            let name = body_name(model.geom_bodyid()[g.0] as usize);
            if !collision_bodies.contains(&name) {
                collision_bodies.push(name);
            }
        }
        Ok(Self {
            model: name,
            mjcf,
            root_body: body_name(root),
            joints: handles.hand_joints.iter().map(|j| j.name.clone()).collect(),
            palm_site: hand.palm_site().to_string(),
            fingertip_sites: hand
                .description()
                .digits
                .iter()
                .map(|d| d.site.clone())
                .collect(),
            fingertip_bodies: handles
                .digits
                .iter()
                .map(|d| body_name(model.site_bodyid()[d.site.0] as usize))
                .collect(),
            collision_bodies,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectSpec, Scene};

    #[test]
    fn the_floating_allegro_is_rooted_at_the_palm_with_the_composed_joint_order() {
        let hand = FloatingHand::allegro().unwrap();
        assert_eq!(hand.root_body, "palm");
        assert_eq!(hand.joints.len(), 16);
        assert_eq!(hand.joints[0], "ff_j0");
        assert_eq!(hand.joints[15], "th_j3");
        assert_eq!(
            hand.fingertip_bodies,
            ["ff_distal", "mf_distal", "rf_distal", "th_distal"]
        );
        assert_eq!(hand.collision_bodies[0], "palm");
        // The composed scene's hand: the same root body and joints, in the same order.
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let h = scene.handles();
        let names: Vec<String> = h.hand_joints.iter().map(|j| j.name.clone()).collect();
        assert_eq!(names, hand.joints);
        let root = scene
            .model()
            .id_to_name(MjtObjBase::mjOBJ_BODY, h.hand_root.0)
            .unwrap();
        assert_eq!(root, "palm");
    }
}
