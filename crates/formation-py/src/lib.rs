//! Python bindings of the `formation` simulator: the extension module
//! `formation._formation`, which the Python package `formation` (beside this
//! crate, in `python/formation/`) wraps and re-exports. See docs/python.md.
//!
//! A scenario is loaded exactly as the CLI's `formation run` loads it (a file,
//! else a preset), optionally overridden by dotted keys
//! ([`formation::scenario::overrides`]), and run through the same library path:
//! [`Simulation::of`] streaming rows into a [`TimeseriesWriter`] with the
//! CLI's [`Columns`] and [`Extras`], here into memory, and the summary written
//! by [`write_summary`]. So the numbers are the CLI's, bit for bit. The run
//! releases the GIL; it takes the GIL back about every 0.1 s of wall time,
//! only to check for Ctrl-C.
//!
//! Build and install it with `pip install ./crates/formation-py` (maturin);
//! a plain `cargo build` checks that it compiles, but the module it makes is
//! only meant to be loaded by Python.

use formation::io::output::{Columns, Extras, RobotSelection, TimeseriesWriter, write_summary};
use formation::scenario::overrides::Override;
use formation::scenario::presets::{PRESETS, find as find_preset};
use formation::scenario::source::{Source, unknown_preset};
use formation::scenario::{Mode, Scenario};
use formation::sim::simulation::{Recorder, Simulation};
use formation::sim::system::RunError as FailedRun;
use formation::sweep::Sweep;
use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::{PyOverflowError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

create_exception!(
    formation,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be used: an unknown preset, a file that cannot be read, \
     TOML that does not parse, an override that does not apply, or a value the \
     format rejects. The message is the CLI's (`formation check`): the file, then \
     each problem with its key, line:column and reason."
);
create_exception!(
    formation,
    RunError,
    PyRuntimeError,
    "A run that diverged or failed: a state or command became NaN, infinite or \
     beyond its bound. The message is the library's (`the run diverged: ...`)."
);

/// What the scenario argument is.
enum Input {
    /// A path (an `os.PathLike`, or a string naming an existing file).
    File(PathBuf),
    /// TOML text.
    Text(String),
    /// A preset's name (or a string that is none of these: an error).
    Name(String),
}

impl Input {
    /// The rule of docs/python.md: a path object is a file; a string naming
    /// an existing file is that file; else a string with a newline or a `=`
    /// is TOML text; else a preset name.
    fn of(arg: String, is_path: bool) -> Self {
        if is_path || Path::new(&arg).is_file() {
            Input::File(PathBuf::from(arg))
        } else if arg.contains(['\n', '=']) {
            Input::Text(arg)
        } else {
            Input::Name(arg)
        }
    }
}

/// Why a call fails, before it becomes a Python exception.
enum Failure {
    /// Bad input: [`ScenarioError`].
    Scenario(String),
    /// A bad `robots` argument: `ValueError`.
    Value(String),
    /// A run that failed: [`RunError`].
    Run(String),
    /// An exception raised while the run checked for signals (Ctrl-C).
    Python(PyErr),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Scenario(m) => ScenarioError::new_err(m),
            Failure::Value(m) => PyValueError::new_err(m),
            Failure::Run(m) => RunError::new_err(m),
            Failure::Python(e) => e,
        }
    }
}

/// Loads and validates `input` with `overrides` applied, as `formation run
/// --set` does (`formation::scenario::source`: the same rules and messages);
/// returns the scenario and its text as run.
fn load(input: Input, overrides: &[Override]) -> Result<(Scenario, String), Failure> {
    let invalid = |e: &dyn std::fmt::Display| Failure::Scenario(e.to_string());
    let source = match input {
        Input::File(path) => Source::file(&path).map_err(|e| invalid(&e))?,
        Input::Text(text) => Source::text(text),
        Input::Name(name) => Source::find(&name).map_err(|e| invalid(&e))?,
    };
    source.load(overrides).map_err(|e| invalid(&e))
}

/// A `toml::Value` from a Python value, for the override `key`.
fn to_toml(key: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return value
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| {
                PyOverflowError::new_err(format!(
                    "override `{key}`: the integer {value} does not fit TOML's 64 bits"
                ))
            });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .map(|item| to_toml(key, &item?))
            .collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(items));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let Ok(name) = k.extract::<String>() else {
                return Err(PyTypeError::new_err(format!(
                    "override `{key}`: a table's keys must be str, found {}",
                    type_name(&k)
                )));
            };
            table.insert(name, to_toml(key, &v)?);
        }
        return Ok(toml::Value::Table(table));
    }
    // NumPy arrays and scalars (numpy.int64, numpy.float32, ...).
    if value.hasattr("tolist")? {
        let plain = value.call_method0("tolist")?;
        if !plain.is(value) {
            return to_toml(key, &plain);
        }
    }
    Err(PyTypeError::new_err(format!(
        "override `{key}`: cannot convert a value of type {} to TOML \
         (give a bool, int, float, str, list, tuple or dict)",
        type_name(value)
    )))
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_owned())
}

/// The overrides of a mapping (in its order) of dotted keys to values.
fn overrides_of(overrides: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Override>> {
    let Some(mapping) = overrides else {
        return Ok(Vec::new());
    };
    if mapping.is_none() {
        return Ok(Vec::new());
    }
    if !mapping.hasattr("items")? {
        return Err(PyTypeError::new_err(format!(
            "overrides must be a mapping of dotted keys to values (a dict), found {}",
            type_name(mapping)
        )));
    }
    let mut list = Vec::new();
    for pair in mapping.call_method0("items")?.try_iter()? {
        let (key, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = pair?.extract()?;
        let Ok(key) = key.extract::<String>() else {
            return Err(PyTypeError::new_err(format!(
                "an override's key must be a str such as \"follower.2.gains\", found {}",
                type_name(&key)
            )));
        };
        let value = to_toml(&key, &value)?;
        list.push(Override { key, value });
    }
    Ok(list)
}

/// `None`, `"all"` or follower numbers, as `formation run --robots`.
fn robots_of(robots: Option<&Bound<'_, PyAny>>) -> PyResult<Option<RobotSelection>> {
    let Some(robots) = robots else {
        return Ok(None);
    };
    if robots.is_none() {
        return Ok(None);
    }
    if let Ok(text) = robots.extract::<String>() {
        return text
            .parse()
            .map(Some)
            .map_err(|e: String| PyValueError::new_err(format!("invalid robots: {e}")));
    }
    match robots.extract::<Vec<usize>>() {
        Ok(list) => Ok(Some(RobotSelection::List(list))),
        Err(_) => Err(PyTypeError::new_err(format!(
            "robots must be None, \"all\" or a list of follower numbers, found {}",
            type_name(robots)
        ))),
    }
}

/// Passes rows on to the writer; about every [`SIGNALS_EVERY`] of wall time,
/// takes the GIL to let Python handle signals (Ctrl-C stops the run with
/// `KeyboardInterrupt`).
struct Interruptible<'a> {
    inner: &'a mut TimeseriesWriter<Vec<u8>>,
    checked: Instant,
    raised: Option<PyErr>,
}

const SIGNALS_EVERY: Duration = Duration::from_millis(100);

impl Recorder for Interruptible<'_> {
    fn record(
        &mut self,
        s: &formation::dynamics::closed_loop::Snapshot,
        formation_error: f64,
    ) -> std::io::Result<()> {
        if self.checked.elapsed() >= SIGNALS_EVERY {
            self.checked = Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.raised = Some(e);
                return Err(std::io::Error::other("interrupted"));
            }
        }
        self.inner.record(s, formation_error)
    }
}

/// A finished run, before it becomes Python objects.
struct Output {
    name: String,
    summary_json: String,
    header: Vec<String>,
    columns: Vec<Vec<f64>>,
    text: String,
    warnings: Vec<String>,
}

/// Runs `scenario` as `formation run` does, into memory.
fn simulate(
    scenario: &Scenario,
    robots: Option<RobotSelection>,
    continuous: bool,
) -> Result<(String, Vec<u8>), Failure> {
    let columns = Columns::for_team(scenario.followers.len(), robots)
        .map_err(|e| Failure::Value(format!("invalid robots: {e}")))?;
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let mut writer =
        TimeseriesWriter::with_extras(Vec::new(), &offsets, &columns, &Extras::of(scenario))
            .map_err(|e| Failure::Run(e.to_string()))?;
    let simulation =
        Simulation::of(scenario, continuous).map_err(|e| Failure::Run(e.to_string()))?;
    let mut recorder = Interruptible {
        inner: &mut writer,
        checked: Instant::now(),
        raised: None,
    };
    let result = simulation.run(&mut recorder);
    if let Some(e) = recorder.raised.take() {
        return Err(Failure::Python(e));
    }
    let summary = result.map_err(|e: FailedRun| Failure::Run(e.to_string()))?;
    let mut json = Vec::new();
    write_summary(&mut json, &summary).map_err(|e| Failure::Run(e.to_string()))?;
    let csv = writer.finish().map_err(|e| Failure::Run(e.to_string()))?;
    let json = String::from_utf8(json).map_err(|e| Failure::Run(e.to_string()))?;
    Ok((json, csv))
}

/// The columns of a `timeseries.csv` text.
fn parse_csv(csv: &[u8]) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut reader = csv::Reader::from_reader(csv);
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| e.to_string())?
        .iter()
        .map(str::to_owned)
        .collect();
    let mut columns = vec![Vec::new(); header.len()];
    let mut record = csv::StringRecord::new();
    while reader.read_record(&mut record).map_err(|e| e.to_string())? {
        for (column, field) in columns.iter_mut().zip(record.iter()) {
            column.push(
                field
                    .parse::<f64>()
                    .map_err(|e| format!("timeseries field {field:?}: {e}"))?,
            );
        }
    }
    Ok((header, columns))
}

/// Runs a scenario; the Python `formation.run` builds its `Run` from the
/// result: `(name, summary_json, [(column, array)], scenario_toml, warnings)`.
#[pyfunction]
#[pyo3(signature = (scenario, is_path=false, overrides=None, robots=None, continuous=false))]
#[allow(clippy::type_complexity)]
fn run<'py>(
    py: Python<'py>,
    scenario: String,
    is_path: bool,
    overrides: Option<&Bound<'py, PyAny>>,
    robots: Option<&Bound<'py, PyAny>>,
    continuous: bool,
) -> PyResult<(
    String,
    String,
    Vec<(String, Bound<'py, PyArray1<f64>>)>,
    String,
    Vec<String>,
)> {
    let overrides = overrides_of(overrides)?;
    let robots = robots_of(robots)?;
    let input = Input::of(scenario, is_path);
    let out = py.detach(move || -> Result<Output, Failure> {
        let (scenario, text) = load(input, &overrides)?;
        let (summary_json, csv) = simulate(&scenario, robots, continuous)?;
        let (header, columns) = parse_csv(&csv).map_err(Failure::Run)?;
        Ok(Output {
            name: scenario.name.clone(),
            summary_json,
            header,
            columns,
            text,
            warnings: scenario.warnings.clone(),
        })
    })?;
    let columns = out
        .header
        .into_iter()
        .zip(out.columns)
        .map(|(name, values)| (name, PyArray1::from_vec(py, values)))
        .collect();
    Ok((out.name, out.summary_json, columns, out.text, out.warnings))
}

/// Validates a scenario; returns its facts as a dict (see docs/python.md).
#[pyfunction]
#[pyo3(signature = (scenario, is_path=false, overrides=None))]
fn check<'py>(
    py: Python<'py>,
    scenario: String,
    is_path: bool,
    overrides: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let overrides = overrides_of(overrides)?;
    let input = Input::of(scenario, is_path);
    let (s, text) = py.detach(move || load(input, &overrides))?;
    let d = PyDict::new(py);
    d.set_item("name", &s.name)?;
    d.set_item("description", &s.description)?;
    d.set_item("duration", s.duration)?;
    d.set_item("dt", s.dt)?;
    d.set_item("sample", s.sample)?;
    d.set_item("steps", s.steps())?;
    d.set_item("rows", s.steps() / s.sample_every().max(1) + 1)?;
    d.set_item(
        "integrator",
        match s.integrator {
            formation::dynamics::integrator::Method::Rk4 => "rk4",
            formation::dynamics::integrator::Method::Euler => "euler",
        },
    )?;
    d.set_item("followers", s.followers.len())?;
    d.set_item(
        "mode",
        match s.estimator.mode {
            Mode::Distributed => "distributed",
            Mode::Global => "global",
        },
    )?;
    let graph = s.graph.as_deref();
    d.set_item("links", graph.map(|g| g.links()))?;
    d.set_item(
        "hears_leader",
        graph.map(|g| g.hears_leader().iter().map(|i| i + 1).collect::<Vec<_>>()),
    )?;
    let range = graph.and_then(|g| g.eigenvalue_range());
    d.set_item("lambda_min", range.map(|r| r.0))?;
    d.set_item("lambda_max", range.map(|r| r.1))?;
    d.set_item("network_period", s.network.as_ref().map(|n| n.period))?;
    d.set_item("safety", s.safety.is_some())?;
    d.set_item(
        "inputs",
        s.inputs
            .iter()
            .map(|i| i.path.display().to_string())
            .collect::<Vec<_>>(),
    )?;
    d.set_item("warnings", &s.warnings)?;
    d.set_item("scenario_toml", text)?;
    Ok(d)
}

/// The built-in presets: `[(name, description)]`.
#[pyfunction]
fn presets() -> Vec<(&'static str, &'static str)> {
    PRESETS.iter().map(|p| (p.name, p.summary)).collect()
}

/// A preset's scenario file, as `formation preset NAME` prints it.
#[pyfunction]
fn preset(name: &str) -> PyResult<&'static str> {
    find_preset(name)
        .map(|p| p.toml)
        .ok_or_else(|| ScenarioError::new_err(unknown_preset(name)))
}

/// Runs a sweep file (or its shard `(i, n)`, 1 ≤ i ≤ n) on `jobs` threads
/// [default: every core]; returns its `results.csv` text, exactly what
/// `formation sweep` writes (docs/sweeps.md).
#[pyfunction]
#[pyo3(signature = (path, shard=None, jobs=None))]
fn sweep_csv(
    py: Python<'_>,
    path: std::path::PathBuf,
    shard: Option<(usize, usize)>,
    jobs: Option<usize>,
) -> PyResult<String> {
    py.detach(move || -> Result<String, Failure> {
        let sweep = Sweep::load(&path).map_err(|e| Failure::Scenario(e.to_string()))?;
        let all = sweep.runs();
        let runs = match shard {
            Some((i, n)) => formation::sweep::shard(&all, i, n)
                .map_err(|e| Failure::Value(format!("shard: {e}")))?,
            None => all,
        };
        let jobs =
            jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let rows = formation::sweep::run_all(&sweep, &runs, jobs, |_| {});
        Ok(formation::sweep::results_csv(&sweep, &rows))
    })
    .map_err(PyErr::from)
}

/// The extension module `formation._formation`.
#[pymodule]
fn _formation(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(preset, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_csv, m)?)?;
    Ok(())
}
