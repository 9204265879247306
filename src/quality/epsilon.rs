//! Ferrari–Canny ε (L1): the largest origin-centred ball inside the hull of the wrenches,
//! from the hull's facets (double description, [`super::hull`]).

use nalgebra::Matrix6xX;

use super::error::QualityError;
use super::grasp_matrix::{GraspMatrix, numerical_rank};
use super::hull::facets;

/// The Ferrari–Canny quality of a wrench set, with the reason when it is zero.
#[derive(Debug, Clone, PartialEq)]
pub enum Epsilon {
    /// The origin is strictly inside the hull; ε = `radius` > 0 (wrench units).
    Inside {
        /// ε = minₓ dₓ over the hull's facets.
        radius: f64,
        /// Number of hull facets.
        facets: usize,
    },
    /// The wrenches span less than a 6-D affine space, so the hull has no interior: ε = 0.
    Flat {
        /// Dimension of the affine hull, rank\[g₁ − ḡ, …, g_N − ḡ\] < 6.
        affine_rank: usize,
    },
    /// The origin is on or outside the boundary: ε = 0.
    NotInside {
        /// minₓ dₓ ≤ 0: minus the origin's distance outside the most violated facet plane.
        signed_distance: f64,
    },
}

impl Epsilon {
    /// ε: `radius`, or 0.
    pub fn value(&self) -> f64 {
        match self {
            Self::Inside { radius, .. } => *radius,
            Self::Flat { .. } | Self::NotInside { .. } => 0.0,
        }
    }

    /// Why ε is zero, or `None` when it is not.
    pub fn zero_reason(&self) -> Option<String> {
        match self {
            Self::Inside { .. } => None,
            Self::Flat { affine_rank } => Some(format!(
                "the wrench hull is flat (affine dimension {affine_rank} < 6), so it has no interior"
            )),
            Self::NotInside { signed_distance } => Some(format!(
                "the origin is not strictly inside the wrench hull (nearest facet plane at {signed_distance:e})"
            )),
        }
    }
}

/// Ferrari–Canny ε for the L1 grasp wrench space W = conv{gᵢ} (total normal force 1 N):
/// ε = max{ρ : B(0, ρ) ⊆ W} = minₓ dₓ, where facet x of W lies in the plane
/// {w : nₓ·w = dₓ} with outward unit normal nₓ, so dₓ is the plane's signed distance from
/// the origin; ε = 0 when some dₓ ≤ 0 (origin not strictly inside).
///
/// Wrench sets whose affine hull is lower-dimensional ([`numerical_rank`] of the centred
/// columns < 6, e.g. two contacts, or rank G < 6) are [`Epsilon::Flat`]. Otherwise every
/// facet of the 6-D hull is computed exactly (not triangulated, not merged) by the
/// double-description method on the cone of supporting half-spaces {(u, t) : u·gᵢ ≤ t},
/// whose extreme rays are the facets (nₓ, dₓ); the cost grows quickly with N (timings
/// in `docs/benchmarks.md`).
///
/// # Errors
/// [`QualityError::Hull`] when the facet computation fails on a numerically full-dimensional
/// set (seven independent rows (gᵢ, −1) not found, or a degenerate ray).
pub fn epsilon(g: &GraspMatrix) -> Result<Epsilon, QualityError> {
    let affine_rank = numerical_rank(&centred(g.columns()));
    if affine_rank < 6 {
        return Ok(Epsilon::Flat { affine_rank });
    }
    let (signed_distance, facets) = nearest_facet_plane(g)?;
    Ok(if signed_distance > 0.0 {
        Epsilon::Inside {
            radius: signed_distance,
            facets,
        }
    } else {
        Epsilon::NotInside { signed_distance }
    })
}

/// The columns minus their mean ḡ = (1/N) Σ gᵢ.
fn centred(columns: &Matrix6xX<f64>) -> Matrix6xX<f64> {
    let mean = columns.column_mean();
    let mut c = columns.clone();
    c.column_iter_mut().for_each(|mut col| col -= &mean);
    c
}

/// (minₓ dₓ, number of facets) of the hull of the columns.
fn nearest_facet_plane(g: &GraspMatrix) -> Result<(f64, usize), QualityError> {
    let facets = facets(g)?;
    let nearest = facets
        .iter()
        .map(|f| f.offset)
        .fold(f64::INFINITY, f64::min);
    Ok((nearest, facets.len()))
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::super::contact::{Contact, FrictionCone};
    use super::super::grasp_matrix::Wrench;
    use super::*;

    fn from_columns(cols: &[Wrench]) -> GraspMatrix {
        GraspMatrix::from_wrenches(Matrix6xX::from_columns(cols)).unwrap()
    }

    #[test]
    fn cross_polytope_epsilon() {
        // conv{±s eᵢ} has the 64 facets (±1, …, ±1)·w = s, at distance s/√6 from 0.
        let s = 2.0;
        let cols: Vec<Wrench> = (0..12)
            .map(|j| if j % 2 == 0 { s } else { -s } * Wrench::ith(j / 2, 1.0))
            .collect();
        let e = epsilon(&from_columns(&cols)).unwrap();
        assert!((e.value() - s / 6f64.sqrt()).abs() < 1e-9, "{e:?}");
        assert!(matches!(e, Epsilon::Inside { facets: 64, .. }), "{e:?}");
    }

    #[test]
    fn shifted_simplex_is_not_inside() {
        // The simplex with vertices eᵢ (i = 0..5) and 2·1 is full-dimensional, but every point
        // of it has Σⱼ wⱼ ≥ 1, so the origin is outside.
        let mut cols: Vec<Wrench> = (0..6).map(|i| Wrench::ith(i, 1.0)).collect();
        cols.push(Wrench::repeat(2.0));
        let e = epsilon(&from_columns(&cols)).unwrap();
        assert_eq!(e.value(), 0.0);
        assert!(
            matches!(e, Epsilon::NotInside { signed_distance } if signed_distance < 0.0),
            "{e:?}"
        );
        assert!(e.zero_reason().unwrap().contains("not strictly inside"));
    }

    #[test]
    fn flat_sets_skip_the_hull() {
        // Six frictionless contacts at the face centres of a cube: all wrenches are [±eᵢ; 0]
        // (the lines of action pass through c), an octahedron in the 3-D force subspace.
        let contacts: Vec<Contact> = (0..6)
            .map(|j| {
                let n = if j % 2 == 0 { 1.0 } else { -1.0 } * Vector3::ith(j / 2, 1.0);
                Contact::new(-0.05 * n, n, None).unwrap()
            })
            .collect();
        let cone = FrictionCone::new(0.0, 0).unwrap();
        let g = GraspMatrix::new(&contacts, &cone, &Vector3::zeros(), 1.0).unwrap();
        assert_eq!(g.rank(), 3);
        assert_eq!(epsilon(&g).unwrap(), Epsilon::Flat { affine_rank: 3 });
        // A single point; and 7 points in the plane w₅ = 1, which spans ℝ⁶ linearly (rank 6)
        // but not affinely.
        assert_eq!(
            epsilon(&from_columns(&[Wrench::repeat(1.0)])).unwrap(),
            Epsilon::Flat { affine_rank: 0 }
        );
        let mut cols: Vec<Wrench> = (0..5)
            .map(|i| Wrench::ith(i, 1.0) + Wrench::ith(5, 1.0))
            .collect();
        cols.push(Wrench::ith(5, 1.0));
        cols.push(Wrench::new(-0.1, -0.1, -0.1, -0.1, -0.1, 1.0));
        assert_eq!(from_columns(&cols).rank(), 6);
        assert_eq!(
            epsilon(&from_columns(&cols)).unwrap(),
            Epsilon::Flat { affine_rank: 5 }
        );
    }
}
