//! Convex decomposition of non-convex meshes with parry3d's V-HACD, cached on disk.
//!
//! MuJoCo collides with the convex hull of a mesh, so a mug would be a solid
//! lump; [`decompose`] splits a mesh into convex parts that follow its concavities.
//! Each part is the convex hull of the original triangles clipped to one of V-HACD's
//! voxel parts and of the corners of its voxels that lie wholly inside the solid, so
//! every part vertex is on the original surface or inside it; parts overlap by up to
//! a voxel. Contacts should still be checked against the original surface
//! ([`Surface::distance`]): a hull face can bridge a concavity.

use std::path::{Path, PathBuf};
use std::time::Instant;

use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};
use parry3d_f64::transformation::voxelization::{FillMode, VoxelSet};

use super::mesh::{ParryVector, convex_hull_of, outside, size};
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
/// Most times [`DecompositionSettings::tolerance`] halves the concavity.
pub const MAX_REFINEMENTS: usize = 3;
/// Largest cache file read \[bytes\].
const MAX_CACHE_BYTES: u64 = 16 << 20;
/// What the cache key covers besides the mesh and the settings: the format and the
/// V-HACD implementation (a new one may decompose differently).
const KEY_SALT: &str = "dexgrasp decomposition v2 / parry3d-f64 0.31 V-HACD";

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
    /// Refinement target \[m\], ≥ 0: while the parts stray farther than this from the
    /// surface ([`Decomposition::max_deviation`]), V-HACD runs again at half the
    /// concavity, at most [`MAX_REFINEMENTS`] times, keeping the last result within
    /// `max_parts`.
    pub tolerance: f64,
}

impl Default for DecompositionSettings {
    /// Resolution 64, concavity 0.01 (refined down to 0.00125), max_parts 32,
    /// downsampling 4, tolerance 2 mm. Measured on the procedural set
    /// (`measure_the_procedural_set`): 3 to 27 parts, ≤ 5 s each on a loaded 2-core
    /// machine; bracket, torus and banana within 2 mm, the thin-walled mug, bowl and
    /// plate 4.3 to 7.3 mm (V-HACD's concavity is a volume, so thin walls need many
    /// parts: 64 gives 3.3 to 4.3 mm). Resolution 128 costs 3 to 10 × the time for
    /// little gain.
    fn default() -> Self {
        Self {
            resolution: 64,
            max_parts: 32,
            concavity: 0.01,
            plane_downsampling: 4,
            hull_downsampling: 4,
            tolerance: 0.002,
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
            tolerance: t,
        } = *self;
        if !(t >= 0.0 && t.is_finite()) {
            return Err(format!("tolerance {t} m is not a finite distance ≥ 0"));
        }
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
    /// The V-HACD concavity the parts were made at (`settings.concavity` halved once per
    /// refinement).
    pub concavity: f64,
    /// Their [`Decomposition::max_deviation`] from the mesh's surface \[m\].
    pub deviation: f64,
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

    /// How far the boundary of the parts' union strays from `surface` (the original
    /// mesh's) \[m\]: the largest [`Surface::distance`] over points sampled on the part
    /// triangles (a barycentric grid of 4 × 4 steps and the centroid) that are not inside
    /// another part. Contacts with the parts are at most about this far from the object.
    pub fn max_deviation(&self, surface: &Surface) -> f64 {
        self.worst_point(surface).map_or(0.0, |(d, _)| d)
    }

    /// The sample of [`Decomposition::max_deviation`] farthest from `surface`, with its
    /// distance \[m\] (`None` without parts).
    pub fn worst_point(&self, surface: &Surface) -> Option<(f64, [f64; 3])> {
        worst_point(&self.parts, surface)
    }
}

/// [`Decomposition::worst_point`] of `parts`: every sample's distance first, then the
/// farthest sample that no other part holds.
fn worst_point(parts: &[TriangleMesh], surface: &Surface) -> Option<(f64, [f64; 3])> {
    let mut samples = Vec::new();
    for (k, part) in parts.iter().enumerate() {
        for &[a, b, c] in &part.faces {
            let (a, b, c) = (part.vertices[a], part.vertices[b], part.vertices[c]);
            let at = |u: f64, v: f64| {
                let w = 1.0 - u - v;
                [0, 1, 2].map(|k| u * a[k] + v * b[k] + w * c[k])
            };
            let points = (grid(4).map(|(i, j)| at(i as f64 / 4.0, j as f64 / 4.0)))
                .chain([at(1.0 / 3.0, 1.0 / 3.0)]);
            samples.extend(points.map(|p| (surface.distance(p), p, k)));
        }
    }
    samples.sort_by(|x, y| y.0.total_cmp(&x.0));
    let inside_another = |p: [f64; 3], k: usize| {
        (parts.iter().enumerate()).any(|(j, other)| j != k && outside(other, &[p]) <= 1e-9)
    };
    (samples.into_iter())
        .find(|&(_, p, k)| !inside_another(p, k))
        .map(|(d, p, _)| (d, p))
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
/// whose volume is over [`CONVEX_RATIO`] of its hull's is one part (its hull); each other
/// goes through parry3d's V-HACD, refined as [`DecompositionSettings::tolerance`]
/// says. Deterministic. Looks in `cache` first for a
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
    let found = parts_of(&mesh, settings).map_err(bad)?;
    let decomposition = Decomposition {
        parts: found.parts,
        settings: *settings,
        concavity: found.concavity,
        deviation: found.deviation,
        seconds: start.elapsed().as_secs_f64(),
        cached: false,
    };
    if let (Some(dir), Some(file)) = (cache, file.as_deref()) {
        write_cache(dir, file, &key, &decomposition);
    }
    Ok(decomposition)
}

/// What [`parts_of`] found: the parts, the concavity they were made at and their
/// [`Decomposition::max_deviation`].
struct Found {
    parts: Vec<TriangleMesh>,
    concavity: f64,
    deviation: f64,
}

/// The convex parts of `mesh` (checked), by the rule of [`decompose_in`].
fn parts_of(mesh: &TriangleMesh, settings: &DecompositionSettings) -> Result<Found, String> {
    let mut convex = Vec::new();
    let mut concave: Vec<TriangleMesh> = Vec::new();
    for piece in mesh.pieces() {
        match convex_hull_of(&piece.vertices) {
            Ok(hull) if piece.volume() > CONVEX_RATIO * hull.volume() => convex.push(hull),
            Ok(_) => concave.push(piece),
            Err(why) => return Err(format!("a piece of the mesh: {why}")),
        }
    }
    let surface = Surface::new(mesh).map_err(|e| e.to_string())?;
    let deviation = |parts: &[TriangleMesh]| worst_point(parts, &surface).map_or(0.0, |w| w.0);
    if concave.is_empty() {
        let deviation = deviation(&convex);
        return checked_parts(convex, settings).map(|parts| Found {
            parts,
            concavity: settings.concavity,
            deviation,
        });
    }
    let surfaces = (concave.iter())
        .map(|piece| Surface::new(piece).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let mut found: Option<Found> = None;
    let mut concavity = settings.concavity;
    for _ in 0..=MAX_REFINEMENTS {
        let mut parts = convex.clone();
        for (piece, surface) in concave.iter().zip(&surfaces) {
            parts.extend(vhacd_parts(piece, surface, settings, concavity)?);
        }
        let parts = match (checked_parts(parts, settings), &found) {
            (Ok(parts), _) => parts,
            (Err(_), Some(_)) => break,
            (Err(why), None) => return Err(why),
        };
        let deviation = deviation(&parts);
        found = Some(Found {
            parts,
            concavity,
            deviation,
        });
        if deviation <= settings.tolerance {
            break;
        }
        concavity *= 0.5;
    }
    found.ok_or_else(|| "no refinement ran".into())
}

/// `parts` if there are at most `settings.max_parts` and each passes [`checked_part`].
fn checked_parts(
    parts: Vec<TriangleMesh>,
    settings: &DecompositionSettings,
) -> Result<Vec<TriangleMesh>, String> {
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

/// V-HACD's parts of `mesh` (whose surface is `surface`) at `concavity`, each the hull of the original triangles clipped to the
/// part's voxels and the corners of the part's voxels that lie wholly inside `mesh`
/// (farther than half a diagonal from its surface): all points in or on the solid.
fn vhacd_parts(
    mesh: &TriangleMesh,
    surface: &Surface,
    settings: &DecompositionSettings,
    concavity: f64,
) -> Result<Vec<TriangleMesh>, String> {
    let (points, faces) = mesh.to_parry()?;
    let params = VHACDParameters {
        concavity,
        ..settings.vhacd()
    };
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
    let hull = |(voxels, clipped): (&VoxelSet, Vec<ParryVector>)| {
        let mut points: Vec<[f64; 3]> = clipped.iter().map(|p| p.to_array()).collect();
        points.extend(inner_corners(voxels, surface));
        convex_hull_of(&points)
    };
    (vhacd.voxel_parts().iter().zip(clipped))
        .filter(|(voxels, _)| !voxels.is_empty())
        .map(hull)
        .enumerate()
        .map(|(k, h)| h.map_err(|why| format!("V-HACD part {} is degenerate: {why}", k + 1)))
        .collect()
}

/// The corners \[m\] of the voxels of `voxels` whose centre is farther than half a
/// voxel diagonal from `surface` (so the whole voxel is inside the solid).
fn inner_corners(voxels: &VoxelSet, surface: &Surface) -> Vec<[f64; 3]> {
    let mut corners = Vec::new();
    let half_diagonal = 0.5 * 3f64.sqrt() * voxels.scale;
    for voxel in voxels.voxels() {
        let centre = voxels.origin + voxel.coords.as_dvec3() * voxels.scale;
        let depth = surface.distance(centre.to_array());
        if depth.is_nan() || depth <= half_diagonal {
            continue;
        }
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
    let volume = part.signed_volume();
    if volume.is_nan() || volume <= 0.0 {
        return Err("has no volume or is wound inward".into());
    }
    let out = outside(part, &part.vertices);
    if out > 1e-9 * size(&part.vertices) {
        return Err(format!(
            "is not convex (a vertex {out:.1e} m outside a face)"
        ));
    }
    Ok(())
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

    /// Whether no vertex of `part` is more than 1e-9 × its size outside a face's plane.
    fn is_convex(part: &TriangleMesh) -> bool {
        outside(part, &part.vertices) <= 1e-9 * size(&part.vertices)
    }

    /// The winding number of the closed `mesh` about `p` (1 inside, 0 outside): the
    /// triangles' solid angles seen from `p` (Van Oosterom and Strackee) over 4π.
    fn winding(mesh: &TriangleMesh, p: [f64; 3]) -> f64 {
        let dot = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| a[k] * b[k]).sum::<f64>();
        let norm = |a: [f64; 3]| dot(a, a).sqrt();
        let total: f64 = (mesh.faces.iter())
            .map(|f| {
                let [a, b, c] = f.map(|i| [0, 1, 2].map(|k| mesh.vertices[i][k] - p[k]));
                let det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]);
                let (la, lb, lc) = (norm(a), norm(b), norm(c));
                let den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
                2.0 * det.atan2(den)
            })
            .sum();
        total / (4.0 * std::f64::consts::PI)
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
                for &p in &part.vertices {
                    let on = surface.distance(p) < 1e-9;
                    assert!(
                        on || winding(&mesh, p) > 0.5,
                        "{name}: vertex {p:?} outside"
                    );
                }
            }
            let ratio = d.volume() / mesh.volume();
            assert!(
                (0.98..1.7).contains(&ratio),
                "{name}: parts / mesh volume {ratio}"
            );
            // Thin walls keep hull faces a few mm off (see the settings' defaults).
            let deviation = d.max_deviation(&surface);
            assert_eq!(deviation, d.deviation);
            assert!(deviation < 0.008, "{name}: part surfaces {deviation} m off");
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
    /// measure_the_procedural_set -- --ignored --nocapture`; the environment variable
    /// `DEXGRASP_MEASURE` may list other settings, as `resolution:concavity:max_parts`
    /// separated by spaces.
    #[test]
    #[ignore]
    fn measure_the_procedural_set() {
        let list = std::env::var("DEXGRASP_MEASURE").unwrap_or_default();
        let mut all: Vec<DecompositionSettings> = (list.split_whitespace())
            .map(|item| {
                let f: Vec<&str> = item.split(':').collect();
                let base = DecompositionSettings {
                    resolution: f[0].parse().unwrap(),
                    concavity: f[1].parse().unwrap(),
                    max_parts: f[2].parse().unwrap(),
                    ..Default::default()
                };
                let downsampling = f
                    .get(3)
                    .map_or(base.plane_downsampling, |d| d.parse().unwrap());
                DecompositionSettings {
                    plane_downsampling: downsampling,
                    hull_downsampling: downsampling,
                    ..base
                }
            })
            .collect();
        if all.is_empty() {
            all.push(DecompositionSettings::default());
        }
        for settings in all {
            println!("{settings:?}");
            for name in PROCEDURAL_OBJECTS {
                let mesh = object(name);
                let surface = Surface::new(&mesh).unwrap();
                match decompose_in(&mesh, &settings, None) {
                    Ok(d) => println!(
                        "{name:8} {:4} triangles {:3} parts {:6.3} s  concavity {:.5}  \
                         parts/mesh volume {:.3}  max deviation {:5.2} mm at {:.3?}",
                        mesh.faces.len(),
                        d.parts.len(),
                        d.seconds,
                        d.concavity,
                        d.volume() / mesh.volume(),
                        d.deviation * 1e3,
                        d.worst_point(&surface).map(|w| w.1).unwrap_or_default()
                    ),
                    Err(e) => println!("{name:8} {e}"),
                }
            }
        }
        let surface = Surface::new(&object("mug")).unwrap();
        let points: Vec<[f64; 3]> = (0..100_000)
            .map(|i| {
                let t = i as f64 * 0.618_034;
                [
                    0.08 * (t.fract() - 0.5),
                    0.08 * ((1.7 * t).fract() - 0.5),
                    0.1 * (2.3 * t).fract(),
                ]
            })
            .collect();
        let start = Instant::now();
        let total: f64 = points.iter().map(|&p| surface.distance(p)).sum();
        let each = start.elapsed().as_secs_f64() / points.len() as f64;
        println!(
            "Surface::distance on the mug ({} triangles): {:.2} µs per query (sum {total:.3})",
            surface.triangles(),
            each * 1e6
        );
    }
}
