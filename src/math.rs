//! Rotations and small geometric helpers over nalgebra, and the project's
//! content hash.
//!
//! Conventions: quaternions are `(w, x, y, z)` as in MuJoCo; rotation matrices
//! are row-major `[f64; 9]` when they come from MuJoCo (`xmat`); lengths in metres,
//! angles in radians.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

/// A 3-vector in metres (positions) or radians (rotation vectors).
pub type Vec3 = Vector3<f64>;

/// Converts MuJoCo's row-major 3×3 matrix (`xmat`, `site_xmat`) to a rotation.
pub fn rotation_from_xmat(m: &[f64; 9]) -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(m))
}

/// Unit quaternion from MuJoCo order `[w, x, y, z]`, normalised.
///
/// Returns `None` when the norm is zero or not finite.
pub fn unit_quaternion(wxyz: [f64; 4]) -> Option<UnitQuaternion<f64>> {
    let q = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let n = q.norm();
    (n.is_finite() && n > 1e-12).then(|| UnitQuaternion::from_quaternion(q))
}

/// MuJoCo order `[w, x, y, z]` of a unit quaternion.
pub fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Angle in radians of the rotation `a⁻¹ b`, in `[0, π]`.
pub fn angle_between(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    a.rotation_to(b).angle()
}

/// Checks named settings: every value in `positive` finite and > 0, every value
/// in `non_negative` finite and ≥ 0. The error names the first that is not.
pub fn check_settings(
    positive: &[(&str, f64)],
    non_negative: &[(&str, f64)],
) -> Result<(), String> {
    if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
        return Err(format!("{name} must be finite and positive, got {v}"));
    }
    if let Some((name, v)) = non_negative
        .iter()
        .find(|(_, v)| !(v.is_finite() && *v >= 0.0))
    {
        return Err(format!("{name} must be finite and ≥ 0, got {v}"));
    }
    Ok(())
}

/// `Err("{name} = {value} is outside [{lo}, {hi}]{unit}")` unless lo ≤ value ≤ hi (NaN is
/// outside every range); `unit` is appended as is, e.g. `" m"`.
pub fn check_range(name: &str, value: f64, (lo, hi): (f64, f64), unit: &str) -> Result<(), String> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(format!("{name} = {value} is outside [{lo}, {hi}]{unit}"))
    }
}

/// The 64-bit FNV-1a hash of `bytes`: h₀ = 0xcbf29ce484222325, hₖ₊₁ =
/// (hₖ ⊕ b) · 0x100000001b3 (mod 2⁶⁴). Stable across builds and machines;
/// the key of hand descriptions, object specs and compiled scenes.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn xmat_is_row_major() {
        // 90° about z: x → y, so the first column is (0, 1, 0).
        let m = [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let r = rotation_from_xmat(&m);
        let ex = r * Vec3::x();
        assert!((ex - Vec3::y()).norm() < 1e-12);
        let expected = Rotation3::from_axis_angle(&Vec3::z_axis(), FRAC_PI_2);
        assert!(angle_between(&r, &expected) < 1e-12);
    }

    #[test]
    fn settings_checks_name_the_offender() {
        assert!(check_settings(&[("a", 1.0)], &[("b", 0.0)]).is_ok());
        assert!(
            check_settings(&[("a", 0.0)], &[])
                .unwrap_err()
                .contains("a must be")
        );
        assert!(
            check_settings(&[], &[("b", f64::NAN)])
                .unwrap_err()
                .contains("b must be")
        );
    }

    #[test]
    fn zero_quaternion_is_rejected() {
        assert!(unit_quaternion([0.0; 4]).is_none());
        assert!(unit_quaternion([f64::NAN, 0.0, 0.0, 0.0]).is_none());
        let q = unit_quaternion([2.0, 0.0, 0.0, 0.0]).expect("non-zero");
        assert_eq!(wxyz(&q), [1.0, 0.0, 0.0, 0.0]);
    }
}
