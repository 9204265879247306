//! Targets: where a site should be and, optionally, how it should be turned.

use nalgebra::UnitQuaternion;
use serde_json::Value;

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
#[derive(Debug, Clone)]
struct SiteTargetFile {
    name: String,
    position: [f64; 3],
    quaternion: Option<[f64; 4]>,
    position_weight: Option<f64>,
    orientation_weight: Option<f64>,
}

/// A target set as written in a targets file.
#[derive(Debug, Clone)]
struct TargetSetFile {
    sites: Vec<SiteTargetFile>,
    initial: JointValues,
}

/// Most target sets one targets file may hold.
pub const MAX_TARGET_SETS: usize = 10_000;

/// How far from 1 a quaternion's norm may be; it is then normalised.
const UNIT_TOLERANCE: f64 = 1e-3;

/// What a JSON value is, for error messages.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

fn numbers<const N: usize>(field: &str, v: &Value) -> Result<[f64; N], String> {
    let list = v
        .as_array()
        .ok_or_else(|| format!("{field}: expected {N} numbers, found {}", kind(v)))?;
    if list.len() != N {
        return Err(format!(
            "{field}: expected {N} numbers, found {}",
            list.len()
        ));
    }
    let mut out = [0.0; N];
    for (k, (slot, x)) in out.iter_mut().zip(list).enumerate() {
        *slot = x
            .as_f64()
            .ok_or_else(|| format!("{field}[{k}]: expected a number, found {}", kind(x)))?;
    }
    Ok(out)
}

fn number(field: &str, v: &Value) -> Result<f64, String> {
    v.as_f64()
        .ok_or_else(|| format!("{field}: expected a number, found {}", kind(v)))
}

fn site_file(field: &str, v: &Value) -> Result<SiteTargetFile, String> {
    let map = v
        .as_object()
        .ok_or_else(|| format!("{field}: expected an object, found {}", kind(v)))?;
    let mut site = SiteTargetFile {
        name: String::new(),
        position: [0.0; 3],
        quaternion: None,
        position_weight: None,
        orientation_weight: None,
    };
    let (mut has_name, mut has_position) = (false, false);
    for (key, x) in map {
        let at = format!("{field}.{key}");
        match key.as_str() {
            "name" => {
                site.name = x
                    .as_str()
                    .ok_or_else(|| format!("{at}: expected a string, found {}", kind(x)))?
                    .to_string();
                has_name = true;
            }
            "position" => {
                site.position = numbers(&at, x)?;
                has_position = true;
            }
            "quaternion" if x.is_null() => {}
            "quaternion" => site.quaternion = Some(numbers(&at, x)?),
            "position_weight" => site.position_weight = Some(number(&at, x)?),
            "orientation_weight" => site.orientation_weight = Some(number(&at, x)?),
            _ => {
                return Err(format!(
                    "{at}: unknown field (valid: name, position, quaternion, position_weight, orientation_weight)"
                ));
            }
        }
    }
    if !has_name {
        return Err(format!("{field}.name: missing"));
    }
    if !has_position {
        return Err(format!("{field}.position: missing"));
    }
    Ok(site)
}

fn set_file(prefix: &str, v: &Value) -> Result<TargetSetFile, String> {
    let at = |key: &str| format!("{prefix}{key}");
    let map = v.as_object().ok_or_else(|| {
        let here = prefix.trim_end_matches('.');
        format!(
            "{here}: expected an object {{\"sites\": [...]}}, found {}",
            kind(v)
        )
    })?;
    let mut set = TargetSetFile {
        sites: Vec::new(),
        initial: JointValues::default(),
    };
    let mut has_sites = false;
    for (key, x) in map {
        match key.as_str() {
            "sites" => {
                let list = x
                    .as_array()
                    .ok_or_else(|| format!("{}: expected a list, found {}", at(key), kind(x)))?;
                set.sites = list
                    .iter()
                    .enumerate()
                    .map(|(i, s)| site_file(&format!("{prefix}sites[{i}]"), s))
                    .collect::<Result<_, _>>()?;
                has_sites = true;
            }
            "initial" => set.initial = JointValues::from_json(x, &format!("{prefix}initial."))?,
            _ => {
                return Err(format!(
                    "{}: unknown field (valid: sites, initial)",
                    at(key)
                ));
            }
        }
    }
    if !has_sites {
        return Err(format!("{}: missing", at("sites")));
    }
    Ok(set)
}

impl TargetSet {
    /// Parses a targets file (JSON; one set `{"sites": [...], "initial": {...}}` or a list of
    /// at most [`MAX_TARGET_SETS`]) against `scene`. The second value says whether the file
    /// held a list. Errors name the field, e.g. `sites[0].quaternion: expected 4 numbers,
    /// found 3` (`[2].sites[0]…` in a list).
    pub fn parse_file(text: &str, scene: &Scene) -> Result<(Vec<Self>, bool), String> {
        let value: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let (sets, is_list) = match &value {
            Value::Array(list) => {
                if list.len() > MAX_TARGET_SETS {
                    return Err(format!(
                        "{} target sets are too many; at most {MAX_TARGET_SETS} are allowed",
                        list.len()
                    ));
                }
                let sets = list
                    .iter()
                    .enumerate()
                    .map(|(i, v)| set_file(&format!("[{i}]."), v))
                    .collect::<Result<Vec<_>, _>>()?;
                (sets, true)
            }
            other => (vec![set_file("", other)?], false),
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
