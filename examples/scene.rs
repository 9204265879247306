//! Compose a scene: the Sawyer arm with the Allegro hand, a table, the
//! container and an object of your choosing; print what it holds and export it
//! as one self-contained MJCF file that stock MuJoCo loads.
//!
//! `cargo run --release --example scene`

use dexgrasp::scene::{ObjectSpec, Scene};

fn main() -> anyhow::Result<()> {
    // Any object spec the command line takes: here a cylinder 3 cm in radius
    // and 12 cm tall, 0.2 kg, with its default pose (resting on the table).
    let object = ObjectSpec::parse("cylinder:r=0.03,h=0.12")?.with_mass(0.2)?;
    let scene = Scene::build(&object)?;

    // Named handles: typed ids of the sites, joints and bodies the library uses.
    let handles = scene.handles();
    let model = scene.model().ffi();
    println!(
        "scene: {} arm joints, {} hand joints, nq {}, {} geoms",
        handles.arm_joints.len(),
        handles.hand_joints.len(),
        model.nq,
        model.ngeom
    );
    let data = scene.start_data(); // the start state: keyframe `start`
    let palm = data.site_xpos()[handles.palm.0];
    println!(
        "palm site at ({:.3}, {:.3}, {:.3}) m",
        palm[0], palm[1], palm[2]
    );
    if let Some(o) = &handles.object {
        let p = data.xpos()[o.body.0];
        println!("object at ({:.3}, {:.3}, {:.3}) m", p[0], p[1], p[2]);
    }
    println!("container: {}", scene.container().is_some());
    println!("cameras: {}", scene.camera_names().join(", "));

    // The whole model as one MJCF file, with the start keyframe.
    let path = std::env::temp_dir().join("dexgrasp_example_scene.xml");
    scene.export(&path)?;
    println!("exported {}", path.display());
    Ok(())
}
