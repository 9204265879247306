//! The JSON-facing grasp description and the report of all metrics.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::contact::{Contact, FrictionCone};
use super::directions::{DEFAULT_DIRECTIONS, DirectionSet};
use super::epsilon::epsilon;
use super::error::QualityError;
use super::grasp_matrix::GraspMatrix;
use super::q_minus::q_minus;
use super::q_plus::q_plus;

/// ε must exceed this (wrench units) for [`QualityReport::force_closure`].
pub const FORCE_CLOSURE_TOL: f64 = 1e-9;

/// Default friction coefficient μ of [`GraspInput`]: 0.5, a common rubber-fingertip value.
pub const DEFAULT_MU: f64 = 0.5;

/// Default number of friction-cone edges m of [`GraspInput`].
pub const DEFAULT_CONE_EDGES: usize = 8;

/// Default torque scale λ \[1/m\] of [`GraspInput`]: 1, torques in N·m.
pub const DEFAULT_TORQUE_SCALE: f64 = 1.0;

/// Most contacts a [`GraspInput`] may hold.
pub const MAX_CONTACTS: usize = 64;

/// Most wrench columns N = contacts × cone edges of a [`GraspInput`]: ε's hull grows quickly
/// with N (N = 256: 0.6–9 s on one core, by the geometry; see [`MAX_HULL_RAYS`](super::MAX_HULL_RAYS)).
pub const MAX_WRENCHES: usize = 256;

/// Largest |coordinate| of a contact position or the centre \[m\]: far beyond any grasp, and
/// small enough that λ (p − c) × f cannot overflow.
pub const MAX_COORDINATE: f64 = 1e6;

/// Largest torque scale λ \[1/m\].
pub const MAX_TORQUE_SCALE: f64 = 1e6;

/// One contact as given in JSON: position p \[m\], inward normal n (any length), optional
/// first tangent t₁ (see [`Contact::new`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactInput {
    /// p \[m\].
    pub position: [f64; 3],
    /// n, pointing into the object.
    pub normal: [f64; 3],
    /// t₁; chosen deterministically when absent.
    #[serde(default)]
    pub tangent: Option<[f64; 3]>,
}

/// A grasp to evaluate, e.g. read from `dexgrasp quality --contacts FILE.json`:
/// `{"mu": 0.5, "cone_edges": 8, "center": [0,0,0], "torque_scale": 1, "q_minus_directions": 20,
/// "contacts": [{"position": [..], "normal": [..], "tangent": [..]}]}`; every field but
/// `contacts` may be omitted and takes the default documented on it. Unknown fields are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspInput {
    /// Friction coefficient μ ≥ 0; default [`DEFAULT_MU`].
    #[serde(default = "default_mu")]
    pub mu: f64,
    /// Cone edges m per contact (3..=[`MAX_CONE_EDGES`](super::MAX_CONE_EDGES) when μ > 0);
    /// default [`DEFAULT_CONE_EDGES`].
    #[serde(default = "default_cone_edges")]
    pub cone_edges: usize,
    /// Centre c \[m\] about which torques are taken; default the origin.
    #[serde(default)]
    pub center: [f64; 3],
    /// Torque scale λ > 0 \[1/m\]; default [`DEFAULT_TORQUE_SCALE`].
    #[serde(default = "default_torque_scale")]
    pub torque_scale: f64,
    /// K, directions for Q− (12..=[`MAX_DIRECTIONS`](super::MAX_DIRECTIONS)); default
    /// [`DEFAULT_DIRECTIONS`].
    #[serde(default = "default_directions")]
    pub q_minus_directions: usize,
    /// The contacts, at least one.
    pub contacts: Vec<ContactInput>,
}

fn default_mu() -> f64 {
    DEFAULT_MU
}

fn default_cone_edges() -> usize {
    DEFAULT_CONE_EDGES
}

fn default_torque_scale() -> f64 {
    DEFAULT_TORQUE_SCALE
}

fn default_directions() -> usize {
    DEFAULT_DIRECTIONS
}

impl GraspInput {
    /// The validated contacts, in input order.
    ///
    /// # Errors
    /// [`QualityError::NoContacts`], [`QualityError::TooManyContacts`] beyond
    /// [`MAX_CONTACTS`], [`QualityError::OutOfRange`] for a position coordinate beyond
    /// ±[`MAX_COORDINATE`], or [`QualityError::Contact`] with the index of the first bad
    /// contact.
    pub fn contacts(&self) -> Result<Vec<Contact>, QualityError> {
        if self.contacts.is_empty() {
            return Err(QualityError::NoContacts);
        }
        if self.contacts.len() > MAX_CONTACTS {
            return Err(QualityError::TooManyContacts {
                n: self.contacts.len(),
                max: MAX_CONTACTS,
            });
        }
        for (i, c) in self.contacts.iter().enumerate() {
            check_coordinates(&format!("contacts[{i}].position"), &c.position)?;
        }
        let build = |(index, c): (usize, &ContactInput)| {
            Contact::new(
                c.position.into(),
                c.normal.into(),
                c.tangent.map(Vector3::from),
            )
            .map_err(|source| QualityError::Contact { index, source })
        };
        self.contacts.iter().enumerate().map(build).collect()
    }

    /// The grasp matrix G of these contacts, cone, centre and torque scale.
    ///
    /// # Errors
    /// Any validation error of [`GraspInput::contacts`], [`FrictionCone::new`] or
    /// [`GraspMatrix::new`]; [`QualityError::TooManyWrenches`] beyond [`MAX_WRENCHES`];
    /// [`QualityError::OutOfRange`] for a centre beyond ±[`MAX_COORDINATE`] or λ above
    /// [`MAX_TORQUE_SCALE`].
    pub fn grasp_matrix(&self) -> Result<GraspMatrix, QualityError> {
        let contacts = self.contacts()?;
        let cone = FrictionCone::new(self.mu, self.cone_edges)?;
        let n = contacts.len() * cone.edge_count();
        if n > MAX_WRENCHES {
            return Err(QualityError::TooManyWrenches {
                n,
                max: MAX_WRENCHES,
            });
        }
        check_coordinates("center", &self.center)?;
        if self.torque_scale.is_finite() && self.torque_scale > MAX_TORQUE_SCALE {
            return Err(QualityError::OutOfRange {
                field: "torque_scale".into(),
                value: self.torque_scale,
                min: 0.0,
                max: MAX_TORQUE_SCALE,
            });
        }
        GraspMatrix::new(&contacts, &cone, &self.center.into(), self.torque_scale)
    }
}

fn check_coordinates(field: &str, v: &[f64; 3]) -> Result<(), QualityError> {
    match v.iter().find(|x| x.is_finite() && x.abs() > MAX_COORDINATE) {
        Some(&value) => Err(QualityError::OutOfRange {
            field: field.to_string(),
            value,
            min: -MAX_COORDINATE,
            max: MAX_COORDINATE,
        }),
        None => Ok(()),
    }
}

impl GraspInput {
    /// Parses the JSON of `dexgrasp quality --contacts`, naming the field of any error
    /// (`contacts[3].normal: expected 3 numbers, found 2`); the ranges are checked later, by
    /// [`evaluate`].
    ///
    /// # Errors
    /// [`QualityError::Parse`] with the field (or `JSON` for a syntax error).
    pub fn from_json(text: &str) -> Result<Self, QualityError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| parse_error("JSON", e))?;
        let serde_json::Value::Object(map) = value else {
            return Err(parse_error(
                "the file",
                "expected a JSON object {\"contacts\": [...], ...}",
            ));
        };
        let mut input = Self {
            mu: DEFAULT_MU,
            cone_edges: DEFAULT_CONE_EDGES,
            center: [0.0; 3],
            torque_scale: DEFAULT_TORQUE_SCALE,
            q_minus_directions: DEFAULT_DIRECTIONS,
            contacts: Vec::new(),
        };
        let mut has_contacts = false;
        for (key, v) in &map {
            match key.as_str() {
                "mu" => input.mu = json_number(key, v)?,
                "cone_edges" => input.cone_edges = json_count(key, v)?,
                "center" => input.center = json_vector(key, v)?,
                "torque_scale" => input.torque_scale = json_number(key, v)?,
                "q_minus_directions" => input.q_minus_directions = json_count(key, v)?,
                "contacts" => {
                    has_contacts = true;
                    let list = v.as_array().ok_or_else(|| {
                        parse_error(key, format!("expected a list, found {}", kind(v)))
                    })?;
                    input.contacts = list
                        .iter()
                        .enumerate()
                        .map(|(i, c)| json_contact(&format!("contacts[{i}]"), c))
                        .collect::<Result<_, _>>()?;
                }
                other => {
                    return Err(parse_error(
                        other,
                        "unknown field (valid: mu, cone_edges, center, torque_scale, q_minus_directions, contacts)",
                    ));
                }
            }
        }
        if !has_contacts {
            return Err(parse_error("contacts", "missing"));
        }
        Ok(input)
    }
}

fn parse_error(field: &str, message: impl std::fmt::Display) -> QualityError {
    QualityError::Parse {
        field: field.to_string(),
        message: message.to_string(),
    }
}

/// What a JSON value is, for error messages.
fn kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "a list",
        serde_json::Value::Object(_) => "an object",
    }
}

fn json_number(field: &str, v: &serde_json::Value) -> Result<f64, QualityError> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .ok_or_else(|| parse_error(field, format!("expected a number, found {}", kind(v))))
}

fn json_count(field: &str, v: &serde_json::Value) -> Result<usize, QualityError> {
    v.as_u64()
        .and_then(|n| usize::try_from(n).ok())
        .ok_or_else(|| parse_error(field, format!("expected a whole number >= 0, found {v}")))
}

fn json_vector(field: &str, v: &serde_json::Value) -> Result<[f64; 3], QualityError> {
    let list = v
        .as_array()
        .ok_or_else(|| parse_error(field, format!("expected 3 numbers, found {}", kind(v))))?;
    if list.len() != 3 {
        return Err(parse_error(
            field,
            format!("expected 3 numbers, found {}", list.len()),
        ));
    }
    let mut out = [0.0; 3];
    for (k, (slot, x)) in out.iter_mut().zip(list).enumerate() {
        *slot = json_number(&format!("{field}[{k}]"), x)?;
    }
    Ok(out)
}

fn json_contact(field: &str, v: &serde_json::Value) -> Result<ContactInput, QualityError> {
    let map = v
        .as_object()
        .ok_or_else(|| parse_error(field, format!("expected an object, found {}", kind(v))))?;
    let (mut position, mut normal, mut tangent) = (None, None, None);
    for (key, x) in map {
        let at = format!("{field}.{key}");
        match key.as_str() {
            "position" => position = Some(json_vector(&at, x)?),
            "normal" => normal = Some(json_vector(&at, x)?),
            "tangent" if x.is_null() => {}
            "tangent" => tangent = Some(json_vector(&at, x)?),
            _ => {
                return Err(parse_error(
                    &at,
                    "unknown field (valid: position, normal, tangent)",
                ));
            }
        }
    }
    Ok(ContactInput {
        position: position.ok_or_else(|| parse_error(&format!("{field}.position"), "missing"))?,
        normal: normal.ok_or_else(|| parse_error(&format!("{field}.normal"), "missing"))?,
        tangent,
    })
}

/// All metrics of one grasp; serialises to the JSON that `dexgrasp quality` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QualityReport {
    /// Q+ = min{‖Gα‖₂ : α ≥ 0, Σα = 1}, distance from the origin to the hull (≈ 0 inside).
    pub q_plus: f64,
    /// Q− = −minₖ rₖ over the K directions; `None` when an LP had no solution.
    pub q_minus: Option<f64>,
    /// Why `q_minus` is `None`.
    pub q_minus_reason: Option<String>,
    /// Ferrari–Canny ε (L1): radius of the largest origin-centred ball inside the hull.
    pub epsilon: f64,
    /// Why `epsilon` is 0 (flat hull, or origin not strictly inside).
    pub epsilon_reason: Option<String>,
    /// rank(G), per [`numerical_rank`](super::grasp_matrix::numerical_rank).
    pub rank: usize,
    /// rank(G) = 6 and ε > [`FORCE_CLOSURE_TOL`].
    pub force_closure: bool,
    /// λ \[1/m\] applied to the torque rows.
    pub torque_scale_used: f64,
    /// N, the number of wrench columns of G.
    pub n_wrenches: usize,
    /// K, the number of Q− directions.
    pub q_minus_directions: usize,
}

/// Validates `input`, builds G and computes every metric (see [`evaluate_matrix`]).
///
/// # Errors
/// Validation errors of [`GraspInput::grasp_matrix`] and [`DirectionSet::new`], and the
/// solver errors of [`evaluate_matrix`].
pub fn evaluate(input: &GraspInput) -> Result<QualityReport, QualityError> {
    let directions = DirectionSet::new(input.q_minus_directions)?;
    evaluate_matrix(&input.grasp_matrix()?, &directions)
}

/// Q+, Q− over `directions`, ε, rank and the force-closure verdict of G.
///
/// Cost for 4 contacts × 8 edges (N = 32), one core: Q+ ≈ 4 µs, Q− (K = 20) ≈ 60 µs,
/// ε ≈ 0.3 ms (its ≈540 hull facets dominate).
///
/// # Errors
/// [`QualityError::Hull`] when the facet computation fails (precision trouble),
/// [`QualityError::HullTooLarge`] when the hull has more than [`MAX_HULL_RAYS`](super::MAX_HULL_RAYS) facets.
pub fn evaluate_matrix(
    g: &GraspMatrix,
    directions: &DirectionSet,
) -> Result<QualityReport, QualityError> {
    let q_minus = q_minus(g, directions)?;
    let epsilon = epsilon(g)?;
    let rank = g.rank();
    Ok(QualityReport {
        q_plus: q_plus(g),
        q_minus: q_minus.value(),
        q_minus_reason: q_minus.reason().map(str::to_owned),
        epsilon: epsilon.value(),
        epsilon_reason: epsilon.zero_reason(),
        rank,
        force_closure: rank == 6 && epsilon.value() > FORCE_CLOSURE_TOL,
        torque_scale_used: g.torque_scale(),
        n_wrenches: g.n_wrenches(),
        q_minus_directions: directions.len(),
    })
}

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use super::super::directions::sphere_directions;
    use super::super::error::ContactError;
    use super::super::grasp_matrix::Wrench;
    use super::super::support::epsilon_upper_bound;
    use super::*;

    const SQRT3: f64 = 1.732_050_807_568_877_2;

    fn contact(position: [f64; 3], normal: [f64; 3], tangent: Option<[f64; 3]>) -> ContactInput {
        ContactInput {
            position,
            normal,
            tangent,
        }
    }

    fn input(
        mu: f64,
        cone_edges: usize,
        torque_scale: f64,
        contacts: Vec<ContactInput>,
    ) -> GraspInput {
        GraspInput {
            mu,
            cone_edges,
            center: [0.0; 3],
            torque_scale,
            q_minus_directions: DEFAULT_DIRECTIONS,
            contacts,
        }
    }

    /// Twelve frictionless contacts on a cube of half-size a, two per face, offset by ±δ
    /// along a tangent. Face ±x (n = ∓eₓ) at (±a, ±δ, 0): τ = p × n = ∓δ e_z, so the
    /// wrenches are (Fx, Tz) = (±1, ±λδ); likewise faces ±y give (Fy, Tx) and ±z give
    /// (Fz, Ty). W is the free sum of three rectangles [−1, 1] × [−λδ, λδ] in orthogonal
    /// planes. Its support function is the max of theirs, hⱼ(x, y) = |x| + λδ|y| ≥ ρⱼ·min(1, λδ)
    /// on a vector of length ρⱼ, so ε = min{max_j ρⱼ rⱼ : Σρⱼ² = 1} = 1/√(Σ 1/rⱼ²) =
    /// min(1, λδ)/√3. Its gauge is the sum of the rectangles' gauges max(|x|, |y|/(λδ)), so the
    /// ray along d leaves W at r(d) = 1/Σⱼ max(|d_Fⱼ|, |d_Tⱼ|/(λδ)).
    fn twelve_contact_cube(a: f64, delta: f64, torque_scale: f64) -> GraspInput {
        let mut contacts = Vec::new();
        // (face axis, offset axis): x faces offset along y, y along z, z along x.
        for (axis, offset_axis) in [(0, 1), (1, 2), (2, 0)] {
            for side in [1.0, -1.0] {
                for offset in [delta, -delta] {
                    let mut p = [0.0; 3];
                    p[axis] = side * a;
                    p[offset_axis] = offset;
                    let mut n = [0.0; 3];
                    n[axis] = -side;
                    contacts.push(contact(p, n, None));
                }
            }
        }
        input(0.0, 0, torque_scale, contacts)
    }

    /// r(d) of [`twelve_contact_cube`]: force/torque pairs (Fx, Tz), (Fy, Tx), (Fz, Ty).
    fn twelve_contact_reach(d: &Wrench, lambda_delta: f64) -> f64 {
        let gauge: f64 = [(0, 5), (1, 3), (2, 4)]
            .iter()
            .map(|&(f, t)| d[f].abs().max(d[t].abs() / lambda_delta))
            .sum();
        1.0 / gauge
    }

    #[test]
    fn twelve_frictionless_contacts_on_a_cube() {
        // λδ = 0.02 (torque in N·m), 0.5 (λ = 25/m) and 2 (λ = 100/m: the force sides bind).
        for (lambda, expected_eps) in [
            (1.0, 0.02 / SQRT3),
            (25.0, 0.5 / SQRT3),
            (100.0, 1.0 / SQRT3),
        ] {
            let grasp = twelve_contact_cube(0.05, 0.02, lambda);
            let report = evaluate(&grasp).unwrap();
            assert!(
                (report.epsilon - expected_eps).abs() < 1e-9,
                "λ = {lambda}: {report:?}"
            );
            assert!(report.q_plus < 1e-12 && report.rank == 6 && report.force_closure);
            assert_eq!((report.n_wrenches, report.torque_scale_used), (12, lambda));
            let dirs = DirectionSet::default();
            let expected_q = -dirs
                .as_slice()
                .iter()
                .map(|d| twelve_contact_reach(d, 0.02 * lambda))
                .fold(f64::INFINITY, f64::min);
            let q = report.q_minus.unwrap();
            assert!(
                (q - expected_q).abs() < 1e-6,
                "λ = {lambda}: Q− {q} vs {expected_q}"
            );
        }
    }

    /// Six contacts at the face centres of a cube of half-size a, m = 4, tangents along the
    /// cube axes. Face +xᵢ·s (n = −s eᵢ) has edges f = −s eᵢ + μσ eⱼ (j ≠ i, σ = ±1) with
    /// τ = s a eᵢ × μσ eⱼ = sσ aμ εᵢⱼₖ eₖ. Write b = λaμ and u = (v_F, v_T).
    /// Upper bound: u = (0, (1, 1, 1)/√3) gives h(u) = b/√3.
    /// Lower bound: over the edges of one unordered pair {i, j}, h(u) ≥ max over sign vectors
    /// with product −1 of ±v_Fᵢ ± μv_Fⱼ ± bv_Tₖ (both orders), and one of the two orders makes
    /// that the plain sum |v_Fᵢ| + μ|v_Fⱼ| + b|v_Tₖ| ≥ μ(|v_Fᵢ| + |v_Fⱼ|) + b|v_Tₖ| (μ ≤ 1). The
    /// largest Euclidean vector with max_k[μ(|v_Fᵢ| + |v_Fⱼ|) + b|v_Tₖ|] ≤ 1 is a vertex of that
    /// polytope: (0, ±1/b, ±1/b, ±1/b) with norm √3/b, beating (1/μ, 0, 0; 1/b, 0, 0) and
    /// ((1, 1, 1)/(2μ); 0) when b ≤ √2 μ, i.e. λa ≤ √2. So ε = b/√3 = λaμ/√3 for μ ≤ 1.
    fn cube_face_centres(a: f64, mu: f64, torque_scale: f64) -> GraspInput {
        let contacts = (0..6)
            .map(|k| {
                let (axis, side) = (k / 2, if k % 2 == 0 { 1.0 } else { -1.0 });
                let mut p = [0.0; 3];
                p[axis] = side * a;
                let mut n = [0.0; 3];
                n[axis] = -side;
                let mut t = [0.0; 3];
                t[(axis + 1) % 3] = 1.0;
                contact(p, n, Some(t))
            })
            .collect();
        input(mu, 4, torque_scale, contacts)
    }

    #[test]
    fn six_frictional_contacts_at_cube_face_centres() {
        for (mu, lambda) in [(0.3, 1.0), (0.5, 1.0), (1.0, 1.0), (0.5, 20.0)] {
            let report = evaluate(&cube_face_centres(0.05, mu, lambda)).unwrap();
            let expected = lambda * 0.05 * mu / SQRT3;
            assert!(
                (report.epsilon - expected).abs() < 1e-9,
                "μ = {mu}, λ = {lambda}: {report:?}"
            );
            assert!(report.force_closure && report.rank == 6 && report.q_plus < 1e-12);
            // The support function at the minimiser gives the same number (second method).
            let g = cube_face_centres(0.05, mu, lambda).grasp_matrix().unwrap();
            let u_star = Wrench::new(0.0, 0.0, 0.0, 1.0, 1.0, 1.0);
            assert!((epsilon_upper_bound(&g, &[u_star]) - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn six_frictionless_contacts_at_cube_face_centres() {
        // Wrenches [±eᵢ; 0]: an octahedron in the force space. The origin is its centre
        // (Q+ = 0) but the hull is flat (rank 3): ε = 0, and every torque direction has r = 0,
        // so Q− = 0.
        let report = evaluate(&cube_face_centres(0.05, 0.0, 1.0)).unwrap();
        assert!(report.q_plus < 1e-12);
        assert_eq!(
            (report.rank, report.epsilon, report.force_closure),
            (3, 0.0, false)
        );
        assert_eq!(report.q_minus, Some(0.0));
        assert!(report.epsilon_reason.unwrap().contains("flat"));
    }

    /// Three contacts 120° apart on the equator of a sphere of radius R, pushing to the centre.
    fn sphere_equator(mu: f64, cone_edges: usize) -> GraspInput {
        let contacts = (0..3)
            .map(|k| {
                let phi = TAU * k as f64 / 3.0;
                let u = [phi.cos(), phi.sin(), 0.0];
                contact(
                    [0.03 * u[0], 0.03 * u[1], 0.0],
                    [-u[0], -u[1], 0.0],
                    Some([0.0, 0.0, 1.0]),
                )
            })
            .collect();
        input(mu, cone_edges, 1.0, contacts)
    }

    #[test]
    fn three_contacts_on_a_sphere_equator() {
        // Each contact's edges average to [n; 0] (normals through the centre), and the three
        // normals sum to zero, so the origin is in the hull: Q+ = 0. Vertical friction at the
        // three contacts spans the horizontal torques and horizontal friction the vertical
        // torque, so rank G = 6 and the grasp is in force closure for μ > 0.
        let report = evaluate(&sphere_equator(0.5, 8)).unwrap();
        assert!(
            report.q_plus < 1e-12 && report.rank == 6 && report.force_closure,
            "{report:?}"
        );
        let q = report.q_minus.unwrap();
        assert!(
            q < 0.0 && report.epsilon <= -q + 1e-7 && -q <= 6f64.sqrt() * report.epsilon + 1e-7
        );
        // Frictionless: three coplanar normals through the centre give rank 2, Q+ = 0, ε = 0.
        let frictionless = evaluate(&sphere_equator(0.0, 8)).unwrap();
        assert_eq!((frictionless.rank, frictionless.epsilon), (2, 0.0));
        assert!(!frictionless.force_closure && frictionless.q_plus < 1e-12);
    }

    #[test]
    fn json_defaults_and_output_shape() {
        let json = r#"{"contacts": [{"position": [0.1, 0.2, 0], "normal": [-1, 0, 0]}]}"#;
        let grasp: GraspInput = serde_json::from_str(json).unwrap();
        assert_eq!(
            (grasp.mu, grasp.cone_edges, grasp.center),
            (0.5, 8, [0.0; 3])
        );
        assert_eq!((grasp.torque_scale, grasp.q_minus_directions), (1.0, 20));
        let report = evaluate(&grasp).unwrap();
        let out = serde_json::to_value(&report).unwrap();
        assert_eq!(out["q_minus"], serde_json::Value::Null);
        assert!(
            out["q_minus_reason"]
                .as_str()
                .unwrap()
                .contains("infeasible")
        );
        assert_eq!(
            (out["rank"].as_u64(), out["force_closure"].as_bool()),
            (Some(3), Some(false))
        );
        assert_eq!(out["n_wrenches"].as_u64(), Some(8));
        let typo = r#"{"mu": 0.5, "contact": []}"#;
        assert!(serde_json::from_str::<GraspInput>(typo).is_err());
    }

    #[test]
    fn bad_input_gives_typed_errors() {
        let good = contact([0.0, 0.0, 0.05], [0.0, 0.0, -1.0], None);
        assert_eq!(
            evaluate(&input(0.5, 8, 1.0, vec![])),
            Err(QualityError::NoContacts)
        );
        let zero_normal = input(
            0.5,
            8,
            1.0,
            vec![good.clone(), contact([0.0; 3], [0.0; 3], None)],
        );
        let err = evaluate(&zero_normal).unwrap_err();
        assert!(matches!(
            err,
            QualityError::Contact {
                index: 1,
                source: ContactError::BadNormal { .. }
            }
        ));
        assert_eq!(
            err.to_string(),
            "contact 1: normal has length 0e0, below the minimum 1e-9"
        );
        let nan = input(
            0.5,
            8,
            1.0,
            vec![contact([0.0, f64::NAN, 0.0], [0.0, 0.0, 1.0], None)],
        );
        assert!(matches!(
            evaluate(&nan),
            Err(QualityError::Contact { index: 0, .. })
        ));
        assert_eq!(
            evaluate(&input(-0.5, 8, 1.0, vec![good.clone()])),
            Err(QualityError::NegativeFriction { mu: -0.5 })
        );
        assert_eq!(
            evaluate(&input(0.5, 2, 1.0, vec![good.clone()])),
            Err(QualityError::TooFewEdges { m: 2, mu: 0.5 })
        );
        assert!(matches!(
            evaluate(&input(0.5, 8, f64::INFINITY, vec![good.clone()])),
            Err(QualityError::NonFinite {
                field: "torque_scale",
                ..
            })
        ));
        let few_directions = GraspInput {
            q_minus_directions: 6,
            ..input(0.5, 8, 1.0, vec![good])
        };
        assert_eq!(
            evaluate(&few_directions),
            Err(QualityError::TooFewDirections { k: 6, min: 12 })
        );
    }

    #[test]
    fn support_bound_is_above_epsilon_and_converges() {
        let dirs: Vec<Wrench> = sphere_directions(20_000).collect();
        for grasp in [sphere_equator(0.5, 8), cube_face_centres(0.05, 0.5, 1.0)] {
            let g = grasp.grasp_matrix().unwrap();
            let eps = epsilon(&g).unwrap().value();
            // Nested prefixes of one direction list: the bound is ≥ ε and non-increasing.
            let bounds: Vec<f64> = [10, 100, 1_000, 20_000]
                .iter()
                .map(|&count| epsilon_upper_bound(&g, &dirs[..count]))
                .collect();
            assert!(bounds.windows(2).all(|w| w[1] <= w[0]), "{bounds:?}");
            assert!(bounds[3] >= eps - 1e-12, "{bounds:?} vs {eps}");
        }
        // Directions tending to the minimiser u* = (0, (1, 1, 1)/√3) of the cube case drive the
        // bound to ε: h is Lipschitz with constant L = maxᵢ‖gᵢ‖ and u ↦ u/‖u‖ with constant
        // 2 near the sphere, so 0 ≤ h((u* + t p)/‖·‖) − ε ≤ 2L‖p‖ t.
        let g = cube_face_centres(0.05, 0.5, 1.0).grasp_matrix().unwrap();
        let eps = 0.05 * 0.5 / SQRT3;
        let lipschitz = g
            .columns()
            .column_iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max);
        let u_star = Wrench::new(0.0, 0.0, 0.0, 1.0, 1.0, 1.0).normalize();
        let p = Wrench::new(0.3, -0.2, 0.1, 0.4, -0.5, 0.2).normalize();
        for t in [1e-1, 1e-2, 1e-3, 1e-4, 1e-6] {
            let gap = epsilon_upper_bound(&g, &[u_star + t * p]) - eps;
            assert!(
                gap >= -1e-12 && gap <= 2.0 * lipschitz * t,
                "t = {t}: gap {gap}"
            );
        }
    }
}
