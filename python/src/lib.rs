//! Python bindings of gough (the `gough._gough` extension module, re-exported by `gough`).
//!
//! Everything certified is computed by `gough_robot::Model`; this crate only converts
//! arguments and results. Long pavings run on a worker thread while the calling thread
//! waits without the GIL and checks for signals, so Ctrl-C stops them.

use gough_core::{IntervalBox, Order, Sink, Status};
use gough_robot::{
    parse_region, DetMethod, Model, ModelError, MsfsOptions, MsfsReport, MsfsResult, Orientation,
    OrientationSet, PaperOptions, PavedBox, Paving, PavingOptions, PavingTarget, Robot, SetMode,
    WorkspaceMethod,
};
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use pyo3::IntoPyObjectExt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Class code of inner boxes in `Paving.classes`.
const INNER: u8 = 0;
/// Class code of outer boxes.
const OUTER: u8 = 1;
/// Class code of boundary boxes.
const BOUNDARY: u8 = 2;
/// Class code of pending boxes.
const PENDING: u8 = 3;

fn class_code(s: Status) -> u8 {
    match s {
        Status::Inner => INNER,
        Status::Outer => OUTER,
        Status::Boundary => BOUNDARY,
        Status::Pending => PENDING,
    }
}

/// An error's message followed by its causes, skipping causes it already quotes (as the CLI
/// prints them).
fn chain_message(e: &(dyn std::error::Error + 'static)) -> String {
    let mut msg = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let t = c.to_string();
        if !msg.contains(&t) {
            msg.push_str(": ");
            msg.push_str(&t);
        }
        src = c.source();
    }
    msg
}

fn value_error(e: &(dyn std::error::Error + 'static)) -> PyErr {
    PyValueError::new_err(chain_message(e))
}

fn model_error(e: ModelError) -> PyErr {
    match &e {
        ModelError::Msfs(gough_robot::msfs::MsfsError::Pave(_)) => {
            PyRuntimeError::new_err(chain_message(&e))
        }
        _ => value_error(&e),
    }
}

// ---------------------------------------------------------------------------------------------
// Robot

/// A validated six-leg Gough–Stewart robot.
///
/// Build it with ``Robot.table4()`` (the paper's Table IV robot), ``Robot.from_file(path)`` or
/// ``Robot.from_toml(text)`` (the robot file format of the CLI). Invalid descriptions raise
/// ``ValueError`` with the CLI's message.
#[pyclass(module = "gough", name = "Robot", frozen)]
#[derive(Clone)]
struct PyRobot {
    inner: Robot,
}

#[pymethods]
impl PyRobot {
    /// The embedded Table IV robot of the paper (``robots/table4.toml``).
    #[staticmethod]
    fn table4() -> Self {
        Self {
            inner: Robot::table4(),
        }
    }

    /// Reads and validates a robot file (TOML).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Robot::from_file(&path)
            .map(|inner| Self { inner })
            .map_err(|e| value_error(&e))
    }

    /// Parses and validates robot TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Robot::from_toml_str(text)
            .map(|inner| Self { inner })
            .map_err(|e| value_error(&e))
    }

    /// The robot's name (``"unnamed"`` when the file gives none).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The six legs, each a dict with ``base`` (a_i, fixed frame), ``platform`` (b_i, moving
    /// frame) and ``stroke`` (rho_min, rho_max), in mm.
    #[getter]
    fn legs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for l in &self.inner.legs {
            let d = PyDict::new(py);
            d.set_item("base", (l.base[0], l.base[1], l.base[2]))?;
            d.set_item("platform", (l.platform[0], l.platform[1], l.platform[2]))?;
            d.set_item("stroke", (l.stroke[0], l.stroke[1]))?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Upper bound on any MSFS radius: ``min_i (rho_max - rho_min) / 2`` (mm).
    #[getter]
    fn max_ball_bound(&self) -> f64 {
        self.inner.max_ball_bound()
    }

    /// The robot as JSON text (``{"name": ..., "legs": [...]}``, as in the result files).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .downcast::<PyRobot>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Robot(name={}, legs=6)",
            py_repr(py, &self.inner.name)?
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Orientation

/// A platform orientation: a rotation matrix Q enclosed by intervals.
///
/// Build it with ``Orientation.identity()``, ``Orientation.euler(phi, theta, psi)`` (degrees,
/// ``Q = Rz(psi)·Ry(theta)·Rx(phi)``), ``Orientation.matrix(m)`` (3x3, orthonormal within
/// 1e-9 with det +1, taken as exact) or ``Orientation.quaternion(w, x, y, z)`` (normalised in
/// interval arithmetic).
#[pyclass(module = "gough", name = "Orientation", frozen)]
#[derive(Clone)]
struct PyOrientation {
    inner: Orientation,
}

#[pymethods]
impl PyOrientation {
    /// ``Q = I``.
    #[staticmethod]
    fn identity() -> Self {
        Self {
            inner: Orientation::identity(),
        }
    }

    /// Euler angles in degrees, convention ``zyx``: ``Q = Rz(psi)·Ry(theta)·Rx(phi)``.
    #[staticmethod]
    #[pyo3(signature = (phi, theta, psi, convention = "zyx"))]
    fn euler(phi: f64, theta: f64, psi: f64, convention: &str) -> PyResult<Self> {
        let r = if convention == "zyx" {
            Orientation::from_euler_deg(phi, theta, psi)
        } else {
            Orientation::parse_euler("0,0,0", convention)
        };
        r.map(|inner| Self { inner }).map_err(|e| value_error(&e))
    }

    /// A row-major rotation matrix: a 3x3 nested list or numpy array (or 9 numbers).
    #[staticmethod]
    fn matrix(m: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (v, shape) = numbers(m, "rotation matrix")?;
        if !matches!(shape.as_slice(), [3, 3] | [9]) {
            return Err(PyValueError::new_err(format!(
                "rotation matrix must be 3x3, got shape {shape:?}"
            )));
        }
        let v: [f64; 9] = v
            .try_into()
            .map_err(|_| PyValueError::new_err("rotation matrix must have nine entries"))?;
        Orientation::from_matrix(v)
            .map(|inner| Self { inner })
            .map_err(|e| value_error(&e))
    }

    /// A quaternion ``w + xi + yj + zk`` (normalised here).
    #[staticmethod]
    fn quaternion(w: f64, x: f64, y: f64, z: f64) -> PyResult<Self> {
        Orientation::from_quaternion(w, x, y, z)
            .map(|inner| Self { inner })
            .map_err(|e| value_error(&e))
    }

    /// How the orientation was given, e.g. ``euler zyx (phi=10, theta=5, psi=0) deg``.
    #[getter]
    fn label(&self) -> String {
        self.inner.label.clone()
    }

    /// The midpoint rotation matrix, numpy (3, 3) float64.
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.inner.mid().iter().flatten().copied().collect();
        readonly(PyArray1::from_vec(py, v).reshape([3, 3])?.into_any())
    }

    /// The interval enclosure of Q: numpy (3, 3, 2) float64, ``[..., 0]`` lower and
    /// ``[..., 1]`` upper bounds.
    #[getter]
    fn enclosure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self
            .inner
            .q
            .iter()
            .flatten()
            .flat_map(|e| [e.inf() + 0.0, e.sup() + 0.0])
            .collect();
        readonly(PyArray1::from_vec(py, v).reshape([3, 3, 2])?.into_any())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("Orientation({})", py_repr(py, &self.inner.label)?))
    }
}

/// A set of platform orientations (angles in degrees).
///
/// ``OrientationSet.euler_range((phi0, phi1), (theta0, theta1), (psi0, psi1))``: every
/// ``Q = Rz(psi)·Ry(theta)·Rx(phi)`` with the angles in their ranges (``(a, a)`` is one
/// angle). ``OrientationSet.tilt_torsion(alpha, torsion=(t0, t1))``: every
/// ``Rz(a)·Ry(t)·Rz(s − a)``, azimuth ``a`` in [0, 360), tilt ``t`` in [0, alpha], torsion
/// ``s`` in [t0, t1]. Pass it as ``orientation_set=`` to ``gough.workspace`` (with ``mode``
/// ``"total"`` or ``"inclusive"``), ``gough.singularity`` and ``gough.msfs``.
#[pyclass(module = "gough", name = "OrientationSet", frozen)]
#[derive(Clone)]
struct PyOrientationSet {
    inner: OrientationSet,
}

#[pymethods]
impl PyOrientationSet {
    /// Euler ranges in degrees, each ``(lo, hi)`` with lo ≤ hi, finite, at most 360° wide.
    #[staticmethod]
    fn euler_range(phi: (f64, f64), theta: (f64, f64), psi: (f64, f64)) -> PyResult<Self> {
        OrientationSet::euler_range([phi.0, phi.1], [theta.0, theta.1], [psi.0, psi.1])
            .map(|inner| Self { inner })
            .map_err(|e| value_error(&e))
    }

    /// Every tilt up to ``alpha`` degrees in every direction, torsion in ``torsion``.
    #[staticmethod]
    #[pyo3(signature = (alpha, torsion = (0.0, 0.0)))]
    fn tilt_torsion(alpha: f64, torsion: (f64, f64)) -> PyResult<Self> {
        OrientationSet::tilt_torsion(alpha, [torsion.0, torsion.1])
            .map(|inner| Self { inner })
            .map_err(|e| value_error(&e))
    }

    /// ``"euler-range"`` or ``"tilt-torsion"``.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// E.g. ``euler-range zyx (phi=-5:5, theta=-5:5, psi=0:0) deg``.
    #[getter]
    fn label(&self) -> String {
        self.inner.label()
    }

    /// The set holds one rotation only.
    #[getter]
    fn is_degenerate(&self) -> bool {
        self.inner.is_degenerate()
    }

    /// The JSON form of the CLI's ``orientation_set`` key, as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let j = serde_json::to_string(&self.inner)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (j,))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .downcast::<Self>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "OrientationSet({})",
            py_repr(py, self.inner.label())?
        ))
    }
}

/// Python's `repr` of a value.
fn py_repr<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> PyResult<String> {
    Ok(v.into_bound_py_any(py)?.repr()?.to_cow()?.into_owned())
}

/// Numbers of an array-like (list, tuple, numpy array) as a flat vector and a shape.
fn numbers(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let a: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|_| PyValueError::new_err(format!("{what} must be an array of numbers")))?;
    let view = a.as_array();
    Ok((view.iter().copied().collect(), view.shape().to_vec()))
}

/// Marks a numpy array read-only (results are not to be edited in place).
fn readonly(a: Bound<'_, PyAny>) -> PyResult<Bound<'_, PyAny>> {
    let kw = PyDict::new(a.py());
    kw.set_item("write", false)?;
    a.call_method("setflags", (), Some(&kw))?;
    Ok(a)
}

// ---------------------------------------------------------------------------------------------
// Argument conversion

/// A region or guess box: `None`, a CLI string `x0:x1,y0:y1,z0:z1`, or three `(lo, hi)` pairs
/// (a (3, 2) array or six numbers). Checked by the library's parser, so the messages are the
/// CLI's.
fn region_arg(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<IntervalBox>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let text = if let Ok(s) = obj.downcast::<PyString>() {
        s.to_cow()?.into_owned()
    } else {
        let msg = || {
            PyValueError::new_err(format!(
                "{what} must be three (lo, hi) pairs [(x0, x1), (y0, y1), (z0, z1)] in mm"
            ))
        };
        let (v, shape) = numbers(obj, what).map_err(|_| msg())?;
        if !matches!(shape.as_slice(), [3, 2] | [6]) {
            return Err(msg());
        }
        // Rust prints f64 as the shortest round-trip decimal: parsing gives the same numbers.
        format!("{}:{},{}:{},{}:{}", v[0], v[1], v[2], v[3], v[4], v[5])
    };
    parse_region(&text).map(Some).map_err(|e| {
        let m = chain_message(&e);
        // `region ...` messages name what they are about; a guess says so as the CLI does.
        PyValueError::new_err(if what == "region" {
            m
        } else {
            format!("{what}: {m}")
        })
    })
}

fn robot_arg(robot: Option<&Bound<'_, PyRobot>>) -> Robot {
    robot.map_or_else(Robot::table4, |r| r.get().inner.clone())
}

fn orientation_arg(o: Option<&Bound<'_, PyOrientation>>) -> Orientation {
    o.map_or_else(Orientation::identity, |o| o.get().inner.clone())
}

fn model_arg(
    robot: Option<&Bound<'_, PyRobot>>,
    orientation: Option<&Bound<'_, PyOrientation>>,
    region: Option<&Bound<'_, PyAny>>,
) -> PyResult<Model> {
    let region = region_arg(region, "region")?;
    Model::new(robot_arg(robot), orientation_arg(orientation), region).map_err(model_error)
}

/// The model of one orientation, or of an orientation set with its workspace `mode`
/// (`None`: total; refused without a set, as the CLI's `--mode`).
fn set_model_arg(
    robot: Option<&Bound<'_, PyRobot>>,
    orientation: Option<&Bound<'_, PyOrientation>>,
    orientation_set: Option<&Bound<'_, PyOrientationSet>>,
    mode: Option<&str>,
    region: Option<&Bound<'_, PyAny>>,
) -> PyResult<Model> {
    let mode = mode
        .map(|m| {
            SetMode::parse(m).ok_or_else(|| {
                PyValueError::new_err(format!("unknown mode {m:?} (total | inclusive)"))
            })
        })
        .transpose()?;
    let Some(set) = orientation_set else {
        if mode.is_some() {
            return Err(PyValueError::new_err(
                "mode applies to an orientation set: give orientation_set",
            ));
        }
        return model_arg(robot, orientation, region);
    };
    if orientation.is_some() {
        return Err(PyValueError::new_err(
            "give either orientation or orientation_set, not both",
        ));
    }
    let region = region_arg(region, "region")?;
    Model::with_orientation_set(
        robot_arg(robot),
        set.get().inner,
        mode.unwrap_or(SetMode::Total),
        region,
    )
    .map_err(model_error)
}

fn order_arg(order: &str) -> PyResult<Order> {
    match order {
        "bfs" => Ok(Order::BreadthFirst),
        "dfs" => Ok(Order::DepthFirst),
        _ => Err(PyValueError::new_err(format!(
            "unknown order {order:?} (bfs | dfs)"
        ))),
    }
}

fn count_arg(name: &str, v: i64) -> PyResult<u64> {
    u64::try_from(v).map_err(|_| {
        PyValueError::new_err(format!("{name} must be a non-negative integer, got {v}"))
    })
}

fn threads_arg(v: i64) -> PyResult<usize> {
    usize::try_from(v).map_err(|_| {
        PyValueError::new_err(format!(
            "threads must be a non-negative integer (0 = all cores), got {v}"
        ))
    })
}

fn det_method_arg(s: &str, what: &str) -> PyResult<DetMethod> {
    DetMethod::parse(s).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown {what} {s:?} (bernstein | centered | natural | paper)"
        ))
    })
}

fn time_limit_arg(t: Option<f64>) -> PyResult<Option<Duration>> {
    match t {
        None => Ok(None),
        Some(t) if !(t.is_finite() && t > 0.0) => Err(PyValueError::new_err(format!(
            "time_limit must be a positive number of seconds, got {t}"
        ))),
        Some(t) => Ok(Some(
            Duration::try_from_secs_f64(t).unwrap_or(Duration::MAX),
        )),
    }
}

// ---------------------------------------------------------------------------------------------
// Running with Ctrl-C

/// Asks the paver to stop once `flag` is set (checked between chunks of boxes).
struct StopOn<'a>(&'a AtomicBool);
impl Sink for StopOn<'_> {
    fn push(&mut self, _b: &IntervalBox, _s: Status, _d: u32) {}
    fn stop(&mut self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

fn panic_error(p: Box<dyn std::any::Any + Send>) -> PyErr {
    let msg = p
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    PyRuntimeError::new_err(format!("internal error in gough: {msg}"))
}

/// Runs `f` on a worker thread. The caller waits without the GIL and checks for signals every
/// 50 ms; on a signal's exception (e.g. `KeyboardInterrupt`) it sets `stop`, waits for the
/// worker (which `stop` makes finish soon when `interruptible`) and raises it. A panic of the
/// worker becomes a `RuntimeError`.
fn run_worker<T, F>(py: Python<'_>, stop: &AtomicBool, interruptible: bool, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    let caller = std::thread::current();
    std::thread::scope(|s| {
        let handle = s.spawn(move || {
            // Wakes the caller whatever happens, panic included.
            struct Wake(std::thread::Thread);
            impl Drop for Wake {
                fn drop(&mut self) {
                    self.0.unpark();
                }
            }
            let _wake = Wake(caller);
            f()
        });
        let mut raised: Option<PyErr> = None;
        while !handle.is_finished() {
            py.allow_threads(|| std::thread::park_timeout(Duration::from_millis(50)));
            if raised.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    raised = Some(e);
                    if interruptible {
                        break;
                    }
                }
            }
        }
        let joined = py.allow_threads(move || handle.join());
        if let Some(e) = raised {
            return Err(e);
        }
        joined.map_err(panic_error)
    })
}

// ---------------------------------------------------------------------------------------------
// Pavings

/// A paving (from ``gough.workspace`` or ``gough.singularity``): boxes with their classes and
/// the run's summary.
///
/// ``boxes`` is a read-only numpy (N, 6) float64 array of ``[x0, x1, y0, y1, z0, z1]`` (mm),
/// ``classes`` a (N,) uint8 array of class codes (``gough.INNER`` 0, ``gough.OUTER`` 1,
/// ``gough.BOUNDARY`` 2, ``gough.PENDING`` 3), ``depths`` a (N,) uint32 array of bisection
/// depths, in the paver's deterministic order. Outer boxes are kept only with
/// ``include_outer=True`` (as the CLI's ``--include-outer``).
#[pyclass(module = "gough", name = "Paving", frozen)]
struct PyPaving {
    paving: Paving,
    robot: Robot,
    orientation: Orientation,
    boxes: Py<PyAny>,
    classes: Py<PyAny>,
    depths: Py<PyAny>,
}

impl PyPaving {
    fn new(py: Python<'_>, paving: Paving, model: &Model) -> PyResult<Self> {
        let n = paving.boxes.len();
        let mut b = Vec::with_capacity(6 * n);
        let mut c = Vec::with_capacity(n);
        let mut d = Vec::with_capacity(n);
        for (bx, s, depth) in &paving.boxes {
            b.extend_from_slice(&PavedBox::new(bx, *s, *depth).bounds);
            c.push(class_code(*s));
            d.push(*depth);
        }
        let boxes = readonly(PyArray1::from_vec(py, b).reshape([n, 6])?.into_any())?.unbind();
        let classes = readonly(PyArray1::from_vec(py, c).into_any())?.unbind();
        let depths = readonly(PyArray1::from_vec(py, d).into_any())?.unbind();
        Ok(Self {
            paving,
            robot: model.robot().clone(),
            orientation: model.orientation().clone(),
            boxes,
            classes,
            depths,
        })
    }
}

#[pymethods]
impl PyPaving {
    /// numpy (N, 6) float64: ``[x0, x1, y0, y1, z0, z1]`` of each box (mm).
    #[getter]
    fn boxes(&self, py: Python<'_>) -> Py<PyAny> {
        self.boxes.clone_ref(py)
    }
    /// numpy (N,) uint8: class code of each box (see ``gough.CLASS_NAMES``).
    #[getter]
    fn classes(&self, py: Python<'_>) -> Py<PyAny> {
        self.classes.clone_ref(py)
    }
    /// numpy (N,) uint32: bisection depth of each box.
    #[getter]
    fn depths(&self, py: Python<'_>) -> Py<PyAny> {
        self.depths.clone_ref(py)
    }
    /// ``(vol(inner), vol(inner ∪ boundary ∪ pending))`` in mm³: a certified bracket of the
    /// volume of the set within the region.
    #[getter]
    fn volume(&self) -> (f64, f64) {
        let v = self.paving.report.volume;
        (v.inner, v.inner_plus_boundary)
    }
    /// Box counts by class name (outer boxes are counted even when not kept).
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.paving.report.counts;
        let d = PyDict::new(py);
        d.set_item("inner", c.inner)?;
        d.set_item("outer", c.outer)?;
        d.set_item("boundary", c.boundary)?;
        d.set_item("pending", c.pending)?;
        Ok(d)
    }
    /// ``"workspace"`` or ``"singularity"``.
    #[getter]
    fn command(&self) -> String {
        self.paving.report.command.clone()
    }
    /// The enclosure method (``contract``, ``plain``, ``bernstein``, ...).
    #[getter]
    fn method(&self) -> String {
        self.paving.report.method.clone()
    }
    /// ``"bfs"`` or ``"dfs"``.
    #[getter]
    fn order(&self) -> &'static str {
        self.paving.report.order.name()
    }
    /// The stop width (mm).
    #[getter]
    fn eps(&self) -> f64 {
        self.paving.report.eps
    }
    /// The paved region ``((x0, x1), (y0, y1), (z0, z1))`` (mm).
    #[getter]
    fn region(&self) -> RegionTuple {
        region_tuple(&self.paving.report.region)
    }
    /// Whether the region is the default one.
    #[getter]
    fn region_is_default(&self) -> bool {
        self.paving.report.region_is_default
    }
    /// Which default region was used: ``"upper component"``, or ``"whole workspace"`` when
    /// the upper component is empty; ``None`` for a given region.
    #[getter]
    fn region_default(&self) -> Option<&'static str> {
        self.paving
            .report
            .region_default
            .map(gough_robot::RegionDefault::name)
    }
    /// No box is pending (no budget ran out).
    #[getter]
    fn converged(&self) -> bool {
        self.paving.report.converged
    }
    /// Why the paving is degenerate (e.g. det J vanishes identically at this orientation:
    /// the region is then one boundary box), else ``None``.
    #[getter]
    fn note(&self) -> Option<String> {
        self.paving.report.note.clone()
    }
    /// Boxes separated.
    #[getter]
    fn processed(&self) -> u64 {
        self.paving.report.processed
    }
    /// Worker threads that ran.
    #[getter]
    fn threads(&self) -> usize {
        self.paving.report.threads
    }
    /// Wall time of the paving (s).
    #[getter]
    fn elapsed_s(&self) -> f64 {
        self.paving.report.elapsed_s
    }
    /// The robot.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot {
            inner: self.robot.clone(),
        }
    }
    /// The orientation.
    #[getter]
    fn orientation(&self) -> PyOrientation {
        PyOrientation {
            inner: self.orientation.clone(),
        }
    }

    /// The orientation set (``None`` for one orientation).
    #[getter]
    fn orientation_set(&self) -> Option<PyOrientationSet> {
        self.paving
            .report
            .orientation_set
            .map(|inner| PyOrientationSet { inner })
    }
    /// ``"total"`` or ``"inclusive"`` for a workspace over a set, else ``None``.
    #[getter]
    fn mode(&self) -> Option<&'static str> {
        self.paving.report.mode.map(SetMode::name)
    }

    /// The JSON document the CLI writes with ``--output FILE`` (same keys, same layout).
    fn to_json(&self) -> PyResult<String> {
        let err = |e: serde_json::Error| PyRuntimeError::new_err(e.to_string());
        let mut out = String::from("{\"boxes\":[");
        for (i, (b, s, d)) in self.paving.boxes.iter().enumerate() {
            out.push_str(if i == 0 { "\n" } else { ",\n" });
            out.push_str(&serde_json::to_string(&PavedBox::new(b, *s, *d)).map_err(err)?);
        }
        let tail = serde_json::to_string(&self.paving.report).map_err(err)?;
        out.push_str("\n],\n");
        out.push_str(tail.get(1..).unwrap_or_default());
        out.push('\n');
        Ok(out)
    }

    /// ``json.loads(self.to_json())``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json()?,))
    }

    /// Draws the slice of the boxes at height ``z`` with matplotlib (needs the ``plot`` extra);
    /// see ``gough.plot_slice``. Returns the matplotlib Axes.
    #[pyo3(signature = (*args, **kwargs))]
    fn plot_slice<'py>(
        slf: &Bound<'py, Self>,
        args: &Bound<'py, PyTuple>,
        kwargs: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let f = py.import("gough._plot")?.getattr("plot_slice")?;
        let mut all: Vec<Bound<'py, PyAny>> = vec![slf.clone().into_any()];
        all.extend(args.iter());
        f.call(PyTuple::new(py, all)?, kwargs)
    }

    fn __len__(&self) -> usize {
        self.paving.boxes.len()
    }

    fn __repr__(&self) -> String {
        let r = &self.paving.report;
        let c = r.counts;
        format!(
            "Paving({} {}, eps={}, inner={}, outer={}, boundary={}, pending={}, volume=[{:.6e}, {:.6e}] mm^3, converged={})",
            r.command,
            r.method,
            r.eps,
            c.inner,
            c.outer,
            c.boundary,
            c.pending,
            r.volume.inner,
            r.volume.inner_plus_boundary,
            if r.converged { "True" } else { "False" }
        )
    }
}

/// A region as Python sees it: `((x0, x1), (y0, y1), (z0, z1))`.
type RegionTuple = ((f64, f64), (f64, f64), (f64, f64));

fn region_tuple(r: &gough_robot::Region) -> RegionTuple {
    ((r[0][0], r[0][1]), (r[1][0], r[1][1]), (r[2][0], r[2][1]))
}

#[allow(clippy::too_many_arguments)]
fn run_paving(
    py: Python<'_>,
    target: PavingTarget,
    robot: Option<&Bound<'_, PyRobot>>,
    orientation: Option<&Bound<'_, PyOrientation>>,
    set: (Option<&Bound<'_, PyOrientationSet>>, Option<&str>),
    region: Option<&Bound<'_, PyAny>>,
    eps: f64,
    order: &str,
    max_boxes: Option<i64>,
    time_limit: Option<f64>,
    threads: i64,
    include_outer: bool,
    split_levels: Option<i64>,
) -> PyResult<PyPaving> {
    let split_levels = split_levels
        .map(|l| {
            let max = i64::from(gough_core::MAX_SPLIT_LEVELS);
            if (1..=max).contains(&l) {
                Ok(l as u32)
            } else {
                Err(PyValueError::new_err(format!(
                    "split_levels must be 1 to {max}, got {l}"
                )))
            }
        })
        .transpose()?;
    let model = set_model_arg(robot, orientation, set.0, set.1, region)?;
    let opts = PavingOptions {
        target,
        eps,
        order: order_arg(order)?,
        max_boxes: max_boxes.map(|m| count_arg("max_boxes", m)).transpose()?,
        time_limit: time_limit_arg(time_limit)?,
        threads: threads_arg(threads)?,
        max_memory: Some(gough_robot::model::default_max_memory()),
        runner: None,
        split_levels,
    };
    let stop = AtomicBool::new(false);
    let result = run_worker(py, &stop, true, || {
        model.paving(&opts, include_outer, &mut StopOn(&stop))
    })?;
    let paving = result.map_err(model_error)?;
    PyPaving::new(py, paving, &model)
}

/// Paves the constant-orientation workspace W (every leg within its stroke) over a region.
///
/// ``region``: ``None`` (the default region, a box proved to contain the upper workspace
/// component), three ``(lo, hi)`` pairs in mm, or a CLI string ``"x0:x1,y0:y1,z0:z1"``.
/// ``method``: ``"contract"`` (default) or ``"plain"`` (the paper's). ``order``: ``"bfs"`` or
/// ``"dfs"``. ``max_boxes`` (``None``: no limit) and ``time_limit`` (s) are budgets: when one
/// runs out the undecided boxes are returned as pending. ``threads``: 0 = all cores.
/// ``split_levels`` (1 to 4, ``None``: 2, or 1 for ``"plain"`` and robots with joint limits):
/// bisections of an undecided box before its pieces are separated.
/// Ctrl-C interrupts the run with ``KeyboardInterrupt``.
#[pyfunction]
#[pyo3(signature = (robot = None, orientation = None, region = None, eps = gough_robot::model::DEFAULT_EPS, threads = 0, method = "contract", order = "bfs", max_boxes = Some(gough_robot::model::DEFAULT_MAX_BOXES as i64), time_limit = None, include_outer = false, orientation_set = None, mode = None, split_levels = None))]
#[allow(clippy::too_many_arguments)]
fn workspace(
    py: Python<'_>,
    robot: Option<&Bound<'_, PyRobot>>,
    orientation: Option<&Bound<'_, PyOrientation>>,
    region: Option<&Bound<'_, PyAny>>,
    eps: f64,
    threads: i64,
    method: &str,
    order: &str,
    max_boxes: Option<i64>,
    time_limit: Option<f64>,
    include_outer: bool,
    orientation_set: Option<&Bound<'_, PyOrientationSet>>,
    mode: Option<&str>,
    split_levels: Option<i64>,
) -> PyResult<PyPaving> {
    let m = WorkspaceMethod::parse(method).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown workspace method {method:?} (contract | plain)"
        ))
    })?;
    run_paving(
        py,
        PavingTarget::Workspace(m),
        robot,
        orientation,
        (orientation_set, mode),
        region,
        eps,
        order,
        max_boxes,
        time_limit,
        threads,
        include_outer,
        split_levels,
    )
}

/// Paves the sign of det J over a region: inner boxes have det J > 0, outer boxes det J < 0,
/// boundary boxes cover the singular set det J = 0 (outer boxes are kept only with
/// ``include_outer=True``).
///
/// ``method``: ``"bernstein"`` (default), ``"centered"``, ``"natural"`` or ``"paper"`` (the
/// naive 6x6 interval determinant). The other arguments are those of ``gough.workspace``.
/// Ctrl-C interrupts the run with ``KeyboardInterrupt``.
#[pyfunction]
#[pyo3(signature = (robot = None, orientation = None, region = None, eps = gough_robot::model::DEFAULT_EPS, threads = 0, method = "bernstein", order = "bfs", max_boxes = Some(gough_robot::model::DEFAULT_MAX_BOXES as i64), time_limit = None, include_outer = false, orientation_set = None, split_levels = None))]
#[allow(clippy::too_many_arguments)]
fn singularity(
    py: Python<'_>,
    robot: Option<&Bound<'_, PyRobot>>,
    orientation: Option<&Bound<'_, PyOrientation>>,
    region: Option<&Bound<'_, PyAny>>,
    eps: f64,
    threads: i64,
    method: &str,
    order: &str,
    max_boxes: Option<i64>,
    time_limit: Option<f64>,
    include_outer: bool,
    orientation_set: Option<&Bound<'_, PyOrientationSet>>,
    split_levels: Option<i64>,
) -> PyResult<PyPaving> {
    let m = DetMethod::parse(method).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown singularity method {method:?} (bernstein | centered | natural | paper)"
        ))
    })?;
    run_paving(
        py,
        PavingTarget::Singularity(m),
        robot,
        orientation,
        (orientation_set, None),
        region,
        eps,
        order,
        max_boxes,
        time_limit,
        threads,
        include_outer,
        split_levels,
    )
}

// ---------------------------------------------------------------------------------------------
// MSFS

/// A maximal singularity-free sphere result (from ``gough.msfs``).
///
/// ``method="certified"``: ``radius`` is a proved bracket ``(lo, hi)``: the ball of radius
/// ``lo`` around ``center`` lies in the workspace and contains no singular point, and no centre
/// of the region admits a ball larger than ``hi``. ``method="paper"``: ``radius`` is
/// ``(r_f, None)``, the paper's greedy Alg. A + B + C value (no upper bound is proved).
#[pyclass(module = "gough", name = "MsfsResult", frozen)]
struct PyMsfs {
    report: MsfsReport,
}

fn point_tuple(p: [f64; 3]) -> (f64, f64, f64) {
    (p[0], p[1], p[2])
}

#[pymethods]
impl PyMsfs {
    /// ``"certified"`` or ``"paper"``.
    #[getter]
    fn method(&self) -> &'static str {
        match self.report.result {
            MsfsResult::Certified(_) => "certified",
            MsfsResult::Paper(_) => "paper",
        }
    }
    /// Some centre of the region admits a ball.
    #[getter]
    fn feasible(&self) -> bool {
        match &self.report.result {
            MsfsResult::Certified(c) => c.feasible,
            MsfsResult::Paper(p) => p.feasible,
        }
    }
    /// The ball's centre ``(x, y, z)`` (mm), ``None`` when no centre is feasible.
    #[getter]
    fn center(&self) -> Option<(f64, f64, f64)> {
        self.report.center().map(point_tuple)
    }
    /// The radius bracket ``(lo, hi)`` (mm); ``hi`` is ``None`` for the paper's method;
    /// ``None`` when no centre is feasible.
    #[getter]
    fn radius(&self) -> Option<(f64, Option<f64>)> {
        self.report.radius().map(|r| (r.lo, r.hi))
    }
    /// Certified method: a proved upper bound on the radius, also when no centre is feasible.
    #[getter]
    fn radius_upper_bound(&self) -> Option<f64> {
        match &self.report.result {
            MsfsResult::Certified(c) => c.radius_upper_bound,
            MsfsResult::Paper(_) => None,
        }
    }
    /// Why no centre is feasible (e.g. no point of the region is proved inside the
    /// workspace, or det J vanishes identically), else ``None``.
    #[getter]
    fn reason(&self) -> Option<String> {
        match &self.report.result {
            MsfsResult::Certified(c) => c.reason.clone(),
            MsfsResult::Paper(p) => p.reason.clone(),
        }
    }
    /// Finished: the bracket is within ``tol`` or no centre is feasible (the paper's method
    /// always).
    #[getter]
    fn converged(&self) -> bool {
        self.report.converged()
    }
    /// The constraints touching the ball, e.g. ``"leg 3 at rho_max"``, ``"singularity"``,
    /// ``"region z max"`` (certified method; empty for the paper's).
    #[getter]
    fn active(&self) -> Vec<String> {
        match &self.report.result {
            MsfsResult::Certified(c) => c.active.clone(),
            MsfsResult::Paper(_) => Vec::new(),
        }
    }
    /// The touching points of ``active`` (same order), ``(x, y, z)`` in mm.
    #[getter]
    fn touching_points(&self) -> Vec<(f64, f64, f64)> {
        self.report
            .touching_points()
            .iter()
            .copied()
            .map(point_tuple)
            .collect()
    }
    /// Certified method: the stop width ``tol`` of the bracket (mm); ``None`` for the paper's.
    #[getter]
    fn tol(&self) -> Option<f64> {
        match &self.report.result {
            MsfsResult::Certified(c) => Some(c.tol),
            MsfsResult::Paper(_) => None,
        }
    }
    /// Paper's method: the Alg. A stop width (mm); ``None`` for the certified method.
    #[getter]
    fn eps(&self) -> Option<f64> {
        match &self.report.result {
            MsfsResult::Certified(_) => None,
            MsfsResult::Paper(p) => Some(p.eps),
        }
    }
    /// Paper's method: whether the centre is proved inside the workspace (``None``:
    /// undecided or not applicable).
    #[getter]
    fn center_in_workspace(&self) -> Option<bool> {
        match &self.report.result {
            MsfsResult::Certified(_) => None,
            MsfsResult::Paper(p) => p.center_in_workspace,
        }
    }
    /// Certified method: det J = 0 meets the workspace near the region.
    #[getter]
    fn singular_relevant(&self) -> Option<bool> {
        match &self.report.result {
            MsfsResult::Certified(c) => Some(c.singular_relevant),
            MsfsResult::Paper(_) => None,
        }
    }
    /// The centre region ``((x0, x1), (y0, y1), (z0, z1))`` (mm).
    #[getter]
    fn region(&self) -> RegionTuple {
        region_tuple(&self.report.region)
    }
    /// Whether the region is the default one.
    #[getter]
    fn region_is_default(&self) -> bool {
        self.report.region_is_default
    }
    /// Which default region was used: ``"upper component"``, or ``"whole workspace"`` when
    /// the upper component is empty; ``None`` for a given region.
    #[getter]
    fn region_default(&self) -> Option<&'static str> {
        self.report
            .region_default
            .map(gough_robot::RegionDefault::name)
    }
    /// The ball, not only its centre, had to lie in the region.
    #[getter]
    fn ball_in_region(&self) -> bool {
        self.report.ball_in_region
    }
    /// Worker threads.
    #[getter]
    fn threads(&self) -> usize {
        self.report.threads
    }
    /// Wall time (s).
    #[getter]
    fn elapsed_s(&self) -> f64 {
        self.report.elapsed_s
    }
    /// The robot.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot {
            inner: self.report.robot.clone(),
        }
    }

    /// The JSON document the CLI writes with ``gough msfs --output FILE``.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.report)
            .map(|s| s + "\n")
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// ``json.loads(self.to_json())``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json()?,))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "MsfsResult(method={}, center={}, radius={}, active={})",
            py_repr(py, self.method())?,
            py_repr(py, self.center())?,
            py_repr(py, self.radius())?,
            py_repr(py, self.active())?
        ))
    }
}

/// The maximal singularity-free sphere: the largest ball, centred in the region, inside the
/// workspace and free of det J = 0.
///
/// ``method="certified"`` (default): global optimum with a proved radius bracket, stopped when
/// ``hi - lo <= tol`` (mm) or after ``max_boxes`` centre boxes; ``ball_in_region`` also
/// requires the ball to lie in the region. ``method="paper"``: the paper's Alg. A + B + C with
/// stop width ``eps``, ``det_method`` (``bernstein``, ``centered``, ``natural``, ``paper``) and
/// an optional initial ``guess`` box. ``region`` as in ``gough.workspace``.
///
/// The certified search stops on ``max_boxes`` or ``time_limit`` (s) with the bracket reached
/// so far (``converged`` false), and Ctrl-C interrupts it promptly with ``KeyboardInterrupt``.
/// The paper's method is not interruptible (Ctrl-C is raised once it finishes).
#[pyfunction]
#[pyo3(signature = (robot = None, orientation = None, region = None, tol = 1e-6, method = "certified", eps = gough_robot::model::DEFAULT_EPS, guess = None, det_method = "bernstein", ball_in_region = false, max_boxes = None, threads = 0, time_limit = None, orientation_set = None))]
#[allow(clippy::too_many_arguments)]
fn msfs(
    py: Python<'_>,
    robot: Option<&Bound<'_, PyRobot>>,
    orientation: Option<&Bound<'_, PyOrientation>>,
    region: Option<&Bound<'_, PyAny>>,
    tol: f64,
    method: &str,
    eps: f64,
    guess: Option<&Bound<'_, PyAny>>,
    det_method: &str,
    ball_in_region: bool,
    max_boxes: Option<i64>,
    threads: i64,
    time_limit: Option<f64>,
    orientation_set: Option<&Bound<'_, PyOrientationSet>>,
) -> PyResult<PyMsfs> {
    let model = set_model_arg(robot, orientation, orientation_set, None, region)?;
    let threads = threads_arg(threads)?;
    let stop = Arc::new(AtomicBool::new(false));
    let report = match method {
        "certified" => {
            let mut opts = MsfsOptions {
                tol,
                ball_in_region,
                threads,
                time_limit: time_limit_arg(time_limit)?,
                cancel: Some(Arc::clone(&stop)),
                max_memory: Some(gough_robot::model::default_max_memory()),
                ..MsfsOptions::default()
            };
            if let Some(m) = max_boxes {
                opts.max_boxes = count_arg("max_boxes", m)?;
            }
            run_worker(py, &stop, true, || model.msfs(&opts))?
        }
        "paper" => {
            let opts = PaperOptions {
                eps,
                det_method: det_method_arg(det_method, "det_method")?,
                guess: region_arg(guess, "guess")?,
                threads,
            };
            run_worker(py, &stop, false, || model.paper_msfs(&opts))?
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "unknown msfs method {method:?} (certified | paper)"
            )))
        }
    };
    report.map(|report| PyMsfs { report }).map_err(model_error)
}

/// The certified orientation workspace at the point ``at`` (mm): the largest α such that every
/// orientation of the shape keeps the pose in the workspace, within its joint limits, free of
/// leg interference and non-singular (for every member of a family), as
/// ``gough orientation`` computes it. ``shape="box"``: (phi, theta) in [−α, α]² at ``psi``;
/// ``shape="cone"``: every tilt up to α, torsion in ``torsion``. ``tol`` in degrees. Returns
/// the CLI's JSON document as a dict (``alpha``: ``{"lo", "hi"}``, ``limit``, ``feasible``, …).
#[pyfunction]
#[pyo3(signature = (at, robot = None, shape = "box", psi = None, torsion = None, tol = 1e-6, cap = None, max_boxes = None, time_limit = None))]
#[allow(clippy::too_many_arguments)]
fn orientation_workspace<'py>(
    py: Python<'py>,
    at: (f64, f64, f64),
    robot: Option<&Bound<'_, PyRobot>>,
    shape: &str,
    psi: Option<f64>,
    torsion: Option<(f64, f64)>,
    tol: f64,
    cap: Option<f64>,
    max_boxes: Option<i64>,
    time_limit: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    use gough_robot::orientation_ws::{orientation_workspace, OrientationWsOptions, Shape};
    let shape = match (shape, psi, torsion) {
        ("box", p, None) => Shape::Box {
            psi: p.unwrap_or(0.0),
        },
        ("cone", None, t) => {
            let t = t.unwrap_or((0.0, 0.0));
            Shape::Cone {
                torsion: [t.0, t.1],
            }
        }
        ("box", _, Some(_)) => {
            return Err(PyValueError::new_err("torsion applies to shape=\"cone\""))
        }
        ("cone", Some(_), _) => return Err(PyValueError::new_err("psi applies to shape=\"box\"")),
        (s, _, _) => {
            return Err(PyValueError::new_err(format!(
                "unknown shape {s:?} (box | cone)"
            )))
        }
    };
    let mut opts = OrientationWsOptions::new(shape);
    opts.tol = tol;
    opts.cap = cap;
    opts.time_limit = time_limit_arg(time_limit)?;
    if let Some(m) = max_boxes {
        opts.max_boxes = count_arg("max_boxes", m)?;
    }
    let robot = robot_arg(robot);
    let stop = AtomicBool::new(false);
    let report = run_worker(py, &stop, false, || {
        orientation_workspace(&robot, [at.0, at.1, at.2], &opts)
    })?
    .map_err(|e| value_error(&e))?;
    let j = serde_json::to_string(&report).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (j,))
}

// ---------------------------------------------------------------------------------------------
// Optimum design

fn design_arg(path: &std::path::Path) -> PyResult<gough_robot::design::Design> {
    gough_robot::design::Design::from_file(path).map_err(|e| value_error(&e))
}

/// Runs `f` on a rayon pool of `threads` workers (0: all cores).
fn on_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the worker threads: {e}")))?;
    Ok(pool.install(f))
}

/// `{name: value}` of every parameter of a member.
fn design_dict<'py>(
    py: Python<'py>,
    d: &gough_robot::design::Design,
    v: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (p, x) in d.params.iter().zip(v) {
        out.set_item(&p.name, x)?;
    }
    Ok(out)
}

/// The certified best member of a family of robots described by the design file at ``path``,
/// as ``gough design optimize`` computes it. Returns a dict: ``objective`` ``{"lo", "hi"}``
/// (``lo`` is the certified objective of ``design``; no member of the family exceeds ``hi``),
/// ``design`` (every parameter's value), ``robot`` (that member, a ``gough.Robot``),
/// ``converged``, ``stop`` (why a budget ended the search, or ``None``), ``nominal`` (the
/// nominal member or ``None``) and ``evaluated`` (every member certified), each
/// ``{"design", "objective", "converged"}`` as in the CLI's JSON, ``nodes``, ``elapsed_s``.
/// Stops when
/// ``hi − lo ≤ max(tol·hi, abs_tol)``; ``max_boxes`` (nodes) and ``time_limit`` (s) leave a
/// valid bracket. The result does not depend on ``threads`` (0: all cores).
#[pyfunction]
#[pyo3(signature = (path, tol = 1e-3, abs_tol = 0.0, max_boxes = None, time_limit = None, threads = 0))]
fn design_optimize<'py>(
    py: Python<'py>,
    path: PathBuf,
    tol: f64,
    abs_tol: f64,
    max_boxes: Option<i64>,
    time_limit: Option<f64>,
    threads: i64,
) -> PyResult<Bound<'py, PyDict>> {
    use gough_robot::design::{optimize, OptimizeOptions};
    let design = design_arg(&path)?;
    let threads = threads_arg(threads)?;
    let stop = Arc::new(AtomicBool::new(false));
    let mut opts = OptimizeOptions {
        tol,
        abs_tol,
        time_limit: time_limit_arg(time_limit)?,
        cancel: Some(Arc::clone(&stop)),
        ..OptimizeOptions::default()
    };
    if let Some(m) = max_boxes {
        opts.max_boxes = count_arg("max_boxes", m)?;
    }
    let r = run_worker(py, &stop, true, || {
        on_pool(threads, || optimize(&design, &opts, &mut |_| {}))
    })??
    .map_err(|e| value_error(&e))?;
    let out = PyDict::new(py);
    let bracket = |lo: f64, hi: f64| -> PyResult<Bound<'py, PyDict>> {
        let b = PyDict::new(py);
        b.set_item("lo", lo)?;
        b.set_item("hi", hi)?;
        Ok(b)
    };
    out.set_item("objective", bracket(r.lo, r.hi)?)?;
    out.set_item("design", design_dict(py, &design, &r.design)?)?;
    out.set_item(
        "robot",
        PyRobot {
            inner: r.robot.clone(),
        },
    )?;
    out.set_item("converged", r.converged)?;
    out.set_item("stop", r.stop.clone())?;
    let member = |e: &gough_robot::design::Evaluation| -> PyResult<Bound<'py, PyDict>> {
        let m = PyDict::new(py);
        m.set_item("design", design_dict(py, &design, &e.design)?)?;
        m.set_item("objective", bracket(e.lo, e.hi)?)?;
        m.set_item("converged", e.converged)?;
        Ok(m)
    };
    out.set_item(
        "nominal",
        match &r.nominal {
            Some(e) => Some(member(e)?),
            None => None,
        },
    )?;
    let evaluated = PyList::empty(py);
    for e in &r.evaluated {
        evaluated.append(member(e)?)?;
    }
    out.set_item("evaluated", evaluated)?;
    out.set_item("nodes", r.nodes)?;
    out.set_item("elapsed_s", r.elapsed_s)?;
    Ok(out)
}

/// The certified objective of the design file at ``path`` on a grid of one or two of its free
/// parameters (``vary``, ``steps`` values each, ends included), the others at their nominal
/// values, as ``gough design map`` computes it. Returns a dict: ``vary``, ``axes`` (the grid
/// values per parameter), ``points`` (row-major, the first parameter fastest: ``{"values",
/// "lo", "hi", "converged"}``, ``lo``/``hi`` ``None`` where the design constraints fail),
/// ``best`` (index of the largest ``lo``), ``others`` (the fixed parameters' values).
#[pyfunction]
#[pyo3(signature = (path, vary, steps, tol = 1e-3, threads = 0))]
fn design_map<'py>(
    py: Python<'py>,
    path: PathBuf,
    vary: Vec<String>,
    steps: Vec<usize>,
    tol: f64,
    threads: i64,
) -> PyResult<Bound<'py, PyDict>> {
    use gough_robot::design::{map, MapOptions};
    let design = design_arg(&path)?;
    let threads = threads_arg(threads)?;
    let stop = Arc::new(AtomicBool::new(false));
    let opts = MapOptions {
        vary,
        steps,
        tol,
        cancel: Some(Arc::clone(&stop)),
        exchange: None,
    };
    let r = run_worker(py, &stop, true, || {
        on_pool(threads, || map(&design, &opts, &|_, _| {}))
    })??
    .map_err(|e| value_error(&e))?;
    let out = PyDict::new(py);
    out.set_item("vary", r.vary.clone())?;
    out.set_item("axes", r.axes.clone())?;
    let points = PyList::empty(py);
    for p in &r.points {
        let m = PyDict::new(py);
        m.set_item("values", p.values.clone())?;
        m.set_item("lo", p.bracket.map(|b| b[0]))?;
        m.set_item("hi", p.bracket.map(|b| b[1]))?;
        m.set_item("converged", p.converged)?;
        points.append(m)?;
    }
    out.set_item("points", points)?;
    out.set_item("best", r.best)?;
    let others = PyDict::new(py);
    for (k, v) in &r.others {
        others.set_item(k, v)?;
    }
    out.set_item("others", others)?;
    out.set_item("elapsed_s", r.elapsed_s)?;
    Ok(out)
}

/// The default region of a robot at an orientation: a box proved to contain the upper
/// workspace component, or the whole workspace when that component is empty,
/// ``((x0, x1), (y0, y1), (z0, z1))`` in mm.
#[pyfunction]
#[pyo3(signature = (robot = None, orientation = None))]
fn default_region(
    robot: Option<&Bound<'_, PyRobot>>,
    orientation: Option<&Bound<'_, PyOrientation>>,
) -> PyResult<RegionTuple> {
    let m = model_arg(robot, orientation, None)?;
    Ok(region_tuple(&gough_robot::model::region_of(m.region())))
}

/// Certified interval analysis of Gough–Stewart (6-UPS) parallel robots (native module).
#[pymodule]
fn _gough(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyOrientation>()?;
    m.add_class::<PyOrientationSet>()?;
    m.add_class::<PyPaving>()?;
    m.add_class::<PyMsfs>()?;
    m.add_function(wrap_pyfunction!(workspace, m)?)?;
    m.add_function(wrap_pyfunction!(singularity, m)?)?;
    m.add_function(wrap_pyfunction!(msfs, m)?)?;
    m.add_function(wrap_pyfunction!(default_region, m)?)?;
    m.add_function(wrap_pyfunction!(orientation_workspace, m)?)?;
    m.add_function(wrap_pyfunction!(design_optimize, m)?)?;
    m.add_function(wrap_pyfunction!(design_map, m)?)?;
    m.add("INNER", INNER)?;
    m.add("OUTER", OUTER)?;
    m.add("BOUNDARY", BOUNDARY)?;
    m.add("PENDING", PENDING)?;
    m.add("CLASS_NAMES", ("inner", "outer", "boundary", "pending"))?;
    m.add("SCHEMA_VERSION", gough_robot::SCHEMA_VERSION)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
