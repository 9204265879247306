//! Reading triangle meshes (Wavefront OBJ, STL ASCII and binary) for objects.

use std::path::Path;

use super::SceneError;

/// A triangle mesh: vertices \[m\] and triangles (vertex indices).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TriangleMesh {
    /// Vertices.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles.
    pub faces: Vec<[usize; 3]>,
}

/// Most vertices accepted.
const MAX_VERTICES: usize = 200_000;

impl TriangleMesh {
    /// Reads an `.obj` or `.stl` file (by extension), of at most
    /// [`MAX_MESH_BYTES`](crate::files::MAX_MESH_BYTES) (64 MiB) and 200 000 vertices.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        Ok(Self::read_grouped(path)?.0)
    }

    /// [`TriangleMesh::read`], with the face ranges of an OBJ's `o`/`g` groups (one
    /// range of all faces for an STL).
    fn read_grouped(path: &Path) -> Result<(Self, Vec<std::ops::Range<usize>>), SceneError> {
        let bytes = crate::files::read_capped(path, crate::files::MAX_MESH_BYTES, "mesh file")?;
        let bad = |why: String| SceneError::BadObject(format!("mesh {}: {why}", path.display()));
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let (mesh, groups) = match ext.as_deref() {
            Some("obj") => {
                let text = String::from_utf8_lossy(&bytes);
                (parse_obj(&text).map_err(bad)?, obj_groups(&text))
            }
            Some("stl") => {
                let mesh = parse_stl(&bytes).map_err(bad)?;
                let all = std::iter::once(0..mesh.faces.len()).collect();
                (mesh, all)
            }
            _ => return Err(bad("the file must end in .obj or .stl".into())),
        };
        Ok((mesh.checked().map_err(bad)?, groups))
    }

    /// Rejects meshes MuJoCo cannot hull: fewer than 4 vertices, non-finite
    /// coordinates, bad indices, or all vertices in a plane.
    pub(super) fn checked(self) -> Result<Self, String> {
        if self.vertices.len() < 4 {
            return Err(format!(
                "needs at least 4 vertices, has {}",
                self.vertices.len()
            ));
        }
        if self.vertices.len() > MAX_VERTICES {
            return Err(format!(
                "has {} vertices, more than {MAX_VERTICES}",
                self.vertices.len()
            ));
        }
        if self.vertices.iter().flatten().any(|v| !v.is_finite()) {
            return Err("has non-finite coordinates".into());
        }
        if let Some(f) = self
            .faces
            .iter()
            .find(|f| f.iter().any(|&i| i >= self.vertices.len()))
        {
            return Err(format!("face {f:?} refers to a vertex that does not exist"));
        }
        let (lo, hi) = bounds(&self.vertices);
        if (0..3).any(|k| hi[k] - lo[k] <= 1e-9) {
            return Err("is flat (no volume)".into());
        }
        Ok(self)
    }

    /// Reads an `.obj` or `.stl` file as [`TriangleMesh::read`] does, split into its
    /// pieces: an OBJ's `o`/`g` groups (as V-HACD and CoACD write one `o` per hull),
    /// each split further by [`TriangleMesh::pieces`]; an STL by [`TriangleMesh::pieces`].
    ///
    /// # Errors
    /// As [`TriangleMesh::read`], and [`SceneError::BadObject`] for a piece with fewer
    /// than 4 vertices or no volume.
    pub fn read_pieces(path: &Path) -> Result<Vec<Self>, SceneError> {
        let bad = |why: String| SceneError::BadObject(format!("mesh {}: {why}", path.display()));
        let (mesh, groups) = Self::read_grouped(path)?;
        let mut pieces = Vec::new();
        for range in groups {
            let faces = (mesh.faces.get(range)).ok_or_else(|| bad("bad `o`/`g` groups".into()))?;
            pieces.extend(mesh.with_faces(faces).pieces());
        }
        let count = pieces.len();
        let check = |(k, p): (usize, Self)| {
            p.checked()
                .map_err(|why| bad(format!("piece {} of {count} {why}", k + 1)))
        };
        pieces.into_iter().enumerate().map(check).collect()
    }

    /// The connected components: triangles that share a vertex are in one piece, and
    /// vertices equal within [`WELD_TOLERANCE`] (1e-9 m) in each coordinate count as one
    /// (so files that repeat vertices per triangle or per piece split right). Each piece
    /// is re-indexed, keeping only its vertices; pieces come in the order of their first
    /// triangle. Triangles naming a vertex that does not exist are left out. Pieces that
    /// merely touch (share a vertex) stay one: use [`TriangleMesh::read_pieces`] for
    /// files that keep them apart by `o`/`g` groups.
    pub fn pieces(&self) -> Vec<Self> {
        let n = self.vertices.len();
        let canon = weld(&self.vertices);
        let valid: Vec<[usize; 3]> = (self.faces.iter())
            .filter(|f| f.iter().all(|&i| i < n))
            .map(|f| f.map(|i| canon[i]))
            .collect();
        let mut sets = DisjointSets::new(n);
        for &[a, b, c] in &valid {
            sets.union(a, b);
            sets.union(a, c);
        }
        let mut piece_of_root = std::collections::HashMap::new();
        let mut pieces: Vec<Vec<[usize; 3]>> = Vec::new();
        for f in valid {
            let root = sets.find(f[0]);
            let k = *piece_of_root.entry(root).or_insert_with(|| {
                pieces.push(Vec::new());
                pieces.len() - 1
            });
            pieces[k].push(f);
        }
        pieces.iter().map(|faces| self.with_faces(faces)).collect()
    }

    /// The mesh of `faces` (indices into `self.vertices`, all valid), re-indexed to
    /// the vertices they use, in order of first use.
    fn with_faces(&self, faces: &[[usize; 3]]) -> Self {
        let mut local = std::collections::HashMap::new();
        let mut vertices = Vec::new();
        let faces = (faces.iter())
            .map(|f| {
                f.map(|i| {
                    *local.entry(i).or_insert_with(|| {
                        vertices.push(self.vertices[i]);
                        vertices.len() - 1
                    })
                })
            })
            .collect();
        Self { vertices, faces }
    }

    /// The signed enclosed volume \[m³\], Σ a·(b × c) / 6 over the triangles (a, b, c)
    /// (the divergence theorem): positive when the triangles are wound counter-clockwise
    /// seen from outside (outward normals), negative when inward; [`TriangleMesh::volume`]
    /// is its magnitude. Triangles naming a vertex that does not exist count 0.
    pub fn signed_volume(&self) -> f64 {
        let v = &self.vertices;
        let det = |&[a, b, c]: &[usize; 3]| -> f64 {
            let (Some(a), Some(b), Some(c)) = (v.get(a), v.get(b), v.get(c)) else {
                return 0.0;
            };
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0])
        };
        self.faces.iter().map(det).sum::<f64>() / 6.0
    }

    /// The convex hull of the vertices (parry3d's `try_convex_hull`), wound with outward
    /// normals, in the same frame.
    ///
    /// # Errors
    /// [`SceneError::BadObject`] for fewer than 4 vertices, non-finite coordinates, or
    /// vertices all in a plane (the hull has no volume).
    pub fn convex_hull(&self) -> Result<Self, SceneError> {
        let bad = |why: String| SceneError::BadObject(format!("convex hull: {why}"));
        convex_hull_of(&self.vertices).map_err(bad)
    }

    /// How convex the mesh is: [`TriangleMesh::volume`] ÷ the volume of
    /// [`TriangleMesh::convex_hull`], in (0, 1] for a closed mesh (1 when convex).
    ///
    /// # Errors
    /// As [`TriangleMesh::convex_hull`].
    pub fn convexity(&self) -> Result<f64, SceneError> {
        let hull = self.convex_hull()?;
        Ok(self.volume() / hull.volume())
    }

    /// The mesh as parry3d's vertices and `u32` triangles.
    ///
    /// # Errors
    /// A message for a triangle naming a vertex that does not exist.
    pub(super) fn to_parry(&self) -> Result<(Vec<ParryVector>, Vec<[u32; 3]>), String> {
        let n = self.vertices.len();
        let points = self.vertices.iter().map(|&p| ParryVector::from_array(p));
        let index = |i: usize| u32::try_from(i).ok().filter(|_| i < n);
        let faces = (self.faces.iter())
            .map(|f| {
                let [a, b, c] = f.map(index);
                Some([a?, b?, c?])
            })
            .collect::<Option<Vec<_>>>()
            .ok_or("a triangle refers to a vertex that does not exist")?;
        Ok((points.collect(), faces))
    }

    /// The mesh scaled by `s` about the origin.
    pub fn scaled(&self, s: f64) -> Self {
        Self {
            vertices: self.vertices.iter().map(|v| v.map(|x| x * s)).collect(),
            faces: self.faces.clone(),
        }
    }

    /// The meshes as one: their vertices in order, each one's triangles
    /// re-indexed to them (closed shells stay closed shells).
    pub fn concatenated(meshes: impl IntoIterator<Item = TriangleMesh>) -> Self {
        let mut out = Self {
            vertices: Vec::new(),
            faces: Vec::new(),
        };
        for mesh in meshes {
            let base = out.vertices.len();
            out.vertices.extend(mesh.vertices);
            out.faces
                .extend(mesh.faces.iter().map(|f| f.map(|i| i + base)));
        }
        out
    }

    /// The same mesh with its bounding box centred on the origin.
    pub fn centred(mut self) -> Self {
        let (lo, hi) = bounds(&self.vertices);
        let c = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        for v in &mut self.vertices {
            for k in 0..3 {
                v[k] -= c[k];
            }
        }
        self
    }
}

/// Vertices closer than this in every coordinate \[m\] are one vertex in
/// [`TriangleMesh::pieces`].
pub const WELD_TOLERANCE: f64 = 1e-9;

/// parry3d's 3-vector (f64).
pub(super) type ParryVector = parry3d_f64::math::Vector;

/// The convex hull of `points` by parry3d, outward-wound, checked: positive volume,
/// convex, holding every point (within 1e-9 × the size, plus the snap). parry3d's
/// quickhull can stop early on many duplicate or coplanar points, so the points are
/// deduplicated and, if a hull fails the checks, tried again snapped to grids of 1e-8,
/// 1e-6 and 1e-4 × the size (at most 10 µm for a 10 cm object).
pub(super) fn convex_hull_of(points: &[[f64; 3]]) -> Result<TriangleMesh, String> {
    if points.len() < 4 {
        return Err(format!("needs at least 4 vertices, has {}", points.len()));
    }
    if points.iter().flatten().any(|v| !v.is_finite()) {
        return Err("has non-finite coordinates".into());
    }
    let extent = size(points);
    if extent.is_nan() || extent <= 0.0 {
        return Err("the vertices are all in one point".into());
    }
    let mut why = String::new();
    for relative in [0.0, 1e-8, 1e-6, 1e-4] {
        let snap = relative * extent;
        match parry_hull(&snapped(points, snap)) {
            Ok(hull) => {
                let tolerance = 1e-9 * extent + 2.0 * snap;
                if hull.signed_volume() <= 1e-12 * extent.powi(3) {
                    return Err("the vertices are all in a plane (no volume)".into());
                }
                let out = outside(&hull, points);
                if out <= tolerance && outside(&hull, &hull.vertices) <= tolerance {
                    return Ok(hull);
                }
                why = format!("parry3d's hull leaves a point {out:.1e} m outside");
            }
            Err(e) => why = e,
        }
    }
    Err(why)
}

/// parry3d's convex hull of `points`, wound outward.
fn parry_hull(points: &[[f64; 3]]) -> Result<TriangleMesh, String> {
    if points.len() < 4 {
        return Err("the vertices are all in a plane (no volume)".into());
    }
    let input: Vec<ParryVector> = points.iter().map(|&p| ParryVector::from_array(p)).collect();
    let guarded = std::panic::catch_unwind(|| parry3d_f64::transformation::try_convex_hull(&input));
    let (vertices, faces) = guarded
        .map_err(|_| "parry3d's convex hull failed".to_string())?
        .map_err(|e| format!("parry3d's convex hull failed: {e}"))?;
    let mut hull = TriangleMesh {
        vertices: vertices.iter().map(|v| v.to_array()).collect(),
        faces: faces.iter().map(|f| f.map(|i| i as usize)).collect(),
    };
    if hull.signed_volume() < 0.0 {
        hull.faces.iter_mut().for_each(|f| f.swap(1, 2));
    }
    Ok(hull)
}

/// `points` rounded to a grid of `step` \[m\] (none for 0), duplicates left out, in
/// order of first appearance.
fn snapped(points: &[[f64; 3]], step: f64) -> Vec<[f64; 3]> {
    let round = |p: [f64; 3]| {
        if step > 0.0 {
            p.map(|x| (x / step).round() * step)
        } else {
            p
        }
    };
    let mut seen = std::collections::HashSet::new();
    (points.iter())
        .map(|&p| round(p))
        .filter(|p| seen.insert(p.map(f64::to_bits)))
        .collect()
}

/// The largest distance \[m\] of one of `points` outside the plane of a triangle of
/// `mesh` (wound outward; triangles of area under 1e-12 × size² skipped): ≤ 0 when
/// every point is inside a convex mesh.
pub(super) fn outside(mesh: &TriangleMesh, points: &[[f64; 3]]) -> f64 {
    let v = &mesh.vertices;
    let extent = size(v);
    let mut worst = f64::NEG_INFINITY;
    for &[a, b, c] in &mesh.faces {
        let (Some(a), Some(b), Some(c)) = (v.get(a), v.get(b), v.get(c)) else {
            return f64::INFINITY;
        };
        let e1 = [0, 1, 2].map(|k| b[k] - a[k]);
        let e2 = [0, 1, 2].map(|k| c[k] - a[k]);
        let normal = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let length = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
        if length <= 2e-12 * extent * extent {
            continue;
        }
        for p in points {
            let d: f64 = (0..3).map(|k| normal[k] * (p[k] - a[k])).sum();
            worst = worst.max(d / length);
        }
    }
    worst
}

/// The longest side of the bounding box of `points` \[m\] (0 for none).
pub(super) fn size(points: &[[f64; 3]]) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    let (lo, hi) = bounds(points);
    (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max)
}

/// For each vertex, the index of the first vertex equal to it within [`WELD_TOLERANCE`]
/// in every coordinate (itself if none), found through a grid of that cell size.
fn weld(vertices: &[[f64; 3]]) -> Vec<usize> {
    let cell = |v: &[f64; 3]| v.map(|x| (x / WELD_TOLERANCE).floor() as i64);
    let mut grid: std::collections::HashMap<[i64; 3], Vec<usize>> = Default::default();
    let mut canon = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let c = cell(v);
        let near = |j: usize| (0..3).all(|k| (vertices[j][k] - v[k]).abs() <= WELD_TOLERANCE);
        let mut found = None;
        'search: for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let key = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    if let Some(j) = grid
                        .get(&key)
                        .and_then(|l| l.iter().copied().find(|&j| near(j)))
                    {
                        found = Some(j);
                        break 'search;
                    }
                }
            }
        }
        canon.push(found.unwrap_or_else(|| {
            grid.entry(c).or_default().push(i);
            i
        }));
    }
    canon
}

/// Union-find over vertex indices (path halving, union by index).
struct DisjointSets(Vec<usize>);

impl DisjointSets {
    fn new(n: usize) -> Self {
        Self((0..n).collect())
    }

    fn find(&mut self, mut i: usize) -> usize {
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }

    fn union(&mut self, a: usize, b: usize) {
        let (a, b) = (self.find(a), self.find(b));
        self.0[a.max(b)] = a.min(b);
    }
}

/// The face ranges of an OBJ's `o`/`g` groups, in order (faces before the first group
/// are a group of their own; empty groups are left out). Counts faces as
/// [`parse_obj`] makes them (a polygon of n corners is n − 2 triangles).
fn obj_groups(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut starts = vec![0];
    let mut count = 0;
    for line in text.lines() {
        let mut fields = line.split_whitespace();
        match fields.next() {
            Some("o" | "g") => starts.push(count),
            Some("f") => count += fields.count().saturating_sub(2),
            _ => {}
        }
    }
    starts.push(count);
    (starts.windows(2))
        .map(|w| w[0]..w[1])
        .filter(|r| !r.is_empty())
        .collect()
}

fn bounds(vertices: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in vertices {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    (lo, hi)
}

fn numbers<const N: usize>(fields: &[&str], line: usize) -> Result<[f64; N], String> {
    let mut out = [0.0; N];
    for (k, slot) in out.iter_mut().enumerate() {
        *slot = fields
            .get(k)
            .and_then(|f| f.parse().ok())
            .ok_or_else(|| format!("line {line}: expected {N} numbers"))?;
    }
    Ok(out)
}

/// OBJ: `v x y z` vertices and `f a b c …` faces (1-based, `a/b/c` forms and
/// negative indices allowed), polygons split into triangle fans.
fn parse_obj(text: &str) -> Result<TriangleMesh, String> {
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        match fields.first() {
            Some(&"v") => vertices.push(numbers::<3>(&fields[1..], n + 1)?),
            Some(&"f") => {
                let idx: Vec<usize> = fields[1..]
                    .iter()
                    .map(|f| obj_index(f, vertices.len(), n + 1))
                    .collect::<Result<_, _>>()?;
                for k in 1..idx.len().saturating_sub(1) {
                    faces.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(TriangleMesh { vertices, faces })
}

fn obj_index(field: &str, count: usize, line: usize) -> Result<usize, String> {
    let first = field.split('/').next().unwrap_or("");
    let i: i64 = first
        .parse()
        .map_err(|_| format!("line {line}: bad face index `{field}`"))?;
    let resolved = if i < 0 { count as i64 + i } else { i - 1 };
    usize::try_from(resolved).map_err(|_| format!("line {line}: face index {i} out of range"))
}

/// STL, ASCII (`solid …`) or binary; identical vertices are merged.
fn parse_stl(bytes: &[u8]) -> Result<TriangleMesh, String> {
    let triangles = if bytes.starts_with(b"solid") && bytes.windows(6).any(|w| w == b"vertex") {
        stl_ascii(&String::from_utf8_lossy(bytes))?
    } else {
        stl_binary(bytes)?
    };
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut faces = Vec::new();
    for t in triangles {
        let f = t.map(|v| {
            let key = v.map(f64::to_bits);
            *index.entry(key).or_insert_with(|| {
                vertices.push(v);
                vertices.len() - 1
            })
        });
        faces.push(f);
    }
    Ok(TriangleMesh { vertices, faces })
}

fn stl_ascii(text: &str) -> Result<Vec<[[f64; 3]; 3]>, String> {
    let mut corners = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.first() == Some(&"vertex") {
            corners.push(numbers::<3>(&fields[1..], n + 1)?);
        }
    }
    if corners.len() % 3 != 0 {
        return Err("the number of vertices is not a multiple of 3".into());
    }
    Ok(corners.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

fn stl_binary(bytes: &[u8]) -> Result<Vec<[[f64; 3]; 3]>, String> {
    let count = bytes
        .get(80..84)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        .ok_or("too short for a binary STL")?;
    if bytes.len() < 84 + 50 * count {
        return Err(format!("says {count} triangles but is too short for them"));
    }
    let f32_at =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
    Ok((0..count)
        .map(|t| {
            let base = 84 + 50 * t + 12;
            [0, 1, 2].map(|v| [0, 1, 2].map(|k| f32_at(base + 12 * v + 4 * k)))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: &str =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1/1 3/3 4/4\nf -3 -2 -1\n";

    #[test]
    fn obj_with_slashes_and_negative_indices() {
        let m = parse_obj(TETRA).unwrap().checked().unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.faces[3], [1, 2, 3]);
        let c = m.centred();
        assert_eq!(c.vertices[0], [-0.5, -0.5, -0.5]);
    }

    #[test]
    fn stl_ascii_and_binary_agree() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid t\n";
        let a = parse_stl(ascii.as_bytes()).unwrap();
        let mut bin = vec![0u8; 80];
        bin.extend(2u32.to_le_bytes());
        for tri in [
            [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]],
            [[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]],
        ] {
            bin.extend([0u8; 12]);
            for v in tri {
                for x in v {
                    bin.extend((x as f32).to_le_bytes());
                }
            }
            bin.extend([0u8; 2]);
        }
        let b = parse_stl(&bin).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.vertices.len(), 4);
    }

    #[test]
    fn malformed_meshes_are_rejected() {
        assert!(parse_obj("v 0 0\n").is_err());
        assert!(parse_obj("v 0 0 0\nf 1 x 2\n").is_err());
        assert!(
            parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n")
                .unwrap()
                .checked()
                .is_err(),
            "flat"
        );
        assert!(
            parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 9\n")
                .unwrap()
                .checked()
                .is_err()
        );
        assert!(stl_binary(&[0u8; 10]).is_err());
    }

    /// Two unit cubes' OBJ text, one `o` each, every vertex written per piece; the
    /// second at `x0` (touching the first at x0 = 1).
    fn two_cubes(x0: f64) -> String {
        let mut text = String::new();
        for (k, x) in [0.0, x0].into_iter().enumerate() {
            text += &format!("o hull_{k}\n");
            for c in 0..8 {
                let (dx, dy, dz) = ((c & 1) as f64, (c >> 1 & 1) as f64, (c >> 2 & 1) as f64);
                text += &format!("v {} {dy} {dz}\n", x + dx);
            }
            for f in [
                "1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6",
            ] {
                let idx: Vec<String> = (f.split(' '))
                    .map(|i| (i.parse::<usize>().unwrap() + 8 * k).to_string())
                    .collect();
                text += &format!("f {}\n", idx.join(" "));
            }
        }
        text
    }

    fn write_temp(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("dexgrasp-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn pieces_are_components_with_repeated_vertices_welded() {
        let apart = parse_obj(&two_cubes(3.0)).unwrap();
        let pieces = apart.pieces();
        assert_eq!(pieces.len(), 2);
        for p in &pieces {
            assert_eq!((p.vertices.len(), p.faces.len()), (8, 12));
            assert!((p.signed_volume() - 1.0).abs() < 1e-12);
        }
        // A triangle soup (every triangle with its own vertices, off by < 1e-9 m) is one.
        let cube = &pieces[0];
        let mut soup = TriangleMesh {
            vertices: Vec::new(),
            faces: Vec::new(),
        };
        for (t, f) in cube.faces.iter().enumerate() {
            for &i in f {
                let jitter = if t % 2 == 0 { 4e-10 } else { -4e-10 };
                soup.vertices.push(cube.vertices[i].map(|x| x + jitter));
            }
            soup.faces.push([3 * t, 3 * t + 1, 3 * t + 2]);
        }
        let welded = soup.pieces();
        assert_eq!(welded.len(), 1);
        assert_eq!(welded[0].vertices.len(), 8);
        // Touching pieces merge by components; `o` groups keep them apart.
        let touching = two_cubes(1.0);
        assert_eq!(parse_obj(&touching).unwrap().pieces().len(), 1);
        let path = write_temp("touching.obj", &touching);
        let read = TriangleMesh::read_pieces(&path).unwrap();
        assert_eq!(read.len(), 2);
        assert!(read.iter().all(|p| p.convexity().unwrap() > 0.999_999));
        let stray = format!("{TETRA}v 5 0 0\nv 6 0 0\nv 5 1 0\nf 5 6 7\n");
        let e = TriangleMesh::read_pieces(&write_temp("stray.obj", &stray)).unwrap_err();
        assert!(e.to_string().contains("piece 2 of 2"), "{e}");
        std::fs::remove_dir_all(path.parent().unwrap()).ok();
    }

    #[test]
    fn hulls_volumes_and_convexity() {
        let cube = &parse_obj(&two_cubes(3.0)).unwrap().pieces()[0];
        let hull = cube.convex_hull().unwrap();
        assert!((hull.signed_volume() - 1.0).abs() < 1e-12);
        let mut inward = cube.clone();
        inward.faces.iter_mut().for_each(|f| f.swap(1, 2));
        assert!((inward.signed_volume() + 1.0).abs() < 1e-12);
        assert!((inward.volume() - 1.0).abs() < 1e-12);
        // An L of three unit cubes: its hull (a 2 × 2 × 1 box less a corner prism) is 3.5.
        let l = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nv 0 0 1\nv 2 0 1\nv 2 1 1\nv 1 1 1\nv 1 2 1\nv 0 2 1\nf 1 6 5 4 3 2\nf 7 8 9 10 11 12\nf 1 2 8 7\nf 2 3 9 8\nf 3 4 10 9\nf 4 5 11 10\nf 5 6 12 11\nf 6 1 7 12\n";
        let l = parse_obj(l).unwrap();
        assert!((l.signed_volume() - 3.0).abs() < 1e-12);
        assert!((l.convexity().unwrap() - 3.0 / 3.5).abs() < 1e-12);
        let flat = TriangleMesh {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
            faces: vec![[0, 1, 2]],
        };
        let e = flat.convex_hull().unwrap_err().to_string();
        assert!(e.contains("plane") && !e.contains('\n'), "{e}");
        let mut nan = cube.clone();
        nan.vertices[0][0] = f64::NAN;
        assert!(
            nan.convex_hull()
                .unwrap_err()
                .to_string()
                .contains("non-finite")
        );
    }
}
