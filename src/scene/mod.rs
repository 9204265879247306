//! The scene: the only part of dexgrasp that talks to MuJoCo.
//!
//! A [`Scene`] owns a compiled model (shared, read-only, [`Arc`]), the named
//! [`Handles`] into it, the `start` state and the MJCF text it was compiled from.
//! Simulation state lives apart, in a [`Data`] made by [`Scene::start_data`]:
//! the model is fixed, the data is the state.
//!
//! Scenes come from two places: [`Scene::build`] composes ours (Sawyer +
//! Allegro + table + container + one object), and [`Scene::load`] reads a
//! user's MJCF. Either way a [`Hand`] description says which of the model's
//! sites, geoms, joints and actuators make the hand; our Allegro's is the default.

mod arm;
mod compose;
mod contacts;
mod container;
mod decompose;
mod describe;
mod described_arm;
mod floating_hand;
mod hand;
mod handles;
mod kinematics;
mod logging;
mod mesh;
mod mesh_object;
mod mjcf_object;
mod model_file;
mod object;
mod pairs;
mod procedural;
mod redraw;
mod render;
mod snapshot;
mod state;
mod surface;
mod tessellate;
mod weightless;

use std::path::Path;
use std::sync::{Arc, OnceLock};

use mujoco_rs::prelude::{MjData, MjModel, MjSpec, MjtObjBase};

use crate::math;

pub use arm::{ARM_START, ARMS, Arm, FLOAT_JOINTS, FLOAT_START, Robot};
pub use compose::{
    ALLEGRO_MJCF, ARM_BASE, DEXGRASPBENCH_CONDIM, DEXGRASPBENCH_FRICTION,
    DEXGRASPBENCH_HAND_SOLIMP, DEXGRASPBENCH_HAND_SOLREF, DEXGRASPBENCH_OBJECT_MASS,
    HAND_FREE_JOINT, HAND_MOCAP, HAND_MODELS, SAWYER_MJCF, START_KEY, TRI3_MJCF,
};
pub use contacts::{ContactDepth, GeomSet, ROBOT_OVERLAP_TOLERANCE, contact_depth, geom_name};
pub use container::ContainerSpec;
pub use decompose::{
    CONVEX_RATIO, Decomposition, DecompositionSettings, MAX_COARSENINGS, MAX_PARTS,
    MAX_REFINEMENTS, MAX_RESOLUTION, MIN_RESOLUTION, cache_dir, decompose, decompose_in,
};
pub use describe::{HandDraft, describe_hand};
pub use described_arm::{
    ARM_MODELS, ArmDescription, ArmRecord, BUILTIN_ARMS, BaseSpec, Chain, DescribedArm, FR7_ARM,
    MAX_ARM_BYTES, MAX_BASE, MAX_MOUNT, MOUNT_BODY_SITE, MountSpec, START_ORIENTATION_TOLERANCE,
    START_POSITION_TOLERANCE,
};
pub use floating_hand::FloatingHand;
pub use hand::{
    ALLEGRO_HAND, Axis, BUILTIN_HANDS, CloseSpec, Digit, DigitSpec, Drive, Hand, HandDescription,
    MAX_DIGITS, MAX_HAND_BYTES, MAX_SERVO_KP, MAX_SHIFT, MIN_DIGITS, PALM_BODY_SITE, PalmSpec,
    ServoSpec, TRI3_HAND,
};
pub use handles::{
    ActuatorId, BodyId, CONTAINER, Coupling, GeomId, Handles, JointId, OBJECT, ObjectHandles,
    RobotJoint, SiteId,
};
pub use kinematics::{GeomDistance, Kinematics};
pub use mesh::{TriangleMesh, WELD_TOLERANCE};
pub use mesh_object::{DecompositionReport, ObjectSurface};
pub use model_file::MAX_INCLUDES;
pub use object::{
    BUILTIN_OBJECTS, MAX_EXTENT, MAX_MASS, MAX_POSITION, ObjectSpec, Part, SHAPE_SPECS, Shape,
    TABLE_SPOT_XY, TABLE_TOP_Z, part_name,
};
pub use pairs::{GeomPair, PairKind, collides, hand_pairs};
pub use procedural::{PROCEDURAL_OBJECTS, procedural};
pub use render::{CAMERAS, Image, MAX_PICTURE, Marker, Renderer};
pub use snapshot::{STATE_FORMAT, STATE_VERSION, SimulationState, StateFile};
pub use state::{JointValue, JointValues};
pub use surface::Surface;
pub use tessellate::{BANDS, SEGMENTS};
pub use weightless::weightless;

/// Simulation state of a scene's model.
pub type Data = MjData<Arc<MjModel>>;

/// What went wrong while building, loading, simulating or rendering a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// An object name that is not built in.
    #[error("unknown object `{name}` (valid: {valid})")]
    UnknownObject {
        /// The name given.
        name: String,
        /// The names that exist.
        valid: String,
    },
    /// An object with an invalid size, mass, friction or pose.
    #[error("bad object: {0}")]
    BadObject(String),
    /// MuJoCo could not parse, attach or compile a model.
    #[error("model: {0}")]
    Model(String),
    /// A hand description that does not parse, or does not fit the model.
    #[error("hand `{hand}`: {reason}")]
    Hand {
        /// The description's name (or file, when it does not parse).
        hand: String,
        /// What is wrong, naming the valid choices.
        reason: String,
    },
    /// An arm description that does not parse, or does not fit its model.
    #[error("arm `{arm}`: {reason}")]
    Arm {
        /// The description's name (or file, when it does not parse).
        arm: String,
        /// What is wrong, naming the valid choices.
        reason: String,
    },
    /// A model whose arm does not have the expected number of joints.
    #[error(
        "expected {expected} arm joints on the chain to the hand's root, found {found} ({joints})"
    )]
    ArmJoints {
        /// How many the posture has.
        expected: usize,
        /// How many the model has.
        found: usize,
        /// Their names, comma-separated.
        joints: String,
    },
    /// A joint-values file that does not fit the model.
    #[error("joint values: {0}")]
    JointValues(String),
    /// Offscreen rendering failed (for instance, no EGL).
    #[error("rendering: {0}")]
    Render(String),
    /// A camera name the model does not have.
    #[error("unknown camera `{name}` (valid: {valid})")]
    UnknownCamera {
        /// The name given.
        name: String,
        /// The cameras of the model.
        valid: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// An input file that is too large, a folder, or unreadable.
    #[error(transparent)]
    File(#[from] crate::files::FileError),
    /// A loaded model's timestep outside the range dexgrasp simulates.
    #[error("{path}: timestep = {value} s is outside [{min}, {max}] s")]
    BadTimestep {
        /// The model file.
        path: String,
        /// `opt.timestep` as compiled.
        value: f64,
        /// [`MIN_TIMESTEP`].
        min: f64,
        /// [`MAX_TIMESTEP`].
        max: f64,
    },
    /// A broken internal invariant (a bug, reported rather than panicking).
    #[error("internal error: {0}")]
    Internal(&'static str),
}

/// Smallest timestep of a loaded model \[s\] (smaller ones would take too many steps to
/// simulate a grasp; ours is 0.004 s).
pub const MIN_TIMESTEP: f64 = 1e-4;
/// Largest timestep of a loaded model \[s\].
pub const MAX_TIMESTEP: f64 = 0.05;

/// The state a scene starts in: joint positions and the servo targets that hold them.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// `qpos` (size `nq`).
    pub qpos: Vec<f64>,
    /// `ctrl` (size `nu`): each joint servo's target equals its joint's start position.
    pub ctrl: Vec<f64>,
}

impl Start {
    /// Arm at `arm`, hand open (every hand joint at 0, clamped to its range), object
    /// at its spec's pose.
    fn posture(
        model: &MjModel,
        handles: &Handles,
        arm: &[f64],
        object: &ObjectSpec,
    ) -> Result<Self, SceneError> {
        if handles.arm_joints.len() != arm.len() {
            let names: Vec<&str> = handles.arm_joints.iter().map(|j| j.name.as_str()).collect();
            return Err(SceneError::ArmJoints {
                expected: arm.len(),
                found: handles.arm_joints.len(),
                joints: names.join(", "),
            });
        }
        let mut qpos = model.qpos0().to_vec();
        for (joint, value) in handles.arm_joints.iter().zip(arm) {
            qpos[joint.qpos_adr] = value.clamp(joint.range.0, joint.range.1);
        }
        for joint in &handles.hand_joints {
            qpos[joint.qpos_adr] = 0.0f64.clamp(joint.range.0, joint.range.1);
        }
        if let Some(o) = &handles.object {
            qpos[o.qpos_adr..o.qpos_adr + 7].copy_from_slice(&object.free_joint_qpos());
        }
        Ok(Self::holding(model, handles, qpos))
    }

    /// The start with the given `qpos`, and servo targets equal to the joints' positions.
    fn holding(model: &MjModel, handles: &Handles, qpos: Vec<f64>) -> Self {
        let mut ctrl = vec![0.0; model.ffi().nu as usize];
        for joint in handles.robot_joints() {
            if let Some(a) = joint.actuator {
                ctrl[a.0] = qpos[joint.qpos_adr];
            }
        }
        Self { qpos, ctrl }
    }

    /// The model's keyframe `start`, or else `qpos0` held by the servos.
    fn of_model(model: &MjModel, handles: &Handles) -> Self {
        let (nq, nu) = (model.ffi().nq as usize, model.ffi().nu as usize);
        match model.name_to_id(MjtObjBase::mjOBJ_KEY, START_KEY) {
            Some(k) => Self {
                qpos: model.key_qpos()[k * nq..(k + 1) * nq].to_vec(),
                ctrl: model.key_ctrl()[k * nu..(k + 1) * nu].to_vec(),
            },
            None => Self::holding(model, handles, model.qpos0().to_vec()),
        }
    }
}

/// A compiled scene with its handles, start state and MJCF.
#[derive(Debug, Clone)]
pub struct Scene {
    model: Arc<MjModel>,
    handles: Handles,
    hand: Hand,
    start: Start,
    /// The MJCF text; a [`Scene::redrawn`] scene composes it when first asked.
    mjcf: OnceLock<String>,
    object: Option<ObjectSpec>,
    container: Option<ContainerSpec>,
    source: SceneSource,
}

/// Where a scene's model came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SceneSource {
    /// Composed by [`Scene::build_on`]: the arm and our hand model (by name)
    /// with the table, the container and the object.
    Composed {
        /// What carries the hand: `sawyer`, `floating`, or a described arm
        /// whole ([`ArmRecord`]).
        arm: Arm,
        /// The hand model (`allegro_right`, `tri3`).
        hand: String,
    },
    /// Composed by [`Scene::floating`]: our hand model (by name) alone, its root
    /// welded to a mocap body, and the object, in DexGraspBench's settings.
    Floating {
        /// The hand model (`allegro_right`, `tri3`).
        hand: String,
    },
    /// Loaded by [`Scene::load`] from this MJCF file (absolute path).
    Mjcf {
        /// The file.
        path: String,
    },
}

impl Scene {
    /// Composes our scene: the Sawyer with the Allegro hand on its pedestal, the
    /// table, the default container and `object`.
    pub fn build(object: &ObjectSpec) -> Result<Self, SceneError> {
        Self::build_with(object, &Hand::allegro()?)
    }

    /// [`Scene::build`] with the hand model that `hand` names (`model`: our
    /// Allegro or our three-digit hand), its names checked against it.
    pub fn build_with(object: &ObjectSpec, hand: &Hand) -> Result<Self, SceneError> {
        Self::build_on(object, hand, Arm::Sawyer)
    }

    /// [`Scene::build_with`] with the hand carried by `arm`: our Sawyer, the
    /// floating mount ([`Arm::Floating`]: six servoed virtual joints, no arm),
    /// or a described arm ([`DescribedArm`]: checked on its own model, its
    /// start found by IK unless it gives one); the same table, container and
    /// object. The hand must not sit inside the arm at the start.
    pub fn build_on(object: &ObjectSpec, hand: &Hand, arm: Arm) -> Result<Self, SceneError> {
        logging::route_mujoco_messages();
        let container = ContainerSpec::default();
        let compose_at = |start: &[f64]| -> Result<Self, SceneError> {
            let composed = compose::compose(object, &container, hand, arm, start)?;
            let source = SceneSource::Composed {
                arm,
                hand: hand.description().model.clone().unwrap_or_default(),
            };
            let container = Some(container.clone());
            Ok(Self::of_composed(
                composed,
                hand,
                object.clone(),
                container,
                source,
            ))
        };
        let scene = match (arm.start(), arm) {
            (Some(start), _) => compose_at(start)?,
            (None, Arm::Described(d)) => compose_at(&d.start(hand, compose_at)?)?,
            (None, _) => return Err(SceneError::Internal("only a described arm has no start")),
        };
        arm::check_mount(&scene)?;
        Ok(scene)
    }

    /// The arm's joints at the start, in chain order.
    pub(crate) fn arm_start(&self) -> Vec<f64> {
        let h = &self.handles;
        h.arm_joints
            .iter()
            .map(|j| self.start.qpos[j.qpos_adr])
            .collect()
    }

    /// The scene of a composition of ours.
    fn of_composed(
        composed: compose::Composed,
        hand: &Hand,
        object: ObjectSpec,
        container: Option<ContainerSpec>,
        source: SceneSource,
    ) -> Self {
        Self {
            model: Arc::new(composed.model),
            handles: composed.handles,
            hand: hand.clone(),
            start: composed.start,
            mjcf: OnceLock::from(composed.mjcf),
            object: Some(object),
            container,
            source,
        }
    }

    /// Composes DexGraspBench's floating-hand scene: the Allegro hand alone (no
    /// arm, no table), its root body on a free joint at `hand_root_pose`
    /// (x, y, z \[m\], qw, qx, qy, qz, world frame) and softly welded to a mocap
    /// body [`HAND_MOCAP`] there, so the root holds its pose while the fingers
    /// close; and `object` at its pose with its mass set to
    /// [`DEXGRASPBENCH_OBJECT_MASS`] (0.1 kg). DexGraspBench's simulation
    /// settings throughout: timestep 0.004 s, implicitfast, elliptic cones,
    /// impratio 10, 2 no-slip iterations, gravity disabled; friction (0.6,
    /// 0.02) and condim 4 on every geom; hand geoms solref (0.005, 1) and
    /// solimp (0.5, 0.99, 10⁻⁴). The handles have the palm, fingertips and hand
    /// joints, no arm joints, no container and no table.
    ///
    /// # Errors
    /// [`SceneError::BadObject`] for a bad object or a non-finite or zero
    /// quaternion, [`SceneError::Model`] when MuJoCo rejects the composition.
    pub fn floating(object: &ObjectSpec, hand_root_pose: &[f64; 7]) -> Result<Self, SceneError> {
        Self::floating_with(object, hand_root_pose, &Hand::allegro()?)
    }

    /// [`Scene::floating`] with the hand model that `hand` names.
    pub fn floating_with(
        object: &ObjectSpec,
        hand_root_pose: &[f64; 7],
        hand: &Hand,
    ) -> Result<Self, SceneError> {
        logging::route_mujoco_messages();
        let [x, y, z, qw, qx, qy, qz] = *hand_root_pose;
        let quaternion = [qw, qx, qy, qz];
        let unit = (hand_root_pose.iter().all(|v| v.is_finite()))
            .then(|| math::unit_quaternion(quaternion))
            .flatten()
            .ok_or_else(|| {
                SceneError::BadObject(format!(
                    "hand root pose must be finite with a non-zero quaternion, got {hand_root_pose:?}"
                ))
            })?;
        let [qw, qx, qy, qz] = math::wxyz(&unit);
        let object = object.clone().with_mass(DEXGRASPBENCH_OBJECT_MASS)?;
        let composed = compose::compose_floating(&object, &[x, y, z, qw, qx, qy, qz], hand)?;
        let source = SceneSource::Floating {
            hand: hand.description().model.clone().unwrap_or_default(),
        };
        Ok(Self::of_composed(composed, hand, object, None, source))
    }

    /// Loads a user's scene from an MJCF file whose hand is our Allegro's
    /// ([`Scene::load_with`] and [`Hand::allegro`]).
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        Self::load_with(path, &Hand::allegro()?)
    }

    /// Loads a user's scene from an MJCF file, its hand described by `hand`
    /// (its includes and assets taken from the file's folder); the start state
    /// is its keyframe `start` if it has one, else `qpos0`. A
    /// `container` body as dexgrasp exports it becomes the scene's
    /// [`Scene::container`].
    ///
    /// # Errors
    /// [`SceneError::File`] for a file (with its includes) over
    /// [`MAX_MODEL_BYTES`](crate::files::MAX_MODEL_BYTES) (64 MiB), a folder or a FIFO, [`SceneError::Model`] when MuJoCo rejects it,
    /// [`SceneError::BadTimestep`] for a timestep outside [[`MIN_TIMESTEP`],
    /// [`MAX_TIMESTEP`]], [`SceneError::Hand`] when the hand does not fit it.
    pub fn load_with(path: &Path, hand: &Hand) -> Result<Self, SceneError> {
        logging::route_mujoco_messages();
        let file = model_file::checked_model_file(path, "model file")?;
        let mut spec = MjSpec::from_xml(&file).map_err(|e| {
            SceneError::Model(format!("{}: {}", path.display(), one_line(&e.to_string())))
        })?;
        hand.prepare(&mut spec)?;
        let model = compose::compile(&mut spec)?;
        let timestep = model.opt().timestep;
        if !(MIN_TIMESTEP..=MAX_TIMESTEP).contains(&timestep) {
            return Err(SceneError::BadTimestep {
                path: path.display().to_string(),
                value: timestep,
                min: MIN_TIMESTEP,
                max: MAX_TIMESTEP,
            });
        }
        let handles = Handles::resolve(&model, hand)?;
        let start = Start::of_model(&model, &handles);
        let mjcf = compose::save_mjcf(&spec)?;
        Ok(Self {
            container: ContainerSpec::from_model(&model),
            model: Arc::new(model),
            handles,
            hand: hand.clone(),
            start,
            mjcf: OnceLock::from(mjcf),
            object: None,
            source: SceneSource::Mjcf {
                path: std::fs::canonicalize(path)
                    .unwrap_or_else(|_| path.to_path_buf())
                    .display()
                    .to_string(),
            },
        })
    }

    /// Where the model came from.
    pub fn source(&self) -> &SceneSource {
        &self.source
    }

    /// What carries the hand in a composed scene; `None` for the other sources.
    pub fn arm(&self) -> Option<Arm> {
        Arm::of_source(&self.source)
    }

    /// The composed scene of `robot` with `object` ([`Scene::build_on`]).
    pub fn of_robot(object: &ObjectSpec, robot: &Robot) -> Result<Self, SceneError> {
        Self::build_on(object, &robot.hand, robot.arm)
    }

    /// The compiled model.
    pub fn model(&self) -> &Arc<MjModel> {
        &self.model
    }

    /// [`fnv1a64`](crate::math::fnv1a64) of the compiled model as MuJoCo
    /// saves it (MJB, `mj_saveModel`) with its asset file paths blanked, 16
    /// hex digits: the same for the same scene wherever its files lie,
    /// different when a model file's content, an object or dexgrasp's own
    /// models changed. `None` when MuJoCo cannot save it.
    pub fn model_hash(&self) -> Option<String> {
        let mut model = MjModel::clone(&self.model);
        // SAFETY: a copy we own, only saved and then freed. With `npaths` 0
        // `mj_saveModel` and `mj_sizeModel` leave the paths out, and `nbuffer`
        // (which counts them) is not used by either; freeing the copy frees
        // its one `buffer` whatever the sizes say.
        unsafe {
            let m = model.ffi_mut();
            m.npaths = 0;
            m.nbuffer = 0;
        }
        let mut buffer = vec![0u8; model.size()];
        model.save_to_buffer(&mut buffer).ok()?;
        Some(format!("{:016x}", crate::math::fnv1a64(&buffer)))
    }

    /// The named handles.
    pub fn handles(&self) -> &Handles {
        &self.handles
    }

    /// The hand's description.
    pub fn hand(&self) -> &Hand {
        &self.hand
    }

    /// Each digit's contact site and its name, in the description's order.
    pub fn digit_sites(&self) -> Vec<(SiteId, &str)> {
        let specs = &self.hand.description().digits;
        let digits = &self.handles.digits;
        digits
            .iter()
            .zip(specs)
            .map(|(d, s)| (d.site, s.site.as_str()))
            .collect()
    }

    /// The start state.
    pub fn start(&self) -> &Start {
        &self.start
    }

    /// The object spec, for scenes that [`Scene::build`] composed.
    pub fn object(&self) -> Option<&ObjectSpec> {
        self.object.as_ref()
    }

    /// The container spec: the default one for scenes that [`Scene::build`]
    /// composed, and for loaded scenes the one read back from a `container` body
    /// as dexgrasp writes it (an exported scene), else `None`.
    pub fn container(&self) -> Option<&ContainerSpec> {
        self.container.as_ref()
    }

    /// The scene as self-contained MJCF text (with the `start` keyframe).
    pub fn mjcf(&self) -> &str {
        self.mjcf.get_or_init(|| self.composed_mjcf())
    }

    /// Writes [`Scene::mjcf`] to `path`, atomically ([`crate::files::write_atomic`]).
    pub fn export(&self, path: &Path) -> Result<(), SceneError> {
        Ok(crate::files::write_atomic(path, |w| {
            w.write_all(self.mjcf().as_bytes())
        })?)
    }

    /// New simulation data in the start state (`qpos`, `ctrl`), with positions,
    /// velocities and contacts computed (`mj_forward`).
    pub fn start_data(&self) -> Data {
        let mut data = MjData::new(self.model.clone());
        self.reset(&mut data, &self.start.qpos);
        data
    }

    /// Puts `data` at rest at `qpos`, servos holding the start targets, and runs `mj_forward`.
    pub fn reset(&self, data: &mut Data, qpos: &[f64]) {
        data.reset();
        data.qpos_mut().copy_from_slice(qpos);
        data.ctrl_mut().copy_from_slice(&self.start.ctrl);
        data.forward();
    }

    /// The site with this name.
    pub fn site(&self, name: &str) -> Option<SiteId> {
        self.model
            .name_to_id(MjtObjBase::mjOBJ_SITE, name)
            .map(SiteId)
    }

    /// The names of the model's sites.
    pub fn site_names(&self) -> Vec<String> {
        self.names(MjtObjBase::mjOBJ_SITE, self.model.ffi().nsite as usize)
    }

    fn names(&self, kind: MjtObjBase, count: usize) -> Vec<String> {
        (0..count)
            .filter_map(|i| self.model.id_to_name(kind, i))
            .map(str::to_string)
            .collect()
    }

    /// The names of the model's cameras.
    pub fn camera_names(&self) -> Vec<String> {
        self.names(MjtObjBase::mjOBJ_CAMERA, self.model.ffi().ncam as usize)
    }
}

/// The first line of a (possibly multi-line) MuJoCo message.
/// The 1-based line of `text` on which a TOML error's `span` starts (0 when
/// it has none).
pub(crate) fn toml_line(text: &str, span: Option<std::ops::Range<usize>>) -> usize {
    span.map_or(0, |s| {
        1 + text[..s.start.min(text.len())]
            .bytes()
            .filter(|&b| b == b'\n')
            .count()
    })
}

/// What a model's world holds besides one root body, for errors: "2 bodies and
/// 1 geom" (the bodies directly in the world, and the world's own geoms).
pub(crate) fn world_contents(model: &MjModel) -> String {
    let bodies = (1..model.ffi().nbody as usize)
        .filter(|&b| model.body_parentid()[b] == 0)
        .count();
    let geoms = model.body_geomnum()[0] as usize;
    use crate::files::counted;
    format!(
        "{} and {}",
        counted(bodies, "body", "bodies"),
        counted(geoms, "geom", "geoms")
    )
}

pub(crate) fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball_scene() -> Scene {
        Scene::build(&ObjectSpec::builtin("ball").unwrap()).expect("scene builds")
    }

    #[test]
    fn composed_scene_has_the_robot_and_its_sites() {
        let scene = ball_scene();
        let h = scene.handles();
        assert_eq!(h.arm_joints.len(), 7);
        assert_eq!(h.hand_joints.len(), 16);
        assert!(
            h.robot_joints()
                .all(|j| j.actuator.is_some() && j.range.0 < j.range.1)
        );
        assert_eq!(h.digits.len(), 4);
        assert!(
            h.digits
                .iter()
                .all(|d| d.geoms.len() == 1 && d.joints.len() == 4)
        );
        assert!(h.object.is_some());
        assert!(h.container.is_some());
        assert_eq!(h.arm_joints[0].name, "right_j0");
        assert!(h.joint_by_name("th_j0").is_some());
    }

    #[test]
    fn start_state_holds_the_course_posture() {
        let scene = ball_scene();
        let h = scene.handles();
        let start = scene.start();
        for (joint, want) in h.arm_joints.iter().zip(ARM_START) {
            assert_eq!(start.qpos[joint.qpos_adr], want);
            assert_eq!(start.ctrl[joint.actuator.unwrap().0], want);
        }
        let o = h.object.as_ref().unwrap();
        let p = &start.qpos[o.qpos_adr..o.qpos_adr + 3];
        assert!((p[0] - 1.0).abs() + (p[1] + 0.2).abs() + (p[2] - 0.95).abs() < 1e-12);
    }

    #[test]
    fn floating_scene_has_dexgraspbenchs_settings_and_the_weld() {
        use mujoco_rs::prelude::{MjtCone, MjtDisableBit, MjtEq, MjtIntegrator, MjtJoint};
        let root = [0.9, -0.2, 1.05, 0.5, 0.5, -0.5, 0.5];
        let ball = ObjectSpec::builtin("ball").unwrap().with_mass(0.3).unwrap();
        let scene = Scene::floating(&ball, &root).unwrap();
        let (m, h) = (scene.model(), scene.handles());
        let opt = m.opt();
        assert_eq!(opt.timestep, 0.004);
        assert_eq!(opt.integrator, MjtIntegrator::mjINT_IMPLICITFAST as i32);
        assert_eq!(opt.cone, MjtCone::mjCONE_ELLIPTIC as i32);
        assert_eq!((opt.impratio, opt.noslip_iterations), (10.0, 2));
        assert_ne!(opt.disableflags & MjtDisableBit::mjDSBL_GRAVITY as i32, 0);
        assert!(h.arm_joints.is_empty() && h.container.is_none() && h.table.is_none());
        assert_eq!(h.hand_joints.len(), 16);
        assert_eq!(h.digits.len(), 4);
        // The hand's root is on a free joint, welded to the mocap body.
        let root_body = h.hand_root.0;
        let joint = m.body_jntadr()[root_body] as usize;
        assert_eq!(m.jnt_type()[joint], MjtJoint::mjJNT_FREE);
        assert_eq!(m.ffi().neq, 1);
        assert_eq!(m.eq_type()[0], MjtEq::mjEQ_WELD);
        let mocap = m.name_to_id(MjtObjBase::mjOBJ_BODY, HAND_MOCAP).unwrap();
        assert_eq!(m.body_mocapid()[mocap], 0);
        let ends = [m.eq_obj1id()[0] as usize, m.eq_obj2id()[0] as usize];
        assert_eq!(ends, [mocap, root_body]);
        assert_eq!(&m.eq_solref()[0][..2], &[0.02, 1.0]);
        // The object weighs 0.1 kg; every geom has DexGraspBench's contact.
        let o = h.object.as_ref().unwrap();
        assert!((m.body_mass()[o.body.0] - DEXGRASPBENCH_OBJECT_MASS).abs() < 1e-12);
        assert_eq!(scene.object().unwrap().mass, DEXGRASPBENCH_OBJECT_MASS);
        for g in 0..m.ffi().ngeom as usize {
            assert_eq!(&m.geom_friction()[g][..2], &DEXGRASPBENCH_FRICTION);
            assert_eq!(m.geom_condim()[g], DEXGRASPBENCH_CONDIM);
        }
        for g in &h.hand_geoms {
            assert_eq!(&m.geom_solref()[g.0][..2], &DEXGRASPBENCH_HAND_SOLREF);
            assert_eq!(&m.geom_solimp()[g.0][..3], &DEXGRASPBENCH_HAND_SOLIMP);
        }
        assert_eq!(m.geom_priority()[o.geoms[0].0], 0);
        // The start holds the hand open at the root pose, the object at its pose.
        let data = scene.start_data();
        let p = data.xpos()[root_body];
        assert!((0..3).all(|k| (p[k] - root[k]).abs() < 1e-12), "{p:?}");
        let q = data.xquat()[root_body];
        assert!((0..4).all(|k| (q[k] - root[3 + k]).abs() < 1e-9), "{q:?}");
        assert!((data.xpos()[o.body.0][2] - 0.95).abs() < 1e-12);
        assert!(Scene::floating(&ball, &[0.0; 7]).is_err());
    }

    #[test]
    fn cube_scene_builds_too() {
        let scene = Scene::build(&ObjectSpec::builtin("cube").unwrap()).unwrap();
        let data = scene.start_data();
        let o = scene.handles().object.as_ref().unwrap();
        assert!((data.xpos()[o.body.0][2] - 0.94).abs() < 1e-9);
    }

    #[test]
    fn exported_mjcf_loads_with_the_same_layout() {
        let scene = ball_scene();
        let dir = std::env::temp_dir().join(format!("dexgrasp-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("scene.xml");
        scene.export(&path).unwrap();
        let again = Scene::load(&path).expect("exported scene loads");
        let (a, b) = (scene.model().ffi(), again.model().ffi());
        assert_eq!(
            (a.nq, a.nv, a.nu, a.nsite, a.njnt),
            (b.nq, b.nv, b.nu, b.nsite, b.njnt)
        );
        let max_diff = |a: &[f64], b: &[f64]| {
            assert_eq!(a.len(), b.len());
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        assert!(
            max_diff(&scene.start().qpos, &again.start().qpos) < 1e-9,
            "start qpos survives export"
        );
        assert!(
            max_diff(&scene.start().ctrl, &again.start().ctrl) < 1e-9,
            "start ctrl survives export"
        );
        let (c, d) = (scene.container().unwrap(), again.container().unwrap());
        let fields = |c: &ContainerSpec| {
            [
                c.center_xy[0],
                c.center_xy[1],
                c.inner_half,
                c.wall,
                c.height,
            ]
        };
        assert!(
            max_diff(&fields(c), &fields(d)) < 1e-12,
            "the container survives export: {d:?}"
        );
        let (da, db) = (scene.start_data(), again.start_data());
        for s in 0..a.nsite as usize {
            let d: f64 = (0..3)
                .map(|i| (da.site_xpos()[s][i] - db.site_xpos()[s][i]).abs())
                .sum();
            assert!(d < 1e-6, "site {s} moved by {d} m on export");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_model_without_the_sites_is_rejected_with_their_names() {
        let dir = std::env::temp_dir().join(format!("dexgrasp-nosite-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.xml");
        std::fs::write(&path, r#"<mujoco><worldbody><body><site name="palm"/><geom size="0.1"/></body></worldbody></mujoco>"#).unwrap();
        let err = Scene::load(&path).unwrap_err().to_string();
        assert!(
            err.starts_with(
                "hand `allegro_right`: digit `ff`: no site `ff_tip` in the model (valid: palm)"
            ),
            "{err}"
        );
        std::fs::write(&path, "<mujoco><worldbody>").unwrap();
        let err = Scene::load(&path).unwrap_err().to_string();
        assert!(err.starts_with("model:") && !err.contains('\n'), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_hand_that_does_not_fit_the_model_is_one_line_naming_the_choices() {
        let ball = ObjectSpec::builtin("ball").unwrap();
        let cases = [
            (
                "\"ff_tip_geom\"",
                "\"ff_nail\"",
                "digit `ff`: no geom `ff_nail` in the model (valid: ",
            ),
            (
                "\"mf_j2\"",
                "\"mf_j9\"",
                "digit `mf`: `mf_j9` is not a hinge or slide joint of the hand (valid: ff_j0, ",
            ),
            (
                "site = \"palm\"",
                "site = \"wrist\"",
                "palm: no site `wrist` in the model (valid: ",
            ),
            (
                "th_j3 = 0.1",
                "th_j3x = 0.1",
                "squeeze: no actuator `th_j3x` in the model (valid: ",
            ),
            (
                "th_j1 = 0.3",
                "right_j1 = 0.3",
                "open: `right_j1` is not a hinge or slide joint of the hand",
            ),
            (
                "th_j1 = 0.3",
                "th_j1 = 5.0",
                "open.th_j1 = 5 is outside the joint's range [",
            ),
            (
                "drive = \"position\"",
                "drive = \"position\"\n[other]",
                "unknown field `other`",
            ),
        ];
        for (from, to, expected) in cases {
            let text = ALLEGRO_HAND.replacen(from, to, 1);
            let e = Hand::parse(&text, "bad.toml")
                .and_then(|hand| Scene::build_with(&ball, &hand))
                .unwrap_err()
                .to_string();
            assert!(e.contains(expected) && !e.contains('\n'), "{expected}: {e}");
        }
        let touch =
            ALLEGRO_HAND.replacen("\n[palm]", "touch = [\"ff_distal\", \"table\"]\n[palm]", 1);
        let touch = Hand::parse(&touch, "touch.toml").unwrap();
        let e = Scene::build_with(&ball, &touch).unwrap_err().to_string();
        assert!(
            e.contains("touch: body `table` is not a link of the hand"),
            "{e}"
        );
    }

    #[test]
    fn a_palm_given_as_a_body_gets_a_site_at_its_origin() {
        let text = ALLEGRO_HAND.replacen("site = \"palm\"", "body = \"palm\"", 1);
        let hand = Hand::parse(&text, "body.toml").unwrap();
        let scene = Scene::build_with(&ObjectSpec::builtin("ball").unwrap(), &hand).unwrap();
        let site = scene.site(PALM_BODY_SITE).unwrap();
        assert_eq!(scene.handles().palm, site);
        let (m, h) = (scene.model(), scene.handles());
        assert_eq!(m.site_bodyid()[site.0] as usize, h.hand_root.0);
    }

    #[test]
    fn our_three_digit_hand_composes_on_the_arm_and_floats() {
        let ball = ObjectSpec::builtin("ball").unwrap();
        let tri = Hand::builtin("tri3").unwrap();
        let scene = Scene::build_with(&ball, &tri).unwrap();
        let h = scene.handles();
        assert_eq!(
            (h.arm_joints.len(), h.hand_joints.len(), h.digits.len()),
            (7, 8, 3)
        );
        assert_eq!(h.digits.iter().filter(|d| d.opposes).count(), 1);
        let hand = |s: &SceneSource| match s {
            SceneSource::Composed { hand, .. } | SceneSource::Floating { hand } => hand.clone(),
            SceneSource::Mjcf { .. } => String::new(),
        };
        assert_eq!(hand(scene.source()), "tri3");
        let root = [0.9, -0.2, 1.05, 0.5, 0.5, -0.5, 0.5];
        let floating = Scene::floating_with(&ball, &root, &tri).unwrap();
        let (m, fh) = (floating.model(), floating.handles());
        assert_eq!(
            m.id_to_name(MjtObjBase::mjOBJ_BODY, fh.hand_root.0),
            Some("tri_palm")
        );
        assert_eq!(hand(floating.source()), "tri3");
        // A description naming none of our models composes on nothing.
        let text = TRI3_HAND.replace("model = \"tri3\"\n", "");
        let e = Scene::build_with(&ball, &Hand::parse(&text, "x").unwrap()).unwrap_err();
        assert!(
            e.to_string()
                .contains("(valid: allegro_right, tri3, penta5)"),
            "{e}"
        );
    }
}
