//! Grasp-quality timings for 4 contacts × 8 cone edges (N = 32 wrenches): Q+, Q− (K = 20), ε.
//!
//! Run with `cargo bench --bench quality`; goals (one core): Q+ ≤ 20 µs, Q− ≤ 1 ms, ε ≤ 1 ms.

use std::f64::consts::TAU;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dexgrasp::quality::{
    Contact, DirectionSet, FrictionCone, GraspMatrix, epsilon, q_minus, q_plus,
};
use nalgebra::Vector3;

/// Four fingertips on a sphere of radius 4 cm: three 120° apart, 20° below the equator,
/// and a thumb near the top pole, all pushing towards the centre; μ = 0.5, m = 8.
fn four_finger_grasp() -> GraspMatrix {
    let radius = 0.04;
    let tilt = -20f64.to_radians();
    let mut outward: Vec<Vector3<f64>> = (0..3)
        .map(|k| {
            let phi = TAU * k as f64 / 3.0;
            Vector3::new(tilt.cos() * phi.cos(), tilt.cos() * phi.sin(), tilt.sin())
        })
        .collect();
    outward.push(Vector3::new(0.2, 0.1, 1.0).normalize());
    let contacts: Vec<Contact> = outward
        .iter()
        .map(|u| Contact::new(radius * u, -u, None))
        .collect::<Result<_, _>>()
        .expect("valid contacts");
    let cone = FrictionCone::new(0.5, 8).expect("valid cone");
    GraspMatrix::new(&contacts, &cone, &Vector3::zeros(), 1.0).expect("valid grasp")
}

fn bench_quality(c: &mut Criterion) {
    let g = four_finger_grasp();
    let directions = DirectionSet::default();
    c.bench_function("q_plus 4x8", |b| b.iter(|| q_plus(black_box(&g))));
    c.bench_function("q_minus 4x8 K=20", |b| {
        b.iter(|| q_minus(black_box(&g), &directions))
    });
    c.bench_function("epsilon 4x8", |b| b.iter(|| epsilon(black_box(&g))));
}

criterion_group!(benches, bench_quality);
criterion_main!(benches);
