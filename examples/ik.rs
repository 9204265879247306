//! Inverse kinematics: bring the palm to a pose above the ball and the index
//! fingertip to a point at once, moving arm and hand together.
//!
//! `cargo run --release --example ik`

use dexgrasp::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use dexgrasp::math::Vec3;
use dexgrasp::scene::{ObjectSpec, Scene};
use nalgebra::{Quaternion, UnitQuaternion};

fn main() -> anyhow::Result<()> {
    let scene = Scene::build(&ObjectSpec::builtin("ball")?)?;
    let site = |name: &str| {
        scene
            .site(name)
            .ok_or_else(|| anyhow::anyhow!("no site {name}"))
    };

    // The palm 0.14 m above the ball's centre, facing down (palm normal −z,
    // fingers along +x), and the index fingertip at a point in front of it.
    let h = std::f64::consts::FRAC_1_SQRT_2; // (w, x, y, z) = (0.7071, 0, 0.7071, 0)
    let palm_down = UnitQuaternion::from_quaternion(Quaternion::new(h, 0.0, h, 0.0));
    let targets = [
        SiteTarget::position(site("palm")?, "palm", Vec3::new(1.0, -0.2, 1.09))
            .with_orientation(palm_down),
        SiteTarget::position(site("ff_tip")?, "ff_tip", Vec3::new(1.12, -0.16, 1.0)),
    ];

    // Levenberg–Marquardt with the default settings: tolerance 1e-5 m and
    // 1e-5 rad per site; see docs/method.md.
    let mut solver = IkSolver::new(&scene, IkSettings::default())?;
    let result = solver.solve(&targets, JointSelection::All, &scene.start().qpos)?;

    println!(
        "converged: {} ({:?}) after {} iterations in {:.2} ms",
        result.converged, result.stop, result.iterations, result.solve_ms
    );
    for s in &result.sites {
        println!("{:>7}: position error {:.2e} m", s.site, s.position_error);
    }
    println!("right_j1 = {:.4} rad", result.joints["right_j1"]);
    Ok(())
}
