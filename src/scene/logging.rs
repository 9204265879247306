//! MuJoCo's messages, routed to stderr as single lines instead of MuJoCo's
//! default (stdout plus a `MUJOCO_LOG.TXT` file in the working folder).

use std::sync::Once;

use mujoco_rs::prelude::{MjLogMessage, MjtLogLevel, set_log_handler};

static ROUTE: Once = Once::new();

/// Warnings MuJoCo gives for how we compose scenes on purpose: the arm and the
/// hand are attached without a name prefix so that their names stay as authored,
/// and a hand model of the user's with options of its own (iterations, sizes)
/// is attached into our scene, which keeps its own (the options the results
/// were measured with).
const EXPECTED: [&str; 2] = ["empty prefix", "Attach conflict when attaching"];

/// Installs the handler, once per process; called before any model is made.
pub(crate) fn route_mujoco_messages() {
    // SAFETY: `Once` makes this run exactly once, before this library builds or
    // loads a model; the handler is thread-safe (it only writes to stderr).
    ROUTE.call_once(|| unsafe { set_log_handler(handler) });
}

fn handler(message: &MjLogMessage) {
    let text = format!(
        "{} {}",
        message.subject(),
        message.body().unwrap_or_default()
    );
    let text = super::one_line(&text);
    match message.level() {
        MjtLogLevel::mjLOG_ERROR => eprintln!("mujoco error: {text}"),
        MjtLogLevel::mjLOG_WARNING if !EXPECTED.iter().any(|e| text.contains(e)) => {
            eprintln!("mujoco warning: {text}")
        }
        _ => {}
    }
}
