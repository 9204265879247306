//! What a validation found.

use serde::Serialize;

/// A stage of the staged execution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// The hand closes from its pre-shape to the grasp.
    Close,
    /// The flexion joints are commanded past the grasp so that the servos press.
    Squeeze,
    /// Everything holds still before the lift.
    Settle,
    /// The arm raises the palm.
    Lift,
    /// The arm holds the palm at the top.
    Hold,
}

/// Why a grasp failed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Failure {
    /// At the pre-grasp configuration (hand open) the robot already overlaps
    /// something, so it could not be placed there; nothing was simulated.
    PreGraspCollision {
        /// Deepest robot–world penetration [m].
        penetration: f64,
    },
    /// The hand penetrates the object too deeply at the start of the lift; the
    /// lift was not run.
    Penetration {
        /// Deepest hand–object penetration [m].
        penetration: f64,
        /// The accepted limit [m].
        limit: f64,
    },
    /// The object did not rise far enough.
    NotLifted {
        /// Rise of the object's centre at the end of the hold [m].
        rise: f64,
        /// The required rise [m].
        required: f64,
    },
    /// The object moved in the hand during the hold.
    Slipped {
        /// Largest displacement relative to the palm [m].
        slip: f64,
        /// Largest rotation relative to the palm [deg].
        angle_deg: f64,
    },
}

/// The lift and the hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiftReport {
    /// IK waypoints of the palm's straight path up.
    pub waypoints: usize,
    /// Largest palm position error of the IK plan over the waypoints [m].
    pub ik_max_error: f64,
    /// Rise of the palm site from the start of the lift to the end of the hold [m].
    pub palm_rise: f64,
    /// Rise of the object's centre from its start to the end of the hold [m].
    pub object_rise: f64,
    /// Displacement of the object relative to the palm during the lift [m].
    pub lift_slip: f64,
    /// Largest displacement of the object relative to the palm during the hold,
    /// ‖ᴾp(t) − ᴾp(t₀)‖ with ᴾp = R_palmᵀ (p_object − p_palm) [m].
    pub hold_slip: f64,
    /// Largest rotation of the object relative to the palm during the hold,
    /// the angle of (R_palmᵀ R_object)(t₀)ᵀ (R_palmᵀ R_object)(t) [deg].
    pub hold_angle_deg: f64,
}

/// One push of the disturbance test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Push {
    /// Direction of the force: `+x`, `-x`, `+y`, `-y`, `+z` or `-z` (world frame).
    pub direction: &'static str,
    /// Largest displacement of the object's centre during the push [m].
    pub displacement: f64,
    /// Largest rotation of the object during the push [deg].
    pub angle_deg: f64,
    /// Displacement below the limit and rotation below the angle limit.
    pub passed: bool,
    /// Displacement below the stricter limit and rotation below the angle limit.
    pub passed_strict: bool,
}

/// The disturbance test of DexGraspBench.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisturbanceReport {
    /// Magnitude of the force F = m·a [N].
    pub force: f64,
    /// Largest displacement of the object's centre while it was released in the
    /// weightless world, before the pushes [m].
    pub release_displacement: f64,
    /// Largest rotation of the object while it was released [deg].
    pub release_angle_deg: f64,
    /// Pushes passed (0–6).
    pub passed: usize,
    /// Pushes passed under the stricter displacement rule (0–6).
    pub passed_strict: usize,
    /// Each push, in the order +x, −x, +y, −y, +z, −z.
    pub pushes: Vec<Push>,
    /// Simulated time of the release and the pushes [s] (less than the release
    /// plus 6 × the push duration when failed pushes stopped early).
    pub simulated_seconds: f64,
}

/// The object's pose at one instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectorySample {
    /// Simulated time [s].
    pub time: f64,
    /// The stage running.
    pub stage: Stage,
    /// Centre position, world frame [m].
    pub position: [f64; 3],
    /// Orientation `(w, x, y, z)`, world frame.
    pub quaternion: [f64; 4],
}

/// Everything a validation found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidationReport {
    /// Lifted and held without slipping (the disturbance test is reported apart).
    pub success: bool,
    /// Why not, when it failed.
    pub failure: Option<Failure>,
    /// Deepest hand–object penetration at the start of the lift [m].
    pub penetration: f64,
    /// Hand–object contacts at the start of the lift.
    pub contacts: usize,
    /// The lift and hold; `None` when the start was rejected.
    pub lift: Option<LiftReport>,
    /// The disturbance test; `None` when the start was rejected or the test is off.
    pub disturbance: Option<DisturbanceReport>,
    /// The object's pose from the start of the close to the end of the hold, every
    /// `sample_interval`.
    pub trajectory: Vec<TrajectorySample>,
    /// The whole state `qpos` (size nq) at the end of the hold (or where the
    /// validation stopped), for `JointValues::from_qpos`.
    pub final_qpos: Vec<f64>,
    /// Simulated time, disturbance pushes included [s].
    pub simulated_seconds: f64,
    /// Wall-clock time of the whole validation [ms].
    pub wall_ms: f64,
}
