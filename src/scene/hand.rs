//! Hand descriptions: what synthesis and validation need to know about a hand,
//! as data. A [`Hand`] is a small TOML file ([`HandDescription`], documented in
//! `docs/formats.md`, "Hand description"): the palm frame, the digits (2 to 5,
//! each with its contact site, geoms and joints, and whether it opposes the
//! others), the open pre-shape, how the hand closes and squeezes, and which
//! links may touch the object. [`Handles::resolve`](super::Handles::resolve)
//! checks it against the compiled model ([`resolve_parts`]). Our Allegro's is
//! [`ALLEGRO_HAND`].

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::{MjModel, MjSpec, MjtBias, MjtGain, MjtObjBase, MjtTrn, SpecItem};
use serde::{Deserialize, Serialize};

use super::SceneError;
use super::handles::{ActuatorId, BodyId, Coupling, GeomId, JointId, RobotJoint, SiteId};
use crate::math::Vec3;

/// Our right Allegro hand's description (`assets/hands/allegro.toml`), embedded.
pub const ALLEGRO_HAND: &str = include_str!("../../assets/hands/allegro.toml");
/// Our three-digit hand's description (`assets/hands/tri3.toml`), embedded.
pub const TRI3_HAND: &str = include_str!("../../assets/hands/tri3.toml");
/// Our five-digit hand's description (`assets/hands/penta5.toml`), embedded.
pub const PENTA5_HAND: &str = include_str!("../../assets/hands/penta5.toml");
/// Our hands' descriptions by name: `--hand NAME`.
pub const BUILTIN_HANDS: [(&str, &str); 3] = [
    ("allegro_right", ALLEGRO_HAND),
    ("tri3", TRI3_HAND),
    ("penta5", PENTA5_HAND),
];
/// Fewest digits a hand may have.
pub const MIN_DIGITS: usize = 2;
/// Most digits a hand may have.
pub const MAX_DIGITS: usize = 5;
/// Largest hand description file read \[bytes\].
pub const MAX_HAND_BYTES: u64 = 1 << 20;
/// Largest |`palm.shift`| \[m\].
pub const MAX_SHIFT: f64 = 0.5;
/// Largest `[servo] kp` \[N·m/rad, N/m\], against mistakes: 170 × our hands'
/// 6 N·m/rad. Servos this stiff on light fingers may still be unstable at the
/// 4 ms step, which validation then reports.
pub const MAX_SERVO_KP: f64 = 1000.0;
/// Name of the site added at the palm body when a description gives `palm.body`.
pub const PALM_BODY_SITE: &str = "dexgrasp_palm";

/// A local axis of the palm frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    /// `+x`.
    #[serde(rename = "+x")]
    PlusX,
    /// `-x`.
    #[serde(rename = "-x")]
    MinusX,
    /// `+y`.
    #[serde(rename = "+y")]
    PlusY,
    /// `-y`.
    #[serde(rename = "-y")]
    MinusY,
    /// `+z`.
    #[serde(rename = "+z")]
    PlusZ,
    /// `-z`.
    #[serde(rename = "-z")]
    MinusZ,
}

impl Axis {
    /// The unit vector.
    pub fn vector(self) -> Vec3 {
        match self {
            Self::PlusX => Vec3::x(),
            Self::MinusX => -Vec3::x(),
            Self::PlusY => Vec3::y(),
            Self::MinusY => -Vec3::y(),
            Self::PlusZ => Vec3::z(),
            Self::MinusZ => -Vec3::z(),
        }
    }

    /// The axis closest to the direction `v` (ties: x before y before z).
    pub fn nearest(v: &Vec3) -> Self {
        let k = v.iamax();
        match (k, v[k] >= 0.0) {
            (0, true) => Self::PlusX,
            (0, false) => Self::MinusX,
            (1, true) => Self::PlusY,
            (1, false) => Self::MinusY,
            (_, true) => Self::PlusZ,
            (_, false) => Self::MinusZ,
        }
    }

    /// Its name in the file: `+x` … `-z`.
    pub fn label(self) -> &'static str {
        match self {
            Self::PlusX => "+x",
            Self::MinusX => "-x",
            Self::PlusY => "+y",
            Self::MinusY => "-y",
            Self::PlusZ => "+z",
            Self::MinusZ => "-z",
        }
    }
}

/// The palm frame: a site (or a body, at whose origin a site is added) and
/// which of its local axes are the palm normal and the finger direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PalmSpec {
    /// The palm site (give this or `body`).
    pub site: Option<String>,
    /// The palm body (give this or `site`): the site [`PALM_BODY_SITE`] is
    /// added to it at `pos`.
    pub body: Option<String>,
    /// With `body`: where the added site sits in the body's frame \[m\]
    /// (the palm's centre, on its inner face); default the body's origin.
    #[serde(default)]
    pub pos: Option<[f64; 3]>,
    /// The local axis out of the palm's inner face, toward the object.
    pub normal: Axis,
    /// The local axis along the straight fingers (orthogonal to `normal`).
    pub fingers: Axis,
    /// Shift of the palm target from above along fingers × normal \[m\]
    /// (see `SynthesisSettings::palm_shift`); default 0.
    #[serde(default)]
    pub shift: f64,
}

/// One digit (a finger or the thumb).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DigitSpec {
    /// Its name (unique in the hand).
    pub name: String,
    /// The site at its contact point (the fingertip).
    pub site: String,
    /// Its contact geoms (the fingertip's collision geoms).
    pub geoms: Vec<String>,
    /// Its joints, from the palm to the tip.
    pub joints: Vec<String>,
    /// Whether it opposes the others (the thumb); default false.
    #[serde(default)]
    pub opposes: bool,
}

/// How validation drives the hand's actuators while it closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Drive {
    /// A position servo on every hand joint that follows no other (joint
    /// transmission): the close commands the grasp's joint values, the
    /// squeeze presses past them.
    Position,
    /// A motor (force = gain · ctrl, no bias) on every hand joint that
    /// follows no other: the close ramps each motor from 0 to its
    /// `[close] effort`, the squeeze adds its `[squeeze]` amount; the
    /// joints go where those torques take them.
    Torque,
}

/// How the hand closes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CloseSpec {
    /// The actuators' drive (`position` or `torque`).
    pub drive: Drive,
    /// With `drive = "torque"`: actuator = its command while the hand is
    /// closed, in the actuator's units (N·m for a hinge motor of gain 1);
    /// actuators not listed stay at 0. Must be empty for `position`.
    #[serde(default)]
    pub effort: BTreeMap<String, f64>,
}

/// A hand description as the TOML file holds it; see the module docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandDescription {
    /// The hand's name.
    pub name: String,
    /// The hand model, for composing it on our arm or floating: one of ours
    /// (`allegro_right`, `tri3`) or an MJCF file (`*.xml`, relative to the
    /// description's folder); `None`: a hand of a `--model` scene.
    #[serde(default)]
    pub model: Option<String>,
    /// The palm frame.
    pub palm: PalmSpec,
    /// The digits, 2 to 5 (`[[digit]]` tables).
    #[serde(rename = "digit")]
    pub digits: Vec<DigitSpec>,
    /// The open pre-shape: joint → value \[rad or m\]; other hand joints at 0 within their range.
    #[serde(default)]
    pub open: BTreeMap<String, f64>,
    /// How the hand closes.
    pub close: CloseSpec,
    /// The squeeze: actuator → its target past the grasp, in the actuator's units.
    #[serde(default)]
    pub squeeze: BTreeMap<String, f64>,
    /// The hand's bodies that may touch the object; `None`: every one.
    #[serde(default)]
    pub touch: Option<Vec<String>>,
    /// Gains set on the model's digit servos; `None`: the model's own.
    #[serde(default)]
    pub servo: Option<ServoSpec>,
    /// The model's body that the arm's mount (or the floating mount)
    /// carries; `None`: the world's first child. The bodies above it (a
    /// forearm) are left out, and with them their joints, geoms and
    /// whatever refers to them only.
    #[serde(default)]
    pub root: Option<String>,
}

/// Gains that replace the model's on every position servo (fixed gain, affine
/// bias −kp·q − kv·q̇) of a digit joint, set before the model compiles, so
/// exports and records carry them: for a hand whose servos are too soft to
/// reach their force limits within their control range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoSpec {
    /// Stiffness kp \[N·m/rad for hinges, N/m for slides\], > 0; the
    /// damping kv and the force range stay the model's.
    pub kp: f64,
}

/// A hand description and the text it was read from.
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    description: HandDescription,
    text: String,
    /// The MJCF file that `model` names, absolute, when it names one.
    model_file: Option<PathBuf>,
}

impl Hand {
    /// Our right Allegro hand ([`ALLEGRO_HAND`]).
    pub fn allegro() -> Result<Self, SceneError> {
        Self::builtin("allegro_right")
    }

    /// One of our hands by name ([`BUILTIN_HANDS`]); the error lists them.
    pub fn builtin(name: &str) -> Result<Self, SceneError> {
        let (_, text) = BUILTIN_HANDS
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| {
                let valid: Vec<&str> = BUILTIN_HANDS.iter().map(|(n, _)| *n).collect();
                hand_error(
                    name,
                    format!(
                        "no such hand of ours (valid: {}, or a FILE.toml)",
                        valid.join(", ")
                    ),
                )
            })?;
        Self::parse(text, name)
    }

    /// A file ending in `.toml` ([`Hand::read`]), else one of ours ([`Hand::builtin`]).
    pub fn named(name_or_path: &Path) -> Result<Self, SceneError> {
        match name_or_path.extension() {
            Some(ext) if ext == "toml" => Self::read(name_or_path),
            _ => Self::builtin(&name_or_path.display().to_string()),
        }
    }

    /// Parses and checks a description; `what` names it in errors, which are one
    /// line each and name the valid choices.
    pub fn parse(text: &str, what: &str) -> Result<Self, SceneError> {
        let description: HandDescription = toml::from_str(text).map_err(|e| {
            let line = super::toml_line(text, e.span());
            hand_error(
                what,
                format!("line {line}: {}", super::one_line(e.message())),
            )
        })?;
        description
            .check()
            .map_err(|reason| hand_error(what, reason))?;
        Ok(Self {
            description,
            text: text.to_string(),
            model_file: None,
        })
    }

    /// Reads and checks a description file (at most [`MAX_HAND_BYTES`]); a
    /// `model` that names an MJCF file is taken from the file's folder and
    /// must exist.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = crate::files::read_text_capped(path, MAX_HAND_BYTES, "hand description")?;
        let what = path.display().to_string();
        let hand = Self::parse(&text, &what)?;
        let Some(model) = hand.description.model.as_deref() else {
            return Ok(hand);
        };
        match super::model_file::beside(path, model).map_err(|r| hand_error(&what, r))? {
            Some(file) => Ok(hand.with_model_file(file)),
            None => Ok(hand),
        }
    }

    /// This hand with its model read from `file` (an MJCF file; a record's
    /// hand names the file it was made with).
    pub fn with_model_file(self, file: PathBuf) -> Self {
        Self {
            model_file: Some(file),
            ..self
        }
    }

    /// The MJCF file of a hand whose `model` names one (absolute); `None` for
    /// our models and for hands of `--model` scenes.
    pub fn model_file(&self) -> Option<&Path> {
        self.model_file.as_deref()
    }

    /// The description.
    pub fn description(&self) -> &HandDescription {
        &self.description
    }

    /// The hand's name.
    pub fn name(&self) -> &str {
        &self.description.name
    }

    /// The TOML text, as read.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The text's 64-bit FNV-1a hash, 16 hex digits.
    pub fn hash(&self) -> String {
        format!("{:016x}", crate::math::fnv1a64(self.text.as_bytes()))
    }

    /// Readies a hand's (or a scene's) spec before it compiles: sets the
    /// `[servo]` gains, and adds the site [`PALM_BODY_SITE`] at the palm body
    /// when the description names a body (unless the spec has it: a scene
    /// exported with this hand).
    pub fn prepare(&self, spec: &mut MjSpec) -> Result<(), SceneError> {
        if let Some(servo) = &self.description.servo {
            self.set_servo_gains(spec, servo.kp);
        }
        let Some(body) = &self.description.palm.body else {
            return Ok(());
        };
        if spec.site(PALM_BODY_SITE).is_some() {
            // Already readied: a scene exported with this hand.
            return Ok(());
        }
        let what = self.name();
        let site = spec
            .body_mut(body)
            .ok_or_else(|| hand_error(what, format!("palm.body: no body `{body}` in the model")))?
            .add_site();
        *site.pos_mut() = self.description.palm.pos.unwrap_or_default();
        site.set_name(PALM_BODY_SITE)
            .map_err(|e| hand_error(what, format!("adding the palm site: {e}")))
    }

    /// Sets kp on the position servos of the digits' joints ([`ServoSpec`]).
    fn set_servo_gains(&self, spec: &mut MjSpec, kp: f64) {
        let joints: BTreeSet<&str> = self
            .description
            .digits
            .iter()
            .flat_map(|d| d.joints.iter().map(String::as_str))
            .collect();
        for actuator in spec.actuator_iter_mut() {
            let servo = actuator.trntype() == MjtTrn::mjTRN_JOINT
                && actuator.gaintype() == MjtGain::mjGAIN_FIXED
                && actuator.biastype() == MjtBias::mjBIAS_AFFINE
                && actuator.biasprm()[0] == 0.0
                && actuator.biasprm()[1] == -actuator.gainprm()[0];
            if servo && joints.contains(actuator.target()) {
                actuator.gainprm_mut()[0] = kp;
                actuator.biasprm_mut()[1] = -kp;
            }
        }
    }

    /// The palm site's name.
    pub fn palm_site(&self) -> &str {
        self.description
            .palm
            .site
            .as_deref()
            .unwrap_or(PALM_BODY_SITE)
    }
}

fn hand_error(what: &str, reason: String) -> SceneError {
    SceneError::Hand {
        hand: what.to_string(),
        reason,
    }
}

impl HandDescription {
    /// The checks that need no model: 2 to 5 digits with unique names, each
    /// with a geom and a joint, no joint in two digits, at least one digit that
    /// opposes and one that does not, a palm site or body, orthogonal palm
    /// axes, finite numbers.
    fn check(&self) -> Result<(), String> {
        if self.name.trim().is_empty() {
            return Err("`name` must not be empty".into());
        }
        self.check_palm()?;
        let n = self.digits.len();
        if !(MIN_DIGITS..=MAX_DIGITS).contains(&n) {
            return Err(format!(
                "{n} digits: a hand has {MIN_DIGITS} to {MAX_DIGITS} `[[digit]]` tables"
            ));
        }
        let mut names = BTreeSet::new();
        let mut joints = BTreeMap::new();
        for d in &self.digits {
            if !names.insert(d.name.as_str()) || d.name.is_empty() {
                return Err(format!("digit name `{}` is empty or repeated", d.name));
            }
            if d.joints.is_empty() || d.geoms.is_empty() {
                return Err(format!(
                    "digit `{}` needs at least one joint (`joints`, palm to tip) and one contact geom (`geoms`)",
                    d.name
                ));
            }
            for j in &d.joints {
                if let Some(other) = joints.insert(j.as_str(), d.name.as_str()) {
                    return Err(format!(
                        "joint `{j}` is in digits `{other}` and `{}`: each joint belongs to one digit",
                        d.name
                    ));
                }
            }
        }
        let all: Vec<&str> = names.iter().copied().collect();
        if !self.digits.iter().any(|d| d.opposes) || self.digits.iter().all(|d| d.opposes) {
            return Err(format!(
                "set `opposes = true` on the digit(s) that oppose the others (the thumb), not on all (digits: {})",
                all.join(", ")
            ));
        }
        match (self.close.drive, self.close.effort.is_empty()) {
            (Drive::Position, false) => {
                return Err(
                    "[close] effort is for drive = \"torque\" (motors); position servos close to the grasp's joint values".into(),
                );
            }
            (Drive::Torque, true) => {
                return Err(
                    "drive = \"torque\" needs [close] effort: actuator = its closing command (N·m for a hinge motor)".into(),
                );
            }
            _ => {}
        }
        if let Some(servo) = &self.servo
            && !(servo.kp > 0.0 && servo.kp <= MAX_SERVO_KP)
        {
            return Err(format!(
                "servo.kp = {} must be in (0, {MAX_SERVO_KP}] (N·m/rad, N/m)",
                servo.kp
            ));
        }
        for (table, values) in [
            ("open", &self.open),
            ("squeeze", &self.squeeze),
            ("close.effort", &self.close.effort),
        ] {
            if let Some((k, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
                return Err(format!("{table}.{k} = {v} must be finite"));
            }
        }
        Ok(())
    }

    fn check_palm(&self) -> Result<(), String> {
        let p = &self.palm;
        if p.site.is_some() == p.body.is_some() {
            return Err("[palm] needs exactly one of `site` or `body`".into());
        }
        match p.pos {
            Some(_) if p.site.is_some() => {
                return Err("palm.pos places the site added at palm.body; with palm.site, move the site in the model".into());
            }
            Some(pos) if !pos.iter().all(|x| x.is_finite() && x.abs() <= MAX_SHIFT) => {
                return Err(format!(
                    "palm.pos = {pos:?} m: each coordinate must be finite and within ±{MAX_SHIFT} m"
                ));
            }
            _ => {}
        }
        if p.normal.vector().dot(&p.fingers.vector()) != 0.0 {
            return Err(format!(
                "palm.normal `{}` and palm.fingers `{}` must be orthogonal axes (valid: +x, -x, +y, -y, +z, -z)",
                p.normal.label(),
                p.fingers.label()
            ));
        }
        if !(p.shift.is_finite() && p.shift.abs() <= MAX_SHIFT) {
            return Err(format!(
                "palm.shift = {} m is outside [-{MAX_SHIFT}, {MAX_SHIFT}] m",
                p.shift
            ));
        }
        Ok(())
    }
}

/// A digit resolved against a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Digit {
    /// Its name.
    pub name: String,
    /// Its contact site.
    pub site: SiteId,
    /// Its contact geoms.
    pub geoms: Vec<GeomId>,
    /// Its joints, palm to tip.
    pub joints: Vec<JointId>,
    /// Whether it opposes the others.
    pub opposes: bool,
}

/// The parts of a description that name the model's digits, resolved.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct HandParts {
    pub digits: Vec<Digit>,
    pub open: Vec<f64>,
    pub squeeze: Vec<(usize, f64)>,
    pub effort: Vec<(usize, f64)>,
    pub touch: Option<Vec<BodyId>>,
}

/// The id of the object of `kind` named `name`, or an error naming the valid ones.
pub(crate) fn find(
    model: &MjModel,
    kind: MjtObjBase,
    name: &str,
    what: &str,
) -> Result<usize, String> {
    find_among(model, kind, name, what, |_| true)
}

/// [`find`], the error naming only the objects of `kind` whose ids `valid` keeps.
fn find_among(
    model: &MjModel,
    kind: MjtObjBase,
    name: &str,
    what: &str,
    valid: impl Fn(usize) -> bool,
) -> Result<usize, String> {
    model.name_to_id(kind, name).ok_or_else(|| {
        let count = match kind {
            MjtObjBase::mjOBJ_SITE => model.ffi().nsite,
            MjtObjBase::mjOBJ_GEOM => model.ffi().ngeom,
            MjtObjBase::mjOBJ_BODY => model.ffi().nbody,
            MjtObjBase::mjOBJ_ACTUATOR => model.ffi().nu,
            _ => model.ffi().njnt,
        } as usize;
        let names: Vec<&str> = (0..count)
            .filter(|&i| valid(i))
            .filter_map(|i| model.id_to_name(kind, i))
            .collect();
        format!(
            "{what}: no {} `{name}` in the model (valid: {})",
            kind_name(kind),
            list(&names)
        )
    })
}

/// `reason`, with a hint when `name` is a joint that follows another: its
/// leader's servo squeezes it.
fn follower_hint(
    reason: String,
    name: &str,
    hand_joints: &[RobotJoint],
    couplings: &[Coupling],
) -> String {
    let follows = couplings
        .iter()
        .find(|c| hand_joints[c.joint].name == name)
        .map(|c| &hand_joints[c.leader].name);
    match follows {
        Some(leader) => {
            format!("{reason}; `{name}` follows `{leader}` and has no servo: squeeze `{leader}`'s")
        }
        None => reason,
    }
}

fn kind_name(kind: MjtObjBase) -> &'static str {
    match kind {
        MjtObjBase::mjOBJ_SITE => "site",
        MjtObjBase::mjOBJ_GEOM => "geom",
        MjtObjBase::mjOBJ_BODY => "body",
        MjtObjBase::mjOBJ_ACTUATOR => "actuator",
        _ => "joint",
    }
}

/// Names joined by commas, at most 40 (then `…`); `none` when empty.
fn list(names: &[&str]) -> String {
    match names.len() {
        0 => "none".into(),
        n if n > 40 => format!("{}, …", names[..40].join(", ")),
        _ => names.join(", "),
    }
}

/// Resolves the digits, the open pre-shape, the squeeze and the touch links of
/// `hand` against `model`, whose hand joints are `hand_joints` and whose hand
/// root is `root`. Each name must be the model's (a digit's joints and the
/// open pre-shape's must be hand joints; a squeeze actuator must drive one).
/// The open pre-shape sets no joint that follows another (`couplings`): those
/// take their leaders' open values through the coupling.
pub(crate) fn resolve_parts(
    model: &MjModel,
    hand: &Hand,
    hand_joints: &[RobotJoint],
    couplings: &[Coupling],
    in_hand: impl Fn(usize) -> bool,
) -> Result<HandParts, SceneError> {
    let d = hand.description();
    let err = |reason: String| hand_error(hand.name(), reason);
    let joint_names: Vec<&str> = hand_joints.iter().map(|j| j.name.as_str()).collect();
    let hand_joint = |name: &str, what: &str| {
        hand_joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| {
                err(format!(
                    "{what}: `{name}` is not a hinge or slide joint of the hand (valid: {})",
                    list(&joint_names)
                ))
            })
    };
    let mut digits = Vec::new();
    for spec in &d.digits {
        let what = format!("digit `{}`", spec.name);
        let site = find(model, MjtObjBase::mjOBJ_SITE, &spec.site, &what).map_err(err)?;
        let hand_geom = |g: usize| {
            let collides = model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0;
            collides && in_hand(model.geom_bodyid()[g] as usize)
        };
        let geoms = spec
            .geoms
            .iter()
            .map(|g| find_among(model, MjtObjBase::mjOBJ_GEOM, g, &what, hand_geom).map(GeomId))
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        let joints = spec
            .joints
            .iter()
            .map(|j| hand_joint(j, &what).map(|k| hand_joints[k].id))
            .collect::<Result<Vec<_>, _>>()?;
        digits.push(Digit {
            name: spec.name.clone(),
            site: SiteId(site),
            geoms,
            joints,
            opposes: spec.opposes,
        });
    }
    for (name, &v) in &d.open {
        let k = hand_joint(name, "open")?;
        if let Some(c) = couplings.iter().find(|c| c.joint == k) {
            return Err(err(format!(
                "open: `{name}` follows `{}` (the model's joint equality or tendon): set `{}` instead",
                hand_joints[c.leader].name, hand_joints[c.leader].name
            )));
        }
        let (lo, hi) = hand_joints[k].range;
        if !(lo - 1e-9..=hi + 1e-9).contains(&v) {
            return Err(err(format!(
                "open.{name} = {v} is outside the joint's range [{lo}, {hi}]"
            )));
        }
    }
    let mut open: Vec<f64> = hand_joints
        .iter()
        .map(|j| {
            d.open
                .get(&j.name)
                .copied()
                .unwrap_or(0.0)
                .clamp(j.range.0, j.range.1)
        })
        .collect();
    for c in couplings {
        open[c.joint] = c.follow(open[c.leader]);
    }
    let by_actuator = |table: &BTreeMap<String, f64>, what: &str| {
        table
            .iter()
            .map(|(name, &value)| {
                let a = find_among(model, MjtObjBase::mjOBJ_ACTUATOR, name, what, |a| {
                    hand_joints.iter().any(|j| j.actuator == Some(ActuatorId(a)))
                })
                .map_err(|reason| err(follower_hint(reason, name, hand_joints, couplings)))?;
                let k = hand_joints
                    .iter()
                    .position(|j| j.actuator == Some(ActuatorId(a)));
                k.map(|k| (k, value)).ok_or_else(|| {
                    err(format!(
                        "{what}: actuator `{name}` does not drive a hand joint (valid: the actuators of {})",
                        list(&joint_names)
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()
    };
    let squeeze = by_actuator(&d.squeeze, "squeeze")?;
    let effort = by_actuator(&d.close.effort, "close.effort")?;
    let touch = d
        .touch
        .as_ref()
        .map(|bodies| {
            bodies
                .iter()
                .map(|b| {
                    let id = find(model, MjtObjBase::mjOBJ_BODY, b, "touch").map_err(err)?;
                    in_hand(id)
                        .then_some(BodyId(id))
                        .ok_or_else(|| err(format!("touch: body `{b}` is not a link of the hand")))
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()?;
    Ok(HandParts {
        digits,
        open,
        squeeze,
        effort,
        touch,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(edit: impl Fn(&mut String)) -> Result<Hand, SceneError> {
        let mut text = ALLEGRO_HAND.to_string();
        edit(&mut text);
        Hand::parse(&text, "test.toml")
    }

    #[test]
    fn the_allegro_description_parses_with_four_digits_and_the_thumb_opposed() {
        let hand = Hand::allegro().unwrap();
        let d = hand.description();
        assert_eq!(hand.name(), "allegro_right");
        assert_eq!(d.model.as_deref(), Some("allegro_right"));
        let tri = Hand::named(Path::new("tri3")).unwrap();
        assert_eq!(tri.description().digits.len(), 3);
        let e = Hand::named(Path::new("shadow")).unwrap_err().to_string();
        assert!(
            e.contains("valid: allegro_right, tri3, penta5, or a FILE.toml"),
            "{e}"
        );
        let names: Vec<&str> = d.digits.iter().map(|d| d.name.as_str()).collect();
        assert_eq!(names, ["ff", "mf", "rf", "th"]);
        assert_eq!(d.digits.iter().filter(|d| d.opposes).count(), 1);
        assert!(d.digits[3].opposes);
        assert_eq!((d.palm.normal, d.palm.fingers), (Axis::PlusX, Axis::PlusZ));
        assert_eq!(d.palm.shift, -0.04);
        assert_eq!(d.open["th_j0"], 1.2);
        assert_eq!(d.squeeze.len(), 11);
        assert_eq!(hand.hash().len(), 16);
        assert_eq!(hand.palm_site(), "palm");
    }

    #[test]
    fn bad_descriptions_are_one_line_errors_naming_the_choices() {
        let thumb = "joints = [\"th_j0\", \"th_j1\", \"th_j2\", \"th_j3\"]";
        let cases = [
            ("opposes = true", "", "opposes = true"),
            (thumb, "joints = []", "digit `th` needs at least one joint"),
            ("normal = \"+x\"", "normal = \"+z\"", "orthogonal"),
            ("normal = \"+x\"", "normal = \"up\"", "+x"),
            ("drive = \"position\"", "drive = \"force\"", "position"),
            (
                "drive = \"position\"",
                "drive = \"torque\"",
                "needs [close] effort",
            ),
            (
                "drive = \"position\"",
                "drive = \"position\"\neffort = { ff_j1 = 0.2 }",
                "[close] effort is for drive = \"torque\"",
            ),
            ("name = \"mf\"", "name = \"ff\"", "repeated"),
            (
                "opposes = true",
                "opposes = true\nthumb = 1",
                "unknown field",
            ),
            (
                "shift = -0.04",
                "shift = 0.9",
                "palm.shift = 0.9 m is outside",
            ),
            (
                "site = \"palm\"",
                "site = \"palm\"\nbody = \"palm\"",
                "exactly one of",
            ),
        ];
        for (from, to, expected) in cases {
            let e = with(|t| *t = t.replacen(from, to, 1))
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("hand `test.toml`: "), "{e}");
            assert!(e.contains(expected) && !e.contains('\n'), "{expected}: {e}");
        }
        let one = with(|t| {
            let (start, end) = (t.find("[[digit]]").unwrap(), t.find("# The thumb").unwrap());
            t.replace_range(start..end, "");
        });
        assert!(
            one.unwrap_err()
                .to_string()
                .contains("1 digits: a hand has 2 to 5")
        );
    }

    #[test]
    fn six_digits_are_too_many() {
        let extra =
            "\n[[digit]]\nname = \"x{k}\"\nsite = \"s\"\ngeoms = [\"g\"]\njoints = [\"j{k}\"]\n";
        let e = with(|t| {
            for k in 0..2 {
                t.push_str(&extra.replace("{k}", &k.to_string()));
            }
        });
        assert!(e.unwrap_err().to_string().contains("6 digits"));
    }

    #[test]
    fn axes_are_found_from_directions() {
        assert_eq!(Axis::nearest(&Vec3::new(0.1, -0.9, 0.2)), Axis::MinusY);
        assert_eq!(Axis::nearest(&Vec3::new(0.0, 0.0, 1.0)), Axis::PlusZ);
        for a in [
            Axis::PlusX,
            Axis::MinusX,
            Axis::PlusY,
            Axis::MinusY,
            Axis::PlusZ,
            Axis::MinusZ,
        ] {
            assert_eq!(Axis::nearest(&a.vector()), a);
        }
    }
}
