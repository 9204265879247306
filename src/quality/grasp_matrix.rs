//! Wrenches and the grasp matrix G whose columns are the cone-edge wrenches.

use nalgebra::{Matrix6xX, Vector3, Vector6};

use super::contact::{Contact, FrictionCone};
use super::error::QualityError;

/// A wrench w = \[f; τ\] ∈ ℝ⁶: force f \[N\] in rows 0..3, torque τ \[N·m\] (times the torque
/// scale, see [`GraspMatrix::new`]) in rows 3..6.
pub type Wrench = Vector6<f64>;

/// Relative singular-value tolerance of [`numerical_rank`]: σᵢ counts when σᵢ > 1e-9 · σ_max.
pub const RANK_RTOL: f64 = 1e-9;

/// The wrench of force f \[N\] applied at p \[m\] about the centre c \[m\]:
/// w = \[f; λ (p − c) × f\], with torque scale λ \[1/m\] (λ = 1 gives the torque in N·m).
pub fn wrench(
    position: &Vector3<f64>,
    force: &Vector3<f64>,
    center: &Vector3<f64>,
    torque_scale: f64,
) -> Wrench {
    let torque = torque_scale * (position - center).cross(force);
    Wrench::new(force.x, force.y, force.z, torque.x, torque.y, torque.z)
}

/// Most sweeps of the SVD in [`numerical_rank`]; well-scaled 6 × N matrices need a few dozen.
const SVD_MAX_ITERATIONS: usize = 10_000;

/// Number of singular values of a 6 × N matrix above [`RANK_RTOL`] · σ_max (0 for a zero
/// matrix): the dimension of the space its columns span. A matrix with a NaN or infinite
/// entry, or one whose SVD does not converge within a bounded number of iterations, has
/// rank 0 (the constructors of [`GraspMatrix`] never produce one).
pub fn numerical_rank(columns: &Matrix6xX<f64>) -> usize {
    if columns.iter().any(|v| !v.is_finite()) {
        return 0;
    }
    let Some(svd) = columns
        .clone()
        .try_svd(false, false, f64::EPSILON, SVD_MAX_ITERATIONS)
    else {
        return 0;
    };
    let sigma = svd.singular_values;
    let sigma_max = sigma.max();
    sigma.iter().filter(|&&s| s > RANK_RTOL * sigma_max).count()
}

/// The grasp matrix G (6 × N): column i is the wrench gᵢ = \[fᵢ; λ (pᵢ − c) × fᵢ\] of one
/// friction-cone edge fᵢ of one contact, N = (contacts) × (edges per contact).
///
/// Its convex hull, conv{gᵢ}, is the set of wrenches the contacts can exert on the object
/// with a total normal force of 1 N (the L1 grasp wrench space).
#[derive(Debug, Clone, PartialEq)]
pub struct GraspMatrix {
    columns: Matrix6xX<f64>,
    torque_scale: f64,
}

impl GraspMatrix {
    /// Builds G from `contacts`, each linearised by `cone`, with torques about `center` c
    /// \[m\] multiplied by `torque_scale` λ \[1/m\]. Columns are ordered contact by contact,
    /// edge k = 0..m−1 within a contact.
    ///
    /// # Errors
    /// [`QualityError::NoContacts`] for an empty slice, [`QualityError::NonFinite`] for a
    /// non-finite centre or λ, [`QualityError::BadTorqueScale`] for λ ≤ 0.
    pub fn new(
        contacts: &[Contact],
        cone: &FrictionCone,
        center: &Vector3<f64>,
        torque_scale: f64,
    ) -> Result<Self, QualityError> {
        if contacts.is_empty() {
            return Err(QualityError::NoContacts);
        }
        if let Some(&value) = center.iter().find(|v| !v.is_finite()) {
            return Err(QualityError::NonFinite {
                field: "center",
                value,
            });
        }
        if !torque_scale.is_finite() {
            return Err(QualityError::NonFinite {
                field: "torque_scale",
                value: torque_scale,
            });
        }
        if torque_scale <= 0.0 {
            return Err(QualityError::BadTorqueScale {
                value: torque_scale,
            });
        }
        let mut wrenches = Vec::with_capacity(contacts.len() * cone.edge_count());
        wrenches.extend(contacts.iter().flat_map(|c| {
            cone.edges(c)
                .map(|f| wrench(c.position(), &f, center, torque_scale))
        }));
        // Finite inputs can still overflow in λ (p − c) × f; no metric runs on ∞ or NaN.
        if let Some(&value) = wrenches.iter().flatten().find(|v| !v.is_finite()) {
            return Err(QualityError::NonFinite {
                field: "wrenches",
                value,
            });
        }
        Ok(Self {
            columns: Matrix6xX::from_columns(&wrenches),
            torque_scale,
        })
    }

    /// Wraps given wrench columns (6 × N) as G, e.g. from another grasp model; they are taken
    /// as already scaled, so [`torque_scale`](Self::torque_scale) reports 1.
    ///
    /// # Errors
    /// [`QualityError::NoContacts`] for N = 0, [`QualityError::NonFinite`] for NaN/∞ entries.
    pub fn from_wrenches(columns: Matrix6xX<f64>) -> Result<Self, QualityError> {
        if columns.ncols() == 0 {
            return Err(QualityError::NoContacts);
        }
        if let Some(&value) = columns.iter().find(|v| !v.is_finite()) {
            return Err(QualityError::NonFinite {
                field: "wrenches",
                value,
            });
        }
        Ok(Self {
            columns,
            torque_scale: 1.0,
        })
    }

    /// Replaces the columns of contact `index` (columns index·m .. index·m + m,
    /// m = `cone.edge_count()`) with those of `contact`: with the `cone` and
    /// `center` that G was built with, the result is exactly what
    /// [`GraspMatrix::new`] gives for the contacts with that one replaced, at
    /// the cost of one contact's m columns.
    ///
    /// # Errors
    /// [`QualityError::OutOfRange`] when G has no contact `index` of m
    /// columns, [`QualityError::NonFinite`] when a new wrench is not finite
    /// (G is then left unchanged).
    pub fn replace_contact(
        &mut self,
        index: usize,
        contact: &Contact,
        cone: &FrictionCone,
        center: &Vector3<f64>,
    ) -> Result<(), QualityError> {
        let m = cone.edge_count();
        let contacts = self.columns.ncols() / m;
        if index >= contacts {
            return Err(QualityError::OutOfRange {
                field: "contact index".into(),
                value: index as f64,
                min: 0.0,
                max: contacts as f64 - 1.0,
            });
        }
        let wrenches: Vec<Wrench> = cone
            .edges(contact)
            .map(|f| wrench(contact.position(), &f, center, self.torque_scale))
            .collect();
        if let Some(&value) = wrenches.iter().flatten().find(|v| !v.is_finite()) {
            return Err(QualityError::NonFinite {
                field: "wrenches",
                value,
            });
        }
        for (k, w) in wrenches.iter().enumerate() {
            self.columns.set_column(index * m + k, w);
        }
        Ok(())
    }

    /// The columns g₀..g_{N−1}, a 6 × N matrix (rows: f \[N\], λτ).
    pub fn columns(&self) -> &Matrix6xX<f64> {
        &self.columns
    }

    /// N, the number of wrench columns.
    pub fn n_wrenches(&self) -> usize {
        self.columns.ncols()
    }

    /// The torque scale λ \[1/m\] the torques were multiplied by.
    pub fn torque_scale(&self) -> f64 {
        self.torque_scale
    }

    /// rank(G) per [`numerical_rank`]; force closure needs 6.
    pub fn rank(&self) -> usize {
        numerical_rank(&self.columns)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrench_is_force_and_scaled_moment_about_center() {
        // f = e_y at p = (1, 0, 0) about c = (0, 0, 0): τ = e_x × e_y = e_z; λ = 2 doubles it.
        let w = wrench(&Vector3::x(), &Vector3::y(), &Vector3::zeros(), 2.0);
        assert_eq!(w, Wrench::new(0.0, 1.0, 0.0, 0.0, 0.0, 2.0));
        // Moving the centre onto the line of action removes the torque.
        let w = wrench(&Vector3::x(), &Vector3::y(), &Vector3::x(), 2.0);
        assert_eq!(w, Wrench::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn columns_follow_contacts_then_edges() {
        let contacts = [
            Contact::new(
                Vector3::new(0.0, 0.0, -1.0),
                Vector3::z(),
                Some(Vector3::x()),
            )
            .unwrap(),
            Contact::new(
                Vector3::new(0.0, 0.0, 1.0),
                -Vector3::z(),
                Some(Vector3::x()),
            )
            .unwrap(),
        ];
        let cone = FrictionCone::new(0.5, 4).unwrap();
        let g = GraspMatrix::new(&contacts, &cone, &Vector3::zeros(), 1.0).unwrap();
        assert_eq!(g.n_wrenches(), 8);
        // Column 4 = contact 1, edge 0: f = −e_z + 0.5 e_x at (0, 0, 1): τ = e_z × f = 0.5 e_y.
        let expected = Wrench::new(0.5, 0.0, -1.0, 0.0, 0.5, 0.0);
        assert!((g.columns().column(4) - expected).norm() < 1e-15);
        // Two contacts cannot resist torque about the line through them: rank 5.
        assert_eq!(g.rank(), 5);
    }

    /// Replacing one contact's columns gives G of the new contacts exactly.
    #[test]
    fn a_replaced_contact_gives_the_matrix_built_afresh() {
        let at =
            |z: f64, n: Vector3<f64>| Contact::new(Vector3::new(0.1, 0.0, z), n, None).unwrap();
        let (below, above) = (at(-1.0, Vector3::z()), at(1.0, -Vector3::z()));
        let moved = at(0.9, Vector3::new(0.3, 0.0, -1.0));
        let cone = FrictionCone::new(0.5, 8).unwrap();
        let c = Vector3::new(0.0, 0.2, 0.0);
        let mut g = GraspMatrix::new(&[below.clone(), above], &cone, &c, 2.0).unwrap();
        g.replace_contact(1, &moved, &cone, &c).unwrap();
        assert_eq!(
            g,
            GraspMatrix::new(&[below, moved.clone()], &cone, &c, 2.0).unwrap()
        );
        assert!(matches!(
            g.replace_contact(2, &moved, &cone, &c),
            Err(QualityError::OutOfRange { .. })
        ));
    }

    #[test]
    fn bad_center_scale_and_wrenches_are_rejected() {
        let contacts = [Contact::new(Vector3::zeros(), Vector3::z(), None).unwrap()];
        let cone = FrictionCone::new(0.0, 0).unwrap();
        let nan_center = Vector3::new(0.0, f64::NAN, 0.0);
        assert!(matches!(
            GraspMatrix::new(&contacts, &cone, &nan_center, 1.0),
            Err(QualityError::NonFinite {
                field: "center",
                ..
            })
        ));
        assert_eq!(
            GraspMatrix::new(&contacts, &cone, &Vector3::zeros(), 0.0),
            Err(QualityError::BadTorqueScale { value: 0.0 })
        );
        assert_eq!(
            GraspMatrix::new(&[], &cone, &Vector3::zeros(), 1.0),
            Err(QualityError::NoContacts)
        );
        assert_eq!(
            GraspMatrix::from_wrenches(Matrix6xX::zeros(0)),
            Err(QualityError::NoContacts)
        );
        let mut bad = Matrix6xX::zeros(2);
        bad[(3, 1)] = f64::INFINITY;
        assert!(matches!(
            GraspMatrix::from_wrenches(bad),
            Err(QualityError::NonFinite {
                field: "wrenches",
                ..
            })
        ));
    }

    #[test]
    fn rank_of_a_non_finite_matrix_is_zero_and_quick() {
        let mut m = Matrix6xX::<f64>::identity(8);
        m[(2, 3)] = f64::NAN;
        assert_eq!(numerical_rank(&m), 0);
        m[(2, 3)] = f64::INFINITY;
        assert_eq!(numerical_rank(&m), 0);
    }

    #[test]
    fn overflowing_wrenches_are_rejected() {
        let c = Contact::new(
            Vector3::new(1e300, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            None,
        )
        .unwrap();
        let cone = FrictionCone::new(0.5, 4).unwrap();
        let g = GraspMatrix::new(&[c], &cone, &Vector3::new(-1e300, 0.0, 0.0), 1e10);
        assert!(matches!(
            g,
            Err(QualityError::NonFinite {
                field: "wrenches",
                ..
            })
        ));
    }

    #[test]
    fn rank_counts_independent_columns() {
        assert_eq!(numerical_rank(&Matrix6xX::zeros(3)), 0);
        let mut m = Matrix6xX::zeros(3);
        m[(0, 0)] = 1.0;
        m[(0, 1)] = 2.0; // parallel to column 0
        m[(4, 2)] = 1e-3;
        assert_eq!(numerical_rank(&m), 2);
    }
}
