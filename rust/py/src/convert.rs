//! What every binding needs: arguments from numpy arrays, outputs into new arrays, the GIL
//! released for long batches, and errors turned into the module's exceptions.

use std::borrow::Cow;

use numpy::ndarray::IxDyn;
use numpy::{
    AllowTypeChange, BorrowError, PyArray, PyArray1, PyArrayDescrMethods, PyArrayLikeDyn, PyArrayMethods,
    PyUntypedArray, PyUntypedArrayMethods,
};
use numpy::{PyReadonlyArrayDyn, PyReadwriteArray};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyComplex, PyFloat, PyInt, PyList, PyTuple};

use super::{AsymbotError, ParameterError, SingularityError, WorkspaceError};
use asymbot::batch::OnError;
use asymbot::error::{BatchError, Cause, Error, Place};
use asymbot::{Branch, Elbow, Model};

/// Batches at least this long are computed with the GIL released.
const RELEASE_GIL_FROM: usize = 64;

/// Array-like input, converted to float64 if need be (lists, ints, float32, any memory
/// order). Complex input is a TypeError: converting it would drop the imaginary part with
/// only a ComplexWarning.
pub(crate) enum ArrayIn<'py> {
    /// A float64 ndarray of shape (3,), or a list or tuple of 3 Python floats or ints, read at
    /// once: the scalar calls' fast path, which skips the general conversion (for a list, a
    /// new numpy array) and its borrow bookkeeping.
    Vec3([f64; 3]),
    /// Any other float64 ndarray, borrowed for reading until the call returns.
    Array(PyReadonlyArrayDyn<'py, f64>),
    /// Anything else, converted to a new float64 array.
    Converted(PyArrayLikeDyn<'py, f64, AllowTypeChange>),
}

impl<'py> ArrayIn<'py> {
    /// The array read, but for the (3,) fast path.
    fn array(&self) -> Option<&PyReadonlyArrayDyn<'py, f64>> {
        match self {
            ArrayIn::Vec3(_) => None,
            ArrayIn::Array(a) => Some(a),
            ArrayIn::Converted(a) => Some(&**a),
        }
    }

    /// The shape of the array.
    pub(crate) fn shape(&self) -> &[usize] {
        self.array().map_or(&[3], |a| a.shape())
    }

    /// The values in row-major order, borrowed when they lie so in memory.
    pub(crate) fn values(&self) -> Cow<'_, [f64]> {
        let a = match self {
            ArrayIn::Vec3(v) => return Cow::Borrowed(v),
            ArrayIn::Array(a) => a,
            ArrayIn::Converted(a) => &**a,
        };
        // `as_slice` also accepts Fortran order, whose flat order is not row-major
        match a.as_slice() {
            Ok(s) if a.is_c_contiguous() => Cow::Borrowed(s),
            // Fortran-ordered or strided input: one row-major copy
            _ => Cow::Owned(a.as_array().iter().copied().collect()),
        }
    }
}

/// TypeError for complex values.
fn complex_error(what: &str) -> PyErr {
    PyTypeError::new_err(format!("complex values are not accepted ({what}): give real numbers"))
}

/// The values of a list or tuple of 3 Python floats or ints (not bools, nor numpy
/// scalars), as numpy would convert them; None for anything else, which takes the general
/// conversion.
fn three_numbers(ob: &Bound<'_, PyAny>) -> Option<[f64; 3]> {
    let number = |o: Bound<'_, PyAny>| {
        if o.is_exact_instance_of::<PyFloat>() {
            o.cast_into::<PyFloat>().ok().map(|f| f.value())
        } else if o.is_exact_instance_of::<PyInt>() {
            // beyond int64 numpy makes an object array: the general conversion says so
            o.extract::<i64>().ok().map(|i| i as f64)
        } else {
            None
        }
    };
    let items = if let Ok(l) = ob.cast::<PyList>() {
        (l.len() == 3).then(|| [0, 1, 2].map(|i| l.get_item(i).ok()))?
    } else if let Ok(t) = ob.cast::<PyTuple>() {
        (t.len() == 3).then(|| [0, 1, 2].map(|i| t.get_item(i).ok()))?
    } else {
        return None;
    };
    let [a, b, c] = items.map(|o| o.and_then(number));
    Some([a?, b?, c?])
}

impl<'a, 'py> FromPyObject<'a, 'py> for ArrayIn<'py> {
    type Error = PyErr;
    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Some(v) = three_numbers(&ob) {
            return Ok(ArrayIn::Vec3(v));
        }
        if let Ok(a) = ob.cast::<PyArray1<f64>>() {
            if a.len() == 3 {
                let (p, step) = (a.data(), a.strides()[0]);
                // SAFETY: `a` is a live float64 array of 3 elements `step` bytes apart (any
                // sign, any alignment: read unaligned), read while the GIL is held. Only a
                // call writing it as its out= with the GIL released, in another thread, could
                // write it meanwhile, which the documentation of out= rules out (as numpy's
                // functions do, this path skips the borrow bookkeeping that would refuse it).
                return Ok(ArrayIn::Vec3(core::array::from_fn(|i| unsafe {
                    p.cast::<u8>().offset(i as isize * step).cast::<f64>().read_unaligned()
                })));
            }
        }
        if let Ok(a) = ob.cast::<PyArray<f64, IxDyn>>() {
            return a.try_readonly().map(ArrayIn::Array).map_err(|_| {
                PyValueError::new_err("an input array is being written by a call in another thread (as its out=)")
            });
        }
        // anything else: its dtype decides, as numpy reads it before any conversion
        let array = match ob.cast::<PyUntypedArray>() {
            Ok(a) => a.to_owned(),
            Err(_) => ob.py().import("numpy")?.getattr("asarray")?.call1((ob,))?.cast_into::<PyUntypedArray>()?,
        };
        let dtype = array.dtype();
        if dtype.kind() == b'c' {
            return Err(complex_error(&format!("dtype {dtype}")));
        }
        array.as_any().extract().map(ArrayIn::Converted)
    }
}

/// A real scalar argument (a float, an int, a numpy real); complex is a TypeError.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Real(pub f64);

impl<'a, 'py> FromPyObject<'a, 'py> for Real {
    type Error = PyErr;
    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if is_complex(&ob) {
            return Err(complex_error(&repr(&ob)));
        }
        ob.extract().map(Real)
    }
}

/// Whether `o` is a complex number: a Python complex (numpy's complex128 is one) or a numpy
/// complex scalar.
pub(crate) fn is_complex(o: &Bound<'_, PyAny>) -> bool {
    o.is_instance_of::<PyComplex>()
        || o.getattr("dtype").and_then(|d| d.getattr("kind")).is_ok_and(|k| k.eq("c").unwrap_or(false))
}

/// The exception of the module that matches the cause of `e`, with its message; its `index`
/// attribute is the sample of a batch (or path of a batch of paths), else the grid point of
/// a path at fault, else None.
pub(crate) fn to_pyerr(py: Python<'_>, e: &Error) -> PyErr {
    let msg = e.to_string();
    let err = match e.cause() {
        Cause::OutOfWorkspace { .. } | Cause::OtherAssemblyMode { .. } => WorkspaceError::new_err(msg),
        Cause::Singular { .. } | Cause::MassMatrixNotPositiveDefinite { .. } => SingularityError::new_err(msg),
        Cause::NonFinite { .. } | Cause::NonFiniteResult { .. } => AsymbotError::new_err(msg),
        // bad parameters, geometry, waypoints, grids and limits
        _ => ParameterError::new_err(msg),
    };
    let index = e.place().and_then(|p| p.sample).or(e.grid_point().map(|p| p.index));
    if let Some(i) = index {
        // a fresh exception instance always takes an attribute
        let _ = err.value(py).setattr("index", i);
    }
    err
}

/// `to_pyerr` for a core error outside a batch.
pub(crate) fn core_err(py: Python<'_>) -> impl Fn(Error) -> PyErr + '_ {
    move |e| to_pyerr(py, &e)
}

/// The repr of a Python object, for messages.
pub(crate) fn repr(o: &Bound<'_, PyAny>) -> String {
    o.repr().map_or_else(|_| "?".into(), |r| r.to_string())
}

/// `model=` argument: exactly "lumped" or "distributed", as typed in the stub (None:
/// `default`); anything else is a ValueError.
pub(crate) fn parse_model(model: Option<&Bound<'_, PyAny>>, default: Model) -> PyResult<Model> {
    let Some(model) = model.filter(|m| !m.is_none()) else { return Ok(default) };
    let name = model.extract::<String>().ok();
    Model::ALL
        .into_iter()
        .find(|m| name.as_deref() == Some(m.name()))
        .ok_or_else(|| PyValueError::new_err(format!("model must be 'lumped' or 'distributed', got {}", repr(model))))
}

/// `errors=` argument of the batched calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Errors {
    /// raise the first sample's error (the default)
    Raise,
    /// NaN rows, and return the ok mask and the error codes
    Mask,
}

pub(crate) fn parse_errors(errors: &str) -> PyResult<Errors> {
    match errors {
        "raise" => Ok(Errors::Raise),
        "mask" => Ok(Errors::Mask),
        _ => Err(PyValueError::new_err(format!("errors must be 'raise' or 'mask', got {errors:?}"))),
    }
}

/// `branch=` of the inverse kinematics: None or "out" (the home pose's), "in", a pair
/// (left, right) of them, or signs +1 (out) / −1 (in) of shape (2,), or (N, 2) for a batch of
/// N samples. One branch for every sample, or one per sample.
pub(crate) fn parse_branch(branch: Option<&Bound<'_, PyAny>>, batch: Option<usize>) -> PyResult<Vec<Branch>> {
    let Some(b) = branch.filter(|b| !b.is_none()) else { return Ok(vec![Branch::default()]) };
    let elbow = |name: &str| match name {
        "out" => Some(Elbow::Out),
        "in" => Some(Elbow::In),
        _ => None,
    };
    let bad = |why: &str| {
        PyValueError::new_err(format!(
            "branch must be 'out', 'in', a pair (left, right) of them, or signs +1/-1 of shape (2,) or (N, 2){why}, got {}",
            repr(b)
        ))
    };
    if let Ok(name) = b.extract::<String>() {
        let e = elbow(&name).ok_or_else(|| bad(""))?;
        return Ok(vec![Branch { left: e, right: e }]);
    }
    if let Ok(names) = b.extract::<Vec<String>>() {
        return match names.iter().map(|n| elbow(n)).collect::<Option<Vec<_>>>().as_deref() {
            Some(&[left, right]) => Ok(vec![Branch { left, right }]),
            _ => Err(bad("")),
        };
    }
    let signs: ArrayIn<'_> = b.extract().map_err(|_| bad(""))?;
    match (signs.shape(), batch) {
        ([2], _) => {}
        ([n, 2], Some(m)) if *n == m => {}
        ([n, 2], _) => return Err(bad(&format!(" ({n} pairs for {} samples of x)", batch.unwrap_or(1)))),
        _ => return Err(bad("")),
    }
    signs
        .values()
        .chunks(2)
        .enumerate()
        .map(|(i, s)| match (s[0], s[1]) {
            (l, r) if l.abs() == 1.0 && r.abs() == 1.0 => Ok(Branch::from_signs(l, r).expect("nonzero signs")),
            _ => Err(bad(&format!(" (row {i} is ({}, {}))", s[0], s[1]))),
        })
        .collect()
}

/// A time step must be finite and > 0.
pub(crate) fn check_dt(py: Python<'_>, dt: f64) -> PyResult<()> {
    asymbot::control::check_dt(dt).map_err(core_err(py))
}

/// Input rows: one sample of shape (3,) or a batch of shape (N, 3).
pub(crate) struct Rows<'a> {
    pub data: Cow<'a, [f64]>,
    pub batch: Option<usize>,
}

pub(crate) fn rows<'a>(name: &str, a: &'a ArrayIn<'_>) -> PyResult<Rows<'a>> {
    let shape = a.shape();
    let batch = match shape {
        [3] => None,
        [n, 3] => Some(*n),
        _ => return Err(PyValueError::new_err(format!("{name} must have shape (3,) or (N, 3), got {shape:?}"))),
    };
    Ok(Rows { data: a.values(), batch })
}

/// The inputs' rows, all of one shape.
pub(crate) fn rows_alike<'a, const N: usize>(named: [(&str, &'a ArrayIn<'_>); N]) -> PyResult<[Rows<'a>; N]> {
    let mut out = [const { None }; N];
    for (o, (name, a)) in out.iter_mut().zip(named) {
        *o = Some(rows(name, a)?);
    }
    let out = out.map(|r| r.expect("every input was read"));
    if out.iter().any(|r| r.batch != out[0].batch) {
        let shapes: Vec<String> = named
            .iter()
            .zip(&out)
            .map(|((n, _), r)| match r.batch {
                Some(b) => format!("{n}: ({b}, 3)"),
                None => format!("{n}: (3,)"),
            })
            .collect();
        return Err(PyValueError::new_err(format!("shapes do not match: {}", shapes.join(", "))));
    }
    Ok(out)
}

/// One sample of shape (3,).
pub(crate) fn vec3(name: &str, a: &ArrayIn<'_>) -> PyResult<asymbot::nalgebra::Vector3<f64>> {
    let r = rows(name, a)?;
    if r.batch.is_some() {
        return Err(PyValueError::new_err(format!("{name} must have shape (3,)")));
    }
    Ok(asymbot::nalgebra::Vector3::new(r.data[0], r.data[1], r.data[2]))
}

/// A float64 array of any shape.
pub(crate) type F64Array<'py> = Bound<'py, PyArray<f64, IxDyn>>;

/// The shape of an output: `batch`×`tail` (`tail` for a single sample).
fn dims(batch: Option<usize>, tail: &[usize]) -> Vec<usize> {
    batch.into_iter().chain(tail.iter().copied()).collect()
}

/// A new float64 array of shape `batch`×`tail` (or `tail` for a single sample).
pub(crate) fn output<'py>(py: Python<'py>, batch: Option<usize>, tail: &[usize]) -> F64Array<'py> {
    PyArray::zeros(py, IxDyn(&dims(batch, tail)), false)
}

/// A new float64 array of shape `batch`×`tail` holding `values` (row-major).
pub(crate) fn filled<'py>(py: Python<'py>, batch: Option<usize>, tail: &[usize], values: &[f64]) -> F64Array<'py> {
    let out = output(py, batch, tail);
    // SAFETY: the array was just made and nothing else refers to it
    unsafe { out.as_slice_mut() }.expect("a new array is contiguous").copy_from_slice(values);
    out
}

/// A new (3,) array of the vector.
pub(crate) fn vector<'py>(py: Python<'py>, v: &asymbot::nalgebra::Vector3<f64>) -> F64Array<'py> {
    filled(py, None, &[3], v.as_slice())
}

/// Runs `f` over the samples of `batch` (None: one (3,) sample, whose error names its input
/// but no index) with the GIL released for long batches.
pub(crate) fn run<F, T>(py: Python<'_>, batch: Option<usize>, f: F) -> PyResult<T>
where
    F: FnOnce() -> Result<T, BatchError> + Send,
    T: Send,
{
    let res = if batch.unwrap_or(1) >= RELEASE_GIL_FROM { py.detach(f) } else { f() };
    res.map_err(|e| {
        let located = match batch {
            Some(_) => Error::from(e),
            None => e.error.at(Place { input: e.input, ..Place::default() }),
        };
        to_pyerr(py, &located)
    })
}

/// The `out=` argument of a batched call of `K` outputs, as numpy's ufuncs take it: None
/// (new arrays), an array (one output), or a tuple of `K` entries, each an array or None (a
/// new one). A given array must be float64, C-contiguous, aligned, writeable and of exactly
/// the output's shape (`batch`×`tail`); it is filled in place and returned. Each given array
/// comes with its name for messages ("out", or "out[k]" in a tuple).
fn given_outputs<'py, const K: usize>(
    out: Option<&Bound<'py, PyAny>>,
    batch: Option<usize>,
    tails: [&[usize]; K],
) -> PyResult<[Option<(String, F64Array<'py>)>; K]> {
    let mut given = [const { None }; K];
    let Some(out) = out.filter(|o| !o.is_none()) else { return Ok(given) };
    let expected = if K == 1 { "an array or a tuple of 1 array".to_owned() } else { format!("a tuple of {K} arrays") };
    let entries: Vec<(String, Bound<'py, PyAny>)> = match out.cast::<PyTuple>() {
        Ok(t) if t.len() == K => t.iter().enumerate().map(|(k, o)| (format!("out[{k}]"), o)).collect(),
        Ok(t) => {
            return Err(PyValueError::new_err(format!(
                "out must be {expected} (or None), one per output, got a tuple of {}",
                t.len()
            )))
        }
        Err(_) if K == 1 => vec![("out".to_owned(), out.clone())],
        Err(_) => {
            return Err(PyTypeError::new_err(format!(
                "out must be {expected} (or None), one per output, got {}",
                type_name(out)
            )))
        }
    };
    for (g, ((name, o), tail)) in given.iter_mut().zip(entries.into_iter().zip(tails)) {
        if o.is_none() {
            continue;
        }
        let array = o.cast::<PyUntypedArray>().map_err(|_| {
            PyTypeError::new_err(format!("{name} must be a numpy array of float64, got {}", type_name(&o)))
        })?;
        let shape = dims(batch, tail);
        let fault = if array.shape() != shape.as_slice() {
            Some(format!("must have shape {}, got {}", shape_text(&shape), shape_text(array.shape())))
        } else if !array.is_c_contiguous() {
            Some("must be C-contiguous".to_owned())
        } else if !array.is_aligned() {
            Some("must be aligned (its data at a multiple of 8 bytes)".to_owned())
        } else {
            None
        };
        if let Some(fault) = fault {
            return Err(PyValueError::new_err(format!("{name} {fault}")));
        }
        let dtype = array.dtype();
        let typed = o.cast_into::<PyArray<f64, IxDyn>>().map_err(|_| {
            PyTypeError::new_err(format!("{name} must have dtype float64 (native byte order), got {dtype}"))
        })?;
        *g = Some((name, typed));
    }
    Ok(given)
}

/// The name of an object's type, for messages.
fn type_name(o: &Bound<'_, PyAny>) -> String {
    o.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A shape as Python writes it: (3,), (N, 3).
fn shape_text(dims: &[usize]) -> String {
    match dims {
        [n] => format!("({n},)"),
        _ => format!("({})", dims.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// Whether two slices share memory.
fn overlap(a: &[f64], b: &[f64]) -> bool {
    let (a, b) = (a.as_ptr_range(), b.as_ptr_range());
    a.start < b.end && b.start < a.end
}

/// A batched call over the rows of `inputs` (all of one batch size) of `K` outputs of
/// shapes `batch`×`tails[k]`, filled by `f` (with the GIL released for long batches), into
/// the arrays of `out` where given (see `given_outputs`) and new ones elsewhere. Returns
/// the output (a tuple when K > 1); with `errors=Errors::Mask`, `(output, ok, code)` with
/// the (N,) boolean mask and uint8 codes (shape () for a single sample).
pub(crate) fn call<'py, const K: usize, F>(
    py: Python<'py>,
    inputs: &[&Rows<'_>],
    tails: [&[usize]; K],
    errors: Errors,
    out: Option<&Bound<'py, PyAny>>,
    f: F,
) -> PyResult<Bound<'py, PyAny>>
where
    F: FnOnce([&mut [f64]; K], OnError<'_>) -> Result<usize, BatchError> + Send,
{
    let batch = inputs[0].batch;
    let given = given_outputs(out, batch, tails)?;
    // A given array is borrowed through rust-numpy's borrow flags, which refuse an array
    // another call in flight reads or writes, and is compared with the inputs' memory and
    // the other outputs' (the flags miss arrays that wrap one buffer through different
    // base objects). A new one is not borrowed.
    let mut borrows = [const { None }; K];
    for k in 0..K {
        let Some((name, g)) = &given[k] else { continue };
        let b = g.try_readwrite().map_err(|e| {
            PyValueError::new_err(match e {
                BorrowError::NotWriteable => format!("{name} is read-only"),
                _ => format!(
                    "{name} shares memory with an input or another output, or a call in another thread is using it"
                ),
            })
        })?;
        let data = b.as_slice().expect("checked C-contiguous and aligned");
        let clash = inputs.iter().any(|r| overlap(&r.data, data))
            || borrows[..k].iter().flatten().any(|o: &PyReadwriteArray<'py, f64, IxDyn>| {
                overlap(o.as_slice().expect("checked C-contiguous and aligned"), data)
            });
        if clash {
            return Err(PyValueError::new_err(format!(
                "{name} shares memory with an input or another output: give a separate array"
            )));
        }
        borrows[k] = Some(b);
    }
    let outs: [F64Array<'py>; K] = core::array::from_fn(|k| match &given[k] {
        Some((_, g)) => g.clone(),
        None => output(py, batch, tails[k]),
    });
    // the error codes exist only when asked for (a single sample's too, of shape ())
    let codes = (errors == Errors::Mask).then(|| PyArray::<u8, IxDyn>::zeros(py, IxDyn(&dims(batch, &[])), false));
    {
        let mut slots = borrows.iter_mut().zip(&outs).map(|(b, o)| match b {
            Some(b) => b.as_slice_mut().expect("checked C-contiguous and aligned"),
            // SAFETY: the array was made above and nothing else refers to it yet, so this
            // is its only view (which also spares numpy's borrow bookkeeping).
            None => unsafe { o.as_slice_mut() }.expect("a new array is contiguous"),
        });
        let slices: [&mut [f64]; K] = core::array::from_fn(|_| slots.next().expect("one slot per output"));
        // SAFETY: as for the new outputs above
        let code_slice = codes.as_ref().map(|c| unsafe { c.as_slice_mut() }.expect("a new array is contiguous"));
        run(py, batch, move || {
            let on_error = match code_slice {
                None => OnError::Raise,
                Some(c) => OnError::Mask(c),
            };
            f(slices, on_error)
        })?;
    }
    let out = if K == 1 {
        outs.into_iter().next().expect("one output").into_any()
    } else {
        PyTuple::new(py, outs)?.into_any()
    };
    let Some(codes) = codes else { return Ok(out) };
    let ok = codes.call_method1("__eq__", (0,))?;
    Ok(PyTuple::new(py, [out, ok, codes.into_any()])?.into_any())
}

/// A batched call of one output of `width` values a sample, at q (`at_q`) or, when `x` is
/// given, at the assembly (q, x) (`at_assembly`).
pub(crate) fn at_q_or_assembly<'py, Q, A>(
    py: Python<'py>,
    q: &ArrayIn<'_>,
    x: Option<&ArrayIn<'_>>,
    width: usize,
    errors: &str,
    out: Option<&Bound<'py, PyAny>>,
    at_q: Q,
    at_assembly: A,
) -> PyResult<Bound<'py, PyAny>>
where
    Q: FnOnce(&[f64], &mut [f64], OnError<'_>) -> Result<usize, BatchError> + Send,
    A: FnOnce([&[f64]; 2], &mut [f64], OnError<'_>) -> Result<usize, BatchError> + Send,
{
    let errors = parse_errors(errors)?;
    match x {
        None => {
            let q = rows("q", q)?;
            call(py, &[&q], [&[width]], errors, out, |[o], e| at_q(&q.data, o, e))
        }
        Some(x) => {
            let [q, x] = rows_alike([("q", q), ("x", x)])?;
            call(py, &[&q, &x], [&[width]], errors, out, |[o], e| at_assembly([&q.data, &x.data], o, e))
        }
    }
}
