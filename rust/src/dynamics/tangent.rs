//! The tangents of the kinematics: along q_j, q̇_j or q̈_j, the directional derivative of every
//! quantity of [`Configuration`] and [`Motion`] that the dynamics reads (eq. 1 differentiated
//! once and twice, see [`super::derivatives`]), which the models' bases differentiate term by
//! term (`lumped::tangent`, `distributed::tangent`).

use nalgebra::{Matrix3, Vector3};

use crate::kinematics::{Configuration, Motion};
use crate::lanes::Lane;
use crate::params::Params;

/// The directional derivatives, along q_j, q̇_j or q̈_j, of what the dynamics reads. Each
/// field is the derivative of the field of the same name of [`Configuration`] or [`Motion`];
/// the position-level ones are zero along q̇ and q̈, the rates too along q̈. The direction
/// is known when the code is compiled (every call is inlined with a constant `j`), so that
/// the terms it zeroes are skipped by [`Tangent::along_c`] and the like rather than
/// multiplied by zero.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tangent<S: Lane> {
    /// the direction: along q_j, q̇_j or q̈_j
    j: usize,
    along: Along,
    /// position level: δx, δu, δw, δ(diagonal of Jq), δs, δ(sin q2, cos q2), δ(sin q3, cos q3),
    /// δ(∂C/∂q2), δ(∂D/∂q3)
    pub x: Vector3<S>,
    pub u: Vector3<S>,
    pub w: Vector3<S>,
    pub jq: Vector3<S>,
    pub s: S,
    pub sc2: (S, S),
    pub sc3: (S, S),
    pub tc: Vector3<S>,
    pub td: Vector3<S>,
    /// rates: δẋ, δẍ, δĊ, δḊ, δC̈, δD̈
    pub xd: Vector3<S>,
    pub xdd: Vector3<S>,
    pub cd: Vector3<S>,
    pub dd: Vector3<S>,
    pub cdd: Vector3<S>,
    pub ddd: Vector3<S>,
}

/// Which input a [`Tangent`] moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Along {
    Q,
    Qd,
    Qdd,
}

/// The motion at (q, q̇, q̈) with what every direction's tangent reads: J_xq and the
/// derivatives of the elbows C, D.
pub(super) struct Point<S: Lane> {
    pub m: Motion<S>,
    pub jxq: Matrix3<S>,
    pub elbow: [Vector3<S>; 4],
}

impl<S: Lane> Point<S> {
    #[inline(always)]
    pub fn new(p: &Params, c: &Configuration<S>, qd: &Vector3<S>, qdd: &Vector3<S>) -> Self {
        Point { m: c.motion(p, qd, qdd), jxq: c.jxq(), elbow: c.elbow_derivatives(p) }
    }

    /// J_xqᵀ·f from J_xq itself, whose first row is (1, 0, 0) exactly (x1 = q1): 6
    /// multiplications where [`Configuration::jxq_tr_mul`] solves with Jx.
    #[inline(always)]
    pub fn jxq_tr_mul(&self, f: &Vector3<S>) -> Vector3<S> {
        let j = &self.jxq;
        Vector3::new(
            f[0] + (j[(1, 0)] * f[1] + j[(2, 0)] * f[2]),
            j[(1, 1)] * f[1] + j[(2, 1)] * f[2],
            j[(1, 2)] * f[1] + j[(2, 2)] * f[2],
        )
    }
}

/// Jx⁻¹·(0, r1, r2): what the velocity and acceleration constraints give along q (δẋ1 = δẍ1
/// = 0), without [`Configuration::jx_solve`]'s terms of the first component.
#[inline(always)]
fn jx_solve_rows<S: Lane>(c: &Configuration<S>, r1: S, r2: S) -> Vector3<S> {
    let (u, w, k) = (&c.u, &c.w, c.inv_det_jx);
    Vector3::new(S::zero(), (w[2] * r1 - u[2] * r2) * k, (u[1] * r2 - w[1] * r1) * k)
}

impl<S: Lane> Tangent<S> {
    /// Whether the configuration moves (along q).
    #[inline(always)]
    pub fn moves(&self) -> bool {
        self.along == Along::Q
    }

    /// Whether the rates ẋ, Ċ, Ḋ move (along q and q̇; along q̈ only the accelerations do).
    #[inline(always)]
    pub fn rates_move(&self) -> bool {
        self.along != Along::Qdd
    }

    /// Whether q2 moves, hence C and ∂C/∂q2 (along q2).
    #[inline(always)]
    pub fn along_c(&self) -> bool {
        self.along == Along::Q && self.j == 1
    }

    /// Whether q3 moves, hence D and ∂D/∂q3 (along q3).
    #[inline(always)]
    pub fn along_d(&self) -> bool {
        self.along == Along::Q && self.j == 2
    }

    /// Whether q̇_i moves (along q̇_i, δq̇_i = 1).
    #[inline(always)]
    pub fn along_rate(&self, i: usize) -> bool {
        self.along == Along::Qd && self.j == i
    }

    /// Whether q̈_i moves (along q̈_i, δq̈_i = 1).
    #[inline(always)]
    pub fn along_acceleration(&self, i: usize) -> bool {
        self.along == Along::Qdd && self.j == i
    }

    /// Along q_j (j = 0, 1, 2) at the rates (q̇, q̈) of `pt`.
    #[inline(always)]
    pub fn along_q(c: &Configuration<S>, pt: &Point<S>, qd: &Vector3<S>, qdd: &Vector3<S>, j: usize) -> Self {
        let (z, zv) = (S::zero(), Vector3::zeros());
        let [tc, tc2, td, td2] = pt.elbow;
        let ((s2, c2), (s3, c3)) = (c.sc2, c.sc3);
        let (vc, vd) = (pt.m.xd - pt.m.cd, pt.m.xd - pt.m.dd);
        let x = pt.jxq.column(j).into_owned();
        let mut t = Tangent {
            j,
            along: Along::Q,
            x,
            u: x,
            w: x,
            jq: Vector3::new(z, x.dot(&tc), x.dot(&td)),
            s: -(c.x[1] * x[1]) / c.s,
            sc2: (z, z),
            sc3: (z, z),
            tc: zv,
            td: zv,
            xd: zv,
            xdd: zv,
            cd: zv,
            dd: zv,
            cdd: zv,
            ddd: zv,
        };
        // velocity constraints: u·δẋ = u·δĊ − δu·(ẋ − Ċ), δẋ1 = 0
        let (mut r1, mut r2) = (-t.u.dot(&vc), -t.w.dot(&vd));
        // q2 moves C and ∂C/∂q2 (q3, D likewise): Ċ = ∂C/∂q2 q̇2, C̈ = ∂C/∂q2 q̈2 +
        // ∂²C/∂q2² q̇2², with ∂³C/∂q2³ = −∂C/∂q2
        if t.along_c() {
            t.sc2 = (c2, -s2);
            t.tc = tc2;
            t.u = x - tc;
            t.jq[1] = t.u.dot(&tc) + c.u.dot(&tc2);
            t.cd = tc2 * qd[1];
            t.cdd = tc2 * qdd[1] - tc * (qd[1] * qd[1]);
            r1 = c.u.dot(&t.cd) - t.u.dot(&vc);
        }
        if t.along_d() {
            t.sc3 = (c3, -s3);
            t.td = td2;
            t.w = x - td;
            t.jq[2] = t.w.dot(&td) + c.w.dot(&td2);
            t.dd = td2 * qd[2];
            t.ddd = td2 * qdd[2] - td * (qd[2] * qd[2]);
            r2 = c.w.dot(&t.dd) - t.w.dot(&vd);
        }
        t.xd = jx_solve_rows(c, r1, r2);
        // acceleration constraints: u·δẍ = u·δC̈ − δu·(ẍ − C̈) − 2 (ẋ − Ċ)·(δẋ − δĊ), δẍ1 = 0
        let two = S::splat(2.0);
        let mut a1 = -t.u.dot(&(pt.m.xdd - pt.m.cdd)) - two * vc.dot(&(t.xd - t.cd));
        let mut a2 = -t.w.dot(&(pt.m.xdd - pt.m.ddd)) - two * vd.dot(&(t.xd - t.dd));
        if t.along_c() {
            a1 += c.u.dot(&t.cdd);
        }
        if t.along_d() {
            a2 += c.w.dot(&t.ddd);
        }
        t.xdd = jx_solve_rows(c, a1, a2);
        t
    }

    /// Along q̇_j (j = 0, 1, 2), from the tangent `tq` along q_j at the same point: the
    /// configuration stays, δẋ = J_xq e_j, and each point's acceleration moves twice as much
    /// as its velocity does along q_j (ṗ = J_p q̇ and p̈ = J_p q̈ + J̇_p q̇ give ∂ṗ/∂q = J̇_p
    /// and ∂p̈/∂q̇ = 2 J̇_p).
    #[inline(always)]
    pub fn along_qd(pt: &Point<S>, tq: &Self, j: usize) -> Self {
        let (zv, two) = (Vector3::zeros(), S::splat(2.0));
        let [tc, _, td, _] = pt.elbow;
        let rates = [if j == 1 { tc } else { zv }, if j == 2 { td } else { zv }];
        let accelerations = [tq.xd * two, tq.cd * two, tq.dd * two];
        Self::at_rest(j, Along::Qd, pt.jxq.column(j).into_owned(), rates, accelerations)
    }

    /// Along q̈_j (j = 0, 1, 2): only the accelerations move, δẍ = J_xq e_j, δC̈ = ∂C/∂q2 δq̈2,
    /// δD̈ = ∂D/∂q3 δq̈3 (τ is linear in q̈: the tangent's δτ is column j of M(q)).
    #[inline(always)]
    pub fn along_qdd(pt: &Point<S>, j: usize) -> Self {
        let zv = Vector3::zeros();
        let [tc, _, td, _] = pt.elbow;
        let accelerations = [pt.jxq.column(j).into_owned(), if j == 1 { tc } else { zv }, if j == 2 { td } else { zv }];
        Self::at_rest(j, Along::Qdd, zv, [zv, zv], accelerations)
    }

    /// A direction along which the configuration stays: δẋ = `xd`, (δĊ, δḊ) = `rates`,
    /// (δẍ, δC̈, δD̈) = `accelerations`.
    #[inline(always)]
    fn at_rest(j: usize, along: Along, xd: Vector3<S>, rates: [Vector3<S>; 2], accelerations: [Vector3<S>; 3]) -> Self {
        let (z, zv) = (S::zero(), Vector3::zeros());
        let ([cd, dd], [xdd, cdd, ddd]) = (rates, accelerations);
        Tangent {
            j,
            along,
            x: zv,
            u: zv,
            w: zv,
            jq: zv,
            s: z,
            sc2: (z, z),
            sc3: (z, z),
            tc: zv,
            td: zv,
            xd,
            xdd,
            cd,
            dd,
            cdd,
            ddd,
        }
    }
}
