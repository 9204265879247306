//! Synthesis alone, one thread: per object, `bench grasp`'s randomised scenes
//! (the same draws: position ±2 cm, yaw, mass, friction; the object settled),
//! each synthesised once with the default settings; it prints the median,
//! 95th percentile and mean wall-clock time [ms], the mean CPU time of the
//! thread [ms] and syntheses per CPU second, the successes, and a digest of
//! every result (FNV-1a over the success flags, the iterations and the bits
//! of `qpos`, Q+, Q− and ε), so
//! that two builds can be checked for identical answers.
//!
//! `cargo bench --bench synthesis -- [--trials N] [--hand NAME] OBJECT…`
//! (defaults: 20 trials, the Allegro, ball and cube; OBJECT as `grasp
//! --object` takes it, or `@FILE` for a file of specs as `bench grasp
//! --objects` reads it).

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, bail};
use dexgrasp::experiments::resting;
use dexgrasp::random::{TRIALS, seeded_rng};
use dexgrasp::scene::{Hand, ObjectSpec, Scene};
use dexgrasp::synthesis::{SynthesisResult, SynthesisSettings, synthesize};
use nalgebra::{UnitQuaternion, Vector3};
use rand::RngExt;

fn main() -> anyhow::Result<()> {
    let (trials, hand, objects) = arguments()?;
    let settings = SynthesisSettings::default();
    println!(
        "| object | trials | closed | median ms | p95 ms | mean ms | CPU ms | per CPU s | digest |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut all = Vec::new();
    for (label, spec) in &objects {
        let scenes = (0..trials)
            .map(|i| trial_scene(spec, &hand, i))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let mut wall = Vec::new();
        let mut cpu = 0.0;
        let mut digest = Fnv::default();
        let mut closed = 0;
        for scene in &scenes {
            let (c0, t0) = (thread_cpu_seconds(), Instant::now());
            let result = synthesize(scene, &settings)?;
            wall.push(t0.elapsed().as_secs_f64() * 1e3);
            cpu += thread_cpu_seconds() - c0;
            closed += usize::from(result.success);
            digest.result(&result);
        }
        all.extend_from_slice(&wall);
        wall.sort_by(f64::total_cmp);
        let n = wall.len() as f64;
        println!(
            "| {label} | {trials} | {closed} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} | {:016x} |",
            quantile(&wall, 0.5),
            quantile(&wall, 0.95),
            wall.iter().sum::<f64>() / n,
            cpu / n * 1e3,
            n / cpu,
            digest.0
        );
    }
    all.sort_by(f64::total_cmp);
    println!("all: median {:.1} ms", quantile(&all, 0.5));
    Ok(())
}

/// Objects by label.
type Objects = Vec<(String, ObjectSpec)>;

/// `--trials N`, `--hand NAME` and the objects.
fn arguments() -> anyhow::Result<(usize, Hand, Objects)> {
    let mut trials = 20;
    let mut hand = Hand::allegro()?;
    let mut objects = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--bench" => {}
            "--trials" => trials = args.next().context("--trials N")?.parse()?,
            "--hand" => hand = Hand::named(Path::new(&args.next().context("--hand NAME")?))?,
            file if file.starts_with('@') => objects.extend(objects_file(Path::new(&file[1..]))?),
            spec => objects.push((spec.to_string(), ObjectSpec::parse(spec)?)),
        }
    }
    if objects.is_empty() {
        for name in ["ball", "cube"] {
            objects.push((name.to_string(), ObjectSpec::parse(name)?));
        }
    }
    Ok((trials, hand, objects))
}

/// The specs of a file, one a line (`#` comments), mesh paths relative to its folder.
fn objects_file(path: &Path) -> anyhow::Result<Objects> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let folder = path.parent().unwrap_or(Path::new("."));
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|line| {
            let spec = match line.split_once(':') {
                Some((kind @ ("mesh" | "mjcf"), rest)) => {
                    format!("{kind}:{}", folder.join(rest).display())
                }
                _ => line.to_string(),
            };
            let label = line.rsplit('/').next().unwrap_or(line).to_string();
            Ok((label, ObjectSpec::parse(&spec)?))
        })
        .collect()
}

/// Trial `index`'s scene, drawn as `bench grasp` draws it (seed 0), the object
/// at rest.
fn trial_scene(base: &ObjectSpec, hand: &Hand, index: usize) -> anyhow::Result<Scene> {
    let mut rng = seeded_rng(0, &[TRIALS, index as u64]);
    let dx: f64 = rng.random_range(-0.02..=0.02);
    let dy: f64 = rng.random_range(-0.02..=0.02);
    let yaw: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let mass: f64 = rng.random_range(0.05..=0.5);
    let friction: f64 = rng.random_range(0.5..=1.5);
    let p = base.world_position();
    let turn = UnitQuaternion::from_scaled_axis(Vector3::z() * yaw);
    let object = base
        .clone()
        .with_pose(
            [p[0] + dx, p[1] + dy, p[2]],
            Some([turn.w, turn.i, turn.j, turn.k]),
        )?
        .with_mass(mass)?
        .with_friction(friction)?;
    let scene = resting(Scene::build_with(&object, hand)?)?;
    if scene.object().is_none() {
        bail!("no object in the scene");
    }
    Ok(scene)
}

/// The `q`-quantile of sorted values (nearest rank).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * q).round() as usize;
    sorted.get(i).copied().unwrap_or(f64::NAN)
}

/// CPU time of the calling thread \[s\] (`CLOCK_THREAD_CPUTIME_ID`).
fn thread_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The success flag, the iterations, the bits of every `qpos` value and
    /// of Q+, Q− and ε.
    fn result(&mut self, r: &SynthesisResult) {
        self.bytes(&[u8::from(r.success)]);
        self.bytes(&r.iterations.to_le_bytes());
        let metrics = r.quality.as_ref().map_or([f64::NAN; 3], |q| {
            [q.q_plus, q.q_minus.unwrap_or(f64::NAN), q.epsilon]
        });
        for v in r.qpos.iter().chain(&metrics) {
            self.bytes(&v.to_bits().to_le_bytes());
        }
    }
}
