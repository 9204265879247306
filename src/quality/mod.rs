//! Grasp quality: friction cones, the grasp matrix and three force-closure metrics.
//!
//! Pure mathematics over nalgebra (the tests cross-check against Clarabel and Qhull); nothing
//! here touches MuJoCo.
//!
//! # Model
//! A [`Contact`] i has position pᵢ \[m\], inward unit normal nᵢ and tangents t₁, t₂ = n × t₁.
//! Its [`FrictionCone`] (coefficient μ, m edges) is linearised by the edge forces
//! fₖ = n + μ(cos(2πk/m) t₁ + sin(2πk/m) t₂) \[N per N of normal force\] (μ = 0: f₀ = n).
//! Each edge gives one [`Wrench`] column of the [`GraspMatrix`] G (6 × N),
//! g = \[f; λ (p − c) × f\]: force \[N\] over torque \[N·m\] about the centre c, times the torque
//! scale λ \[1/m\] (default 1). The L1 grasp wrench space is W = conv{gᵢ}: the wrenches the
//! contacts can apply with total normal force 1 N. The grasp is in force closure when W
//! contains a ball around the origin.
//!
//! # Metrics
//! * [`q_plus`]: Q+ = min{‖Gα‖₂ : α ≥ 0, Σα = 1}, the distance from the origin to W (Wolfe's
//!   min-norm-point method, exact active set). Q+ = 0 is *necessary* for force closure.
//! * [`q_minus`]: Q− = −minₖ rₖ, rₖ = max{r ≥ 0 : r·dₖ ∈ W} along K unit directions dₖ that
//!   positively span ℝ⁶ ([`DirectionSet`], ±eᵢ first, default K = 20), one small LP each,
//!   solved exactly by a dense simplex warm-started across the directions. Q− < 0 is
//!   *sufficient* (the origin is strictly inside); Q− = 0 is marginal; no value (with a
//!   reason) when some LP is infeasible, i.e. the origin is outside W.
//! * [`epsilon`]: Ferrari–Canny ε = max{ρ : B(0, ρ) ⊆ W} = minₓ dₓ over the facets
//!   {w : nₓ·w = dₓ} of W (all of them, exactly, by the double-description method), 0 when
//!   the origin is not strictly inside or W is flat. [`epsilon_upper_bound`] bounds it from
//!   above by the support function h(u) = maxᵢ u·gᵢ.
//!
//! They agree: Q+ > 0 ⇒ ε = 0 and Q− has no value; Q+ = 0 ⇔ every rₖ exists; and, since the
//! directions contain ±eᵢ, ε ≤ −Q− ≤ √6 · ε (up to [`REACH_TOL`]). [`evaluate`] computes all
//! of them for a [`GraspInput`] and decides force closure as rank G = 6 and
//! ε > [`FORCE_CLOSURE_TOL`].
//!
//! # Limits
//! μ ≤ [`MAX_MU`] (10), at most [`MAX_CONTACTS`] (64) contacts and [`MAX_WRENCHES`] (256)
//! wrench columns, coordinates within ±[`MAX_COORDINATE`] (1e6 m), λ ≤ [`MAX_TORQUE_SCALE`]
//! (1e6 /m), and a hull of at most [`MAX_HULL_RAYS`] (40 000) facets at any stage, so every
//! metric ends in bounded time on any input; normals and tangents of any finite non-zero
//! length are normalised without overflow.
//!
//! # Example
//! ```
//! # use dexgrasp::quality::{evaluate, GraspInput};
//! let input: GraspInput = serde_json::from_str(r#"{"mu": 0.5, "contacts": [
//!     {"position": [0.05, 0, 0], "normal": [-1, 0, 0]},
//!     {"position": [-0.05, 0, 0], "normal": [1, 0, 0]}]}"#).unwrap();
//! let report = evaluate(&input).unwrap();
//! assert!(!report.force_closure && report.rank == 5); // no torque about the contact line
//! ```
#![warn(missing_docs)]

mod contact;
mod directions;
mod epsilon;
mod error;
mod grasp_matrix;
mod hull;
mod lp;
mod q_minus;
mod q_plus;
mod report;
mod simplex;
mod support;

#[cfg(test)]
mod properties;
#[cfg(test)]
pub(crate) mod reference;

pub use contact::{Contact, FrictionCone, MAX_CONE_EDGES, MAX_MU, MIN_VECTOR_NORM, ObjectSide};
pub use directions::{
    DEFAULT_DIRECTIONS, DirectionSet, MAX_DIRECTIONS, MIN_DIRECTIONS, sphere_directions,
};
pub use epsilon::{Epsilon, epsilon};
pub use error::{ContactError, QualityError};
pub use grasp_matrix::{GraspMatrix, RANK_RTOL, Wrench, numerical_rank, wrench};
pub use hull::MAX_HULL_RAYS;
pub use lp::{LpOutcome, minimize};
pub use q_minus::{QMinus, REACH_TOL, Reach, q_minus, reaches};
pub use q_plus::{MinNormPoint, OPTIMALITY_RTOL, min_norm_point, min_norm_point_from, q_plus};
pub use report::{
    ContactInput, DEFAULT_CONE_EDGES, DEFAULT_MU, DEFAULT_TORQUE_SCALE, FORCE_CLOSURE_TOL,
    GraspInput, MAX_CONTACTS, MAX_COORDINATE, MAX_TORQUE_SCALE, MAX_WRENCHES, QualityReport,
    evaluate, evaluate_matrix,
};
pub use support::{epsilon_upper_bound, support};
