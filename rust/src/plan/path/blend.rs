//! The quintic corner blends: the Bernstein basis in power form, its evaluation and the
//! shape of least peak curvature.

use nalgebra::Vector3;

use super::numeric::{linspace, norm};
use super::PathPoint;

/// The quintic Bernstein basis in power form: B(σ) = Σ_k C_k σ^k with C_k = Σ_i POWER\[k\]\[i\] B_i.
const POWER: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-5.0, 5.0, 0.0, 0.0, 0.0, 0.0],
    [10.0, -20.0, 10.0, 0.0, 0.0, 0.0],
    [-10.0, 30.0, -30.0, 10.0, 0.0, 0.0],
    [5.0, -20.0, 30.0, -20.0, 5.0, 0.0],
    [-1.0, 5.0, -10.0, 10.0, -5.0, 1.0],
];

/// The power-form coefficients C_k of the blend with control points `b`.
pub(super) fn power_form(b: &[Vector3<f64>; 6]) -> [Vector3<f64>; 6] {
    POWER.map(|p| (1..6).fold(b[0] * p[0], |c, i| c + b[i] * p[i]))
}

/// x′ and x″ (and x, with `position`) of the blend of power coefficients `c` at σ, where s
/// runs over [0, `length`]: Horner's scheme on B(σ), B′(σ)/ℓ, B″(σ)/ℓ².
pub(super) fn bezier(c: &[Vector3<f64>; 6], sigma: f64, length: f64, position: bool) -> PathPoint {
    let (mut x, mut dx, mut ddx) = (c[5], c[5] * 5.0, c[5] * 20.0);
    for k in (0..5).rev() {
        if position {
            x = x * sigma + c[k];
        }
        if k >= 1 {
            dx = dx * sigma + c[k] * k as f64;
        }
        if k >= 2 {
            ddx = ddx * sigma + c[k] * (k * (k - 1)) as f64;
        }
    }
    PathPoint { x, xp: dx / length, xpp: ddx / (length * length) }
}

/// B0…B5 of the blend at `corner` between the unit directions `d_in` and `d_out`: B0, B5 at
/// the setback e, x′ = d_in, d_out and x″ = 0 at the ends, s over [0, λe].
pub(super) fn controls(
    corner: Vector3<f64>,
    d_in: Vector3<f64>,
    d_out: Vector3<f64>,
    e: f64,
    lambda: f64,
) -> [Vector3<f64>; 6] {
    let ell = lambda * e;
    let (b0, b5) = (corner - d_in * e, corner + d_out * e);
    [b0, b0 + d_in * (0.2 * ell), b0 + d_in * (0.4 * ell), b5 - d_out * (0.4 * ell), b5 - d_out * (0.2 * ell), b5]
}

/// Peak curvature |x′ × x″|/|x′|³ of the blend of a turn by `turn` rad with setback 1 and
/// shape λ, over `n` points evenly spaced in σ.
fn peak_curvature(turn: f64, lambda: f64, n: usize) -> f64 {
    let b = controls(Vector3::zeros(), Vector3::x(), Vector3::new(turn.cos(), turn.sin(), 0.0), 1.0, lambda);
    let c = power_form(&b);
    linspace(0.0, 1.0, n).fold(f64::NEG_INFINITY, |peak, sigma| {
        let PathPoint { xp: d, xpp: dd, .. } = bezier(&c, sigma, lambda, false);
        // the cross product's components as numpy's cross computes them
        let cross = Vector3::new(d[1] * dd[2] - d[2] * dd[1], d[2] * dd[0] - d[0] * dd[2], d[0] * dd[1] - d[1] * dd[0]);
        let speed = norm(&d);
        peak.max(norm(&cross) / (speed * speed * speed))
    })
}

/// (λ, κ̂): the shape of least peak curvature for a turn by `turn` rad (golden-section search
/// on λ in [0.3, 3], 40 steps, the curvature on 401 points) and that peak curvature at
/// setback 1 (on 20001 points): a blend of radius r has the setback κ̂ r.
pub(super) fn shape(turn: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (0.3, 3.0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fa, mut fb) = (peak_curvature(turn, a, 401), peak_curvature(turn, b, 401));
    for _ in 0..40 {
        if fa < fb {
            (hi, b, fb) = (b, a, fa);
            a = hi - g * (hi - lo);
            fa = peak_curvature(turn, a, 401);
        } else {
            (lo, a, fa) = (a, b, fb);
            b = lo + g * (hi - lo);
            fb = peak_curvature(turn, b, 401);
        }
    }
    let lambda = 0.5 * (lo + hi);
    (lambda, peak_curvature(turn, lambda, 20001))
}
