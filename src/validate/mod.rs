//! Execution and validation in physics: stepping a scene's servos and checking
//! what the robot and the object did.
//!
//! [`validate_grasp`] takes a [`Grasp`] (arm and hand joint values, as synthesis
//! produces them) through staged execution (pre-grasp → close → squeeze →
//! settle), an IK-planned lift and a hold, and our disturbance test (after DexGraspBench's),
//! and returns a [`ValidationReport`]. [`place_object`] takes the same grasp
//! through the grasp, lift and hold, carries the object over the scene's
//! container, opens the hand and checks that it comes to rest inside
//! ([`PlaceReport`]). [`hold_start`] checks that the servos hold the start
//! posture. [`dexgraspbench_test`] runs DexGraspBench's own disturbance test
//! on a grasp in its floating-hand scene ([`crate::scene::Scene::floating`]).

mod dexgraspbench;
mod disturbance;
mod grasp;
mod hold;
mod lift;
mod path;
mod place;
mod report;
mod rest;
mod servos;
mod settings;
mod settle;
mod simulate;
mod surface;
mod timeline;
mod validation;

pub use dexgraspbench::{
    DEXGRASPBENCH_CHECK_SECONDS, DEXGRASPBENCH_FORCE_PER_KG, DEXGRASPBENCH_MAX_ANGLE,
    DEXGRASPBENCH_MAX_DISPLACEMENT, DEXGRASPBENCH_MAX_PENETRATION, DEXGRASPBENCH_PUSH_SECONDS,
    DEXGRASPBENCH_STAGE_SECONDS, DEXGRASPBENCH_STAGE_STEPS, DexGraspBenchFailure,
    DexGraspBenchPush, DexGraspBenchReport, dexgraspbench_test,
};
pub use grasp::Grasp;
pub use hold::{HoldReport, hold_start};
pub use place::{place_object, place_object_recorded};
pub use report::{
    CarryReport, DisturbanceReport, Failure, LiftReport, PlaceFailure, PlaceReport, Push, Stage,
    SurfaceCheck, SurfaceContact, TrajectorySample, ValidationReport,
};
pub use settings::{PlaceSettings, ValidationSettings};
pub use settle::settled_object;
pub use simulate::{SimulationError, step_checked, step_clock, thread_step_clock};
pub use timeline::FrameCallback;
pub use validation::{validate_grasp, validate_grasp_recorded};

/// What is wrong with a validation's input, or what broke while it ran.
#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    /// The scene has no object to grasp.
    #[error("the scene has no object to grasp (a body `object` with a free joint)")]
    NoObject,
    /// The scene has no container to place the object into.
    #[error(
        "the scene has no container to place into (a body `container` with the geoms `container_floor` and `container_wall_px` standing on the table, as dexgrasp composes it)"
    )]
    NoContainer,
    /// A grasp with the wrong number of joint values.
    #[error("grasp `{what}`: expected {expected} joint values, got {found}")]
    GraspSize {
        /// Which part of the grasp.
        what: &'static str,
        /// How many joints the scene has.
        expected: usize,
        /// How many values were given.
        found: usize,
    },
    /// A joint value that is not finite or outside the joint's range.
    #[error(
        "grasp `{what}`: joint `{joint}` = {value} is not finite or outside its range [{}, {}]",
        range.0,
        range.1
    )]
    GraspValue {
        /// Which part of the grasp.
        what: &'static str,
        /// The joint.
        joint: String,
        /// The value given \[rad\].
        value: f64,
        /// The joint's range \[rad\].
        range: (f64, f64),
    },
    /// A robot joint without a servo to drive it.
    #[error(
        "joint `{joint}` has no actuator (validation drives every robot joint through its servo, except a hand joint that follows another through an <equality><joint>)"
    )]
    NoServo {
        /// The joint.
        joint: String,
    },
    /// DexGraspBench's test on a hand that motors drive.
    #[error(
        "DexGraspBench's test drives the hand's position servos; this hand's close.drive is \"torque\" (valid: a hand with close.drive = \"position\")"
    )]
    PositionServosOnly,
    /// DexGraspBench's test run outside its floating-hand scene.
    #[error("DexGraspBench's test runs in the floating-hand scene (`Scene::floating`) only")]
    NotFloating,
    /// Bad settings.
    #[error("validation settings: {0}")]
    BadSettings(String),
    /// The lift or the carry could not be planned.
    #[error("planning the palm's path: {0}")]
    Ik(#[from] crate::ik::IkError),
    /// The simulation became unstable.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// A broken internal invariant (a bug, reported rather than panicking).
    #[error("internal error: {0}")]
    Internal(String),
}
