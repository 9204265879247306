//! A few randomised grasp trials: per trial the object's position ±2 cm, its
//! yaw, mass 0.05–0.5 kg and friction 0.5–1.5, from a seeded generator, so the
//! same seed gives the same table on any number of threads.
//!
//! `cargo run --release --example trials`

use dexgrasp::experiments::{GraspOptions, TrialTask, run_trials, trials_markdown};
use dexgrasp::scene::ObjectSpec;
use dexgrasp::validate::ValidationSettings;

fn main() -> anyhow::Result<()> {
    let object = ObjectSpec::parse("capsule:r=0.03,h=0.05")?;
    let task = TrialTask::Grasp(GraspOptions {
        validation: Some(ValidationSettings::default()),
        ..GraspOptions::default()
    });
    let report = run_trials("capsule", &object, 4, 0, &task, None)?;

    for t in &report.trial_list {
        println!(
            "trial {}: mass {:.2} kg, friction {:.2}: {}",
            t.index,
            t.mass,
            t.friction,
            t.failure.as_deref().unwrap_or("lifted and held")
        );
    }
    println!(
        "lift & hold {:.0} % [{:.0}, {:.0}] (95 % Wilson interval)",
        100.0 * report.success_rate,
        100.0 * report.success_ci.low,
        100.0 * report.success_ci.high
    );
    print!("{}", trials_markdown(&[report]));
    Ok(())
}
