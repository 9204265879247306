//! Settings of a validation, each with its default and checked when used.

use super::ValidationError;

/// The Allegro hand's flexion joints: the three of each finger and the thumb's
/// last two. The default joints that [`ValidationSettings::squeeze`] presses.
pub const ALLEGRO_FLEXION_JOINTS: [&str; 11] = [
    "ff_j1", "ff_j2", "ff_j3", "mf_j1", "mf_j2", "mf_j3", "rf_j1", "rf_j2", "rf_j3", "th_j2",
    "th_j3",
];

/// Settings of [`super::validate_grasp`]. Durations are simulated time [s] and
/// are rounded to whole time steps; lengths in metres, angles in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationSettings {
    /// Closing the hand from its open pre-shape to the grasp [s]; default 0.5.
    pub close_duration: f64,
    /// Pressing past the grasp by [`Self::squeeze`] [s]; default 0.3.
    pub squeeze_duration: f64,
    /// Holding still after the squeeze, before the lift [s]; default 0.2.
    pub settle_duration: f64,
    /// Extra flexion Δq [rad] commanded past the grasp on [`Self::squeeze_joints`],
    /// so that the servos press: a joint stopped at contact pushes with kp·Δq, with
    /// the Allegro's kp = 5 N·m/rad 0.5 N·m at the default (inside its ±0.7 N·m
    /// limit, so the press still grows with Δq); default 0.1. On the ball, 0.15
    /// held as well but less reliably under the disturbance test (the firmer
    /// squeeze turned the ball by more than 15° in some grasps) and pressed deeper.
    pub squeeze: f64,
    /// The hand joints the squeeze presses; default [`ALLEGRO_FLEXION_JOINTS`].
    pub squeeze_joints: Vec<String>,
    /// Deepest hand–object penetration [m] accepted at the start of the lift;
    /// default 0.01.
    pub max_penetration: f64,
    /// Height the palm rises [m]; default 0.20.
    pub lift_height: f64,
    /// Duration of the lift [s]; default 1.0.
    pub lift_duration: f64,
    /// Spacing of the lift's IK waypoints along the palm's path [m]; default 0.01.
    pub waypoint_spacing: f64,
    /// Duration of the hold at the top [s]; default 2.0.
    pub hold_duration: f64,
    /// Rise of the object [m] at the end of the hold that counts as lifted;
    /// default 0.15.
    pub min_object_rise: f64,
    /// Largest displacement of the object relative to the palm during the hold
    /// [m]; default 0.02.
    pub max_slip: f64,
    /// Largest rotation of the object relative to the palm during the hold [deg];
    /// default 15.
    pub max_slip_angle_deg: f64,
    /// Run the disturbance test; default true.
    pub disturbance: bool,
    /// Acceleration a [m/s²] of the disturbing force F = m·a; default 10.
    pub disturbance_acceleration: f64,
    /// Time the grasped object is left in the weightless world before the first
    /// push, so that the grip (squeezed against the table under gravity) finds its
    /// own equilibrium [s]; default 0.5.
    pub disturbance_release_duration: f64,
    /// Duration of each push [s]; default 2.0.
    pub disturbance_duration: f64,
    /// Displacement [m] below which a push passes; default 0.05.
    pub disturbance_max_displacement: f64,
    /// The stricter displacement rule [m]; default 0.02.
    pub disturbance_strict_displacement: f64,
    /// Rotation [deg] below which a push passes (both rules); default 15.
    pub disturbance_max_angle_deg: f64,
    /// Interval of the object trajectory's samples [s]; default 0.02.
    pub sample_interval: f64,
    /// Interval of the frame callback [s] (see [`super::validate_grasp_recorded`]);
    /// default 0.04 (25 frames per second).
    pub frame_interval: f64,
}

impl Default for ValidationSettings {
    fn default() -> Self {
        Self {
            close_duration: 0.5,
            squeeze_duration: 0.3,
            settle_duration: 0.2,
            squeeze: 0.1,
            squeeze_joints: ALLEGRO_FLEXION_JOINTS.map(String::from).to_vec(),
            max_penetration: 0.01,
            lift_height: 0.20,
            lift_duration: 1.0,
            waypoint_spacing: 0.01,
            hold_duration: 2.0,
            min_object_rise: 0.15,
            max_slip: 0.02,
            max_slip_angle_deg: 15.0,
            disturbance: true,
            disturbance_acceleration: 10.0,
            disturbance_release_duration: 0.5,
            disturbance_duration: 2.0,
            disturbance_max_displacement: 0.05,
            disturbance_strict_displacement: 0.02,
            disturbance_max_angle_deg: 15.0,
            sample_interval: 0.02,
            frame_interval: 0.04,
        }
    }
}

impl ValidationSettings {
    /// Checks every setting: durations, lengths and intervals finite and
    /// positive (the squeeze and the thresholds may be 0).
    pub fn validate(&self) -> Result<(), ValidationError> {
        let positive = [
            ("close_duration", self.close_duration),
            ("squeeze_duration", self.squeeze_duration),
            ("settle_duration", self.settle_duration),
            ("lift_height", self.lift_height),
            ("lift_duration", self.lift_duration),
            ("waypoint_spacing", self.waypoint_spacing),
            ("hold_duration", self.hold_duration),
            (
                "disturbance_release_duration",
                self.disturbance_release_duration,
            ),
            ("disturbance_duration", self.disturbance_duration),
            ("sample_interval", self.sample_interval),
            ("frame_interval", self.frame_interval),
        ];
        let non_negative = [
            ("squeeze", self.squeeze),
            ("max_penetration", self.max_penetration),
            ("min_object_rise", self.min_object_rise),
            ("max_slip", self.max_slip),
            ("max_slip_angle_deg", self.max_slip_angle_deg),
            ("disturbance_acceleration", self.disturbance_acceleration),
            (
                "disturbance_max_displacement",
                self.disturbance_max_displacement,
            ),
            (
                "disturbance_strict_displacement",
                self.disturbance_strict_displacement,
            ),
            ("disturbance_max_angle_deg", self.disturbance_max_angle_deg),
        ];
        crate::math::check_settings(&positive, &non_negative)
            .map_err(ValidationError::BadSettings)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        assert!(ValidationSettings::default().validate().is_ok());
        let bad = ValidationSettings {
            hold_duration: f64::NAN,
            ..ValidationSettings::default()
        };
        let err = bad.validate().unwrap_err().to_string();
        assert!(err.contains("hold_duration"), "{err}");
        let bad = ValidationSettings {
            squeeze: -0.1,
            ..ValidationSettings::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("squeeze"));
    }
}
