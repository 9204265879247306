//! A weightless copy of a scene's model: what our disturbance test (after
//! DexGraspBench's) runs in.

use mujoco_rs::prelude::MjModel;

/// A copy of `model` with gravity off (g = 0) and every geom welded to the
/// world (table, floor, pedestal, container: `body_weldid = 0`) made
/// non-colliding (`contype = conaffinity = 0`), so that only the robot can hold
/// the object up. The layout is unchanged, so a state of `model` runs in it as is
/// (`MjData::try_swap_model`). Gravity compensation vanishes with gravity, so the
/// servos still hold the robot where it is.
pub fn weightless(model: &MjModel) -> MjModel {
    let mut copy = model.clone();
    copy.opt_mut().gravity = [0.0; 3];
    let welded: Vec<bool> = model
        .geom_bodyid()
        .iter()
        .map(|&b| model.body_weldid()[b as usize] == 0)
        .collect();
    for (contype, &w) in copy.geom_contype_mut().iter_mut().zip(&welded) {
        if w {
            *contype = 0;
        }
    }
    for (conaffinity, &w) in copy.geom_conaffinity_mut().iter_mut().zip(&welded) {
        if w {
            *conaffinity = 0;
        }
    }
    copy
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectSpec, Scene};

    #[test]
    fn the_object_floats_where_it_was() {
        let scene = Scene::build(&ObjectSpec::builtin("ball").unwrap()).unwrap();
        let mut data = scene.start_data();
        let light = std::sync::Arc::new(weightless(scene.model()));
        data.try_swap_model(light).expect("same layout");
        let body = scene.handles().object.as_ref().unwrap().body.0;
        let z0 = data.xpos()[body][2];
        for _ in 0..250 {
            data.step();
        }
        assert!((data.xpos()[body][2] - z0).abs() < 1e-9);
        assert_eq!(data.ncon(), 0, "the table no longer touches the ball");
    }
}
