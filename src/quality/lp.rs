//! A small dense two-phase simplex for linear programs in standard form,
//! min cᵀx s.t. A x = b, x ≥ 0: Dantzig's rule for each phase's first
//! [`DANTZIG_PIVOTS`] pivots, then Bland's rule (no cycling). Sized for the
//! hand's hold check (tens of rows and columns); not a general-purpose solver.

use nalgebra::{DMatrix, DVector};

/// Smallest magnitude of a pivot element and of a reduced cost that improves.
const TOL: f64 = 1e-10;
/// Phase 1 counts as feasible when the artificials sum to at most this
/// (relative to 1 + ‖b‖∞).
const FEASIBLE: f64 = 1e-8;
/// Pivots allowed per column of the tableau.
const PIVOTS_PER_COLUMN: usize = 50;
/// Pivots of a phase that enter the most negative reduced cost (Dantzig's
/// rule, fewer pivots); Bland's rule after them, which cannot cycle.
const DANTZIG_PIVOTS: usize = 100;

/// The outcome of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub enum LpOutcome {
    /// An optimum x and its value cᵀx.
    Optimal {
        /// The minimiser.
        x: DVector<f64>,
        /// cᵀx.
        value: f64,
    },
    /// No x ≥ 0 satisfies A x = b.
    Infeasible,
    /// cᵀx decreases without bound.
    Unbounded,
    /// The pivot cap was hit (floating-point trouble).
    IterationLimit,
    /// The answer misses A x = b or x ≥ 0 by more than 1e-8
    /// (relative to 1 + ‖b‖∞): rounding has spoilt the tableau.
    Inaccurate,
}

/// The tableau [A | I | b] with its basis, rows flipped so that b ≥ 0;
/// stored row by row, so that a pivot's row operations run over contiguous
/// memory.
struct Tableau {
    t: Vec<f64>,
    rows: usize,
    width: usize,
    basis: Vec<usize>,
    /// Columns 0..n are x; n..n + m the artificials; the last the right-hand side.
    n: usize,
}

impl Tableau {
    fn new(a: &DMatrix<f64>, b: &DVector<f64>) -> Self {
        let (m, n) = a.shape();
        let width = n + m + 1;
        let mut t = vec![0.0; m * width];
        for i in 0..m {
            let sign = if b[i] < 0.0 { -1.0 } else { 1.0 };
            let row = &mut t[i * width..(i + 1) * width];
            for j in 0..n {
                row[j] = sign * a[(i, j)];
            }
            row[n + i] = 1.0;
            row[n + m] = sign * b[i];
        }
        Self {
            t,
            rows: m,
            width,
            basis: (n..n + m).collect(),
            n,
        }
    }

    fn at(&self, i: usize, j: usize) -> f64 {
        self.t[i * self.width + j]
    }

    fn row(&self, i: usize) -> &[f64] {
        &self.t[i * self.width..(i + 1) * self.width]
    }

    fn rhs(&self) -> usize {
        self.width - 1
    }

    fn pivot(&mut self, row: usize, col: usize) {
        let width = self.width;
        let (before, rest) = self.t.split_at_mut(row * width);
        let (pivot_row, after) = rest.split_at_mut(width);
        let p = pivot_row[col];
        for v in pivot_row.iter_mut() {
            *v /= p;
        }
        for other in before
            .chunks_exact_mut(width)
            .chain(after.chunks_exact_mut(width))
        {
            let f = other[col];
            if f != 0.0 {
                for (v, &r) in other.iter_mut().zip(pivot_row.iter()) {
                    *v -= f * r;
                }
            }
        }
        self.basis[row] = col;
    }

    /// Reduced costs d_j = c_j − Σᵢ c_{B(i)} T[i][j] over the columns
    /// `0..cols`, and the objective value Σᵢ c_{B(i)} bᵢ.
    fn reduced(&self, cost: &[f64], cols: usize) -> (Vec<f64>, f64) {
        let c = |j: usize| cost.get(j).copied().unwrap_or(0.0);
        let mut d: Vec<f64> = (0..cols).map(c).collect();
        let mut value = 0.0;
        for (i, &bi) in self.basis.iter().enumerate() {
            let cb = c(bi);
            if cb != 0.0 {
                let row = self.row(i);
                for (dj, &tij) in d.iter_mut().zip(row) {
                    *dj -= cb * tij;
                }
                value += cb * row[self.rhs()];
            }
        }
        (d, value)
    }

    /// Minimises Σ cost_j x_j with columns `0..cols` allowed to enter.
    fn optimise(&mut self, cost: &[f64], cols: usize) -> Result<(), LpOutcome> {
        for pivots in 0..PIVOTS_PER_COLUMN * self.width {
            let (d, _) = self.reduced(cost, cols);
            let improving = (0..cols).filter(|&j| d[j] < -TOL);
            let entering = if pivots < DANTZIG_PIVOTS {
                improving.min_by(|&i, &k| d[i].total_cmp(&d[k]))
            } else {
                improving.min()
            };
            let Some(col) = entering else {
                return Ok(());
            };
            let rhs = self.rhs();
            let row = (0..self.rows)
                .filter(|&i| self.at(i, col) > TOL)
                .min_by(|&i, &k| {
                    let (ri, rk) = (
                        self.at(i, rhs) / self.at(i, col),
                        self.at(k, rhs) / self.at(k, col),
                    );
                    ri.total_cmp(&rk).then(self.basis[i].cmp(&self.basis[k]))
                })
                .ok_or(LpOutcome::Unbounded)?;
            self.pivot(row, col);
        }
        Err(LpOutcome::IterationLimit)
    }
}

/// Solves min cᵀx s.t. A x = b, x ≥ 0 (A m × n, b of m, c of n): phase 1
/// minimises the sum of one artificial per row, phase 2 minimises cᵀx from
/// its basis with the artificials out (a row left with its artificial basic
/// at 0 is redundant). The entering column is the most negative reduced
/// cost for a phase's first 100 pivots, then the first
/// negative one (Bland's rule); the leaving row the least ratio, the lowest
/// basic column on a tie.
pub fn minimize(a: &DMatrix<f64>, b: &DVector<f64>, c: &DVector<f64>) -> LpOutcome {
    let (m, n) = a.shape();
    let mut tab = Tableau::new(a, b);
    let phase1: Vec<f64> = (0..n + m).map(|j| if j < n { 0.0 } else { 1.0 }).collect();
    if let Err(e) = tab.optimise(&phase1, n + m) {
        return e;
    }
    let (_, infeasibility) = tab.reduced(&phase1, 0);
    if infeasibility > FEASIBLE * (1.0 + b.amax()) {
        return LpOutcome::Infeasible;
    }
    for row in 0..m {
        if tab.basis[row] >= n
            && let Some(col) = (0..n).find(|&j| tab.at(row, j).abs() > TOL)
        {
            tab.pivot(row, col);
        }
    }
    let cost: Vec<f64> = c.iter().copied().collect();
    if let Err(e) = tab.optimise(&cost, tab.n) {
        return e;
    }
    let mut x = DVector::zeros(n);
    for (i, &bi) in tab.basis.iter().enumerate() {
        if bi < n {
            x[bi] = tab.at(i, tab.rhs());
        }
    }
    let tolerance = FEASIBLE * (1.0 + b.amax());
    if (a * &x - b).amax() > tolerance || x.min() < -tolerance {
        return LpOutcome::Inaccurate;
    }
    let value = c.dot(&x);
    LpOutcome::Optimal { x, value }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solve(a: &[&[f64]], b: &[f64], c: &[f64]) -> LpOutcome {
        let a = DMatrix::from_row_iterator(
            a.len(),
            a[0].len(),
            a.iter().flat_map(|r| r.iter().copied()),
        );
        minimize(&a, &DVector::from_row_slice(b), &DVector::from_row_slice(c))
    }

    fn optimum(outcome: LpOutcome) -> (Vec<f64>, f64) {
        match outcome {
            LpOutcome::Optimal { x, value } => (x.iter().copied().collect(), value),
            other => panic!("expected an optimum, got {other:?}"),
        }
    }

    #[test]
    fn a_unique_vertex_is_found() {
        // x + 2y = 4, 3x + y = 6: x = 1.6, y = 1.2.
        let (x, v) = optimum(solve(&[&[1.0, 2.0], &[3.0, 1.0]], &[4.0, 6.0], &[1.0, 1.0]));
        assert!(
            (x[0] - 1.6).abs() < 1e-9 && (x[1] - 1.2).abs() < 1e-9,
            "{x:?}"
        );
        assert!((v - 2.8).abs() < 1e-9);
    }

    #[test]
    fn inequalities_through_slacks_and_negative_right_hand_sides() {
        // min −x − y s.t. x + y + s₁ = 1, −x + s₂ = −0.25 (x ≥ 0.25): value −1.
        let (x, v) = optimum(solve(
            &[&[1.0, 1.0, 1.0, 0.0], &[-1.0, 0.0, 0.0, 1.0]],
            &[1.0, -0.25],
            &[-1.0, -1.0, 0.0, 0.0],
        ));
        assert!((v + 1.0).abs() < 1e-9 && x[0] >= 0.25 - 1e-9, "{x:?}");
        // min x: x ≥ 0.25 holds it at 0.25.
        let (x, _) = optimum(solve(
            &[&[1.0, 1.0, 1.0, 0.0], &[-1.0, 0.0, 0.0, 1.0]],
            &[1.0, -0.25],
            &[1.0, 0.0, 0.0, 0.0],
        ));
        assert!((x[0] - 0.25).abs() < 1e-9, "{x:?}");
    }

    #[test]
    fn redundant_rows_infeasible_and_unbounded_programs() {
        // The second row repeats the first.
        let (x, v) = optimum(solve(&[&[1.0, 1.0], &[2.0, 2.0]], &[1.0, 2.0], &[1.0, 2.0]));
        assert!((x[0] - 1.0).abs() < 1e-9 && (v - 1.0).abs() < 1e-9, "{x:?}");
        assert_eq!(
            solve(&[&[1.0, 1.0]], &[-1.0], &[1.0, 1.0]),
            LpOutcome::Infeasible
        );
        assert_eq!(
            solve(&[&[1.0, -1.0]], &[1.0], &[-1.0, 0.0]),
            LpOutcome::Unbounded
        );
    }
}
