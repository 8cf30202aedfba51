//! The paper's two simulations (section 4, eq. 16–18), shared by the benchmarks, the
//! examples and the tests (Python has its own home for them, `asymbot.paper`):
//!
//! q1(t) = K1 sin(k1 t), q2(t) = π/4 + K2 sin(k2 t), q3(t) = π/4 + K3 sin(k3 t),
//! K1 = 0.1 m, K2 = K3 = π/12 rad.

use core::f64::consts::{FRAC_PI_4, PI};

use nalgebra::Vector3;

use crate::lanes::SinCos;

/// Amplitudes K1 (m), K2, K3 (rad) of eq. 16–18.
pub const AMPLITUDES: [f64; 3] = [0.1, PI / 12.0, PI / 12.0];
/// Offsets of eq. 16–18 (m, rad, rad): the home pose.
pub const OFFSETS: [f64; 3] = [0.0, FRAC_PI_4, FRAC_PI_4];

/// One of the paper's simulations: angular frequencies k (rad/s) over `duration` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Simulation {
    /// k1, k2, k3 (rad/s)
    pub k: [f64; 3],
    /// length of the run (s)
    pub duration: f64,
}

/// Simulation 1: k = (2, 5, 5) rad/s for 5 s.
pub const SIMULATION_1: Simulation = Simulation { k: [2.0, 5.0, 5.0], duration: 5.0 };
/// Simulation 2: k = (10, 25, 35) rad/s for 1 s.
pub const SIMULATION_2: Simulation = Simulation { k: [10.0, 25.0, 35.0], duration: 1.0 };

impl Simulation {
    /// (q, q̇, q̈) at time t (s), the analytic derivatives of eq. 16–18.
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let sc = [0, 1, 2].map(|j| SinCos::sin_cos(self.k[j] * t));
        let (a, k) = (AMPLITUDES, self.k);
        (
            Vector3::from_fn(|j, _| OFFSETS[j] + a[j] * sc[j].0),
            Vector3::from_fn(|j, _| a[j] * k[j] * sc[j].1),
            Vector3::from_fn(|j, _| -a[j] * k[j] * k[j] * sc[j].0),
        )
    }

    /// (q, q̇, q̈) at each of `times`, row-major (3 values a sample), as the batched calls
    /// take them.
    #[cfg(feature = "std")]
    pub fn rows(&self, times: impl IntoIterator<Item = f64>) -> [std::vec::Vec<f64>; 3] {
        let mut out: [std::vec::Vec<f64>; 3] = Default::default();
        for t in times {
            let (q, qd, qdd) = self.at(t);
            for (o, v) in out.iter_mut().zip([q, qd, qdd]) {
                o.extend(v.iter());
            }
        }
        out
    }
}
