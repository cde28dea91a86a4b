//! `pdamp._native`: the pdamp crate seen from Python (issue 38). A thin layer: it turns numpy
//! arrays into slices (no copy; a clear `TypeError` or `ValueError` naming the argument when
//! they are not contiguous 1-D float64 arrays of finite values), calls the functions the
//! command line calls (`pdamp::study::analyze`, `pdamp::study::run`), and turns the library's
//! typed errors into the exception classes of `pdamp/_errors.py`. Long calls release the GIL
//! and answer Ctrl-C. The public API, its docstrings and its defaults are in `pdamp/__init__.py`.

use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

use pdamp::analysis::AnalysisError;
use pdamp::scene::{Scene, SceneError};
use pdamp::study::analyze::{self, Report};
use pdamp::study::error::Error;

/// An exception of `pdamp._errors` (`class_name`) with `message`, and `attrs` set on it (the
/// key, option, path, … the message names).
fn exception(py: Python<'_>, class_name: &str, message: &str, attrs: &[(&str, PyObject)]) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let class = py.import("pdamp._errors")?.getattr(class_name)?;
        let e = class.call1((message,))?;
        for (k, v) in attrs {
            e.setattr(*k, v)?;
        }
        Ok(PyErr::from_value(e))
    })();
    made.unwrap_or_else(|e| e)
}

/// "line L, column C" in a TOML parser's message, when it names one.
fn line_column(message: &str) -> Option<(usize, usize)> {
    let at = message.find("line ")?;
    let rest = &message[at + 5..];
    let (line, rest) = rest.split_once(", column ")?;
    let column: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    Some((line.trim().parse().ok()?, column.parse().ok()?))
}

fn scene_error(py: Python<'_>, e: &SceneError) -> PyErr {
    scene_error_saying(py, e, &e.to_string())
}

/// `e` as a `SceneError` whose message is `message` (`e`'s, or `e`'s in a context).
fn scene_error_saying(py: Python<'_>, e: &SceneError, message: &str) -> PyErr {
    let mut attrs: Vec<(&str, PyObject)> = Vec::new();
    match e {
        SceneError::Invalid { key, value, .. } => {
            attrs.push(("key", key.into_pyobject(py).unwrap().into_any().unbind()));
            attrs.push((
                "value",
                value.clone().into_pyobject(py).unwrap().into_any().unbind(),
            ));
        }
        SceneError::Parse { message } => {
            if let Some((l, c)) = line_column(message) {
                attrs.push(("line", l.into_pyobject(py).unwrap().into_any().unbind()));
                attrs.push(("column", c.into_pyobject(py).unwrap().into_any().unbind()));
            }
        }
        SceneError::Io { path, .. } => {
            attrs.push((
                "path",
                path.clone().into_pyobject(py).unwrap().into_any().unbind(),
            ));
        }
    }
    exception(py, "SceneError", message, &attrs)
}

fn analysis_error(py: Python<'_>, e: &AnalysisError) -> PyErr {
    analysis_error_saying(py, e, &e.to_string())
}

fn analysis_error_saying(py: Python<'_>, e: &AnalysisError, message: &str) -> PyErr {
    let mut attrs: Vec<(&str, PyObject)> = Vec::new();
    if let AnalysisError::TooShort { needed, got, .. } = e {
        attrs.push((
            "needed",
            needed.into_pyobject(py).unwrap().into_any().unbind(),
        ));
        attrs.push(("got", got.into_pyobject(py).unwrap().into_any().unbind()));
    }
    exception(py, "AnalysisError", message, &attrs)
}

/// A study's error as the exception of its kind; the message is the one `pdamp` prints.
fn study_error(py: Python<'_>, e: &Error) -> PyErr {
    let message = e.to_string();
    let obj = |s: String| s.into_pyobject(py).unwrap().into_any().unbind();
    match e.root() {
        Error::Scene(s) => scene_error_saying(py, s, &message),
        Error::Analysis(a) => analysis_error_saying(py, a, &message),
        Error::Option { option, .. } => exception(
            py,
            "OptionError",
            &message,
            &[("option", obj(option.clone()))],
        ),
        Error::File(f) => {
            let path = match f {
                pdamp::io::FileError::Io { path, .. } => path,
                pdamp::io::FileError::Malformed { path, .. } => path,
            };
            exception(
                py,
                "FileError",
                &message,
                &[("path", obj(path.display().to_string()))],
            )
        }
        Error::Interrupted(_) => exception(py, "Interrupted", &message, &[]),
        root => {
            let kind = match root {
                Error::Record(_) => "record",
                Error::Checkpoint(_) => "checkpoint",
                Error::Step(_) => "step",
                Error::Settle(_) => "settle",
                Error::Resume(_) => "resume",
                Error::Model(_) => "model",
                Error::Plot(_) => "plot",
                Error::Unavailable(_) => "unavailable",
                Error::Stopped(_) => "stopped",
                Error::Bug(_) => "bug",
                _ => "other",
            };
            exception(py, "RunError", &message, &[("kind", obj(kind.into()))])
        }
    }
}

/// `x` as a read-only view of a contiguous 1-D float64 array of finite values, or the
/// exception that says what it is instead, naming the argument `name`.
fn series<'py>(name: &str, x: &Bound<'py, PyAny>) -> PyResult<numpy::PyReadonlyArray1<'py, f64>> {
    if let Ok(a) = x.downcast::<PyArray1<f64>>() {
        let view = a.readonly();
        let Ok(values) = view.as_slice() else {
            return Err(PyValueError::new_err(format!(
                "{name}: the array is not contiguous (a strided view such as x[::2]); pass \
                 numpy.ascontiguousarray({name})"
            )));
        };
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "{name}[{k}] is {}: every value must be finite",
                values[k]
            )));
        }
        return Ok(view);
    }
    if let Ok(u) = x.downcast::<PyUntypedArray>() {
        if u.ndim() != 1 {
            return Err(PyValueError::new_err(format!(
                "{name}: a 1-D array is needed, got one of shape {:?}",
                u.shape()
            )));
        }
        return Err(PyTypeError::new_err(format!(
            "{name}: a float64 array is needed, got dtype {}; convert with \
             numpy.asarray({name}, dtype=float)",
            u.dtype()
        )));
    }
    Err(PyTypeError::new_err(format!(
        "{name}: a 1-D numpy float64 array is needed, got {}",
        x.get_type().name()?
    )))
}

/// A report as (summary text, JSON text, table text), as `pdamp analyze` prints, `--json`
/// prints and `--csv` writes them.
fn report(py: Python<'_>, r: Result<Report, AnalysisError>) -> PyResult<(String, String, String)> {
    match r {
        Ok(r) => Ok((
            r.human,
            serde_json::to_string(&r.json).expect("a report serialises"),
            r.table,
        )),
        Err(e) => Err(analysis_error(py, &e)),
    }
}

fn threads(n: Option<usize>) -> usize {
    n.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `analysis` on the one series `x` (checked by [`series`]), with the GIL released, as a
/// [`report`]: what every single-series function below does around its own options.
fn on_series<F>(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    analysis: F,
) -> PyResult<(String, String, String)>
where
    F: FnOnce(&[f64]) -> Result<Report, AnalysisError> + Send,
{
    let x = series("x", x)?;
    let x = x.as_slice()?;
    let r = py.allow_threads(|| analysis(x));
    report(py, r)
}

/// `analysis` on the timed series `t`, `x` (named `x_name` in errors) and the optional
/// velocity `v`, each checked by [`series`], with the GIL released, as a [`report`]: what the
/// functions on a sampled trajectory (section, amplitude, regime) do around their own options.
fn on_timed_series<F>(
    py: Python<'_>,
    t: &Bound<'_, PyAny>,
    (x_name, x): (&str, &Bound<'_, PyAny>),
    v: Option<&Bound<'_, PyAny>>,
    analysis: F,
) -> PyResult<(String, String, String)>
where
    F: FnOnce(&[f64], &[f64], Option<&[f64]>) -> Result<Report, AnalysisError> + Send,
{
    let (t, x) = (series("t", t)?, series(x_name, x)?);
    let v = v.map(|v| series("v", v)).transpose()?;
    let (t, x) = (t.as_slice()?, x.as_slice()?);
    let v = match &v {
        Some(v) => Some(v.as_slice()?),
        None => None,
    };
    let r = py.allow_threads(|| analysis(t, x, v));
    report(py, r)
}

#[pyfunction]
#[pyo3(signature = (x, name, dt, window, freq, min_peak))]
fn spectrum(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    name: &str,
    dt: f64,
    window: &str,
    freq: Option<f64>,
    min_peak: f64,
) -> PyResult<(String, String, String)> {
    let w = match window {
        "hann" => pdamp::analysis::spectrum::Window::Hann,
        "rectangular" => pdamp::analysis::spectrum::Window::Rectangular,
        other => {
            return Err(PyValueError::new_err(format!(
                "window: {other:?} is not one of \"hann\", \"rectangular\""
            )))
        }
    };
    on_series(py, x, |x| analyze::spectrum(x, name, dt, w, freq, min_peak))
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (t, z, v, name, freq, t0, tol))]
fn poincare(
    py: Python<'_>,
    t: &Bound<'_, PyAny>,
    z: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
    name: &str,
    freq: f64,
    t0: f64,
    tol: f64,
) -> PyResult<(String, String, String)> {
    on_timed_series(py, t, ("z", z), v, |t, z, v| {
        analyze::poincare(t, z, v, name, freq, t0, tol)
    })
}

#[pyfunction]
fn embed(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    name: &str,
    dim: usize,
    delay: usize,
) -> PyResult<(String, String, String)> {
    on_series(py, x, |x| analyze::embed(x, name, dim, delay))
}

#[pyfunction]
fn correlation(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    name: &str,
    dim: usize,
    delay: usize,
    theiler: usize,
    octaves: usize,
) -> PyResult<(String, String, String)> {
    on_series(py, x, |x| {
        analyze::correlation(x, name, dim, delay, theiler, octaves)
    })
}

#[pyfunction]
fn mutual(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    name: &str,
    bins: usize,
    max_delay: usize,
) -> PyResult<(String, String, String)> {
    on_series(py, x, |x| analyze::mutual(x, name, bins, max_delay))
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (x, name, dim, max_dim, delay, ratio, theiler, dim_ratio, threshold, kennel, threads=None))]
fn fnn(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    name: &str,
    dim: usize,
    max_dim: usize,
    delay: usize,
    ratio: f64,
    theiler: usize,
    dim_ratio: f64,
    threshold: f64,
    kennel: bool,
    threads: Option<usize>,
) -> PyResult<(String, String, String)> {
    let p = pdamp::analysis::fnn::FnnParams {
        min_dim: dim,
        max_dim,
        delay,
        ratio,
        theiler,
        kennel_second: kennel,
        dimension_ratio: dim_ratio,
        threshold,
        threads: self::threads(threads),
        ..Default::default()
    };
    on_series(py, x, |x| analyze::fnn(x, name, &p))
}

#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (x, name, dim, max_dim, delay, eps_min, eps_max, eps_count, steps, theiler, reference, dt, threads=None))]
fn lyapunov(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    name: &str,
    dim: usize,
    max_dim: usize,
    delay: usize,
    eps_min: Option<f64>,
    eps_max: Option<f64>,
    eps_count: usize,
    steps: usize,
    theiler: usize,
    reference: Option<usize>,
    dt: Option<f64>,
    threads: Option<usize>,
) -> PyResult<(String, String, String)> {
    let p = pdamp::analysis::lyapunov::KantzParams {
        min_dim: dim,
        max_dim,
        delay,
        eps_min,
        eps_max,
        eps_count,
        steps,
        theiler,
        reference_points: reference,
        threads: self::threads(threads),
    };
    on_series(py, x, |x| analyze::lyapunov(x, name, &p, dt))
}

#[pyfunction]
fn frf_fit(
    py: Python<'_>,
    f: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    stiffness: f64,
    base_amplitude: f64,
    damping: f64,
    weighting: &str,
) -> PyResult<(String, String, String)> {
    let (f, x) = (series("f", f)?, series("x", x)?);
    let w = match weighting {
        "relative" => pdamp::analysis::frf::Weighting::Relative,
        "absolute" => pdamp::analysis::frf::Weighting::Absolute,
        other => {
            return Err(PyValueError::new_err(format!(
                "weighting: {other:?} is not one of \"relative\", \"absolute\""
            )))
        }
    };
    let model = pdamp::analysis::frf::FrfModel {
        stiffness,
        base_amplitude,
        damping,
    };
    let (f, x) = (f.as_slice()?, x.as_slice()?);
    let r = py.allow_threads(|| analyze::frf_fit(f, x, &model, w));
    report(py, r)
}

#[pyfunction]
fn amplitude(
    py: Python<'_>,
    t: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    name: &str,
    freq: f64,
) -> PyResult<(String, String, String)> {
    on_timed_series(py, t, ("x", x), None, |t, x, _| {
        analyze::amplitude(t, x, name, freq)
    })
}

#[pyfunction]
#[pyo3(signature = (t, x, v, name, freq, transient))]
fn regime(
    py: Python<'_>,
    t: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
    name: &str,
    freq: f64,
    transient: f64,
) -> PyResult<(String, String, String)> {
    on_timed_series(py, t, ("x", x), v, |t, x, v| {
        analyze::regime(t, x, v, name, freq, transient)
    })
}

/// The scene of TOML `text`, validated, in pdamp's canonical TOML (every key, as `scene.toml`
/// in a run's directory has them).
#[pyfunction]
fn scene_toml(py: Python<'_>, text: &str) -> PyResult<String> {
    Scene::from_toml(text)
        .map(|s| s.to_toml())
        .map_err(|e| scene_error(py, &e))
}

/// The scene of TOML `text` with the sections of `overrides_json` (a JSON object of
/// sections, each an object of keys) merged over it, validated, as canonical TOML. A section
/// or key the scene does not have is refused by the scene's own parser, with its message.
#[pyfunction]
fn scene_with(py: Python<'_>, text: &str, overrides_json: &str) -> PyResult<String> {
    let parse = |m: String| scene_error(py, &SceneError::Parse { message: m });
    let mut base: toml::Table = toml::from_str(text).map_err(|e| parse(e.to_string()))?;
    let overrides: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(overrides_json).map_err(|e| parse(e.to_string()))?;
    for (section, keys) in overrides {
        let serde_json::Value::Object(keys) = keys else {
            return Err(parse(format!(
                "section `{section}` must be a dict of keys, got {keys}"
            )));
        };
        let entry = base
            .entry(section.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let Some(table) = entry.as_table_mut() else {
            return Err(parse(format!("`{section}` is not a section")));
        };
        for (key, value) in keys {
            let v: toml::Value = serde_json::from_value(value.clone())
                .map_err(|_| parse(format!("{section}.{key}: {value} is not a TOML value")))?;
            table.insert(key, v);
        }
    }
    let merged = toml::to_string(&base).map_err(|e| parse(e.to_string()))?;
    scene_toml(py, &merged)
}

/// The scene of TOML `text` as JSON (sections of keys), for `Scene.to_dict`.
#[pyfunction]
fn scene_json(py: Python<'_>, text: &str) -> PyResult<String> {
    let t: toml::Table = toml::from_str(text).map_err(|e| {
        scene_error(
            py,
            &SceneError::Parse {
                message: e.to_string(),
            },
        )
    })?;
    Ok(serde_json::to_string(&t).expect("a TOML table serialises"))
}

/// The settled-bed cache directory the command line uses: $PDAMP_CACHE or .pdamp-cache.
#[pyfunction]
fn default_cache() -> PathBuf {
    pdamp::io::cache::default_dir()
}

/// The bundled paper scene's TOML, with its comments.
#[pyfunction]
fn paper_scene() -> &'static str {
    pdamp::scene::PAPER_SCENE
}

/// A table's header and its columns.
type Columns<'py> = (Vec<String>, Vec<Bound<'py, PyArray1<f64>>>);

/// The columns of a CSV file pdamp wrote (`series.csv`, a record's files): the header and
/// each column as a float64 array, parsed by the same reader as `pdamp analyze`.
#[pyfunction]
fn read_columns<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Columns<'py>> {
    let file_error = |what: String| {
        exception(
            py,
            "FileError",
            &format!("{}: {what}", path.display()),
            &[(
                "path",
                path.display()
                    .to_string()
                    .into_pyobject(py)
                    .unwrap()
                    .into_any()
                    .unbind(),
            )],
        )
    };
    let text =
        std::fs::read_to_string(&path).map_err(|e| file_error(format!("cannot read: {e}")))?;
    let table = pdamp::io::series::Table::parse(&text).map_err(|e| file_error(e.to_string()))?;
    let header = table
        .header
        .clone()
        .ok_or_else(|| file_error("no header line".into()))?;
    let mut columns = Vec::with_capacity(header.len());
    for name in &header {
        let c = table
            .column(&pdamp::io::series::Column::Name(name.clone()))
            .map_err(|e| file_error(e.to_string()))?;
        columns.push(PyArray1::from_vec(py, c));
    }
    Ok((header, columns))
}

/// Sleep between the checks of a long call for Ctrl-C and progress, s.
const POLL_S: f64 = 0.05;

/// Wait for `worker` with the GIL released, every [`POLL_S`] checking for Ctrl-C and calling
/// `report(py, progress)` when a progress callback is given. Ctrl-C, or a callback that
/// raises, sets `interrupt` (the study stops and flushes what it wrote) and is returned, to
/// be raised once the worker has ended.
fn wait<T>(
    py: Python<'_>,
    worker: &std::thread::JoinHandle<T>,
    interrupt: &AtomicBool,
    progress: Option<&PyObject>,
    report: impl Fn(Python<'_>, &PyObject) -> PyResult<PyObject>,
) -> Option<PyErr> {
    let mut stopped: Option<PyErr> = None;
    while !worker.is_finished() {
        py.allow_threads(|| std::thread::sleep(std::time::Duration::from_secs_f64(POLL_S)));
        if stopped.is_none() {
            if let Err(e) = py.check_signals() {
                interrupt.store(true, Ordering::SeqCst);
                stopped = Some(e);
            }
        }
        if let Some(p) = progress {
            if let Err(e) = report(py, p) {
                interrupt.store(true, Ordering::SeqCst);
                stopped.get_or_insert(e);
            }
        }
    }
    stopped
}

/// A panic of a worker thread as the library's `Bug` kind.
fn panicked(py: Python<'_>, panic: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default();
    study_error(py, &Error::Bug(format!("pdamp panicked: {what}")))
}

/// A value of a command-line choice (`--model`, `--start`) from its name.
fn choice<T: clap::ValueEnum>(option: &str, name: &str) -> Result<T, Error> {
    T::from_str(name, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| format!("{:?}", p.get_name())))
            .collect();
        Error::option(
            option,
            format!("{option}: {name:?} is not one of {}", names.join(", ")),
        )
    })
}

/// The scene of `scene_text` with the overrides every study takes, validated.
fn overridden(
    py: Python<'_>,
    scene_text: &str,
    freq: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
    engine: Option<&str>,
) -> PyResult<Scene> {
    let mut scene = Scene::from_toml(scene_text).map_err(|e| scene_error(py, &e))?;
    if let Some(f) = freq {
        scene.excitation.frequency_hz = f;
    }
    if let Some(d) = duration {
        scene.run.duration_s = d;
    }
    if let Some(d) = dt {
        scene.run.dt_s = d;
    }
    if let Some(e) = engine {
        scene.run.engine =
            serde_json::from_value(serde_json::Value::String(e.into())).map_err(|_| {
                PyValueError::new_err(format!(
                    "engine: {e:?} is not one of \"reference\", \"fast\""
                ))
            })?;
    }
    scene.validate().map_err(|e| scene_error(py, &e))?;
    Ok(scene)
}

/// Admit `scene` (at each of `sweep_hz`), each check `force` overrode a Python warning.
fn admitted(py: Python<'_>, scene: &Scene, sweep_hz: Option<&[f64]>, force: bool) -> PyResult<()> {
    let checks = pdamp::study::admit::Checks {
        duration: true,
        force,
    };
    let overridden =
        pdamp::study::admit::admit(scene, sweep_hz, checks).map_err(|e| study_error(py, &e))?;
    for w in overridden {
        let text = std::ffi::CString::new(format!("(force) {w}")).unwrap_or_default();
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        PyErr::warn(py, &category, &text, 1)?;
    }
    Ok(())
}

/// A positive `checkpoint_every`, or the option's error.
fn checkpoint_interval(py: Python<'_>, every: Option<f64>) -> PyResult<()> {
    match every {
        Some(s) if !(s.is_finite() && s > 0.0) => Err(study_error(
            py,
            &Error::option(
                "checkpoint_every",
                format!("checkpoint_every must be a positive time in s, got {s}"),
            ),
        )),
        _ => Ok(()),
    }
}

/// One run, as `pdamp run` makes it: the scene of `scene_text` with the overrides, admitted
/// (the same refusals; with `force` a warning each), its bed settled (from `cache` when it
/// holds it), run into `out`. The GIL is released; Ctrl-C stops the run (it flushes what it
/// wrote, and KeyboardInterrupt is raised); `progress(phase, done, total)` is called when
/// given. Returns the summary as JSON.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (scene_text, out, cache, freq=None, duration=None, dt=None, engine=None, force=false, record_only=false, checkpoint_every=None, snapshots=None, progress=None))]
fn run(
    py: Python<'_>,
    scene_text: &str,
    out: PathBuf,
    cache: PathBuf,
    freq: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
    engine: Option<&str>,
    force: bool,
    record_only: bool,
    checkpoint_every: Option<f64>,
    snapshots: Option<f64>,
    progress: Option<PyObject>,
) -> PyResult<String> {
    let scene = overridden(py, scene_text, freq, duration, dt, engine)?;
    checkpoint_interval(py, checkpoint_every)?;
    admitted(py, &scene, None, force)?;

    let interrupt = Arc::new(AtomicBool::new(false));
    let steps = Arc::new(AtomicU64::new(0));
    let settle_bits = Arc::new(AtomicU64::new(0));
    let total_steps = (scene.run.duration_s / scene.run.dt_s).round() as u64;
    let settle_max = scene.prepare.settle_max_s;
    let worker = {
        let (interrupt, steps, settle_bits) =
            (interrupt.clone(), steps.clone(), settle_bits.clone());
        std::thread::spawn(move || -> Result<pdamp::study::run::RunSummary, Error> {
            let (bed, report, cached) = pdamp::study::bed::settled(&scene, &cache, |t, _| {
                settle_bits.store(t.to_bits(), Ordering::Relaxed);
                !interrupt.load(Ordering::SeqCst)
            })?;
            let start = pdamp::dem::prepare::start_state(&scene, &bed);
            let opts = pdamp::study::run::RunOptions {
                out_dir: out,
                snapshot_interval_s: snapshots,
                show_progress: false,
                checkpoint_every_s: checkpoint_every,
                step_counter: Some(steps),
                record_only,
            };
            pdamp::study::run::run(&scene, start, Some((report, cached)), &opts, &interrupt)
        })
    };
    let stopped = wait(py, &worker, &interrupt, progress.as_ref(), |py, p| {
        let done = steps.load(Ordering::Relaxed);
        if done == 0 {
            let t = f64::from_bits(settle_bits.load(Ordering::Relaxed));
            p.call1(py, ("settling", t.min(settle_max), settle_max))
        } else {
            p.call1(py, ("running", done as f64, total_steps as f64))
        }
    });
    let summary = match worker.join() {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => return Err(stopped.unwrap_or_else(|| study_error(py, &e))),
        Err(panic) => return Err(panicked(py, panic)),
    };
    if let Some(e) = stopped {
        return Err(e);
    }
    Ok(serde_json::to_string(&summary).expect("a summary serialises"))
}

/// A frequency sweep, as `pdamp sweep` runs it into `out` (resumable: a finished frequency is
/// skipped, an unfinished one continues from its checkpoints): the plan of `freqs` ("5:25:1",
/// a list, or both) on the scene with the overrides, admitted at every frequency, its bed
/// settled once, `jobs` frequencies at a time, then collected into `out/sweep.csv`. The GIL is
/// released; Ctrl-C stops it as `run` does; `progress(phase, done, total)` when given.
/// Returns JSON: per frequency its outcome, and the frequencies still missing.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (scene_text, freqs, out, cache, duration=None, transient=None, dt=None, engine=None, jobs=None, model="dem", record_only=false, start="lumped", checkpoint_every=None, force=false, progress=None))]
fn sweep(
    py: Python<'_>,
    scene_text: &str,
    freqs: &str,
    out: PathBuf,
    cache: PathBuf,
    duration: Option<f64>,
    transient: Option<f64>,
    dt: Option<f64>,
    engine: Option<&str>,
    jobs: Option<usize>,
    model: &str,
    record_only: bool,
    start: &str,
    checkpoint_every: Option<f64>,
    force: bool,
    progress: Option<PyObject>,
) -> PyResult<String> {
    use pdamp::study::sweep::{self as sw, Outcome, Plan, SweepEvent};
    let err = |e: Error| study_error(py, &e);
    let frequencies = sw::parse_frequencies(freqs).map_err(err)?;
    let scene = overridden(py, scene_text, Some(frequencies[0]), duration, dt, engine)?;
    admitted(py, &scene, Some(&frequencies), force)?;
    checkpoint_interval(py, checkpoint_every)?;
    let model: pdamp::models::Model = choice("model", model).map_err(err)?;
    let transient = transient.unwrap_or(scene.run.duration_s / 3.0);
    if !matches!(
        model,
        pdamp::models::Model::Dem | pdamp::models::Model::Auto
    ) {
        // The cheap models: X(f) in seconds into OUT/sweep-MODEL.csv, as `pdamp sweep
        // --model lumped|impact` writes it (no plan, nothing to resume or interrupt).
        let points = py
            .allow_threads(|| {
                pdamp::study::model_runs::sweep(
                    &scene,
                    model,
                    &frequencies,
                    transient,
                    &out,
                    &cache,
                )
            })
            .map_err(err)?;
        let outcomes: Vec<serde_json::Value> = points
            .iter()
            .map(|p| serde_json::json!({"frequency_hz": p.frequency_hz, "outcome": "done", "message": ""}))
            .collect();
        return Ok(serde_json::json!({
            "outcomes": outcomes,
            "missing": [],
            "table": format!("sweep-{}.csv", model.name()),
        })
        .to_string());
    }
    let mut plan = Plan::new(&scene, frequencies.clone(), transient, checkpoint_every)
        .and_then(|p| p.with_model(model))
        .map_err(err)?;
    plan.record_only = record_only;
    plan.start = choice("start", start).map_err(err)?;
    let jobs = threads(jobs);

    let interrupt = Arc::new(AtomicBool::new(false));
    let fraction_bits = Arc::new(AtomicU64::new(0));
    let settle_bits = Arc::new(AtomicU64::new(0));
    let settled = Arc::new(AtomicBool::new(false));
    let settle_max = scene.prepare.settle_max_s;
    let worker = {
        let (interrupt, fraction_bits, settle_bits, settled) = (
            interrupt.clone(),
            fraction_bits.clone(),
            settle_bits.clone(),
            settled.clone(),
        );
        std::thread::spawn(move || -> Result<String, Error> {
            let plan = sw::open(&out, &plan)?;
            let bed = sw::bed(&plan, &cache, |t, _| {
                settle_bits.store(t.to_bits(), Ordering::Relaxed);
                !interrupt.load(Ordering::SeqCst)
            })?;
            settled.store(true, Ordering::SeqCst);
            let results = sw::run_local(&plan, &frequencies, &bed, &out, jobs, &interrupt, |ev| {
                if let SweepEvent::Progress { fraction, .. } = ev {
                    fraction_bits.store(fraction.to_bits(), Ordering::Relaxed);
                }
            });
            let collected = sw::collect(&out, false)?;
            let outcomes: Vec<serde_json::Value> = results
                .iter()
                .map(|(f, o)| {
                    let (state, why) = match o {
                        Outcome::Skipped => ("skipped", String::new()),
                        Outcome::Done(_) => ("done", String::new()),
                        Outcome::Failed(e) => ("failed", e.to_string()),
                        Outcome::Interrupted(m) => ("interrupted", m.clone()),
                        Outcome::Busy(who) => ("busy", who.clone()),
                    };
                    serde_json::json!({"frequency_hz": f, "outcome": state, "message": why})
                })
                .collect();
            let missing: Vec<serde_json::Value> = collected
                .missing
                .iter()
                .map(|(f, why)| serde_json::json!({"frequency_hz": f, "why": why}))
                .collect();
            Ok(serde_json::json!({"outcomes": outcomes, "missing": missing}).to_string())
        })
    };
    let stopped = wait(py, &worker, &interrupt, progress.as_ref(), |py, p| {
        if settled.load(Ordering::SeqCst) {
            let f = f64::from_bits(fraction_bits.load(Ordering::Relaxed));
            p.call1(py, ("sweeping", f, 1.0))
        } else {
            let t = f64::from_bits(settle_bits.load(Ordering::Relaxed));
            p.call1(py, ("settling", t.min(settle_max), settle_max))
        }
    });
    let result = match worker.join() {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => return Err(stopped.unwrap_or_else(|| study_error(py, &e))),
        Err(panic) => return Err(panicked(py, panic)),
    };
    if let Some(e) = stopped {
        return Err(e);
    }
    Ok(result)
}

/// The cost of a sweep, as `pdamp sweep --estimate` gives it: per frequency the model
/// `--model auto` would choose, the particle-steps and the core-hours from a one-period probe
/// of its throughput on this core, and the totals on `jobs` cores and as a Slurm array. JSON.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (scene_text, freqs, cache, duration=None, transient=None, dt=None, engine=None, jobs=None, force=false, progress=None))]
fn estimate(
    py: Python<'_>,
    scene_text: &str,
    freqs: &str,
    cache: PathBuf,
    duration: Option<f64>,
    transient: Option<f64>,
    dt: Option<f64>,
    engine: Option<&str>,
    jobs: Option<usize>,
    force: bool,
    progress: Option<PyObject>,
) -> PyResult<String> {
    use pdamp::study::sweep::{self as sw, Plan};
    let err = |e: Error| study_error(py, &e);
    let frequencies = sw::parse_frequencies(freqs).map_err(err)?;
    let scene = overridden(py, scene_text, Some(frequencies[0]), duration, dt, engine)?;
    admitted(py, &scene, Some(&frequencies), force)?;
    let transient = transient.unwrap_or(scene.run.duration_s / 3.0);
    let plan = Plan::new(&scene, frequencies.clone(), transient, None).map_err(err)?;
    let jobs = threads(jobs);
    let interrupt = Arc::new(AtomicBool::new(false));
    let done = Arc::new(AtomicU64::new(0));
    let count = frequencies.len() as f64;
    let worker = {
        let (interrupt, done) = (interrupt.clone(), done.clone());
        std::thread::spawn(move || -> Result<String, Error> {
            let scene = plan.scene()?;
            let bed = sw::bed(&plan, &cache, |_, _| !interrupt.load(Ordering::SeqCst))?;
            let e = pdamp::study::estimate::estimate(
                &scene,
                &bed.state,
                &frequencies,
                jobs,
                &interrupt,
                |k, _| done.store(k as u64 + 1, Ordering::Relaxed),
            )?;
            Ok(serde_json::to_string(&e).expect("an estimate serialises"))
        })
    };
    let stopped = wait(py, &worker, &interrupt, progress.as_ref(), |py, p| {
        p.call1(py, ("probing", done.load(Ordering::Relaxed) as f64, count))
    });
    let result = match worker.join() {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => return Err(stopped.unwrap_or_else(|| study_error(py, &e))),
        Err(panic) => return Err(panicked(py, panic)),
    };
    if let Some(e) = stopped {
        return Err(e);
    }
    Ok(result)
}

/// The steady-state analysis of the run in `dir` (its compact record, or its series.csv
/// compacted), as a sweep analyses each frequency: amplitudes, the loss factor, the section,
/// spectrum and regime verdict, from `transient` s on (default a third of the run). JSON.
#[pyfunction]
#[pyo3(signature = (dir, transient=None))]
fn analyse(py: Python<'_>, dir: PathBuf, transient: Option<f64>) -> PyResult<String> {
    let scene = Scene::load(&dir.join("scene.toml")).map_err(|e| scene_error(py, &e))?;
    let setting = pdamp::analysis::response::Setting {
        frequency_hz: scene.excitation.frequency_hz,
        transient_s: transient.unwrap_or(scene.run.duration_s / 3.0),
        stiffness_n_m: scene.primary.stiffness_n_m,
    };
    let response = py.allow_threads(|| {
        let record = pdamp::study::sweep::read_record(&dir, &scene)?;
        Ok::<_, Error>(pdamp::analysis::response::analyse_record(
            &record, &setting,
        )?)
    });
    match response {
        Ok(r) => Ok(serde_json::to_string(&r).expect("a response serialises")),
        Err(e) => Err(study_error(py, &e)),
    }
}

/// A known system's series, as `pdamp generate` writes it: the samples and their interval.
#[pyfunction]
fn generate<'py>(
    py: Python<'py>,
    system: &str,
    n: usize,
    dt: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
    if !(dt.is_finite() && dt > 0.0) || n == 0 {
        return Err(PyValueError::new_err("dt must be > 0 and n at least 1"));
    }
    use pdamp::systems;
    let (x, dt) = match system {
        "henon" => (systems::henon(n), 1.0),
        "logistic" => (systems::logistic(n), 1.0),
        "lorenz" => (systems::lorenz_x(n, dt), dt),
        "rossler" => (systems::rossler_x(n, dt), dt),
        "sine" => (systems::sine(n, dt, 1.0, 1.0), dt),
        other => {
            return Err(PyValueError::new_err(format!(
                "system: {other:?} is not one of \"henon\", \"logistic\", \"lorenz\", \"rossler\", \"sine\""
            )))
        }
    };
    Ok((PyArray1::from_vec(py, x), dt))
}

/// The pdamp crate's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(poincare, m)?)?;
    m.add_function(wrap_pyfunction!(embed, m)?)?;
    m.add_function(wrap_pyfunction!(mutual, m)?)?;
    m.add_function(wrap_pyfunction!(correlation, m)?)?;
    m.add_function(wrap_pyfunction!(fnn, m)?)?;
    m.add_function(wrap_pyfunction!(lyapunov, m)?)?;
    m.add_function(wrap_pyfunction!(frf_fit, m)?)?;
    m.add_function(wrap_pyfunction!(amplitude, m)?)?;
    m.add_function(wrap_pyfunction!(regime, m)?)?;
    m.add_function(wrap_pyfunction!(scene_toml, m)?)?;
    m.add_function(wrap_pyfunction!(paper_scene, m)?)?;
    m.add_function(wrap_pyfunction!(scene_with, m)?)?;
    m.add_function(wrap_pyfunction!(scene_json, m)?)?;
    m.add_function(wrap_pyfunction!(default_cache, m)?)?;
    m.add_function(wrap_pyfunction!(read_columns, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(analyse, m)?)?;
    m.add_function(wrap_pyfunction!(estimate, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(generate, m)?)?;
    Ok(())
}
