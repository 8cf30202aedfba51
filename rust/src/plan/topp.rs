//! The numerics of TOPP-RA (Pham & Pham 2018, "A new approach to time-optimal path
//! parameterization based on reachability analysis") on the state x = ṡ² and the control
//! u = s̈, which is constant over each grid interval: x_{i+1} = x_i + 2Δ_i u_i.
//!
//! Every constraint of a grid interval is a half-plane α u + β x ≤ γ ([`Half`]). The one-step
//! problems of TOPP-RA are linear programs in (u, x); since only u is free once x is given,
//! eliminating u (Fourier–Motzkin: every upper bound on u against every lower bound) leaves
//! bounds on x alone, in closed form, and no LP solver is needed.

// every check is written so that NaN fails it: !(v > 0.0), not v <= 0.0
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// The half-plane α u + β x ≤ γ in (u, x) = (s̈, ṡ²).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Half {
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl Half {
    /// The constraint of the next grid point written on this interval's (u, x): there
    /// x_{i+1} = x + 2Δ u with the same u (the "interpolation" discretisation of TOPP-RA,
    /// second-order accurate where "collocation", the constraints at s_i only, is first).
    #[inline(always)]
    pub fn ahead(self, two_delta: f64) -> Half {
        Half { alpha: self.alpha + two_delta * self.beta, ..self }
    }

    /// The reachability constraint x + 2Δ u ≤ x_next.
    #[inline(always)]
    pub fn reach_at_most(two_delta: f64, x_next: f64) -> Half {
        Half { alpha: two_delta, beta: 1.0, gamma: x_next }
    }

    /// The reachability constraint x + 2Δ u ≥ 0 (ṡ² stays ≥ 0).
    #[inline(always)]
    pub fn reach_nonnegative(two_delta: f64) -> Half {
        Half { alpha: -two_delta, beta: -1.0, gamma: 0.0 }
    }
}

/// An interval [lo, hi] of x, empty when lo > hi. The bounds are kept as fractions n/d with
/// d > 0, so that the many candidate bounds of the elimination are compared by
/// multiplications and divided out once, in [`Interval::hi`] and [`Interval::lo`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Interval {
    lo: (f64, f64),
    hi: (f64, f64),
    empty: bool,
}

impl Interval {
    /// x ≥ 0, at most `cap` (+∞ for no cap).
    pub fn up_to(cap: f64) -> Interval {
        Interval { lo: (0.0, 1.0), hi: (cap, 1.0), empty: false }
    }

    /// The upper bound.
    pub fn hi(&self) -> f64 {
        self.hi.0 / self.hi.1
    }

    /// The lower bound.
    pub fn lo(&self) -> f64 {
        self.lo.0 / self.lo.1
    }

    pub fn is_empty(&self) -> bool {
        self.empty || !(self.lo() <= self.hi())
    }

    /// Restricts to the x for which `up` (α > 0) and `low` (α < 0) leave some u:
    /// (γ_k − β_k x)/α_k ≤ (γ_j − β_j x)/α_j, multiplied out by α_j·(−α_k) > 0:
    /// (α_j β_k − α_k β_j) x ≤ α_j γ_k − α_k γ_j.
    #[inline(always)]
    fn pair(&mut self, up: Half, low: Half) {
        let p = up.alpha * low.beta - low.alpha * up.beta;
        let r = up.alpha * low.gamma - low.alpha * up.gamma;
        self.bound(p, r);
    }

    /// Restricts to p x ≤ r.
    #[inline(always)]
    fn bound(&mut self, p: f64, r: f64) {
        if p > 0.0 {
            // x ≤ r/p: the smaller of r/p and hi.0/hi.1
            if r * self.hi.1 < self.hi.0 * p {
                self.hi = (r, p);
            }
        } else if p < 0.0 {
            // x ≥ r/p = (−r)/(−p)
            if -r * self.lo.1 > self.lo.0 * -p {
                self.lo = (-r, -p);
            }
        } else if !(r >= 0.0) {
            self.empty = true;
        }
    }

    /// Restricts to the x for which some u satisfies every half-plane of `rows`: each upper
    /// bound on u against each lower one, and the half-planes without u (α = 0) directly.
    pub fn eliminate(&mut self, rows: &[Half]) {
        for up in rows {
            if up.alpha > 0.0 {
                for low in rows.iter().filter(|h| h.alpha < 0.0) {
                    self.pair(*up, *low);
                }
            } else if up.alpha == 0.0 {
                self.bound(up.beta, up.gamma);
            }
        }
    }

    /// Restricts to the x for which some u satisfies `extra` together with every half-plane
    /// of `rows` (whose own pairs are already accounted for).
    pub fn eliminate_with(&mut self, rows: &[Half], extra: Half) {
        for h in rows {
            if extra.alpha > 0.0 && h.alpha < 0.0 {
                self.pair(extra, *h);
            } else if extra.alpha < 0.0 && h.alpha > 0.0 {
                self.pair(*h, extra);
            }
        }
    }
}

/// The largest u that the half-planes `rows` allow at x (+∞ if none bounds it from above):
/// the least of (γ − β x)/α over α > 0, compared as fractions and divided once.
#[inline(always)]
pub(crate) fn u_max(rows: &[Half], x: f64) -> f64 {
    let (mut n, mut d) = (f64::INFINITY, 1.0);
    for h in rows.iter().filter(|h| h.alpha > 0.0) {
        let v = h.gamma - h.beta * x;
        if v * d < n * h.alpha {
            (n, d) = (v, h.alpha);
        }
    }
    n / d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |u| ≤ 1 and u ≥ x − 3 leave x ≤ 4.
    #[test]
    fn elimination_pairs_the_bounds() {
        let rows = [
            Half { alpha: 1.0, beta: 0.0, gamma: 1.0 },
            Half { alpha: -1.0, beta: 0.0, gamma: 1.0 },
            Half { alpha: -1.0, beta: 1.0, gamma: 3.0 },
        ];
        let mut k = Interval::up_to(f64::INFINITY);
        k.eliminate(&rows);
        assert_eq!((k.lo(), k.hi()), (0.0, 4.0));
        assert_eq!(u_max(&rows, 3.5), 1.0);
        // and x + 2·0.5·u ≤ 2 with u ≥ max(−1, x − 3) leaves x ≤ 2.5
        k.eliminate_with(&rows, Half::reach_at_most(1.0, 2.0));
        assert_eq!(k.hi(), 2.5);
    }

    /// A half-plane without u bounds x directly; one that no x satisfies empties the interval.
    #[test]
    fn rows_without_u_bound_x() {
        let mut k = Interval::up_to(10.0);
        k.eliminate(&[Half { alpha: 0.0, beta: 2.0, gamma: 3.0 }]);
        assert_eq!(k.hi(), 1.5);
        assert!(!k.is_empty());
        k.eliminate(&[Half { alpha: 0.0, beta: 0.0, gamma: -1.0 }]);
        assert!(k.is_empty());
    }

    #[test]
    fn the_next_point_is_written_on_this_interval() {
        let h = Half { alpha: 2.0, beta: 3.0, gamma: 1.0 }.ahead(0.5);
        // 2u + 3(x + 0.5u) = 3.5u + 3x
        assert_eq!(h, Half { alpha: 3.5, beta: 3.0, gamma: 1.0 });
    }
}
