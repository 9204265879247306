//! Reading triangle meshes (Wavefront OBJ, STL ASCII and binary) for objects.

use std::path::Path;

use super::SceneError;

/// A triangle mesh: vertices \[m\] and triangles (vertex indices).
#[derive(Debug, Clone, PartialEq)]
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
        let bytes = crate::files::read_capped(path, crate::files::MAX_MESH_BYTES, "mesh file")?;
        let bad = |why: String| SceneError::BadObject(format!("mesh {}: {why}", path.display()));
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let mesh = match ext.as_deref() {
            Some("obj") => parse_obj(&String::from_utf8_lossy(&bytes)).map_err(bad)?,
            Some("stl") => parse_stl(&bytes).map_err(bad)?,
            _ => return Err(bad("the file must end in .obj or .stl".into())),
        };
        mesh.checked().map_err(bad)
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
}
