//! Stepping with a check for numerical blow-ups.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use crate::scene::Data;

/// Steps taken by [`step_checked`] in this process, and their wall-clock time.
static STEPS: AtomicU64 = AtomicU64::new(0);
static STEP_NANOS: AtomicU64 = AtomicU64::new(0);

/// The steps [`step_checked`] has taken in this process, on every thread, and
/// the wall-clock time they took in all \[s\] (their sum over threads): what
/// `bench dataset` divides to get the mean cost of a step of real grasps.
pub fn step_clock() -> (u64, f64) {
    (
        STEPS.load(Ordering::Relaxed),
        STEP_NANOS.load(Ordering::Relaxed) as f64 * 1e-9,
    )
}

/// The simulation became unstable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// A state variable became NaN or infinite.
    #[error("the simulation became unstable at t = {time:.3} s (non-finite state)")]
    Diverged {
        /// Simulated time \[s\].
        time: f64,
    },
}

/// Advances `data` by `steps` time steps (`mj_step`), failing as soon as a
/// position or velocity is no longer finite. MuJoCo itself resets a diverged
/// state silently; this makes it an error instead.
pub fn step_checked(data: &mut Data, steps: usize) -> Result<(), SimulationError> {
    let started = Instant::now();
    let mut taken = 0;
    let result = (|| {
        for _ in 0..steps {
            data.step();
            taken += 1;
            let finite = data.qpos().iter().chain(data.qvel()).all(|v| v.is_finite());
            if !finite || diverged_warning(data) {
                return Err(SimulationError::Diverged { time: data.time() });
            }
        }
        Ok(())
    })();
    STEPS.fetch_add(taken, Ordering::Relaxed);
    STEP_NANOS.fetch_add(started.elapsed().as_nanos() as u64, Ordering::Relaxed);
    result
}

/// Whether MuJoCo has flagged a bad acceleration or reset a diverged state.
fn diverged_warning(data: &Data) -> bool {
    use mujoco_rs::prelude::MjtWarning;
    let w = &data.ffi().warning;
    w[MjtWarning::mjWARN_BADQACC as usize].number > 0
}
