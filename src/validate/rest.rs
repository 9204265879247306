//! Rest: how fast the object's points move, how long it has stayed slow, and
//! when a run may stop early because going on could not change its verdict.

use super::timeline::steps_of;
use crate::math::Vec3;
use crate::scene::{Data, ObjectHandles};

/// Interval \[s\] between two measurements of the object by the watches that
/// end a stage early (the hold, the disturbance test's release and pushes, the
/// placement's fall): 10 ms, rounded to whole time steps.
const CHECK_INTERVAL: f64 = 0.01;

/// Time steps of `dt` \[s\] between two measurements: [`CHECK_INTERVAL`] rounded
/// to whole steps (3 at the scene's 4 ms).
pub(super) fn check_steps(dt: f64) -> usize {
    steps_of(CHECK_INTERVAL, dt)
}

/// The steps between the measurements of a stage of `seconds` \[s\]: runs of
/// [`check_steps`] and a shorter last one, so that they add up to the stage's
/// own number of steps, `steps_of(seconds, dt)`.
pub(super) fn check_runs(seconds: f64, dt: f64) -> impl Iterator<Item = usize> {
    let (total, every) = (steps_of(seconds, dt), check_steps(dt));
    (0..total)
        .step_by(every)
        .map(move |done| every.min(total - done))
}

/// The speed bound ‖v‖ + ‖ω‖ ρ \[m/s\] of every point of the object in `data`:
/// v and ω from its free joint's `qvel` (the body origin's linear velocity,
/// world frame, and the angular velocity, body frame), ρ its
/// [`object_radius`].
pub(super) fn object_speed(data: &Data, object: &ObjectHandles) -> f64 {
    let qvel = &data.qvel()[object.dof_adr..object.dof_adr + 6];
    let v = Vec3::new(qvel[0], qvel[1], qvel[2]).norm();
    let w = Vec3::new(qvel[3], qvel[4], qvel[5]).norm();
    v + w * object_radius(data, object)
}

/// ρ = maxᵢ ‖geom_posᵢ‖ + `geom_rboundᵢ` \[m\] over the object's geoms: the
/// farthest any point of the object lies from its body's origin.
pub(super) fn object_radius(data: &Data, object: &ObjectHandles) -> f64 {
    let model = data.model();
    object
        .geoms
        .iter()
        .map(|g| Vec3::from(model.geom_pos()[g.0]).norm() + model.geom_rbound()[g.0])
        .fold(0.0, f64::max)
}

/// Watches a speed for rest: slower than `speed` for at least `duration` \[s\]
/// without a break.
pub(super) struct RestWatch {
    speed: f64,
    duration: f64,
    slow_since: Option<f64>,
}

impl RestWatch {
    /// A watch for slower than `speed` \[m/s\] during `duration` \[s\].
    pub(super) fn new(speed: f64, duration: f64) -> Self {
        Self {
            speed,
            duration,
            slow_since: None,
        }
    }

    /// Records the `speed` measured at time `now` \[s\]; true once every speed
    /// since `now − duration` has been below the bound.
    pub(super) fn at_rest(&mut self, now: f64, speed: f64) -> bool {
        let since = self.slow_since;
        self.slow_since = (speed < self.speed).then(|| since.unwrap_or(now));
        self.slow_since
            .is_some_and(|since| now - since >= self.duration)
    }
}

/// Whether a running maximum `value` that grows by at most `growth` from now on
/// has a settled verdict against every one of `limits`: each limit is either
/// already reached (a maximum never falls back below it) or out of reach,
/// value + growth < limit.
pub(super) fn verdict_settled(value: f64, growth: f64, limits: &[f64]) -> bool {
    limits
        .iter()
        .all(|&limit| value >= limit || value + growth < limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_needs_the_whole_duration_without_a_break() {
        let mut watch = RestWatch::new(0.01, 0.2);
        assert!(!watch.at_rest(0.0, 0.005));
        assert!(!watch.at_rest(0.1, 0.005));
        assert!(!watch.at_rest(0.15, 0.05), "a fast sample breaks the rest");
        assert!(!watch.at_rest(0.2, 0.005));
        assert!(!watch.at_rest(0.35, 0.005));
        assert!(watch.at_rest(0.4, 0.005));
        assert!(!watch.at_rest(0.41, 0.01), "the bound itself is not slower");
    }

    #[test]
    fn checks_are_10_ms_apart_in_whole_steps() {
        assert_eq!(check_steps(0.002), 5);
        assert_eq!(check_steps(0.004), 3);
        assert_eq!(check_steps(0.05), 1);
        let runs: Vec<usize> = check_runs(2.0, 0.004).collect();
        assert_eq!(runs.iter().sum::<usize>(), 500, "2 s in 4 ms steps");
        assert_eq!((runs.len(), runs[0], runs[166]), (167, 3, 2));
        assert_eq!(check_runs(0.5, 0.002).collect::<Vec<_>>(), vec![5; 50]);
    }

    #[test]
    fn a_verdict_settles_when_every_limit_is_reached_or_out_of_reach() {
        assert!(verdict_settled(0.01, 0.002, &[0.02, 0.05]));
        assert!(!verdict_settled(0.019, 0.002, &[0.02, 0.05]));
        assert!(verdict_settled(0.03, 0.002, &[0.02, 0.05]));
        assert!(!verdict_settled(0.049, 0.002, &[0.02, 0.05]));
        assert!(verdict_settled(0.06, 1.0, &[0.02, 0.05]));
    }
}
