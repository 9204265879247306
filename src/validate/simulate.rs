//! Stepping with a check for numerical blow-ups.

use crate::scene::Data;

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
    for _ in 0..steps {
        data.step();
        let finite = data.qpos().iter().chain(data.qvel()).all(|v| v.is_finite());
        if !finite || diverged_warning(data) {
            return Err(SimulationError::Diverged { time: data.time() });
        }
    }
    Ok(())
}

/// Whether MuJoCo has flagged a bad acceleration or reset a diverged state.
fn diverged_warning(data: &Data) -> bool {
    use mujoco_rs::prelude::MjtWarning;
    let w = &data.ffi().warning;
    w[MjtWarning::mjWARN_BADQACC as usize].number > 0
}
