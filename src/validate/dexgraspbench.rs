//! DexGraspBench's disturbance test ("fc", its `fc_mocap.py`) as it specifies
//! it, in its floating-hand scene ([`Scene::floating`]); ours is
//! [`super::DisturbanceReport`], and `docs/method.md` tables how they differ.

use serde::{Deserialize, Serialize};

use super::ValidationError;
use super::grasp::Grasp;
use super::lift::object_rotation;
use super::servos::{Servos, configuration};
use super::simulate::step_checked;
use super::timeline::steps_of;
use crate::math::Vec3;
use crate::scene::{Data, GeomSet, ObjectHandles, Scene, SceneSource, contact_depth};

/// The push directions (world frame), in DexGraspBench's order.
const DIRECTIONS: [(&str, [f64; 3]); 6] = [
    ("-x", [-1.0, 0.0, 0.0]),
    ("+x", [1.0, 0.0, 0.0]),
    ("-y", [0.0, -1.0, 0.0]),
    ("+y", [0.0, 1.0, 0.0]),
    ("-z", [0.0, 0.0, -1.0]),
    ("+z", [0.0, 0.0, 1.0]),
];

/// Duration of the close (pre-grasp → grasp) and of the squeeze (grasp →
/// squeeze) \[s\].
pub const DEXGRASPBENCH_STAGE_SECONDS: f64 = 0.4;
/// The servo targets move in this many equal steps per stage, each held for
/// [`DEXGRASPBENCH_STAGE_SECONDS`] / [`DEXGRASPBENCH_STAGE_STEPS`] (10 steps of 40 ms).
pub const DEXGRASPBENCH_STAGE_STEPS: usize = 10;
/// The push force per kilogram of object \[N/kg\]: F = 10·m.
pub const DEXGRASPBENCH_FORCE_PER_KG: f64 = 10.0;
/// Duration of each push \[s\].
pub const DEXGRASPBENCH_PUSH_SECONDS: f64 = 2.0;
/// The object's pose is checked every this long during a push \[s\].
pub const DEXGRASPBENCH_CHECK_SECONDS: f64 = 0.2;
/// A push fails once the object's centre is this far from its pose before the
/// close \[m\].
pub const DEXGRASPBENCH_MAX_DISPLACEMENT: f64 = 0.05;
/// A push fails once the object has turned this much from its pose before the
/// close \[rad\] (15°).
pub const DEXGRASPBENCH_MAX_ANGLE: f64 = 15.0 * std::f64::consts::PI / 180.0;
/// A pre-grasp with hand–object or hand–hand penetration above this fails
/// outright \[m\].
pub const DEXGRASPBENCH_MAX_PENETRATION: f64 = 0.01;

/// One push of DexGraspBench's test, as of its last check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DexGraspBenchPush {
    /// `-x`, `+x`, `-y`, `+y`, `-z` or `+z` (world frame).
    pub direction: String,
    /// Distance of the object's centre from its pose before the close \[m\].
    pub displacement: f64,
    /// Rotation of the object from its pose before the close \[rad\].
    pub angle: f64,
    /// Displacement under [`DEXGRASPBENCH_MAX_DISPLACEMENT`] and angle under [`DEXGRASPBENCH_MAX_ANGLE`].
    pub passed: bool,
    /// Time pushed until the last check \[s\]: [`DEXGRASPBENCH_PUSH_SECONDS`], or less
    /// when a check failed.
    pub seconds: f64,
}

/// Why a grasp failed DexGraspBench's test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum DexGraspBenchFailure {
    /// The hand at the pre-grasp penetrates the object or itself by more than
    /// [`DEXGRASPBENCH_MAX_PENETRATION`]; nothing was simulated.
    Penetration {
        /// Deepest hand–object penetration \[m\].
        hand_object: f64,
        /// Deepest hand–hand penetration \[m\].
        hand_hand: f64,
        /// The limit \[m\].
        limit: f64,
    },
    /// A push moved or turned the object past a limit.
    Pushed {
        /// The push's direction.
        direction: String,
        /// Displacement at the failing check \[m\].
        displacement: f64,
        /// Rotation at the failing check \[rad\].
        angle: f64,
    },
}

impl std::fmt::Display for DexGraspBenchFailure {
    /// One line, lengths in mm and angles in degrees.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DexGraspBenchFailure::Penetration {
                hand_object,
                hand_hand,
                limit,
            } => write!(
                f,
                "the pre-grasp penetrates by {:.1} mm (hand–object) and {:.1} mm (hand–hand), limit {:.0} mm",
                hand_object * 1e3,
                hand_hand * 1e3,
                limit * 1e3
            ),
            DexGraspBenchFailure::Pushed {
                direction,
                displacement,
                angle,
            } => write!(
                f,
                "the {direction} push moved the object {:.0} mm and {:.0}° from its pose before the close",
                displacement * 1e3,
                angle.to_degrees()
            ),
        }
    }
}

/// What DexGraspBench's test found; every number in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DexGraspBenchReport {
    /// No penetration over the limit and every push passed.
    pub success: bool,
    /// The first failure.
    pub failure: Option<DexGraspBenchFailure>,
    /// Deepest hand–object penetration at the pre-grasp \[m\].
    pub hand_object_penetration: f64,
    /// Deepest hand–hand penetration at the pre-grasp \[m\].
    pub hand_hand_penetration: f64,
    /// The push force F = 10·m \[N\].
    pub force: f64,
    /// The pushes run, in order, up to and including the first that failed.
    pub pushes: Vec<DexGraspBenchPush>,
    /// Simulated time over all resets \[s\].
    pub simulated_seconds: f64,
}

/// Runs DexGraspBench's disturbance test on `grasp` in `scene`, a floating
/// scene ([`Scene::floating`], the hand root at the grasp's pose). `grasp.arm`
/// must be empty; its pre-grasp is [`Grasp::open_shape`], its squeeze
/// [`Grasp::squeeze_targets`] (the hand's squeeze when it has none).
///
/// A pre-grasp penetration over [`DEXGRASPBENCH_MAX_PENETRATION`] fails outright;
/// then per push direction (−x, +x, −y, +y, −z, +z) the pre-grasp, a linear close
/// to the grasp and the squeeze, and a push of F = 10·m, checked against the pose
/// before the close; the first failure stops it (docs/method.md, "Disturbance test").
///
/// Errors: [`ValidationError::NotFloating`] for another scene,
/// [`ValidationError::PositionServosOnly`] for a motor-driven hand, no object, a
/// grasp that does not fit the hand, a joint without a servo, an unstable simulation.
pub fn dexgraspbench_test(
    scene: &Scene,
    grasp: &Grasp,
) -> Result<DexGraspBenchReport, ValidationError> {
    if !matches!(scene.source(), SceneSource::Floating { .. }) {
        return Err(ValidationError::NotFloating);
    }
    let h = scene.handles();
    if h.drive != crate::scene::Drive::Position {
        return Err(ValidationError::PositionServosOnly);
    }
    grasp.check(h)?;
    let test = Test {
        scene,
        object: h.object.clone().ok_or(ValidationError::NoObject)?,
        servos: Servos::resolve(h)?,
        pregrasp: grasp.open_shape(h),
        squeeze: grasp.squeeze_targets(h),
        grasp: &grasp.hand_closed,
    };
    let mut data = scene.start_data();
    test.reset(&mut data);
    let hand = GeomSet::hand(scene.model(), h);
    let hand_object =
        contact_depth(&data, &hand, &GeomSet::object(scene.model(), &test.object)).penetration;
    let hand_hand = contact_depth(&data, &hand, &hand).penetration;
    let force = DEXGRASPBENCH_FORCE_PER_KG * scene.model().body_mass()[test.object.body.0];
    let mut report = DexGraspBenchReport {
        success: false,
        failure: None,
        hand_object_penetration: hand_object,
        hand_hand_penetration: hand_hand,
        force,
        pushes: Vec::new(),
        simulated_seconds: 0.0,
    };
    if hand_object > DEXGRASPBENCH_MAX_PENETRATION || hand_hand > DEXGRASPBENCH_MAX_PENETRATION {
        report.failure = Some(DexGraspBenchFailure::Penetration {
            hand_object,
            hand_hand,
            limit: DEXGRASPBENCH_MAX_PENETRATION,
        });
        return Ok(report);
    }
    let before = (
        Vec3::from(data.xpos()[test.object.body.0]),
        object_rotation(&data, test.object.body),
    );
    for (direction, axis) in DIRECTIONS {
        let push = test.push(&mut data, direction, Vec3::from(axis) * force, before)?;
        report.simulated_seconds += data.time();
        let failed = (!push.passed).then(|| DexGraspBenchFailure::Pushed {
            direction: push.direction.clone(),
            displacement: push.displacement,
            angle: push.angle,
        });
        report.pushes.push(push);
        if failed.is_some() {
            report.failure = failed;
            return Ok(report);
        }
    }
    report.success = true;
    Ok(report)
}

/// A checked grasp, resolved against its floating scene.
struct Test<'a> {
    scene: &'a Scene,
    object: ObjectHandles,
    servos: Servos,
    pregrasp: Vec<f64>,
    grasp: &'a [f64],
    squeeze: Vec<f64>,
}

impl Test<'_> {
    /// The pre-grasp: the scene's start (hand root and mocap body at the root
    /// pose, object at its pose, no applied force, time 0) with the hand's
    /// joints and servo targets at the pre-grasp, at rest, `mj_forward` run.
    fn reset(&self, data: &mut Data) {
        let qpos = configuration(self.scene, &[], &self.pregrasp);
        self.scene.reset(data, &qpos);
        self.servos.set_hand(data.ctrl_mut(), &self.pregrasp);
        data.forward();
    }

    /// Moves the hand's targets from `a` to `b` in [`DEXGRASPBENCH_STAGE_STEPS`] equal
    /// steps over [`DEXGRASPBENCH_STAGE_SECONDS`].
    fn interpolate(&self, data: &mut Data, a: &[f64], b: &[f64]) -> Result<(), ValidationError> {
        let dt = data.model_opt().timestep;
        let hold = steps_of(
            DEXGRASPBENCH_STAGE_SECONDS / DEXGRASPBENCH_STAGE_STEPS as f64,
            dt,
        );
        for k in 1..=DEXGRASPBENCH_STAGE_STEPS {
            let w = k as f64 / DEXGRASPBENCH_STAGE_STEPS as f64;
            self.servos.set_hand_between(data.ctrl_mut(), a, b, w);
            data.forward();
            step_checked(data, hold)?;
        }
        Ok(())
    }

    /// One push from a fresh reset, close and squeeze, judged against the
    /// object's pose `before` the close.
    fn push(
        &self,
        data: &mut Data,
        direction: &str,
        force: Vec3,
        (p0, q0): (Vec3, nalgebra::UnitQuaternion<f64>),
    ) -> Result<DexGraspBenchPush, ValidationError> {
        self.reset(data);
        self.interpolate(data, &self.pregrasp, self.grasp)?;
        self.interpolate(data, self.grasp, &self.squeeze)?;
        let b = self.object.body.0;
        data.xfrc_applied_mut()[b] = [force.x, force.y, force.z, 0.0, 0.0, 0.0];
        let dt = data.model_opt().timestep;
        let every = steps_of(DEXGRASPBENCH_CHECK_SECONDS, dt);
        let checks = (DEXGRASPBENCH_PUSH_SECONDS / DEXGRASPBENCH_CHECK_SECONDS).round() as usize;
        let start = data.time();
        let mut push = DexGraspBenchPush {
            direction: direction.to_string(),
            displacement: 0.0,
            angle: 0.0,
            passed: true,
            seconds: 0.0,
        };
        for _ in 0..checks {
            step_checked(data, every)?;
            push.displacement = (Vec3::from(data.xpos()[b]) - p0).norm();
            push.angle = q0.angle_to(&object_rotation(data, self.object.body));
            push.seconds = data.time() - start;
            push.passed = push.displacement < DEXGRASPBENCH_MAX_DISPLACEMENT
                && push.angle < DEXGRASPBENCH_MAX_ANGLE;
            if !push.passed {
                break;
            }
        }
        Ok(push)
    }
}
