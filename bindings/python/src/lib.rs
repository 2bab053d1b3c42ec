//! The Python module `mdlc._mdlc`, re-exported by the package `mdlc` (python/mdlc/__init__.py):
//! `check`, `compile`, `load`, `Behavior` and `Engine` over `mdlc::embed`. docs/embedding.md.

use mdlc::diag::{Record, Severity};
use mdlc::embed::{self, Input};
use mdlc::lower::Given;
use mdlc::robot::Robot;
use mdlc::vm::{Config, Start};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::collections::HashMap;

pyo3::create_exception!(mdlc, MdlcError, PyException, "Base class of mdlc's errors.");
pyo3::create_exception!(mdlc, CompileError, MdlcError, "A behavior with errors: `.diagnostics` holds every diagnostic.");
pyo3::create_exception!(mdlc, LoadError, MdlcError, "Not a valid .mdlb file, or not for this robot.");
pyo3::create_exception!(mdlc, RobotError, MdlcError, "A robot that is neither built in nor a readable robot file.");

/// One diagnostic, as `mdlc check --format json` prints it.
#[pyclass(module = "mdlc", frozen, get_all)]
#[derive(Clone)]
struct Diagnostic {
    code: String,
    severity: String,
    message: String,
    file: String,
    line: usize,
    column: usize,
    start: usize,
    end: usize,
    help: Option<String>,
}

#[pymethods]
impl Diagnostic {
    fn __repr__(&self) -> String {
        format!("<{} {} at {}:{}:{}: {}>", self.severity, self.code, self.file, self.line, self.column, self.message)
    }

    fn __str__(&self) -> String {
        let help = self.help.as_deref().map_or(String::new(), |h| format!(" (help: {h})"));
        format!("{}:{}:{}: {}[{}]: {}{help}", self.file, self.line, self.column, self.severity, self.code, self.message)
    }
}

impl From<&Record> for Diagnostic {
    fn from(r: &Record) -> Diagnostic {
        Diagnostic {
            code: r.code.to_string(),
            severity: match r.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            }
            .to_string(),
            message: r.message.clone(),
            file: r.file.clone(),
            line: r.line,
            column: r.column,
            start: r.start,
            end: r.end,
            help: r.help.clone(),
        }
    }
}

fn to_py(py: Python<'_>, e: embed::Error) -> PyErr {
    let message = e.to_string();
    match e {
        embed::Error::Diagnostics(records) => {
            let err = CompileError::new_err(message);
            let list: Vec<Diagnostic> = records.iter().map(Diagnostic::from).collect();
            if let Err(e) = list.into_pyobject(py).and_then(|l| err.value(py).setattr("diagnostics", l)) {
                return e;
            }
            err
        }
        embed::Error::Bytecode(_) => LoadError::new_err(message),
        embed::Error::Robot(_) => RobotError::new_err(message),
        embed::Error::Usage(_) => PyValueError::new_err(message),
    }
}

/// A behavior's bytes and its name: a path (`str` without a newline or `<`, or `os.PathLike`)
/// is read; other `str` is the text itself; `bytes` are the contents.
fn source(py: Python<'_>, what: &Bound<'_, PyAny>) -> PyResult<(Vec<u8>, Option<String>)> {
    if let Ok(b) = what.cast::<PyBytes>() {
        return Ok((b.as_bytes().to_vec(), None));
    }
    let path = match what.extract::<String>() {
        Ok(s) if s.contains('\n') || s.trim_start().starts_with('<') => return Ok((s.into_bytes(), None)),
        Ok(s) => s,
        Err(_) => {
            let os = py.import("os")?;
            let p =
                os.call_method1("fspath", (what,)).map_err(|_| PyTypeError::new_err("give a path (str or os.PathLike), the text itself (str), or bytes"))?;
            p.extract::<String>()?
        }
    };
    let bytes = std::fs::read(&path).map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("cannot read `{path}`: {e}")))?;
    Ok((bytes, Some(path)))
}

fn robot_of(py: Python<'_>, spec: Option<&str>) -> PyResult<Option<Robot>> {
    spec.map(embed::robot).transpose().map_err(|e| to_py(py, e))
}

fn given(params: Option<HashMap<String, f64>>) -> Vec<Given> {
    let mut v: Vec<Given> = params.unwrap_or_default().into_iter().map(|(name, value)| Given { name, value }).collect();
    v.sort_by(|a, b| a.name.cmp(&b.name));
    v
}

/// check(source, *, robot=None, params=None, name=None) -> list[Diagnostic]
#[pyfunction]
#[pyo3(signature = (source_, *, robot = None, params = None, name = None))]
fn check(
    py: Python<'_>,
    source_: &Bound<'_, PyAny>,
    robot: Option<&str>,
    params: Option<HashMap<String, f64>>,
    name: Option<String>,
) -> PyResult<Vec<Diagnostic>> {
    let (bytes, path) = source(py, source_)?;
    let robot = robot_of(py, robot)?;
    let name = name.or(path);
    let input = Input { name: name.as_deref(), robot: robot.as_ref(), params: given(params) };
    Ok(embed::check(&bytes, &input).iter().map(Diagnostic::from).collect())
}

/// A checked, compiled and verified behavior.
#[pyclass(module = "mdlc", frozen)]
struct Behavior {
    inner: embed::Behavior,
}

#[pymethods]
impl Behavior {
    /// The robot it is for (its name).
    #[getter]
    fn robot(&self) -> String {
        self.inner.robot().name.clone()
    }

    /// The joints by id: the order of the engine's arrays.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.inner.joints().map(str::to_string).collect()
    }

    /// The sensors, in the order the engine takes their values.
    #[getter]
    fn sensors(&self) -> Vec<String> {
        self.inner.sensors().to_vec()
    }

    /// Each joint's perceptor on the servers (`hj1`, …), by joint id.
    #[getter]
    fn perceptors(&self) -> Vec<String> {
        self.inner.robot().joints.iter().map(|j| j.perceptor.clone()).collect()
    }

    /// Each joint's effector on the servers (`he1`, …), by joint id.
    #[getter]
    fn effectors(&self) -> Vec<String> {
        self.inner.robot().joints.iter().map(|j| j.effector.clone()).collect()
    }

    /// Each joint's range and maximum speed, by joint id: (min °, max °, max °/s).
    #[getter]
    fn limits(&self) -> Vec<(f64, f64, f64)> {
        self.inner.robot().joints.iter().map(|j| (j.min, j.max, j.max_speed)).collect()
    }

    /// The parameters and the values compiled in.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (n, v) in self.inner.params() {
            d.set_item(n, v)?;
        }
        Ok(d)
    }

    /// The `.mdlb` file of this behavior (`strip`: without its source table).
    #[pyo3(signature = (strip = false))]
    fn to_bytes<'py>(&self, py: Python<'py>, strip: bool) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.to_bytes(strip))
    }

    fn __repr__(&self) -> String {
        format!("<mdlc.Behavior for {} ({} joints)>", self.inner.robot().name, self.inner.joints().len())
    }
}

/// compile(source, *, robot=None, params=None, name=None) -> Behavior
#[pyfunction]
#[pyo3(signature = (source_, *, robot = None, params = None, name = None))]
fn compile(py: Python<'_>, source_: &Bound<'_, PyAny>, robot: Option<&str>, params: Option<HashMap<String, f64>>, name: Option<String>) -> PyResult<Behavior> {
    let (bytes, path) = source(py, source_)?;
    let robot = robot_of(py, robot)?;
    let name = name.or(path);
    let input = Input { name: name.as_deref(), robot: robot.as_ref(), params: given(params) };
    if embed::is_bytecode(&bytes) && !input.params.is_empty() {
        return Err(PyValueError::new_err("a .mdlb file is compiled, with its parameters fixed: give params when compiling its source"));
    }
    embed::Behavior::compile(&bytes, &input).map(|inner| Behavior { inner }).map_err(|e| to_py(py, e))
}

/// load(source, *, robot=None) -> Behavior: a `.mdlb` file (path or bytes).
#[pyfunction]
#[pyo3(signature = (source_, *, robot = None))]
fn load(py: Python<'_>, source_: &Bound<'_, PyAny>, robot: Option<&str>) -> PyResult<Behavior> {
    let (bytes, _) = source(py, source_)?;
    let robot = robot_of(py, robot)?;
    embed::Behavior::load(&bytes, robot.as_ref()).map(|inner| Behavior { inner }).map_err(|e| to_py(py, e))
}

/// Floats from a NumPy array of float64 (read in place) or any sequence of numbers.
#[derive(FromPyObject)]
enum Floats<'py> {
    Array(PyReadonlyArray1<'py, f64>),
    List(Vec<f64>),
}

impl Floats<'_> {
    fn with<R>(&self, f: impl FnOnce(&[f64]) -> R) -> PyResult<R> {
        match self {
            Floats::Array(a) if a.is_contiguous() => Ok(f(a.as_slice()?)),
            Floats::Array(a) => Ok(f(&a.to_vec()?)),
            Floats::List(v) => Ok(f(v)),
        }
    }
}

/// The engine of a run, ticked once per 20 ms server cycle.
#[pyclass(module = "mdlc")]
struct Engine {
    runner: embed::Runner,
    targets: Py<PyArray1<f64>>,
    velocities: Py<PyArray1<f64>>,
    commands: Py<PyArray1<f64>>,
    active: Py<PyArray1<bool>>,
}

#[pymethods]
impl Engine {
    #[new]
    #[pyo3(signature = (main, *, prep = None, then = None, repeat = None, duration = None, step_timeout = None, start = "measured"))]
    fn new(
        py: Python<'_>,
        main: &Behavior,
        prep: Option<PyRef<'_, Behavior>>,
        then: Option<PyRef<'_, Behavior>>,
        repeat: Option<u32>,
        duration: Option<f64>,
        step_timeout: Option<f64>,
        start: &str,
    ) -> PyResult<Engine> {
        let start = match start {
            "measured" => Start::Measured,
            "target" => Start::Target,
            other => return Err(PyValueError::new_err(format!("start is \"measured\" or \"target\", not {other:?}"))),
        };
        if duration.is_some_and(|d| !(d.is_finite() && d > 0.0)) || step_timeout.is_some_and(|d| !(d.is_finite() && d > 0.0)) {
            return Err(PyValueError::new_err("duration and step_timeout are seconds, finite and above 0"));
        }
        let config = Config { repeat, duration, step_timeout, start, ..Config::default() };
        let runner = embed::Runner::new(&main.inner, prep.as_deref().map(|b| &b.inner), then.as_deref().map(|b| &b.inner), config).map_err(|e| to_py(py, e))?;
        let n = runner.joints().len();
        Ok(Engine {
            targets: PyArray1::zeros(py, n, false).unbind(),
            velocities: PyArray1::zeros(py, n, false).unbind(),
            commands: PyArray1::zeros(py, n, false).unbind(),
            active: PyArray1::from_vec(py, vec![false; n]).unbind(),
            runner,
        })
    }

    /// The joints by id: the order of `angles` and of every array the engine gives.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.runner.joints().to_vec()
    }

    /// The sensors, in the order `tick` takes their values.
    #[getter]
    fn sensors(&self) -> Vec<String> {
        self.runner.sensors().to_vec()
    }

    /// tick(time, angles, sensors=None) -> (targets, commands)
    ///
    /// One cycle: the server time (s), every joint's measured angle (degrees, by joint id) and
    /// the sensors' values (`sensors` order; None: all 0). Returns the engine's own arrays,
    /// rewritten in place each tick: each joint's target (degrees) and its PID's velocity
    /// command (degrees/s); `active` says which joints the behavior commands now.
    #[pyo3(signature = (time, angles, sensors = None))]
    fn tick<'py>(&mut self, py: Python<'py>, time: f64, angles: Floats<'py>, sensors: Option<Floats<'py>>) -> PyResult<(Py<PyArray1<f64>>, Py<PyArray1<f64>>)> {
        let runner = &mut self.runner;
        let ticked = angles.with(|a| match &sensors {
            Some(s) => s.with(|s| runner.tick(time, a, s).map(|_| ()))?.map_err(|e| to_py(py, e)),
            None => runner.tick(time, a, &[]).map(|_| ()).map_err(|e| to_py(py, e)),
        })?;
        ticked?;
        let c = self.runner.commands();
        let (t, v, w, a) = (self.targets.bind(py), self.velocities.bind(py), self.commands.bind(py), self.active.bind(py));
        // SAFETY: the four arrays are the engine's own, made contiguous with one element per
        // joint in `new`, and no Rust reference to their data lives past this loop; Python
        // code that holds them cannot run while this call holds the GIL. (numpy's borrow
        // tracking, `readwrite()`, would cost more than the tick itself.)
        let (t, v, w, a) = unsafe { (t.as_slice_mut()?, v.as_slice_mut()?, w.as_slice_mut()?, a.as_slice_mut()?) };
        if [t.len(), v.len(), w.len(), a.len()] != [c.joints.len(); 4] {
            return Err(PyValueError::new_err("the engine's arrays were resized: do not resize them"));
        }
        for (i, j) in c.joints.iter().enumerate() {
            t[i] = j.target;
            v[i] = j.velocity;
            w[i] = j.command;
            a[i] = j.active;
        }
        Ok((self.targets.clone_ref(py), self.commands.clone_ref(py)))
    }

    /// Each joint's target of the last tick, degrees (rewritten in place by `tick`).
    #[getter]
    fn targets(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.targets.clone_ref(py)
    }

    /// Each target's analytic velocity of the last tick, degrees/s.
    #[getter]
    fn velocities(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.velocities.clone_ref(py)
    }

    /// Each joint's PID velocity command of the last tick, degrees/s.
    #[getter]
    fn commands(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.commands.clone_ref(py)
    }

    /// Which joints the behavior commands at the last tick.
    #[getter]
    fn active(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.active.clone_ref(py)
    }

    /// The run is over: every behavior ran (the engine holds the joints it commanded).
    #[getter]
    fn done(&self) -> bool {
        self.runner.done()
    }

    /// The running behavior finished at the last tick (a gait: its first cycle ended).
    #[getter]
    fn finished(&self) -> bool {
        self.runner.commands().finished
    }

    /// The preparation is over and the main behavior has begun.
    #[getter]
    fn main_begun(&self) -> bool {
        self.runner.main_begun()
    }

    /// The phase run at the last tick (an index into the running behavior's phases).
    #[getter]
    fn phase(&self) -> usize {
        self.runner.commands().phase
    }

    /// Start again from the first behavior, as a new engine would.
    fn restart(&mut self) {
        self.runner.restart();
    }

    /// For bindings/python/bench: `n` ticks in Rust with these angles (no sensors), from a
    /// restart whenever the run is done; the seconds they took (the native baseline of a tick).
    fn _native_ticks(&mut self, py: Python<'_>, n: u32, angles: Floats<'_>) -> PyResult<f64> {
        let runner = &mut self.runner;
        let elapsed = angles.with(|a| {
            py.detach(|| {
                let began = std::time::Instant::now();
                for k in 0..n {
                    if runner.done() {
                        runner.restart();
                    }
                    runner.tick(f64::from(k) * mdlc::vm::CYCLE, a, &[])?;
                }
                Ok::<_, embed::Error>(began.elapsed().as_secs_f64())
            })
        })?;
        elapsed.map_err(|e| to_py(py, e))
    }

    fn __repr__(&self) -> String {
        format!("<mdlc.Engine ({} joints, {})>", self.runner.joints().len(), if self.runner.done() { "done" } else { "running" })
    }
}

/// The robots built in, by name.
#[pyfunction]
fn robots(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    PyList::new(py, Robot::builtin_names())
}

#[pymodule]
fn _mdlc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(robots, m)?)?;
    m.add_class::<Diagnostic>()?;
    m.add_class::<Behavior>()?;
    m.add_class::<Engine>()?;
    m.add("MdlcError", py.get_type::<MdlcError>())?;
    m.add("CompileError", py.get_type::<CompileError>())?;
    m.add("LoadError", py.get_type::<LoadError>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    Ok(())
}
