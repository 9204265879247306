//! Q−: how far the hull of the wrenches reaches from the origin along K directions, one
//! linear program per direction (Clarabel).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};

use super::directions::DirectionSet;
use super::error::QualityError;
use super::grasp_matrix::{GraspMatrix, Wrench};

/// Reaches r ≤ 1e-7 (the LP's accuracy; wrench units) are reported as exactly 0, so that a
/// solver residual never makes Q− negative for an origin on the hull's boundary.
pub const REACH_TOL: f64 = 1e-7;

/// The outcome of the LP along one direction d.
#[derive(Debug, Clone, PartialEq)]
pub enum Reach {
    /// r = max{r ≥ 0 : r·d ∈ conv{gᵢ}} (0 when below [`REACH_TOL`]).
    Distance(f64),
    /// No r ≥ 0 has r·d in the hull: the ray from the origin misses it, so the origin is
    /// outside the hull.
    Infeasible,
    /// Clarabel stopped without an answer (its status, e.g. `MaxIterations`).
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
/// [`QualityError::Solver`] when Clarabel refuses the problem data (not expected for finite G).
pub fn q_minus(g: &GraspMatrix, directions: &DirectionSet) -> Result<QMinus, QualityError> {
    let mut lp = ReachLp::new(g)?;
    let mut min_reach = f64::INFINITY;
    for (k, d) in directions.as_slice().iter().enumerate() {
        match lp.solve(d)? {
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
/// Clarabel solves it in its dual form, which has 7 variables instead of N + 1:
/// rₖ = min{t : u·gᵢ ≤ t for all i, u·dₖ ≥ 1} over u ∈ ℝ⁶, t ∈ ℝ (u is the normal of a
/// supporting plane of the hull that the ray crosses at rₖ). The dual is always feasible; it
/// is unbounded exactly when the primal is infeasible (the ray misses the hull).
///
/// # Errors
/// As [`q_minus`].
pub fn reaches(g: &GraspMatrix, directions: &DirectionSet) -> Result<Vec<Reach>, QualityError> {
    let mut lp = ReachLp::new(g)?;
    directions.as_slice().iter().map(|d| lp.solve(d)).collect()
}

/// The dual LP of [`reaches`] in Clarabel's form: minimise qᵀz s.t. Az + s = b, s ∈ ℝ₊ᴺ⁺¹,
/// with z = \[u; t\], q = \[0₆; 1\], A = \[\[Gᵀ, −1\]; \[−dᵀ, 0\]\] ((N + 1) × 7),
/// b = \[0_N; −1\]. Only the last row, −dᵀ, changes between directions, so one factorisation
/// pattern serves all K solves.
struct ReachLp {
    solver: DefaultSolver<f64>,
    a_values: Vec<f64>,
    /// Index in `a_values` of A\[N, j\] = −dⱼ, for j = 0..5.
    d_slots: [usize; 6],
}

impl ReachLp {
    fn new(g: &GraspMatrix) -> Result<Self, QualityError> {
        let n = g.n_wrenches();
        let a = constraint_matrix(g);
        let d_slots = std::array::from_fn(|j| a.colptr[j] + n);
        let a_values = a.nzval.clone();
        let q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let mut b = vec![0.0; n + 1];
        b[n] = -1.0;
        let cones = [NonnegativeConeT(n + 1)];
        let p = CscMatrix::zeros((7, 7));
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, lp_settings()?).map_err(|e| {
            QualityError::Solver {
                message: e.to_string(),
            }
        })?;
        Ok(Self {
            solver,
            a_values,
            d_slots,
        })
    }

    /// Solves for direction `d` (any non-zero length; r is in units of ‖d‖).
    fn solve(&mut self, d: &Wrench) -> Result<Reach, QualityError> {
        for (&slot, di) in self.d_slots.iter().zip(d.iter()) {
            self.a_values[slot] = -di;
        }
        self.solver
            .update_A(&self.a_values)
            .map_err(|e| QualityError::Solver {
                message: e.to_string(),
            })?;
        self.solver.solve();
        let solution = &self.solver.solution;
        Ok(match solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let r = solution.x[6];
                Reach::Distance(if r <= REACH_TOL { 0.0 } else { r })
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => Reach::Infeasible,
            status => Reach::Failed(format!("{status:?}")),
        })
    }
}

/// A of [`ReachLp`] for d = 0, with every entry stored (also zeros, and the six −dⱼ) so the
/// sparsity pattern does not depend on the data: column j < 6 holds G\[j, ·\] then −dⱼ,
/// column 6 holds −1 in rows 0..N.
fn constraint_matrix(g: &GraspMatrix) -> CscMatrix<f64> {
    let n = g.n_wrenches();
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for row in g.columns().row_iter() {
        rowval.extend(0..=n);
        nzval.extend(row.iter().copied().chain([0.0]));
        colptr.push(rowval.len());
    }
    rowval.extend(0..n);
    nzval.extend(std::iter::repeat_n(-1.0, n));
    colptr.push(rowval.len());
    CscMatrix::new(n + 1, 7, colptr, rowval, nzval)
}

/// Quiet Clarabel settings: presolve off (data updates require it) and iterative refinement
/// off (it costs a third of the time on these 7-variable problems for no accuracy gain at
/// the 1e-8 tolerances).
fn lp_settings() -> Result<DefaultSettings<f64>, QualityError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .iterative_refinement_enable(false)
        .build()
        .map_err(|e| QualityError::Solver {
            message: e.to_string(),
        })
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix6xX;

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
