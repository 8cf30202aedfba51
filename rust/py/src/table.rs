//! The methods of `asymbot_rs.Mechanism` that the core's call table makes
//! (`asymbot::for_each_call`): one for each line with a `python { docstring }` part, of the
//! signature `(inputs..., model=None, *, errors="raise", out=None)` (no `model` where the call
//! takes none), returning arrays of the table's output shapes. Each converts its inputs,
//! checks their shapes, and runs the core's batched call with the GIL released (`call`).
//! The methods that combine calls or take other arguments are written in their own files.

use pyo3::prelude::*;

use super::convert::{call, parse_errors, parse_model, rows_alike, ArrayIn};
use super::mechanism::PyMechanism;
use asymbot::Model;

/// The batched call's input argument: one slice, or an array of them.
macro_rules! in_rows {
    ($q:ident) => { &$q.data };
    ($($i:ident),+) => { [$(&$i.data),+] };
}

/// A `#[pymethods]` method for each line of the table with a `python` part.
macro_rules! py_methods {
    ($({ $($line:tt)* })*) => { $(py_methods!(@line $($line)*);)* };
    (@line
        $(#[doc = $doc:literal])*
        fn $name:ident $([$model:ident])? ($($i:ident),+) -> $ty:ty = $k:ident $(($($ka:ident),*))?;
        $(#[doc = $bdoc:literal])*
        fn $batch:ident -> $outs:tt;
        python { $(#[doc = $pdoc:literal])* }
        $($c:ident)?
    ) => {
        py_methods!(@method [$(#[doc = $pdoc])*] $name ($($model)?) [$($i),+] $batch $outs);
    };
    // a line without a Python method
    (@line $($line:tt)*) => {};
    (@method $doc:tt $name:ident $model:tt $ins:tt $batch:ident [$($o:ident: $d:tt),+]) => {
        py_methods!(@method $doc $name $model $ins $batch ($($o: $d),+) [$($o),+]);
    };
    (@method $doc:tt $name:ident $model:tt $ins:tt $batch:ident ($($o:ident: $d:tt),+)) => {
        py_methods!(@method $doc $name $model $ins $batch ($($o: $d),+) $($o),+);
    };
    (@method [$($doc:tt)*] $name:ident ($($model:ident)?) [$($i:ident),+] $batch:ident
        ($($o:ident: [$($d:expr),+]),+) $($arg:tt),+
    ) => {
        #[pymethods]
        impl PyMechanism {
            $($doc)*
            #[pyo3(signature = ($($i,)+ $($model = None,)? *, errors = "raise", out = None))]
            #[allow(non_snake_case)] // the paper's names of the outputs
            fn $name<'py>(
                &self,
                py: Python<'py>,
                $($i: ArrayIn<'py>,)+
                $($model: Option<Bound<'py, PyAny>>,)?
                errors: &str,
                out: Option<Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, PyAny>> {
                let m = self.inner;
                $(let $model = parse_model($model.as_ref(), Model::Lumped)?;)?
                let errors = parse_errors(errors)?;
                let [$($i),+] = rows_alike([$((stringify!($i), &$i)),+])?;
                call(py, &[$(&$i),+], [$(&[$($d),+]),+], errors, out.as_ref(), |[$($o),+], e| {
                    m.$batch($($model,)? in_rows!($($i),+), $($arg),+, e)
                })
            }
        }
    };
}

asymbot::for_each_call!(py_methods);
