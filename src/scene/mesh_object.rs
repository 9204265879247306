//! `mesh:PATH[,scale=S][,up=AXIS]` objects: a triangle mesh file as convex parts.
//!
//! The mesh (OBJ or STL) is read in the file's units times `scale` (default 1,
//! within [`MIN_SCALE`, `MAX_SCALE`]), turned so that its `up` axis (`x`, `y`,
//! `z`, `-x`, `-y` or `-z`; default `z`) points up, and centred on its bounding
//! box. Its convex parts come from [`decompose`] (cached by content; a convex
//! mesh is its own hull), and the original triangles stay the object's
//! [`surface`](ObjectSpec::surface), so contacts can be checked against the real
//! surface rather than the hulls MuJoCo collides with. The label is the file's
//! stem. Our procedural objects ([`procedural`](super::procedural)) are built in
//! by name and take the same path.

use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::object::{MAX_SCALE, MIN_SCALE, Part, Shape, absolute, file_label};
use super::{DecompositionSettings, ObjectSpec, SceneError, Surface, TriangleMesh, decompose};

/// The axes `up=` accepts.
const UP_AXES: [&str; 6] = ["x", "y", "z", "-x", "-y", "-z"];

/// Reads a `mesh:` spec's text after the colon.
pub(super) fn parse(text: &str) -> Result<ObjectSpec, SceneError> {
    let (path, options) = split_options(text)?;
    if path.is_empty() {
        return Err(SceneError::BadObject(
            "`mesh:` needs a file path, as in mesh:part.obj".into(),
        ));
    }
    let path = Path::new(path);
    let mesh = TriangleMesh::read(path)?;
    let mesh = turned_up(mesh, &options.up).scaled(options.scale).centred();
    let mut spec = format!("mesh:{}", absolute(path)?);
    if options.scale != 1.0 {
        spec += &format!(",scale={}", options.scale);
    }
    if options.up != "z" {
        spec += &format!(",up={}", options.up);
    }
    of_mesh(&file_label(path, "mesh"), spec, mesh)
}

/// A procedural object by name (see [`procedural`](super::procedural)), or `None`.
pub(super) fn procedural(name: &str) -> Option<Result<ObjectSpec, SceneError>> {
    let mesh = super::procedural(name)?.centred();
    Some(of_mesh(name, name.to_string(), mesh))
}

/// The object of a centred mesh: its decomposition's parts, the mesh its surface.
fn of_mesh(label: &str, spec: String, mesh: TriangleMesh) -> Result<ObjectSpec, SceneError> {
    let settings = DecompositionSettings::default();
    let decomposition = decompose(&mesh, &settings)?;
    let parts = decomposition
        .parts
        .into_iter()
        .map(|p| {
            Part::centred(Shape::Mesh {
                vertices: p.vertices,
                faces: p.faces,
            })
        })
        .collect();
    let convexity = mesh.convexity().ok();
    let surface = Arc::new(ObjectSurface::new(mesh)?);
    let mut object = ObjectSpec::of_parts(label, spec, parts, Some(surface));
    object.decomposition = Some(DecompositionReport {
        parts: object.parts.len(),
        convexity,
        seconds: decomposition.seconds,
        cached: decomposition.cached,
        settings,
    });
    object.validate()?;
    Ok(object)
}

/// An object's real surface: its mesh and the mesh's nearest-point queries.
#[derive(Debug, Clone)]
pub struct ObjectSurface {
    mesh: TriangleMesh,
    queries: Surface,
}

impl PartialEq for ObjectSurface {
    fn eq(&self, other: &Self) -> bool {
        self.mesh == other.mesh
    }
}

impl ObjectSurface {
    /// The surface of `mesh` (object frame \[m\]); errors as [`Surface::new`].
    pub fn new(mesh: TriangleMesh) -> Result<Self, SceneError> {
        let queries = Surface::new(&mesh)?;
        Ok(Self { mesh, queries })
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// The distance \[m\] of `p` (object frame) to the surface ([`Surface::distance`]).
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        self.queries.distance(p)
    }

    /// The surface scaled by `s` about the object's origin.
    pub fn scaled(&self, s: f64) -> Result<Self, SceneError> {
        Self::new(self.mesh.scaled(s))
    }
}

/// How a mesh object was decomposed into its convex parts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecompositionReport {
    /// Convex parts.
    pub parts: usize,
    /// The mesh's volume ÷ its convex hull's (1: convex; `None` when the mesh
    /// is not closed enough to tell).
    pub convexity: Option<f64>,
    /// Time the decomposition took when it was computed \[s\] (once per mesh
    /// and settings: later runs read it from the cache).
    pub seconds: f64,
    /// Whether it came from the cache.
    pub cached: bool,
    /// The settings.
    pub settings: DecompositionSettings,
}

/// The options of a mesh spec.
struct MeshOptions {
    scale: f64,
    up: String,
}

/// Splits `PATH,scale=S,up=A` into the path and its options (taken from the
/// end, so a path may itself hold commas).
fn split_options(text: &str) -> Result<(&str, MeshOptions), SceneError> {
    let mut options = MeshOptions {
        scale: 1.0,
        up: "z".into(),
    };
    let mut path = text;
    while let Some((head, tail)) = path.rsplit_once(',') {
        let Some((key, value)) = tail.split_once('=') else {
            break;
        };
        match key.trim() {
            "scale" => options.scale = mesh_scale(value)?,
            "up" if UP_AXES.contains(&value.trim()) => options.up = value.trim().into(),
            "up" => {
                return Err(SceneError::BadObject(format!(
                    "mesh up axis `{value}` is not one of {}",
                    UP_AXES.join(", ")
                )));
            }
            _ => break,
        }
        path = head;
    }
    Ok((path, options))
}

fn mesh_scale(value: &str) -> Result<f64, SceneError> {
    let scale: f64 = value
        .trim()
        .parse()
        .map_err(|_| SceneError::BadObject(format!("mesh scale `{value}` is not a number")))?;
    if !(scale.is_finite() && (MIN_SCALE..=MAX_SCALE).contains(&scale)) {
        return Err(SceneError::BadObject(format!(
            "mesh scale = {scale} is outside [{MIN_SCALE}, {MAX_SCALE}]"
        )));
    }
    Ok(scale)
}

/// The mesh turned so that its `up` axis points along +z (a proper rotation).
fn turned_up(mut mesh: TriangleMesh, up: &str) -> TriangleMesh {
    let turn = |[x, y, z]: [f64; 3]| match up {
        "x" => [-z, y, x],
        "-x" => [z, y, -x],
        "y" => [x, -z, y],
        "-y" => [x, z, -y],
        "-z" => [x, -y, -z],
        _ => [x, y, z],
    };
    for v in &mut mesh.vertices {
        *v = turn(*v);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra_file(name: &str) -> std::path::PathBuf {
        let path = std::env::temp_dir().join(format!("dexgrasp-{name}-{}.obj", std::process::id()));
        std::fs::write(
            &path,
            "v 0 0 0\nv 1 0 0\nv 0 2 0\nv 0 0 3\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        )
        .unwrap();
        path
    }

    #[test]
    fn scale_and_up_axis_apply_and_the_label_is_the_stem() {
        let path = tetra_file("tetra");
        let o = ObjectSpec::parse(&format!("mesh:{},scale=0.02,up=y", path.display())).unwrap();
        assert!(o.label.starts_with("dexgrasp-tetra"), "{}", o.label);
        // y (2 units × 0.02) now points up: the object is 4 cm tall.
        let tall = o.support([0.0, 0.0, 1.0]) + o.support([0.0, 0.0, -1.0]);
        assert!((tall - 0.04).abs() < 1e-12, "{tall}");
        assert!(o.spec.ends_with(",scale=0.02,up=y"), "{}", o.spec);
        assert!(o.surface.is_some());
        // The spec rebuilds the same object.
        assert_eq!(ObjectSpec::parse(&o.spec).unwrap().parts, o.parts);
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn bad_scales_axes_and_sizes_are_one_line_errors() {
        let path = tetra_file("bad");
        let p = path.display();
        for (spec, needle) in [
            (format!("mesh:{p},scale=0"), "outside"),
            (format!("mesh:{p},scale=-1"), "outside"),
            (format!("mesh:{p},scale=abc"), "not a number"),
            (format!("mesh:{p},up=w"), "not one of"),
            (format!("mesh:{p}"), "more than 1 m"),
        ] {
            let e = ObjectSpec::parse(&spec).unwrap_err().to_string();
            assert!(e.contains(needle) && !e.contains('\n'), "{spec}: {e}");
        }
        std::fs::remove_file(&path).ok();
    }
}
