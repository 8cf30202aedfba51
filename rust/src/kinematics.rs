//! Closed-form kinematics: eq. 1 (constraints), forward and inverse position, eq. 2
//! (Jacobians) and its time derivative (end-effector acceleration).
//!
//! Frame (docs/conventions.md): x1 along the central actuator, x3 down, origin at the base centre.
//! A = (0, −L, 0), B = (0, L, 0), C = (0, −L − a1 cos q2, a1 sin q2),
//! D = (0, L + a1 cos q3, a1 sin q3), E = x − (0, l, 0), F = x + (0, l, 0).

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Limb, Singularity};
use crate::lanes::{self, Lane, SinCos};
use crate::params::Params;
use crate::trig;

/// Default threshold on |det Jx| / a2² and on sin θ_H = s/a5 of the parallelogram below
/// which a configuration counts as singular.
pub const DEFAULT_SINGULAR_TOL: f64 = 1e-6;

/// Forward kinematics refuses circle centres closer than this times a2 (coincident circles:
/// the platform position would be decided by round-off).
pub const COINCIDENT_TOL: f64 = 1e-9;

/// Eq. 1: the three constraint residuals φ(q, x) [m, m², m²]; zero on the mechanism.
pub fn constraint_residuals(p: &Params, q: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    Vector3::from(residuals(p, q[0], x, SinCos::sin_cos(q[1]), SinCos::sin_cos(q[2])))
}

/// Eq. 1's residuals φ(q, x) from q1 and (sin, cos) of q2 and q3, lane-wise: the arithmetic
/// of [`constraint_residuals`] and of the batched kernel.
#[inline(always)]
pub(crate) fn residuals<S: Lane>(p: &Params, q1: S, x: &Vector3<S>, (s2, c2): (S, S), (s3, c3): (S, S)) -> [S; 3] {
    let (a1, a22, dl) = (S::splat(p.a1()), S::splat(p.a2_sq()), S::splat(p.dl()));
    let (e2, e3) = (x[1] + dl + a1 * c2, x[2] - a1 * s2);
    let (f2, f3) = (x[1] - dl - a1 * c3, x[2] - a1 * s3);
    let x1 = x[0] * x[0];
    [x[0] - q1, x1 + e2 * e2 + e3 * e3 - a22, x1 + f2 * f2 + f3 * f3 - a22]
}

/// Forward kinematics x(q) in closed form, in the working mode (docs/conventions.md): the
/// assembly mode with det Jx > 0, as at the home pose.
///
/// x1 = q1, and (x2, x3) is where the two circles of radius √(a2² − q1²) around
/// C + (0, l, 0) and D − (0, l, 0) meet.
///
/// ```
/// use asymbot::{kinematics::forward_kinematics, Params};
/// use nalgebra::Vector3;
/// let x = forward_kinematics(&Params::paper(), &Vector3::new(0.0, 0.25 * std::f64::consts::PI, 0.25 * std::f64::consts::PI)).unwrap();
/// assert!((x[2] - 0.319510).abs() < 1e-6 && x[0].abs() < 1e-15 && x[1].abs() < 1e-15);
/// ```
pub fn forward_kinematics(p: &Params, q: &Vector3<f64>) -> Result<Vector3<f64>, Error> {
    let (c, fk) = Configuration::compute(p, q);
    fk.check(p)?;
    Ok(c.x)
}

/// What the forward kinematics' checks need (see [`Fk::check`]): the squared circle radius
/// r² = a2² − q1², the squared half chord h² and the squared distance d² between the circle
/// centres. Where r² ≤ 0 or h² < 0 the position computed alongside is garbage.
#[derive(Clone, Copy, Debug)]
pub struct Fk<S: Lane = f64> {
    /// r² (m²)
    pub r2: S,
    /// h² (m²)
    pub h2: S,
    /// d² (m²)
    pub d2: S,
}

/// Eq. 1 solved for x in the working mode from q1 and the sines and cosines of q2, q3.
///
/// With d = P3 − P2 the vector between the circle centres and n = (−d3, d2)/|d| its normal,
/// the two roots are M ± h·n (M the midpoint, h the half chord), and det Jx = ±h·|d|: the
/// working mode is the + root. This departs from "the larger-x3 root", which is the same
/// root only while d points along +x2 (docs/conventions.md). Also returns h·|d| = √(h²·d²),
/// det Jx in the working mode.
#[inline(always)]
fn fk_raw<S: Lane>(p: &Params, q1: S, (s2, c2): (S, S), (s3, c3): (S, S)) -> (Vector3<S>, Fk<S>, S) {
    let (a1, dl, half) = (S::splat(p.a1()), S::splat(p.dl()), S::splat(0.5));
    let r2 = S::splat(p.a2_sq()) - q1 * q1;
    // centres of the two circles in the (x2, x3) plane
    let (y2, z2) = (-dl - a1 * c2, a1 * s2);
    let (y3, z3) = (dl + a1 * c3, a1 * s3);
    let (dy, dz) = (y3 - y2, z3 - z2);
    let d2 = dy * dy + dz * dz;
    let h2 = r2 - S::splat(0.25) * d2;
    // h·|d| as one square root, with 1/d² computed beside it, and h/|d| = h·|d|·(1/d²): the
    // division no longer sits between d² and the square root on the way to x and det Jx
    let hd = (h2.max0() * d2).sqrt();
    let k = hd * (S::splat(1.0) / d2);
    let x = Vector3::new(q1, half * (y2 + y3) - k * dz, half * (z2 + z3) + k * dy);
    (x, Fk { r2, h2, d2 }, hd)
}

/// Round-off allowance on h² = r² − d²/4 (m²): a half chord this slightly negative is the
/// tangent pose (the two circles of eq. 1 touching, h = 0, det Jx = 0), a singularity of the
/// mechanism, not a point outside the workspace (with Table 1, q = (0, 1e-9, 1e-9) gives
/// h² ≈ −1.4e-17 m² through round-off alone).
#[inline(always)]
fn tangent_slack<S: Lane>(r2: S, d2: S) -> S {
    S::splat(16.0 * f64::EPSILON) * (r2 + S::splat(0.25) * d2)
}

impl<S: Lane> Fk<S> {
    /// The refusals of [`Fk::check`], in its order, lane-wise: the circles do not meet (nor
    /// touch, to round-off), and they (nearly) coincide. NaN is refused by the first.
    #[inline(always)]
    fn refusals(&self, p: &Params) -> [S::Mask; 2] {
        let Fk { r2, h2, d2 } = *self;
        let coincident = S::splat((COINCIDENT_TOL * p.a2()) * (COINCIDENT_TOL * p.a2())).ge_mask(d2);
        [!(r2.gt_mask(S::zero()) & h2.ge_mask(-tangent_slack(r2, d2))), coincident]
    }
}

impl Fk<f64> {
    /// The forward kinematics' own checks: the two circles meet (or touch, to round-off),
    /// and are not (nearly) coincident.
    #[inline(always)]
    pub fn check(&self, p: &Params) -> Result<(), Error> {
        let Fk { r2, h2, d2 } = *self;
        let [apart, coincident] = self.refusals(p);
        if apart {
            return Err(Error::OutOfWorkspace { limb: Limb::Both, excess: -h2.min(r2) });
        }
        if coincident {
            // the circles (nearly) coincide: (x2, x3) is undetermined, or decided by round-off
            let value = Lane::sqrt(d2) / p.a2();
            return Err(Error::Singular { kind: Singularity::CoincidentCircles, value, tol: COINCIDENT_TOL });
        }
        Ok(())
    }
}

/// The checks a computation needs of a configuration: none (the residuals of eq. 1); at the
/// position (forward kinematics, Jacobians, margins), up to the singularities; velocities
/// and dynamics need Jx⁻¹ and the parallelogram; the task-space to joint-space maps also
/// need Jq⁻¹. Each includes the checks of the ones before it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Check {
    /// none: any finite inputs (eq. 1's residuals at any (q, x))
    Inputs,
    /// eq. 1 solvable, circles not coincident
    Position,
    /// also |x2| < a5, |det Jx|/a2² ≥ tol and sin θ_H ≥ tol
    Full,
    /// also |J_q22|/(a1 a2) ≥ tol and |J_q33|/(a1 a2) ≥ tol (no arm stretched or folded)
    Task,
}

/// The former name of [`Check`].
#[deprecated(note = "renamed `Check` (the SIMD level is `simd::SimdLevel`)")]
pub type Level = Check;

/// The refusals of [`check_configuration`], in its order, lane-wise: the parallelogram does
/// not reach x2 (|x2| ≥ a5), |det Jx|/a2² is below `tol` (or exactly zero, |det Jx| > 0
/// failing), and sin θ_H = s/a5 is.
#[inline(always)]
fn configuration_refusals<S: Lane>(p: &Params, tol: f64, x2: S, det_jx: S, s: S) -> [S::Mask; 3] {
    let (a22, a5) = (p.a2_sq(), p.a5());
    [x2.abs().ge_mask(S::splat(a5)), below(det_jx.abs(), tol * a22), below(s, tol * a5)]
}

/// Lane-wise: the magnitude `m` (≥ 0, or NaN) is below `min` or exactly zero (NaN refused
/// too), the singularity refusals' shared form.
#[inline(always)]
fn below<S: Lane>(m: S, min: f64) -> S::Mask {
    !(m.ge_mask(S::splat(min)) & m.gt_mask(S::zero()))
}

/// The further checks the dynamics needs: the parallelogram reaches x2 (|x2| < a5), and
/// neither |det Jx|/a2² nor sin θ_H = s/a5 is below `tol` (nor exactly zero).
#[inline(always)]
pub(crate) fn check_configuration(p: &Params, tol: f64, x2: f64, det_jx: f64, s: f64) -> Result<(), Error> {
    let (a22, a5) = (p.a2_sq(), p.a5());
    let [reach, det, flat] = configuration_refusals(p, tol, x2, det_jx, s);
    if reach {
        return Err(Error::OutOfWorkspace { limb: Limb::Central, excess: x2.abs() - a5 });
    }
    if det {
        return Err(Error::Singular { kind: Singularity::DetJx, value: det_jx / a22, tol });
    }
    if flat {
        return Err(Error::Singular { kind: Singularity::Parallelogram, value: s / a5, tol });
    }
    Ok(())
}

/// The refusals of the arms' checks at [`Check::Task`], lane-wise: |J_q22|/(a1 a2) and
/// |J_q33|/(a1 a2) below `tol` (or exactly zero), the left and the right limb.
#[inline(always)]
fn arm_refusals<S: Lane>(p: &Params, tol: f64, jq: [S; 2]) -> [S::Mask; 2] {
    let min = tol * (p.a1() * p.a2());
    [below(jq[0].abs(), min), below(jq[1].abs(), min)]
}

/// The checks of `level` on the values they read: the forward kinematics' (`fk`), from
/// [`Check::Full`] on those on x2, det Jx and s, and at [`Check::Task`] those on the
/// diagonal `jq` of Jq.
#[inline(always)]
fn check_values(
    p: &Params,
    level: Check,
    tol: f64,
    fk: Fk,
    [x2, det_jx, s]: [f64; 3],
    jq: [f64; 2],
) -> Result<(), Error> {
    if level == Check::Inputs {
        return Ok(());
    }
    fk.check(p)?;
    if level >= Check::Full {
        check_configuration(p, tol, x2, det_jx, s)?;
    }
    if level >= Check::Task {
        let a1a2 = p.a1() * p.a2();
        for ((j, limb), refused) in jq.into_iter().zip([Limb::Left, Limb::Right]).zip(arm_refusals(p, tol, jq)) {
            if refused {
                return Err(Error::Singular { kind: Singularity::Arm(limb), value: j / a1a2, tol });
            }
        }
    }
    Ok(())
}

/// The vector with `v` at index `j` and zeros elsewhere.
#[inline(always)]
pub(crate) fn axis<S: Lane>(j: usize, v: S) -> Vector3<S> {
    // no from_fn: its closure is not always inlined, and then not compiled for the batch's lanes
    let mut e = Vector3::zeros();
    e[j] = v;
    e
}

/// Which assembly modes inverse kinematics accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Assembly {
    /// Only the working mode (det Jx > 0): an x that the angles found assemble in the other
    /// mode is refused with [`Error::OtherAssemblyMode`].
    #[default]
    Working,
    /// Either mode: the angles that put the elbows on the branch asked for and satisfy eq. 1
    /// with x, whatever the sign of det Jx.
    Any,
}

/// The elbow branch of an RSS limb: on which side of the line from its base joint (A or B)
/// to its platform joint (E or F), in the limb's plane x1 = 0, the elbow (C or D) lies. It is
/// the sign of J_q22 (left limb) or J_q33 (right limb); the two branches meet where the arm
/// is stretched or folded (J = 0, a serial singularity).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub enum Elbow {
    /// The elbow on the side away from the symmetry plane x2 = 0, as at the home pose
    /// (J_q22 or J_q33 > 0).
    #[default]
    Out,
    /// The elbow on the side of the symmetry plane (J_q22 or J_q33 < 0), e.g. q2 = −1.2 rad.
    In,
}

impl Elbow {
    /// The branch of a sign: `Out` for > 0, `In` for < 0, `None` for 0 or NaN.
    pub fn from_sign(v: f64) -> Option<Elbow> {
        if v > 0.0 {
            Some(Elbow::Out)
        } else if v < 0.0 {
            Some(Elbow::In)
        } else {
            None
        }
    }
}

/// The elbow branches of the two RSS limbs; the default is the home pose's (both out).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub struct Branch {
    /// the left limb (A, C, E; q2)
    pub left: Elbow,
    /// the right limb (B, D, F; q3)
    pub right: Elbow,
}

impl Branch {
    /// The branch of the signs of J_q22 and J_q33 (the first two values of
    /// [`crate::Mechanism::branches`]); `None` where either is 0 (an arm stretched or folded).
    pub fn from_signs(left: f64, right: f64) -> Option<Branch> {
        Some(Branch { left: Elbow::from_sign(left)?, right: Elbow::from_sign(right)? })
    }
}

/// Inverse kinematics q(x) in closed form on the elbow branch of the home pose (elbows C
/// and D outside and below the base joints at q = (0, π/4, π/4)): [`inverse_kinematics_on`]
/// with the default [`Branch`].
pub fn inverse_kinematics(p: &Params, x: &Vector3<f64>, assembly: Assembly) -> Result<Vector3<f64>, Error> {
    inverse_kinematics_on(p, x, Branch::default(), assembly)
}

/// The two RSS limbs of eq. 1 solved for q2 and q3 at `L` positions side by side (see
/// [`inverse_kinematics_on`]), with the ratio k/r of each limb, in [−1, 1] where it reaches
/// (elsewhere its angle is garbage). Lane-wise scalar arithmetic and the lanes' atan2, so that
/// every lane width gives the same bits.
#[inline(always)]
pub(crate) fn limb_angles<const L: usize>(
    p: &Params,
    x: &[Vector3<f64>; L],
    branch: &[Branch; L],
) -> ([[f64; L]; 2], [[f64; L]; 2]) {
    let (a1, a22, dl) = (p.a1(), p.a2_sq(), p.dl());
    let (mut sin, mut cos, mut ratio) = ([[0.0; L]; 2], [[0.0; L]; 2], [[0.0; L]; 2]);
    for j in 0..L {
        let rho2 = a22 - x[j][0] * x[j][0];
        let beta = x[j][2];
        for (limb, (alpha, elbow)) in
            [(x[j][1] + dl, branch[j].left), (-x[j][1] + dl, branch[j].right)].into_iter().enumerate()
        {
            let r2 = alpha * alpha + beta * beta;
            let k = (rho2 - r2 - a1 * a1) / (2.0 * a1);
            ratio[limb][j] = k / r2.sqrt();
            let h = (r2 - k * k).max(0.0).sqrt();
            let h = if elbow == Elbow::Out { h } else { -h };
            // r²·(sin q, cos q) for q = ±acos(k/r) − atan2(β, α)
            (sin[limb][j], cos[limb][j]) = (h * alpha - k * beta, k * alpha + h * beta);
        }
    }
    ([trig::atan2(sin[0], cos[0]), trig::atan2(sin[1], cos[1])], ratio)
}

/// Whether k/r of a limb lets it reach (NaN does not).
#[inline(always)]
pub(crate) fn reaches(ratio: f64) -> bool {
    ratio.abs() <= 1.0
}

/// The largest distance between x and the forward kinematics of its inverse kinematics that
/// [`Assembly::Working`] accepts (m), relative to 1 + |x|.
pub(crate) const OTHER_MODE_TOL: f64 = 1e-9;

/// Inverse kinematics q(x) in closed form on the elbow branches `branch`, angles in
/// (−π, π]; with [`Assembly::Working`], refusing an x that these angles assemble only in the
/// other mode (det Jx < 0).
///
/// For each RSS limb eq. 1 reads α cos q − β sin q = k with α = ±x2 − l + L, β = x3,
/// k = (a2² − x1² − α² − β² − a1²)/(2 a1); then q = ±acos(k/r) − atan2(β, α) (r² = α² + β²),
/// the + root for the elbow out, the − root for the elbow in, computed as the one
/// atan2(±h α − k β, k α ± h β), h = √(r² − k²): the same angle, already in (−π, π], and
/// lane-wise branch-free for the batched calls (within 1e-14 of the two-function form).
pub fn inverse_kinematics_on(
    p: &Params,
    x: &Vector3<f64>,
    branch: Branch,
    assembly: Assembly,
) -> Result<Vector3<f64>, Error> {
    let ([[q2], [q3]], ratios) = limb_angles(p, &[*x], &[branch]);
    for (limb, (ratio, alpha)) in [Limb::Left, Limb::Right].into_iter().zip(ratios.into_iter().zip([x[1], -x[1]])) {
        if !reaches(ratio[0]) {
            // squared-reach shortfall: (|k| − r)·2a1 in m² (r by hypot: no overflow)
            let (a1, a22, dl) = (p.a1(), p.a2_sq(), p.dl());
            let (alpha, beta) = (alpha + dl, x[2]);
            let r = num_traits::Float::hypot(alpha, beta);
            let k = (a22 - x[0] * x[0] - alpha * alpha - beta * beta - a1 * a1) / (2.0 * a1);
            return Err(Error::OutOfWorkspace { limb, excess: (k.abs() - r) * 2.0 * a1 });
        }
    }
    let q = Vector3::new(x[0], q2, q3);
    if assembly == Assembly::Working {
        // eq. 1 holds for q and x, but x may be the other (det Jx < 0) root of the forward
        // kinematics of q: then x is not reachable in the working mode
        let distance = (forward_kinematics(p, &q)? - x).norm();
        if distance > OTHER_MODE_TOL * (1.0 + x.norm()) {
            return Err(Error::OtherAssemblyMode { distance });
        }
    }
    Ok(q)
}

/// Largest eq. 1 residual accepted at a given (q, x), relative to a2 (m) and a2² (m²).
pub const ASSEMBLY_TOL: f64 = 1e-9;

/// Whether (q, x) satisfies eq. 1, to [`ASSEMBLY_TOL`]: `Err(OutOfWorkspace)` with the
/// largest residual (m²) otherwise.
pub fn check_assembly(p: &Params, q: &Vector3<f64>, x: &Vector3<f64>) -> Result<(), Error> {
    let r = constraint_residuals(p, q, x);
    let (a2, a22) = (p.a2(), p.a2_sq());
    let excess = (r[0].abs() / a2).max(r[1].abs() / a22).max(r[2].abs() / a22);
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail too
    if !(excess <= ASSEMBLY_TOL) {
        return Err(Error::OutOfWorkspace { limb: Limb::Both, excess: excess * a2 * a2 });
    }
    Ok(())
}

/// Eq. 2: Jx and Jq at (q, x), with J_q33 corrected (docs/errata.md, erratum 2: the paper
/// prints the first term of J_q33 with a + sign; differentiating eq. 1 gives −). Unchecked:
/// (q, x) must satisfy eq. 1.
pub fn jacobians(p: &Params, q: &Vector3<f64>, x: &Vector3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let c = Configuration::assemble(p, q, x);
    (c.jx(), Matrix3::from_diagonal(&c.jq))
}

/// Everything position-level at one configuration, computed once and shared by the
/// kinematics and both dynamic models. `S` is `f64`, or [`F4`](crate::lanes::F4) for four
/// configurations at once.
#[derive(Clone, Copy, Debug)]
pub struct Configuration<S: Lane = f64> {
    /// actuator coordinates q = (q1 (m), q2 (rad), q3 (rad))
    pub q: Vector3<S>,
    /// end-effector position x (m)
    pub x: Vector3<S>,
    /// (sin q2, cos q2)
    pub sc2: (S, S),
    /// (sin q3, cos q3)
    pub sc3: (S, S),
    /// u = E − C (m): row 2 of Jx
    pub u: Vector3<S>,
    /// w = F − D (m): row 3 of Jx
    pub w: Vector3<S>,
    /// diagonal of Jq: (1, J_q22, J_q33) [1, m², m²]
    pub jq: Vector3<S>,
    /// det Jx (m²)
    pub det_jx: S,
    /// 1 / det Jx [1/m²]
    pub inv_det_jx: S,
    /// s = √(a5² − x2²) (m): height of the parallelogram (eq. 5f)
    pub s: S,
}

impl Configuration {
    /// Forward kinematics and the Jacobians at q, with the checks the dynamics needs:
    /// inside the workspace, |det Jx|/a2² ≥ `singular_tol`, and the parallelogram not
    /// flat (|x2| < a5 with sin θ_H = s/a5 ≥ `singular_tol`).
    pub fn new(p: &Params, q: &Vector3<f64>, singular_tol: f64) -> Result<Self, Error> {
        let (c, fk) = Self::compute(p, q);
        c.check(p, &fk, Check::Full, singular_tol)?;
        Ok(c)
    }

    /// The checks of `level` on this configuration and the [`Fk`] computed with it.
    #[inline(always)]
    pub fn check(&self, p: &Params, fk: &Fk, level: Check, singular_tol: f64) -> Result<(), Error> {
        check_values(p, level, singular_tol, *fk, [self.x[1], self.det_jx, self.s], [self.jq[1], self.jq[2]])
    }

    /// The position-level quantities at a given (q, x), without checks: (q, x) must satisfy
    /// eq. 1.
    pub fn assemble(p: &Params, q: &Vector3<f64>, x: &Vector3<f64>) -> Self {
        Self::from_trig(p, q, x, SinCos::sin_cos(q[1]), SinCos::sin_cos(q[2]), None)
    }

    /// Jx of eq. 2.
    pub fn jx(&self) -> Matrix3<f64> {
        Matrix3::new(1.0, 0.0, 0.0, self.u[0], self.u[1], self.u[2], self.w[0], self.w[1], self.w[2])
    }

    /// det Jq = J_q22 · J_q33 (m⁴).
    pub fn det_jq(&self) -> f64 {
        self.jq[1] * self.jq[2]
    }
}

impl<S: Lane> Configuration<S> {
    /// Forward kinematics and everything position-level at q, without checks: check the
    /// result with [`Configuration::check`] (lane by lane for several samples).
    #[inline(always)]
    pub fn compute(p: &Params, q: &Vector3<S>) -> (Self, Fk<S>) {
        let (sc2, sc3) = (q[1].sin_cos(), q[2].sin_cos());
        let (x, fk, hd) = fk_raw(p, q[0], sc2, sc3);
        (Self::from_trig(p, q, &x, sc2, sc3, Some(hd)), fk)
    }

    /// Whether every one of the configurations side by side passes the checks of `level`
    /// (the refusals of [`Configuration::check`], every one evaluated lane-wise and or-ed
    /// into one mask tested once).
    #[inline(always)]
    pub(crate) fn lanes_pass(&self, p: &Params, fk: &Fk<S>, level: Check, tol: f64) -> bool {
        if level == Check::Inputs {
            return true;
        }
        let mut refused = lanes::any(fk.refusals(p));
        if level >= Check::Full {
            refused = refused | lanes::any(configuration_refusals(p, tol, self.x[1], self.det_jx, self.s));
        }
        if level >= Check::Task {
            refused = refused | lanes::any(arm_refusals(p, tol, [self.jq[1], self.jq[2]]));
        }
        !S::any_lane(refused)
    }

    /// The normalized singularity margins, the one definition used everywhere:
    /// det Jx / a2² (signed; > 0 in the working mode), J_q22 / (a1·a2) and J_q33 / (a1·a2)
    /// (an arm stretched or folded at 0), and sin θ_H = √(a5² − x2²) / a5 (0 when the
    /// parallelogram is flat or cannot reach).
    #[inline(always)]
    pub fn margins(&self, p: &Params) -> [S; 4] {
        let (a1a2, a22) = (S::splat(1.0 / (p.a1() * p.a2())), S::splat(p.inv_a2_sq()));
        [self.det_jx * a22, self.jq[1] * a1a2, self.jq[2] * a1a2, self.s * S::splat(1.0 / p.a5())]
    }

    /// The position-level quantities from q, x and the sines and cosines of q2, q3; `hd` is
    /// h·|d| where the forward kinematics computed x in the working mode (see `fk_raw`), det Jx
    /// there.
    #[inline(always)]
    pub(crate) fn from_trig(
        p: &Params,
        q: &Vector3<S>,
        x: &Vector3<S>,
        sc2: (S, S),
        sc3: (S, S),
        hd: Option<S>,
    ) -> Self {
        let (a1, dl) = (S::splat(p.a1()), S::splat(p.dl()));
        let (s2, c2) = sc2;
        let (s3, c3) = sc3;
        let u = Vector3::new(x[0], x[1] + dl + a1 * c2, x[2] - a1 * s2);
        let w = Vector3::new(x[0], x[1] - dl - a1 * c3, x[2] - a1 * s3);
        let jq = Vector3::new(S::splat(1.0), a1 * (u[1] * s2 + u[2] * c2), a1 * (w[2] * c3 - w[1] * s3));
        // Departure: where x is the forward kinematics' working-mode root, det Jx = h·|d|
        // (fk_raw), so that det Jx and 1/det Jx need not wait for x, u and w (five operations
        // fewer on their chain); as accurate as u2·w3 − u3·w2 (within 2e-14 of it for
        // det Jx/a2² ≥ 0.01) and ≥ 0, as the working mode is. At a given x (`assemble`), the
        // general u2·w3 − u3·w2 (a match, not a closure: see `jxq`).
        let det_jx = match hd {
            Some(hd) => hd,
            None => u[1] * w[2] - u[2] * w[1],
        };
        let s = (S::splat(p.a5_sq()) - x[1] * x[1]).max0().sqrt();
        Configuration { q: *q, x: *x, sc2, sc3, u, w, jq, det_jx, inv_det_jx: S::splat(1.0) / det_jx, s }
    }

    /// J_xq = Jx⁻¹·Jq (eq. 5a) = ∂x/∂q, the task Jacobian, in closed form.
    #[inline(always)]
    pub fn jxq(&self) -> Matrix3<S> {
        // no closure for the columns: one not inlined is not compiled for the batch's lanes
        let jq = &self.jq;
        Matrix3::from_columns(&[
            self.jx_solve(&axis(0, jq[0])),
            self.jx_solve(&axis(1, jq[1])),
            self.jx_solve(&axis(2, jq[2])),
        ])
    }

    /// Jx⁻¹·v in closed form, Jx = [[1, 0, 0], [x1, u2, u3], [x1, w2, w3]] (no 3×3 inverse).
    #[inline(always)]
    pub fn jx_solve(&self, v: &Vector3<S>) -> Vector3<S> {
        let (u, w, k) = (&self.u, &self.w, self.inv_det_jx);
        let (r1, r2) = (v[1] - self.x[0] * v[0], v[2] - self.x[0] * v[0]);
        Vector3::new(v[0], (w[2] * r1 - u[2] * r2) * k, (u[1] * r2 - w[1] * r1) * k)
    }

    /// Jx⁻ᵀ·f in closed form.
    #[inline(always)]
    pub fn jx_solve_transposed(&self, f: &Vector3<S>) -> Vector3<S> {
        let (u, w, k) = (&self.u, &self.w, self.inv_det_jx);
        let (z1, z2) = ((w[2] * f[1] - w[1] * f[2]) * k, (u[1] * f[2] - u[2] * f[1]) * k);
        Vector3::new(f[0] - self.x[0] * (z1 + z2), z1, z2)
    }

    /// J_xqᵀ·f = Jq·Jx⁻ᵀ·f (Jq is diagonal): maps a force on x to the actuators.
    #[inline(always)]
    pub fn jxq_tr_mul(&self, f: &Vector3<S>) -> Vector3<S> {
        self.jq.component_mul(&self.jx_solve_transposed(f))
    }

    /// ∂C/∂q2, ∂²C/∂q2², ∂D/∂q3 and ∂²D/∂q3² (eq. 5b, 5c; and ∂³C/∂q2³ = −∂C/∂q2,
    /// ∂³D/∂q3³ = −∂D/∂q3).
    #[inline(always)]
    pub fn elbow_derivatives(&self, p: &Params) -> [Vector3<S>; 4] {
        let (a1, zero) = (S::splat(p.a1()), S::zero());
        let ((s2, c2), (s3, c3)) = (self.sc2, self.sc3);
        [
            Vector3::new(zero, a1 * s2, a1 * c2),
            Vector3::new(zero, a1 * c2, -a1 * s2),
            Vector3::new(zero, -a1 * s3, a1 * c3),
            Vector3::new(zero, -a1 * c3, -a1 * s3),
        ]
    }

    /// Velocities and accelerations of x, C and D for actuator rates (q̇, q̈) (eq. 2 and its
    /// time derivative).
    #[inline(always)]
    pub fn motion(&self, p: &Params, qd: &Vector3<S>, qdd: &Vector3<S>) -> Motion<S> {
        let [tc, tc2, td, td2] = self.elbow_derivatives(p);
        // C and D move in the plane x1 = 0: their first components are zero, not computed
        let (cd, dd) = (in_plane(tc, qd[1]), in_plane(td, qd[2]));
        let cdd = plane(tc, tc2, qdd[1], qd[1] * qd[1]);
        let ddd = plane(td, td2, qdd[2], qd[2] * qd[2]);
        let xd = self.jx_solve(&self.jq.component_mul(qd));
        let (vc, vd) = (xd - cd, xd - dd);
        // d/dt of |E − C|² = a2²:  u·ẍ = u·C̈ − |ẋ − Ċ|²  (and likewise for w)
        let rhs = Vector3::new(qdd[0], dot_plane(&self.u, &cdd) - vc.dot(&vc), dot_plane(&self.w, &ddd) - vd.dot(&vd));
        let xdd = self.jx_solve(&rhs);
        Motion { xd, xdd, tc, td, cd, dd, cdd, ddd }
    }
}

/// a·sa + b·sb for vectors in the plane x1 = 0 (their first components not computed). The
/// plane helpers of [`Configuration::motion`] are functions, not closures: a closure is not
/// always inlined, and then not compiled for the batch's lanes (see `Kernel::eval`).
#[inline(always)]
fn plane<S: Lane>(a: Vector3<S>, b: Vector3<S>, sa: S, sb: S) -> Vector3<S> {
    Vector3::new(S::zero(), a[1] * sa + b[1] * sb, a[2] * sa + b[2] * sb)
}

/// a·sa for a vector in the plane x1 = 0.
#[inline(always)]
fn in_plane<S: Lane>(a: Vector3<S>, sa: S) -> Vector3<S> {
    Vector3::new(S::zero(), a[1] * sa, a[2] * sa)
}

/// a·b for a in the plane x1 = 0.
#[inline(always)]
pub(crate) fn dot_plane<S: Lane>(a: &Vector3<S>, b: &Vector3<S>) -> S {
    a[1] * b[1] + a[2] * b[2]
}

/// Velocity- and acceleration-level quantities at one state.
#[derive(Clone, Copy, Debug)]
pub struct Motion<S: Lane = f64> {
    /// end-effector velocity ẋ (m/s)
    pub xd: Vector3<S>,
    /// end-effector acceleration ẍ (m/s²)
    pub xdd: Vector3<S>,
    /// ∂C/∂q2 (m/rad)
    pub tc: Vector3<S>,
    /// ∂D/∂q3 (m/rad)
    pub td: Vector3<S>,
    /// Ċ (m/s)
    pub cd: Vector3<S>,
    /// Ḋ (m/s)
    pub dd: Vector3<S>,
    /// C̈ (m/s²)
    pub cdd: Vector3<S>,
    /// D̈ (m/s²)
    pub ddd: Vector3<S>,
}
