//! The seed report's three IK experiments (its Figs. 1–3), as named runs.
//!
//! - `fig1_five_sites`: palm and digit-tip poses (five sites on our Allegro),
//!   taken from a grasp-like configuration by forward kinematics, solved with
//!   all joints from the start posture;
//! - `fig2_equator_oriented`: the digit tips on the ball's equator, 50°
//!   apart, each with the same downward orientation, all joints. The orientations
//!   contradict the hand's kinematics, so the orientation residuals stay large
//!   (as the seed found);
//! - `fig2_equator_position_only`: the same points without orientations, which
//!   the hand reaches;
//! - `fig3_palm_above_ball`: the palm 0.14 m above the ball, facing down
//!   (quaternion (0.7071, 0, 0.7071, 0)), arm joints.

use std::path::Path;

use nalgebra::UnitQuaternion;
use serde::Serialize;

use super::ExperimentError;
use crate::ik::{IkResult, IkSettings, IkSolver, JointSelection, SiteTarget};
use crate::math::Vec3;
use crate::scene::{Kinematics, Marker, Renderer, Scene};

/// One named run and its result.
#[derive(Debug, Clone, Serialize)]
pub struct IkFigure {
    /// The run's name.
    pub name: String,
    /// What it reproduces.
    pub description: String,
    /// The joints that moved.
    pub joints: String,
    /// The solver's answer.
    pub result: IkResult,
    /// The picture, relative to the output folder, when rendered.
    pub picture: Option<String>,
}

/// Palm facing down with the fingers horizontal along +x: the course's target.
fn palm_down() -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(Vec3::y() * std::f64::consts::FRAC_PI_2)
}

/// The grasp-like hand of Fig. 1: each digit's first joint at its open value,
/// the others at 0.5 rad, within their ranges.
fn grasp_like(scene: &Scene, q: &mut [f64]) {
    let h = scene.handles();
    for (k, j) in h.hand_joints.iter().enumerate() {
        let first = h.digits.iter().any(|d| d.joints.first() == Some(&j.id));
        let v: f64 = if first { h.open[k] } else { 0.5 };
        q[j.qpos_adr] = v.clamp(j.range.0, j.range.1);
    }
}

/// Azimuths of the digits on the equator of Fig. 2 \[deg\]: the other digits
/// from 25° down in 50° steps, the opposing ones from 75° up.
fn azimuths(scene: &Scene) -> Vec<f64> {
    let (mut fingers, mut thumbs) = (0.0, 0.0);
    let mut next = |opposes: bool| {
        let (count, start, step) = if opposes {
            (&mut thumbs, 75.0, 50.0)
        } else {
            (&mut fingers, 25.0, -50.0)
        };
        *count += 1.0;
        start + step * (*count - 1.0)
    };
    scene
        .handles()
        .digits
        .iter()
        .map(|d| next(d.opposes))
        .collect()
}

/// The runs' targets and joint selections, built on `scene` (which needs an object).
fn runs(scene: &Scene) -> Vec<(&'static str, &'static str, JointSelection, Vec<SiteTarget>)> {
    let h = scene.handles();
    let palm_site = scene.hand().palm_site();
    let ball = scene
        .object()
        .map_or([1.0, -0.2, 0.95], |o| o.world_position());
    let centre = Vec3::from(ball);
    let radius = scene
        .object()
        .map_or(0.05, |o| o.resting_half_height());
    // Fig. 1: a grasp-like configuration's five site poses.
    let mut kin = Kinematics::new(scene);
    let mut q = scene.start().qpos.clone();
    let pregrasp = [-0.19, -0.72, -0.02, 2.0, -0.21, -1.29, 3.39];
    for (j, v) in h.arm_joints.iter().zip(pregrasp) {
        q[j.qpos_adr] = v;
    }
    grasp_like(scene, &mut q);
    kin.set_qpos(&q);
    let pose = |site, name: &str| {
        SiteTarget::position(site, name, kin.site_position(site)).with_orientation(
            UnitQuaternion::from_rotation_matrix(&kin.site_rotation(site)),
        )
    };
    let five: Vec<SiteTarget> = std::iter::once(pose(h.palm, palm_site))
        .chain(scene.digit_sites().into_iter().map(|(s, n)| pose(s, n)))
        .collect();
    // Fig. 2: the equator, 50° apart; thumb on the index side, as on the hand.
    let down = UnitQuaternion::from_scaled_axis(Vec3::x() * std::f64::consts::PI);
    let equator: Vec<SiteTarget> = scene
        .digit_sites()
        .into_iter()
        .zip(azimuths(scene))
        .map(|((s, n), a)| {
            let a = a.to_radians();
            SiteTarget::position(s, n, centre + Vec3::new(a.cos(), a.sin(), 0.0) * radius)
        })
        .collect();
    let oriented = equator
        .iter()
        .cloned()
        .map(|t| t.with_orientation(down))
        .collect();
    let above = vec![
        SiteTarget::position(h.palm, palm_site, centre + Vec3::new(0.0, 0.0, 0.14))
            .with_orientation(palm_down()),
    ];
    vec![
        (
            "fig1_five_sites",
            "palm + digit-tip poses, all joints (seed Fig. 1)",
            JointSelection::All,
            five,
        ),
        (
            "fig2_equator_oriented",
            "digit tips on the ball's equator 50° apart, downward orientation (seed Fig. 2)",
            JointSelection::All,
            oriented,
        ),
        (
            "fig2_equator_position_only",
            "the same equator points, positions only",
            JointSelection::All,
            equator,
        ),
        (
            "fig3_palm_above_ball",
            "palm 0.14 m above the ball, facing down, arm joints (seed Fig. 3)",
            JointSelection::Arm,
            above,
        ),
    ]
}

/// Solves the runs; with `out`, renders each answer (close-up camera, targets marked
/// green) into `out/ik_<name>.png`.
pub fn run_ik_figures(scene: &Scene, out: Option<&Path>) -> Result<Vec<IkFigure>, ExperimentError> {
    let mut solver = IkSolver::new(scene, IkSettings::default()).map_err(ExperimentError::Ik)?;
    let mut renderer = out.map(|_| Renderer::new(scene, 640, 480)).transpose()?;
    let mut figures = Vec::new();
    for (name, description, selection, targets) in runs(scene) {
        let result = solver
            .solve(&targets, selection, &scene.start().qpos)
            .map_err(ExperimentError::Ik)?;
        let picture = match (out, renderer.as_mut()) {
            (Some(dir), Some(r)) => {
                let file = format!("ik_{name}.png");
                let mut data = scene.start_data();
                scene.reset(&mut data, &result.qpos);
                let markers: Vec<Marker> = targets
                    .iter()
                    .map(|t| Marker {
                        position: t.position.into(),
                        radius: 0.008,
                        rgba: [0.1, 0.9, 0.2, 0.7],
                    })
                    .collect();
                r.render_with_markers(&mut data, "closeup", &markers)?
                    .save_png(&dir.join(&file))?;
                Some(file)
            }
            _ => None,
        };
        figures.push(IkFigure {
            name: name.to_string(),
            description: description.to_string(),
            joints: selection.to_string(),
            result,
            picture,
        });
    }
    Ok(figures)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObjectSpec;

    #[test]
    fn seed_figures_behave_as_the_seed_found_but_honestly() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        assert_eq!(azimuths(&scene), [25.0, -25.0, -75.0, 75.0]);
        let figures = run_ik_figures(&scene, None).unwrap();
        let by = |n: &str| &figures.iter().find(|f| f.name == n).unwrap().result;
        assert!(by("fig1_five_sites").converged);
        assert!(by("fig3_palm_above_ball").converged);
        let oriented = by("fig2_equator_oriented");
        assert!(
            !oriented.converged,
            "contradictory orientations cannot all be met"
        );
        assert!(oriented.max_orientation_error() > 0.1);
        let position_only = by("fig2_equator_position_only");
        assert!(position_only.max_position_error() < oriented.max_position_error());
    }
}
