//! asymbot: closed-form kinematics and inverse dynamics of the 3-dof asymmetric parallel
//! pick-and-place robot (2 RSS limbs + a central PPaP limb, three translations), after the
//! paper "Dynamic Model of a 3-dof Asymmetric Parallel Mechanism".
//!
//! Conventions (binding, docs/conventions.md): x1 along the central prismatic actuator, x3
//! points down (gravity +g along x3), working mode the assembly mode with det Jx > 0 (as at
//! the home pose); SI units throughout.
//!
//! Layers: [`params`] (physics only) → [`kinematics`] → [`dynamics`] (one file per
//! algorithm, generic over the [`lanes`] types) → [`Mechanism`] (checked calls on one
//! sample) → [`batch`] (the same kernels over N samples, four at a time) → the bindings
//! (member crates: `rust/py`, the Python extension). Without the `std` feature the crate is `#![no_std]`.
//!
//! ```
//! use asymbot::{Mechanism, Model, Params};
//! use nalgebra::Vector3;
//! let mech = Mechanism::new(Params::paper());
//! let q = Vector3::new(0.0, std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4);
//! let tau = mech.inverse_dynamics(Model::Lumped, &q, &Vector3::zeros(), &Vector3::zeros()).unwrap();
//! // symmetric static pose: no force on the central slider, equal torques on q2 and q3
//! assert!(tau[0].abs() < 1e-12 && (tau[1] - tau[2]).abs() < 1e-12);
//! ```

#![cfg_attr(all(not(feature = "std"), not(test)), no_std)]

pub mod batch;
pub mod control;
pub mod dual;
pub mod dynamics;
pub mod error;
pub mod kinematics;
pub mod lanes;
mod mechanism;
pub mod paper;
pub mod params;
#[cfg(feature = "std")]
pub mod plan;
pub mod simd;
pub mod trig;

/// The Rust examples of README.md, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;

/// The Rust examples of docs/rust.md, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../docs/rust.md")]
pub struct RustDocsDoctests;

pub use batch::OnError;
pub use dynamics::{Model, ParseModelError};
pub use error::{BatchError, Error, ErrorCode, Input, Limb, Singularity};
pub use kinematics::{Assembly, Branch, Elbow};
pub use mechanism::{DynamicsDerivatives, KinematicsDerivatives, Mechanism, Regressor};
/// The linear-algebra crate of the API's vectors and matrices, re-exported so that users need
/// not match its version.
pub use nalgebra;
pub use params::{Params, RawParams};
