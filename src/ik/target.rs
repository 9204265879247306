//! Targets: where a site should be and, optionally, how it should be turned.

use nalgebra::UnitQuaternion;
use serde::Deserialize;

use super::IkError;
use crate::math::Vec3;
use crate::scene::{JointValues, Kinematics, Scene, SiteId};

/// A target for one site: position p* \[m\] and optional orientation R* (world
/// frame), with weights w_p [1/m] and w_o [1/rad] on the two errors.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteTarget {
    /// The site.
    pub site: SiteId,
    /// Its name.
    pub name: String,
    /// Target position p* \[m\].
    pub position: Vec3,
    /// Target orientation R*, if any.
    pub orientation: Option<UnitQuaternion<f64>>,
    /// Weight w_p of the position error.
    pub position_weight: f64,
    /// Weight w_o of the orientation error.
    pub orientation_weight: f64,
}

/// One site's unweighted errors at some configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteError {
    /// p* − p \[m\], world frame.
    pub position: Vec3,
    /// log(R* Rᵀ) \[rad\], world frame; zero when there is no orientation target.
    pub orientation: Vec3,
}

impl SiteTarget {
    /// A position-only target with unit weight.
    pub fn position(site: SiteId, name: &str, position: Vec3) -> Self {
        Self {
            site,
            name: name.to_string(),
            position,
            orientation: None,
            position_weight: 1.0,
            orientation_weight: 1.0,
        }
    }

    /// The same target with an orientation.
    pub fn with_orientation(mut self, orientation: UnitQuaternion<f64>) -> Self {
        self.orientation = Some(orientation);
        self
    }

    /// Residual rows this target adds: 3, or 6 with an orientation.
    pub fn rows(&self) -> usize {
        if self.orientation.is_some() { 6 } else { 3 }
    }

    /// Errors at the kinematics' current configuration. The orientation error is
    /// the rotation vector of R* Rᵀ taken along the shorter way (|angle| ≤ π), so
    /// it is exact near 180°, unlike the vector part of the quaternion difference.
    pub fn error(&self, kinematics: &Kinematics) -> SiteError {
        let position = self.position - kinematics.site_position(self.site);
        let orientation = match &self.orientation {
            Some(target) => {
                let current =
                    UnitQuaternion::from_rotation_matrix(&kinematics.site_rotation(self.site));
                rotation_vector(&(target * current.inverse()))
            }
            None => Vec3::zeros(),
        };
        SiteError {
            position,
            orientation,
        }
    }
}

/// The rotation vector θ·axis of a unit quaternion, θ ∈ [0, π].
pub fn rotation_vector(q: &UnitQuaternion<f64>) -> Vec3 {
    let q = if q.w < 0.0 {
        UnitQuaternion::new_unchecked(-q.into_inner())
    } else {
        *q
    };
    q.scaled_axis()
}

/// Targets for several sites plus the configuration to start from.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSet {
    /// The site targets.
    pub targets: Vec<SiteTarget>,
    /// Start configuration `qpos` (size nq).
    pub initial: Vec<f64>,
}

/// One site's target as written in a targets file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SiteTargetFile {
    name: String,
    position: [f64; 3],
    #[serde(default)]
    quaternion: Option<[f64; 4]>,
    #[serde(default)]
    position_weight: Option<f64>,
    #[serde(default)]
    orientation_weight: Option<f64>,
}

/// A target set as written in a targets file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetSetFile {
    sites: Vec<SiteTargetFile>,
    #[serde(default)]
    initial: JointValues,
}

/// A targets file holds one set or a list of sets.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum TargetsFile {
    One(TargetSetFile),
    Many(Vec<TargetSetFile>),
}

/// How far from 1 a quaternion's norm may be; it is then normalised.
const UNIT_TOLERANCE: f64 = 1e-3;

impl TargetSet {
    /// Parses a targets file (JSON; one set or a list) against `scene`. The second
    /// value says whether the file held a list.
    pub fn parse_file(text: &str, scene: &Scene) -> Result<(Vec<Self>, bool), String> {
        let file: TargetsFile = serde_json::from_str(text).map_err(|e| {
            format!("expected {{\"sites\": [{{\"name\", \"position\", \"quaternion\"?}}], \"initial\"?}} or a list of those: {e}")
        })?;
        let (sets, is_list) = match file {
            TargetsFile::One(set) => (vec![set], false),
            TargetsFile::Many(sets) => (sets, true),
        };
        let resolved = sets
            .into_iter()
            .map(|s| Self::resolve(s, scene).map_err(|e| e.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        if resolved.is_empty() {
            return Err(IkError::NoTargets.to_string());
        }
        Ok((resolved, is_list))
    }

    fn resolve(file: TargetSetFile, scene: &Scene) -> Result<Self, IkError> {
        if file.sites.is_empty() {
            return Err(IkError::NoTargets);
        }
        let targets = file
            .sites
            .into_iter()
            .map(|s| resolve_site(s, scene))
            .collect::<Result<Vec<_>, _>>()?;
        let initial = file.initial.apply(scene, &scene.start().qpos)?;
        Ok(Self { targets, initial })
    }
}

fn resolve_site(s: SiteTargetFile, scene: &Scene) -> Result<SiteTarget, IkError> {
    let site = scene.site(&s.name).ok_or_else(|| IkError::UnknownSite {
        name: s.name.clone(),
        valid: scene.site_names().join(", "),
    })?;
    if s.position.iter().any(|v| !v.is_finite()) {
        return Err(IkError::NonFinite {
            site: s.name,
            what: "position",
        });
    }
    let mut target = SiteTarget::position(site, &s.name, Vec3::from(s.position));
    for weight in [s.position_weight, s.orientation_weight]
        .into_iter()
        .flatten()
    {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(IkError::BadWeight {
                site: s.name,
                weight,
            });
        }
    }
    target.position_weight = s.position_weight.unwrap_or(1.0);
    target.orientation_weight = s.orientation_weight.unwrap_or(1.0);
    if let Some(q) = s.quaternion {
        if q.iter().any(|v| !v.is_finite()) {
            return Err(IkError::NonFinite {
                site: s.name,
                what: "quaternion",
            });
        }
        let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > UNIT_TOLERANCE {
            return Err(IkError::NonUnitQuaternion {
                site: s.name,
                quaternion: q,
                norm,
            });
        }
        let unit = crate::math::unit_quaternion(q).ok_or(IkError::NonFinite {
            site: s.name.clone(),
            what: "quaternion",
        })?;
        target = target.with_orientation(unit);
    }
    Ok(target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    #[test]
    fn rotation_vector_is_exact_near_half_turn() {
        for angle in [0.1, 1.0, PI - 1e-6, PI] {
            let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
            let q = UnitQuaternion::from_scaled_axis(axis * angle);
            let v = rotation_vector(&q);
            assert!(
                (v.norm() - angle).abs() < 1e-9,
                "angle {angle}: got {}",
                v.norm()
            );
            if angle < PI {
                assert!((v.normalize() - axis).norm() < 1e-6);
            }
        }
        // The double cover: −q is the same rotation, the same vector.
        let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 2.5));
        let neg = UnitQuaternion::new_unchecked(-q.into_inner());
        assert!((rotation_vector(&q) - rotation_vector(&neg)).norm() < 1e-12);
    }
}
