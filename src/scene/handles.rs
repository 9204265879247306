//! Typed handles: MuJoCo ids resolved once, by name, when a scene is built.
//!
//! The rest of the library refers to sites, joints, bodies, geoms and actuators
//! through these newtypes, never through raw indices or strings.

mod coupling;

use mujoco_rs::prelude::{MjModel, MjtBias, MjtGain, MjtJoint, MjtObjBase, MjtTrn};

pub use coupling::Coupling;

use super::SceneError;
use super::hand::{Digit, Drive, Hand, find, resolve_parts};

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
    /// How validation drives the hand (the description's `close.drive`).
    pub drive: Drive,
    /// With [`Drive::Torque`]: (index in `hand_joints`, command while closed)
    /// for each motor of the description's `close.effort`; empty otherwise.
    pub close_effort: Vec<(usize, f64)>,
    /// The hand bodies that may touch the object; `None`: every one.
    pub touch: Option<Vec<BodyId>>,
    /// The hand's root body: an attached hand model's root, else the nearest
    /// common ancestor of the palm's and the digit sites' bodies (where a
    /// floating hand's free joint would sit).
    pub hand_root: BodyId,
    /// Arm joints: the 1-dof joints on the kinematic chain from the world to the palm's body.
    pub arm_joints: Vec<RobotJoint>,
    /// Hand joints: the 1-dof joints in the subtree of the hand's root body.
    pub hand_joints: Vec<RobotJoint>,
    /// The hand joints that follow another through the model's joint
    /// equalities or narrow fixed tendons ([`Coupling`]); empty for a hand without.
    pub couplings: Vec<Coupling>,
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
    /// squeeze's actuators and the touch links; the couplings the model's
    /// joint equalities and narrow fixed tendons hold ([`Coupling`]); and that
    /// the actuators can close the hand (the drive's actuator on every hand
    /// joint that follows none,
    /// `check_close`), unless the hand has no actuator at all: a kinematic
    /// model (for `ik`, `quality`, synthesis), which validation refuses
    /// later. Each error is one line naming what is missing and the valid
    /// names.
    pub fn resolve(model: &MjModel, hand: &Hand) -> Result<Self, SceneError> {
        Self::resolve_rooted(model, hand, None)
    }

    /// [`Handles::resolve`] with the hand's root body named: the root of a hand
    /// model we attached (its file's only body), so that joints between it and
    /// the palm (a wrist) are hand joints; `None`: the nearest common ancestor
    /// of the palm's and the digit sites' bodies.
    pub fn resolve_rooted(
        model: &MjModel,
        hand: &Hand,
        root: Option<&str>,
    ) -> Result<Self, SceneError> {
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
        let hand_root = match root.and_then(|r| model.name_to_id(MjtObjBase::mjOBJ_BODY, r)) {
            Some(body) => body,
            None => hand_root(model, palm_body, &tips),
        };
        let (arm_joints, hand_joints) = split_joints(model, hand_root);
        let couplings = coupling::couplings(model, &hand_joints).map_err(err)?;
        let drive = hand.description().close.drive;
        if hand_joints.iter().any(|j| j.actuator.is_some()) {
            check_close(model, &hand_joints, &couplings, drive).map_err(err)?;
        }
        let parts = resolve_parts(model, hand, &hand_joints, &couplings, |b| {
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
            drive,
            close_effort: parts.effort,
            touch: parts.touch,
            arm_joints,
            hand_joints,
            couplings,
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

    /// The coupling that hand joint `k` (index in `hand_joints`) follows, if any.
    pub fn coupling_of(&self, k: usize) -> Option<&Coupling> {
        self.couplings.iter().find(|c| c.joint == k)
    }

    /// The hand joints that follow no other (indices in `hand_joints`, in
    /// order): the hand's free variables, which determine the others.
    pub fn independent_joints(&self) -> Vec<usize> {
        (0..self.hand_joints.len())
            .filter(|&k| self.coupling_of(k).is_none())
            .collect()
    }

    /// Hand joint `k`'s range narrowed so that the joints following it stay
    /// within theirs (its own range when none follows it).
    pub fn free_range(&self, k: usize) -> (f64, f64) {
        coupling::free_range(&self.couplings, &self.hand_joints, k)
    }

    /// Sets every following joint of `hand` (values in `hand_joints` order)
    /// from its leader: q = offset + ratio · q_leader.
    pub fn couple(&self, hand: &mut [f64]) {
        for c in &self.couplings {
            hand[c.joint] = c.follow(hand[c.leader]);
        }
    }
}

/// Largest |kp + biasprm₁| of a position servo \[N·m/rad\]: its bias is −kp·q.
const SERVO_BIAS_TOLERANCE: f64 = 1e-9;

/// Why `actuator` cannot drive its joint as `drive` needs: for
/// [`Drive::Position`] a position servo that validation commands to the
/// grasp's joint values (a fixed gain kp > 0 with the affine bias −kp·q
/// (+ damping), gear 1); for [`Drive::Torque`] a motor (a fixed gain > 0,
/// no bias); for both a force range that pushes both ways when the force is
/// limited. `None` when it can.
pub(crate) fn cannot_drive(model: &MjModel, a: usize, drive: Drive) -> Option<String> {
    let (gain, bias) = (model.actuator_gainprm()[a], model.actuator_biasprm()[a]);
    let kp = gain[0];
    let fixed = model.actuator_gaintype()[a] == MjtGain::mjGAIN_FIXED && kp > 0.0;
    let biastype = model.actuator_biastype()[a];
    match drive {
        Drive::Position
            if !fixed
                || biastype != MjtBias::mjBIAS_AFFINE
                || (bias[1] + kp).abs() > SERVO_BIAS_TOLERANCE =>
        {
            return Some(format!(
                "is not a position servo (gain kp > 0 fixed, bias affine −kp·q; it has kp = {kp}, bias {}, {})",
                bias[0], bias[1]
            ));
        }
        Drive::Torque if !fixed || biastype != MjtBias::mjBIAS_NONE => {
            return Some(format!(
                "is not a motor (a fixed gain > 0, no bias; it has gain {kp}, bias {}, {})",
                bias[0], bias[1]
            ));
        }
        _ => {}
    }
    if drive == Drive::Position && model.actuator_gear()[a][0] != 1.0 {
        return Some(format!(
            "has gear {} (a servo needs 1)",
            model.actuator_gear()[a][0]
        ));
    }
    let [lo, hi] = model.actuator_forcerange()[a];
    (model.actuator_forcelimited()[a] && !(lo < 0.0 && hi > 0.0))
        .then(|| format!("cannot push both ways (forcerange {lo} {hi})"))
}

/// The hand's actuators can close it as the description's `close.drive`
/// says: every hand joint that follows no other joint ([`Coupling`]) has a
/// position servo (`position`) or a motor (`torque`) ([`cannot_drive`]). The
/// error names the first joint without one and the joints that have an
/// actuator.
pub(crate) fn check_close(
    model: &MjModel,
    hand_joints: &[RobotJoint],
    couplings: &[Coupling],
    drive: Drive,
) -> Result<(), String> {
    let driven: Vec<&str> = hand_joints
        .iter()
        .filter(|j| j.actuator.is_some())
        .map(|j| j.name.as_str())
        .collect();
    for (k, j) in hand_joints.iter().enumerate() {
        if couplings.iter().any(|c| c.joint == k) {
            continue;
        }
        let why = match j.actuator {
            None => "has no actuator".to_string(),
            Some(a) => match cannot_drive(model, a.0, drive) {
                Some(why) => format!("has actuator `{}`, which {why}", actuator_name(model, a.0)),
                None => continue,
            },
        };
        return Err(format!(
            "the actuators cannot close the hand: joint `{}` {why}; close.drive = \"{}\" needs {} on every hand joint that follows no other through an <equality><joint> (joints with an actuator: {})",
            j.name,
            match drive {
                Drive::Position => "position",
                Drive::Torque => "torque",
            },
            match drive {
                Drive::Position => "a position servo",
                Drive::Torque => "a motor",
            },
            if driven.is_empty() {
                "none".to_string()
            } else {
                driven.join(", ")
            }
        ));
    }
    Ok(())
}

fn actuator_name(model: &MjModel, a: usize) -> &str {
    model
        .id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a)
        .unwrap_or("?")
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

/// The couplings among all of `model`'s joints, by the rules hand joints are
/// read with (joint equalities, narrow fixed tendons; see [`Coupling`]): each
/// as (follower, leader) joint ids. For drafting a description, before the
/// hand's joints are known.
pub(crate) fn model_couplings(model: &MjModel) -> Result<Vec<(usize, usize)>, String> {
    let joints: Vec<RobotJoint> = (0..model.ffi().njnt as usize)
        .map(|j| robot_joint(model, j))
        .collect();
    Ok(coupling::couplings(model, &joints)?
        .iter()
        .map(|c| (c.joint, c.leader))
        .collect())
}

/// Joint `j`'s actuator with a joint transmission, if any.
pub(crate) fn joint_actuator(model: &MjModel, j: usize) -> Option<usize> {
    (0..model.ffi().nu as usize).find(|&a| {
        model.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT
            && model.actuator_trnid()[a][0] as usize == j
    })
}

fn robot_joint(model: &MjModel, j: usize) -> RobotJoint {
    let limited = model.jnt_limited()[j];
    let r = model.jnt_range()[j];
    let actuator = joint_actuator(model, j).map(ActuatorId);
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
