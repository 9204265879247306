//! `mjcf:PATH` objects: one body of a user's MJCF file, read by MuJoCo itself
//! and turned into our own [`Part`]s, mass and friction.
//!
//! MuJoCo parses and compiles the file on its own (from the file, so relative
//! mesh paths, `meshdir` and `<include>` resolve against its folder). The file
//! must hold exactly one body under the world body, with no joint other than
//! one free joint (dexgrasp adds its own); bodies nested inside it without
//! joints are rigidly part of it (robosuite's layout). Every collision geom of
//! the subtree (`contype` or `conaffinity` non-zero) becomes one part, at most
//! [`MAX_PARTS`]; visual geoms and the rest of the file are ignored. With one
//! collision geom, the geom's frame becomes the object's frame (a mesh put back
//! in the frame it had in the file, centred on its bounding box, as `mesh:PATH`
//! does); with several, the body's frame does and each part keeps its compiled
//! pose in it. The rest of the pipeline sees ordinary parts, so exports stay
//! self-contained.

use std::path::Path;

use mujoco_rs::prelude::{MjModel, MjSpec, MjtGeomBase, MjtJoint, MjtObjBase};

use super::MAX_PARTS;
use super::mesh::TriangleMesh;
use super::object::{Part, Shape};
use super::{SceneError, logging, one_line};

/// What an `mjcf:PATH` file says about its object.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MjcfObject {
    /// The collision geoms, in the object frame.
    pub parts: Vec<Part>,
    /// The subtree's compiled mass \[kg\] (all its geoms, or its `<inertial>`s).
    pub mass: f64,
    /// The first collision geom's sliding friction coefficient.
    pub friction: f64,
}

/// Reads the object of the MJCF file at `path`.
pub(crate) fn read(path: &Path) -> Result<MjcfObject, SceneError> {
    // MuJoCo reads the file itself, without a limit: only regular files of at most
    // MAX_MODEL_BYTES, includes and all, go to it.
    let path = &super::model_file::checked_model_file(path, "model file")?;
    logging::route_mujoco_messages();
    let model_error = |e: &dyn std::fmt::Display| {
        SceneError::Model(format!("{}: {}", path.display(), one_line(&e.to_string())))
    };
    let mut spec = MjSpec::from_xml(path).map_err(|e| model_error(&e))?;
    let model = spec.compile().map_err(|e| model_error(&e))?;
    object_of(&model)
        .map_err(|why| SceneError::BadObject(format!("mjcf {}: {why}", path.display())))
}

/// The one body's object, or why the model is not one object.
fn object_of(model: &MjModel) -> Result<MjcfObject, String> {
    let body = the_body(model)?;
    let name = body_name(model, body);
    let subtree = subtree(model, body);
    for &b in &subtree {
        check_joints(model, b, b == body)
            .map_err(|why| format!("{} {why}", body_name(model, b)))?;
    }
    let geoms = collision_geoms(model, &subtree).map_err(|why| format!("{name} {why}"))?;
    let parts = match geoms[..] {
        [geom] => vec![Part::centred(shape_of(model, geom, true)?)],
        _ => posed_parts(model, body, &geoms)?,
    };
    let mass = model.body_subtreemass()[body];
    if !(mass.is_finite() && mass > 0.0) {
        return Err(format!(
            "{name} has mass {mass} kg; give its geoms a mass or density, or pass --mass"
        ));
    }
    Ok(MjcfObject {
        parts,
        mass,
        friction: model.geom_friction()[geoms[0]][0],
    })
}

/// `body` and every body nested in it.
fn subtree(model: &MjModel, body: usize) -> Vec<usize> {
    let parents = model.body_parentid();
    let mut bodies = vec![body];
    for (b, &parent) in parents.iter().enumerate().skip(body + 1) {
        if bodies.contains(&(parent as usize)) {
            bodies.push(b);
        }
    }
    bodies
}

/// The geoms as parts posed in `body`'s frame, from the compiled model at its
/// reference configuration: R_bᵀ(x_g − x_b) and R_bᵀR_g.
fn posed_parts(model: &MjModel, body: usize, geoms: &[usize]) -> Result<Vec<Part>, String> {
    let mut data = mujoco_rs::prelude::MjData::new(model);
    data.forward();
    let frame = |x: [f64; 3], m: &[f64; 9]| {
        let r = crate::math::rotation_from_xmat(m);
        (
            nalgebra::Vector3::from(x),
            nalgebra::UnitQuaternion::from_rotation_matrix(&r),
        )
    };
    let (xb, rb) = frame(data.xpos()[body], &data.xmat()[body]);
    geoms
        .iter()
        .map(|&g| {
            let (xg, rg) = frame(data.geom_xpos()[g], &data.geom_xmat()[g]);
            Ok(Part {
                shape: shape_of(model, g, false)?,
                position: (rb.inverse() * (xg - xb)).into(),
                quaternion: crate::math::wxyz(&(rb.inverse() * rg)),
            })
        })
        .collect()
}

/// "body `NAME`", or "the body" when it has no name.
fn body_name(model: &MjModel, body: usize) -> String {
    model
        .id_to_name(MjtObjBase::mjOBJ_BODY, body)
        .map_or_else(|| "the body".to_string(), |n| format!("body `{n}`"))
}

/// The id of the only body under the world body.
fn the_body(model: &MjModel) -> Result<usize, String> {
    let nbody = model.ffi().nbody as usize;
    let parents = model.body_parentid();
    let top: Vec<usize> = (1..nbody).filter(|&b| parents[b] == 0).collect();
    match top[..] {
        [] => Err("holds no body; put the object's geom in one <body> under <worldbody>".into()),
        [body] => Ok(body),
        _ => Err(format!(
            "holds {} bodies under <worldbody>; an mjcf object file holds exactly one",
            top.len()
        )),
    }
}

/// Accepts no joint, or one free joint on the top body.
fn check_joints(model: &MjModel, body: usize, top: bool) -> Result<(), String> {
    let (adr, num) = (
        model.body_jntadr()[body].max(0) as usize,
        model.body_jntnum()[body] as usize,
    );
    let types = &model.jnt_type()[adr..adr + num];
    match types {
        [] => Ok(()),
        [MjtJoint::mjJNT_FREE] if top => Ok(()),
        _ => Err(format!(
            "has {} joint(s) ({}); an object may have at most one free joint (dexgrasp adds its own)",
            num,
            types
                .iter()
                .map(|t| joint_kind(*t))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

fn joint_kind(t: MjtJoint) -> &'static str {
    match t {
        MjtJoint::mjJNT_FREE => "free",
        MjtJoint::mjJNT_BALL => "ball",
        MjtJoint::mjJNT_SLIDE => "slide",
        MjtJoint::mjJNT_HINGE => "hinge",
    }
}

/// The collision geoms of the bodies, at least one and at most [`MAX_PARTS`].
fn collision_geoms(model: &MjModel, bodies: &[usize]) -> Result<Vec<usize>, String> {
    let geom_body = model.geom_bodyid();
    let all: Vec<usize> = (0..model.ffi().ngeom as usize)
        .filter(|&g| bodies.contains(&(geom_body[g] as usize)))
        .collect();
    let collides: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&g| model.geom_contype()[g] != 0 || model.geom_conaffinity()[g] != 0)
        .collect();
    match collides.len() {
        0 => Err(format!(
            "has no collision geom (of its {} geom(s), none has contype or conaffinity set)",
            all.len()
        )),
        n if n > MAX_PARTS => Err(format!(
            "has {n} collision geoms, more than {MAX_PARTS} (mark purely visual geoms contype=\"0\" conaffinity=\"0\")"
        )),
        _ => Ok(collides),
    }
}

/// The geom as our [`Shape`]: in its frame as in the file, a mesh centred
/// (`as_written`), or in its compiled frame (a mesh's inertial frame).
fn shape_of(model: &MjModel, geom: usize, as_written: bool) -> Result<Shape, String> {
    let s = model.geom_size()[geom];
    Ok(match model.geom_type()[geom] {
        MjtGeomBase::mjGEOM_SPHERE => Shape::Sphere { radius: s[0] },
        MjtGeomBase::mjGEOM_BOX => Shape::Box { half_extents: s },
        MjtGeomBase::mjGEOM_CYLINDER => Shape::Cylinder {
            radius: s[0],
            half_height: s[1],
        },
        MjtGeomBase::mjGEOM_CAPSULE => Shape::Capsule {
            radius: s[0],
            half_length: s[1],
        },
        MjtGeomBase::mjGEOM_ELLIPSOID => Shape::Ellipsoid { radii: s },
        MjtGeomBase::mjGEOM_MESH => {
            let mesh = mesh_of(model, model.geom_dataid()[geom], as_written)?;
            Shape::Mesh {
                vertices: mesh.vertices,
                faces: mesh.faces,
            }
        }
        other => {
            return Err(format!(
                "its collision geom is a {}, which cannot be grasped; use a sphere, box, \
                 cylinder, capsule, ellipsoid or mesh",
                geom_kind(other)
            ));
        }
    })
}

fn geom_kind(t: MjtGeomBase) -> &'static str {
    match t {
        MjtGeomBase::mjGEOM_PLANE => "plane",
        MjtGeomBase::mjGEOM_HFIELD => "height field",
        MjtGeomBase::mjGEOM_SDF => "signed-distance field",
        _ => "geom of a type dexgrasp does not know",
    }
}

/// The compiled mesh `id`: back in the frame its geom had in the file and
/// centred (`as_written`), or as compiled.
///
/// MuJoCo stores a mesh's vertices in the mesh's inertial frame and records the
/// change as `mesh_pos`, `mesh_quat`: a vertex `v` of the file (scaled) is
/// `mesh_pos + mesh_quat · v_compiled`.
fn mesh_of(model: &MjModel, id: i32, as_written: bool) -> Result<TriangleMesh, String> {
    let id = usize::try_from(id).map_err(|_| "its mesh geom has no mesh".to_string())?;
    let (vadr, vnum) = (
        model.mesh_vertadr()[id] as usize,
        model.mesh_vertnum()[id] as usize,
    );
    let (fadr, fnum) = (
        model.mesh_faceadr()[id] as usize,
        model.mesh_facenum()[id] as usize,
    );
    let (p, q) = match as_written {
        true => (
            model.mesh_pos()[id],
            crate::math::unit_quaternion(model.mesh_quat()[id])
                .ok_or_else(|| "its mesh has a degenerate frame".to_string())?,
        ),
        false => ([0.0; 3], nalgebra::UnitQuaternion::identity()),
    };
    let vertices = model.mesh_vert()[vadr..vadr + vnum]
        .iter()
        .map(|v| {
            let local = q * nalgebra::Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64);
            [p[0] + local.x, p[1] + local.y, p[2] + local.z]
        })
        .collect();
    let faces = model.mesh_face()[fadr..fadr + fnum]
        .iter()
        .map(|f| f.map(|i| i.max(0) as usize))
        .collect();
    let mesh = TriangleMesh { vertices, faces }
        .checked()
        .map_err(|why| format!("its mesh {why}"))?;
    Ok(if as_written { mesh.centred() } else { mesh })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder of its own for one test, removed when dropped.
    struct TempDir(std::path::PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir =
                std::env::temp_dir().join(format!("dexgrasp-mjcf-{name}-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            Self(dir)
        }

        /// Writes `asset` and `worldbody` (the insides of those elements) as `NAME.xml`.
        fn mjcf(&self, name: &str, asset: &str, worldbody: &str) -> std::path::PathBuf {
            let path = self.0.join(format!("{name}.xml"));
            std::fs::write(
                &path,
                format!(
                    "<mujoco><asset>{asset}</asset><worldbody>{worldbody}</worldbody></mujoco>"
                ),
            )
            .unwrap();
            path
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            std::fs::remove_dir_all(&self.0).ok();
        }
    }

    fn error(path: &Path) -> String {
        let e = read(path).unwrap_err().to_string();
        assert!(!e.contains('\n'), "one line: {e}");
        assert!(
            e.contains(&path.display().to_string()),
            "names the file: {e}"
        );
        e
    }

    #[test]
    fn a_sphere_keeps_its_radius_mass_and_friction() {
        let dir = TempDir::new("sphere");
        let path = dir.mjcf(
            "sphere",
            "",
            r#"<body name="ball" pos="0 0 1"><freejoint/><geom type="sphere" size="0.045" mass="0.2" friction="0.7"/></body>"#,
        );
        let o = read(&path).unwrap();
        assert_eq!(o.parts[0].shape, Shape::Sphere { radius: 0.045 });
        assert!((o.mass - 0.2).abs() < 1e-12);
        assert!((o.friction - 0.7).abs() < 1e-12);
    }

    #[test]
    fn a_box_with_a_visual_geom_maps_by_size() {
        let dir = TempDir::new("box");
        let path = dir.mjcf(
            "box",
            "",
            r#"<body><geom type="box" size="0.03 0.04 0.05" density="500"/>
               <geom type="sphere" size="0.01" pos="0 0 0.06" contype="0" conaffinity="0" mass="0"/></body>"#,
        );
        let o = read(&path).unwrap();
        assert_eq!(
            o.parts[0].shape,
            Shape::Box {
                half_extents: [0.03, 0.04, 0.05]
            }
        );
        // Mass from density: 500 kg/m³ × 0.06 × 0.08 × 0.1 m³.
        assert!(
            (o.mass - 500.0 * 0.06 * 0.08 * 0.1).abs() < 1e-9,
            "{}",
            o.mass
        );
        assert!((o.friction - 1.0).abs() < 1e-12, "MuJoCo's default");
    }

    #[test]
    fn fromto_capsules_and_cylinders_map_to_our_sizes() {
        let dir = TempDir::new("capsule");
        let path = dir.mjcf(
            "capsule",
            "",
            r#"<body><geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.02"/></body>"#,
        );
        let o = read(&path).unwrap();
        let Shape::Capsule {
            radius,
            half_length,
        } = o.parts[0].shape
        else {
            panic!("{:?}", o.parts)
        };
        assert!((radius - 0.02).abs() < 1e-12 && (half_length - 0.05).abs() < 1e-12);
        let path = dir.mjcf(
            "cylinder",
            "",
            r#"<body><geom type="cylinder" size="0.03 0.06"/></body>"#,
        );
        assert_eq!(
            read(&path).unwrap().parts[0].shape,
            Shape::Cylinder {
                radius: 0.03,
                half_height: 0.06
            }
        );
    }

    /// A box-shaped mesh 0.12 × 0.06 × 0.04 m, off-centre and scaled by 2 along x.
    const MESH: &str = r#"<mesh name="slab" scale="2 1 1" vertex="0.1 0.2 0.3  0.16 0.2 0.3  0.1 0.26 0.3  0.16 0.26 0.3  0.1 0.2 0.34  0.16 0.2 0.34  0.1 0.26 0.34  0.16 0.26 0.34"/>"#;

    #[test]
    fn a_mesh_geom_becomes_our_mesh_in_the_files_frame() {
        let dir = TempDir::new("mesh");
        let path = dir.mjcf(
            "mesh",
            MESH,
            r#"<body><geom type="mesh" mesh="slab" mass="0.3"/></body>"#,
        );
        let o = read(&path).unwrap();
        let Shape::Mesh { vertices, faces } = &o.parts[0].shape else {
            panic!("{:?}", o.parts)
        };
        assert_eq!(vertices.len(), 8);
        assert!(!faces.is_empty() && faces.iter().flatten().all(|&i| i < 8));
        // Centred, and the long side stays along x as written (MuJoCo's inertial
        // frame would put the axes in another order).
        for v in vertices {
            let want = [0.06, 0.03, 0.02];
            for k in 0..3 {
                assert!((v[k].abs() - want[k]).abs() < 1e-6, "{v:?}");
            }
        }
        assert!((o.mass - 0.3).abs() < 1e-9);
        assert!((o.parts[0].shape.support([0.0, 0.0, -1.0]) - 0.02).abs() < 1e-6);
    }

    #[test]
    fn a_mesh_file_resolves_against_the_mjcf_folder() {
        let tmp = TempDir::new("relative");
        let dir = &tmp.0;
        std::fs::create_dir_all(dir.join("parts")).unwrap();
        std::fs::write(
            dir.join("parts/tetra.obj"),
            "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        )
        .unwrap();
        let path = dir.join("tetra.xml");
        std::fs::write(
            &path,
            r#"<mujoco><compiler meshdir="parts"/><asset><mesh file="tetra.obj"/></asset>
               <worldbody><body><geom type="mesh" mesh="tetra"/></body></worldbody></mujoco>"#,
        )
        .unwrap();
        let o = read(&path).unwrap();
        let Shape::Mesh { vertices, .. } = &o.parts[0].shape else {
            panic!("{:?}", o.parts)
        };
        assert_eq!(vertices.len(), 4);
        // A tetrahedron's bounding box is 0.05 m a side, centred.
        assert!((o.parts[0].shape.support([0.0, 0.0, -1.0]) - 0.025).abs() < 1e-6);
    }

    #[test]
    fn several_geoms_and_nested_bodies_are_parts_posed_in_the_body() {
        let dir = TempDir::new("parts");
        let path = dir.mjcf(
            "dumbbell",
            "",
            r#"<body name="dumbbell" pos="1 2 3" euler="0 0 90"><freejoint/>
                 <geom type="capsule" size="0.01 0.05" euler="0 90 0" mass="0.05"/>
                 <body name="end" pos="0.06 0 0"><geom type="sphere" size="0.03" mass="0.1"/></body>
                 <geom type="sphere" size="0.03" pos="-0.06 0 0" mass="0.1" friction="0.5"/>
                 <geom type="sphere" size="0.02" pos="0 0.2 0" contype="0" conaffinity="0" mass="0"/>
               </body>"#,
        );
        let o = read(&path).unwrap();
        assert_eq!(o.parts.len(), 3, "{:?}", o.parts);
        assert!((o.mass - 0.25).abs() < 1e-9 && (o.friction - 1.0).abs() < 1e-12);
        // In the body's frame, whatever the body's pose in the file.
        let ends: Vec<f64> = o.parts[1..].iter().map(|p| p.position[0]).collect();
        assert!(
            ends.iter().all(|x| (x.abs() - 0.06).abs() < 1e-9),
            "{ends:?}"
        );
        // The capsule lies along the body's x axis: 0.05 + 0.01 out along x.
        assert!((o.parts[0].support([1.0, 0.0, 0.0]) - 0.06).abs() < 1e-9);
        let spec = crate::scene::ObjectSpec::parse(&format!("mjcf:{}", path.display())).unwrap();
        assert_eq!(spec.parts.len(), 3);
        assert!((spec.support([1.0, 0.0, 0.0]) - 0.09).abs() < 1e-9);
        let xml = spec.body_mjcf().unwrap();
        assert!(xml.contains(r#"name="object_2""#), "{xml}");
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let missing = std::path::PathBuf::from("/nonexistent/object.xml");
        assert!(error(&missing).contains("No such file"));
        let dir = TempDir::new("bad");
        assert!(error(&dir.0).contains("is a folder"));
        let broken = dir.0.join("broken.xml");
        std::fs::write(&broken, "<mujoco><worldbody><body>").unwrap();
        assert!(error(&broken).starts_with("model:"));
        let cases = [
            ("empty", "", "holds no body"),
            (
                "two",
                r#"<body><geom size="0.05"/></body><body><geom size="0.05"/></body>"#,
                "holds 2 bodies",
            ),
            (
                "nested_joint",
                r#"<body><geom size="0.05"/><body name="lid"><joint type="hinge"/><geom size="0.01"/></body></body>"#,
                "body `lid` has 1 joint(s) (hinge)",
            ),
            (
                "visual_only",
                r#"<body><geom size="0.05" contype="0" conaffinity="0"/></body>"#,
                "no collision geom",
            ),
            (
                "plane",
                r#"<body><geom type="plane" size="1 1 0.1" mass="1"/></body>"#,
                "is a plane",
            ),
            (
                "hinge",
                r#"<body><joint type="hinge"/><geom size="0.05"/></body>"#,
                "hinge",
            ),
        ];
        for (name, worldbody, needle) in cases {
            let path = dir.mjcf(name, "", worldbody);
            let e = error(&path);
            assert!(e.contains(needle), "{name}: {e}");
        }
    }
}
