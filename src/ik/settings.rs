//! Solver settings, each with its default and checked when used.

use std::time::Duration;

use super::IkError;

/// Settings of [`super::IkSolver`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkSettings {
    /// Position tolerance per site \[m\]; default 1e-5.
    pub position_tolerance: f64,
    /// Orientation tolerance per site \[rad\]; default 1e-5.
    pub orientation_tolerance: f64,
    /// Iteration budget over all restarts; default 2000 (the budget the default
    /// restarts run within; an iteration budget, so that an answer does not
    /// depend on the machine's speed). Why: `docs/benchmarks.md`, *Inverse
    /// kinematics*.
    pub max_iterations: usize,
    /// Wall-clock budget; default none. With a budget the result depends on the
    /// machine's speed (how many restarts fit), so it is not deterministic.
    pub time_budget: Option<Duration>,
    /// Window of a descent \[iterations\]; default 20. At the end of each window a
    /// descent that has not cut E tenfold counts as stalled (and a restart, if
    /// allowed, begins). A descent in the basin of an answer converges
    /// quadratically, within one window, or at least keeps falling fast.
    pub descent_iterations: usize,
    /// Restarts after a stall; default 50, within `max_iterations`. A restart
    /// starts from the stalled point with the hinges on a limit turned by ∓2π,
    /// or draws every selected joint uniformly within its limits from a
    /// generator seeded by `seed`; over arm and hand together, retrying one
    /// stage of the staged start (the arm, or one finger) also counts as a
    /// restart. With 0 the solver never leaves the descent from the initial
    /// configuration (see [`IkSettings::tracking`]).
    pub max_restarts: usize,
    /// Seed of the restart generator; default 0.
    pub seed: u64,
    /// Largest change of one joint in one step \[rad\]; default 0.5.
    pub max_step: f64,
    /// Posture weight w_post [1/rad²] of ½ w_post ‖q − q_rest‖²; default 0 (off).
    /// It biases the answer: keep it ≤ 1e-6 where the tolerances above matter.
    pub posture_weight: f64,
    /// Initial damping, relative to the largest diagonal entry of JᵀJ; default 1e-3.
    pub initial_damping: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-5,
            orientation_tolerance: 1e-5,
            max_iterations: 2000,
            time_budget: None,
            descent_iterations: 20,
            max_restarts: 50,
            seed: 0,
            max_step: 0.5,
            posture_weight: 0.0,
            initial_damping: 1e-3,
        }
    }
}

/// Largest iteration budget per solve without a time budget.
pub const MAX_ITERATIONS: usize = 100_000;
/// Largest number of random restarts per solve without a time budget.
pub const MAX_RESTARTS: usize = 1_000;

impl IkSettings {
    /// The defaults without restarts, for following a path by warm starts
    /// (each waypoint solved from the previous one's answer, a short step
    /// away): a restart would jump to another branch of the arm's IK, and the
    /// arm would swing between two waypoints. A stalled waypoint keeps the
    /// best configuration near its warm start instead.
    pub fn tracking() -> Self {
        Self {
            max_restarts: 0,
            ..Self::default()
        }
    }

    /// Checks every setting; without a `time_budget`, at most [`MAX_ITERATIONS`] iterations
    /// and [`MAX_RESTARTS`] restarts (with one, the budget bounds them).
    pub fn validate(&self) -> Result<(), IkError> {
        crate::math::check_settings(
            &[
                ("position_tolerance", self.position_tolerance),
                ("orientation_tolerance", self.orientation_tolerance),
                ("max_step", self.max_step),
                ("initial_damping", self.initial_damping),
            ],
            &[("posture_weight", self.posture_weight)],
        )
        .map_err(IkError::BadSettings)?;
        if self.max_iterations == 0 || self.descent_iterations == 0 {
            return Err(IkError::BadSettings(
                "max_iterations must be at least 1".into(),
            ));
        }
        if self.time_budget.is_none() && self.max_iterations > MAX_ITERATIONS {
            return Err(IkError::BadSettings(format!(
                "max_iterations = {} is outside [1, {MAX_ITERATIONS}]",
                self.max_iterations
            )));
        }
        if self.time_budget.is_none() && self.max_restarts > MAX_RESTARTS {
            return Err(IkError::BadSettings(format!(
                "restarts = {} is outside [0, {MAX_RESTARTS}]",
                self.max_restarts
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_restart_within_an_iteration_budget_and_tracking_does_not() {
        let d = IkSettings::default();
        assert!(d.max_restarts > 0 && d.max_iterations >= 10 * d.descent_iterations);
        assert_eq!(d.time_budget, None, "defaults must not depend on the clock");
        assert!(d.validate().is_ok());
        let t = IkSettings::tracking();
        assert_eq!(t.max_restarts, 0);
        assert_eq!(
            IkSettings {
                max_restarts: d.max_restarts,
                ..t
            },
            d
        );
    }
}
