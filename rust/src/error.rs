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
    /// Every code, in order.
    pub const ALL: [ErrorCode; 18] = [
        ErrorCode::Ok,
        ErrorCode::NonFiniteInput,
        ErrorCode::NonFiniteResult,
        ErrorCode::OutOfReach,
        ErrorCode::ParallelogramOutOfReach,
        ErrorCode::OtherAssemblyMode,
        ErrorCode::SingularJx,
        ErrorCode::SingularParallelogram,
        ErrorCode::CoincidentCircles,
        ErrorCode::MassMatrixNotPositiveDefinite,
        ErrorCode::InvalidParameter,
        ErrorCode::SingularJq,
        ErrorCode::NullPointer,
        ErrorCode::UnknownModel,
        ErrorCode::UnknownParameter,
        ErrorCode::FileError,
        ErrorCode::InvalidBuffer,
        ErrorCode::InternalError,
    ];

    /// A short snake_case name ("out_of_reach", …) (`const`: the C API's NUL-terminated
    /// names are built from it at compile time).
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

/// A number printed for people: at most 6 significant digits, in scientific notation when
/// very small or very large (`2.77556e-17`, not `0.000000000000000027755575615628914`).
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{v}");
        }
        let mut buf = Buf { bytes: [0; 40], len: 0 };
        // where the exponent starts (the end for fixed notation)
        let exponent = if (1e-4..1e6).contains(&a) {
            let decimals = (5 - num_traits::Float::floor(num_traits::Float::log10(a)) as i32).max(0) as usize;
            fmt::Write::write_fmt(&mut buf, format_args!("{v:.decimals$}"))?;
            buf.len
        } else {
            fmt::Write::write_fmt(&mut buf, format_args!("{v:.5e}"))?;
            buf.bytes[..buf.len].iter().position(|&b| b == b'e').unwrap_or(buf.len)
        };
        // trailing zeros of the mantissa (and a trailing point) go
        let mut end = exponent;
        if buf.bytes[..end].contains(&b'.') {
            while buf.bytes[end - 1] == b'0' {
                end -= 1;
            }
            if buf.bytes[end - 1] == b'.' {
                end -= 1;
            }
        }
        let text = |r: core::ops::Range<usize>| core::str::from_utf8(&buf.bytes[r]).map_err(|_| fmt::Error);
        f.write_str(text(0..end)?)?;
        f.write_str(text(exponent..buf.len)?)
    }
}

/// A small stack buffer for [`Num`] (no allocation, so that `no_std` builds format too).
struct Buf {
    bytes: [u8; 40],
    len: usize,
}

impl fmt::Write for Buf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Actuators' effort units, for the messages.
const UNITS: [&str; 3] = ["N", "N m", "N m"];

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ErrorOf as Error;
        match *self {
            Error::InvalidParameter { name, value, requirement } => {
                write!(f, "parameter {name} = {} must be {requirement}", Num(value))
            }
            Error::CannotAssemble { gap, a2 } => write!(
                f,
                "geometry cannot be assembled: |L - l| - a1 = {} m >= a2 = {} m",
                Num(gap),
                Num(a2)
            ),
            Error::NonFinite { argument, component, value } => {
                write!(f, "{argument}[{component}] = {value} is not finite")
            }
            Error::NonFiniteResult { quantity } => {
                write!(f, "{quantity} is not finite: the inputs are too large for double precision")
            }
            Error::OutOfWorkspace { limb, excess } => match limb {
                Limb::Central => write!(
                    f,
                    "outside the workspace: the parallelogram needs |x2| < a5 (|x2| - a5 = {} m)",
                    Num(excess)
                ),
                _ => write!(
                    f,
                    "outside the workspace: eq. 1 has no real solution for the {} (short by {} m²)",
                    match limb {
                        Limb::Left => "left limb (A, C, E)",
                        Limb::Right => "right limb (B, D, F)",
                        _ => "two RSS limbs",
                    },
                    Num(excess)
                ),
            },
            Error::OtherAssemblyMode { distance } => write!(
                f,
                "outside the workspace: x is reachable only in the other assembly mode, det Jx < 0 (the working-mode pose of those angles is {} m away)",
                Num(distance)
            ),
            Error::MassMatrixNotPositiveDefinite { det } => {
                write!(f, "singular configuration: the mass matrix is not positive definite (det M = {})", Num(det))
            }
            Error::Singular { kind, value, tol } => {
                write!(f, "singular configuration: |{}| = {} < tol = {}", kind.measure(), Num(value.abs()), Num(tol))
            }
            Error::TooFewWaypoints { count } => write!(f, "a path needs at least 2 waypoints, got {count}"),
            Error::CoincidentWaypoints { index, point } => {
                write!(f, "waypoints {index} and {} coincide at {} m", index + 1, Coordinates(point))
            }
            Error::SharpTurn { index, point, turn, max } => write!(
                f,
                "the path turns by {:.1} degrees at waypoint {index} {} m: more than {} degrees needs a stop there (split it into strokes)",
                turn.to_degrees(),
                Coordinates(point),
                Num(max.to_degrees()),
            ),
            Error::BlendTooLong { segment, radius, need, length } => write!(
                f,
                "corner blends of radius {} m need {} m of segment {segment} (waypoints {segment} to {}), which is {} m long: use a smaller radius",
                Num(radius),
                Num(need),
                segment + 1,
                Num(length),
            ),
            Error::StrokeGap { stroke, distance } => {
                write!(f, "stroke {stroke} starts {} m away from where stroke {} ends", Num(distance), stroke - 1)
            }
            Error::GridTooSmall { points, least } => {
                write!(f, "grid must be an integer >= {least} (an interval per segment and blend), got {points}")
            }
            Error::GridTooCoarse { radius, s0, s1, intervals, min, need } => write!(
                f,
                "the grid is too coarse for the corner radius {} m: the blend at s = {}..{} m gets {intervals:.1} grid intervals, fewer than {min}: use a grid of {need} points or more, or a larger radius",
                Num(radius),
                Num(s0),
                Num(s1),
            ),
            Error::CannotHold { at, joint, effort, limit } => write!(
                f,
                "tau_max[{joint}] = {} {u} cannot hold the robot still at {at}: gravity (and Coulomb friction) need |tau{}| = {} {u}",
                Num(limit),
                joint + 1,
                Num(effort),
                u = UNITS[joint],
            ),
            Error::CannotMove { at } => write!(f, "the limits allow no motion at {at}: raise them"),
            Error::Located(never) => match never {},
        }
    }
}

impl fmt::Display for Located {
    /// `sample i: q = (…): ` where the error has a sample and its input (a non-finite input
    /// names itself in the cause instead), `the path leaves the usable workspace at grid point
    /// i (…): ` where it has a grid point, then the cause.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Place { sample, input, point } = self.at;
        if let Some(i) = sample {
            write!(f, "sample {i}: ")?;
        }
        if let Some(input) = input.filter(|_| !matches!(self.cause, Cause::NonFinite { .. })) {
            write!(f, "{input}: ")?;
        }
        if let Some(p) = point {
            write!(f, "the path leaves the usable workspace at {p}: ")?;
        }
        write!(f, "{}", self.cause)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Located(l) => write!(f, "{l}"),
            leaf => write!(f, "{}", leaf.cause()),
        }
    }
}

impl core::error::Error for Error {}
impl core::error::Error for Cause {}

/// "(x1, x2, x3)", each a [`Num`].
struct Coordinates([f64; 3]);

impl fmt::Display for Coordinates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.0.map(Num);
        write!(f, "({a}, {b}, {c})")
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

#[cfg(test)]
mod tests {
    use super::*;

    fn show(v: f64) -> std::string::String {
        std::format!("{}", Num(v))
    }

    #[test]
    fn numbers_are_readable() {
        assert_eq!(show(2.7755575615628914e-17), "2.77556e-17");
        assert_eq!(show(0.3), "0.3");
        assert_eq!(show(-0.30000000000000004), "-0.3");
        assert_eq!(show(1e-6), "1e-6");
        assert_eq!(show(123.456789), "123.457");
        assert_eq!(show(0.0), "0");
        assert_eq!(show(2.5e7), "2.5e7");
        assert_eq!(show(0.026), "0.026");
        assert_eq!(show(-1234.5), "-1234.5");
    }

    #[test]
    fn batch_errors_name_the_sample_and_its_input() {
        let error = Error::OutOfWorkspace { limb: Limb::Both, excess: 2.7755575615628914e-17 };
        let input = Some(Input { name: "q", value: [0.29, 0.0, -1.0 / 3.0] });
        let e = BatchError { index: 4, input, error };
        assert_eq!(
            std::format!("{e}"),
            "sample 4: q = (0.29, 0, -0.333333): outside the workspace: eq. 1 has no real solution for the two RSS limbs (short by 2.77556e-17 m²)"
        );
        let error = Error::NonFinite { argument: "qd", component: 1, value: f64::NAN };
        assert_eq!(std::format!("{}", BatchError { index: 2, input, error }), "sample 2: qd[1] = NaN is not finite");
    }

    #[test]
    fn a_batch_error_converts_into_an_error_with_its_message() {
        let error = Error::OutOfWorkspace { limb: Limb::Left, excess: 2.5e-3 };
        let input = Some(Input { name: "q", value: [0.29, 0.0, -1.0 / 3.0] });
        let e = BatchError { index: 4, input, error };
        let converted = Error::from(e);
        assert_eq!(converted.to_string(), e.to_string());
        assert_eq!(converted.code(), ErrorCode::OutOfReach);
        assert_eq!(converted.cause(), Cause::OutOfWorkspace { limb: Limb::Left, excess: 2.5e-3 });
        assert_eq!(converted.place(), Some(Place { sample: Some(4), input, point: None }));
        // the cause lifts back into the error it was
        assert_eq!(Error::from(converted.cause()), error);
        assert_eq!((error.place(), error.cause().code()), (None, ErrorCode::OutOfReach));
        // `?` converts
        let f = || -> Result<(), Error> { Err(e)? };
        assert_eq!(f(), Err(converted));
    }

    #[test]
    fn a_located_error_names_its_place() {
        let error = Error::Singular { kind: Singularity::DetJx, value: 0.6, tol: 0.7 };
        let point = GridPoint { index: 17, s: 0.25, x: [0.1, 0.0, 0.3] };
        let at_point = error.at(Place { point: Some(point), ..Place::default() });
        assert_eq!(
            std::format!("{at_point}"),
            "the path leaves the usable workspace at grid point 17 (s = 0.25 m, x = (0.1, 0, 0.3) m): singular configuration: |det Jx / a2^2| = 0.6 < tol = 0.7"
        );
        // a path of a batch of paths: the batch adds the path and its offset, the point stays
        let offset = Some(Input { name: "offset", value: [0.2, 0.0, 0.0] });
        let in_batch = Error::from(BatchError { index: 2, input: offset, error: at_point });
        assert!(std::format!("{in_batch}")
            .starts_with("sample 2: offset = (0.2, 0, 0): the path leaves the usable workspace at grid point 17 "));
        assert_eq!((in_batch.grid_point(), in_batch.code()), (Some(point), ErrorCode::SingularJx));
        // a single sample (no index) names its input, and a non-finite input names itself
        let q = Place { input: Some(Input { name: "q", value: [0.2345, 0.7, 0.7] }), ..Place::default() };
        let out = Error::OutOfWorkspace { limb: Limb::Both, excess: 0.0289833 }.at(q);
        assert_eq!(
            std::format!("{out}"),
            "q = (0.2345, 0.7, 0.7): outside the workspace: eq. 1 has no real solution for the two RSS limbs (short by 0.0289833 m²)"
        );
        let nan = Error::NonFinite { argument: "q", component: 1, value: f64::NAN }.at(q);
        assert_eq!(std::format!("{nan}"), "q[1] = NaN is not finite");
        // the planner's own errors carry their grid point
        let hold = Error::CannotHold { at: point, joint: 1, effort: 1.51, limit: 1.0 };
        assert_eq!((hold.grid_point(), hold.code()), (Some(point), ErrorCode::InvalidParameter));
        assert!(std::format!("{hold}").starts_with("tau_max[1] = 1 N m cannot hold the robot still at grid point 17 "));
    }

    #[test]
    fn codes_are_stable() {
        for (i, c) in ErrorCode::ALL.iter().enumerate() {
            assert_eq!(*c as usize, i);
        }
    }
}
