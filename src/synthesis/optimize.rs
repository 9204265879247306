//! The hand optimisation: damped Gauss–Newton on the distance residuals, with
//! the Q+ term's finite-difference gradient added once all fingertips touch,
//! and Q− as the verdict once Q+ meets its threshold.

use std::cmp::Reverse;
use std::time::Instant;

use nalgebra::DVector;

use super::motion::PairSlack;
use super::objective::{HandGeometry, Residuals, Tips, Verdict};
use super::pregrasp::{Approach, pregrasp};
use super::{SynthesisError, SynthesisResult, SynthesisSettings};
use crate::quality::{DirectionSet, min_norm_point, q_minus};
use crate::scene::{GeomSet, Kinematics, ROBOT_OVERLAP_TOLERANCE, Scene, geom_name};

/// Largest change of one joint in one step \[rad\].
const MAX_STEP: f64 = 0.2;
/// Finite-difference step of the closure term's gradient \[rad\].
const FD_STEP: f64 = 1e-4;
/// The descent stops when its loss has not fallen by [`STALL_DECREASE`]
/// (relative) in this many iterations with the same closure term: the
/// fingertips stuck short of the surface, or Q+ held above its threshold
/// (`docs/benchmarks.md`, "Synthesis speed").
const STALL_ITERATIONS: usize = 15;
/// The relative fall of the loss that counts as progress.
const STALL_DECREASE: f64 = 1e-3;

/// Which closure term is active. Q− is not descended: once Q+ meets its
/// threshold, Q− is evaluated once and decides. Descending Q− by finite
/// differences cost 16 sets of K LPs a step (up to 0.3 s a grasp on the cube's
/// degenerate contacts) and, in 20-trial runs of ball and cube, changed no
/// outcome; the search over palm heights looks for closure instead.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Closure {
    /// Not all fingertips touch yet: distances only.
    None,
    /// γ·Q+ until Q+ ≤ threshold.
    QPlus,
}

/// The objective at one configuration.
struct Evaluation {
    /// L = ½‖r‖² + γ·C.
    loss: f64,
    residuals: Residuals,
    /// The closure value C of the active term.
    closure: f64,
    /// The digits' contacts.
    tips: Tips,
}

/// The state of the optimisation in hand-joint coordinates.
struct Hand<'a> {
    geometry: &'a HandGeometry,
    settings: &'a SynthesisSettings,
    kinematics: Kinematics,
    base: Vec<f64>,
    directions: DirectionSet,
    /// For each variable, the digits it moves ([`HandGeometry::digits_moved`]).
    moves: Vec<Vec<usize>>,
    /// The hand pairs' slack since the last evaluation ([`PairSlack`]).
    slack: PairSlack,
}

impl Hand<'_> {
    /// Sets the hand joints to `x`: poses and Jacobians current.
    fn set(&mut self, x: &DVector<f64>) {
        let q = self.qpos(x);
        self.kinematics.set_qpos(&q);
    }

    /// Sets the hand joints to `x`, poses only (`mj_kinematics`, no Jacobians):
    /// all that Q+ reads.
    fn set_frames(&mut self, x: &DVector<f64>) {
        let q = self.qpos(x);
        self.kinematics.set_qpos_frames(&q);
    }

    /// The configuration with the hand at `x`, its followers derived.
    fn qpos(&self, x: &DVector<f64>) -> Vec<f64> {
        let mut q = self.base.clone();
        self.geometry.variables.write(x, &mut q);
        q
    }

    fn clamp(&self, x: &DVector<f64>) -> DVector<f64> {
        self.geometry.variables.clamp(x)
    }

    /// The closure value of the active term for the contacts `tips`: 0
    /// without one, else Q+ (1 when the contacts are undefined).
    fn closure_of(&self, term: Closure, tips: &Tips) -> f64 {
        match term {
            Closure::None => 0.0,
            Closure::QPlus => self
                .geometry
                .q_plus(&self.kinematics, self.settings, tips)
                .unwrap_or(1.0),
        }
    }

    /// Q− of the contacts `tips`, `None` when it is not available.
    fn q_minus_of(&self, tips: &Tips) -> Option<f64> {
        let g = self
            .geometry
            .grasp_matrix(&self.kinematics, self.settings, tips)?;
        q_minus(&g, &self.directions).ok()?.value()
    }

    /// L = ½‖r‖² + γ·C, the residuals, the closure value C and the contacts, at `x`.
    fn evaluate(&mut self, x: &DVector<f64>, term: Closure) -> Evaluation {
        self.set(x);
        let tips = self.geometry.tips(&mut self.kinematics);
        let closure = self.closure_of(term, &tips);
        let residuals =
            self.geometry
                .residuals(&mut self.kinematics, self.settings, &tips, &mut self.slack);
        Evaluation {
            loss: 0.5 * residuals.r.norm_squared() + self.settings.gamma * closure,
            residuals,
            closure,
            tips,
        }
    }

    /// Forward-difference gradient of the closure term at `at`'s point `x`:
    /// (C(x + h·eᵢ) − C(x)) / h, h = [`FD_STEP`]. A step of joint i moves only
    /// the digits it drives, so only their contacts and their columns of G
    /// are recomputed (the others' are `at`'s, exactly what a full
    /// evaluation would give), and each Q+ starts from the min-norm point's
    /// active set at `x`.
    fn closure_gradient(
        &mut self,
        x: &DVector<f64>,
        term: Closure,
        at: &Evaluation,
    ) -> DVector<f64> {
        let mut g = DVector::zeros(x.len());
        if term == Closure::None {
            return g;
        }
        let base = self
            .geometry
            .grasp_matrix(&self.kinematics, self.settings, &at.tips)
            .map(|g| {
                let start = min_norm_point(&g).weights;
                (g, start)
            });
        for i in 0..x.len() {
            let mut xi = x.clone();
            xi[i] += FD_STEP;
            self.set_frames(&xi);
            let mut tips = at.tips.clone();
            let moved = &self.moves[i];
            self.geometry.retip(&mut self.kinematics, &mut tips, moved);
            let closure = match &base {
                Some((g, start)) => self
                    .geometry
                    .q_plus_replacing(&self.kinematics, self.settings, (g, start), &tips, moved)
                    .unwrap_or(1.0),
                None => self.closure_of(term, &tips),
            };
            g[i] = (closure - at.closure) / FD_STEP;
        }
        g
    }

    fn touching(&self, r: &DVector<f64>) -> bool {
        let scale = self.settings.beta.sqrt();
        (0..self.geometry.digit_count())
            .all(|i| (r[i] / scale).abs() <= self.settings.touch_tolerance)
    }
}

/// Nearest palm distance from the object centre searched \[m\].
const MIN_HEIGHT: f64 = 0.09;
/// Spacing of the palm distances searched \[m\].
const DESCENT: f64 = 0.01;

/// Synthesises a grasp of the scene's object: a search over the palm's
/// distance from the object centre along each approach of
/// `settings.approaches`, from H down to 0.09 m in 1 cm steps. The palm
/// nearest the centre whose grasp closes wins, the earlier approach on a tie:
/// nearer palms wrap the fingers further around the object (the rules
/// measured against it are in `docs/benchmarks.md`, "Synthesis"). So the
/// distances are tried nearest first, each for every approach in order, and
/// the first grasp that closes is the answer: the same grasp a search of every
/// distance would choose, found without optimising the hand at the distances
/// beyond it. When none closes, the most negative Q− wins (on a tie the earlier
/// approach, then the farther palm). The result's `pregrasp` says which
/// approach and `grasp_height` which distance. With
/// `settings.distance_search` off only H itself is tried (the seed's method).
pub fn synthesize(
    scene: &Scene,
    settings: &SynthesisSettings,
) -> Result<SynthesisResult, SynthesisError> {
    settings.validate()?;
    let started = Instant::now();
    let approaches = candidates(scene, &settings.approaches);
    let mut best: Option<(Rank, Attempt)> = None;
    let heights = if settings.distance_search {
        distances(settings.height)
    } else {
        vec![settings.height]
    };
    for (step, height) in heights.into_iter().enumerate() {
        let attempt = SynthesisSettings {
            height,
            ..settings.clone()
        };
        for (index, candidate) in approaches.iter().enumerate() {
            let tried = candidate.synthesize(scene, &attempt)?;
            if tried.result.success {
                return finished(scene, tried, settings, started);
            }
            let rank = Rank {
                q_minus: tried.q_minus(),
                approach: index,
                farther: Reverse(step),
            };
            if best.as_ref().is_none_or(|(b, _)| rank < *b) {
                best = Some((rank, tried));
            }
        }
    }
    let (_, tried) = best.ok_or_else(|| {
        SynthesisError::BadSettings("approaches must name at least one approach".into())
    })?;
    finished(scene, tried, settings, started)
}

/// One synthesis at one distance: its result without the metrics
/// (`quality` is `None`), and the Q+ and Q− that rank it. The full metrics
/// (ε, rank, force closure) are computed for the chosen answer alone
/// ([`finished`]).
struct Attempt {
    result: SynthesisResult,
    verdict: Option<Verdict>,
}

impl Attempt {
    /// Its Q−, +∞ when it is missing.
    fn q_minus(&self) -> f64 {
        self.verdict
            .as_ref()
            .and_then(|v| v.q_minus)
            .unwrap_or(f64::INFINITY)
    }
}

/// One approach of the search and its turn to the object's narrowest width
/// ([`Approach::turned_to_narrowest`]), when it has one.
struct Candidate {
    approach: Approach,
    turned: Option<Approach>,
}

impl Candidate {
    /// The grasp at one distance: the approach's, or its turn's when that
    /// is stronger: it closes and the approach does not, or both close (or
    /// both fail) and its Q− is at least as negative (measured against taking
    /// the turn whenever it closes in `docs/benchmarks.md`).
    fn synthesize(
        &self,
        scene: &Scene,
        attempt: &SynthesisSettings,
    ) -> Result<Attempt, SynthesisError> {
        let plain = synthesize_at(scene, &self.approach, attempt)?;
        let Some(turned) = &self.turned else {
            return Ok(plain);
        };
        let turned = synthesize_at(scene, turned, attempt)?;
        let stronger =
            (turned.result.success, -turned.q_minus()) >= (plain.result.success, -plain.q_minus());
        Ok(if stronger { turned } else { plain })
    }
}

/// The approaches searched, in order, each with its turn to the object's
/// narrowest width at the start state.
fn candidates(scene: &Scene, approaches: &[Approach]) -> Vec<Candidate> {
    let object = scene.handles().object.as_ref();
    let mut kin = Kinematics::new(scene);
    kin.set_qpos_frames(&scene.start().qpos);
    approaches
        .iter()
        .map(|a| Candidate {
            approach: a.clone(),
            turned: object.and_then(|o| a.turned_to_narrowest(|u| kin.union_support(&o.geoms, u))),
        })
        .collect()
}

/// The chosen attempt's result with the metrics of its contacts
/// ([`HandGeometry::quality`] at its `qpos`) and its hold check, the whole
/// search's time and the starting distance asked for.
fn finished(
    scene: &Scene,
    tried: Attempt,
    settings: &SynthesisSettings,
    started: Instant,
) -> Result<SynthesisResult, SynthesisError> {
    let mut result = tried.result;
    let geometry = HandGeometry::new(scene)?;
    let mut kinematics = Kinematics::new(scene);
    kinematics.set_qpos(&result.qpos);
    let tips = geometry.tips(&mut kinematics);
    result.quality = geometry.quality(&kinematics, settings, &tips)?;
    result.hold = super::hold::check(scene, &geometry, &mut kinematics);
    result.synthesis_ms = started.elapsed().as_secs_f64() * 1e3;
    result.starting_height = settings.height;
    Ok(result)
}

/// The palm distances searched \[m\]: H − k·1 cm for k = 0, 1, … while at
/// least 0.09 m (H alone when it is nearer than that), nearest first.
fn distances(start: f64) -> Vec<f64> {
    let mut heights = vec![start];
    let mut height = start - DESCENT;
    while height >= MIN_HEIGHT - 1e-9 {
        heights.push(height);
        height -= DESCENT;
    }
    heights.reverse();
    heights
}

/// The order of failed attempts, best first: the more negative Q−, then the
/// earlier approach, then the farther palm.
#[derive(Debug, PartialEq, PartialOrd)]
struct Rank {
    q_minus: f64,
    /// Index into `approaches`.
    approach: usize,
    /// Index into [`distances`] (nearest first), reversed.
    farther: Reverse<usize>,
}

/// One synthesis from the pre-grasp at `settings.height`.
fn synthesize_at(
    scene: &Scene,
    approach: &Approach,
    settings: &SynthesisSettings,
) -> Result<Attempt, SynthesisError> {
    let started = Instant::now();
    let pre = pregrasp(scene, approach, settings)?;
    let geometry = HandGeometry::new(scene)?;
    let kinematics = Kinematics::new(scene);
    let moves = geometry.digits_moved(&kinematics);
    let mut hand = Hand {
        geometry: &geometry,
        settings,
        kinematics,
        base: pre.qpos.clone(),
        directions: DirectionSet::new(settings.q_minus_directions)?,
        moves,
        slack: PairSlack::default(),
    };
    let mut x = geometry.variables.read(&pre.qpos);
    let preshape = x.clone();
    let in_digits = geometry.variables.in_digits(scene.handles());
    let mut term = Closure::None;
    let mut lambda = 1e-3;
    let mut history = Vec::new();
    let mut contact_iteration = None;
    let mut iterations = 0;
    let mut now = hand.evaluate(&x, term);
    let mut closed = false;
    let mut progress = Progress::new(term, now.loss, 0);
    while iterations < settings.max_iterations {
        iterations += 1;
        if hand.touching(&now.residuals.r) {
            contact_iteration.get_or_insert(iterations);
            if term == Closure::None {
                term = Closure::QPlus;
                now = hand.evaluate(&x, term);
            }
            if now.closure <= settings.q_plus_threshold
                && now.residuals.deepest <= settings.pair_tolerance
            {
                // The necessary condition holds with no pair too deep: Q−
                // decides, and this height is done.
                closed = hand
                    .q_minus_of(&now.tips)
                    .is_some_and(|q| q <= -settings.q_minus_margin);
                history.push(now.loss);
                break;
            }
        } else if term != Closure::None {
            term = Closure::None;
            now = hand.evaluate(&x, term);
        }
        if progress.stalled(term, now.loss, iterations) {
            history.push(now.loss);
            break;
        }
        let (r, jac) = (&now.residuals.r, &now.residuals.jac);
        let g = jac.tr_mul(r) + hand.closure_gradient(&x, term, &now) * settings.gamma;
        let mut a = jac.tr_mul(jac);
        for i in 0..x.len() {
            a[(i, i)] += lambda;
        }
        let Some(step) = a.cholesky().map(|ch| -ch.solve(&g)) else {
            break;
        };
        let largest = step.amax();
        let step = if largest > MAX_STEP {
            step * (MAX_STEP / largest)
        } else {
            step
        };
        let trial = hand.clamp(&(&x + step));
        let next = hand.evaluate(&trial, term);
        if next.loss < now.loss {
            (x, now) = (trial, next);
            lambda = (lambda / 3.0).max(1e-9);
        } else {
            lambda *= 4.0;
            if lambda > 1e8 {
                history.push(now.loss);
                break;
            }
        }
        history.push(now.loss);
    }
    let preshape = digits_opened(&preshape, &x, &in_digits);
    let (opening, pregrasp_clearance) = open_hand(&mut hand, &preshape, &x);
    let open_x = &x + (&preshape - &x) * opening;
    let open_qpos = {
        let mut q = pre.qpos.clone();
        geometry.variables.write(&open_x, &mut q);
        q
    };
    let robot = GeomSet::robot(scene.model(), scene.handles());
    let overlap = hand.kinematics.robot_overlap(&open_qpos, &robot);
    let robot_clear = overlap.penetration <= ROBOT_OVERLAP_TOLERANCE;
    hand.set(&x);
    let tips = geometry.tips(&mut hand.kinematics);
    let verdict = geometry.verdict(&hand.kinematics, settings, &tips)?;
    let fingers = geometry.fingers(&hand.kinematics, &tips);
    let penetrating_pairs = geometry.penetrations(&mut hand.kinematics, scene);
    let deepest = penetrating_pairs.first();
    let max_pair_penetration = deepest.map_or(0.0, |p| p.depth);
    let off_surface = fingers
        .iter()
        .filter_map(|f| Some((f, f.surface_distance?)))
        // NaN (a distance that could not be measured) counts as off.
        .filter(|(_, d)| d.is_nan() || *d > settings.surface_tolerance)
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let mut qpos = pre.qpos.clone();
    geometry.variables.write(&x, &mut qpos);
    let success = closed
        && pre.converged
        && pregrasp_clearance >= 0.0
        && robot_clear
        && verdict
            .as_ref()
            .is_some_and(|v| v.q_minus.is_some_and(|q| q < 0.0))
        && max_pair_penetration <= settings.pair_tolerance
        && off_surface.is_none();
    let reason = (!success).then(|| {
        if pre.converged && pregrasp_clearance < 0.0 {
            return format!(
                "the open hand at the pre-grasp overlaps the object or the table by {:.1} mm",
                -pregrasp_clearance * 1e3
            );
        }
        if let Some([a, b]) = overlap.deepest.filter(|_| pre.converged && !robot_clear) {
            return format!(
                "the robot at the pre-grasp overlaps the world: {} and {} by {:.1} mm",
                geom_name(scene.model(), a),
                geom_name(scene.model(), b),
                overlap.penetration * 1e3
            );
        }
        if let Some(p) = deepest.filter(|p| pre.converged && p.depth > settings.pair_tolerance) {
            return format!(
                "the hand overlaps: {} and {} ({}) by {:.1} mm, more than {:.1} mm",
                p.geoms[0],
                p.geoms[1],
                p.kind.label(),
                p.depth * 1e3,
                settings.pair_tolerance * 1e3
            );
        }
        if let Some((f, d)) = off_surface.filter(|_| pre.converged && contact_iteration.is_some()) {
            return format!(
                "`{}` touches a convex part {:.1} mm off the object's real surface, more than {:.1} mm",
                f.site,
                d * 1e3,
                settings.surface_tolerance * 1e3
            );
        }
        failure_reason(
            &pre,
            contact_iteration,
            verdict.as_ref(),
            settings.q_minus_margin,
        )
    });
    let h = scene.handles();
    let result = SynthesisResult {
        success,
        reason,
        quality: None,
        fingers,
        penetrating_pairs,
        max_pair_penetration,
        hold: None,
        iterations,
        loss_history: history,
        contact_iteration,
        synthesis_ms: started.elapsed().as_secs_f64() * 1e3,
        starting_height: settings.height,
        grasp_height: settings.height,
        hand_joints: h
            .hand_joints
            .iter()
            .map(|j| (j.name.clone(), qpos[j.qpos_adr]))
            .collect(),
        arm_joints: h
            .arm_joints
            .iter()
            .map(|j| (j.name.clone(), qpos[j.qpos_adr]))
            .collect(),
        arm: h.arm_joints.iter().map(|j| qpos[j.qpos_adr]).collect(),
        hand: h.hand_joints.iter().map(|j| qpos[j.qpos_adr]).collect(),
        hand_open: geometry.variables.hand(&open_x),
        opening,
        qpos,
        pregrasp: pre,
    };
    Ok(Attempt { result, verdict })
}

/// The last real progress of the descent: the loss then, and the iteration,
/// under one closure term (a change of term, which changes the loss's
/// scale, starts afresh).
struct Progress {
    term: Closure,
    loss: f64,
    iteration: usize,
}

impl Progress {
    fn new(term: Closure, loss: f64, iteration: usize) -> Self {
        Self {
            term,
            loss,
            iteration,
        }
    }

    /// Records `loss` at `iteration` under `term`; true when the loss has
    /// not fallen by [`STALL_DECREASE`] of itself in [`STALL_ITERATIONS`].
    fn stalled(&mut self, term: Closure, loss: f64, iteration: usize) -> bool {
        if term != self.term || loss < self.loss * (1.0 - STALL_DECREASE) {
            *self = Self::new(term, loss, iteration);
        }
        iteration - self.iteration >= STALL_ITERATIONS
    }
}

/// The open hand's target for the grasp `grasp`: the digits' variables at
/// the pre-shape, every other (a wrist, which placed the palm) at its grasp
/// value, so that the close does not swing the palm into the object
/// (measured on the Shadow: `docs/benchmarks.md`, "A third-party hand").
fn digits_opened(
    preshape: &DVector<f64>,
    grasp: &DVector<f64>,
    in_digits: &[bool],
) -> DVector<f64> {
    let open = preshape.iter().zip(grasp.iter()).zip(in_digits);
    DVector::from_iterator(
        grasp.len(),
        open.map(|((&open, &grasp), &digit)| if digit { open } else { grasp }),
    )
}

/// Openings α tried for the open hand at the pre-grasp, q_open = q_grasp +
/// α·(q_preshape − q_grasp), q_preshape from [`digits_opened`]: the full
/// pre-shape first, then less open hands for objects so flat that the open
/// fingers would reach into the table.
const OPENINGS: [f64; 5] = [1.0, 0.8, 0.6, 0.4, 0.2];

/// The widest opening whose hand clears the object and the table (least
/// link–object and hand–table distance ≥ 0), with that clearance \[m\]; the
/// full pre-shape and its (negative) clearance when none does.
fn open_hand(hand: &mut Hand, preshape: &DVector<f64>, grasp: &DVector<f64>) -> (f64, f64) {
    let mut first = None;
    for alpha in OPENINGS {
        hand.set(&(grasp + (preshape - grasp) * alpha));
        let clearance = hand.geometry.clearance(&mut hand.kinematics);
        if clearance >= 0.0 {
            return (alpha, clearance);
        }
        first.get_or_insert(clearance);
    }
    (OPENINGS[0], first.unwrap_or(f64::NEG_INFINITY))
}

fn failure_reason(
    pre: &super::PreGrasp,
    contact_iteration: Option<usize>,
    verdict: Option<&Verdict>,
    margin: f64,
) -> String {
    if !pre.converged {
        return format!(
            "the arm cannot reach the pre-grasp (palm error {:.3} m, {:.3} rad)",
            pre.position_error, pre.orientation_error
        );
    }
    if contact_iteration.is_none() {
        return "the fingertips cannot all reach the object's surface from this pre-grasp".into();
    }
    let Some(verdict) = verdict else {
        return "the fingertip contacts are undefined (a fingertip lies exactly on the surface)"
            .into();
    };
    match &verdict.q_minus_reason {
        Some(why) => format!("no force closure: Q− not available ({why})"),
        None => format!(
            "no force closure with margin: Q− = {:.3e} is not ≤ −{margin:.0e} (Q+ = {:.3e})",
            verdict.q_minus.unwrap_or(f64::NAN),
            verdict.q_plus
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use crate::scene::ObjectSpec;

    fn grasp(object: ObjectSpec, settings: &SynthesisSettings) -> SynthesisResult {
        let scene = Scene::build(&object).unwrap();
        synthesize(&scene, settings).unwrap()
    }

    #[test]
    fn ball_and_cube_reach_contact_and_closure() {
        for name in ["ball", "cube"] {
            let r = grasp(
                ObjectSpec::builtin(name).unwrap(),
                &SynthesisSettings::default(),
            );
            assert!(r.success, "{name}: {:?}", r.reason);
            assert!(r.contact_iteration.is_some());
            let q = r.quality.as_ref().unwrap();
            assert!(q.q_minus.unwrap() < 0.0);
            assert!(q.q_plus < 1e-5);
            assert!(q.force_closure, "Q− < 0 must imply ε > 0");
            assert!(
                r.fingers.iter().all(|f| f.penetration < 0.001),
                "{:?}",
                r.fingers
            );
            assert!(r.max_pair_penetration <= 0.001, "{:?}", r.penetrating_pairs);
            assert_eq!(r.loss_history.len(), r.iterations);
        }
    }

    /// A grasp with a pair deeper than `pair_tolerance` is not a success, and
    /// its reason names the pair.
    #[test]
    fn an_overlapping_grasp_is_not_a_success() {
        let fixed = SynthesisSettings {
            distance_search: false,
            height: 0.09,
            ..SynthesisSettings::default()
        };
        let ball = || ObjectSpec::builtin("ball").unwrap();
        let r = grasp(ball(), &fixed);
        assert!(r.success, "{:?}", r.reason);
        assert!(r.max_pair_penetration > 0.0 && r.max_pair_penetration <= 0.001);
        assert_eq!(r.max_pair_penetration, r.penetrating_pairs[0].depth);
        // Allowed no overlap at all, the descent, whose penalties start at
        // 0.5 mm deep, cannot finish.
        let strict = SynthesisSettings {
            pair_tolerance: 0.0,
            ..fixed
        };
        let r = grasp(ball(), &strict);
        assert!(!r.success);
        let reason = r.reason.unwrap();
        assert!(reason.starts_with("the hand overlaps: "), "{reason}");
        assert!(
            reason.contains(&r.penetrating_pairs[0].geoms[0]),
            "{reason}"
        );
    }

    #[test]
    fn approaches_are_tried_in_order_until_one_closes() {
        let cylinder = ObjectSpec::parse("cylinder:r=0.03,h=0.12").unwrap();
        let r = grasp(cylinder.clone(), &SynthesisSettings::default());
        assert!(r.success, "{:?}", r.reason);
        let normal = Vec3::from(r.pregrasp.palm_normal);
        assert!(
            (normal - Vec3::x()).norm() < 1e-9,
            "the side closes first: {normal:?}"
        );
        // From below the table the open hand cannot even be placed: the next one wins.
        let below = Approach {
            direction: Vec3::z(),
            fingers: Vec3::x(),
        };
        let settings = SynthesisSettings {
            approaches: vec![below, Approach::top()],
            ..SynthesisSettings::default()
        };
        let r = grasp(cylinder, &settings);
        assert!(r.success, "{:?}", r.reason);
        let normal = Vec3::from(r.pregrasp.palm_normal);
        assert!((normal + Vec3::z()).norm() < 1e-9, "{normal:?}");
    }

    #[test]
    fn unreachable_object_is_an_honest_failure() {
        let far = ObjectSpec::builtin("ball")
            .unwrap()
            .with_pose([2.8, 1.5, 0.05], None)
            .unwrap();
        let r = grasp(far, &SynthesisSettings::default());
        assert!(!r.success);
        assert!(r.reason.unwrap().contains("cannot reach"));
    }

    #[test]
    fn distances_are_nearest_first_down_to_the_lowest() {
        let d = distances(0.14);
        assert_eq!(d.len(), 6);
        assert!((d[0] - MIN_HEIGHT).abs() < 1e-9 && d[5] == 0.14, "{d:?}");
        assert!(d.windows(2).all(|w| (w[1] - w[0] - DESCENT).abs() < 1e-9));
        assert_eq!(distances(0.05), vec![0.05]);
    }

    #[test]
    fn without_the_distance_search_the_grasp_is_at_the_starting_height() {
        let ball = || ObjectSpec::builtin("ball").unwrap();
        let height = 0.13;
        let searched = grasp(
            ball(),
            &SynthesisSettings {
                height,
                ..SynthesisSettings::default()
            },
        );
        assert!(searched.success, "{:?}", searched.reason);
        assert!((searched.grasp_height - MIN_HEIGHT).abs() < 1e-9);
        let fixed = grasp(
            ball(),
            &SynthesisSettings {
                height,
                distance_search: false,
                ..SynthesisSettings::default()
            },
        );
        assert_eq!(fixed.grasp_height, height);
        assert_eq!(fixed.starting_height, height);
        assert!(fixed.pregrasp.converged);
    }

    #[test]
    fn failures_rank_by_q_minus_then_approach_then_farther_palm() {
        let rank = |q_minus, approach, step| Rank {
            q_minus,
            approach,
            farther: Reverse(step),
        };
        assert!(rank(-0.2, 1, 0) < rank(-0.1, 0, 5));
        assert!(rank(-0.1, 0, 0) < rank(-0.1, 1, 5));
        assert!(rank(-0.1, 0, 5) < rank(-0.1, 0, 0));
        assert!(rank(0.3, 0, 0) < rank(f64::INFINITY, 0, 0));
    }

    #[test]
    fn deterministic() {
        let settings = SynthesisSettings {
            height: 0.16,
            ..SynthesisSettings::default()
        };
        let a = grasp(ObjectSpec::builtin("ball").unwrap(), &settings);
        let b = grasp(ObjectSpec::builtin("ball").unwrap(), &settings);
        assert_eq!(a.qpos, b.qpos);
        assert_eq!(a.loss_history, b.loss_history);
    }

    #[test]
    fn bad_settings_are_rejected() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        for s in [
            SynthesisSettings {
                height: f64::NAN,
                ..SynthesisSettings::default()
            },
            SynthesisSettings {
                height: -0.1,
                ..SynthesisSettings::default()
            },
            SynthesisSettings {
                mu: -1.0,
                ..SynthesisSettings::default()
            },
            SynthesisSettings {
                approaches: Vec::new(),
                ..SynthesisSettings::default()
            },
        ] {
            assert!(synthesize(&scene, &s).is_err());
        }
    }
}
