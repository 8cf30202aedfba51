//! The one error type of the crate. Each variant carries the numbers that explain it.

use std::fmt;

/// Which limb or sub-chain a workspace or singularity error is about.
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
    /// mode (platform above the crossing of the distal bars): x is not reachable in the
    /// working mode. `distance` is |FK(IK(x)) − x| (m).
    OtherAssemblyMode {
        /// distance between x and the working-mode platform position of the angles found (m)
        distance: f64,
    },
    /// The configuration is singular or too close to it: `|value| < tol`.
    Singular {
        /// "det Jx / a2^2", "parallelogram sin(theta_H)" or
        /// "distance between the circle centres / a2" (coincident circles of eq. 1)
        quantity: &'static str,
        /// its (dimensionless) value
        value: f64,
        /// the threshold in force
        tol: f64,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidParameter { name, value, requirement } => {
                write!(f, "parameter {name} = {value} must be {requirement}")
            }
            Error::CannotAssemble { gap, a2 } => write!(
                f,
                "geometry cannot be assembled: |L - l| - a1 = {gap} m >= a2 = {a2} m"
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
                    "outside the workspace: the parallelogram needs |x2| < a5 (|x2| - a5 = {excess} m)"
                ),
                _ => write!(
                    f,
                    "outside the workspace: eq. 1 has no real solution for the {} (short by {excess} m^2)",
                    match limb {
                        Limb::Left => "left limb (A, C, E)",
                        Limb::Right => "right limb (B, D, F)",
                        _ => "two RSS limbs",
                    }
                ),
            },
            Error::OtherAssemblyMode { distance } => write!(
                f,
                "outside the workspace: x is reachable only in the other assembly mode (working-mode pose is {distance} m away)"
            ),
            Error::MassMatrixNotPositiveDefinite { det } => {
                write!(f, "singular configuration: the mass matrix is not positive definite (det M = {det:e})")
            }
            Error::Singular { quantity, value, tol } => {
                write!(f, "singular configuration: |{quantity}| = {:e} < tol = {tol:e}", value.abs())
            }
        }
    }
}

impl std::error::Error for Error {}

/// `Err(NonFinite)` naming the first NaN or ±inf component of `v`.
pub(crate) fn finite(argument: &'static str, v: &nalgebra::Vector3<f64>) -> Result<(), Error> {
    match v.iter().position(|c| !c.is_finite()) {
        Some(component) => Err(Error::NonFinite { argument, component, value: v[component] }),
        None => Ok(()),
    }
}

/// An error in a batched call, with the index of the first offending sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatchError {
    /// index of the first sample that failed
    pub index: usize,
    /// why it failed
    pub error: Error,
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "sample {}: {}", self.index, self.error)
    }
}

impl std::error::Error for BatchError {}
