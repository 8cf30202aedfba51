//! The boundary between C and the core: statuses and this thread's message, panics caught,
//! pointers and buffers checked, results written. Nothing here allocates unless a panic is
//! caught or a parameter file is read.

use std::cell::RefCell;
use std::ffi::{c_char, c_int};
use std::fmt::{self, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use asymbot::error::{Input, Place};
use asymbot::nalgebra::{Matrix3, Vector3};
use asymbot::params::FIELD_NAMES;
use asymbot::{BatchError, Error, ErrorCode, Mechanism, Model, OnError};

use crate::{ASYMBOT_DISTRIBUTED, ASYMBOT_LUMPED};

/// Why a call refused: its status ([`Refusal::code`]) and its message (`Display`).
pub(crate) enum Refusal<'a> {
    /// the core refused (an input, a configuration, a parameter)
    Core(Error),
    /// a batch's sample was refused
    Batch(BatchError),
    /// the argument of this name is NULL
    Null(&'static str),
    /// a model number that is no model
    UnknownModel(c_int),
    /// a parameter name that is no field
    UnknownParameter(&'a [u8]),
    /// the output buffer (first) overlaps the buffer (second)
    Overlap(&'static str, &'static str),
    /// the buffer of this name is not aligned for its values
    Misaligned(&'static str),
    /// n samples: their buffers would exceed the address space
    TooLarge(usize),
    /// a refusal of a setup call (a parameter file), with its status
    Text(ErrorCode, String),
    /// a caught panic (a bug), with its message
    Panic(String),
}

impl Refusal<'_> {
    /// The status of this refusal.
    pub(crate) fn code(&self) -> ErrorCode {
        match self {
            Refusal::Core(e) => e.code(),
            Refusal::Batch(e) => e.error.code(),
            Refusal::Null(_) => ErrorCode::NullPointer,
            Refusal::UnknownModel(_) => ErrorCode::UnknownModel,
            Refusal::UnknownParameter(_) => ErrorCode::UnknownParameter,
            Refusal::Overlap(..) | Refusal::Misaligned(_) | Refusal::TooLarge(_) => ErrorCode::InvalidBuffer,
            Refusal::Text(code, _) => *code,
            Refusal::Panic(_) => ErrorCode::InternalError,
        }
    }
}

impl From<Error> for Refusal<'_> {
    fn from(e: Error) -> Self {
        Refusal::Core(e)
    }
}

impl From<BatchError> for Refusal<'_> {
    fn from(e: BatchError) -> Self {
        Refusal::Batch(e)
    }
}

impl fmt::Display for Refusal<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::Core(e) => write!(f, "{e}"),
            Refusal::Batch(e) => write!(f, "{e}"),
            Refusal::Null(name) => write!(f, "{name} is NULL"),
            Refusal::UnknownModel(m) => write!(
                f,
                "model {m} is neither ASYMBOT_LUMPED ({ASYMBOT_LUMPED}) nor ASYMBOT_DISTRIBUTED ({ASYMBOT_DISTRIBUTED})"
            ),
            Refusal::UnknownParameter(name) => {
                write!(f, "unknown parameter \"{}\" (the parameters are ", name.escape_ascii())?;
                for (i, field) in FIELD_NAMES.iter().enumerate() {
                    write!(f, "{}{field}", if i == 0 { "" } else { ", " })?;
                }
                f.write_str(")")
            }
            Refusal::Overlap(out, other) => write!(f, "the output buffer {out} overlaps {other}"),
            Refusal::Misaligned(name) => write!(f, "{name} is not aligned for its values"),
            Refusal::TooLarge(n) => write!(f, "n = {n} samples: the buffers would exceed the address space"),
            Refusal::Text(_, text) => f.write_str(text),
            Refusal::Panic(text) => write!(f, "internal error (a bug in asymbot, please report it): {text}"),
        }
    }
}

/// Room for a message, its NUL included: longer ones are cut at a character boundary.
const CAPACITY: usize = 1024;

/// A fixed buffer of one thread's message, NUL-terminated.
struct Message {
    bytes: [u8; CAPACITY],
    len: usize,
}

impl Write for Message {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let mut take = s.len().min(CAPACITY - 1 - self.len);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        if take < s.len() {
            Err(fmt::Error)
        } else {
            Ok(())
        }
    }
}

thread_local! {
    // a const initializer and no destructor: a plain thread-local block, never allocated
    // or registered on first use (in an executable or a library linked at start-up)
    static MESSAGE: RefCell<Message> = const { RefCell::new(Message { bytes: [0; CAPACITY], len: 0 }) };
}

/// The name of the C function being run, found when a message needs it (`call!`).
pub(crate) type Call = fn() -> &'static str;

/// The C function of a path from `type_name` inside it ("asymbot_c::calls::asymbot_foo::…").
pub(crate) fn function(path: &'static str) -> &'static str {
    path.split("::").filter(|s| s.starts_with("asymbot_")).last().unwrap_or(path)
}

/// The [`Call`] of the C function this is expanded in.
macro_rules! call {
    () => {
        || {
            fn here() {}
            $crate::boundary::function(std::any::type_name_of_val(&here))
        }
    };
}

/// Writes "`call`: `refusal`" into this thread's message; the refusal's status.
fn record(call: Call, refusal: &Refusal<'_>) -> c_int {
    MESSAGE.with_borrow_mut(|m| {
        m.len = 0;
        // a message too long for the buffer is cut, not an error
        let _ = write!(m, "{}: {refusal}", call());
        m.bytes[m.len] = 0;
    });
    refusal.code() as c_int
}

/// This thread's message.
pub(crate) fn last_message() -> *const c_char {
    MESSAGE.with_borrow(|m| m.bytes.as_ptr().cast())
}

/// The refusal of a caught panic, with its message.
fn panicked(payload: Box<dyn std::any::Any + Send>) -> Refusal<'static> {
    let text = match payload.downcast::<String>() {
        Ok(s) => *s,
        Err(payload) => payload.downcast_ref::<&str>().map_or("a panic", |s| s).to_owned(),
    };
    Refusal::Panic(text)
}

/// Runs `f` as the C function `call`: 0, or the status of its refusal (whose message goes
/// into this thread's buffer). A panic is caught and refused.
pub(crate) fn status<'a>(call: Call, f: impl FnOnce() -> Result<(), Refusal<'a>>) -> c_int {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => 0,
        Ok(Err(refusal)) => record(call, &refusal),
        Err(payload) => record(call, &panicked(payload)),
    }
}

/// `f()`, or `fallback` if it panics: the entry of a call that returns a value rather than a
/// status (a name, a parameter, nothing).
pub(crate) fn caught<T>(fallback: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// Runs `f` as the C function `call` that makes an object: the object on the heap, or NULL;
/// its status goes to `*status` unless `status` is NULL.
pub(crate) unsafe fn object<'a, T>(
    call: Call,
    status_out: *mut c_int,
    f: impl FnOnce() -> Result<T, Refusal<'a>>,
) -> *mut T {
    let mut made = ptr::null_mut();
    let code = status(call, || {
        made = Box::into_raw(Box::new(f()?));
        Ok(())
    });
    if !status_out.is_null() {
        // SAFETY: a non-NULL status points to an int (the crate's contract)
        unsafe { status_out.write_unaligned(code) };
    }
    made
}

/// Frees an object made by [`object`] (NULL: nothing).
pub(crate) unsafe fn free<T>(p: *mut T) {
    if !p.is_null() {
        // SAFETY: p came from Box::into_raw in `object` and is freed once (the contract)
        caught((), || drop(unsafe { Box::from_raw(p) }));
    }
}

/// `p` as a reference, or the refusal of a NULL `name`.
pub(crate) unsafe fn get<'a, T>(name: &'static str, p: *const T) -> Result<&'a T, Refusal<'static>> {
    // SAFETY: non-NULL object pointers are live objects of this library (the contract)
    unsafe { p.as_ref() }.ok_or(Refusal::Null(name))
}

/// The model of the C constant `model`.
pub(crate) fn to_model(model: c_int) -> Result<Model, Refusal<'static>> {
    usize::try_from(model).ok().and_then(|i| Model::ALL.get(i).copied()).ok_or(Refusal::UnknownModel(model))
}

/// Names as C strings, NUL-terminated, in a static table (`c_names!`).
pub(crate) struct CNames<const N: usize>([[u8; 40]; N]);

impl<const N: usize> CNames<N> {
    /// The table of `names` (each shorter than 40 bytes: checked at compile time).
    pub(crate) const fn new(names: [&str; N]) -> Self {
        let mut table = [[0; 40]; N];
        let mut i = 0;
        while i < N {
            let name = names[i].as_bytes();
            assert!(name.len() < 40, "a name too long for the table");
            let mut j = 0;
            while j < name.len() {
                table[i][j] = name[j];
                j += 1;
            }
            i += 1;
        }
        CNames(table)
    }

    /// Name `i`, if there is one.
    pub(crate) fn get(&'static self, i: usize) -> Option<*const c_char> {
        self.0.get(i).map(|name| name.as_ptr().cast())
    }
}

/// The [`CNames`] of every `T::ALL[i].name()` (`const fn`s), at compile time.
macro_rules! c_names {
    ($t:ty) => {{
        let mut names = [""; <$t>::ALL.len()];
        let mut i = 0;
        while i < names.len() {
            names[i] = <$t>::ALL[i].name();
            i += 1;
        }
        $crate::boundary::CNames::new(names)
    }};
}

/// One output of a scalar call, written to C memory as its row-major values.
pub(crate) trait Part {
    /// Writes the values to `p` (any alignment).
    unsafe fn put(&self, p: *mut f64);
}

impl Part for Vector3<f64> {
    unsafe fn put(&self, p: *mut f64) {
        // SAFETY: p holds 3 values (the contract)
        unsafe { p.cast::<[f64; 3]>().write_unaligned([self[0], self[1], self[2]]) }
    }
}

impl Part for Matrix3<f64> {
    unsafe fn put(&self, p: *mut f64) {
        let m = self.transpose();
        // SAFETY: p holds 9 values (the contract); the transpose's columns are the rows
        unsafe { p.cast::<[f64; 9]>().write_unaligned(m.as_slice().try_into().expect("9 values")) }
    }
}

impl Part for [f64; 4] {
    unsafe fn put(&self, p: *mut f64) {
        // SAFETY: p holds 4 values (the contract)
        unsafe { p.cast::<[f64; 4]>().write_unaligned(*self) }
    }
}

/// The `K` outputs of a scalar call.
pub(crate) trait Outputs<const K: usize> {
    /// Writes each part to its pointer.
    unsafe fn put(&self, outs: [*mut f64; K]);
}

impl<A: Part> Outputs<1> for A {
    unsafe fn put(&self, [a]: [*mut f64; 1]) {
        unsafe { Part::put(self, a) }
    }
}

impl<A: Part, B: Part> Outputs<2> for (A, B) {
    unsafe fn put(&self, [a, b]: [*mut f64; 2]) {
        unsafe { (self.0.put(a), self.1.put(b)) };
    }
}

impl<A: Part, B: Part, C: Part> Outputs<3> for (A, B, C) {
    unsafe fn put(&self, [a, b, c]: [*mut f64; 3]) {
        unsafe { (self.0.put(a), self.1.put(b), self.2.put(c)) };
    }
}

/// A scalar call `call` on the object `this`: checks every pointer, reads the `NI` inputs of
/// 3 values, runs `f` and writes its `K` outputs (left untouched on a refusal). Outputs may
/// alias inputs: the inputs are read first.
pub(crate) unsafe fn scalar<'a, T: 'a, O: Outputs<K>, const NI: usize, const K: usize>(
    call: Call,
    this: (&'static str, *const T),
    inputs: [(&'static str, *const f64); NI],
    outputs: [(&'static str, *mut f64); K],
    f: impl FnOnce(&'a T, [Vector3<f64>; NI]) -> Result<O, Refusal<'static>>,
) -> c_int {
    status(call, || {
        let this = unsafe { get(this.0, this.1)? };
        let mut args = [Vector3::zeros(); NI];
        for (a, (name, p)) in args.iter_mut().zip(inputs) {
            if p.is_null() {
                return Err(Refusal::Null(name));
            }
            // SAFETY: p holds 3 values (the contract)
            *a = Vector3::from(unsafe { p.cast::<[f64; 3]>().read_unaligned() });
        }
        if let Some((name, _)) = outputs.iter().find(|(_, p)| p.is_null()) {
            return Err(Refusal::Null(name));
        }
        // a refusal of the core names the call's first input, as the Python scalar calls do
        let first = inputs.first().zip(args.first()).map(|((name, _), v)| Input::new(name, v));
        let out = f(this, args).map_err(|r| match r {
            Refusal::Core(e) => Refusal::Core(e.at(Place { input: first, ..Place::default() })),
            other => other,
        })?;
        unsafe { out.put(outputs.map(|(_, p)| p)) };
        Ok(())
    })
}

/// A buffer of a batch: its name, address and length in bytes.
#[derive(Clone, Copy)]
struct Span {
    name: &'static str,
    start: usize,
    bytes: usize,
}

impl Span {
    /// `n` rows of `width` values of `T` at `p`, checked for NULL, alignment and size.
    fn new<T>(name: &'static str, p: *const T, n: usize, width: usize) -> Result<Span, Refusal<'static>> {
        if p.is_null() {
            return Err(Refusal::Null(name));
        }
        if !p.cast::<T>().is_aligned() {
            return Err(Refusal::Misaligned(name));
        }
        let bytes = n.checked_mul(width * size_of::<T>()).filter(|b| *b <= isize::MAX as usize);
        let start = p as usize;
        match bytes.filter(|b| start.checked_add(*b).is_some()) {
            Some(bytes) => Ok(Span { name, start, bytes }),
            None => Err(Refusal::TooLarge(n)),
        }
    }

    fn overlaps(&self, other: &Span) -> bool {
        self.start < other.start + other.bytes && other.start < self.start + self.bytes
    }
}

/// Refuses an output span that overlaps any of `others`.
fn apart(out: &Span, others: &[Span]) -> Result<(), Refusal<'static>> {
    match others.iter().find(|o| out.overlaps(o)) {
        Some(o) => Err(Refusal::Overlap(out.name, o.name)),
        None => Ok(()),
    }
}

/// A batched call `call` of `n` samples on the mechanism `m`: checks every buffer (`NI`
/// inputs and `K` outputs, each with its values a row; NULL, alignment, size, an output
/// overlapping another buffer), then runs `f` on them with `codes` (NULL: stop at the first
/// bad sample and refuse with its status; else a code per sample and NaN rows, status 0).
#[allow(clippy::type_complexity)]
pub(crate) unsafe fn batch<const NI: usize, const K: usize>(
    call: Call,
    m: *const crate::mechanism::AsymbotMechanism,
    n: usize,
    inputs: [(&'static str, *const f64, usize); NI],
    outputs: [(&'static str, *mut f64, usize); K],
    codes: *mut u8,
    f: impl FnOnce(&Mechanism, [&[f64]; NI], [&mut [f64]; K], OnError<'_>) -> Result<usize, Refusal<'static>>,
) -> c_int {
    status(call, || {
        let m = unsafe { get("m", m)? };
        let mut ins = [Span { name: "", start: 0, bytes: 0 }; NI];
        for (span, (name, p, width)) in ins.iter_mut().zip(inputs) {
            *span = Span::new(name, p, n, width)?;
        }
        let mut outs = [Span { name: "", start: 0, bytes: 0 }; K];
        for (k, (name, p, width)) in outputs.into_iter().enumerate() {
            outs[k] = Span::new(name, p, n, width)?;
            apart(&outs[k], &ins)?;
            apart(&outs[k], &outs[..k])?;
        }
        let codes = if codes.is_null() {
            None
        } else {
            let span = Span::new("codes", codes, n, 1)?;
            apart(&span, &ins)?;
            apart(&span, &outs)?;
            // SAFETY: codes holds n bytes (the contract), apart from every other buffer
            Some(unsafe { std::slice::from_raw_parts_mut(codes, n) })
        };
        // SAFETY: each buffer holds its n rows (the contract), aligned, the outputs apart
        // from every other buffer (checked)
        let ins = inputs.map(|(_, p, w)| unsafe { std::slice::from_raw_parts(p, n * w) });
        let outs = outputs.map(|(_, p, w)| unsafe { std::slice::from_raw_parts_mut(p, n * w) });
        let on_error = match codes {
            Some(c) => OnError::Mask(c),
            None => OnError::Raise,
        };
        f(m, ins, outs, on_error).map(|_| ())
    })
}

/// The body of a scalar C function: `scalar!(this, [inputs] -> [outputs], body)` reads the
/// inputs (C pointers of 3 values, named as the C parameters) into vectors of the same
/// names, runs `body` (a core call returning `Result<_, Error>`) on the object `this`, and
/// writes its parts to the outputs ([`scalar`]).
macro_rules! scalar {
    ($this:ident, [$($i:ident),*] -> [$($o:ident),*], $body:expr) => {
        unsafe {
            $crate::boundary::scalar(
                call!(),
                (stringify!($this), $this),
                [$((stringify!($i), $i)),*],
                [$((stringify!($o), $o)),*],
                |$this, [$($i),*]| Ok($body?),
            )
        }
    };
}

/// The body of a batched C function: `batch!(m, n, [input: width, ...] -> [output: width,
/// ...], codes, on_error => body)` checks the buffers (rows of `width` values, named as the
/// C parameters), and runs `body` (a core batch call returning `Result<usize, BatchError>`)
/// with slices of the same names ([`batch`]).
macro_rules! batch {
    ($m:ident, $n:ident, [$($i:ident: $wi:expr),*] -> [$($o:ident: $wo:expr),*], $codes:ident, $e:ident => $body:expr) => {
        unsafe {
            $crate::boundary::batch(
                call!(),
                $m,
                $n,
                [$((stringify!($i), $i, $wi)),*],
                [$((stringify!($o), $o, $wo)),*],
                $codes,
                |$m, [$($i),*], [$($o),*], $e| Ok($body?),
            )
        }
    };
}
