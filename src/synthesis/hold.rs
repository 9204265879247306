//! Can the hand's servos hold the object where the grasp touches it? A
//! linear program over the digits' contact forces (Coulomb cones at each
//! fingertip contact) that carry the object's weight, minimising the largest
//! fraction of a servo's torque limit that any hand joint needs.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::objective::HandGeometry;
use crate::math::Vec3;
use crate::quality::{LpOutcome, minimize};
use crate::scene::{Kinematics, Scene};

/// Edges of the pyramid that stands for each friction cone.
const EDGES: usize = 8;

/// The static hold check of a grasp ([`hold_check`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HoldCheck {
    /// The object's weight m·|g| \[N\].
    pub weight: f64,
    /// The friction coefficient μ of the object's contacts.
    pub mu: f64,
    /// s*: the least fraction of every limited hand servo's torque limit with
    /// which contact forces within the cones carry the weight; `None` when no
    /// contact forces can (the contacts cannot resist gravity at any torque).
    pub torque_fraction: Option<f64>,
    /// The joint that needs the most of its limit at that optimum.
    pub joint: Option<String>,
    /// Its torque there \[N·m or N\] and its limit.
    pub torque: f64,
    /// Its limit \[N·m or N\].
    pub limit: f64,
    /// s* ≤ 1: the servos can hold the object statically at these contacts.
    pub holds: bool,
}

impl HoldCheck {
    /// One line: what holding needs against what the servos give.
    pub fn describe(&self) -> String {
        match (&self.joint, self.torque_fraction) {
            (_, None) => format!(
                "no forces within the fingertips' friction cones (μ {:.2}) carry the object's {:.2} N",
                self.mu, self.weight
            ),
            (Some(j), Some(s)) => format!(
                "carrying the object's {:.2} N (μ {:.2}) needs at least {:.0} % of a servo's limit: `{j}` {:.2} of {:.2}",
                self.weight,
                self.mu,
                s * 100.0,
                self.torque,
                self.limit
            ),
            (None, Some(_)) => format!("the object's {:.2} N needs no servo torque", self.weight),
        }
    }
}

/// A variable's torque limit: the smaller of its servo's force range (when
/// limited) and its joint's actuator force range (when limited); `None` when
/// neither is, or it has no servo.
fn torque_limit(scene: &Scene, joint: &crate::scene::RobotJoint) -> Option<f64> {
    let model = scene.model();
    let a = joint.actuator?.0;
    let mut limit = f64::INFINITY;
    if model.actuator_forcelimited()[a] {
        let [lo, hi] = model.actuator_forcerange()[a];
        limit = limit.min(-lo).min(hi);
    }
    if model.jnt_actfrclimited()[joint.id.0] {
        let [lo, hi] = model.jnt_actfrcrange()[joint.id.0];
        limit = limit.min(-lo).min(hi);
    }
    limit.is_finite().then_some(limit.max(0.0))
}

/// The hold check at the kinematics' configuration. For digit contact i (on
/// the object's surface, inward normal n, tangents t₁, t₂) the force is
/// Σₖ αₖ eₖ, αₖ ≥ 0, over the edges eₖ = n + (μ / cos(π/8)) (cos θₖ t₁ +
/// sin θₖ t₂) of the pyramid *around* the cone (so a program with no answer
/// has none with the true cone either). The LP: min s s.t. the forces and
/// their moments about the object's centre of mass balance its weight m·g,
/// and for every hand variable c with a limited servo, |τ_c| ≤ s·L_c, τ_c =
/// Σᵢ (Jᵢ-column of c)ᵀ fᵢ (the torque with which the servo presses, a
/// leader's column carrying its followers', as synthesis optimises them). Only the
/// fingertip contacts count (no palm, no other link), friction is the object
/// geom's. `None` when the contacts are undefined, the scene has no object,
/// or rounding spoils the program's answer ([`LpOutcome::Inaccurate`]).
pub fn hold_check(scene: &Scene, kin: &mut Kinematics) -> Option<HoldCheck> {
    check(scene, &HandGeometry::new(scene).ok()?, kin)
}

/// [`hold_check`] with the scene's hand geometry resolved.
pub(crate) fn check(
    scene: &Scene,
    geometry: &HandGeometry,
    kin: &mut Kinematics,
) -> Option<HoldCheck> {
    let object = scene.handles().object.as_ref()?;
    let model = scene.model();
    let contacts = geometry.contacts_on(kin)?;
    let mu = model.geom_friction()[object.geoms[0].0][0];
    let gravity = Vec3::from(model.opt().gravity);
    let mass = model.body_mass()[object.body.0];
    let centre = kin.body_com(object.body);
    let vars = &geometry.variables;
    let limited: Vec<(usize, f64)> = vars
        .joints()
        .enumerate()
        .filter_map(|(c, j)| torque_limit(scene, j).map(|l| (c, l)))
        .collect();
    let nv = kin.nv();
    let widen = mu / (std::f64::consts::PI / EDGES as f64).cos();
    // Each edge's wrench on the object and the torques it costs the servos.
    let mut edges: Vec<([f64; 6], Vec<f64>)> = Vec::new();
    for (contact, body) in &contacts {
        let p = contact.position();
        let jac = kin.point_jacobian(&Vec3::new(p.x, p.y, p.z), *body);
        let (n, t1, t2) = (
            contact.normal().into_inner(),
            contact.tangent().into_inner(),
            contact.bitangent(),
        );
        for k in 0..EDGES {
            let theta = 2.0 * std::f64::consts::PI * k as f64 / EDGES as f64;
            let e = n + widen * (theta.cos() * t1 + theta.sin() * t2);
            let arm = Vec3::new(p.x, p.y, p.z) - centre;
            let m = arm.cross(&Vec3::new(e.x, e.y, e.z));
            let grad: Vec<f64> = (0..nv)
                .map(|c| (0..3).map(|r| e[r] * jac[r * nv + c]).sum())
                .collect();
            let torques = limited
                .iter()
                .map(|&(c, _)| vars.column(&grad, c))
                .collect();
            edges.push(([e.x, e.y, e.z, m.x, m.y, m.z], torques));
        }
    }
    let weight = mass * gravity.norm();
    let outcome = solve(&edges, &limited, &(gravity * mass));
    if !matches!(outcome, LpOutcome::Optimal { .. } | LpOutcome::Infeasible) {
        return None;
    }
    let names: Vec<String> = vars.joints().map(|j| j.name.clone()).collect();
    Some(summarise(outcome, &edges, &limited, &names, weight, mu))
}

/// The LP of [`hold_check`], solved.
fn solve(edges: &[([f64; 6], Vec<f64>)], limited: &[(usize, f64)], weight: &Vec3) -> LpOutcome {
    let (a, b, c) = program(edges, limited, weight);
    minimize(&a, &b, &c)
}

/// The LP of [`hold_check`] in standard form (A, b, c): columns α (one per
/// edge), s, then one slack per torque row; rows the six wrench equations,
/// then τ_c − s L_c + σ = 0 and −τ_c − s L_c + σ = 0 for each limited variable.
fn program(
    edges: &[([f64; 6], Vec<f64>)],
    limited: &[(usize, f64)],
    weight: &Vec3,
) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
    let (n, r) = (edges.len(), limited.len());
    let (rows, cols) = (6 + 2 * r, n + 1 + 2 * r);
    let mut a = DMatrix::zeros(rows, cols);
    let mut b = DVector::zeros(rows);
    for (k, (w, torques)) in edges.iter().enumerate() {
        for i in 0..6 {
            a[(i, k)] = w[i];
        }
        for (row, t) in torques.iter().enumerate() {
            a[(6 + 2 * row, k)] = *t;
            a[(7 + 2 * row, k)] = -*t;
        }
    }
    for i in 0..3 {
        b[i] = -weight[i];
    }
    for (row, &(_, limit)) in limited.iter().enumerate() {
        for sign in 0..2 {
            a[(6 + 2 * row + sign, n)] = -limit;
            a[(6 + 2 * row + sign, n + 1 + 2 * row + sign)] = 1.0;
        }
    }
    let mut c = DVector::zeros(cols);
    c[n] = 1.0;
    (a, b, c)
}

fn summarise(
    outcome: LpOutcome,
    edges: &[([f64; 6], Vec<f64>)],
    limited: &[(usize, f64)],
    names: &[String],
    weight: f64,
    mu: f64,
) -> HoldCheck {
    let mut check = HoldCheck {
        weight,
        mu,
        torque_fraction: None,
        joint: None,
        torque: 0.0,
        limit: 0.0,
        holds: false,
    };
    let LpOutcome::Optimal { x, .. } = outcome else {
        return check;
    };
    let n = edges.len();
    check.torque_fraction = Some(x[n]);
    check.holds = x[n] <= 1.0;
    let needs = |row: usize| -> f64 {
        edges
            .iter()
            .zip(x.iter())
            .map(|((_, t), a)| a * t[row])
            .sum()
    };
    let worst = (0..limited.len()).max_by(|&i, &k| {
        (needs(i).abs() / limited[i].1).total_cmp(&(needs(k).abs() / limited[k].1))
    });
    if let Some(i) = worst {
        check.joint = Some(names[limited[i].0].clone());
        check.torque = needs(i).abs();
        check.limit = limited[i].1;
    }
    check
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Hand, ObjectSpec};
    use crate::synthesis::{SynthesisSettings, synthesize};

    /// The hold check of penta5's ball grasp, the ball weighing `mass` and
    /// with friction `mu` (the same grasp configuration each time).
    fn checked(qpos: &[f64], mass: f64, mu: f64) -> HoldCheck {
        let ball = ObjectSpec::builtin("ball")
            .unwrap()
            .with_mass(mass)
            .unwrap();
        let ball = ball.with_friction(mu).unwrap();
        let scene = Scene::build_with(&ball, &Hand::builtin("penta5").unwrap()).unwrap();
        let mut kin = Kinematics::new(&scene);
        kin.set_qpos(qpos);
        hold_check(&scene, &mut kin).unwrap()
    }

    /// Random hold programs: four contacts on a sphere of 4 cm (inward
    /// normals, μ 0.5) with random lever arms to 16 limited joints.
    #[test]
    fn hold_programs_reach_the_optimum_an_interior_point_solver_finds() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let limited: Vec<(usize, f64)> = (0..16).map(|c| (c, 0.7)).collect();
        let weight = Vec3::new(0.0, 0.0, -9.81 * 0.3);
        let (mut solved, mut compared) = (0, 0);
        for _ in 0..200 {
            let mut edges = Vec::new();
            for _ in 0..4 {
                let p = Vec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize();
                let n = -p;
                let t1 = n.cross(&Vec3::z()).normalize();
                let t2 = n.cross(&t1);
                let lever: Vec<Vec3> = (0..16)
                    .map(|_| {
                        Vec3::new(
                            rng.random_range(-0.05..0.05),
                            rng.random_range(-0.05..0.05),
                            rng.random_range(-0.05..0.05),
                        )
                    })
                    .collect();
                let widen = 0.5 / (std::f64::consts::PI / EDGES as f64).cos();
                for k in 0..EDGES {
                    let theta = 2.0 * std::f64::consts::PI * k as f64 / EDGES as f64;
                    let e = n + widen * (theta.cos() * t1 + theta.sin() * t2);
                    let m = (p * 0.04).cross(&e);
                    let torques = lever.iter().map(|l| l.dot(&e)).collect();
                    edges.push(([e.x, e.y, e.z, m.x, m.y, m.z], torques));
                }
            }
            let (a, b, c) = program(&edges, &limited, &weight);
            let reference = crate::quality::reference::clarabel_minimize(&a, &b, &c);
            match (minimize(&a, &b, &c), reference) {
                (LpOutcome::Optimal { value, .. }, Some(r)) => {
                    assert!((value - r).abs() <= 1e-6 * (1.0 + r.abs()), "{value} {r}");
                    compared += 1;
                }
                (LpOutcome::Infeasible, None) => {}
                (ours, theirs) => panic!("ours {ours:?}, Clarabel's {theirs:?}"),
            }
            solved += 1;
        }
        assert_eq!(solved, 200);
        assert!(compared >= 50, "only {compared} feasible programs");
    }

    #[test]
    fn the_torque_needed_grows_with_the_weight_until_the_servos_cannot_hold() {
        let scene = Scene::build_with(
            &ObjectSpec::builtin("ball").unwrap(),
            &Hand::builtin("penta5").unwrap(),
        )
        .unwrap();
        let grasp = synthesize(&scene, &SynthesisSettings::default()).unwrap();
        assert!(grasp.success, "{:?}", grasp.reason);
        let light = checked(&grasp.qpos, 0.1, 1.0);
        let heavy = checked(&grasp.qpos, 4.0, 1.0);
        let (s1, s40) = (
            light.torque_fraction.unwrap(),
            heavy.torque_fraction.unwrap(),
        );
        assert!(light.holds && s1 > 0.0 && s1 < 1.0, "{light:?}");
        // The program is linear in the weight: 40 times the load, 40 times the torque.
        assert!((s40 - 40.0 * s1).abs() < 1e-6 * s40, "{s1} {s40}");
        assert!(!heavy.holds && heavy.torque > heavy.limit, "{heavy:?}");
        assert!(
            heavy.describe().contains("needs at least"),
            "{}",
            heavy.describe()
        );
        // Less friction needs more torque (or no forces at all).
        let slippery = checked(&grasp.qpos, 0.1, 0.3);
        assert!(
            slippery.torque_fraction.is_none_or(|s| s >= s1 - 1e-9),
            "{slippery:?}"
        );
        assert_eq!(grasp.hold.as_ref().unwrap().holds, light.holds);
    }
}
