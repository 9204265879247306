//! The Levenberg–Marquardt solver with an active set for joint limits and a
//! gain-ratio trust region.

use std::time::{Duration, Instant};

use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::result::{IkResult, SiteResidual, StopReason};
use super::target::SiteTarget;
use super::{IkError, IkSettings, JointSelection};
use crate::scene::{Kinematics, RobotJoint, Scene};

/// Solves IK problems on one scene; owns a scratch `mjData`.
///
/// Levenberg–Marquardt: per iteration it solves (JᵀJ + λI) h = Jᵀr over the
/// free joints (r the stacked weighted site residuals), drops joints that h
/// pushes further into a limit, caps h at `max_step`, clamps into the limits,
/// and accepts or rejects by the gain ratio ρ (Nielsen's λ update).
/// It stops on convergence, a stall or a budget, restarts after a stall when
/// allowed (pinned hinges wrapped by ∓2π first, then random), solves arm and
/// hand in stages, and returns the best configuration seen: docs/method.md,
/// "Inverse kinematics".
pub struct IkSolver {
    kinematics: Kinematics,
    robot_joints: Vec<RobotJoint>,
    handles: crate::scene::Handles,
    settings: IkSettings,
}

/// One evaluated configuration.
struct Point {
    x: DVector<f64>,
    r: DVector<f64>,
    objective: f64,
    converged: bool,
}

/// How one descent ended.
enum Descent {
    Converged,
    Stalled,
    OutOfBudget(StopReason),
}

/// Relative decrease of E below which an accepted step counts as no progress.
const STALL_DECREASE: f64 = 1e-12;
/// Accepted steps without progress before a stall is declared.
const STALL_STEPS: usize = 4;
/// A descent goes on past `descent_iterations` only while E has fallen by this
/// factor over the last window of that many iterations.
const WINDOW_DECREASE: f64 = 0.1;
/// Retries of one stage of the staged start that stalls (each one a restart).
const STAGE_RETRIES: usize = 8;
/// Damping above which no useful step exists.
const MAX_DAMPING: f64 = 1e16;

impl IkSolver {
    /// A solver for `scene`.
    pub fn new(scene: &Scene, settings: IkSettings) -> Result<Self, IkError> {
        settings.validate()?;
        Ok(Self {
            kinematics: Kinematics::new(scene),
            robot_joints: scene.handles().robot_joints().cloned().collect(),
            handles: scene.handles().clone(),
            settings,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &IkSettings {
        &self.settings
    }

    /// Changes the settings.
    pub fn set_settings(&mut self, settings: IkSettings) -> Result<(), IkError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Moves the `selection`'s joints, starting from `initial` (size nq, which
    /// also fixes every other joint), to bring the sites to their targets.
    pub fn solve(
        &mut self,
        targets: &[SiteTarget],
        selection: JointSelection,
        initial: &[f64],
    ) -> Result<IkResult, IkError> {
        if targets.is_empty() {
            return Err(IkError::NoTargets);
        }
        let joints = selection.joints(&self.handles);
        if joints.is_empty() {
            return Err(IkError::NoJoints(selection.to_string()));
        }
        let started = Instant::now();
        let deadline = self.settings.time_budget.map(|b| started + b);
        let mut problem = Problem {
            moves: moves(&self.kinematics, targets, &joints),
            targets,
            joints,
            base: initial.to_vec(),
            rest: DVector::zeros(0),
            posture: self.settings.posture_weight.sqrt(),
            tolerance: (
                self.settings.position_tolerance,
                self.settings.orientation_tolerance,
            ),
        };
        let x0 = problem.clamp(&problem.read(initial));
        problem.rest = x0.clone();
        let mut budget = Budget {
            iterations: 0,
            max_iterations: self.settings.max_iterations,
            deadline,
        };
        let mut restarts = Restarts {
            used: 0,
            max: self.settings.max_restarts,
            rng: ChaCha8Rng::seed_from_u64(self.settings.seed),
        };
        let mut best: Option<Point> = None;
        let mut x = x0;
        let mut wrapped = false;
        let staged = selection == JointSelection::All;
        let stop = loop {
            if staged {
                x = self.staged_start(&problem, x, &mut budget, &mut restarts);
            }
            let (end, point) = self.descend(&problem, x, &mut budget);
            let last = point.x.clone();
            if best.as_ref().is_none_or(|b| better(&point, b)) {
                best = Some(point);
            }
            match end {
                Descent::Converged => break StopReason::Converged,
                Descent::Stalled if restarts.take() => {
                    x = problem.retry_start(&last, &mut wrapped, &mut restarts.rng);
                }
                Descent::Stalled => break StopReason::Stalled,
                Descent::OutOfBudget(reason) => break reason,
            }
        };
        let best = best.ok_or(IkError::NoTargets)?;
        Ok(self.result(
            &problem,
            best,
            stop,
            budget.iterations,
            restarts.used,
            started.elapsed(),
        ))
    }

    /// A start for a descent over arm and hand together. The palm's pose depends
    /// on the arm only, so: solve the arm for the palm targets alone; then, with
    /// the palm in place, each finger (the targets moved by one chain of hand
    /// joints) is a small problem of its own: solve it with the finger's joints,
    /// the rest fixed. A joint descent from there converges where one from afar
    /// often stalls (`docs/benchmarks.md`). A stage that stalls is retried over
    /// its own joints (see [`IkSolver::solve_stage`]), so a finger caught in a
    /// wrong local minimum (the elbow-flipped twin of its answer, a near miss of
    /// ~10⁻⁴ m) costs a few steps of a 4-joint problem rather than a restart of
    /// all 23 joints. A stage left unsolved ends the staged start, since the later
    /// stages build on it. Without a palm target or without other targets, `x` is
    /// returned as it is.
    fn staged_start(
        &mut self,
        full: &Problem,
        x: DVector<f64>,
        budget: &mut Budget,
        restarts: &mut Restarts,
    ) -> DVector<f64> {
        let palm = self.handles.palm;
        let (palm_targets, others): (Vec<SiteTarget>, Vec<SiteTarget>) =
            full.targets.iter().cloned().partition(|t| t.site == palm);
        if palm_targets.is_empty() || others.is_empty() {
            return x;
        }
        let stages = std::iter::once((palm_targets, self.handles.arm_joints.clone()))
            .chain(self.finger_groups(others));
        let mut qpos = full.write(&x);
        for (targets, joints) in stages {
            let stage = full.restricted(&targets, joints, &qpos, &self.kinematics);
            let point = self.solve_stage(&stage, stage.read(&qpos), budget, restarts);
            qpos = stage.write(&point.x);
            if !point.converged {
                // The later stages build on this one; the full descent takes over.
                break;
            }
        }
        full.read(&qpos)
    }

    /// The targets grouped by the hand joints that move them, each group with
    /// those joints. In a kinematic tree two sites share a joint exactly when they
    /// share the topmost one, so that joint is the group's key. Targets that no
    /// hand joint moves are left out.
    fn finger_groups(&self, targets: Vec<SiteTarget>) -> Vec<(Vec<SiteTarget>, Vec<RobotJoint>)> {
        let mut groups: Vec<(Vec<SiteTarget>, Vec<RobotJoint>)> = Vec::new();
        for target in targets {
            let joints: Vec<RobotJoint> = self
                .handles
                .hand_joints
                .iter()
                .filter(|j| self.kinematics.joint_moves_site(j.id, target.site))
                .cloned()
                .collect();
            let Some(top) = joints.first().map(|j| j.id) else {
                continue;
            };
            match groups.iter_mut().find(|(_, g)| g[0].id == top) {
                Some((group, _)) => group.push(target),
                None => groups.push((vec![target], joints)),
            }
        }
        groups
    }

    /// A descent of one stage from `x`; while it stalls short of the targets and
    /// fewer than `STAGE_RETRIES` retries were made, it is retried, each retry
    /// counting as a restart: from the stalled point with its pinned hinges
    /// wrapped (see [`Problem::wrapped`]) when it has any and the last start was
    /// not such a wrap, else from random values of the stage's joints. The best
    /// point wins.
    fn solve_stage(
        &mut self,
        stage: &Problem,
        x: DVector<f64>,
        budget: &mut Budget,
        restarts: &mut Restarts,
    ) -> Point {
        let (mut end, mut best) = self.descend(stage, x, budget);
        let mut last = best.x.clone();
        let mut wrapped = false;
        let mut retries = 0;
        while matches!(end, Descent::Stalled) && retries < STAGE_RETRIES && restarts.take() {
            retries += 1;
            let start = stage.retry_start(&last, &mut wrapped, &mut restarts.rng);
            let (e, point) = self.descend(stage, start, budget);
            last = point.x.clone();
            if better(&point, &best) {
                best = point;
            }
            end = e;
        }
        best
    }

    /// One Levenberg–Marquardt descent from `x`.
    fn descend(&mut self, p: &Problem, x: DVector<f64>, budget: &mut Budget) -> (Descent, Point) {
        let mut point = self.evaluate(p, x);
        let mut jac = p.jacobian(&self.kinematics);
        let mut lambda = initial_lambda(&jac, self.settings.initial_damping);
        let mut nu = 2.0;
        let mut idle = 0;
        let mut descent = 0;
        let mut window_start = point.objective;
        loop {
            if point.converged {
                return (Descent::Converged, point);
            }
            if let Some(reason) = budget.exhausted() {
                return (Descent::OutOfBudget(reason), point);
            }
            if descent == self.settings.descent_iterations {
                // A window ends: go on only while E still falls tenfold per window.
                if point.objective > WINDOW_DECREASE * window_start {
                    return (Descent::Stalled, point);
                }
                window_start = point.objective;
                descent = 0;
            }
            descent += 1;
            budget.iterations += 1;
            let g = jac.tr_mul(&point.r);
            let a = jac.tr_mul(&jac);
            let Some(h) = p.constrained_step(&a, &g, lambda, &point.x, self.settings.max_step)
            else {
                return (Descent::Stalled, point);
            };
            let trial_x = p.clamp(&(&point.x + &h));
            let step = &trial_x - &point.x;
            let predicted = g.dot(&step) - 0.5 * step.dot(&(&a * &step));
            if predicted.abs() <= STALL_DECREASE * point.objective {
                // Even the model's decrease is lost in rounding: a local minimum.
                return (Descent::Stalled, point);
            }
            let trial = self.evaluate(p, trial_x);
            let rho = (point.objective - trial.objective) / predicted.max(f64::MIN_POSITIVE);
            if predicted > 0.0 && rho > 1e-4 {
                let decrease = point.objective - trial.objective;
                idle = if decrease <= STALL_DECREASE * point.objective {
                    idle + 1
                } else {
                    0
                };
                point = trial;
                jac = p.jacobian(&self.kinematics);
                lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                if idle >= STALL_STEPS {
                    return (Descent::Stalled, point);
                }
            } else {
                lambda *= nu;
                nu *= 2.0;
                if lambda > MAX_DAMPING {
                    return (Descent::Stalled, point);
                }
            }
        }
    }

    /// Sets the configuration and computes the residual, objective and convergence.
    fn evaluate(&mut self, p: &Problem, x: DVector<f64>) -> Point {
        self.kinematics.set_qpos_frames(&p.write(&x));
        let (r, converged) = p.residual(&self.kinematics, &x);
        let objective = 0.5 * r.norm_squared();
        Point {
            x,
            r,
            objective,
            converged,
        }
    }

    fn result(
        &mut self,
        p: &Problem,
        best: Point,
        stop: StopReason,
        iterations: usize,
        restarts: usize,
        elapsed: Duration,
    ) -> IkResult {
        let qpos = p.write(&best.x);
        self.kinematics.set_qpos(&qpos);
        let sites = p
            .targets
            .iter()
            .map(|t| {
                let e = t.error(&self.kinematics);
                SiteResidual {
                    site: t.name.clone(),
                    position_error: e.position.norm(),
                    orientation_error: t.orientation.map(|_| e.orientation.norm()),
                }
            })
            .collect();
        IkResult {
            converged: best.converged,
            stop,
            iterations,
            restarts,
            solve_ms: elapsed.as_secs_f64() * 1e3,
            sites,
            objective: best.objective,
            joints: self
                .robot_joints
                .iter()
                .map(|j| (j.name.clone(), qpos[j.qpos_adr]))
                .collect(),
            qpos,
        }
    }
}

/// Converged points beat the rest; otherwise the lower objective wins.
fn better(a: &Point, b: &Point) -> bool {
    (a.converged && !b.converged) || (a.converged == b.converged && a.objective < b.objective)
}

/// λ₀ = τ · max diag(JᵀJ).
fn initial_lambda(jac: &DMatrix<f64>, tau: f64) -> f64 {
    let max_diag = jac
        .column_iter()
        .map(|c| c.norm_squared())
        .fold(0.0, f64::max);
    (tau * max_diag).max(1e-12)
}

/// The random restarts allowed and the generator they draw from.
struct Restarts {
    used: usize,
    max: usize,
    rng: ChaCha8Rng,
}

impl Restarts {
    /// Takes one restart; false when none is left.
    fn take(&mut self) -> bool {
        let left = self.used < self.max;
        self.used += usize::from(left);
        left
    }
}

/// Iteration and time budgets.
struct Budget {
    iterations: usize,
    max_iterations: usize,
    deadline: Option<Instant>,
}

impl Budget {
    fn exhausted(&self) -> Option<StopReason> {
        if self.iterations >= self.max_iterations {
            Some(StopReason::IterationLimit)
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some(StopReason::TimeLimit)
        } else {
            None
        }
    }
}

/// The problem in the selected joints' coordinates x.
struct Problem<'t> {
    targets: &'t [SiteTarget],
    joints: Vec<RobotJoint>,
    base: Vec<f64>,
    rest: DVector<f64>,
    /// √w_post.
    posture: f64,
    tolerance: (f64, f64),
    /// moves[t][c]: whether joint c moves target t's site.
    moves: Vec<Vec<bool>>,
}

/// For each target, whether each joint moves its site.
fn moves(kin: &Kinematics, targets: &[SiteTarget], joints: &[RobotJoint]) -> Vec<Vec<bool>> {
    targets
        .iter()
        .map(|t| {
            joints
                .iter()
                .map(|j| kin.joint_moves_site(j.id, t.site))
                .collect()
        })
        .collect()
}

impl<'t> Problem<'t> {
    /// The same problem over other targets and joints, other joints fixed at `qpos`.
    fn restricted<'s>(
        &self,
        targets: &'s [SiteTarget],
        joints: Vec<RobotJoint>,
        qpos: &[f64],
        kin: &Kinematics,
    ) -> Problem<'s> {
        let mut p = Problem {
            moves: moves(kin, targets, &joints),
            targets,
            joints,
            base: qpos.to_vec(),
            rest: DVector::zeros(0),
            posture: self.posture,
            tolerance: self.tolerance,
        };
        p.rest = p.read(&self.write(&self.rest));
        p
    }

    fn rows(&self) -> usize {
        let sites: usize = self.targets.iter().map(SiteTarget::rows).sum();
        sites
            + if self.posture > 0.0 {
                self.joints.len()
            } else {
                0
            }
    }

    fn read(&self, qpos: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.joints.len(),
            self.joints.iter().map(|j| qpos[j.qpos_adr]),
        )
    }

    fn write(&self, x: &DVector<f64>) -> Vec<f64> {
        let mut qpos = self.base.clone();
        for (j, v) in self.joints.iter().zip(x.iter()) {
            qpos[j.qpos_adr] = *v;
        }
        qpos
    }

    fn clamp(&self, x: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            x.len(),
            self.joints
                .iter()
                .zip(x.iter())
                .map(|(j, v)| v.clamp(j.range.0, j.range.1)),
        )
    }

    /// A configuration drawn uniformly within the limits (unlimited joints: ±π).
    fn random(&self, rng: &mut ChaCha8Rng) -> DVector<f64> {
        DVector::from_iterator(
            self.joints.len(),
            self.joints.iter().map(|j| {
                let lo = if j.range.0.is_finite() {
                    j.range.0
                } else {
                    -std::f64::consts::PI
                };
                let hi = if j.range.1.is_finite() {
                    j.range.1
                } else {
                    std::f64::consts::PI
                };
                rng.random_range(lo..=hi)
            }),
        )
    }

    /// The start of a retry after a stall at `last`: `last` with its pinned
    /// hinges wrapped ([`Problem::wrapped`]) when it has any and the previous
    /// start was not such a wrap (`wrapped` records which it was), else a random
    /// configuration.
    fn retry_start(
        &self,
        last: &DVector<f64>,
        wrapped: &mut bool,
        rng: &mut ChaCha8Rng,
    ) -> DVector<f64> {
        let wrap = self.wrapped(last).filter(|_| !*wrapped);
        *wrapped = wrap.is_some();
        wrap.unwrap_or_else(|| self.random(rng))
    }

    /// `x` with every hinge that sits on a limit turned a full turn back towards
    /// its other limit (x ∓ 2π, clamped into the range); `None` when no hinge
    /// sits on a limit. A descent pins a hinge on a limit when the angle it wants
    /// lies beyond; that angle, 2π less (or more), may lie inside the range, on
    /// the way round the other side.
    fn wrapped(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        let mut any = false;
        let turned = DVector::from_iterator(
            x.len(),
            self.joints.iter().zip(x.iter()).map(|(j, &v)| {
                let turn = if !j.hinge {
                    0.0
                } else if v <= j.range.0 {
                    std::f64::consts::TAU
                } else if v >= j.range.1 {
                    -std::f64::consts::TAU
                } else {
                    0.0
                };
                any |= turn != 0.0;
                v + turn
            }),
        );
        any.then(|| self.clamp(&turned))
    }

    /// r: weighted site errors, then the posture rows; and whether every site is
    /// within tolerance.
    fn residual(&self, kin: &Kinematics, x: &DVector<f64>) -> (DVector<f64>, bool) {
        let (tp, to) = self.tolerance;
        let mut converged = true;
        let mut r = DVector::zeros(self.rows());
        let mut row = 0;
        for t in self.targets {
            let e = t.error(kin);
            converged &= e.position.norm() <= tp && e.orientation.norm() <= to;
            r.rows_mut(row, 3)
                .copy_from(&(e.position * t.position_weight));
            row += 3;
            if t.orientation.is_some() {
                r.rows_mut(row, 3)
                    .copy_from(&(e.orientation * t.orientation_weight));
                row += 3;
            }
        }
        if self.posture > 0.0 {
            r.rows_mut(row, x.len())
                .copy_from(&((&self.rest - x) * self.posture));
        }
        (r, converged)
    }

    /// J = ∂x/∂q, rows as in [`Problem::residual`], one column per selected joint:
    /// each joint's motion of each site ([`Kinematics::joint_motion`]), weighted,
    /// and zero where the joint does not move the site.
    fn jacobian(&self, kin: &Kinematics) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(self.rows(), self.joints.len());
        let mut row = 0;
        for (t, moves) in self.targets.iter().zip(&self.moves) {
            let p = kin.site_position(t.site);
            for (c, j) in self.joints.iter().enumerate().filter(|&(c, _)| moves[c]) {
                let (dp, dw) = kin.joint_motion(j, &p);
                jac.fixed_view_mut::<3, 1>(row, c)
                    .copy_from(&(dp * t.position_weight));
                if t.orientation.is_some() {
                    jac.fixed_view_mut::<3, 1>(row + 3, c)
                        .copy_from(&(dw * t.orientation_weight));
                }
            }
            row += t.rows();
        }
        if self.posture > 0.0 {
            for c in 0..self.joints.len() {
                jac[(row + c, c)] = self.posture;
            }
        }
        jac
    }

    /// The damped step over the joints not blocked by a limit, capped at `max_step`;
    /// `None` when no joint can move.
    fn constrained_step(
        &self,
        a: &DMatrix<f64>,
        g: &DVector<f64>,
        lambda: f64,
        x: &DVector<f64>,
        max_step: f64,
    ) -> Option<DVector<f64>> {
        let n = x.len();
        let mut free: Vec<usize> = (0..n).collect();
        loop {
            let h = damped_solve(a, g, lambda, &free, n)?;
            let blocked: Vec<usize> = free
                .iter()
                .copied()
                .filter(|&i| {
                    let (lo, hi) = self.joints[i].range;
                    (x[i] <= lo && h[i] < 0.0) || (x[i] >= hi && h[i] > 0.0)
                })
                .collect();
            if blocked.is_empty() {
                let largest = h.amax();
                return Some(if largest > max_step {
                    h * (max_step / largest)
                } else {
                    h
                });
            }
            free.retain(|i| !blocked.contains(i));
            if free.is_empty() {
                return None;
            }
        }
    }
}

/// Solves (A + λI) h = g over the `free` indices; the other entries of h are 0.
fn damped_solve(
    a: &DMatrix<f64>,
    g: &DVector<f64>,
    lambda: f64,
    free: &[usize],
    n: usize,
) -> Option<DVector<f64>> {
    let m = free.len();
    let mut sub = DMatrix::from_fn(m, m, |r, c| a[(free[r], free[c])]);
    for i in 0..m {
        sub[(i, i)] += lambda;
    }
    let rhs = DVector::from_iterator(m, free.iter().map(|&i| g[i]));
    let solution = sub.cholesky()?.solve(&rhs);
    let mut h = DVector::zeros(n);
    for (k, &i) in free.iter().enumerate() {
        h[i] = solution[k];
    }
    h.iter().all(|v| v.is_finite()).then_some(h)
}
