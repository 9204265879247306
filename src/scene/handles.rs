//! Typed handles: MuJoCo ids resolved once, by name, when a scene is built.
//!
//! The rest of the library refers to sites, joints, bodies, geoms and actuators
//! through these newtypes, never through raw indices or strings.

use mujoco_rs::prelude::{MjModel, MjtJoint, MjtObjBase};

use super::SceneError;
use super::hand::{Digit, Hand, find, resolve_parts};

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
    /// The hand's digits, in the description's order.
    pub digits: Vec<Digit>,
    /// The open pre-shape \[rad or m\], in `hand_joints` order.
    pub open: Vec<f64>,
    /// The squeeze: (index in `hand_joints`, target past the grasp) for each
    /// squeezed joint's servo, in the servo's units.
    pub squeeze: Vec<(usize, f64)>,
    /// The hand bodies that may touch the object; `None`: every one.
    pub touch: Option<Vec<BodyId>>,
    /// The hand's root body: the nearest common ancestor of the palm's and the
    /// digit sites' bodies (where a floating hand's free joint would sit).
    pub hand_root: BodyId,
    /// Arm joints: the 1-dof joints on the kinematic chain from the world to the palm's body.
    pub arm_joints: Vec<RobotJoint>,
    /// Hand joints: the 1-dof joints in the subtree of the hand's root body.
    pub hand_joints: Vec<RobotJoint>,
    /// The object, when the model has a body named `object` with a free joint.
    pub object: Option<ObjectHandles>,
    /// The container body, when present.
    pub container: Option<BodyId>,
    /// Collidable geoms of the hand (its subtree), digit geoms included.
    pub hand_geoms: Vec<GeomId>,
    /// The table's geom (named `table`), when present.
    pub table: Option<GeomId>,
    /// The pairs of a hand geom with another hand geom, the object or the
    /// table that MuJoCo's collision tests ([`super::hand_pairs`]).
    pub hand_pairs: Vec<super::GeomPair>,
}

impl Handles {
    /// Resolves all handles, the `hand`'s names checked against the model:
    /// its palm site, each digit's site, geoms and joints (hand joints: hinges
    /// and slides below the hand's root), the open pre-shape's joints, the
    /// squeeze's actuators and the touch links. Each error is one line naming
    /// what is missing and the valid names.
    pub fn resolve(model: &MjModel, hand: &Hand) -> Result<Self, SceneError> {
        let err = |reason: String| SceneError::Hand {
            hand: hand.name().to_string(),
            reason,
        };
        let site =
            |name: &str, what: &str| find(model, MjtObjBase::mjOBJ_SITE, name, what).map_err(err);
        let palm = SiteId(site(hand.palm_site(), "palm")?);
        let tips = hand
            .description()
            .digits
            .iter()
            .map(|d| site(&d.site, &format!("digit `{}`", d.name)))
            .collect::<Result<Vec<_>, _>>()?;
        let palm_body = model.site_bodyid()[palm.0] as usize;
        let hand_root = hand_root(model, palm_body, &tips);
        let (arm_joints, hand_joints) = split_joints(model, hand_root);
        let parts = resolve_parts(model, hand, &hand_joints, |b| {
            is_in_subtree(model, b, hand_root)
        })?;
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
            digits: parts.digits,
            open: parts.open,
            squeeze: parts.squeeze,
            touch: parts.touch,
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
/// the digit sites' bodies (the palm body itself for an Allegro hand).
fn hand_root(model: &MjModel, palm_body: usize, tips: &[usize]) -> usize {
    let palm_chain = ancestors(model, palm_body);
    let tip_chains: Vec<Vec<usize>> = tips
        .iter()
        .map(|&t| ancestors(model, model.site_bodyid()[t] as usize))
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
