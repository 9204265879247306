//! A dense two-phase tableau simplex for the reach LPs of Q−, warm-started across directions.
//!
//! For G scaled to max |gᵢⱼ| = 1 (so every tolerance below is absolute), the LP along d is
//! max r s.t. Gα − r·d = 0, 1ᵀα = 1, α ≥ 0, r ≥ 0: seven equality rows over the N + 1
//! columns aⱼ = \[gⱼ; 1\] (the weights α) and \[−d; 0\] (the reach r). Only the r column depends
//! on d, so phase 1 over the α columns alone, which finds a convex combination with Gα = 0
//! when the origin lies in the hull, is solved once; every direction starts from its basis B,
//! whose inverse turns the new r column into B⁻¹\[−d; 0\] without refactorising.

use nalgebra::Matrix6xX;

use super::grasp_matrix::{GraspMatrix, Wrench};
use super::q_minus::{REACH_TOL, Reach};

/// Equality rows: six wrench rows and the convexity row 1ᵀα = 1.
const ROWS: usize = 7;

/// Smallest magnitude of a pivot element (tableau entries, G scaled to max |gᵢⱼ| = 1).
const PIVOT_TOL: f64 = 1e-9;

/// A reduced cost must be below −`COST_TOL` for its column to enter.
const COST_TOL: f64 = 1e-12;

/// Phase 1 ends feasible when the artificial variables sum to at most this.
const FEASIBILITY_TOL: f64 = 1e-9;

/// A pivot row with right-hand side at most this is degenerate: the step is 0.
const DEGENERATE_TOL: f64 = 1e-12;

/// Pivots allowed per phase, per column of the tableau (the pivot rule cannot cycle, so this
/// only guards against floating-point trouble).
const PIVOTS_PER_COLUMN: usize = 50;

/// What a phase of the simplex minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Σ artificials, with only the α columns allowed to enter (r = 0, no direction yet).
    FeasibleWeights,
    /// Σ artificials, with α and r allowed to enter.
    Feasible,
    /// −r, with α and r allowed to enter; basic artificials are held at 0.
    Reach,
}

/// Why a phase stopped without an optimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stop {
    /// The pivot cap was hit.
    IterationLimit,
    /// An improving column had no pivot row (impossible for these bounded LPs in exact
    /// arithmetic).
    Unbounded,
}

impl Stop {
    fn reach(self) -> Reach {
        Reach::Failed(
            match self {
                Self::IterationLimit => "simplex iteration limit",
                Self::Unbounded => "simplex found an unbounded ray (numerical trouble)",
            }
            .to_owned(),
        )
    }
}

/// The tableau B⁻¹\[A | I | b\] of the reach LP, A = \[\[G, −d\]; \[1ᵀ, 0\]\] with G scaled,
/// I the artificial columns and b = e₆, stored row-major, with the basic column of each row.
///
/// Columns 0..N are α, column N is r, columns N + 1..N + 8 are the artificials, and the last
/// column is the right-hand side (the values of the basic variables).
#[derive(Debug, Clone)]
struct Tableau {
    n: usize,
    width: usize,
    t: Vec<f64>,
    basis: [usize; ROWS],
}

impl Tableau {
    /// The starting tableau \[A | I | b\] with d = 0 and the artificials basic (B = I).
    fn new(columns: &Matrix6xX<f64>, scale: f64) -> Self {
        let n = columns.ncols();
        let width = n + 1 + ROWS + 1;
        let mut t = vec![0.0; ROWS * width];
        for (j, column) in columns.column_iter().enumerate() {
            for (i, &gij) in column.iter().enumerate() {
                t[i * width + j] = gij / scale;
            }
            t[6 * width + j] = 1.0;
        }
        for i in 0..ROWS {
            t[i * width + n + 1 + i] = 1.0;
        }
        t[6 * width + width - 1] = 1.0;
        Self {
            n,
            width,
            t,
            basis: std::array::from_fn(|i| n + 1 + i),
        }
    }

    fn at(&self, i: usize, j: usize) -> f64 {
        self.t[i * self.width + j]
    }

    fn rhs(&self, i: usize) -> f64 {
        self.at(i, self.width - 1)
    }

    fn is_artificial(&self, j: usize) -> bool {
        j > self.n
    }

    /// The column index of r.
    fn reach_column(&self) -> usize {
        self.n
    }

    /// Sets the r column to B⁻¹\[−d; 0\], read off the artificial block, which holds B⁻¹.
    fn set_direction(&mut self, d: &Wrench) {
        for i in 0..ROWS {
            let row = &self.t[i * self.width..(i + 1) * self.width];
            let value: f64 = (0..6).map(|k| -row[self.n + 1 + k] * d[k]).sum();
            self.t[i * self.width + self.n] = value;
        }
    }

    /// Cost cⱼ of column j in `phase`.
    fn cost(&self, phase: Phase, j: usize) -> f64 {
        match phase {
            Phase::FeasibleWeights | Phase::Feasible if self.is_artificial(j) => 1.0,
            Phase::Reach if j == self.reach_column() => -1.0,
            _ => 0.0,
        }
    }

    /// The columns that may enter the basis in `phase`.
    fn candidates(&self, phase: Phase) -> std::ops::Range<usize> {
        match phase {
            Phase::FeasibleWeights => 0..self.n,
            Phase::Feasible | Phase::Reach => 0..self.n + 1,
        }
    }

    /// The entering column: one with reduced cost cⱼ − c_Bᵀ B⁻¹aⱼ < −[`COST_TOL`], the most
    /// negative (Dantzig's rule), or the first (Bland's rule, which cannot cycle) when `bland`.
    fn entering(&self, phase: Phase, bland: bool) -> Option<usize> {
        let basic_cost: [f64; ROWS] = std::array::from_fn(|i| self.cost(phase, self.basis[i]));
        let mut improving = self.candidates(phase).filter_map(|j| {
            let reduced = self.cost(phase, j)
                - (0..ROWS)
                    .map(|i| basic_cost[i] * self.at(i, j))
                    .sum::<f64>();
            (reduced < -COST_TOL).then_some((j, reduced))
        });
        if bland {
            improving.next()
        } else {
            improving.min_by(|a, b| a.1.total_cmp(&b.1))
        }
        .map(|(j, _)| j)
    }

    /// The pivot row for entering column j: the minimum ratio bᵢ/tᵢⱼ over tᵢⱼ > [`PIVOT_TOL`],
    /// ties to the smallest basic column (Bland). In [`Phase::Reach`] a basic artificial (at
    /// 0) with |tᵢⱼ| > [`PIVOT_TOL`] blocks at ratio 0, so it never leaves 0.
    fn leaving(&self, phase: Phase, j: usize) -> Option<usize> {
        let ratio = |i: usize| {
            let tij = self.at(i, j);
            if phase == Phase::Reach && self.is_artificial(self.basis[i]) {
                (tij.abs() > PIVOT_TOL).then_some(0.0)
            } else {
                (tij > PIVOT_TOL).then(|| self.rhs(i).max(0.0) / tij)
            }
        };
        (0..ROWS)
            .filter_map(|i| ratio(i).map(|r| (i, r)))
            .min_by(|a, b| {
                a.1.total_cmp(&b.1)
                    .then(self.basis[a.0].cmp(&self.basis[b.0]))
            })
            .map(|(i, _)| i)
    }

    /// Gauss–Jordan pivot on (row p, column j): column j becomes e_p and enters the basis.
    fn pivot(&mut self, p: usize, j: usize) {
        let w = self.width;
        let inv = 1.0 / self.at(p, j);
        self.t[p * w..(p + 1) * w]
            .iter_mut()
            .for_each(|x| *x *= inv);
        let (before, rest) = self.t.split_at_mut(p * w);
        let (pivot_row, after) = rest.split_at_mut(w);
        for row in before.chunks_exact_mut(w).chain(after.chunks_exact_mut(w)) {
            let factor = row[j];
            if factor != 0.0 {
                row.iter_mut()
                    .zip(pivot_row.iter())
                    .for_each(|(x, &y)| *x -= factor * y);
            }
        }
        self.basis[p] = j;
    }

    /// Pivots until no column improves `phase`'s objective. Dantzig's rule, switching to
    /// Bland's after [`ROWS`] degenerate pivots in a row (bₚ ≤ [`DEGENERATE_TOL`] in the pivot
    /// row, so the objective does not move) until one moves it: Bland's rule cannot cycle,
    /// so every degenerate run ends, and the objective strictly decreases between runs, so no
    /// basis repeats.
    fn run(&mut self, phase: Phase) -> Result<(), Stop> {
        let mut degenerate = 0;
        for _ in 0..PIVOTS_PER_COLUMN * self.width {
            let Some(j) = self.entering(phase, degenerate >= ROWS) else {
                return Ok(());
            };
            let p = self.leaving(phase, j).ok_or(Stop::Unbounded)?;
            degenerate = if self.rhs(p) <= DEGENERATE_TOL {
                degenerate + 1
            } else {
                0
            };
            self.pivot(p, j);
        }
        Err(Stop::IterationLimit)
    }

    /// Σ of the basic artificials, the phase-1 objective (0 exactly when feasible).
    fn infeasibility(&self) -> f64 {
        (0..ROWS)
            .filter(|&i| self.is_artificial(self.basis[i]))
            .map(|i| self.rhs(i))
            .sum()
    }

    /// After a feasible phase 1, replaces each basic artificial (value ≤ [`FEASIBILITY_TOL`],
    /// set to 0) by the candidate column of `phase` with the largest |tᵢⱼ| > [`PIVOT_TOL`];
    /// rows with none are redundant (rank \[A\] < 7) and keep their artificial at 0.
    fn drive_out_artificials(&mut self, phase: Phase) {
        for i in 0..ROWS {
            if !self.is_artificial(self.basis[i]) {
                continue;
            }
            let last = i * self.width + self.width - 1;
            self.t[last] = 0.0;
            let best = self
                .candidates(phase)
                .map(|j| (j, self.at(i, j).abs()))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((j, _)) = best.filter(|&(_, m)| m > PIVOT_TOL) {
                self.pivot(i, j);
            }
        }
    }

    /// The value of r in the current basic solution (0 when r is non-basic).
    fn reach(&self) -> f64 {
        (0..ROWS)
            .find(|&i| self.basis[i] == self.reach_column())
            .map_or(0.0, |i| self.rhs(i).max(0.0))
    }
}

/// The reach LPs of one grasp matrix: phase 1 over the weights is done once, in [`new`].
///
/// [`new`]: ReachSimplex::new
#[derive(Debug, Clone)]
pub(super) struct ReachSimplex {
    /// max |gᵢⱼ| (wrench units), the factor G was divided by; 1 for G = 0.
    scale: f64,
    /// The tableau after phase 1 over α (artificials driven out when feasible), or why
    /// phase 1 stopped.
    start: Result<Tableau, Stop>,
    /// Whether the origin is in the hull (phase 1 over α reached 0).
    origin_inside: bool,
    /// Work copy of `start`, reused across directions.
    work: Option<Tableau>,
}

impl ReachSimplex {
    /// Scales G and runs phase 1 over the α columns.
    pub(super) fn new(g: &GraspMatrix) -> Self {
        let max_entry = g.columns().amax();
        let scale = if max_entry > 0.0 { max_entry } else { 1.0 };
        let mut tableau = Tableau::new(g.columns(), scale);
        let start = tableau.run(Phase::FeasibleWeights).map(|()| tableau);
        let origin_inside = start
            .as_ref()
            .is_ok_and(|t| t.infeasibility() <= FEASIBILITY_TOL);
        let start = start.map(|mut t| {
            if origin_inside {
                t.drive_out_artificials(Phase::FeasibleWeights);
            }
            t
        });
        Self {
            scale,
            start,
            origin_inside,
            work: None,
        }
    }

    /// r = max{r ≥ 0 : r·d ∈ conv{gᵢ}} for `d` (any non-zero length; r in units of ‖d‖),
    /// reported as 0 when at most [`REACH_TOL`].
    pub(super) fn solve(&mut self, d: &Wrench) -> Reach {
        let start = match &self.start {
            Ok(start) => start,
            Err(stop) => return stop.reach(),
        };
        let t = match &mut self.work {
            Some(work) => {
                work.clone_from(start);
                work
            }
            None => self.work.insert(start.clone()),
        };
        t.set_direction(d);
        if !self.origin_inside {
            if let Err(stop) = t.run(Phase::Feasible) {
                return stop.reach();
            }
            if t.infeasibility() > FEASIBILITY_TOL {
                return Reach::Infeasible;
            }
            t.drive_out_artificials(Phase::Feasible);
        }
        match t.run(Phase::Reach) {
            Ok(()) => {
                let r = self.scale * t.reach();
                Reach::Distance(if r <= REACH_TOL { 0.0 } else { r })
            }
            Err(stop) => stop.reach(),
        }
    }
}
