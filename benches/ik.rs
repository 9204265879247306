//! Criterion benchmark of one IK solve on each of the three `bench ik` problems' kinds.

use criterion::{Criterion, criterion_group, criterion_main};
use dexgrasp::ik::{IkSettings, IkSolver, JointSelection, SiteTarget};
use dexgrasp::math::Vec3;
use dexgrasp::scene::{Kinematics, ObjectSpec, Scene};
use nalgebra::UnitQuaternion;

fn one_solve(c: &mut Criterion) {
    let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
    let h = scene.handles().clone();
    // A reachable pose: the palm 0.14 m above the ball, facing down.
    let palm = SiteTarget::position(h.palm, "palm", Vec3::new(1.0, -0.2, 1.09)).with_orientation(
        UnitQuaternion::from_scaled_axis(Vec3::y() * std::f64::consts::FRAC_PI_2),
    );
    let mut solver = IkSolver::new(&scene, IkSettings::default()).unwrap();
    let start = scene.start().qpos.clone();
    c.bench_function("ik arm palm pose (from start posture)", |b| {
        b.iter(|| {
            solver
                .solve(std::slice::from_ref(&palm), JointSelection::Arm, &start)
                .unwrap()
        })
    });
    // Fingertip positions of a bent hand, solved from the open hand.
    let mut kin = Kinematics::new(&scene);
    let mut bent = start.clone();
    for j in &h.hand_joints {
        bent[j.qpos_adr] = (0.5f64).clamp(j.range.0, j.range.1);
    }
    kin.set_qpos(&bent);
    let tips: Vec<SiteTarget> = h
        .digits
        .iter()
        .map(|d| SiteTarget::position(d.site, "tip", kin.site_position(d.site)))
        .collect();
    c.bench_function("ik hand fingertip positions", |b| {
        b.iter(|| solver.solve(&tips, JointSelection::Hand, &start).unwrap())
    });
}

criterion_group!(benches, one_solve);
criterion_main!(benches);
