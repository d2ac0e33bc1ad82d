//! `drillsweep._drillsweep`: the native half of the Python package. Each
//! function takes the command line's flags (built by the Python half from
//! keyword arguments) and calls the library through
//! `drillsweep::cli::embed`; the GIL is released while the engine runs,
//! and a sweep polls for Ctrl-C every 100 ms and stops at its next case.

use std::sync::atomic::Ordering;
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use drillsweep::cli::embed::{self, Failure, Progress};
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3_polars::PyDataFrame;

/// How often a sweep looks for Ctrl-C and reports progress.
const POLL: Duration = Duration::from_millis(100);

fn py_err(e: anyhow::Error) -> PyErr {
    let m = embed::message(&e);
    match embed::failure(&e) {
        Failure::Input => PyValueError::new_err(m),
        Failure::Io => PyOSError::new_err(m),
        Failure::Model => PyRuntimeError::new_err(m),
        Failure::Interrupted => PyKeyboardInterrupt::new_err(m),
    }
}

/// `simulate --json` (a JSON text).
#[pyfunction]
fn simulate(py: Python<'_>, args: Vec<String>) -> PyResult<String> {
    let v = py.detach(|| embed::simulate(&args)).map_err(py_err)?;
    Ok(v.to_string())
}

/// The summary (a JSON text) and the time history.
#[pyfunction]
fn trajectory(py: Python<'_>, args: Vec<String>) -> PyResult<(String, PyDataFrame)> {
    let (v, df) = py.detach(|| embed::trajectory(&args)).map_err(py_err)?;
    Ok((v.to_string(), PyDataFrame(df)))
}

/// Runs `work` on a thread of its own without the GIL, looking for
/// signals (Ctrl-C) every [`POLL`] and calling `progress(done, planned)`.
/// A signal (or an exception in `progress`) sets the cancel flag, waits
/// for the workers to stop (at their next case), and is raised.
fn interruptible<T: Send>(
    py: Python<'_>,
    progress: Option<Bound<'_, PyAny>>,
    work: impl FnOnce(&Progress) -> anyhow::Result<T> + Send,
) -> PyResult<T> {
    let state = Progress::default();
    // Set (and signalled) when the work returns.
    let finished = (Mutex::new(false), Condvar::new());
    std::thread::scope(|s| {
        let (st, fin) = (&state, &finished);
        let handle = std::thread::Builder::new()
            .name("drillsweep-run".to_owned())
            .spawn_scoped(s, move || {
                // Signalled on return and on unwinding alike.
                struct Signal<'a>(&'a (Mutex<bool>, Condvar));
                impl Drop for Signal<'_> {
                    fn drop(&mut self) {
                        *self.0.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
                        self.0.1.notify_all();
                    }
                }
                let _signal = Signal(fin);
                work(st)
            })
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start the run's thread: {e}")))?;
        let report = |done: bool| -> PyResult<()> {
            match &progress {
                Some(cb) => {
                    let n = state.cases_done.load(Ordering::Relaxed);
                    let of = state.cases_planned.load(Ordering::Relaxed);
                    // A signal the callback itself raised (or received)
                    // but Python has not turned into an exception yet is
                    // looked for at once, not at the next poll (which a
                    // finished run never reaches).
                    cb.call1((n, of, done)).and_then(|_| py.check_signals())
                }
                None => Ok(()),
            }
        };
        let mut raised: Option<PyErr> = None;
        loop {
            let done = py.detach(|| {
                let (lock, cv) = &finished;
                let g = lock.lock().unwrap_or_else(|e| e.into_inner());
                let (g, _) = cv
                    .wait_timeout_while(g, POLL, |d| !*d)
                    .unwrap_or_else(|e| e.into_inner());
                *g
            });
            if done {
                break;
            }
            if let Err(e) = py.check_signals().and_then(|()| report(false)) {
                state.cancel.store(true, Ordering::Relaxed);
                raised = Some(e);
                break;
            }
        }
        let result = py.detach(|| handle.join());
        if let Some(e) = raised {
            return Err(e);
        }
        let r = result.map_err(|_| PyRuntimeError::new_err("internal error: the run panicked"))?;
        let r = r.map_err(py_err)?;
        report(true)?;
        Ok(r)
    })
}

/// A run's tables and documents, as its result folder holds them.
#[pyclass(module = "drillsweep._drillsweep")]
struct Output {
    inner: embed::Output,
}

#[pymethods]
impl Output {
    /// The run's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// The tables by file stem (`cases`, `maxima`, ...).
    #[getter]
    fn tables(&self) -> Vec<(String, PyDataFrame)> {
        self.inner
            .tables
            .iter()
            .map(|(n, t)| ((*n).to_owned(), PyDataFrame(t.clone())))
            .collect()
    }
    /// The JSON documents by file name (`manifest.json`, ...), as text.
    #[getter]
    fn documents(&self) -> Vec<(String, String)> {
        self.inner
            .documents
            .iter()
            .map(|(n, v)| ((*n).to_owned(), v.to_string()))
            .collect()
    }
    /// Writes the folder; returns the plot files drawn.
    #[pyo3(signature = (out, force, units))]
    fn write(
        &mut self,
        py: Python<'_>,
        out: std::path::PathBuf,
        force: bool,
        units: Option<String>,
    ) -> PyResult<Vec<std::path::PathBuf>> {
        let inner = &mut self.inner;
        py.detach(|| inner.write(&out, force, units.as_deref()))
            .map_err(py_err)
    }
}

/// `grid` with the command line's flags.
#[pyfunction]
#[pyo3(signature = (args, progress=None))]
fn grid(py: Python<'_>, args: Vec<String>, progress: Option<Bound<'_, PyAny>>) -> PyResult<Output> {
    interruptible(py, progress, |p| embed::grid(&args, p)).map(|inner| Output { inner })
}

/// `run SPEC` with the command line's flags.
#[pyfunction]
#[pyo3(signature = (args, progress=None))]
fn run(py: Python<'_>, args: Vec<String>, progress: Option<Bound<'_, PyAny>>) -> PyResult<Output> {
    interruptible(py, progress, |p| embed::run(&args, p)).map(|inner| Output { inner })
}

/// `continue` with the command line's flags (runs to its end: seconds to
/// minutes; Ctrl-C is seen when it returns).
#[pyfunction]
fn continuation(py: Python<'_>, args: Vec<String>) -> PyResult<Output> {
    let inner = py.detach(|| embed::continuation(&args)).map_err(py_err)?;
    py.check_signals()?;
    Ok(Output { inner })
}

/// `envelope` with the command line's flags (as `continuation`).
#[pyfunction]
fn envelope(py: Python<'_>, args: Vec<String>) -> PyResult<Output> {
    let inner = py.detach(|| embed::envelope(&args)).map_err(py_err)?;
    py.check_signals()?;
    Ok(Output { inner })
}

/// `merge DIRS --out OUT`: the shard folders merged, and the merged
/// folder's tables.
#[pyfunction]
fn merge(
    py: Python<'_>,
    dirs: Vec<std::path::PathBuf>,
    out: std::path::PathBuf,
    partial: bool,
    force: bool,
) -> PyResult<Output> {
    let inner = py
        .detach(|| embed::merge(&dirs, &out, partial, force))
        .map_err(py_err)?;
    Ok(Output { inner })
}

/// A result folder's tables and documents.
#[pyfunction]
fn load(py: Python<'_>, dir: std::path::PathBuf) -> PyResult<Output> {
    let inner = py.detach(|| embed::load(&dir)).map_err(py_err)?;
    Ok(Output { inner })
}

/// `report DIR`: the folder's report.html written; its path.
#[pyfunction]
fn report(py: Python<'_>, dir: std::path::PathBuf) -> PyResult<std::path::PathBuf> {
    py.detach(|| embed::report(&dir)).map_err(py_err)
}

/// The native module.
#[pymodule]
fn _drillsweep(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(grid, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(continuation, m)?)?;
    m.add_function(wrap_pyfunction!(envelope, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_class::<Output>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
