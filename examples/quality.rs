//! Grasp quality of contact sets, pure mathematics (no MuJoCo): Q+, Q−,
//! Ferrari–Canny ε, rank and force closure.
//!
//! `cargo run --release --example quality`

use dexgrasp::quality::{GraspInput, evaluate};

fn main() -> anyhow::Result<()> {
    // Six contacts at the face centres of a cube of side 8 cm, normals pointing
    // into it, friction μ = 0.5: a grasp in force closure.
    let cube: GraspInput = serde_json::from_str(
        r#"{"mu": 0.5, "contacts": [
            {"position": [0.04, 0, 0], "normal": [-1, 0, 0]},
            {"position": [-0.04, 0, 0], "normal": [1, 0, 0]},
            {"position": [0, 0.04, 0], "normal": [0, -1, 0]},
            {"position": [0, -0.04, 0], "normal": [0, 1, 0]},
            {"position": [0, 0, 0.04], "normal": [0, 0, -1]},
            {"position": [0, 0, -0.04], "normal": [0, 0, 1]}]}"#,
    )?;
    // Two frictionless contacts pushing from the same side: the origin is
    // outside the wrench hull, so nothing can balance a pull the other way.
    let pushed: GraspInput = serde_json::from_str(
        r#"{"mu": 0, "contacts": [
            {"position": [0.04, 0.01, 0], "normal": [-1, 0, 0]},
            {"position": [0.04, -0.01, 0], "normal": [-1, 0, 0]}]}"#,
    )?;

    for (name, grasp) in [("cube faces", &cube), ("one-sided push", &pushed)] {
        let r = evaluate(grasp)?;
        let q_minus = r
            .q_minus
            .map_or_else(|| "null".to_string(), |v| format!("{v:.4}"));
        println!(
            "{name}: Q+ = {:.4}, Q- = {q_minus}, epsilon = {:.4}, rank {}, force closure: {}",
            r.q_plus, r.epsilon, r.rank, r.force_closure
        );
    }
    Ok(())
}
