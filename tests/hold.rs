//! Physics: the servos hold the start posture and the object stays on the table.

use dexgrasp::scene::{BUILTIN_OBJECTS, ObjectSpec, Scene, TABLE_TOP_Z};
use dexgrasp::validate::hold_start;

#[test]
fn servos_hold_the_start_posture_for_two_seconds() {
    for name in BUILTIN_OBJECTS {
        let scene = Scene::build(&ObjectSpec::builtin(name).unwrap()).unwrap();
        let hold = hold_start(&scene, 2.0).expect("stable simulation");
        assert!((hold.seconds - 2.0).abs() < 1e-9);
        assert!(
            hold.palm_drift_max < 0.005,
            "{name}: palm drifted {} m",
            hold.palm_drift_max
        );
        assert!(
            hold.object_displacement < 0.005,
            "{name}: object moved {} m",
            hold.object_displacement
        );
        let half = scene.object().unwrap().resting_half_height();
        let height = hold.object_height_above_table.unwrap();
        assert!(
            (height - half).abs() < 0.002,
            "{name}: centre {height} m above the table top {TABLE_TOP_Z}"
        );
    }
}

#[test]
fn an_object_dropped_from_above_falls_onto_the_table() {
    let ball = ObjectSpec::builtin("ball")
        .unwrap()
        .with_pose([1.0, -0.2, 1.05], None)
        .unwrap();
    let scene = Scene::build(&ball).unwrap();
    let hold = hold_start(&scene, 1.0).unwrap();
    // It must fall 0.10 m and then rest: a test that the hold measures real physics.
    assert!(
        (hold.object_displacement - 0.10).abs() < 0.005,
        "moved {}",
        hold.object_displacement
    );
}
