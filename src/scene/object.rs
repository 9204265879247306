//! The object to grasp: one rigid body made of convex parts, its mass, friction
//! and pose.
//!
//! An [`ObjectSpec`] is everything the scene needs to put one free-floating rigid
//! body on the table. Each [`Part`] is a convex [`Shape`] (a MuJoCo primitive by
//! its true dimensions, or a convex mesh) posed in the object's frame; MuJoCo
//! collides each part as one geom. A non-convex mesh keeps its original
//! triangles as the object's [`surface`](ObjectSpec::surface), so that a contact
//! on a part's hull over empty space can be told from one on the real surface.
//! Every shape knows how to write its MJCF geom and its support function, so the
//! scene, synthesis and validation never need per-shape code.

use std::sync::Arc;

use super::mesh_object::ObjectSurface;
use super::{MAX_PARTS, SceneError, TriangleMesh};

/// Top of the table, world z in metres.
pub const TABLE_TOP_Z: f64 = 0.90;
/// Where objects stand on the table by default (world x, y in metres).
pub const TABLE_SPOT_XY: [f64; 2] = [1.0, -0.2];

/// A convex shape in the object's own frame, dimensions in metres.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A sphere of radius `radius`.
    Sphere {
        /// Radius r \[m\].
        radius: f64,
    },
    /// A box with half-extents `(hx, hy, hz)` along its local axes.
    Box {
        /// Half-extents \[m\].
        half_extents: [f64; 3],
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius r \[m\].
        radius: f64,
        /// Half of the height \[m\] (MuJoCo's size).
        half_height: f64,
    },
    /// A capsule along local z: a cylinder with hemispherical caps.
    Capsule {
        /// Radius r \[m\].
        radius: f64,
        /// Half of the straight part's length \[m\] (MuJoCo's size).
        half_length: f64,
    },
    /// An ellipsoid with semi-axes `(a, b, c)` along its local axes.
    Ellipsoid {
        /// Semi-axes \[m\].
        radii: [f64; 3],
    },
    /// A mesh; MuJoCo collides with its convex hull.
    Mesh {
        /// Vertices in the object frame \[m\], centred on their bounding box.
        vertices: Vec<[f64; 3]>,
        /// Triangles (vertex indices), for the picture.
        faces: Vec<[usize; 3]>,
    },
}

impl Shape {
    /// MJCF `type` and `size` attributes of the geom.
    fn mjcf_type_size(&self) -> (&'static str, String) {
        match self {
            Shape::Sphere { radius } => ("sphere", fmt_list(&[*radius])),
            Shape::Box { half_extents } => ("box", fmt_list(half_extents)),
            Shape::Cylinder {
                radius,
                half_height,
            } => ("cylinder", fmt_list(&[*radius, *half_height])),
            Shape::Capsule {
                radius,
                half_length,
            } => ("capsule", fmt_list(&[*radius, *half_length])),
            Shape::Ellipsoid { radii } => ("ellipsoid", fmt_list(radii)),
            Shape::Mesh { .. } => ("mesh", String::new()),
        }
    }

    /// Every size of the shape \[m\] (for the checks; in the order of its
    /// MJCF `size`).
    pub(crate) fn sizes(&self) -> Vec<f64> {
        match self {
            Shape::Sphere { radius } => vec![*radius],
            Shape::Box { half_extents } => half_extents.to_vec(),
            Shape::Cylinder {
                radius,
                half_height,
            } => vec![*radius, *half_height],
            Shape::Capsule {
                radius,
                half_length,
            } => vec![*radius, *half_length],
            Shape::Ellipsoid { radii } => radii.to_vec(),
            Shape::Mesh { vertices, .. } => mesh_extents(vertices).to_vec(),
        }
    }

    /// The largest distance \[m\] from the centre to the surface (bounding sphere).
    pub fn bounding_radius(&self) -> f64 {
        match self {
            Shape::Sphere { radius } => *radius,
            Shape::Box { half_extents } => norm3(half_extents),
            Shape::Cylinder {
                radius,
                half_height,
            } => radius.hypot(*half_height),
            Shape::Capsule {
                radius,
                half_length,
            } => radius + half_length,
            Shape::Ellipsoid { radii } => radii.iter().copied().fold(0.0, f64::max),
            Shape::Mesh { vertices, .. } => vertices.iter().map(norm3).fold(0.0, f64::max),
        }
    }

    /// The shape scaled by `s` about its centre: every dimension (and every
    /// mesh vertex) times `s`.
    pub fn scaled(&self, s: f64) -> Self {
        let times = |v: &[f64; 3]| v.map(|x| x * s);
        match self {
            Shape::Sphere { radius } => Shape::Sphere { radius: radius * s },
            Shape::Box { half_extents } => Shape::Box {
                half_extents: times(half_extents),
            },
            Shape::Cylinder {
                radius,
                half_height,
            } => Shape::Cylinder {
                radius: radius * s,
                half_height: half_height * s,
            },
            Shape::Capsule {
                radius,
                half_length,
            } => Shape::Capsule {
                radius: radius * s,
                half_length: half_length * s,
            },
            Shape::Ellipsoid { radii } => Shape::Ellipsoid {
                radii: times(radii),
            },
            Shape::Mesh { vertices, faces } => Shape::Mesh {
                vertices: vertices.iter().map(times).collect(),
                faces: faces.clone(),
            },
        }
    }

    /// Dimensions, checked: every size must be finite and positive.
    fn validate(&self) -> Result<(), SceneError> {
        let sizes = self.sizes();
        match sizes.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            Some(bad) => Err(SceneError::BadObject(format!(
                "object sizes must be finite and positive, got {bad}"
            ))),
            None => Ok(()),
        }
    }
}

impl Shape {
    /// The support function h(u) = max over the shape's points x of u·x \[m\], in
    /// its own frame, for a unit direction u: r for a sphere, Σ|uᵢ|hᵢ for a box,
    /// r‖u_xy‖ + h|u_z| for a cylinder, r + l|u_z| for a capsule, ‖(a u_x, b u_y,
    /// c u_z)‖ for an ellipsoid, the largest u·v over a mesh's vertices.
    pub fn support(&self, u: [f64; 3]) -> f64 {
        match self {
            Shape::Sphere { radius } => *radius,
            Shape::Box { half_extents: h } => (0..3).map(|k| u[k].abs() * h[k]).sum(),
            Shape::Cylinder {
                radius,
                half_height,
            } => radius * u[0].hypot(u[1]) + half_height * u[2].abs(),
            Shape::Capsule {
                radius,
                half_length,
            } => radius + half_length * u[2].abs(),
            Shape::Ellipsoid { radii: r } => norm3(&[r[0] * u[0], r[1] * u[1], r[2] * u[2]]),
            Shape::Mesh { vertices, .. } => vertices
                .iter()
                .map(|v| v[0] * u[0] + v[1] * u[1] + v[2] * u[2])
                .fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// One convex part of an object: a shape posed in the object's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// The shape, in the part's own frame.
    pub shape: Shape,
    /// The part frame's origin in the object frame \[m\].
    pub position: [f64; 3],
    /// The part frame's orientation `(w, x, y, z)` in the object frame (unit).
    pub quaternion: [f64; 4],
}

impl Part {
    /// A part whose frame is the object's.
    pub fn centred(shape: Shape) -> Self {
        Self {
            shape,
            position: [0.0; 3],
            quaternion: [1.0, 0.0, 0.0, 0.0],
        }
    }

    fn rotation(&self) -> nalgebra::UnitQuaternion<f64> {
        crate::math::unit_quaternion(self.quaternion).unwrap_or_default()
    }

    /// The support function in the object frame: u·p + h_shape(Rᵀu) \[m\].
    pub fn support(&self, u: [f64; 3]) -> f64 {
        let local = self.rotation().inverse() * nalgebra::Vector3::from(u);
        let p = self.position;
        u[0] * p[0] + u[1] * p[1] + u[2] * p[2] + self.shape.support(local.into())
    }

    /// The farthest distance \[m\] of the part from the object's origin (bound).
    pub fn bounding_radius(&self) -> f64 {
        norm3(&self.position) + self.shape.bounding_radius()
    }

    /// The part scaled by `s` about the object's origin.
    pub fn scaled(&self, s: f64) -> Self {
        Self {
            shape: self.shape.scaled(s),
            position: self.position.map(|x| x * s),
            quaternion: self.quaternion,
        }
    }

    /// The part as a closed triangle mesh in the object frame.
    pub fn triangle_mesh(&self) -> super::TriangleMesh {
        let mut mesh = self.shape.triangle_mesh();
        let (r, p) = (self.rotation(), nalgebra::Vector3::from(self.position));
        for v in &mut mesh.vertices {
            *v = (r * nalgebra::Vector3::from(*v) + p).into();
        }
        mesh
    }
}

/// One rigid object with a free joint: shape, mass \[kg\], sliding friction
/// coefficient μ (dimensionless) and initial pose (world frame).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// The label used in names of files and reports (`ball`, `cube`, …).
    pub label: String,
    /// The spec string that [`ObjectSpec::parse`] rebuilds the shape from,
    /// file paths made absolute (`ball`, `cylinder:r=0.03,h=0.12`,
    /// `mesh:/abs/part.obj`); mass, friction, scale and pose are apart.
    pub spec: String,
    /// Scale applied to the spec's shape (1: as the spec says).
    pub scale: f64,
    /// The convex parts, in the object frame (at least one); MuJoCo collides
    /// each as one geom.
    pub parts: Vec<Part>,
    /// The real surface, in the object frame, when the parts only approximate
    /// it (a decomposed non-convex mesh); `None` when the parts are the surface.
    pub surface: Option<Arc<ObjectSurface>>,
    /// How a mesh object was split into its parts; `None` for other objects.
    pub decomposition: Option<super::mesh_object::DecompositionReport>,
    /// Mass \[kg\].
    pub mass: f64,
    /// Sliding friction coefficient μ.
    pub friction: f64,
    /// Centre position in the world frame \[m\]; `None` rests it on the table at
    /// [`TABLE_SPOT_XY`].
    pub position: Option<[f64; 3]>,
    /// Orientation `(w, x, y, z)` in the world frame.
    pub quaternion: [f64; 4],
}

/// Largest object mass \[kg\].
pub const MAX_MASS: f64 = 100.0;

/// Largest |coordinate| of an object position \[m\] (the table is at about 1 m).
pub const MAX_POSITION: f64 = 10.0;

fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Half-extents of the vertices' bounding box.
fn mesh_extents(vertices: &[[f64; 3]]) -> [f64; 3] {
    let mut e = [0.0; 3];
    for v in vertices {
        for k in 0..3 {
            e[k] = f64::max(e[k], v[k].abs());
        }
    }
    e
}

/// Smallest scale [`ObjectSpec::with_scale`] accepts.
pub const MIN_SCALE: f64 = 1e-3;
/// Largest scale [`ObjectSpec::with_scale`] accepts.
pub const MAX_SCALE: f64 = 1e3;

/// Names accepted by [`ObjectSpec::builtin`].
pub const BUILTIN_OBJECTS: [&str; 2] = ["ball", "cube"];

impl ObjectSpec {
    /// Default mass \[kg\] of the built-in objects.
    pub const DEFAULT_MASS: f64 = 0.1;
    /// Default sliding friction of the built-in objects (the course used 1–1.5).
    pub const DEFAULT_FRICTION: f64 = 1.0;

    /// A built-in object by name: `ball` (sphere, r = 0.05 m) or `cube`
    /// (side 0.08 m, the volume of the ball to within 3 %), 0.1 kg each.
    pub fn builtin(name: &str) -> Result<Self, SceneError> {
        let shape = match name {
            "ball" => Shape::Sphere { radius: 0.05 },
            "cube" => Shape::Box {
                half_extents: [0.04; 3],
            },
            other => {
                return Err(SceneError::UnknownObject {
                    name: other.to_string(),
                    valid: BUILTIN_OBJECTS.join(", "),
                });
            }
        };
        Ok(Self::of_parts(
            name,
            name.to_string(),
            vec![Part::centred(shape)],
            None,
        ))
    }

    /// An object of `parts` (and the real `surface`, when the parts only
    /// approximate it) with the default mass and friction, resting on the table.
    pub(crate) fn of_parts(
        label: &str,
        spec: String,
        parts: Vec<Part>,
        surface: Option<Arc<ObjectSurface>>,
    ) -> Self {
        Self {
            label: label.to_string(),
            spec,
            scale: 1.0,
            parts,
            surface,
            decomposition: None,
            mass: Self::DEFAULT_MASS,
            friction: Self::DEFAULT_FRICTION,
            position: None,
            quaternion: [1.0, 0.0, 0.0, 0.0],
        }
    }

    /// An object from a spec string: a built-in name (`ball`, `cube`) or a shape
    /// with its dimensions in metres: `sphere:r=R`, `box:hx=X,hy=Y,hz=Z`
    /// (half-extents), `cylinder:r=R,h=H` (H the full height), `capsule:r=R,h=H`
    /// (H the full length of the straight part), `ellipsoid:a=A,b=B,c=C`
    /// (semi-axes), `mesh:PATH[,scale=S][,up=AXIS]` (OBJ or STL, split into
    /// convex parts by [`decompose`](super::decompose)), our procedural objects
    /// by name ([`PROCEDURAL_OBJECTS`](super::PROCEDURAL_OBJECTS)), or
    /// `mjcf:PATH` (one body of an MJCF file, its collision geoms the parts;
    /// docs/objects.md). Mass 0.1 kg and friction 1.0
    /// unless overridden; an `mjcf:` object takes the body's compiled mass and
    /// its geoms' friction. Meshes and `mjcf:` objects are labelled by the file's
    /// stem. Every object rests on the table unless posed.
    pub fn parse(spec: &str) -> Result<Self, SceneError> {
        if BUILTIN_OBJECTS.contains(&spec) {
            return Self::builtin(spec);
        }
        if let Some(object) = super::mesh_object::procedural(spec) {
            return object;
        }
        let unknown = || SceneError::UnknownObject {
            name: spec.to_string(),
            valid: format!(
                "{}, {}, {SHAPE_SPECS}",
                BUILTIN_OBJECTS.join(", "),
                super::PROCEDURAL_OBJECTS.join(", ")
            ),
        };
        let (kind, rest) = spec.split_once(':').ok_or_else(unknown)?;
        if kind == "mjcf" {
            return Self::from_mjcf(std::path::Path::new(rest));
        }
        if kind == "mesh" {
            return super::mesh_object::parse(rest);
        }
        let shape = match kind {
            "sphere" => {
                let [r] = params(rest, ["r"])?;
                Shape::Sphere { radius: r }
            }
            "box" => Shape::Box {
                half_extents: params(rest, ["hx", "hy", "hz"])?,
            },
            "cylinder" => {
                let [r, h] = params(rest, ["r", "h"])?;
                Shape::Cylinder {
                    radius: r,
                    half_height: h / 2.0,
                }
            }
            "capsule" => {
                let [r, h] = params(rest, ["r", "h"])?;
                Shape::Capsule {
                    radius: r,
                    half_length: h / 2.0,
                }
            }
            "ellipsoid" => Shape::Ellipsoid {
                radii: params(rest, ["a", "b", "c"])?,
            },
            _ => return Err(unknown()),
        };
        let object = Self::of_parts(kind, spec.to_string(), vec![Part::centred(shape)], None);
        object.validate()?;
        Ok(object)
    }

    /// The object of an MJCF file (`mjcf:PATH`): its shape, compiled mass and
    /// friction, labelled with the file's stem.
    fn from_mjcf(path: &std::path::Path) -> Result<Self, SceneError> {
        if path.as_os_str().is_empty() {
            return Err(SceneError::BadObject(
                "`mjcf:` needs a file path, as in mjcf:object.xml".into(),
            ));
        }
        let object = super::mjcf_object::read(path)?;
        let spec = format!("mjcf:{}", absolute(path)?);
        let parsed = Self::of_parts(&file_label(path, "mjcf"), spec, object.parts, None);
        parsed.validate()?;
        parsed
            .with_mass(object.mass)?
            .with_friction(object.friction)
    }

    /// Overrides the mass \[kg\]; it must be in (0, [`MAX_MASS`]].
    pub fn with_mass(mut self, mass: f64) -> Result<Self, SceneError> {
        if !(mass.is_finite() && mass > 0.0 && mass <= MAX_MASS) {
            return Err(SceneError::BadObject(format!(
                "mass = {mass} kg is outside (0, {MAX_MASS}] kg"
            )));
        }
        self.mass = mass;
        Ok(self)
    }

    /// Scales the shape by `scale` (on top of any earlier scale), in
    /// [`MIN_SCALE`, `MAX_SCALE`]; the scaled sizes must stay within the size
    /// limits. Mass and friction are kept.
    pub fn with_scale(mut self, scale: f64) -> Result<Self, SceneError> {
        if !(scale.is_finite() && (MIN_SCALE..=MAX_SCALE).contains(&scale)) {
            return Err(SceneError::BadObject(format!(
                "scale = {scale} is outside [{MIN_SCALE}, {MAX_SCALE}]"
            )));
        }
        self.parts = self.parts.iter().map(|p| p.scaled(scale)).collect();
        self.surface = match self.surface {
            Some(surface) => Some(Arc::new(surface.scaled(scale)?)),
            None => None,
        };
        self.validate()?;
        self.scale *= scale;
        Ok(self)
    }

    /// Overrides the friction coefficient; it must be in [0, [`MAX_MU`](crate::quality::MAX_MU)].
    pub fn with_friction(mut self, friction: f64) -> Result<Self, SceneError> {
        crate::math::check_range("friction", friction, (0.0, crate::quality::MAX_MU), "")
            .map_err(SceneError::BadObject)?;
        self.friction = friction;
        Ok(self)
    }

    /// Overrides the pose: position \[m\], each coordinate within ±[`MAX_POSITION`], and,
    /// optionally, a finite non-zero orientation `(w, x, y, z)`.
    pub fn with_pose(
        mut self,
        position: [f64; 3],
        quaternion: Option<[f64; 4]>,
    ) -> Result<Self, SceneError> {
        for (axis, v) in ["x", "y", "z"].iter().zip(position) {
            crate::math::check_range(
                &format!("object position {axis}"),
                v,
                (-MAX_POSITION, MAX_POSITION),
                " m",
            )
            .map_err(SceneError::BadObject)?;
        }
        if quaternion.is_some_and(|q| q.iter().any(|v| !v.is_finite())) {
            return Err(SceneError::BadObject(format!(
                "object quaternion must be finite, got {quaternion:?}"
            )));
        }
        self.position = Some(position);
        if let Some(q) = quaternion {
            let unit = crate::math::unit_quaternion(q).ok_or_else(|| {
                SceneError::BadObject(format!("object quaternion must be non-zero, got {q:?}"))
            })?;
            self.quaternion = crate::math::wxyz(&unit);
        }
        Ok(self)
    }

    /// The centre position in the world \[m\]: the override, or resting on the table.
    pub fn world_position(&self) -> [f64; 3] {
        self.position.unwrap_or([
            TABLE_SPOT_XY[0],
            TABLE_SPOT_XY[1],
            TABLE_TOP_Z + self.resting_half_height(),
        ])
    }

    /// The free-joint coordinates `(x, y, z, qw, qx, qy, qz)` of the initial pose.
    pub fn free_joint_qpos(&self) -> [f64; 7] {
        let p = self.world_position();
        let q = self.quaternion;
        [p[0], p[1], p[2], q[0], q[1], q[2], q[3]]
    }

    /// The MJCF `<body>` of the object: body and free joint named `object`, one
    /// geom per part named `object`, `object_1`, `object_2`, … (the mass shared
    /// by the parts' volumes; inertia follows, uniform density). The geoms have
    /// contact priority, so their contacts take the object's friction and stiff
    /// contact parameters: solref time constant 0.008 s, twice the scene's 4 ms
    /// step and so the stiffest MuJoCo accepts (its `refsafe` raises any smaller
    /// value to 2·timestep), and solimp 0.95–0.99.
    pub(crate) fn body_mjcf(&self) -> Result<String, SceneError> {
        self.validate()?;
        let volumes: Vec<f64> = match self.parts.len() {
            1 => vec![1.0],
            _ => self
                .parts
                .iter()
                .map(|p| p.triangle_mesh().volume())
                .collect(),
        };
        let total: f64 = volumes.iter().sum();
        let geoms: Vec<String> = self
            .parts
            .iter()
            .zip(&volumes)
            .enumerate()
            .map(|(i, (part, v))| {
                let (kind, size) = part.shape.mjcf_type_size();
                let shape = match &part.shape {
                    Shape::Mesh { .. } => format!(r#"mesh="{}""#, part_name(i)),
                    _ => format!(r#"size="{size}""#),
                };
                format!(
                    r#"<geom name="{name}" type="{kind}" {shape} pos="{pos}" quat="{quat}" mass="{mass}" friction="{mu} 0.005 0.0001" condim="6" priority="1" solref="0.008 1" solimp="0.95 0.99 0.001" material="object"/>"#,
                    name = part_name(i),
                    pos = fmt_list(&part.position),
                    quat = fmt_list(&part.quaternion),
                    mass = self.mass * v / total,
                    mu = self.friction,
                )
            })
            .collect();
        Ok(format!(
            r#"<body name="object" pos="{pos}" quat="{quat}">
      <freejoint name="object"/>
      {geoms}
    </body>"#,
            pos = fmt_list(&self.world_position()),
            quat = fmt_list(&self.quaternion),
            geoms = geoms.join("\n      "),
        ))
    }

    /// The `<asset>` entries the object needs: its parts' meshes, inline (so
    /// exported scenes stay self-contained), named as their geoms.
    pub(crate) fn asset_mjcf(&self) -> String {
        let meshes = self.parts.iter().enumerate().filter_map(|(i, part)| {
            let Shape::Mesh { vertices, faces } = &part.shape else {
                return None;
            };
            let v: Vec<f64> = vertices.iter().flatten().copied().collect();
            let f: Vec<String> = faces.iter().flatten().map(|i| i.to_string()).collect();
            Some(format!(
                r#"<mesh name="{}" vertex="{}" face="{}"/>"#,
                part_name(i),
                fmt_list(&v),
                f.join(" ")
            ))
        });
        meshes.collect::<Vec<_>>().join("\n    ")
    }

    /// The kind of primitive when the object is one primitive part in its own
    /// frame (a sphere, box, …; not a mesh), else `None`: objects of one kind
    /// differ only in sizes, which a compiled model can take without compiling.
    pub fn primitive_kind(&self) -> Option<std::mem::Discriminant<Shape>> {
        match &self.parts[..] {
            [part] if part == &Part::centred(part.shape.clone()) => match part.shape {
                Shape::Mesh { .. } => None,
                _ => Some(std::mem::discriminant(&part.shape)),
            },
            _ => None,
        }
    }

    /// The support function of the union of the parts, object frame \[m\]:
    /// h(u) = maxᵢ hᵢ(u).
    pub fn support(&self, u: [f64; 3]) -> f64 {
        self.parts
            .iter()
            .map(|p| p.support(u))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Distance \[m\] from the centre to the lowest point with the object
    /// upright (identity orientation), h(−z): the height at which its centre
    /// rests on a plane.
    pub fn resting_half_height(&self) -> f64 {
        self.support([0.0, 0.0, -1.0])
    }

    /// The largest distance \[m\] of the object from its centre (a bound).
    pub fn bounding_radius(&self) -> f64 {
        self.parts
            .iter()
            .map(Part::bounding_radius)
            .fold(0.0, f64::max)
    }

    /// The object's surface as one triangle mesh, object frame: the real
    /// surface when there is one, else the union of the parts' meshes.
    pub fn triangle_mesh(&self) -> TriangleMesh {
        if let Some(surface) = &self.surface {
            return surface.mesh().clone();
        }
        TriangleMesh::concatenated(self.parts.iter().map(Part::triangle_mesh))
    }

    /// Checks the parts: at least one and at most [`MAX_PARTS`], each shape's
    /// sizes finite and positive, and the object's bounding box (about its
    /// centre) at most [`MAX_EXTENT`] along every axis.
    pub(crate) fn validate(&self) -> Result<(), SceneError> {
        if self.parts.is_empty() || self.parts.len() > MAX_PARTS {
            return Err(SceneError::BadObject(format!(
                "an object has 1 to {MAX_PARTS} convex parts, this one {}",
                self.parts.len()
            )));
        }
        for part in &self.parts {
            part.shape.validate()?;
        }
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let mut u = [0.0; 3];
            u[k] = 1.0;
            let plus = self.support(u);
            u[k] = -1.0;
            let extent = plus + self.support(u);
            if extent > MAX_EXTENT {
                return Err(SceneError::BadObject(format!(
                    "the object is {extent:.3} m along {axis}, more than {MAX_EXTENT} m (scale it down)"
                )));
            }
        }
        Ok(())
    }
}

/// Largest extent of an object along any axis \[m\]: it sits on a table.
pub const MAX_EXTENT: f64 = 1.0;

/// The name of part `i`'s geom (and mesh): `object`, `object_1`, `object_2`, …
pub fn part_name(i: usize) -> String {
    match i {
        0 => super::OBJECT.to_string(),
        _ => format!("{}_{i}", super::OBJECT),
    }
}

/// The file's stem as a label, or `fallback`.
pub(crate) fn file_label(path: &std::path::Path, fallback: &str) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| fallback.into())
}

/// `path` made absolute (symbolic links resolved), as text.
pub(crate) fn absolute(path: &std::path::Path) -> Result<String, SceneError> {
    let full = std::fs::canonicalize(path).map_err(|source| SceneError::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(full.display().to_string())
}

/// The shape specs [`ObjectSpec::parse`] accepts.
pub const SHAPE_SPECS: &str = "sphere:r=…, box:hx=…,hy=…,hz=…, cylinder:r=…,h=…, capsule:r=…,h=…, ellipsoid:a=…,b=…,c=…, mesh:PATH[,scale=S][,up=AXIS], mjcf:PATH";

/// `k1=v1,k2=v2,…` with exactly the keys `keys`, in any order, as numbers.
fn params<const N: usize>(text: &str, keys: [&str; N]) -> Result<[f64; N], SceneError> {
    let bad = |why: String| {
        SceneError::BadObject(format!("`{text}`: {why} (expected {})", keys.join(", ")))
    };
    let mut values: [Option<f64>; N] = [None; N];
    for item in text.split(',').filter(|s| !s.is_empty()) {
        let (k, v) = item
            .split_once('=')
            .ok_or_else(|| bad(format!("`{item}` is not key=value")))?;
        let slot = keys
            .iter()
            .position(|key| *key == k.trim())
            .ok_or_else(|| bad(format!("unknown key `{k}`")))?;
        if values[slot].is_some() {
            return Err(bad(format!("`{}` given twice", k.trim())));
        }
        let value: f64 = v
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{v}` is not a number")))?;
        if !value.is_finite() {
            return Err(bad(format!("`{}` must be finite, got {value}", k.trim())));
        }
        values[slot] = Some(value);
    }
    let mut out = [0.0; N];
    for ((slot, value), key) in out.iter_mut().zip(values).zip(keys) {
        *slot = value.ok_or_else(|| bad(format!("missing `{key}`")))?;
    }
    Ok(out)
}

/// Space-separated numbers for an MJCF attribute.
pub(crate) fn fmt_list(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| format!("{v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_rest_on_the_table() {
        let ball = ObjectSpec::builtin("ball").unwrap();
        let p = ball.world_position();
        assert!((p[0] - 1.0).abs() + (p[1] + 0.2).abs() + (p[2] - 0.95).abs() < 1e-12);
        let cube = ObjectSpec::builtin("cube").unwrap();
        assert!((cube.world_position()[2] - 0.94).abs() < 1e-12);
        // Similar size: volumes within 3 %.
        let v_ball = 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
        let v_cube = 0.08f64.powi(3);
        assert!((v_ball - v_cube).abs() / v_ball < 0.03);
    }

    #[test]
    fn unknown_object_lists_the_valid_names() {
        let err = ObjectSpec::builtin("teapot").unwrap_err().to_string();
        assert!(
            err.contains("teapot") && err.contains("ball, cube"),
            "{err}"
        );
    }

    #[test]
    fn overrides_are_checked() {
        let ball = ObjectSpec::builtin("ball").unwrap();
        assert!(ball.clone().with_mass(-1.0).is_err());
        assert!(ball.clone().with_mass(f64::NAN).is_err());
        assert!(ball.clone().with_friction(-0.1).is_err());
        assert!(
            ball.clone()
                .with_pose([0.0, f64::INFINITY, 0.0], None)
                .is_err()
        );
        assert!(
            ball.clone()
                .with_pose([1.0, 0.0, 1.0], Some([0.0; 4]))
                .is_err()
        );
        let moved = ball
            .with_pose([1.0, 0.0, 1.0], Some([2.0, 0.0, 0.0, 0.0]))
            .unwrap();
        assert_eq!(moved.free_joint_qpos(), [1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn body_mjcf_names_body_joint_and_geom() {
        let xml = ObjectSpec::builtin("cube").unwrap().body_mjcf().unwrap();
        assert!(xml.contains(r#"<body name="object""#));
        assert!(xml.contains(r#"<freejoint name="object"/>"#));
        assert!(xml.contains(r#"type="box" size="0.04 0.04 0.04""#));
    }

    #[test]
    fn shape_specs_parse_to_mujoco_sizes() {
        let c = ObjectSpec::parse("cylinder:r=0.03,h=0.12").unwrap();
        assert_eq!(
            c.parts[0].shape,
            Shape::Cylinder {
                radius: 0.03,
                half_height: 0.06
            }
        );
        assert!((c.world_position()[2] - 0.96).abs() < 1e-12);
        let k = ObjectSpec::parse("capsule:h=0.06,r=0.025").unwrap();
        assert_eq!(
            k.parts[0].shape,
            Shape::Capsule {
                radius: 0.025,
                half_length: 0.03
            }
        );
        assert_eq!(
            ObjectSpec::parse("box:hx=0.03,hy=0.04,hz=0.05")
                .unwrap()
                .label,
            "box"
        );
        assert!(ObjectSpec::parse("ellipsoid:a=0.05,b=0.04,c=0.03").is_ok());
        assert!(ObjectSpec::parse("sphere:r=0.04").is_ok());
        for bad in [
            "sphere:r=-0.04",
            "sphere:r=0",
            "sphere:radius=1",
            "box:hx=0.1,hy=0.1",
            "sphere:r=abc",
            "cone:r=1",
            "sphere:r=5",
            "sphere:r=0.51",
            "mesh:/nonexistent.obj",
            "mesh:/etc/hostname",
        ] {
            assert!(ObjectSpec::parse(bad).is_err(), "{bad} should be rejected");
        }
    }

    #[test]
    fn mjcf_objects_take_the_files_mass_friction_and_stem() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/hex_prism.xml");
        let o = ObjectSpec::parse(&format!("mjcf:{path}")).unwrap();
        assert_eq!(o.label, "hex_prism");
        assert!((o.mass - 0.12).abs() < 1e-9 && (o.friction - 0.9).abs() < 1e-12);
        let Shape::Mesh { vertices, .. } = &o.parts[0].shape else {
            panic!("{:?}", o.parts)
        };
        assert_eq!(vertices.len(), 12);
        // The file's body pose is ignored: the prism stands on the table.
        assert!((o.world_position()[2] - (TABLE_TOP_Z + 0.045)).abs() < 1e-6);
        let light = o.with_mass(0.05).unwrap().with_friction(0.4).unwrap();
        assert_eq!((light.mass, light.friction), (0.05, 0.4));
        let xml = light.body_mjcf().unwrap();
        assert!(xml.contains(r#"mesh="object""#) && xml.contains(r#"mass="0.05""#));
        for bad in ["mjcf:", "mjcf:/nonexistent/object.xml"] {
            let e = ObjectSpec::parse(bad).unwrap_err().to_string();
            assert!(e.contains("mjcf:") || e.contains("/nonexistent"), "{e}");
        }
    }

    #[test]
    fn non_positive_sizes_are_rejected() {
        let mut spec = ObjectSpec::builtin("ball").unwrap();
        spec.parts[0].shape = Shape::Sphere { radius: 0.0 };
        assert!(spec.body_mjcf().is_err());
    }
}
