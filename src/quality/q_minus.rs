//! Q−: how far the hull of the wrenches reaches from the origin along K directions, one
//! small linear program per direction (an exact dense simplex, [`super::simplex`]).

use super::directions::DirectionSet;
use super::error::QualityError;
use super::grasp_matrix::GraspMatrix;
use super::simplex::ReachSimplex;

/// Reaches r ≤ 1e-7 (wrench units) are reported as exactly 0, so that a rounding residual
/// never makes Q− negative for an origin on the hull's boundary.
pub const REACH_TOL: f64 = 1e-7;

/// The outcome of the LP along one direction d.
#[derive(Debug, Clone, PartialEq)]
pub enum Reach {
    /// r = max{r ≥ 0 : r·d ∈ conv{gᵢ}} (0 when below [`REACH_TOL`]).
    Distance(f64),
    /// No r ≥ 0 has r·d in the hull: the ray from the origin misses it, so the origin is
    /// outside the hull.
    Infeasible,
    /// The simplex stopped without an answer (floating-point trouble; the text says how).
    Failed(String),
}

/// Q− of a grasp: a number, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub enum QMinus {
    /// Q− = −minₖ rₖ ≤ 0 over all K directions; negative exactly when every ray leaves the
    /// origin into the hull, i.e. the origin is strictly inside (force closure).
    Value(f64),
    /// Some LP had no solution; the text names the direction and the cause.
    Unavailable(String),
}

impl QMinus {
    /// The number, if there is one.
    pub fn value(&self) -> Option<f64> {
        match self {
            Self::Value(v) => Some(*v),
            Self::Unavailable(_) => None,
        }
    }

    /// Why there is no number, if there is none.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Self::Value(_) => None,
            Self::Unavailable(reason) => Some(reason),
        }
    }
}

/// Q− = −minₖ rₖ, with rₖ = max r subject to r·dₖ = Gα, Σα = 1, α ≥ 0, r ≥ 0 for each
/// direction dₖ of `directions` (see [`reaches`]).
///
/// Because the directions positively span ℝ⁶ (they include ±eᵢ), every LP is feasible iff the
/// origin lies in conv{gᵢ}, and then ε ≤ minₖ rₖ ≤ √6 · ε (ε of
/// [`epsilon`](super::epsilon::epsilon)), so Q− < 0 ⇔ the origin is strictly inside. Stops at
/// the first direction without a solution and reports it as [`QMinus::Unavailable`].
///
/// # Errors
/// None at present: the exact simplex always answers (a [`Reach::Failed`] becomes
/// [`QMinus::Unavailable`]). The `Result` keeps room for solver errors.
pub fn q_minus(g: &GraspMatrix, directions: &DirectionSet) -> Result<QMinus, QualityError> {
    let mut lp = ReachSimplex::new(g);
    let mut min_reach = f64::INFINITY;
    for (k, d) in directions.as_slice().iter().enumerate() {
        match lp.solve(d) {
            Reach::Distance(r) => min_reach = min_reach.min(r),
            Reach::Infeasible => {
                return Ok(QMinus::Unavailable(format!(
                    "LP infeasible along direction {k} of {}: the origin is outside the convex hull of the wrenches",
                    directions.len()
                )));
            }
            Reach::Failed(status) => {
                return Ok(QMinus::Unavailable(format!(
                    "LP solver stopped with status {status} along direction {k} of {}",
                    directions.len()
                )));
            }
        }
    }
    // 0.0 − r rather than −r, so that r = 0 gives +0.0 and not −0.0.
    Ok(QMinus::Value(0.0 - min_reach))
}

/// rₖ for every direction dₖ: the LP max r s.t. r·dₖ = Gα, 1ᵀα = 1, α ≥ 0, r ≥ 0, with
/// α ∈ ℝᴺ, over the hull conv{gᵢ} (units of the wrench rows; dₖ of unit length).
///
/// Solved exactly by a dense two-phase simplex on its 7 equality rows (Dantzig's rule,
/// Bland's on degenerate runs, so no cycling): phase 1, which finds weights α with Gα = 0 (the
/// origin as a convex combination), does not involve dₖ and is done once; each direction then
/// starts from that basis and pivots r in, about 6 pivots on a 7 × (N + 9) tableau for
/// N = 32. The answer is a vertex of the LP, accurate to rounding (≈1e-15 relative), not to an
/// interior-point tolerance. When the origin is outside the hull, phase 1 continues per direction with r
/// allowed, and ends [`Reach::Infeasible`] when the ray misses the hull.
///
/// # Errors
/// As [`q_minus`].
pub fn reaches(g: &GraspMatrix, directions: &DirectionSet) -> Result<Vec<Reach>, QualityError> {
    let mut lp = ReachSimplex::new(g);
    Ok(directions.as_slice().iter().map(|d| lp.solve(d)).collect())
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix6xX;

    use super::super::grasp_matrix::Wrench;
    use super::*;

    fn from_columns(cols: &[Wrench]) -> GraspMatrix {
        GraspMatrix::from_wrenches(Matrix6xX::from_columns(cols)).unwrap()
    }

    /// The cross-polytope conv{±s eᵢ}: its boundary is ‖x‖₁ = s, so the ray along a unit d
    /// leaves it at r = s/‖d‖₁, and Q− = −s / maxₖ ‖dₖ‖₁.
    #[test]
    fn cross_polytope_reach_is_s_over_l1_norm() {
        let s = 0.7;
        let cols: Vec<Wrench> = (0..12)
            .map(|j| if j % 2 == 0 { s } else { -s } * Wrench::ith(j / 2, 1.0))
            .collect();
        let g = from_columns(&cols);
        let dirs = DirectionSet::default();
        for (d, reach) in dirs.as_slice().iter().zip(reaches(&g, &dirs).unwrap()) {
            let Reach::Distance(r) = reach else {
                panic!("{reach:?}")
            };
            assert!(
                (r - s / d.lp_norm(1)).abs() < 1e-6,
                "{r} vs {}",
                s / d.lp_norm(1)
            );
        }
        let max_l1 = dirs
            .as_slice()
            .iter()
            .map(|d| d.lp_norm(1))
            .fold(0.0, f64::max);
        let q = q_minus(&g, &dirs).unwrap().value().unwrap();
        assert!((q + s / max_l1).abs() < 1e-6);
    }

    /// The hypercube conv{(±1, …, ±1)}: boundary ‖x‖∞ = 1, r = 1/‖d‖∞ ≥ 1 with equality on the
    /// axes, so Q− = −1.
    #[test]
    fn hypercube_q_minus_is_minus_one() {
        let cols: Vec<Wrench> = (0..64u32)
            .map(|bits| Wrench::from_fn(|i, _| if bits >> i & 1 == 1 { 1.0 } else { -1.0 }))
            .collect();
        let q = q_minus(&from_columns(&cols), &DirectionSet::default()).unwrap();
        assert!((q.value().unwrap() + 1.0).abs() < 1e-6, "{q:?}");
    }

    /// A single wrench e₀: the origin is outside the hull and the LP along e₁ is infeasible.
    #[test]
    fn origin_outside_is_unavailable_with_reason() {
        let g = from_columns(&[Wrench::ith(0, 1.0)]);
        let dirs = DirectionSet::default();
        let q = q_minus(&g, &dirs).unwrap();
        assert_eq!(q.value(), None);
        assert!(
            q.reason().unwrap().contains("infeasible along direction 1"),
            "{q:?}"
        );
        // Along +e₀ the ray hits the point itself: r = 1.
        let r = reaches(&g, &dirs).unwrap();
        assert!(
            matches!(r[0], Reach::Distance(x) if (x - 1.0).abs() < 1e-6),
            "{:?}",
            r[0]
        );
        assert_eq!(r[1], Reach::Infeasible);
    }

    /// The segment from e₀ to 3e₀ does not contain the origin: along +e₀ the ray enters it at
    /// r = 1 and leaves at r = 3 (phase 1 per direction, then phase 2), along −e₀ it misses.
    #[test]
    fn ray_through_a_hull_away_from_the_origin() {
        let g = from_columns(&[Wrench::ith(0, 1.0), Wrench::ith(0, 3.0)]);
        let r = reaches(&g, &DirectionSet::default()).unwrap();
        assert!(
            matches!(r[0], Reach::Distance(x) if (x - 3.0).abs() < 1e-12),
            "{:?}",
            r[0]
        );
        assert!(r[1..].iter().all(|x| *x == Reach::Infeasible), "{r:?}");
    }

    /// Origin on the boundary (conv{±e₀}, a segment): rays off the segment stop at r = 0, so
    /// Q− = 0, not negative.
    #[test]
    fn origin_on_boundary_gives_zero() {
        let g = from_columns(&[Wrench::ith(0, 1.0), Wrench::ith(0, -1.0)]);
        let q = q_minus(&g, &DirectionSet::default()).unwrap();
        assert_eq!(q, QMinus::Value(0.0));
        assert!(q.value().unwrap().is_sign_positive());
    }
}
