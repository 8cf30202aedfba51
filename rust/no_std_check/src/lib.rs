//! A `#![no_std]` user of asymbot: the gravity torques of the home pose through the inverse
//! dynamics, exported as a C function so that a C program can link the staticlib and call it
//! (CI does, and compares with the C library's answer).

#![no_std]

use asymbot::nalgebra::Vector3;
use asymbot::{Mechanism, Model, Params};

/// A panic in a `no_std` build has nowhere to go: stop here (nothing in this crate or the
/// core's checked calls panics on bad input; they return errors).
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}

/// τ(q, q̇, q̈) of Table 1's mechanism (distributed model) into `tau[0..3]`: 0, or the error
/// code (`asymbot::ErrorCode`) of a refused input.
///
/// # Safety
/// `q`, `qd`, `qdd` and `tau` each point to 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn no_std_inverse_dynamics(q: *const f64, qd: *const f64, qdd: *const f64, tau: *mut f64) -> i32 {
    // SAFETY: 3 doubles each (the contract)
    let [q, qd, qdd] = [q, qd, qdd].map(|p| Vector3::from(unsafe { p.cast::<[f64; 3]>().read_unaligned() }));
    match Mechanism::new(Params::paper()).inverse_dynamics(Model::Distributed, &q, &qd, &qdd) {
        Ok(t) => {
            // SAFETY: 3 doubles (the contract)
            unsafe { tau.cast::<[f64; 3]>().write_unaligned([t[0], t[1], t[2]]) };
            0
        }
        Err(e) => e.code() as i32,
    }
}
