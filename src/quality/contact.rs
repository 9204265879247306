//! Point contacts with Coulomb friction and their discretised friction cones.

use std::f64::consts::TAU;

use nalgebra::{Unit, Vector3};

use super::error::{ContactError, QualityError};

/// Smallest accepted length of a normal, and of a tangent's part orthogonal to the normal
/// (dimensionless; normals and tangents are directions, their length is discarded).
pub const MIN_VECTOR_NORM: f64 = 1e-9;

/// Largest accepted friction coefficient μ (dimensionless). Real contacts have μ ≲ 2; a
/// cone much wider than that makes every edge nearly tangent and the metrics meaningless.
pub const MAX_MU: f64 = 10.0;

/// Largest accepted number of cone edges m (each contact adds m wrenches to the 6-D hull).
pub const MAX_CONE_EDGES: usize = 64;

/// A point contact on the object: position p \[m\], inward unit normal n and first unit
/// tangent t₁ ⟂ n; the second tangent is t₂ = n × t₁, so (n, t₁, t₂) is a right-handed frame.
///
/// The normal points *into* the object: it is the direction in which the finger pushes.
/// All vectors are in one common frame (the world or the object frame; the metrics only need
/// consistency).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    position: Vector3<f64>,
    normal: Unit<Vector3<f64>>,
    tangent: Unit<Vector3<f64>>,
}

/// Which geom of a MuJoCo contact is the grasped object.
///
/// MuJoCo's `mjContact.frame` normal points from `geom1` to `geom2`; the force on `geom2`
/// pushes along it, so it points into the object when the object is `geom2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectSide {
    /// The object is `geom1`: the frame normal is flipped, n = −frame₀.
    Geom1,
    /// The object is `geom2`: the frame normal is used as is, n = frame₀.
    Geom2,
}

impl Contact {
    /// Builds a contact from a position p \[m\], a normal (any non-zero length, normalised to
    /// n = normal/‖normal‖, pointing into the object) and an optional first tangent.
    ///
    /// The tangent is made orthogonal and unit, t₁ = (t − (t·n)n)/‖t − (t·n)n‖. Without one,
    /// t is the coordinate axis eₐ with the smallest |nₐ| (the first on ties), which is
    /// deterministic but not rotation-equivariant: pass tangents when the orientation of a
    /// polyhedral cone must follow the contact set.
    ///
    /// # Errors
    /// [`ContactError::NonFinite`] for NaN/∞ coordinates, [`ContactError::BadNormal`] when
    /// ‖normal‖ < [`MIN_VECTOR_NORM`], [`ContactError::BadTangent`] when the tangent's part
    /// orthogonal to n is shorter than that.
    pub fn new(
        position: Vector3<f64>,
        normal: Vector3<f64>,
        tangent: Option<Vector3<f64>>,
    ) -> Result<Self, ContactError> {
        check_finite("position", &position)?;
        check_finite("normal", &normal)?;
        if let Some(t) = &tangent {
            check_finite("tangent", t)?;
        }
        // ‖normal‖ overflows for coordinates near 1e308; the scaled norm does not.
        let largest = normal.amax();
        let norm = if largest > 0.0 {
            largest * (normal / largest).norm()
        } else {
            0.0
        };
        if norm < MIN_VECTOR_NORM {
            return Err(ContactError::BadNormal {
                norm,
                min: MIN_VECTOR_NORM,
            });
        }
        let normal = Unit::new_unchecked(unit(&normal));
        let tangent = orthogonal_unit(
            &tangent.unwrap_or_else(|| least_aligned_axis(&normal)),
            &normal,
        )?;
        Ok(Self {
            position,
            normal,
            tangent,
        })
    }

    /// Builds a contact from a MuJoCo contact: position `pos` \[m\] and `frame`, the 3 × 3
    /// row-major `mjContact.frame` whose rows are (normal, tangent₁, tangent₂).
    ///
    /// n = ±frame\[0..3\] per [`ObjectSide`] so that it points into the object, t₁ =
    /// frame\[3..6\]; t₂ is recomputed as n × t₁ (flipping n only reverses the order of the
    /// cone edges, not the set).
    ///
    /// # Errors
    /// As [`Contact::new`]; non-finite frame entries give `NonFinite { field: "frame", .. }`.
    pub fn from_mujoco_frame(
        pos: &[f64; 3],
        frame: &[f64; 9],
        object: ObjectSide,
    ) -> Result<Self, ContactError> {
        if let Some(&value) = frame.iter().find(|v| !v.is_finite()) {
            return Err(ContactError::NonFinite {
                field: "frame",
                value,
            });
        }
        let sign = match object {
            ObjectSide::Geom1 => -1.0,
            ObjectSide::Geom2 => 1.0,
        };
        let normal = sign * Vector3::new(frame[0], frame[1], frame[2]);
        let tangent = Vector3::new(frame[3], frame[4], frame[5]);
        Self::new(Vector3::from(*pos), normal, Some(tangent))
    }

    /// Contact position p \[m\].
    pub fn position(&self) -> &Vector3<f64> {
        &self.position
    }

    /// Inward unit normal n (dimensionless).
    pub fn normal(&self) -> &Unit<Vector3<f64>> {
        &self.normal
    }

    /// First unit tangent t₁ ⟂ n (dimensionless).
    pub fn tangent(&self) -> &Unit<Vector3<f64>> {
        &self.tangent
    }

    /// Second unit tangent t₂ = n × t₁ (dimensionless).
    pub fn bitangent(&self) -> Vector3<f64> {
        self.normal.cross(&self.tangent)
    }
}

/// A Coulomb friction cone with coefficient μ ≥ 0, linearised by m edges.
///
/// Edge k of a contact (n, t₁, t₂) is the force fₖ = n + μ(cos(2πk/m) t₁ + sin(2πk/m) t₂),
/// k = 0..m−1, a unit normal component plus the friction that the cone allows \[N per N of
/// normal force\]. With μ = 0 the cone is the single edge f₀ = n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionCone {
    mu: f64,
    edges: usize,
}

impl FrictionCone {
    /// Creates the cone with friction coefficient `mu` (μ, dimensionless) and `edges` (m).
    ///
    /// # Errors
    /// [`QualityError::NonFinite`] for NaN/∞ μ, [`QualityError::NegativeFriction`] for μ < 0,
    /// [`QualityError::FrictionTooLarge`] for μ > [`MAX_MU`],
    /// [`QualityError::TooFewEdges`] for m < 3 with μ > 0 (m is ignored when μ = 0),
    /// [`QualityError::TooManyEdges`] for m > [`MAX_CONE_EDGES`].
    pub fn new(mu: f64, edges: usize) -> Result<Self, QualityError> {
        if !mu.is_finite() {
            return Err(QualityError::NonFinite {
                field: "mu",
                value: mu,
            });
        }
        if mu < 0.0 {
            return Err(QualityError::NegativeFriction { mu });
        }
        if mu > MAX_MU {
            return Err(QualityError::FrictionTooLarge { mu, max: MAX_MU });
        }
        if mu > 0.0 && edges < 3 {
            return Err(QualityError::TooFewEdges { m: edges, mu });
        }
        if edges > MAX_CONE_EDGES {
            return Err(QualityError::TooManyEdges {
                m: edges,
                max: MAX_CONE_EDGES,
            });
        }
        Ok(Self { mu, edges })
    }

    /// Friction coefficient μ (dimensionless).
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// Number of edges per contact actually used: m, or 1 when μ = 0.
    pub fn edge_count(&self) -> usize {
        if self.mu == 0.0 { 1 } else { self.edges }
    }

    /// The edge forces fₖ of `contact` \[N, per N of normal force\], k = 0..[`edge_count`](Self::edge_count).
    pub fn edges<'a>(&self, contact: &'a Contact) -> impl Iterator<Item = Vector3<f64>> + 'a {
        let (mu, m) = (self.mu, self.edge_count());
        let (n, t1, t2) = (
            contact.normal.into_inner(),
            contact.tangent.into_inner(),
            contact.bitangent(),
        );
        (0..m).map(move |k| {
            let theta = TAU * k as f64 / m as f64;
            n + mu * (theta.cos() * t1 + theta.sin() * t2)
        })
    }
}

fn check_finite(field: &'static str, v: &Vector3<f64>) -> Result<(), ContactError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(ContactError::NonFinite { field, value }),
        None => Ok(()),
    }
}

/// The coordinate axis eₐ with the smallest |nₐ| (first on ties); its part orthogonal to a
/// unit n has length ≥ √(2/3).
fn least_aligned_axis(n: &Vector3<f64>) -> Vector3<f64> {
    let a = n.iamin();
    let mut axis = Vector3::zeros();
    axis[a] = 1.0;
    axis
}

/// (t − (t·n)n)/‖t − (t·n)n‖, or [`ContactError::BadTangent`] when that part is too short.
fn orthogonal_unit(
    t: &Vector3<f64>,
    n: &Unit<Vector3<f64>>,
) -> Result<Unit<Vector3<f64>>, ContactError> {
    // Scaled first, so a tangent of length 1e308 neither overflows nor loses its direction.
    let scale = t.amax();
    let t = if scale > 0.0 { t / scale } else { *t };
    let orthogonal = t - t.dot(n) * n.as_ref();
    let orthogonal_norm = scale.max(f64::MIN_POSITIVE) * orthogonal.norm();
    if orthogonal_norm < MIN_VECTOR_NORM {
        return Err(ContactError::BadTangent { orthogonal_norm });
    }
    Ok(Unit::new_unchecked(unit(&orthogonal)))
}

/// v/‖v‖ for a finite non-zero v, without overflow or underflow: v is first divided by its
/// largest |vₐ|, so the squares summed lie in [1, 3].
fn unit(v: &Vector3<f64>) -> Vector3<f64> {
    let scaled = v / v.amax();
    scaled / scaled.norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn normal_is_normalised_and_frame_is_right_handed() {
        let c = Contact::new(v(0.0, 0.0, 1.0), v(0.0, 0.0, -2.0), Some(v(1.0, 0.0, 0.5))).unwrap();
        assert!((c.normal().into_inner() - v(0.0, 0.0, -1.0)).norm() < 1e-15);
        // t = (1, 0, 0.5) minus its normal part (0, 0, 0.5) is e_x.
        assert!((c.tangent().into_inner() - v(1.0, 0.0, 0.0)).norm() < 1e-15);
        // t2 = n × t1 = (−e_z) × e_x = −e_y.
        assert!((c.bitangent() - v(0.0, -1.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn default_tangent_uses_least_aligned_axis() {
        let c = Contact::new(v(0.0, 0.0, 0.0), v(0.1, 1.0, 0.3), None).unwrap();
        let t = c.tangent().into_inner();
        assert!(t.dot(c.normal()).abs() < 1e-15);
        // e_x is least aligned with n, so t lies in span(e_x, n) with a positive x part.
        assert!(t.x > 0.0 && t.dot(&c.bitangent()).abs() < 1e-15);
    }

    #[test]
    fn bad_vectors_are_rejected() {
        let zero = Contact::new(v(0.0, 0.0, 0.0), v(0.0, 0.0, 0.0), None);
        assert!(matches!(zero, Err(ContactError::BadNormal { norm, .. }) if norm == 0.0));
        let nan = Contact::new(v(f64::NAN, 0.0, 0.0), v(1.0, 0.0, 0.0), None);
        assert!(matches!(
            nan,
            Err(ContactError::NonFinite {
                field: "position",
                ..
            })
        ));
        let parallel = Contact::new(v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), Some(v(-3.0, 0.0, 0.0)));
        assert!(matches!(parallel, Err(ContactError::BadTangent { .. })));
    }

    #[test]
    fn huge_and_tiny_vectors_keep_their_direction() {
        for s in [1e308, 1e-3, 1.0] {
            let c = Contact::new(v(0.0, 0.0, 0.0), v(s, s, 0.0), Some(v(0.0, 0.0, s))).unwrap();
            let h = std::f64::consts::FRAC_1_SQRT_2;
            assert!(
                (c.normal().into_inner() - v(h, h, 0.0)).norm() < 1e-15,
                "{s}"
            );
            assert!(
                (c.tangent().into_inner() - v(0.0, 0.0, 1.0)).norm() < 1e-15,
                "{s}"
            );
        }
        let c = Contact::new(v(0.0, 0.0, 0.0), v(-1e308, 1e308, 1e308), None).unwrap();
        assert!((c.normal().norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn mujoco_frame_normal_is_flipped_for_geom1() {
        let frame = [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let on2 = Contact::from_mujoco_frame(&[0.0; 3], &frame, ObjectSide::Geom2).unwrap();
        let on1 = Contact::from_mujoco_frame(&[0.0; 3], &frame, ObjectSide::Geom1).unwrap();
        assert_eq!(on2.normal().into_inner(), v(0.0, 0.0, 1.0));
        assert_eq!(on1.normal().into_inner(), v(0.0, 0.0, -1.0));
        assert_eq!(on1.tangent().into_inner(), v(1.0, 0.0, 0.0));
        let bad = [f64::INFINITY; 9];
        assert!(Contact::from_mujoco_frame(&[0.0; 3], &bad, ObjectSide::Geom2).is_err());
    }

    #[test]
    fn cone_edges_have_unit_normal_part_and_friction_mu() {
        let c = Contact::new(v(0.0, 0.0, 0.0), v(0.0, 0.0, 1.0), Some(v(1.0, 0.0, 0.0))).unwrap();
        let cone = FrictionCone::new(0.5, 8).unwrap();
        let edges: Vec<_> = cone.edges(&c).collect();
        assert_eq!(edges.len(), 8);
        for f in &edges {
            assert!((f.z - 1.0).abs() < 1e-15);
            assert!((f.xy().norm() - 0.5).abs() < 1e-15);
        }
        // Edge 0 is n + μ t₁; edge 2 (θ = π/2) is n + μ t₂ with t₂ = e_z × e_x = e_y.
        assert!((edges[0] - v(0.5, 0.0, 1.0)).norm() < 1e-15);
        assert!((edges[2] - v(0.0, 0.5, 1.0)).norm() < 1e-15);
        let frictionless = FrictionCone::new(0.0, 0).unwrap();
        assert_eq!(
            frictionless.edges(&c).collect::<Vec<_>>(),
            vec![v(0.0, 0.0, 1.0)]
        );
    }

    #[test]
    fn cone_parameters_are_validated() {
        assert_eq!(
            FrictionCone::new(-0.1, 8),
            Err(QualityError::NegativeFriction { mu: -0.1 })
        );
        assert_eq!(
            FrictionCone::new(0.3, 2),
            Err(QualityError::TooFewEdges { m: 2, mu: 0.3 })
        );
        assert_eq!(
            FrictionCone::new(0.3, 65),
            Err(QualityError::TooManyEdges { m: 65, max: 64 })
        );
        assert_eq!(
            FrictionCone::new(1e9, 8),
            Err(QualityError::FrictionTooLarge { mu: 1e9, max: 10.0 })
        );
        assert!(FrictionCone::new(10.0, 8).is_ok());
        assert!(matches!(
            FrictionCone::new(f64::NAN, 8),
            Err(QualityError::NonFinite { field: "mu", .. })
        ));
    }
}
