//! What carries the hand: our Sawyer arm, a floating mount that drives the
//! hand's palm in six degrees of freedom with no arm at all, or an arm from
//! its description ([`DescribedArm`]: our fr7, or a user's MJCF arm).
//!
//! The floating mount is a chain of six virtual joints above the world (slides
//! along world x, y, z, then hinges about the rotated z, y, x axes: yaw, pitch,
//! roll), each with a stiff position servo, no geoms and gravity compensation.
//! The hinges turn about the palm site, and all six at 0 hold the hand as
//! [`Approach::top`](crate::synthesis::Approach::top) does (palm down, fingers
//! along +x); a posture is therefore the palm's position and three angles. The
//! rest of the library sees it as an arm of six joints: IK, synthesis, the lift
//! and the carry run unchanged, and records store it as `arm = "floating"`.

use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion};

use super::compose::ARM_BASE;
use super::described_arm::{ArmRecord, BUILTIN_ARMS, DescribedArm};
use super::hand::PalmSpec;
use super::object::{TABLE_SPOT_XY, TABLE_TOP_Z, fmt_list};
use super::{GeomSet, Hand, Scene, SceneError, SceneSource, contact_depth, geom_name};
use crate::math::{Vec3, wxyz};

/// The course's start posture of the Sawyer, joints `right_j0` … `right_j6` \[rad\].
pub const ARM_START: [f64; 7] = [0.0, -0.8, 0.0, 2.0, 0.0, -1.2, 3.2];
/// The floating mount's start: the palm 30 cm above the table's object spot
/// \[m\], yaw, pitch and roll 0 (palm down, fingers along +x).
pub const FLOAT_START: [f64; 6] = [
    TABLE_SPOT_XY[0],
    TABLE_SPOT_XY[1],
    TABLE_TOP_Z + 0.3,
    0.0,
    0.0,
    0.0,
];
/// The floating mount's joints, in chain order: slides x, y, z \[m\], hinges
/// yaw, pitch, roll \[rad\].
pub const FLOAT_JOINTS: [&str; 6] = [
    "float_x",
    "float_y",
    "float_z",
    "float_yaw",
    "float_pitch",
    "float_roll",
];

/// The floating mount's servos: stiffness of the slides \[N/m\] and hinges
/// \[N·m/rad\], their damping \[N·s/m, N·m·s/rad\] and the joints' armature
/// \[kg, kg·m²\], about 1.4 × critical damping with the Allegro; a 0.5 kg object
/// sags the palm by 1 mm.
const SLIDE_SERVO: (f64, f64, f64) = (5000.0, 300.0, 1.0);
/// See [`SLIDE_SERVO`].
const HINGE_SERVO: (f64, f64, f64) = (500.0, 20.0, 0.1);

/// What carries the hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "ArmRepr", into = "ArmRepr")]
pub enum Arm {
    /// Our Sawyer arm on its pedestal (the course's robot).
    #[default]
    Sawyer,
    /// No arm: the palm driven in six degrees of freedom (see the module's doc).
    Floating,
    /// An arm from its description: our fr7, or a user's (a [`DescribedArm`]).
    Described(&'static DescribedArm),
}

/// An [`Arm`] as records and manifests store it: `sawyer`, `floating`, or a
/// described arm whole ([`ArmRecord`]).
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
enum ArmRepr {
    Name(String),
    Described(ArmRecord),
}

impl From<Arm> for ArmRepr {
    fn from(arm: Arm) -> Self {
        match arm {
            Arm::Described(d) => Self::Described(ArmRecord::of(d)),
            _ => Self::Name(arm.name().to_string()),
        }
    }
}

impl TryFrom<ArmRepr> for Arm {
    type Error = String;
    fn try_from(repr: ArmRepr) -> Result<Self, String> {
        match repr {
            ArmRepr::Name(name) => name.parse(),
            ArmRepr::Described(record) => record.arm().map_err(|e| e.to_string()),
        }
    }
}

/// A robot: a hand and what carries it.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The hand's description.
    pub hand: Hand,
    /// What carries it.
    pub arm: Arm,
}

impl Robot {
    /// Our Allegro on our Sawyer, the default robot of every command.
    pub fn allegro() -> Result<Self, SceneError> {
        Ok(Self {
            hand: Hand::allegro()?,
            arm: Arm::Sawyer,
        })
    }
}

/// The arms by name that are not described ones, as `--arm` and records name them.
pub const ARMS: [(&str, Arm); 2] = [("sawyer", Arm::Sawyer), ("floating", Arm::Floating)];

/// Where an arm's base stands: the world pose of the site `arm_mount` the
/// arm's model is attached at, and whether a pedestal stands under it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Base {
    pub pos: [f64; 3],
    pub quat: [f64; 4],
    pub pedestal: bool,
}

impl Arm {
    /// The arm's name (`sawyer`, `floating`, or the description's).
    pub fn name(self) -> &'static str {
        match self {
            Self::Sawyer => "sawyer",
            Self::Floating => "floating",
            Self::Described(d) => d.name(),
        }
    }

    /// The arm a composed scene's source names; `None` for any other source.
    pub fn of_source(source: &SceneSource) -> Option<Self> {
        match source {
            SceneSource::Composed { arm, .. } => Some(*arm),
            _ => None,
        }
    }

    /// The start posture of the arm's joints, in chain order; `None` for a
    /// described arm whose start our IK finds (see [`DescribedArm`]).
    pub fn start(self) -> Option<&'static [f64]> {
        match self {
            Self::Sawyer => Some(&ARM_START),
            Self::Floating => Some(&FLOAT_START),
            Self::Described(d) => d.description().start.as_deref(),
        }
    }

    /// Where the arm's base stands; the floating mount's chain starts at the
    /// world's origin, on no pedestal.
    pub(crate) fn base(self) -> Base {
        match self {
            Self::Sawyer => Base {
                pos: ARM_BASE,
                quat: [1.0, 0.0, 0.0, 0.0],
                pedestal: true,
            },
            Self::Floating => Base {
                pos: [0.0; 3],
                quat: [1.0, 0.0, 0.0, 0.0],
                pedestal: false,
            },
            Self::Described(d) => {
                let description = d.description();
                Base {
                    pos: description.base.pos,
                    quat: description.base_quat(),
                    pedestal: description.base.pedestal,
                }
            }
        }
    }
}

impl std::str::FromStr for Arm {
    type Err = String;
    /// `sawyer`, `floating`, one of our described arms ([`BUILTIN_ARMS`]) or
    /// a description file (`*.toml`); the error lists the valid names.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s.ends_with(".toml") {
            return DescribedArm::read(std::path::Path::new(s)).map_err(|e| e.to_string());
        }
        if let Some(arm) = ARMS.iter().find(|(n, _)| *n == s).map(|(_, a)| *a) {
            return Ok(arm);
        }
        match DescribedArm::builtin(s) {
            Some(arm) => arm.map_err(|e| e.to_string()),
            None => {
                let names = ARMS.iter().map(|(n, _)| *n);
                let valid: Vec<&str> = names.chain(BUILTIN_ARMS.iter().map(|(n, _)| *n)).collect();
                Err(format!(
                    "unknown arm `{s}` (valid: {}, or an arm description FILE.toml)",
                    valid.join(", ")
                ))
            }
        }
    }
}

impl std::fmt::Display for Arm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Deepest overlap \[m\] of the hand with the arm that is allowed at the start.
pub const MAX_MOUNT_OVERLAP: f64 = 0.001;

/// Checks that the hand does not sit inside the arm at the start posture: no
/// contact deeper than [`MAX_MOUNT_OVERLAP`] between a hand geom and a geom of
/// the arm (the robot's geoms outside the hand), as MuJoCo's collision finds
/// them: the hand's root with the arm link it is mounted on and that link's
/// parent are never tested (MuJoCo's parent filter on weld bodies). The
/// error names the two geoms and the depth.
pub(crate) fn check_mount(scene: &Scene) -> Result<(), SceneError> {
    let (model, handles) = (scene.model(), scene.handles());
    let hand = GeomSet::hand(model, handles);
    let arm = GeomSet::robot(model, handles).difference(&hand);
    let data = scene.start_data();
    let overlap = contact_depth(&data, &hand, &arm);
    match overlap
        .deepest
        .filter(|_| overlap.penetration > MAX_MOUNT_OVERLAP)
    {
        None => Ok(()),
        Some([in_hand, in_arm]) => Err(SceneError::Hand {
            hand: scene.hand().name().to_string(),
            reason: format!(
                "at its mount the hand is inside the arm: geoms `{}` and `{}` overlap by {:.1} mm at the start posture (at most {:.0} mm); mount it elsewhere or float it (--arm floating)",
                geom_name(model, in_hand),
                geom_name(model, in_arm),
                overlap.penetration * 1e3,
                MAX_MOUNT_OVERLAP * 1e3
            ),
        }),
    }
}

/// The floating mount's MJCF for `hand` (its model `alone` as `hand_spec`
/// compiles it, its root body `root`): the six-joint chain with its servos and
/// a site `hand_mount` posed so that the hand's palm site sits at the hinges'
/// centre in the top approach's orientation.
pub(crate) fn floating_mount_mjcf(
    hand: &Hand,
    alone: &MjModel,
    root: &str,
) -> Result<String, SceneError> {
    let (pos, quat) = mount_pose(hand, alone, root)?;
    let body = |k: usize, axis: &str| {
        let name = FLOAT_JOINTS[k];
        let (kind, range, (_, _, armature)) = if k < 3 {
            ("slide", 3.0, SLIDE_SERVO)
        } else {
            ("hinge", 2.0 * std::f64::consts::TAU, HINGE_SERVO)
        };
        format!(
            r#"<body name="{name}" gravcomp="1"><inertial pos="0 0 0" mass="0.01" diaginertia="1e-5 1e-5 1e-5"/><joint name="{name}" type="{kind}" axis="{axis}" range="-{range} {range}" armature="{armature}"/>"#
        )
    };
    let chain = [
        body(0, "1 0 0"),
        body(1, "0 1 0"),
        body(2, "0 0 1"),
        body(3, "0 0 1"),
        body(4, "0 1 0"),
        body(5, "1 0 0"),
    ]
    .concat();
    let servos: String = FLOAT_JOINTS
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let (kp, kv, _) = if k < 3 { SLIDE_SERVO } else { HINGE_SERVO };
            format!(r#"<position name="{name}" joint="{name}" kp="{kp}" kv="{kv}"/>"#)
        })
        .collect();
    Ok(format!(
        r#"<mujoco model="floating_mount">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    {chain}<site name="hand_mount" pos="{pos}" quat="{quat}"/>{close}
  </worldbody>
  <actuator>{servos}</actuator>
</mujoco>
"#,
        pos = fmt_list(pos.as_slice()),
        quat = fmt_list(&wxyz(&quat)),
        close = "</body>".repeat(6),
    ))
}

/// The palm site's world orientation R_top in the top approach: its local
/// normal to −z, fingers to +x (the palm's local frame L = (normal, f × n,
/// fingers) goes to (−z, +y, +x): R_top = F Lᵀ).
pub(crate) fn palm_down(palm: &PalmSpec) -> UnitQuaternion<f64> {
    let (n, f) = (palm.normal.vector(), palm.fingers.vector());
    let local = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[n, f.cross(&n), f]));
    let top = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
        -Vec3::z(),
        Vec3::y(),
        Vec3::x(),
    ]));
    UnitQuaternion::from_rotation_matrix(&top)
        * UnitQuaternion::from_rotation_matrix(&local).inverse()
}

/// The pose (position \[m\], orientation) of the hand's root in the mount's
/// last frame: T = (R_top, 0) · T_palm⁻¹, with T_palm the palm site's pose in
/// the root's frame (`model`, the hand compiled alone, at `qpos0`; `root` its
/// root body) and R_top = [`palm_down`].
fn mount_pose(
    hand: &Hand,
    model: &MjModel,
    root: &str,
) -> Result<(Vec3, UnitQuaternion<f64>), SceneError> {
    let (site, root_body) = (
        model.name_to_id(MjtObjBase::mjOBJ_SITE, hand.palm_site()),
        model.name_to_id(MjtObjBase::mjOBJ_BODY, root),
    );
    let (Some(site), Some(root_body)) = (site, root_body) else {
        return Err(SceneError::Hand {
            hand: hand.name().to_string(),
            reason: format!("no palm site `{}` in its model", hand.palm_site()),
        });
    };
    let mut data = MjData::new(model);
    data.forward();
    let rotation = |m: [f64; 9]| {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            Matrix3::from_row_slice(&m),
        ))
    };
    let [w, x, y, z] = data.xquat()[root_body];
    let root_rotation = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
    let root_position = Vec3::from(data.xpos()[root_body]);
    let palm_rotation = root_rotation.inverse() * rotation(data.site_xmat()[site]);
    let palm_position =
        root_rotation.inverse() * (Vec3::from(data.site_xpos()[site]) - root_position);
    let r_top = palm_down(&hand.description().palm);
    let inverse_rotation = palm_rotation.inverse();
    let rotation = r_top * inverse_rotation;
    let position = r_top * (inverse_rotation * -palm_position);
    Ok((position, rotation))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Kinematics, ObjectSpec, Scene};

    #[test]
    fn arms_parse_by_name_and_an_unknown_one_names_the_valid_ones() {
        for (name, arm) in ARMS {
            assert_eq!(name.parse::<Arm>().unwrap(), arm);
            assert_eq!(arm.to_string(), name);
        }
        let e = "franka".parse::<Arm>().unwrap_err();
        assert_eq!(
            e,
            "unknown arm `franka` (valid: sawyer, floating, fr7, or an arm description FILE.toml)"
        );
    }

    /// Every hand of ours floats on the six virtual joints with its palm at
    /// the start's position, palm down and fingers along +x, and nothing of
    /// the Sawyer in the scene.
    #[test]
    fn a_floating_hand_starts_palm_down_at_the_start_pose() {
        let ball = ObjectSpec::builtin("ball").unwrap();
        for hand in [Hand::allegro().unwrap(), Hand::builtin("tri3").unwrap()] {
            let scene = Scene::build_on(&ball, &hand, Arm::Floating).unwrap();
            assert_eq!(scene.arm(), Some(Arm::Floating));
            let h = scene.handles();
            let names: Vec<&str> = h.arm_joints.iter().map(|j| j.name.as_str()).collect();
            assert_eq!(names, FLOAT_JOINTS);
            assert!(h.arm_joints.iter().all(|j| j.actuator.is_some()));
            let m = scene.model();
            assert!(m.name_to_id(MjtObjBase::mjOBJ_BODY, "pedestal").is_none());
            let mut k = Kinematics::new(&scene);
            k.set_qpos(&scene.start().qpos);
            let palm = k.site_position(h.palm);
            let [x, y, z, ..] = FLOAT_START;
            assert!((palm - Vec3::new(x, y, z)).norm() < 1e-9);
            let r = k.site_rotation(h.palm);
            let spec = &hand.description().palm;
            assert!(
                (r * spec.normal.vector() + Vec3::z()).norm() < 1e-9,
                "{}",
                hand.name()
            );
            assert!(
                (r * spec.fingers.vector() - Vec3::x()).norm() < 1e-9,
                "{}",
                hand.name()
            );
        }
    }
}
