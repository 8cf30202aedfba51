//! Parameters: Table 1, a parameter file (`asymbot params --out`), any field by name. The
//! completion rules are the core's ([`asymbot::params::Fields`]); only reading the file is
//! here.

use std::ffi::{c_char, c_int, CStr};
use std::path::Path;

use asymbot::params::{Fields, FIELD_NAMES};
use asymbot::{Error, ErrorCode, Params};

use crate::boundary::{caught, free, get, object, status, Refusal};

/// Mechanism parameters (SI units): every field of Table 1 by name, the slender-rod inertias
/// I_AC, I_CE and I_par following their bars' masses and lengths unless set. Always valid:
/// a change that would make them invalid is refused. Not synchronized: one thread at a
/// time may change it.
pub struct AsymbotParams(Fields);

impl AsymbotParams {
    /// The validated parameters.
    pub(crate) fn params(&self) -> Result<Params, Error> {
        self.0.params()
    }
}

/// The bytes of the C string `p`, or the refusal of a NULL `name`.
unsafe fn bytes<'a>(name: &'static str, p: *const c_char) -> Result<&'a [u8], Refusal<'static>> {
    if p.is_null() {
        return Err(Refusal::Null(name));
    }
    // SAFETY: a NUL-terminated string (the contract)
    Ok(unsafe { CStr::from_ptr(p) }.to_bytes())
}

/// Table 1 of the paper, slender-rod inertias (never NULL but where memory runs out).
#[no_mangle]
pub extern "C" fn asymbot_params_paper() -> *mut AsymbotParams {
    unsafe { object(call!(), std::ptr::null_mut(), || Ok(AsymbotParams(Fields::default()))) }
}

/// A refusal of the parameter file `path`, with its status.
fn refuse(code: ErrorCode, path: &Path, why: impl std::fmt::Display) -> Refusal<'static> {
    Refusal::Text(code, format!("parameter file {}: {why}", path.display()))
}

/// The parameters of a TOML file, by the rules of Python's `Params.from_toml`: a `[params]`
/// table alone, or top-level keys; unknown keys refused (all of them named), then values
/// that are not numbers, then invalid parameters; missing fields keep their Table 1 values
/// and missing inertias follow their bars.
fn read_toml(path: &Path) -> Result<Fields, Refusal<'static>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| refuse(ErrorCode::FileError, path, format!("cannot read it: {e}")))?;
    let table: toml::Table =
        text.parse().map_err(|e| refuse(ErrorCode::FileError, path, format!("not valid TOML: {e}")))?;
    let table = match table.get("params") {
        Some(toml::Value::Table(inner)) if table.len() == 1 => inner,
        _ => &table,
    };
    let mut unknown: Vec<&str> = table.keys().map(String::as_str).filter(|k| !FIELD_NAMES.contains(k)).collect();
    if !unknown.is_empty() {
        unknown.sort_unstable();
        return Err(refuse(ErrorCode::UnknownParameter, path, format!("unknown parameter(s): {}", unknown.join(", "))));
    }
    let mut fields = Fields::default();
    for (key, value) in table {
        let v = match value {
            toml::Value::Float(v) => *v,
            toml::Value::Integer(i) => *i as f64,
            other => {
                let why = format!("parameter {key} must be a real number, got a {}", other.type_str());
                return Err(refuse(ErrorCode::InvalidParameter, path, why));
            }
        };
        fields.set(key, v);
    }
    fields.params().map_err(|e| refuse(e.code(), path, e))?;
    Ok(fields)
}

/// The path of the C string `bytes`.
#[cfg(unix)]
fn to_path(bytes: &[u8]) -> Result<&Path, Refusal<'static>> {
    Ok(Path::new(<std::ffi::OsStr as std::os::unix::ffi::OsStrExt>::from_bytes(bytes)))
}

/// The path of the C string `bytes` (UTF-8).
#[cfg(not(unix))]
fn to_path(bytes: &[u8]) -> Result<&Path, Refusal<'static>> {
    std::str::from_utf8(bytes)
        .map(Path::new)
        .map_err(|_| Refusal::Text(ErrorCode::FileError, "the path of the parameter file is not UTF-8".into()))
}

/// The parameters of the TOML file at `path`, such as `asymbot params --out` writes: a
/// `[params]` table or top-level keys, missing fields from Table 1, unknown keys refused,
/// the rod inertias following their bars unless set (the rules of Python's
/// `Params.from_toml`). NULL on a refusal (`ASYMBOT_STATUS_FILE_ERROR` for a file that
/// cannot be read or is not TOML), whose status goes to `*status` (unless NULL).
#[no_mangle]
pub unsafe extern "C" fn asymbot_params_from_toml(path: *const c_char, status: *mut c_int) -> *mut AsymbotParams {
    unsafe { object(call!(), status, || Ok(AsymbotParams(read_toml(to_path(bytes("path", path)?)?)?))) }
}

/// Sets the field `name` of `p` to `value` (any field of Table 1: "L", "a1", "m5", "I_CE",
/// "fv2", ...), as Python's `Params.replace`: an inertia set holds its value, one that
/// follows its bar keeps following it. A change that leaves the parameters invalid is
/// refused and changes nothing.
#[no_mangle]
pub unsafe extern "C" fn asymbot_params_set(p: *mut AsymbotParams, name: *const c_char, value: f64) -> c_int {
    status(call!(), || {
        if p.is_null() {
            return Err(Refusal::Null("p"));
        }
        let name = unsafe { bytes("name", name)? };
        // SAFETY: a live object of this library (the contract), one thread at a time
        let p = unsafe { &mut *p };
        let mut fields = p.0;
        if !std::str::from_utf8(name).is_ok_and(|n| fields.set(n, value)) {
            return Err(Refusal::UnknownParameter(name));
        }
        fields.params()?;
        p.0 = fields;
        Ok(())
    })
}

/// The field `name` of `p`; NaN for an unknown name (or NULL).
#[no_mangle]
pub unsafe extern "C" fn asymbot_params_get(p: *const AsymbotParams, name: *const c_char) -> f64 {
    caught(None, || {
        let (p, name) = unsafe { (get("p", p).ok()?, bytes("name", name).ok()?) };
        p.0.get(std::str::from_utf8(name).ok()?)
    })
    .unwrap_or(f64::NAN)
}

/// Frees parameters (NULL: nothing).
#[no_mangle]
pub unsafe extern "C" fn asymbot_params_free(p: *mut AsymbotParams) {
    unsafe { free(p) }
}
