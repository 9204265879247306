//! Where a placed object comes to rest: an object that does not stand as placed
//! (a teddy, a banana on its curve) tips onto a stable pose before the hand
//! arrives, so the grasp is synthesised for the pose it rests in.

use super::rest::{RestWatch, check_steps, object_speed};
use super::{SimulationError, step_checked};
use crate::scene::{GeomSet, ObjectSpec, Scene, contact_depth, geom_name};

/// Longest settling \[s\].
const MAX_SETTLE: f64 = 2.0;
/// Speed of every point of the object below which it rests \[m/s\].
const REST_SPEED: f64 = 0.005;
/// Time it must stay that slow \[s\].
const REST_DURATION: f64 = 0.1;
/// Displacement of the centre below which an object rests as placed \[m\].
const MOVED: f64 = 0.0005;
/// Deepest overlap of the placed object with the world that settling accepts
/// \[m\]: a resting object's contacts are within a fraction of a millimetre.
pub(crate) const MAX_START_OVERLAP: f64 = 0.005;

/// The scene's object at the pose where it comes to rest on the table: the
/// start state stepped (servos holding the start) until the object is slower
/// than 5 mm/s for 0.1 s, at most 2 s. `None` when the scene has no object or
/// the object's centre moved less than 0.5 mm (it rests as placed, and keeps
/// its pose exactly), or it left the accepted positions (±10 m: it fell off
/// the world, and the grasp's own verdict will say so). Mass, friction and
/// parts are kept. An object placed into the world (overlapping the table or
/// another geom not of the robot by more than 5 mm, which MuJoCo would shoot
/// out) is [`SimulationError::ObjectOverlaps`]; one in the robot's way is the
/// synthesis's to fail.
pub fn settled_object(scene: &Scene) -> Result<Option<ObjectSpec>, SimulationError> {
    let (Some(spec), Some(object)) = (scene.object(), scene.handles().object.as_ref()) else {
        return Ok(None);
    };
    let mut data = scene.start_data();
    let parts = GeomSet::object(scene.model(), object);
    let robot = GeomSet::robot(scene.model(), scene.handles());
    let world = parts.union(&robot).complement();
    let overlap = contact_depth(&data, &parts, &world);
    if let (true, Some([_, other])) = (overlap.penetration > MAX_START_OVERLAP, overlap.deepest) {
        return Err(SimulationError::ObjectOverlaps {
            depth: overlap.penetration,
            other: geom_name(scene.model(), other),
        });
    }
    let start = data.xpos()[object.body.0];
    let dt = data.model().opt().timestep;
    let mut watch = RestWatch::new(REST_SPEED, REST_DURATION);
    while data.time() < MAX_SETTLE {
        step_checked(&mut data, check_steps(dt))?;
        if watch.at_rest(data.time(), object_speed(&data, object)) {
            break;
        }
    }
    let q = &data.qpos()[object.qpos_adr..object.qpos_adr + 7];
    let moved = (0..3)
        .map(|k| (q[k] - start[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    if moved < MOVED {
        return Ok(None);
    }
    let pose = spec
        .clone()
        .with_pose([q[0], q[1], q[2]], Some([q[3], q[4], q[5], q[6]]));
    Ok(pose.ok())
}
