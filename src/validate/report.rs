//! What a validation found.

use serde::{Deserialize, Serialize};

use crate::scene::SimulationState;

/// A stage of the staged execution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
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
    /// The arm carries the object over the container (placement).
    Carry,
    /// The hand opens over the container (placement).
    Open,
    /// The open hand rises away from the released object (placement).
    Retreat,
    /// The released object falls and comes to rest (placement).
    Fall,
}

/// Why a grasp failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Failure {
    /// At the pre-grasp configuration (hand open) the robot already overlaps
    /// something, so it could not be placed there; nothing was simulated.
    PreGraspCollision {
        /// Deepest robot–world penetration \[m\].
        penetration: f64,
    },
    /// The hand penetrates the object too deeply at the start of the lift; the
    /// lift was not run.
    Penetration {
        /// Deepest hand–object penetration \[m\].
        penetration: f64,
        /// The accepted limit \[m\].
        limit: f64,
    },
    /// The arm (or the floating mount) did not raise the palm as far as the
    /// object must rise: it cannot carry the hand and the object.
    PalmNotLifted {
        /// Rise of the palm at the top of the lift \[m\].
        palm_rise: f64,
        /// The required rise of the object \[m\].
        required: f64,
    },
    /// The object did not rise far enough.
    NotLifted {
        /// Rise of the object's centre at the end of the hold \[m\].
        rise: f64,
        /// Rise of the object's centre at the top of the lift, before the hold \[m\].
        top_rise: f64,
        /// The required rise \[m\].
        required: f64,
    },
    /// The object moved in the hand during the hold.
    Slipped {
        /// Largest displacement relative to the palm \[m\].
        slip: f64,
        /// Largest rotation relative to the palm \[deg\].
        angle_deg: f64,
    },
    /// At the end of the hold a hand geom touched one of the object's convex
    /// parts away from the object's real surface (over empty space).
    OffSurface {
        /// The hand geom farthest off.
        geom: String,
        /// Its contact's distance to the real surface \[m\].
        distance: f64,
        /// The accepted distance \[m\].
        limit: f64,
    },
}

impl std::fmt::Display for Failure {
    /// One line, lengths in mm and angles in degrees.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::PreGraspCollision { penetration } => write!(
                f,
                "the robot (arm or open hand) overlaps the world at the pre-grasp by {:.1} mm",
                penetration * 1e3
            ),
            Failure::Penetration { penetration, limit } => write!(
                f,
                "the hand penetrates the object by {:.1} mm (limit {:.1} mm)",
                penetration * 1e3,
                limit * 1e3
            ),
            Failure::PalmNotLifted {
                palm_rise,
                required,
            } => write!(
                f,
                "the arm raised the palm {:.0} mm, under the {:.0} mm the object must rise: it cannot carry the hand and the object",
                palm_rise * 1e3,
                required * 1e3
            ),
            Failure::NotLifted {
                rise,
                top_rise,
                required,
            } if top_rise >= required => write!(
                f,
                "the object rose {:.0} mm in the lift, then fell during the hold to {:.0} mm, \
                 under the {:.0} mm required",
                top_rise * 1e3,
                rise * 1e3,
                required * 1e3
            ),
            Failure::NotLifted { rise, required, .. } if *rise <= -0.0005 => write!(
                f,
                "the object sank {:.0} mm (it tipped over or slipped down) instead of rising the {:.0} mm required",
                -rise * 1e3,
                required * 1e3
            ),
            Failure::NotLifted { rise, required, .. } => write!(
                f,
                "the object rose {:.0} mm, not the {:.0} mm required",
                rise.max(0.0) * 1e3,
                required * 1e3
            ),
            Failure::Slipped { slip, angle_deg } => write!(
                f,
                "the object slipped in the hand by {:.0} mm and {angle_deg:.0}°",
                slip * 1e3
            ),
            Failure::OffSurface {
                geom,
                distance,
                limit,
            } => write!(
                f,
                "`{geom}` touches the object {:.1} mm off its real surface (on a convex part over \
                 empty space; limit {:.1} mm)",
                distance * 1e3,
                limit * 1e3
            ),
        }
    }
}

/// One hand–object contact, measured against the object's real surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceContact {
    /// The hand geom's name.
    pub geom: String,
    /// The contact point's distance to the real surface \[m\].
    pub distance: f64,
}

/// The hand–object contacts at the end of the hold against the object's real
/// surface (objects whose convex parts are not their surface).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceCheck {
    /// Every contact, in MuJoCo's order.
    pub contacts: Vec<SurfaceContact>,
    /// The largest distance \[m\] (0 without contacts).
    pub max_distance: f64,
}

/// The lift and the hold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiftReport {
    /// IK waypoints of the palm's straight path up.
    pub waypoints: usize,
    /// Largest palm position error of the IK plan over the waypoints \[m\].
    pub ik_max_error: f64,
    /// Rise of the palm site from the start of the lift to the end of the hold \[m\].
    pub palm_rise: f64,
    /// Rise of the object's centre from its start to the end of the hold \[m\].
    pub object_rise: f64,
    /// Rise of the object's centre from its start to the top of the lift,
    /// before the hold \[m\].
    pub top_rise: f64,
    /// Displacement of the object relative to the palm during the lift \[m\].
    pub lift_slip: f64,
    /// Largest displacement of the object relative to the palm during the hold,
    /// ‖ᴾp(t) − ᴾp(t₀)‖ with ᴾp = R_palmᵀ (p_object − p_palm) \[m\].
    pub hold_slip: f64,
    /// Largest rotation of the object relative to the palm during the hold,
    /// the angle of (R_palmᵀ R_object)(t₀)ᵀ (R_palmᵀ R_object)(t) \[deg\].
    pub hold_angle_deg: f64,
    /// The hand–object contacts at the end of the hold against the object's
    /// real surface; `None` when the object's parts are its surface.
    #[serde(default)]
    pub surface: Option<SurfaceCheck>,
}

/// One push of the disturbance test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Push {
    /// Direction of the force: `+x`, `-x`, `+y`, `-y`, `+z` or `-z` (world frame).
    pub direction: String,
    /// Largest displacement of the object's centre during the push \[m\].
    pub displacement: f64,
    /// Largest rotation of the object during the push \[deg\].
    pub angle_deg: f64,
    /// Displacement below the limit and rotation below the angle limit.
    pub passed: bool,
    /// Displacement below the stricter limit and rotation below the angle limit.
    pub passed_strict: bool,
}

/// Our disturbance test, after DexGraspBench's (see [`super::DexGraspBenchReport`] for its own).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DisturbanceReport {
    /// Magnitude of the force F = m·a \[N\].
    pub force: f64,
    /// Largest displacement of the object's centre while it was released in the
    /// weightless world, before the pushes \[m\].
    pub release_displacement: f64,
    /// Largest rotation of the object while it was released \[deg\].
    pub release_angle_deg: f64,
    /// Pushes passed (0–6).
    pub passed: usize,
    /// Pushes passed under the stricter displacement rule (0–6).
    pub passed_strict: usize,
    /// Each push, in the order +x, −x, +y, −y, +z, −z.
    pub pushes: Vec<Push>,
    /// Simulated time of the release and the pushes \[s\] (less than the release
    /// plus 6 × the push duration when failed pushes stopped early).
    pub simulated_seconds: f64,
}

/// The object's pose at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    /// Simulated time \[s\].
    pub time: f64,
    /// The stage running.
    pub stage: Stage,
    /// Centre position, world frame \[m\].
    pub position: [f64; 3],
    /// Orientation `(w, x, y, z)`, world frame.
    pub quaternion: [f64; 4],
}

/// Everything a validation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationReport {
    /// Lifted and held without slipping (the disturbance test is reported apart).
    pub success: bool,
    /// Why not, when it failed.
    pub failure: Option<Failure>,
    /// Deepest hand–object penetration at the start of the lift \[m\].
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
    /// The whole simulation state at the end of the hold (or where the
    /// validation stopped).
    pub final_state: SimulationState,
    /// Simulated time, disturbance pushes included \[s\].
    pub simulated_seconds: f64,
    /// Wall-clock time of the whole validation \[ms\].
    pub wall_ms: f64,
}

/// Why a placement failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum PlaceFailure {
    /// The grasp was rejected, or the lift and hold failed; nothing was carried.
    Grasp {
        /// What went wrong.
        failure: Failure,
    },
    /// The carry's IK plan misses the palm's path by more than the limit (the
    /// container is out of reach with the grasp's palm orientation); the carry
    /// was not run.
    Unreachable {
        /// Largest palm position error of the plan \[m\].
        ik_max_error: f64,
        /// The accepted error \[m\].
        limit: f64,
    },
    /// At the end the object's centre is not inside the container's inner walls
    /// below its rim.
    Outside {
        /// The object's centre, world frame \[m\].
        position: [f64; 3],
    },
    /// Inside the container, but by the end of the fall duration it had not
    /// stayed slower than the rest speed for the rest duration.
    Moving {
        /// Speed bound ‖v‖ + ‖ω‖ ρ of the object's points at the end [m/s].
        speed: f64,
        /// The speed under which it counts as at rest [m/s].
        limit: f64,
        /// How long it must stay under that speed \[s\].
        duration: f64,
    },
}

impl std::fmt::Display for PlaceFailure {
    /// One line, lengths in mm.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlaceFailure::Grasp { failure } => failure.fmt(f),
            PlaceFailure::Unreachable {
                ik_max_error,
                limit,
            } => write!(
                f,
                "the carry's plan misses the path by {:.0} mm (limit {:.0} mm)",
                ik_max_error * 1e3,
                limit * 1e3
            ),
            PlaceFailure::Outside { position } => write!(
                f,
                "the object came to rest outside the container at ({:.3}, {:.3}, {:.3}) m",
                position[0], position[1], position[2]
            ),
            PlaceFailure::Moving {
                speed,
                limit,
                duration,
            } => write!(
                f,
                "the object did not come to rest in the container: it never stayed slower than {:.0} mm/s for {duration} s (moving at {:.1} mm/s at the end)",
                limit * 1e3,
                speed * 1e3
            ),
        }
    }
}

/// The carry over the container.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CarryReport {
    /// The palm's commanded path: its corners from the top of the lift to the
    /// release point, world frame \[m\].
    pub corners: Vec<[f64; 3]>,
    /// IK waypoints over all legs.
    pub waypoints: usize,
    /// Largest palm position error of the plan over the waypoints \[m\].
    pub ik_max_error: f64,
    /// Duration of the carry \[s\].
    pub duration: f64,
    /// Robot–container or object–container contacts seen during the carry (at
    /// any time step); 0 when the path cleared the walls.
    pub container_contacts: usize,
    /// Displacement of the object relative to the palm during the carry \[m\].
    pub slip: f64,
}

/// Everything a placement found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaceReport {
    /// Lifted, held, carried, released, and at rest inside the container.
    pub success: bool,
    /// The lift and hold succeeded (as in [`ValidationReport::success`]).
    pub lift_success: bool,
    /// At the end, the object's centre is inside the container's inner walls and
    /// below its rim (`ContainerSpec::contains`).
    pub inside_container: bool,
    /// After the release, the object's points stayed slower than the rest speed
    /// for the rest duration (false when it was not released).
    pub at_rest: bool,
    /// Why not, when it failed.
    pub failure: Option<PlaceFailure>,
    /// Deepest hand–object penetration at the start of the lift \[m\].
    pub penetration: f64,
    /// Hand–object contacts at the start of the lift.
    pub contacts: usize,
    /// The lift and hold; `None` when the grasp was rejected.
    pub lift: Option<LiftReport>,
    /// The carry; `None` when it was not run.
    pub carry: Option<CarryReport>,
    /// The object's centre at the end, world frame \[m\].
    pub object_final_position: [f64; 3],
    /// Speed bound ‖v‖ + ‖ω‖ ρ of the object's points at the end [m/s].
    pub object_final_speed: f64,
    /// Time from the end of the retreat to the end \[s\]: until the object came
    /// to rest, or the whole fall duration.
    pub fall_seconds: f64,
    /// The object's pose from the start of the close to the end, every
    /// `sample_interval`.
    pub trajectory: Vec<TrajectorySample>,
    /// The whole simulation state at the end.
    pub final_state: SimulationState,
    /// Simulated time \[s\].
    pub simulated_seconds: f64,
    /// Wall-clock time of the whole placement \[ms\].
    pub wall_ms: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each failure reads as one line with its numbers in mm and degrees.
    #[test]
    fn failures_read_as_one_line_with_their_numbers() {
        let slipped = Failure::Slipped {
            slip: 0.0234,
            angle_deg: 17.4,
        };
        let cases = [
            (
                PlaceFailure::Grasp {
                    failure: slipped.clone(),
                }
                .to_string(),
                "slipped in the hand by 23 mm and 17°",
            ),
            (
                Failure::PalmNotLifted {
                    palm_rise: 0.039,
                    required: 0.15,
                }
                .to_string(),
                "the arm raised the palm 39 mm, under the 150 mm the object must rise",
            ),
            (
                Failure::NotLifted {
                    rise: 0.012,
                    top_rise: 0.02,
                    required: 0.15,
                }
                .to_string(),
                "rose 12 mm, not the 150 mm required",
            ),
            (
                Failure::NotLifted {
                    rise: -0.0001,
                    top_rise: 0.0,
                    required: 0.15,
                }
                .to_string(),
                "the object rose 0 mm, not the 150 mm required",
            ),
            (
                Failure::NotLifted {
                    rise: -0.025,
                    top_rise: 0.0,
                    required: 0.15,
                }
                .to_string(),
                "the object sank 25 mm (it tipped over or slipped down) instead of rising the 150 mm",
            ),
            (
                Failure::NotLifted {
                    rise: -0.001,
                    top_rise: 0.196,
                    required: 0.15,
                }
                .to_string(),
                "rose 196 mm in the lift, then fell during the hold to -1 mm, under the 150 mm",
            ),
            (
                Failure::Penetration {
                    penetration: 0.0123,
                    limit: 0.01,
                }
                .to_string(),
                "by 12.3 mm (limit 10.0 mm)",
            ),
            (
                PlaceFailure::Unreachable {
                    ik_max_error: 0.031,
                    limit: 0.01,
                }
                .to_string(),
                "misses the path by 31 mm (limit 10 mm)",
            ),
            (
                PlaceFailure::Moving {
                    speed: 0.004,
                    limit: 0.02,
                    duration: 0.5,
                }
                .to_string(),
                "never stayed slower than 20 mm/s for 0.5 s (moving at 4.0 mm/s at the end)",
            ),
        ];
        for (text, part) in cases {
            assert!(text.contains(part), "{text}");
            assert!(!text.contains('\n'), "{text}");
        }
    }
}
