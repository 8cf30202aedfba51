//! The sums of the paths written in numpy's order, so that the numbers are those of
//! `asymbot.paths`.

use nalgebra::Vector3;

/// |v| with the squares added in a fixed order.
pub(super) fn norm(v: &Vector3<f64>) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// numpy's sum of `v` (its pairwise summation: blocks of 8 partial sums), so that the grid's
/// shares round as in `asymbot.paths`.
pub(super) fn pairwise_sum(v: &[f64]) -> f64 {
    let n = v.len();
    if n < 8 {
        v.iter().fold(0.0, |a, b| a + b)
    } else if n <= 128 {
        let mut r: [f64; 8] = core::array::from_fn(|j| v[j]);
        let whole = n - n % 8;
        for block in v[8..whole].chunks_exact(8) {
            for (r, b) in r.iter_mut().zip(block) {
                *r += b;
            }
        }
        let res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        v[whole..].iter().fold(res, |a, b| a + b)
    } else {
        let half = n / 2 - (n / 2) % 8;
        pairwise_sum(&v[..half]) + pairwise_sum(&v[half..])
    }
}

/// The values numpy's `linspace(a, b, n)` gives: a + i·((b − a)/(n − 1)), the last one b.
pub(super) fn linspace(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    let step = (b - a) / (n - 1) as f64;
    (0..n).map(move |i| if i + 1 == n { b } else { i as f64 * step + a })
}
