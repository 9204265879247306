//! Settings of a validation, each with its default and checked when used.

use serde::{Deserialize, Serialize};

use super::ValidationError;

/// Settings of [`super::validate_grasp`]. Durations are simulated time \[s\] and
/// are rounded to whole time steps; lengths in metres, angles in degrees. How
/// far the squeeze presses is the hand's (its description's `squeeze`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationSettings {
    /// Closing the hand from its open pre-shape to the grasp \[s\]; default 0.5.
    pub close_duration: f64,
    /// Pressing past the grasp by the hand's squeeze \[s\]; default 0.3.
    pub squeeze_duration: f64,
    /// Holding still after the squeeze, before the lift \[s\]; default 0.2.
    pub settle_duration: f64,
    /// Deepest hand–object penetration \[m\] accepted at the start of the lift;
    /// default 0.01.
    pub max_penetration: f64,
    /// Farthest a hand–object contact may lie from the object's real surface at
    /// the end of the hold \[m\] (a contact on a convex part over empty space is
    /// not a grasp); default 0.002. Objects whose parts are their surface pass.
    #[serde(default = "default_max_surface_distance")]
    pub max_surface_distance: f64,
    /// Height the palm rises \[m\]; default 0.20.
    pub lift_height: f64,
    /// Duration T of the lift \[s\]; default 1.5. Minimum-jerk timing, so the
    /// peak acceleration is 5.77·h/T² (0.51 m/s² for h = 0.2 m); 1 s and 2 s
    /// are measured in `docs/benchmarks.md`.
    pub lift_duration: f64,
    /// Spacing of the lift's IK waypoints along the palm's path \[m\]; default 0.01.
    pub waypoint_spacing: f64,
    /// Duration of the hold at the top \[s\]; default 2.0.
    pub hold_duration: f64,
    /// Rise of the object \[m\] at the end of the hold that counts as lifted;
    /// default 0.15.
    pub min_object_rise: f64,
    /// Largest displacement of the object relative to the palm during the hold
    /// \[m\]; default 0.02.
    pub max_slip: f64,
    /// Largest rotation of the object relative to the palm during the hold \[deg\];
    /// default 15.
    pub max_slip_angle_deg: f64,
    /// Run the disturbance test; default true.
    pub disturbance: bool,
    /// Acceleration a [m/s²] of the disturbing force F = m·a; default 10.
    pub disturbance_acceleration: f64,
    /// Time the grasped object is left in the weightless world before the first
    /// push, so that the grip (squeezed against the table under gravity) finds its
    /// own equilibrium \[s\]; default 0.5.
    pub disturbance_release_duration: f64,
    /// Duration of each push \[s\]; default 2.0.
    pub disturbance_duration: f64,
    /// Displacement \[m\] below which a push passes; default 0.05.
    pub disturbance_max_displacement: f64,
    /// The stricter displacement rule \[m\]; default 0.02.
    pub disturbance_strict_displacement: f64,
    /// Rotation \[deg\] below which a push passes (both rules); default 15.
    pub disturbance_max_angle_deg: f64,
    /// Speed v_s \[m/s\] under which a stage whose end state is not needed may
    /// end early: the hold, the disturbance test's release and each push. Once
    /// the object has moved slower than v_s for [`Self::settled_duration`]
    /// (every point of it: ‖v‖ + ‖ω‖ρ, ρ its bounding radius; in the hold,
    /// relative to the palm) and even moving on at v_s for the time t left could
    /// not change the stage's verdict (displacement + v_s·t and angle +
    /// (v_s/ρ)·t each below a limit or already past it), the stage stops there.
    /// The hand holds still under a constant load, so a grasp at rest has found
    /// its equilibrium. 0 turns early ends off; default 0.005 (against
    /// full-length stages in `docs/benchmarks.md`).
    pub settled_speed: f64,
    /// Time the object must stay slower than [`Self::settled_speed`] before a
    /// stage may end early \[s\]; default 0.05 (against 0.1 in
    /// `docs/benchmarks.md`).
    pub settled_duration: f64,
    /// Interval of the object trajectory's samples \[s\]; default 0.02.
    pub sample_interval: f64,
    /// Interval of the frame callback \[s\] (see [`super::validate_grasp_recorded`]);
    /// default 0.04 (25 frames per second).
    pub frame_interval: f64,
}

fn default_max_surface_distance() -> f64 {
    0.002
}

impl Default for ValidationSettings {
    fn default() -> Self {
        Self {
            close_duration: 0.5,
            squeeze_duration: 0.3,
            settle_duration: 0.2,
            max_penetration: 0.01,
            max_surface_distance: default_max_surface_distance(),
            lift_height: 0.20,
            lift_duration: 1.5,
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
            settled_speed: 0.005,
            settled_duration: 0.05,
            sample_interval: 0.02,
            frame_interval: 0.04,
        }
    }
}

impl ValidationSettings {
    /// Checks every setting: durations, lengths and intervals finite and
    /// positive (the thresholds may be 0).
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
            ("max_penetration", self.max_penetration),
            ("max_surface_distance", self.max_surface_distance),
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
            ("settled_speed", self.settled_speed),
            ("settled_duration", self.settled_duration),
        ];
        crate::math::check_settings(&positive, &non_negative)
            .map_err(ValidationError::BadSettings)?;
        Ok(())
    }
}

/// Settings of [`super::place_object`]: the grasp, lift and hold of
/// [`ValidationSettings`] (its disturbance test is not run), then the carry over
/// the container, the release and the fall. Durations in simulated seconds,
/// lengths in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaceSettings {
    /// The staged grasp, lift and hold; default [`ValidationSettings::default`].
    pub grasp: ValidationSettings,
    /// Height \[m\] of the lowest point of the hand and the object above the
    /// container's rim while the palm moves across to the container; default 0.05.
    pub carry_clearance: f64,
    /// Height \[m\] of that lowest point above the rim where the hand opens; at most
    /// [`Self::carry_clearance`]; default 0.02.
    pub release_clearance: f64,
    /// Peak palm speed v_max along each straight leg of the carry [m/s]; default 0.3.
    pub carry_speed: f64,
    /// Peak palm acceleration a_max along each leg [m/s²]; default 1.0.
    pub carry_acceleration: f64,
    /// Largest palm position error \[m\] of the carry's IK waypoints; a carry that
    /// misses by more is not run (the container is out of reach); default 0.005.
    pub max_carry_ik_error: f64,
    /// Opening the hand from the squeezed grasp to its open pre-shape \[s\]; default 0.5.
    pub open_duration: f64,
    /// Rise of the open hand's palm after the release \[m\], so that nothing but
    /// the container holds the object; default 0.10.
    pub retreat_height: f64,
    /// Longest time the released object is given, from the end of the retreat,
    /// to come to rest \[s\]; default 3.0.
    pub fall_duration: f64,
    /// Speed bound [m/s] under which the object counts as at rest: ‖v‖ + ‖ω‖ ρ,
    /// with v its centre's velocity, ω its angular velocity and ρ its bounding
    /// radius, bounds the speed of every point of it; default 0.02. (A ball keeps
    /// rolling at a few mm/s for seconds under the objects' small rolling
    /// friction, 10⁻⁴ m, which this bound, twice its centre's speed for a rolling
    /// ball, accepts.)
    pub rest_speed: f64,
    /// Time the object must stay under the rest speed to count as at rest; the
    /// fall ends then \[s\]; default 0.5.
    pub rest_duration: f64,
}

impl Default for PlaceSettings {
    fn default() -> Self {
        Self {
            grasp: ValidationSettings::default(),
            carry_clearance: 0.05,
            release_clearance: 0.02,
            carry_speed: 0.3,
            carry_acceleration: 1.0,
            max_carry_ik_error: 0.005,
            open_duration: 0.5,
            retreat_height: 0.10,
            fall_duration: 3.0,
            rest_speed: 0.02,
            rest_duration: 0.5,
        }
    }
}

impl PlaceSettings {
    /// Checks the grasp's settings and these: every one finite and positive (the
    /// clearances may be 0), and the release no higher than the carry.
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.grasp.validate()?;
        let positive = [
            ("carry_speed", self.carry_speed),
            ("carry_acceleration", self.carry_acceleration),
            ("max_carry_ik_error", self.max_carry_ik_error),
            ("open_duration", self.open_duration),
            ("retreat_height", self.retreat_height),
            ("fall_duration", self.fall_duration),
            ("rest_speed", self.rest_speed),
            ("rest_duration", self.rest_duration),
        ];
        let (carry, release) = (self.carry_clearance, self.release_clearance);
        let non_negative = [("carry_clearance", carry), ("release_clearance", release)];
        crate::math::check_settings(&positive, &non_negative)
            .map_err(ValidationError::BadSettings)?;
        if release > carry {
            return Err(ValidationError::BadSettings(format!(
                "release_clearance ≤ carry_clearance is required, got {release} > {carry}"
            )));
        }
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
            max_slip: -0.1,
            ..ValidationSettings::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("max_slip"));
    }

    #[test]
    fn place_settings_check_their_own_values_and_the_grasp_s() {
        assert!(PlaceSettings::default().validate().is_ok());
        let bad = PlaceSettings {
            release_clearance: 0.1,
            ..PlaceSettings::default()
        };
        let err = bad.validate().unwrap_err().to_string();
        assert!(err.contains("release_clearance ≤ carry_clearance"), "{err}");
        let bad = PlaceSettings {
            fall_duration: 0.0,
            ..PlaceSettings::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("fall_duration")
        );
        let mut bad = PlaceSettings::default();
        bad.grasp.lift_height = -1.0;
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("lift_height")
        );
    }
}
