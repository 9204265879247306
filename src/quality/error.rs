//! Typed errors of the grasp-quality module.

use thiserror::Error;

/// Why one contact was rejected; wrapped with its index in [`QualityError::Contact`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ContactError {
    /// A coordinate of the named field is NaN or infinite.
    #[error("{field} has a non-finite coordinate {value}")]
    NonFinite {
        /// `"position"`, `"normal"`, `"tangent"` or `"frame"`.
        field: &'static str,
        /// The first offending coordinate.
        value: f64,
    },
    /// The normal is (numerically) the zero vector, so it has no direction.
    #[error("normal has length {norm:e}, below the minimum {min:e}")]
    BadNormal {
        /// ‖n‖ as given.
        norm: f64,
        /// The smallest accepted length, [`MIN_VECTOR_NORM`](super::MIN_VECTOR_NORM).
        min: f64,
    },
    /// The tangent has no component orthogonal to the normal.
    #[error("tangent is parallel to the normal or zero (orthogonal part {orthogonal_norm:e})")]
    BadTangent {
        /// ‖t − (t·n)n‖ as given.
        orthogonal_norm: f64,
    },
}

/// Every way the grasp-quality computations can refuse their input or fail.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum QualityError {
    /// The grasp has no contacts, so there are no wrenches.
    #[error("no contacts given: a grasp needs at least one contact")]
    NoContacts,
    /// Contact `index` (0-based, in input order) is malformed.
    #[error("contact {index}: {source}")]
    Contact {
        /// Position of the contact in the input list.
        index: usize,
        /// What is wrong with it.
        source: ContactError,
    },
    /// The friction coefficient is negative.
    #[error("friction coefficient mu = {mu} is negative; it must be >= 0")]
    NegativeFriction {
        /// μ as given.
        mu: f64,
    },
    /// The friction coefficient is above [`MAX_MU`](super::MAX_MU).
    #[error("friction coefficient mu = {mu} is too large; it must be at most {max}")]
    FrictionTooLarge {
        /// μ as given.
        mu: f64,
        /// The maximum.
        max: f64,
    },
    /// More contacts than [`MAX_CONTACTS`](super::MAX_CONTACTS).
    #[error("{n} contacts are too many; at most {max} are allowed")]
    TooManyContacts {
        /// Number of contacts given.
        n: usize,
        /// The maximum.
        max: usize,
    },
    /// More wrench columns (contacts × cone edges) than [`MAX_WRENCHES`](super::MAX_WRENCHES):
    /// ε's hull would take too long.
    #[error("{n} wrenches (contacts x cone_edges) are too many; at most {max} are allowed")]
    TooManyWrenches {
        /// N = contacts × edges.
        n: usize,
        /// The maximum.
        max: usize,
    },
    /// A coordinate beyond [`MAX_COORDINATE`](super::MAX_COORDINATE) or a torque scale beyond
    /// [`MAX_TORQUE_SCALE`](super::MAX_TORQUE_SCALE).
    #[error("{field} = {value:e} is outside [{min:e}, {max:e}]")]
    OutOfRange {
        /// Where, e.g. `"contacts[3].position"`.
        field: String,
        /// The offending value.
        value: f64,
        /// The smallest allowed value.
        min: f64,
        /// The largest allowed value.
        max: f64,
    },
    /// The wrench hull has more facets than [`MAX_HULL_RAYS`](super::MAX_HULL_RAYS) at some
    /// stage of its construction, so ε would take too long.
    #[error("the wrench hull has more than {max} facets; epsilon is not computed")]
    HullTooLarge {
        /// The limit.
        max: usize,
    },
    /// A contacts file that is not valid JSON or has a field of the wrong kind.
    #[error("{field}: {message}")]
    Parse {
        /// Where, e.g. `"contacts[3].normal"`, or `"JSON"` for a syntax error.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A friction cone with μ > 0 needs at least three edges to be a cone.
    #[error("cone_edges = {m} is too few for mu = {mu} > 0; use at least 3")]
    TooFewEdges {
        /// Number of edges asked for.
        m: usize,
        /// μ as given.
        mu: f64,
    },
    /// More cone edges than [`MAX_CONE_EDGES`](super::MAX_CONE_EDGES), which would make the
    /// hull computations needlessly slow.
    #[error("cone_edges = {m} is too many; at most {max} are allowed")]
    TooManyEdges {
        /// Number of edges asked for.
        m: usize,
        /// The maximum.
        max: usize,
    },
    /// A scalar or vector input is NaN or infinite.
    #[error("{field} = {value} is not finite")]
    NonFinite {
        /// Name of the input, e.g. `"mu"`, `"center"`, `"wrenches"`.
        field: &'static str,
        /// The first offending value.
        value: f64,
    },
    /// The torque scale must be a positive number.
    #[error("torque_scale = {value} must be > 0")]
    BadTorqueScale {
        /// λ as given.
        value: f64,
    },
    /// Q− needs at least the 12 directions ±eᵢ.
    #[error(
        "q_minus_directions = {k} is too few; at least {min} (the 12 directions ±e_i) are needed"
    )]
    TooFewDirections {
        /// Number of directions asked for.
        k: usize,
        /// The minimum, 12.
        min: usize,
    },
    /// More Q− directions than [`MAX_DIRECTIONS`](super::MAX_DIRECTIONS).
    #[error("q_minus_directions = {k} is too many; at most {max} are allowed")]
    TooManyDirections {
        /// Number of directions asked for.
        k: usize,
        /// The maximum.
        max: usize,
    },
    /// The facet computation failed on a numerically full-dimensional wrench set
    /// (precision trouble).
    #[error("convex hull failed: {message}")]
    Hull {
        /// What went wrong.
        message: String,
    },
    /// An LP solver refused to set up the Q− linear program. Not produced at present: Q−'s
    /// exact simplex has no setup that can fail (it reports trouble per direction as
    /// [`Reach::Failed`](super::Reach::Failed)); kept for API stability.
    #[error("LP solver setup failed: {message}")]
    Solver {
        /// The solver's message.
        message: String,
    },
}
