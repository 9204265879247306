//! Q+: distance from the origin to the convex hull of the wrenches, by Wolfe's
//! minimum-norm-point algorithm.

use nalgebra::{DMatrix, DVector};

use super::grasp_matrix::{GraspMatrix, Wrench};

/// Optimality tolerance of the min-norm-point search (dimensionless): x is accepted when
/// ‖x‖² − min_j x·g_j ≤ 1e-12 · max_j ‖g_j‖².
pub const OPTIMALITY_RTOL: f64 = 1e-12;

/// Barycentric weights ≤ this are treated as zero when a point leaves the active set.
const WEIGHT_TOL: f64 = 1e-12;

/// The point of conv{gᵢ} nearest to the origin, as a convex combination of columns of G.
#[derive(Debug, Clone, PartialEq)]
pub struct MinNormPoint {
    /// x = Σ wᵢ gᵢ, the nearest point (a wrench: \[f \[N\]; λτ\]).
    pub point: Wrench,
    /// The active columns and their weights (i, wᵢ): wᵢ > 0, Σ wᵢ = 1, at most 7 entries.
    pub weights: Vec<(usize, f64)>,
}

impl MinNormPoint {
    /// ‖x‖₂, i.e. Q+.
    pub fn distance(&self) -> f64 {
        self.point.norm()
    }
}

/// Q+ = min ‖Gα‖₂ subject to α ≥ 0, Σα = 1: the distance from the origin to conv{gᵢ}
/// (units of the wrench rows). Q+ = 0 (≈1e-16 in floating point) exactly when the origin lies
/// in the hull, the necessary condition for force closure.
pub fn q_plus(g: &GraspMatrix) -> f64 {
    min_norm_point(g).distance()
}

/// Wolfe's (1976) minimum-norm-point algorithm on the columns of G.
///
/// It keeps an active set S of affinely independent columns (at most 7 in ℝ⁶) and x, the
/// point of conv S nearest the origin. A major step adds the column j minimising x·g_j while
/// ‖x‖² − x·g_j > [`OPTIMALITY_RTOL`] · max‖g‖²; minor steps move x to the affine minimiser
/// of S, y = Σ vᵢgᵢ with Σvᵢ = 1, stepping back to the boundary of conv S and dropping a
/// column whenever some vᵢ ≤ 0. Finite in exact arithmetic; here capped at 50·(N + 7)
/// steps, after which the current x (still a point of the hull, so ‖x‖ ≥ Q+) is returned.
/// Cost: O(N) per major step plus a ≤ 7 × 7 Cholesky solve per minor step.
pub fn min_norm_point(g: &GraspMatrix) -> MinNormPoint {
    let norms2 = g.columns().column_iter().map(|c| c.norm_squared());
    let start = argmin(norms2);
    wolfe(g, ActiveSet::single(start))
}

/// [`min_norm_point`] started from the active set `start` (column indices
/// and weights, e.g. [`MinNormPoint::weights`] of a nearby G): a minor cycle
/// first moves the weights to the nearest point of that set's hull in this
/// G, then the major steps go on as usual. The same point up to rounding,
/// in fewer steps when G is near the one `start` came from. Indices beyond
/// G and weights ≤ 0 are dropped (the rest renormalised); with none left, or
/// when the set is affinely dependent in this G, it starts afresh.
pub fn min_norm_point_from(g: &GraspMatrix, start: &[(usize, f64)]) -> MinNormPoint {
    let usable: Vec<(usize, f64)> = start
        .iter()
        .copied()
        .filter(|&(i, w)| i < g.n_wrenches() && w > 0.0)
        .collect();
    let total: f64 = usable.iter().map(|(_, w)| w).sum();
    if usable.is_empty() || !total.is_finite() {
        return min_norm_point(g);
    }
    let mut active = ActiveSet {
        index: usable.iter().map(|(i, _)| *i).collect(),
        weight: usable.iter().map(|(_, w)| w / total).collect(),
    };
    if active.minor_cycle(g).is_none() {
        return min_norm_point(g);
    }
    wolfe(g, active)
}

/// Wolfe's major and minor steps from `active`, whose weights are positive
/// and sum to 1.
fn wolfe(g: &GraspMatrix, mut active: ActiveSet) -> MinNormPoint {
    let cols = g.columns();
    let scale = cols
        .column_iter()
        .map(|c| c.norm_squared())
        .fold(0.0, f64::max);
    let mut x = active.combination(g);
    for _ in 0..50 * (cols.ncols() + 7) {
        let j = argmin(cols.column_iter().map(|c| x.dot(&c)));
        let improvement = x.norm_squared() - x.dot(&cols.column(j));
        if improvement <= OPTIMALITY_RTOL * scale || active.contains(j) {
            break;
        }
        active.push(j);
        match active.minor_cycle(g) {
            Some(point) => x = point,
            None => break,
        }
    }
    MinNormPoint {
        point: active.combination(g),
        weights: active.entries(),
    }
}

/// Index of the smallest value (the first on ties; 0 for an empty iterator).
fn argmin(values: impl Iterator<Item = f64>) -> usize {
    values
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |best, (i, v)| if v < best.1 { (i, v) } else { best },
        )
        .0
}

/// Wolfe's corral: column indices with barycentric weights summing to 1.
struct ActiveSet {
    index: Vec<usize>,
    weight: Vec<f64>,
}

impl ActiveSet {
    fn single(i: usize) -> Self {
        Self {
            index: vec![i],
            weight: vec![1.0],
        }
    }

    fn contains(&self, i: usize) -> bool {
        self.index.contains(&i)
    }

    /// Adds column `i` with weight 0.
    fn push(&mut self, i: usize) {
        self.index.push(i);
        self.weight.push(0.0);
    }

    /// The (index, weight) pairs with positive weight.
    fn entries(&self) -> Vec<(usize, f64)> {
        let pairs = self.index.iter().copied().zip(self.weight.iter().copied());
        pairs.filter(|&(_, w)| w > 0.0).collect()
    }

    /// Σ wᵢ gᵢ over the active set.
    fn combination(&self, g: &GraspMatrix) -> Wrench {
        let cols = g.columns();
        self.index
            .iter()
            .zip(&self.weight)
            .fold(Wrench::zeros(), |acc, (&i, &w)| acc + w * cols.column(i))
    }

    /// Wolfe's minor cycle: moves the weights to the affine minimiser of the active set,
    /// dropping columns until that minimiser lies inside its convex hull. Returns the new x,
    /// or `None` when the active set is numerically affinely dependent.
    fn minor_cycle(&mut self, g: &GraspMatrix) -> Option<Wrench> {
        loop {
            let v = affine_minimizer(g, &self.index)?;
            if v.iter().all(|&vi| vi > WEIGHT_TOL) {
                self.weight = v;
                return Some(self.combination(g));
            }
            self.step_towards(&v);
        }
    }

    /// w ← θv + (1 − θ)w with the largest θ ∈ \[0, 1\] keeping w ≥ 0, then drops the
    /// columns whose weight reached zero (at least the one that limited θ).
    fn step_towards(&mut self, v: &[f64]) {
        let (limit, theta) = self
            .weight
            .iter()
            .zip(v)
            .enumerate()
            .filter(|(_, (_, vi))| **vi <= WEIGHT_TOL)
            .map(|(k, (wi, vi))| (k, if wi > vi { wi / (wi - vi) } else { 0.0 }))
            .fold(
                (0, 1.0),
                |best, cand| if cand.1 < best.1 { cand } else { best },
            );
        for (wi, vi) in self.weight.iter_mut().zip(v) {
            *wi = theta * vi + (1.0 - theta) * *wi;
        }
        self.weight[limit] = 0.0;
        (self.index, self.weight) = self
            .index
            .iter()
            .zip(&self.weight)
            .filter(|(_, w)| **w > WEIGHT_TOL)
            .map(|(i, w)| (*i, *w))
            .unzip();
        let total: f64 = self.weight.iter().sum();
        self.weight.iter_mut().for_each(|w| *w /= total);
    }
}

/// Weights v (Σv = 1) of the point of the affine hull of columns S nearest the origin:
/// v = u/Σu with (PᵀP + 11ᵀ)u = 1, P = G\[:, S\], a positive definite system iff the columns
/// are affinely independent. `None` when its Cholesky factorisation fails.
fn affine_minimizer(g: &GraspMatrix, index: &[usize]) -> Option<Vec<f64>> {
    let cols = g.columns();
    let s = index.len();
    let gram = DMatrix::from_fn(s, s, |a, b| {
        cols.column(index[a]).dot(&cols.column(index[b])) + 1.0
    });
    let u = gram.cholesky()?.solve(&DVector::from_element(s, 1.0));
    let total = u.sum();
    (total.is_finite() && total > 0.0).then(|| u.iter().map(|ui| ui / total).collect())
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix6xX, Vector3};

    use super::super::contact::{Contact, FrictionCone};
    use super::*;

    fn frictionless(contacts: &[(Vector3<f64>, Vector3<f64>)]) -> GraspMatrix {
        let contacts: Vec<Contact> = contacts
            .iter()
            .map(|(p, n)| Contact::new(*p, *n, None).unwrap())
            .collect();
        let cone = FrictionCone::new(0.0, 0).unwrap();
        GraspMatrix::new(&contacts, &cone, &Vector3::zeros(), 1.0).unwrap()
    }

    #[test]
    fn single_frictionless_contact() {
        // One column w = [n; p × n] with p = (0.1, 0.2, 0), n = −e_x:
        // p × n = (0, 0, 0.2), so Q+ = ‖w‖ = √(1 + 0.04) = √1.04.
        let g = frictionless(&[(Vector3::new(0.1, 0.2, 0.0), -Vector3::x())]);
        assert!((q_plus(&g) - 1.04f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn orthogonal_frictionless_contacts() {
        // Lines of action through c: wrenches e_0 and e_1. The nearest point of the segment
        // is their midpoint, Q+ = ‖(½, ½, 0, …)‖ = 1/√2. Adding e_2 gives the triangle's
        // centroid (⅓, ⅓, ⅓, 0, 0, 0), Q+ = 1/√3.
        let two = [(-Vector3::x(), Vector3::x()), (-Vector3::y(), Vector3::y())];
        let g = frictionless(&two);
        assert!((q_plus(&g) - 0.5f64.sqrt()).abs() < 1e-12);
        let three = [two[0], two[1], (-Vector3::z(), Vector3::z())];
        let mnp = min_norm_point(&frictionless(&three));
        assert!((mnp.distance() - 1.0 / 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(mnp.weights.len(), 3);
        assert!(
            mnp.weights
                .iter()
                .all(|&(_, w)| (w - 1.0 / 3.0).abs() < 1e-12)
        );
    }

    #[test]
    fn single_frictional_contact_is_one_away_for_any_mu() {
        // p = −a n: edge wrenches are [n; 0] + μ[uₖ; −a n × uₖ], a regular m-gon centred at
        // [n; 0] in the plane ⟂ [n; 0]. Its nearest point is the centre: Q+ = ‖n‖ = 1.
        let c = Contact::new(
            Vector3::new(0.0, 0.0, -0.05),
            Vector3::z(),
            Some(Vector3::x()),
        )
        .unwrap();
        for mu in [0.1, 0.5, 2.0] {
            let cone = FrictionCone::new(mu, 8).unwrap();
            let g =
                GraspMatrix::new(std::slice::from_ref(&c), &cone, &Vector3::zeros(), 1.0).unwrap();
            assert!((q_plus(&g) - 1.0).abs() < 1e-12, "mu = {mu}");
        }
    }

    #[test]
    fn origin_inside_gives_zero() {
        // ±eᵢ, i = 0..5: the origin is the centre of the cross-polytope.
        let cols: Vec<Wrench> = (0..12)
            .map(|j| if j % 2 == 0 { 1.0 } else { -1.0 } * Wrench::ith(j / 2, 1.0))
            .collect();
        let g = GraspMatrix::from_wrenches(Matrix6xX::from_columns(&cols)).unwrap();
        let mnp = min_norm_point(&g);
        assert!(mnp.distance() < 1e-12);
        let total: f64 = mnp.weights.iter().map(|w| w.1).sum();
        assert!((total - 1.0).abs() < 1e-12);
    }

    /// Started from a nearby G's active set, from its own, or from nothing
    /// usable, the min-norm point is the one found afresh.
    #[test]
    fn a_warm_start_finds_the_same_point() {
        let at = |phi: f64| {
            let p = Vector3::new(phi.cos(), phi.sin(), 2.0);
            Contact::new(0.05 * p, -p, None).unwrap()
        };
        let cone = FrictionCone::new(0.5, 8).unwrap();
        let g = |shift: f64| {
            let contacts = [at(0.0), at(2.0 + shift), at(4.0)];
            GraspMatrix::new(&contacts, &cone, &Vector3::zeros(), 1.0).unwrap()
        };
        let (near, moved) = (min_norm_point(&g(0.0)), g(0.01));
        let cold = min_norm_point(&moved);
        assert!(
            cold.distance() > 0.1,
            "three contacts above the centre: {}",
            cold.distance()
        );
        for start in [
            near.weights.clone(),
            cold.weights.clone(),
            vec![(99, 1.0)],
            Vec::new(),
        ] {
            let warm = min_norm_point_from(&moved, &start);
            assert!(
                (warm.distance() - cold.distance()).abs() < 1e-12,
                "{start:?}"
            );
            assert!((warm.weights.iter().map(|w| w.1).sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn point_on_an_edge_interior_is_found_from_far_vertices() {
        // Segment from (2, 1) to (−1, 1) in the first two coordinates plus a far point (0, 5):
        // the nearest point is (0, 1), Q+ = 1, supported by the two segment ends only.
        let mut m = Matrix6xX::zeros(3);
        (m[(0, 0)], m[(1, 0)]) = (2.0, 1.0);
        (m[(0, 1)], m[(1, 1)]) = (-1.0, 1.0);
        m[(1, 2)] = 5.0;
        let mnp = min_norm_point(&GraspMatrix::from_wrenches(m).unwrap());
        assert!((mnp.distance() - 1.0).abs() < 1e-12);
        let mut used: Vec<usize> = mnp.weights.iter().map(|w| w.0).collect();
        used.sort_unstable();
        assert_eq!(used, vec![0, 1]);
    }
}
