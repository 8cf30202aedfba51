//! The mechanism: built once (the only allocation of the call path), then immutable and
//! shareable between threads.

use std::ffi::{c_char, c_int};
use std::ops::Deref;

use asymbot::{simd, Mechanism};

use crate::boundary::{caught, free, get, object};
use crate::params::AsymbotParams;
use crate::LEVEL_NAMES;

/// A mechanism: validated parameters and what the algorithms precompute from them, the
/// singularity threshold, the SIMD level of its batched calls and whether they may use
/// threads. Immutable: any number of threads may call it at once.
pub struct AsymbotMechanism(Mechanism);

impl Deref for AsymbotMechanism {
    type Target = Mechanism;
    fn deref(&self) -> &Mechanism {
        &self.0
    }
}

/// The mechanism of the parameters `p` (copied), with the default singularity threshold
/// (1e-6), its batches at the SIMD level read now (`ASYMBOT_SIMD`, else the best level of
/// the CPU) and on the calling thread. NULL on a refusal, whose status goes to `*status`
/// (unless `status` is NULL).
#[no_mangle]
pub unsafe extern "C" fn asymbot_mechanism_new(p: *const AsymbotParams, status: *mut c_int) -> *mut AsymbotMechanism {
    unsafe {
        object(call!(), status, || {
            let m = Mechanism::new(get("p", p)?.params()?).with_parallel(false);
            // the level read once, from the environment or the CPU: always available
            Ok(AsymbotMechanism(m.with_simd_level(simd::level()).unwrap_or(m)))
        })
    }
}

/// A copy of `m` whose batches spread over all cores from 4096 samples on (`threads` != 0;
/// this allocates and hands work to a thread pool: not for a real-time loop), or always run
/// on the calling thread (`threads` == 0, as `asymbot_mechanism_new` makes them).
#[no_mangle]
pub unsafe extern "C" fn asymbot_mechanism_with_threads(
    m: *const AsymbotMechanism,
    threads: c_int,
    status: *mut c_int,
) -> *mut AsymbotMechanism {
    unsafe { object(call!(), status, || Ok(AsymbotMechanism(get("m", m)?.with_parallel(threads != 0)))) }
}

/// A copy of `m` with the singularity threshold `tol` (finite, >= 0): the calls that need
/// velocities or dynamics refuse a configuration where |det Jx|/a2² or the parallelogram's
/// sin θ_H falls below it (the task-space maps also where |J_q22| or |J_q33|/(a1 a2) does).
#[no_mangle]
pub unsafe extern "C" fn asymbot_mechanism_with_singular_tol(
    m: *const AsymbotMechanism,
    tol: f64,
    status: *mut c_int,
) -> *mut AsymbotMechanism {
    unsafe { object(call!(), status, || Ok(AsymbotMechanism(get("m", m)?.with_singular_tol(tol)?))) }
}

/// The SIMD level of `m`'s batched calls: "scalar", "sse2", "avx2" or "avx512" (every level
/// gives the same bits); "" for NULL.
#[no_mangle]
pub unsafe extern "C" fn asymbot_mechanism_simd_level(m: *const AsymbotMechanism) -> *const c_char {
    caught(None, || {
        let level = unsafe { get("m", m) }.ok()?.simd_level();
        LEVEL_NAMES.get(simd::SimdLevel::ALL.iter().position(|l| *l == level)?)
    })
    .unwrap_or(c"".as_ptr())
}

/// Frees a mechanism (NULL: nothing).
#[no_mangle]
pub unsafe extern "C" fn asymbot_mechanism_free(m: *mut AsymbotMechanism) {
    unsafe { free(m) }
}
