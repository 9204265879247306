//! Synthesise a grasp of the cube and validate it in physics: close, squeeze,
//! lift 0.2 m, hold, then DexGraspBench's six pushes.
//!
//! `cargo run --release --example grasp`

use dexgrasp::experiments::grasp_of;
use dexgrasp::scene::{ObjectSpec, Scene};
use dexgrasp::synthesis::{SynthesisSettings, synthesize};
use dexgrasp::validate::{ValidationSettings, validate_grasp};

fn main() -> anyhow::Result<()> {
    let scene = Scene::build(&ObjectSpec::builtin("cube")?)?;

    // Synthesis: pre-grasp by the arm's IK, then the hand's objective, over
    // palm distances nearest first and the side and top approaches.
    let synthesis = synthesize(&scene, &SynthesisSettings::default())?;
    println!(
        "synthesis: closed {} in {:.1} ms, palm {:.2} m from the centre, normal {:?}",
        synthesis.success,
        synthesis.synthesis_ms,
        synthesis.grasp_height,
        synthesis.pregrasp.palm_normal
    );
    if let Some(q) = &synthesis.quality {
        let q_minus = q.q_minus.map_or("null".to_string(), |v| format!("{v:.2e}"));
        println!(
            "Q+ = {:.1e}, Q- = {q_minus}, epsilon = {:.2e}",
            q.q_plus, q.epsilon
        );
    }
    if !synthesis.success {
        println!("not validated: {}", synthesis.reason.unwrap_or_default());
        return Ok(());
    }

    // Validation through the servos only, with the default stages.
    let grasp = grasp_of(&synthesis);
    let report = validate_grasp(&scene, &grasp, &ValidationSettings::default())?;
    println!("lifted and held: {}", report.success);
    if let Some(lift) = &report.lift {
        println!(
            "object rose {:.3} m, slipped {:.1} mm in the hold",
            lift.object_rise,
            lift.hold_slip * 1e3
        );
    }
    if let Some(d) = &report.disturbance {
        println!("pushes passed: {}/6", d.passed);
    }
    println!(
        "simulated {:.1} s in {:.0} ms",
        report.simulated_seconds, report.wall_ms
    );
    Ok(())
}
