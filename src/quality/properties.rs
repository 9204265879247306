//! Property tests across the metrics (proptest, fixed seed, 64 cases each).

use std::f64::consts::{PI, TAU};

use nalgebra::{Matrix6xX, Rotation3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

use super::reference::{clarabel_reach, qhull_nearest_facet};
use super::{
    Contact, DirectionSet, Epsilon, FORCE_CLOSURE_TOL, FrictionCone, GraspMatrix, Reach, Wrench,
    epsilon, epsilon_upper_bound, evaluate_matrix, q_plus, reaches, sphere_directions,
};

/// A contact as raw vectors: position p \[m\], inward normal n, tangent t₁ ⟂ n.
#[derive(Debug, Clone)]
struct RawContact {
    position: Vector3<f64>,
    normal: Vector3<f64>,
    tangent: Vector3<f64>,
}

/// Contacts on a sphere of radius 2–10 cm around `centre`, plus the cone and torque scale.
#[derive(Debug, Clone)]
struct RawGrasp {
    contacts: Vec<RawContact>,
    center: Vector3<f64>,
    mu: f64,
    edges: usize,
    torque_scale: f64,
}

impl RawGrasp {
    fn matrix_with_mu(&self, mu: f64) -> GraspMatrix {
        let contacts: Vec<Contact> = self
            .contacts
            .iter()
            .map(|c| Contact::new(c.position, c.normal, Some(c.tangent)).unwrap())
            .collect();
        let cone = FrictionCone::new(mu, self.edges).unwrap();
        GraspMatrix::new(&contacts, &cone, &self.center, self.torque_scale).unwrap()
    }

    fn matrix(&self) -> GraspMatrix {
        self.matrix_with_mu(self.mu)
    }

    /// The same grasp moved rigidly: x ↦ R x + t for points, v ↦ R v for directions.
    fn moved(&self, rotation: &Rotation3<f64>, translation: &Vector3<f64>) -> Self {
        let contacts = self
            .contacts
            .iter()
            .map(|c| RawContact {
                position: rotation * c.position + translation,
                normal: rotation * c.normal,
                tangent: rotation * c.tangent,
            })
            .collect();
        Self {
            contacts,
            center: rotation * self.center + translation,
            ..self.clone()
        }
    }
}

fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, 0.0..TAU).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).sqrt();
        Vector3::new(s * phi.cos(), s * phi.sin(), z)
    })
}

/// A contact at s + R u pushing along −u tilted by up to 0.4 rad-ish, tangent at angle ψ.
fn raw_contact(sphere_centre: Vector3<f64>) -> impl Strategy<Value = RawContact> {
    (
        unit_vector(),
        0.02..0.1f64,
        unit_vector(),
        0.0..0.4f64,
        0.0..TAU,
    )
        .prop_map(move |(u, radius, tilt_dir, tilt, psi)| {
            let normal = (-u + tilt * tilt_dir).normalize();
            let frame = Contact::new(Vector3::zeros(), normal, None).unwrap();
            let tangent = psi.cos() * frame.tangent().into_inner() + psi.sin() * frame.bitangent();
            RawContact {
                position: sphere_centre + radius * u,
                normal,
                tangent,
            }
        })
}

fn raw_grasp(contacts: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = RawGrasp> {
    let sphere_centre = Vector3::new(0.3, -0.1, 0.2);
    (
        prop::collection::vec(raw_contact(sphere_centre), contacts),
        prop::array::uniform3(-0.01..0.01f64),
        0.0..1.2f64,
        3usize..=8,
        prop_oneof![Just(1.0), 1.0..30.0f64],
    )
        .prop_map(
            move |(contacts, offset, mu, edges, torque_scale)| RawGrasp {
                contacts,
                center: sphere_centre + Vector3::from(offset),
                mu,
                edges,
                torque_scale,
            },
        )
}

/// 7–40 wrenches uniform in \[−1, 1\]⁶, shifted by up to 0.6 per coordinate so that the
/// origin is inside, near the boundary or outside.
fn raw_wrenches() -> impl Strategy<Value = GraspMatrix> {
    (
        prop::collection::vec(prop::array::uniform6(-1.0..1.0f64), 7..=40),
        prop::array::uniform6(-0.6..0.6f64),
    )
        .prop_map(|(points, shift)| {
            let columns: Vec<Wrench> = points
                .iter()
                .map(|p| Wrench::from_fn(|i, _| p[i] + shift[i]))
                .collect();
            GraspMatrix::from_wrenches(Matrix6xX::from_columns(&columns)).unwrap()
        })
}

/// The nearest facet plane dₓ of [`epsilon`] (ε, or the negative signed distance), and the
/// number of facets when the origin is inside; `None` for a flat set.
fn nearest_facet(g: &GraspMatrix) -> Option<(f64, Option<usize>)> {
    match epsilon(g).unwrap() {
        Epsilon::Inside { radius, facets } => Some((radius, Some(facets))),
        Epsilon::NotInside { signed_distance } => Some((signed_distance, None)),
        Epsilon::Flat { .. } => None,
    }
}

/// ε (or the signed distance) of the double description equals Qhull's, and so does the
/// number of facets when the origin is inside.
fn assert_epsilon_matches_qhull(g: &GraspMatrix) -> Result<(), TestCaseError> {
    if let Some((d, facets)) = nearest_facet(g) {
        let (qhull_d, qhull_facets) = qhull_nearest_facet(g);
        prop_assert!(
            (d - qhull_d).abs() <= 1e-9 * (1.0 + d.abs()),
            "dₓ {} vs Qhull {}",
            d,
            qhull_d
        );
        if let Some(count) = facets {
            prop_assert_eq!(count, qhull_facets);
        }
    }
    Ok(())
}

/// Every reach of the simplex equals Clarabel's to its accuracy, and infeasibility agrees.
fn assert_reaches_match_clarabel(g: &GraspMatrix) -> Result<(), TestCaseError> {
    let directions = DirectionSet::new(40).unwrap();
    let exact = reaches(g, &directions).unwrap();
    for (d, reach) in directions.as_slice().iter().zip(exact) {
        match (reach, clarabel_reach(g, d)) {
            (Reach::Distance(r), Some(reference)) => {
                prop_assert!(
                    (r - reference.max(0.0)).abs() <= 1e-6 * (1.0 + r),
                    "r {} vs Clarabel {}",
                    r,
                    reference
                );
            }
            (Reach::Infeasible, None) => {}
            (reach, reference) => prop_assert!(
                false,
                "{:?} vs Clarabel {:?} along {:?}",
                reach,
                reference,
                d
            ),
        }
    }
    Ok(())
}

fn rigid_motion() -> impl Strategy<Value = (Rotation3<f64>, Vector3<f64>)> {
    (unit_vector(), 0.0..PI, prop::array::uniform3(-1.0..1.0f64))
        .prop_map(|(axis, angle, t)| (Rotation3::new(axis * angle), Vector3::from(t)))
}

fn config() -> Config {
    Config {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x6465_7867_7261_7370),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// Wrenches transform by blockdiag(R, R), an isometry of ℝ⁶, so distances are kept.
    #[test]
    fn rigid_motion_keeps_q_plus_and_epsilon(grasp in raw_grasp(2..=5), (rotation, translation) in rigid_motion()) {
        let (g, moved) = (grasp.matrix(), grasp.moved(&rotation, &translation).matrix());
        let (qa, qb) = (q_plus(&g), q_plus(&moved));
        prop_assert!((qa - qb).abs() <= 1e-9 * (1.0 + qa), "Q+ {} vs {}", qa, qb);
        let (ea, eb) = (epsilon(&g).unwrap().value(), epsilon(&moved).unwrap().value());
        prop_assert!((ea - eb).abs() <= 1e-9 * (1.0 + ea), "ε {} vs {}", ea, eb);
    }

    /// Each edge for μ₁ is a convex combination of n (the mean of the μ₂ edges) and an edge
    /// for μ₂ ≥ μ₁, so the μ₁ hull lies inside the μ₂ hull.
    #[test]
    fn epsilon_never_decreases_with_mu(grasp in raw_grasp(2..=5), a in 0.0..1.5f64, b in 0.0..1.5f64) {
        let (lo, hi) = (a.min(b), a.max(b));
        let e_lo = epsilon(&grasp.matrix_with_mu(lo)).unwrap().value();
        let e_hi = epsilon(&grasp.matrix_with_mu(hi)).unwrap().value();
        prop_assert!(e_hi >= e_lo - 1e-9, "ε(μ = {}) = {} > ε(μ = {}) = {}", lo, e_lo, hi, e_hi);
    }

    /// The three metrics, the verdict and the support bound tell one story.
    #[test]
    fn metrics_agree(grasp in raw_grasp(2..=5)) {
        let g = grasp.matrix();
        let report = evaluate_matrix(&g, &DirectionSet::default()).unwrap();
        let eps = report.epsilon;
        if let Some(q) = report.q_minus.filter(|&q| q < 0.0) {
            prop_assert!(eps > FORCE_CLOSURE_TOL && report.force_closure, "Q− = {} but {:?}", q, report);
            prop_assert!(eps <= -q + 1e-6 && -q <= 6f64.sqrt() * eps + 1e-6, "ε {} vs Q− {}", eps, q);
        }
        if report.q_plus > 1e-7 {
            prop_assert!(eps == 0.0 && report.q_minus.is_none() && !report.force_closure, "{:?}", report);
        }
        if report.q_minus.is_none() {
            prop_assert!(eps < 1e-6, "{:?}", report);
        }
        let directions: Vec<_> = sphere_directions(200).collect();
        prop_assert!(epsilon_upper_bound(&g, &directions) >= eps - 1e-12);
    }

    /// The exact facets agree with Qhull's on grasps and on random wrench sets.
    #[test]
    fn epsilon_matches_qhull(grasp in raw_grasp(2..=5), g in raw_wrenches()) {
        assert_epsilon_matches_qhull(&grasp.matrix())?;
        assert_epsilon_matches_qhull(&g)?;
    }

    /// More than 64 wrenches (multi-word bit sets of tight constraints): 9–12 contacts × 8.
    #[test]
    fn epsilon_matches_qhull_for_many_wrenches(grasp in raw_grasp(9..=12)) {
        let grasp = RawGrasp { mu: grasp.mu.max(0.1), edges: 8, ..grasp };
        let g = grasp.matrix();
        prop_assert!(g.n_wrenches() > 64);
        assert_epsilon_matches_qhull(&g)?;
    }

    /// The exact simplex agrees with Clarabel's interior-point solution of the same LPs.
    #[test]
    fn reaches_match_clarabel(grasp in raw_grasp(2..=5), g in raw_wrenches()) {
        assert_reaches_match_clarabel(&grasp.matrix())?;
        assert_reaches_match_clarabel(&g)?;
    }

    /// No two point contacts resist torque about the line through them: rank ≤ 5, ε = 0.
    #[test]
    fn two_antipodal_contacts_never_close(grasp in raw_grasp(1..=1), mu in 0.0..3.0f64) {
        let first = &grasp.contacts[0];
        let centre = grasp.center;
        let second = RawContact {
            position: 2.0 * centre - first.position,
            normal: -first.normal,
            tangent: first.tangent,
        };
        let pair = RawGrasp { contacts: vec![first.clone(), second], mu, ..grasp };
        let report = evaluate_matrix(&pair.matrix(), &DirectionSet::default()).unwrap();
        prop_assert!(report.epsilon == 0.0 && !report.force_closure && report.rank <= 5, "{:?}", report);
    }
}
