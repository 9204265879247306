//! What each grasp of a dataset draws: the object's pose and scale, and the
//! approach of the palm.

use std::f64::consts::PI;

use nalgebra::{Rotation3, Unit};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::math::Vec3;
use crate::random::seeded_rng;
use crate::scene::Arm;
use crate::synthesis::Approach;

/// Stream key of dataset draws: b"dataset" as a little-endian number.
pub const DATASET: u64 = u64::from_le_bytes(*b"dataset\0");

/// The ranges each grasp draws from, uniformly; every range documented with
/// its default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrawSettings {
    /// Offset of the object's centre from its table spot, in x and y, each in
    /// [−j, j] \[m\]; default 0.02.
    pub position_jitter: f64,
    /// Scale of the object's shape, in [lo, hi]; default [0.9, 1.1].
    pub scale: [f64; 2],
    /// Azimuth φ of the palm normal about the vertical, measured from +x (away
    /// from the arm's base), in [−φ, φ] \[deg\]; default 60.
    pub azimuth_deg: f64,
    /// Elevation θ of the approach below the horizontal, in [lo, hi] \[deg\]:
    /// 0 from the side, 90 from above; default [0, 90]. Never from below the
    /// table's plane.
    pub elevation_deg: [f64; 2],
    /// Roll ψ of the fingers about the palm normal, in [−ψ, ψ] \[deg\]; default 30.
    pub roll_deg: f64,
}

impl Default for DrawSettings {
    fn default() -> Self {
        Self {
            position_jitter: 0.02,
            scale: [0.9, 1.1],
            azimuth_deg: 60.0,
            elevation_deg: [0.0, 90.0],
            roll_deg: 30.0,
        }
    }
}

impl DrawSettings {
    /// The draws for a hand on `arm`: the defaults for the Sawyer and the
    /// described arms (azimuth within ±60° of +x, the directions the Sawyer
    /// reaches), approaches from all
    /// around (azimuth ±180°) for a floating hand.
    pub fn for_arm(arm: Arm) -> Self {
        match arm {
            Arm::Sawyer | Arm::Described(_) => Self::default(),
            Arm::Floating => Self {
                azimuth_deg: 180.0,
                ..Self::default()
            },
        }
    }

    /// Checks every range: finite, ordered, the jitter ≤ 0.1 m, scales in
    /// [0.1, 10], the azimuth ≤ 180°, elevations in [0°, 90°], the roll ≤ 180°.
    pub fn validate(&self) -> Result<(), String> {
        let checks = [
            (
                "position_jitter",
                (0.0..=0.1).contains(&self.position_jitter),
            ),
            (
                "scale",
                self.scale[0] <= self.scale[1]
                    && (0.1..=10.0).contains(&self.scale[0])
                    && (0.1..=10.0).contains(&self.scale[1]),
            ),
            ("azimuth_deg", (0.0..=180.0).contains(&self.azimuth_deg)),
            (
                "elevation_deg",
                self.elevation_deg[0] <= self.elevation_deg[1]
                    && (0.0..=90.0).contains(&self.elevation_deg[0])
                    && (0.0..=90.0).contains(&self.elevation_deg[1]),
            ),
            ("roll_deg", (0.0..=180.0).contains(&self.roll_deg)),
        ];
        match checks.iter().find(|(_, ok)| !ok) {
            Some((name, _)) => Err(format!("draw setting `{name}` is out of its range")),
            None => Ok(()),
        }
    }
}

/// One grasp's draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Offset of the object from its table spot in x and y \[m\].
    pub offset: [f64; 2],
    /// Yaw of the object about the vertical \[rad\].
    pub yaw: f64,
    /// Scale of the object's shape.
    pub scale: f64,
    /// The approach: palm normal and finger direction, world frame.
    pub approach: Approach,
}

impl Draw {
    /// The draw of grasp `index` of the object keyed `object_key` (a hash of
    /// its spec, [`object_key`]) for `seed`, in this order: x and y offsets,
    /// yaw in [−π, π), scale, azimuth, elevation, roll. The approach is
    /// a(θ, φ) = R_z(φ) (cos θ, 0, −sin θ), fingers R_a(ψ) R_z(φ) (0, 1, 0).
    pub fn new(seed: u64, object_key: u64, index: usize, settings: &DrawSettings) -> Self {
        let mut rng = seeded_rng(seed, &[DATASET, object_key, index as u64]);
        let mut uniform = |lo: f64, hi: f64| {
            if hi > lo {
                rng.random_range(lo..=hi)
            } else {
                lo
            }
        };
        let j = settings.position_jitter;
        let offset = [uniform(-j, j), uniform(-j, j)];
        let yaw = uniform(-PI, PI);
        let scale = uniform(settings.scale[0], settings.scale[1]);
        let azimuth = uniform(-settings.azimuth_deg, settings.azimuth_deg).to_radians();
        let [lo, hi] = settings.elevation_deg;
        let elevation = uniform(lo, hi).to_radians();
        let roll = uniform(-settings.roll_deg, settings.roll_deg).to_radians();
        let turn = Rotation3::from_axis_angle(&Vec3::z_axis(), azimuth);
        let normal = turn * Vec3::new(elevation.cos(), 0.0, -elevation.sin());
        let fingers =
            Rotation3::from_axis_angle(&Unit::new_normalize(normal), roll) * (turn * Vec3::y());
        Self {
            offset,
            yaw,
            scale,
            approach: Approach {
                direction: normal,
                fingers,
            },
        }
    }
}

/// A stable 64-bit key of an object spec (FNV-1a of its text), so that an
/// object's draws depend on the object, not on its place in the list.
pub fn object_key(spec: &str) -> u64 {
    crate::math::fnv1a64(spec.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_reproducible_and_within_their_ranges() {
        let settings = DrawSettings::default();
        let key = object_key("cube");
        assert_eq!(
            Draw::new(7, key, 3, &settings),
            Draw::new(7, key, 3, &settings)
        );
        assert_ne!(
            Draw::new(7, key, 3, &settings),
            Draw::new(7, key, 4, &settings)
        );
        assert_ne!(
            Draw::new(7, key, 3, &settings),
            Draw::new(7, object_key("ball"), 3, &settings)
        );
        for i in 0..200 {
            let d = Draw::new(1, key, i, &settings);
            let (a, f) = (d.approach.direction, d.approach.fingers);
            assert!((a.norm() - 1.0).abs() < 1e-12 && (f.norm() - 1.0).abs() < 1e-12);
            assert!(a.dot(&f).abs() < 1e-12, "fingers across the palm normal");
            assert!(a.z <= 1e-12, "never from below the table's plane");
            assert!(a.x >= 60f64.to_radians().cos() * (a.x * a.x + a.y * a.y).sqrt() - 1e-12);
            assert!((0.9..=1.1).contains(&d.scale));
            assert!(d.offset.iter().all(|o| o.abs() <= 0.02));
        }
    }

    #[test]
    fn bad_ranges_are_named() {
        let bad = DrawSettings {
            elevation_deg: [10.0, 100.0],
            ..DrawSettings::default()
        };
        assert!(bad.validate().unwrap_err().contains("elevation_deg"));
        assert!(DrawSettings::default().validate().is_ok());
    }
}
