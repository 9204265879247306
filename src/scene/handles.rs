//! Typed handles: MuJoCo ids resolved once, by name, when a scene is built.
//!
//! The rest of the library refers to sites, joints, bodies, geoms and actuators
//! through these newtypes, never through raw indices or strings.

use mujoco_rs::prelude::{MjModel, MjtJoint, MjtObjBase};

use super::SceneError;

/// Name of the palm site (centre of the palm's inner face).
pub const PALM_SITE: &str = "palm";
/// Names of the fingertip sites: index (ff), middle (mf), ring (rf), thumb (th).
pub const FINGERTIP_SITES: [&str; 4] = ["ff_tip", "mf_tip", "rf_tip", "th_tip"];
/// Names of the fingertip collision geoms, in the order of [`FINGERTIP_SITES`].
pub const FINGERTIP_GEOMS: [&str; 4] = ["ff_tip_geom", "mf_tip_geom", "rf_tip_geom", "th_tip_geom"];
/// Name of the object's body, free joint and geom.
pub const OBJECT: &str = "object";
/// Name of the table's geom.
pub const TABLE: &str = "table";
/// Name of the container body.
pub const CONTAINER: &str = "container";

macro_rules! handle {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub usize);
    };
}

handle!(
    /// A site id (`mjOBJ_SITE`).
    SiteId
);
handle!(
    /// A joint id (`mjOBJ_JOINT`).
    JointId
);
handle!(
    /// A body id (`mjOBJ_BODY`).
    BodyId
);
handle!(
    /// A geom id (`mjOBJ_GEOM`).
    GeomId
);
handle!(
    /// An actuator id (`mjOBJ_ACTUATOR`).
    ActuatorId
);

/// A joint the robot can move: its id, name, qpos/dof addresses, limits and the
/// position servo that drives it (if any).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotJoint {
    /// The joint.
    pub id: JointId,
    /// Its name in the model.
    pub name: String,
    /// Address in `qpos`.
    pub qpos_adr: usize,
    /// Address in `qvel` (and in Jacobian columns).
    pub dof_adr: usize,
    /// Lower and upper limit \[rad\]; `(-∞, ∞)` when the joint is unlimited.
    pub range: (f64, f64),
    /// A hinge (an angle \[rad\], the same every 2π) rather than a slide \[m\].
    pub hinge: bool,
    /// The actuator whose transmission is this joint.
    pub actuator: Option<ActuatorId>,
}

/// The object's handles.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectHandles {
    /// The object's body.
    pub body: BodyId,
    /// Its collision geoms, one per convex part (`object`, `object_1`, …).
    pub geoms: Vec<GeomId>,
    /// Address of its free joint's 7 coordinates in `qpos`.
    pub qpos_adr: usize,
    /// Address of its free joint's 6 velocities in `qvel`.
    pub dof_adr: usize,
}

/// Every handle the library needs, resolved from a compiled model.
#[derive(Debug, Clone, PartialEq)]
pub struct Handles {
    /// The palm site.
    pub palm: SiteId,
    /// Fingertip sites, in the order of [`FINGERTIP_SITES`].
    pub fingertips: [SiteId; 4],
    /// Fingertip collision geoms, when the model names them.
    pub fingertip_geoms: Option<[GeomId; 4]>,
    /// The hand's root body: the nearest common ancestor of the palm's and the
    /// fingertips' bodies (where a floating hand's free joint would sit).
    pub hand_root: BodyId,
    /// Arm joints: the 1-dof joints on the kinematic chain from the world to the palm's body.
    pub arm_joints: Vec<RobotJoint>,
    /// Hand joints: the 1-dof joints in the subtree of the hand's root body.
    pub hand_joints: Vec<RobotJoint>,
    /// The object, when the model has a body named `object` with a free joint.
    pub object: Option<ObjectHandles>,
    /// The container body, when present.
    pub container: Option<BodyId>,
    /// Collidable geoms of the hand (its subtree), fingertips included.
    pub hand_geoms: Vec<GeomId>,
    /// The table's geom (named `table`), when present.
    pub table: Option<GeomId>,
    /// The pairs of a hand geom with another hand geom, the object or the
    /// table that MuJoCo's collision tests ([`super::hand_pairs`]).
    pub hand_pairs: Vec<super::GeomPair>,
}

impl Handles {
    /// Resolves all handles. The palm and fingertip sites are required; the
    /// error names every missing one.
    pub fn resolve(model: &MjModel) -> Result<Self, SceneError> {
        let site = |name: &str| model.name_to_id(MjtObjBase::mjOBJ_SITE, name).map(SiteId);
        let missing: Vec<&str> = std::iter::once(PALM_SITE)
            .chain(FINGERTIP_SITES)
            .filter(|n| site(n).is_none())
            .collect();
        if !missing.is_empty() {
            return Err(SceneError::MissingSites {
                missing: missing.join(", "),
            });
        }
        let palm = site(PALM_SITE).ok_or(SceneError::Internal("palm site"))?;
        let mut fingertips = [SiteId(0); 4];
        for (slot, name) in fingertips.iter_mut().zip(FINGERTIP_SITES) {
            *slot = site(name).ok_or(SceneError::Internal("fingertip site"))?;
        }
        let fingertip_geoms =
            resolve_all(model, MjtObjBase::mjOBJ_GEOM, &FINGERTIP_GEOMS).map(|ids| ids.map(GeomId));
        let palm_body = model.site_bodyid()[palm.0] as usize;
        let hand_root = hand_root(model, palm_body, &fingertips);
        let (arm_joints, hand_joints) = split_joints(model, hand_root);
        let hand_geoms = (0..model.ffi().ngeom as usize)
            .filter(|&g| {
                let collides = model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0;
                collides && is_in_subtree(model, model.geom_bodyid()[g] as usize, hand_root)
            })
            .map(GeomId)
            .collect();
        let mut handles = Self {
            hand_geoms,
            table: model.name_to_id(MjtObjBase::mjOBJ_GEOM, TABLE).map(GeomId),
            palm,
            hand_root: BodyId(hand_root),
            fingertips,
            fingertip_geoms,
            arm_joints,
            hand_joints,
            object: resolve_object(model),
            container: model
                .name_to_id(MjtObjBase::mjOBJ_BODY, CONTAINER)
                .map(BodyId),
            hand_pairs: Vec::new(),
        };
        handles.hand_pairs = super::hand_pairs(model, &handles);
        Ok(handles)
    }

    /// All robot joints: arm first, then hand.
    pub fn robot_joints(&self) -> impl Iterator<Item = &RobotJoint> {
        self.arm_joints.iter().chain(&self.hand_joints)
    }

    /// The robot joint with this name.
    pub fn joint_by_name(&self, name: &str) -> Option<&RobotJoint> {
        self.robot_joints().find(|j| j.name == name)
    }
}

fn resolve_all<const N: usize>(
    model: &MjModel,
    kind: MjtObjBase,
    names: &[&str; N],
) -> Option<[usize; N]> {
    let mut ids = [0; N];
    for (slot, name) in ids.iter_mut().zip(names) {
        *slot = model.name_to_id(kind, name)?;
    }
    Some(ids)
}

/// Ancestors of `body`, from `body` itself up to (excluding) the world.
fn ancestors(model: &MjModel, body: usize) -> Vec<usize> {
    let parent = model.body_parentid();
    let mut chain = Vec::new();
    let mut b = body;
    while b != 0 {
        chain.push(b);
        b = parent[b] as usize;
    }
    chain
}

/// The hand's root body: the deepest common ancestor of the palm site's body and
/// the fingertip sites' bodies (the palm body itself for an Allegro hand).
fn hand_root(model: &MjModel, palm_body: usize, tips: &[SiteId; 4]) -> usize {
    let palm_chain = ancestors(model, palm_body);
    let tip_chains: Vec<Vec<usize>> = tips
        .iter()
        .map(|t| ancestors(model, model.site_bodyid()[t.0] as usize))
        .collect();
    palm_chain
        .iter()
        .copied()
        .find(|b| tip_chains.iter().all(|c| c.contains(b)))
        .unwrap_or(palm_body)
}

fn is_in_subtree(model: &MjModel, body: usize, root: usize) -> bool {
    ancestors(model, body).contains(&root)
}

/// Splits the model's 1-dof joints into the arm (ancestors of the hand root) and
/// the hand (its subtree), each in model order.
fn split_joints(model: &MjModel, hand_root: usize) -> (Vec<RobotJoint>, Vec<RobotJoint>) {
    let arm_bodies = ancestors(model, hand_root);
    let mut arm = Vec::new();
    let mut hand = Vec::new();
    for j in 0..model.ffi().njnt as usize {
        let kind = model.jnt_type()[j];
        if !matches!(kind, MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE) {
            continue;
        }
        let body = model.jnt_bodyid()[j] as usize;
        let joint = robot_joint(model, j);
        if is_in_subtree(model, body, hand_root) {
            hand.push(joint);
        } else if arm_bodies.contains(&body) {
            arm.push(joint);
        }
    }
    (arm, hand)
}

fn robot_joint(model: &MjModel, j: usize) -> RobotJoint {
    let limited = model.jnt_limited()[j];
    let r = model.jnt_range()[j];
    let actuator = (0..model.ffi().nu as usize)
        .find(|&a| {
            model.actuator_trntype()[a] == mujoco_rs::prelude::MjtTrn::mjTRN_JOINT
                && model.actuator_trnid()[a][0] as usize == j
        })
        .map(ActuatorId);
    RobotJoint {
        id: JointId(j),
        name: model
            .id_to_name(MjtObjBase::mjOBJ_JOINT, j)
            .unwrap_or_default()
            .to_string(),
        qpos_adr: model.jnt_qposadr()[j] as usize,
        dof_adr: model.jnt_dofadr()[j] as usize,
        range: if limited {
            (r[0], r[1])
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        },
        hinge: model.jnt_type()[j] == MjtJoint::mjJNT_HINGE,
        actuator,
    }
}

fn resolve_object(model: &MjModel) -> Option<ObjectHandles> {
    let body = model.name_to_id(MjtObjBase::mjOBJ_BODY, OBJECT)?;
    let jnt_adr = model.body_jntadr()[body];
    if jnt_adr < 0 || model.jnt_type()[jnt_adr as usize] != MjtJoint::mjJNT_FREE {
        return None;
    }
    let (adr, num) = (
        model.body_geomadr()[body].max(0) as usize,
        model.body_geomnum()[body] as usize,
    );
    let geoms: Vec<GeomId> = (adr..adr + num)
        .filter(|&g| model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0)
        .map(GeomId)
        .collect();
    (!geoms.is_empty()).then(|| ObjectHandles {
        body: BodyId(body),
        geoms,
        qpos_adr: model.jnt_qposadr()[jnt_adr as usize] as usize,
        dof_adr: model.jnt_dofadr()[jnt_adr as usize] as usize,
    })
}
