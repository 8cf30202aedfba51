//! Time-optimal motion along a task-space path under the actuators' limits (TOPP): the path
//! x(s), x′(s), x″(s) given on a grid of s, the fastest ṡ(s) that keeps every actuator
//! effort (and, optionally, every joint rate and acceleration) within its limit, with the
//! path at rest at both ends of each of its pieces.
//!
//! At each grid point the closed-form inverse kinematics gives q, the Jacobians q′ and q″
//! (exact: [`Mechanism::joint_rates`](crate::Mechanism::joint_rates) and
//! [`Mechanism::joint_accelerations`](crate::Mechanism::joint_accelerations) at ṡ = 1,
//! s̈ = 0), and three inverse-dynamics evaluations the coefficients of
//! τ = a s̈ + b ṡ² + c + fv∘q′ ṡ + τ_c. TOPP-RA (Pham & Pham 2018) then computes the
//! controllable sets backwards and the profile forwards on x = ṡ², u = s̈ (module `topp`)
//! under the constraints of the limits, one type per kind (module `constraints`);
//! every one-step problem is solved in closed form. Friction:
//!
//! - Coulomb (τ_c): exact for the sign law (fc∘sign(q′), since ṡ > 0 along the path), except
//!   next to a grid interval in which some q′_j changes sign, where both signs are allowed
//!   for (conservative); bounded by 0 and fc∘sign(q′) for the smooth law (conservative).
//! - Viscous (fv∘q′ ṡ = fv∘q′ √x, not linear in x): conservative. Where it opposes the
//!   actuator it is bounded by √x ≤ (x + ν²)/(2ν), exact at x = ν², and where it helps it is
//!   left out; ν is the previous pass's ṡ, and the passes repeat until the time settles.
//!
//! The planner allocates its per-grid-point vectors once and reuses them from one path to the
//! next: [`durations`] plans many translated copies of one path (a map of the cycle time over
//! the workspace, a design study) with one planner per thread.
//!
//! The modules: `limits` (the actuators' limits, the singularity margins), [`path`] (the
//! path builders, their check against a mechanism, their grid and the planner's view of it,
//! [`TaskPath`]), `terms` (the
//! efforts along a path), `constraints`, `topp` (the closed-form one-step problems),
//! `planner` ([`Planner`]), `smooth` (smooth plans, [`Planner::plan_smooth`], and the time law
//! of every plan, [`TimeLaw`]) and `batch` ([`durations`]).

mod batch;
mod constraints;
mod limits;
pub mod path;
mod planner;
mod smooth;
mod terms;
mod topp;

pub use batch::durations;
pub use constraints::NONE;
pub use limits::{Limit, Limits, MarginLimits, DEFAULT_MARGINS};
pub use path::TaskPath;
pub use planner::{Planner, Profile};
pub use smooth::{Samples, Smooth, TimeLaw};
