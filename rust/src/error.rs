//! The one error type of the crate. Each variant carries the numbers that explain it, and
//! maps to a stable [`ErrorCode`] that the masked batch mode writes per sample.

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
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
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

impl Error {
    /// The code of this error in the masked batch mode.
    pub fn code(&self) -> ErrorCode {
        match self {
            Error::InvalidParameter { .. } | Error::CannotAssemble { .. } => ErrorCode::InvalidParameter,
            Error::NonFinite { .. } => ErrorCode::NonFiniteInput,
            Error::NonFiniteResult { .. } => ErrorCode::NonFiniteResult,
            Error::OutOfWorkspace { limb: Limb::Central, .. } => ErrorCode::ParallelogramOutOfReach,
            Error::OutOfWorkspace { .. } => ErrorCode::OutOfReach,
            Error::MassMatrixNotPositiveDefinite { .. } => ErrorCode::MassMatrixNotPositiveDefinite,
            Error::OtherAssemblyMode { .. } => ErrorCode::OtherAssemblyMode,
            Error::Singular { kind: Singularity::DetJx, .. } => ErrorCode::SingularJx,
            Error::Singular { kind: Singularity::Parallelogram, .. } => ErrorCode::SingularParallelogram,
            Error::Singular { kind: Singularity::CoincidentCircles, .. } => ErrorCode::CoincidentCircles,
            Error::Singular { kind: Singularity::Arm(_), .. } => ErrorCode::SingularJq,
        }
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

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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
        }
    }
}

impl core::error::Error for Error {}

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
        let [a, b, c] = self.value.map(Num);
        write!(f, "{} = ({a}, {b}, {c})", self.name)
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
        match self.input {
            Some(input) if !matches!(self.error, Error::NonFinite { .. }) => {
                write!(f, "sample {}: {input}: {}", self.index, self.error)
            }
            _ => write!(f, "sample {}: {}", self.index, self.error),
        }
    }
}

impl core::error::Error for BatchError {}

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
    fn codes_are_stable() {
        for (i, c) in ErrorCode::ALL.iter().enumerate() {
            assert_eq!(*c as usize, i);
        }
    }
}
