//! A non-convex object: our procedural mug, split into convex parts, grasped,
//! and every contact at the end of the hold checked against the mug's real
//! surface (not the parts' hulls).
//!
//! `cargo run --release --example objects`

use dexgrasp::experiments::grasp_of;
use dexgrasp::scene::{ObjectSpec, Scene};
use dexgrasp::synthesis::{SynthesisSettings, synthesize};
use dexgrasp::validate::{ValidationSettings, validate_grasp};

fn main() -> anyhow::Result<()> {
    // Decomposed by V-HACD on first use, then read from the cache.
    let mug = ObjectSpec::parse("mug")?;
    if let Some(d) = &mug.decomposition {
        let convexity = d.convexity.map_or("unknown".into(), |c| format!("{c:.2}"));
        println!(
            "mug: {} convex parts, volume / hull volume {convexity}, cached {}",
            d.parts, d.cached
        );
    }
    let scene = Scene::build(&mug)?;
    let synthesis = synthesize(&scene, &SynthesisSettings::default())?;
    for finger in &synthesis.fingers {
        let off = finger.surface_distance.unwrap_or(0.0);
        println!("{}: {:.2} mm off the real surface", finger.site, off * 1e3);
    }
    if !synthesis.success {
        println!("not validated: {}", synthesis.reason.unwrap_or_default());
        return Ok(());
    }
    let report = validate_grasp(
        &scene,
        &grasp_of(&synthesis),
        &ValidationSettings::default(),
    )?;
    let check = report.lift.as_ref().and_then(|l| l.surface.clone());
    println!(
        "lifted and held: {}, contacts at the end of the hold: {}, farthest off the surface: {:.2} mm",
        report.success,
        check.as_ref().map_or(0, |c| c.contacts.len()),
        check.map_or(0.0, |c| c.max_distance) * 1e3
    );
    Ok(())
}
