//! Time-optimal path parameterisation (`asymbot::plan`) as methods of `asymbot_rs.Mechanism`:
//! one path with its profile, or the durations of many translated copies of it.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::convert::{core_err, filled, output, parse_errors, parse_model, rows, to_pyerr, vec3, ArrayIn, Errors};
use super::mechanism::PyMechanism;
use asymbot::batch::OnError;
use asymbot::plan::{self, Limits, MarginLimits, Planner, TaskPath};
use asymbot::{Error, Model};

/// The path's arrays: s (N,), x, xp, xpp (N, 3) and the piece lengths.
struct PathIn {
    sd_cap: Vec<f64>,
    s: Vec<f64>,
    x: Vec<f64>,
    xp: Vec<f64>,
    xpp: Vec<f64>,
    pieces: Vec<usize>,
}

impl PathIn {
    fn new(
        s: &ArrayIn<'_>,
        x: &ArrayIn<'_>,
        xp: &ArrayIn<'_>,
        xpp: &ArrayIn<'_>,
        pieces: Vec<usize>,
        sd_cap: Option<&ArrayIn<'_>>,
    ) -> PyResult<Self> {
        let n = match s.shape() {
            [n] => *n,
            shape => return Err(PyValueError::new_err(format!("s must have shape (N,), got {shape:?}"))),
        };
        let sd_cap = match sd_cap {
            None => Vec::new(),
            Some(c) if c.shape() == [n] => c.values().into_owned(),
            Some(c) => {
                return Err(PyValueError::new_err(format!("sd_cap must have shape ({n},), got {:?}", c.shape())))
            }
        };
        let mut data = Vec::with_capacity(3);
        for (name, a) in [("x", x), ("xp", xp), ("xpp", xpp)] {
            let r = rows(name, a)?;
            if r.batch != Some(n) {
                return Err(PyValueError::new_err(format!("{name} must have shape ({n}, 3), like s")));
            }
            data.push(r.data.into_owned());
        }
        let [x, xp, xpp]: [Vec<f64>; 3] = data.try_into().unwrap_or_else(|_| unreachable!("three arrays"));
        Ok(PathIn { sd_cap, s: s.values().into_owned(), x, xp, xpp, pieces })
    }

    fn path(&self) -> TaskPath<'_> {
        TaskPath { s: &self.s, x: &self.x, xp: &self.xp, xpp: &self.xpp, pieces: &self.pieces, sd_cap: &self.sd_cap }
    }
}

/// A limit triple: (3,) values, a scalar for all three, or None for +inf.
fn triple(name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; 3]> {
    let Some(v) = v.filter(|v| !v.is_none()) else { return Ok([f64::INFINITY; 3]) };
    if let Ok(x) = v.extract::<f64>() {
        return Ok([x; 3]);
    }
    Ok(vec3(name, &v.extract::<ArrayIn<'_>>()?)?.into())
}

/// The planner of the arguments.
fn planner(
    py: Python<'_>,
    m: &PyMechanism,
    tau_max: &Bound<'_, PyAny>,
    qd_max: Option<&Bound<'_, PyAny>>,
    qdd_max: Option<&Bound<'_, PyAny>>,
    model: Option<&Bound<'_, PyAny>>,
    margins: Option<(f64, f64, f64)>,
) -> PyResult<Planner> {
    let err = core_err(py);
    let limits = Limits::new(triple("tau_max", Some(tau_max))?, triple("qd_max", qd_max)?, triple("qdd_max", qdd_max)?)
        .map_err(&err)?;
    let margins = match margins {
        Some((d, j, p)) => MarginLimits::new(d, j, p).map_err(err)?,
        None => MarginLimits::default(),
    };
    Ok(Planner::new(m.inner, parse_model(model, Model::Distributed)?, limits, margins))
}

#[pymethods]
impl PyMechanism {
    /// time_optimal(s, x, xp, xpp, pieces, tau_max, *, qd_max=None, qdd_max=None,
    /// model="distributed", margins=DEFAULT_MARGINS, sd_cap=None)
    /// -> (duration, t, sd, sdd, sd_max, active, usage).
    ///
    /// The fastest motion along the task-space path sampled at s (N,) with x, x′ = dx/ds and
    /// x″ (N, 3), made of pieces of `pieces[k]` grid points, each run from rest to rest,
    /// within |tau| ≤ tau_max (and |qd| ≤ qd_max, |qdd| ≤ qdd_max; inf or None: no limit; a
    /// scalar applies to all three; some effort or acceleration limit must be finite), by TOPP-RA on the closed-form dynamics. Returns the total time
    /// (s) and, per grid point, the time, ṡ, s̈ on the interval that starts there, the
    /// maximum-velocity curve, the code of the constraint closest to its limit (0–2 effort,
    /// 3–5 rate, 6–8 acceleration of actuators 1–3; 255 at a piece's end) and its use
    /// (value/limit). `margins` are the smallest det Jx/a2², |J_q22|, |J_q33|/(a1 a2) and
    /// sin θ_H allowed on the path (`asymbot_rs.DEFAULT_MARGINS`: 0.05, 0.05, 0.3); `sd_cap`
    /// (N,) caps ṡ at each grid point (e.g. an end-effector speed limit). Errors name the
    /// grid point (`index`).
    #[pyo3(signature = (s, x, xp, xpp, pieces, tau_max, *, qd_max = None, qdd_max = None, model = None, margins = None, sd_cap = None))]
    fn time_optimal<'py>(
        &self,
        py: Python<'py>,
        s: ArrayIn<'py>,
        x: ArrayIn<'py>,
        xp: ArrayIn<'py>,
        xpp: ArrayIn<'py>,
        pieces: Vec<usize>,
        tau_max: Bound<'py, PyAny>,
        qd_max: Option<Bound<'py, PyAny>>,
        qdd_max: Option<Bound<'py, PyAny>>,
        model: Option<Bound<'py, PyAny>>,
        margins: Option<(f64, f64, f64)>,
        sd_cap: Option<ArrayIn<'py>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let mut p = planner(py, self, &tau_max, qd_max.as_ref(), qdd_max.as_ref(), model.as_ref(), margins)?;
        let path = PathIn::new(&s, &x, &xp, &xpp, pieces, sd_cap.as_ref())?;
        let n = path.s.len();
        let duration = py.detach(|| p.plan(&path.path())).map_err(core_err(py))?;
        let prof = p.profile();
        let arrays = [prof.t, prof.sd, prof.sdd, prof.sd_max, prof.usage].map(|v| filled(py, Some(n), &[], v));
        let active = PyArray1::from_slice(py, prof.active);
        let [t, sd, sdd, sd_max, usage] = arrays;
        PyTuple::new(
            py,
            [
                duration.into_pyobject(py)?.into_any(),
                t.into_any(),
                sd.into_any(),
                sdd.into_any(),
                sd_max.into_any(),
                active.into_any(),
                usage.into_any(),
            ],
        )
    }

    /// time_optimal_durations(s, x, xp, xpp, pieces, offsets, tau_max, *, qd_max=None,
    /// qdd_max=None, model="distributed", margins=DEFAULT_MARGINS, errors="raise")
    /// -> durations (K,).
    ///
    /// The time of `time_optimal` for the path translated by each of the K rows of `offsets`
    /// (m), planned in Rust over all cores (no Python object per path or grid point); an
    /// error names the path (`index`) and its offset. With errors="mask" returns (durations,
    /// ok, code): NaN where a copy cannot be planned, and the code of its error (10,
    /// invalid_parameter, for limits too weak there).
    #[pyo3(signature = (s, x, xp, xpp, pieces, offsets, tau_max, *, qd_max = None, qdd_max = None, model = None, margins = None, errors = "raise"))]
    fn time_optimal_durations<'py>(
        &self,
        py: Python<'py>,
        s: ArrayIn<'py>,
        x: ArrayIn<'py>,
        xp: ArrayIn<'py>,
        xpp: ArrayIn<'py>,
        pieces: Vec<usize>,
        offsets: ArrayIn<'py>,
        tau_max: Bound<'py, PyAny>,
        qd_max: Option<Bound<'py, PyAny>>,
        qdd_max: Option<Bound<'py, PyAny>>,
        model: Option<Bound<'py, PyAny>>,
        margins: Option<(f64, f64, f64)>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let errors = parse_errors(errors)?;
        let p = planner(py, self, &tau_max, qd_max.as_ref(), qdd_max.as_ref(), model.as_ref(), margins)?;
        let path = PathIn::new(&s, &x, &xp, &xpp, pieces, None)?;
        let offsets = rows("offsets", &offsets)?;
        let k = offsets.batch.ok_or_else(|| PyValueError::new_err("offsets must have shape (K, 3)"))?;
        let times = output(py, Some(k), &[]);
        let codes = PyArray1::<u8>::zeros(py, k, false);
        {
            let mut tw = times.readwrite();
            let mut cw = codes.readwrite();
            let (t, c) = (tw.as_slice_mut()?, cw.as_slice_mut()?);
            let on_error = match errors {
                Errors::Raise => OnError::Raise,
                Errors::Mask => OnError::Mask(c),
            };
            py.detach(|| plan::durations(&p, &path.path(), &offsets.data, t, on_error))
                .map_err(|e| to_pyerr(py, &Error::from(e)))?;
        }
        if errors == Errors::Raise {
            return Ok(times.into_any());
        }
        let ok = codes.call_method1("__eq__", (0,))?;
        Ok(PyTuple::new(py, [times.into_any(), ok, codes.into_any()])?.into_any())
    }
}
