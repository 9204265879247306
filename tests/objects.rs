//! Real objects: several convex parts, non-convex meshes by decomposition, the
//! check against contacts off the real surface, and flat objects.

use std::sync::Arc;

use dexgrasp::experiments::{GraspOptions, run_grasp};
use dexgrasp::scene::{ObjectSpec, Part, Scene, Shape};
use dexgrasp::validate::{Failure, ValidationSettings};

fn validated() -> GraspOptions {
    GraspOptions {
        validation: Some(ValidationSettings::default()),
        ..GraspOptions::default()
    }
}

/// A validated grasp of the scene's object, which must hold.
fn held(scene: &Scene) -> dexgrasp::experiments::GraspRun {
    let run = run_grasp(scene, &validated(), None).unwrap();
    let failure = run.validation.as_ref().map(|v| &v.failure);
    assert!(run.success, "{:?} {failure:?}", run.synthesis.reason);
    run
}

/// The object turned by `yaw` about the vertical, resting where it was.
fn turned(object: &ObjectSpec, yaw: f64) -> ObjectSpec {
    let turn = [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()];
    let centre = object.world_position();
    object.clone().with_pose(centre, Some(turn)).unwrap()
}

/// A body of three collision geoms, one in a nested body, is grasped and lifted
/// as one rigid object, and its record's export holds every part.
#[test]
fn an_mjcf_body_of_several_geoms_is_one_object() {
    let dir = std::env::temp_dir().join(format!("dexgrasp-objects-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dumbbell.xml");
    std::fs::write(
        &path,
        r#"<mujoco><worldbody><body name="dumbbell">
             <geom type="capsule" size="0.015 0.04" euler="0 90 0" mass="0.03"/>
             <body pos="0.05 0 0"><geom type="sphere" size="0.03" mass="0.05"/></body>
             <geom type="sphere" size="0.03" pos="-0.05 0 0" mass="0.05"/>
           </body></worldbody></mujoco>"#,
    )
    .unwrap();
    let object = ObjectSpec::parse(&format!("mjcf:{}", path.display())).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(object.parts.len(), 3);
    let scene = Scene::build(&object).unwrap();
    assert_eq!(scene.handles().object.as_ref().unwrap().geoms.len(), 3);
    held(&scene);
}

/// The old way, the L-bracket as the one convex hull MuJoCo would make of it:
/// fingers may rest on the hull's slanted face, over the empty inside of the
/// L. The checks see it: some of these grasps are turned down for it (3 of 8
/// at this commit), and no grasp that passes touches the hull more than 2 mm
/// off the bracket.
#[test]
fn contacts_on_a_hull_over_empty_space_are_caught() {
    let bracket = ObjectSpec::parse("bracket").unwrap();
    let surface = bracket
        .surface
        .clone()
        .expect("a mesh object keeps its surface");
    let hull = surface.mesh().convex_hull().unwrap();
    let mut lump = bracket.clone();
    lump.parts = vec![Part::centred(Shape::Mesh {
        vertices: hull.vertices,
        faces: hull.faces,
    })];
    let mut caught = 0;
    for k in 0..8 {
        let scene = Scene::build(&turned(&lump, k as f64 * 0.8)).unwrap();
        let run = run_grasp(&scene, &validated(), None).unwrap();
        let off_in_synthesis = run
            .synthesis
            .reason
            .as_deref()
            .is_some_and(|r| r.contains("off the object's real surface"));
        let validation = run.validation.as_ref();
        let off_in_physics = validation
            .and_then(|v| v.failure.as_ref())
            .is_some_and(|f| matches!(f, Failure::OffSurface { .. }));
        caught += usize::from(off_in_synthesis || off_in_physics);
        if run.success {
            let check = validation.and_then(|v| v.lift.as_ref()?.surface.clone());
            let check = check.expect("a mesh object's validation checks the surface");
            assert!(check.max_distance <= 0.002, "trial {k}: {check:?}");
        }
    }
    assert!(caught >= 1, "no hull contact over empty space was caught");
    // The object really is the surface's, and the surface is shared, not copied.
    assert!(Arc::ptr_eq(&surface, bracket.surface.as_ref().unwrap()));
}

/// The decomposed mug: every part convex and close to the mug, and grasps that
/// pass rest on the real surface.
#[test]
fn a_decomposed_mug_is_grasped_on_its_real_surface() {
    let mug = ObjectSpec::parse("mug").unwrap();
    let report = mug.decomposition.clone().unwrap();
    assert!(
        report.parts >= 2 && report.parts == mug.parts.len(),
        "{report:?}"
    );
    assert!(report.convexity.is_some_and(|c| c < 0.9), "{report:?}");
    let mut lifted = 0;
    for k in 0..4 {
        let scene = Scene::build(&turned(&mug, k as f64 * 1.5)).unwrap();
        let run = run_grasp(&scene, &validated(), None).unwrap();
        let check = run
            .validation
            .as_ref()
            .and_then(|v| v.lift.as_ref()?.surface.clone());
        if let (Some(check), true) = (check, run.success) {
            lifted += 1;
            assert!(check.max_distance <= 0.002, "{check:?}");
        }
    }
    assert!(lifted >= 2, "{lifted} of 4 lifted");
}

/// A 3 cm slab lying on the table: the hand opens only as far as the table lets
/// it, and lifts it.
#[test]
fn a_flat_slab_is_lifted_from_a_less_open_hand() {
    let scene = Scene::build(&ObjectSpec::parse("slab").unwrap()).unwrap();
    let run = held(&scene);
    assert!(run.synthesis.opening < 1.0, "{}", run.synthesis.opening);
}

/// An object that rocks as placed (our banana lies on its curve) is let settle,
/// and the grasp's scene has it where it came to rest; the ball rests as placed.
#[test]
fn objects_settle_before_the_grasp() {
    use dexgrasp::experiments::resting;
    use dexgrasp::validate::settled_object;
    let ball = Scene::build(&ObjectSpec::parse("ball").unwrap()).unwrap();
    assert!(settled_object(&ball).unwrap().is_none());
    let banana = ObjectSpec::parse("banana").unwrap();
    let placed = banana.world_position();
    let settled = settled_object(&Scene::build(&banana).unwrap())
        .unwrap()
        .unwrap();
    let p = settled.world_position();
    let moved = (0..3)
        .map(|k| (p[k] - placed[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(moved >= 0.0005, "{moved}");
    let scene = resting(Scene::build(&banana).unwrap()).unwrap();
    assert_eq!(scene.object().unwrap().world_position(), p);
    // Settled once, it stays.
    assert!(settled_object(&scene).unwrap().is_none());
}
