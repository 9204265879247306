//! Inverse kinematics for several sites at once: Levenberg–Marquardt over the
//! stacked position and orientation errors of the palm and the fingertips.
//!
//! The problem: find joint values q (a chosen subset of the robot's joints,
//! within their limits) that minimise
//!
//! E(q) = ½ Σᵢ ( w_pᵢ² ‖pᵢ* − pᵢ(q)‖² + w_oᵢ² ‖log(Rᵢ* Rᵢ(q)ᵀ)‖² ) + ½ w_post ‖q − q_rest‖²,
//!
//! where pᵢ \[m\] and Rᵢ are site i's world position and orientation, log is the
//! rotation vector \[rad\] of a rotation (exact up to π), and the last term is an
//! optional posture pull. Each iteration solves the damped normal equations
//!
//! (JᵀJ + λI) Δq = Jᵀ r
//!
//! for the stacked residual r and Jacobian J = ∂x/∂q (world frame, from the
//! joints' axes and anchors after `mj_kinematics`: what `mj_jacSite` gives), with joints that sit on a bound and are pushed past it removed
//! from the system (an active set), the step capped, and λ adapted by a
//! gain-ratio trust region that rejects steps which raise E. See [`IkSolver`].
//!
//! The pieces, after mink: [`SiteTarget`] (what a site should do),
//! [`JointSelection`] (which joints may move), [`IkSettings`] (tolerances and
//! budgets), [`IkSolver`] (the algorithm) and [`IkResult`] (what it found).

mod joints;
mod result;
mod settings;
mod solver;
mod target;

pub use joints::JointSelection;
pub use result::{IkResult, SiteResidual, StopReason};
pub use settings::{IkSettings, MAX_ITERATIONS, MAX_RESTARTS};
pub use solver::IkSolver;
pub use target::{MAX_TARGET_SETS, SiteTarget, TargetSet};

/// What is wrong with an IK problem.
#[derive(Debug, thiserror::Error)]
pub enum IkError {
    /// A site name the scene does not have.
    #[error("unknown site `{name}` (targets can name: {valid})")]
    UnknownSite {
        /// The name given.
        name: String,
        /// The names that exist.
        valid: String,
    },
    /// A non-finite number in a target.
    #[error("target for `{site}`: {what} must be finite")]
    NonFinite {
        /// The site.
        site: String,
        /// Which field.
        what: &'static str,
    },
    /// A quaternion that is not (close to) unit length.
    #[error(
        "target for `{site}`: quaternion {quaternion:?} is not a unit quaternion (norm {norm})"
    )]
    NonUnitQuaternion {
        /// The site.
        site: String,
        /// The value given.
        quaternion: [f64; 4],
        /// Its norm.
        norm: f64,
    },
    /// A negative weight.
    #[error("target for `{site}`: weights must be ≥ 0, got {weight}")]
    BadWeight {
        /// The site.
        site: String,
        /// The value given.
        weight: f64,
    },
    /// No targets at all.
    #[error("no targets: give at least one site")]
    NoTargets,
    /// A selection with no movable joint.
    #[error("the joint selection `{0}` has no joints in this scene")]
    NoJoints(String),
    /// Bad solver settings.
    #[error("IK settings: {0}")]
    BadSettings(String),
    /// The initial joint values do not fit the scene.
    #[error(transparent)]
    Initial(#[from] crate::scene::SceneError),
}
