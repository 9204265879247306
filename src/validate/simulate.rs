//! Stepping with a check for numerical blow-ups.

use std::cell::Cell;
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

thread_local! {
    /// Steps taken by [`step_checked`] on this thread, and their nanoseconds.
    static THREAD_STEPS: Cell<(u64, u64)> = const { Cell::new((0, 0)) };
}

/// [`step_clock`] for the calling thread alone: the steps [`step_checked`]
/// has taken on it and their wall-clock time \[s\], whatever other threads
/// step meanwhile (what `bench dataset` times each thread's steps by when
/// several step at once).
pub fn thread_step_clock() -> (u64, f64) {
    let (steps, nanos) = THREAD_STEPS.get();
    (steps, nanos as f64 * 1e-9)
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
    /// The object, as placed, overlaps the world (it was put into the table).
    #[error(
        "the object as placed overlaps `{other}` by {:.1} mm (more than {:.0} mm): put it on the table, not into it",
        depth * 1e3,
        crate::validate::settle::MAX_START_OVERLAP * 1e3
    )]
    ObjectOverlaps {
        /// The deepest overlap \[m\].
        depth: f64,
        /// The geom it overlaps most.
        other: String,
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
    let nanos = started.elapsed().as_nanos() as u64;
    STEPS.fetch_add(taken, Ordering::Relaxed);
    STEP_NANOS.fetch_add(nanos, Ordering::Relaxed);
    THREAD_STEPS.set({
        let (s, n) = THREAD_STEPS.get();
        (s + taken, n + nanos)
    });
    result
}

/// Whether MuJoCo has flagged a bad acceleration or reset a diverged state.
fn diverged_warning(data: &Data) -> bool {
    use mujoco_rs::prelude::MjtWarning;
    let w = &data.ffi().warning;
    w[MjtWarning::mjWARN_BADQACC as usize].number > 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectSpec, Scene};

    #[test]
    fn each_thread_counts_its_own_steps_and_the_process_all() {
        let (all0, _) = step_clock();
        let counted: Vec<u64> = std::thread::scope(|s| {
            let run = |steps: usize| {
                move || {
                    let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
                    let (n0, t0) = thread_step_clock();
                    step_checked(&mut scene.start_data(), steps).unwrap();
                    let (n1, t1) = thread_step_clock();
                    assert!(t1 > t0);
                    n1 - n0
                }
            };
            let (a, b) = (s.spawn(run(7)), s.spawn(run(11)));
            vec![a.join().unwrap(), b.join().unwrap()]
        });
        assert_eq!(counted, [7, 11]);
        assert!(step_clock().0 - all0 >= 18);
    }
}
