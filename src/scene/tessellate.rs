//! Every object shape as a closed triangle mesh, for tools that take meshes only
//! (the DexGraspBench export), and the mesh's volume and OBJ text.
//!
//! Primitives are tessellated with their vertices on the true surface, so the mesh
//! lies inside the shape: a sphere of radius r as 64 meridians × 32 bands falls short
//! of it by at most r·(1 − cos²(π/64)) ≈ 0.0024·r (0.12 mm for the 5 cm ball), and so
//! do the ellipsoid, the capsule's caps and the cylinder's side (64 segments). A box
//! is exact (12 triangles); a mesh shape is its own vertices and triangles. Every
//! triangle of a tessellated primitive is wound counter-clockwise seen from outside.

use super::{Shape, TriangleMesh};

/// Meridians (segments around the axis) of round shapes.
pub const SEGMENTS: usize = 64;
/// Bands from pole to pole of spheres and ellipsoids (half as many per capsule cap).
pub const BANDS: usize = 32;

impl Shape {
    /// The shape as a triangle mesh in its own frame \[m\]; see the module docs.
    pub fn triangle_mesh(&self) -> TriangleMesh {
        use std::f64::consts::{FRAC_PI_2, PI};
        match self {
            Shape::Sphere { radius } => lathe(&arc(*radius, 0.0, 0.0, PI, BANDS), [1.0; 3]),
            Shape::Ellipsoid { radii } => lathe(&arc(1.0, 0.0, 0.0, PI, BANDS), *radii),
            Shape::Cylinder {
                radius,
                half_height: h,
            } => lathe(
                &[(0.0, *h), (*radius, *h), (*radius, -h), (0.0, -h)],
                [1.0; 3],
            ),
            Shape::Capsule {
                radius,
                half_length: l,
            } => {
                let mut profile = arc(*radius, *l, 0.0, FRAC_PI_2, BANDS / 2);
                profile.extend(arc(*radius, -l, FRAC_PI_2, PI, BANDS / 2));
                lathe(&profile, [1.0; 3])
            }
            Shape::Box { half_extents } => cuboid(*half_extents),
            Shape::Mesh { vertices, faces } => TriangleMesh {
                vertices: vertices.clone(),
                faces: faces.clone(),
            },
        }
    }
}

impl TriangleMesh {
    /// The enclosed volume \[m³\], |Σ a·(b × c)| / 6 over the triangles (a, b, c)
    /// (the divergence theorem; exact for a closed, consistently wound mesh).
    pub fn volume(&self) -> f64 {
        let v = &self.vertices;
        let six_v: f64 = self
            .faces
            .iter()
            .map(|&[a, b, c]| {
                let (a, b, c) = (v[a], v[b], v[c]);
                a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0])
            })
            .sum();
        six_v.abs() / 6.0
    }

    /// Wavefront OBJ text: a comment line `# {comment}`, then `v x y z` per vertex
    /// (shortest round-trip decimals, metres) and `f a b c` per triangle (1-based).
    pub fn to_obj(&self, comment: &str) -> String {
        let mut out = format!("# {comment}\n");
        for [x, y, z] in &self.vertices {
            out += &format!("v {x} {y} {z}\n");
        }
        for [a, b, c] in &self.faces {
            out += &format!("f {} {} {}\n", a + 1, b + 1, c + 1);
        }
        out
    }
}

/// Points `(ρ, z)` of the circular arc of radius `r` centred on the axis at height
/// `z0`, from polar angle `from` to `to` (0 = top) in `steps` steps, both ends included.
fn arc(r: f64, z0: f64, from: f64, to: f64, steps: usize) -> Vec<(f64, f64)> {
    (0..=steps)
        .map(|k| {
            let t = from + (to - from) * k as f64 / steps as f64;
            let rho = if k == 0 && from == 0.0 || k == steps && to == std::f64::consts::PI {
                0.0 // the poles, exactly on the axis
            } else {
                r * t.sin()
            };
            (rho, z0 + r * t.cos())
        })
        .collect()
}

/// The surface of revolution about z of `profile` (`(ρ, z)` from the top pole to the
/// bottom pole, both with ρ = 0), each ring of [`SEGMENTS`] vertices, then scaled
/// by `scale` along x, y, z.
fn lathe(profile: &[(f64, f64)], scale: [f64; 3]) -> TriangleMesh {
    let n = SEGMENTS;
    let rings = &profile[1..profile.len() - 1];
    let (top, bottom) = (profile[0].1, profile[profile.len() - 1].1);
    let mut vertices = vec![[0.0, 0.0, top * scale[2]]];
    for &(rho, z) in rings {
        for j in 0..n {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
            vertices.push([
                rho * phi.cos() * scale[0],
                rho * phi.sin() * scale[1],
                z * scale[2],
            ]);
        }
    }
    vertices.push([0.0, 0.0, bottom * scale[2]]);
    let last = vertices.len() - 1;
    let at = |ring: usize, j: usize| 1 + ring * n + j % n;
    let mut faces = Vec::new();
    for j in 0..n {
        faces.push([0, at(0, j), at(0, j + 1)]);
        for ring in 0..rings.len() - 1 {
            let (a, b) = (at(ring, j), at(ring, j + 1));
            let (c, d) = (at(ring + 1, j + 1), at(ring + 1, j));
            faces.push([a, d, c]);
            faces.push([a, c, b]);
        }
        faces.push([last, at(rings.len() - 1, j + 1), at(rings.len() - 1, j)]);
    }
    TriangleMesh { vertices, faces }
}

/// A box of half-extents `h`: 8 corners, 2 triangles per side.
fn cuboid(h: [f64; 3]) -> TriangleMesh {
    // Corner i has coordinate k at +h[k] when bit k of i is set.
    let vertices = (0..8)
        .map(|i| [0, 1, 2].map(|k| if i >> k & 1 == 1 { h[k] } else { -h[k] }))
        .collect();
    // Each side as 4 corners counter-clockwise seen from outside.
    let sides = [
        [0, 4, 6, 2], // −x
        [1, 3, 7, 5], // +x
        [0, 1, 5, 4], // −y
        [2, 6, 7, 3], // +y
        [0, 2, 3, 1], // −z
        [4, 5, 7, 6], // +z
    ];
    let faces = sides
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    TriangleMesh { vertices, faces }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;
    use std::f64::consts::PI;

    /// Closed (every edge in two triangles, once each way) and wound outward
    /// (each triangle's normal points away from the centre).
    fn assert_closed_and_outward(mesh: &TriangleMesh) {
        let mut edges: HashMap<(usize, usize), i32> = HashMap::new();
        for &[a, b, c] in &mesh.faces {
            for (p, q) in [(a, b), (b, c), (c, a)] {
                *edges.entry((p, q)).or_default() += 1;
            }
            let v = |i: usize| nalgebra::Vector3::from(mesh.vertices[i]);
            let normal = (v(b) - v(a)).cross(&(v(c) - v(a)));
            let centre = (v(a) + v(b) + v(c)) / 3.0;
            assert!(normal.norm() > 0.0, "degenerate triangle {a} {b} {c}");
            assert!(normal.dot(&centre) > 0.0, "inward triangle {a} {b} {c}");
        }
        for (&(p, q), &count) in &edges {
            assert_eq!(count, 1, "edge {p}-{q} used {count} times");
            assert_eq!(edges.get(&(q, p)), Some(&1), "open edge {p}-{q}");
        }
    }

    #[test]
    fn primitives_are_closed_outward_and_near_their_volume() {
        let (r, h) = (0.05, 0.04);
        let cases = [
            (Shape::Sphere { radius: r }, 4.0 / 3.0 * PI * r.powi(3)),
            (
                Shape::Ellipsoid {
                    radii: [0.03, 0.04, 0.05],
                },
                4.0 / 3.0 * PI * 0.03 * 0.04 * 0.05,
            ),
            (
                Shape::Cylinder {
                    radius: r,
                    half_height: h,
                },
                PI * r * r * 2.0 * h,
            ),
            (
                Shape::Capsule {
                    radius: r,
                    half_length: h,
                },
                PI * r * r * 2.0 * h + 4.0 / 3.0 * PI * r.powi(3),
            ),
            (
                Shape::Box {
                    half_extents: [0.01, 0.02, 0.03],
                },
                0.02 * 0.04 * 0.06,
            ),
        ];
        for (shape, exact) in cases {
            let mesh = shape.triangle_mesh();
            assert_closed_and_outward(&mesh);
            let v = mesh.volume();
            assert!(v <= exact * (1.0 + 1e-12), "{shape:?}: {v} > {exact}");
            assert!(v > exact * 0.99, "{shape:?}: {v} vs {exact}");
        }
    }

    #[test]
    fn the_sphere_reaches_its_poles_and_stays_on_its_surface() {
        let mesh = Shape::Sphere { radius: 0.05 }.triangle_mesh();
        assert_eq!(mesh.vertices.len(), 2 + SEGMENTS * (BANDS - 1));
        assert_eq!(mesh.vertices[0], [0.0, 0.0, 0.05]);
        assert_eq!(*mesh.vertices.last().unwrap(), [0.0, 0.0, -0.05]);
        for v in &mesh.vertices {
            let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((r - 0.05).abs() < 1e-15);
        }
    }

    #[test]
    fn obj_text_is_one_based() {
        let obj = Shape::Box {
            half_extents: [1.0; 3],
        }
        .triangle_mesh()
        .to_obj("box");
        assert!(obj.starts_with("# box\nv -1 -1 -1\n"));
        assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), 8);
        assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), 12);
        assert!(obj.contains("\nf 1 5 7\n"));
    }
}
