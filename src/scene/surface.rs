//! Distances to an object's original surface (not its convex parts), so that a
//! contact on a hull face that bridges a concavity shows as off the object.

use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;

use super::mesh::ParryVector;
use super::{SceneError, TriangleMesh};

/// A triangle mesh's surface with a bounding-volume hierarchy over its triangles
/// (parry3d's `TriMesh`), for nearest-point queries.
#[derive(Clone)]
pub struct Surface {
    mesh: TriMesh,
}

impl std::fmt::Debug for Surface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Surface")
            .field("triangles", &self.mesh.num_triangles())
            .finish()
    }
}

impl Surface {
    /// The surface of `mesh`'s triangles (any mesh: it need not be closed).
    ///
    /// # Errors
    /// [`SceneError::BadObject`] for a mesh without triangles, with non-finite
    /// coordinates, or with a triangle naming a vertex that does not exist.
    pub fn new(mesh: &TriangleMesh) -> Result<Self, SceneError> {
        let bad = |why: &str| SceneError::BadObject(format!("surface: {why}"));
        if mesh.vertices.iter().flatten().any(|x| !x.is_finite()) {
            return Err(bad("the mesh has non-finite coordinates"));
        }
        if mesh.faces.is_empty() {
            return Err(bad("the mesh has no triangles"));
        }
        let (points, faces) = mesh.to_parry().map_err(|e| bad(&e))?;
        let mesh = TriMesh::new(points, faces).map_err(|e| bad(&format!("{e}")))?;
        Ok(Self { mesh })
    }

    /// The unsigned distance \[m\] from `p` (the mesh's frame, metres) to the nearest
    /// point of the triangles: 0 on the surface, the same inside as outside. A
    /// non-finite `p` gives NaN (never a small distance). Cost: a BVH descent,
    /// O(log n) triangles tested for a mesh of n triangles.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        if p.iter().any(|x| !x.is_finite()) {
            return f64::NAN;
        }
        let point = ParryVector::from_array(p);
        let projection = self.mesh.project_local_point(point, false);
        (point - projection.point).length()
    }

    /// How many triangles the surface has.
    pub fn triangles(&self) -> usize {
        self.mesh.num_triangles()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> TriangleMesh {
        super::super::procedural::procedural("slab").unwrap()
    }

    #[test]
    fn distances_to_a_box_are_exact_inside_and_out() {
        // The slab spans x, y ∈ [−0.045, 0.045], z ∈ [0, 0.03].
        let s = Surface::new(&cube()).unwrap();
        assert_eq!(s.triangles(), 12);
        let cases = [
            ([0.0, 0.0, 0.03], 0.0),
            ([0.0, 0.0, 0.05], 0.02),
            ([0.0, 0.0, 0.01], 0.01),
            ([0.0, 0.04, 0.015], 0.005),
            ([0.055, 0.055, 0.03], 0.01 * 2f64.sqrt()),
            ([-0.045, 0.0, 0.015], 0.0),
        ];
        for (p, want) in cases {
            let got = s.distance(p);
            assert!((got - want).abs() < 1e-12, "{p:?}: {got}, want {want}");
        }
        assert!(s.distance([f64::NAN, 0.0, 0.0]).is_nan());
        assert!(s.distance([f64::INFINITY, 0.0, 0.0]).is_nan());
    }

    #[test]
    fn a_point_in_a_concavity_is_far_from_the_surface() {
        // The torus (R 5 cm, r 1.5 cm, centre at z 1.5 cm): its centre lies 3.5 cm
        // from the tube, though inside the convex hull.
        let torus = super::super::procedural::procedural("torus").unwrap();
        let s = Surface::new(&torus).unwrap();
        let d = s.distance([0.0, 0.0, 0.015]);
        assert!((d - 0.035).abs() < 1e-9, "{d}");
        let hull = Surface::new(&torus.convex_hull().unwrap()).unwrap();
        assert!(hull.distance([0.0, 0.0, 0.015]) < 0.016);
    }

    #[test]
    fn bad_meshes_are_refused() {
        let mut m = cube();
        m.faces.clear();
        assert!(Surface::new(&m).is_err());
        let mut m = cube();
        m.faces[0][0] = 99;
        assert!(Surface::new(&m).is_err());
        let mut m = cube();
        m.vertices[0][1] = f64::NAN;
        let e = Surface::new(&m).unwrap_err().to_string();
        assert!(e.contains("non-finite"), "{e}");
    }
}
