//! Grasp synthesis: the seed's two-stage method with exact geometry.
//!
//! 1. **Pre-grasp** ([`pregrasp`]): the arm's IK puts the palm site at the
//!    object centre plus the starting distance H along the approach, palm
//!    facing the object (raised when the open hand would reach into the
//!    table), shifted back along the fingers and, from above, across them
//!    by the hand's `palm.shift` ([`SynthesisSettings::palm_shift`]; our
//!    Allegro's is 4 cm away from the thumb), hand in its open pre-shape.
//! 2. **Hand optimisation** ([`synthesize`]) over the hand's joints q, arm fixed:
//!    - before contact, L(q) = β Σᵢ (dᵢ(q) − g)², dᵢ the signed distance from
//!      digit i's nearest contact geom to the object geom (`mj_geomDistance`, exact for every
//!      convex shape) and g a small target gap; its gradient is analytic,
//!      ∂dᵢ/∂q = nᵢᵀ Jᵢ(q), nᵢ the unit separating direction at the nearest
//!      points and Jᵢ the translational Jacobian of the fingertip's nearest point.
//!      Solved by damped Gauss–Newton (Levenberg–Marquardt) within the joint limits,
//!      at most `max_iterations`, stopping early when the loss has not fallen by
//!      0.1 % in 15 iterations under one closure term;
//!    - after every digit touches (|dᵢ − g| ≤ touch tolerance), the
//!      force-closure term from [`crate::quality`] is added: γ·Q+ until Q+ falls
//!      below its threshold (its gradient by finite differences over the hand
//!      joints: a min-norm value with no closed form; the distance term's stays
//!      analytic), then Q− decides: closure when Q− ≤ −margin (Q− < 0 is
//!      sufficient for force closure);
//!    - every collision pair of a hand geom that MuJoCo would test
//!      ([`crate::scene::hand_pairs`]: finger–finger, finger–palm, hand–object,
//!      hand–table, hand–rest) is penalised quadratically when deeper than the
//!      allowance (the table: nearer than its clearance), with the same
//!      analytic gradient, and the descent goes on while a pair is deeper
//!      than [`SynthesisSettings::pair_tolerance`]; an answer with such a pair
//!      is not a success.
//!
//! 3. **Distance search**: steps 1–2 run for palm distances along the
//!    approach from H down to 0.09 m in 1 cm steps; the nearest palm whose
//!    open hand clears the object and the table and whose grasp closes wins
//!    (nearer palms wrap the fingers further around the object and hold
//!    heavier objects). With [`SynthesisSettings::distance_search`] off, H
//!    alone is tried: the seed's fixed-height method.
//! 4. **Approach choice**: each distance is tried for every approach of
//!    [`SynthesisSettings::approaches`] (default from the side, then from
//!    above), the earlier first. An approach from above is also tried turned
//!    about the vertical so that it pinches the object across its narrowest
//!    width ([`Approach::turned_to_narrowest`], when that is at least 5 mm
//!    narrower); of the two, the one that closes, or the more negative Q−,
//!    stands for the approach. The distances go nearest first, so the first
//!    grasp that closes is the one that wins, and the rest are not tried.
//!
//! The result reports Q+, Q−, ε, rank, per-finger distance and penetration,
//! every overlapping hand pair and the deepest, the loss history and the time;
//! when closure is not reached it says why.

mod hold;
mod motion;
mod objective;
mod optimize;
mod pregrasp;
mod variables;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use hold::{HoldCheck, hold_check};
pub use objective::{FingerContact, GraspQuality, PairPenetration};
pub use optimize::synthesize;
pub use pregrasp::{Approach, PreGrasp, pregrasp, preshape};

/// Settings of the synthesis, each with its default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SynthesisSettings {
    /// Starting distance H of the palm site from the object centre, along the
    /// approach (from above: its height above the centre) \[m\]; default 0.14.
    pub height: f64,
    /// The approaches searched, in order; of those that close, the palm
    /// nearest the object centre wins, the earlier on a tie (see
    /// [`synthesize`]). Each one within 45° of the vertical is also tried
    /// turned to the object's narrowest width ([`Approach::turned_to_narrowest`]).
    /// Must not be empty. Default: [`Approach::side`], then [`Approach::top`]
    /// (measured in `docs/benchmarks.md`, "Synthesis").
    pub approaches: Vec<Approach>,
    /// Shift s of the palm target along the finger direction \[m\]; default
    /// −0.06: the palm sits back toward the wrist so the object lies under the
    /// fingers and the thumb. Must be finite.
    pub palm_offset: f64,
    /// Shift w of the palm target across the approach, along b = f × a
    /// (finger direction × palm normal; for our Allegro the thumb's side;
    /// from above with the fingers along +x, b = +y) \[m\], for approaches
    /// within 45° of the vertical only; default `None`: the hand
    /// description's `palm.shift` (our Allegro's −0.04, 4 cm away from the
    /// thumb, so that the thumb presses opposite the middle of the finger
    /// row). Within ±[`MAX_PALM_SHIFT`]. The trials at five shifts are in
    /// `docs/benchmarks.md`, "Synthesis".
    pub palm_shift: Option<f64>,
    /// Friction coefficient μ of the metrics' cones; default 0.5 (half the simulated
    /// fingertip–object friction of 1.0, for margin).
    pub mu: f64,
    /// Cone edges m; default 8.
    pub cone_edges: usize,
    /// Q− directions K; default 20.
    pub q_minus_directions: usize,
    /// Q+ below which the necessary condition counts as met; default 1e-5.
    pub q_plus_threshold: f64,
    /// Margin of the sufficient condition: closure counts when Q− ≤ −margin;
    /// default 1e-3 (marginal grasps, Q− in (−1e-3, 0), mostly drop the object
    /// in physics: `docs/benchmarks.md`).
    pub q_minus_margin: f64,
    /// Target gap g between fingertip and surface \[m\]; default 0.0005.
    pub gap: f64,
    /// A fingertip touches when |d − g| ≤ this \[m\]; default 0.002.
    pub touch_tolerance: f64,
    /// Weight β of the distance term [1/m²]; default 1.
    pub beta: f64,
    /// Weight γ of the closure term; default 0.01.
    pub gamma: f64,
    /// Penetration allowed before it is penalised \[m\]; default 0.0005.
    pub penetration_allowance: f64,
    /// Clearance from the table below which hand geoms are penalised \[m\]; default 0.005.
    pub table_clearance: f64,
    /// Deepest overlap of any hand pair (hand–hand, hand–object, hand–table)
    /// that a successful grasp may have \[m\]; default 0.001 (BODex's 1 mm).
    /// Records written before it existed read as the default.
    #[serde(default = "default_pair_tolerance")]
    pub pair_tolerance: f64,
    /// Farthest a fingertip's nearest point on the object's convex parts may
    /// lie from the object's real surface (a decomposed mesh's triangles) in
    /// a successful grasp \[m\]; default 0.002. Records written before it
    /// existed read as the default.
    #[serde(default = "default_surface_tolerance")]
    pub surface_tolerance: f64,
    /// Iteration budget of the hand optimisation; default 150.
    pub max_iterations: usize,
    /// Search the palm distances from `height` down to 0.09 m, nearest first
    /// (see [`synthesize`]); default true. False: the seed's method, one
    /// distance, exactly `height`, as in its Table I. Why the search is the
    /// default: `docs/benchmarks.md`, *The starting-height table*.
    pub distance_search: bool,
}

fn default_pair_tolerance() -> f64 {
    SynthesisSettings::default().pair_tolerance
}

fn default_surface_tolerance() -> f64 {
    SynthesisSettings::default().surface_tolerance
}

impl Default for SynthesisSettings {
    fn default() -> Self {
        Self {
            height: 0.14,
            approaches: vec![Approach::side(), Approach::top()],
            palm_offset: -0.06,
            palm_shift: None,
            mu: 0.5,
            cone_edges: 8,
            q_minus_directions: 20,
            q_plus_threshold: 1e-5,
            q_minus_margin: 1e-3,
            gap: 0.0005,
            touch_tolerance: 0.002,
            beta: 1.0,
            gamma: 0.01,
            penetration_allowance: 0.0005,
            table_clearance: 0.005,
            pair_tolerance: 0.001,
            surface_tolerance: 0.002,
            max_iterations: 150,
            distance_search: true,
        }
    }
}

/// Largest starting height H \[m\] (the arm reaches about 1 m).
pub const MAX_HEIGHT: f64 = 1.0;
/// Largest |palm_offset| and |palm_shift| \[m\].
pub const MAX_PALM_SHIFT: f64 = 0.5;
/// Largest `max_iterations` of the hand's optimiser.
pub const MAX_ITERATIONS: usize = 10_000;

impl SynthesisSettings {
    /// Checks every setting: height in (0, [`MAX_HEIGHT`]] m, palm offset and shift within
    /// ±[`MAX_PALM_SHIFT`] m, μ ≤ [`MAX_MU`](crate::quality::MAX_MU), at most
    /// [`MAX_ITERATIONS`] iterations; the errors name the setting, its value and the range.
    pub fn validate(&self) -> Result<(), SynthesisError> {
        let positive = [
            ("height", self.height),
            ("q_plus_threshold", self.q_plus_threshold),
            ("touch_tolerance", self.touch_tolerance),
            ("beta", self.beta),
        ];
        let non_negative = [
            ("mu", self.mu),
            ("q_minus_margin", self.q_minus_margin),
            ("gap", self.gap),
            ("gamma", self.gamma),
            ("penetration_allowance", self.penetration_allowance),
            ("table_clearance", self.table_clearance),
            ("pair_tolerance", self.pair_tolerance),
            ("surface_tolerance", self.surface_tolerance),
        ];
        crate::math::check_settings(&positive, &non_negative)
            .map_err(SynthesisError::BadSettings)?;
        let ranges = [
            ("height", self.height, (0.0, MAX_HEIGHT)),
            (
                "palm_offset",
                self.palm_offset,
                (-MAX_PALM_SHIFT, MAX_PALM_SHIFT),
            ),
            ("mu", self.mu, (0.0, crate::quality::MAX_MU)),
        ];
        let shift = self
            .palm_shift
            .map(|w| ("palm_shift", w, (-MAX_PALM_SHIFT, MAX_PALM_SHIFT)));
        let ranges = ranges.into_iter().chain(shift);
        for (name, value, range) in ranges {
            crate::math::check_range(name, value, range, "")
                .map_err(SynthesisError::BadSettings)?;
        }
        if self.max_iterations > MAX_ITERATIONS {
            return Err(SynthesisError::BadSettings(format!(
                "max_iterations = {} is outside [1, {MAX_ITERATIONS}]",
                self.max_iterations
            )));
        }
        if self.approaches.is_empty() {
            return Err(SynthesisError::BadSettings(
                "approaches must name at least one approach".into(),
            ));
        }
        for approach in &self.approaches {
            approach.palm_orientation()?;
        }
        if self.max_iterations == 0 {
            return Err(SynthesisError::BadSettings(
                "max_iterations must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

/// What synthesis cannot even start on.
#[derive(Debug, thiserror::Error)]
pub enum SynthesisError {
    /// Bad settings.
    #[error("synthesis settings: {0}")]
    BadSettings(String),
    /// The scene lacks what synthesis needs.
    #[error("synthesis needs {0}")]
    Scene(String),
    /// The IK problem of the pre-grasp was malformed.
    #[error(transparent)]
    Ik(#[from] crate::ik::IkError),
    /// The quality module rejected the contacts.
    #[error("grasp quality: {0}")]
    Quality(#[from] crate::quality::QualityError),
}

fn full_opening() -> f64 {
    1.0
}

/// The outcome of a synthesis: the grasp and an honest account of it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SynthesisResult {
    /// Every digit touches, Q− ≤ −margin (force closure by the sufficient
    /// condition, with margin) and no hand pair overlaps by more than
    /// `pair_tolerance`.
    pub success: bool,
    /// Why it is not a success, when it is not.
    pub reason: Option<String>,
    /// The starting height H asked for \[m\].
    pub starting_height: f64,
    /// The palm height the grasp was synthesised from, ≤ H \[m\].
    pub grasp_height: f64,
    /// The pre-grasp.
    pub pregrasp: PreGrasp,
    /// The metrics at the final hand configuration (`None` when the contacts are undefined).
    pub quality: Option<GraspQuality>,
    /// Per-finger distance and penetration at the end.
    pub fingers: Vec<FingerContact>,
    /// Every hand pair that overlaps at the answer (the pairs MuJoCo
    /// collides: finger–finger, finger–palm, link–object, hand–table), deepest
    /// first; empty in records written before it existed.
    #[serde(default)]
    pub penetrating_pairs: Vec<PairPenetration>,
    /// The deepest of them \[m\], 0 when none overlaps (and in records
    /// written before it existed).
    #[serde(default)]
    pub max_pair_penetration: f64,
    /// Whether the hand's servos can hold the object statically at the
    /// fingertip contacts of the answer ([`hold_check`]); `None` when the
    /// contacts are undefined (and in records written before it existed).
    /// Reported, not part of [`Self::success`].
    #[serde(default)]
    pub hold: Option<HoldCheck>,
    /// Iterations of the hand optimisation.
    pub iterations: usize,
    /// Loss after each iteration.
    pub loss_history: Vec<f64>,
    /// Iteration at which all digits first touched.
    pub contact_iteration: Option<usize>,
    /// Wall-clock time of the synthesis (pre-grasp included) \[ms\].
    pub synthesis_ms: f64,
    /// Hand joint values \[rad\] by name.
    pub hand_joints: BTreeMap<String, f64>,
    /// Arm joint values \[rad\] by name.
    pub arm_joints: BTreeMap<String, f64>,
    /// Arm joint values, in `handles.arm_joints` order.
    #[serde(skip)]
    pub arm: Vec<f64>,
    /// Hand joint values, in `handles.hand_joints` order.
    #[serde(skip)]
    pub hand: Vec<f64>,
    /// The open hand at the pre-grasp, from which validation closes to
    /// [`Self::hand`]: q_grasp + α·(q_preshape − q_grasp), `handles.hand_joints` order.
    #[serde(skip)]
    pub hand_open: Vec<f64>,
    /// That opening α ∈ (0, 1] (1: the full pre-shape; less for flat objects).
    #[serde(default = "full_opening")]
    pub opening: f64,
    /// The whole configuration (nq).
    #[serde(skip)]
    pub qpos: Vec<f64>,
}
