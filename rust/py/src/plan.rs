//! Time-optimal path parameterisation (`asymbot::plan`) as methods of `asymbot_rs.Mechanism`:
//! one path with its profile, its smooth plan, or the durations of many translated copies of
//! it; and `asymbot_rs.TimeLaw`, the time law of a plan, which samples it.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::convert::{core_err, filled, output, parse_errors, parse_model, repr, rows, to_pyerr, ArrayIn, Errors};
use super::mechanism::PyMechanism;
use super::path::PyPath;
use super::ParameterError;
use asymbot::batch::OnError;
use asymbot::plan::{self, Limits, MarginLimits, Planner, TaskPath, TimeLaw};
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
    let expected = format!("{name} must be a number or 3 numbers");
    let a = v.extract::<ArrayIn<'_>>().map_err(|_| ParameterError::new_err(format!("{expected}, got {}", repr(v))))?;
    match (a.shape(), &a.values()[..]) {
        ([3], &[a, b, c]) => Ok([a, b, c]),
        (shape, _) => Err(ParameterError::new_err(format!("{expected}, got shape {shape:?}"))),
    }
}

/// An optional limit triple (None: no such limit).
fn optional(name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<[f64; 3]>> {
    v.filter(|v| !v.is_none()).map(|v| triple(name, Some(v))).transpose()
}

/// The limits of a plan (`asymbot::plan::Limits`): tau_max required, then qd_max, qdd_max,
/// tau_rate_max and jerk_max, each None for none.
fn limits(py: Python<'_>, tau_max: &Bound<'_, PyAny>, others: [Option<&Bound<'_, PyAny>>; 4]) -> PyResult<Limits> {
    let [qd_max, qdd_max, rate, jerk] = others;
    if tau_max.is_none() {
        return Err(ParameterError::new_err("tau_max is required"));
    }
    let (rate, jerk) = (optional("tau_rate_max", rate)?, optional("jerk_max", jerk)?);
    Limits::new(triple("tau_max", Some(tau_max))?, triple("qd_max", qd_max)?, triple("qdd_max", qdd_max)?)
        .and_then(|l| l.with_smoothness(rate, jerk))
        .map_err(core_err(py))
}

/// check_limit(name, value, *, finite=False) -> (v1, v2, v3): the limit `name` (tau_max,
/// qd_max, qdd_max, tau_rate_max or jerk_max), a number for all three actuators or three,
/// each > 0 (inf: no limit for that actuator, unless `finite`), checked by the core
/// (`asymbot::plan::Limit::check`). Raises ParameterError naming the component at fault.
#[pyfunction]
#[pyo3(signature = (name, value, *, finite = false))]
pub(crate) fn check_limit(
    py: Python<'_>,
    name: &str,
    value: &Bound<'_, PyAny>,
    finite: bool,
) -> PyResult<(f64, f64, f64)> {
    let Some(limit) = plan::Limit::ALL.into_iter().find(|l| l.name() == name) else {
        let names = plan::Limit::ALL.map(plan::Limit::name).join(", ");
        return Err(PyValueError::new_err(format!("name must be one of {names}, got {name:?}")));
    };
    if value.is_none() {
        return Err(ParameterError::new_err(format!("{name} must be a number or 3 numbers, got None")));
    }
    let [a, b, c] = limit.check(triple(name, Some(value))?, finite).map_err(core_err(py))?;
    Ok((a, b, c))
}

/// check_limits(tau_max, qd_max=None, qdd_max=None, tau_rate_max=None, jerk_max=None)
/// -> (tau_max, qd_max, qdd_max, tau_rate_max, jerk_max): the limits of a plan checked by
/// the core (`asymbot::plan::Limits`) as the planner takes them, each a number for all three
/// actuators or three, > 0 (inf: no limit for that actuator; None: inf, or for tau_rate_max
/// and jerk_max no such limit, returned as None), some tau_max or qdd_max finite. Raises
/// ParameterError naming the component at fault.
#[pyfunction]
#[pyo3(signature = (tau_max, qd_max = None, qdd_max = None, tau_rate_max = None, jerk_max = None))]
pub(crate) fn check_limits<'py>(
    py: Python<'py>,
    tau_max: &Bound<'py, PyAny>,
    qd_max: Option<&Bound<'py, PyAny>>,
    qdd_max: Option<&Bound<'py, PyAny>>,
    tau_rate_max: Option<&Bound<'py, PyAny>>,
    jerk_max: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let l = limits(py, tau_max, [qd_max, qdd_max, tau_rate_max, jerk_max])?;
    let array = |v: [f64; 3]| PyArray1::from_slice(py, &v).into_any();
    let maybe = |v: Option<[f64; 3]>| v.map_or_else(|| py.None().into_bound(py), array);
    PyTuple::new(
        py,
        [array(l.tau_max()), array(l.qd_max()), array(l.qdd_max()), maybe(l.tau_rate_max()), maybe(l.jerk_max())],
    )
}

/// The margin limits of the arguments (None: `asymbot_rs.DEFAULT_MARGINS`).
pub(crate) fn margin_limits(py: Python<'_>, margins: Option<(f64, f64, f64)>) -> PyResult<MarginLimits> {
    match margins {
        Some((d, j, p)) => MarginLimits::new(d, j, p).map_err(core_err(py)),
        None => Ok(MarginLimits::default()),
    }
}

/// margins_below(m, margins=DEFAULT_MARGINS) -> first: the first margin of each sample of m
/// (..., 4), `Mechanism.margins`' det Jx/a2², J_q22 and J_q33/(a1 a2), sin θ_H, below its
/// limit in `margins` (det Jx/a2², |J_q22|, |J_q33|/(a1 a2), sin θ_H), checked by the core
/// (`asymbot::plan::MarginLimits::below`): 0–3, or −1 where every margin holds (int8,
/// m's shape without its last axis); NaN is below every limit.
#[pyfunction]
#[pyo3(signature = (m, margins = None))]
pub(crate) fn margins_below<'py>(
    py: Python<'py>,
    m: ArrayIn<'py>,
    margins: Option<(f64, f64, f64)>,
) -> PyResult<Bound<'py, PyAny>> {
    let limits = margin_limits(py, margins)?;
    let Some((&4, lead)) = m.shape().split_last() else {
        return Err(PyValueError::new_err(format!("m must have shape (..., 4), got {:?}", m.shape())));
    };
    let lead = lead.to_vec();
    let values = m.values();
    let mut first = vec![0_i8; values.len() / 4];
    py.detach(|| limits.below_batch(&values, &mut first));
    PyArray1::from_vec(py, first).reshape(lead).map(Bound::into_any)
}

/// The planner of the arguments (`smooth`: tau_rate_max and jerk_max).
#[allow(clippy::too_many_arguments)]
fn planner(
    py: Python<'_>,
    m: &PyMechanism,
    tau_max: &Bound<'_, PyAny>,
    qd_max: Option<&Bound<'_, PyAny>>,
    qdd_max: Option<&Bound<'_, PyAny>>,
    smooth: [Option<&Bound<'_, PyAny>>; 2],
    model: Option<&Bound<'_, PyAny>>,
    margins: Option<(f64, f64, f64)>,
) -> PyResult<Planner> {
    let [rate, jerk] = smooth;
    let limits = limits(py, tau_max, [qd_max, qdd_max, rate, jerk])?;
    let margins = margin_limits(py, margins)?;
    Ok(Planner::new(m.inner, parse_model(model, Model::Distributed)?, limits, margins))
}

/// (duration, t, sd, sdd, sd_max, active, usage) of the planner's last plan (n grid points).
fn profile<'py>(py: Python<'py>, p: &Planner, n: usize, duration: f64) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let prof = p.profile();
    let arrays = [prof.t, prof.sd, prof.sdd, prof.sd_max, prof.usage].map(|v| filled(py, Some(n), &[], v));
    let active = PyArray1::from_slice(py, prof.active);
    let [t, sd, sdd, sd_max, usage] = arrays;
    Ok(vec![
        duration.into_pyobject(py)?.into_any(),
        t.into_any(),
        sd.into_any(),
        sdd.into_any(),
        sd_max.into_any(),
        active.into_any(),
        usage.into_any(),
    ])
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
        let mut p =
            planner(py, self, &tau_max, qd_max.as_ref(), qdd_max.as_ref(), [None, None], model.as_ref(), margins)?;
        let path = PathIn::new(&s, &x, &xp, &xpp, pieces, sd_cap.as_ref())?;
        let n = path.s.len();
        let duration = py.detach(|| p.plan(&path.path())).map_err(core_err(py))?;
        PyTuple::new(py, profile(py, &p, n, duration)?)
    }

    /// time_optimal_smooth(path, s, x, xp, xpp, pieces, tau_max, *, qd_max=None,
    /// qdd_max=None, tau_rate_max=None, jerk_max=None, model="distributed",
    /// margins=DEFAULT_MARGINS) -> (duration, t, sd, sdd, sd_max, active, usage, window,
    /// optimum).
    ///
    /// The smooth plan of `asymbot::plan::Planner::plan_smooth` along the `asymbot_rs.Path`
    /// `path`, sampled on the grid s, x, xp, xpp, pieces of `time_optimal` (its grid): the
    /// bang-bang plan under caps on ṡ whose time law, averaged over `window` (s), keeps every
    /// limit, |τ̇| ≤ tau_rate_max and |q⃛| ≤ jerk_max too, on a check every 10 µs. Returns
    /// what `time_optimal` returns of that bang-bang plan, with `duration` its time plus the
    /// window per stroke, the window and the bang-bang time without the caps (`optimum`).
    /// Without tau_rate_max and jerk_max: the bang-bang plan, window 0.
    #[pyo3(signature = (path, s, x, xp, xpp, pieces, tau_max, *, qd_max = None, qdd_max = None, tau_rate_max = None, jerk_max = None, model = None, margins = None))]
    fn time_optimal_smooth<'py>(
        &self,
        py: Python<'py>,
        path: PyRef<'py, PyPath>,
        s: ArrayIn<'py>,
        x: ArrayIn<'py>,
        xp: ArrayIn<'py>,
        xpp: ArrayIn<'py>,
        pieces: Vec<usize>,
        tau_max: Bound<'py, PyAny>,
        qd_max: Option<Bound<'py, PyAny>>,
        qdd_max: Option<Bound<'py, PyAny>>,
        tau_rate_max: Option<Bound<'py, PyAny>>,
        jerk_max: Option<Bound<'py, PyAny>>,
        model: Option<Bound<'py, PyAny>>,
        margins: Option<(f64, f64, f64)>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let smooth = [tau_rate_max.as_ref(), jerk_max.as_ref()];
        let mut p = planner(py, self, &tau_max, qd_max.as_ref(), qdd_max.as_ref(), smooth, model.as_ref(), margins)?;
        let grid = PathIn::new(&s, &x, &xp, &xpp, pieces, None)?;
        let n = grid.s.len();
        let route = &path.inner;
        let plan = py.detach(|| p.plan_smooth(route, &grid.path())).map_err(core_err(py))?;
        let mut out = profile(py, &p, n, plan.law.duration())?;
        out.push(plan.law.window().into_pyobject(py)?.into_any());
        out.push(plan.optimum.into_pyobject(py)?.into_any());
        PyTuple::new(py, out)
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
        let p = planner(py, self, &tau_max, qd_max.as_ref(), qdd_max.as_ref(), [None, None], model.as_ref(), margins)?;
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

/// TimeLaw(s, pieces, t, sd, sdd, window, duration): the time law s(t) of a plan
/// (`asymbot::plan::TimeLaw`): on each stroke's grid points s (N,) (`pieces` points a
/// stroke) the bang-bang plan's time t, ṡ and s̈ (N,) (s̈ constant on each interval),
/// averaged over `window` s for a smooth plan (0: none), of total time `duration` (s).
#[pyclass(name = "TimeLaw", module = "asymbot_rs", frozen)]
pub(crate) struct PyTimeLaw {
    inner: TimeLaw,
}

/// The (N,) values of an argument.
fn line(name: &str, a: &ArrayIn<'_>, n: usize) -> PyResult<Vec<f64>> {
    match a.shape() {
        [m] if *m == n => Ok(a.values().into_owned()),
        shape => Err(PyValueError::new_err(format!("{name} must have shape ({n},), got {shape:?}"))),
    }
}

#[pymethods]
impl PyTimeLaw {
    #[new]
    #[pyo3(signature = (s, pieces, t, sd, sdd, window, duration))]
    fn new(
        s: ArrayIn<'_>,
        pieces: Vec<usize>,
        t: ArrayIn<'_>,
        sd: ArrayIn<'_>,
        sdd: ArrayIn<'_>,
        window: f64,
        duration: f64,
    ) -> PyResult<Self> {
        let n = s.shape().first().copied().unwrap_or(0);
        let [s, t, sd, sdd] = [("s", &s), ("t", &t), ("sd", &sd), ("sdd", &sdd)].map(|(name, a)| line(name, a, n));
        let (s, t, sd, sdd) = (s?, t?, sd?, sdd?);
        if pieces.iter().sum::<usize>() != n || pieces.iter().any(|p| *p < 2) {
            return Err(PyValueError::new_err(format!(
                "pieces must add up to {n} grid points, each >= 2, got {pieces:?}"
            )));
        }
        Ok(PyTimeLaw { inner: TimeLaw::new(&s, &pieces, [&t, &sd, &sdd], window, duration) })
    }

    /// The total time (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// The time of each stroke, its window included (s).
    #[getter]
    fn stroke_durations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.inner.stroke_durations())
    }

    /// at(t) -> (stroke, s, sd, sdd) at the times t (N,) (clipped to [0, duration]).
    fn at<'py>(&self, py: Python<'py>, t: ArrayIn<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let n = t.shape().first().copied().unwrap_or(0);
        let t = line("t", &t, n)?;
        let (mut k, mut out) = (Vec::with_capacity(n), [0, 1, 2].map(|_| Vec::with_capacity(n)));
        for &ti in &t {
            let (stroke, v) = self.inner.at(ti);
            k.push(stroke as i64);
            for (o, v) in out.iter_mut().zip(v) {
                o.push(v);
            }
        }
        let [s, sd, sdd] = out.map(|v| PyArray1::from_vec(py, v).into_any());
        PyTuple::new(py, [PyArray1::from_vec(py, k).into_any(), s, sd, sdd])
    }

    /// sample_times(dt) -> t: every dt s from 0, plus the final instant.
    fn sample_times<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(py, self.inner.sample_times(dt).map_err(core_err(py))?))
    }

    /// states(mech, path, t, model="distributed") -> (q, qd, qdd, x, tau), each (N, 3): the
    /// plan at the times t (N,) along the `asymbot_rs.Path` it was planned on, q from the
    /// inverse kinematics of x(s(t)), q̇, q̈ from ẋ = x′ṡ, ẍ = x′s̈ + x″ṡ² and τ by the mass
    /// `model`; in one call.
    #[pyo3(signature = (mech, path, t, model = None))]
    fn states<'py>(
        &self,
        py: Python<'py>,
        mech: PyRef<'py, PyMechanism>,
        path: PyRef<'py, PyPath>,
        t: ArrayIn<'py>,
        model: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = t.shape().first().copied().unwrap_or(0);
        let t = line("t", &t, n)?;
        let (m, model, route) = (mech.inner, parse_model(model.as_ref(), Model::Distributed)?, &path.inner);
        let st = py.detach(|| self.inner.states(&m, model, route, &t)).map_err(core_err(py))?;
        PyTuple::new(py, [&st.q, &st.qd, &st.qdd, &st.x, &st.tau].map(|v| filled(py, Some(n), &[3], v).into_any()))
    }
}
