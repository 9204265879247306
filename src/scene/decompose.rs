//! Convex decomposition of non-convex meshes with parry3d's V-HACD, cached on disk.
//!
//! MuJoCo collides with the convex hull of a mesh, so a mug would be a solid
//! lump; [`decompose`] splits a mesh into convex parts that follow its concavities.
//! Each part is the convex hull of the pieces of the original triangles that lie in
//! one of V-HACD's voxel parts, so every part vertex is on the original surface.

use std::path::{Path, PathBuf};
use std::time::Instant;

use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};
use parry3d_f64::transformation::voxelization::{FillMode, VoxelSet};

use super::mesh::{ParryVector, convex_hull_of};
use super::{SceneError, Surface, TriangleMesh};

/// Most convex parts a decomposition may have ([`DecompositionSettings::max_parts`]
/// may not exceed it): more would make MuJoCo's collision detection slow.
pub const MAX_PARTS: usize = 64;
/// Largest voxel resolution accepted (V-HACD's memory grows with its cube).
pub const MAX_RESOLUTION: u32 = 128;
/// Smallest voxel resolution accepted.
pub const MIN_RESOLUTION: u32 = 16;
/// A piece whose volume is more than this fraction of its hull's is taken as convex:
/// its hull is its one part, without V-HACD.
pub const CONVEX_RATIO: f64 = 0.99;
/// Largest cache file read \[bytes\].
const MAX_CACHE_BYTES: u64 = 16 << 20;
/// What the cache key covers besides the mesh and the settings: the format and the
/// V-HACD implementation (a new one may decompose differently).
const KEY_SALT: &str = "dexgrasp decomposition v1 / parry3d-f64 0.31 V-HACD";

/// How to decompose; see [`Default`] for the defaults and why.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DecompositionSettings {
    /// Voxels along the mesh's longest side, in [[`MIN_RESOLUTION`], [`MAX_RESOLUTION`]].
    pub resolution: u32,
    /// Most parts accepted, in [1, [`MAX_PARTS`]]; more is an error (V-HACD is asked
    /// for at most this many, but may split further).
    pub max_parts: usize,
    /// V-HACD's concavity: how far a part's volume may fall short of its hull's, as a
    /// fraction of the whole hull's volume, in (0, 1]. Smaller: more, tighter parts.
    pub concavity: f64,
    /// V-HACD's stride over candidate cutting planes (1 = try every one), in [1, 16].
    pub plane_downsampling: u32,
    /// V-HACD's stride over voxels when it estimates hulls while cutting, in [1, 16].
    pub hull_downsampling: u32,
}

impl Default for DecompositionSettings {
    /// Resolution 64, concavity 0.01, max_parts 32, downsampling 4 and 4: measured on
    /// the procedural set (`measure_the_procedural_set`), these give 5 to 17 parts per
    /// object in at most ~1 s, with hull surfaces within ~2 mm of the real surface.
    fn default() -> Self {
        Self {
            resolution: 64,
            max_parts: 32,
            concavity: 0.01,
            plane_downsampling: 4,
            hull_downsampling: 4,
        }
    }
}

impl DecompositionSettings {
    /// Rejects settings outside their documented ranges.
    fn checked(&self) -> Result<(), String> {
        let Self {
            resolution: r,
            max_parts: m,
            concavity: c,
            plane_downsampling: p,
            hull_downsampling: h,
        } = *self;
        if !(MIN_RESOLUTION..=MAX_RESOLUTION).contains(&r) {
            return Err(format!(
                "resolution {r} is outside [{MIN_RESOLUTION}, {MAX_RESOLUTION}]"
            ));
        }
        if !(1..=MAX_PARTS).contains(&m) {
            return Err(format!("max_parts {m} is outside [1, {MAX_PARTS}]"));
        }
        if !(c > 0.0 && c <= 1.0) {
            return Err(format!("concavity {c} is outside (0, 1]"));
        }
        if !(1..=16).contains(&p) || !(1..=16).contains(&h) {
            return Err(format!("downsampling {p}, {h} is outside [1, 16]"));
        }
        Ok(())
    }

    fn vhacd(&self) -> VHACDParameters {
        VHACDParameters {
            resolution: self.resolution,
            concavity: self.concavity,
            plane_downsampling: self.plane_downsampling,
            convex_hull_downsampling: self.hull_downsampling,
            alpha: 0.05,
            beta: 0.05,
            convex_hull_approximation: true,
            max_convex_hulls: self.max_parts as u32,
            fill_mode: FillMode::FloodFill {
                detect_cavities: false,
            },
        }
    }
}

/// A mesh as convex parts.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Decomposition {
    /// The parts, each convex, closed, wound outward, in the mesh's frame \[m\].
    pub parts: Vec<TriangleMesh>,
    /// The settings they were made with.
    pub settings: DecompositionSettings,
    /// How long the decomposition took when it was computed \[s\].
    pub seconds: f64,
    /// Whether it was read from the cache rather than computed now.
    #[serde(skip)]
    pub cached: bool,
}

impl Decomposition {
    /// The sum of the parts' volumes \[m³\] (overlaps count twice).
    pub fn volume(&self) -> f64 {
        self.parts.iter().map(TriangleMesh::volume).sum()
    }

    /// How far the parts' surfaces stray from `surface` (the original mesh's) \[m\]: the
    /// largest [`Surface::distance`] over each part triangle's corners, edge midpoints,
    /// centroid and the points of a 4 × 4 barycentric grid. A contact on a part face
    /// can be at most about this far from the real object.
    pub fn max_deviation(&self, surface: &Surface) -> f64 {
        let mut worst: f64 = 0.0;
        for part in &self.parts {
            for &[a, b, c] in &part.faces {
                let (a, b, c) = (part.vertices[a], part.vertices[b], part.vertices[c]);
                for (i, j) in grid(4) {
                    let (u, v, w) = (i as f64 / 4.0, j as f64 / 4.0, (4 - i - j) as f64 / 4.0);
                    let p = [0, 1, 2].map(|k| u * a[k] + v * b[k] + w * c[k]);
                    worst = worst.max(surface.distance(p));
                }
                let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
                worst = worst.max(surface.distance(centroid));
            }
        }
        worst
    }
}

/// The barycentric grid points (i, j) with i + j ≤ n.
fn grid(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..=n).flat_map(move |i| (0..=n - i).map(move |j| (i, j)))
}

/// Where decompositions are cached: `$DEXGRASP_CACHE_DIR` if set (and not empty),
/// else `$XDG_CACHE_HOME/dexgrasp/decompositions`, else
/// `$HOME/.cache/dexgrasp/decompositions`; `None` without any of them.
pub fn cache_dir() -> Option<PathBuf> {
    let var = |name: &str| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("DEXGRASP_CACHE_DIR")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("dexgrasp/decompositions")))
        .or_else(|| var("HOME").map(|d| d.join(".cache/dexgrasp/decompositions")))
}

/// [`decompose_in`] with the cache at [`cache_dir`].
///
/// # Errors
/// As [`decompose_in`].
pub fn decompose(
    mesh: &TriangleMesh,
    settings: &DecompositionSettings,
) -> Result<Decomposition, SceneError> {
    decompose_in(mesh, settings, cache_dir().as_deref())
}

/// Splits the closed `mesh` into convex parts: each of its [`TriangleMesh::pieces`]
/// whose volume is over [`CONVEX_RATIO`] of its hull's is one part (its hull); the rest
/// go through parry3d's V-HACD together. Deterministic. Looks in `cache` first for a
/// file `{key}.json` (key: 128-bit FNV-1a of the vertices, triangles and settings);
/// computes and writes it (atomically) otherwise. A corrupt cache file is ignored and
/// rewritten; a cache that cannot be written is skipped.
///
/// # Errors
/// [`SceneError::BadObject`] for settings out of range, a mesh that fails
/// [`TriangleMesh::read`]'s checks (e.g. non-finite), V-HACD finding no parts or a
/// degenerate one, or more parts than `settings.max_parts`.
pub fn decompose_in(
    mesh: &TriangleMesh,
    settings: &DecompositionSettings,
    cache: Option<&Path>,
) -> Result<Decomposition, SceneError> {
    let bad = |why: String| SceneError::BadObject(format!("decomposition: {why}"));
    settings.checked().map_err(bad)?;
    let mesh = mesh.clone().checked().map_err(bad)?;
    if mesh.faces.is_empty() {
        return Err(bad("the mesh has no triangles".into()));
    }
    let key = format!("{:032x}", cache_key(&mesh, settings));
    let file = cache.map(|dir| dir.join(format!("{key}.json")));
    if let Some(found) = file.as_deref().and_then(|f| read_cache(f, &key, settings)) {
        return Ok(found);
    }
    let start = Instant::now();
    let parts = parts_of(&mesh, settings).map_err(bad)?;
    let decomposition = Decomposition {
        parts,
        settings: *settings,
        seconds: start.elapsed().as_secs_f64(),
        cached: false,
    };
    if let (Some(dir), Some(file)) = (cache, file.as_deref()) {
        write_cache(dir, file, &key, &decomposition);
    }
    Ok(decomposition)
}

/// The convex parts of `mesh` (checked), by the rule of [`decompose_in`].
fn parts_of(
    mesh: &TriangleMesh,
    settings: &DecompositionSettings,
) -> Result<Vec<TriangleMesh>, String> {
    let mut parts = Vec::new();
    let mut concave: Vec<TriangleMesh> = Vec::new();
    for piece in mesh.pieces() {
        match convex_hull_of(&piece.vertices) {
            Ok(hull) if piece.volume() > CONVEX_RATIO * hull.volume() => parts.push(hull),
            Ok(_) => concave.push(piece),
            Err(why) => return Err(format!("a piece of the mesh: {why}")),
        }
    }
    if !concave.is_empty() {
        parts.extend(vhacd_parts(&joined(concave), settings)?);
    }
    if parts.len() > settings.max_parts {
        return Err(format!(
            "needs {} convex parts at concavity {}, more than max_parts {} (raise either)",
            parts.len(),
            settings.concavity,
            settings.max_parts
        ));
    }
    for (k, part) in parts.iter().enumerate() {
        checked_part(part).map_err(|why| format!("part {} of {}: {why}", k + 1, parts.len()))?;
    }
    Ok(parts)
}

/// The meshes as one.
fn joined(meshes: Vec<TriangleMesh>) -> TriangleMesh {
    let mut out = TriangleMesh {
        vertices: Vec::new(),
        faces: Vec::new(),
    };
    for m in meshes {
        let base = out.vertices.len();
        out.vertices.extend(m.vertices);
        out.faces
            .extend(m.faces.iter().map(|f| f.map(|i| i + base)));
    }
    out
}

/// V-HACD's parts of `mesh`, each the hull of the original triangles clipped to the
/// part's surface voxels (or, for a part with none, of its voxels' corners).
fn vhacd_parts(
    mesh: &TriangleMesh,
    settings: &DecompositionSettings,
) -> Result<Vec<TriangleMesh>, String> {
    let (points, faces) = mesh.to_parry()?;
    let params = settings.vhacd();
    let run = || {
        let vhacd = VHACD::decompose(&params, &points, &faces, true);
        let clipped = vhacd.compute_primitive_intersections(&points, &faces);
        (vhacd, clipped)
    };
    let (vhacd, clipped) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(run))
        .map_err(|_| "parry3d's V-HACD failed on this mesh".to_string())?;
    if vhacd.voxel_parts().is_empty() {
        return Err("V-HACD found no parts (is the mesh closed?)".into());
    }
    let hull = |(voxels, surface): (&VoxelSet, Vec<ParryVector>)| {
        let surface: Vec<[f64; 3]> = surface.iter().map(|p| p.to_array()).collect();
        convex_hull_of(&surface).or_else(|_| convex_hull_of(&voxel_corners(voxels)))
    };
    (vhacd.voxel_parts().iter().zip(clipped))
        .map(hull)
        .enumerate()
        .map(|(k, h)| h.map_err(|why| format!("V-HACD part {} is degenerate: {why}", k + 1)))
        .collect()
}

/// The corners of every voxel of `voxels` \[m\].
fn voxel_corners(voxels: &VoxelSet) -> Vec<[f64; 3]> {
    let mut corners = Vec::new();
    for voxel in voxels.voxels() {
        let centre = voxels.origin + voxel.coords.as_dvec3() * voxels.scale;
        for corner in 0..8 {
            let sign = |bit: usize| if corner >> bit & 1 == 1 { 0.5 } else { -0.5 };
            let offset = ParryVector::new(sign(0), sign(1), sign(2)) * voxels.scale;
            corners.push((centre + offset).to_array());
        }
    }
    corners
}

/// Checks that `part` has at least 4 finite vertices, valid triangles, a positive
/// (outward) volume and no vertex outside the plane of any of its triangles.
fn checked_part(part: &TriangleMesh) -> Result<(), String> {
    if part.vertices.len() < 4 || part.faces.len() < 4 {
        return Err(format!(
            "has {} vertices, fewer than 4",
            part.vertices.len()
        ));
    }
    if part.vertices.iter().flatten().any(|x| !x.is_finite()) {
        return Err("has non-finite coordinates".into());
    }
    let n = part.vertices.len();
    if part.faces.iter().flatten().any(|&i| i >= n) {
        return Err("a triangle refers to a vertex that does not exist".into());
    }
    if !(part.signed_volume() > 0.0) {
        return Err("has no volume or is wound inward".into());
    }
    if !is_convex(part) {
        return Err("is not convex".into());
    }
    Ok(())
}

/// Whether no vertex of `part` lies more than 1e-9 × its size outside the plane of
/// any triangle (its faces wound outward).
fn is_convex(part: &TriangleMesh) -> bool {
    let v = &part.vertices;
    let size = (0..3)
        .map(|k| {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[k]), hi.max(p[k]))
                });
            hi - lo
        })
        .fold(0.0, f64::max);
    let tolerance = 1e-9 * size;
    part.faces.iter().all(|&[a, b, c]| {
        let (a, b, c) = (v[a], v[b], v[c]);
        let e1 = [0, 1, 2].map(|k| b[k] - a[k]);
        let e2 = [0, 1, 2].map(|k| c[k] - a[k]);
        let normal = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let length = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
        length <= f64::MIN_POSITIVE
            || v.iter().all(|p| {
                let d: f64 = (0..3).map(|k| normal[k] * (p[k] - a[k])).sum();
                d / length <= tolerance
            })
    })
}

/// 128-bit FNV-1a (offset basis 0x6c62272e07bb014262b821756295c58d, prime 2^88 + 0x13b).
struct Fnv128(u128);

impl Fnv128 {
    const PRIME: u128 = (1 << 88) + 0x13b;

    fn new() -> Self {
        Self(0x6c62272e07bb014262b821756295c58d)
    }

    fn bytes(&mut self, bytes: &[u8]) -> &mut Self {
        for &b in bytes {
            self.0 = (self.0 ^ u128::from(b)).wrapping_mul(Self::PRIME);
        }
        self
    }

    fn u64(&mut self, x: u64) -> &mut Self {
        self.bytes(&x.to_le_bytes())
    }
}

/// The cache key of `mesh` under `settings`: FNV-1a over [`KEY_SALT`], the counts, every
/// coordinate's bits, every index and every setting, all little-endian.
fn cache_key(mesh: &TriangleMesh, settings: &DecompositionSettings) -> u128 {
    let mut h = Fnv128::new();
    h.bytes(KEY_SALT.as_bytes());
    h.u64(mesh.vertices.len() as u64)
        .u64(mesh.faces.len() as u64);
    for x in mesh.vertices.iter().flatten() {
        h.u64(x.to_bits());
    }
    for i in mesh.faces.iter().flatten() {
        h.u64(*i as u64);
    }
    let s = settings;
    h.u64(u64::from(s.resolution)).u64(s.max_parts as u64);
    h.u64(s.concavity.to_bits());
    h.u64(u64::from(s.plane_downsampling))
        .u64(u64::from(s.hull_downsampling));
    h.0
}

/// A cache file: the key and the decomposition.
#[derive(serde::Serialize, serde::Deserialize)]
struct CacheFile {
    key: String,
    decomposition: Decomposition,
}

/// The decomposition cached in `file`, if it is readable, has `key` and `settings`, and
/// every part passes the checks; `None` otherwise.
fn read_cache(file: &Path, key: &str, settings: &DecompositionSettings) -> Option<Decomposition> {
    let bytes = crate::files::read_capped(file, MAX_CACHE_BYTES, "decomposition cache").ok()?;
    let found: CacheFile = serde_json::from_slice(&bytes).ok()?;
    let d = found.decomposition;
    let fits = found.key == key
        && d.settings == *settings
        && !d.parts.is_empty()
        && d.parts.len() <= settings.max_parts
        && d.parts.iter().all(|p| checked_part(p).is_ok());
    fits.then_some(Decomposition { cached: true, ..d })
}

/// Writes `decomposition` to `file` in `dir` atomically; failures are ignored (the
/// cache only saves time).
fn write_cache(dir: &Path, file: &Path, key: &str, decomposition: &Decomposition) {
    let entry = CacheFile {
        key: key.to_string(),
        decomposition: decomposition.clone(),
    };
    if std::fs::create_dir_all(dir).is_ok() {
        let _ = crate::files::write_atomic(file, |w| {
            serde_json::to_writer(w, &entry).map_err(std::io::Error::other)
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::procedural::{PROCEDURAL_OBJECTS, procedural};
    use super::*;

    struct TempDir(PathBuf);

    impl TempDir {
        fn new(label: &str) -> Self {
            let dir = std::env::temp_dir()
                .join(format!("dexgrasp-decompose-{label}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            Self(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn object(name: &str) -> TriangleMesh {
        procedural(name).unwrap()
    }

    #[test]
    fn fnv_128_of_nothing_is_the_offset_basis_and_keys_see_every_change() {
        assert_eq!(
            Fnv128::new().bytes(b"").0,
            0x6c62272e07bb014262b821756295c58d
        );
        let (mesh, s) = (object("slab"), DecompositionSettings::default());
        let key = cache_key(&mesh, &s);
        assert_eq!(key, cache_key(&mesh.clone(), &s));
        let mut moved = mesh.clone();
        moved.vertices[3][1] += 1e-12;
        assert_ne!(key, cache_key(&moved, &s));
        let mut flipped = mesh.clone();
        flipped.faces[0].swap(1, 2);
        assert_ne!(key, cache_key(&flipped, &s));
        let finer = DecompositionSettings {
            concavity: 0.005,
            ..s
        };
        assert_ne!(key, cache_key(&mesh, &finer));
    }

    #[test]
    fn the_non_convex_objects_split_into_convex_parts_on_their_surface() {
        let settings = DecompositionSettings::default();
        for name in ["mug", "bowl", "bracket", "torus"] {
            let mesh = object(name);
            let d = decompose_in(&mesh, &settings, None).unwrap();
            assert!(d.parts.len() >= 2, "{name}: {} parts", d.parts.len());
            assert!(!d.cached);
            let surface = Surface::new(&mesh).unwrap();
            for part in &d.parts {
                assert!(checked_part(part).is_ok() && is_convex(part), "{name}");
                let far = (part.vertices.iter().map(|&p| surface.distance(p))).fold(0.0, f64::max);
                assert!(far < 0.003, "{name}: a part vertex {far} m off the surface");
            }
            let ratio = d.volume() / mesh.volume();
            assert!(
                (0.95..1.6).contains(&ratio),
                "{name}: parts / mesh volume {ratio}"
            );
            let deviation = d.max_deviation(&surface);
            assert!(deviation < 0.006, "{name}: part surfaces {deviation} m off");
        }
    }

    #[test]
    fn a_convex_mesh_is_one_part_without_v_hacd() {
        let slab = object("slab");
        let d = decompose_in(&slab, &DecompositionSettings::default(), None).unwrap();
        assert_eq!(d.parts.len(), 1);
        assert!((d.parts[0].volume() - slab.volume()).abs() < 1e-15);
        assert!(d.seconds < 0.05, "{} s", d.seconds);
    }

    #[test]
    fn too_many_parts_and_bad_input_are_clear_errors() {
        let few = DecompositionSettings {
            max_parts: 1,
            ..Default::default()
        };
        let e = decompose_in(&object("torus"), &few, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("more than max_parts 1") && !e.contains('\n'),
            "{e}"
        );
        let mut nan = object("bracket");
        nan.vertices[2][0] = f64::NAN;
        let e = decompose_in(&nan, &few, None).unwrap_err().to_string();
        assert!(e.contains("non-finite"), "{e}");
        for bad in [
            DecompositionSettings {
                resolution: 4096,
                ..Default::default()
            },
            DecompositionSettings {
                max_parts: MAX_PARTS + 1,
                ..Default::default()
            },
            DecompositionSettings {
                concavity: f64::NAN,
                ..Default::default()
            },
            DecompositionSettings {
                plane_downsampling: 0,
                ..Default::default()
            },
        ] {
            let e = decompose_in(&object("slab"), &bad, None)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("bad object: decomposition:"), "{e}");
        }
    }

    #[test]
    fn the_cache_returns_the_same_parts_and_survives_corruption() {
        let dir = TempDir::new("cache");
        let (mesh, s) = (object("bracket"), DecompositionSettings::default());
        let first = decompose_in(&mesh, &s, Some(&dir.0)).unwrap();
        assert!(!first.cached);
        let again = decompose_in(&mesh, &s, Some(&dir.0)).unwrap();
        assert!(again.cached);
        assert_eq!(again.parts, first.parts);
        assert_eq!(again.seconds, first.seconds);
        let file = dir.0.join(format!("{:032x}.json", cache_key(&mesh, &s)));
        std::fs::write(&file, "{ not json").unwrap();
        let rebuilt = decompose_in(&mesh, &s, Some(&dir.0)).unwrap();
        assert!(!rebuilt.cached);
        assert_eq!(rebuilt.parts, first.parts, "deterministic");
        assert!(
            decompose_in(&mesh, &s, Some(&dir.0)).unwrap().cached,
            "rewritten"
        );
        // A cache folder that cannot be made (under a file) is no error.
        let blocked = file.join("sub");
        assert!(!decompose_in(&mesh, &s, Some(&blocked)).unwrap().cached);
    }

    /// Prints parts, time and fit per object: `cargo test --release --lib
    /// measure_the_procedural_set -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn measure_the_procedural_set() {
        let settings = DecompositionSettings::default();
        for name in PROCEDURAL_OBJECTS {
            let mesh = object(name);
            let d = decompose_in(&mesh, &settings, None).unwrap();
            let surface = Surface::new(&mesh).unwrap();
            println!(
                "{name:8} {:4} triangles  {:2} parts  {:6.3} s  parts/mesh volume {:.3}  max deviation {:.2} mm",
                mesh.faces.len(),
                d.parts.len(),
                d.seconds,
                d.volume() / mesh.volume(),
                d.max_deviation(&surface) * 1e3
            );
        }
    }
}
