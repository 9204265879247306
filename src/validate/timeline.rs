//! Stepping through the stages while sampling the object's trajectory and
//! calling the frame callback at fixed simulated-time intervals.

use super::report::{Stage, TrajectorySample};
use super::simulate::{SimulationError, step_checked};
use crate::scene::{BodyId, Data};

/// The frame callback: called with the stage and the state every frame interval.
pub type FrameCallback<'a> = &'a mut dyn FnMut(Stage, &Data);

/// Owns the simulation while the stages run; counts steps, so that the sample
/// and frame instants are exact multiples of the time step.
pub(super) struct Timeline<'a> {
    data: Data,
    steps: usize,
    sample_every: usize,
    frame_every: usize,
    object: BodyId,
    trajectory: Vec<TrajectorySample>,
    on_frame: FrameCallback<'a>,
}

/// Number of time steps of `dt` closest to `seconds`, at least one.
pub(super) fn steps_of(seconds: f64, dt: f64) -> usize {
    ((seconds / dt).round() as usize).max(1)
}

/// The minimum-jerk profile 10s³ − 15s⁴ + 6s⁵ on s ∈ [0, 1]: rises from 0 to 1
/// with zero velocity and acceleration at both ends.
pub(super) fn minimum_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

impl<'a> Timeline<'a> {
    /// A timeline over `data`, sampling the body `object` every `sample_interval`
    /// and calling `on_frame` every `frame_interval` \[s\].
    pub(super) fn new(
        data: Data,
        object: BodyId,
        sample_interval: f64,
        frame_interval: f64,
        on_frame: FrameCallback<'a>,
    ) -> Self {
        let dt = data.model_opt().timestep;
        Self {
            data,
            steps: 0,
            sample_every: steps_of(sample_interval, dt),
            frame_every: steps_of(frame_interval, dt),
            object,
            trajectory: Vec::new(),
            on_frame,
        }
    }

    /// The current state.
    pub(super) fn data(&self) -> &Data {
        &self.data
    }

    /// Runs `steps` time steps of `stage`. Before step i (1-based) it calls
    /// `control(i / steps, ctrl)`, so a stage can move the servo targets along a
    /// profile; it records the trajectory and calls the frame callback on the way
    /// (also at the very first step of the timeline).
    pub(super) fn run(
        &mut self,
        stage: Stage,
        steps: usize,
        control: impl FnMut(f64, &mut [f64]),
    ) -> Result<(), SimulationError> {
        self.run_observed(stage, steps, control, |_| {})
    }

    /// [`Self::run`], calling `observe` with the state after every step.
    pub(super) fn run_observed(
        &mut self,
        stage: Stage,
        steps: usize,
        mut control: impl FnMut(f64, &mut [f64]),
        mut observe: impl FnMut(&Data),
    ) -> Result<(), SimulationError> {
        if self.steps == 0 {
            self.record(stage);
        }
        for i in 1..=steps {
            control(i as f64 / steps as f64, self.data.ctrl_mut());
            step_checked(&mut self.data, 1)?;
            self.steps += 1;
            self.record(stage);
            observe(&self.data);
        }
        Ok(())
    }

    fn record(&mut self, stage: Stage) {
        if self.steps.is_multiple_of(self.sample_every) {
            let b = self.object.0;
            self.trajectory.push(TrajectorySample {
                time: self.data.time(),
                stage,
                position: self.data.xpos()[b],
                quaternion: self.data.xquat()[b],
            });
        }
        if self.steps.is_multiple_of(self.frame_every) {
            (self.on_frame)(stage, &self.data);
        }
    }

    /// The recorded trajectory and the final state.
    pub(super) fn finish(self) -> (Vec<TrajectorySample>, Data) {
        (self.trajectory, self.data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_jerk_rises_smoothly_from_zero_to_one() {
        assert_eq!(minimum_jerk(0.0), 0.0);
        assert_eq!(minimum_jerk(1.0), 1.0);
        assert!((minimum_jerk(0.5) - 0.5).abs() < 1e-12);
        let h = 1e-6;
        for s in [0.0, 1.0 - h] {
            let slope = (minimum_jerk(s + h) - minimum_jerk(s)) / h;
            assert!(slope.abs() < 1e-4, "slope {slope} at {s}");
        }
        assert_eq!(minimum_jerk(-1.0), 0.0);
        assert_eq!(minimum_jerk(2.0), 1.0);
    }

    #[test]
    fn step_counts_round_to_whole_steps() {
        assert_eq!(steps_of(0.02, 0.002), 10);
        assert_eq!(steps_of(0.0201, 0.002), 10);
        assert_eq!(steps_of(1e-9, 0.002), 1);
    }
}
