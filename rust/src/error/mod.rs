//! The one error type of the crate. Each variant carries the numbers that explain it, and
//! maps to a stable [`ErrorCode`] that the masked batch mode writes per sample.
//!
//! [`Error`] is either a cause (what is wrong: a variant such as [`Error::OutOfWorkspace`])
//! or a cause with the place where it happened ([`Error::Located`]: the sample of a batch,
//! its input, the grid point of a path). The causes alone form [`Cause`], the same enum
//! whose `Located` variant cannot be built, so that the place nests one level deep without a
//! `Box`: the type stays `Copy` and `no_std`. A [`BatchError`] (the sample of a batched call
//! and its error) converts into an `Error` with the same message.

use core::convert::Infallible;
use core::fmt;

mod messages;
#[cfg(test)]
mod tests;

use messages::Coordinates;
pub use messages::Num;

/// Which limb or sub-chain a workspace error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limb {
    /// The RSS limb through A, C, E (actuated by q2).
    Left,
    /// The RSS limb through B, D, F (actuated by q3).
    Right,
    /// Both RSS limbs together (their two circles of reach).
    Both,
    /// The central PPaP limb (its parallelogram).
    Central,
}

/// Which singularity measure fell below its threshold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Singularity {
    /// |det Jx| / a2²: the distal bars parallel in projection (a parallel singularity).
    DetJx,
    /// sin θ_H = √(a5² − x2²) / a5: the parallelogram flat.
    Parallelogram,
    /// |c3 − c2| / a2: the two circles of eq. 1 (nearly) coincide.
    CoincidentCircles,
    /// |J_q22| / (a1·a2) or |J_q33| / (a1·a2): the arm of that limb stretched or folded (a
    /// serial singularity: task-space rates do not map to joint rates).
    Arm(Limb),
}

impl Singularity {
    /// The measure's name, as in the messages.
    pub fn measure(self) -> &'static str {
        match self {
            Singularity::DetJx => "det Jx / a2^2",
            Singularity::Parallelogram => "parallelogram sin(theta_H)",
            Singularity::CoincidentCircles => "distance between the circle centres / a2",
            Singularity::Arm(Limb::Right) => "J_q33 / (a1 a2)",
            Singularity::Arm(_) => "J_q22 / (a1 a2)",
        }
    }
}

/// Everything that can go wrong. Never a panic, never a silent NaN.
///
/// Used as [`Error`] (a cause, or a cause at a [`Place`]) and [`Cause`] (a cause only): `L`
/// is what the `Located` variant holds, [`Located`] or `Infallible`.
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ErrorOf<L> {
    /// A parameter is non-finite or out of its range.
    InvalidParameter {
        /// field name, as in the paper
        name: &'static str,
        /// the offending value
        value: f64,
        /// what it must satisfy
        requirement: &'static str,
    },
    /// The two RSS limbs can never meet: |L − l| − a1 ≥ a2.
    CannotAssemble {
        /// |L − l| − a1 (m)
        gap: f64,
        /// a2 (m)
        a2: f64,
    },
    /// An input (q, q̇, q̈, x, τ, …) holds NaN or ±inf.
    NonFinite {
        /// name of the argument
        argument: &'static str,
        /// component 0, 1 or 2
        component: usize,
        /// the value
        value: f64,
    },
    /// A result overflowed (finite but extreme inputs, e.g. rates of 1e200).
    NonFiniteResult {
        /// what was being computed
        quantity: &'static str,
    },
    /// Eq. 1 has no real solution: the configuration is outside the workspace.
    /// `excess` > 0 says by how much (m²) the squared reach falls short.
    OutOfWorkspace {
        /// which limb cannot close
        limb: Limb,
        /// shortfall of the squared reach (m²) (or of |x2| against a5 for the parallelogram (m))
        excess: f64,
    },
    /// The mass matrix is not positive definite (its Cholesky factorization failed), so the
    /// forward dynamics has no solution; `det` is its determinant.
    MassMatrixNotPositiveDefinite {
        /// det M(q)
        det: f64,
    },
    /// Inverse kinematics found joint angles, but they assemble the mechanism in the other
    /// mode (det Jx < 0): x is not reachable in the working mode. `distance` is
    /// |FK(IK(x)) − x| (m).
    OtherAssemblyMode {
        /// distance between x and the working-mode platform position of the angles found (m)
        distance: f64,
    },
    /// The configuration is singular or too close to it: `|value| < tol`.
    Singular {
        /// which measure
        kind: Singularity,
        /// its (dimensionless) value
        value: f64,
        /// the threshold in force
        tol: f64,
    },
    /// A path needs at least two waypoints.
    TooFewWaypoints {
        /// the waypoints given
        count: usize,
    },
    /// Waypoints `index` and `index + 1` of a path coincide (closer than 1e-12 m).
    CoincidentWaypoints {
        /// the first of the two
        index: usize,
        /// where (m)
        point: [f64; 3],
    },
    /// A stroke turns at waypoint `index` by more than a corner blend takes: it must stop
    /// there (a new stroke).
    SharpTurn {
        /// the waypoint
        index: usize,
        /// where (m)
        point: [f64; 3],
        /// the turn (rad)
        turn: f64,
        /// the largest turn a blend takes (rad)
        max: f64,
    },
    /// The corner blends at both ends of segment `segment` (waypoints `segment` to
    /// `segment + 1`) need more of it than its length.
    BlendTooLong {
        /// the segment
        segment: usize,
        /// the corner radius (m)
        radius: f64,
        /// the setbacks of the blends at its two ends, added (m)
        need: f64,
        /// its length (m)
        length: f64,
    },
    /// Stroke `stroke` of a path does not start where the one before it ends.
    StrokeGap {
        /// the stroke
        stroke: usize,
        /// the largest coordinate difference (m)
        distance: f64,
    },
    /// A path's grid needs at least an interval per segment and blend.
    GridTooSmall {
        /// the grid points asked for
        points: usize,
        /// the fewest grid points this path takes
        least: usize,
    },
    /// A path's grid gives a corner blend fewer than `min` intervals: the efforts between
    /// grid points would stray from the limits.
    GridTooCoarse {
        /// the stroke's corner radius (m)
        radius: f64,
        /// where the blend starts on the path (m of s)
        s0: f64,
        /// where it ends (m of s)
        s1: f64,
        /// the grid intervals it gets (the blend's length over the longest interval on it)
        intervals: f64,
        /// the fewest a blend takes
        min: usize,
        /// the smallest grid (points) of the same share that would do
        need: usize,
    },
    /// The effort limit of actuator `joint` (0, 1, 2) cannot hold the robot still at a grid
    /// point of a path: gravity (and Coulomb friction, for a motion along the path) need
    /// |τ_joint| = `effort` > `limit`.
    CannotHold {
        /// the grid point
        at: GridPoint,
        /// actuator 0, 1 or 2
        joint: usize,
        /// the effort needed at rest (N or N·m)
        effort: f64,
        /// its limit
        limit: f64,
    },
    /// No motion is possible from a grid point of a path within the limits (the speed the
    /// limits allow there, and beyond, is zero).
    CannotMove {
        /// the grid point
        at: GridPoint,
    },
    /// A cause and where it happened ([`Located`]; only in an [`Error`], not in a [`Cause`]).
    Located(L),
}

/// An error: a cause, or a cause at a [`Place`] ([`ErrorOf::Located`]).
pub type Error = ErrorOf<Located>;

/// What is wrong, without where: every variant of [`Error`] but `Located`, which cannot be
/// built here (it holds an `Infallible`).
pub type Cause = ErrorOf<Infallible>;

/// A cause and the place where it happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located {
    /// where
    pub at: Place,
    /// what
    pub cause: Cause,
}

/// Where an error happened: any of the sample of a batch, its first input, a grid point of a
/// path (a path in a batch of translated paths has all three: the path, its offset, the grid
/// point).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Place {
    /// the sample of a batched call (or the path of a batch of paths)
    pub sample: Option<usize>,
    /// its first input (q, or x for the inverse kinematics, or a path's offset)
    pub input: Option<Input>,
    /// the grid point of a path
    pub point: Option<GridPoint>,
}

/// A grid point of a path: its index, s and x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridPoint {
    /// its index on the grid
    pub index: usize,
    /// its path parameter (m)
    pub s: f64,
    /// its position (m)
    pub x: [f64; 3],
}

impl fmt::Display for GridPoint {
    /// "grid point i (s = … m, x = (…) m)".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "grid point {} (s = {} m, x = {} m)", self.index, Num(self.s), Coordinates(self.x))
    }
}

/// The code of each kind of error in the masked batch mode (`0` is success). Stable: the
/// numbers are part of the API (`asymbot_rs.ERROR_CODES` in Python, the `ASYMBOT_STATUS_*`
/// constants and the statuses of the C API, whose header is generated from this enum). The
/// codes from 12 (`NullPointer`) on are the kinds only a C caller meets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum ErrorCode {
    /// the sample was computed
    Ok = 0,
    /// an input is NaN or ±inf
    NonFiniteInput = 1,
    /// the result overflowed
    NonFiniteResult = 2,
    /// eq. 1 has no real solution (an RSS limb cannot reach)
    OutOfReach = 3,
    /// the parallelogram cannot reach x2 (|x2| ≥ a5)
    ParallelogramOutOfReach = 4,
    /// IK target reachable only in the other assembly mode
    OtherAssemblyMode = 5,
    /// |det Jx| / a2² below the threshold
    SingularJx = 6,
    /// sin θ_H of the parallelogram below the threshold
    SingularParallelogram = 7,
    /// the two circles of eq. 1 (nearly) coincide
    CoincidentCircles = 8,
    /// the mass matrix is not positive definite
    MassMatrixNotPositiveDefinite = 9,
    /// a parameter (or dt, a gain) is out of range
    InvalidParameter = 10,
    /// |J_q22| or |J_q33| / (a1 a2) below the threshold (an arm stretched or folded)
    SingularJq = 11,
    /// a pointer argument is NULL (C API)
    NullPointer = 12,
    /// a model number is neither `ASYMBOT_LUMPED` nor `ASYMBOT_DISTRIBUTED` (C API)
    UnknownModel = 13,
    /// a parameter name is no field of the parameters (C API)
    UnknownParameter = 14,
    /// a file cannot be read, or is not valid TOML (C API)
    FileError = 15,
    /// an output buffer overlaps an input or another output, is misaligned, or a sample
    /// count's buffers exceed the address space (C API)
    InvalidBuffer = 16,
    /// a bug: a panic caught at the C boundary (C API)
    InternalError = 17,
}

impl ErrorCode {
    /// The last code: the codes are 0..=LAST, numbered in the enum's order (a code added after
    /// it moves LAST, which a test holds to the enum's source).
    const LAST: ErrorCode = ErrorCode::InternalError;

    /// Every code, in order: each number from 0 to the last code, `InternalError`, as its code (the
    /// compiler refuses a number that is none, `const` evaluation checking each value).
    pub const ALL: [ErrorCode; ErrorCode::LAST as usize + 1] = {
        let mut all = [ErrorCode::Ok; ErrorCode::LAST as usize + 1];
        let mut i = 0;
        while i < all.len() {
            // SAFETY: `ErrorCode` is `repr(u8)`, and `i` ≤ LAST; a number that is no variant's
            // would be an invalid value, which const evaluation rejects at compile time
            all[i] = unsafe { core::mem::transmute::<u8, ErrorCode>(i as u8) };
            i += 1;
        }
        all
    };

    /// A short snake_case name ("out_of_reach", …), the variant's name in snake case: the
    /// one table of the names, which the compiler makes complete (`const`: the C API's
    /// NUL-terminated names are built from it at compile time).
    pub const fn name(self) -> &'static str {
        match self {
            ErrorCode::Ok => "ok",
            ErrorCode::NonFiniteInput => "non_finite_input",
            ErrorCode::NonFiniteResult => "non_finite_result",
            ErrorCode::OutOfReach => "out_of_reach",
            ErrorCode::ParallelogramOutOfReach => "parallelogram_out_of_reach",
            ErrorCode::OtherAssemblyMode => "other_assembly_mode",
            ErrorCode::SingularJx => "singular_jx",
            ErrorCode::SingularParallelogram => "singular_parallelogram",
            ErrorCode::CoincidentCircles => "coincident_circles",
            ErrorCode::MassMatrixNotPositiveDefinite => "mass_matrix_not_positive_definite",
            ErrorCode::InvalidParameter => "invalid_parameter",
            ErrorCode::SingularJq => "singular_jq",
            ErrorCode::NullPointer => "null_pointer",
            ErrorCode::UnknownModel => "unknown_model",
            ErrorCode::UnknownParameter => "unknown_parameter",
            ErrorCode::FileError => "file_error",
            ErrorCode::InvalidBuffer => "invalid_buffer",
            ErrorCode::InternalError => "internal_error",
        }
    }
}

impl<L> ErrorOf<L> {
    /// This error with its `Located` content turned into an error by `located` (every other
    /// variant as it is): the one place that lists the variants for the conversions between
    /// [`Error`] and [`Cause`].
    fn map_located<M>(self, located: impl FnOnce(L) -> ErrorOf<M>) -> ErrorOf<M> {
        use ErrorOf as E;
        match self {
            E::InvalidParameter { name, value, requirement } => E::InvalidParameter { name, value, requirement },
            E::CannotAssemble { gap, a2 } => E::CannotAssemble { gap, a2 },
            E::NonFinite { argument, component, value } => E::NonFinite { argument, component, value },
            E::NonFiniteResult { quantity } => E::NonFiniteResult { quantity },
            E::OutOfWorkspace { limb, excess } => E::OutOfWorkspace { limb, excess },
            E::MassMatrixNotPositiveDefinite { det } => E::MassMatrixNotPositiveDefinite { det },
            E::OtherAssemblyMode { distance } => E::OtherAssemblyMode { distance },
            E::Singular { kind, value, tol } => E::Singular { kind, value, tol },
            E::TooFewWaypoints { count } => E::TooFewWaypoints { count },
            E::CoincidentWaypoints { index, point } => E::CoincidentWaypoints { index, point },
            E::SharpTurn { index, point, turn, max } => E::SharpTurn { index, point, turn, max },
            E::BlendTooLong { segment, radius, need, length } => E::BlendTooLong { segment, radius, need, length },
            E::StrokeGap { stroke, distance } => E::StrokeGap { stroke, distance },
            E::GridTooSmall { points, least } => E::GridTooSmall { points, least },
            E::GridTooCoarse { radius, s0, s1, intervals, min, need } => {
                E::GridTooCoarse { radius, s0, s1, intervals, min, need }
            }
            E::CannotHold { at, joint, effort, limit } => E::CannotHold { at, joint, effort, limit },
            E::CannotMove { at } => E::CannotMove { at },
            E::Located(l) => located(l),
        }
    }
}

impl Cause {
    /// The code of this error in the masked batch mode.
    pub fn code(&self) -> ErrorCode {
        use ErrorOf as E;
        match self {
            E::InvalidParameter { .. } | E::CannotAssemble { .. } => ErrorCode::InvalidParameter,
            E::NonFinite { .. } => ErrorCode::NonFiniteInput,
            E::NonFiniteResult { .. } => ErrorCode::NonFiniteResult,
            E::OutOfWorkspace { limb: Limb::Central, .. } => ErrorCode::ParallelogramOutOfReach,
            E::OutOfWorkspace { .. } => ErrorCode::OutOfReach,
            E::MassMatrixNotPositiveDefinite { .. } => ErrorCode::MassMatrixNotPositiveDefinite,
            E::OtherAssemblyMode { .. } => ErrorCode::OtherAssemblyMode,
            E::Singular { kind: Singularity::DetJx, .. } => ErrorCode::SingularJx,
            E::Singular { kind: Singularity::Parallelogram, .. } => ErrorCode::SingularParallelogram,
            E::Singular { kind: Singularity::CoincidentCircles, .. } => ErrorCode::CoincidentCircles,
            E::Singular { kind: Singularity::Arm(_), .. } => ErrorCode::SingularJq,
            // a path that cannot be built or planned: its input (or the limits) at fault
            E::TooFewWaypoints { .. }
            | E::CoincidentWaypoints { .. }
            | E::SharpTurn { .. }
            | E::BlendTooLong { .. }
            | E::StrokeGap { .. }
            | E::GridTooSmall { .. }
            | E::GridTooCoarse { .. }
            | E::CannotHold { .. }
            | E::CannotMove { .. } => ErrorCode::InvalidParameter,
            E::Located(never) => match *never {},
        }
    }
}

impl Error {
    /// The code of this error in the masked batch mode (that of its cause).
    pub fn code(&self) -> ErrorCode {
        self.cause().code()
    }

    /// What is wrong, without where.
    pub fn cause(&self) -> Cause {
        self.map_located(|l| l.cause)
    }

    /// Where it happened, if the error says.
    pub fn place(&self) -> Option<Place> {
        match self {
            Error::Located(l) => Some(l.at),
            _ => None,
        }
    }

    /// The grid point of a path at fault, if any: that of the place, or of a planner's
    /// [`CannotHold`](ErrorOf::CannotHold) or [`CannotMove`](ErrorOf::CannotMove).
    pub fn grid_point(&self) -> Option<GridPoint> {
        match self.cause() {
            Cause::CannotHold { at, .. } | Cause::CannotMove { at } => Some(at),
            _ => self.place().and_then(|p| p.point),
        }
    }

    /// This error at `place`: the fields of `place` fill those the error does not give yet
    /// (an error already located keeps its own).
    pub fn at(self, place: Place) -> Error {
        let (own, cause) = match self {
            Error::Located(l) => (l.at, l.cause),
            leaf => (Place::default(), leaf.cause()),
        };
        let at = Place {
            sample: own.sample.or(place.sample),
            input: own.input.or(place.input),
            point: own.point.or(place.point),
        };
        Error::Located(Located { at, cause })
    }
}

impl From<Cause> for Error {
    fn from(cause: Cause) -> Error {
        cause.map_located(|never| match never {})
    }
}

/// `Err(NonFinite)` naming the first NaN or ±inf component of `v`.
pub(crate) fn finite(argument: &'static str, v: &nalgebra::Vector3<f64>) -> Result<(), Error> {
    match v.iter().position(|c| !c.is_finite()) {
        Some(component) => Err(Error::NonFinite { argument, component, value: v[component] }),
        None => Ok(()),
    }
}

/// The first input of a sample (its q, or x for the inverse kinematics), for the messages.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Input {
    /// the argument's name ("q", "x", "q_des", …)
    pub name: &'static str,
    /// its three components
    pub value: [f64; 3],
}

impl Input {
    /// `name` = `v`.
    pub fn new(name: &'static str, v: &nalgebra::Vector3<f64>) -> Self {
        Input { name, value: [v[0], v[1], v[2]] }
    }
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}", self.name, Coordinates(self.value))
    }
}

/// An error in a batched call, with the index of the first offending sample and its first
/// input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatchError {
    /// index of the first sample that failed
    pub index: usize,
    /// the sample's first input (q, or x for the inverse kinematics; `None` where the call
    /// has no such input)
    pub input: Option<Input>,
    /// why it failed
    pub error: Error,
}

impl fmt::Display for BatchError {
    /// `sample i: q = (q1, q2, q3): why`; a non-finite input names itself instead.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", Error::from(*self))
    }
}

impl core::error::Error for BatchError {}

impl From<BatchError> for Error {
    /// The sample's error located at the sample (and its input): the same message.
    fn from(e: BatchError) -> Error {
        e.error.at(Place { sample: Some(e.index), input: e.input, point: None })
    }
}
