//! Forward-mode dual numbers over any [`Lane`]: `Dual<S, N>` carries a value and `N` partial
//! derivatives, each an `S` (f64 for one sample, [`F4`](crate::lanes::F4) for four), and is
//! itself a [`Lane`]. Every lane-generic algorithm of the crate run on duals seeded with
//! unit partials returns its value and its exact derivatives with respect to the seeded
//! inputs, to round-off (no truncation error: the chain rule applied operation by operation).
//!
//! Non-smooth operations: `max0` passes the partials where the value is > 0 and zeroes them
//! elsewhere (where the value is NaN too); `sign` has zero partials everywhere, including at
//! 0 where it has no derivative (the exact Coulomb law's convention, see
//! [`crate::dynamics::derivatives`]).
//!
//! The dynamics' derivatives use a hand-derived tangent model instead, three to six times
//! cheaper (docs/performance.md); duals are its tests' second exact method, and give the
//! derivatives of any lane-generic public function, e.g. a singularity margin's gradient:
//!
//! ```
//! use asymbot::{dual::Dual, kinematics::Configuration, Params};
//! use nalgebra::Vector3;
//! let p = Params::paper();
//! let q = Vector3::new(0.02, 0.8, 0.7);
//! // partial k of every result is its derivative with respect to q_k
//! let seeded = Vector3::from_fn(|k, _| Dual::<f64, 3>::seed(q[k], k));
//! let det = Configuration::compute(&p, &seeded).0.margins(&p)[0]; // det Jx / a2² and its gradient
//! let margin = |dq2: f64| Configuration::compute(&p, &(q + Vector3::new(0.0, dq2, 0.0))).0.margins(&p)[0];
//! let h = 1e-6;
//! assert!((det.d[1] - (margin(h) - margin(-h)) / (2.0 * h)).abs() < 1e-8);
//! ```

use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_traits::Zero;

use crate::lanes::{Lane, SinCos};

/// A value and its `N` partial derivatives, each of the lane type `S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<S: Lane, const N: usize> {
    /// the value
    pub v: S,
    /// ∂v/∂(seed k), k < N
    pub d: [S; N],
}

impl<S: Lane, const N: usize> Dual<S, N> {
    /// A constant: all partials zero.
    #[inline(always)]
    pub fn constant(v: S) -> Self {
        Dual { v, d: [S::zero(); N] }
    }

    /// The seed of input `k`: value `v`, partial 1 with respect to input `k`, 0 otherwise.
    #[inline(always)]
    pub fn seed(v: S, k: usize) -> Self {
        let mut d = [S::zero(); N];
        d[k] = S::splat(1.0);
        Dual { v, d }
    }

    /// Value `v` with partials `f(self.d[k], o.d[k])`, in a loop that the compiler unrolls
    /// (`core::array::from_fn` and `map` are not always inlined).
    #[inline(always)]
    fn zip(self, o: Self, v: S, f: impl Fn(S, S) -> S) -> Self {
        let mut d = self.d;
        for (a, b) in d.iter_mut().zip(o.d) {
            *a = f(*a, b);
        }
        Dual { v, d }
    }

    /// The chain rule of a unary operation of value `v` and derivative `dv`.
    #[inline(always)]
    fn chain(self, v: S, dv: S) -> Self {
        self.zip(self, v, |d, _| d * dv)
    }
}

impl<S: Lane, const N: usize> Add for Dual<S, N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.zip(o, self.v + o.v, |a, b| a + b)
    }
}

impl<S: Lane, const N: usize> Sub for Dual<S, N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.zip(o, self.v - o.v, |a, b| a - b)
    }
}

impl<S: Lane, const N: usize> Mul for Dual<S, N> {
    type Output = Self;
    /// (ab)' = a'b + ab'.
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)] // the product rule adds
    fn mul(self, o: Self) -> Self {
        self.zip(o, self.v * o.v, |a, b| a * o.v + self.v * b)
    }
}

impl<S: Lane, const N: usize> Div for Dual<S, N> {
    type Output = Self;
    /// (a/b)' = (a' − (a/b)·b')/b; the value is a/b exactly as the lane type divides.
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)] // the quotient rule multiplies
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        let inv = S::splat(1.0) / o.v;
        self.zip(o, v, |a, b| (a - v * b) * inv)
    }
}

impl<S: Lane, const N: usize> Neg for Dual<S, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.zip(self, -self.v, |a, _| -a)
    }
}

macro_rules! assign {
    ($($tr:ident $f:ident $op:tt),*) => {$(
        impl<S: Lane, const N: usize> $tr for Dual<S, N> {
            #[inline(always)]
            fn $f(&mut self, o: Self) { *self = *self $op o }
        }
    )*};
}
assign!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl<S: Lane, const N: usize> Zero for Dual<S, N> {
    #[inline(always)]
    fn zero() -> Self {
        Self::constant(S::zero())
    }
    fn is_zero(&self) -> bool {
        self.v.is_zero() && self.d.iter().all(S::is_zero)
    }
}

impl<S: Lane, const N: usize> SinCos for Dual<S, N> {
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
}

impl<S: Lane, const N: usize> Lane for Dual<S, N> {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self::constant(S::splat(v))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, S::splat(0.5) / r)
    }
    #[inline(always)]
    fn max0(self) -> Self {
        self.zip(self, self.v.max0(), |a, _| self.v.if_positive(a, S::zero()))
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        let t = self.v.tanh();
        self.chain(t, S::splat(1.0) - t * t)
    }
    #[inline(always)]
    fn sign(self) -> Self {
        Self::constant(self.v.sign())
    }
    #[inline(always)]
    fn if_positive(self, a: Self, b: Self) -> Self {
        a.zip(b, self.v.if_positive(a.v, b.v), |x, y| self.v.if_positive(x, y))
    }
    // the compares read the values
    type Mask = S::Mask;
    #[inline(always)]
    fn gt_mask(self, o: Self) -> S::Mask {
        self.v.gt_mask(o.v)
    }
    #[inline(always)]
    fn ge_mask(self, o: Self) -> S::Mask {
        self.v.ge_mask(o.v)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.chain(self.v.abs(), self.v.sign())
    }
    #[inline(always)]
    fn any_lane(m: S::Mask) -> bool {
        S::any_lane(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::F4;

    type D = Dual<f64, 2>;

    #[test]
    fn rules() {
        let (x, y) = (D::seed(0.7, 0), D::seed(-1.3, 1));
        let f = (x * y + x / y - (-x)).sqrt();
        let v = 0.7 * -1.3 + 0.7 / -1.3 + 0.7;
        // v < 0: sqrt is NaN, as f64's
        assert!(f.v.is_nan() && v < 0.0);
        let g = x * x / y + y;
        assert!((g.v - (0.49 / -1.3 - 1.3)).abs() < 1e-15);
        assert!((g.d[0] - 2.0 * 0.7 / -1.3).abs() < 1e-15);
        assert!((g.d[1] - (-0.49 / (1.3 * 1.3) + 1.0)).abs() < 1e-15);
        let (s, c) = x.sin_cos();
        assert_eq!((s.d[0], c.d[0], s.d[1]), (0.7f64.cos(), -0.7f64.sin(), 0.0));
        assert!((x.tanh().d[0] - (1.0 - 0.7f64.tanh().powi(2))).abs() < 1e-16);
        assert_eq!(y.sign(), D::constant(-1.0));
        assert_eq!(D::seed(0.0, 0).sign(), D::constant(0.0));
        assert_eq!(x.max0(), x);
        assert_eq!(y.max0(), D::constant(0.0));
        assert!(((x * x).sqrt().d[0] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn lanes_agree_with_scalars() {
        let v = F4([0.3, -0.2, 0.0, f64::NAN]);
        let x = Dual::<F4, 1>::seed(v, 0);
        let m = x.max0();
        assert_eq!(m.d[0].0, [1.0, 0.0, 0.0, 0.0]);
        let r = (x * x + Dual::splat(1.0)).sqrt();
        for j in 0..3 {
            let s = Dual::<f64, 1>::seed(v.0[j], 0);
            let rs = (s * s + Dual::splat(1.0)).sqrt();
            assert_eq!((r.v.0[j], r.d[0].0[j]), (rs.v, rs.d[0]));
        }
    }
}
