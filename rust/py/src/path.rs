//! `asymbot_rs.Path`: the task-space paths of `asymbot::plan::path` (the Adept cycle,
//! polylines with corner blends), their grid for the planner and their values at any s.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::convert::{core_err, filled, rows, run, vec3, ArrayIn, Real};
use super::mechanism::PyMechanism;
use super::plan::margin_limits;
use super::ParameterError;
use asymbot::nalgebra::Vector3;
use asymbot::plan::path::{self, Axis, Path, Piece, Stroke, BLEND_SHARE, CHECK_SPACING};
use asymbot::BatchError;

/// Path(points, radius=0.0): a path of strokes, each run from rest to rest: straight segments
/// joined by quintic corner blends, continuous in x, x′ and x″ (see `asymbot.paths`, whose
/// grid it gives). s runs over [0, length], stroke k over [starts[k], starts[k] +
/// stroke_lengths[k]]. Built as the polyline through `points` or by `Path.adept_cycle`.
#[pyclass(name = "Path", module = "asymbot_rs", frozen)]
pub(crate) struct PyPath {
    pub(crate) inner: Path,
}

/// The (K, 3) rows of an array argument, as points.
fn points(name: &str, a: &ArrayIn<'_>) -> PyResult<Vec<Vector3<f64>>> {
    let r = rows(name, a)?;
    if r.batch.is_none() {
        return Err(PyValueError::new_err(format!("{name} must have shape (K, 3), got (3,)")));
    }
    Ok(r.data.chunks_exact(3).map(Vector3::from_column_slice).collect())
}

#[pymethods]
impl PyPath {
    /// adept_cycle(at=(-0.1525, 0, 0.32), axis="x1", height=0.025, length=0.305,
    /// radius=0.01) -> Path: the Adept cycle from `at` (m), `height` up (−x3), `length` along
    /// +axis ("x1" or "x2"), `height` down and back, two strokes with corner blends of
    /// `radius` (m; 0 stops at the corners). Not checked against a mechanism (`check` does).
    #[staticmethod]
    #[pyo3(signature = (at = None, axis = "x1", height = Real(0.025), length = Real(0.305), radius = Real(0.01)), text_signature = "(at=(-0.1525, 0.0, 0.32), axis='x1', height=0.025, length=0.305, radius=0.01)")]
    fn adept_cycle(
        py: Python<'_>,
        at: Option<ArrayIn<'_>>,
        axis: &str,
        height: Real,
        length: Real,
        radius: Real,
    ) -> PyResult<Self> {
        let at = match at {
            Some(a) => vec3("at", &a)?,
            None => Vector3::new(-0.1525, 0.0, 0.32),
        };
        let axis = match axis {
            "x1" => Axis::X1,
            "x2" => Axis::X2,
            _ => return Err(ParameterError::new_err(format!("axis must be 'x1' or 'x2', got {axis:?}"))),
        };
        let inner = py.detach(|| path::adept_cycle(at, axis, height.0, length.0, radius.0)).map_err(core_err(py))?;
        Ok(PyPath { inner })
    }

    /// Path(points, radius=0.0): the polyline through `points` (K, 3), one stroke with corner
    /// blends of `radius` (m), or with radius 0 one stroke per segment (a stop at each corner).
    #[new]
    #[pyo3(signature = (points, radius = Real(0.0)), text_signature = "(points, radius=0.0)")]
    fn new(py: Python<'_>, points: ArrayIn<'_>, radius: Real) -> PyResult<Self> {
        let p = self::points("points", &points)?;
        let inner = py.detach(|| path::polyline(&p, radius.0)).map_err(core_err(py))?;
        Ok(PyPath { inner })
    }

    /// _from_pieces(strokes) -> Path: the path of the strokes of a Python `asymbot.paths.Path`,
    /// each (points (K, 3), radius, pieces), a piece (s0, s1, control): a segment's control
    /// (2, 3) its start and unit direction, a blend's (6, 3) its Bézier points B0…B5; the
    /// same path, whose values are Python's to the last bit.
    #[staticmethod]
    #[allow(clippy::type_complexity)] // the nesting of the Python call
    fn _from_pieces(py: Python<'_>, strokes: Vec<(ArrayIn<'_>, f64, Vec<(f64, f64, ArrayIn<'_>)>)>) -> PyResult<Self> {
        let mut out = Vec::with_capacity(strokes.len());
        for (pts, radius, pieces) in &strokes {
            let mut made = Vec::with_capacity(pieces.len());
            for &(s0, s1, ref control) in pieces {
                let c = self::points("control", control)?;
                made.push(match c.as_slice() {
                    [start, dir] => Piece::Segment { s0, s1, start: *start, dir: *dir },
                    [b0, b1, b2, b3, b4, b5] => Piece::Blend { s0, s1, control: [*b0, *b1, *b2, *b3, *b4, *b5] },
                    _ => {
                        return Err(PyValueError::new_err(format!(
                            "control must have shape (2, 3) or (6, 3), got ({}, 3)",
                            c.len()
                        )))
                    }
                });
            }
            out.push(Stroke::from_pieces(&self::points("points", pts)?, *radius, made).map_err(core_err(py))?);
        }
        Ok(PyPath { inner: Path::new(out).map_err(core_err(py))? })
    }

    /// The range of s (m).
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// Where each stroke starts on s (m).
    #[getter]
    fn starts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.inner.starts())
    }

    /// The range of s of each stroke (m).
    #[getter]
    fn stroke_lengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.inner.strokes().iter().map(|s| s.length()))
    }

    /// The corner radius of each stroke (m; 0 for a straight one).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.inner.strokes().iter().map(|s| s.radius()))
    }

    /// The waypoints of each stroke, (K, 3) arrays (m).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let arrays = self.inner.strokes().iter().map(|s| {
            let flat: Vec<f64> = s.points().iter().flat_map(|p| p.iter().copied()).collect();
            filled(py, Some(s.points().len()), &[3], &flat).into_any()
        });
        PyTuple::new(py, arrays)
    }

    /// The (s0, s1) of each corner blend of each stroke, on the stroke's s (m).
    #[getter]
    fn blends<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let per_stroke = self
            .inner
            .strokes()
            .iter()
            .map(|s| PyTuple::new(py, s.blends().collect::<Vec<_>>()))
            .collect::<PyResult<Vec<_>>>()?;
        PyTuple::new(py, per_stroke)
    }

    /// The geometric length ∫|x′| ds (m).
    fn arc_length(&self) -> f64 {
        self.inner.arc_length()
    }

    /// translated(offset) -> Path: the same path moved by `offset` (3,) (m).
    fn translated(&self, offset: ArrayIn<'_>) -> PyResult<Self> {
        Ok(PyPath { inner: self.inner.translated(&vec3("offset", &offset)?) })
    }

    /// evaluate(s, stroke=None) -> (x, xp, xpp): x(s), x′(s), x″(s) at `s` (a number: (3,)
    /// each; (N,): (N, 3) each), each s clipped to its stroke's range; `stroke` (an int, or
    /// (N,) ints) says which stroke each s belongs to (None: where two strokes meet, the
    /// later one).
    #[pyo3(signature = (s, stroke = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        s: ArrayIn<'py>,
        stroke: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let batch = match s.shape() {
            [] => None,
            [n] => Some(*n),
            shape => {
                return Err(PyValueError::new_err(format!("s must be a number or have shape (N,), got {shape:?}")))
            }
        };
        let s = s.values();
        let n = s.len();
        let strokes: Vec<usize> = match stroke.filter(|k| !k.is_none()) {
            None => s.iter().map(|&s| self.inner.stroke_at(s)).collect(),
            Some(k) => match k.extract::<usize>() {
                Ok(k) => vec![k; n],
                Err(_) => k.extract::<Vec<usize>>().map_err(|_| {
                    PyValueError::new_err("stroke must be None, a stroke index or one per s (non-negative ints)")
                })?,
            },
        };
        if strokes.len() != n {
            return Err(PyValueError::new_err(format!(
                "stroke must hold one index per s ({n}), got {}",
                strokes.len()
            )));
        }
        let mut out = [vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]];
        run(py, batch, || {
            for (i, (&s, &k)) in s.iter().zip(&strokes).enumerate() {
                let p = self.inner.evaluate(s, k).map_err(|error| BatchError { index: i, input: None, error })?;
                for (o, v) in out.iter_mut().zip([p.x, p.xp, p.xpp]) {
                    o[3 * i..3 * i + 3].copy_from_slice(v.as_slice());
                }
            }
            Ok(())
        })?;
        PyTuple::new(py, out.iter().map(|v| filled(py, batch, &[3], v)))
    }

    /// grid(n, blend_share=0.5) -> (s, stroke, x, xp, xpp, pieces): `n` grid points for the
    /// planner, evenly spaced within each segment and each blend, the blends getting
    /// `blend_share` of the intervals; s (n,), the stroke of each point (n,), x, x′, x″
    /// (n, 3) and the points of each stroke (a tuple).
    #[pyo3(signature = (n, blend_share = Real(BLEND_SHARE)), text_signature = "(self, /, n, blend_share=0.5)")]
    fn grid<'py>(&self, py: Python<'py>, n: usize, blend_share: Real) -> PyResult<Bound<'py, PyTuple>> {
        let g = py.detach(|| self.inner.grid(n, blend_share.0)).map_err(core_err(py))?;
        let stroke: Vec<i64> = g.stroke().iter().map(|&k| k as i64).collect();
        PyTuple::new(
            py,
            [
                PyArray1::from_slice(py, g.s()).into_any(),
                PyArray1::from_slice(py, &stroke).into_any(),
                filled(py, Some(n), &[3], g.x()).into_any(),
                filled(py, Some(n), &[3], g.xp()).into_any(),
                filled(py, Some(n), &[3], g.xpp()).into_any(),
                PyTuple::new(py, g.pieces())?.into_any(),
            ],
        )
    }

    /// check_grid(n, blend_share=0.5): raise ParameterError if the grid of `grid(n,
    /// blend_share)` gives a corner blend fewer than 48 intervals, naming the blend and the
    /// smallest grid that would do.
    #[pyo3(signature = (n, blend_share = Real(BLEND_SHARE)), text_signature = "(self, /, n, blend_share=0.5)")]
    fn check_grid(&self, py: Python<'_>, n: usize, blend_share: Real) -> PyResult<()> {
        py.detach(|| self.inner.grid(n, blend_share.0).and_then(|g| self.inner.check_grid(&g))).map_err(core_err(py))
    }

    /// check(mech, margins=None, spacing=2.5e-4): the path sampled every
    /// `spacing` m of s (`asymbot::plan::path::Path::check`); raises WorkspaceError where a
    /// sample leaves the working mode of `mech`, else SingularityError where one comes
    /// closer to a singularity than `margins` (None: `DEFAULT_MARGINS`; det Jx/a2², |J_q22|, |J_q33|/(a1 a2), sin
    /// θ_H), naming the first such sample (`index`), its s and x.
    #[pyo3(signature = (mech, margins = None, spacing = Real(CHECK_SPACING)), text_signature = "(self, /, mech, margins=None, spacing=0.00025)")]
    fn check(
        &self,
        py: Python<'_>,
        mech: PyRef<'_, PyMechanism>,
        margins: Option<(f64, f64, f64)>,
        spacing: Real,
    ) -> PyResult<()> {
        let (m, limits) = (mech.inner, margin_limits(py, margins)?);
        py.detach(|| self.inner.check(&m, &limits, spacing.0)).map_err(core_err(py))
    }

    fn __repr__(&self) -> String {
        let radii: Vec<String> = self.inner.strokes().iter().map(|s| format!("{}", s.radius())).collect();
        format!(
            "Path(strokes={}, length={}, radii=({}))",
            self.inner.strokes().len(),
            self.inner.length(),
            radii.join(", ")
        )
    }
}
