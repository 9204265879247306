//! Experiments and reports: seeded runs that produce tables, pictures and JSON.

mod demo;
mod files;
mod grasp_run;
mod ik_bench;
mod ik_figures;
mod place_run;
mod plot;
mod progress;
mod report;
mod sweep;
mod trials;

pub use demo::{DemoOptions, DemoSummary, ObjectDemo, machine, run_demo};
pub use grasp_run::{GraspOptions, GraspRun, grasp_of, resting, run_grasp};
pub use ik_bench::{IkBenchOptions, IkBenchReport, ProblemStats, percentile, run_ik_bench};
pub use ik_figures::{IkFigure, run_ik_figures};
pub use place_run::{PlaceOptions, PlaceRun, run_place};
pub use plot::loss_curve;
pub use progress::progress_bar;
pub use report::Report;
pub use sweep::{SweepCell, SweepRow, run_sweep, sweep_markdown, sweep_plot};
pub use trials::{
    Rate, Trial, TrialReport, TrialTask, run_trials, run_trials_with, trials_markdown,
};

/// What can go wrong while running an experiment.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// Building, loading or rendering a scene failed.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// An IK problem was malformed.
    #[error(transparent)]
    Ik(crate::ik::IkError),
    /// The simulation failed.
    #[error(transparent)]
    Simulation(#[from] crate::validate::SimulationError),
    /// Synthesis could not run.
    #[error(transparent)]
    Synthesis(#[from] crate::synthesis::SynthesisError),
    /// Validation in physics could not run.
    #[error(transparent)]
    Validation(#[from] crate::validate::ValidationError),
    /// A grasp record could not be made, written or read.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// Reading an input file or writing an output file failed.
    #[error(transparent)]
    File(#[from] crate::files::FileError),
    /// Drawing a plot failed.
    #[error("plot {0}")]
    Plot(String),
    /// Writing an output file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

impl ExperimentError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
