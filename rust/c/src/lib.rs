//! The C API of asymbot: `libasymbot_c.a` and `libasymbot_c.so` (`cargo build --release -p
//! asymbot-c`), declared by `include/asymbot.h`, which cbindgen generates from this crate
//! (rust/c/cbindgen.toml; CI regenerates it and fails when it differs from the checked-in
//! one). `include/asymbot.hpp` is a header-only C++17 layer over these calls; docs/embedding.md
//! says how to build, link and call them.
//!
//! Each function is a thin line over the core: a scalar call is `boundary::scalar` (check
//! the pointers, read the inputs, call the core's method, write the outputs), a batched call
//! `boundary::batch` (check the buffers, call the core's batch), with the names and widths of
//! the core's call table for the calls it holds (`table`). Every entry catches panics
//! (`boundary::status`): nothing unwinds into C, and a caught panic is the status
//! `ASYMBOT_STATUS_INTERNAL_ERROR`.
//!
//! Statuses are the numbers of [`asymbot::ErrorCode`] (0 = ok), the table that Python's
//! `asymbot_rs.ERROR_CODES` and the header's `ASYMBOT_STATUS_*` constants also come from.
//! A failing call writes its one-line message into a fixed buffer of its thread
//! ([`asymbot_last_error_message`]).
//!
//! Real-time: after `asymbot_mechanism_new`, no call allocates, locks or makes a system
//! call, refusals included. The SIMD level of the batched calls is read (from `ASYMBOT_SIMD`
//! or the CPU) when the mechanism is built and fixed in it, and its batches run on the
//! calling thread unless the caller asks for threads (`asymbot_mechanism_with_threads`).
//!
//! # Safety
//! The contract of every function, stated once here: a pointer argument is NULL (refused
//! with `ASYMBOT_STATUS_NULL_POINTER`) or valid for the number of values its documentation
//! gives (3 for a vector, 9 for a row-major 3×3 matrix, n rows of them in a batch); an object
//! pointer is one this library returned and not yet freed; a name or path is a
//! NUL-terminated string.

// the safety contract of the extern functions is the crate's (above), not each one's
#![allow(clippy::missing_safety_doc)]

// in the order of the header: setup, the scalar calls, the controller, the batches
#[macro_use]
mod boundary;
mod batch;
mod calls;
mod control;
mod mechanism;
mod params;
mod table;

use std::ffi::{c_char, c_int};

use asymbot::simd::SimdLevel;
use asymbot::{ErrorCode, Model};

use boundary::CNames;

/// The lumped-mass model (section 3.1 of the paper): the model argument's value.
pub const ASYMBOT_LUMPED: c_int = 0;
/// The distributed-mass model (section 3.2): the model argument's value.
pub const ASYMBOT_DISTRIBUTED: c_int = 1;

// the model constants are positions in Model::ALL (boundary::model)
const _: () = assert!(matches!(Model::ALL[ASYMBOT_LUMPED as usize], Model::Lumped));
const _: () = assert!(matches!(Model::ALL[ASYMBOT_DISTRIBUTED as usize], Model::Distributed));

/// The version of the library, e.g. "0.1.0".
#[no_mangle]
pub extern "C" fn asymbot_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The status names of the error-code table, NUL-terminated, built at compile time.
static STATUS_NAMES: CNames<{ ErrorCode::ALL.len() }> = c_names!(ErrorCode);
/// The names of the SIMD levels, NUL-terminated.
pub(crate) static LEVEL_NAMES: CNames<{ SimdLevel::ALL.len() }> = c_names!(SimdLevel);

/// The name of a status: "ok", "out_of_reach", ... (as Python's `asymbot_rs.ERROR_CODES`),
/// or "unknown" for a number that is no status.
#[no_mangle]
pub extern "C" fn asymbot_status_name(status: c_int) -> *const c_char {
    usize::try_from(status).ok().and_then(|s| STATUS_NAMES.get(s)).unwrap_or(c"unknown".as_ptr())
}

/// This thread's last failing call's message (one line, naming the function, the sample and
/// the argument at fault), or "" if none failed yet. Valid until this thread's next failing
/// call; never NULL.
#[no_mangle]
pub extern "C" fn asymbot_last_error_message() -> *const c_char {
    boundary::last_message()
}

#[cfg(test)]
mod tests {
    use std::ffi::CStr;

    use super::*;

    fn text(p: *const c_char) -> &'static str {
        unsafe { CStr::from_ptr(p) }.to_str().unwrap()
    }

    #[test]
    fn status_names_are_the_error_codes() {
        for code in ErrorCode::ALL {
            assert_eq!(text(asymbot_status_name(code as c_int)), code.name());
        }
        assert_eq!(text(asymbot_status_name(-1)), "unknown");
        assert_eq!(text(asymbot_status_name(ErrorCode::ALL.len() as c_int)), "unknown");
        for (i, level) in SimdLevel::ALL.into_iter().enumerate() {
            assert_eq!(text(LEVEL_NAMES.get(i).unwrap()), level.name());
        }
    }

    #[test]
    fn the_version_is_the_crates() {
        assert_eq!(text(asymbot_version()), env!("CARGO_PKG_VERSION"));
    }
}
