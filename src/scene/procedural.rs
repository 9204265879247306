//! Our own test set of non-convex objects, generated procedurally: closed,
//! watertight meshes wound counter-clockwise seen from outside (outward normals),
//! in metres, sized for a ~25 cm robot hand on a table.
//!
//! Every object stands on the table plane z = 0 (its lowest point); round objects
//! (mug, bowl, plate, torus) have their axis on z, the others have their bounding box
//! centred in x and y. Resolution is fixed: [`AROUND`] segments around every axis of
//! revolution and along the torus, [`TUBE`] around every swept circle, [`ALONG`]
//! along the handle and the banana, [`CURVE`] per curved profile section. The same
//! name always gives the same mesh, bit for bit.
//!
//! The mug is two closed shells: the body, and a handle whose capped ends are buried
//! in the 5 mm wall (they never reach the inside); every other object is one shell.

use std::f64::consts::PI;

use super::TriangleMesh;

/// The objects of the set, for [`procedural`].
pub const PROCEDURAL_OBJECTS: [&str; 7] =
    ["mug", "bowl", "bracket", "torus", "banana", "plate", "slab"];

/// Segments around each axis of revolution (mug, bowl, plate) and along the torus.
pub const AROUND: usize = 64;
/// Segments around each swept circle (torus, mug handle, banana).
pub const TUBE: usize = 32;
/// Segments along the mug's handle and the banana's centre line.
pub const ALONG: usize = 48;
/// Segments per curved section of a profile (the bowl's walls).
pub const CURVE: usize = 16;

/// The procedural object `name` (one of [`PROCEDURAL_OBJECTS`]), or `None`:
/// - `mug`: body r 4 cm, h 10 cm, wall 5 mm, bottom 6 mm; handle a half torus
///   (centre-line radius 3 cm, tube radius 6 mm) in the x–z plane on the +x side.
/// - `bowl`: r 7 cm, h 5 cm, wall ≈ 5 mm, flat foot r 3 cm.
/// - `bracket`: an L of two 3 cm-thick arms 10 cm long (x and z), 4 cm wide (y).
/// - `torus`: R 5 cm, r 1.5 cm, lying flat (3 cm tall); volume 2π²Rr².
/// - `banana`: a circle swept along an arc 18 cm long (radius 12 cm, 1.5 rad) lying
///   in the x–y plane, radius 6 mm at the ends and 1.75 cm in the middle (3.5 cm thick).
/// - `plate`: r 10 cm, 2 cm tall, 6 mm base, slanted rim.
/// - `slab`: a 9 × 9 × 3 cm box.
pub fn procedural(name: &str) -> Option<TriangleMesh> {
    let mesh = match name {
        "mug" => on_table(mug(), false),
        "bowl" => on_table(revolve(&bowl_profile()), false),
        "bracket" => on_table(bracket(), true),
        "torus" => on_table(torus(0.05, 0.015), false),
        "banana" => on_table(banana(), true),
        "plate" => on_table(revolve(&mm(&PLATE_PROFILE_MM)), false),
        "slab" => on_table(extrude_y(&mm(&SLAB_MM), 0.09), true),
        _ => return None,
    };
    Some(mesh)
}

/// The plate's profile (ρ, z) \[mm\]: base 6 mm thick, a rim slanting up to 2 cm
/// whose wall is 5 mm thick (measured square to the slope).
const PLATE_PROFILE_MM: [[f64; 2]; 7] = [
    [0.0, 0.0],
    [70.0, 0.0],
    [100.0, 16.0],
    [100.0, 20.0],
    [96.9, 20.0],
    [70.6, 6.0],
    [0.0, 6.0],
];

/// The L-bracket's outline (x, z) \[mm\], counter-clockwise, star-shaped from (0, 0).
const BRACKET_MM: [[f64; 2]; 6] = [
    [0.0, 0.0],
    [100.0, 0.0],
    [100.0, 30.0],
    [30.0, 30.0],
    [30.0, 100.0],
    [0.0, 100.0],
];

/// The slab's outline (x, z) \[mm\], counter-clockwise.
const SLAB_MM: [[f64; 2]; 4] = [[0.0, 0.0], [90.0, 0.0], [90.0, 30.0], [0.0, 30.0]];

fn mm(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    points.iter().map(|p| p.map(|x| x * 1e-3)).collect()
}

/// Moves `mesh` so its lowest point is at z = 0 and, if `centre_xy`, its bounding
/// box is centred in x and y.
fn on_table(mut mesh: TriangleMesh, centre_xy: bool) -> TriangleMesh {
    let lo = |k: usize| {
        mesh.vertices
            .iter()
            .map(|v| v[k])
            .fold(f64::INFINITY, f64::min)
    };
    let hi = |k: usize| (mesh.vertices.iter().map(|v| v[k])).fold(f64::NEG_INFINITY, f64::max);
    let mut shift = [0.0, 0.0, -lo(2)];
    if centre_xy {
        shift[0] = -0.5 * (lo(0) + hi(0));
        shift[1] = -0.5 * (lo(1) + hi(1));
    }
    for v in &mut mesh.vertices {
        (0..3).for_each(|k| v[k] += shift[k]);
    }
    mesh
}

/// The surface of revolution about z of the closed profile `profile` ((ρ, z)
/// \[m\], counter-clockwise with the solid on its left), [`AROUND`] segments; points
/// with ρ = 0 are single vertices on the axis and edges along the axis make no faces.
fn revolve(profile: &[[f64; 2]]) -> TriangleMesh {
    let n = AROUND;
    let mut vertices = Vec::new();
    let mut first = Vec::new(); // each profile point's first vertex, and whether on the axis
    for &[rho, z] in profile {
        first.push((vertices.len(), rho == 0.0));
        if rho == 0.0 {
            vertices.push([0.0, 0.0, z]);
            continue;
        }
        for j in 0..n {
            let phi = 2.0 * PI * j as f64 / n as f64;
            vertices.push([rho * phi.cos(), rho * phi.sin(), z]);
        }
    }
    let at = |(start, axis): (usize, bool), j: usize| if axis { start } else { start + j % n };
    let mut faces = Vec::new();
    for k in 0..profile.len() {
        let (p, q) = (first[k], first[(k + 1) % profile.len()]);
        for j in 0..n {
            let (a, b, c, d) = (at(p, j), at(p, j + 1), at(q, j + 1), at(q, j));
            if !p.1 {
                faces.push([a, b, c]);
            }
            if !q.1 {
                faces.push([a, c, d]);
            }
        }
    }
    TriangleMesh { vertices, faces }
}

/// A circle of radius `radii[i]` swept along the planar `path` (normal `binormal`),
/// [`TUBE`] segments around; `closed` joins the last ring to the first, else both
/// ends get flat caps.
fn sweep(path: &[[f64; 3]], radii: &[f64], binormal: [f64; 3], closed: bool) -> TriangleMesh {
    let (m, len) = (TUBE, path.len());
    let mut vertices = Vec::new();
    for (i, (p, r)) in path.iter().zip(radii).enumerate() {
        let (prev, next) = if closed {
            (path[(i + len - 1) % len], path[(i + 1) % len])
        } else {
            (path[i.saturating_sub(1)], path[(i + 1).min(len - 1)])
        };
        let tangent = unit(sub(next, prev));
        let normal = cross(binormal, tangent);
        for k in 0..m {
            let alpha = 2.0 * PI * k as f64 / m as f64;
            let (c, s) = (alpha.cos(), alpha.sin());
            vertices.push([0, 1, 2].map(|d| p[d] + r * (c * normal[d] + s * binormal[d])));
        }
    }
    let at = |i: usize, k: usize| (i % len) * m + k % m;
    let mut faces = Vec::new();
    let rings = if closed { len } else { len - 1 };
    for i in 0..rings {
        for k in 0..m {
            let (a, b, c, d) = (at(i, k), at(i, k + 1), at(i + 1, k + 1), at(i + 1, k));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    if !closed {
        for (i, start) in [(0, true), (len - 1, false)] {
            let centre = vertices.len();
            vertices.push(path[i]);
            for k in 0..m {
                let (x, y) = (at(i, k), at(i, k + 1));
                faces.push(if start {
                    [centre, y, x]
                } else {
                    [centre, x, y]
                });
            }
        }
    }
    TriangleMesh { vertices, faces }
}

/// The polygon `outline` ((x, z) \[m\], counter-clockwise, star-shaped from its first
/// point) extruded `width` along y, centred on y = 0.
fn extrude_y(outline: &[[f64; 2]], width: f64) -> TriangleMesh {
    let n = outline.len();
    // Built in (x, y) extruded along z, then turned +90° about x: (x, y, z) → (x, −z, y).
    let mut vertices = Vec::new();
    for e in [-0.5 * width, 0.5 * width] {
        vertices.extend(outline.iter().map(|&[x, y]| [x, -e, y]));
    }
    let mut faces = Vec::new();
    for k in 1..n - 1 {
        faces.push([0, k + 1, k]);
        faces.push([n, n + k, n + k + 1]);
    }
    for k in 0..n {
        let (a, b) = (k, (k + 1) % n);
        faces.push([a, b, n + b]);
        faces.push([a, n + b, n + a]);
    }
    TriangleMesh { vertices, faces }
}

fn mug() -> TriangleMesh {
    let (r, h, wall, bottom) = (0.04, 0.10, 0.005, 0.006);
    let body = revolve(&[
        [0.0, 0.0],
        [r, 0.0],
        [r, h],
        [r - wall, h],
        [r - wall, bottom],
        [0.0, bottom],
    ]);
    // Half a torus from the bottom end (θ = −90°) to the top end (θ = +90°), both
    // ends square to the wall at its mid-thickness, so their caps stay in the wall.
    let (centre_x, centre_z, radius, tube) = (r - 0.5 * wall, 0.5 * h, 0.03, 0.006);
    let path: Vec<[f64; 3]> = (0..=ALONG)
        .map(|i| {
            let theta = -0.5 * PI + PI * i as f64 / ALONG as f64;
            [
                centre_x + radius * theta.cos(),
                0.0,
                centre_z + radius * theta.sin(),
            ]
        })
        .collect();
    let handle = sweep(&path, &vec![tube; path.len()], [0.0, -1.0, 0.0], false);
    TriangleMesh::concatenated([body, handle])
}

/// The bowl's profile: an outer wall from the foot (ρ 3 cm) curving up to the rim
/// (ρ 7 cm, z 5 cm) and an inner wall 5 mm inside it, as quarter ellipses.
fn bowl_profile() -> Vec<[f64; 2]> {
    let (r, h, wall, foot) = (0.07, 0.05, 0.005, 0.03);
    let quarter = |t: f64| (0.5 * PI * t).sin();
    let rise = |t: f64| 1.0 - (0.5 * PI * t).cos();
    let mut profile = vec![[0.0, 0.0]];
    for i in 0..=CURVE {
        let t = i as f64 / CURVE as f64;
        profile.push([foot + (r - foot) * quarter(t), h * rise(t)]);
    }
    for i in (0..=CURVE).rev() {
        let t = i as f64 / CURVE as f64;
        profile.push([
            foot + (r - wall - foot) * quarter(t),
            wall + (h - wall) * rise(t),
        ]);
    }
    profile.push([0.0, wall]);
    profile
}

fn bracket() -> TriangleMesh {
    extrude_y(&mm(&BRACKET_MM), 0.04)
}

/// A torus of centre-line radius `big` and tube radius `small` about z.
fn torus(big: f64, small: f64) -> TriangleMesh {
    let path: Vec<[f64; 3]> = (0..AROUND)
        .map(|i| {
            let phi = 2.0 * PI * i as f64 / AROUND as f64;
            [big * phi.cos(), big * phi.sin(), 0.0]
        })
        .collect();
    sweep(&path, &vec![small; AROUND], [0.0, 0.0, 1.0], true)
}

fn banana() -> TriangleMesh {
    let (radius, angle, r_end, r_mid) = (0.12, 1.5, 0.006, 0.0175);
    let t = |i: usize| i as f64 / ALONG as f64;
    let path: Vec<[f64; 3]> = (0..=ALONG)
        .map(|i| {
            let phi = angle * (t(i) - 0.5);
            [radius * phi.sin(), -radius * phi.cos(), 0.0]
        })
        .collect();
    let radii: Vec<f64> = (0..=ALONG)
        .map(|i| r_end + (r_mid - r_end) * (PI * t(i)).sin())
        .collect();
    sweep(&path, &radii, [0.0, 0.0, 1.0], false)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    a.map(|x| x / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn object(name: &str) -> TriangleMesh {
        procedural(name).unwrap()
    }

    fn size(mesh: &TriangleMesh) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &mesh.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        (lo, hi)
    }

    /// Every directed edge once and its reverse once: closed and consistently wound.
    fn assert_closed_and_consistent(name: &str, mesh: &TriangleMesh) {
        let mut edges = std::collections::HashMap::new();
        for f in &mesh.faces {
            assert!(
                f[0] != f[1] && f[1] != f[2] && f[0] != f[2],
                "{name}: {f:?}"
            );
            for k in 0..3 {
                *edges.entry((f[k], f[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        for (&(a, b), &count) in &edges {
            assert_eq!(count, 1, "{name}: edge {a}-{b} used {count} times one way");
            assert_eq!(edges.get(&(b, a)), Some(&1), "{name}: edge {a}-{b} is open");
        }
    }

    #[test]
    fn every_object_is_closed_outward_and_on_the_table() {
        for name in PROCEDURAL_OBJECTS {
            let mesh = object(name);
            assert_closed_and_consistent(name, &mesh);
            for piece in mesh.pieces() {
                assert!(
                    piece.signed_volume() > 0.0,
                    "{name}: a piece is wound inward"
                );
            }
            let (lo, _) = size(&mesh);
            assert!(lo[2].abs() < 1e-15, "{name}: lowest point at {}", lo[2]);
            assert_eq!(
                Some(mesh.clone()),
                procedural(name),
                "{name}: deterministic"
            );
            assert!(mesh.clone().checked().is_ok(), "{name}");
        }
        assert_eq!(object("mug").pieces().len(), 2);
        for name in ["bowl", "bracket", "torus", "banana", "plate", "slab"] {
            assert_eq!(object(name).pieces().len(), 1, "{name}");
        }
        assert!(procedural("teapot").is_none());
    }

    #[test]
    fn volumes_match_the_analytic_ones() {
        let close = |name: &str, want: f64, tol: f64| {
            let got = object(name).signed_volume();
            assert!(
                (got / want - 1.0).abs() < tol,
                "{name}: {got} m³, want {want}"
            );
        };
        close("slab", 0.09 * 0.09 * 0.03, 1e-12);
        close("bracket", (0.1 * 0.03 + 0.07 * 0.03) * 0.04, 1e-12);
        // Inscribed polygons fall short: 32 tube segments keep 99.4 % of the area.
        close("torus", 2.0 * PI * PI * 0.05 * 0.015 * 0.015, 0.01);
        let body = &object("mug").pieces()[0];
        let want = PI * (0.04f64.powi(2) * 0.1 - 0.035f64.powi(2) * 0.094);
        let got = body.signed_volume();
        assert!(
            (got / want - 1.0).abs() < 0.005,
            "mug body: {got}, want {want}"
        );
    }

    #[test]
    fn dimensions_are_as_documented() {
        let extent = |name: &str| {
            let (lo, hi) = size(&object(name));
            [0, 1, 2].map(|k| hi[k] - lo[k])
        };
        let near = |name: &str, want: [f64; 3], tol: f64| {
            let got = extent(name);
            assert!(
                (0..3).all(|k| (got[k] - want[k]).abs() < tol),
                "{name}: {got:?}"
            );
        };
        near("slab", [0.09, 0.09, 0.03], 1e-12);
        near("bracket", [0.1, 0.04, 0.1], 1e-12);
        near("torus", [0.13, 0.13, 0.03], 1e-3);
        near("plate", [0.2, 0.2, 0.02], 1e-3);
        near("bowl", [0.14, 0.14, 0.05], 1e-3);
        // Body 8 cm across and 10 cm tall; the handle reaches x = 3.75 + 3 + 0.6 cm.
        near("mug", [0.1135, 0.08, 0.1], 1e-3);
        let banana = extent("banana");
        assert!((banana[2] - 0.035).abs() < 1e-4, "{banana:?}");
        assert!((0.16..0.19).contains(&banana[0]), "{banana:?}");
    }
}
