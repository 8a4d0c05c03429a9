//! The jobs from Python: Monte Carlo, exploration and map generation through the job driver
//! (progress to an optional Python callable), and the droplet and kinetics studies.

use crate::{bad, choice, config_text, err, must_exist, to_py, ComputationError};
use absrp_jobs::JobError;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Rows of serde values as numpy columns (bool, integer or float per the first row; other
/// values as lists).
pub(crate) fn columns<'py>(
    py: Python<'py>,
    rows: &[serde_json::Value],
) -> PyResult<Bound<'py, PyDict>> {
    let cols = PyDict::new(py);
    if let Some(first) = rows.first().and_then(|r| r.as_object()) {
        for (k, v0) in first {
            let col = rows.iter().map(|r| &r[k]);
            match v0 {
                serde_json::Value::Bool(_) => {
                    let v: Vec<bool> = col.map(|x| x.as_bool().unwrap_or(false)).collect();
                    cols.set_item(k, v.into_pyarray(py))?;
                }
                serde_json::Value::Number(n) if !n.is_f64() => {
                    let v: Vec<i64> = col.map(|x| x.as_i64().unwrap_or(-1)).collect();
                    cols.set_item(k, v.into_pyarray(py))?;
                }
                serde_json::Value::Number(_) | serde_json::Value::Null => {
                    let v: Vec<f64> = col.map(|x| x.as_f64().unwrap_or(f64::NAN)).collect();
                    cols.set_item(k, v.into_pyarray(py))?;
                }
                _ => {
                    let v: Vec<PyObject> = col.map(|x| to_py(py, x)).collect::<PyResult<_>>()?;
                    cols.set_item(k, v)?;
                }
            }
        }
    }
    Ok(cols)
}

/// A job's progress to a Python callable `progress(done, total)`, called with the GIL taken
/// from whichever thread finished the work (the job runs with the GIL released). Its first
/// exception stops the calls and is raised when the job has ended (the work is not
/// interrupted: a set is whole or absent either way).
pub(crate) struct PyProgress {
    callback: Option<PyObject>,
    total: std::sync::atomic::AtomicUsize,
    error: std::sync::Mutex<Option<PyErr>>,
}

impl PyProgress {
    pub(crate) fn new(callback: Option<PyObject>) -> Self {
        Self {
            callback,
            total: Default::default(),
            error: Default::default(),
        }
    }

    fn call(&self, done: usize) {
        let Some(cb) = &self.callback else {
            return;
        };
        let mut error = self.error.lock().unwrap_or_else(|e| e.into_inner());
        if error.is_some() {
            return;
        }
        let total = self.total.load(std::sync::atomic::Ordering::SeqCst);
        Python::with_gil(|py| {
            if let Err(e) = cb.call1(py, (done, total)) {
                *error = Some(e);
            }
        });
    }

    /// The callback's exception, if it raised one.
    pub(crate) fn finish(self) -> PyResult<()> {
        match self.error.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl absrp_jobs::Observe for PyProgress {
    fn begin(&self, _job: &str, _unit: &str, total: usize) {
        self.total.store(total, std::sync::atomic::Ordering::SeqCst);
        self.call(0);
    }
    fn progress(&self, done: usize) {
        self.call(done);
    }
}

/// Run the job `load` builds through the driver with the GIL released, its progress to
/// `progress`; the callback's exception first, then the job's error.
fn run_job<J>(
    py: Python<'_>,
    run: &absrp_jobs::driver::RunOptions,
    progress: Option<PyObject>,
    load: impl FnOnce() -> Result<J, JobError> + Send,
) -> PyResult<(J, absrp_jobs::driver::Outcome<J>)>
where
    J: absrp_jobs::driver::SetJob + Send,
    absrp_jobs::driver::Outcome<J>: Send,
{
    let obs = PyProgress::new(progress);
    let res = py.allow_threads(|| {
        let job = load()?;
        let outcome = absrp_jobs::driver::run(&job, run, &obs)?;
        Ok::<_, JobError>((job, outcome))
    });
    obs.finish()?;
    res.map_err(err)
}

pub(crate) fn json<T: serde::Serialize>(v: &T) -> PyResult<serde_json::Value> {
    serde_json::to_value(v).map_err(|e| ComputationError::new_err(e.to_string()))
}

/// Where and how a job runs, from the Python arguments (`shard` "I/N"; None: the Slurm
/// array task when one is set, as on the command line).
pub(crate) fn run_options(
    out: PathBuf,
    threads: Option<usize>,
    shard: Option<&str>,
    resume: bool,
) -> PyResult<absrp_jobs::driver::RunOptions> {
    Ok(absrp_jobs::driver::RunOptions {
        out_dir: out,
        threads,
        shard: absrp_jobs::shard::Shard::from_flag_or_env(shard).map_err(err)?,
        resume,
    })
}

/// Where and how a job runs, as the Python wrapper passes it (every key present): worker
/// threads, a map directory, the shard "I/N", resume, and the progress callable.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct RunArgs {
    threads: Option<usize>,
    maps: Option<PathBuf>,
    shard: Option<String>,
    resume: bool,
    progress: Option<PyObject>,
}

impl RunArgs {
    /// The driver's options for a job writing `out`, the map directory and the callback.
    fn split(
        self,
        out: PathBuf,
    ) -> PyResult<(
        absrp_jobs::driver::RunOptions,
        Option<PathBuf>,
        Option<PyObject>,
    )> {
        let run = run_options(out, self.threads, self.shard.as_deref(), self.resume)?;
        Ok((run, self.maps, self.progress))
    }
}

/// The common part of a job's result: {"kind": "set" | "shard" | "resumed", "out", "files",
/// "seconds"} (seconds of work; 0 when resumed).
pub(crate) fn outcome_dict<'py, J: absrp_jobs::driver::SetJob>(
    py: Python<'py>,
    out: &std::path::Path,
    outcome: &absrp_jobs::driver::Outcome<J>,
) -> PyResult<Bound<'py, PyDict>> {
    use absrp_jobs::driver::Outcome;
    let d = PyDict::new(py);
    d.set_item("out", out.display().to_string())?;
    match outcome {
        Outcome::Set { files, seconds, .. } => {
            d.set_item("kind", "set")?;
            d.set_item("files", files.clone())?;
            d.set_item("seconds", *seconds)?;
        }
        Outcome::Shard { shard, seconds, .. } => {
            d.set_item("kind", "shard")?;
            d.set_item("shard", format!("{}/{}", shard.index, shard.count))?;
            d.set_item("files", Vec::<String>::new())?;
            d.set_item("seconds", *seconds)?;
        }
        Outcome::Resumed { files } => {
            d.set_item("kind", "resumed")?;
            d.set_item("files", files.clone())?;
            d.set_item("seconds", 0.0)?;
        }
    }
    Ok(d)
}

/// Monte Carlo of one mission (an `absrp-sweep mc` config file; its mission path is relative
/// to it), written as the output set `out`. Returns the outcome with "summary" (what
/// `mc_summary.json` holds besides the config), "nominal" and "runs" (each run's drawn inputs
/// and outcome as numpy columns) for a whole set or a shard. `progress`: a callable
/// `progress(done, total)` told of every finished run.
#[pyfunction]
#[pyo3(signature = (config, out, runs, seed, run))]
pub(crate) fn monte_carlo(
    py: Python<'_>,
    config: PathBuf,
    out: PathBuf,
    runs: Option<usize>,
    seed: Option<u64>,
    run: RunArgs,
) -> PyResult<PyObject> {
    use absrp_jobs::driver::Outcome;
    use absrp_jobs::mc::{McJob, McOptions};
    must_exist(&config, "config")?;
    let (run, maps, progress) = run.split(out.clone())?;
    let o = McOptions {
        config,
        runs,
        seed,
        out_dir: out.clone(),
        threads: run.threads,
        maps,
        shard: None,
        replay: None,
        resume: run.resume,
    };
    let (job, outcome) = run_job(py, &run, progress, || McJob::load(&o))?;
    let d = outcome_dict(py, &out, &outcome)?;
    d.set_item("name", job.cfg.name.clone())?;
    d.set_item("seed", job.cfg.seed)?;
    let runs_of = |r: &absrp_jobs::mc::McRuns| -> PyResult<Vec<serde_json::Value>> {
        r.inputs
            .iter()
            .zip(&r.runs)
            .map(|(x, r)| {
                let mut row = serde_json::Map::new();
                for (n, v) in absrp_traj::montecarlo::INPUT_NAMES.iter().zip(x.values) {
                    row.insert(n.to_string(), serde_json::json!(v));
                }
                if let serde_json::Value::Object(m) = json(r)? {
                    row.extend(m);
                }
                Ok(serde_json::Value::Object(row))
            })
            .collect()
    };
    match &outcome {
        Outcome::Set {
            summary, output, ..
        } => {
            d.set_item("summary", to_py(py, &json(summary)?)?)?;
            d.set_item("nominal", to_py(py, &json(&output.nominal)?)?)?;
            d.set_item("runs", columns(py, &runs_of(output)?)?)?;
        }
        Outcome::Shard { output, .. } => {
            d.set_item("nominal", to_py(py, &json(&output.nominal)?)?)?;
            d.set_item("runs", columns(py, &runs_of(output)?)?)?;
        }
        Outcome::Resumed { .. } => {}
    }
    Ok(d.into_any().unbind())
}

/// The §4.3 propulsion-system exploration (`absrp-sweep explore` configs; None: the bundled
/// study) written as the output set `out`. Returns the outcome with "points" (numpy
/// columns) and "text" (variance shares and fits, as the command prints them). `progress`:
/// a callable `progress(done, total)` told of every finished engine design.
#[pyfunction]
#[pyo3(signature = (out, config, run))]
pub(crate) fn explore(
    py: Python<'_>,
    out: PathBuf,
    config: Option<PathBuf>,
    run: RunArgs,
) -> PyResult<PyObject> {
    use absrp_jobs::driver::Outcome;
    use absrp_jobs::explore::ExploreJob;
    if let Some(c) = &config {
        must_exist(c, "config")?;
    }
    let (run, maps, progress) = run.split(out.clone())?;
    let (job, outcome) = run_job(py, &run, progress, || {
        ExploreJob::load(config.as_deref(), maps.as_deref())
    })?;
    let d = outcome_dict(py, &out, &outcome)?;
    d.set_item("name", job.cfg.name.clone())?;
    let points = |p: &[absrp_sizing::explore::Point]| -> PyResult<Vec<serde_json::Value>> {
        p.iter().map(json).collect()
    };
    match &outcome {
        Outcome::Set {
            summary, output, ..
        } => {
            d.set_item("text", summary.clone())?;
            d.set_item("points", columns(py, &points(output)?)?)?;
        }
        Outcome::Shard { output, .. } => {
            d.set_item("points", columns(py, &points(output)?)?)?;
        }
        Outcome::Resumed { .. } => {}
    }
    Ok(d.into_any().unbind())
}

/// Generate a map set (`absrp-map generate` configs: a dict, a TOML path or TOML text; None:
/// the default set) into `out`. Returns the outcome with "maps" (the map files written),
/// "text" (the summary the command prints); open a map with `Map.open`. `progress`: a
/// callable `progress(done, total)` told of every finished map.
#[pyfunction]
#[pyo3(signature = (out, config=None, thermo=None, shard=None, resume=false, progress=None))]
pub(crate) fn generate_maps(
    py: Python<'_>,
    out: PathBuf,
    config: Option<&Bound<'_, PyAny>>,
    thermo: Option<PathBuf>,
    shard: Option<&str>,
    resume: bool,
    progress: Option<PyObject>,
) -> PyResult<PyObject> {
    use absrp_jobs::driver::Outcome;
    use absrp_jobs::maps::MapsJob;
    let cfg = match config {
        None => absrp_propmap::MapConfig::default(),
        Some(c) => {
            let (text, source, _) = config_text(c)?;
            absrp_propmap::MapConfig::from_toml(&text).map_err(|e| bad(format!("{source}: {e}")))?
        }
    };
    if let Some(t) = &thermo {
        must_exist(t, "thermo")?;
    }
    let run = run_options(out.clone(), None, shard, resume)?;
    let (job, outcome) = run_job(py, &run, progress, || {
        MapsJob::new(cfg, Some(&out), thermo.as_deref())
    })?;
    let d = outcome_dict(py, &out, &outcome)?;
    let map_files = |o: &absrp_jobs::maps::MapsOutput| -> Vec<String> {
        o.maps
            .iter()
            .map(|(m, _)| {
                job.dir()
                    .join(absrp_propmap::map_file_name(m))
                    .display()
                    .to_string()
            })
            .collect()
    };
    match &outcome {
        Outcome::Set {
            summary, output, ..
        } => {
            d.set_item("text", summary.clone())?;
            d.set_item("maps", map_files(output))?;
        }
        Outcome::Shard { output, .. } => d.set_item("maps", map_files(output))?,
        Outcome::Resumed { .. } => {}
    }
    Ok(d.into_any().unbind())
}

/// A single-shot study that writes CSV files into `out` and returns its text.
pub(crate) fn run_study(
    py: Python<'_>,
    out: &std::path::Path,
    run: impl FnOnce() -> Result<String, JobError> + Send,
) -> PyResult<PyObject> {
    let text = py.allow_threads(run).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("out", out.display().to_string())?;
    d.set_item("text", text)?;
    Ok(d.into_any().unbind())
}

/// The Mg-particle burn-time study (`absrp-map droplet` configs) as the output set `out`
/// (replaced whole): its CSV, plot and manifest; returns {"out", "text"}.
#[pyfunction]
pub(crate) fn droplet(py: Python<'_>, config: PathBuf, out: PathBuf) -> PyResult<PyObject> {
    must_exist(&config, "config")?;
    let o = absrp_jobs::droplet::DropletOptions {
        config,
        out_dir: Some(out.clone()),
    };
    run_study(py, &out, || absrp_jobs::droplet::run(o))
}

/// A kinetics study (`absrp-map kinetics ignition|burn` configs; `study` "ignition" or
/// "burn") as the output set `out` (replaced whole): its CSV, plots and manifest; returns
/// {"out", "text"}.
#[pyfunction]
pub(crate) fn kinetics(
    py: Python<'_>,
    study: &str,
    config: PathBuf,
    out: PathBuf,
) -> PyResult<PyObject> {
    must_exist(&config, "config")?;
    let o = absrp_jobs::kinetics::KineticsOptions {
        config,
        out_dir: Some(out.clone()),
    };
    match choice("study", study, &[("ignition", true), ("burn", false)])? {
        true => run_study(py, &out, || {
            absrp_jobs::kinetics::run_ignition(o, &absrp_jobs::Quiet)
        }),
        false => run_study(py, &out, || {
            absrp_jobs::kinetics::run_burn(o, &absrp_jobs::Quiet)
        }),
    }
}
