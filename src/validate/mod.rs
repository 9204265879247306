//! Execution and validation in physics: stepping a scene's servos and checking
//! what the robot and the object did.

mod hold;
mod simulate;

pub use hold::{HoldReport, hold_start};
pub use simulate::{SimulationError, step_checked};
