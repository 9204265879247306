//! Grasp records exported as DexGraspBench's input, so that its evaluator runs our
//! grasps unchanged, with our hand model and the objects beside them.
//!
//! [`export_dexgraspbench`] writes into a folder:
//!
//! - `<name>.npy` per record (`<name>` the record's file name without
//!   `.grasp.json`): a pickled dict ([`super::npy`]) with `obj_path` (the object's
//!   folder, absolute), `obj_scale` (1.0), `obj_pose` (7: x, y, z, qw, qx, qy, qz) and
//!   `pregrasp_qpos`, `grasp_qpos`, `squeeze_qpos` (each 7 + n: the hand root body's
//!   pose, then the hand's joints in the hand model's order, which is the record's
//!   `joints.hand`), all float64.
//! - `objects/<object>/`: the object in the folder layout DexGraspBench reads
//!   (MeshProcess's): `urdf/meshes/convex_piece_NNN.obj` (one per convex part,
//!   [`Part::triangle_mesh`](crate::scene::Part::triangle_mesh), object frame), the
//!   surface as `mesh/simplified.obj` (for its pictures), and
//!   `info/simplified.json` with `scale` 1, `density` 1 and `mass` the mesh's volume
//!   \[m³\] (DexGraspBench divides the two to find the volume, then sets the density
//!   that makes its own test mass).
//! - `hand/<model>.xml`: the records' hand model ([`FloatingHand`]; our Allegro's
//!   `allegro_right.xml`, root body `palm`), its root at the origin, so that the free
//!   joint DexGraspBench adds places it at the vectors' root pose;
//!   `hand/dexgrasp_<hand>.yaml`: a DexGraspBench hand config for it. One hand per
//!   export.
//! - `manifest.json`: the grasps, the objects, the hand model and the joint order.
//!
//! Poses are those of the record's world frame moved down by the table height
//! ([`FRAME_OFFSET`]): the table top is at z = 0, where DexGraspBench's tabletop
//! test puts its floor; its force-closure test has no floor and no gravity, and a
//! common translation changes nothing in it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::npy::{PyValue, dict_npy};
use super::{GraspRecord, Outcome, RecordError};
use crate::files::FileError;
use crate::scene::{FloatingHand, Kinematics, Scene, SceneError, SceneSource, TABLE_TOP_Z};

/// The `format` field of the manifest.
pub const MANIFEST_FORMAT: &str = "dexgrasp-dexgraspbench-export";
/// The manifest version this build writes (2: the hand's files are named after
/// it, any hand of ours or a model file; 1 was the Allegro's only).
pub const MANIFEST_VERSION: u32 = 2;
/// Added to every exported position \[m\]: the record's world frame moved down so
/// that the table top (world z = [`TABLE_TOP_Z`]) is at z = 0.
pub const FRAME_OFFSET: [f64; 3] = [0.0, 0.0, -TABLE_TOP_Z];
/// The hand model's file, relative to the export folder: `hand/<model>.xml`.
pub fn hand_model_file(hand: &FloatingHand) -> String {
    format!("hand/{}.xml", hand.model)
}

/// The DexGraspBench hand config's file for the hand named `name` (config group
/// `hand`, option `dexgrasp_<name>`), relative to the export folder.
pub fn hand_config_file(name: &str) -> String {
    format!("hand/dexgrasp_{name}.yaml")
}

/// What can go wrong in an export.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Reading a record failed.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// Writing a file failed.
    #[error(transparent)]
    File(#[from] FileError),
    /// The hand model or a record's scene could not be built.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A record this export cannot carry.
    #[error("{path}: {reason}")]
    Unsupported {
        /// The record's file.
        path: String,
        /// Why, one line.
        reason: String,
    },
}

/// The manifest (`manifest.json`) of an export; paths relative to its folder
/// unless said otherwise.
#[derive(Debug, Clone, Serialize)]
pub struct Manifest {
    /// Always [`MANIFEST_FORMAT`].
    pub format: String,
    /// [`MANIFEST_VERSION`].
    pub version: u32,
    /// The program that wrote it.
    pub created_by: String,
    /// [`FRAME_OFFSET`]: exported position = record position + this \[m\].
    pub frame_offset: [f64; 3],
    /// The hand.
    pub hand: HandEntry,
    /// The objects, each written once.
    pub objects: Vec<ObjectEntry>,
    /// The grasps, in the order given.
    pub grasps: Vec<GraspEntry>,
}

/// The exported hand.
#[derive(Debug, Clone, Serialize)]
pub struct HandEntry {
    /// The MJCF file ([`hand_model_file`]).
    pub model: String,
    /// The DexGraspBench hand config ([`hand_config_file`]).
    pub config: String,
    /// The root body, placed by the first 7 numbers of every vector.
    pub root_body: String,
    /// The joints of the other numbers, in order.
    pub joints: Vec<String>,
    /// The palm site.
    pub palm_site: String,
    /// The fingertip sites.
    pub fingertip_sites: Vec<String>,
}

/// One exported object.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectEntry {
    /// Its folder's name under `objects/`.
    pub name: String,
    /// The record's object spec.
    pub spec: String,
    /// The record's scale of the spec's shape (the mesh is written scaled).
    pub scale: f64,
    /// The folder (`obj_path`, relative here; absolute in the `.npy` files).
    pub path: String,
    /// The convex piece DexGraspBench collides with.
    pub mesh: String,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// The mesh's volume \[m³\].
    pub volume: f64,
}

/// One exported grasp.
#[derive(Debug, Clone, Serialize)]
pub struct GraspEntry {
    /// The name of its `.npy` file, without the extension.
    pub name: String,
    /// The `.npy` file.
    pub file: String,
    /// The record it came from (absolute path).
    pub record: String,
    /// The object's name (see [`ObjectEntry::name`]).
    pub object: String,
    /// The object's mass in the record \[kg\] (DexGraspBench sets its own).
    pub mass: f64,
    /// The object's friction in the record (DexGraspBench sets its own).
    pub friction: f64,
    /// The recorded validation's verdict (`null` when it was not validated).
    pub success: Option<bool>,
    /// `obj_pose`, exported frame.
    pub obj_pose: [f64; 7],
    /// The palm site's pose at the grasp, exported frame.
    pub palm_pose: [f64; 7],
    /// The fingertip sites' positions at the grasp, exported frame, by site \[m\]:
    /// where the record's synthesis put them (its `qpos` in its scene).
    pub fingertips: BTreeMap<String, [f64; 3]>,
}

/// Reads the records `paths` (files, or folders whose `*.grasp.json` files are
/// taken in name order) and exports them into `dir` (created if needed); see the
/// module docs. Returns the manifest it wrote.
pub fn export_dexgraspbench(paths: &[PathBuf], dir: &Path) -> Result<Manifest, ExportError> {
    let mut records = Vec::new();
    for path in paths {
        for file in record_files(path)? {
            let record = GraspRecord::read(&file)?;
            records.push((file, record));
        }
    }
    export_records(&records, dir)
}

/// The record files a command-line argument names.
fn record_files(path: &Path) -> Result<Vec<PathBuf>, ExportError> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let io = |e: std::io::Error| FileError::Io {
        path: path.display().to_string(),
        source: e,
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(path).map_err(io)? {
        let file = entry.map_err(io)?.path();
        let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.ends_with(".grasp.json") && file.is_file() {
            files.push(file);
        }
    }
    if files.is_empty() {
        return Err(ExportError::Unsupported {
            path: path.display().to_string(),
            reason: "a folder without grasp records (*.grasp.json)".into(),
        });
    }
    files.sort();
    Ok(files)
}

/// [`export_dexgraspbench`] of records already read, each with its file.
pub fn export_records(
    records: &[(PathBuf, GraspRecord)],
    dir: &Path,
) -> Result<Manifest, ExportError> {
    let described = match records.first() {
        Some((_, record)) => record.hand()?,
        None => crate::scene::Hand::allegro()?,
    };
    for (path, record) in records {
        let other = record.hand()?;
        if other.hash() != described.hash() {
            return Err(ExportError::Unsupported {
                path: path.display().to_string(),
                reason: format!(
                    "its hand `{}` is not the first record's `{}`: export one hand at a time",
                    other.name(),
                    described.name()
                ),
            });
        }
    }
    let hand = FloatingHand::of(&described)?;
    let (model_file, config_file) = (hand_model_file(&hand), hand_config_file(described.name()));
    let folder = |p: &Path| {
        crate::files::create_folder(p).map_err(|e| FileError::Io {
            path: p.display().to_string(),
            source: e,
        })
    };
    folder(dir)?;
    let root = std::fs::canonicalize(dir).map_err(|e| FileError::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    // Every file, relative to `root`, written only once every record has passed.
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut write = |relative: &str, bytes: &[u8]| files.push((relative.into(), bytes.to_vec()));
    write(&model_file, hand.mjcf.as_bytes());
    write(
        &config_file,
        hand_config(&hand, described.name(), &root.join(&model_file)).as_bytes(),
    );

    let mut objects: Vec<ObjectEntry> = Vec::new();
    let mut scenes: BTreeMap<String, Scene> = BTreeMap::new();
    let mut grasps: Vec<GraspEntry> = Vec::new();
    for (path, record) in records {
        let unsupported = |reason: String| ExportError::Unsupported {
            path: path.display().to_string(),
            reason,
        };
        let object = match (&record.scene, &record.object) {
            (SceneSource::Composed { .. }, Some(object)) => object,
            _ => {
                return Err(unsupported(
                    "only records of composed scenes (our arm, hand and object) can be exported, not of a loaded MJCF scene".into(),
                ));
            }
        };
        if record.joints.hand != hand.joints {
            return Err(unsupported(format!(
                "the record's hand joints [{}] are not the hand model's [{}]",
                record.joints.hand.join(", "),
                hand.joints.join(", ")
            )));
        }
        for (what, v) in [
            ("pregrasp", &record.pregrasp),
            ("grasp", &record.grasp),
            ("squeeze", &record.squeeze),
        ] {
            if v.len() != hand.joints.len() || v.iter().any(|x| !x.is_finite()) {
                return Err(unsupported(format!(
                    "`{what}` must be {} finite numbers, has {}",
                    hand.joints.len(),
                    v.len()
                )));
            }
        }
        let name = grasp_name(path, record);
        if grasps.iter().any(|g| g.name == name) {
            return Err(unsupported(format!(
                "a second record named `{name}` (the .npy files are named after the records)"
            )));
        }

        // The object, once per spec and scale.
        let object_name = match objects
            .iter()
            .find(|o| o.spec == object.spec && o.scale == object.scale)
        {
            Some(o) => o.name.clone(),
            None => {
                let name = free_name(&object.label, &objects);
                let spec = object.object()?;
                let mesh = spec.triangle_mesh();
                let volume = mesh.volume();
                let comment = |what: &str| {
                    format!(
                        "{name} {what} (object spec `{}`), written by dexgrasp {}; metres, object frame",
                        object.spec,
                        env!("CARGO_PKG_VERSION")
                    )
                };
                let base = format!("objects/{name}");
                for (i, part) in spec.parts.iter().enumerate() {
                    let obj = part
                        .triangle_mesh()
                        .to_obj(&comment(&format!("convex part {i}")));
                    write(
                        &format!("{base}/urdf/meshes/convex_piece_{i:03}.obj"),
                        obj.as_bytes(),
                    );
                }
                let obj = mesh.to_obj(&comment("surface"));
                write(&format!("{base}/mesh/simplified.obj"), obj.as_bytes());
                let info = serde_json::json!({ "scale": 1.0, "density": 1.0, "mass": volume });
                write(
                    &format!("{base}/info/simplified.json"),
                    format!("{info:#}\n").as_bytes(),
                );
                objects.push(ObjectEntry {
                    name: name.clone(),
                    spec: object.spec.clone(),
                    scale: object.scale,
                    path: base.clone(),
                    mesh: format!("{base}/urdf/meshes/convex_piece_000.obj"),
                    vertices: mesh.vertices.len(),
                    triangles: mesh.faces.len(),
                    volume,
                });
                name
            }
        };

        // Where the synthesis put the fingertips: its joint values in its scene.
        if !scenes.contains_key(&object.spec) {
            scenes.insert(object.spec.clone(), record.scene()?);
        }
        let scene = &scenes[&object.spec];
        let mut kinematics = Kinematics::new(scene);
        let mut qpos = kinematics.qpos().to_vec();
        for joint in scene.handles().robot_joints() {
            let value = (record.synthesis.arm_joints.get(&joint.name))
                .or_else(|| record.synthesis.hand_joints.get(&joint.name))
                .ok_or_else(|| {
                    unsupported(format!(
                        "`synthesis` has no value for joint `{}`",
                        joint.name
                    ))
                })?;
            qpos[joint.qpos_adr] = *value;
        }
        kinematics.set_qpos_frames(&qpos);
        let fingertips = hand
            .fingertip_sites
            .iter()
            .zip(&scene.handles().digits)
            .map(|(name, digit)| {
                let p = kinematics.site_position(digit.site);
                (name.to_string(), shifted([p.x, p.y, p.z]))
            })
            .collect();

        let obj_path = root.join(format!("objects/{object_name}"));
        let obj_pose = shifted_pose(object.pose);
        let root_pose = shifted_pose(record.hand_root_pose);
        let vector = |joints: &[f64]| PyValue::Array([&root_pose[..], joints].concat());
        let npy = dict_npy(&[
            ("obj_path", PyValue::Str(obj_path.display().to_string())),
            ("obj_scale", PyValue::Float(1.0)),
            ("obj_pose", PyValue::Array(obj_pose.to_vec())),
            ("pregrasp_qpos", vector(&record.pregrasp)),
            ("grasp_qpos", vector(&record.grasp)),
            ("squeeze_qpos", vector(&record.squeeze)),
        ]);
        let file = format!("{name}.npy");
        write(&file, &npy);
        let record_path = std::fs::canonicalize(path).unwrap_or_else(|_| path.clone());
        grasps.push(GraspEntry {
            name,
            file,
            record: record_path.display().to_string(),
            object: object_name,
            mass: object.mass,
            friction: object.friction,
            success: record.outcome.as_ref().map(|o| match o {
                Outcome::Grasp { report, .. } => report.success,
                Outcome::Place { report, .. } => report.success,
            }),
            obj_pose,
            palm_pose: shifted_pose(record.palm_pose),
            fingertips,
        });
    }

    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        version: MANIFEST_VERSION,
        created_by: format!("dexgrasp {}", env!("CARGO_PKG_VERSION")),
        frame_offset: FRAME_OFFSET,
        hand: HandEntry {
            model: model_file.clone(),
            config: config_file.clone(),
            root_body: hand.root_body.clone(),
            joints: hand.joints.clone(),
            palm_site: hand.palm_site.clone(),
            fingertip_sites: hand.fingertip_sites.clone(),
        },
        objects,
        grasps,
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| FileError::Io {
        path: root.join("manifest.json").display().to_string(),
        source: e.into(),
    })?;
    write("manifest.json", format!("{text}\n").as_bytes());
    for (relative, bytes) in &files {
        let path = root.join(relative);
        if let Some(parent) = path.parent() {
            folder(parent)?;
        }
        crate::files::write_atomic(&path, |w| w.write_all(bytes))?;
    }
    Ok(manifest)
}

/// The `.npy` name of a record: its file name without `.grasp.json` (or `.json`).
fn grasp_name(path: &Path, record: &GraspRecord) -> String {
    let file = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let stem = file
        .strip_suffix(".grasp.json")
        .or_else(|| file.strip_suffix(".json"))
        .unwrap_or(file);
    if stem.is_empty() {
        record.label.clone()
    } else {
        stem.to_string()
    }
}

/// `label`, or `label_2`, `label_3`, … when an object of another spec has it.
fn free_name(label: &str, objects: &[ObjectEntry]) -> String {
    let taken = |n: &str| objects.iter().any(|o| o.name == n);
    if !taken(label) {
        return label.to_string();
    }
    (2..)
        .map(|k| format!("{label}_{k}"))
        .find(|n| !taken(n))
        .unwrap_or_else(|| label.to_string())
}

fn shifted(p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| p[k] + FRAME_OFFSET[k])
}

fn shifted_pose(pose: [f64; 7]) -> [f64; 7] {
    let p = shifted([pose[0], pose[1], pose[2]]);
    [p[0], p[1], p[2], pose[3], pose[4], pose[5], pose[6]]
}

/// The DexGraspBench hand config (a Hydra YAML file of its `hand` group) for the
/// hand named `name`: the model's absolute path, a mocap-driven free root, the
/// finger prefixes, the bodies whose contacts count, and the fingertip bodies.
fn hand_config(hand: &FloatingHand, name: &str, model: &Path) -> String {
    let list = |items: &[String]| {
        let quoted: Vec<String> = items.iter().map(|s| format!("'{s}'")).collect();
        format!("[{}]", quoted.join(", "))
    };
    let prefixes: Vec<String> = hand
        .fingertip_sites
        .iter()
        .map(|s| s.split('_').next().unwrap_or(s).to_string())
        .collect();
    format!(
        "# DexGraspBench hand config for dexgrasp's hand `{name}`, written by dexgrasp {version}.\n\
         # Root body `{root}` (the free joint DexGraspBench adds places it); joints in order:\n\
         # {joints}.\n\
         xml_path: '{model}'\n\
         mocap: True\n\
         exclude_table_contact:\n\
         color: [0.95, 0.75, 0.1, 1.0]\n\
         finger_prefix: {prefixes}\n\
         valid_body_name: {bodies}\n\
         tip_body_name: {tips}\n",
        version = env!("CARGO_PKG_VERSION"),
        root = hand.root_body,
        joints = hand.joints.join(", "),
        model = model.display(),
        prefixes = list(&prefixes),
        bodies = list(&hand.collision_bodies),
        tips = list(&hand.fingertip_bodies),
    )
}
