//! The pre-grasp: the arm's IK puts the palm at the object, facing it.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use super::{SynthesisError, SynthesisSettings};
use crate::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use crate::math::Vec3;
use crate::scene::{Kinematics, PalmSpec, Scene};

/// Where the palm comes from: its inner-face normal points along `direction`
/// (toward the object) and the fingers along `fingers` (made orthogonal to it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Approach {
    /// Palm normal, world frame.
    pub direction: Vec3,
    /// Finger direction, world frame.
    pub fingers: Vec3,
}

impl Approach {
    /// From above: palm normal (0, 0, −1), fingers along +x (the course's
    /// palm quaternion (0.7071, 0, 0.7071, 0)); the thumb opposes the fingers
    /// along x and the fingers spread along y.
    pub fn top() -> Self {
        Self {
            direction: Vec3::new(0.0, 0.0, -1.0),
            fingers: Vec3::new(1.0, 0.0, 0.0),
        }
    }

    /// From the side: palm normal (1, 0, 0) (away from the robot's base),
    /// fingers along +y, so they curl about the vertical axis; the thumb is
    /// below them and the fingers are stacked along z.
    pub fn side() -> Self {
        Self {
            direction: Vec3::new(1.0, 0.0, 0.0),
            fingers: Vec3::new(0.0, 1.0, 0.0),
        }
    }

    /// This approach turned about its palm normal a so that the fingers f span
    /// the narrowest width of the object across a: from above, the thumb
    /// opposes the fingers along f, so the grip closes across the object's
    /// narrowest part (an elongated object is pinched across, not end to end).
    /// The candidates are f(θ) = cos θ f + sin θ (a × f) for θ in 3° steps over
    /// [−90°, 90°), the turns that keep the fingers on f's side; the width
    /// across u is w(u) = h(u) + h(−u) with `support` the object's support
    /// function h. `None` (no turn) unless the narrowest width is at least 5 mm
    /// narrower than along f (a round object keeps f) and the approach is
    /// within 45° of the vertical (turning a side approach would swing the
    /// thumb or the fingers into the table), or when the support is unknown.
    pub fn turned_to_narrowest(&self, support: impl Fn(&Vec3) -> Option<f64>) -> Option<Self> {
        let orientation = self.palm_orientation().ok()?;
        let (normal, fingers) = (orientation * Vec3::x(), orientation * Vec3::z());
        if !near_vertical(&normal) {
            return None;
        }
        let width = |u: &Vec3| Some(support(u)? + support(&-u)?);
        let current = width(&fingers)?;
        let side = normal.cross(&fingers);
        let (narrowest, turned) = (0..TURN_STEPS)
            .map(|k| {
                let theta = -FRAC_PI_2 + PI * k as f64 / TURN_STEPS as f64;
                fingers * theta.cos() + side * theta.sin()
            })
            .filter_map(|f| Some((width(&f)?, f)))
            .min_by(|(a, _), (b, _)| a.total_cmp(b))?;
        (narrowest <= current - MIN_NARROWING).then_some(Self {
            direction: normal,
            fingers: turned,
        })
    }

    /// The palm site's orientation: local x = palm normal, z = fingers, y = z × x.
    /// For [`Approach::top`] this is the course's quaternion (0.7071, 0, 0.7071, 0).
    pub fn palm_orientation(&self) -> Result<UnitQuaternion<f64>, SynthesisError> {
        let finite = self
            .direction
            .iter()
            .chain(self.fingers.iter())
            .all(|v| v.is_finite());
        let x = self.direction.try_normalize(1e-9).filter(|_| finite);
        let z = x.and_then(|x| (self.fingers - x * x.dot(&self.fingers)).try_normalize(1e-9));
        let (Some(x), Some(z)) = (x, z) else {
            return Err(SynthesisError::BadSettings(
                "approach direction and finger direction must be finite, non-zero and not parallel"
                    .into(),
            ));
        };
        let y = z.cross(&x);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        Ok(UnitQuaternion::from_rotation_matrix(&r))
    }
}

impl std::str::FromStr for Approach {
    type Err = String;
    /// `top` ([`Approach::top`]), `side` ([`Approach::side`]), or six numbers
    /// `DX,DY,DZ,FX,FY,FZ`: the palm normal, then the finger direction, world frame.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "top" => return Ok(Self::top()),
            "side" => return Ok(Self::side()),
            _ => {}
        }
        let expected = "expected top, side or six numbers DX,DY,DZ,FX,FY,FZ";
        let numbers: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("approach `{s}`: {expected}"))?;
        let [dx, dy, dz, fx, fy, fz] = numbers[..] else {
            return Err(format!(
                "approach `{s}`: {expected}, got {} numbers",
                numbers.len()
            ));
        };
        let approach = Self {
            direction: Vec3::new(dx, dy, dz),
            fingers: Vec3::new(fx, fy, fz),
        };
        approach
            .palm_orientation()
            .map_err(|e| format!("approach `{s}`: {e}"))?;
        Ok(approach)
    }
}

/// The pre-grasp configuration and how well the arm reached it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PreGrasp {
    /// The palm target position \[m\].
    pub palm_target: [f64; 3],
    /// The palm normal of the approach (unit, world frame).
    pub palm_normal: [f64; 3],
    /// The finger direction of the approach (unit, orthogonal to the normal, world frame).
    pub fingers: [f64; 3],
    /// Whether the arm's IK converged.
    pub converged: bool,
    /// Position error of the palm \[m\].
    pub position_error: f64,
    /// Orientation error of the palm \[rad\].
    pub orientation_error: f64,
    /// The configuration: arm at the pre-grasp, hand in its pre-shape (nq).
    #[serde(skip)]
    pub qpos: Vec<f64>,
}

/// Puts the hand joints of `qpos` in the hand's open pre-shape (its
/// description's `open`, the other hand joints at 0 within their ranges; our
/// Allegro's: the thumb rotated under the palm, the fingers straight).
pub fn preshape(scene: &Scene, qpos: &mut [f64]) {
    let h = scene.handles();
    for (j, &v) in h.hand_joints.iter().zip(&h.open) {
        qpos[j.qpos_adr] = v;
    }
}

/// The palm site's orientation for the approach frame `frame` (local x = palm
/// normal, z = fingers, y = z × x): R = F Lᵀ, L the frame of the palm's own
/// normal and finger axes, so that R maps them onto the approach's.
fn site_orientation(palm: &PalmSpec, frame: UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let (n, f) = (palm.normal.vector(), palm.fingers.vector());
    let local = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[n, f.cross(&n), f]));
    frame * UnitQuaternion::from_rotation_matrix(&local).inverse()
}

/// Clearance \[m\] above the table to which a pre-grasp that would reach into
/// the table is raised: the closing fingers then stay clear of the objective's
/// 5 mm penalty band.
const TABLE_CLEARANCE: f64 = 0.01;
/// Least 1 − a_z² of an approach more than 45° from the vertical: within 45°
/// the palm shift and the turn to the narrowest width apply.
const MIN_ACROSS: f64 = 0.5;
/// Least vertical share u_z = 1 − a_z² of the rise direction for a pre-grasp
/// to be raised: approaches within 30° of the vertical are not (a rise of Δz
/// would move the palm Δz/u_z across the approach; the distance search moves
/// it back along the approach instead). It was 0.5 (45°), and raising the
/// approaches 45–60° from the horizontal too rescued 3 of 46 cube draws there
/// (`docs/benchmarks.md`, "Datasets").
const RISE_MIN_ACROSS: f64 = 0.25;
/// Whether a unit palm normal a is within 45° of the vertical: 1 − a_z² < 0.5.
fn near_vertical(normal: &Vec3) -> bool {
    1.0 - normal.z * normal.z < MIN_ACROSS
}

/// Turns tried by [`Approach::turned_to_narrowest`] over 180° (3° apart).
const TURN_STEPS: usize = 60;
/// Least narrowing \[m\] for which [`Approach::turned_to_narrowest`] turns the fingers.
const MIN_NARROWING: f64 = 0.005;
/// Range of the hand–table distance query \[m\]: farther counts as clear.
const TABLE_RANGE: f64 = 0.05;

/// The palm site's target for the palm `orientation` at the object centre c:
/// p = c − H·a + s·f + w·b \[m\], with a the palm normal (the approach
/// direction), f the finger direction, b = f × a the palm's local y axis (the
/// thumb's side: the thumb's base sits 1.9 cm along b from the palm's centre
/// line), H = `settings.height`, s = `settings.palm_offset` and w = `shift`
/// for an approach within 45° of the vertical, 0 for one from the side (see
/// [`SynthesisSettings::palm_shift`](super::SynthesisSettings::palm_shift)).
fn palm_target(
    centre: &Vec3,
    orientation: &UnitQuaternion<f64>,
    settings: &SynthesisSettings,
    shift: f64,
) -> Vec3 {
    let (normal, side, fingers) = (
        orientation * Vec3::x(),
        orientation * Vec3::y(),
        orientation * Vec3::z(),
    );
    let shift = if near_vertical(&normal) { shift } else { 0.0 };
    centre - normal * settings.height + fingers * settings.palm_offset + side * shift
}

/// Solves the arm for the palm pose at the object: target
/// p = c − H·a + s·f + w·b (c the object centre, a the palm normal, f the
/// finger direction, b the palm's local y axis, s the palm offset, w the palm
/// shift from above, the settings' or else the hand's; see `palm_target`). When the open hand there reaches into the
/// table (least hand–table distance d₀ < 0: a side approach at the centre
/// height of an object on the table puts the hand's lower edge and the open
/// thumb into it), the target moves by (1 cm − d₀)·u/u_z along u = ẑ − a_z·a,
/// the vertical's part across the approach, so it rises by 1 cm − d₀; not when
/// u_z = 1 − a_z² < 0.25 (within 30° of the vertical: such a pre-grasp stays
/// rejected, as from above, and the search tries the next distance). From the
/// side one rise leaves the open hand 8–10 mm above the table, above the 5 mm
/// penalty band; a tilted hand (a diagonal approach) can still overlap after
/// it, since the signed distance is not the vertical depth, so up to
/// `MAX_RISES` rises are made while it does. Orientation from
/// [`Approach::palm_orientation`].
pub fn pregrasp(
    scene: &Scene,
    approach: &Approach,
    settings: &SynthesisSettings,
) -> Result<PreGrasp, SynthesisError> {
    let object = scene.handles().object.as_ref().ok_or_else(|| {
        SynthesisError::Scene("an object (a body `object` with a free joint)".into())
    })?;
    let qpos0 = &scene.start().qpos;
    let centre = Vec3::new(
        qpos0[object.qpos_adr],
        qpos0[object.qpos_adr + 1],
        qpos0[object.qpos_adr + 2],
    );
    let orientation = approach.palm_orientation()?;
    let normal = orientation * Vec3::x();
    let shift = settings
        .palm_shift
        .unwrap_or(scene.hand().description().palm.shift);
    let target = palm_target(&centre, &orientation, settings, shift);
    let mut pre = reach(scene, target, orientation)?;
    if 1.0 - normal.z * normal.z < RISE_MIN_ACROSS {
        return Ok(pre);
    }
    let across = Vec3::z() - normal * normal.z;
    let mut target = target;
    for _ in 0..MAX_RISES {
        let clearance = table_distance(scene, &pre.qpos);
        if !pre.converged || clearance >= 0.0 {
            break;
        }
        target += across * ((TABLE_CLEARANCE - clearance) / across.z);
        pre = reach(scene, target, orientation)?;
    }
    Ok(pre)
}

/// Most rises of one pre-grasp: a rise computed from the overlap's signed
/// distance can fall short when the hand is tilted (a diagonal approach), so
/// the next one makes up the rest.
const MAX_RISES: usize = 3;

/// The arm's IK for the palm at `target` with `orientation`, hand in its pre-shape.
fn reach(
    scene: &Scene,
    target: Vec3,
    orientation: UnitQuaternion<f64>,
) -> Result<PreGrasp, SynthesisError> {
    let hand = scene.hand();
    let palm = SiteTarget::position(scene.handles().palm, hand.palm_site(), target)
        .with_orientation(site_orientation(&hand.description().palm, orientation));
    let mut solver = IkSolver::new(scene, IkSettings::default())?;
    let mut initial = scene.start().qpos.clone();
    preshape(scene, &mut initial);
    let result = solver.solve(std::slice::from_ref(&palm), JointSelection::Arm, &initial)?;
    Ok(PreGrasp {
        palm_target: target.into(),
        palm_normal: (orientation * Vec3::x()).into(),
        fingers: (orientation * Vec3::z()).into(),
        converged: result.converged,
        position_error: result.max_position_error(),
        orientation_error: result.max_orientation_error(),
        qpos: result.qpos,
    })
}

/// The least signed distance \[m\] from any hand geom to the table at `qpos`,
/// at most 5 cm (and 5 cm without a table).
fn table_distance(scene: &Scene, qpos: &[f64]) -> f64 {
    let h = scene.handles();
    let Some(table) = h.table else {
        return TABLE_RANGE;
    };
    let mut kin = Kinematics::new(scene);
    kin.set_qpos_frames(qpos);
    h.hand_geoms
        .iter()
        .map(|&g| kin.geom_distance(g, table, TABLE_RANGE).distance)
        .fold(TABLE_RANGE, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_approach_is_the_course_quaternion() {
        let q = Approach::top().palm_orientation().unwrap();
        let course = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(1.0, 0.0, 1.0, 0.0));
        assert!(q.angle_to(&course) < 1e-4);
        let parallel = Approach {
            direction: Vec3::z(),
            fingers: Vec3::z() * 2.0,
        };
        assert!(parallel.palm_orientation().is_err());
    }

    #[test]
    fn the_palm_site_turns_its_own_axes_onto_the_approach() {
        use crate::scene::Axis;
        let frame = Approach::side().palm_orientation().unwrap();
        let mut palm = crate::scene::Hand::allegro()
            .unwrap()
            .description()
            .palm
            .clone();
        assert!(site_orientation(&palm, frame).angle_to(&frame) < 1e-12);
        (palm.normal, palm.fingers) = (Axis::MinusY, Axis::PlusX);
        let r = site_orientation(&palm, frame);
        assert!((r * -Vec3::y() - Vec3::x()).norm() < 1e-12);
        assert!((r * Vec3::x() - Vec3::y()).norm() < 1e-12);
    }

    #[test]
    fn side_approach_faces_along_x_with_the_thumb_side_down() {
        let q = Approach::side().palm_orientation().unwrap();
        assert!((q * Vec3::x() - Vec3::x()).norm() < 1e-12);
        assert!((q * Vec3::z() - Vec3::y()).norm() < 1e-12);
        // The thumb sits on the palm's local +y side.
        assert!((q * Vec3::y() + Vec3::z()).norm() < 1e-12);
    }

    #[test]
    fn a_side_pregrasp_rises_to_keep_the_hand_off_the_table() {
        let scene =
            Scene::build(&crate::scene::ObjectSpec::parse("cylinder:r=0.03,h=0.12").unwrap())
                .unwrap();
        let settings = SynthesisSettings::default();
        let side = pregrasp(&scene, &Approach::side(), &settings).unwrap();
        assert!(side.converged);
        let clearance = table_distance(&scene, &side.qpos);
        assert!(
            clearance > settings.table_clearance && clearance < TABLE_CLEARANCE + 1e-4,
            "{clearance}"
        );
        let centre_z = 0.90 + 0.06;
        assert!(
            side.palm_target[2] > centre_z + 1e-3,
            "{:?}",
            side.palm_target
        );
        // From above the open hand clears the table: no rise.
        let top = pregrasp(&scene, &Approach::top(), &settings).unwrap();
        assert!((top.palm_target[2] - (centre_z + settings.height)).abs() < 1e-9);
    }

    #[test]
    fn from_above_the_palm_shifts_away_from_the_thumb() {
        let settings = SynthesisSettings {
            height: 0.1,
            palm_offset: -0.06,
            ..SynthesisSettings::default()
        };
        let c = Vec3::new(1.0, -0.2, 0.95);
        let target =
            |a: &Approach| palm_target(&c, &a.palm_orientation().unwrap(), &settings, -0.02);
        // From above (fingers +x, thumb side +y): back along x, up by H, 2 cm toward −y.
        let top = target(&Approach::top());
        assert!(
            (top - Vec3::new(0.94, -0.22, 1.05)).norm() < 1e-12,
            "{top:?}"
        );
        // Turned to fingers along +y, the thumb's side is −x: the shift is +x.
        let turned = Approach {
            direction: -Vec3::z(),
            fingers: Vec3::y(),
        };
        let turned = target(&turned);
        assert!(
            (turned - Vec3::new(1.02, -0.26, 1.05)).norm() < 1e-12,
            "{turned:?}"
        );
        // From the side no shift: back along +y by 6 cm, H along −x.
        let side = target(&Approach::side());
        assert!(
            (side - Vec3::new(0.9, -0.26, 0.95)).norm() < 1e-12,
            "{side:?}"
        );
    }

    #[test]
    fn from_above_the_fingers_turn_to_span_the_narrowest_width() {
        // A box 9 cm long along x and 6 cm wide along y: h(u) = Σ sᵢ|uᵢ|.
        let long = |u: &Vec3| Some(0.045 * u.x.abs() + 0.03 * u.y.abs() + 0.03 * u.z.abs());
        let turned = Approach::top().turned_to_narrowest(long).unwrap();
        assert!((turned.fingers.y.abs() - 1.0).abs() < 1e-9, "{turned:?}");
        assert!((turned.direction + Vec3::z()).norm() < 1e-12);
        // Along y already, round, from the side, or unknown: no turn.
        let wide = |u: &Vec3| Some(0.03 * u.x.abs() + 0.045 * u.y.abs() + 0.03 * u.z.abs());
        let round = |u: &Vec3| Some(0.04 * u.norm());
        assert_eq!(Approach::top().turned_to_narrowest(wide), None);
        assert_eq!(Approach::top().turned_to_narrowest(round), None);
        assert_eq!(Approach::side().turned_to_narrowest(long), None);
        assert_eq!(Approach::top().turned_to_narrowest(|_| None), None);
    }

    #[test]
    fn approaches_parse_by_name_or_as_six_numbers() {
        assert_eq!("top".parse::<Approach>().unwrap(), Approach::top());
        assert_eq!("side".parse::<Approach>().unwrap(), Approach::side());
        let a: Approach = "0,-1,0, 1,0,0".parse().unwrap();
        assert_eq!(a.direction, -Vec3::y());
        assert_eq!(a.fingers, Vec3::x());
        for bad in [
            "",
            "up",
            "1,0,0",
            "1,0,0,0,1,0,0",
            "1,0,0,x,1,0",
            "1,0,0,2,0,0",
            "0,0,0,1,0,0",
            "nan,0,0,0,1,0",
        ] {
            let e = bad.parse::<Approach>().unwrap_err();
            assert!(
                e.starts_with("approach `") && !e.contains('\n'),
                "{bad}: {e}"
            );
        }
    }
}
