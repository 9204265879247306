//! What the solver found.

use std::collections::BTreeMap;

use serde::Serialize;

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Every site is within tolerance.
    Converged,
    /// No further progress (a local minimum, or a target out of reach), and no
    /// restarts left.
    Stalled,
    /// The iteration budget ran out.
    IterationLimit,
    /// The time budget ran out.
    TimeLimit,
}

/// One site's residual at the answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SiteResidual {
    /// The site's name.
    pub site: String,
    /// ‖p* − p‖ \[m\].
    pub position_error: f64,
    /// Angle of R* Rᵀ \[rad\], or `None` without an orientation target.
    pub orientation_error: Option<f64>,
}

/// The answer of [`super::IkSolver::solve`]: the best configuration found, and
/// an honest account of how good it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IkResult {
    /// Whether every site is within tolerance.
    pub converged: bool,
    /// Why it stopped.
    pub stop: StopReason,
    /// Iterations (accepted or rejected steps) over all restarts.
    pub iterations: usize,
    /// Restarts used: of the whole problem, and retries of a stage (see
    /// [`super::IkSettings::max_restarts`]).
    pub restarts: usize,
    /// Wall-clock time \[ms\].
    pub solve_ms: f64,
    /// Per-site residuals, in the order of the targets.
    pub sites: Vec<SiteResidual>,
    /// The objective E at the answer.
    pub objective: f64,
    /// Every robot joint's value \[rad\] by name.
    pub joints: BTreeMap<String, f64>,
    /// The whole configuration (size nq).
    #[serde(skip)]
    pub qpos: Vec<f64>,
}

impl IkResult {
    /// Largest position error over the sites \[m\].
    pub fn max_position_error(&self) -> f64 {
        self.sites
            .iter()
            .map(|s| s.position_error)
            .fold(0.0, f64::max)
    }

    /// Largest orientation error over the sites \[rad\] (0 without orientation targets).
    pub fn max_orientation_error(&self) -> f64 {
        self.sites
            .iter()
            .filter_map(|s| s.orientation_error)
            .fold(0.0, f64::max)
    }
}
