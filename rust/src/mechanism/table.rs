//! The call table: one line per kernel, from which its scalar method, its batched method,
//! its Python method and its C function come, so that a new call is one kernel and one line.
//!
//! The table is [`crate::for_each_call`], a macro that hands its lines to a macro of the
//! caller's (the x-macro pattern): each layer turns the same lines into its own items. Here,
//! `mechanism_calls!` makes of each line the kernel's [`Signature`] (its inputs and output
//! widths), the checked scalar method of [`Mechanism`] and its batched `*_batch` method. The
//! Python bindings make a `#[pymethods]` method of each line with a `python { docstring }`
//! part (rust/py/src/table.rs), and the C library the bodies of its functions for each line
//! marked `c` (rust/c/src/table.rs). The C functions themselves stay written out in rust/c,
//! one line of body each: cbindgen, which generates include/asymbot.h, does not expand macros
//! (but on nightly), so a C function made by a macro would be missing from the header; a test
//! of the C crate holds the header to the table instead.
//!
//! A line reads
//! ```text
//! { /// the scalar method's documentation
//!   fn name[model](q, qd) -> ScalarResult = KernelType(model);
//!   /// the batched method's documentation
//!   fn name_batch -> (out: [3, 3], ...);   // or [out: [3], ...]: the outputs as one array
//!   python { /// the Python method's docstring }   // optional
//!   c }                                             // optional
//! ```
//! `[model]` when the call takes the mass model. The outputs are named as the paper names them
//! (the C library's messages name them) with their shapes per sample, whose products are the
//! kernel's widths; `(..)` makes them separate parameters of the batched method, `[..]` one
//! array of them.

use nalgebra::{Matrix3, Vector3};

use super::kernels::{
    BiasForces, Branches, ConstraintResiduals, DynamicsTerms, ForwardDynamics, ForwardDynamicsDerivatives,
    ForwardKinematicsMotion, FromRow, GravityForces, InverseDynamics, InverseDynamicsDerivatives, Jacobians,
    JointAccelerations, JointRates, KinematicsDerivativesKernel, Margins, MassMatrix, Position, RegressorKernel,
    Signature, TaskJacobian,
};
use super::{DynamicsDerivatives, KinematicsDerivatives, Mechanism, PositionVelocityAcceleration, Regressor};
use crate::batch::OnError;
use crate::dynamics::Model;
use crate::error::{BatchError, Error};

/// The table of the checked calls of [`Mechanism`], one line per kernel (see the source of
/// `rust/src/mechanism/table.rs` for the format): `for_each_call!(m)` expands to
/// `m! { line line ... }`. The binding crates (rust/py, rust/c) make their methods and
/// functions from it.
#[macro_export]
macro_rules! for_each_call {
    ($cb:ident) => {
        $cb! {
            {
                /// Forward kinematics x(q) (m), in the working mode (det Jx > 0).
                fn forward_kinematics(q) -> Vector3<f64> = Position;
                /// Batched [`Mechanism::forward_kinematics`]: q (3N) → x (3N).
                fn forward_kinematics_batch -> (x: [3]);
                c
            }
            {
                /// x, ẋ, ẍ from (q, q̇, q̈) (eq. 2 and its time derivative).
                fn forward_kinematics_motion(q, qd, qdd) -> PositionVelocityAcceleration = ForwardKinematicsMotion;
                /// Batched [`Mechanism::forward_kinematics_motion`]: (q, q̇, q̈) → (x, ẋ, ẍ).
                fn forward_kinematics_motion_batch -> [x: [3], xd: [3], xdd: [3]];
                c
            }
            {
                /// The branches at q: the signs of J_q22 and J_q33, the elbow branch of each RSS limb (+1
                /// out, as at the home pose; −1 in; see [`crate::Elbow`]), and of det Jx, the assembly mode
                /// (+1, the working mode, which the forward kinematics of q always takes); 0 exactly at
                /// the singularity. Defined up to the singularities.
                fn branches(q) -> [f64; 3] = Branches;
                /// Batched [`Mechanism::branches`]: q (3N) → the signs of J_q22, J_q33 and det Jx (3N).
                fn branches_batch -> (signs: [3]);
            }
            {
                /// Eq. 2: (Jx, Jq) at q. Defined up to and including singular configurations.
                fn jacobians(q) -> (Matrix3<f64>, Matrix3<f64>) = Jacobians;
                /// Batched [`Mechanism::jacobians`]: q (3N) → Jx, Jq (9N each, row-major 3×3 blocks).
                fn jacobians_batch -> (Jx: [3, 3], Jq: [3, 3]);
                python {
                    /// jacobians(q) -> (Jx, Jq) of eq. 2 (Jx ẋ = Jq q̇), each (3, 3) or (N, 3, 3).
                }
                c
            }
            {
                /// The normalized singularity margins at q: det Jx/a2² (signed), J_q22/(a1·a2),
                /// J_q33/(a1·a2) and sin θ_H (see [`Configuration::margins`]). Defined up to the
                /// singularities.
                ///
                /// [`Configuration::margins`]: crate::kinematics::Configuration::margins
                fn margins(q) -> [f64; 4] = Margins;
                /// Batched [`Mechanism::margins`]: q (3N) → margins (4N: det Jx/a2², J_q22/(a1·a2),
                /// J_q33/(a1·a2), sin θ_H per sample).
                fn margins_batch -> (margins: [4]);
                c
            }
            {
                /// Eq. 1: the constraint residuals φ(q, x) [m, m², m²] at any (q, x), zero on the
                /// mechanism ([`crate::kinematics::constraint_residuals`]).
                fn constraint_residuals(q, x) -> Vector3<f64> = ConstraintResiduals;
                /// Batched [`Mechanism::constraint_residuals`]: (q, x) → φ (3N).
                fn constraint_residuals_batch -> (phi: [3]);
                python {
                    /// constraint_residuals(q, x) -> phi, (3,) or (N, 3): the residuals of eq. 1 at any (q, x),
                    /// [x1 − q1 (m), |E − C|² − a2² (m²), |F − D|² − a2² (m²)], zero on the mechanism.
                }
                c
            }
            {
                /// The task Jacobian J = Jx⁻¹·Jq = ∂x/∂q at q (ẋ = J q̇).
                fn task_jacobian(q) -> Matrix3<f64> = TaskJacobian;
                /// Batched [`Mechanism::task_jacobian`]: q (3N) → J (9N, row-major 3×3 blocks).
                fn task_jacobian_batch -> (J: [3, 3]);
                python {
                    /// task_jacobian(q) -> J = Jx⁻¹·Jq = ∂x/∂q, (3, 3) or (N, 3, 3): ẋ = J q̇.
                }
                c
            }
            {
                /// Joint rates q̇ = Jq⁻¹·Jx·ẋ for an end-effector velocity ẋ at q. Refuses an arm
                /// stretched or folded (|J_q22| or |J_q33| / (a1 a2) below the threshold).
                fn joint_rates(q, xd) -> Vector3<f64> = JointRates;
                /// Batched [`Mechanism::joint_rates`]: (q, ẋ) → q̇ (3N).
                fn joint_rates_batch -> (qd: [3]);
                python {
                    /// joint_rates(q, xd) -> qd = Jq⁻¹·Jx·xd for the end-effector velocity xd (m/s).
                    /// Refuses an arm stretched or folded (SingularityError).
                }
                c
            }
            {
                /// Joint accelerations q̈ for an end-effector acceleration ẍ at (q, q̇) (eq. 1
                /// differentiated twice). Refuses what [`Mechanism::joint_rates`] refuses.
                fn joint_accelerations(q, qd, xdd) -> Vector3<f64> = JointAccelerations;
                /// Batched [`Mechanism::joint_accelerations`]: (q, q̇, ẍ) → q̈ (3N).
                fn joint_accelerations_batch -> (qdd: [3]);
                python {
                    /// joint_accelerations(q, qd, xdd) -> qdd for the end-effector acceleration xdd (m/s²)
                    /// at (q, qd) (eq. 1 differentiated twice).
                }
                c
            }
            {
                /// Inverse dynamics τ = [τ1 N, τ2 N·m, τ3 N·m] (eq. 6, appendix f1–f3 corrected).
                fn inverse_dynamics[model](q, qd, qdd) -> Vector3<f64> = InverseDynamics(model);
                /// Batched [`Mechanism::inverse_dynamics`]: (q, q̇, q̈) → τ (3N).
                fn inverse_dynamics_batch -> (tau: [3]);
                python {
                    /// inverse_dynamics(q, qd, qdd, model="lumped") -> tau [N, N·m, N·m].
                }
                c
            }
            {
                /// The regressor Y(q, q̇, q̈) (3 × 16) of the standard parameters π
                /// ([`crate::params::PI_NAMES`]): τ = Y·π for this mechanism's geometry, g and v_eps, and
                /// any π (`inverse_dynamics` of [`Params::with_pi`]`(π)`). In the lumped model the inertia
                /// columns are zero.
                ///
                /// [`Params::with_pi`]: crate::Params::with_pi
                fn regressor[model](q, qd, qdd) -> Regressor = RegressorKernel(model);
                /// Batched [`Mechanism::regressor`]: (q, q̇, q̈) → Y (48N, row-major 3 × 16 blocks).
                fn regressor_batch -> (Y: [3, $crate::params::P]);
                python {
                    /// regressor(q, qd, qdd, model="lumped") -> Y, (3, 16) or (N, 3, 16): tau = Y @ pi for
                    /// this geometry, g and v_eps and any standard parameters pi (PI_NAMES order: m1..m6, M,
                    /// I_AC, I_CE, I_par, fv1..fv3, fc1..fc3). The lumped model's inertia columns are zero.
                }
            }
            {
                /// Joint-space mass matrix M(q) (SPD; units mix kg, kg·m, kg·m²).
                fn mass_matrix[model](q) -> Matrix3<f64> = MassMatrix(model);
                /// Batched [`Mechanism::mass_matrix`]: q (3N) → M (9N, row-major 3×3 blocks).
                fn mass_matrix_batch -> (M: [3, 3]);
                python {
                    /// mass_matrix(q, model="lumped") -> M, (3, 3) or (N, 3, 3), symmetric positive definite.
                }
                c
            }
            {
                /// Bias forces h(q, q̇) = τ(q, q̇, 0).
                fn bias_forces[model](q, qd) -> Vector3<f64> = BiasForces(model);
                /// Batched [`Mechanism::bias_forces`]: (q, q̇) → h (3N).
                fn bias_forces_batch -> (h: [3]);
                python {
                    /// bias_forces(q, qd, model="lumped") -> h = tau(q, qd, 0): gravity, Coriolis,
                    /// centrifugal and friction terms.
                }
                c
            }
            {
                /// (M(q), h(q, q̇)), τ = M q̈ + h, from one kinematics evaluation.
                fn dynamics_terms[model](q, qd) -> (Matrix3<f64>, Vector3<f64>) = DynamicsTerms(model);
                /// Batched [`Mechanism::dynamics_terms`]: (q, q̇) → M (9N), h (3N).
                fn dynamics_terms_batch -> [M: [3, 3], h: [3]];
                python {
                    /// dynamics_terms(q, qd, model="lumped") -> (M, h), tau = M qdd + h, from one kinematics
                    /// evaluation.
                }
                c
            }
            {
                /// Gravity forces G(q) = τ(q, 0, 0) [N, N·m, N·m]: what the actuators must exert to hold
                /// the robot still.
                fn gravity_forces[model](q) -> Vector3<f64> = GravityForces(model);
                /// Batched [`Mechanism::gravity_forces`]: q (3N) → G (3N).
                fn gravity_forces_batch -> (G: [3]);
                python {
                    /// gravity_forces(q, model="lumped") -> G = tau(q, 0, 0): the actuator forces that hold
                    /// the robot still.
                }
                c
            }
            {
                /// Forward dynamics q̈ = M⁻¹(τ − h).
                fn forward_dynamics[model](q, qd, tau) -> Vector3<f64> = ForwardDynamics(model);
                /// Batched [`Mechanism::forward_dynamics`]: (q, q̇, τ) → q̈ (3N).
                fn forward_dynamics_batch -> (qdd: [3]);
                python {
                    /// forward_dynamics(q, qd, tau, model="lumped") -> qdd = M⁻¹(tau − h).
                }
                c
            }
            {
                /// The derivatives of the inverse dynamics at (q, q̇, q̈): (∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ = M(q)),
                /// exact to round-off (a tangent model, see [`crate::dynamics::derivatives`]), friction
                /// included. With the exact Coulomb law (v_eps = 0), ∂τ_i/∂q̇_i has no Coulomb part: its
                /// derivative is zero away from q̇_i = 0, and undefined at q̇_i = 0, where zero is
                /// returned. Refuses what [`Mechanism::inverse_dynamics`] refuses.
                fn inverse_dynamics_derivatives[model](q, qd, qdd) -> DynamicsDerivatives
                    = InverseDynamicsDerivatives(model);
                /// Batched [`Mechanism::inverse_dynamics_derivatives`]: (q, q̇, q̈) → ∂τ/∂q, ∂τ/∂q̇,
                /// ∂τ/∂q̈ (9N each, row-major 3×3 blocks).
                fn inverse_dynamics_derivatives_batch -> [dtau_dq: [3, 3], dtau_dqd: [3, 3], dtau_dqdd: [3, 3]];
                python {
                    /// inverse_dynamics_derivatives(q, qd, qdd, model="lumped") -> (dtau_dq, dtau_dqd,
                    /// dtau_dqdd), each (3, 3) or (N, 3, 3) with entry [i, j] = ∂tau_i/∂(q, qd, qdd)_j, exact
                    /// to round-off; dtau_dqdd is M(q). With friction: at v_eps = 0 (the sign law) the
                    /// Coulomb term's derivative is zero (undefined at qd_i = 0, where zero is returned).
                }
                c
            }
            {
                /// The derivatives of the forward dynamics at (q, q̇, τ): (∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹),
                /// from those of the inverse dynamics at q̈ = FD(q, q̇, τ) (Carpentier & Mansard 2018):
                /// ∂q̈/∂q = −M⁻¹ ∂τ/∂q, ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇. Refuses what
                /// [`Mechanism::forward_dynamics`] refuses.
                fn forward_dynamics_derivatives[model](q, qd, tau) -> DynamicsDerivatives
                    = ForwardDynamicsDerivatives(model);
                /// Batched [`Mechanism::forward_dynamics_derivatives`]: (q, q̇, τ) → ∂q̈/∂q, ∂q̈/∂q̇,
                /// ∂q̈/∂τ (9N each, row-major 3×3 blocks).
                fn forward_dynamics_derivatives_batch -> [dqdd_dq: [3, 3], dqdd_dqd: [3, 3], dqdd_dtau: [3, 3]];
                python {
                    /// forward_dynamics_derivatives(q, qd, tau, model="lumped") -> (dqdd_dq, dqdd_dqd,
                    /// dqdd_dtau), each (3, 3) or (N, 3, 3), at qdd = forward_dynamics(q, qd, tau):
                    /// dqdd_dq = −M⁻¹ dtau_dq, dqdd_dqd = −M⁻¹ dtau_dqd, dqdd_dtau = M⁻¹.
                }
                c
            }
            {
                /// The derivatives of the end effector's motion (x, ẋ, ẍ) at (q, q̇, q̈), for task-space
                /// costs. Refuses what [`Mechanism::forward_kinematics_motion`] refuses.
                fn kinematics_derivatives(q, qd, qdd) -> KinematicsDerivatives = KinematicsDerivativesKernel;
                /// Batched [`Mechanism::kinematics_derivatives`]: (q, q̇, q̈) → ∂x/∂q, ∂ẋ/∂q, ∂ẋ/∂q̇,
                /// ∂ẍ/∂q, ∂ẍ/∂q̇, ∂ẍ/∂q̈ (9N each, row-major 3×3 blocks).
                fn kinematics_derivatives_batch
                    -> [dx_dq: [3, 3], dxd_dq: [3, 3], dxd_dqd: [3, 3], dxdd_dq: [3, 3], dxdd_dqd: [3, 3], dxdd_dqdd: [3, 3]];
                python {
                    /// kinematics_derivatives(q, qd, qdd) -> (dx_dq, dxd_dq, dxd_dqd, dxdd_dq, dxdd_dqd,
                    /// dxdd_dqdd), each (3, 3) or (N, 3, 3): the derivatives of the end effector's (x, xd,
                    /// xdd) with respect to (q, qd, qdd). dx_dq = dxd_dqd = dxdd_dqdd is the task Jacobian J,
                    /// dxd_dq = J̇ and dxdd_dqd = 2 J̇.
                }
            }
        }
    };
}

/// The number of its arguments, as a literal (up to the six outputs of a call).
macro_rules! count {
    ($a:tt) => {
        1
    };
    ($a:tt, $b:tt) => {
        2
    };
    ($a:tt, $b:tt, $c:tt) => {
        3
    };
    ($a:tt, $b:tt, $c:tt, $d:tt) => {
        4
    };
    ($a:tt, $b:tt, $c:tt, $d:tt, $e:tt) => {
        5
    };
    ($a:tt, $b:tt, $c:tt, $d:tt, $e:tt, $f:tt) => {
        6
    };
}

/// The batched methods' inputs: one slice for one input, else an array of them (the pattern
/// `in_rows!(pat q, qd)` of type `in_rows!(ty q, qd)`).
macro_rules! in_rows {
    (pat $q:ident) => { $q };
    (pat $($i:ident),+) => { [$($i),+] };
    (ty $q:ident) => { &[f64] };
    (ty $($i:ident),+) => { [&[f64]; count!($($i),+)] };
}

/// The items of each line of the table: the kernel's [`Signature`], the scalar method and the
/// batched method of [`Mechanism`].
macro_rules! mechanism_calls {
    ($({ $($line:tt)* })*) => { $(mechanism_calls!(@line $($line)*);)* };
    (@line
        $(#[doc = $doc:literal])*
        fn $name:ident $([$model:ident])? ($($i:ident),+) -> $ty:ty = $k:ident $(($($ka:ident),*))?;
        $(#[doc = $bdoc:literal])*
        fn $batch:ident -> $outs:tt;
        $($bindings:tt)*
    ) => {
        mechanism_calls!(@signature $k [$($i),+] $outs);
        impl Mechanism {
            $(#[doc = $doc])*
            pub fn $name(&self, $($model: Model,)? $($i: &Vector3<f64>),+) -> Result<$ty, Error> {
                self.run(&$k $(($($ka),*))?, [$(*$i),+]).map(FromRow::from_row)
            }
        }
        mechanism_calls!(@batch [$(#[doc = $bdoc])*] $batch ($($model)?) [$($i),+] $outs
            ($k $(($($ka),*))?));
    };
    (@signature $k:ident $ins:tt [$($o:ident: $d:tt),+]) => {
        mechanism_calls!(@signature $k $ins ($($o: $d),+));
    };
    (@signature $k:ident [$($i:ident),+] ($($o:ident: [$($d:expr),+]),+)) => {
        impl Signature<{ count!($($i),+) }, { 0 $(+ 1 $(* $d)+)+ }> for $k {
            const INPUTS: [&'static str; count!($($i),+)] = [$(stringify!($i)),+];
            const WIDTHS: &'static [usize] = &[$(1 $(* $d)+),+];
        }
    };
    // the outputs as parameters of their own, or as one array
    (@batch $doc:tt $batch:ident $model:tt $ins:tt ($($o:ident: $d:tt),+) $kernel:expr) => {
        mechanism_calls!(@batch $doc $batch $model $ins [$($o),+] { $($o: &mut [f64],)+ } $kernel);
    };
    (@batch $doc:tt $batch:ident $model:tt $ins:tt [$($o:ident: $d:tt),+] $kernel:expr) => {
        mechanism_calls!(@batch $doc $batch $model $ins [$($o),+] { [$($o),+]: [&mut [f64]; count!($($o),+)], } $kernel);
    };
    // `{ $params }`: the outputs' parameters
    (@batch [$($doc:tt)*] $batch:ident ($($model:ident)?) [$($i:ident),+] [$($o:ident),+] { $($params:tt)* }
        $kernel:expr
    ) => {
        impl Mechanism {
            $($doc)*
            #[allow(non_snake_case)] // the paper's names
            pub fn $batch(
                &self,
                $($model: Model,)?
                in_rows!(pat $($i),+): in_rows!(ty $($i),+),
                $($params)*
                on_error: OnError<'_>,
            ) -> Result<usize, BatchError> {
                self.batch(&$kernel, [$($i),+], [$($o),+], on_error)
            }
        }
    };
}

crate::for_each_call!(mechanism_calls);
