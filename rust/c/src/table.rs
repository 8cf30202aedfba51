//! The bodies of the C functions that the core's call table makes (`asymbot::for_each_call`):
//! for each line marked `c`, `table::name` (the scalar call) and `table::name_batch`, which
//! take the C function's pointers in the table's order and check them, name them in the
//! messages and size the buffers from the table's inputs and output shapes
//! ([`boundary::scalar`], [`boundary::batch`], the one place of those checks).
//!
//! The C functions stay written out in calls.rs and batch.rs, one line of body each: cbindgen
//! generates include/asymbot.h from the items it reads and does not expand macros (but on
//! nightly), so a function made here by a macro would be missing from the header. A line
//! marked `c` without its two C functions leaves its bodies unused (a warning, an error in
//! CI), and the tests below hold the header to the table.

use std::ffi::c_int;

use crate::boundary::{self, to_model, Call};
use crate::mechanism::AsymbotMechanism;

/// The core's batched call's input argument: one slice, or an array of them.
macro_rules! in_rows {
    ($q:ident) => { $q };
    ($($i:ident),+) => { [$($i),+] };
}

/// The C bodies of each line of the table marked `c`.
macro_rules! c_bodies {
    ($({ $($line:tt)* })*) => { $(c_bodies!(@line $($line)*);)* };
    (@line
        $(#[doc = $doc:literal])*
        fn $name:ident $([$model:ident])? ($($i:ident),+) -> $ty:ty = $k:ident $(($($ka:ident),*))?;
        $(#[doc = $bdoc:literal])*
        fn $batch:ident -> $outs:tt;
        $(python { $(#[doc = $pdoc:literal])* })?
        c
    ) => {
        c_bodies!(@body $name $batch ($($model)?) [$($i),+] $outs);
    };
    // a line without C functions
    (@line $($line:tt)*) => {};
    (@body $name:ident $batch:ident $model:tt $ins:tt [$($o:ident: $d:tt),+]) => {
        c_bodies!(@bodies $name $batch $model $ins ($($o: $d),+) [$($o),+]);
    };
    (@body $name:ident $batch:ident $model:tt $ins:tt ($($o:ident: $d:tt),+)) => {
        c_bodies!(@bodies $name $batch $model $ins ($($o: $d),+) $($o),+);
    };
    // `$arg`: the outputs as the core's batched method takes them (separate, or one array)
    (@bodies $name:ident $batch:ident ($($model:ident)?) [$($i:ident),+] ($($o:ident: [$($d:expr),+]),+)
        $($arg:tt),+
    ) => {
        /// The body of `asymbot_` + this name: one sample.
        #[allow(non_snake_case)] // the paper's names of the outputs
        pub(crate) unsafe fn $name(
            call: Call,
            m: *const AsymbotMechanism,
            $($model: c_int,)?
            [$($i),+]: [*const f64; [$(stringify!($i)),+].len()],
            [$($o),+]: [*mut f64; [$(stringify!($o)),+].len()],
        ) -> c_int {
            unsafe {
                boundary::scalar(
                    call,
                    ("m", m),
                    [$((stringify!($i), $i)),+],
                    [$((stringify!($o), $o)),+],
                    |m, [$($i),+]| Ok(m.$name($(to_model($model)?,)? $(&$i),+)?),
                )
            }
        }

        /// The body of `asymbot_` + this name: n samples.
        #[allow(non_snake_case)] // the paper's names of the outputs
        pub(crate) unsafe fn $batch(
            call: Call,
            m: *const AsymbotMechanism,
            $($model: c_int,)?
            n: usize,
            [$($i),+]: [*const f64; [$(stringify!($i)),+].len()],
            [$($o),+]: [*mut f64; [$(stringify!($o)),+].len()],
            codes: *mut u8,
        ) -> c_int {
            unsafe {
                boundary::batch(
                    call,
                    m,
                    n,
                    [$((stringify!($i), $i, 3)),+],
                    [$((stringify!($o), $o, 1 $(* $d)+)),+],
                    codes,
                    |m, [$($i),+], [$($o),+], e| Ok(m.$batch($(to_model($model)?,)? in_rows!($($i),+), $($arg),+, e)?),
                )
            }
        }

        #[cfg(test)]
        mod $name {
            /// The header declares both C functions of the line.
            #[test]
            fn in_the_header() {
                let header = include_str!("../../../include/asymbot.h");
                for f in [concat!("asymbot_", stringify!($name), "("), concat!("asymbot_", stringify!($batch), "(")] {
                    assert!(header.contains(f), "{f} is missing from include/asymbot.h");
                }
            }
        }
    };
}

asymbot::for_each_call!(c_bodies);
