//! Reference implementations for the tests: the previous solvers, kept to cross-check the
//! exact methods on random grasps (Clarabel's interior-point LP for Q−'s reaches, Qhull's
//! hull for ε).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use qhull::QhBuilder;

use super::grasp_matrix::{GraspMatrix, Wrench};

/// r(d) by Clarabel on the dual LP r = min{t : u·gᵢ ≤ t ∀i, u·d ≥ 1} over (u, t) ∈ ℝ⁷;
/// `None` when the dual is unbounded (the ray misses the hull). Accurate to ≈1e-8.
pub fn clarabel_reach(g: &GraspMatrix, d: &Wrench) -> Option<f64> {
    let n = g.n_wrenches();
    // Column j < 6 of A holds G[j, ·] then −dⱼ; column 6 holds −1 in rows 0..N.
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for (row, dj) in g.columns().row_iter().zip(d.iter()) {
        rowval.extend(0..=n);
        nzval.extend(row.iter().copied().chain([-dj]));
        colptr.push(rowval.len());
    }
    rowval.extend(0..n);
    nzval.extend(std::iter::repeat_n(-1.0, n));
    colptr.push(rowval.len());
    let a = CscMatrix::new(n + 1, 7, colptr, rowval, nzval);
    let mut b = vec![0.0; n + 1];
    b[n] = -1.0;
    let q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let p = CscMatrix::zeros((7, 7));
    let cones = [NonnegativeConeT(n + 1)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x[6]),
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => None,
        status => panic!("Clarabel stopped with {status:?}"),
    }
}

/// (minₓ dₓ, number of facets) over the facets {w : nₓ·w = dₓ} of conv{gᵢ} by Qhull (default
/// options: merged facets), for a full-dimensional G.
pub fn qhull_nearest_facet(g: &GraspMatrix) -> (f64, usize) {
    let hull = QhBuilder::default()
        .build_managed(6, g.columns().as_slice().to_vec())
        .unwrap();
    let distances: Vec<f64> = hull.facets().map(|f| -f.offset()).collect();
    (
        distances.iter().copied().fold(f64::INFINITY, f64::min),
        distances.len(),
    )
}

/// min cᵀx s.t. A x = b, x ≥ 0 by Clarabel; `None` unless solved.
pub fn clarabel_minimize(
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DVector<f64>,
    c: &nalgebra::DVector<f64>,
) -> Option<f64> {
    use clarabel::solver::ZeroConeT;
    let (m, n) = a.shape();
    // Rows: A x = b (zero cone), then −x + s = 0, s ≥ 0.
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..m {
            if a[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(a[(i, j)]);
            }
        }
        rowval.push(m + j);
        nzval.push(-1.0);
        colptr.push(rowval.len());
    }
    let big_a = CscMatrix::new(m + n, n, colptr, rowval, nzval);
    let rhs: Vec<f64> = b
        .iter()
        .copied()
        .chain(std::iter::repeat_n(0.0, n))
        .collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let p = CscMatrix::zeros((n, n));
    let q: Vec<f64> = c.iter().copied().collect();
    let cones = [ZeroConeT(m), NonnegativeConeT(n)];
    let mut solver = DefaultSolver::new(&p, &q, &big_a, &rhs, &cones, settings).unwrap();
    solver.solve();
    matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    )
    .then(|| solver.solution.obj_val)
}
