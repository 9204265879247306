//! Support-function bound on ε, a second method independent of the hull's facets.

use super::grasp_matrix::{GraspMatrix, Wrench};

/// The support function of the hull, h(u) = max{u·w : w ∈ conv{gᵢ}} = maxᵢ u·gᵢ, for a
/// unit u ∈ ℝ⁶ (wrench units). It is the LP max uᵀGα over α ≥ 0, Σα = 1, whose optimum is
/// at a vertex of that simplex, hence the maximum over columns.
pub fn support(g: &GraspMatrix, u: &Wrench) -> f64 {
    g.columns()
        .column_iter()
        .map(|c| u.dot(&c))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// max(0, min_u h(u/‖u‖)) over `directions`: an upper bound on ε.
///
/// For a convex body W, ε = max(0, min over all unit u of h(u)) (the inradius about the origin,
/// 0 when the origin is not inside), so a minimum over any subset of directions is ≥ ε, is
/// non-increasing as directions are added, and tends to ε as they become dense on S⁵; it
/// equals ε once it contains the normal of the nearest facet. +∞ for no directions.
pub fn epsilon_upper_bound(g: &GraspMatrix, directions: &[Wrench]) -> f64 {
    let min_support = directions
        .iter()
        .map(|u| support(g, &u.normalize()))
        .fold(f64::INFINITY, f64::min);
    min_support.max(0.0)
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix6xX;

    use super::super::directions::sphere_directions;
    use super::super::epsilon::epsilon;
    use super::*;

    /// conv{(±1, …, ±1)}: h(u) = ‖u‖₁ ≥ ‖u‖₂ = 1 with equality on the axes, so ε = 1 and the
    /// bound over ±eᵢ is exact; Halton directions give ‖u‖₁ > 1, a strict upper bound.
    #[test]
    fn hypercube_bound() {
        let cols: Vec<Wrench> = (0..64u32)
            .map(|bits| Wrench::from_fn(|i, _| if bits >> i & 1 == 1 { 1.0 } else { -1.0 }))
            .collect();
        let g = GraspMatrix::from_wrenches(Matrix6xX::from_columns(&cols)).unwrap();
        let axes: Vec<Wrench> = (0..6).map(|i| Wrench::ith(i, 1.0)).collect();
        assert!((epsilon_upper_bound(&g, &axes) - 1.0).abs() < 1e-12);
        let halton: Vec<Wrench> = sphere_directions(100).collect();
        let expected = halton
            .iter()
            .map(|u| u.normalize().lp_norm(1))
            .fold(f64::INFINITY, f64::min);
        assert!((epsilon_upper_bound(&g, &halton) - expected).abs() < 1e-12);
        assert!(expected > 1.0);
        assert!((epsilon(&g).unwrap().value() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn origin_outside_gives_zero_and_empty_gives_infinity() {
        let g =
            GraspMatrix::from_wrenches(Matrix6xX::from_columns(&[Wrench::ith(0, 1.0)])).unwrap();
        assert_eq!(epsilon_upper_bound(&g, &[Wrench::ith(0, -1.0)]), 0.0);
        assert_eq!(epsilon_upper_bound(&g, &[]), f64::INFINITY);
        assert_eq!(support(&g, &Wrench::ith(0, 1.0)), 1.0);
    }
}
