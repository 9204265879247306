//! Arm descriptions: an arm other than our Sawyer, as data. A small TOML file
//! ([`ArmDescription`], documented in `docs/formats.md`, "Arm description")
//! names the arm's model (ours, [`ARM_MODELS`], or an MJCF file), its base
//! pose in the world, the site or body at its flange where the hand's root is
//! attached and the hand root's pose there, optionally its joints (checked
//! against the chain from the base to the mount) and its start posture (else
//! found by our IK: the palm 30 cm above the table's object spot, palm down).
//! Every arm joint needs a position servo of the model's own; the arm is
//! checked on its own model before it is composed ([`DescribedArm::chain`]).
//! Our `fr7` is [`FR7_ARM`].

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock, PoisonError};

use mujoco_rs::prelude::{MjModel, MjSpec, MjtJoint, MjtObjBase, SpecItem};
use serde::{Deserialize, Serialize};

use super::compose::{compile, parse, set_pose, user_model};
use super::hand::{Drive, find};
use super::handles::cannot_drive;
use super::{Arm, Hand, Scene, SceneError};
use crate::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use crate::math::{Vec3, unit_quaternion, wxyz};

/// Our fr7 arm's description (`assets/arms/fr7.toml`), embedded.
pub const FR7_ARM: &str = include_str!("../../assets/arms/fr7.toml");
/// Our described arms by name: `--arm NAME`.
pub const BUILTIN_ARMS: [(&str, &str); 1] = [("fr7", FR7_ARM)];
/// Our arm models by name, as an arm description's `model` names them.
pub const ARM_MODELS: [(&str, &str); 1] = [("fr7", include_str!("../../assets/models/fr7.xml"))];
/// Largest arm description file read \[bytes\].
pub const MAX_ARM_BYTES: u64 = 1 << 20;
/// Largest |coordinate| of the base position \[m\].
pub const MAX_BASE: f64 = 10.0;
/// Largest |coordinate| of the mount position \[m\].
pub const MAX_MOUNT: f64 = 1.0;
/// Name of the site added at the mount body when a description gives `mount.body`.
pub const MOUNT_BODY_SITE: &str = "dexgrasp_hand_mount";
/// Largest palm position error \[m\] of a start found by IK.
pub const START_POSITION_TOLERANCE: f64 = 1e-3;
/// Largest palm orientation error \[rad\] of a start found by IK.
pub const START_ORIENTATION_TOLERANCE: f64 = 1e-2;

fn identity() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

fn yes() -> bool {
    true
}

/// Where the arm's base stands in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// Position of the model's root body, world frame \[m\].
    pub pos: [f64; 3],
    /// Its orientation (w, x, y, z; normalised); default identity.
    #[serde(default = "identity")]
    pub quat: [f64; 4],
    /// Whether a pedestal (a column as our Sawyer's) stands under it; default true.
    #[serde(default = "yes")]
    pub pedestal: bool,
}

/// Where the hand's root is attached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountSpec {
    /// The arm's site at the flange (give this or `body`).
    pub site: Option<String>,
    /// The arm's body at the flange (give this or `site`).
    pub body: Option<String>,
    /// The hand root's position in that frame \[m\]; default 0.
    #[serde(default)]
    pub pos: [f64; 3],
    /// The hand root's orientation in that frame (w, x, y, z); default identity.
    #[serde(default = "identity")]
    pub quat: [f64; 4],
}

/// An arm description as the TOML file holds it; see the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmDescription {
    /// The arm's name.
    pub name: String,
    /// The arm model: one of ours ([`ARM_MODELS`]) or an MJCF file (`*.xml`,
    /// relative to the description's folder).
    pub model: String,
    /// The arm's joints, base to mount; default (and checked against) every
    /// hinge and slide on the chain from the base to the mount.
    #[serde(default)]
    pub joints: Option<Vec<String>>,
    /// The start posture \[rad or m\], in joint order; default found by IK.
    #[serde(default)]
    pub start: Option<Vec<f64>>,
    /// The base pose.
    pub base: BaseSpec,
    /// The mount.
    pub mount: MountSpec,
}

/// The arm's joints, base to mount, as its model alone has them.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// The arm's root body (its base), whose pose in its file the base's replaces.
    pub root: String,
    /// Their names.
    pub joints: Vec<String>,
    /// Their ranges (`(-∞, ∞)` when unlimited).
    pub ranges: Vec<(f64, f64)>,
}

/// A described arm, read once and kept for the program's life ([`Arm`] is
/// `Copy`: it refers to it): the description, its text, the model file it
/// names and what was found about it (its chain; the starts found by IK, one
/// per hand).
#[derive(Debug)]
pub struct DescribedArm {
    description: ArmDescription,
    text: String,
    model_file: Option<PathBuf>,
    chain: OnceLock<Chain>,
    starts: Mutex<Vec<(String, Vec<f64>)>>,
}

impl PartialEq for DescribedArm {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text && self.model_file == other.model_file
    }
}

impl Eq for DescribedArm {}

/// The arms read so far (see [`DescribedArm`]).
static READ: Mutex<Vec<&'static DescribedArm>> = Mutex::new(Vec::new());

fn arm_error(what: &str, reason: String) -> SceneError {
    SceneError::Arm {
        arm: what.to_string(),
        reason,
    }
}

impl DescribedArm {
    /// Parses and checks a description; `what` names it in errors.
    fn parse(text: &str, what: &str) -> Result<ArmDescription, SceneError> {
        let description: ArmDescription = toml::from_str(text).map_err(|e| {
            let line = super::toml_line(text, e.span());
            arm_error(
                what,
                format!("line {line}: {}", super::one_line(e.message())),
            )
        })?;
        description.check().map_err(|r| arm_error(what, r))?;
        Ok(description)
    }

    /// The arm of `description` (read from `text`, its model in `model_file`
    /// when it names one), or the same arm read before: arms are few, and
    /// each is kept once for the program's life.
    fn keep(description: ArmDescription, text: &str, model_file: Option<PathBuf>) -> Arm {
        let arm = Self {
            description,
            text: text.to_string(),
            model_file,
            chain: OnceLock::new(),
            starts: Mutex::new(Vec::new()),
        };
        let mut read = READ.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(known) = read.iter().find(|known| ***known == arm) {
            return Arm::Described(known);
        }
        let kept: &'static Self = Box::leak(Box::new(arm));
        read.push(kept);
        Arm::Described(kept)
    }

    /// One of our described arms by name ([`BUILTIN_ARMS`]), `None` if not one.
    pub(crate) fn builtin(name: &str) -> Option<Result<Arm, SceneError>> {
        let (_, text) = BUILTIN_ARMS.iter().find(|(n, _)| *n == name)?;
        Some(Self::parse(text, name).map(|d| Self::keep(d, text, None)))
    }

    /// Reads and checks a description file (at most [`MAX_ARM_BYTES`]); a
    /// `model` that names an MJCF file is taken from the file's folder and
    /// must exist.
    pub(crate) fn read(path: &Path) -> Result<Arm, SceneError> {
        let text = crate::files::read_text_capped(path, MAX_ARM_BYTES, "arm description")?;
        let what = path.display().to_string();
        let description = Self::parse(&text, &what)?;
        let model_file =
            super::model_file::beside(path, &description.model).map_err(|r| arm_error(&what, r))?;
        Ok(Self::keep(description, &text, model_file))
    }

    /// The description.
    pub fn description(&self) -> &ArmDescription {
        &self.description
    }

    /// The TOML text, as read.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The model file its `model` names (absolute); `None` for our models.
    pub fn model_file(&self) -> Option<&Path> {
        self.model_file.as_deref()
    }

    /// The arm's name.
    pub fn name(&self) -> &str {
        &self.description.name
    }

    fn error(&self, reason: String) -> SceneError {
        arm_error(self.name(), reason)
    }

    /// The arm's model, parsed (a file read as hand files are:
    /// [`user_model`]), its keyframes emptied (the composed scene has its
    /// own start).
    fn spec(&self) -> Result<MjSpec, SceneError> {
        let mut spec = match &self.model_file {
            Some(path) => user_model(path, "arm model")?,
            None => {
                let wanted = self.description.model.as_str();
                let (name, mjcf) = ARM_MODELS
                    .iter()
                    .find(|(n, _)| *n == wanted)
                    .ok_or_else(|| {
                        let valid: Vec<&str> = ARM_MODELS.iter().map(|(n, _)| *n).collect();
                        self.error(format!(
                            "`model = \"{wanted}\"` is not one of our arm models (valid: {}) nor an MJCF file (FILE.xml, relative to the description's folder)",
                            valid.join(", ")
                        ))
                    })?;
                parse(mjcf, name)?
            }
        };
        for key in spec.key_iter_mut() {
            key.set_qpos(&[]);
            key.set_ctrl(&[]);
        }
        Ok(spec)
    }

    /// The arm's joints from the base to the mount, found on its model
    /// compiled alone, which must hold the arm only (one root body, no world
    /// geoms); the mount's site or body must be there, the `joints` listed (if
    /// any) must be that chain, the `start` (if any) within its ranges, and
    /// every joint of it must have a position servo. Kept once found.
    pub fn chain(&self) -> Result<&Chain, SceneError> {
        if let Some(chain) = self.chain.get() {
            return Ok(chain);
        }
        let chain = self.find_chain()?;
        Ok(self.chain.get_or_init(|| chain))
    }

    fn find_chain(&self) -> Result<Chain, SceneError> {
        let model = compile(&mut self.spec()?)?;
        let roots = (1..model.ffi().nbody as usize)
            .filter(|&b| model.body_parentid()[b] == 0)
            .count();
        if roots != 1 || model.body_geomnum()[0] > 0 {
            return Err(self.error(format!(
                "its model's world holds more than the arm ({}): give a file whose world holds only the arm's base body",
                crate::scene::world_contents(&model)
            )));
        }
        let mount = self.mount_body(&model).map_err(|r| self.error(r))?;
        let joints = chain_joints(&model, mount).map_err(|r| self.error(r))?;
        let names: Vec<String> = joints.iter().map(|&j| joint_name(&model, j)).collect();
        self.check_listed(&model, &names)?;
        check_servos(&model, &joints).map_err(|r| self.error(r))?;
        let ranges = joints
            .iter()
            .map(|&j| match model.jnt_limited()[j] {
                true => (model.jnt_range()[j][0], model.jnt_range()[j][1]),
                false => (f64::NEG_INFINITY, f64::INFINITY),
            })
            .collect();
        let chain = Chain {
            root: model
                .id_to_name(MjtObjBase::mjOBJ_BODY, 1)
                .unwrap_or_default()
                .to_string(),
            joints: names,
            ranges,
        };
        self.check_start(&chain)?;
        Ok(chain)
    }

    /// The body the hand is mounted on: the mount site's, or the mount body.
    fn mount_body(&self, model: &MjModel) -> Result<usize, String> {
        let m = &self.description.mount;
        match (&m.site, &m.body) {
            (Some(site), _) => find(model, MjtObjBase::mjOBJ_SITE, site, "mount.site")
                .map(|s| model.site_bodyid()[s] as usize),
            (None, Some(body)) => find(model, MjtObjBase::mjOBJ_BODY, body, "mount.body"),
            (None, None) => Err("[mount] needs `site` or `body`".into()),
        }
    }

    /// The `joints` listed, if any, are the model's and are `chain`.
    fn check_listed(&self, model: &MjModel, chain: &[String]) -> Result<(), SceneError> {
        let Some(listed) = &self.description.joints else {
            return Ok(());
        };
        for name in listed {
            find(model, MjtObjBase::mjOBJ_JOINT, name, "joints").map_err(|r| self.error(r))?;
        }
        if listed != chain {
            return Err(self.error(format!(
                "`joints` must be every joint from the base to the mount, in order: {} (it lists {})",
                chain.join(", "),
                if listed.is_empty() { "none".to_string() } else { listed.join(", ") }
            )));
        }
        Ok(())
    }

    fn check_start(&self, chain: &Chain) -> Result<(), SceneError> {
        let Some(start) = &self.description.start else {
            return Ok(());
        };
        if start.len() != chain.joints.len() {
            return Err(self.error(format!(
                "`start` has {} values for {} joints ({})",
                start.len(),
                chain.joints.len(),
                chain.joints.join(", ")
            )));
        }
        let outside = chain
            .joints
            .iter()
            .zip(&chain.ranges)
            .zip(start)
            .find(|((_, (lo, hi)), v)| !(lo..=hi).contains(v));
        match outside {
            Some(((name, (lo, hi)), v)) => Err(self.error(format!(
                "start: `{name}` = {v} is outside its range [{lo}, {hi}]"
            ))),
            None => Ok(()),
        }
    }

    /// The arm's model (checked: [`DescribedArm::chain`]; its root body's
    /// pose in its file dropped, so that the base places it) with the site
    /// the hand attaches at (`mount.site`, or [`MOUNT_BODY_SITE`] added at
    /// `mount.body`'s origin) and its name; the hand's root body `root` in
    /// `hand` is posed at the mount pose.
    pub(crate) fn carrier(
        &self,
        hand: &mut MjSpec,
        root: &str,
    ) -> Result<(MjSpec, String), SceneError> {
        let m = &self.description.mount;
        let base = &self.chain()?.root;
        let mut spec = self.spec()?;
        if let Some(body) = spec.body_mut(base) {
            set_pose(body, [0.0; 3], [1.0, 0.0, 0.0, 0.0]);
        }
        let site = match (&m.site, &m.body) {
            (Some(site), _) => site.clone(),
            (None, body) => {
                let body = body.as_deref().unwrap_or_default();
                spec.body_mut(body)
                    .ok_or_else(|| self.error(format!("mount.body: no body `{body}`")))?
                    .add_site()
                    .set_name(MOUNT_BODY_SITE)
                    .map_err(|e| self.error(format!("adding the mount site: {e}")))?;
                MOUNT_BODY_SITE.to_string()
            }
        };
        let body = hand
            .body_mut(root)
            .ok_or_else(|| SceneError::Model(format!("no hand root body `{root}`")))?;
        set_pose(body, m.pos, normalised(m.quat));
        Ok((spec, site))
    }

    /// The start posture on `hand` of a description without `start`, found
    /// by IK on the scene that `compose_at` composes at the middle of the
    /// joints' ranges: the palm at [`FLOAT_START`](super::FLOAT_START)'s position,
    /// palm down, fingers along +x ([`super::arm::palm_down`]); an error if
    /// the IK does not reach it within [`START_POSITION_TOLERANCE`] and
    /// [`START_ORIENTATION_TOLERANCE`]. Found once per hand (the IK is
    /// deterministic).
    pub(crate) fn start(
        &self,
        hand: &Hand,
        compose_at: impl Fn(&[f64]) -> Result<Scene, SceneError>,
    ) -> Result<Vec<f64>, SceneError> {
        let key = format!("{} {:?}", hand.hash(), hand.model_file());
        let found = |starts: &Vec<(String, Vec<f64>)>| {
            starts
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, s)| s.clone())
        };
        let lock = || self.starts.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(start) = found(&lock()) {
            return Ok(start);
        }
        let middle: Vec<f64> = self.chain()?.ranges.iter().map(|&r| middle(r)).collect();
        let start = self.reach_start(&compose_at(&middle)?)?;
        lock().push((key, start.clone()));
        Ok(start)
    }

    fn reach_start(&self, scene: &Scene) -> Result<Vec<f64>, SceneError> {
        let hand = scene.hand();
        let [x, y, z, ..] = super::FLOAT_START;
        let palm = SiteTarget::position(scene.handles().palm, hand.palm_site(), Vec3::new(x, y, z))
            .with_orientation(super::arm::palm_down(&hand.description().palm));
        let ik_error = |e: crate::ik::IkError| self.error(format!("the start's IK: {e}"));
        let mut solver = IkSolver::new(scene, IkSettings::default()).map_err(ik_error)?;
        let result = solver
            .solve(&[palm], JointSelection::Arm, &scene.start().qpos)
            .map_err(ik_error)?;
        let (position, orientation) = (result.max_position_error(), result.max_orientation_error());
        if position > START_POSITION_TOLERANCE || orientation > START_ORIENTATION_TOLERANCE {
            return Err(self.error(format!(
                "our IK cannot reach the start (the palm of `{}` at ({x}, {y}, {z}) m, palm down): it gets within {:.1} mm and {:.2} rad; move the base or give `start = [...]`",
                hand.name(),
                position * 1e3,
                orientation
            )));
        }
        let h = scene.handles();
        Ok(h.arm_joints
            .iter()
            .map(|j| result.qpos[j.qpos_adr])
            .collect())
    }
}

/// The middle of a joint's range; 0 when it is unlimited.
fn middle((lo, hi): (f64, f64)) -> f64 {
    if lo.is_finite() && hi.is_finite() {
        0.5 * (lo + hi)
    } else {
        0.0
    }
}

fn normalised(wxyz_in: [f64; 4]) -> [f64; 4] {
    unit_quaternion(wxyz_in).map_or(wxyz_in, |q| wxyz(&q))
}

fn joint_name(model: &MjModel, j: usize) -> String {
    model
        .id_to_name(MjtObjBase::mjOBJ_JOINT, j)
        .unwrap_or_default()
        .to_string()
}

/// The joints of `mount` and its ancestors, base first: hinges and slides;
/// an error for a ball or free joint there, or for no joint at all.
fn chain_joints(model: &MjModel, mount: usize) -> Result<Vec<usize>, String> {
    let mut bodies = vec![mount];
    while let Some(&b) = bodies.last().filter(|&&b| model.body_parentid()[b] != 0) {
        bodies.push(model.body_parentid()[b] as usize);
    }
    let joints: Vec<usize> = (0..model.ffi().njnt as usize)
        .filter(|&j| bodies.contains(&(model.jnt_bodyid()[j] as usize)))
        .collect();
    if let Some(&j) = joints.iter().find(|&&j| {
        !matches!(
            model.jnt_type()[j],
            MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE
        )
    }) {
        return Err(format!(
            "joint `{}` between the base and the mount is a ball or free joint; the arm's joints are hinges and slides",
            joint_name(model, j)
        ));
    }
    if joints.is_empty() {
        return Err("no joint between the base and the mount".into());
    }
    Ok(joints)
}

/// Every one of `joints` has a position servo (as the hand's `position`
/// drive needs: `cannot_drive`), which the lift commands; the error names
/// the joints without one.
fn check_servos(model: &MjModel, joints: &[usize]) -> Result<(), String> {
    let servo = |j: usize| {
        (0..model.ffi().nu as usize).any(|a| {
            model.actuator_trnid()[a][0] as usize == j
                && model.actuator_trntype()[a] == mujoco_rs::prelude::MjtTrn::mjTRN_JOINT
                && cannot_drive(model, a, Drive::Position).is_none()
        })
    };
    let without: Vec<String> = joints
        .iter()
        .filter(|&&j| !servo(j))
        .map(|&j| joint_name(model, j))
        .collect();
    if without.is_empty() {
        return Ok(());
    }
    Err(format!(
        "no position servo on arm joint(s) {}: each arm joint needs one for the lift (a <position>, or a <general> with a fixed gain kp and bias 0 -kp -kv, gear 1)",
        without.join(", ")
    ))
}

impl ArmDescription {
    /// The checks that need no model: a name, a mount site or body, finite
    /// numbers within bounds, non-zero quaternions.
    fn check(&self) -> Result<(), String> {
        if self.name.trim().is_empty() {
            return Err("`name` must not be empty".into());
        }
        let m = &self.mount;
        if m.site.is_some() == m.body.is_some() {
            return Err("[mount] needs exactly one of `site` or `body`".into());
        }
        let within = |v: &[f64], bound: f64| v.iter().all(|x| x.is_finite() && x.abs() <= bound);
        if !within(&self.base.pos, MAX_BASE) {
            return Err(format!(
                "base.pos = {:?} must be finite, each within ±{MAX_BASE} m",
                self.base.pos
            ));
        }
        if !within(&m.pos, MAX_MOUNT) {
            return Err(format!(
                "mount.pos = {:?} must be finite, each within ±{MAX_MOUNT} m",
                m.pos
            ));
        }
        for (table, q) in [("base.quat", self.base.quat), ("mount.quat", m.quat)] {
            if unit_quaternion(q).is_none() {
                return Err(format!(
                    "{table} = {q:?} must be a finite, non-zero quaternion (w, x, y, z)"
                ));
            }
        }
        match &self.start {
            Some(start) if !within(start, 1e3) => Err(format!("start = {start:?} must be finite")),
            _ => Ok(()),
        }
    }

    /// The base's orientation, normalised (w, x, y, z).
    pub fn base_quat(&self) -> [f64; 4] {
        normalised(self.base.quat)
    }
}

/// A described arm as records and manifests store it, whole, so that they
/// rebuild the same arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmRecord {
    /// The arm's name.
    pub name: String,
    /// The description's TOML text.
    pub description: String,
    /// The arm's MJCF file (absolute) when its `model` names one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_file: Option<String>,
}

impl ArmRecord {
    /// The record of `arm`.
    pub fn of(arm: &DescribedArm) -> Self {
        Self {
            name: arm.name().to_string(),
            description: arm.text.clone(),
            model_file: arm.model_file.as_ref().map(|p| p.display().to_string()),
        }
    }

    /// The arm again.
    pub fn arm(&self) -> Result<Arm, SceneError> {
        let what = format!("the record's arm `{}`", self.name);
        let description = DescribedArm::parse(&self.description, &what)?;
        let file = self.model_file.as_ref().map(PathBuf::from);
        Ok(DescribedArm::keep(description, &self.description, file))
    }
}

#[cfg(test)]
mod tests {
    use mujoco_rs::prelude::MjData;

    use super::*;
    use crate::scene::{FLOAT_START, Kinematics, ObjectSpec};

    fn fr7() -> &'static DescribedArm {
        match "fr7".parse::<Arm>().unwrap() {
            Arm::Described(d) => d,
            other => panic!("fr7 is a described arm, not {other}"),
        }
    }

    /// Our fr7 is the published DH table: at q = 0 the flange is at (0.088,
    /// 0, 0.926) m facing down; its chain is its seven joints, with the
    /// published limits of joints 4 and 6.
    #[test]
    fn our_fr7_is_the_published_kinematics() {
        let (_, mjcf) = ARM_MODELS[0];
        let model = MjModel::from_xml_string(mjcf).unwrap();
        let mut data = MjData::new(&model);
        data.forward();
        let flange = model
            .name_to_id(MjtObjBase::mjOBJ_SITE, "fr7_flange")
            .unwrap();
        let p = Vec3::from(data.site_xpos()[flange]);
        assert!((p - Vec3::new(0.088, 0.0, 0.926)).norm() < 1e-6, "{p}");
        assert!((data.site_xmat()[flange][8] + 1.0).abs() < 1e-6);
        let chain = fr7().chain().unwrap();
        let names: Vec<String> = (1..=7).map(|k| format!("fr7_j{k}")).collect();
        assert_eq!(chain.joints, names);
        assert_eq!(chain.root, "fr7_link0");
        assert_eq!(chain.ranges[3], (-3.0718, -0.0698));
        assert_eq!(chain.ranges[5], (-0.0175, 3.7525));
    }

    /// A description read twice is one arm; it goes through records and
    /// manifests whole, while the Sawyer stays a name.
    #[test]
    fn an_arm_is_kept_once_and_stored_whole() {
        let (a, b) = ("fr7".parse::<Arm>().unwrap(), "fr7".parse::<Arm>().unwrap());
        let (Arm::Described(a), Arm::Described(b)) = (a, b) else {
            panic!("described");
        };
        assert!(std::ptr::eq(a, b));
        let json = serde_json::to_value(Arm::Described(a)).unwrap();
        assert_eq!(json["name"], "fr7");
        assert_eq!(json["description"], FR7_ARM);
        let again: Arm = serde_json::from_value(json).unwrap();
        assert_eq!(again, Arm::Described(a));
        assert_eq!(serde_json::to_value(Arm::Sawyer).unwrap(), "sawyer");
        let sawyer: Arm = serde_json::from_value("sawyer".into()).unwrap();
        assert_eq!(sawyer, Arm::Sawyer);
    }

    /// Without a `start`, our IK puts the palm of each of our hands 30 cm
    /// above the object's spot, palm down, fingers along +x.
    #[test]
    fn the_start_found_by_ik_holds_the_palm_down_above_the_spot() {
        let ball = ObjectSpec::builtin("ball").unwrap();
        let arm = Arm::Described(fr7());
        for hand in [Hand::allegro().unwrap(), Hand::builtin("tri3").unwrap()] {
            let scene = Scene::build_on(&ball, &hand, arm).unwrap();
            let h = scene.handles();
            assert_eq!(h.arm_joints.len(), 7);
            let mut k = Kinematics::new(&scene);
            k.set_qpos(&scene.start().qpos);
            let [x, y, z, ..] = FLOAT_START;
            let palm = k.site_position(h.palm);
            assert!((palm - Vec3::new(x, y, z)).norm() < START_POSITION_TOLERANCE);
            let r = k.site_rotation(h.palm);
            let spec = &hand.description().palm;
            assert!((r * spec.normal.vector() + Vec3::z()).norm() < START_ORIENTATION_TOLERANCE);
            assert!((r * spec.fingers.vector() - Vec3::x()).norm() < START_ORIENTATION_TOLERANCE);
        }
    }

    /// The checks that need no model are one line each, naming the field.
    #[test]
    fn bad_descriptions_name_the_field() {
        // `turn` goes on the line after `[base]`: 1-based, index + 2.
        let turn = FR7_ARM.lines().position(|l| l == "[base]").unwrap() + 2;
        let turn = format!("line {turn}: unknown field `turn`");
        let cases = [
            (
                "[mount]\nsite",
                "[mount]\nbody = \"b\"\nsite",
                "exactly one of `site` or `body`",
            ),
            (
                "pos = [0.4, -0.2, 0.91]",
                "pos = [40.0, -0.2, 0.91]",
                "base.pos",
            ),
            (
                "quat = [0.0, 0.7071068, 0.0, 0.7071068]",
                "quat = [0.0, 0.0, 0.0, 0.0]",
                "mount.quat",
            ),
            ("name = \"fr7\"", "name = \" \"", "`name` must not be empty"),
            ("[base]\n", "[base]\nturn = 1\n", &turn),
        ];
        for (from, to, needle) in cases {
            let text = FR7_ARM.replace(from, to);
            assert_ne!(text, FR7_ARM, "{from}");
            let e = DescribedArm::parse(&text, "x").unwrap_err().to_string();
            assert!(
                e.starts_with("arm `x`: ") && e.contains(needle) && !e.contains('\n'),
                "{e}"
            );
        }
    }
}
